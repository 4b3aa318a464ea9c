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

use super::study::{
    ControlParams, Kind, Procedure, Starts, StudyInputs, Trajectories, choose_gait,
};
use model::base::rng::UnitRng;
use model::{Model, ModelParams, Terrain};
use skills::control::{Controller, Plant, Track, run_controlled};
use skills::gaits::Gait;
use skills::return_map::{self, inner_block, point_of, spectral_radius};
use skills::step_feedback::{Design, GaitfarmControlParams, NAME};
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
) -> Result<(Controller, Design), String> {
    skills::control::gaitfarm(model, gait, p)
}

/// gaitfarm's controller for `[control] gait`.
pub fn controller(
    model: &ModelParams,
    control: &ControlParams,
    p: &GaitfarmControlParams,
    a: &Artifacts,
) -> Result<Controller, String> {
    let gait = choose_gait(control, a)?;
    for_gait(&Model::new(*model), &gait, p).map(|(c, _)| c)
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
        controller(
            &inputs.study.model,
            &inputs.study.control,
            &inputs.gaitfarm_control,
            a,
        )
    }
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct HoldContext {
    model: ModelParams,
    params: GaitfarmControlParams,
    gaits: Vec<Gait>,
    /// The thesis's controllers the run has (inertial, positional).
    thesis: Vec<Controller>,
    /// 7.3's sweeps, run on gaitfarm's controller for every named gait.
    responsiveness: Vec<f64>,
    perception_offset_rad: Vec<f64>,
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
        HoldContext {
            model: m.study.model,
            params: m.gaitfarm_control.clone(),
            gaits: a.gaits.as_ref().map_or(Vec::new(), |l| l.gaits.clone()),
            thesis,
            responsiveness: m.robustness.responsiveness.values(),
            perception_offset_rad: m.robustness.perception_offset_rad.values(),
            repetitions: m.study.control.repetitions,
        }
    }
    fn units(c: &HoldContext) -> u64 {
        (c.gaits.len() * (c.thesis.len() + 2)) as u64
    }
    fn run_unit(c: &HoldContext, unit: u64, _: &mut UnitRng) -> HoldOutcome {
        let per = c.thesis.len() + 2;
        let (g, k) = (&c.gaits[unit as usize / per], unit as usize % per);
        let model = Model::new(c.model);
        let terrain = Terrain::flat();
        let x = point_of(&g.walker());
        let l = return_map::linearise(&model, &x, &g.commands);
        let open_rho = spectral_radius(&inner_block(&l.a));
        let residual = return_map::closure(&x, &l.end);
        let (controller, design, rho) = if k + 1 == per {
            match for_gait(&model, g, &c.params) {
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
            &Plant::default(),
            g.walker(),
            c.params.hold_repetitions,
            false,
        );
        let faulty = |plant: Plant| {
            run_controlled(
                &model,
                &terrain,
                &Track::of(&model, g),
                controller.as_ref(),
                &plant,
                g.walker(),
                c.repetitions,
                false,
            )
            .repeats
        };
        let (responsiveness, perception) = if design.is_some() {
            (
                c.responsiveness
                    .iter()
                    .map(|&x| {
                        let p = Plant {
                            responsiveness: x,
                            ..Plant::default()
                        };
                        (x, faulty(p))
                    })
                    .collect(),
                c.perception_offset_rad
                    .iter()
                    .map(|&o| {
                        let p = Plant {
                            perception_offset_rad: o,
                            ..Plant::default()
                        };
                        (o, faulty(p))
                    })
                    .collect(),
            )
        } else {
            (Vec::new(), Vec::new())
        };
        HoldOutcome {
            repeats: r.repeats,
            failure: r.failure.map(|f| f.name()),
            corrected_slices: r.corrected_slices,
            rho,
            residual,
            design,
            responsiveness,
            perception,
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
        out.tables.push(tables::faults(&faults, c.repetitions));
        if c.gaits.is_empty() {
            out.notes.push("Not run: the run has no gaits.".into());
            return;
        }
        out.notes
            .push(notes::hold(&c.gaits, &names, &outputs, hold_repetitions));
        out.notes.extend(notes::faults(&faults, c.repetitions));
    }
}

/// How far gaitfarm's controller holds one gait under 7.3's faults.
#[derive(Debug, Clone)]
struct GaitFaults<'a> {
    gait: &'a str,
    /// Executions undisturbed (up to `hold-repetitions`).
    repeats: u64,
    /// The largest responsiveness error and perception offset under which
    /// it holds the gait for every repetition.
    velocity: f64,
    perception: f64,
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
            velocity: tv,
            perception: tp,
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
