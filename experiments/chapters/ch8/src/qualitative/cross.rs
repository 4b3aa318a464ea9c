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
    Approach, Attempt, Case, CrossOutput, METRIC_CASES, ObstacleSpec, cases, fence_reach, fmt_mm,
    place,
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

/// The front foot's position along the walk, m.
fn front(model: &Model, w: &Walker) -> f64 {
    w.foot[0].max(w.free_foot(model)[0])
}

/// The walk toward the obstacle that stands on `terrain` from the start,
/// its near edge at `near_x` (8.2.3): the pair's first gait under
/// gaitfarm's controller (with `how` = controller or
/// controller-then-search) until it fails to execute the gait or the next
/// step would reach the obstacle (a foot at or beyond `near_x`); then,
/// with controller-then-search or search, the search on toward the
/// obstacle until it reaches it; at most `max_steps` steps in all.
#[allow(clippy::too_many_arguments)]
pub fn approach(
    model: &Model,
    pair: &Pair,
    how: TransferWalk,
    control: &GaitfarmControlParams,
    search: &SearchParams,
    weights: [f64; 7],
    terrain: &Terrain,
    near_x: f64,
    start: Walker,
    max_steps: u64,
) -> Approach {
    let short = |w: &Walker| front(model, w) < near_x;
    let mut a = Approach::default();
    if how != TransferWalk::Search {
        let gait = pair.first_gait();
        match skills::control::gaitfarm(model, &gait, control, Some(pair.table.range())) {
            Ok((ctl, _)) => {
                let track = Track::of(model, &gait);
                // One run per length, so that each step end is the end of a
                // run with the controller's memory carried through.
                for k in 1..=max_steps {
                    let r = run_controlled(
                        model,
                        terrain,
                        &track,
                        Some(&ctl),
                        &Plant::default(),
                        start,
                        k,
                        false,
                    );
                    if r.repeats < k {
                        a.stop = Some(format!(
                            "gaitfarm's controller failed in execution {k} of the first gait ({})",
                            r.failure.map_or("none".into(), |f| f.name())
                        ));
                        break;
                    }
                    if !short(&r.end) {
                        a.stop = Some(format!(
                            "execution {k} of the first gait would reach the obstacle"
                        ));
                        a.reached = true;
                        break;
                    }
                    a.ends.push(r.end);
                    a.by.push(TransferWalk::Controller);
                }
            }
            Err(e) => a.stop = Some(format!("gaitfarm's controller has no design: {e}")),
        }
    }
    let rest = max_steps - a.ends.len() as u64;
    if how != TransferWalk::Controller && !a.reached && rest > 0 {
        let here = a.ends.last().copied().unwrap_or(start);
        let s = Searcher::new(model, terrain, search, weights, &here);
        let w = walk(&s, here, rest);
        let mut reached = false;
        for st in &w.steps {
            if !short(&st.end) {
                reached = true;
                break;
            }
            a.ends.push(st.end);
            a.by.push(TransferWalk::Search);
        }
        a.reached = reached;
        a.stop = Some(if reached {
            "the search's next step would reach the obstacle".into()
        } else if let Some(f) = &w.failure {
            format!("the search found no step ({})", f.name())
        } else {
            "the walk's step limit".into()
        });
    }
    if a.stop.is_none() {
        a.stop = Some("the walk's step limit".into());
    }
    a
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
        let origin = Walker::at_origin(pair.start);
        // Transfer: the obstacle stands `transfer-steps` of the first
        // gait's strides (its front foot's advance from the pair's start)
        // further away, and the biped walks toward it first.
        let gap_m = if case.transfer {
            let stride = front(&model, &pair.first.end) - front(&model, &origin);
            case.gap_m + c.params.transfer_steps as f64 * stride.max(0.0)
        } else {
            case.gap_m
        };
        let mut repertoire = vec![pair.first.codes.clone(), pair.second.codes.clone()];
        let train = case.training.then_some(c.params.training_keeps);
        let obstacles: Vec<usize> = match which {
            Some(k) => vec![k],
            None => (0..case.obstacles.len()).collect(),
        };
        let attempts = obstacles
            .into_iter()
            .map(|k| {
                let (terrain, beyond_x) = place(&model, &origin, &case.obstacles[k], gap_m);
                let approach = if case.transfer {
                    approach(
                        &model,
                        pair,
                        c.params.transfer_walk,
                        &c.control,
                        &c.transfer_search,
                        c.transfer_weights,
                        &terrain,
                        terrain.obstacles[0].x,
                        origin,
                        c.params.transfer_max_steps,
                    )
                } else {
                    Approach::default()
                };
                let start = approach.ends.last().copied().unwrap_or(origin);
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
                    approach,
                }
            })
            .collect();
        CrossOutput { attempts }
    }
    fn gather(
        c: &CrossContext,
        outputs: Vec<CrossOutput>,
        a: &mut Artifacts,
        out: &mut StageOutput,
    ) {
        let model = Model::new(c.model);
        let by_case = group_by_case(c, &outputs);
        let transfer_t = tables::transfer_table(&model, &c.cases, &by_case);
        let mut g = Gathered::new();
        for (ci, case) in c.cases.iter().enumerate() {
            let pair = c.pairs[case.pair].as_ref();
            let atts = &by_case[ci];
            if atts.is_empty() {
                continue;
            }
            g.case(&model, &c.params, case, pair, atts, out);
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

/// Each case's attempts, in obstacle order.
fn group_by_case<'a>(c: &CrossContext, outputs: &'a [CrossOutput]) -> Vec<Vec<&'a Attempt>> {
    let mut by_case: Vec<Vec<&Attempt>> = vec![Vec::new(); c.cases.len()];
    for (o, &(ci, _)) in outputs.iter().zip(&c.units) {
        by_case[ci].extend(o.attempts.iter());
    }
    by_case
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
        out: &mut StageOutput,
    ) {
        let mut case_nodes = 0;
        for at in atts {
            case_nodes += self.attempt(case, pair, at);
        }
        self.total_nodes += case_nodes;
        let reach = fence_reach(case, atts);
        let metric = METRIC_CASES
            .iter()
            .find(|(n, _)| *n == case.name)
            .map(|(_, k)| *k);
        let thesis = metric.map(|k| stage::thesis::value("qualitative", k));
        self.tables.summary(case, atts, reach, case_nodes, thesis);
        if let Some(k) = metric {
            out.metrics
                .push(stage::thesis::metric("qualitative", k, reach.up_to));
        }
        out.notes
            .push(notes::case_note(model, case, atts, reach, thesis, p));
        if atts
            .iter()
            .any(|a| case.obstacles[a.obstacle].height_mm.is_finite())
        {
            out.departures.push(Departure::new(
                "qualitative",
                format!("{}.highest_both_legs_mm", case.name),
                "chapter 8's crossing search, the highest fence crossed (lower ones crossed or \
                 not; 8.2 reports every fence up to h crossed)"
                    .into(),
                reach.both,
            ));
            out.departures.push(Departure::new(
                "qualitative",
                format!("{}.highest_one_leg_mm", case.name),
                "chapter 8's crossing search, at least one leg across".into(),
                reach.one,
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
            && let Some(first) = atts.first()
        {
            out.figures
                .push(figures::transfer_figure(model, case, first));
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
