//! The experiment's figures: the example gait and its modifications
//! (8.1-8.5), the crossings of each case (8.8-8.14, 8.16-8.17, the other
//! obstacle kinds), the small fence and the example gait's crossing
//! (8.6-8.7), the transfer start (8.15), and each case's animation.

use model::{BipedState, Model, ModelParams, Terrain, Walker};
use skills::codes::{CodeTable, Codes, EXAMPLE_GAIT, triplets};
use skills::crossing::{Trial, TrialEnd, TrialStep};
use skills::modify::Modification;
use stage::readout::Animation;
use stage::{Figure, Series, SeriesStyle};

use super::cases::{Attempt, Case, ObstacleSpec, step_used};
use super::params::TransferWalk;

/// The free foot from `start` under `codes` without an exchange, checked
/// slice by slice on flat ground (figures 8.1-8.5): points (x, z) in mm and
/// whether every command ran.
fn example_trace(
    model: &Model,
    table: &CodeTable,
    start: &Walker,
    codes: &[Codes],
) -> (Vec<(f64, f64)>, bool) {
    let flat = Terrain::flat();
    let mut w = *start;
    let f = w.free_foot(model);
    let mut pts = vec![(1000.0 * f[0], 1000.0 * f[2])];
    for &c in codes {
        match w.advance(model, &flat, table.command(c)) {
            Ok(n) => {
                w = n;
                let f = w.free_foot(model);
                pts.push((1000.0 * f[0], 1000.0 * f[2]));
            }
            Err(_) => return (pts, false),
        }
    }
    (pts, true)
}

/// Figures 8.1-8.5: the free foot under the example gait, started at
/// `start_deg` (θ ψ φ η ζ, degrees), and under its modifications.
pub(super) fn example_figures(
    params: ModelParams,
    start_deg: [f64; 5],
    table: &CodeTable,
) -> Vec<Figure> {
    let model = Model::new(params);
    let q = start_deg.map(f64::to_radians);
    let start = Walker::at_origin(BipedState::at_rest(q));
    let g = EXAMPLE_GAIT.to_vec();
    let series = |label: String, codes: &[Codes], style| {
        let (pts, ok) = example_trace(&model, table, &start, codes);
        Series {
            label: format!("{label}{}", if ok { "" } else { " (fails)" }),
            style,
            points: pts,
        }
    };
    let mut figs = vec![Figure {
        name: "qualitative-fig8-1-example".into(),
        title: format!(
            "Figure 8.1: the free foot under the example gait {} every 0.04 s",
            triplets(&g)
        ),
        x_label: "free foot x (mm)".into(),
        y_label: "free foot height (mm)".into(),
        series: vec![series("example gait".into(), &g, SeriesStyle::Points)],
    }];
    use Modification::*;
    let groups: [(&str, &str, Vec<Modification>); 4] = [
        (
            "8-2",
            "Figure 8.2: stronger and weaker torques at the hip (motor 2) and the leg's pitch (motor 1)",
            vec![Add(1), Sub(1), Add(0), Sub(0)],
        ),
        (
            "8-3",
            "Figure 8.3: the leg's roll (motor 3) softer and stronger; the leg's pitch amplified",
            vec![Add(2), Sub(2), AmplifyUp(0), AmplifyDown(0)],
        ),
        (
            "8-4",
            "Figure 8.4: the leg's and the hip's roll amplified (motors 3 and 2)",
            vec![AmplifyUp(2), AmplifyDown(2), AmplifyUp(1), AmplifyDown(1)],
        ),
        (
            "8-5",
            "Figure 8.5: adding and removing motor commands",
            vec![Lengthen, Shorten],
        ),
    ];
    for (n, title, mods) in groups {
        let mut s = vec![series("original".into(), &g, SeriesStyle::Points)];
        for m in mods {
            if let Some(mg) = m.apply(&g, 12) {
                s.push(series(m.name(), &mg, SeriesStyle::Points));
            }
        }
        figs.push(Figure {
            name: format!("qualitative-fig{n}-modifications"),
            title: title.into(),
            x_label: "free foot x (mm)".into(),
            y_label: "free foot height (mm)".into(),
            series: s,
        });
    }
    figs
}

/// How far apart the panels of a case's figures are, mm.
const PANEL_MM: f64 = 80.0;

/// A short mark for a step in a panel: `k: G<n>` and its modifications
/// in the key of [`MARK_KEY`], repeats run-length coded (`A↓3×2`).
fn step_mark(k: usize, s: &TrialStep) -> String {
    let short = |m: &Modification| match *m {
        Modification::Add(i) => format!("+{}", i + 1),
        Modification::Sub(i) => format!("-{}", i + 1),
        Modification::Shorten => "S".into(),
        Modification::Lengthen => "L".into(),
        Modification::AmplifyUp(i) => format!("A↑{}", i + 1),
        Modification::AmplifyDown(i) => format!("A↓{}", i + 1),
    };
    let mut parts = vec![format!("G{}", s.candidate.origin + 1)];
    let mut run: Option<(String, usize)> = None;
    for m in &s.candidate.path {
        let t = short(m);
        match &mut run {
            Some((r, n)) if *r == t => *n += 1,
            _ => {
                if let Some((r, n)) = run.take() {
                    parts.push(if n > 1 { format!("{r}×{n}") } else { r });
                }
                run = Some((t, 1));
            }
        }
    }
    if let Some((r, n)) = run {
        parts.push(if n > 1 { format!("{r}×{n}") } else { r });
    }
    let full = format!("{k}: {}", parts.join(" "));
    if full.chars().count() > 14 {
        let mut t: String = full.chars().take(13).collect();
        t.push('…');
        t
    } else {
        full
    }
}

/// The key of the step marks.
const MARK_KEY: &str = "k: step k's gait: Gn repertoire gait n, then +i/-i add/sub on motor i, \
                        A↑i/A↓i amplify up/down, S shorten, L lengthen (qualitative-steps.csv)";

/// Free-foot dots over the obstacle's profile, one panel per obstacle
/// (left to right in the case's order), one series per step number; each
/// panel is labelled with its obstacle and each step with what it used.
pub(super) fn case_figures(model: &Model, case: &Case, atts: &[&Attempt]) -> Vec<Figure> {
    let fig = if case.figure.is_empty() {
        String::new()
    } else {
        format!("Figure {}: ", case.figure)
    };
    let stem = format!(
        "qualitative-{}{}",
        if case.figure.is_empty() {
            String::new()
        } else {
            format!("fig{}-", case.figure.replace('.', "-"))
        },
        case.name
    );
    let mut out = Vec::new();
    for view in ["pitch", "roll"] {
        out.push(case_figure(model, case, atts, view, &fig, &stem));
    }
    out
}

/// One view of [`case_figures`]: `pitch`, x from the obstacle's near edge,
/// or `roll`, y from the support foot at the start; `fig` heads its title
/// and `stem` its name.
fn case_figure(
    model: &Model,
    case: &Case,
    atts: &[&Attempt],
    view: &str,
    fig: &str,
    stem: &str,
) -> Figure {
    let max_steps = atts.iter().map(|a| a.trial.steps.len()).max().unwrap_or(0);
    let mut series: Vec<Series> = (0..max_steps)
        .map(|k| Series {
            label: format!("step {}", k + 1),
            style: SeriesStyle::Points,
            points: Vec::new(),
        })
        .collect();
    // Per panel, its x and its steps' marks.
    let mut marks: Vec<(f64, Vec<String>)> = Vec::new();
    let mut top = f64::NEG_INFINITY;
    let mut bottom = f64::INFINITY;
    for (p, at) in atts.iter().enumerate() {
        let off = PANEL_MM * p as f64;
        marks.push((
            off - 30.0,
            at.trial
                .steps
                .iter()
                .enumerate()
                .map(|(k, s)| step_mark(k + 1, s))
                .collect(),
        ));
        let (steps, profile) = panel(model, case, at, view, off);
        for (k, pts) in steps.into_iter().enumerate() {
            top = pts.iter().map(|p| p.1).fold(top, f64::max);
            bottom = pts.iter().map(|p| p.1).fold(bottom, f64::min);
            series[k].points.extend(pts);
        }
        top = profile.iter().map(|p| p.1).fold(top, f64::max);
        bottom = profile.iter().map(|p| p.1).fold(bottom, f64::min);
        series.push(Series {
            label: String::new(),
            style: if view == "pitch" {
                SeriesStyle::Terrain
            } else {
                SeriesStyle::Dashed
            },
            points: profile,
        });
    }
    series.extend(mark_series(case, atts, marks, top, bottom));
    let labels: Vec<&str> = atts
        .iter()
        .map(|a| case.obstacles[a.obstacle].label.as_str())
        .collect();
    Figure {
        name: format!("{stem}-{view}"),
        title: format!(
            "{fig}{}, {view}: free foot every 0.04 s, {} to {}",
            case.name,
            labels.first().copied().unwrap_or(""),
            labels.last().copied().unwrap_or("")
        ),
        x_label: if view == "pitch" {
            format!("x from the obstacle's near edge (mm), panels {PANEL_MM} mm apart")
        } else {
            format!(
                "y from the support foot at the start (mm), panels {PANEL_MM} mm apart; dashed: fence top"
            )
        },
        y_label: "free foot height (mm)".into(),
        series,
    }
}

/// A series' points, (x, y) in mm.
type Points = Vec<(f64, f64)>;

/// The panel at `off` of attempt `at`: the free foot's dots of each step,
/// and the obstacle's profile (`pitch`) or its top (`roll`).
fn panel(model: &Model, case: &Case, at: &Attempt, view: &str, off: f64) -> (Vec<Points>, Points) {
    let ox = at.terrain.obstacles[0].x;
    let oy = at.trial.start.foot[1];
    let steps: Vec<Points> = at
        .trial
        .steps
        .iter()
        .map(|s| {
            s.execution
                .trace
                .iter()
                .map(|w| {
                    let f = w.free_foot(model);
                    let h = if view == "pitch" {
                        1000.0 * (f[0] - ox)
                    } else {
                        1000.0 * (f[1] - oy)
                    };
                    (off + h, 1000.0 * f[2])
                })
                .collect()
        })
        .collect();
    let profile: Points = if view == "pitch" {
        (-40..=40)
            .map(|i| {
                let x = ox + f64::from(i) / 1000.0;
                let s = at.terrain.surface(x);
                (
                    off + f64::from(i),
                    if s.solid { 1000.0 * s.height } else { -10.0 },
                )
            })
            .collect()
    } else {
        let h = 1000.0 * case.obstacles[at.obstacle].height.max(0.0);
        vec![(off - 30.0, h), (off + 30.0, h)]
    };
    (steps, profile)
}

/// Above the data (`top`, `bottom`): the key, then each panel's obstacle
/// and its steps' marks, one row each (a row is 1/25 of the data's height).
fn mark_series(
    case: &Case,
    atts: &[&Attempt],
    marks: Vec<(f64, Vec<String>)>,
    top: f64,
    bottom: f64,
) -> Vec<Series> {
    let row = ((top - bottom) / 25.0).max(0.5);
    let rows = marks.iter().map(|m| m.1.len()).max().unwrap_or(0);
    let head = top + row * (rows as f64 + 2.0);
    let mut series = vec![Series {
        label: MARK_KEY.into(),
        style: SeriesStyle::Text,
        points: vec![(-30.0, head + 2.0 * row)],
    }];
    for ((x, steps), at) in marks.into_iter().zip(atts) {
        series.push(Series {
            label: case.obstacles[at.obstacle].label.clone(),
            style: SeriesStyle::Text,
            points: vec![(x, head)],
        });
        for (k, m) in steps.into_iter().enumerate() {
            series.push(Series {
                label: m,
                style: SeriesStyle::Text,
                points: vec![(x, head - row * (k as f64 + 1.0))],
            });
        }
    }
    series
}

/// The free foot's dots of each step, x from `ox`, labelled with what the
/// step executed.
fn step_dots(model: &Model, steps: &[TrialStep], ox: f64) -> Vec<Series> {
    steps
        .iter()
        .enumerate()
        .map(|(k, s)| Series {
            label: format!("step {}: {}", k + 1, step_used(s)),
            style: SeriesStyle::Points,
            points: s
                .execution
                .trace
                .iter()
                .map(|w| {
                    let f = w.free_foot(model);
                    (1000.0 * (f[0] - ox), 1000.0 * f[2])
                })
                .collect(),
        })
        .collect()
}

/// Figures 8.6-8.7: a case's crossing of the small fence.
pub(super) fn single_crossing_figure(model: &Model, case: &Case, at: &Attempt) -> Figure {
    let ox = at.terrain.obstacles[0].x;
    let mut series = step_dots(model, &at.trial.steps, ox);
    series.push(Series::ground(&at.terrain, ox, -40..=40));
    Figure {
        name: "qualitative-fig8-6-8-7-small-fence".into(),
        title: format!(
            "Figures 8.6-8.7: `{}` crosses the {} with modified gaits",
            case.name, case.obstacles[at.obstacle].label
        ),
        x_label: "x from the fence's near edge (mm)".into(),
        y_label: "free foot height (mm)".into(),
        series,
    }
}

/// Figures 8.6-8.7 from the example gait: the free foot's dots of its
/// trial `tr` over `terrain`, the fence `spec`.
pub(super) fn example_crossing_figure(
    model: &Model,
    spec: &ObstacleSpec,
    terrain: &Terrain,
    tr: &Trial,
) -> Figure {
    let ox = terrain.obstacles[0].x;
    let mut series = step_dots(model, &tr.steps, ox);
    series.push(Series::ground(terrain, ox, -40..=40));
    let outcome = match tr.end {
        TrialEnd::Crossed => "crosses".to_string(),
        e => format!("does not cross (`{}`)", e.name()),
    };
    Figure {
        name: "qualitative-fig8-6-8-7-example-gait".into(),
        title: format!(
            "Figures 8.6-8.7 from the example gait {}: the search {outcome} the {}",
            triplets(&EXAMPLE_GAIT),
            spec.label
        ),
        x_label: "x from the fence's near edge (mm)".into(),
        y_label: "free foot height (mm)".into(),
        series,
    }
}

/// Figure 8.15: the feet at the transfer walk's step ends (toward the
/// fence, which stood from its start) and the first attempt from where it
/// ended.
pub(super) fn transfer_figure(model: &Model, case: &Case, first: &Attempt) -> Figure {
    let approach = &first.approach;
    let ox = first.terrain.obstacles[0].x;
    let feet = |w: &Walker| {
        [(1000.0 * (w.foot[0] - ox), 0.0), {
            let f = w.free_foot(model);
            (1000.0 * (f[0] - ox), 1000.0 * f[2])
        }]
    };
    let mut series = Vec::new();
    for by in [TransferWalk::Controller, TransferWalk::Search] {
        let points: Vec<(f64, f64)> = approach
            .ends
            .iter()
            .zip(&approach.by)
            .filter(|(_, b)| **b == by)
            .flat_map(|(w, _)| feet(w))
            .collect();
        if !points.is_empty() {
            series.push(Series {
                label: format!(
                    "feet at the approach's step ends ({})",
                    match by {
                        TransferWalk::Search => "search",
                        _ => "controller",
                    }
                ),
                style: SeriesStyle::Squares,
                points,
            });
        }
    }
    for (k, s) in first.trial.steps.iter().enumerate() {
        series.push(Series {
            label: format!("step {}: {}", k + 1, step_used(s)),
            style: SeriesStyle::Points,
            points: s
                .execution
                .trace
                .iter()
                .map(|w| {
                    let f = w.free_foot(model);
                    (1000.0 * (f[0] - ox), 1000.0 * f[2])
                })
                .collect(),
        });
    }
    series.push(Series::ground(&first.terrain, ox, -100..=40));
    let reached = match approach.by.last() {
        Some(TransferWalk::Search) => "with the search",
        Some(_) => "with gaitfarm's controller",
        None => "(no step walked)",
    };
    Figure {
        name: "qualitative-fig8-15-transfer-start".into(),
        title: format!(
            "Figure 8.15: the transfer start, reached by walking toward the fence {reached}; \
             then the attempt at the {}",
            case.obstacles[first.obstacle].label
        ),
        x_label: "x from the fence's near edge (mm)".into(),
        y_label: "height (mm)".into(),
        series,
    }
}

/// The highest crossing (or, for the other obstacle kinds, the first
/// one) as an animation.
pub(super) fn case_animation(model: &Model, case: &Case, atts: &[&Attempt]) -> Option<Animation> {
    let at = atts
        .iter()
        .filter(|a| a.trial.end == TrialEnd::Crossed)
        .max_by(|a, b| {
            let h = |x: &Attempt| case.obstacles[x.obstacle].height_mm;
            h(a).total_cmp(&h(b)).then(b.obstacle.cmp(&a.obstacle))
        })?;
    let mut frames = vec![at.trial.start];
    for s in &at.trial.steps {
        frames.extend(s.execution.trace.iter().copied());
    }
    let label = &case.obstacles[at.obstacle].label;
    Some(Animation::of_walk(
        model,
        &at.terrain,
        format!("qualitative-{}-{}", case.name, label.replace(' ', "-")),
        format!("`{}` crosses the {label} with modified gaits", case.name),
        &frames,
    ))
}
