//! The selection of 6.3: the named gaits from the ranked walks, and the
//! candidate pool of the most linear steps of all walks.

use skills::gaits::{Direction, GAIT_NAMES, Gait};

use super::notes;
use super::{Context, StepCandidate, WalkStats};

/// The gait `name` cut from walk `w`'s most linear step.
pub(super) fn gait_of(c: &Context, w: &WalkStats, name: &str, selection: String) -> Gait {
    let s = &w.best[0];
    Gait {
        name: name.into(),
        direction: Direction::of(s.dx),
        selection,
        search: c.searches[w.search as usize].0.clone(),
        cell: w.cell,
        step: s.step,
        start: s.start,
        commands: s.commands.clone(),
        recorded: s.commands.clone(),
        linearised: false,
        step_length_m: s.dx,
        recorded_repeats: 0,
        repeats: 0,
    }
}

/// The named gaits from the `usable` walks (those with a step to cut), and
/// a note for each direction no walk took.
pub(super) fn named_gaits(c: &Context, usable: &[&WalkStats]) -> (Vec<Gait>, Vec<String>) {
    let mut gaits = Vec::new();
    let mut missing = Vec::new();
    let by_e = |a: &&&WalkStats, b: &&&WalkStats| {
        a.mean_end_evaluation
            .total_cmp(&b.mean_end_evaluation)
            .then(a.cell.cmp(&b.cell))
    };
    if let Some(w) = usable.iter().min_by(by_e) {
        gaits.push(gait_of(
            c,
            w,
            GAIT_NAMES[0],
            format!(
                "the walk with the lowest mean evaluation at its step ends ({:.4}) of {} long walks",
                w.mean_end_evaluation,
                usable.len()
            ),
        ));
    }
    for (dir, regular, fast) in [
        (Direction::Forward, GAIT_NAMES[1], GAIT_NAMES[2]),
        (Direction::Backward, GAIT_NAMES[3], GAIT_NAMES[4]),
    ] {
        let mine: Vec<&&WalkStats> = usable
            .iter()
            .filter(|w| Direction::of(w.forward_per_step_m) == dir)
            .collect();
        if mine.is_empty() {
            missing.push(notes::no_walk(dir, regular, fast));
            continue;
        }
        gaits.extend(of_direction(c, &mine, dir, regular, fast));
    }
    (gaits, missing)
}

/// The `regular` and the `fast` gait of direction `dir` from its walks
/// `mine` (not empty).
fn of_direction(
    c: &Context,
    mine: &[&&WalkStats],
    dir: Direction,
    regular: &str,
    fast: &str,
) -> [Gait; 2] {
    // Ranks by regularity (lower E first) and by speed (faster first).
    let rank = |key: &dyn Fn(&WalkStats) -> f64| {
        let mut order: Vec<usize> = (0..mine.len()).collect();
        order.sort_by(|&a, &b| key(mine[a]).total_cmp(&key(mine[b])));
        let mut r = vec![0; mine.len()];
        for (pos, i) in order.into_iter().enumerate() {
            r[i] = pos;
        }
        r
    };
    let e_rank = rank(&|w| w.mean_end_evaluation);
    let v_rank = rank(&|w| -w.forward_per_step_m * dir.sign());
    let regular_i = (0..mine.len())
        .min_by_key(|&i| (e_rank[i] + v_rank[i], e_rank[i]))
        .expect("non-empty");
    let fast_i = (0..mine.len())
        .min_by_key(|&i| (v_rank[i], e_rank[i]))
        .expect("non-empty");
    let w = mine[regular_i];
    let regular = gait_of(
        c,
        w,
        regular,
        format!(
            "the {} walk with the best sum of regularity rank ({}) and speed rank ({}) of {}",
            dir.name(),
            e_rank[regular_i] + 1,
            v_rank[regular_i] + 1,
            mine.len()
        ),
    );
    let w = mine[fast_i];
    let fast = gait_of(
        c,
        w,
        fast,
        format!(
            "the fastest {} walk ({:+.1} mm per step) of {}",
            dir.name(),
            1000.0 * w.forward_per_step_m,
            mine.len()
        ),
    );
    [regular, fast]
}

/// The candidate pool: the most linear steps of all `usable` walks, most
/// linear first, without the named `gaits`' own steps and counting a step
/// and its mirror image once.
pub(super) fn pool<'a>(
    c: &Context,
    usable: &[&'a WalkStats],
    gaits: &[Gait],
) -> Vec<(&'a WalkStats, &'a StepCandidate)> {
    let mut pool: Vec<(&WalkStats, &StepCandidate)> = usable
        .iter()
        .flat_map(|w| w.best.iter().map(move |s| (*w, s)))
        .collect();
    pool.sort_by(|a, b| {
        a.1.distance
            .total_cmp(&b.1.distance)
            .then(a.0.cell.cmp(&b.0.cell))
    });
    // gaitfarm-backward's walks are mirror images of gaitfarm's from the
    // mirrored cells (the model is symmetric in η, ζ and u1): a step and
    // its mirror image count once.
    // The named gaits' own steps are in the statistics already.
    pool.retain(|(w, s)| {
        !gaits.iter().any(|g| {
            g.cell == w.cell && g.step == s.step && g.search == c.searches[w.search as usize].0
        })
    });
    let mut seen: Vec<(u64, u64, usize)> = Vec::new();
    pool.retain(|(_, s)| {
        let key = (s.distance.to_bits(), s.dx.abs().to_bits(), s.commands.len());
        let new = !seen.contains(&key);
        seen.push(key);
        new
    });
    pool
}

/// The first `candidates` steps of the `pool` as gaits.
pub(super) fn candidates(c: &Context, pool: &[(&WalkStats, &StepCandidate)]) -> Vec<Gait> {
    pool.iter()
        .take(c.params.candidates as usize)
        .map(|(w, s)| {
            let name = format!(
                "candidate-{}-{}-{}",
                c.searches[w.search as usize].0, w.cell, s.step
            );
            let mut g = gait_of(
                c,
                w,
                &name,
                "among the most linear steps of all long walks".into(),
            );
            g.step = s.step;
            g.start = s.start;
            g.commands = s.commands.clone();
            g.recorded = s.commands.clone();
            g.direction = Direction::of(s.dx);
            g.step_length_m = s.dx;
            g
        })
        .collect()
}

/// The start-to-end distances of the first and the last of the `taken`
/// steps of the `pool`; `None` when none was taken.
pub(super) fn span(pool: &[(&WalkStats, &StepCandidate)], taken: usize) -> Option<(f64, f64)> {
    match (taken > 0, pool.get(taken.max(1) - 1)) {
        (true, Some(last)) => Some((pool[0].1.distance, last.1.distance)),
        _ => None,
    }
}
