//! The cases of chapter 8 (a pair, training or not, where it starts, its
//! obstacles), what a crossing unit returns, where an obstacle is placed,
//! and the small readings of attempts that the tables, figures and notes
//! share.

use serde::{Deserialize, Serialize};

use model::{Model, Obstacle, ObstacleKind, Terrain, Walker};
use skills::crossing::{Trial, TrialEnd, TrialStep};
use skills::modify::Modification;

use super::params::{QualitativeParams, TransferWalk};

/// One obstacle of a case.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ObstacleSpec {
    pub kind: ObstacleKind,
    /// Fence or step height (m), slope gradient; not read for trenches.
    pub height: f64,
    pub width: f64,
    /// e.g. `fence 8 mm`.
    pub label: String,
    /// The fence height in mm for the metric (fences only).
    pub height_mm: f64,
}

/// One experiment of chapter 8: a pair, training or not, where it starts,
/// and the obstacles it tries in order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Case {
    pub name: String,
    pub pair: usize,
    pub training: bool,
    pub gap_m: f64,
    pub transfer: bool,
    pub obstacles: Vec<ObstacleSpec>,
    /// The thesis's figure it reproduces, e.g. `8.8`.
    pub figure: String,
}

/// The cases with a `qualitative/*` metric: (case, metric key).
pub const METRIC_CASES: [(&str, &str); 8] = [
    ("strong-no-training", "strong_no_training"),
    ("strong-training", "strong_training"),
    ("weak-no-training", "weak_no_training"),
    ("weak-closer-5mm", "weak_closer_5mm"),
    ("weak-further-5mm", "weak_further_5mm"),
    ("strong-further-5mm", "strong_further_5mm"),
    ("strong-transfer", "strong_transfer"),
    ("weak-transfer", "weak_transfer"),
];

/// Every case, in the order the stage runs and reports them.
pub(super) fn cases(p: &QualitativeParams) -> Vec<Case> {
    let fences: Vec<ObstacleSpec> = p
        .fence_heights_m
        .iter()
        .map(|&h| ObstacleSpec {
            kind: ObstacleKind::Wall,
            height: h,
            width: 0.0,
            label: format!("fence {} mm", fmt_mm(h)),
            height_mm: (1e6 * h).round() / 1e3,
        })
        .collect();
    let mut kinds: Vec<ObstacleSpec> = p
        .step_heights_m
        .iter()
        .map(|&h| ObstacleSpec {
            kind: ObstacleKind::Step,
            height: h,
            width: 1.0,
            label: format!(
                "step {} mm {}",
                fmt_mm(h.abs()),
                if h >= 0.0 { "up" } else { "down" }
            ),
            height_mm: f64::NAN,
        })
        .collect();
    kinds.push(ObstacleSpec {
        kind: ObstacleKind::Ditch,
        height: 0.0,
        width: p.trench_width_m,
        label: format!("trench {} mm", fmt_mm(p.trench_width_m)),
        height_mm: f64::NAN,
    });
    kinds.extend(p.slope_gradients.iter().map(|&g| ObstacleSpec {
        kind: ObstacleKind::Slope,
        height: g,
        width: 0.0,
        label: format!("slope {g}"),
        height_mm: f64::NAN,
    }));
    let case = |name: &str,
                pair,
                training,
                gap_m,
                transfer,
                obstacles: &Vec<ObstacleSpec>,
                figure: &str| Case {
        name: name.into(),
        pair,
        training,
        gap_m,
        transfer,
        obstacles: obstacles.clone(),
        figure: figure.into(),
    };
    let (g, s) = (p.gap_m, p.shift_m);
    vec![
        case("strong-no-training", 0, false, g, false, &fences, "8.8"),
        case("weak-no-training", 1, false, g, false, &fences, "8.9"),
        case("strong-training", 0, true, g, false, &fences, "8.10"),
        case("weak-training", 1, true, g, false, &fences, "8.11"),
        case("weak-closer-5mm", 1, true, g - s, false, &fences, "8.12"),
        case(
            "weak-further-5mm",
            1,
            true,
            g + s,
            false,
            &fences,
            "8.13-8.14",
        ),
        case("strong-closer-5mm", 0, true, g - s, false, &fences, ""),
        case("strong-further-5mm", 0, true, g + s, false, &fences, ""),
        case("strong-transfer", 0, true, g, true, &fences, "8.16"),
        case("weak-transfer", 1, true, g, true, &fences, "8.17"),
        case("strong-obstacles", 0, false, g, false, &kinds, ""),
        case("weak-obstacles", 1, false, g, false, &kinds, ""),
    ]
}

/// `m` metres as millimetres, to the micrometre.
pub(super) fn fmt_mm(m: f64) -> String {
    format!("{}", (1e6 * m).round() / 1e3)
}

/// One obstacle tried.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Attempt {
    pub obstacle: usize,
    pub terrain: Terrain,
    pub beyond_x: f64,
    pub trial: Trial,
    /// Repertoire size when the attempt started.
    pub repertoire: u64,
}

/// A unit's output.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CrossOutput {
    /// Transfer: the step ends of the walk toward the obstacle, and what
    /// walked each step.
    pub approach: Vec<Walker>,
    pub approach_by: Vec<TransferWalk>,
    /// Transfer with the controller: why it stopped before
    /// `transfer-steps`, when it did.
    pub controller_stop: Option<String>,
    pub attempts: Vec<Attempt>,
}

/// Places obstacle `o` `gap_m` ahead of the front foot of `start`.
pub fn place(model: &Model, start: &Walker, o: &ObstacleSpec, gap_m: f64) -> (Terrain, f64) {
    let front = start.foot[0].max(start.free_foot(model)[0]);
    let x = front + gap_m;
    let ob = Obstacle {
        kind: o.kind,
        x,
        height: o.height,
        width: o.width,
    };
    let beyond = ob.beyond_x();
    (
        Terrain {
            obstacles: vec![ob],
        },
        beyond,
    )
}

/// A path's modifications by name, in order.
pub(super) fn mods(path: &[Modification]) -> String {
    path.iter().map(|m| m.name()).collect::<Vec<_>>().join(" ")
}

/// Highest fence crossed with both legs, and with at least one, mm (0: none).
pub(super) fn highest(case: &Case, attempts: &[&Attempt]) -> (f64, f64) {
    let mut both: f64 = 0.0;
    let mut one: f64 = 0.0;
    for at in attempts {
        let h = case.obstacles[at.obstacle].height_mm;
        if !h.is_finite() {
            continue;
        }
        if at.trial.end == TrialEnd::Crossed {
            both = both.max(h);
        }
        if at.trial.most_feet_across >= 1 {
            one = one.max(h);
        }
    }
    (both, one)
}

/// What a step executed: `gait k` (the repertoire's k-th, from 1) or its
/// modifications in order.
pub(super) fn step_used(s: &TrialStep) -> String {
    if s.candidate.path.is_empty() {
        format!("gait {}", s.candidate.origin + 1)
    } else {
        mods(&s.candidate.path)
    }
}
