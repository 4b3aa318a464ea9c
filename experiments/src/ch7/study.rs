//! The protocol 7.1 and 7.2 share, for either controller:
//!
//! * `trajectories` (figures 7.1-7.4, 7.7-7.10): the controlled gait from its
//!   own start, and from another start after 0, 1 and 2 search steps toward
//!   the gait's start; deviation statistics per slice.
//! * `starts` (figures 7.5, 7.6, 7.11): every start cell that leans the
//!   gait's way, after n = 0..N search steps toward the gait's start.
//! * `procedure` (7.1's last paragraph): from every start cell, search in
//!   the gait's direction until the biped leans that way, then a few steps
//!   toward the gait's start, then control.

use serde::{Deserialize, Serialize};

use super::control::{ControlledRun, Controller, Plant, Quantity, Track, run_controlled};
use crate::ch6::gaits::{Direction, Gait, GaitLibrary, inner};
use crate::ch6::search::{Goal, SearchParams, Searcher, walk};
use crate::manifest::Checker;
use crate::model::{BipedState, Model, ModelParams, Terrain, Walker};
use crate::pipeline::{
    Artifacts, Figure, Series, SeriesStyle, StageKey, StageOutput, Table, TypedStage,
};
use crate::rng::UnitRng;
use crate::{Manifest, thesis};

/// `[control]`: what both controllers are tested on, and how.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case", default)]
pub struct ControlParams {
    /// The gait to control, by name in the gait library; when the run
    /// found no such gait, the first present of [`GAIT_PREFERENCE`].
    pub gait: String,
    /// Executions a controlled gait must survive to count as controlled.
    pub repetitions: u64,
    /// Search steps toward the gait's start tried before control (0..=N).
    pub search_steps: u64,
    /// The whole procedure: steps toward the gait's start after it leans
    /// the gait's way.
    pub procedure_steps: u64,
    /// The whole procedure: at most this many steps of the direction search.
    pub direction_steps: u64,
    /// The search that walks toward the gait's start (its goal replaced by
    /// that posture) and, for a forward gait, in the gait's direction.
    pub search: String,
    /// The direction search for a backward gait.
    pub backward_search: String,
    /// Bins of the evaluation-value histogram (Fig. 7.6).
    pub histogram_bins: u64,
}

impl Default for ControlParams {
    fn default() -> Self {
        ControlParams {
            gait: "regular-forward".into(),
            repetitions: 50,
            search_steps: 5,
            procedure_steps: 3,
            direction_steps: 5,
            search: "gaitfarm".into(),
            backward_search: "gaitfarm-backward".into(),
            histogram_bins: 10,
        }
    }
}

impl ControlParams {
    pub(crate) fn check(
        &self,
        c: &mut Checker,
        searches: &std::collections::BTreeMap<String, SearchParams>,
    ) {
        c.custom("gait", !self.gait.is_empty(), "names a gait");
        c.count("repetitions", self.repetitions, 1, 100_000);
        c.count("search-steps", self.search_steps, 0, 100);
        c.count("procedure-steps", self.procedure_steps, 0, 100);
        c.count("direction-steps", self.direction_steps, 0, 100);
        for (field, name) in [
            ("search", &self.search),
            ("backward-search", &self.backward_search),
        ] {
            c.custom(
                field,
                searches.contains_key(name),
                &format!("no search `{name}` in [searches]"),
            );
        }
        c.count("histogram-bins", self.histogram_bins, 1, 1000);
    }
}

/// The gaits tried, in order, when `[control] gait` is missing from the run.
pub const GAIT_PREFERENCE: [&str; 5] = [
    "regular-forward",
    "most-regular",
    "fast-forward",
    "regular-backward",
    "fast-backward",
];

/// The gait `name` of a library, else the first present of
/// [`GAIT_PREFERENCE`].
pub fn pick<'a>(name: &str, lib: &'a GaitLibrary) -> Option<&'a Gait> {
    std::iter::once(name)
        .chain(GAIT_PREFERENCE)
        .find_map(|n| lib.get(n))
}

/// The gait to control: `[control] gait`, else the first present of
/// [`GAIT_PREFERENCE`].
pub fn choose_gait(p: &ControlParams, a: &Artifacts) -> Result<Gait, String> {
    let lib = a
        .gaits
        .as_ref()
        .ok_or("the run has no gait library (no gait was found)")?;
    pick(&p.gait, lib)
        .cloned()
        .ok_or_else(|| format!("the gait library has no gait `{}` nor any fallback", p.gait))
}

/// Whether a posture leans the gait's way: its η has the sign of the
/// gait's direction (η > 0: the hip ahead of the support foot).
pub fn leans(direction: Direction, q: &[f64; 5]) -> bool {
    q[3] * direction.sign() > 0.0
}

/// What a study needs, once a gait and a controller exist.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Setup {
    pub gait: Gait,
    pub controller: Controller,
    /// The search toward the gait's start.
    pub toward: SearchParams,
    /// The search in the gait's direction.
    pub direction: SearchParams,
    pub direction_name: String,
    /// Every feasible start cell, and those that lean the gait's way.
    pub feasible: Vec<(u64, [f64; 5])>,
    pub candidates: Vec<(u64, [f64; 5])>,
    /// The candidate nearest the gait's start in the inner state space:
    /// the "different start" of figures 7.2-7.4.
    pub example: Option<u64>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct StudyContext {
    pub control: ControlParams,
    pub model: ModelParams,
    /// The setup, or why the study cannot run.
    pub setup: Result<Setup, String>,
}

/// What distinguishes the two controllers' studies.
pub trait Kind: Send + Sync + 'static {
    const EXPERIMENT: &'static str;
    /// Thesis figures: own start, another start after 0, 1, 2 search
    /// steps; controllable after n steps; the evaluation histogram.
    const FIGURES: [&'static str; 6];
    /// A metric of the share of candidates controllable within n steps.
    const STEPS_METRIC: Option<(&'static str, u64)>;
    /// Whether the candidates and the procedure's success rate are
    /// this experiment's metrics.
    const PROCEDURE_METRICS: bool;
    /// The controller, or why there is none.
    fn controller(m: &Manifest, a: &Artifacts) -> Result<Controller, String>;
}

fn prepare<K: Kind>(m: &Manifest, a: &Artifacts) -> StudyContext {
    let p = m.control.clone();
    let setup = (|| {
        let controller = K::controller(m, a)?;
        let gait = choose_gait(&p, a)?;
        let starts = a
            .start_positions
            .as_ref()
            .ok_or("the run has no start positions")?;
        let feasible: Vec<(u64, [f64; 5])> = starts.feasible().collect();
        let candidates: Vec<(u64, [f64; 5])> = feasible
            .iter()
            .copied()
            .filter(|(_, q)| leans(gait.direction, q))
            .collect();
        let model = Model::new(m.model);
        let terrain = Terrain::flat();
        let target = inner(&model, &terrain, &gait.walker());
        let example = candidates
            .iter()
            .map(|&(cell, q)| {
                let w = Walker::at_origin(BipedState::at_rest(q));
                let d = crate::ch6::gaits::distance(&target, &inner(&model, &terrain, &w));
                (d, cell)
            })
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .map(|(_, c)| c);
        let direction_name = match gait.direction {
            Direction::Forward => p.search.clone(),
            Direction::Backward => p.backward_search.clone(),
        };
        Ok(Setup {
            controller,
            toward: m.searches[&p.search].clone(),
            direction: m.searches[&direction_name].clone(),
            direction_name,
            gait,
            feasible,
            candidates,
            example,
        })
    })();
    StudyContext {
        control: p,
        model: m.model,
        setup,
    }
}

/// The search toward `gait`'s start posture.
fn toward<'a>(model: &'a Model, terrain: &'a Terrain, s: &'a Setup) -> Searcher<'a> {
    let goal = Goal::posture_of(model, terrain, &s.gait.walker());
    Searcher::with_goal(model, terrain, &s.toward, [1.0; 7], goal)
}

/// The start walker of a cell.
fn start_of(q: [f64; 5]) -> Walker {
    Walker::at_origin(BipedState::at_rest(q))
}

/// One controlled run from `start` (a posture before its exchange).
fn control(c: &StudyContext, s: &Setup, start: Walker, record: bool) -> ControlledRun {
    let model = Model::new(c.model);
    let track = Track::of(&model, &s.gait);
    run_controlled(
        &model,
        &Terrain::flat(),
        &track,
        Some(&s.controller),
        &Plant::default(),
        start,
        c.control.repetitions,
        record,
    )
}

fn failure_name(r: &ControlledRun) -> String {
    r.failure.map_or("none".into(), |f| f.name())
}

/// `word` or `words` for a count.
pub(crate) fn plural(n: u64, word: &str) -> String {
    if n == 1 {
        word.to_owned()
    } else {
        format!("{word}s")
    }
}

/// A figure's name stem from a thesis figure number: `7.1` -> `fig7-1`.
fn fig(n: &str) -> String {
    format!("fig{}", n.replace('.', "-"))
}

fn no_setup(c: &StudyContext, out: &mut StageOutput) -> bool {
    if let Err(why) = &c.setup {
        out.notes.push(format!("Not run: {why}."));
        return true;
    }
    false
}

// ---------------------------------------------------------------- trajectories

/// One trajectory case.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrajectoryOutput {
    /// The start cell; `None` for the gait's own start.
    pub cell: Option<u64>,
    /// Search steps toward the gait's start asked for and done.
    pub asked: u64,
    pub searched: u64,
    pub search_failure: Option<String>,
    /// E of the search toward the gait's start, where control began.
    pub evaluation: f64,
    pub run: ControlledRun,
    /// Executions without the controller from the same start.
    pub open_loop_repeats: u64,
    /// The controlled run when θ, η and their rates are put back on the
    /// reference after every exchange (a diagnostic).
    pub falls_reset: ControlledRun,
}

#[derive(Debug)]
pub struct Trajectories<K>(std::marker::PhantomData<K>);

impl<K: Kind> TypedStage for Trajectories<K> {
    type Context = StudyContext;
    type Output = TrajectoryOutput;
    const KEY: StageKey = StageKey {
        experiment: K::EXPERIMENT,
        stage: "trajectories",
    };
    fn prepare(m: &Manifest, a: &Artifacts) -> StudyContext {
        prepare::<K>(m, a)
    }
    fn units(c: &StudyContext) -> u64 {
        match &c.setup {
            Ok(s) if s.example.is_some() => 4,
            Ok(_) => 1,
            Err(_) => 0,
        }
    }
    fn run_unit(c: &StudyContext, unit: u64, _: &mut UnitRng) -> TrajectoryOutput {
        let s = c.setup.as_ref().expect("units exist only with a setup");
        let model = Model::new(c.model);
        let terrain = Terrain::flat();
        let searcher = toward(&model, &terrain, s);
        let (cell, asked, start) = match unit {
            0 => (None, 0, s.gait.walker()),
            n => {
                let cell = s.example.expect("units 1.. exist only with an example");
                let q = s.candidates.iter().find(|(c, _)| *c == cell).map(|x| x.1);
                (Some(cell), n - 1, start_of(q.expect("a candidate")))
            }
        };
        let w = walk(&searcher, start, asked);
        let from = w.steps.last().map_or(start, |st| st.end);
        let run = control(c, s, from, true);
        let track = Track::of(&model, &s.gait);
        let open = run_controlled(
            &model,
            &terrain,
            &track,
            None,
            &Plant::default(),
            from,
            c.control.repetitions,
            false,
        );
        let reset = run_controlled(
            &model,
            &terrain,
            &track,
            Some(&s.controller),
            &Plant {
                reset_falls: true,
                ..Plant::default()
            },
            from,
            c.control.repetitions,
            true,
        );
        TrajectoryOutput {
            falls_reset: reset,
            cell,
            asked,
            searched: w.steps.len() as u64,
            search_failure: w.failure.map(|f| f.name()),
            evaluation: searcher.eval.eval(&model, &terrain, &from),
            run,
            open_loop_repeats: open.repeats,
        }
    }
    fn gather(
        c: &StudyContext,
        outputs: Vec<TrajectoryOutput>,
        _: &mut Artifacts,
        out: &mut StageOutput,
    ) {
        if let Ok(s) = &c.setup {
            out.documents.push(crate::pipeline::Document {
                name: super::control::controller_file(&s.controller.name),
                text: s.controller.to_toml(),
            });
        }
        if no_setup(c, out) {
            return;
        }
        let s = c.setup.as_ref().expect("checked");
        let e = K::EXPERIMENT;
        let dt = c.model.dt_s;
        let mut runs = Table::new(
            format!("{e}-trajectory-runs"),
            &[
                "figure",
                "start",
                "search_steps",
                "evaluation",
                "repeats",
                "open_loop_repeats",
                "falls_reset_repeats",
                "corrected_slices",
                "failure",
            ],
        );
        let mut stats = Table::new(
            format!("{e}-trajectories"),
            &[
                "figure",
                "quantity",
                "slice",
                "t_s",
                "executions",
                "max",
                "mean",
                "min",
                "sd",
            ],
        );
        for (k, o) in outputs.iter().enumerate() {
            let figure = K::FIGURES[k];
            let start = o.cell.map_or("gait start".into(), |c| format!("cell {c}"));
            runs.push(vec![
                figure.into(),
                start.into(),
                o.searched.into(),
                o.evaluation.into(),
                o.run.repeats.into(),
                o.open_loop_repeats.into(),
                o.falls_reset.repeats.into(),
                o.run.corrected_slices.into(),
                failure_name(&o.run).into(),
            ]);
            let slices = s.gait.commands.len();
            for (qi, q) in Quantity::ANGLES
                .iter()
                .chain(&Quantity::POSITIONS)
                .enumerate()
            {
                for i in 0..slices {
                    let v: Vec<f64> = o
                        .run
                        .deviations
                        .iter()
                        .filter_map(|t| t.get(i).map(|d| d[qi]))
                        .collect();
                    let st = Stats::of(&v);
                    stats.push(vec![
                        figure.into(),
                        q.name().into(),
                        i.into(),
                        (i as f64 * dt).into(),
                        v.len().into(),
                        st.max.into(),
                        st.mean.into(),
                        st.min.into(),
                        st.sd.into(),
                    ]);
                }
            }
        }
        out.tables.push(runs);
        out.tables.push(stats);
        let watched: Vec<Quantity> = s.controller.rules.iter().map(|r| r.quantity).collect();
        // Figure 7.1 / 7.7: per watched quantity, the band over executions.
        if let Some(own) = outputs.first() {
            for q in &watched {
                out.figures
                    .push(band_figure::<K>(own, *q, dt, s.gait.commands.len()));
            }
        }
        // Figures 7.2-7.4 / 7.8-7.10: deviations over the whole run.
        for (k, o) in outputs.iter().enumerate().skip(1) {
            out.figures
                .push(run_figure::<K>(K::FIGURES[k], o, &watched, dt));
        }
        out.notes.push(trajectory_note::<K>(c, s, &outputs));
    }
}

/// Max, mean, min and standard deviation (population) of a sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stats {
    pub max: f64,
    pub mean: f64,
    pub min: f64,
    pub sd: f64,
}

impl Stats {
    pub fn of(v: &[f64]) -> Stats {
        if v.is_empty() {
            return Stats {
                max: f64::NAN,
                mean: f64::NAN,
                min: f64::NAN,
                sd: f64::NAN,
            };
        }
        let n = v.len() as f64;
        let mean = v.iter().sum::<f64>() / n;
        let var = v.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / n;
        Stats {
            max: v.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            mean,
            min: v.iter().copied().fold(f64::INFINITY, f64::min),
            sd: var.sqrt(),
        }
    }
}

fn band_figure<K: Kind>(o: &TrajectoryOutput, q: Quantity, dt: f64, slices: usize) -> Figure {
    let qi = Quantity::ANGLES
        .iter()
        .chain(&Quantity::POSITIONS)
        .position(|x| *x == q)
        .expect("a known quantity");
    let per_slice: Vec<(f64, Stats)> = (0..slices)
        .map(|i| {
            let v: Vec<f64> = o
                .run
                .deviations
                .iter()
                .filter_map(|t| t.get(i).map(|d| d[qi]))
                .collect();
            (i as f64 * dt, Stats::of(&v))
        })
        .collect();
    let series = |label: &str, style, f: &dyn Fn(&Stats) -> f64| Series {
        label: label.into(),
        style,
        points: per_slice.iter().map(|(t, s)| (*t, f(s))).collect(),
    };
    Figure {
        name: format!("{}-{}-{}", K::EXPERIMENT, fig(K::FIGURES[0]), q.name()),
        title: format!(
            "Fig. {}: {} from the gait's start, {} {}{}",
            K::FIGURES[0],
            q.name(),
            o.run.repeats,
            plural(o.run.repeats, "execution"),
            if o.run.failure.is_some() {
                " and a failed one"
            } else {
                ""
            }
        ),
        x_label: "time into the step, s".into(),
        y_label: format!("deviation from the gait, {}", q.unit()),
        series: vec![
            series("max", SeriesStyle::Line, &|s| s.max),
            series("mean", SeriesStyle::Line, &|s| s.mean),
            series("min", SeriesStyle::Line, &|s| s.min),
            series("mean + sd", SeriesStyle::Points, &|s| s.mean + s.sd),
            series("mean - sd", SeriesStyle::Points, &|s| s.mean - s.sd),
        ],
    }
}

fn run_figure<K: Kind>(
    figure: &str,
    o: &TrajectoryOutput,
    watched: &[Quantity],
    dt: f64,
) -> Figure {
    let all: Vec<Quantity> = Quantity::ANGLES
        .iter()
        .chain(&Quantity::POSITIONS)
        .copied()
        .collect();
    let unit = watched.first().map_or("rad", |q| q.unit());
    Figure {
        name: format!("{}-{}", K::EXPERIMENT, fig(figure)),
        title: format!(
            "Fig. {figure}: from cell {} after {} {}: {} {}",
            o.cell.unwrap_or(0),
            o.searched,
            plural(o.searched, "search step"),
            o.run.repeats,
            plural(o.run.repeats, "execution")
        ),
        x_label: "time since control began, s".into(),
        y_label: format!("deviation from the gait, {unit}"),
        series: watched
            .iter()
            .map(|q| {
                let qi = all.iter().position(|x| x == q).expect("known");
                let points = o
                    .run
                    .deviations
                    .iter()
                    .flatten()
                    .enumerate()
                    .map(|(i, d)| (i as f64 * dt, d[qi]))
                    .collect();
                Series {
                    label: q.name().into(),
                    style: SeriesStyle::Line,
                    points,
                }
            })
            .collect(),
    }
}

fn trajectory_note<K: Kind>(c: &StudyContext, s: &Setup, o: &[TrajectoryOutput]) -> String {
    let reps = c.control.repetitions;
    let g = &s.gait;
    let own = &o[0];
    let mut text = format!(
        "Gait `{}` ({}, {} slices, from cell {} step {} of search `{}`; linearised: {}). \
         From its own start the {} controller completed {} of {reps} executions ({}); without \
         the controller the gait completed {}. The thesis's controller held the gait for all 50 \
         executions (Fig. {}).",
        g.name,
        g.direction.name(),
        g.commands.len(),
        g.cell,
        g.step,
        g.search,
        g.linearised,
        s.controller.name,
        own.run.repeats,
        if own.run.failure.is_some() {
            format!("then {}", failure_name(&own.run))
        } else {
            "no failure".into()
        },
        own.open_loop_repeats,
        K::FIGURES[0],
    );
    if own.run.repeats < reps {
        let unwatched: Vec<&str> = s
            .controller
            .rules
            .iter()
            .filter(|r| r.raise.is_none() && r.lower.is_none())
            .map(|r| r.quantity.name())
            .collect();
        text.push_str(&format!(
            " Why it differs: the look-up table has no entry for {} — θ and η, the support \
             leg's roll and pitch, are driven by no motor and fall by themselves (θ'' = 34 θ, \
             η'' = 37.4 η, eqs. 4.1, 4.4) — and the controller compares its quantities, never \
             their rates, correcting by a fixed ±{} N m.{}",
            if unwatched.is_empty() {
                "θ or η".to_owned()
            } else {
                unwatched.join(", ")
            },
            s.controller.correction_nm,
            largest_deviation(&own.run),
        ));
        let r = &own.falls_reset;
        text.push_str(&format!(
            " As a diagnostic no robot could do, θ, η and their rates were put back on the \
             reference after every exchange: the controlled gait then completed {} of {reps} \
             executions ({}).{}",
            r.repeats,
            if r.repeats >= reps {
                "the unactuated falls are what the controller cannot hold".to_owned()
            } else {
                format!(
                    "then {}; so the quantities the controller does drive drift as well",
                    failure_name(r)
                )
            },
            if r.repeats >= reps {
                String::new()
            } else {
                largest_deviation(r)
            },
        ));
    }
    if o.len() > 1 {
        let parts: Vec<String> = o[1..]
            .iter()
            .zip(&K::FIGURES[1..4])
            .map(|(t, f)| {
                format!(
                    "after {} {}, {} {} (Fig. {f})",
                    t.searched,
                    plural(t.searched, "search step"),
                    t.run.repeats,
                    plural(t.run.repeats, "execution")
                )
            })
            .collect();
        text.push_str(&format!(
            " From cell {} (the leaning start nearest the gait's start): {}.",
            o[1].cell.unwrap_or(0),
            parts.join(", ")
        ));
    } else {
        text.push_str(" No start cell leans the gait's way, so there is no other start to try.");
    }
    text
}

/// Which angle deviated most in the last execution of a run, in words.
fn largest_deviation(run: &ControlledRun) -> String {
    let Some(last) = run.deviations.last() else {
        return String::new();
    };
    let max = |q: usize| last.iter().map(|d| d[q].abs()).fold(0.0, f64::max);
    let (q, m) = (0..5)
        .map(|q| (q, max(q)))
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .expect("five angles");
    format!(
        " In the last execution the largest angle deviation was {}'s, {m:.3} rad.",
        Quantity::ANGLES[q].name()
    )
}

// ---------------------------------------------------------------- starts

/// Control after n search steps from one start.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Try {
    pub search_steps: u64,
    /// E (of the search toward the gait's start) where control began.
    pub evaluation: f64,
    pub repeats: u64,
    pub failure: Option<String>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StartOutcome {
    pub cell: u64,
    /// One per n that the search reached.
    pub tries: Vec<Try>,
    /// Why the search stopped before N steps.
    pub search_failure: Option<String>,
}

#[derive(Debug)]
pub struct Starts<K>(std::marker::PhantomData<K>);

impl<K: Kind> TypedStage for Starts<K> {
    type Context = StudyContext;
    type Output = StartOutcome;
    const KEY: StageKey = StageKey {
        experiment: K::EXPERIMENT,
        stage: "starts",
    };
    fn prepare(m: &Manifest, a: &Artifacts) -> StudyContext {
        prepare::<K>(m, a)
    }
    fn units(c: &StudyContext) -> u64 {
        c.setup.as_ref().map_or(0, |s| s.candidates.len() as u64)
    }
    fn run_unit(c: &StudyContext, unit: u64, _: &mut UnitRng) -> StartOutcome {
        let s = c.setup.as_ref().expect("units exist only with a setup");
        let (cell, q) = s.candidates[unit as usize];
        let model = Model::new(c.model);
        let terrain = Terrain::flat();
        let searcher = toward(&model, &terrain, s);
        let start = start_of(q);
        let w = walk(&searcher, start, c.control.search_steps);
        let tries = std::iter::once(start)
            .chain(w.steps.iter().map(|st| st.end))
            .enumerate()
            .map(|(n, from)| {
                let r = control(c, s, from, false);
                Try {
                    search_steps: n as u64,
                    evaluation: searcher.eval.eval(&model, &terrain, &from),
                    repeats: r.repeats,
                    failure: r.failure.map(|f| f.name()),
                }
            })
            .collect();
        StartOutcome {
            cell,
            tries,
            search_failure: w.failure.map(|f| f.name()),
        }
    }
    fn gather(
        c: &StudyContext,
        outputs: Vec<StartOutcome>,
        _: &mut Artifacts,
        out: &mut StageOutput,
    ) {
        if no_setup(c, out) {
            return;
        }
        let s = c.setup.as_ref().expect("checked");
        let e = K::EXPERIMENT;
        let reps = c.control.repetitions;
        let n_max = c.control.search_steps;
        let candidates = outputs.len();
        if K::PROCEDURE_METRICS {
            out.metrics
                .push(thesis::metric(e, "candidates", candidates as f64));
        }
        let mut per = Table::new(
            format!("{e}-starts"),
            &[
                "cell",
                "search_steps",
                "evaluation",
                "repeats",
                "controlled",
                "failure",
            ],
        );
        for o in &outputs {
            for t in &o.tries {
                per.push(vec![
                    o.cell.into(),
                    t.search_steps.into(),
                    t.evaluation.into(),
                    t.repeats.into(),
                    i64::from(t.repeats >= reps).into(),
                    t.failure.clone().unwrap_or("none".into()).into(),
                ]);
            }
        }
        out.tables.push(per);
        // First n after which each start was controllable.
        let first: Vec<Option<u64>> = outputs
            .iter()
            .map(|o| {
                o.tries
                    .iter()
                    .find(|t| t.repeats >= reps)
                    .map(|t| t.search_steps)
            })
            .collect();
        let mut steps = Table::new(
            format!("{e}-search-steps"),
            &[
                "search_steps",
                "reached",
                "controlled_first",
                "controlled_cumulative",
                "share_cumulative",
                "mean_repeats",
            ],
        );
        let (mut firsts, mut cumul) = (Vec::new(), Vec::new());
        let mut cumulative = 0u64;
        let share = |n: u64| n as f64 / candidates.max(1) as f64;
        for n in 0..=n_max {
            let reached: Vec<&Try> = outputs
                .iter()
                .filter_map(|o| o.tries.get(n as usize))
                .collect();
            let now = first.iter().filter(|f| **f == Some(n)).count() as u64;
            cumulative += now;
            let mean =
                reached.iter().map(|t| t.repeats as f64).sum::<f64>() / reached.len().max(1) as f64;
            steps.push(vec![
                n.into(),
                reached.len().into(),
                now.into(),
                cumulative.into(),
                share(cumulative).into(),
                mean.into(),
            ]);
            firsts.push((n as f64, now as f64));
            cumul.push((n as f64, cumulative as f64));
            if let Some((metric, at)) = K::STEPS_METRIC
                && at == n
                && candidates > 0
            {
                out.metrics
                    .push(thesis::metric(e, metric, share(cumulative)));
            }
        }
        let mean_repeats: Vec<(f64, f64)> = steps
            .rows
            .iter()
            .map(|r| match (&r[0], &r[5]) {
                (crate::pipeline::Value::Int(n), crate::pipeline::Value::Float(m)) => {
                    (*n as f64, *m)
                }
                _ => (f64::NAN, f64::NAN),
            })
            .collect();
        out.tables.push(steps);
        out.figures.push(Figure {
            name: format!("{e}-{}", fig(K::FIGURES[4])),
            title: format!(
                "Fig. {}: {} control after n search steps ({candidates} starts)",
                K::FIGURES[4],
                s.controller.name
            ),
            x_label: "search steps toward the gait's start, n".into(),
            y_label: "start positions".into(),
            series: vec![
                Series {
                    label: "controllable after n steps, cumulative".into(),
                    style: SeriesStyle::Line,
                    points: cumul,
                },
                Series {
                    label: "first controllable after n steps".into(),
                    style: SeriesStyle::Points,
                    points: firsts,
                },
                Series {
                    label: "mean executions survived".into(),
                    style: SeriesStyle::Dashed,
                    points: mean_repeats,
                },
            ],
        });
        out.figures.push(histogram::<K>(c, &outputs));
        out.notes.push(starts_note::<K>(c, s, &outputs, &first));
    }
}

/// The histogram of log10 E over every try, controlled and failed apart.
fn histogram<K: Kind>(c: &StudyContext, outputs: &[StartOutcome]) -> Figure {
    let reps = c.control.repetitions;
    let tries: Vec<(f64, bool)> = outputs
        .iter()
        .flat_map(|o| &o.tries)
        .filter(|t| t.evaluation > 0.0 && t.evaluation.is_finite())
        .map(|t| (t.evaluation.log10(), t.repeats >= reps))
        .collect();
    let (lo, hi) = tries
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), t| {
            (lo.min(t.0), hi.max(t.0))
        });
    let bins = c.control.histogram_bins as usize;
    let width = if hi > lo {
        (hi - lo) / bins as f64
    } else {
        1.0
    };
    let mut counts = vec![[0u64; 2]; bins];
    for &(e, ok) in &tries {
        let b = (((e - lo) / width) as usize).min(bins - 1);
        counts[b][usize::from(ok)] += 1;
    }
    let series = |label: &str, k: usize, style| Series {
        label: label.into(),
        style,
        points: counts
            .iter()
            .enumerate()
            .map(|(b, c)| (lo + (b as f64 + 0.5) * width, c[k] as f64))
            .collect(),
    };
    Figure {
        name: format!("{}-{}", K::EXPERIMENT, fig(K::FIGURES[5])),
        title: format!(
            "Fig. {}: evaluation value where control began",
            K::FIGURES[5]
        ),
        x_label: "log10 E toward the gait's start (bin centre)".into(),
        y_label: "tries (start cell, n)".into(),
        series: if tries.is_empty() {
            Vec::new()
        } else {
            vec![
                series("controlled", 1, SeriesStyle::Line),
                series("failed", 0, SeriesStyle::Dashed),
            ]
        },
    }
}

/// Spearman's rank correlation (ties get their mean rank); NaN for fewer
/// than two points or no spread.
pub fn spearman(pairs: &[(f64, f64)]) -> f64 {
    fn ranks(v: &[f64]) -> Vec<f64> {
        let mut idx: Vec<usize> = (0..v.len()).collect();
        idx.sort_by(|&a, &b| v[a].total_cmp(&v[b]));
        let mut r = vec![0.0; v.len()];
        let mut i = 0;
        while i < idx.len() {
            let mut j = i;
            while j + 1 < idx.len() && v[idx[j + 1]] == v[idx[i]] {
                j += 1;
            }
            for &k in &idx[i..=j] {
                r[k] = (i + j) as f64 / 2.0;
            }
            i = j + 1;
        }
        r
    }
    let (a, b): (Vec<f64>, Vec<f64>) = pairs.iter().copied().unzip();
    let (ra, rb) = (ranks(&a), ranks(&b));
    let n = pairs.len() as f64;
    let (ma, mb) = (ra.iter().sum::<f64>() / n, rb.iter().sum::<f64>() / n);
    let cov: f64 = ra.iter().zip(&rb).map(|(x, y)| (x - ma) * (y - mb)).sum();
    let va: f64 = ra.iter().map(|x| (x - ma) * (x - ma)).sum();
    let vb: f64 = rb.iter().map(|y| (y - mb) * (y - mb)).sum();
    cov / (va * vb).sqrt()
}

fn starts_note<K: Kind>(
    c: &StudyContext,
    s: &Setup,
    outputs: &[StartOutcome],
    first: &[Option<u64>],
) -> String {
    let reps = c.control.repetitions;
    let n = outputs.len();
    let within = |k: u64| first.iter().filter(|f| f.is_some_and(|f| f <= k)).count();
    let pairs: Vec<(f64, f64)> = outputs
        .iter()
        .flat_map(|o| &o.tries)
        .map(|t| (t.evaluation, t.repeats as f64))
        .collect();
    let best = outputs
        .iter()
        .flat_map(|o| &o.tries)
        .map(|t| t.repeats)
        .max()
        .unwrap_or(0);
    let mut text = format!(
        "{} of {} feasible start cells lean the gait's way (η of the gait's direction's sign; \
         the thesis selected 171 of 392). Controllable (all {reps} executions survived) within 0, \
         2, 3 and {} search steps toward the gait's start: {}, {}, {} and {} of {n}; the thesis \
         reached a controllable posture within three steps on average, and its positional \
         controller controlled 83% after two steps. The most executions any try survived: {best}.",
        n,
        s.feasible.len(),
        c.control.search_steps,
        within(0),
        within(2),
        within(3),
        within(c.control.search_steps),
    );
    let rho = spearman(&pairs);
    let controlled = pairs.iter().filter(|p| p.1 >= reps as f64).count();
    text.push_str(&format!(
        " Over {} tries (start cell and n), the rank correlation between the evaluation value \
         where control began and the executions survived is {} (Fig. {}). The thesis found the \
         evaluation value no indicator of success; {}",
        pairs.len(),
        if rho.is_finite() {
            format!("{rho:.2}")
        } else {
            "undefined".into()
        },
        K::FIGURES[5],
        if controlled == 0 {
            "here no try was controlled, so the histogram of controlled tries is empty and the \
             thesis's comparison cannot be made; a negative correlation only says that starts \
             nearer the gait's start fail later."
                .to_owned()
        } else {
            format!("here {controlled} tries were controlled.")
        },
    ));
    if within(c.control.search_steps) < n {
        text.push_str(
            " Why fewer are controllable than in the thesis: the controller does not hold the \
             gait even from the gait's own start (see the trajectories above), so no search \
             toward that start can bring the biped close enough for it to take over.",
        );
    }
    text
}

// ---------------------------------------------------------------- procedure

/// The whole procedure from one start cell.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ProcedureOutcome {
    pub cell: u64,
    /// Steps of the direction search taken before leaning the gait's way.
    pub direction_steps: u64,
    pub leaning: bool,
    /// Steps toward the gait's start done (of `procedure_steps`).
    pub toward_steps: u64,
    pub search_failure: Option<String>,
    pub repeats: u64,
    pub failure: Option<String>,
}

#[derive(Debug)]
pub struct Procedure<K>(std::marker::PhantomData<K>);

impl<K: Kind> TypedStage for Procedure<K> {
    type Context = StudyContext;
    type Output = ProcedureOutcome;
    const KEY: StageKey = StageKey {
        experiment: K::EXPERIMENT,
        stage: "procedure",
    };
    fn prepare(m: &Manifest, a: &Artifacts) -> StudyContext {
        prepare::<K>(m, a)
    }
    fn units(c: &StudyContext) -> u64 {
        c.setup.as_ref().map_or(0, |s| s.feasible.len() as u64)
    }
    fn run_unit(c: &StudyContext, unit: u64, _: &mut UnitRng) -> ProcedureOutcome {
        let s = c.setup.as_ref().expect("units exist only with a setup");
        let (cell, q) = s.feasible[unit as usize];
        let model = Model::new(c.model);
        let terrain = Terrain::flat();
        let mut w = start_of(q);
        let mut out = ProcedureOutcome {
            cell,
            direction_steps: 0,
            leaning: false,
            toward_steps: 0,
            search_failure: None,
            repeats: 0,
            failure: None,
        };
        let dir = Searcher::new(&model, &terrain, &s.direction, [1.0; 7], &w);
        while !leans(s.gait.direction, &w.state.q)
            && out.direction_steps < c.control.direction_steps
        {
            match dir.step(&w) {
                Ok(st) => w = st.end,
                Err(f) => {
                    out.search_failure = Some(f.name());
                    return out;
                }
            }
            out.direction_steps += 1;
        }
        out.leaning = leans(s.gait.direction, &w.state.q);
        if !out.leaning {
            return out;
        }
        let searcher = toward(&model, &terrain, s);
        let tw = walk(&searcher, w, c.control.procedure_steps);
        out.toward_steps = tw.steps.len() as u64;
        if let Some(f) = tw.failure {
            out.search_failure = Some(f.name());
            return out;
        }
        let from = tw.steps.last().map_or(w, |st| st.end);
        let r = control(c, s, from, false);
        out.repeats = r.repeats;
        out.failure = r.failure.map(|f| f.name());
        out
    }
    fn gather(
        c: &StudyContext,
        outputs: Vec<ProcedureOutcome>,
        _: &mut Artifacts,
        out: &mut StageOutput,
    ) {
        if no_setup(c, out) {
            return;
        }
        let s = c.setup.as_ref().expect("checked");
        let e = K::EXPERIMENT;
        let reps = c.control.repetitions;
        let mut t = Table::new(
            format!("{e}-procedure"),
            &[
                "cell",
                "direction_steps",
                "leaning",
                "toward_steps",
                "search_failure",
                "repeats",
                "controlled",
                "failure",
            ],
        );
        for o in &outputs {
            t.push(vec![
                o.cell.into(),
                o.direction_steps.into(),
                i64::from(o.leaning).into(),
                o.toward_steps.into(),
                o.search_failure.clone().unwrap_or("none".into()).into(),
                o.repeats.into(),
                i64::from(o.repeats >= reps).into(),
                o.failure.clone().unwrap_or("none".into()).into(),
            ]);
        }
        out.tables.push(t);
        let n = outputs.len();
        let ok = outputs.iter().filter(|o| o.repeats >= reps).count();
        let leaning = outputs.iter().filter(|o| o.leaning).count();
        let reached = outputs
            .iter()
            .filter(|o| o.leaning && o.search_failure.is_none())
            .count();
        let mean = outputs.iter().map(|o| o.repeats as f64).sum::<f64>() / n.max(1) as f64;
        if K::PROCEDURE_METRICS && n > 0 {
            out.metrics
                .push(thesis::metric(e, "success_rate", ok as f64 / n as f64));
        }
        out.notes.push(format!(
            "The whole procedure from each of {n} feasible start cells: search `{}` until the \
             biped leans the gait's way (at most {} steps; reached from {leaning}), then {} steps \
             toward the gait's start (completed from {reached}), then the {} controller: {ok} of \
             {n} held the gait for {reps} executions (thesis: about 84%); on average {mean:.1} \
             executions were survived.",
            s.direction_name,
            c.control.direction_steps,
            c.control.procedure_steps,
            s.controller.name,
        ));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ch6::gaits::tests::gait_from_walk;

    #[test]
    fn spearman_is_one_for_a_monotone_relation_and_minus_one_reversed() {
        let up: Vec<(f64, f64)> = (0..6).map(|i| (i as f64, (i * i) as f64)).collect();
        assert!((spearman(&up) - 1.0).abs() < 1e-12);
        let down: Vec<(f64, f64)> = up.iter().map(|&(x, y)| (x, -y)).collect();
        assert!((spearman(&down) + 1.0).abs() < 1e-12);
        // Ties get their mean rank; no spread is undefined.
        assert!(spearman(&[(1.0, 2.0), (1.0, 3.0)]).is_nan());
    }

    #[test]
    fn a_start_leans_the_gaits_way_when_its_eta_has_the_directions_sign() {
        let q = |eta| [0.0, 0.0, 0.0, eta, 0.0];
        assert!(leans(Direction::Forward, &q(0.02)));
        assert!(!leans(Direction::Forward, &q(-0.02)));
        assert!(leans(Direction::Backward, &q(-0.02)));
        assert!(!leans(Direction::Forward, &q(0.0)));
    }

    #[test]
    fn a_missing_gait_falls_back_in_order_of_preference() {
        let g = |name: &str| Gait {
            name: name.into(),
            ..gait_from_walk(189, 3)
        };
        let lib = GaitLibrary::new(0.04, vec![g("fast-backward"), g("most-regular")]);
        assert_eq!(pick("regular-forward", &lib).unwrap().name, "most-regular");
        assert_eq!(pick("fast-backward", &lib).unwrap().name, "fast-backward");
        assert!(pick("x", &GaitLibrary::new(0.04, vec![])).is_none());
    }
}
