//! The experiment's notes: the climbs for lifting gaits, the pairs and
//! their codes, each case of the crossings, the example gait's crossing,
//! the modifications' usage, the exemplars, and the readings of what
//! chapter 8 leaves unprinted.

use model::{Model, Walker};
use skills::codes::{EXAMPLE_GAIT, triplets};
use skills::crossing::{
    CrossingParams, DepthStat, Evaluation, FAILURE_CLASSES, TieBreak, TrainingKeeps, Trial,
    TrialEnd,
};
use skills::exemplars::EXEMPLARS_FILE;
use skills::lift::{Base, Climb, Lifted, Pair};
use skills::modify::Modification;

use super::cases::{Attempt, Case, FenceReach, fmt_mm, step_used};
use super::params::{QualitativeParams, STRENGTHS, TransferWalk};

/// The climbs for lifting gaits from the `bases` (their `pool` of
/// executable gaits, `max_depth` the depth allowed).
pub(super) fn lift_note(
    bases: &[Base],
    climbs: &[Climb],
    pool: &[Lifted],
    max_depth: u64,
) -> String {
    let highest = pool
        .iter()
        .map(|l| l.peak_m)
        .fold(f64::NEG_INFINITY, f64::max);
    let base_peak = climbs
        .iter()
        .filter_map(|cl| cl.path_peaks_m.first().copied())
        .fold(f64::NEG_INFINITY, f64::max);
    let base_peaks: Vec<String> = climbs
        .iter()
        .zip(bases)
        .filter_map(|(cl, b)| {
            cl.path_peaks_m
                .first()
                .map(|p| format!("{} {:.1} mm", b.name, 1000.0 * p))
        })
        .take(2)
        .collect();
    let depths: Vec<usize> = climbs
        .iter()
        .filter(|cl| !cl.path_peaks_m.is_empty())
        .map(|cl| cl.path_peaks_m.len() - 1)
        .collect();
    let at_limit = depths.iter().filter(|&&d| d as u64 >= max_depth).count();
    let deepest = depths.iter().copied().max().unwrap_or(0);
    let stops = if depths.is_empty() {
        String::new()
    } else if at_limit == 0 {
        format!(
            " Every climb stopped at a local maximum, where no modification lifts the foot \
             higher: at depth {} to {} of the {} allowed (`lift.max-depth`).",
            depths.iter().copied().min().unwrap_or(0),
            deepest,
            max_depth
        )
    } else {
        format!(
            " {} of {} climbs reached the depth limit ({}, `lift.max-depth`); the others \
             stopped at a local maximum, where no modification lifts the foot higher.",
            at_limit,
            depths.len(),
            max_depth
        )
    };
    format!(
        "Lifting gaits: the climb over modified gaits started from {} forward base steps \
         (the named forward gaits and gait discovery's candidates whose recorded commands are \
         codes); as recorded they lift the swinging foot at most {:.1} mm (peak clearance; {}). \
         It evaluated {} executable gaits; the highest lifts the foot {:.1} mm. \
         `qualitative-lift.csv` gives the peak at each depth of each climb.{stops}",
        bases.len(),
        1000.0 * base_peak,
        base_peaks.join(", "),
        pool.len(),
        1000.0 * highest
    )
}

/// Pair `k` (of `bases`' climbs, for the targets of `p.lift`): its first
/// gait `f` and its second `s`.
pub(super) fn pair_note(
    bases: &[Base],
    p: &QualitativeParams,
    k: usize,
    f: &Lifted,
    s: &Lifted,
) -> String {
    let n = bases.len();
    let base_of = |l: &Lifted| {
        if l.base == n {
            "the first gait".to_string()
        } else {
            format!("`{}`", bases[l.base].name)
        }
    };
    let target = 1000.0 * [p.lift.strong_m, p.lift.weak_m][k];
    format!(
        "The {} pair (thesis: its gaits lift the foot about {:.0} mm, 8.2.1; here \
         {:.1} mm and {:.1} mm): the first gait {} lifts the swinging foot {:.1} mm \
         ({:+.1} mm from the thesis's {:.0} mm) and steps {:.1} mm, climbed from {} \
         at depth {}; the second {} (from where the first ends) lifts it {:.1} mm \
         ({:+.1} mm) and steps {:.1} mm, climbed from {} at depth {}. Neither lets \
         the foot below {:.1} mm.",
        STRENGTHS[k],
        target,
        1000.0 * f.peak_m,
        1000.0 * s.peak_m,
        triplets(&f.codes),
        1000.0 * f.peak_m,
        1000.0 * f.peak_m - target,
        target,
        1000.0 * f.step_m,
        base_of(f),
        f.path.len(),
        triplets(&s.codes),
        1000.0 * s.peak_m,
        1000.0 * s.peak_m - target,
        1000.0 * s.step_m,
        base_of(s),
        s.path.len(),
        1000.0 * f.low_m.min(s.low_m),
    )
}

/// No pair `k`.
pub(super) fn no_pair_note(k: usize) -> String {
    format!(
        "No {} pair: the climb found no executable lifting gait for both legs.",
        STRENGTHS[k]
    )
}

/// The code-to-torque mapping in words, from the pairs' tables.
pub(super) fn code_note(pairs: &[Option<Pair>]) -> Option<String> {
    let all: Vec<&Pair> = pairs.iter().flatten().collect();
    let same = all.windows(2).all(|w| w[0].table == w[1].table);
    let shown: Vec<&Pair> = if same {
        all.iter().take(1).copied().collect()
    } else {
        all.clone()
    };
    let parts: Vec<String> = shown
        .iter()
        .map(|p| {
            let t = &p.table;
            let row = |m: usize| {
                format!(
                    "u{} {:.3} to {:.3} N m in steps of {:.3}",
                    m + 1,
                    t.torque(m, 0),
                    t.torque(m, skills::codes::MAX_CODE),
                    t.per_code_nm[m]
                )
            };
            format!(
                "{} code {} is the neutral torque ({:.3}, {:.3}, {:.3} N m) of the search that \
                 found its base; {}, {}, {}",
                if same && all.len() > 1 {
                    "for both pairs".to_string()
                } else {
                    format!("for the {} pair", p.strength)
                },
                t.neutral_code,
                t.neutral_nm[0],
                t.neutral_nm[1],
                t.neutral_nm[2],
                row(0),
                row(1),
                row(2)
            )
        })
        .collect();
    (!parts.is_empty()).then(|| {
        format!(
            "Torque codes (8.1.2, `model.codes`): {}. `qualitative-codes.csv` lists every code 0-9.",
            parts.join("; ")
        )
    })
}

/// One case of the crossings in words: how it started (a transfer case: its
/// walk toward the obstacle), what it crossed, and why it stops where it
/// does.
#[allow(clippy::too_many_arguments)]
pub(super) fn case_note(
    model: &Model,
    case: &Case,
    atts: &[&Attempt],
    reach: FenceReach,
    thesis: Option<stage::thesis::ThesisValue>,
    p: &QualitativeParams,
) -> String {
    let transfer = transfer_clause(model, case, atts, p);
    let mut s = format!(
        "`{}` ({} pair, {}, start {} mm before the obstacle{transfer}): ",
        case.name,
        STRENGTHS[case.pair],
        if case.training {
            "training"
        } else {
            "no training"
        },
        fmt_mm(case.gap_m),
    );
    let fences = atts
        .iter()
        .any(|a| case.obstacles[a.obstacle].height_mm.is_finite());
    if atts
        .iter()
        .any(|a| case.obstacles[a.obstacle].height_mm.is_nan())
    {
        let crossed: Vec<&str> = atts
            .iter()
            .filter(|a| a.trial.end == TrialEnd::Crossed)
            .map(|a| case.obstacles[a.obstacle].label.as_str())
            .collect();
        s += &format!(
            "crossed {} of {} ({}). ",
            crossed.len(),
            atts.len(),
            crossed.join(", ")
        );
    }
    if fences {
        s += &format!(
            "crosses fences of up to {} mm (every fence up to it crossed with both legs){}; the \
             highest crossed with both legs {} mm, with at least one leg {} mm. ",
            reach.up_to,
            thesis.map_or(String::new(), |t| format!(" (thesis {t})")),
            reach.both,
            reach.one
        );
    }
    // Why the metric stops where it does: the lowest fence not crossed
    // (for the other obstacle kinds, the first one not crossed), measured.
    let next = if fences {
        atts.iter()
            .filter(|a| {
                case.obstacles[a.obstacle].height_mm.is_finite() && a.trial.end != TrialEnd::Crossed
            })
            .min_by(|a, b| {
                let h = |x: &Attempt| case.obstacles[x.obstacle].height_mm;
                h(a).total_cmp(&h(b)).then(a.obstacle.cmp(&b.obstacle))
            })
    } else {
        atts.iter().find(|a| a.trial.end != TrialEnd::Crossed)
    };
    if let Some(at) = next {
        s += &stop_clause(model, case, at, fences, p);
    }
    s
}

/// A transfer case's walks toward the obstacle, which stood from their
/// start (empty for the other cases).
fn transfer_clause(model: &Model, case: &Case, atts: &[&Attempt], p: &QualitativeParams) -> String {
    if !case.transfer {
        return String::new();
    }
    let Some(first) = atts.first() else {
        return String::new();
    };
    let steps: Vec<usize> = atts.iter().map(|a| a.approach.ends.len()).collect();
    let (lo, hi) = (
        steps.iter().copied().min().unwrap_or(0),
        steps.iter().copied().max().unwrap_or(0),
    );
    let ap = &first.approach;
    let by = |k: TransferWalk| ap.by.iter().filter(|&&b| b == k).count();
    let near = first.terrain.obstacles.first().map_or(0.0, |o| o.x);
    let s = &first.trial.start;
    let front = s.foot[0].max(s.free_foot(model)[0]);
    format!(
        ", after walking toward the fence, standing from the start {} of the first gait's strides \
         plus {} mm ahead (`transfer-steps`, `gap-m`): {} steps{} (at the first fence: {} with \
         gaitfarm's controller on the pair's first gait, a departure: the thesis walks with its \
         chapter 7 gait controller, which on this model holds a named gait at most 6 executions, \
         see `gaitfarm-control-hold.csv`; {} with the `{}` search; it stopped because {}; the \
         crossing started with the front foot {:.1} mm before the fence)",
        p.transfer_steps,
        fmt_mm(p.gap_m),
        if lo == hi {
            lo.to_string()
        } else {
            format!("{lo}-{hi}")
        },
        if lo == hi { "" } else { " by fence" },
        by(TransferWalk::Controller),
        by(TransferWalk::Search),
        p.transfer_search,
        ap.stop.as_deref().unwrap_or("it walked no step"),
        1000.0 * (near - front),
    )
}

/// Why `case` stops at attempt `at`: the fence just above its highest
/// crossing (`fences`), or the first obstacle not crossed, measured.
fn stop_clause(
    model: &Model,
    case: &Case,
    at: &Attempt,
    fences: bool,
    p: &QualitativeParams,
) -> String {
    let tr = &at.trial;
    let (peak, by_depth) = peak_by_depth(tr);
    let why = no_gait_why(tr);
    let o = &at.terrain.obstacles[0];
    let last = tr
        .steps
        .last()
        .and_then(|s| s.execution.result.as_ref().ok())
        .unwrap_or(&tr.start);
    let rel = |x: f64| format!("{:.1}", 1000.0 * (x - o.x));
    format!(
        "{} {}: it ended `{}` after {} steps with {} feet across (at most {}), the support \
         foot at {} mm and the free foot at {} mm from its near edge (across beyond {} mm); \
         the highest the swinging foot rose in any gait its searches evaluated, executable or \
         not, was {:.1} mm (by modification depth, mm: {}).{why}",
        if fences {
            "The fence just above,"
        } else {
            "At the first not crossed,"
        },
        case.obstacles[at.obstacle].label,
        tr.end.name(),
        tr.steps.len(),
        last_across(model, last, at.beyond_x, &p.crossing),
        tr.most_feet_across,
        rel(last.foot[0]),
        rel(last.free_foot(model)[0]),
        rel(at.beyond_x),
        1000.0 * peak,
        by_depth.join(", ")
    )
}

/// The highest the swinging foot rose in any gait `tr`'s searches
/// evaluated, m, and by modification depth, as `depth: mm`.
fn peak_by_depth(tr: &Trial) -> (f64, Vec<String>) {
    let all: Vec<&DepthStat> = tr
        .steps
        .iter()
        .flat_map(|s| &s.depths)
        .chain(tr.failed_search.iter().flatten())
        .collect();
    let peak = all
        .iter()
        .map(|d| d.peak_m)
        .fold(f64::NEG_INFINITY, f64::max);
    let deepest = all.iter().map(|d| d.depth).max().unwrap_or(0);
    let by_depth: Vec<String> = (0..=deepest)
        .filter_map(|d| {
            let p = all
                .iter()
                .filter(|x| x.depth == d)
                .map(|x| x.peak_m)
                .fold(f64::NEG_INFINITY, f64::max);
            p.is_finite().then(|| format!("{d}: {:.1}", 1000.0 * p))
        })
        .collect();
    (peak, by_depth)
}

/// Where `tr` ended with no executable gait, what its last search found.
fn no_gait_why(tr: &Trial) -> String {
    let fails = tr.failed_search_failures();
    if tr.end == TrialEnd::NoExecutableGait {
        format!(
            " Its last search found no executable gait among {} (up to depth {}): {}.",
            fails.iter().sum::<u32>(),
            tr.failed_search
                .as_ref()
                .map_or(0, |d| d.len().saturating_sub(1)),
            FAILURE_CLASSES
                .iter()
                .zip(fails)
                .map(|(c, n)| format!("{n} {c}"))
                .collect::<Vec<_>>()
                .join(", ")
        )
    } else {
        String::new()
    }
}

fn last_across(model: &Model, w: &Walker, beyond_x: f64, p: &CrossingParams) -> u8 {
    p.crossed.feet_across(model, w, beyond_x)
}

/// Figures 8.6-8.7 as the thesis ran them, in words: the trial `tr` of the
/// example gait alone over a fence `h` m high.
pub(super) fn example_crossing_note(p: &QualitativeParams, h: f64, tr: &Trial) -> String {
    let nodes: u64 = tr
        .steps
        .iter()
        .flat_map(|s| &s.depths)
        .chain(tr.failed_search.iter().flatten())
        .map(|d| u64::from(d.nodes))
        .sum();
    let fails = tr.failed_search_failures();
    let why = if tr.end == TrialEnd::NoExecutableGait {
        format!(
            "; its last search found no executable gait: {}",
            FAILURE_CLASSES
                .iter()
                .zip(fails)
                .map(|(c, n)| format!("{n} {c}"))
                .collect::<Vec<_>>()
                .join(", ")
        )
    } else {
        String::new()
    };
    format!(
        "Figures 8.6-8.7 as the thesis ran them (8.2.1: \"the search started from the gait displayed \
         in Figure 8.1\"): from the example gait {} alone, at its printed start read as degrees, \
         with a {} mm fence {} mm ahead of the front foot and no training, the search {}: it \
         ended `{}` after {} steps with at most {} feet across, evaluating {nodes} gaits ({}){why}. \
         `qualitative-fig8-6-8-7-small-fence` shows the strong pair's first crossing instead.",
        triplets(&EXAMPLE_GAIT),
        fmt_mm(h),
        fmt_mm(p.gap_m),
        if tr.end == TrialEnd::Crossed {
            "crosses it"
        } else {
            "does not cross it"
        },
        tr.end.name(),
        tr.steps.len(),
        tr.most_feet_across,
        if tr.steps.is_empty() {
            "no step".to_string()
        } else {
            tr.steps
                .iter()
                .enumerate()
                .map(|(k, s)| format!("step {}: {}", k + 1, step_used(s)))
                .collect::<Vec<_>>()
                .join("; ")
        }
    )
}

/// How often the executed gaits used each modification (`use_all`, and
/// in crossings `use_crossed`); the searches evaluated `total_nodes` gaits.
pub(super) fn usage_note(use_all: &[u64; 14], use_crossed: &[u64; 14], total_nodes: u64) -> String {
    let used = use_all.iter().filter(|&&u| u > 0).count();
    let used_x = use_crossed.iter().filter(|&&u| u > 0).count();
    let mut order: Vec<usize> = (0..14).collect();
    order.sort_by(|&i, &j| use_all[j].cmp(&use_all[i]).then(i.cmp(&j)));
    format!(
        "Modification usage: the executed gaits used {used} of the 14 modifications ({used_x} in \
         crossings that succeeded); the thesis: 4 of its 16. Most used: {}. The searches evaluated \
         {total_nodes} gaits in all (`qualitative-usage.csv`).",
        order
            .iter()
            .take(4)
            .filter(|&&i| use_all[i] > 0)
            .map(|&i| format!("{} ({})", Modification::ALL[i].name(), use_all[i]))
            .collect::<Vec<_>>()
            .join(", ")
    )
}

/// The `n` crossings written as chapter 9's exemplars.
pub(super) fn exemplars_note(n: usize) -> String {
    format!(
        "{n} successful crossings are written to `{EXEMPLARS_FILE}` as chapter 9's exemplars \
         (`gaitfarm exemplars show DIR` lists them)."
    )
}

/// The readings of what chapter 8 leaves unprinted, each a named option or
/// stated rule (`max_sink_m`: the crossing sink limit).
pub(super) fn readings_note(p: &QualitativeParams, max_sink_m: f64) -> String {
    format!(
        "Readings of what chapter 8 leaves unprinted, each a named option or stated rule: the \
         code-to-torque mapping is `model.codes` (see the model of record); a gait of odd length \
         n is amplified with its first ⌊n/2⌋ slices as the first half; `lengthen` appends each \
         motor's mean code rounded half away from zero; the evaluation (\"displacement toward and \
         across\") is `crossing.evaluation = \"{}\"`: {}, to the end of the step or to the last \
         slice before a failure; ties in the hill climb are `crossing.tie-break = \"{}\"`: {}, and \
         no gait is evaluated twice in one search; a search gives up after depth {} \
         (`crossing.max-depth`), a crossing after {} executed gaits (`crossing.max-steps`, the \
         step limit); crossed is `crossing.crossed = \"{}\"`: a foot is across when it stands \
         beyond a fence's or trench's far edge or a step's or slope's near edge at a step end, and \
         an obstacle is crossed when both feet are; the obstacle's near edge is {} mm ahead of the \
         front foot (`gap-m`), closer and further by {} mm; training keeps `{}` gaits; \
         \"several steps away from the fence\" (8.2.3) is {} of the pair's first gait's strides \
         (its front foot's advance from the pair's start) plus `gap-m`, the fence standing from \
         the start, and transfer walks toward it with {} (`transfer-walk = \"{}\"`), a step \
         that would put a foot at or beyond the fence's near edge not taken, at most {} steps \
         (`transfer-max-steps`); \"crosses fences of up to h\" (8.2) is every fence tried of \
         height at most h crossed with both legs (the highest crossed is a departure row); a \
         modified gait has at most {} slices; the free foot may sink {} mm (the crossing limit).",
        p.crossing.evaluation.name(),
        match p.crossing.evaluation {
            Evaluation::SwingFootForward => "the swinging foot's forward displacement",
            Evaluation::HipForward => "the hip's forward displacement",
        },
        p.crossing.tie_break.name(),
        match p.crossing.tie_break {
            TieBreak::FirstGenerated =>
                "the gait generated first wins (repertoire order, then add, sub, shorten, \
                 lengthen, amplify-up, amplify-down, motors 1-3)",
            TieBreak::LastGenerated => "the gait generated last wins",
        },
        p.crossing.max_depth,
        p.crossing.max_steps,
        p.crossing.crossed.name(),
        fmt_mm(p.gap_m),
        fmt_mm(p.shift_m),
        match p.training_keeps {
            TrainingKeeps::Executed => "executed",
            TrainingKeeps::Crossings => "crossings",
        },
        p.transfer_steps,
        match p.transfer_walk {
            TransferWalk::Controller => "gaitfarm's controller on the pair's first gait (a \
                 departure) until it fails to execute the gait, the crossing starting there"
                .to_string(),
            TransferWalk::ControllerThenSearch => format!(
                "gaitfarm's controller on the pair's first gait (a departure), then the `{}` \
                 search where it cannot hold the gait (gaitfarm's)",
                p.transfer_search
            ),
            TransferWalk::Search => format!("the `{}` search", p.transfer_search),
        },
        p.transfer_walk.name(),
        p.transfer_max_steps,
        p.crossing.max_slices,
        fmt_mm(max_sink_m),
    )
}
