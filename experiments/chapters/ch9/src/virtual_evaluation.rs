//! Chapter 9's experiment: from chapter 8's crossings to a generic
//! ability to cross obstacles.
//!
//! 1. `annotate` (9.1, 9.2.1, 9.2.2): one unit per exemplar. Every state
//!    of the crossing where the biped sees the obstacle gets its standard
//!    successor; the gather labels each with its virtual evaluation
//!    function (VEF) at the threshold θ and spans one box per non-zero VEF.
//!    The unit also re-executes the exemplar with each outer parameter of
//!    its obstacle changed, to find the obstacle space's dimensions.
//! 2. `adjust` (9.2.3, 9.2.4): the boundary adjuster, one round per stage
//!    round; each round's units are its candidate box sets, each walking
//!    the test crossings in order until it has walked them all or can no
//!    longer reach the score it needs; its score the number that succeed.
//! 3. `crossings` (9.4): steps up and down, fences, trenches and slopes,
//!    walked by the normal walk alone, with the boxes before adjustment
//!    and with them after.

use std::collections::{BTreeMap, BTreeSet};

use serde::{Deserialize, Serialize};

use model::base::check::Checker;
use model::base::rng::UnitRng;
use model::{Command, Model, ModelParams, Obstacle, ObstacleKind, Terrain, Walker};
use skills::exemplars::Exemplar;
use skills::gaits::execute;
use skills::obstacle_space::{
    Adjuster, BoundEntry, BoxEntry, OBSTACLE_SPACES_FILE, OBSTACLE_SPACES_FORMAT, ObstacleBox,
    ObstacleSpaces,
};
use skills::obstacle_walk::{
    self, Course, CourseWalk, DIMS, DISTANCE, FOOT_HEIGHT, INNER, NormalWalk, OBSTACLE_HEIGHT,
    OBSTACLE_WIDTH, VirtualEvaluationArtifacts, WalkParams, WalkSetup, coordinates, inner,
    standard_successor,
};
use skills::search::{SearchParams, Searcher, weights_for};
use skills::step_feedback::{GaitfarmControlParams, StepFeedback};
use skills::vef::Vef;
use stage::thesis::metric;
use stage::{
    Artifacts, Document, Experiment, Figure, Series, SeriesStyle, StageKey, StageOutput, Table,
    TypedStage, Value, erase,
};

pub use super::teacher::TeacherParams;

const EXPERIMENT_NAME: &str = "virtual-evaluation";

/// The experiment's parameters (`[virtual-evaluation]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case", default)]
pub struct VirtualEvaluationParams {
    /// The normal search (one of `[searches]`).
    pub search: String,
    /// θ of the qualitative difference, rad (the thesis does not print it).
    pub threshold: f64,
    /// Thresholds whose VEF counts are reported beside θ's.
    pub thresholds_reported: Vec<f64>,
    /// A VEF gets a box when at least this many states carry it.
    pub min_states: u64,
    /// How the walker sees and walks.
    pub walk: WalkParams,
    /// 9.2.1: how far a distance, height or width is changed, m.
    pub perturb_m: f64,
    /// 9.2.1: how far a slope's gradient is changed.
    pub perturb_gradient: f64,
    /// The least move of a bound: angles (rad), heights (m), distances (m).
    pub min_step_rad: f64,
    pub min_step_height_m: f64,
    pub min_step_distance_m: f64,
    /// 9.2.3: the test obstacles of each kind (fence, step up, step down),
    /// as gaps ahead of the front foot, m. The thesis used 3.
    pub test_positions_m: Vec<f64>,
    /// The most rounds the boundary adjuster may take.
    pub max_rounds: u64,
    /// Whether the adjuster also tries, each round, every move of the last
    /// round that scored as well as the one kept, at once (gaitfarm's).
    pub compound_moves: bool,
    /// 9.4: where steps up, steps down and trenches are placed, m ahead of
    /// the front foot (5 positions over 5-50 mm).
    pub positions_m: Vec<f64>,
    /// 9.4: fences at this many random positions in 5-50 mm.
    pub random_fences: u64,
    pub step_height_m: f64,
    pub fence_height_m: f64,
    pub trench_width_m: f64,
    /// 9.4.3: slopes of increasing gradient (1.2 is the thesis's 120%).
    pub slope_gradients: Vec<f64>,
    /// A walk succeeds when both feet stand this far beyond the obstacle, m.
    pub goal_margin_m: f64,
    /// 9.1's teacher, for the kinds chapter 8 crossed none of.
    pub teacher: TeacherParams,
}

impl Default for VirtualEvaluationParams {
    fn default() -> Self {
        VirtualEvaluationParams {
            search: "gaitfarm".into(),
            threshold: 0.03,
            thresholds_reported: vec![0.01, 0.02, 0.03, 0.05],
            min_states: 1,
            walk: WalkParams::default(),
            perturb_m: 0.002,
            perturb_gradient: 0.05,
            min_step_rad: 0.005,
            min_step_height_m: 0.0005,
            min_step_distance_m: 0.001,
            test_positions_m: vec![0.008, 0.022, 0.036],
            max_rounds: 100,
            compound_moves: true,
            positions_m: vec![0.005, 0.01625, 0.0275, 0.03875, 0.05],
            random_fences: 5,
            step_height_m: 0.01,
            fence_height_m: 0.01,
            trench_width_m: 0.005,
            slope_gradients: vec![0.2, 0.5, 0.8, 1.0, 1.2, 1.5, 2.0],
            goal_margin_m: 0.02,
            teacher: TeacherParams::default(),
        }
    }
}

impl VirtualEvaluationParams {
    pub fn check(&self, c: &mut Checker, searches: &BTreeMap<String, SearchParams>) {
        c.custom(
            "search",
            searches.contains_key(&self.search),
            &format!("`{}` is not one of the searches", self.search),
        );
        c.real("threshold", self.threshold, 0.0, 1.0);
        for (i, t) in self.thresholds_reported.iter().enumerate() {
            c.real(&format!("thresholds-reported[{i}]"), *t, 0.0, 1.0);
        }
        c.count("min-states", self.min_states, 1, 1_000_000);
        c.section("walk", |c| self.walk.check(c));
        c.real("perturb-m", self.perturb_m, 0.0, 0.1);
        c.real("perturb-gradient", self.perturb_gradient, 0.0, 1.0);
        c.real("min-step-rad", self.min_step_rad, 1e-6, 1.0);
        c.real("min-step-height-m", self.min_step_height_m, 1e-6, 0.1);
        c.real("min-step-distance-m", self.min_step_distance_m, 1e-6, 0.1);
        c.count(
            "test-positions-m",
            self.test_positions_m.len() as u64,
            1,
            100,
        );
        for (i, g) in self.test_positions_m.iter().enumerate() {
            c.real(&format!("test-positions-m[{i}]"), *g, 0.0, 0.5);
        }
        c.count("max-rounds", self.max_rounds, 1, 10_000);
        for (i, g) in self.positions_m.iter().enumerate() {
            c.real(&format!("positions-m[{i}]"), *g, 0.0, 0.5);
        }
        c.count("random-fences", self.random_fences, 0, 1000);
        c.real("step-height-m", self.step_height_m, 0.0, 0.1);
        c.real("fence-height-m", self.fence_height_m, 0.0, 0.1);
        c.real("trench-width-m", self.trench_width_m, 0.0, 0.1);
        for (i, g) in self.slope_gradients.iter().enumerate() {
            c.real(&format!("slope-gradients[{i}]"), *g, -10.0, 10.0);
        }
        c.real("goal-margin-m", self.goal_margin_m, 0.0, 1.0);
        c.section("teacher", |c| self.teacher.check(c));
    }

    fn min_steps(&self) -> Vec<f64> {
        (0..DIMS.len())
            .map(|d| match d {
                _ if INNER.contains(&d) => self.min_step_rad,
                FOOT_HEIGHT | OBSTACLE_HEIGHT | OBSTACLE_WIDTH => self.min_step_height_m,
                _ => self.min_step_distance_m,
            })
            .collect()
    }
}

/// What `virtual-evaluation` reads of the manifest (the catalogue builds it).
#[derive(Debug, Clone, PartialEq)]
pub struct Inputs {
    pub model: ModelParams,
    pub searches: BTreeMap<String, SearchParams>,
    pub virtual_evaluation: VirtualEvaluationParams,
    /// The design of gaitfarm's controller, which holds the walks' gait.
    pub gaitfarm_control: GaitfarmControlParams,
}

impl Default for Inputs {
    fn default() -> Self {
        Inputs {
            model: ModelParams::default(),
            searches: skills::search::default_searches(),
            virtual_evaluation: VirtualEvaluationParams::default(),
            gaitfarm_control: GaitfarmControlParams::default(),
        }
    }
}

pub(super) fn course(kind: &str, o: Obstacle, margin: f64, name: String) -> Course {
    Course {
        name,
        kind: kind.into(),
        goal_x: o.beyond_x() + margin,
        terrain: Terrain { obstacles: vec![o] },
    }
}

/// The front foot of `start`, world x.
fn front(model: &Model, start: &Walker) -> f64 {
    start.foot[0].max(start.free_foot(model)[0])
}

fn obstacle(kind: ObstacleKind, x: f64, height: f64, width: f64) -> Obstacle {
    Obstacle {
        kind,
        x,
        height,
        width,
    }
}

/// A test or trial obstacle of `kind` `gap` ahead of the front foot.
pub(super) fn placed(
    p: &VirtualEvaluationParams,
    model: &Model,
    start: &Walker,
    kind: &str,
    gap: f64,
) -> Course {
    let x = front(model, start) + gap;
    let mm = gap * 1000.0;
    let (o, name) = match kind {
        "fence" => (
            obstacle(ObstacleKind::Wall, x, p.fence_height_m, 0.0),
            format!("fence {} mm at {mm:.1} mm", p.fence_height_m * 1000.0),
        ),
        "step-up" => (
            obstacle(ObstacleKind::Step, x, p.step_height_m, 1.0),
            format!("step up {} mm at {mm:.1} mm", p.step_height_m * 1000.0),
        ),
        "step-down" => (
            obstacle(ObstacleKind::Step, x, -p.step_height_m, 1.0),
            format!("step down {} mm at {mm:.1} mm", p.step_height_m * 1000.0),
        ),
        "trench" => (
            obstacle(ObstacleKind::Ditch, x, 0.0, p.trench_width_m),
            format!("trench {} mm at {mm:.1} mm", p.trench_width_m * 1000.0),
        ),
        _ => unreachable!("obstacle kinds are listed here"),
    };
    course(kind, o, p.goal_margin_m, name)
}

/// Chapter 8's exemplars.
pub(super) fn chapter8_exemplars(a: &Artifacts) -> Vec<Exemplar> {
    a.qualitative
        .as_ref()
        .and_then(|q| q.exemplars.as_ref())
        .map(|l| l.exemplars.clone())
        .unwrap_or_default()
}

/// Where this experiment's walks start (chapter 8's strong pair's start),
/// and the gait they walk under gaitfarm's controller where it holds it
/// (that pair's first gait), or why there is none.
pub(super) fn walks_start(
    m: &Inputs,
    a: &Artifacts,
) -> (Option<Walker>, Result<StepFeedback, String>) {
    let q = a.qualitative.as_ref();
    let pair = q.and_then(|q| q.pairs.iter().flatten().next());
    let start = pair
        .map(|p| Walker::at_origin(p.start))
        .or_else(|| chapter8_exemplars(a).first().map(|e| e.start));
    let gait = match pair {
        Some(p) => skills::step_feedback::design(
            &Model::new(m.model.crossing()),
            &p.first_gait(),
            &m.gaitfarm_control,
        )
        .map(|d| d.feedback),
        None => Err("chapter 8 made no strong pair".into()),
    };
    (start, gait)
}

/// The kinds the boundary adjuster tests on (the obstacles of chapter 10).
const TEST_KINDS: [&str; 3] = ["fence", "step-up", "step-down"];

// ---------------------------------------------------------------- annotate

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

/// Whether `ex`'s recorded torques execute on `terrain` from its start.
pub(super) fn replays(model: &Model, terrain: &Terrain, ex: &Exemplar) -> bool {
    let mut w = ex.start;
    for step in &ex.steps {
        let commands: Vec<Command> = step.commands.iter().map(|&u| Command { u }).collect();
        match execute(model, terrain, &w, &commands) {
            Ok(end) => w = end,
            Err(_) => return false,
        }
    }
    w.exchange(model).posture_failure(model, terrain).is_none()
}

/// The obstacle kind of an exemplar, as the tables name it.
pub(super) fn kind_of(ex: &Exemplar) -> String {
    match ex.terrain.obstacles.first() {
        Some(o) => match o.kind {
            ObstacleKind::Wall => "fence".into(),
            ObstacleKind::Ditch => "trench".into(),
            ObstacleKind::Step if o.height >= 0.0 => "step-up".into(),
            ObstacleKind::Step => "step-down".into(),
            ObstacleKind::Slope => "slope".into(),
        },
        None => "none".into(),
    }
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
        let flat = Terrain::flat();
        let goal = skills::search::goal(&c.search, &model, &flat, &ex.start);
        let searcher = Searcher::with_goal(&model, &flat, &c.search, c.weights, goal);
        let mut states = Vec::new();
        for (k, step) in ex.steps.iter().enumerate() {
            for (i, pair) in step.states.windows(2).enumerate() {
                let coords = coordinates(&model, &ex.terrain, &pair[0], &c.params.walk);
                if coords[DISTANCE] >= obstacle_walk::NO_OBSTACLE_M {
                    continue; // away from the obstacle: the inner state space
                }
                states.push(AnnotatedState {
                    step: k as u32,
                    slice: i as u32,
                    coordinates: coords,
                    next: inner(&pair[1]),
                    standard: standard_successor(&searcher, &pair[0]).map(|s| inner(&s)),
                    free: pair[0].free_foot(&model),
                    support: pair[0].foot,
                });
            }
        }
        let ok = replays(&model, &ex.terrain, ex);
        let mut dimensions = Vec::new();
        if ok && let Some(o) = ex.terrain.obstacles.first() {
            let (d, g) = (c.params.perturb_m, c.params.perturb_gradient);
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
                    !replays(&model, &terrain, ex)
                });
                dimensions.push(DimensionTest { dim, breaks });
            }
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
        let vef_of =
            |s: &AnnotatedState, t: f64| s.standard.map(|std| Vef::difference(&s.next, &std, t));
        // The annotation, state by state.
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
        let mut by_vef: BTreeMap<Vef, Vec<(usize, &AnnotatedState)>> = BTreeMap::new();
        for (e, (ex, o)) in c.exemplars.iter().zip(&outputs).enumerate() {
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
        // The functions found.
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
        let found: Vec<&Vef> = by_vef.keys().filter(|v| !v.is_normal()).collect();
        for (v, ss) in &by_vef {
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
                Value::Text((!v.is_normal() && ss.len() as u64 >= p.min_states).to_string()),
            ]);
        }
        // How many functions other thresholds find.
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
        // 9.2.1: the dimensions, per obstacle kind.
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
        for (ex, o) in c.exemplars.iter().zip(&outputs) {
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
        let mut dims: Vec<usize> = INNER.to_vec();
        dims.push(FOOT_HEIGHT);
        dims.extend(joined.iter().copied());
        // 9.2.2: one box per non-zero VEF over the obstacle space's dimensions.
        let initial: Vec<ObstacleBox> = by_vef
            .iter()
            .filter(|(v, ss)| !v.is_normal() && ss.len() as u64 >= p.min_states)
            .map(|(v, ss)| {
                let pts: Vec<&[f64]> = ss.iter().map(|(_, s)| &s.coordinates[..]).collect();
                ObstacleBox::spanning(v.clone(), &pts, &dims)
            })
            .collect();
        out.metrics.push(metric(
            EXPERIMENT_NAME,
            "functions_found",
            found.len() as f64,
        ));
        let replayed = outputs.iter().filter(|o| o.replays).count();
        out.notes.push(format!(
            "{} exemplars of chapter 8 and {} of the teacher give {} annotated states (where the \
             biped sees the obstacle); \
             at θ = {theta} rad they carry {} virtual evaluation functions besides the normal one \
             ({}), and {} of them get a box. {replayed} exemplars replay as recorded and were tested \
             for the obstacle space's dimensions, which are the inner state, the foot height and {}.",
            c.exemplars.iter().filter(|e| e.case != "teacher").count(),
            c.exemplars.iter().filter(|e| e.case == "teacher").count(),
            by_vef.values().map(Vec::len).sum::<usize>(),
            found.len(),
            found.iter().map(ToString::to_string).collect::<Vec<_>>().join(", "),
            initial.len(),
            if joined.is_empty() {
                "no outer parameter".to_string()
            } else {
                joined.iter().map(|&d| DIMS[d]).collect::<Vec<_>>().join(", ")
            },
        ));
        out.tables
            .extend([functions, sensitivity, dims_table, states]);
        out.figures.extend(annotation_figures(c, &outputs, theta));
        out.notes.push(match (&c.gait, p.walk.normal) {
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
        });
        let Some(start) = c.start else {
            return;
        };
        let model = Model::new(c.model);
        let tests = TEST_KINDS
            .iter()
            .flat_map(|kind| {
                p.test_positions_m
                    .iter()
                    .map(|&g| placed(p, &model, &start, kind, g))
            })
            .collect();
        a.virtual_evaluation = Some(VirtualEvaluationArtifacts {
            start,
            gait: c.gait.clone().ok(),
            dims,
            adjuster: Adjuster::new(initial.clone(), p.min_steps())
                .with_compound_moves(p.compound_moves),
            initial,
            max_rounds: p.max_rounds,
            threshold: p.threshold,
            tests,
            history: Vec::new(),
        });
    }
}

/// The label of a slice chosen under `vef` in the figures' legends.
fn legend(v: Option<&Vef>) -> String {
    match v {
        None => "normal (00000)".into(),
        Some(v) if v.is_normal() => "normal (00000)".into(),
        Some(v) => v.to_string(),
    }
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

// ------------------------------------------------------------------ adjust

/// How this experiment's units walk: the crossing model, the normal
/// search with the run's survival weights, θ and the walker's settings.
pub(super) fn walk_setup(
    m: &Inputs,
    a: &Artifacts,
    v: Option<&VirtualEvaluationArtifacts>,
) -> WalkSetup {
    let search = m.searches[&m.virtual_evaluation.search].clone();
    WalkSetup {
        model: m.model.crossing(),
        weights: weights_for(&search.weights, survival(a)),
        search,
        theta: m.virtual_evaluation.threshold,
        params: m.virtual_evaluation.walk,
        start: v.map(|v| v.start),
        gait: v.and_then(|v| v.gait.clone()),
    }
}

/// The run's survival weights of the inner state (ones without chapter 5).
fn survival(a: &Artifacts) -> [f64; 7] {
    a.weights.as_ref().map_or([1.0; 7], |w| w.inner7())
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AdjustContext {
    pub walk: WalkSetup,
    pub candidates: Vec<Vec<ObstacleBox>>,
    pub tests: Vec<Course>,
    /// The least score a candidate needs ([`Adjuster::needed`]).
    pub needed: u64,
}

/// One candidate's test crossings: how many it crossed of those it walked
/// (it stops when it can no longer reach the score it needs, so a score
/// below that is a lower bound).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Scored {
    pub score: u64,
    pub walked: u64,
}

#[derive(Debug)]
pub struct Adjust;

impl TypedStage for Adjust {
    type Inputs = Inputs;
    type Context = AdjustContext;
    type Output = Scored;
    const KEY: StageKey = StageKey {
        experiment: EXPERIMENT_NAME,
        stage: "adjust",
    };
    const REPEATS: bool = true;

    fn prepare(m: &Inputs, a: &Artifacts) -> AdjustContext {
        let v = a.virtual_evaluation.as_ref();
        AdjustContext {
            walk: walk_setup(m, a, v),
            candidates: v.map(|v| v.adjuster.candidates()).unwrap_or_default(),
            tests: v.map(|v| v.tests.clone()).unwrap_or_default(),
            needed: v.map_or(0, |v| v.adjuster.needed()),
        }
    }

    fn units(c: &AdjustContext) -> u64 {
        c.candidates.len() as u64
    }

    /// One candidate's test crossings, in order, until it has crossed them
    /// all or can no longer reach `needed`.
    fn run_unit(c: &AdjustContext, unit: u64, _rng: &mut UnitRng) -> Scored {
        let model = Model::new(c.walk.model);
        let set = &c.candidates[unit as usize];
        let n = c.tests.len() as u64;
        let mut s = Scored {
            score: 0,
            walked: 0,
        };
        for course in &c.tests {
            if s.score + (n - s.walked) < c.needed {
                break;
            }
            s.walked += 1;
            s.score += u64::from(
                c.walk
                    .walk(&model, &course.terrain, set, course.goal_x)
                    .crossed(),
            );
        }
        s
    }

    fn again(a: &Artifacts) -> bool {
        a.virtual_evaluation
            .as_ref()
            .is_some_and(|v| !v.adjuster.done() && v.adjuster.rounds < v.max_rounds)
    }

    fn gather(c: &AdjustContext, outputs: Vec<Scored>, a: &mut Artifacts, out: &mut StageOutput) {
        let Some(v) = a.virtual_evaluation.as_mut() else {
            return;
        };
        if !c.candidates.is_empty() {
            let scores: Vec<u64> = outputs.iter().map(|s| s.score).collect();
            v.adjuster.advance(&scores);
            v.history.push([
                c.candidates.len() as u64,
                scores.iter().copied().max().unwrap_or(0),
                v.adjuster.boxes.len() as u64,
                outputs.iter().map(|s| s.walked).sum(),
            ]);
        }
        if Self::again(a) {
            return;
        }
        let v = a.virtual_evaluation.as_ref().expect("checked above");
        adjusted_outputs(v, out);
    }
}

fn bound_text(b: &ObstacleBox) -> String {
    b.bounds
        .iter()
        .map(|x| {
            let (scale, unit) = match x.dim {
                FOOT_HEIGHT | DISTANCE | OBSTACLE_WIDTH => (1000.0, " mm"),
                OBSTACLE_HEIGHT => (1000.0, " mm"),
                _ => (1.0, ""),
            };
            format!(
                "{:.3}{unit} ≥ {} ≥ {:.3}{unit}",
                x.hi * scale,
                DIMS[x.dim],
                x.lo * scale
            )
        })
        .collect::<Vec<_>>()
        .join("; ")
}

/// The tables, note and file of the adjusted boxes.
fn adjusted_outputs(v: &VirtualEvaluationArtifacts, out: &mut StageOutput) {
    let mut boxes = Table::new(
        "virtual-evaluation-boxes",
        &["when", "vef", "planes", "bounds"],
    );
    for (when, set) in [("before", &v.initial), ("after", &v.adjuster.boxes)] {
        for b in set {
            boxes.push(vec![
                Value::Text(when.into()),
                Value::Text(b.vef.to_string()),
                Value::Int(2 * b.bounds.len() as i64),
                Value::Text(bound_text(b)),
            ]);
        }
    }
    // 9.4.1's boxes, as the thesis prints them (distances and heights in mm).
    for (when, vef, planes, bounds) in [
        (
            "thesis-before",
            "(000+0)",
            14,
            "42 ≥ distance ≥ -34 mm; 7.3 ≥ foot-height ≥ -1.0 mm; 0.04 ≥ eta ≥ -0.11; 0.12 ≥ zeta ≥ \
             -0.04; 0.01 ≥ theta ≥ -0.11; 0.16 ≥ psi ≥ 0.04; -0.05 ≥ phi ≥ -0.12",
        ),
        (
            "thesis-after",
            "(000+0)",
            4,
            "25 ≥ distance ≥ -6 mm; -0.04 ≥ eta ≥ -0.11",
        ),
        (
            "thesis-before",
            "(000-0)",
            14,
            "9 ≥ distance ≥ -34 mm; 1.6 ≥ foot-height ≥ -1.6 mm; 0.02 ≥ eta ≥ -0.08; 0.07 ≥ zeta ≥ \
             0.01; 0.01 ≥ theta ≥ -0.11; 0.1 ≥ psi ≥ -0.03; -0.11 ≥ phi ≥ -0.12",
        ),
        ("thesis-after", "(000-0)", 2, "-6 ≥ distance ≥ -34 mm"),
    ] {
        boxes.push(vec![
            Value::Text(when.into()),
            Value::Text(vef.into()),
            Value::Int(planes),
            Value::Text(bounds.into()),
        ]);
    }
    let mut rounds = Table::new(
        "virtual-evaluation-rounds",
        &[
            "round",
            "candidates",
            "units",
            "best_score",
            "tests",
            "boxes",
            "test_walks",
        ],
    );
    for (i, [cands, best, nboxes, walks]) in v.history.iter().enumerate() {
        rounds.push(vec![
            Value::Int(i as i64 + 1),
            Value::Int(*cands as i64),
            Value::Int(*cands as i64),
            Value::Int(*best as i64),
            Value::Int(v.tests.len() as i64),
            Value::Int(*nboxes as i64),
            Value::Int(*walks as i64),
        ]);
    }
    out.notes.push(format!(
        "The boundary adjuster took {} rounds ({}) with {} test crossings per candidate ({} walked: \
         a candidate stops at the failure that leaves it short of the score it needs); its boxes \
         score {} of {} and are {} box(es) after adjustment (from {}).",
        v.adjuster.rounds,
        if v.adjuster.done() {
            "converged"
        } else {
            "stopped at `max-rounds`"
        },
        v.tests.len(),
        v.history.iter().map(|h| h[3]).sum::<u64>(),
        v.adjuster.score.unwrap_or(0),
        v.tests.len(),
        v.adjuster.boxes.len(),
        v.initial.len(),
    ));
    out.tables.extend([boxes, rounds]);
    out.documents.push(Document {
        name: OBSTACLE_SPACES_FILE.into(),
        text: obstacle_spaces(v).to_toml(),
    });
}

/// The file of the adjusted boxes.
fn obstacle_spaces(v: &VirtualEvaluationArtifacts) -> ObstacleSpaces {
    ObstacleSpaces {
        format: OBSTACLE_SPACES_FORMAT,
        dimensions: DIMS.iter().map(|d| (*d).to_owned()).collect(),
        threshold_rad: v.threshold,
        rounds: v.adjuster.rounds,
        converged: v.adjuster.done(),
        boxes: v
            .adjuster
            .boxes
            .iter()
            .map(|b| BoxEntry {
                vef: b.vef.to_string(),
                bounds: b
                    .bounds
                    .iter()
                    .map(|x| BoundEntry {
                        dimension: DIMS[x.dim].into(),
                        min: x.lo,
                        max: x.hi,
                    })
                    .collect(),
            })
            .collect(),
    }
}

// --------------------------------------------------------------- crossings

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CrossingsContext {
    pub walk: WalkSetup,
    pub params: VirtualEvaluationParams,
    pub before: Vec<ObstacleBox>,
    pub after: Vec<ObstacleBox>,
    /// One entry per trial: its kind and where (m) or how steep.
    pub trials: Vec<(String, f64)>,
}

/// 9.4.3: a slope starts this far ahead of the front foot, m, and is
/// crossed when both feet stand `SLOPE_GOAL_M` up it (slopes never end).
const SLOPE_GAP_M: f64 = 0.02;
const SLOPE_GOAL_M: f64 = 0.03;

/// The three ways each course is walked.
pub const VARIANTS: [&str; 3] = ["normal-search", "boxes-before", "boxes-after"];

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CrossingsOutput {
    pub course: Course,
    pub walks: Vec<CourseWalk>,
}

#[derive(Debug)]
pub struct Crossings;

impl TypedStage for Crossings {
    type Inputs = Inputs;
    type Context = CrossingsContext;
    type Output = CrossingsOutput;
    const KEY: StageKey = StageKey {
        experiment: EXPERIMENT_NAME,
        stage: "crossings",
    };

    fn prepare(m: &Inputs, a: &Artifacts) -> CrossingsContext {
        let v = a.virtual_evaluation.as_ref();
        let p = &m.virtual_evaluation;
        let mut trials = Vec::new();
        if v.is_some() {
            for kind in ["step-up", "step-down"] {
                trials.extend(p.positions_m.iter().map(|&g| (kind.to_string(), g)));
            }
            trials.extend((0..p.random_fences).map(|_| ("fence".to_string(), f64::NAN)));
            trials.extend(p.slope_gradients.iter().map(|&g| ("slope".to_string(), g)));
            trials.extend(p.positions_m.iter().map(|&g| ("trench".to_string(), g)));
        }
        CrossingsContext {
            walk: walk_setup(m, a, v),
            params: p.clone(),
            before: v.map(|v| v.initial.clone()).unwrap_or_default(),
            after: v.map(|v| v.adjuster.boxes.clone()).unwrap_or_default(),
            trials,
        }
    }

    fn units(c: &CrossingsContext) -> u64 {
        c.trials.len() as u64
    }

    fn run_unit(c: &CrossingsContext, unit: u64, rng: &mut UnitRng) -> CrossingsOutput {
        use rand::Rng;
        let model = Model::new(c.walk.model);
        let start = c.walk.start.expect("units exist only with a start");
        let p = &c.params;
        let (kind, at) = &c.trials[unit as usize];
        let course = match kind.as_str() {
            "fence" => placed(p, &model, &start, kind, rng.random_range(0.005..=0.05)),
            "slope" => {
                let x = front(&model, &start) + SLOPE_GAP_M;
                let o = obstacle(ObstacleKind::Slope, x, *at, 0.0);
                Course {
                    name: format!("slope {:.0}%", at * 100.0),
                    kind: kind.clone(),
                    goal_x: x + SLOPE_GOAL_M,
                    terrain: Terrain { obstacles: vec![o] },
                }
            }
            _ => placed(p, &model, &start, kind, *at),
        };
        let walks = [&[][..], &c.before[..], &c.after[..]]
            .iter()
            .map(|boxes| c.walk.walk(&model, &course.terrain, boxes, course.goal_x))
            .collect();
        CrossingsOutput { course, walks }
    }

    fn gather(
        c: &CrossingsContext,
        outputs: Vec<CrossingsOutput>,
        _a: &mut Artifacts,
        out: &mut StageOutput,
    ) {
        let mut table = Table::new(
            "virtual-evaluation-crossings",
            &[
                "course",
                "kind",
                "variant",
                "end",
                "crossed",
                "backtracks",
                "steps",
                "vef_slices",
                "unmatched",
            ],
        );
        let mut crossed: BTreeMap<(String, usize), (u64, u64)> = BTreeMap::new();
        for o in &outputs {
            for (k, w) in o.walks.iter().enumerate() {
                table.push(vec![
                    Value::Text(o.course.name.clone()),
                    Value::Text(o.course.kind.clone()),
                    Value::Text(VARIANTS[k].into()),
                    Value::Text(w.end.name().into()),
                    Value::Int(i64::from(w.crossed())),
                    Value::Int(w.backtracks as i64),
                    Value::Int(w.steps as i64),
                    Value::Int(w.vef_slices as i64),
                    Value::Int(w.unmatched as i64),
                ]);
                let e = crossed.entry((o.course.kind.clone(), k)).or_default();
                e.0 += u64::from(w.crossed());
                e.1 += 1;
            }
        }
        let mut summary = Table::new(
            "virtual-evaluation-summary",
            &["kind", "normal_search", "boxes_before", "boxes_after", "of"],
        );
        let kinds: BTreeSet<&String> = crossed.keys().map(|(k, _)| k).collect();
        for kind in kinds {
            let get = |v: usize| crossed.get(&(kind.clone(), v)).copied().unwrap_or((0, 0));
            summary.push(vec![
                Value::Text(kind.clone()),
                Value::Int(get(0).0 as i64),
                Value::Int(get(1).0 as i64),
                Value::Int(get(2).0 as i64),
                Value::Int(get(2).1 as i64),
            ]);
        }
        for (kind, key) in [
            ("step-up", "steps_up_crossed"),
            ("step-down", "steps_down_crossed"),
            ("fence", "fences_crossed"),
            ("trench", "trenches_crossed"),
        ] {
            // A count of courses, as the thesis reports it ("all 5").
            if let Some(&(hits, _)) = crossed.get(&(kind.to_string(), 2)) {
                out.metrics.push(metric(EXPERIMENT_NAME, key, hits as f64));
            }
        }
        // 9.4.3: the steepest slope the normal search crosses, below the
        // first it does not.
        let mut slopes: Vec<(f64, bool)> = c
            .trials
            .iter()
            .zip(&outputs)
            .filter(|((k, _), _)| k == "slope")
            .map(|((_, g), o)| (*g, o.walks[0].crossed()))
            .collect();
        slopes.sort_by(|a, b| a.0.total_cmp(&b.0));
        if !slopes.is_empty() {
            let limit = slopes
                .iter()
                .take_while(|(_, ok)| *ok)
                .last()
                .map_or(0.0, |(g, _)| *g);
            out.metrics
                .push(metric(EXPERIMENT_NAME, "slope_limit", limit));
        }
        out.tables.extend([summary, table]);
        for kind in ["step-up", "step-down", "fence", "trench", "slope"] {
            let walks: Vec<&CrossingsOutput> =
                outputs.iter().filter(|o| o.course.kind == kind).collect();
            if !walks.is_empty() {
                out.figures.push(crossing_figure(kind, &walks, &c.after));
            }
        }
    }
}

/// Height between the stacked walks of one figure, mm.
const STACK_MM: f64 = 40.0;

/// Figures 9.6, 9.7, 9.10, 9.11, 9.12: the free foot's dots of every walk
/// of one kind (with the adjusted boxes), one walk above the other,
/// coloured by the VEF in use; the support foot marked.
fn crossing_figure(kind: &str, walks: &[&CrossingsOutput], boxes: &[ObstacleBox]) -> Figure {
    let mut series: BTreeMap<String, Vec<(f64, f64)>> = BTreeMap::new();
    let mut support = Vec::new();
    let mut grounds = Vec::new();
    for (i, o) in walks.iter().enumerate() {
        let lift = i as f64 * STACK_MM;
        let ox = o.course.terrain.obstacles[0].x;
        let mut g = Series::ground(&o.course.terrain, ox, -80..=80);
        for p in &mut g.points {
            p.1 += lift;
        }
        grounds.push(g);
        let w = &o.walks[2];
        for d in &w.dots {
            let label = legend(d.boxed.map(|b| &boxes[usize::from(b)].vef));
            series
                .entry(label)
                .or_default()
                .push(((d.free[0] - ox) * 1000.0, d.free[2] * 1000.0 + lift));
            support.push(((d.support[0] - ox) * 1000.0, d.support[2] * 1000.0 + lift));
        }
    }
    let mut all = grounds;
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
    let figure = match kind {
        "step-up" => "9.6",
        "step-down" => "9.7",
        "fence" => "9.10",
        "slope" => "9.11",
        _ => "9.12",
    };
    let names: Vec<&str> = walks.iter().map(|o| o.course.name.as_str()).collect();
    Figure {
        name: format!("virtual-evaluation-{kind}"),
        title: format!(
            "Figure {figure}: {kind} crossings with the adjusted obstacle spaces, one walk per \
             row from the bottom ({})",
            names.join("; ")
        ),
        x_label: "x, mm from the obstacle's near edge (walking to the right)".into(),
        y_label: format!("height, mm (walks {STACK_MM} mm apart)"),
        series: all,
    }
}

pub const EXPERIMENT: Experiment = Experiment {
    name: EXPERIMENT_NAME,
    section: "9.1-9.4 (figures 9.4-9.12)",
    requires: &["qualitative"],
    stages: &[
        erase::<super::teacher::Teach>(),
        erase::<Annotate>(),
        erase::<Adjust>(),
        erase::<Crossings>(),
    ],
    method: "The exemplars are chapter 8's successful crossings (`exemplars.toml`) and, for each \
             kind in `teacher.kinds` that chapter 8 crossed none of, the crossings of 9.1's teacher \
             (`virtual-evaluation/teach`, `teacher-exemplars.toml`; gaitfarm's teacher is the normal \
             search with the obstacle's profile in its goal: the free foot's height is measured \
             above the highest ground from under it to `teacher.profile-lead-m` ahead, and the hip \
             roll's goal is the roll that lifts the free foot to that ground; each of \
             `teacher.exemplars` walks per kind puts the obstacle at a random gap in \
             `teacher.gap-m`, and a crossing that replays as recorded is an exemplar; the learner \
             never sees the teacher's goal). Every state of a \
             crossing where the biped sees its obstacle (the ground between its feet and \
             `walk.look-ahead-m` ahead differs by more than `walk.detect-m` from the ground under \
             the support foot, 10.2's 2 mm) gets its standard successor: the first slice of the step \
             that the normal search (`search`, gaitfarm's beam search: the thesis's greedy search \
             walks from no start cell) plans from that state on flat ground with the crossing's goal; \
             where the beam finds no step end, the successor of least evaluation. Its VEF is the \
             qualitative difference, at θ = `threshold`, of the actual successor's inner state (η ζ θ \
             ψ φ) from the standard one's. The obstacle space's dimensions are the inner state, the \
             free foot's height, and each outer parameter of the obstacle (distance from the support \
             foot, height, width) whose change by `perturb-m` (a slope's gradient by \
             `perturb-gradient`) makes some exemplar's recorded torques not executable (9.2.1). Each \
             non-zero VEF carried by at least `min-states` states gets the box its states span \
             (9.2.2, bounds inclusive). The boundary adjuster (9.2.3, 9.2.4) runs in rounds on the \
             farm (`virtual-evaluation/adjust`, as many rounds as it needs up to `max-rounds`): its \
             score is the number of test crossings (a fence and steps up and down at each of \
             `test-positions-m`) that succeed, each candidate one unit walking them in order until \
             it has walked them all or can no longer reach the score it needs (while adjusting \
             bounds, the current boxes'; so a score below it is a lower bound); it first cuts overlapping boxes apart (keeping the cut \
             that crosses most), then, box by box, tries removing the box, dropping one of its \
             bounds, or moving one bound a quarter of its width inward, and keeps the candidate with \
             at least as many successes and fewest bounding planes, then the narrowest; with \
             `compound-moves` (gaitfarm's) each round also tries every move of the last round's box \
             that scored as well as the one kept, all at once, kept only when preferred. The walker \
             walks normally outside every box and by the box's VEF inside it (9.1.2's \
             rule over the search's 27 commands; when none matches, the fewest mismatched \
             parameters, then the furthest), and adjusts step length by backtracking (9.3: back to \
             the last normal step, which is planned again at least \
             `walk.length-change` slices longer, then as much shorter; at most \
             `walk.max-backtracks` per walk). A normal step with no obstacle in sight is, with \
             `walk.normal = \"controller\"` (gaitfarm's), one execution of chapter 8's strong pair's \
             first gait (where the walks start) under gaitfarm's controller of chapter 7, when the \
             controller holds it: the execution completes, and the controller then holds \
             `walk.hold-check` more executions on flat ground (predicted with the model); otherwise \
             the normal search plans it. While an obstacle is in sight, and wherever the \
             normal search finds no step, it plans with a beam and candidate step ends \
             `walk.widen` (4) times wider (gaitfarm's: with the search's own beam of 20 it found no \
             step in front of most steps and fences, the narrow beam keeping only strides that run \
             into them; `widen = 1` is the plain search). A slope starts 20 mm ahead of the front foot and is \
             crossed with both feet 30 mm up it. The crossings of 9.4 are walked three ways: by the \
             normal walk alone (the variant `normal-search`: no boxes; its normal steps are the \
             gait's under the controller where that holds it and the search's otherwise, like every \
             walk's), with the boxes before adjustment and with them after. \
             Departures: the normal search is gaitfarm's; the thesis learns from 10 step exemplars, \
             gaitfarm from every crossing chapter 8 made (fences, steps down, trenches and slopes) \
             and the teacher's (by default steps up, which chapter 8 never crossed); the teacher is gaitfarm's; the distance is to the nearest \
             unpassed obstacle of any kind (the thesis's distance-to-obstacle of 9.4.2).",
};

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn obstacle_spaces_round_trip_through_toml() {
        let v = ObstacleSpaces {
            format: OBSTACLE_SPACES_FORMAT,
            dimensions: DIMS.iter().map(|d| (*d).to_owned()).collect(),
            threshold_rad: 0.03,
            rounds: 3,
            converged: true,
            boxes: vec![BoxEntry {
                vef: "(000+0)".into(),
                bounds: vec![BoundEntry {
                    dimension: "distance".into(),
                    min: -0.006,
                    max: 0.025,
                }],
            }],
        };
        let back: ObstacleSpaces = toml::from_str(&v.to_toml()).unwrap();
        assert_eq!(back, v);
    }
}
