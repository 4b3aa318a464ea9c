//! Figures 6.9-6.12: turning by searching toward another gait's start.
//!
//! The biped walks one way with the search that found gait A (from a start
//! position, as in step-search), then searches toward the start posture of
//! gait B, which walks the other way, until it is within a tolerance of it,
//! and then walks on with the search that found B.
//!
//! Its files: this one holds the parameters ([`TurningParams`]), what the
//! experiment reads of the manifest ([`Inputs`]), the units ([`TurnUnit`]),
//! the stage [`Walks`] and [`EXPERIMENT`]; `phases` is one turning walk
//! ([`turn`], [`TurnRecord`], [`turned`]); `tables`, `figures` and `notes`
//! are what the gather writes.

mod figures;
mod notes;
mod phases;
mod tables;

pub use phases::{Phase, Turn, TurnRecord, TurnStep, turn, turned};

use serde::{Deserialize, Serialize};

use model::base::rng::UnitRng;
use model::{BipedState, Model, Terrain, Walker};
use skills::gaits::{Gait, named_gaits};
use skills::search::weights_for;
use skills::search::{SearchParams, Searcher};
use stage::{Artifacts, Experiment, StageKey, StageOutput, TypedStage, erase};

/// What `turning` reads of the manifest (the catalogue builds it).
#[derive(Debug, Clone, PartialEq)]
pub struct Inputs {
    pub model: model::ModelParams,
    pub searches: std::collections::BTreeMap<String, skills::search::SearchParams>,
    pub turning: TurningParams,
}

model::params! {
    pub struct TurningParams {
        /// Turns as `[from, to]` gait names.
        turns: Vec<[String; 2]> = default_turns();
        /// Start cells per turn besides the from-gait's own cell (cells whose
        /// walk with the from-gait's search lasted `walk-steps` in step-search,
        /// spread over the cell numbers).
        extra_starts: u64 = 2, count(0, 1000);
        /// Steps walked before turning.
        walk_steps: u64 = 10, count(1, 10_000);
        /// Search toward the to-gait's start for at most this many steps.
        approach_steps: u64 = 10, count(0, 10_000);
        /// The turn is reached within this distance of the to-gait's start
        /// (inner state space).
        tolerance: f64 = 0.05, real(0.0, 100.0);
        /// Steps walked after turning.
        after_steps: u64 = 10, count(1, 10_000);
        /// The search toward the to-gait's start posture (a name in
        /// `[searches]`; its goal is replaced).
        search: String = "gaitfarm".into();
    }
    check(p, c, searches: &std::collections::BTreeMap<String, SearchParams>) {
        c.count("turns", p.turns.len() as u64, 0, 100);
        c.custom(
            "search",
            searches.contains_key(&p.search),
            &format!("no search `{}` in [searches]", p.search),
        );
    }
}

/// The four turns of figures 6.9-6.12.
fn default_turns() -> Vec<[String; 2]> {
    let turn = |a: &str, b: &str| [a.to_owned(), b.to_owned()];
    vec![
        turn("regular-forward", "regular-backward"),
        turn("regular-backward", "regular-forward"),
        turn("fast-forward", "fast-backward"),
        turn("fast-backward", "fast-forward"),
    ]
}

/// One turning walk to compute.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TurnUnit {
    /// Indices into the context's gaits.
    pub from: usize,
    pub to: usize,
    pub cell: u64,
    /// The cell's start posture (at rest).
    pub posture: [f64; 5],
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Context {
    params: TurningParams,
    model: model::ModelParams,
    survival: [f64; 7],
    /// The searches by name that the turns use.
    searches: std::collections::BTreeMap<String, SearchParams>,
    gaits: Vec<Gait>,
    /// The start posture of each gait's cell (the goal of its search).
    cell_postures: Vec<Option<[f64; 5]>>,
    units: Vec<TurnUnit>,
    notes: Vec<String>,
}

#[derive(Debug)]
pub struct Walks;

impl TypedStage for Walks {
    type Inputs = Inputs;
    type Context = Context;
    type Output = TurnRecord;
    const KEY: StageKey = StageKey {
        experiment: "turning",
        stage: "walks",
    };

    fn prepare(m: &Inputs, a: &Artifacts) -> Context {
        let p = m.turning.clone();
        let mut names: Vec<String> = Vec::new();
        for n in p.turns.iter().flatten() {
            if !names.contains(n) {
                names.push(n.clone());
            }
        }
        let (gaits, missing) = named_gaits(a.gaits.as_ref(), &names);
        let mut notes = Vec::new();
        if !missing.is_empty() {
            notes.push(format!(
                "The gait library has no {}: turns involving them are skipped.",
                missing
                    .iter()
                    .map(|m| format!("`{m}`"))
                    .collect::<Vec<_>>()
                    .join(", ")
            ));
        }
        let posture = |cell: u64| {
            a.start_positions.as_ref().and_then(|s| {
                s.cells
                    .iter()
                    .find(|c| c.cell == cell)
                    .and_then(|c| c.posture)
            })
        };
        let index = |n: &str| gaits.iter().position(|g| g.name == n);
        let mut units = Vec::new();
        let mut searches = std::collections::BTreeMap::new();
        searches.insert(p.search.clone(), m.searches[&p.search].clone());
        for [from, to] in &p.turns {
            let (Some(fi), Some(ti)) = (index(from), index(to)) else {
                continue;
            };
            let g = &gaits[fi];
            for s in [&g.search, &gaits[ti].search] {
                if let Some(sp) = m.searches.get(s) {
                    searches.insert(s.clone(), sp.clone());
                }
            }
            if !searches.contains_key(&g.search) || !searches.contains_key(&gaits[ti].search) {
                notes.push(format!(
                    "`{from}` -> `{to}`: the manifest has no search `{}` or `{}`; skipped.",
                    g.search, gaits[ti].search
                ));
                continue;
            }
            let mut cells = vec![g.cell];
            cells.extend(extra_cells(a, g, p.walk_steps, p.extra_starts));
            for cell in cells {
                if let Some(q) = posture(cell) {
                    units.push(TurnUnit {
                        from: fi,
                        to: ti,
                        cell,
                        posture: q,
                    });
                }
            }
        }
        Context {
            params: p,
            model: m.model,
            survival: a.weights.as_ref().map_or([1.0; 7], |w| w.inner7()),
            searches,
            cell_postures: gaits.iter().map(|g| posture(g.cell)).collect(),
            gaits,
            units,
            notes,
        }
    }
    fn units(c: &Context) -> u64 {
        c.units.len() as u64
    }
    fn run_unit(c: &Context, unit: u64, _: &mut UnitRng) -> TurnRecord {
        let u = &c.units[unit as usize];
        let model = Model::new(c.model);
        let terrain = Terrain::flat();
        let (from, to) = (&c.gaits[u.from], &c.gaits[u.to]);
        let start = Walker::at_origin(BipedState::at_rest(u.posture));
        let search = |name: &str| &c.searches[name];
        let (ws, as_, ts) = (
            search(&from.search),
            search(&c.params.search),
            search(&to.search),
        );
        let walk = Searcher::new(
            &model,
            &terrain,
            ws,
            weights_for(&ws.weights, c.survival),
            &start,
        );
        let approach =
            to.searcher_toward_start(&model, &terrain, as_, weights_for(&as_.weights, c.survival));
        // The to-gait's search as it walked when it found the gait: its
        // goal built from the gait's start cell.
        let to_start = c.cell_postures[u.to]
            .map_or(to.walker(), |q| Walker::at_origin(BipedState::at_rest(q)));
        let after = Searcher::new(
            &model,
            &terrain,
            ts,
            weights_for(&ts.weights, c.survival),
            &to_start,
        );
        let t = Turn {
            walk: &walk,
            approach: &approach,
            after: &after,
            to,
        };
        turn(&model, &terrain, &t, start, &c.params)
    }
    fn gather(c: &Context, walks: Vec<TurnRecord>, _: &mut Artifacts, out: &mut StageOutput) {
        out.notes.extend(c.notes.iter().cloned());
        let p = &c.params;
        let summary = tables::summary_table(p, &c.gaits, &c.units, &walks);
        let steps = tables::steps_table(&c.gaits, &c.units, &walks);
        let turned_count = c
            .units
            .iter()
            .zip(&walks)
            .filter(|(u, r)| turned(r, &c.gaits[u.from], &c.gaits[u.to], p))
            .count();
        if c.units.is_empty() {
            out.notes.push(notes::NO_TURNS.into());
        } else {
            out.notes
                .push(notes::turned(turned_count, c.units.len(), p));
        }
        out.tables.push(summary);
        out.tables.push(steps);
        out.figures
            .extend(figures::footsteps(p, &c.gaits, &c.units, &walks));
    }
}

/// Up to `n` start cells besides `g`'s own whose walk with `g`'s search
/// lasted `steps` steps and went `g`'s way, spread evenly over the
/// qualifying cells.
fn extra_cells(a: &Artifacts, g: &Gait, steps: u64, n: u64) -> Vec<u64> {
    let Some(lib) = a.walks.as_ref() else {
        return Vec::new();
    };
    let ok: Vec<u64> = lib
        .of(&g.search)
        .filter(|w| {
            w.cell != g.cell
                && w.steps >= steps
                && w.forward(steps as usize) * g.direction.sign() > 0.0
        })
        .map(|w| w.cell)
        .collect();
    let n = (n as usize).min(ok.len());
    (0..n)
        .map(|i| ok[(2 * i + 1) * ok.len() / (2 * n)])
        .collect()
}

pub const EXPERIMENT: Experiment = Experiment {
    name: "turning",
    section: "6.3 (figures 6.9-6.12)",
    requires: &["linearise"],
    stages: &[erase::<Walks>()],
    method: "A turn from gait A to gait B (walking the other way) starts at a start position at \
             rest, support foot at the world origin: A's own start cell, then a few cells whose \
             walk with A's search lasted as long in step-search and went A's way. It walks `walk-steps` steps with \
             the search that found A (its goal built from the start, as in step-search, so the first \
             steps are step-search's walk, as the thesis's figure 6.9 repeats figure 6.2), then \
             searches toward B's start posture (gaitfarm's beam search, goal replaced by the \
             posture) until the inner-state distance to it is below `tolerance`, at most \
             `approach-steps` steps, then walks `after-steps` steps with the search that found B \
             (its goal built from B's start cell). Footsteps are the support foot's world x after \
             each exchange; positions are never re-based. A walk turned when nothing failed, the \
             target was reached and the net displacements before and after have A's and B's \
             directions. Departures: the thesis shows one turn as stick figures; this walks several \
             and plots footsteps; its searches are gaitfarm's, not the thesis's greedy search.",
};

#[cfg(test)]
pub mod tests {
    use super::*;
    use model::ModelParams;
    use skills::gaits::Direction;
    use skills::search::default_searches;
    use skills::starts::{StartPositionsParams, find_posture};

    fn rest(cell: u64) -> Walker {
        let model = Model::new(ModelParams::default());
        let p = StartPositionsParams::default();
        let (q, _) = find_posture(&model, &p.cell(cell), p.grid);
        Walker::at_origin(BipedState::at_rest(q.expect("feasible cell")))
    }

    fn params() -> TurningParams {
        TurningParams {
            walk_steps: 6,
            approach_steps: 8,
            after_steps: 6,
            tolerance: 0.03,
            ..TurningParams::default()
        }
    }

    /// Figures 6.9-6.12: a turn from walking forward (gaitfarm from cell
    /// 189) to a backward gait cut from gaitfarm-backward's walk from cell
    /// 175. The footsteps are world positions that continue from phase to
    /// phase, the phases come in order, the walk phase is step-search's
    /// walk, and reaching the target is judged by the recorded distance.
    #[test]
    fn a_turn_walks_its_phases_in_order_in_the_world_frame() {
        let model = Model::new(ModelParams::default());
        let terrain = Terrain::flat();
        let searches = default_searches();
        let (fw, bw) = (&searches["gaitfarm"], &searches["gaitfarm-backward"]);
        let back = backward_gait(bw, 175, 6);
        let start = rest(189);
        let walk = Searcher::new(&model, &terrain, fw, [1.0; 7], &start);
        let approach = back.searcher_toward_start(&model, &terrain, fw, [1.0; 7]);
        let after = Searcher::new(&model, &terrain, bw, [1.0; 7], &rest(175));
        let p = params();
        let t = Turn {
            walk: &walk,
            approach: &approach,
            after: &after,
            to: &back,
        };
        let r = turn(&model, &terrain, &t, start, &p);
        let phases: Vec<Phase> = r.steps.iter().map(|s| s.phase).collect();
        let mut sorted = phases.clone();
        sorted.sort_by_key(|p| *p as u8);
        assert_eq!(phases, sorted, "phases in order");
        assert_eq!(r.count(Phase::Walk) as u64, p.walk_steps, "{r:?}");
        // The walk phase is step-search's walk from the same cell.
        let plain = skills::search::walk(&walk, start, p.walk_steps);
        for (s, w) in r.steps.iter().zip(&plain.steps) {
            assert_eq!(s.foot, [w.end.foot[0], w.end.foot[1]]);
        }
        // World frame: consecutive support feet are one step apart, never
        // re-based to the origin (a step is well under 10 cm).
        for pair in r.steps.windows(2) {
            let dx = pair[1].foot[0] - pair[0].foot[0];
            assert!(dx.abs() < 0.1, "{pair:?}");
        }
        let walked = r.displacement(Phase::Walk, 0.0);
        assert!(walked > 0.0, "gaitfarm walks forward: {walked}");
        // This start turns: it walks forward, searches its way to the
        // backward gait's start (stopping at the first step end within the
        // tolerance) and walks backward from there.
        let k = r.reached_after.expect("the approach reaches the target");
        let approach: Vec<f64> = r
            .steps
            .iter()
            .filter(|s| s.phase == Phase::Approach)
            .map(|s| s.distance)
            .collect();
        assert!(k > 0 && approach.len() as u64 == k, "{r:?}");
        assert!(approach[approach.len() - 1] < p.tolerance);
        assert!(
            approach[..approach.len() - 1]
                .iter()
                .all(|d| *d >= p.tolerance)
        );
        assert!(r.steps[r.count(Phase::Walk) - 1].distance >= p.tolerance);
        assert!(turned(&r, &fake(Direction::Forward), &back, &p), "{r:?}");
    }

    #[test]
    fn displacement_is_measured_from_the_last_footstep_before_the_phase() {
        let s = |phase, x| TurnStep {
            phase,
            foot: [x, 0.0],
            distance: 0.0,
        };
        let r = TurnRecord {
            steps: vec![
                s(Phase::Walk, 0.01),
                s(Phase::Walk, 0.03),
                s(Phase::Approach, 0.035),
                s(Phase::After, 0.02),
                s(Phase::After, 0.0),
            ],
            reached_after: Some(1),
            failure: None,
        };
        assert!((r.displacement(Phase::Walk, 0.0) - 0.03).abs() < 1e-12);
        assert!((r.displacement(Phase::Approach, 0.0) - 0.005).abs() < 1e-12);
        assert!((r.displacement(Phase::After, 0.0) + 0.035).abs() < 1e-12);
        let p = TurningParams {
            walk_steps: 2,
            after_steps: 2,
            ..TurningParams::default()
        };
        let (f, b) = (fake(Direction::Forward), fake(Direction::Backward));
        assert!(turned(&r, &f, &b, &p));
        assert!(!turned(&r, &f, &f, &p), "the walk after went backward");
        let failed = TurnRecord {
            failure: Some((Phase::After, "fell".into())),
            ..r.clone()
        };
        assert!(!turned(&failed, &f, &b, &p));
        let unreached = TurnRecord {
            reached_after: None,
            ..r
        };
        assert!(!turned(&unreached, &f, &b, &p));
    }

    fn fake(direction: Direction) -> Gait {
        Gait {
            direction,
            ..skills::gaits::testing::gait_from_walk(189, 3)
        }
    }

    /// A backward gait: step `k` of `search`'s walk from `cell`.
    pub fn backward_gait(search: &SearchParams, cell: u64, k: usize) -> Gait {
        skills::gaits::testing::gait_cut("gaitfarm-backward", search, Direction::Backward, cell, k)
    }
}
