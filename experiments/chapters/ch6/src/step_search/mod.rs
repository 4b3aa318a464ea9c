//! 6.2.4: walking from every start position, with each search.
//!
//! Its files: this one holds the parameters ([`StepSearchParams`]), what
//! the experiment reads of the manifest ([`Inputs`]), the stage [`Walks`]
//! and [`EXPERIMENT`]; `summary` sums up each search's walks (and says
//! which numbers are metrics and departures); `tables`, `figures` and
//! `notes` are what the gather writes.

mod figures;
mod notes;
mod summary;
mod tables;

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use model::base::rng::UnitRng;
use model::{BipedState, Model, Terrain, Walker};
use skills::search::weights_for;
use skills::search::{SearchParams, Searcher, walk};
use skills::starts::StartPositions;
use skills::walks::{WalkLibrary, WalkRecord, record};
use stage::{Artifacts, Experiment, StageKey, StageOutput, TypedStage, erase};

use summary::SearchSummary;

/// What `step-search` reads of the manifest (the catalogue builds it).
#[derive(Debug, Clone, PartialEq)]
pub struct Inputs {
    pub model: model::ModelParams,
    pub searches: std::collections::BTreeMap<String, skills::search::SearchParams>,
    pub step_search: StepSearchParams,
}

model::params! {
    pub struct StepSearchParams {
        /// The searches to run, by name (see `[searches]`).
        searches: Vec<String> = vec!["thesis".into(), "thesis-backtrack".into(), "gaitfarm".into(), "gaitfarm-backward".into(), "gaitfarm-capture".into()];
        /// Steps per walk (the thesis: 20, and 200 for gait discovery).
        max_steps: u64 = 200, count(1, 100_000);
        /// The shorter milestone the thesis reports (20 steps).
        short_steps: u64 = 20;
        /// Cells whose walks are drawn as footstep plots.
        footstep_plots: u64 = 6, count(0, 1000);
    }
    check(p, c, searches: &BTreeMap<String, SearchParams>) {
        c.custom(
            "searches",
            !p.searches.is_empty(),
            "names at least one search",
        );
        for (i, s) in p.searches.iter().enumerate() {
            c.custom(
                &format!("searches[{i}]"),
                searches.contains_key(s),
                &format!("no search `{s}` in [searches]"),
            );
        }
        c.count("short-steps", p.short_steps, 1, p.max_steps.max(1));
    }
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Context {
    params: StepSearchParams,
    searches: Vec<(String, SearchParams)>,
    model: model::ModelParams,
    weights: [f64; 7],
    starts: Vec<(u64, [f64; 5])>,
    cells: u64,
}

#[derive(Debug)]
pub struct Walks;

impl TypedStage for Walks {
    type Inputs = Inputs;
    type Context = Context;
    type Output = WalkRecord;
    const KEY: StageKey = StageKey {
        experiment: "step-search",
        stage: "walks",
    };

    fn prepare(m: &Inputs, a: &Artifacts) -> Context {
        let starts: &StartPositions = a
            .start_positions
            .as_ref()
            .expect("start-positions runs first");
        let weights = a
            .weights
            .as_ref()
            .expect("survival-time runs first")
            .inner7();
        Context {
            params: m.step_search.clone(),
            searches: m
                .step_search
                .searches
                .iter()
                .map(|s| (s.clone(), m.searches[s].clone()))
                .collect(),
            model: m.model,
            weights,
            starts: starts.feasible().collect(),
            cells: starts.cells.len() as u64,
        }
    }
    fn units(c: &Context) -> u64 {
        (c.searches.len() * c.starts.len()) as u64
    }
    fn run_unit(c: &Context, unit: u64, _: &mut UnitRng) -> WalkRecord {
        let (search, start) = (
            (unit as usize) / c.starts.len(),
            (unit as usize) % c.starts.len(),
        );
        let (cell, q) = c.starts[start];
        let params = &c.searches[search].1;
        let model = Model::new(c.model);
        let terrain = Terrain::flat();
        let start = Walker::at_origin(BipedState::at_rest(q));
        let weights = weights_for(&params.weights, c.weights);
        let searcher = Searcher::new(&model, &terrain, params, weights, &start);
        let w = walk(&searcher, start, c.params.max_steps);
        record(&model, start, search as u32, cell, &w)
    }
    fn gather(
        c: &Context,
        walks: Vec<WalkRecord>,
        artifacts: &mut Artifacts,
        out: &mut StageOutput,
    ) {
        let (short, long) = (c.params.short_steps, c.params.max_steps);
        let cells = c.cells as usize;
        let per_walk = tables::per_walk(&c.searches, &walks, c.model.dt_s, short);
        let summaries: Vec<SearchSummary> = (0..c.searches.len())
            .map(|si| summary::summarise(c, si, &walks))
            .collect();
        for s in summaries.iter().filter(|s| s.beam) {
            out.departures
                .extend(summary::departures(s, short, long, cells));
        }
        out.notes
            .extend(summaries.iter().filter_map(notes::commonest_failure));
        out.metrics.extend(summary::metrics(&summaries, cells));
        if let Some(best) = summary::best(&summaries) {
            out.notes.push(notes::best(&best.name, long));
        }
        for s in &summaries {
            out.notes.push(notes::rates(s, short, long, c.cells));
        }
        out.tables.push(tables::summary(&summaries));
        out.tables.push(tables::failures(&summaries));
        out.tables.push(per_walk);
        out.figures.extend(figures::footsteps(
            &c.searches,
            &walks,
            c.params.footstep_plots,
        ));
        let lib = WalkLibrary {
            searches: c.searches.iter().map(|(n, _)| n.clone()).collect(),
            walks,
        };
        if let Some((figures, animation)) =
            figures::longest_walk(c.model, &c.searches, &c.starts, &lib)
        {
            out.figures.extend(figures);
            out.animations.push(animation);
        }
        artifacts.walks = Some(lib);
    }
}

pub const EXPERIMENT: Experiment = Experiment {
    name: "step-search",
    section: "6.2.4",
    requires: &["start-positions", "survival-time"],
    stages: &[erase::<Walks>()],
    method: "From every start position each search walks up to 200 steps on flat ground; a step is a \
             support exchange followed by search over the 27 commands. `thesis` is the thesis's \
             hill-climbing on the survival-weighted 7-D evaluation (the five angles, foot and hip \
             height divided by the leg length) toward the start posture, ending a step at the first \
             local minimum; `thesis-backtrack` adds one-level backtracking. `gaitfarm` is this \
             project's departure: centred torques (u1 0, u2 0.657 N m at neutral), unit weights, a \
             foot-placement term, the exchange posture of a symmetric 12 mm cycle as the goal, a beam \
             of 20 over the commands and a check that the next step can start. `gaitfarm-capture` \
             (issue 16's, a departure too) is that beam with the capture-point evaluation (θ and η \
             unweighted: no motor moves them, so within a beam layer their terms rank only one step \
             length against another; foot-placement k = 1, which makes the placement terms the next \
             support leg's divergent components θ + θ'/ω and η + η'/ω), either foot first (both feet \
             stand at the start; when the walk from the exchange fails, the walk on the start's own \
             support leg is tried too and the one that went further kept) and an 18 mm goal, since \
             net progress lags the goal; it walks from the most cells, so the step duration and \
             length metrics are its; the later stages keep `gaitfarm`'s walks. Rates are over all \
             cells, infeasible ones counting as failures; forward displacement is the support foot's \
             x, separate from the feet's lateral alternation. \
             Why the thesis's search does not walk here: after the exchange the goal asks ψ to \
             move by twice its start value, ψ carries a large weight, and the first greedy move drops \
             the hip, pressing the free foot toward the ground; a one-slice horizon cannot see that \
             the next slice then has no safe command, and a local minimum often comes with the free \
             foot still in the air. The thesis's simulator must have differed in details it does \
             not print; the ablation in model-sweep shows which of ours decide the outcome. \
             Calibration, declared: the 12 mm step of gaitfarm's goal is the thesis's described \
             step length (\"about 1.2 cm\"), so a mean step length near 12 mm follows from the goal \
             by construction and is not a finding (`gaitfarm-capture`'s 18 mm goal makes its steps \
             longer by the same construction); the step duration is not targeted.",
};
