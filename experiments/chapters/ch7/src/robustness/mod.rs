//! 7.3: each controller on a robot that differs from its model — X% more
//! responsive every slice, or perceived with an offset.
//!
//! This file holds what the experiment reads ([`Inputs`]; its parameters
//! are `faults`'s), the stage [`Sweeps`] with its units, what the gather
//! measures of them, and [`EXPERIMENT`]; `tables`, `figures` and `notes`
//! write what the gather reports, and import only this file.

mod figures;
mod notes;
mod tables;

use serde::{Deserialize, Serialize};

use super::study::choose_gait;
pub use crate::faults::{RobustnessParams, Sweep, tolerance};
use model::base::rng::UnitRng;
use model::{Model, Terrain};
use skills::control::{Controller, Plant, Track, run_controlled};
use skills::gaits::Gait;
use skills::step_feedback::TorqueRange;
use stage::thesis;
use stage::{Artifacts, Experiment, Metric, StageKey, StageOutput, TypedStage, erase};

/// What `robustness` reads of the manifest (the catalogue builds it).
#[derive(Debug, Clone, PartialEq)]
pub struct Inputs {
    pub model: model::ModelParams,
    pub searches: std::collections::BTreeMap<String, skills::search::SearchParams>,
    pub control: super::study::ControlParams,
    pub robustness: RobustnessParams,
    pub inertial_control: super::inertial_control::InertialControlParams,
    pub positional_control: skills::control::positional::PositionalControlParams,
    pub gaitfarm_control: skills::step_feedback::GaitfarmControlParams,
}

/// What differs from the model in one unit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Change {
    None,
    Responsiveness(f64),
    Perception(f64),
}

impl Change {
    /// The robot: this change, its motors limited to `range`.
    fn plant(self, range: TorqueRange) -> Plant {
        let limited = Plant {
            torque_range_nm: Some(range),
            ..Plant::default()
        };
        match self {
            Change::None => limited,
            Change::Responsiveness(x) => Plant {
                responsiveness: x,
                ..limited
            },
            Change::Perception(o) => Plant {
                perception_offset_rad: o,
                ..limited
            },
        }
    }
    fn kind(self) -> &'static str {
        match self {
            Change::None => "none",
            Change::Responsiveness(_) => "responsiveness",
            Change::Perception(_) => "perception",
        }
    }
    fn value(self) -> f64 {
        match self {
            Change::None => 0.0,
            Change::Responsiveness(x) | Change::Perception(x) => x,
        }
    }
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Context {
    repetitions: u64,
    model: model::ModelParams,
    /// The gait, or why there is none, and its motors' range.
    gait: Result<Gait, String>,
    range: TorqueRange,
    /// `None` (open loop) first, then the controllers the run has.
    controllers: Vec<Option<Controller>>,
    changes: Vec<Change>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Outcome {
    pub repeats: u64,
    pub failure: Option<String>,
    pub corrected_slices: u64,
    /// Slices the motors' range clamped.
    pub clamped_slices: u64,
}

#[derive(Debug)]
pub struct Sweeps;

fn label(c: &Option<Controller>) -> &str {
    c.as_ref().map_or("open loop", |c| c.name.as_str())
}

impl TypedStage for Sweeps {
    type Inputs = Inputs;
    type Context = Context;
    type Output = Outcome;
    const KEY: StageKey = StageKey {
        experiment: "robustness",
        stage: "sweeps",
    };
    fn prepare(m: &Inputs, a: &Artifacts) -> Context {
        let p = &m.robustness;
        let mut changes = vec![Change::None];
        changes.extend(
            p.responsiveness
                .values()
                .into_iter()
                .map(Change::Responsiveness),
        );
        changes.extend(
            p.perception_offset_rad
                .values()
                .into_iter()
                .map(Change::Perception),
        );
        let mut controllers = vec![None];
        controllers.extend(
            super::inertial_control::controller(&m.inertial_control, a)
                .ok()
                .map(Some),
        );
        controllers.extend(
            super::positional_control::controller(&m.positional_control, a)
                .ok()
                .map(Some),
        );
        // gaitfarm's (a departure), beside the thesis's.
        let study = super::study::StudyInputs {
            model: m.model,
            searches: m.searches.clone(),
            control: m.control.clone(),
        };
        controllers.extend(
            super::gaitfarm_control::controller(&study, &m.gaitfarm_control, a)
                .ok()
                .map(Some),
        );
        let gait = choose_gait(&m.control, a);
        Context {
            repetitions: m.control.repetitions,
            model: m.model,
            range: gait
                .as_ref()
                .map_or([[f64::NEG_INFINITY, f64::INFINITY]; 3], |g| {
                    super::study::torque_range(&m.model, &m.searches, g)
                }),
            gait,
            controllers,
            changes,
        }
    }
    fn units(c: &Context) -> u64 {
        if c.gait.is_err() {
            return 0;
        }
        (c.controllers.len() * c.changes.len()) as u64
    }
    fn run_unit(c: &Context, unit: u64, _: &mut UnitRng) -> Outcome {
        let gait = c.gait.as_ref().expect("units exist only with a gait");
        let n = c.changes.len();
        let (controller, change) = (
            c.controllers[unit as usize / n].as_ref(),
            c.changes[unit as usize % n],
        );
        let model = Model::new(c.model);
        let track = Track::of(&model, gait);
        let r = run_controlled(
            &model,
            &Terrain::flat(),
            &track,
            controller,
            &change.plant(c.range),
            gait.walker(),
            c.repetitions,
            false,
        );
        Outcome {
            repeats: r.repeats,
            failure: r.failure.map(|f| f.name()),
            corrected_slices: r.corrected_slices,
            clamped_slices: r.clamped_slices,
        }
    }
    fn gather(c: &Context, outputs: Vec<Outcome>, _: &mut Artifacts, out: &mut StageOutput) {
        let gait = match &c.gait {
            Ok(g) => g,
            Err(why) => {
                out.notes.push(format!("Not run: {why}."));
                return;
            }
        };
        let labels: Vec<&str> = c.controllers.iter().map(label).collect();
        out.tables.push(tables::runs(&labels, &c.changes, &outputs));
        let swept = swept(&c.controllers, &c.changes, &outputs);
        let tolerances: Vec<Tolerance> = swept
            .iter()
            .map(|s| Tolerance::of(s, c.repetitions))
            .collect();
        out.tables.push(tables::tolerance(&tolerances));
        out.figures.extend(figures::sweeps(&swept));
        out.metrics.extend(metric(&tolerances));
        let controlled = summaries(&swept, &tolerances);
        out.notes
            .push(notes::robustness(&gait.name, c.repetitions, &controlled));
    }
}

/// One controller's executions over the sweeps, from its units.
#[derive(Debug, Clone)]
struct Swept<'a> {
    name: &'a str,
    /// A controller, not open loop.
    controlled: bool,
    /// Executions under the first change, none.
    undisturbed: u64,
    /// (change, executions) per responsiveness error and per perception
    /// offset, in sweep order.
    responsiveness: Vec<(f64, u64)>,
    perception: Vec<(f64, u64)>,
}

/// Every controller's sweeps: unit `k * n + i` is controller `k` under
/// change `i`.
fn swept<'a>(
    controllers: &'a [Option<Controller>],
    changes: &[Change],
    outputs: &[Outcome],
) -> Vec<Swept<'a>> {
    let n = changes.len();
    controllers
        .iter()
        .enumerate()
        .map(|(k, controller)| {
            let mine = &outputs[k * n..(k + 1) * n];
            let points = |kind: &str| -> Vec<(f64, u64)> {
                changes
                    .iter()
                    .zip(mine)
                    .filter(|(ch, _)| ch.kind() == kind)
                    .map(|(ch, o)| (ch.value(), o.repeats))
                    .collect()
            };
            Swept {
                name: label(controller),
                controlled: controller.is_some(),
                undisturbed: mine[0].repeats,
                responsiveness: points("responsiveness"),
                perception: points("perception"),
            }
        })
        .collect()
}

/// One controller's tolerances (`robustness-tolerance.csv`).
#[derive(Debug, Clone)]
struct Tolerance<'a> {
    name: &'a str,
    /// A controller, not open loop.
    controlled: bool,
    /// One of the thesis's controllers.
    thesis: bool,
    undisturbed: u64,
    /// The largest changes under which it holds the gait for every
    /// repetition.
    held_velocity: f64,
    held_perception: f64,
    /// The largest changes under which it survives no fewer executions
    /// than undisturbed.
    kept_velocity: f64,
    kept_perception: f64,
}

impl<'a> Tolerance<'a> {
    fn of(s: &Swept<'a>, repetitions: u64) -> Tolerance<'a> {
        let (resp, perc) = (&s.responsiveness, &s.perception);
        let base = s.undisturbed;
        // Coping means holding the gait for every repetition; the
        // relative measure (no fewer executions than undisturbed) says
        // more where the controller does not hold it even undisturbed.
        let held = repetitions;
        let (hv, hp) = (tolerance(resp, held), tolerance(perc, held));
        let (tv, tp) = (tolerance(resp, base), tolerance(perc, base));
        Tolerance {
            name: s.name,
            controlled: s.controlled,
            thesis: s.controlled && matches!(s.name, "inertial" | "positional"),
            undisturbed: base,
            held_velocity: hv,
            held_perception: hp,
            kept_velocity: tv,
            kept_perception: tp,
        }
    }
}

/// The metric is the thesis's controllers': the smaller responsiveness
/// error under which they hold the gait.
fn metric(tolerances: &[Tolerance]) -> Option<Metric> {
    tolerances
        .iter()
        .filter(|t| t.controlled && t.thesis)
        .map(|t| t.held_velocity)
        .min_by(|a: &f64, b: &f64| a.total_cmp(b))
        .map(|min| thesis::metric("robustness", "tolerated_velocity_error", min))
}

/// What the note says of one controller.
#[derive(Debug, Clone)]
struct Summary<'a> {
    name: &'a str,
    undisturbed: u64,
    kept_velocity: f64,
    kept_perception: f64,
    /// Mean executions on a slower robot (X < 0) and on a faster one.
    slower: f64,
    faster: f64,
}

/// The controllers (open loop, first, is none), each beside its sweeps.
fn summaries<'a>(swept: &[Swept<'a>], tolerances: &[Tolerance<'a>]) -> Vec<Summary<'a>> {
    tolerances
        .iter()
        .filter(|t| t.controlled)
        .zip(swept.iter().skip(1))
        .map(|(t, s)| {
            let mean = |slower: bool| {
                let v: Vec<f64> = s
                    .responsiveness
                    .iter()
                    .filter(|(x, _)| (*x < 0.0) == slower && *x != 0.0)
                    .map(|&(_, r)| r as f64)
                    .collect();
                v.iter().sum::<f64>() / v.len().max(1) as f64
            };
            Summary {
                name: t.name,
                undisturbed: t.undisturbed,
                kept_velocity: t.kept_velocity,
                kept_perception: t.kept_perception,
                slower: mean(true),
                faster: mean(false),
            }
        })
        .collect()
}

pub const EXPERIMENT: Experiment = Experiment {
    name: "robustness",
    section: "7.3",
    requires: &["gaitfarm-control"],
    stages: &[erase::<Sweeps>()],
    method: "The gait of `[control]` is executed from its own start, open loop and under each \
             controller (the thesis's two and gaitfarm's, a departure), on a robot that differs from the model the controllers were built on: \
             (a) X% more responsive — after every 0.04 s slice all five rates are scaled by 1 + X, \
             X from -20% to +20% in steps of 2%; (b) faulty perception — the controller sees every \
             angle offset by a constant, -0.05 to +0.05 rad in steps of 0.005 rad (the thesis does \
             not say which parameters it perturbed, nor by how much; the positional controller \
             sees the positions computed from the offset angles). The count is the gait \
             executions survived, at most `[control] repetitions`. Responsiveness scaling is \
             applied to the true state after the slice; the controller's look-up table and \
             reference are those of the undisturbed model.",
};

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tolerance_is_the_largest_size_below_which_every_change_keeps_up() {
        let pts = [
            (-0.2, 3),
            (-0.1, 9),
            (0.0, 9),
            (0.1, 10),
            (0.2, 9),
            (0.3, 1),
        ];
        assert_eq!(tolerance(&pts, 9), 0.1);
        assert_eq!(tolerance(&pts, 3), 0.2);
        assert_eq!(tolerance(&pts, 11), 0.0);
    }

    #[test]
    fn a_sweep_spans_its_ends() {
        let v = Sweep {
            from: -0.2,
            to: 0.2,
            points: 21,
        }
        .values();
        assert_eq!(v.len(), 21);
        assert_eq!((v[0], v[20]), (-0.2, 0.2));
    }
}
