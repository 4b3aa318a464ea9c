//! 6.3: gaits — a start posture plus the motor commands of one step — and
//! the gait library later chapters load.
//!
//! A gait is executed from its start posture (both feet on the ground, the
//! support foot's frame): a support exchange, then its commands one slice
//! each. Repeating it means executing it again from where the last
//! execution ended; it repeats well when it is *linear*, when the end of a
//! step is close to its start (6.3.1).

use serde::{Deserialize, Serialize};

use crate::search::{SearchParams, Searcher};
use model::{BipedState, Command, Failure, Model, Terrain, Walker};

/// Which way a gait walks along x.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Direction {
    Forward,
    Backward,
}

impl Direction {
    pub fn of(dx: f64) -> Direction {
        if dx >= 0.0 {
            Direction::Forward
        } else {
            Direction::Backward
        }
    }
    /// +1 forward, -1 backward.
    pub fn sign(self) -> f64 {
        match self {
            Direction::Forward => 1.0,
            Direction::Backward => -1.0,
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            Direction::Forward => "forward",
            Direction::Backward => "backward",
        }
    }
}

/// A start posture and the commands of one step (6.3.1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub struct Gait {
    /// `most-regular`, `regular-forward`, `fast-forward`, ... or
    /// `candidate-<cell>-<step>` for the linearisation statistics.
    pub name: String,
    pub direction: Direction,
    /// How it was selected, in words.
    pub selection: String,
    /// The search whose walk it was taken from, the walk's start cell and
    /// the step's index in that walk.
    pub search: String,
    pub cell: u64,
    pub step: u64,
    /// The posture (and rates) before the step's exchange, in the support
    /// leg's frame.
    pub start: BipedState,
    /// Torques u1, u2, u3 (N m), one per 0.04 s slice: the commands executed
    /// (linearised, once `linearise` ran).
    pub commands: Vec<[f64; 3]>,
    /// The commands as the search recorded them.
    pub recorded: Vec<[f64; 3]>,
    /// Whether `commands` went through linearisation.
    pub linearised: bool,
    /// Forward displacement of one execution from the start, m.
    pub step_length_m: f64,
    /// Executions in a row before failure: of the recorded commands and of
    /// `commands` (capped at the stage's maximum).
    pub recorded_repeats: u64,
    pub repeats: u64,
}

impl Gait {
    /// The gait's start walker, support foot at the origin.
    pub fn walker(&self) -> Walker {
        Walker::at_origin(self.start)
    }
    /// A search toward the gait's start posture (`params` with its goal
    /// replaced by that posture): interleaving (6.3.2), turning, switching,
    /// and reaching the gait before control (chapter 7).
    pub fn searcher_toward_start<'a>(
        &self,
        model: &'a Model,
        terrain: &'a Terrain,
        params: &'a SearchParams,
        weights: [f64; 7],
    ) -> Searcher<'a> {
        Searcher::toward(model, terrain, params, weights, &self.walker())
    }
    pub fn commands(&self) -> Vec<Command> {
        self.commands.iter().map(|&u| Command { u }).collect()
    }
    /// One execution, s.
    pub fn duration_s(&self, model: &Model) -> f64 {
        self.commands.len() as f64 * model.params().dt_s
    }
    /// The trajectory of its first execution from its start: the state right
    /// after the exchange, then after each slice (7.1's S_1 .. S_n).
    pub fn reference(&self, model: &Model) -> Vec<Walker> {
        let mut w = self.walker().exchange(model);
        let mut out = vec![w];
        for u in self.commands() {
            w = Walker {
                state: model.step(&w.state, u),
                ..w
            };
            out.push(w);
        }
        out
    }
}

/// The named gaits of a run: the artifact chapter 7 loads, written to the
/// run directory as `gaits.toml`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub struct GaitLibrary {
    /// The file format's version.
    pub format: u32,
    /// The time slice each command is held, s (the model's `dt-s`).
    pub slice_s: f64,
    #[serde(default, rename = "gait")]
    pub gaits: Vec<Gait>,
}

/// The version of `gaits.toml` this build writes and reads.
pub const LIBRARY_FORMAT: u32 = 1;

/// The library's file in a run directory.
pub const LIBRARY_FILE: &str = "gaits.toml";

/// The names of 6.3's gaits (gait discovery gives them), in the order the
/// library lists them; the default gaits of the stages that use them all.
pub const GAIT_NAMES: [&str; 5] = [
    "most-regular",
    "regular-forward",
    "fast-forward",
    "regular-backward",
    "fast-backward",
];

/// The gaits of `library` named in `names`, in that order, and the names it
/// lacks (all of them when there is no library).
pub fn named_gaits(library: Option<&GaitLibrary>, names: &[String]) -> (Vec<Gait>, Vec<String>) {
    let mut found = Vec::new();
    let mut missing = Vec::new();
    for n in names {
        match library.and_then(|l| l.get(n)) {
            Some(g) => found.push(g.clone()),
            None => missing.push(n.clone()),
        }
    }
    (found, missing)
}

impl GaitLibrary {
    pub fn new(slice_s: f64, gaits: Vec<Gait>) -> Self {
        GaitLibrary {
            format: LIBRARY_FORMAT,
            slice_s,
            gaits,
        }
    }
    pub fn get(&self, name: &str) -> Option<&Gait> {
        self.gaits.iter().find(|g| g.name == name)
    }
    /// The library as `gaits.toml` (floats in their shortest round-trip form).
    pub fn to_toml(&self) -> String {
        let body = toml::to_string(self).expect("a gait library is plain data");
        format!(
            "# gaitfarm's gait library (thesis 6.3): each gait is a start posture (angles in rad,\n\
             # rates in rad/s, support leg's frame, before the exchange) and one torque triple\n\
             # (u1, u2, u3 in N m) per 0.04 s slice. Read by chapter 7; list it with\n\
             # `gaitfarm gaits show DIR`.\n{body}"
        )
    }
    /// Parses `gaits.toml`.
    pub fn from_toml(text: &str) -> Result<Self, LibraryError> {
        let lib: GaitLibrary = toml::from_str(text).map_err(|e| LibraryError {
            span: e.span(),
            message: e.message().to_owned(),
        })?;
        if lib.format != LIBRARY_FORMAT {
            return Err(LibraryError {
                // The `format` key at the start of a line, not in a comment.
                span: text
                    .match_indices("format")
                    .map(|(i, _)| i)
                    .find(|&i| i == 0 || text[..i].ends_with('\n'))
                    .map(|i| i..i + 6),
                message: format!(
                    "format {} is not the format {LIBRARY_FORMAT} this build reads",
                    lib.format
                ),
            });
        }
        Ok(lib)
    }
}

/// Why `gaits.toml` did not load: where (a byte range of the text) and what.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LibraryError {
    pub span: Option<std::ops::Range<usize>>,
    pub message: String,
}

impl std::fmt::Display for LibraryError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

/// Why a gait execution stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum GaitFailure {
    /// The free foot was above the exchange window when the step ended: not
    /// a proper step (6.3.1: at its end both feet touch the ground).
    FootUp,
    /// The free foot was over a ditch when the step ended.
    NoGround,
    /// The posture it was started from cannot exchange its support (a step
    /// end of something else that was not a proper one).
    NotReady,
    /// The posture right after the exchange had failed.
    AfterExchange(Failure),
    /// The biped failed during the step.
    During(Failure),
}

impl GaitFailure {
    pub fn name(self) -> String {
        match self {
            GaitFailure::FootUp => "foot-up-at-step-end".into(),
            GaitFailure::NoGround => "no-ground-at-step-end".into(),
            GaitFailure::NotReady => "start-not-on-the-ground".into(),
            GaitFailure::AfterExchange(f) => format!("after-exchange:{}", f.name()),
            GaitFailure::During(f) => f.name().into(),
        }
    }
}

/// Whether `end` is a proper step end: the free foot on solid ground within
/// the exchange window.
pub fn check_end(model: &Model, terrain: &Terrain, end: &Walker) -> Result<(), GaitFailure> {
    match end.can_exchange(model, terrain) {
        Ok(()) => Ok(()),
        Err(model::walker::NoExchange::FootUp) => Err(GaitFailure::FootUp),
        Err(model::walker::NoExchange::NoGround) => Err(GaitFailure::NoGround),
    }
}

/// The support exchange that starts a step, checked.
pub fn start_step(
    model: &Model,
    terrain: &Terrain,
    before: &Walker,
) -> Result<Walker, GaitFailure> {
    if before.can_exchange(model, terrain).is_err() {
        return Err(GaitFailure::NotReady);
    }
    let w = before.exchange(model);
    match w.posture_failure(model, terrain) {
        Some(f) => Err(GaitFailure::AfterExchange(f)),
        None => Ok(w),
    }
}

/// One execution of `commands` from `before` (a posture before its
/// exchange): the walker at the step's end. It counts only as a proper
/// step, ending with both feet on the ground.
pub fn execute(
    model: &Model,
    terrain: &Terrain,
    before: &Walker,
    commands: &[Command],
) -> Result<Walker, GaitFailure> {
    let mut w = start_step(model, terrain, before)?;
    for &u in commands {
        w = w.advance(model, terrain, u).map_err(GaitFailure::During)?;
    }
    check_end(model, terrain, &w)?;
    Ok(w)
}

/// Executions of a gait in a row.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Repeats {
    /// Completed executions.
    pub repeats: u64,
    /// `None` when `max` executions completed.
    pub failure: Option<GaitFailure>,
    /// The walker after each completed execution.
    pub ends: Vec<Walker>,
}

/// Executes `commands` up to `max` times in a row from `start`.
pub fn repeat(
    model: &Model,
    terrain: &Terrain,
    start: Walker,
    commands: &[Command],
    max: u64,
) -> Repeats {
    let mut w = start;
    let mut ends = Vec::new();
    for _ in 0..max {
        match execute(model, terrain, &w, commands) {
            Ok(n) => {
                w = n;
                ends.push(n);
            }
            Err(f) => {
                return Repeats {
                    repeats: ends.len() as u64,
                    failure: Some(f),
                    ends,
                };
            }
        }
    }
    Repeats {
        repeats: ends.len() as u64,
        failure: None,
        ends,
    }
}

/// Names of the inner state space's dimensions, in [`inner`]'s order
/// (column-friendly).
pub const INNER_NAMES: [&str; 7] = [
    "theta",
    "psi",
    "phi",
    "eta",
    "zeta",
    "foot_height",
    "hip_height",
];

/// A walker's point in the 7-D inner state space: the five angles, then foot
/// and hip height divided by the leg length (as the search's evaluation).
pub fn inner(model: &Model, terrain: &Terrain, w: &Walker) -> [f64; 7] {
    let l = model.params().leg_length_m;
    let q = w.state.q;
    [
        q[0],
        q[1],
        q[2],
        q[3],
        q[4],
        w.clearance(model, terrain) / l,
        w.hip_height(model) / l,
    ]
}

/// Euclidean distance in the inner state space (6.3.1, 6.3.2).
pub fn distance(a: &[f64; 7], b: &[f64; 7]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y) * (x - y))
        .sum::<f64>()
        .sqrt()
}

/// The result state of one execution without failure checks, as 6.3.1's
/// search scores a command sequence: the walker after the exchange and the
/// commands.
pub fn result_state(model: &Model, before: &Walker, commands: &[Command]) -> Walker {
    let mut w = before.exchange(model);
    for &u in commands {
        w = Walker {
            state: model.step(&w.state, u),
            ..w
        };
    }
    w
}

/// The outcome of linearising a gait.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Linearised {
    pub commands: Vec<[f64; 3]>,
    /// Start-to-result distance before and after.
    pub distance_before: f64,
    pub distance_after: f64,
    /// Hill-climbing rounds over the three motors (the last found nothing).
    pub rounds: u64,
    /// Command sequences tried.
    pub tried: u64,
}

/// 6.3.1: for each motor in turn, try all 3^n changes (+Δ, 0, -Δ in each of
/// the n slices) of that motor's torques, keep the sequence whose result
/// state is closest to the start, and repeat over the motors until none
/// improves (strict hill-climbing) or `max_rounds` rounds ran.
pub fn linearise(
    model: &Model,
    terrain: &Terrain,
    start: &Walker,
    commands: &[[f64; 3]],
    delta_nm: f64,
    max_rounds: u64,
) -> Linearised {
    let n = commands.len();
    let target = inner(model, terrain, start);
    let score = |c: &[Command]| {
        distance(
            &target,
            &inner(model, terrain, &result_state(model, start, c)),
        )
    };
    let mut best: Vec<Command> = commands.iter().map(|&u| Command { u }).collect();
    let before = score(&best);
    let mut best_d = before;
    let (mut rounds, mut tried) = (0, 0);
    let variants = 3u64.pow(n as u32);
    let mut trial = best.clone();
    while rounds < max_rounds {
        rounds += 1;
        let mut improved = false;
        for m in 0..3 {
            let base = best.clone();
            let mut winner = None;
            for code in 0..variants {
                let mut k = code;
                for (t, b) in trial.iter_mut().zip(&base) {
                    *t = *b;
                    t.u[m] += delta_nm * ((k % 3) as f64 - 1.0);
                    k /= 3;
                }
                tried += 1;
                let d = score(&trial);
                if d < best_d {
                    best_d = d;
                    winner = Some(trial.clone());
                }
            }
            if let Some(w) = winner {
                best = w;
                improved = true;
            }
        }
        if !improved {
            break;
        }
    }
    Linearised {
        commands: best.iter().map(|c| c.u).collect(),
        distance_before: before,
        distance_after: best_d,
        rounds,
        tried,
    }
}

/// Gaits cut from walks, for tests here and in the crate's test suites.
#[doc(hidden)]
pub mod testing {
    use super::*;
    use crate::search::{SearchParams, Searcher, walk};
    use crate::starts::{StartPositionsParams, find_posture};
    use model::ModelParams;

    /// A gait cut from gaitfarm's walk from `cell`: step `k`.
    pub fn gait_from_walk(cell: u64, k: usize) -> Gait {
        gait_cut(
            "gaitfarm",
            &SearchParams::gaitfarm(),
            Direction::Forward,
            cell,
            k,
        )
    }

    /// A gait cut from step `k` of search `name`'s walk from `cell`.
    pub fn gait_cut(
        name: &str,
        search: &SearchParams,
        direction: Direction,
        cell: u64,
        k: usize,
    ) -> Gait {
        let model = Model::new(ModelParams::default());
        let terrain = Terrain::flat();
        let p = StartPositionsParams::default();
        let (q, _) = find_posture(&model, &p.cell(cell), p.grid);
        let s = Walker::at_origin(BipedState::at_rest(q.expect("feasible cell")));
        let searcher = Searcher::new(&model, &terrain, search, [1.0; 7], &s);
        let w = walk(&searcher, s, k as u64 + 1);
        let before = if k == 0 { s } else { w.steps[k - 1].end };
        let commands: Vec<[f64; 3]> = w.steps[k]
            .commands
            .iter()
            .map(|&c| searcher.commands[c as usize].u)
            .collect();
        Gait {
            name: format!("{name}-{cell}-{k}"),
            direction,
            selection: "test".into(),
            search: name.into(),
            cell,
            step: k as u64,
            start: before.state,
            commands: commands.clone(),
            recorded: commands,
            linearised: false,
            step_length_m: w.steps[k].end.foot[0] - before.foot[0],
            recorded_repeats: 0,
            repeats: 0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::testing::gait_from_walk;
    use super::*;
    use crate::search::{SearchParams, Searcher, walk};
    use crate::starts::{StartPositionsParams, find_posture};
    use model::ModelParams;

    #[test]
    fn a_gait_replayed_from_its_start_reproduces_the_walk_it_was_cut_from() {
        let model = Model::new(ModelParams::default());
        let terrain = Terrain::flat();
        let g = gait_from_walk(189, 3);
        let p = StartPositionsParams::default();
        let (q, _) = find_posture(&model, &p.cell(189), p.grid);
        let s = Walker::at_origin(BipedState::at_rest(q.unwrap()));
        let search = SearchParams::gaitfarm();
        let w = walk(
            &Searcher::new(&model, &terrain, &search, [1.0; 7], &s),
            s,
            4,
        );
        let end = execute(&model, &terrain, &g.walker(), &g.commands()).unwrap();
        // Same state; the walker is re-based to the origin.
        assert_eq!(end.state, w.steps[3].end.state);
        let r = g.reference(&model);
        assert_eq!(r.len(), g.commands.len() + 1);
        assert_eq!(r.last().unwrap().state, end.state);
    }

    /// 6.3.1's hill climb ends where it says: the distance it reports is
    /// the distance of the sequence it returns, every case stops by itself
    /// within the round limit, and where it stops no change of one motor's
    /// torques by ±Δ per slice gets closer.
    #[test]
    fn linearisation_stops_at_a_local_minimum_of_the_distance() {
        let model = Model::new(ModelParams::default());
        let terrain = Terrain::flat();
        let delta = 0.01;
        const ROUNDS: u64 = 20;
        for (cell, k) in [(189, 3), (175, 5), (280, 2)] {
            let g = gait_from_walk(cell, k);
            let l = linearise(&model, &terrain, &g.walker(), &g.commands, delta, ROUNDS);
            let n = g.commands.len() as u32;
            // Each case stops by itself (in 4 rounds today): its last round
            // improved nothing, so it ended at a local minimum, not at the
            // limit, and the check below always runs.
            assert!(
                l.rounds < ROUNDS,
                "{cell}/{k}: still improving after {ROUNDS} rounds: {l:?}"
            );
            let target = inner(&model, &terrain, &g.walker());
            let dist = |c: &[[f64; 3]]| {
                let c: Vec<Command> = c.iter().map(|&u| Command { u }).collect();
                distance(
                    &target,
                    &inner(&model, &terrain, &result_state(&model, &g.walker(), &c)),
                )
            };
            assert_eq!(dist(&g.commands), l.distance_before);
            for m in 0..3 {
                for code in 0..3u64.pow(n) {
                    let mut c = l.commands.clone();
                    let mut x = code;
                    for t in c.iter_mut() {
                        t[m] += delta * ((x % 3) as f64 - 1.0);
                        x /= 3;
                    }
                    assert!(
                        dist(&c) >= l.distance_after,
                        "{cell}/{k}: motor {m}, {code}"
                    );
                }
            }
            let recomputed = distance(
                &inner(&model, &terrain, &g.walker()),
                &inner(
                    &model,
                    &terrain,
                    &result_state(
                        &model,
                        &g.walker(),
                        &l.commands
                            .iter()
                            .map(|&u| Command { u })
                            .collect::<Vec<_>>(),
                    ),
                ),
            );
            assert_eq!(recomputed, l.distance_after);
        }
    }

    #[test]
    fn named_gaits_come_in_the_order_asked_and_the_missing_are_named() {
        let g = gait_from_walk(189, 3);
        let lib = GaitLibrary::new(
            0.04,
            ["a", "b"]
                .map(|n| Gait {
                    name: n.into(),
                    ..g.clone()
                })
                .to_vec(),
        );
        let names = ["b", "x", "a"].map(String::from);
        let (found, missing) = named_gaits(Some(&lib), &names);
        assert_eq!(
            found.iter().map(|g| g.name.as_str()).collect::<Vec<_>>(),
            ["b", "a"]
        );
        assert_eq!(missing, ["x"]);
        assert_eq!(named_gaits(None, &names), (Vec::new(), names.to_vec()));
    }

    #[test]
    fn the_gait_library_round_trips_through_its_file_format() {
        let mut g = gait_from_walk(189, 3);
        g.start.v[2] = 0.1 + 0.2; // a float without a short decimal form
        g.commands[0][1] = 1.0 / 3.0;
        let lib = GaitLibrary::new(
            0.04,
            vec![
                g.clone(),
                Gait {
                    name: "b".into(),
                    ..g
                },
            ],
        );
        let text = lib.to_toml();
        assert_eq!(GaitLibrary::from_toml(&text).unwrap(), lib);
        let wrong = text.replace("format = 1", "format = 99");
        let e = GaitLibrary::from_toml(&wrong).unwrap_err();
        assert!(e.message.contains("format 99"), "{e}");
        assert!(e.span.is_some());
    }
}
