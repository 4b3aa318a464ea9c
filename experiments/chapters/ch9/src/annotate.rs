//! Stage `annotate` (9.1, 9.2.1, 9.2.2): one unit per exemplar. Every state
//! of the crossing where the biped sees the obstacle gets its standard
//! successor; the gather labels each with its virtual evaluation function
//! (VEF) at the threshold θ and spans one box per non-zero VEF. The unit
//! also re-executes the exemplar with each outer parameter of its obstacle
//! changed, to find the obstacle space's dimensions. Figures 9.4, 9.5, 9.9.

use std::collections::{BTreeMap, BTreeSet};

use serde::{Deserialize, Serialize};

use model::base::rng::UnitRng;
use model::{Model, ModelParams, Obstacle, ObstacleKind, Terrain, Walker};
use skills::exemplars::Exemplar;
use skills::obstacle_space::{Adjuster, ObstacleBox};
use skills::obstacle_walk::{
    self, DIMS, DISTANCE, FOOT_HEIGHT, INNER, NormalWalk, OBSTACLE_HEIGHT, OBSTACLE_WIDTH,
    VirtualEvaluationArtifacts, coordinates, inner, standard_successor,
};
use skills::search::{SearchParams, Searcher, weights_for};
use skills::step_feedback::StepFeedback;
use skills::vef::Vef;
use stage::thesis::metric;
use stage::{
    Artifacts, Figure, Series, SeriesStyle, StageKey, StageOutput, Table, TypedStage, Value,
};

use crate::common::{chapter8_exemplars, kind_of, legend, placed, replays, survival, walks_start};
use crate::params::{EXPERIMENT_NAME, Inputs, VirtualEvaluationParams};

/// The kinds the boundary adjuster tests on (the obstacles of chapter 10).
const TEST_KINDS: [&str; 3] = ["fence", "step-up", "step-down"];

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AnnotateContext {
    pub model: ModelParams,
    pub search: SearchParams,
    /// The search's weights (the run's survival weights where it uses them).
    pub weights: [f64; 7],
    pub params: VirtualEvaluationParams,
    pub exemplars: Vec<Exemplar>,
    pub start: Option<Walker>,
    /// The walks' gait (the strong pair's first) under gaitfarm's
    /// controller, or why none was designed.
    pub gait: Result<StepFeedback, String>,
}

/// One state of an exemplar where the biped sees its obstacle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AnnotatedState {
    pub step: u32,
    pub slice: u32,
    pub coordinates: [f64; 9],
    /// The inner state of the actual successor and of the standard one.
    pub next: [f64; 5],
    pub standard: Option<[f64; 5]>,
    pub free: [f64; 3],
    pub support: [f64; 3],
}

/// 9.2.1's test of one outer parameter of one exemplar.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DimensionTest {
    pub dim: usize,
    /// Whether a change of it made the crossing not executable.
    pub breaks: bool,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AnnotateOutput {
    pub states: Vec<AnnotatedState>,
    /// Whether the exemplar replays as recorded.
    pub replays: bool,
    pub dimensions: Vec<DimensionTest>,
}

#[derive(Debug)]
pub struct Annotate;

impl TypedStage for Annotate {
    type Inputs = Inputs;
    type Context = AnnotateContext;
    type Output = AnnotateOutput;
    const KEY: StageKey = StageKey {
        experiment: EXPERIMENT_NAME,
        stage: "annotate",
    };

    fn prepare(m: &Inputs, a: &Artifacts) -> AnnotateContext {
        let mut exemplars = chapter8_exemplars(a);
        exemplars.extend(a.teacher.iter().flatten().cloned());
        let (start, gait) = walks_start(m, a);
        let search = m.searches[&m.virtual_evaluation.search].clone();
        AnnotateContext {
            gait,
            model: m.model.crossing(),
            weights: weights_for(&search.weights, survival(a)),
            search,
            params: m.virtual_evaluation.clone(),
            exemplars,
            start,
        }
    }

    fn units(c: &AnnotateContext) -> u64 {
        c.exemplars.len() as u64
    }

    fn run_unit(c: &AnnotateContext, unit: u64, _rng: &mut UnitRng) -> AnnotateOutput {
        let model = Model::new(c.model);
        let ex = &c.exemplars[unit as usize];
        let states = annotated_states(c, &model, ex);
        let ok = replays(&model, &ex.terrain, ex);
        let mut dimensions = Vec::new();
        if ok && let Some(o) = ex.terrain.obstacles.first() {
            dimensions = dimension_tests(&c.params, &model, ex, o);
        }
        AnnotateOutput {
            states,
            replays: ok,
            dimensions,
        }
    }

    fn gather(
        c: &AnnotateContext,
        outputs: Vec<AnnotateOutput>,
        a: &mut Artifacts,
        out: &mut StageOutput,
    ) {
        let p = &c.params;
        let theta = p.threshold;
        let (states, by_vef) = states_table(c, &outputs, theta);
        let functions = functions_table(c, &by_vef);
        let found: Vec<&Vef> = by_vef.keys().filter(|v| !v.is_normal()).collect();
        let sensitivity = thresholds_table(p, &outputs);
        let (dims_table, joined) = dimensions_table(c, &outputs);
        let dims = obstacle_space_dimensions(&joined);
        let initial = initial_boxes(&by_vef, p.min_states, &dims);
        out.metrics.push(metric(
            EXPERIMENT_NAME,
            "functions_found",
            found.len() as f64,
        ));
        out.notes.push(annotation_note(
            c,
            &outputs,
            &by_vef,
            &found,
            initial.len(),
            &joined,
        ));
        out.tables
            .extend([functions, sensitivity, dims_table, states]);
        out.figures.extend(annotation_figures(c, &outputs, theta));
        out.notes.push(walks_note(c));
        if let Some(v) = evaluation_artifacts(c, dims, initial) {
            a.virtual_evaluation = Some(v);
        }
    }
}

/// The states of `ex` where the biped sees its obstacle, each with its
/// actual and its standard successor.
fn annotated_states(c: &AnnotateContext, model: &Model, ex: &Exemplar) -> Vec<AnnotatedState> {
    let flat = Terrain::flat();
    let goal = skills::search::goal(&c.search, model, &flat, &ex.start);
    let searcher = Searcher::with_goal(model, &flat, &c.search, c.weights, goal);
    let mut states = Vec::new();
    for (k, step) in ex.steps.iter().enumerate() {
        for (i, pair) in step.states.windows(2).enumerate() {
            let coords = coordinates(model, &ex.terrain, &pair[0], &c.params.walk);
            if coords[DISTANCE] >= obstacle_walk::NO_OBSTACLE_M {
                continue; // away from the obstacle: the inner state space
            }
            states.push(AnnotatedState {
                step: k as u32,
                slice: i as u32,
                coordinates: coords,
                next: inner(&pair[1]),
                standard: standard_successor(&searcher, &pair[0]).map(|s| inner(&s)),
                free: pair[0].free_foot(model),
                support: pair[0].foot,
            });
        }
    }
    states
}

/// 9.2.1: whether changing each outer parameter of `o`, `ex`'s obstacle,
/// both ways makes `ex`'s recorded torques not executable.
fn dimension_tests(
    p: &VirtualEvaluationParams,
    model: &Model,
    ex: &Exemplar,
    o: &Obstacle,
) -> Vec<DimensionTest> {
    let mut dimensions = Vec::new();
    let (d, g) = (p.perturb_m, p.perturb_gradient);
    let mut tried: Vec<(usize, Vec<Obstacle>)> = vec![(
        DISTANCE,
        vec![Obstacle { x: o.x - d, ..*o }, Obstacle { x: o.x + d, ..*o }],
    )];
    let dh = if o.kind == ObstacleKind::Slope { g } else { d };
    if o.kind != ObstacleKind::Ditch {
        tried.push((
            OBSTACLE_HEIGHT,
            vec![
                Obstacle {
                    height: o.height - dh,
                    ..*o
                },
                Obstacle {
                    height: o.height + dh,
                    ..*o
                },
            ],
        ));
    }
    if matches!(o.kind, ObstacleKind::Ditch | ObstacleKind::Step) {
        tried.push((
            OBSTACLE_WIDTH,
            vec![
                Obstacle {
                    width: (o.width - d).max(0.0),
                    ..*o
                },
                Obstacle {
                    width: o.width + d,
                    ..*o
                },
            ],
        ));
    }
    for (dim, changed) in tried {
        let breaks = changed.into_iter().any(|o| {
            let terrain = Terrain { obstacles: vec![o] };
            !replays(model, &terrain, ex)
        });
        dimensions.push(DimensionTest { dim, breaks });
    }
    dimensions
}

/// The VEF of a state at threshold `t` (none without a standard successor).
fn vef_of(s: &AnnotatedState, t: f64) -> Option<Vef> {
    s.standard.map(|std| Vef::difference(&s.next, &std, t))
}

/// The annotated states carrying each VEF at θ, with their exemplars.
type ByVef<'a> = BTreeMap<Vef, Vec<(usize, &'a AnnotatedState)>>;

/// The annotation, state by state, and the states of each VEF at `theta`.
fn states_table<'a>(
    c: &AnnotateContext,
    outputs: &'a [AnnotateOutput],
    theta: f64,
) -> (Table, ByVef<'a>) {
    let mut states = Table::new(
        "virtual-evaluation-states",
        &[
            "exemplar",
            "kind",
            "step",
            "slice",
            "vef",
            "eta",
            "zeta",
            "theta",
            "psi",
            "phi",
            "foot_height_mm",
            "distance_mm",
            "free_x_mm",
            "free_z_mm",
        ],
    );
    let mut by_vef: ByVef<'a> = BTreeMap::new();
    for (e, (ex, o)) in c.exemplars.iter().zip(outputs).enumerate() {
        for s in &o.states {
            let v = vef_of(s, theta);
            let mut row = vec![
                Value::Text(ex.name.clone()),
                Value::Text(kind_of(ex)),
                Value::Int(i64::from(s.step)),
                Value::Int(i64::from(s.slice)),
                Value::Text(v.as_ref().map_or("none".into(), ToString::to_string)),
            ];
            row.extend(s.coordinates[..5].iter().map(|&x| Value::Float(x)));
            row.push(Value::Float(s.coordinates[FOOT_HEIGHT] * 1000.0));
            row.push(Value::Float(s.coordinates[DISTANCE] * 1000.0));
            row.push(Value::Float((s.free[0] - ex.beyond_x_m) * 1000.0));
            row.push(Value::Float(s.free[2] * 1000.0));
            states.push(row);
            if let Some(v) = v {
                by_vef.entry(v).or_default().push((e, s));
            }
        }
    }
    (states, by_vef)
}

/// The functions found: each VEF's states, exemplars, kinds and distances.
fn functions_table(c: &AnnotateContext, by_vef: &ByVef) -> Table {
    let mut functions = Table::new(
        "virtual-evaluation-functions",
        &[
            "vef",
            "states",
            "exemplars",
            "kinds",
            "distance_min_mm",
            "distance_max_mm",
            "boxed",
        ],
    );
    for (v, ss) in by_vef {
        let exs: BTreeSet<usize> = ss.iter().map(|(e, _)| *e).collect();
        let kinds: BTreeSet<String> = exs.iter().map(|&e| kind_of(&c.exemplars[e])).collect();
        let d = |f: fn(f64, f64) -> f64, init: f64| {
            1000.0
                * ss.iter()
                    .map(|(_, s)| s.coordinates[DISTANCE])
                    .fold(init, f)
        };
        functions.push(vec![
            Value::Text(v.to_string()),
            Value::Int(ss.len() as i64),
            Value::Int(exs.len() as i64),
            Value::Text(kinds.into_iter().collect::<Vec<_>>().join(" ")),
            Value::Float(d(f64::min, f64::INFINITY)),
            Value::Float(d(f64::max, f64::NEG_INFINITY)),
            Value::Text((!v.is_normal() && ss.len() as u64 >= c.params.min_states).to_string()),
        ]);
    }
    functions
}

/// How many functions other thresholds find.
fn thresholds_table(p: &VirtualEvaluationParams, outputs: &[AnnotateOutput]) -> Table {
    let theta = p.threshold;
    let mut sensitivity = Table::new(
        "virtual-evaluation-thresholds",
        &[
            "threshold_rad",
            "functions_found",
            "normal_states",
            "states",
        ],
    );
    let mut ts = p.thresholds_reported.clone();
    if !ts.contains(&theta) {
        ts.push(theta);
    }
    ts.sort_by(f64::total_cmp);
    for t in ts {
        let vs: Vec<Vef> = outputs
            .iter()
            .flat_map(|o| o.states.iter().filter_map(|s| vef_of(s, t)))
            .collect();
        let distinct: BTreeSet<&Vef> = vs.iter().filter(|v| !v.is_normal()).collect();
        sensitivity.push(vec![
            Value::Float(t),
            Value::Int(distinct.len() as i64),
            Value::Int(vs.iter().filter(|v| v.is_normal()).count() as i64),
            Value::Int(vs.len() as i64),
        ]);
    }
    sensitivity
}

/// 9.2.1: the dimensions, per obstacle kind, and the outer parameters
/// that join the obstacle space (those some change of which broke).
fn dimensions_table(c: &AnnotateContext, outputs: &[AnnotateOutput]) -> (Table, BTreeSet<usize>) {
    let mut dims_table = Table::new(
        "virtual-evaluation-dimensions",
        &[
            "kind",
            "parameter",
            "exemplars_tested",
            "broke",
            "in_obstacle_space",
        ],
    );
    let mut joined: BTreeSet<usize> = BTreeSet::new();
    let mut per_kind: BTreeMap<(String, usize), (u64, u64)> = BTreeMap::new();
    for (ex, o) in c.exemplars.iter().zip(outputs) {
        for t in &o.dimensions {
            let e = per_kind.entry((kind_of(ex), t.dim)).or_default();
            e.0 += 1;
            e.1 += u64::from(t.breaks);
            if t.breaks {
                joined.insert(t.dim);
            }
        }
    }
    for ((kind, dim), (tested, broke)) in &per_kind {
        dims_table.push(vec![
            Value::Text(kind.clone()),
            Value::Text(DIMS[*dim].into()),
            Value::Int(*tested as i64),
            Value::Int(*broke as i64),
            Value::Text((*broke > 0).to_string()),
        ]);
    }
    (dims_table, joined)
}

/// The obstacle space's dimensions: the inner state, the foot height and
/// the outer parameters `joined`.
fn obstacle_space_dimensions(joined: &BTreeSet<usize>) -> Vec<usize> {
    let mut dims: Vec<usize> = INNER.to_vec();
    dims.push(FOOT_HEIGHT);
    dims.extend(joined.iter().copied());
    dims
}

/// 9.2.2: one box per non-zero VEF over the obstacle space's dimensions.
fn initial_boxes(by_vef: &ByVef, min_states: u64, dims: &[usize]) -> Vec<ObstacleBox> {
    by_vef
        .iter()
        .filter(|(v, ss)| !v.is_normal() && ss.len() as u64 >= min_states)
        .map(|(v, ss)| {
            let pts: Vec<&[f64]> = ss.iter().map(|(_, s)| &s.coordinates[..]).collect();
            ObstacleBox::spanning(v.clone(), &pts, dims)
        })
        .collect()
}

/// The note of the annotation: its exemplars, states, functions, boxes
/// and dimensions.
fn annotation_note(
    c: &AnnotateContext,
    outputs: &[AnnotateOutput],
    by_vef: &ByVef,
    found: &[&Vef],
    boxes: usize,
    joined: &BTreeSet<usize>,
) -> String {
    let theta = c.params.threshold;
    let replayed = outputs.iter().filter(|o| o.replays).count();
    format!(
        "{} exemplars of chapter 8 and {} of the teacher give {} annotated states (where the \
         biped sees the obstacle); \
         at θ = {theta} rad they carry {} virtual evaluation functions besides the normal one \
         ({}), and {} of them get a box. {replayed} exemplars replay as recorded and were tested \
         for the obstacle space's dimensions, which are the inner state, the foot height and {}.",
        c.exemplars.iter().filter(|e| e.case != "teacher").count(),
        c.exemplars.iter().filter(|e| e.case == "teacher").count(),
        by_vef.values().map(Vec::len).sum::<usize>(),
        found.len(),
        found
            .iter()
            .map(ToString::to_string)
            .collect::<Vec<_>>()
            .join(", "),
        boxes,
        if joined.is_empty() {
            "no outer parameter".to_string()
        } else {
            joined
                .iter()
                .map(|&d| DIMS[d])
                .collect::<Vec<_>>()
                .join(", ")
        },
    )
}

/// The note of how the walks take their normal steps.
fn walks_note(c: &AnnotateContext) -> String {
    match (&c.gait, c.params.walk.normal) {
        (_, NormalWalk::Search) => {
            "The walks' normal steps are the search's (`walk.normal = \"search\"`).".into()
        }
        (Ok(_), NormalWalk::Controller) => "The walks' normal steps are the strong pair's first gait \
            under gaitfarm's controller where it holds the gait (designed from `[gaitfarm-control]`), \
            the search's otherwise."
            .into(),
        (Err(e), NormalWalk::Controller) => format!(
            "No controller for the walks' normal gait ({e}): the search walks every normal step."
        ),
    }
}

/// What the later stages read (none without a start): the start, the
/// gait, the obstacle space, its boxes before adjustment, the adjuster and
/// its test crossings.
fn evaluation_artifacts(
    c: &AnnotateContext,
    dims: Vec<usize>,
    initial: Vec<ObstacleBox>,
) -> Option<VirtualEvaluationArtifacts> {
    let p = &c.params;
    let start = c.start?;
    let model = Model::new(c.model);
    let test_courses = TEST_KINDS
        .iter()
        .flat_map(|kind| {
            p.test_positions_m
                .iter()
                .map(|&g| placed(p, &model, &start, kind, g))
        })
        .collect();
    Some(VirtualEvaluationArtifacts {
        start,
        gait: c.gait.clone().ok(),
        dims,
        adjuster: Adjuster::new(initial.clone(), p.min_steps())
            .with_compound_moves(p.compound_moves)
            .with_box_removal(p.remove_boxes)
            .with_overlap_cuts(p.overlap_cuts),
        initial,
        max_rounds: p.max_rounds,
        threshold: p.threshold,
        tests: test_courses,
        history: Vec::new(),
    })
}

/// Figures 9.4, 9.5 and 9.9: the free foot of the first exemplar of each
/// kind, coloured by the VEF its state carries, with the support foot.
fn annotation_figures(c: &AnnotateContext, outputs: &[AnnotateOutput], theta: f64) -> Vec<Figure> {
    let mut seen = BTreeSet::new();
    let mut figs = Vec::new();
    for (ex, o) in c.exemplars.iter().zip(outputs) {
        let kind = kind_of(ex);
        if o.states.is_empty() || !seen.insert(kind.clone()) {
            continue;
        }
        let ox = ex.beyond_x_m;
        let mut series: BTreeMap<String, Vec<(f64, f64)>> = BTreeMap::new();
        let mut support = Vec::new();
        for s in &o.states {
            let v = s.standard.map(|std| Vef::difference(&s.next, &std, theta));
            series
                .entry(legend(v.as_ref()))
                .or_default()
                .push(((s.free[0] - ox) * 1000.0, s.free[2] * 1000.0));
            support.push(((s.support[0] - ox) * 1000.0, s.support[2] * 1000.0));
        }
        let mut all = vec![Series::ground(&ex.terrain, ox, -80..=40)];
        all.extend(series.into_iter().map(|(label, points)| Series {
            label: format!("free foot, {label}"),
            style: SeriesStyle::Points,
            points,
        }));
        all.push(Series {
            label: "support foot".into(),
            style: SeriesStyle::Squares,
            points: support,
        });
        figs.push(Figure {
            name: format!("virtual-evaluation-annotated-{kind}"),
            title: format!(
                "Figures 9.4, 9.5, 9.9: the VEFs of an exemplar ({}, {}), θ = {theta} rad",
                ex.obstacle, ex.name
            ),
            x_label: "x, mm from where the obstacle is crossed".into(),
            y_label: "height, mm".into(),
            series: all,
        });
    }
    figs
}
