//! 10.1's stage: random courses, each course one unit with its own RNG,
//! laid 90 mm and 120 mm apart and walked with chapter 9's obstacle spaces
//! and step-length adjustment.

use std::collections::BTreeMap;

use crate::common::{
    CourseOutput, CoursesContext, Kind, charge, context, course_start, draw, failure_class, lay,
};
use crate::params::Inputs;
use crate::{animate, figures};
use model::base::rng::UnitRng;
use model::{BipedState, Joint, Model};
use skills::obstacle_walk::{CourseWalk, NormalWalk};
use stage::readout::{Count, Departure};
use stage::thesis::metric;
use stage::{
    Artifacts, Experiment, Metric, StageKey, StageOutput, Table, TypedStage, Value, erase,
};

const COURSES: &str = "random-courses";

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
        context(
            &m.model,
            &m.searches,
            &m.random_courses,
            &m.terrain_walker,
            a,
        )
    }

    fn units(c: &CoursesContext) -> u64 {
        c.units(c.params.courses)
    }

    fn run_unit(c: &CoursesContext, _unit: u64, rng: &mut UnitRng) -> CourseOutput {
        let model = Model::new(c.walk.model);
        let p = &c.params;
        let start = c.walk.start.expect("units exist only with a start");
        let kinds = draw(p, rng);
        let (walks, ahead) = [p.spacing_m, p.wide_spacing_m]
            .iter()
            .map(|&s| {
                let x0 = course_start(&model, &start, p, s);
                let (terrain, marks) = lay(p, &kinds, x0, s);
                let goal = marks.last().map_or(x0, |m| m.1) + p.goal_margin_m;
                let w = c.walk.walk(&model, &terrain, &c.boxes, goal);
                let a = c
                    .ahead
                    .walk_ahead(&model, &terrain, &c.terrain_walker, goal);
                ((terrain, marks, w), a)
            })
            .unzip();
        CourseOutput {
            kinds,
            walks,
            ahead,
        }
    }

    fn gather(
        c: &CoursesContext,
        outputs: Vec<CourseOutput>,
        _a: &mut Artifacts,
        out: &mut StageOutput,
    ) {
        let n = outputs.len();
        let mm = spacings_mm(&c.params);
        let fall = c.walk.model.failure.fall_rad;
        let tally = Tally::of(&outputs, fall, mm, Walker::Thesis);
        let ahead = Tally::of(&outputs, fall, mm, Walker::Ahead);
        if n > 0 {
            out.metrics.extend(tally.metrics(n));
            out.departures.extend(ahead.departures(n, c));
        }
        out.notes.push(tally.normal_note(c));
        out.notes
            .push(tally.failures_note(n, "the thesis's walker"));
        out.notes
            .push(tally.causes_note(c, &outputs, Walker::Thesis));
        out.notes
            .push(ahead.failures_note(n, "gaitfarm's terrain walker"));
        out.notes
            .push(ahead.causes_note(c, &outputs, Walker::Ahead));
        out.figures
            .push(figures::backtracks(&outputs, tally.fails[0], mm[0]));
        out.figures.extend(figures::course_figures(&outputs, mm));
        if let Some(start) = c.walk.start {
            let model = Model::new(c.walk.model);
            let (animations, notes) = animate::animations(&model, start, &outputs, mm[0]);
            out.animations.extend(animations);
            out.notes.extend(notes);
            let (fence, note) = animate::fence_figures(&model, start, &outputs, mm[0]);
            out.figures.extend(fence);
            out.notes.extend(note);
        }
        out.tables
            .extend([tally.by_kind(), tally.causes(), tally.table, ahead.table]);
    }
}

/// What `random-courses.csv` and the tallies read of one walk: the
/// attempt shown, where it ended on its course and how.
struct Read<'a> {
    w: &'a CourseWalk,
    /// The rear foot's x at the end (−∞ without dots).
    rear: f64,
    /// The obstacle a failed walk is charged with: the one whose extent
    /// lies nearest its feet where it stopped ([`charge`]).
    at: Option<usize>,
    /// Where a failed walk stopped against the obstacle it is charged with
    /// (`before`, `astride`, `after`); empty for a crossed walk.
    stopped: &'static str,
    class: Option<&'static str>,
    /// Its step starts leaning the wrong way, and whether the last did.
    backward: usize,
    last_backward: bool,
}

impl<'a> Read<'a> {
    fn of(marks: &[(f64, f64)], w: &'a CourseWalk, fall_rad: f64) -> Self {
        let last = w.dots.last();
        let rear = last.map_or(f64::NEG_INFINITY, |d| d.free[0].min(d.support[0]));
        let front = last.map_or(f64::NEG_INFINITY, |d| d.free[0].max(d.support[0]));
        // The obstacle a failed walk is charged with, and where it stopped.
        let (at, stopped) = match charge(marks, rear, front) {
            _ if w.crossed() => (None, ""),
            Some((k, place)) => (Some(k), place),
            None => (None, "no-obstacle"),
        };
        Read {
            w,
            rear,
            at,
            stopped,
            class: failure_class(w, fall_rad),
            backward: w.starts.iter().filter(|st| leans_back(st)).count(),
            last_backward: w.starts.last().is_some_and(leans_back),
        }
    }

    /// Its row of `random-courses.csv`: course `course` of `kinds`,
    /// `spacing` mm apart.
    fn row(&self, course: usize, kinds: &[Kind], spacing: i64) -> Vec<Value> {
        let w = self.w;
        let names: Vec<&str> = kinds.iter().map(|k| k.name()).collect();
        let [theta, _psi, phi, eta, _zeta] = w.last.q;
        let failed = |v: f64| {
            if w.crossed() {
                Value::Text(String::new())
            } else {
                Value::Float(v)
            }
        };
        vec![
            Value::Int(course as i64),
            Value::Text(names.join(" ")),
            Value::Int(spacing),
            Value::Text(w.end.name().into()),
            Value::Int(i64::from(w.crossed())),
            Value::Int(w.backtracks as i64),
            Value::Int(w.steps as i64),
            Value::Int(w.vef_slices as i64),
            Value::Text(
                self.at
                    .filter(|_| !w.crossed())
                    .map_or(String::new(), |k| k.to_string()),
            ),
            Value::Text(
                self.at
                    .filter(|_| !w.crossed())
                    .map_or(String::new(), |k| kinds[k].name().to_string()),
            ),
            Value::Text(if w.crossed() {
                String::new()
            } else {
                format!("{:.1}", 1000.0 * self.rear)
            }),
            Value::Text(self.class.unwrap_or("").into()),
            Value::Text(self.stopped.into()),
            failed((theta - phi).abs().to_degrees()),
            failed(eta.to_degrees()),
            failed(w.last.v[Joint::Eta as usize].to_degrees()),
            Value::Int(self.backward as i64),
            Value::Int(i64::from(self.last_backward)),
            Value::Int(w.gait_steps as i64),
            Value::Text(
                match (w.crossed(), w.nothing_to_backtrack_to) {
                    (true, _) => "",
                    (false, true) => "nothing-to-backtrack-to",
                    (false, false) => "backtracks-spent",
                }
                .into(),
            ),
        ]
    }
}

/// Which walker's walks a tally counts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Walker {
    /// The thesis's: the normal steps, chapter 9's boxes, backtracking.
    Thesis,
    /// gaitfarm's terrain walker.
    Ahead,
}

impl Walker {
    /// Its walk over course `o` at spacing `s`, with the course's marks.
    fn walk(self, o: &CourseOutput, s: usize) -> (&[(f64, f64)], &CourseWalk) {
        let (_, marks, w) = &o.walks[s];
        match self {
            Walker::Thesis => (marks, w),
            Walker::Ahead => (marks, &o.ahead[s]),
        }
    }
}

/// The two spacings of `p` in whole millimetres, as the rows and labels
/// give them.
pub(crate) fn spacings_mm(p: &crate::params::RandomCoursesParams) -> [i64; 2] {
    [p.spacing_m, p.wide_spacing_m].map(|m| (1000.0 * m).round() as i64)
}

/// 10.1's counts over every course's walks, and `random-courses.csv`.
struct Tally {
    /// The spacings, mm.
    mm: [i64; 2],
    /// Failed walks at the first spacing that spent every backtrack, and
    /// that stopped with backtracks left (no normal step to go back to).
    spent: usize,
    nothing: usize,
    /// One row per course and spacing.
    table: Table,
    /// Steps of the 90 mm walks (the attempt shown), and of them the
    /// steps the gait walked under gaitfarm's controller.
    all_steps: u64,
    gait_steps: u64,
    /// Per failure class: failed walks at 90 and 120 mm.
    classes: BTreeMap<&'static str, [usize; 2]>,
    /// Failed walks at 90 mm whose last step started leaning back, and
    /// walks (crossed or not) with any such step start.
    last_back: usize,
    any_back: [usize; 2],
    /// Where the failed 90 mm walks stopped at the obstacle they did not
    /// cross.
    places: BTreeMap<&'static str, usize>,
    /// Walks not crossed at 90 and 120 mm.
    fails: [usize; 2],
    /// Crossed 90 mm walks by their backtracks, 0 to 3.
    hist: [usize; 4],
    /// Failed 90 mm walks by the kind of obstacle they stopped at.
    fail_kinds: BTreeMap<&'static str, usize>,
}

impl Tally {
    fn of(outputs: &[CourseOutput], fall_rad: f64, mm: [i64; 2], which: Walker) -> Self {
        let mut t = Tally {
            mm,
            spent: 0,
            nothing: 0,
            table: Table::new(
                match which {
                    Walker::Thesis => "random-courses",
                    Walker::Ahead => "random-courses-terrain-walker",
                },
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
                    "gave_up",
                ],
            ),
            all_steps: 0,
            gait_steps: 0,
            classes: BTreeMap::new(),
            last_back: 0,
            any_back: [0; 2],
            places: BTreeMap::new(),
            fails: [0; 2],
            hist: [0; 4],
            fail_kinds: BTreeMap::new(),
        };
        for (i, o) in outputs.iter().enumerate() {
            for (s, &spacing) in mm.iter().enumerate() {
                let (marks, w) = which.walk(o, s);
                let r = Read::of(marks, w, fall_rad);
                t.add(s, &o.kinds, &r);
                t.table.push(r.row(i, &o.kinds, spacing));
            }
        }
        t
    }

    /// Counts walk `r`, at spacing `s` (0: 90 mm, 1: 120 mm) of a course
    /// of `kinds`.
    fn add(&mut self, s: usize, kinds: &[Kind], r: &Read) {
        let w = r.w;
        if !w.crossed() {
            self.fails[s] += 1;
            if s == 0 {
                if w.nothing_to_backtrack_to {
                    self.nothing += 1;
                } else {
                    self.spent += 1;
                }
            }
            if s == 0
                && let Some(k) = r.at
            {
                *self.fail_kinds.entry(kinds[k].name()).or_default() += 1;
            }
        } else if s == 0 && (w.backtracks as usize) < self.hist.len() {
            self.hist[w.backtracks as usize] += 1;
        }
        if let Some(k) = r.class {
            self.classes.entry(k).or_default()[s] += 1;
        }
        if s == 0 && r.class.is_some() && r.last_backward {
            self.last_back += 1;
        }
        self.any_back[usize::from(w.crossed())] += usize::from(s == 0 && r.backward > 0);
        if s == 0 && !r.stopped.is_empty() {
            *self.places.entry(r.stopped).or_default() += 1;
        }
        if s == 0 {
            self.all_steps += w.steps;
            self.gait_steps += w.gait_steps;
        }
    }

    /// The failure rates at both spacings and the backtracking histogram,
    /// of `n` (> 0) courses.
    fn metrics(&self, n: usize) -> Vec<Metric> {
        let fails = self.fails;
        let mut metrics = vec![
            metric(COURSES, "failure_rate_90mm", fails[0] as f64 / n as f64)
                .with_count(fails[0], n),
            metric(COURSES, "failure_rate_120mm", fails[1] as f64 / n as f64)
                .with_count(fails[1], n),
        ];
        for (k, key) in [
            "backtracks_0",
            "backtracks_1",
            "backtracks_2",
            "backtracks_3",
        ]
        .iter()
        .enumerate()
        {
            metrics.push(metric(COURSES, key, self.hist[k] as f64));
        }
        metrics.push(metric(COURSES, "not_crossed_under_20", fails[0] as f64));
        metrics
    }

    /// gaitfarm's terrain walker's rows (departures): the failure rates at
    /// both spacings with their counts, the crossed courses by backtracks,
    /// and the share crossed with none.
    fn departures(&self, n: usize, c: &CoursesContext) -> Vec<Departure> {
        let by = c.terrain_walker.by();
        let mut d = Vec::new();
        for (s, key) in ["failure_rate_90mm", "failure_rate_120mm"]
            .iter()
            .enumerate()
        {
            d.push(Departure::rate(
                COURSES,
                format!("terrain-walker.{key}"),
                by.clone(),
                Count {
                    hits: self.fails[s] as u64,
                    of: n as u64,
                },
            ));
        }
        d.push(Departure::rate(
            COURSES,
            "terrain-walker.crossed_no_backtrack_90mm".into(),
            by.clone(),
            Count {
                hits: self.hist[0] as u64,
                of: n as u64,
            },
        ));
        for (k, h) in self.hist.iter().enumerate() {
            d.push(Departure::new(
                COURSES,
                format!("terrain-walker.backtracks_{k}"),
                by.clone(),
                *h as f64,
            ));
        }
        d
    }

    /// `random-courses-failures.csv`: the failed 90 mm walks by the kind of
    /// obstacle they stopped at.
    fn by_kind(&self) -> Table {
        let col = format!("failures_at_{}mm", self.mm[0]);
        let mut by_kind = Table::new("random-courses-failures", &["kind", col.as_str()]);
        for (k, v) in &self.fail_kinds {
            by_kind.push(vec![Value::Text((*k).into()), Value::Int(*v as i64)]);
        }
        by_kind
    }

    /// `random-courses-causes.csv`: the failed walks by what ended them.
    fn causes(&self) -> Table {
        let cols = self.mm.map(|mm| format!("failures_at_{mm}mm"));
        let mut causes = Table::new(
            "random-courses-causes",
            &["failure", "roll", cols[0].as_str(), cols[1].as_str()],
        );
        for (k, v) in &self.classes {
            causes.push(vec![
                Value::Text((*k).into()),
                Value::Int(i64::from(is_roll(k))),
                Value::Int(v[0] as i64),
                Value::Int(v[1] as i64),
            ]);
        }
        causes
    }

    /// Who walked the normal steps between obstacles.
    fn normal_note(&self, c: &CoursesContext) -> String {
        let (all_steps, gait_steps) = (self.all_steps, self.gait_steps);
        format!(
            "Between obstacles the normal steps are walked by {}: of the {all_steps} steps of the \
             {} mm walks, {gait_steps} were executions of the strong pair's first gait under \
             gaitfarm's controller, the rest the search's or a VEF's.",
            match (c.walk.params.normal, c.walk.gait.is_some()) {
                (NormalWalk::Search, _) => "the search alone (`walk.normal = \"search\"`)",
                (NormalWalk::Controller, true) =>
                    "gaitfarm's controller holding chapter 8's strong pair's first gait where it holds it, the search otherwise",
                (NormalWalk::Controller, false) =>
                    "the search: chapter 9 designed no controller for the strong pair's first gait",
            },
            self.mm[0],
        )
    }

    /// The courses not crossed at each spacing, and where at the first.
    fn failures_note(&self, n: usize, who: &str) -> String {
        let [a, b] = self.mm;
        format!(
            "With {who}: of {n} courses, {} were not crossed with {a} mm between obstacles and {} \
             with {b} mm. The obstacle each failed walk is charged with ({a} mm; the one nearest its \
             feet where it stopped): {}. Of the failed walks at {a} mm, {} spent every backtrack and \
             {} stopped with backtracks left, no earlier normal step having a length not yet tried.",
            self.fails[0],
            self.fails[1],
            listed(&self.fail_kinds),
            self.spent,
            self.nothing,
        )
    }

    /// What ended the failed 90 mm walks, and their posture at the stop.
    fn causes_note(&self, c: &CoursesContext, outputs: &[CourseOutput], which: Walker) -> String {
        let (classes, last_back) = (&self.classes, self.last_back);
        let roll: usize = classes
            .iter()
            .filter(|(k, _)| is_roll(k))
            .map(|(_, v)| v[0])
            .sum();
        let failed_90: Vec<&CourseWalk> = outputs
            .iter()
            .map(|o| which.walk(o, 0).1)
            .filter(|w| !w.crossed())
            .collect();
        let spread = median(
            failed_90
                .iter()
                .map(|w| (w.last.q[0] - w.last.q[2]).abs().to_degrees())
                .collect(),
        );
        let pitch = median(failed_90.iter().map(|w| w.last.q[3].to_degrees()).collect());
        format!(
            "What ended the failed walks at {} mm, in the furthest attempt of each (10.1 names two \
             limits): {}. The legs spread around the roll axis (the roll-spread limit, or the \
             support leg rolled past the fall limit) in {roll} of {}; {last_back} ended on a step \
             that started leaning the wrong way (the support hip moving back over its foot just \
             after the exchange, η' < 0), and walks with at least one such step start number {} \
             failed and {} crossed. Where they stopped at the obstacle they did not cross: {}. At \
             the stop the median roll spread |θ − φ| was {spread:.1}° (limit {:.1}°) and the \
             median support-leg pitch η {pitch:.1}° (fall limit {:.1}°). Every class is in \
             `random-courses-causes.csv`.",
            self.mm[0],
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
            self.fails[0],
            self.any_back[0],
            self.any_back[1],
            listed(&self.places),
            c.walk.model.failure.roll_spread_rad.to_degrees(),
            c.walk.model.failure.fall_rad.to_degrees(),
        )
    }
}

/// `key count` pairs, comma separated; `none` for none.
fn listed(m: &BTreeMap<&str, usize>) -> String {
    if m.is_empty() {
        "none".to_string()
    } else {
        m.iter()
            .map(|(k, v)| format!("{k} {v}"))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

/// The upper median (NaN for none).
fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v.get(v.len() / 2).copied().unwrap_or(f64::NAN)
}

pub const EXPERIMENT: Experiment = Experiment {
    name: COURSES,
    section: "10.1 (figures 9.1, 10.1-10.11)",
    requires: &["virtual-evaluation"],
    stages: &[erase::<Courses>()],
    method: "Each course is one unit with its own RNG: its number of obstacles drawn uniformly \
             from 1 to `obstacles` (10.1's \"up to 4\"; `obstacle-count = \"exactly\"` always \
             draws `obstacles`), as many as fit `length-m` at the wider spacing, each drawn \
             uniformly from a 10 mm fence, a 10 mm step up or down and a slope up or down \
             (`slope-gradient` over `slope-length-m`). The same course is laid with `spacing-m` \
             and `wide-spacing-m` of flat ground between obstacles, the first obstacle \
             `first-gap-m` (by default the spacing: 10.1's spacing is what lets the biped resume \
             its gait) ahead of the front foot, and walked from chapter 9's start with chapter \
             9's walker and adjusted boxes: the normal steps (see the departures) outside the \
             boxes, their VEFs inside, step-length adjustment with at most `walk.max-backtracks` \
             (20) backtracks. A course fails when the walker falls, finds no step, or is stuck \
             and gives up (`gave_up`) with every backtrack used (`backtracks-spent`) or with no \
             earlier normal step left to go back to (`nothing-to-backtrack-to`). A failure is charged to the obstacle \
             where the walk stopped: the one whose extent is nearest the feet, with where the \
             feet were against it (`stopped`: before, astride or after it). Departures: the walker is chapter 9's. Its normal \
             steps (no obstacle in sight, no box) are, with `walk.normal = \"controller\"`, executions \
             of chapter 8's strong pair's first gait under gaitfarm's controller (chapter 7's \
             departure: the thesis's controllers hold no gait on this model) wherever the controller \
             holds it (the execution completes, and the controller then holds `walk.hold-check` more \
             executions on flat ground, predicted with the model as the search predicts), and \
             otherwise gaitfarm's search (the thesis's search walks from no start cell); \
             `gait_steps` counts the gait's steps. gaitfarm's terrain walker (`[terrain-walker]`, \
             a departure) walks the same courses with the same limits and no boxes: it sees the \
             ground only within `sensing-range-m` ahead of its front foot, and where that ground \
             is not level it plans `plan-steps` steps ahead on it with its own search (gaitfarm's \
             capture-point evaluation, either foot first), whose goal holds the free foot's \
             clearance over the highest ground `profile-lead-m` ahead along its path (read over the \
             plane of the slope under the foot, `profile-over-slope`, so that an even slope is not \
             an obstacle) and lands it \
             on the ground that is there (the obstacle's profile, which 9.1 gives only the \
             teacher); on level ground in view it walks the gait under gaitfarm's controller like \
             the thesis's walker. The backtracking histogram counts the crossed courses by their \
             backtracks, and `not_crossed_under_20` the courses not crossed. A failed walk is \
             described by its furthest attempt (of the first try and every backtrack): what \
             ended it (`failure`: the model's failure, the legs spread in roll or the support leg \
             past the fall limit in roll or pitch, or the walker's own ends: no step found, no \
             command surviving a VEF, the foot not down, the step limit), whether it stopped \
             before the obstacle, astride it or past the last one, and its posture there; a step \
             start leans the wrong way (10.1) when the support hip moves back over its foot just \
             after the exchange (η' < 0). Figures 10.8 and 10.9 stack the first courses not \
             crossed at the narrow spacing, and the same courses at the wide one.",
};
