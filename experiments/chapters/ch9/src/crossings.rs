//! Stage `crossings` (9.4): steps up and down, fences, trenches and
//! slopes, walked by the normal walk alone, with the boxes before
//! adjustment and with them after. Figures 9.6, 9.7, 9.10-9.12.

use std::collections::{BTreeMap, BTreeSet};

use serde::{Deserialize, Serialize};

use model::base::rng::UnitRng;
use model::{Model, ObstacleKind, Terrain};
use skills::obstacle_space::ObstacleBox;
use skills::obstacle_walk::{AheadParams, Course, CourseWalk, WalkSetup};
use stage::thesis::metric;
use stage::{
    Artifacts, Departure, Figure, Series, SeriesStyle, StageKey, StageOutput, Table, TypedStage,
    Value,
};

use crate::common::{front, legend, obstacle, placed, survival, walk_setup};
use crate::params::{EXPERIMENT_NAME, Inputs, VirtualEvaluationParams};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CrossingsContext {
    pub walk: WalkSetup,
    /// gaitfarm's terrain walker (a departure), on the same start and gait.
    pub ahead: WalkSetup,
    pub terrain_walker: AheadParams,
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

/// The ways each course is walked: the thesis's three (the normal search
/// alone, with the boxes before and after adjustment), then gaitfarm's
/// terrain walker.
pub const VARIANTS: [&str; 4] = [
    "normal-search",
    "boxes-before",
    "boxes-after",
    "terrain-walker",
];

/// The index of gaitfarm's terrain walker in `VARIANTS`.
const AHEAD: usize = 3;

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
        let walk = walk_setup(m, a, v);
        CrossingsContext {
            ahead: walk.ahead(&m.terrain_walker, &m.searches, survival(a)),
            terrain_walker: m.terrain_walker.clone(),
            walk,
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
        let mut walks: Vec<CourseWalk> = [&[][..], &c.before[..], &c.after[..]]
            .iter()
            .map(|boxes| c.walk.walk(&model, &course.terrain, boxes, course.goal_x))
            .collect();
        walks.push(
            c.ahead
                .walk_ahead(&model, &course.terrain, &c.terrain_walker, course.goal_x),
        );
        CrossingsOutput { course, walks }
    }

    fn gather(
        c: &CrossingsContext,
        outputs: Vec<CrossingsOutput>,
        _a: &mut Artifacts,
        out: &mut StageOutput,
    ) {
        let (table, crossed) = crossings_table(&outputs);
        let summary = summary_table(&crossed);
        push_metrics(c, &outputs, &crossed, out);
        out.tables.extend([summary, table]);
        out.figures.extend(crossing_figures(c, &outputs));
    }
}

/// Per kind and variant, the courses crossed and walked.
type Crossed = BTreeMap<(String, usize), (u64, u64)>;

/// Every walk of every course, and the crossings per kind and variant.
fn crossings_table(outputs: &[CrossingsOutput]) -> (Table, Crossed) {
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
    let mut crossed: Crossed = BTreeMap::new();
    for o in outputs {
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
    (table, crossed)
}

/// The courses of each kind crossed by each variant.
fn summary_table(crossed: &Crossed) -> Table {
    let mut summary = Table::new(
        "virtual-evaluation-summary",
        &[
            "kind",
            "normal_search",
            "boxes_before",
            "boxes_after",
            "of",
            "terrain_walker",
        ],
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
            Value::Int(get(AHEAD).0 as i64),
        ]);
    }
    summary
}

/// The courses crossed with the adjusted boxes, per kind, and 9.4.3's
/// slope limit.
fn push_metrics(
    c: &CrossingsContext,
    outputs: &[CrossingsOutput],
    crossed: &Crossed,
    out: &mut StageOutput,
) {
    let by = c.terrain_walker.by();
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
        // Counted as the thesis's row is.
        if let Some(&(hits, _)) = crossed.get(&(kind.to_string(), AHEAD)) {
            out.departures.push(Departure::new(
                EXPERIMENT_NAME,
                format!("terrain-walker.{key}"),
                by.clone(),
                hits as f64,
            ));
        }
    }
    // 9.4.3: the steepest slope the normal search crosses, below the
    // first it does not; and the terrain walker's.
    if let Some(limit) = slope_limit(c, outputs, 0) {
        out.metrics
            .push(metric(EXPERIMENT_NAME, "slope_limit", limit));
    }
    if let Some(limit) = slope_limit(c, outputs, AHEAD) {
        out.departures.push(Departure::new(
            EXPERIMENT_NAME,
            "terrain-walker.slope_limit".into(),
            by,
            limit,
        ));
    }
}

/// The steepest slope variant `v` crosses below the first it does not
/// (0 when it crosses none), or `None` without slopes.
fn slope_limit(c: &CrossingsContext, outputs: &[CrossingsOutput], v: usize) -> Option<f64> {
    let mut slopes: Vec<(f64, bool)> = c
        .trials
        .iter()
        .zip(outputs)
        .filter(|((k, _), _)| k == "slope")
        .map(|((_, g), o)| (*g, o.walks[v].crossed()))
        .collect();
    slopes.sort_by(|a, b| a.0.total_cmp(&b.0));
    (!slopes.is_empty()).then(|| {
        slopes
            .iter()
            .take_while(|(_, ok)| *ok)
            .last()
            .map_or(0.0, |(g, _)| *g)
    })
}

/// One figure per kind walked.
fn crossing_figures(c: &CrossingsContext, outputs: &[CrossingsOutput]) -> Vec<Figure> {
    let mut figures = Vec::new();
    for kind in ["step-up", "step-down", "fence", "trench", "slope"] {
        let walks: Vec<&CrossingsOutput> =
            outputs.iter().filter(|o| o.course.kind == kind).collect();
        if !walks.is_empty() {
            figures.push(crossing_figure(kind, &walks, &c.after));
        }
    }
    figures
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
