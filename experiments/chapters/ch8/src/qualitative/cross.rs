//! `qualitative/cross`: the crossings, one unit per obstacle of a case
//! without training and one per trial of a training case (a transfer case
//! walks toward the obstacle first); its gather writes the tables, the
//! metrics, the notes, the figures and chapter 9's exemplars.

use serde::{Deserialize, Serialize};

use model::base::rng::UnitRng;
use model::{BipedState, Model, ModelParams, ObstacleKind, Terrain, Walker};
use skills::codes::{CodeTable, EXAMPLE_GAIT, triplets};
use skills::control::{Plant, Track, run_controlled};
use skills::crossing::{Trial, TrialEnd, trial, usage};
use skills::exemplars::{EXEMPLARS_FILE, Exemplar, ExemplarLibrary, ExemplarStep};
use skills::lift::Pair;
use skills::search::{SearchParams, Searcher, walk, weights_for};
use skills::step_feedback::GaitfarmControlParams;
use stage::readout::Departure;
use stage::{Artifacts, Document, StageKey, StageOutput, TypedStage};

use super::cases::{
    Attempt, Case, CrossOutput, METRIC_CASES, ObstacleSpec, cases, fmt_mm, highest, place,
};
use super::params::{Inputs, QualitativeParams, TransferWalk};
use super::tables::{self, CaseTables};
use super::{figures, notes};

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CrossContext {
    model: ModelParams,
    params: QualitativeParams,
    pairs: Vec<Option<Pair>>,
    cases: Vec<Case>,
    /// (case, obstacle): one obstacle, or all of a training case's in order.
    units: Vec<(usize, Option<usize>)>,
    transfer_search: SearchParams,
    transfer_weights: [f64; 7],
    control: GaitfarmControlParams,
    /// The code table of the thesis's example gait (figures 8.1, 8.6-8.7).
    example_table: CodeTable,
}

/// The walk toward the obstacle (8.2.3): up to `steps` executions of the
/// pair's first gait under gaitfarm's controller (with `walk` =
/// controller), then the search for the steps left. Returns the step ends,
/// what walked each, and why the controller stopped early.
#[allow(clippy::too_many_arguments)]
pub fn approach(
    model: &Model,
    pair: &Pair,
    how: TransferWalk,
    control: &GaitfarmControlParams,
    search: &SearchParams,
    weights: [f64; 7],
    start: Walker,
    steps: u64,
) -> (Vec<Walker>, Vec<TransferWalk>, Option<String>) {
    let flat = Terrain::flat();
    let mut ends = Vec::new();
    let mut stop = None;
    if how == TransferWalk::Controller {
        let gait = pair.first_gait();
        match skills::control::gaitfarm(model, &gait, control, Some(pair.table.range())) {
            Ok((ctl, _)) => {
                let track = Track::of(model, &gait);
                // One run per length, so that each step end is the end of a
                // run with the controller's memory carried through.
                for k in 1..=steps {
                    let r = run_controlled(
                        model,
                        &flat,
                        &track,
                        Some(&ctl),
                        &Plant::default(),
                        start,
                        k,
                        false,
                    );
                    if r.repeats < k {
                        stop = Some(format!(
                            "gaitfarm's controller failed in execution {k} of the first gait ({})",
                            r.failure.map_or("none".into(), |f| f.name())
                        ));
                        break;
                    }
                    ends.push(r.end);
                }
            }
            Err(e) => stop = Some(format!("gaitfarm's controller has no design: {e}")),
        }
    }
    let mut by = vec![TransferWalk::Controller; ends.len()];
    let here = ends.last().copied().unwrap_or(start);
    let rest = steps - ends.len() as u64;
    if rest > 0 {
        let s = Searcher::new(model, &flat, search, weights, &here);
        let w = walk(&s, here, rest);
        ends.extend(w.steps.iter().map(|s| s.end));
        by.resize(ends.len(), TransferWalk::Search);
    }
    (ends, by, stop)
}

#[derive(Debug)]
pub struct Cross;

impl TypedStage for Cross {
    type Context = CrossContext;
    type Output = CrossOutput;
    type Inputs = Inputs;
    const KEY: StageKey = StageKey {
        experiment: "qualitative",
        stage: "cross",
    };
    fn prepare(m: &Inputs, a: &Artifacts) -> CrossContext {
        let q = a
            .qualitative
            .as_ref()
            .expect("qualitative/pairs runs first");
        let cases = cases(&m.qualitative);
        let mut units = Vec::new();
        for (i, c) in cases.iter().enumerate() {
            if q.pairs.get(c.pair).is_none_or(|p| p.is_none()) {
                continue;
            }
            if c.training {
                units.push((i, None));
            } else {
                units.extend((0..c.obstacles.len()).map(|k| (i, Some(k))));
            }
        }
        let ts = m.searches[&m.qualitative.transfer_search].clone();
        let survival = a.weights.as_ref().map_or([1.0; 7], |w| w.inner7());
        CrossContext {
            control: m.gaitfarm_control.clone(),
            example_table: CodeTable::new(&m.model, ts.neutral_nm),
            model: m.model.crossing(),
            params: m.qualitative.clone(),
            pairs: q.pairs.clone(),
            cases,
            units,
            transfer_weights: weights_for(&ts.weights, survival),
            transfer_search: ts,
        }
    }
    fn units(c: &CrossContext) -> u64 {
        c.units.len() as u64
    }
    fn run_unit(c: &CrossContext, unit: u64, _: &mut UnitRng) -> CrossOutput {
        let (ci, which) = c.units[unit as usize];
        let case = &c.cases[ci];
        let pair = c.pairs[case.pair]
            .as_ref()
            .expect("units only for pairs that exist");
        let model = Model::new(c.model);
        let mut start = Walker::at_origin(pair.start);
        let (mut approach_ends, mut approach_by, mut controller_stop) =
            (Vec::new(), Vec::new(), None);
        if case.transfer {
            (approach_ends, approach_by, controller_stop) = approach(
                &model,
                pair,
                c.params.transfer_walk,
                &c.control,
                &c.transfer_search,
                c.transfer_weights,
                start,
                c.params.transfer_steps,
            );
            if let Some(last) = approach_ends.last() {
                start = *last;
            }
        }
        let mut repertoire = vec![pair.first.codes.clone(), pair.second.codes.clone()];
        let train = case.training.then_some(c.params.training_keeps);
        let obstacles: Vec<usize> = match which {
            Some(k) => vec![k],
            None => (0..case.obstacles.len()).collect(),
        };
        let attempts = obstacles
            .into_iter()
            .map(|k| {
                let (terrain, beyond_x) = place(&model, &start, &case.obstacles[k], case.gap_m);
                let size = repertoire.len() as u64;
                let trial = trial(
                    &model,
                    &terrain,
                    &pair.table,
                    &mut repertoire,
                    start,
                    beyond_x,
                    &c.params.crossing,
                    train,
                );
                Attempt {
                    obstacle: k,
                    terrain,
                    beyond_x,
                    trial,
                    repertoire: size,
                }
            })
            .collect();
        CrossOutput {
            approach: approach_ends,
            approach_by,
            controller_stop,
            attempts,
        }
    }
    fn gather(
        c: &CrossContext,
        outputs: Vec<CrossOutput>,
        a: &mut Artifacts,
        out: &mut StageOutput,
    ) {
        let model = Model::new(c.model);
        let (by_case, approach) = group_by_case(c, &outputs);
        let transfer_t = tables::transfer_table(&model, &c.cases, &approach);
        let mut g = Gathered::new();
        for (ci, case) in c.cases.iter().enumerate() {
            let pair = c.pairs[case.pair].as_ref();
            let atts = &by_case[ci];
            if atts.is_empty() {
                continue;
            }
            g.case(&model, &c.params, case, pair, atts, approach[ci], out);
        }
        let (h, spec, terrain, tr) = example_trial(c, &model);
        out.figures.push(figures::example_crossing_figure(
            &model, &spec, &terrain, &tr,
        ));
        out.notes
            .push(notes::example_crossing_note(&c.params, h, &tr));
        if let Some((ci, at)) = small_fence_crossing(&c.cases, &by_case) {
            out.figures
                .push(figures::single_crossing_figure(&model, &c.cases[ci], at));
        }
        let usage_t = tables::usage_table(&g.use_all, &g.use_crossed);
        out.notes
            .push(notes::usage_note(&g.use_all, &g.use_crossed, g.total_nodes));
        out.notes.push(notes::exemplars_note(g.exemplars.len()));
        out.notes
            .push(notes::readings_note(&c.params, c.model.contact.max_sink_m));
        let t = g.tables;
        out.tables
            .extend([t.summary, t.trials, t.steps, t.depths, usage_t, transfer_t]);
        let lib = ExemplarLibrary::new(c.model.dt_s, g.exemplars);
        out.documents.push(Document {
            name: EXEMPLARS_FILE.into(),
            text: lib.to_toml(),
        });
        a.qualitative.get_or_insert_with(Default::default).exemplars = Some(lib);
    }
}

/// Each case's attempts, in obstacle order, and a transfer case's first
/// output (the walk toward its obstacle).
fn group_by_case<'a>(
    c: &CrossContext,
    outputs: &'a [CrossOutput],
) -> (Vec<Vec<&'a Attempt>>, Vec<Option<&'a CrossOutput>>) {
    // Attempts per case, in obstacle order.
    let mut by_case: Vec<Vec<&Attempt>> = vec![Vec::new(); c.cases.len()];
    let mut approach: Vec<Option<&CrossOutput>> = vec![None; c.cases.len()];
    for (o, &(ci, _)) in outputs.iter().zip(&c.units) {
        by_case[ci].extend(o.attempts.iter());
        if c.cases[ci].transfer && approach[ci].is_none() {
            approach[ci] = Some(o);
        }
    }
    (by_case, approach)
}

/// What the crossing gather accumulates over the cases.
struct Gathered {
    tables: CaseTables,
    /// Uses of each modification by the executed gaits, in all attempts
    /// and in those that crossed.
    use_all: [u64; 14],
    use_crossed: [u64; 14],
    exemplars: Vec<Exemplar>,
    /// Gaits the searches evaluated, in all.
    total_nodes: u64,
}

impl Gathered {
    fn new() -> Gathered {
        Gathered {
            tables: CaseTables::new(),
            use_all: [0u64; 14],
            use_crossed: [0u64; 14],
            exemplars: Vec::new(),
            total_nodes: 0u64,
        }
    }

    /// One case with attempts: its rows, its metric, its note, its
    /// departure, its animation and its figures.
    #[allow(clippy::too_many_arguments)]
    fn case(
        &mut self,
        model: &Model,
        p: &QualitativeParams,
        case: &Case,
        pair: Option<&Pair>,
        atts: &[&Attempt],
        approach: Option<&CrossOutput>,
        out: &mut StageOutput,
    ) {
        let mut case_nodes = 0;
        for at in atts {
            case_nodes += self.attempt(case, pair, at);
        }
        self.total_nodes += case_nodes;
        let (both, one) = highest(case, atts);
        let metric = METRIC_CASES
            .iter()
            .find(|(n, _)| *n == case.name)
            .map(|(_, k)| *k);
        let thesis = metric.map(|k| stage::thesis::value("qualitative", k));
        self.tables
            .summary(case, atts, (both, one), case_nodes, thesis);
        if let Some(k) = metric {
            out.metrics
                .push(stage::thesis::metric("qualitative", k, both));
        }
        out.notes.push(notes::case_note(
            model, case, atts, both, one, thesis, approach, p,
        ));
        if atts
            .iter()
            .any(|a| case.obstacles[a.obstacle].height_mm.is_finite())
        {
            out.departures.push(Departure::new(
                "qualitative",
                format!("{}.highest_one_leg_mm", case.name),
                "chapter 8's crossing search, at least one leg across".into(),
                one,
            ));
        }
        if let Some(animation) = figures::case_animation(model, case, atts) {
            out.animations.push(animation);
        }
        if !case.figure.is_empty() || case.name.ends_with("obstacles") {
            out.figures.extend(figures::case_figures(model, case, atts));
        }
        if case.transfer
            && case.name.starts_with("strong")
            && let (Some(ap), Some(first)) = (approach, atts.first())
        {
            out.figures
                .push(figures::transfer_figure(model, case, ap, first));
        }
    }

    /// One attempt: its rows, its modifications' uses and, where it
    /// crossed, its exemplar. Returns the gaits its searches evaluated.
    fn attempt(&mut self, case: &Case, pair: Option<&Pair>, at: &Attempt) -> u64 {
        let o = &case.obstacles[at.obstacle];
        let tr = &at.trial;
        let nodes = trial_nodes(tr);
        self.tables.attempt(case, o, at, nodes);
        let u = usage(tr);
        let (use_all, use_crossed) = (&mut self.use_all, &mut self.use_crossed);
        for i in 0..14 {
            use_all[i] += u[i];
            if tr.end == TrialEnd::Crossed {
                use_crossed[i] += u[i];
            }
        }
        if tr.end == TrialEnd::Crossed
            && let Some(p) = pair
        {
            self.exemplars.push(exemplar(case, o, at, p));
        }
        nodes
    }
}

/// The gaits a trial's searches evaluated.
fn trial_nodes(tr: &Trial) -> u64 {
    tr.steps
        .iter()
        .flat_map(|s| &s.depths)
        .map(|d| u64::from(d.nodes))
        .sum::<u64>()
        + tr.failed_search
            .iter()
            .flatten()
            .map(|d| u64::from(d.nodes))
            .sum::<u64>()
}

/// A crossing as chapter 9's exemplar: each step's gait, commands and
/// states.
fn exemplar(case: &Case, o: &ObstacleSpec, at: &Attempt, p: &Pair) -> Exemplar {
    let tr = &at.trial;
    Exemplar {
        name: format!("{}/{}", case.name, o.label.replace(' ', "-")),
        case: case.name.clone(),
        obstacle: o.label.clone(),
        terrain: at.terrain.clone(),
        beyond_x_m: at.beyond_x,
        start: tr.start,
        steps: tr
            .steps
            .iter()
            .map(|s| ExemplarStep {
                gait: triplets(&s.candidate.codes),
                origin: s.candidate.origin as u64,
                modifications: s.candidate.path.iter().map(|m| m.name()).collect(),
                commands: p
                    .table
                    .commands(&s.candidate.codes)
                    .iter()
                    .map(|u| u.u)
                    .collect(),
                states: s.execution.trace.clone(),
            })
            .collect(),
    }
}

/// `strong-no-training`'s first crossing (figures 8.6-8.7), with its case.
fn small_fence_crossing<'a>(
    cases: &[Case],
    by_case: &[Vec<&'a Attempt>],
) -> Option<(usize, &'a Attempt)> {
    cases.iter().enumerate().find_map(|(ci, case)| {
        (case.name == "strong-no-training")
            .then(|| {
                by_case[ci]
                    .iter()
                    .find(|a| a.trial.end == TrialEnd::Crossed)
                    .map(|a| (ci, *a))
            })
            .flatten()
    })
}

/// Figures 8.6-8.7 as the thesis ran them: the crossing search from the
/// example gait of figure 8.1 alone, at its printed start, over the lowest
/// fence, without training: the fence's height, the fence, its terrain and
/// the trial (`figures` and `notes` draw and tell it).
fn example_trial(c: &CrossContext, model: &Model) -> (f64, ObstacleSpec, Terrain, Trial) {
    let q = c.params.example_start_deg.map(f64::to_radians);
    let start = Walker::at_origin(BipedState::at_rest(q));
    let h = c
        .params
        .fence_heights_m
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min);
    let spec = ObstacleSpec {
        kind: ObstacleKind::Wall,
        height: h,
        width: 0.0,
        label: format!("fence {} mm", fmt_mm(h)),
        height_mm: (1e6 * h).round() / 1e3,
    };
    let (terrain, beyond_x) = place(model, &start, &spec, c.params.gap_m);
    let mut repertoire = vec![EXAMPLE_GAIT.to_vec()];
    let tr = trial(
        model,
        &terrain,
        &c.example_table,
        &mut repertoire,
        start,
        beyond_x,
        &c.params.crossing,
        None,
    );
    (h, spec, terrain, tr)
}
