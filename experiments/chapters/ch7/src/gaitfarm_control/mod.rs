//! gaitfarm's controller (a departure, `skills::step_feedback`) in
//! chapter 7's protocol, and how long each controller holds each named
//! gait beside the return map's prediction.
//!
//! This file holds what the experiment reads ([`Inputs`]), gaitfarm's
//! controller, the study's [`Kind`] for it ([`Gaitfarm`]), the stage
//! [`Hold`] with its units and what its gather measures, and
//! [`EXPERIMENT`]; `tables` and `notes` write what `hold` reports, and
//! import only this file.

mod notes;
mod tables;

use serde::{Deserialize, Serialize};

use super::study::{Kind, Procedure, Starts, StudyInputs, Trajectories, choose_gait, torque_range};
use model::base::rng::UnitRng;
use model::{Model, ModelParams, Terrain};
use skills::control::{Controller, GaitController, GaitControllers, Plant, Track, run_controlled};
use skills::gaits::Gait;
use skills::return_map::{self, inner_block, point_of, spectral_radius};
use skills::step_feedback::{Design, GaitfarmControlParams, NAME, TorqueRange};
use stage::readout::Departure;
use stage::{Artifacts, Experiment, StageKey, StageOutput, TypedStage, erase};

/// What `gaitfarm-control` reads of the manifest (the catalogue builds it).
#[derive(Debug, Clone, PartialEq)]
pub struct Inputs {
    pub study: StudyInputs,
    pub gaitfarm_control: GaitfarmControlParams,
    pub inertial_control: super::inertial_control::InertialControlParams,
    pub positional_control: skills::control::positional::PositionalControlParams,
    pub robustness: super::faults::RobustnessParams,
}

/// gaitfarm's controller for a gait, and its design.
pub fn for_gait(
    model: &Model,
    gait: &Gait,
    p: &GaitfarmControlParams,
    range: TorqueRange,
) -> Result<(Controller, Design), String> {
    skills::control::gaitfarm(model, gait, p, Some(range))
}

/// gaitfarm's controller for `[control] gait`, within the motors' range of
/// its search's code table.
pub fn controller(
    study: &StudyInputs,
    p: &GaitfarmControlParams,
    a: &Artifacts,
) -> Result<Controller, String> {
    let gait = choose_gait(&study.control, a)?;
    let range = torque_range(&study.model, &study.searches, &gait);
    for_gait(&Model::new(study.model), &gait, p, range).map(|(c, _)| c)
}

#[derive(Debug)]
pub struct Gaitfarm;

impl Kind for Gaitfarm {
    const EXPERIMENT: &'static str = "gaitfarm-control";
    const FIGURES: [&'static str; 6] = ["7.1", "7.2", "7.3", "7.4", "7.5", "7.6"];
    const STEPS_METRIC: Option<(&'static str, u64)> = None;
    const PROCEDURE_METRICS: bool = false;
    const PROCEDURE_THESIS: &'static str = " (a departure: the thesis has no such controller)";
    type Inputs = Inputs;
    fn study(inputs: &Inputs) -> &StudyInputs {
        &inputs.study
    }
    fn controller(inputs: &Inputs, a: &Artifacts) -> Result<Controller, String> {
        controller(&inputs.study, &inputs.gaitfarm_control, a)
    }
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct HoldContext {
    model: ModelParams,
    params: GaitfarmControlParams,
    /// The named gaits, then the gait chapters 8-10 walk (chapter 8's
    /// strong pair's first gait) where the run made it.
    gaits: Vec<Gait>,
    /// Which of `gaits` run on the crossing model (chapters 8-10's).
    crossing: Vec<bool>,
    /// Each gait's motors' range: codes 0-9 of its code table.
    ranges: Vec<TorqueRange>,
    /// The thesis's controllers the run has (inertial, positional).
    thesis: Vec<Controller>,
    /// 7.3's sweeps, run on gaitfarm's controller for every named gait.
    responsiveness: Vec<f64>,
    perception_offset_rad: Vec<f64>,
    /// The random sweeps (per-slice noise of the senses, per-slice
    /// responsiveness error) and their trials per point.
    sense_noise_rad: Vec<f64>,
    rate_noise_per_angle: f64,
    random_responsiveness: Vec<f64>,
    noise_seeds: u64,
    held_noise_rad: f64,
    /// Executions that count as holding the gait under a fault (7.3's).
    repetitions: u64,
}

/// One gait under one controller, from the gait's own start.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HoldOutcome {
    pub repeats: u64,
    pub failure: Option<String>,
    pub corrected_slices: u64,
    /// ρ of the one-execution map the controller leaves (open loop for
    /// the bang-bang controllers, which correct nothing within their
    /// tolerances), and the closure residual it starts from.
    pub rho: f64,
    pub residual: f64,
    /// gaitfarm's design, or why there is none.
    pub design: Option<Result<Design, String>>,
    /// gaitfarm's controller only: executions under each responsiveness
    /// error and each perception offset of 7.3's sweeps.
    pub responsiveness: Vec<(f64, u64)>,
    pub perception: Vec<(f64, u64)>,
    /// The random sweeps: per size, the fewest executions of its trials
    /// (noisy senses: on the raw readings, and through the estimator).
    pub sense_noise: Vec<(f64, u64)>,
    pub sense_noise_estimated: Vec<(f64, u64)>,
    /// Under `held-noise-rad`, the fewest executions (of
    /// `hold-repetitions`) of its seeds: raw readings, then estimates.
    pub noisy_held: [u64; 2],
    pub random_responsiveness: Vec<(f64, u64)>,
    /// The walk's forward displacement over its executions, m.
    pub distance_m: f64,
    /// Slices the motors' range clamped: undisturbed, and over all of
    /// 7.3's fault runs together.
    pub clamped_slices: u64,
    pub fault_clamped_slices: u64,
}

#[derive(Debug)]
pub struct Hold;

/// `open loop`, the thesis's controllers, then gaitfarm's.
fn controller_names(c: &HoldContext) -> Vec<String> {
    let mut v = vec!["open loop".to_owned()];
    v.extend(c.thesis.iter().map(|c| c.name.clone()));
    v.push(NAME.into());
    v
}

impl TypedStage for Hold {
    type Inputs = Inputs;
    type Context = HoldContext;
    type Output = HoldOutcome;
    const KEY: StageKey = StageKey {
        experiment: "gaitfarm-control",
        stage: "hold",
    };
    fn prepare(m: &Inputs, a: &Artifacts) -> HoldContext {
        let mut thesis = Vec::new();
        thesis.extend(super::inertial_control::controller(&m.inertial_control, a).ok());
        thesis.extend(super::positional_control::controller(&m.positional_control, a).ok());
        let mut gaits = a.gaits.as_ref().map_or(Vec::new(), |l| l.gaits.clone());
        let mut crossing = vec![false; gaits.len()];
        let mut ranges: Vec<TorqueRange> = gaits
            .iter()
            .map(|g| torque_range(&m.study.model, &m.study.searches, g))
            .collect();
        // Chapter 8 runs before this experiment when the run has it.
        if let Some(p) = crossing_pair(a) {
            gaits.push(p.first_gait());
            crossing.push(true);
            ranges.push(p.table.range());
        }
        HoldContext {
            model: m.study.model,
            params: m.gaitfarm_control.clone(),
            gaits,
            crossing,
            ranges,
            thesis,
            responsiveness: m.robustness.responsiveness.values(),
            perception_offset_rad: m.robustness.perception_offset_rad.values(),
            sense_noise_rad: m.robustness.sense_noise_rad.values(),
            rate_noise_per_angle: m.robustness.rate_noise_per_angle,
            random_responsiveness: m.robustness.random_responsiveness.values(),
            noise_seeds: m.robustness.noise_seeds,
            held_noise_rad: m.robustness.held_noise_rad,
            repetitions: m.study.control.repetitions,
        }
    }
    fn units(c: &HoldContext) -> u64 {
        (c.gaits.len() * (c.thesis.len() + 2)) as u64
    }
    fn run_unit(c: &HoldContext, unit: u64, rng: &mut UnitRng) -> HoldOutcome {
        let per = c.thesis.len() + 2;
        let (g, k) = (&c.gaits[unit as usize / per], unit as usize % per);
        let range = c.ranges[unit as usize / per];
        let limited = Plant {
            torque_range_nm: Some(range),
            ..Plant::default()
        };
        let model = Model::new(if c.crossing[unit as usize / per] {
            c.model.crossing()
        } else {
            c.model
        });
        let terrain = Terrain::flat();
        let x = point_of(&g.walker());
        let l = return_map::linearise(&model, &x, &g.commands);
        let open_rho = spectral_radius(&inner_block(&l.a));
        let residual = return_map::closure(&x, &l.end);
        let (controller, design, rho) = if k + 1 == per {
            match for_gait(&model, g, &c.params, range) {
                Ok((ctl, d)) => {
                    let rho = d.closed_loop_radius;
                    (Some(ctl), Some(Ok(d)), rho)
                }
                Err(e) => {
                    return HoldOutcome {
                        repeats: 0,
                        failure: Some("no controller".into()),
                        corrected_slices: 0,
                        rho: f64::NAN,
                        residual,
                        design: Some(Err(e)),
                        responsiveness: Vec::new(),
                        perception: Vec::new(),
                        sense_noise: Vec::new(),
                        sense_noise_estimated: Vec::new(),
                        noisy_held: [0; 2],
                        random_responsiveness: Vec::new(),
                        distance_m: 0.0,
                        clamped_slices: 0,
                        fault_clamped_slices: 0,
                    };
                }
            }
        } else if k == 0 {
            (None, None, open_rho)
        } else {
            (Some(c.thesis[k - 1].clone()), None, open_rho)
        };
        let r = run_controlled(
            &model,
            &terrain,
            &Track::of(&model, g),
            controller.as_ref(),
            &limited,
            g.walker(),
            c.params.hold_repetitions,
            false,
        );
        let fault_clamped = std::cell::Cell::new(0u64);
        let run_faulty = |ctl: Option<&Controller>, plant: Plant| {
            let r = run_controlled(
                &model,
                &terrain,
                &Track::of(&model, g),
                ctl,
                &plant,
                g.walker(),
                c.repetitions,
                false,
            );
            fault_clamped.set(fault_clamped.get() + r.clamped_slices);
            r.repeats
        };
        let faulty = |plant: Plant| run_faulty(controller.as_ref(), plant);
        let (responsiveness, perception) = if design.is_some() {
            (
                c.responsiveness
                    .iter()
                    .map(|&x| {
                        let p = Plant {
                            responsiveness: x,
                            ..limited
                        };
                        (x, faulty(p))
                    })
                    .collect(),
                c.perception_offset_rad
                    .iter()
                    .map(|&o| {
                        let p = Plant {
                            perception_offset_rad: o,
                            ..limited
                        };
                        (o, faulty(p))
                    })
                    .collect(),
            )
        } else {
            (Vec::new(), Vec::new())
        };
        // The random sweeps: each trial its own seed, drawn from the unit's
        // (the same seeds at every size and with or without the estimator).
        let seeds: Vec<u64> = (0..c.noise_seeds).map(|_| rand::Rng::random(rng)).collect();
        let random = |ctl: Option<&Controller>,
                      plant: &dyn Fn(f64) -> Plant,
                      sizes: &[f64]|
         -> Vec<(f64, u64)> {
            sizes
                .iter()
                .map(|&x| {
                    let fewest = seeds
                        .iter()
                        .map(|&noise_seed| {
                            run_faulty(
                                ctl,
                                Plant {
                                    noise_seed,
                                    ..plant(x)
                                },
                            )
                        })
                        .min()
                        .unwrap_or(0);
                    (x, fewest)
                })
                .collect()
        };
        // The controller with and without its state estimator.
        let with_estimator = |on: bool| {
            controller.clone().map(|mut ctl| {
                if let Some(f) = ctl.step.as_mut() {
                    f.estimator = on.then(|| c.params.estimator());
                }
                ctl
            })
        };
        let (raw, estimated) = (with_estimator(false), with_estimator(true));
        let (sense_noise, sense_noise_estimated, random_responsiveness) = if design.is_some() {
            let senses = |x: f64| Plant {
                angle_noise_rad: x,
                rate_noise_rad_s: c.rate_noise_per_angle * x,
                ..limited
            };
            let responsiveness = |x: f64| Plant {
                responsiveness_noise: x,
                ..limited
            };
            (
                random(raw.as_ref(), &senses, &c.sense_noise_rad),
                random(estimated.as_ref(), &senses, &c.sense_noise_rad),
                random(
                    controller.as_ref(),
                    &responsiveness,
                    &c.random_responsiveness,
                ),
            )
        } else {
            (Vec::new(), Vec::new(), Vec::new())
        };
        let noisy_held = [raw.as_ref(), estimated.as_ref()].map(|ctl| {
            let plant = |noise_seed| Plant {
                angle_noise_rad: c.held_noise_rad,
                rate_noise_rad_s: c.rate_noise_per_angle * c.held_noise_rad,
                noise_seed,
                ..limited
            };
            match ctl {
                Some(ctl) => seeds
                    .iter()
                    .map(|&s| {
                        run_controlled(
                            &model,
                            &terrain,
                            &Track::of(&model, g),
                            Some(ctl),
                            &plant(s),
                            g.walker(),
                            c.params.hold_repetitions,
                            false,
                        )
                        .repeats
                    })
                    .min()
                    .unwrap_or(0),
                None => 0,
            }
        });
        HoldOutcome {
            sense_noise,
            sense_noise_estimated,
            noisy_held,
            random_responsiveness,
            repeats: r.repeats,
            failure: r.failure.map(|f| f.name()),
            corrected_slices: r.corrected_slices,
            rho,
            residual,
            design,
            responsiveness,
            perception,
            distance_m: r.end.foot[0] - g.walker().foot[0],
            clamped_slices: r.clamped_slices,
            fault_clamped_slices: fault_clamped.get(),
        }
    }
    fn gather(
        c: &HoldContext,
        outputs: Vec<HoldOutcome>,
        _: &mut Artifacts,
        out: &mut StageOutput,
    ) {
        let names = controller_names(c);
        let per = names.len();
        let fall_rad = c.model.failure.fall_rad;
        let hold_repetitions = c.params.hold_repetitions;
        let faults = gait_faults(c, per, &outputs);
        out.tables.push(tables::hold(
            &c.gaits,
            &names,
            &outputs,
            fall_rad,
            hold_repetitions,
        ));
        out.tables.push(tables::designs(&c.gaits, per, &outputs));
        out.documents.push(stage::Document {
            name: skills::control::controller_file(NAME),
            text: controllers(c, per, &outputs).to_toml(),
        });
        out.tables.push(tables::faults(&faults, c.repetitions));
        if c.gaits.is_empty() {
            out.notes.push("Not run: the run has no gaits.".into());
            return;
        }
        out.notes
            .push(notes::hold(&c.gaits, &names, &outputs, hold_repetitions));
        out.notes.extend(notes::steps(&c.gaits, per, &outputs));
        out.notes.extend(notes::faults(&faults, c.repetitions));
        out.notes.extend(notes::random_faults(
            &faults,
            c.repetitions,
            c.held_noise_rad,
            c.rate_noise_per_angle,
            hold_repetitions,
        ));
        out.departures.extend(departures(c, per, &outputs, &faults));
    }
}

/// `summary.csv`'s rows of gaitfarm's controller, per gait: executions
/// held of `hold-repetitions`, its held step, and the largest 7.3 faults
/// under which it holds all `[control] repetitions`.
fn departures(
    c: &HoldContext,
    per: usize,
    outputs: &[HoldOutcome],
    faults: &[GaitFaults],
) -> Vec<Departure> {
    let by = |g: &str| format!("gaitfarm's step-to-step controller of `{g}`");
    let mut d = Vec::new();
    for (u, o) in outputs.iter().enumerate().skip(per - 1).step_by(per) {
        let g = &c.gaits[u / per];
        d.push(Departure::new(
            EXPERIMENT.name,
            format!("{}.executions_held", g.name),
            by(&g.name),
            o.repeats as f64,
        ));
        if let Some(Ok(design)) = &o.design {
            d.push(Departure::new(
                EXPERIMENT.name,
                format!("{}.held_step_mm", g.name),
                by(&g.name),
                1000.0 * design.held_step_m,
            ));
        }
        if let Some(f) = faults.iter().find(|f| f.gait == g.name) {
            d.push(Departure::new(
                EXPERIMENT.name,
                format!("{}.tolerated_velocity_error", g.name),
                by(&g.name),
                f.velocity,
            ));
            d.push(Departure::new(
                EXPERIMENT.name,
                format!("{}.tolerated_perception_offset_rad", g.name),
                by(&g.name),
                f.perception,
            ));
            d.push(Departure::new(
                EXPERIMENT.name,
                format!("{}.tolerated_random_velocity_error", g.name),
                by(&g.name),
                f.random_velocity,
            ));
            d.push(Departure::new(
                EXPERIMENT.name,
                format!("{}.tolerated_sense_noise_rad", g.name),
                by(&g.name),
                f.sense_noise,
            ));
            d.push(Departure::new(
                EXPERIMENT.name,
                format!("{}.tolerated_sense_noise_rad_estimated", g.name),
                by(&g.name),
                f.sense_noise_estimated,
            ));
        }
        if o.design.as_ref().is_some_and(|d| d.is_ok()) {
            for (key, held) in ["noisy_executions_held", "noisy_executions_held_estimated"]
                .iter()
                .zip(o.noisy_held)
            {
                d.push(Departure::new(
                    EXPERIMENT.name,
                    format!("{}.{key}", g.name),
                    by(&g.name),
                    held as f64,
                ));
            }
        }
    }
    d
}

/// Chapter 8's strong pair (the first pair it made), whose first gait
/// chapters 8-10 walk under gaitfarm's controller.
fn crossing_pair(a: &Artifacts) -> Option<&skills::lift::Pair> {
    a.qualitative
        .as_ref()
        .and_then(|q| q.pairs.iter().flatten().next())
}

/// gaitfarm's controllers of every gait it has a design for
/// (`gaitfarm-controller.toml`).
fn controllers(c: &HoldContext, per: usize, outputs: &[HoldOutcome]) -> GaitControllers {
    let gaits = outputs
        .iter()
        .enumerate()
        .skip(per - 1)
        .step_by(per)
        .filter_map(|(u, o)| {
            let Some(Ok(d)) = &o.design else {
                return None;
            };
            let (g, crossing) = (&c.gaits[u / per], c.crossing[u / per]);
            Some(GaitController {
                name: g.name.clone(),
                crossing,
                held_step_m: d.held_step_m,
                start_shift: d.start_shift,
                torque_shift_nm: d.torque_shift_nm,
                stored: g.clone(),
                feedback: d.feedback.clone(),
            })
        })
        .collect();
    GaitControllers { gaits }
}

/// How far gaitfarm's controller holds one gait under 7.3's faults.
#[derive(Debug, Clone)]
struct GaitFaults<'a> {
    gait: &'a str,
    /// Executions undisturbed (up to `hold-repetitions`).
    repeats: u64,
    /// Slices the motors' range clamped over the fault runs.
    clamped_slices: u64,
    /// The largest responsiveness error and perception offset under which
    /// it holds the gait for every repetition.
    velocity: f64,
    perception: f64,
    /// The same for the random sweeps, every trial holding: per-slice
    /// angle noise (rad; the rates' is `rate-noise-per-angle` times it)
    /// and per-slice responsiveness error.
    sense_noise: f64,
    sense_noise_estimated: f64,
    random_velocity: f64,
    /// Executions held under `held-noise-rad` (of `hold-repetitions`),
    /// raw and estimated.
    noisy_held: [u64; 2],
}

/// Every gait's faults under gaitfarm's controller (the last of the `per`
/// controllers of each gait), where it has a design.
fn gait_faults<'a>(c: &'a HoldContext, per: usize, outputs: &[HoldOutcome]) -> Vec<GaitFaults<'a>> {
    let mut faults = Vec::new();
    for (u, o) in outputs.iter().enumerate().skip(per - 1).step_by(per) {
        if o.responsiveness.is_empty() {
            continue;
        }
        let g = &c.gaits[u / per];
        let (tv, tp) = (
            crate::faults::tolerance(&o.responsiveness, c.repetitions),
            crate::faults::tolerance(&o.perception, c.repetitions),
        );
        faults.push(GaitFaults {
            gait: &g.name,
            repeats: o.repeats,
            clamped_slices: o.fault_clamped_slices,
            velocity: tv,
            perception: tp,
            sense_noise: crate::faults::tolerance(&o.sense_noise, c.repetitions),
            noisy_held: o.noisy_held,
            sense_noise_estimated: crate::faults::tolerance(
                &o.sense_noise_estimated,
                c.repetitions,
            ),
            random_velocity: crate::faults::tolerance(&o.random_responsiveness, c.repetitions),
        });
    }
    faults
}

pub const EXPERIMENT: Experiment = Experiment {
    name: "gaitfarm-control",
    section: "7.1-7.3 (gaitfarm's controller, a departure)",
    requires: &["positional-control"],
    stages: &[
        erase::<Trajectories<Gaitfarm>>(),
        erase::<Starts<Gaitfarm>>(),
        erase::<Procedure<Gaitfarm>>(),
        erase::<Hold>(),
    ],
    method: "gaitfarm's own controller, a departure from chapter 7, run in the protocol of \
             inertial-control and positional-control (same gait, same starts, same searches, \
             same 50 executions) so the three stand side by side; robustness (7.3) sweeps it \
             too. θ and η have no motor, but at the exchange the free leg becomes the support \
             leg (θ := -φ, η := ζ, 4.6-4.9), so where one execution puts the free leg steers the \
             next: the controller works step to step. It holds the gait's fixed point — the \
             start posture, rates and torques solved together by Gauss-Newton so that one \
             execution ends exactly where it began with the support foot at ground height — and \
             before each exchange offsets all of the next execution's torques by δu = -K (x - x̄), \
             each clamped to ±`max-offset-nm`, where x is the perceived state before the \
             exchange (angles, rates and the support foot's height) and K the discrete LQR gain \
             of the return map linearised at the fixed point (central differences; the map is \
             affine in angles, rates and torques). Weights: 1 per rad², 100 per (rad/s)², 1 per \
             leg length² of height, 1 per (N m)² of torque; the heavy rate weight is a \
             robustness choice, measured: with 0.01 per (rad/s)² the loop is stable on the model \
             (ρ 0.88) but not on a robot 10% more responsive (ρ 1.33), with 100 it stays below 1 \
             (0.985). Offset-free regulation: each execution's prediction error (the linear \
             return map's one-execution forecast against the perceived state) updates a \
             constant-disturbance estimate d by half of it (`estimate-gain`), and the held orbit \
             is shifted by the least-norm (Δx, Δu) with (A - I) Δx + B Δu = -d at ground height, \
             so a constant error of the model or of perception leaves no offset. Within each \
             execution (`within-step-gain`, 0.5) it also corrects slice by slice: from the \
             perceived state after the exchange it predicts the execution under the planned \
             torques, and at slice k the rates' deviation from that prediction re-plans the rest \
             of the offsets against the same end cost (the step-to-step Riccati cost-to-go P: \
             δu = -(B_k'PB_k + R)⁻¹ B_k'P M_k d, M_k the remaining slices' map); the slice applies \
             half of its own share, the slice's whole offset clamped as above. Only the rates are \
             read there: 7.3's perception fault offsets the angles, which would enter the \
             deviation directly, while the predicted rates feel an offset angle only through \
             4.1-4.5; undisturbed, the prediction is exact and it changes nothing. The deviations in its trajectory \
             figures are from the fixed point's orbit. `hold` executes every named gait from its \
             own start, open loop and under each controller, up to `hold-repetitions` times, \
             beside the return map's spectral radius ρ and the prediction \
             log(0.5 rad / closure residual) / log ρ. The controller is written to \
             `gaitfarm-controller.toml`; `gaitfarm walk DIR --controller gaitfarm` walks with it.",
};
