//! Figures 7.5, 7.6 and 7.11: every start that leans the gait's way, after
//! n = 0..N search steps toward the gait's start.

use serde::{Deserialize, Serialize};

use super::{Kind, Setup, StudyContext, control, fig, no_setup, prepare, start_of};
use model::base::rng::UnitRng;
use model::{Model, Terrain};
use skills::search::walk;
use stage::thesis;
use stage::{
    Artifacts, Figure, Metric, Series, SeriesStyle, StageKey, StageOutput, Table, TypedStage,
};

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
    type Inputs = K::Inputs;
    type Context = StudyContext;
    type Output = StartOutcome;
    const KEY: StageKey = StageKey {
        experiment: K::EXPERIMENT,
        stage: "starts",
    };
    fn prepare(m: &K::Inputs, a: &Artifacts) -> StudyContext {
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
        let searcher = s
            .gait
            .searcher_toward_start(&model, &terrain, &s.toward, s.toward_weights);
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
        let candidates = outputs.len();
        if K::PROCEDURE_METRICS {
            out.metrics
                .push(thesis::metric(e, "candidates", candidates as f64));
            out.notes.extend(grid_note(s, candidates));
        }
        out.tables.push(starts_table(e, reps, &outputs));
        let first = first_controllable(reps, &outputs);
        let steps = SearchSteps::of::<K>(c, &outputs, &first);
        out.tables.push(steps.table);
        out.metrics.extend(steps.metric);
        // gaitfarm's controller (a departure) has no thesis metric: the
        // leaning cells it controls within the search steps.
        if s.controller.step.is_some() && candidates > 0 {
            let controlled = first.iter().filter(|f| f.is_some()).count();
            out.departures.push(stage::Departure::rate(
                e,
                format!("{}.leaning_cells_controlled", s.gait.name),
                format!("gaitfarm's step-to-step controller of `{}`", s.gait.name),
                stage::Count::new(controlled, candidates),
            ));
        }
        out.figures.push(steps_figure::<K>(
            candidates,
            &s.controller.name,
            steps.cumulative,
            steps.first,
            steps.mean_repeats,
        ));
        out.figures.push(histogram::<K>(c, &outputs));
        out.notes.push(starts_note::<K>(c, s, &outputs, &first));
    }
}

/// Why there are as many candidates as there are, when the numbers of the
/// grid show it.
fn grid_note(s: &Setup, candidates: usize) -> Option<String> {
    // The count is a property of the grid of 6.2.2, and the note
    // says so only when the grid's numbers show it.
    let level = s.feasible.iter().filter(|(_, q)| q[3] == 0.0).count();
    let tilted = s.feasible.len() - level;
    (tilted == 2 * candidates).then(|| {
        format!(
            "The {candidates} candidates follow from the grid of 6.2.2, not from the \
             biped: of the {} feasible cells, {level} (the middle η interval) have η = 0 \
             exactly and lean neither way, and the other {tilted} split evenly by the sign \
             of η, so {candidates} = {tilted}/2 lean the gait's way.",
            s.feasible.len(),
        )
    })
}

/// One row per try (start cell and n); controlled at `reps` executions.
fn starts_table(e: &str, reps: u64, outputs: &[StartOutcome]) -> Table {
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
    for o in outputs {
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
    per
}

/// First n after which each start was controllable.
fn first_controllable(reps: u64, outputs: &[StartOutcome]) -> Vec<Option<u64>> {
    outputs
        .iter()
        .map(|o| {
            o.tries
                .iter()
                .find(|t| t.repeats >= reps)
                .map(|t| t.search_steps)
        })
        .collect()
}

/// Per n = 0..N search steps: the table `{e}-search-steps`, the points of
/// its figure, and the metric of [`Kind::STEPS_METRIC`].
struct SearchSteps {
    table: Table,
    first: Vec<(f64, f64)>,
    cumulative: Vec<(f64, f64)>,
    mean_repeats: Vec<(f64, f64)>,
    metric: Option<Metric>,
}

impl SearchSteps {
    fn of<K: Kind>(c: &StudyContext, outputs: &[StartOutcome], first: &[Option<u64>]) -> Self {
        let e = K::EXPERIMENT;
        let n_max = c.control.search_steps;
        let candidates = outputs.len();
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
        let (mut firsts, mut cumul, mut mean_repeats) = (Vec::new(), Vec::new(), Vec::new());
        let mut metric = None;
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
            mean_repeats.push((n as f64, mean));
            cumul.push((n as f64, cumulative as f64));
            if let Some((name, at)) = K::STEPS_METRIC
                && at == n
                && candidates > 0
            {
                metric = Some(
                    thesis::metric(e, name, share(cumulative))
                        .with_count(cumulative as usize, candidates),
                );
            }
        }
        SearchSteps {
            table: steps,
            first: firsts,
            cumulative: cumul,
            mean_repeats,
            metric,
        }
    }
}

/// Figures 7.5 and 7.11: the starts controllable after n search steps, of
/// `candidates`, under the controller `controller`.
fn steps_figure<K: Kind>(
    candidates: usize,
    controller: &str,
    cumulative: Vec<(f64, f64)>,
    first: Vec<(f64, f64)>,
    mean_repeats: Vec<(f64, f64)>,
) -> Figure {
    Figure {
        name: format!("{}-{}", K::EXPERIMENT, fig(K::FIGURES[4])),
        title: format!(
            "Fig. {}: {} control after n search steps ({candidates} starts)",
            K::FIGURES[4],
            controller
        ),
        x_label: "search steps toward the gait's start, n".into(),
        y_label: "start positions (count)".into(),
        series: vec![
            Series {
                label: "controllable after n steps, cumulative".into(),
                style: SeriesStyle::Line,
                points: cumulative,
            },
            Series {
                label: "first controllable after n steps".into(),
                style: SeriesStyle::Points,
                points: first,
            },
            Series {
                label: "mean executions survived".into(),
                style: SeriesStyle::Dashed,
                points: mean_repeats,
            },
        ],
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
            " Why fewer are controllable than in the thesis: compare the trajectories above, \
             where the controller runs the gait from the gait's own start; a start no search can \
             bring closer than that cannot be controlled for longer.",
        );
    }
    text
}
