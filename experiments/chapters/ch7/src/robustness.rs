//! 7.3: each controller on a robot that differs from its model — X% more
//! responsive every slice, or perceived with an offset.

use serde::{Deserialize, Serialize};

use super::study::choose_gait;
pub use crate::faults::{RobustnessParams, Sweep, tolerance};
use model::base::rng::UnitRng;
use model::{Model, Terrain};
use skills::control::{Controller, Plant, Track, run_controlled};
use skills::gaits::Gait;
use stage::thesis;
use stage::{
    Artifacts, Experiment, Figure, Series, SeriesStyle, StageKey, StageOutput, Table, TypedStage,
    erase,
};

/// What `robustness` reads of the manifest (the catalogue builds it).
#[derive(Debug, Clone, PartialEq)]
pub struct Inputs {
    pub model: model::ModelParams,
    pub control: super::study::ControlParams,
    pub robustness: RobustnessParams,
    pub inertial_control: super::inertial_control::InertialControlParams,
    pub positional_control: skills::control::positional::PositionalControlParams,
    pub gaitfarm_control: skills::step_feedback::GaitfarmControlParams,
}

/// Evenly spaced values from `from` to `to`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Change {
    None,
    Responsiveness(f64),
    Perception(f64),
}

impl Change {
    fn plant(self) -> Plant {
        match self {
            Change::None => Plant::default(),
            Change::Responsiveness(x) => Plant {
                responsiveness: x,
                ..Plant::default()
            },
            Change::Perception(o) => Plant {
                perception_offset_rad: o,
                ..Plant::default()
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
    /// The gait, or why there is none.
    gait: Result<Gait, String>,
    /// `None` (open loop) first, then the controllers the run has.
    controllers: Vec<Option<Controller>>,
    changes: Vec<Change>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Outcome {
    pub repeats: u64,
    pub failure: Option<String>,
    pub corrected_slices: u64,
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
        controllers.extend(
            super::gaitfarm_control::controller(&m.model, &m.control, &m.gaitfarm_control, a)
                .ok()
                .map(Some),
        );
        Context {
            repetitions: m.control.repetitions,
            model: m.model,
            gait: choose_gait(&m.control, a),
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
            &change.plant(),
            gait.walker(),
            c.repetitions,
            false,
        );
        Outcome {
            repeats: r.repeats,
            failure: r.failure.map(|f| f.name()),
            corrected_slices: r.corrected_slices,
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
        let n = c.changes.len();
        let mut t = Table::new(
            "robustness",
            &[
                "controller",
                "change",
                "value",
                "repeats",
                "corrected_slices",
                "failure",
            ],
        );
        for (u, o) in outputs.iter().enumerate() {
            let change = c.changes[u % n];
            t.push(vec![
                label(&c.controllers[u / n]).into(),
                change.kind().into(),
                change.value().into(),
                o.repeats.into(),
                o.corrected_slices.into(),
                o.failure.clone().unwrap_or("none".into()).into(),
            ]);
        }
        out.tables.push(t);
        let mut tol = Table::new(
            "robustness-tolerance",
            &[
                "controller",
                "undisturbed_repeats",
                "tolerated_velocity_error",
                "tolerated_perception_offset_rad",
                "velocity_error_keeping_undisturbed",
                "perception_offset_keeping_undisturbed_rad",
            ],
        );
        let mut tolerated = Vec::new();
        let mut thesis_controller = Vec::new();
        for (k, controller) in c.controllers.iter().enumerate() {
            let mine = &outputs[k * n..(k + 1) * n];
            let base = mine[0].repeats;
            let points = |kind: &str| -> Vec<(f64, u64)> {
                c.changes
                    .iter()
                    .zip(mine)
                    .filter(|(ch, _)| ch.kind() == kind)
                    .map(|(ch, o)| (ch.value(), o.repeats))
                    .collect()
            };
            let (resp, perc) = (points("responsiveness"), points("perception"));
            // Coping means holding the gait for every repetition; the
            // relative measure (no fewer executions than undisturbed) says
            // more where the controller does not hold it even undisturbed.
            let held = c.repetitions;
            let (hv, hp) = (tolerance(&resp, held), tolerance(&perc, held));
            let (tv, tp) = (tolerance(&resp, base), tolerance(&perc, base));
            tol.push(vec![
                label(controller).into(),
                base.into(),
                hv.into(),
                hp.into(),
                tv.into(),
                tp.into(),
            ]);
            if controller.is_some() {
                thesis_controller.push(matches!(label(controller), "inertial" | "positional"));
                tolerated.push((label(controller).to_owned(), base, tv, tp, hv));
            }
        }
        out.tables.push(tol);
        // Figures 7.12 (inertial) and 7.13 (positional), each beside open loop.
        for (k, controller) in c.controllers.iter().enumerate().skip(1) {
            let name = label(controller);
            let figure = match name {
                "inertial" => "7.12",
                "positional" => "7.13",
                other => other,
            };
            for (part, kind, x_label) in [
                (
                    "a",
                    "responsiveness",
                    "X: rates scaled by 1 + X every slice",
                ),
                ("b", "perception", "offset of every perceived angle, rad"),
            ] {
                let series = |j: usize, style| Series {
                    label: label(&c.controllers[j]).to_owned(),
                    style,
                    points: c
                        .changes
                        .iter()
                        .zip(&outputs[j * n..(j + 1) * n])
                        .filter(|(ch, _)| ch.kind() == kind)
                        .map(|(ch, o)| (ch.value(), o.repeats as f64))
                        .collect(),
                };
                out.figures.push(Figure {
                    name: if figure == name {
                        format!("robustness-{name}-{part}")
                    } else {
                        format!("robustness-fig{}{part}", figure.replace('.', "-"))
                    },
                    title: if figure == name {
                        format!("{name} control (as Fig. 7.13{part}), {kind}")
                    } else {
                        format!("Fig. {figure}{part}: {name} control, {kind}")
                    },
                    x_label: x_label.into(),
                    y_label: "gait executions survived (count)".into(),
                    series: vec![series(k, SeriesStyle::Line), series(0, SeriesStyle::Dashed)],
                });
            }
        }
        // The metric is the thesis's controllers'.
        if let Some(min) = tolerated
            .iter()
            .zip(&thesis_controller)
            .filter(|(_, thesis)| **thesis)
            .map(|(t, _)| t.4)
            .min_by(|a: &f64, b: &f64| a.total_cmp(b))
        {
            out.metrics.push(thesis::metric(
                "robustness",
                "tolerated_velocity_error",
                min,
            ));
        }
        let parts: Vec<String> = tolerated
            .iter()
            .zip(1..)
            .map(|((name, base, tv, tp, _), k)| {
                let mine = &outputs[k * n..(k + 1) * n];
                let mean = |slower: bool| {
                    let v: Vec<f64> = c
                        .changes
                        .iter()
                        .zip(mine)
                        .filter(|(ch, _)| {
                            matches!(ch, Change::Responsiveness(x) if (*x < 0.0) == slower && *x != 0.0)
                        })
                        .map(|(_, o)| o.repeats as f64)
                        .collect();
                    v.iter().sum::<f64>() / v.len().max(1) as f64
                };
                let up_to = |t: f64, what: &str, shown: String| {
                    if t > 0.0 {
                        format!("up to a {what} of ±{shown}")
                    } else {
                        format!("not even at the smallest swept {what}")
                    }
                };
                format!(
                    "the {name} controller survived {base} executions undisturbed and kept that \
                     {} and {} (on average {:.1} executions on a slower robot, X < 0, and {:.1} \
                     on a faster one)",
                    up_to(*tv, "responsiveness error", format!("{:.0}%", 100.0 * tv)),
                    up_to(*tp, "perception offset", format!("{tp:.3} rad")),
                    mean(true),
                    mean(false)
                )
            })
            .collect();
        out.notes.push(format!(
            "Gait `{}` from its own start, at most {} executions per run. A controller copes \
             with a change of size X when, for every swept change no larger than X (both signs), \
             it still holds the gait for all {} executions; the metric is the smaller tolerated \
             responsiveness error of the thesis's two controllers, and 0 when a controller does not hold \
             the gait even undisturbed. As a relative measure, the table also gives the largest \
             change under which each controller survives no fewer executions than undisturbed: \
             {}. The thesis's controllers coped with speed errors below about 10% and with \
             perception offsets up to their tolerances, the positional one better.{}",
            gait.name,
            c.repetitions,
            c.repetitions,
            if parts.is_empty() {
                "The run has no controller".to_owned()
            } else {
                let mut s = parts.join("; ");
                if let Some(f) = s.get_mut(0..1) {
                    f.make_ascii_uppercase();
                }
                s
            },
            if tolerated.iter().any(|t| t.1 < c.repetitions) {
                " The difference: here a controller that does not hold the gait even undisturbed \
                 tolerates no change by that measure, and against its own short undisturbed run a \
                 change can lengthen as well as shorten it."
            } else {
                ""
            },
        ));
    }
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
