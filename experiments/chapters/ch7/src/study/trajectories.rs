//! Figures 7.1-7.4 and 7.7-7.10: the controlled gait from its own start,
//! and from another start after 0, 1 and 2 search steps toward it.

use serde::{Deserialize, Serialize};

use super::{
    Kind, Setup, StudyContext, control, failure_name, fig, no_setup, plural, prepare, start_of,
};
use model::base::rng::UnitRng;
use model::{Model, Terrain};
use skills::control::{ControlledRun, Plant, Quantity, Track, run_controlled};
use skills::search::walk;
use stage::{Artifacts, Figure, Series, SeriesStyle, StageKey, StageOutput, Table, TypedStage};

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
    type Inputs = K::Inputs;
    type Context = StudyContext;
    type Output = TrajectoryOutput;
    const KEY: StageKey = StageKey {
        experiment: K::EXPERIMENT,
        stage: "trajectories",
    };
    fn prepare(m: &K::Inputs, a: &Artifacts) -> StudyContext {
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
        let searcher = s
            .gait
            .searcher_toward_start(&model, &terrain, &s.toward, s.toward_weights);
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
            &s.plant(),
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
                ..s.plant()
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
        // gaitfarm's controllers, one per gait, are written by its `hold`.
        if let Some(s) = c
            .setup
            .as_ref()
            .ok()
            .filter(|s| s.controller.step.is_none())
        {
            out.documents.push(stage::Document {
                name: skills::control::controller_file(&s.controller.name),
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
             leg's roll and pitch, are driven by no motor and fall by themselves (eqs. 4.1, \
             4.4) — and the controller compares its quantities, never \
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
    if s.controller.step.is_none() {
        // The return map says why (linearise's return-map stage).
        let model = Model::new(c.model);
        let x = skills::return_map::point_of(&g.walker());
        let l = skills::return_map::linearise(&model, &x, &g.commands);
        let rho = skills::return_map::spectral_radius(&skills::return_map::inner_block(&l.a));
        let r = skills::return_map::closure(&x, &l.end);
        text.push_str(&format!(
            " In one sentence: one execution of this gait multiplies an error of its start by \
             ρ = {rho:.2} (the return map's spectral radius), and a bang-bang controller \
             corrects nothing while the deviations are inside its tolerances, so from a closure \
             residual of {r:.3} the return map predicts {:.1} executions, open loop or \
             controlled; gaitfarm-control's step-to-step feedback brings ρ below 1.",
            skills::return_map::predicted_repeats(rho, r, c.model.failure.fall_rad),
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
