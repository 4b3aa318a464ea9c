//! Seeing 10.1's walks: whole courses animated for `report.html` (the
//! first courses crossed and the first not crossed, for each walker), and
//! figures 10.1-10.3, one fence crossing in detail. Every walk is replayed
//! slice by slice from its recorded torques.

use crate::common::{CourseOutput, Kind, LaidWalk};
use model::{Model, Terrain, Walker};
use skills::obstacle_walk::CourseWalk;
use stage::readout::Animation;
use stage::{Figure, Series, SeriesStyle};

/// Courses crossed that each walker's animations show.
const CROSSED_SHOWN: usize = 3;
/// Positions drawn in each of figures 10.1-10.3 (the thesis draws four).
const POSITIONS: usize = 4;

/// A walker whose walks are animated: its name in file stems, in words,
/// and its walk at the first spacing.
struct Who {
    slug: &'static str,
    name: &'static str,
    walk: fn(&CourseOutput) -> (&LaidWalk, &CourseWalk),
}

const WHO: [Who; 2] = [
    Who {
        slug: "thesis",
        name: "the thesis's walker",
        walk: |o| (&o.walks[0], &o.walks[0].2),
    },
    Who {
        slug: "terrain-walker",
        name: "gaitfarm's terrain walker",
        walk: |o| (&o.walks[0], &o.ahead[0]),
    },
];

/// Every slice of the attempt `w` shows, replayed from `start` (before its
/// first exchange) on `terrain`: the start, then for each step its
/// exchange and its slices. It stops at the first slice that fails (drawn,
/// so the fall shows).
pub(crate) fn replay(
    model: &Model,
    terrain: &Terrain,
    start: Walker,
    w: &CourseWalk,
) -> Vec<Walker> {
    let mut at = start;
    let mut out = vec![at];
    for commands in &w.commands {
        at = at.exchange(model);
        out.push(at);
        for &u in commands {
            let next = Walker {
                state: model.step(&at.state, u),
                ..at
            };
            out.push(next);
            match at.checked(model, terrain, next) {
                Ok(n) => at = n,
                Err(_) => return out,
            }
        }
    }
    out
}

/// A course's obstacles in words: `fence, step-up, slope-down`.
fn kinds_named(kinds: &[Kind]) -> String {
    kinds
        .iter()
        .map(|k| k.name())
        .collect::<Vec<_>>()
        .join(", ")
}

/// For each walker, the first [`CROSSED_SHOWN`] courses it crossed at the
/// first spacing (`mm`, mm) and the first it did not cross, animated; and
/// a note for a walker that crossed every course (no failed walk to show).
pub(crate) fn animations(
    model: &Model,
    start: Walker,
    outputs: &[CourseOutput],
    mm: i64,
) -> (Vec<Animation>, Vec<String>) {
    let mut animations = Vec::new();
    let mut notes = Vec::new();
    for who in &WHO {
        let walks = || {
            outputs
                .iter()
                .enumerate()
                .map(|(i, o)| (i, o, (who.walk)(o)))
        };
        let crossed = walks()
            .filter(|(_, _, (_, w))| w.crossed())
            .take(CROSSED_SHOWN);
        let failed = walks().find(|(_, _, (_, w))| !w.crossed());
        if failed.is_none() {
            notes.push(format!(
                "Every course was crossed {mm} mm apart by {}: report.html animates no course \
                 not crossed for it.",
                who.name
            ));
        }
        let shown = crossed
            .enumerate()
            .map(|(k, c)| (format!("crossed-{}", k + 1), c))
            .chain(failed.map(|c| ("not-crossed".to_string(), c)));
        for (tag, (i, o, (laid, w))) in shown {
            let how = if w.crossed() {
                format!("crossed with {} backtracks", w.backtracks)
            } else {
                format!(
                    "not crossed ({}, {} backtracks; its furthest attempt)",
                    w.end.name(),
                    w.backtracks
                )
            };
            animations.push(Animation::of_walk(
                model,
                &laid.0,
                format!("random-courses-{}-{tag}", who.slug),
                format!(
                    "10.1: course {i} ({}), obstacles {mm} mm apart, walked by {}: {how}",
                    kinds_named(&o.kinds),
                    who.name,
                ),
                &replay(model, &laid.0, start, w),
            ));
        }
    }
    (animations, notes)
}

/// Figures 10.1-10.3: the first course that gaitfarm's terrain walker
/// crossed at the first spacing (`mm`, mm) with a fence among its
/// obstacles, its first fence crossing drawn as stick figures (support
/// foot, hip, free foot; pitch plane) at successive positions: the
/// approach and the first leg over, the second leg over, the recovery.
/// Empty (with a note saying so) when no such course was crossed.
pub(crate) fn fence_figures(
    model: &Model,
    start: Walker,
    outputs: &[CourseOutput],
    mm: i64,
) -> (Vec<Figure>, Option<String>) {
    let who = &WHO[1];
    let found = outputs.iter().enumerate().find_map(|(i, o)| {
        let (laid, w) = (who.walk)(o);
        let fence = o.kinds.iter().position(|&k| k == Kind::Fence)?;
        w.crossed().then_some((i, o, laid, w, fence))
    });
    let Some((i, o, (terrain, marks, _), w, fence)) = found else {
        return (
            Vec::new(),
            Some(format!(
                "No course with a fence was crossed {mm} mm apart by {}: figures 10.1-10.3 are \
                 not drawn.",
                who.name
            )),
        );
    };
    let frames = replay(model, terrain, start, w);
    let (near, far) = marks[fence];
    // Each frame's step (support exchanges so far).
    let mut step = 0usize;
    let mut steps = Vec::with_capacity(frames.len());
    for (k, f) in frames.iter().enumerate() {
        if k > 0 && f.side != frames[k - 1].side {
            step += 1;
        }
        steps.push(step);
    }
    // Each step's first frame (its exchange; the start for step 0).
    let firsts: Vec<usize> = (0..frames.len())
        .filter(|&k| k == 0 || steps[k] != steps[k - 1])
        .collect();
    // The first step standing on the fence or beyond it (the first leg is
    // over or on it), and the first that starts with both feet beyond it.
    let onto = firsts.iter().position(|&k| frames[k].foot[0] >= near);
    let beyond = firsts
        .iter()
        .position(|&k| frames[k].foot[0] > far && frames[k].free_foot(model)[0] > far);
    let (Some(onto), Some(beyond)) = (onto, beyond) else {
        return (
            Vec::new(),
            Some(format!(
                "Course {i}'s walk by {} never stood beyond its fence: figures 10.1-10.3 are not \
                 drawn.",
                who.name
            )),
        );
    };
    let last = *steps.last().unwrap_or(&0);
    let parts: [(&str, std::ops::RangeInclusive<usize>); 3] = [
        (
            "the approach and the first leg over the fence",
            onto.saturating_sub(2)..=onto.saturating_sub(1),
        ),
        (
            "the second leg over the fence",
            onto..=beyond.saturating_sub(1).max(onto),
        ),
        (
            "the recovery: the gait resumed",
            beyond.min(last)..=(beyond + 1).min(last),
        ),
    ];
    let title = format!(
        "course {i} ({}), obstacles {mm} mm apart, walked by {}",
        kinds_named(&o.kinds),
        who.name
    );
    let lo = 1000.0 * (near - 0.15);
    let hi = 1000.0 * (far + 0.15);
    let figures = parts
        .iter()
        .enumerate()
        .map(|(f, (what, range))| {
            let picked: Vec<&Walker> = frames
                .iter()
                .zip(&steps)
                .filter(|(_, s)| range.contains(s))
                .map(|(w, _)| w)
                .collect();
            let first = f * POSITIONS + 1;
            Figure {
                name: format!("random-courses-fence-{}", f + 1),
                title: format!(
                    "Figure 10.{}: {what} (positions {first}-{}; steps {}-{}), {title}",
                    f + 1,
                    first + POSITIONS - 1,
                    range.start(),
                    range.end()
                ),
                x_label: format!(
                    "x, mm (the fence from {:.0} to {:.0})",
                    1000.0 * near,
                    1000.0 * far
                ),
                y_label: "height, mm".into(),
                series: poses(model, terrain, &picked, first, (lo, hi)),
            }
        })
        .collect();
    (figures, None)
}

/// The ground from `lo` to `hi` (mm), the free foot's path over `frames`,
/// and [`POSITIONS`] of them spread evenly (the last included) drawn as
/// stick figures numbered from `first` above the hip.
fn poses(
    model: &Model,
    terrain: &Terrain,
    frames: &[&Walker],
    first: usize,
    (lo, hi): (f64, f64),
) -> Vec<Series> {
    let mm = |p: [f64; 3]| (1000.0 * p[0], 1000.0 * p[2]);
    let mut series = vec![Series {
        label: String::new(),
        style: SeriesStyle::Terrain,
        points: (lo.floor() as i64..=hi.ceil() as i64)
            .map(|x| {
                let x = x as f64;
                (x, 1000.0 * terrain.surface(x / 1000.0).height)
            })
            .collect(),
    }];
    series.push(Series {
        label: "free foot's path".into(),
        style: SeriesStyle::Dashed,
        points: frames.iter().map(|w| mm(w.free_foot(model))).collect(),
    });
    let n = frames.len();
    for k in 0..POSITIONS.min(n) {
        let at = if POSITIONS > 1 {
            k * (n - 1) / (POSITIONS - 1)
        } else {
            n - 1
        };
        let w = frames[at];
        let hip = w.hip(model);
        series.push(Series {
            label: String::new(),
            style: SeriesStyle::Line,
            points: [w.foot, hip, w.free_foot(model)]
                .into_iter()
                .map(mm)
                .collect(),
        });
        series.push(Series {
            label: (first + k).to_string(),
            style: SeriesStyle::Text,
            points: vec![(1000.0 * hip[0], 1000.0 * hip[2] + 8.0)],
        });
    }
    series
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::common::{course_start, lay};
    use crate::params::RandomCoursesParams;
    use model::ModelParams;
    use skills::gaits::testing::gait_from_walk;
    use skills::obstacle_walk::{AheadParams, WalkEnd, WalkSetup};
    use skills::search::{SearchParams, default_searches, weights_for};

    /// One course of `kinds` at the first spacing, walked by both walkers
    /// from the start of gaitfarm's gait from cell 189, each with the
    /// default manifest's search.
    fn course(kinds: Vec<Kind>) -> (Model, Walker, CourseOutput) {
        let p = RandomCoursesParams::default();
        let t = AheadParams::default();
        let model = Model::new(ModelParams::default().crossing());
        let start = gait_from_walk(189, 3).walker();
        let searches = default_searches();
        let search = searches[&p.search].clone();
        let walk = WalkSetup {
            model: ModelParams::default().crossing(),
            weights: weights_for(&search.weights, [1.0; 7]),
            search,
            theta: 0.0,
            params: p.walk,
            start: Some(start),
            gait: None,
        };
        // The terrain walker's search, as `common::context` makes it.
        let ahead_search = SearchParams {
            profile_lead_m: Some(t.profile_lead_m),
            ..searches[&t.search].clone()
        };
        let ahead = WalkSetup {
            weights: weights_for(&ahead_search.weights, [1.0; 7]),
            search: ahead_search,
            ..walk.clone()
        };
        let x0 = course_start(&model, &start, &p, p.spacing_m);
        let (terrain, marks) = lay(&p, &kinds, x0, p.spacing_m);
        let goal = marks.last().map_or(x0, |m| m.1) + p.goal_margin_m;
        let w = walk.walk(&model, &terrain, &[], goal);
        let a = ahead.walk_ahead(&model, &terrain, &t, goal);
        let o = CourseOutput {
            kinds,
            walks: vec![(terrain, marks, w)],
            ahead: vec![a],
        };
        (model, start, o)
    }

    #[test]
    fn a_replayed_walk_puts_its_feet_where_the_walk_s_dots_are() {
        let (model, start, o) = course(vec![Kind::Fence, Kind::StepUp]);
        let terrain = &o.walks[0].0;
        for w in [&o.walks[0].2, &o.ahead[0]] {
            let frames = replay(&model, terrain, start, w);
            // The slices (not the exchanges): each frame on the side of the
            // one before it.
            let feet: Vec<([f64; 3], [f64; 3])> = frames
                .windows(2)
                .filter(|p| p[0].side == p[1].side)
                .map(|p| (p[1].free_foot(&model), p[1].foot))
                .collect();
            let dots: Vec<_> = w.dots.iter().map(|d| (d.free, d.support)).collect();
            assert!(!feet.is_empty());
            assert_eq!(feet, dots[..feet.len()], "{w:?}");
            assert!(
                dots.len() - feet.len() <= 1,
                "{} {}",
                dots.len(),
                feet.len()
            );
            // Every step starts where the walk says it did.
            let exchanges: Vec<_> = frames
                .windows(2)
                .filter(|p| p[0].side != p[1].side)
                .map(|p| p[1].state)
                .collect();
            assert_eq!(exchanges, w.starts);
        }
    }

    /// The animations are chosen by rule from the walks' outcomes: per
    /// walker the first three courses crossed and the first not crossed,
    /// in course order, whatever the other walker did.
    #[test]
    fn the_first_three_crossed_and_the_first_not_crossed_are_animated() {
        let (model, start, o) = course(vec![Kind::StepDown]);
        assert!(o.walks[0].2.crossed() && o.ahead[0].crossed());
        // Course by course: (thesis crossed, terrain walker crossed).
        let plan = [
            (false, true),
            (true, true),
            (false, false),
            (true, true),
            (true, false),
            (true, true),
            (true, true),
        ];
        let outputs: Vec<CourseOutput> = plan
            .iter()
            .map(|&(thesis, ahead)| {
                let mut c = o.clone();
                for (w, crossed) in [(&mut c.walks[0].2, thesis), (&mut c.ahead[0], ahead)] {
                    if !crossed {
                        w.end = WalkEnd::Fell;
                    }
                }
                c
            })
            .collect();
        let (chosen, notes) = animations(&model, start, &outputs, 90);
        let shown: Vec<(&str, &str)> = chosen
            .iter()
            .map(|a| {
                let course = a.title.split(" (").next().unwrap();
                (a.name.as_str(), course)
            })
            .collect();
        assert_eq!(
            shown,
            [
                ("random-courses-thesis-crossed-1", "10.1: course 1"),
                ("random-courses-thesis-crossed-2", "10.1: course 3"),
                ("random-courses-thesis-crossed-3", "10.1: course 4"),
                ("random-courses-thesis-not-crossed", "10.1: course 0"),
                ("random-courses-terrain-walker-crossed-1", "10.1: course 0"),
                ("random-courses-terrain-walker-crossed-2", "10.1: course 1"),
                ("random-courses-terrain-walker-crossed-3", "10.1: course 3"),
                (
                    "random-courses-terrain-walker-not-crossed",
                    "10.1: course 2"
                ),
            ]
        );
        assert!(notes.is_empty(), "{notes:?}");
        // Every animation is its whole walk: one frame per slice and
        // exchange, from the start.
        let slices: usize = o.ahead[0].commands.iter().map(|c| 1 + c.len()).sum();
        assert_eq!(chosen[4].frames.len(), 1 + slices);
        // A walker that crossed every course has no failed walk to show,
        // and a note says so.
        let (all, notes) = animations(&model, start, &vec![o.clone(); 4], 90);
        assert_eq!(all.len(), 6);
        assert_eq!(notes.len(), 2, "{notes:?}");
    }

    #[test]
    fn figures_10_1_to_10_3_follow_the_terrain_walker_over_its_fence() {
        let (model, start, o) = course(vec![Kind::Fence]);
        assert!(o.ahead[0].crossed(), "{:?}", o.ahead[0].end);
        let (near, far) = o.walks[0].1[0];
        let (figures, note) = fence_figures(&model, start, std::slice::from_ref(&o), 90);
        assert_eq!(note, None);
        assert_eq!(figures.len(), 3);
        // Each figure: the ground, the free foot's path, and per position
        // its stick figure (support foot, hip, free foot) and number.
        let sticks = |f: &Figure| -> Vec<Vec<(f64, f64)>> {
            f.series
                .iter()
                .filter(|s| s.style == SeriesStyle::Line)
                .map(|s| s.points.clone())
                .collect()
        };
        for (k, f) in figures.iter().enumerate() {
            assert!(
                f.title.starts_with(&format!("Figure 10.{}", k + 1)),
                "{}",
                f.title
            );
            assert_eq!(sticks(f).len(), POSITIONS, "{}", f.title);
            assert!(sticks(f).iter().all(|s| s.len() == 3));
        }
        let (near, far) = (1000.0 * near, 1000.0 * far);
        // 10.1 opens with both feet before the fence; 10.2 stands on the
        // first leg, on the fence or beyond it, and swings the second from
        // behind it; in 10.3 both feet are beyond it.
        let first = &sticks(&figures[0])[0];
        assert!(
            first[0].0 < near && first[2].0 < near,
            "{first:?} {near} {far}"
        );
        let second = &sticks(&figures[1])[0];
        assert!(second[0].0 >= near && second[2].0 < near, "{second:?}");
        for s in sticks(&figures[2]) {
            assert!(s[0].0 > far && s[2].0 > far, "{s:?}");
        }
    }
}
