//! 6.2.4: walking from every start position, with each search.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use model::base::check::Checker;
use model::base::rng::UnitRng;
use model::{BipedState, Model, Terrain, Walker};
use skills::search::Algorithm;
use skills::search::weights_for;
use skills::search::{SearchParams, Searcher, walk};
use skills::starts::StartPositions;
use skills::walks::{WalkLibrary, WalkRecord, record};
use stage::readout::{Animation, Count, Departure, stick_strip};
use stage::thesis;
use stage::{
    Artifacts, Experiment, Figure, Series, SeriesStyle, StageKey, StageOutput, Table, TypedStage,
    erase,
};

/// What `step-search` reads of the manifest (the catalogue builds it).
#[derive(Debug, Clone, PartialEq)]
pub struct Inputs {
    pub model: model::ModelParams,
    pub searches: std::collections::BTreeMap<String, skills::search::SearchParams>,
    pub step_search: StepSearchParams,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case", default)]
pub struct StepSearchParams {
    /// The searches to run, by name (see `[searches]`).
    pub searches: Vec<String>,
    /// Steps per walk (the thesis: 20, and 200 for gait discovery).
    pub max_steps: u64,
    /// The shorter milestone the thesis reports (20 steps).
    pub short_steps: u64,
    /// Cells whose walks are drawn as footstep plots.
    pub footstep_plots: u64,
}

impl Default for StepSearchParams {
    fn default() -> Self {
        StepSearchParams {
            searches: vec![
                "thesis".into(),
                "thesis-backtrack".into(),
                "gaitfarm".into(),
                "gaitfarm-backward".into(),
                "gaitfarm-capture".into(),
            ],
            max_steps: 200,
            short_steps: 20,
            footstep_plots: 6,
        }
    }
}

impl StepSearchParams {
    pub fn check(&self, c: &mut Checker, searches: &BTreeMap<String, SearchParams>) {
        c.custom(
            "searches",
            !self.searches.is_empty(),
            "names at least one search",
        );
        for (i, s) in self.searches.iter().enumerate() {
            c.custom(
                &format!("searches[{i}]"),
                searches.contains_key(s),
                &format!("no search `{s}` in [searches]"),
            );
        }
        c.count("max-steps", self.max_steps, 1, 100_000);
        c.count("short-steps", self.short_steps, 1, self.max_steps.max(1));
        c.count("footstep-plots", self.footstep_plots, 0, 1000);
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
        let dt = c.model.dt_s;
        let (short, long) = (c.params.short_steps, c.params.max_steps);
        let mut per_walk = Table::new(
            "step-search",
            &[
                "search",
                "cell",
                "steps",
                "failure",
                "forward_short_mm",
                "forward_mm",
                "mean_step_s",
                "mean_step_length_mm",
                "mean_end_evaluation",
            ],
        );
        let mut summary = Table::new(
            "step-search-summary",
            &[
                "search",
                "walks",
                "success_short",
                "success_long",
                "rate_short_of_cells",
                "rate_long_of_cells",
                "mean_step_s",
                "mean_step_length_mm",
                "net_forward_per_step_mm",
            ],
        );
        let mut failures = Table::new("step-search-failures", &["search", "failure", "walks"]);
        let mut rates = Vec::new();
        // Walks that reached the short and the long milestone, per search.
        let mut counts = Vec::new();
        for (si, (name, params)) in c.searches.iter().enumerate() {
            let mine: Vec<&WalkRecord> = walks.iter().filter(|w| w.search as usize == si).collect();
            for w in &mine {
                let n = w.steps as usize;
                let step_s =
                    w.slices.iter().map(|&s| f64::from(s)).sum::<f64>() * dt / n.max(1) as f64;
                let lengths = w.step_lengths();
                let len_mm = 1000.0 * lengths.iter().map(|d| d.abs()).sum::<f64>()
                    / lengths.len().max(1) as f64;
                let e = w.evaluations.iter().sum::<f64>() / n.max(1) as f64;
                per_walk.push(vec![
                    name.as_str().into(),
                    w.cell.into(),
                    w.steps.into(),
                    w.failure.map_or("none".into(), |f| f.name()).into(),
                    (1000.0 * w.forward(short as usize)).into(),
                    (1000.0 * w.forward(n)).into(),
                    step_s.into(),
                    len_mm.into(),
                    e.into(),
                ]);
            }
            let ok_short: Vec<&&WalkRecord> = mine.iter().filter(|w| w.steps >= short).collect();
            let ok_long = mine.iter().filter(|w| w.steps >= long).count();
            // Step statistics over the walks that managed the short milestone.
            let (mut slices, mut steps, mut len, mut fwd) = (0.0, 0usize, 0.0, 0.0);
            for w in &ok_short {
                slices += w.slices.iter().map(|&s| f64::from(s)).sum::<f64>();
                steps += w.steps as usize;
                let l = w.step_lengths();
                len += l.iter().map(|d| d.abs()).sum::<f64>();
                fwd += l.iter().sum::<f64>();
            }
            let per = |x: f64| {
                if steps == 0 {
                    f64::NAN
                } else {
                    x / steps as f64
                }
            };
            let rate_short = ok_short.len() as f64 / c.cells as f64;
            let rate_long = ok_long as f64 / c.cells as f64;
            summary.push(vec![
                name.as_str().into(),
                mine.len().into(),
                ok_short.len().into(),
                ok_long.into(),
                rate_short.into(),
                rate_long.into(),
                per(slices * dt).into(),
                (1000.0 * per(len)).into(),
                (1000.0 * per(fwd)).into(),
            ]);
            counts.push((ok_short.len(), ok_long));
            if params.algorithm == Algorithm::Beam {
                let by = format!("gaitfarm's search `{name}`");
                let cells = c.cells as usize;
                let d = &mut out.departures;
                d.push(Departure::rate(
                    "step-search",
                    format!("{name}.success_{long}_steps"),
                    by.clone(),
                    Count::new(ok_long, cells),
                ));
                d.push(Departure::rate(
                    "step-search",
                    format!("{name}.success_{short}_steps"),
                    by.clone(),
                    Count::new(ok_short.len(), cells),
                ));
                for (key, v) in [
                    ("net_forward_mm_per_step", 1000.0 * per(fwd)),
                    ("mean_step_length_mm", 1000.0 * per(len)),
                    ("mean_step_duration_s", per(slices * dt)),
                ] {
                    d.push(Departure::new(
                        "step-search",
                        format!("{name}.{key}"),
                        by.clone(),
                        v,
                    ));
                }
            }
            rates.push((
                name.clone(),
                rate_short,
                rate_long,
                per(slices * dt),
                1000.0 * per(len),
                1000.0 * per(fwd),
            ));
            let mut hist: BTreeMap<String, usize> = BTreeMap::new();
            for w in &mine {
                *hist
                    .entry(w.failure.map_or("none".into(), |f| f.name()))
                    .or_default() += 1;
            }
            if let Some((f, n)) = hist
                .iter()
                .filter(|(f, _)| *f != "none")
                .max_by_key(|(_, n)| **n)
            {
                out.notes.push(format!(
                    "`{name}`: the most common way a walk ended was `{f}` ({n} of {} walks; all reasons \
                     in the failures table).",
                    mine.len()
                ));
            }
            for (f, n) in hist {
                failures.push(vec![name.as_str().into(), f.into(), n.into()]);
            }
        }
        let find = |n: &str| rates.iter().position(|r| r.0 == n);
        let cells = c.cells as usize;
        if let Some(i) = find("thesis") {
            out.metrics.push(
                thesis::metric("step-search", "success_20_steps_plain", rates[i].1)
                    .with_count(counts[i].0, cells),
            );
        }
        if let Some(i) = find("thesis-backtrack") {
            out.metrics.push(
                thesis::metric("step-search", "success_20_steps_backtrack", rates[i].1)
                    .with_count(counts[i].0, cells),
            );
        }
        // Step statistics of the search that walks best over the long walk.
        if let Some(best) = rates
            .iter()
            .max_by(|a, b| a.2.total_cmp(&b.2).then(a.1.total_cmp(&b.1)))
        {
            out.metrics.push(thesis::metric(
                "step-search",
                "mean_step_duration_s",
                best.3,
            ));
            out.metrics
                .push(thesis::metric("step-search", "mean_step_length_mm", best.4));
            out.notes.push(format!(
                "Step duration and length are those of `{}`, the search that walked {long} steps from \
                 the most cells.",
                best.0
            ));
        }
        for r in &rates {
            out.notes.push(format!(
                "`{}`: {short} steps from {:.1}% and {long} steps from {:.1}% of the {} cells; steps of \
                 {:.3} s, {:.1} mm long, net {:+.1} mm forward per step.",
                r.0,
                100.0 * r.1,
                100.0 * r.2,
                c.cells,
                r.3,
                r.4,
                r.5
            ));
        }
        out.tables.push(summary);
        out.tables.push(failures);
        out.tables.push(per_walk);

        // Footstep plots (the thesis's figures 6.3-6.5): per search, the
        // first cells' footsteps, one row each.
        for (si, (name, _)) in c.searches.iter().enumerate() {
            // The longest walkers (then the first cells), as the thesis
            // shows its successful walks.
            let mut mine: Vec<&WalkRecord> =
                walks.iter().filter(|w| w.search as usize == si).collect();
            mine.sort_by_key(|w| (std::cmp::Reverse(w.steps), w.cell));
            let mut series: Vec<Series> = mine
                .iter()
                .take(c.params.footstep_plots as usize)
                .enumerate()
                .map(|(row, w)| Series {
                    label: format!("cell {} ({} steps)", w.cell, w.steps),
                    style: SeriesStyle::Points,
                    points: w
                        .footsteps
                        .iter()
                        .take(40)
                        .map(|f| (1000.0 * f.0, row as f64))
                        .collect(),
                })
                .collect();
            // The ground under each row of dots (these walks are on flat
            // ground, so it is a level line).
            let xs = series.iter().flat_map(|s| s.points.iter().map(|p| p.0));
            let (lo, hi) = xs.fold((0.0f64, 0.0f64), |(lo, hi), x| (lo.min(x), hi.max(x)));
            let ground = stage::readout::profile(&Terrain::flat(), lo / 1000.0, hi / 1000.0);
            for row in 0..series.len() {
                series.push(Series {
                    label: if row == 0 {
                        "ground (flat)".into()
                    } else {
                        String::new()
                    },
                    style: SeriesStyle::Terrain,
                    points: ground
                        .iter()
                        .filter_map(|&(x, h)| h.map(|_| (1000.0 * x, row as f64 - 0.2)))
                        .collect(),
                });
            }
            out.figures.push(Figure {
                name: format!("step-search-footsteps-{name}"),
                title: format!("Footsteps of `{name}`: its longest walks, first 40 steps"),
                x_label: "forward position of the support foot (mm)".into(),
                y_label: "walk (the dots stop at failure)".into(),
                series,
            });
        }
        let lib = WalkLibrary {
            searches: c.searches.iter().map(|(n, _)| n.clone()).collect(),
            walks,
        };
        // Figure 6.2: the most regular walker of the best search, 3 steps.
        if let Some(best) = lib.best_search() {
            let regularity = |w: &WalkRecord| {
                w.evaluations.iter().sum::<f64>() / w.evaluations.len().max(1) as f64
            };
            let walker = lib.of(best).filter(|w| w.steps > 0).max_by(|a, b| {
                a.steps
                    .cmp(&b.steps)
                    .then(regularity(b).total_cmp(&regularity(a)))
            });
            let search = c.searches.iter().find(|(n, _)| n == best);
            let start = walker.and_then(|w| c.starts.iter().find(|s| s.0 == w.cell));
            if let (Some(w), Some((_, params)), Some((_, q))) = (walker, search, start) {
                let model = Model::new(c.model);
                let mut torques = c.model.torques;
                if let Some(n) = params.neutral_nm {
                    torques.neutral_nm = n;
                }
                let commands = model::Command::all(&torques);
                let f = w.replay(
                    &model,
                    &commands,
                    Walker::at_origin(BipedState::at_rest(*q)),
                    3,
                );
                let caption = format!("the first 3 steps of `{best}` from cell {}", w.cell);
                out.figures
                    .extend(stick_figures(&model, &f, "step-search-walk", &caption));
                // The whole of that walk, slice by slice, animated.
                let all = w.replay(
                    &model,
                    &commands,
                    Walker::at_origin(BipedState::at_rest(*q)),
                    w.commands.len(),
                );
                out.animations.push(Animation::of_walk(
                    &model,
                    &Terrain::flat(),
                    "step-search-longest".into(),
                    format!(
                        "The longest walk of `{best}`: {} steps from cell {} on flat ground (its first 3 \
                         steps are figure 6.2)",
                        w.steps, w.cell
                    ),
                    &all,
                ));
            }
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

/// Figure 6.2: a stick-figure strip of a walk in pitch (side) and roll
/// (front) view, one frame per 0.04 s slice, frames side by side.
fn stick_figures(model: &Model, frames: &[Walker], name: &str, caption: &str) -> [Figure; 2] {
    stick_strip(model, frames, name, "Figure 6.2", caption, "0.04 s apart")
}
