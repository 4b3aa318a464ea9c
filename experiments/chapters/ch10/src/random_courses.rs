//! Chapter 10's experiments: random courses (10.1) and rough terrain
//! (10.2), each course one unit with its own RNG, walked with chapter 9's
//! obstacle spaces and step-length adjustment.

use std::collections::BTreeMap;

use rand::Rng;
use serde::{Deserialize, Serialize};

use model::base::check::Checker;
use model::base::rng::UnitRng;
use model::{BipedState, Failure, Joint, Model, ModelParams, Obstacle, ObstacleKind, Terrain};
use skills::obstacle_space::ObstacleBox;
use skills::obstacle_walk::{Cause, CourseWalk, NormalWalk, WalkParams, WalkSetup};
use skills::search::{SearchParams, weights_for};
use stage::thesis::metric;
use stage::{
    Artifacts, Experiment, Figure, Series, SeriesStyle, StageKey, StageOutput, Table, TypedStage,
    Value, erase,
};

const COURSES: &str = "random-courses";
const ROUGH: &str = "rough-terrain";

/// `[random-courses]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case", default)]
pub struct RandomCoursesParams {
    /// The normal search (one of `[searches]`).
    pub search: String,
    /// Courses walked (10.1: 175).
    pub courses: u64,
    /// Obstacles per course (10.1: up to 4).
    pub obstacles: u64,
    /// Flat ground between obstacles, m: the thesis's 90 mm, and 120 mm.
    pub spacing_m: f64,
    pub wide_spacing_m: f64,
    /// Where the first obstacle starts, ahead of the front foot, m.
    pub first_gap_m: f64,
    /// A course's length, m (10.1: 50 cm).
    pub length_m: f64,
    pub fence_height_m: f64,
    pub step_height_m: f64,
    /// A slope obstacle: this gradient (up or down) over this length.
    pub slope_gradient: f64,
    pub slope_length_m: f64,
    /// The walker (10.1: at most 20 backtracks).
    pub walk: WalkParams,
    /// A course is crossed with both feet this far beyond its last obstacle.
    pub goal_margin_m: f64,
}

impl Default for RandomCoursesParams {
    fn default() -> Self {
        RandomCoursesParams {
            search: "gaitfarm".into(),
            courses: 175,
            obstacles: 4,
            spacing_m: 0.09,
            wide_spacing_m: 0.12,
            first_gap_m: 0.02,
            length_m: 0.5,
            fence_height_m: 0.01,
            step_height_m: 0.01,
            slope_gradient: 0.2,
            slope_length_m: 0.03,
            walk: WalkParams {
                max_backtracks: 20,
                max_steps: 200,
                ..WalkParams::default()
            },
            goal_margin_m: 0.02,
        }
    }
}

impl RandomCoursesParams {
    pub fn check(&self, c: &mut Checker, searches: &BTreeMap<String, SearchParams>) {
        c.custom(
            "search",
            searches.contains_key(&self.search),
            &format!("`{}` is not one of the searches", self.search),
        );
        c.count("courses", self.courses, 0, 1_000_000);
        c.count("obstacles", self.obstacles, 1, 100);
        c.real("spacing-m", self.spacing_m, 0.0, 10.0);
        c.real("wide-spacing-m", self.wide_spacing_m, 0.0, 10.0);
        c.real("first-gap-m", self.first_gap_m, 0.0, 1.0);
        c.real("length-m", self.length_m, 0.01, 100.0);
        c.real("fence-height-m", self.fence_height_m, 0.0, 0.1);
        c.real("step-height-m", self.step_height_m, 0.0, 0.1);
        c.real("slope-gradient", self.slope_gradient, 0.0, 10.0);
        c.real("slope-length-m", self.slope_length_m, 0.0, 1.0);
        c.section("walk", |c| self.walk.check(c));
        c.real("goal-margin-m", self.goal_margin_m, 0.0, 1.0);
    }
}

/// `[rough-terrain]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case", default)]
pub struct RoughTerrainParams {
    pub surfaces: u64,
    /// Segments of this length with gradients drawn from ±`max-gradient`.
    pub segment_m: f64,
    pub max_gradient: f64,
    pub length_m: f64,
}

impl Default for RoughTerrainParams {
    fn default() -> Self {
        RoughTerrainParams {
            surfaces: 20,
            segment_m: 0.03,
            max_gradient: 0.2,
            length_m: 0.3,
        }
    }
}

impl RoughTerrainParams {
    pub fn check(&self, c: &mut Checker) {
        c.count("surfaces", self.surfaces, 0, 1_000_000);
        c.real("segment-m", self.segment_m, 0.001, 1.0);
        c.real("max-gradient", self.max_gradient, 0.0, 10.0);
        c.real("length-m", self.length_m, 0.01, 100.0);
    }
}

/// What `random-courses` reads of the manifest.
#[derive(Debug, Clone, PartialEq)]
pub struct Inputs {
    pub model: ModelParams,
    pub searches: BTreeMap<String, SearchParams>,
    pub random_courses: RandomCoursesParams,
    pub rough_terrain: RoughTerrainParams,
}

impl Default for Inputs {
    fn default() -> Self {
        Inputs {
            model: ModelParams::default(),
            searches: skills::search::default_searches(),
            random_courses: RandomCoursesParams::default(),
            rough_terrain: RoughTerrainParams::default(),
        }
    }
}

/// One obstacle of a course, as drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Kind {
    Fence,
    StepUp,
    StepDown,
    SlopeUp,
    SlopeDown,
}

impl Kind {
    const ALL: [Kind; 5] = [
        Kind::Fence,
        Kind::StepUp,
        Kind::StepDown,
        Kind::SlopeUp,
        Kind::SlopeDown,
    ];

    fn name(self) -> &'static str {
        match self {
            Kind::Fence => "fence",
            Kind::StepUp => "step-up",
            Kind::StepDown => "step-down",
            Kind::SlopeUp => "slope-up",
            Kind::SlopeDown => "slope-down",
        }
    }
}

/// A course's terrain for `kinds` spaced `spacing` apart from `x0`; the
/// world x where each obstacle starts and where it is crossed.
pub(super) fn lay(
    p: &RandomCoursesParams,
    kinds: &[Kind],
    x0: f64,
    spacing: f64,
) -> (Terrain, Vec<(f64, f64)>) {
    let mut obstacles = Vec::new();
    let mut marks = Vec::new();
    let mut x = x0;
    for &k in kinds {
        let (len, beyond) = match k {
            Kind::Fence => {
                let o = Obstacle {
                    kind: ObstacleKind::Wall,
                    x,
                    height: p.fence_height_m,
                    width: 0.0,
                };
                obstacles.push(o);
                (o.far_x() - x, o.beyond_x())
            }
            Kind::StepUp | Kind::StepDown => {
                let h = if k == Kind::StepUp {
                    p.step_height_m
                } else {
                    -p.step_height_m
                };
                obstacles.push(Obstacle {
                    kind: ObstacleKind::Step,
                    x,
                    height: h,
                    width: 100.0,
                });
                (0.0, x)
            }
            Kind::SlopeUp | Kind::SlopeDown => {
                let g = if k == Kind::SlopeUp {
                    p.slope_gradient
                } else {
                    -p.slope_gradient
                };
                for (at, gg) in [(x, g), (x + p.slope_length_m, -g)] {
                    obstacles.push(Obstacle {
                        kind: ObstacleKind::Slope,
                        x: at,
                        height: gg,
                        width: 0.0,
                    });
                }
                (p.slope_length_m, x + p.slope_length_m)
            }
        };
        marks.push((x, beyond));
        x += len + spacing;
    }
    (Terrain { obstacles }, marks)
}

/// Where a course's first obstacle starts: `first-gap-m` ahead of the
/// front foot of chapter 9's start.
pub(super) fn course_start(model: &Model, start: &model::Walker, p: &RandomCoursesParams) -> f64 {
    start.foot[0].max(start.free_foot(model)[0]) + p.first_gap_m
}

/// A course's obstacles: up to `obstacles` drawn uniformly from the five
/// kinds, as many as fit `length-m` at the wide spacing.
pub(super) fn draw(p: &RandomCoursesParams, rng: &mut UnitRng, x0: f64) -> Vec<Kind> {
    let mut kinds: Vec<Kind> = Vec::new();
    while (kinds.len() as u64) < p.obstacles {
        let k = Kind::ALL[rng.random_range(0..Kind::ALL.len())];
        let mut trial = kinds.clone();
        trial.push(k);
        let (_, marks) = lay(p, &trial, x0, p.wide_spacing_m);
        if marks.last().is_some_and(|m| m.1 - x0 > p.length_m) {
            break;
        }
        kinds = trial;
    }
    kinds
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CoursesContext {
    pub walk: WalkSetup,
    pub params: RandomCoursesParams,
    /// Chapter 9's adjusted boxes.
    pub boxes: Vec<ObstacleBox>,
}

impl CoursesContext {
    /// `n` units when chapter 9 gave the walks a start, else none.
    pub fn units(&self, n: u64) -> u64 {
        if self.walk.start.is_some() { n } else { 0 }
    }
}

/// What every chapter 10 walk needs: chapter 9's walker, start and boxes
/// with `[random-courses]`'s search and walk parameters.
pub(super) fn context(
    model: &ModelParams,
    searches: &BTreeMap<String, SearchParams>,
    p: &RandomCoursesParams,
    a: &Artifacts,
) -> CoursesContext {
    let v = a.virtual_evaluation.as_ref();
    let search = searches[&p.search].clone();
    let survival = a.weights.as_ref().map_or([1.0; 7], |w| w.inner7());
    CoursesContext {
        walk: WalkSetup {
            model: model.crossing(),
            weights: weights_for(&search.weights, survival),
            search,
            theta: v.map_or(0.0, |v| v.threshold),
            params: p.walk,
            start: v.map(|v| v.start),
            gait: v.and_then(|v| v.gait.clone()),
        },
        params: p.clone(),
        boxes: v.map(|v| v.adjuster.boxes.clone()).unwrap_or_default(),
    }
}

/// The rough surfaces' context: the courses' walker and the surfaces.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RoughContext {
    pub courses: CoursesContext,
    pub rough: RoughTerrainParams,
}

/// A course laid at one spacing: its terrain, where each obstacle starts
/// and where it is crossed, and the walk over it.
pub type LaidWalk = (Terrain, Vec<(f64, f64)>, CourseWalk);

/// One course walked with both spacings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CourseOutput {
    pub kinds: Vec<Kind>,
    /// Per spacing (90 mm, then 120 mm).
    pub walks: Vec<LaidWalk>,
}

/// What ended a failed walk, in the terms of 10.1: the legs spread around
/// the roll axis (the roll-spread limit, or the support leg's roll beyond
/// the fall limit), the biped falling back or forward in pitch, and the
/// walker's own ends. `None` for a crossed walk.
pub fn failure_class(w: &CourseWalk, fall_rad: f64) -> Option<&'static str> {
    let [theta, _psi, _phi, eta, _zeta] = w.last.q;
    Some(match w.cause? {
        Cause::Model(Failure::LegsSpread) => "legs-spread-in-roll",
        Cause::Model(Failure::Fell) if theta.abs() > fall_rad => "fell-in-roll",
        Cause::Model(Failure::Fell) if eta < 0.0 => "fell-backward",
        Cause::Model(Failure::Fell) => "fell-forward",
        Cause::Model(Failure::HitObstacle(_)) => "hit-obstacle",
        Cause::Model(Failure::FreeLegOverextended) => "free-leg-overextended",
        Cause::Model(Failure::IntoGround) => "foot-into-ground",
        Cause::NoSurvivingCommand => "no-surviving-command",
        Cause::NoExchange => "foot-not-down",
        Cause::NoStep => "no-step",
        Cause::Stuck => "stuck",
    })
}

/// Whether a failure class is the legs spreading around the roll axis.
fn is_roll(class: &str) -> bool {
    matches!(class, "legs-spread-in-roll" | "fell-in-roll")
}

/// A step that starts leaning the wrong way: just after the exchange the
/// support hip moves back over its foot (η' < 0) instead of forward.
fn leans_back(start: &BipedState) -> bool {
    start.v[Joint::Eta as usize] < 0.0
}

#[derive(Debug)]
pub struct Courses;

impl TypedStage for Courses {
    type Inputs = Inputs;
    type Context = CoursesContext;
    type Output = CourseOutput;
    const KEY: StageKey = StageKey {
        experiment: COURSES,
        stage: "courses",
    };

    fn prepare(m: &Inputs, a: &Artifacts) -> CoursesContext {
        context(&m.model, &m.searches, &m.random_courses, a)
    }

    fn units(c: &CoursesContext) -> u64 {
        c.units(c.params.courses)
    }

    fn run_unit(c: &CoursesContext, _unit: u64, rng: &mut UnitRng) -> CourseOutput {
        let model = Model::new(c.walk.model);
        let p = &c.params;
        let start = c.walk.start.expect("units exist only with a start");
        let x0 = course_start(&model, &start, p);
        let kinds = draw(p, rng, x0);
        let walks = [p.spacing_m, p.wide_spacing_m]
            .iter()
            .map(|&s| {
                let (terrain, marks) = lay(p, &kinds, x0, s);
                let goal = marks.last().map_or(x0, |m| m.1) + p.goal_margin_m;
                let w = c.walk.walk(&model, &terrain, &c.boxes, goal);
                (terrain, marks, w)
            })
            .collect();
        CourseOutput { kinds, walks }
    }

    fn gather(
        c: &CoursesContext,
        outputs: Vec<CourseOutput>,
        _a: &mut Artifacts,
        out: &mut StageOutput,
    ) {
        let fall_rad = c.walk.model.failure.fall_rad;
        let mut table = Table::new(
            "random-courses",
            &[
                "course",
                "obstacles",
                "spacing_mm",
                "outcome",
                "crossed",
                "backtracks",
                "steps",
                "vef_slices",
                "failed_at_obstacle",
                "failed_at_kind",
                "failed_x_mm",
                "failure",
                "stopped",
                "roll_spread_deg",
                "eta_deg",
                "eta_rate_deg_s",
                "backward_step_starts",
                "last_start_backward",
                "gait_steps",
            ],
        );
        // Steps of the 90 mm walks (the attempt shown), and of them the
        // steps the gait walked under gaitfarm's controller.
        let (mut all_steps, mut gait_steps) = (0u64, 0u64);
        // Per failure class: failed walks at 90 and 120 mm.
        let mut classes: BTreeMap<&str, [usize; 2]> = BTreeMap::new();
        // Failed walks at 90 mm whose last step started leaning back, and
        // walks (crossed or not) with any such step start.
        let (mut last_back, mut any_back) = (0usize, [0usize; 2]);
        let mut places: BTreeMap<&str, usize> = BTreeMap::new();
        let mut fails = [0usize; 2];
        let mut hist = [0usize; 4];
        let mut fail_kinds: BTreeMap<&str, usize> = BTreeMap::new();
        for (i, o) in outputs.iter().enumerate() {
            let names: Vec<&str> = o.kinds.iter().map(|k| k.name()).collect();
            for (s, (_, marks, w)) in o.walks.iter().enumerate() {
                let spacing = if s == 0 { 90 } else { 120 };
                let last = w.dots.last();
                let rear = last.map_or(f64::NEG_INFINITY, |d| d.free[0].min(d.support[0]));
                let at = marks.iter().position(|m| m.1 > rear);
                if !w.crossed() {
                    fails[s] += 1;
                    if s == 0
                        && let Some(k) = at
                    {
                        *fail_kinds.entry(o.kinds[k].name()).or_default() += 1;
                    }
                } else if s == 0 && (w.backtracks as usize) < hist.len() {
                    hist[w.backtracks as usize] += 1;
                }
                let class = failure_class(w, fall_rad);
                if let Some(k) = class {
                    classes.entry(k).or_default()[s] += 1;
                }
                let backward = w.starts.iter().filter(|st| leans_back(st)).count();
                let last_backward = w.starts.last().is_some_and(leans_back);
                if s == 0 && class.is_some() && last_backward {
                    last_back += 1;
                }
                any_back[usize::from(w.crossed())] += usize::from(s == 0 && backward > 0);
                let [theta, _psi, phi, eta, _zeta] = w.last.q;
                let front = last.map_or(f64::NEG_INFINITY, |d| d.free[0].max(d.support[0]));
                // Where the walk stopped at the obstacle it did not cross.
                let stopped = match at {
                    _ if w.crossed() => "",
                    Some(k) if front < marks[k].0 => "before",
                    Some(_) => "astride",
                    None => "past-last",
                };
                if s == 0 && !stopped.is_empty() {
                    *places.entry(stopped).or_default() += 1;
                }
                let failed = |v: f64| {
                    if w.crossed() {
                        Value::Text(String::new())
                    } else {
                        Value::Float(v)
                    }
                };
                table.push(vec![
                    Value::Int(i as i64),
                    Value::Text(names.join(" ")),
                    Value::Int(spacing),
                    Value::Text(w.end.name().into()),
                    Value::Int(i64::from(w.crossed())),
                    Value::Int(w.backtracks as i64),
                    Value::Int(w.steps as i64),
                    Value::Int(w.vef_slices as i64),
                    Value::Text(
                        at.filter(|_| !w.crossed())
                            .map_or(String::new(), |k| k.to_string()),
                    ),
                    Value::Text(
                        at.filter(|_| !w.crossed())
                            .map_or(String::new(), |k| o.kinds[k].name().to_string()),
                    ),
                    Value::Text(if w.crossed() {
                        String::new()
                    } else {
                        format!("{:.1}", 1000.0 * rear)
                    }),
                    Value::Text(class.unwrap_or("").into()),
                    Value::Text(stopped.into()),
                    failed((theta - phi).abs().to_degrees()),
                    failed(eta.to_degrees()),
                    failed(w.last.v[Joint::Eta as usize].to_degrees()),
                    Value::Int(backward as i64),
                    Value::Int(i64::from(last_backward)),
                    Value::Int(w.gait_steps as i64),
                ]);
                if s == 0 {
                    all_steps += w.steps;
                    gait_steps += w.gait_steps;
                }
            }
        }
        let n = outputs.len();
        if n > 0 {
            out.metrics.push(
                metric(COURSES, "failure_rate_90mm", fails[0] as f64 / n as f64)
                    .with_count(fails[0], n),
            );
            out.metrics.push(
                metric(COURSES, "failure_rate_120mm", fails[1] as f64 / n as f64)
                    .with_count(fails[1], n),
            );
            for (k, key) in [
                "backtracks_0",
                "backtracks_1",
                "backtracks_2",
                "backtracks_3",
            ]
            .iter()
            .enumerate()
            {
                out.metrics.push(metric(COURSES, key, hist[k] as f64));
            }
            out.metrics
                .push(metric(COURSES, "not_crossed_under_20", fails[0] as f64));
        }
        let mut by_kind = Table::new("random-courses-failures", &["kind", "failures_at_90mm"]);
        for (k, v) in &fail_kinds {
            by_kind.push(vec![Value::Text((*k).into()), Value::Int(*v as i64)]);
        }
        out.notes.push(format!(
            "Between obstacles the normal steps are walked by {}: of the {all_steps} steps of the \
             90 mm walks, {gait_steps} were executions of the strong pair's first gait under \
             gaitfarm's controller, the rest the search's or a VEF's.",
            match (c.walk.params.normal, c.walk.gait.is_some()) {
                (NormalWalk::Search, _) => "the search alone (`walk.normal = \"search\"`)",
                (NormalWalk::Controller, true) =>
                    "gaitfarm's controller holding chapter 8's strong pair's first gait where it holds it, the search otherwise",
                (NormalWalk::Controller, false) =>
                    "the search: chapter 9 designed no controller for the strong pair's first gait",
            }
        ));
        out.notes.push(format!(
            "Of {n} courses, {} were not crossed with 90 mm between obstacles and {} with 120 mm. \
             The obstacle each failed walk stopped at (90 mm): {}.",
            fails[0],
            fails[1],
            if fail_kinds.is_empty() {
                "none".to_string()
            } else {
                fail_kinds
                    .iter()
                    .map(|(k, v)| format!("{k} {v}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            }
        ));
        let mut causes = Table::new(
            "random-courses-causes",
            &["failure", "roll", "failures_at_90mm", "failures_at_120mm"],
        );
        for (k, v) in &classes {
            causes.push(vec![
                Value::Text((*k).into()),
                Value::Int(i64::from(is_roll(k))),
                Value::Int(v[0] as i64),
                Value::Int(v[1] as i64),
            ]);
        }
        let roll: usize = classes
            .iter()
            .filter(|(k, _)| is_roll(k))
            .map(|(_, v)| v[0])
            .sum();
        let median = |mut v: Vec<f64>| {
            v.sort_by(f64::total_cmp);
            v.get(v.len() / 2).copied().unwrap_or(f64::NAN)
        };
        let failed_90: Vec<&CourseWalk> = outputs
            .iter()
            .map(|o| &o.walks[0].2)
            .filter(|w| !w.crossed())
            .collect();
        let spread = median(
            failed_90
                .iter()
                .map(|w| (w.last.q[0] - w.last.q[2]).abs().to_degrees())
                .collect(),
        );
        let pitch = median(failed_90.iter().map(|w| w.last.q[3].to_degrees()).collect());
        let listed = |m: &BTreeMap<&str, usize>| {
            m.iter()
                .map(|(k, v)| format!("{k} {v}"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        out.notes.push(format!(
            "What ended the failed walks at 90 mm, in the furthest attempt of each (10.1 names two \
             limits): {}. The legs spread around the roll axis (the roll-spread limit, or the \
             support leg rolled past the fall limit) in {roll} of {}; {last_back} ended on a step \
             that started leaning the wrong way (the support hip moving back over its foot just \
             after the exchange, η' < 0), and walks with at least one such step start number {} \
             failed and {} crossed. Where they stopped at the obstacle they did not cross: {}. At \
             the stop the median roll spread |θ − φ| was {spread:.1}° (limit {:.1}°) and the \
             median support-leg pitch η {pitch:.1}° (fall limit {:.1}°). Every class is in \
             `random-courses-causes.csv`.",
            if classes.is_empty() {
                "none".to_string()
            } else {
                classes
                    .iter()
                    .filter(|(_, v)| v[0] > 0)
                    .map(|(k, v)| format!("{k} {}", v[0]))
                    .collect::<Vec<_>>()
                    .join(", ")
            },
            fails[0],
            any_back[0],
            any_back[1],
            if places.is_empty() {
                "none".to_string()
            } else {
                listed(&places)
            },
            c.walk.model.failure.roll_spread_rad.to_degrees(),
            fall_rad.to_degrees(),
        ));
        let mut crossed_bt: BTreeMap<u64, usize> = BTreeMap::new();
        for o in &outputs {
            let w = &o.walks[0].2;
            if w.crossed() {
                *crossed_bt.entry(w.backtracks).or_default() += 1;
            }
        }
        let mut points: Vec<(f64, f64)> = crossed_bt
            .iter()
            .map(|(&b, &c)| (b as f64, c as f64))
            .collect();
        points.push((21.0, fails[0] as f64));
        out.figures.push(Figure {
            name: "random-courses-backtracks".into(),
            title:
                "Figure 9.1: backtracks needed per course (90 mm apart); at 21: not crossed with 20"
                    .into(),
            x_label: "backtracks (count)".into(),
            y_label: "courses (count)".into(),
            series: vec![Series {
                label: "courses".into(),
                style: SeriesStyle::Squares,
                points,
            }],
        });
        out.figures.extend(course_figures(&outputs));
        out.tables.extend([by_kind, causes, table]);
    }
}

/// Figures 10.1-10.11: the first courses' profiles with the free foot's
/// dots at 90 mm, one above the other, the end of a failed walk marked;
/// then 10.8 and 10.9: the first courses not crossed at 90 mm, and the
/// same courses 120 mm apart.
fn course_figures(outputs: &[CourseOutput]) -> Vec<Figure> {
    const PER_FIGURE: usize = 5;
    let mut figures: Vec<Figure> = outputs
        .chunks(PER_FIGURE)
        .take(2)
        .enumerate()
        .map(|(f, chunk)| {
            let first = f * PER_FIGURE;
            stacked(
                format!("random-courses-{}", f + 1),
                format!(
                    "Figures 10.1-10.11: courses {first}-{} (90 mm apart), one per row from the bottom",
                    first + chunk.len() - 1
                ),
                chunk.iter().map(|o| &o.walks[0]).collect(),
            )
        })
        .collect();
    let failed: Vec<(usize, &CourseOutput)> = outputs
        .iter()
        .enumerate()
        .filter(|(_, o)| !o.walks[0].2.crossed())
        .take(PER_FIGURE)
        .collect();
    if !failed.is_empty() {
        let which = failed
            .iter()
            .map(|(i, _)| i.to_string())
            .collect::<Vec<_>>()
            .join(", ");
        for (s, (name, spacing)) in [("90mm", 90), ("120mm", 120)].into_iter().enumerate() {
            figures.push(stacked(
                format!("random-courses-failed-at-90mm-{name}"),
                format!(
                    "Figure 10.{}: courses {which} (not crossed 90 mm apart), {spacing} mm apart",
                    8 + s
                ),
                failed.iter().map(|(_, o)| &o.walks[s]).collect(),
            ));
        }
    }
    figures
}

/// Courses one above the other, each its profile with the free foot's
/// dots and, where the walk failed, its end marked.
fn stacked(name: String, title: String, walks: Vec<&LaidWalk>) -> Figure {
    const STACK_MM: f64 = 60.0;
    let mut series = Vec::new();
    let mut dots = Vec::new();
    let mut ends = Vec::new();
    let right = walks
        .iter()
        .filter_map(|(_, marks, _)| marks.last())
        .map(|m| (1000.0 * m.1).ceil() as i32 + 40)
        .max()
        .unwrap_or(520)
        .max(520);
    for (i, (terrain, _, w)) in walks.iter().enumerate() {
        let lift = i as f64 * STACK_MM;
        series.push(Series {
            label: String::new(),
            style: SeriesStyle::Terrain,
            points: (-20..=right)
                .step_by(2)
                .map(|mm| {
                    let x = f64::from(mm) / 1000.0;
                    (f64::from(mm), 1000.0 * terrain.surface(x).height + lift)
                })
                .collect(),
        });
        dots.extend(
            w.dots
                .iter()
                .map(|d| (d.free[0] * 1000.0, d.free[2] * 1000.0 + lift)),
        );
        if !w.crossed()
            && let Some(d) = w.dots.last()
        {
            ends.push((d.free[0] * 1000.0, d.free[2] * 1000.0 + lift));
        }
    }
    series.push(Series {
        label: "free foot".into(),
        style: SeriesStyle::Points,
        points: dots,
    });
    series.push(Series {
        label: "where the walk failed".into(),
        style: SeriesStyle::Squares,
        points: ends,
    });
    Figure {
        name,
        title,
        x_label: "x, mm".into(),
        y_label: format!("height, mm (courses {STACK_MM} mm apart)"),
        series,
    }
}

#[derive(Debug)]
pub struct Rough;

impl TypedStage for Rough {
    type Inputs = Inputs;
    type Context = RoughContext;
    type Output = CourseWalk;
    const KEY: StageKey = StageKey {
        experiment: ROUGH,
        stage: "surfaces",
    };

    fn prepare(m: &Inputs, a: &Artifacts) -> RoughContext {
        RoughContext {
            courses: context(&m.model, &m.searches, &m.random_courses, a),
            rough: m.rough_terrain.clone(),
        }
    }

    fn units(c: &RoughContext) -> u64 {
        c.courses.units(c.rough.surfaces)
    }

    fn run_unit(c: &RoughContext, _unit: u64, rng: &mut UnitRng) -> CourseWalk {
        let (walk, p) = (&c.courses.walk, &c.courses.params);
        let model = Model::new(walk.model);
        let start = walk.start.expect("units exist only with a start");
        let x0 = course_start(&model, &start, p);
        let r = &c.rough;
        let terrain = Terrain::rough(rng, x0, r.length_m, r.segment_m, r.max_gradient);
        walk.walk(&model, &terrain, &c.courses.boxes, x0 + r.length_m)
    }

    fn gather(
        _c: &RoughContext,
        outputs: Vec<CourseWalk>,
        _a: &mut Artifacts,
        out: &mut StageOutput,
    ) {
        let mut table = Table::new(
            "rough-terrain",
            &[
                "surface",
                "outcome",
                "crossed",
                "backtracks",
                "steps",
                "vef_slices",
                "gait_steps",
            ],
        );
        for (i, w) in outputs.iter().enumerate() {
            table.push(vec![
                Value::Int(i as i64),
                Value::Text(w.end.name().into()),
                Value::Int(i64::from(w.crossed())),
                Value::Int(w.backtracks as i64),
                Value::Int(w.steps as i64),
                Value::Int(w.vef_slices as i64),
                Value::Int(w.gait_steps as i64),
            ]);
        }
        let n = outputs.len();
        let fails = outputs.iter().filter(|w| !w.crossed()).count();
        if n > 0 {
            out.metrics
                .push(metric(ROUGH, "failure_rate", fails as f64 / n as f64).with_count(fails, n));
        }
        out.tables.push(table);
    }
}

pub const EXPERIMENT: Experiment = Experiment {
    name: COURSES,
    section: "10.1 (figures 9.1, 10.1-10.11)",
    requires: &["virtual-evaluation"],
    stages: &[erase::<Courses>()],
    method: "Each course is one unit with its own RNG: up to `obstacles` obstacles drawn uniformly \
             from a 10 mm fence, a 10 mm step up or down and a slope up or down (`slope-gradient` over \
             `slope-length-m`), as many as fit `length-m` at the wider spacing, the first \
             `first-gap-m` ahead of the front foot. The same course is laid with `spacing-m` (90 mm) \
             and `wide-spacing-m` (120 mm) of flat ground between obstacles and walked from chapter \
             9's start with chapter 9's walker and adjusted boxes: the normal steps (see the \
             departures) outside the boxes, their VEFs inside, step-length adjustment with at most \
             `walk.max-backtracks` (20) backtracks. A course fails when the walker falls, finds no \
             step or gets stuck with no backtrack left. Departures: the walker is chapter 9's. Its normal \
             steps (no obstacle in sight, no box) are, with `walk.normal = \"controller\"`, executions \
             of chapter 8's strong pair's first gait under gaitfarm's controller (chapter 7's \
             departure: the thesis's controllers hold no gait on this model) wherever the controller \
             holds it (the execution completes, and the controller then holds `walk.hold-check` more \
             executions on flat ground, predicted with the model as the search predicts), and \
             otherwise gaitfarm's search (the thesis's search walks from no start cell); \
             `gait_steps` counts the gait's steps. The backtracking histogram counts the crossed courses by their backtracks, and \
             `not_crossed_under_20` the courses not crossed. A failed walk is described by its \
             furthest attempt (of the first try and every backtrack): what ended it (`failure`: \
             the model's failure, the legs spread in roll or the support leg past the fall limit \
             in roll or pitch, or the walker's own ends: no step found, no command surviving a \
             VEF, the foot not down, the step limit), whether it stopped before the obstacle, \
             astride it or past the last one, and its posture there; a step start leans the wrong way (10.1) when the \
             support hip moves back over its foot just after the exchange (η' < 0). Figures 10.8 \
             and 10.9 stack the first courses not crossed 90 mm apart, and the same courses 120 mm \
             apart.",
};

pub const ROUGH_EXPERIMENT: Experiment = Experiment {
    name: ROUGH,
    section: "10.2",
    requires: &["virtual-evaluation"],
    stages: &[erase::<Rough>()],
    method: "Rough terrain (10.2): `surfaces` surfaces of concatenated slopes (`segment-m` long, \
             gradients drawn uniformly from ±`max-gradient`), each one unit with its own RNG, walked \
             like a random course (same walker, boxes and backtracks) for `length-m`.",
};

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_course_lays_its_obstacles_spacing_apart() {
        let p = RandomCoursesParams::default();
        let kinds = [Kind::Fence, Kind::StepUp, Kind::SlopeDown, Kind::StepDown];
        let (terrain, marks) = lay(&p, &kinds, 0.02, p.spacing_m);
        assert_eq!(marks.len(), 4);
        assert!((marks[1].0 - (marks[0].0 + 0.01 + p.spacing_m)).abs() < 1e-12);
        assert!((marks[2].0 - (marks[1].0 + p.spacing_m)).abs() < 1e-12);
        // After the step up the ground is 10 mm higher; the slope ends on
        // level ground; the step down returns 10 mm.
        let between = |i: usize| terrain.surface(marks[i].1 + 0.005).height;
        assert!((between(1) - 0.01).abs() < 1e-12);
        let after_slope = terrain.surface(marks[2].1 + 0.01).height;
        assert!((after_slope - (0.01 - p.slope_gradient * p.slope_length_m)).abs() < 1e-9);
        assert!((terrain.surface(marks[3].1 + 0.01).height - (after_slope - 0.01)).abs() < 1e-9);
        assert_eq!(terrain.surface(marks[0].0 + 0.005).height, p.fence_height_m);
    }
}
