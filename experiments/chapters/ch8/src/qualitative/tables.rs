//! The experiment's tables: the climbs (`qualitative-lift`), the pairs'
//! gaits and codes (`qualitative-gaits`, `qualitative-codes`), and the
//! crossings (`qualitative`, `-steps`, `-depths`, `-summary`, `-usage`,
//! `-transfer`).

use model::Model;
use skills::codes::triplets;
use skills::crossing::{DepthStat, Execution, TrialEnd};
use skills::lift::{Base, Climb, Lifted, Pair};
use skills::modify::Modification;
use stage::Table;

use super::cases::{Attempt, Case, FenceReach, ObstacleSpec, mods};
use super::params::STRENGTHS;

/// The peak clearance at each depth of each climb.
pub(super) fn lift_table(bases: &[Base], climbs: &[Climb]) -> Table {
    let mut t = Table::new(
        "qualitative-lift",
        &["base", "depth", "peak_clearance_mm", "pool"],
    );
    for (b, cl) in bases.iter().zip(climbs) {
        for (d, p) in cl.path_peaks_m.iter().enumerate() {
            t.push(vec![
                b.name.as_str().into(),
                d.into(),
                (1000.0 * p).into(),
                cl.pool.len().into(),
            ]);
        }
    }
    t
}

/// The pairs' gaits, one row per leg (rows from [`gait_rows`]).
pub(super) fn gaits_table() -> Table {
    Table::new(
        "qualitative-gaits",
        &[
            "pair",
            "leg",
            "gait",
            "slices",
            "peak_clearance_mm",
            "lowest_clearance_mm",
            "step_mm",
            "depth",
            "base",
            "modifications",
        ],
    )
}

/// Pair `k`'s rows: its first and its second gait, where found.
pub(super) fn gait_rows(
    t: &mut Table,
    k: usize,
    bases: &[Base],
    first: Option<&Lifted>,
    second: Option<&Lifted>,
) {
    let n = bases.len();
    for (leg, l) in [("first", first), ("second", second)] {
        let Some(l) = l else { continue };
        let base = if l.base == n {
            "the first gait".to_string()
        } else {
            bases[l.base].name.clone()
        };
        t.push(vec![
            STRENGTHS[k].into(),
            leg.into(),
            triplets(&l.codes).into(),
            l.codes.len().into(),
            (1000.0 * l.peak_m).into(),
            (1000.0 * l.low_m).into(),
            (1000.0 * l.step_m).into(),
            l.path.len().into(),
            base.into(),
            l.path
                .iter()
                .map(|m| m.name())
                .collect::<Vec<_>>()
                .join(" ")
                .into(),
        ]);
    }
}

/// Every code 0-9 and its torque on each motor, N m, as each pair's
/// gaits translate them (8.1.2).
pub(super) fn code_table(pairs: &[Option<Pair>]) -> Table {
    let mut t = Table::new(
        "qualitative-codes",
        &["pair", "code", "u1_nm", "u2_nm", "u3_nm"],
    );
    for p in pairs.iter().flatten() {
        for code in 0..=skills::codes::MAX_CODE {
            let u = p.table.command([code; 3]).u;
            t.push(vec![
                p.strength.as_str().into(),
                u64::from(code).into(),
                u[0].into(),
                u[1].into(),
                u[2].into(),
            ]);
        }
    }
    t
}

/// The transfer walks' step ends, per transfer case and obstacle, the
/// feet measured from the obstacle's near edge (which stood from the walk's
/// start).
pub(super) fn transfer_table(model: &Model, cases: &[Case], by_case: &[Vec<&Attempt>]) -> Table {
    let mut transfer_t = Table::new(
        "qualitative-transfer",
        &[
            "case",
            "obstacle",
            "step",
            "walked_with",
            "support_foot_x_mm",
            "free_foot_x_mm",
            "free_foot_height_mm",
            "stop",
        ],
    );
    for (case, atts) in cases.iter().zip(by_case) {
        if !case.transfer {
            continue;
        }
        for at in atts {
            let ap = &at.approach;
            let near = at.terrain.obstacles.first().map_or(0.0, |o| o.x);
            for (k, (w, by)) in ap.ends.iter().zip(&ap.by).enumerate() {
                let f = w.free_foot(model);
                transfer_t.push(vec![
                    case.name.as_str().into(),
                    case.obstacles[at.obstacle].label.as_str().into(),
                    (k + 1).into(),
                    by.name().into(),
                    (1000.0 * (w.foot[0] - near)).into(),
                    (1000.0 * (f[0] - near)).into(),
                    (1000.0 * f[2]).into(),
                    if k + 1 == ap.ends.len() {
                        ap.stop.clone().unwrap_or_default()
                    } else {
                        String::new()
                    }
                    .into(),
                ]);
            }
        }
    }
    transfer_t
}

/// The tables the crossing gather fills case by case.
#[derive(Debug)]
pub(super) struct CaseTables {
    /// `qualitative`: one row per attempt.
    pub trials: Table,
    /// `qualitative-steps`: one row per executed step.
    pub steps: Table,
    /// `qualitative-depths`: one row per depth of each search.
    pub depths: Table,
    /// `qualitative-summary`: one row per case.
    pub summary: Table,
}

impl CaseTables {
    pub(super) fn new() -> CaseTables {
        let trials = Table::new(
            "qualitative",
            &[
                "case",
                "pair",
                "training",
                "gap_mm",
                "transfer",
                "obstacle",
                "height_mm",
                "most_feet_across",
                "crossed",
                "end",
                "steps",
                "nodes",
                "repertoire",
            ],
        );
        let steps_t = Table::new(
            "qualitative-steps",
            &[
                "case",
                "obstacle",
                "step",
                "gait",
                "origin",
                "modifications",
                "depth",
                "displacement_mm",
                "peak_clearance_mm",
                "lowest_clearance_mm",
                "feet_across",
                "nodes",
            ],
        );
        let depths_t = Table::new(
            "qualitative-depths",
            &[
                "case",
                "obstacle",
                "search",
                "depth",
                "nodes",
                "executable",
                "best_displacement_mm",
                "peak_clearance_mm",
                "hit_obstacle",
                "fell",
                "sank",
                "no_exchange",
            ],
        );
        let summary = Table::new(
            "qualitative-summary",
            &[
                "case",
                "crossed_up_to_mm",
                "highest_both_legs_mm",
                "highest_one_leg_mm",
                "crossings",
                "attempts",
                "nodes",
                "thesis_mm",
            ],
        );
        CaseTables {
            trials,
            steps: steps_t,
            depths: depths_t,
            summary,
        }
    }

    /// The rows of one attempt at obstacle `o` of `case`, which evaluated
    /// `nodes` gaits: its trial, its steps and its searches' depths.
    pub(super) fn attempt(&mut self, case: &Case, o: &ObstacleSpec, at: &Attempt, nodes: u64) {
        let tr = &at.trial;
        self.trials.push(vec![
            case.name.as_str().into(),
            STRENGTHS[case.pair].into(),
            u64::from(case.training).into(),
            (1000.0 * case.gap_m).into(),
            u64::from(case.transfer).into(),
            o.label.as_str().into(),
            o.height_mm.into(),
            u64::from(tr.most_feet_across).into(),
            u64::from(tr.end == TrialEnd::Crossed).into(),
            tr.end.name().into(),
            tr.steps.len().into(),
            nodes.into(),
            at.repertoire.into(),
        ]);
        for (k, s) in tr.steps.iter().enumerate() {
            let e: &Execution = &s.execution;
            self.steps.push(vec![
                case.name.as_str().into(),
                o.label.as_str().into(),
                (k + 1).into(),
                triplets(&s.candidate.codes).into(),
                s.candidate.origin.into(),
                mods(&s.candidate.path).into(),
                s.candidate.path.len().into(),
                (1000.0 * e.value).into(),
                (1000.0 * e.peak_m).into(),
                (1000.0 * e.low_m).into(),
                u64::from(s.feet_across).into(),
                s.depths
                    .iter()
                    .map(|d| u64::from(d.nodes))
                    .sum::<u64>()
                    .into(),
            ]);
            depth_rows(
                &mut self.depths,
                case,
                o,
                format!("step {}", k + 1),
                &s.depths,
            );
        }
        if let Some(ds) = &tr.failed_search {
            depth_rows(&mut self.depths, case, o, "failed".into(), ds);
        }
    }

    /// `case`'s summary row.
    pub(super) fn summary(
        &mut self,
        case: &Case,
        atts: &[&Attempt],
        reach: FenceReach,
        case_nodes: u64,
        thesis: Option<stage::thesis::ThesisValue>,
    ) {
        let crossings = atts
            .iter()
            .filter(|a| a.trial.end == TrialEnd::Crossed)
            .count();
        self.summary.push(vec![
            case.name.as_str().into(),
            reach.up_to.into(),
            reach.both.into(),
            reach.one.into(),
            crossings.into(),
            atts.len().into(),
            case_nodes.into(),
            thesis.map_or(String::new(), |t| t.to_string()).into(),
        ]);
    }
}

/// The rows of one search's depths, `search` naming it.
fn depth_rows(t: &mut Table, case: &Case, o: &ObstacleSpec, search: String, ds: &[DepthStat]) {
    for d in ds {
        t.push(vec![
            case.name.as_str().into(),
            o.label.as_str().into(),
            search.as_str().into(),
            u64::from(d.depth).into(),
            u64::from(d.nodes).into(),
            u64::from(d.executable).into(),
            (1000.0 * d.best_value_m).into(),
            (1000.0 * d.peak_m).into(),
            u64::from(d.failures[0]).into(),
            u64::from(d.failures[1]).into(),
            u64::from(d.failures[2]).into(),
            u64::from(d.failures[3]).into(),
        ]);
    }
}

/// How often each modification was executed, in all and in crossings.
pub(super) fn usage_table(use_all: &[u64; 14], use_crossed: &[u64; 14]) -> Table {
    let mut usage_t = Table::new(
        "qualitative-usage",
        &["modification", "uses", "uses_in_crossings"],
    );
    for (i, m) in Modification::ALL.iter().enumerate() {
        usage_t.push(vec![
            m.name().into(),
            use_all[i].into(),
            use_crossed[i].into(),
        ]);
    }
    usage_t
}
