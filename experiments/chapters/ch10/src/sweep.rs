//! Beyond the thesis: chapter 10's failure rate as curves over obstacle
//! spacing and obstacle height, each point with a 95% Wilson interval.
//!
//! Each unit draws one course (its kinds, with its own RNG, by 10.1's rule
//! at `[random-courses]`'s wide spacing) and walks it at every point of
//! both curves, so that all points see the same courses (common random
//! numbers: a difference between two points is the spacing's or the
//! height's, not the draw's). The number of obstacles is the drawn one at
//! every spacing, even where a wide spacing makes the course longer than
//! `length-m`, so that spacing is the only thing a curve varies.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::common::{CoursesContext, Kind, context, course_start, draw, failure_class, lay};
use crate::params::RandomCoursesParams;
use model::base::rng::UnitRng;
use model::base::stats::{Z95, wilson};
use model::{Model, ModelParams};
use skills::search::SearchParams;
use stage::{
    Artifacts, Experiment, Figure, Series, SeriesStyle, StageKey, StageOutput, Table, TypedStage,
    Value, erase,
};

const SWEEP: &str = "course-sweep";

model::params! {
    /// `[course-sweep]`.
    pub struct CourseSweepParams {
        /// Courses drawn, each walked at every point by both walkers (0: no
        /// sweep; the default manifest runs none, `courses-sweep.toml` 500).
        courses: u64 = 0, count(0, 1_000_000);
        /// The spacing curve's points, m, each with `height-m` obstacles.
        spacings_m: Vec<f64> = (6..=15).map(|cm| f64::from(cm) / 100.0).collect();
        /// The height curve's points (fences and steps; slopes keep their
        /// gradient), m, each `spacing-m` apart.
        heights_m: Vec<f64> = (5..=15).map(|mm| f64::from(mm) / 1000.0).collect();
        spacing_m: f64 = 0.09, real(0.0, 10.0);
        height_m: f64 = 0.01, real(0.0, 0.1);
    }
    check(p, c) {
        for (i, &s) in p.spacings_m.iter().enumerate() {
            c.real(&format!("spacings-m[{i}]"), s, 0.0, 10.0);
        }
        for (i, &h) in p.heights_m.iter().enumerate() {
            c.real(&format!("heights-m[{i}]"), h, 0.0, 0.1);
        }
    }
}

impl CourseSweepParams {
    /// Every distinct (spacing, height) walked: the spacing curve's, then
    /// the height curve's that are not already among them.
    pub fn points(&self) -> Vec<(f64, f64)> {
        let mut points: Vec<(f64, f64)> = self
            .spacings_m
            .iter()
            .map(|&s| (s, self.height_m))
            .collect();
        for &h in &self.heights_m {
            if !points.contains(&(self.spacing_m, h)) {
                points.push((self.spacing_m, h));
            }
        }
        points
    }

    /// The two curves, each its points in order.
    fn curves(&self) -> [(&'static str, Vec<(f64, f64)>); 2] {
        [
            (
                "spacing",
                self.spacings_m
                    .iter()
                    .map(|&s| (s, self.height_m))
                    .collect(),
            ),
            (
                "height",
                self.heights_m
                    .iter()
                    .map(|&h| (self.spacing_m, h))
                    .collect(),
            ),
        ]
    }
}

/// What `course-sweep` reads of the manifest.
#[derive(Debug, Clone, PartialEq)]
pub struct Inputs {
    pub model: ModelParams,
    pub searches: BTreeMap<String, SearchParams>,
    pub random_courses: RandomCoursesParams,
    pub course_sweep: CourseSweepParams,
    pub terrain_walker: skills::obstacle_walk::AheadParams,
}

impl Default for Inputs {
    fn default() -> Self {
        Inputs {
            model: ModelParams::default(),
            searches: skills::search::default_searches(),
            random_courses: RandomCoursesParams::default(),
            course_sweep: CourseSweepParams::default(),
            terrain_walker: skills::obstacle_walk::AheadParams::default(),
        }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepContext {
    pub courses: CoursesContext,
    pub sweep: CourseSweepParams,
}

/// One course walked at one point: what the curves need, no more (a unit
/// carries one per point).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepWalk {
    pub crossed: bool,
    pub backtracks: u64,
    /// [`failure_class`] of a failed walk.
    pub failure: Option<String>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepOutput {
    pub kinds: Vec<Kind>,
    /// Per point of [`CourseSweepParams::points`]: the thesis's walker.
    pub walks: Vec<SweepWalk>,
    /// The same, gaitfarm's terrain walker.
    pub ahead: Vec<SweepWalk>,
}

/// The walkers the sweep walks, as its `walker` column names them.
const WALKERS: [&str; 2] = ["thesis", "terrain-walker"];

impl SweepOutput {
    fn of(&self, walker: usize) -> &[SweepWalk] {
        if walker == 0 {
            &self.walks
        } else {
            &self.ahead
        }
    }
}

impl SweepWalk {
    fn of(w: &skills::obstacle_walk::CourseWalk, fall_rad: f64) -> Self {
        SweepWalk {
            crossed: w.crossed(),
            backtracks: w.backtracks,
            failure: failure_class(w, fall_rad).map(str::to_string),
        }
    }
}

#[derive(Debug)]
pub struct Points;

impl TypedStage for Points {
    type Inputs = Inputs;
    type Context = SweepContext;
    type Output = SweepOutput;
    const KEY: StageKey = StageKey {
        experiment: SWEEP,
        stage: "points",
    };

    fn prepare(m: &Inputs, a: &Artifacts) -> SweepContext {
        SweepContext {
            courses: context(
                &m.model,
                &m.searches,
                &m.random_courses,
                &m.terrain_walker,
                a,
            ),
            sweep: m.course_sweep.clone(),
        }
    }

    fn units(c: &SweepContext) -> u64 {
        c.courses.units(c.sweep.courses)
    }

    fn run_unit(c: &SweepContext, _unit: u64, rng: &mut UnitRng) -> SweepOutput {
        let walk = &c.courses.walk;
        let model = Model::new(walk.model);
        let start = walk.start.expect("units exist only with a start");
        let p = &c.courses.params;
        let kinds = draw(p, rng);
        let fall_rad = walk.model.failure.fall_rad;
        let (walks, ahead) = c
            .sweep
            .points()
            .into_iter()
            .map(|(spacing, height)| {
                let at = RandomCoursesParams {
                    fence_height_m: height,
                    step_height_m: height,
                    ..p.clone()
                };
                let x0 = course_start(&model, &start, p, spacing);
                let (terrain, marks) = lay(&at, &kinds, x0, spacing);
                let goal = marks.last().map_or(x0, |m| m.1) + p.goal_margin_m;
                let w = walk.walk(&model, &terrain, &c.courses.boxes, goal);
                let a =
                    c.courses
                        .ahead
                        .walk_ahead(&model, &terrain, &c.courses.terrain_walker, goal);
                (SweepWalk::of(&w, fall_rad), SweepWalk::of(&a, fall_rad))
            })
            .unzip();
        SweepOutput {
            kinds,
            walks,
            ahead,
        }
    }

    fn gather(
        c: &SweepContext,
        outputs: Vec<SweepOutput>,
        _a: &mut Artifacts,
        out: &mut StageOutput,
    ) {
        let points = c.sweep.points();
        let tallies = [0, 1].map(|w| Tally::of(&outputs, w, points.len()));
        let n = tallies[0].n;
        let mut table = Table::new(
            "course-sweep",
            &[
                "curve",
                "spacing_mm",
                "height_mm",
                "courses",
                "failures",
                "failure_rate",
                "wilson_low",
                "wilson_high",
                "failures_by_class",
                "walker",
            ],
        );
        for (curve, at) in &c.sweep.curves() {
            let lines: Vec<Line> = tallies
                .iter()
                .zip(WALKERS)
                .map(|(t, walker)| t.curve(&mut table, &points, curve, at, walker))
                .collect();
            if n > 0 {
                if *curve == "spacing" {
                    out.notes.extend(
                        lines
                            .iter()
                            .zip(WALKERS)
                            .map(|(l, w)| recovery_note(w, at, l)),
                    );
                }
                out.figures.push(curve_figure(&c.sweep, curve, n, lines));
            }
        }
        out.notes.push(if n == 0 {
            "No sweep in this manifest (`course-sweep.courses` = 0); \
             `experiments/manifests/courses-sweep.toml` walks 500 courses at each of 20 points."
                .to_string()
        } else {
            format!(
                "{n} courses, each walked at {} points by both walkers ({} walks): the failure \
                 rate with 95% Wilson intervals in `course-sweep.csv`.",
                points.len(),
                2 * n * points.len() as u64
            )
        });
        out.tables.push(table);
    }
}

/// A figure series' (x, y) points.
type SeriesPoints = Vec<(f64, f64)>;

/// One walker's curve: its failure rates and their Wilson intervals' ends,
/// by the curve's x in mm, and the failures per point.
struct Line {
    rates: SeriesPoints,
    bars: SeriesPoints,
    failures: Vec<u64>,
}

/// 10.1's claim checked on one walker's spacing curve: "by moving the
/// obstacles further away from each other all obstacle combinations could
/// eventually be crossed". The curve falls within its intervals where no
/// point's rate is above the previous point's interval, and it reaches 0
/// where a point has no failure.
fn recovery_note(walker: &str, at: &[(f64, f64)], l: &Line) -> String {
    let rise = l
        .rates
        .windows(2)
        .zip(l.bars.chunks(2))
        .find_map(|(w, bar)| {
            let hi = bar[1].1;
            (w[1].1 > hi).then_some(w[1].0)
        });
    let falls = match rise {
        None => "falls with spacing within its 95% intervals".to_string(),
        Some(x) => format!("rises above the previous point's 95% interval at {x:.0} mm"),
    };
    let zero = l.failures.iter().position(|&f| f == 0);
    let reaches = match zero {
        Some(i) => format!("reaches 0 at {:.0} mm", 1000.0 * at[i].0),
        None => match l.rates.last() {
            Some(&(x, r)) => format!("does not reach 0: {r:.3} at {x:.0} mm, the widest spacing"),
            None => "has no points".to_string(),
        },
    };
    let who = match walker {
        "thesis" => "the thesis's walker",
        _ => "gaitfarm's terrain walker",
    };
    format!("Recovery (10.1), {who}: the spacing curve {falls} and {reaches}.")
}

/// The courses, and per point of [`CourseSweepParams::points`] the
/// failures and the failures by class.
struct Tally<'a> {
    n: u64,
    failures: Vec<u64>,
    classes: Vec<BTreeMap<&'a str, u64>>,
}

impl<'a> Tally<'a> {
    /// Walker `walker`'s (of [`WALKERS`]) tally.
    fn of(outputs: &'a [SweepOutput], walker: usize, points: usize) -> Self {
        let mut failures = vec![0u64; points];
        let mut classes: Vec<BTreeMap<&str, u64>> = vec![BTreeMap::new(); points];
        for o in outputs {
            for (i, w) in o.of(walker).iter().enumerate() {
                if !w.crossed {
                    failures[i] += 1;
                    *classes[i]
                        .entry(w.failure.as_deref().unwrap_or(""))
                        .or_default() += 1;
                }
            }
        }
        Tally {
            n: outputs.len() as u64,
            failures,
            classes,
        }
    }

    /// Pushes one row per point `at` of curve `curve` to `table`, for
    /// `walker`; the curve's line.
    fn curve(
        &self,
        table: &mut Table,
        points: &[(f64, f64)],
        curve: &str,
        at: &[(f64, f64)],
        walker: &str,
    ) -> Line {
        let (n, failures, classes) = (self.n, &self.failures, &self.classes);
        let index = |p: (f64, f64)| points.iter().position(|&q| q == p).expect("a point");
        let mut rates = Vec::new();
        let mut bars = Vec::new();
        let mut fails = Vec::new();
        for &(spacing, height) in at {
            let i = index((spacing, height));
            let (lo, hi) = wilson(failures[i], n, Z95).unwrap_or((f64::NAN, f64::NAN));
            let rate = if n == 0 {
                f64::NAN
            } else {
                failures[i] as f64 / n as f64
            };
            table.push(vec![
                Value::Text(curve.into()),
                Value::Float(1000.0 * spacing),
                Value::Float(1000.0 * height),
                Value::Int(n as i64),
                Value::Int(failures[i] as i64),
                Value::Float(rate),
                Value::Float(lo),
                Value::Float(hi),
                Value::Text(
                    classes[i]
                        .iter()
                        .map(|(k, v)| format!("{k} {v}"))
                        .collect::<Vec<_>>()
                        .join("; "),
                ),
                Value::Text(walker.into()),
            ]);
            let x = 1000.0 * if curve == "spacing" { spacing } else { height };
            rates.push((x, rate));
            bars.extend([(x, lo), (x, hi)]);
            fails.push(failures[i]);
        }
        Line {
            rates,
            bars,
            failures: fails,
        }
    }
}

/// One curve's figure: both walkers' failure rates over `n` courses per
/// point, with their 95% Wilson intervals.
fn curve_figure(sweep: &CourseSweepParams, curve: &str, n: u64, lines: Vec<Line>) -> Figure {
    let (x_label, fixed) = if curve == "spacing" {
        (
            "flat ground between obstacles, mm",
            format!("{:.0} mm obstacles", 1000.0 * sweep.height_m),
        )
    } else {
        (
            "fence and step height, mm",
            format!("{:.0} mm apart", 1000.0 * sweep.spacing_m),
        )
    };
    Figure {
        name: format!("course-sweep-{curve}"),
        title: format!("Failure rate by {curve} ({fixed}; {n} courses per point, 95% Wilson)"),
        x_label: x_label.into(),
        y_label: "failure rate (fraction of courses)".into(),
        series: lines
            .into_iter()
            .zip(WALKERS)
            .flat_map(|(l, walker)| {
                [
                    Series {
                        label: format!("{walker} walker"),
                        style: SeriesStyle::Line,
                        points: l.rates.clone(),
                    },
                    Series {
                        label: String::new(),
                        style: SeriesStyle::Points,
                        points: l.rates,
                    },
                    Series {
                        label: format!("{walker} walker, 95% Wilson interval"),
                        style: SeriesStyle::ErrorBars,
                        points: l.bars,
                    },
                ]
            })
            .collect(),
    }
}

pub const EXPERIMENT: Experiment = Experiment {
    name: SWEEP,
    section: "beyond 10.1 (gaitfarm's)",
    requires: &["virtual-evaluation"],
    stages: &[erase::<Points>()],
    method: "gaitfarm's, beyond the thesis: the failure rate of 10.1's random courses as two \
             curves, over the flat ground between obstacles (`spacings-m`, with `height-m` \
             obstacles) and over the height of fences and steps (`heights-m`, `spacing-m` apart; \
             slopes keep `[random-courses]`'s gradient). Each unit draws one course by 10.1's rule \
             and walks it at every point with chapter 10's walker, boxes and backtracks, and with \
             gaitfarm's terrain walker (`[terrain-walker]`, a departure), so all points see the \
             same courses; a course keeps its drawn obstacles at every spacing. Each point's \
             interval is the 95% Wilson score interval for failures out of courses. 10.1's claim \
             that moving the obstacles apart lets every combination be crossed is checked per \
             walker: the spacing curve falls within its intervals and reaches 0, or the notes say \
             where it stops.",
};

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_curves_share_their_common_point_once() {
        let p = CourseSweepParams::default();
        let points = p.points();
        // 10 spacings and 11 heights share (90 mm, 10 mm).
        assert_eq!(points.len(), 20);
        assert_eq!(points.iter().filter(|&&q| q == (0.09, 0.01)).count(), 1);
        assert!(p.spacings_m.iter().all(|&s| points.contains(&(s, 0.01))));
        assert!(p.heights_m.iter().all(|&h| points.contains(&(0.09, h))));
    }
}
