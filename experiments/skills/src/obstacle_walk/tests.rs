use super::*;
use crate::gaits::testing::gait_from_walk;
use crate::obstacle_space::ObstacleBox;
use crate::search::{SearchParams, Searcher};
use crate::step_feedback::StepFeedback;
use crate::vef::Vef;
use model::terrain::WALL_WIDTH_M;
use model::{Model, ModelParams, Obstacle, ObstacleKind, Terrain};
use std::collections::BTreeSet;

fn model() -> Model {
    let mut mp = ModelParams::default();
    mp.contact.max_sink_m = mp.contact.crossing_max_sink_m;
    Model::new(mp)
}

fn fence_at(x: f64) -> Terrain {
    Terrain {
        obstacles: vec![Obstacle {
            kind: ObstacleKind::Wall,
            x,
            height: 0.01,
            width: 0.0,
        }],
    }
}

#[test]
fn an_obstacle_is_seen_only_within_the_look_ahead_and_until_both_feet_pass_it() {
    let model = model();
    let w = gait_from_walk(189, 3).walker();
    let p = WalkParams::default();
    let x = w.foot[0];
    let front = x.max(w.free_foot(&model)[0]);
    let flat = coordinates(&model, &Terrain::flat(), &w, &p);
    assert_eq!(flat[DISTANCE], NO_OBSTACLE_M);
    assert_eq!(flat[..5], inner(&w));
    let near = coordinates(&model, &fence_at(front + 0.02), &w, &p);
    assert!(
        (near[DISTANCE] - (front + 0.02 - x)).abs() < 1e-12,
        "{near:?}"
    );
    assert_eq!(
        (near[OBSTACLE_HEIGHT], near[OBSTACLE_WIDTH]),
        (0.01, WALL_WIDTH_M)
    );
    let far = coordinates(&model, &fence_at(front + p.look_ahead_m + 0.01), &w, &p);
    assert_eq!(far[DISTANCE], NO_OBSTACLE_M);
    let rear = x.min(w.free_foot(&model)[0]);
    let passed = coordinates(&model, &fence_at(rear - 0.03), &w, &p);
    assert_eq!(passed[DISTANCE], NO_OBSTACLE_M);
}

/// 9.1.2 on the biped: the command chosen under a VEF that some
/// command's successor shows is one of those, the furthest from the
/// standard successor.
#[test]
fn the_vef_successor_matches_the_vef_and_is_the_furthest_that_does() {
    let model = model();
    let search = SearchParams::gaitfarm();
    let flat = Terrain::flat();
    let start = gait_from_walk(189, 3).walker();
    let goal = crate::search::goal(&search, &model, &flat, &start);
    let real = Searcher::with_goal(&model, &flat, &search, [1.0; 7], goal);
    let fs = Searcher::with_goal(&model, &flat, &search, [1.0; 7], goal);
    let w = start.exchange(&model);
    let standard = inner(&standard_successor(&fs, &w).unwrap());
    let theta = 0.01;
    let successors: Vec<[f64; 5]> = real
        .commands
        .iter()
        .filter_map(|&u| w.advance(&model, &flat, u).ok())
        .map(|n| inner(&n))
        .collect();
    let vefs: BTreeSet<Vef> = successors
        .iter()
        .map(|s| Vef::difference(s, &standard, theta))
        .collect();
    assert!(vefs.len() > 1, "the commands differ qualitatively");
    for v in &vefs {
        let (_, n, matched) = vef_successor(&real, &fs, &w, v, theta).unwrap();
        assert!(matched, "{v}");
        let x = inner(&n);
        assert_eq!(&Vef::difference(&x, &standard, theta), v);
        let d =
            |a: &[f64; 5]| -> f64 { a.iter().zip(&standard).map(|(p, q)| (p - q).powi(2)).sum() };
        let furthest = successors
            .iter()
            .filter(|s| &Vef::difference(*s, &standard, theta) == v)
            .map(d)
            .fold(0.0, f64::max);
        assert_eq!(d(&x), furthest, "{v}");
    }
}

/// A walk over `terrain` with no obstacle space.
fn without_boxes<'a>(
    model: &'a Model,
    terrain: &'a Terrain,
    search: &'a SearchParams,
    params: &'a WalkParams,
    gait: Option<&'a StepFeedback>,
) -> Walking<'a> {
    Walking {
        model,
        terrain,
        search,
        weights: [1.0; 7],
        boxes: &[],
        theta: 0.03,
        params,
        gait,
        ahead: None,
    }
}

#[test]
fn without_boxes_the_walk_is_the_normal_search_and_reaches_a_goal_on_flat_ground() {
    let model = model();
    let search = SearchParams::gaitfarm();
    let start = gait_from_walk(189, 3).walker();
    let p = WalkParams::default();
    let flat = Terrain::flat();
    let walking = without_boxes(&model, &flat, &search, &p, None);
    let goal = start.foot[0].max(start.free_foot(&model)[0]) + 0.03;
    let r = walking.walk(start, goal);
    assert_eq!(r.end, WalkEnd::Crossed, "{r:?}");
    assert_eq!((r.vef_slices, r.backtracks), (0, 0));
    assert!(r.dots.iter().all(|d| d.boxed.is_none()));
    let last = r.dots.last().unwrap();
    assert!(last.support[0].min(last.free[0]) > goal - 0.02);
    // The same walk again: deterministic.
    assert_eq!(walking.walk(start, goal), r);
}

/// The torques a walk records re-execute to the states it shows, step
/// by step, after backtracks and where a box takes over mid-step.
#[test]
fn the_recorded_torques_replay_the_walk_shown_after_backtracks_and_boxes() {
    use crate::obstacle_space::Bound;
    use crate::vef::Qual;
    let model = model();
    let search = SearchParams::gaitfarm();
    let start = gait_from_walk(189, 3).walker();
    let p = WalkParams::default();
    let front = start.foot[0].max(start.free_foot(&model)[0]);
    let terrain = fence_at(front + 0.02);
    // A box wherever the fence is in sight, lifting the hip in roll.
    let vef = Vef(vec![
        Qual::Zero,
        Qual::Zero,
        Qual::Zero,
        Qual::Plus,
        Qual::Zero,
    ]);
    let boxed = [ObstacleBox {
        vef,
        bounds: vec![Bound {
            dim: DISTANCE,
            lo: -1.0,
            hi: 0.5,
        }],
    }];
    let goal = front + 0.05;
    for boxes in [&[][..], &boxed[..]] {
        let walking = Walking {
            boxes,
            ..without_boxes(&model, &terrain, &search, &p, None)
        };
        let r = walking.walk(start, goal);
        // One entry per step start: the completed steps, and the one
        // that failed, if any.
        assert_eq!(r.commands.len(), r.starts.len(), "{r:?}");
        let failed = u64::from(!r.crossed());
        assert_eq!(r.commands.len() as u64, r.steps + failed, "{r:?}");
        let mut w = start;
        let mut dots = Vec::new();
        for (commands, state) in r.commands.iter().zip(&r.starts) {
            w = w.exchange(&model);
            assert_eq!(&w.state, state);
            for &u in commands {
                w.state = model.step(&w.state, u);
                dots.push((w.free_foot(&model), w.foot));
            }
        }
        let shown: Vec<_> = r.dots.iter().map(|d| (d.free, d.support)).collect();
        assert_eq!(dots, shown[..dots.len()], "boxes: {}", boxes.len());
        if boxes.is_empty() {
            assert!(r.backtracks > 0, "the fence makes the plain walk backtrack");
        } else {
            assert!(r.vef_slices > 0, "the box took over");
        }
    }
}

#[test]
fn on_flat_ground_the_controller_walks_every_step_and_search_mode_none() {
    use crate::step_feedback::{GaitfarmControlParams, design};
    let model = model();
    let g = gait_from_walk(189, 3);
    let f = design(&model, &g, &GaitfarmControlParams::default(), None)
        .unwrap()
        .feedback;
    let search = SearchParams::gaitfarm();
    let start = g.walker();
    let flat = Terrain::flat();
    let goal = start.foot[0].max(start.free_foot(&model)[0]) + 0.08;
    let walk = |p: &WalkParams, gait: Option<&StepFeedback>| {
        without_boxes(&model, &flat, &search, p, gait).walk(start, goal)
    };
    let mut p = WalkParams::default();
    let held = walk(&p, Some(&f));
    assert_eq!(held.end, WalkEnd::Crossed, "{held:?}");
    assert!(held.steps >= 4, "{held:?}");
    assert_eq!(held.gait_steps, held.steps, "{held:?}");
    p.normal = NormalWalk::Search;
    let searched = walk(&p, Some(&f));
    assert_eq!(searched.gait_steps, 0);
    assert_eq!(searched, walk(&p, None), "`search` ignores the gait");
    assert_ne!(searched.dots, held.dots);
}

/// gaitfarm's terrain walker over `terrain` from the fixture's start, with
/// the capture search and the obstacle's profile in its goal, and no gait.
fn ahead_walk(model: &Model, terrain: &Terrain, a: &AheadParams, goal: f64) -> CourseWalk {
    let search = SearchParams {
        profile_lead_m: Some(a.profile_lead_m),
        profile_over_slope: a.profile_over_slope,
        ..SearchParams::gaitfarm_capture()
    };
    let p = WalkParams {
        max_backtracks: 20,
        max_steps: 200,
        ..WalkParams::default()
    };
    Walking {
        ahead: Some(a),
        weights: [0.0, 1.0, 1.0, 0.0, 1.0, 1.0, 1.0],
        ..without_boxes(model, terrain, &search, &p, None)
    }
    .walk(gait_from_walk(189, 3).walker(), goal)
}

/// A course that opens with a fence one spacing (90 mm) ahead of the front
/// foot: the normal search, which reads the ground only under the free
/// foot, walks into it and fails; the terrain walker, planning over the
/// ground it sees, crosses it.
#[test]
fn the_terrain_walker_crosses_a_fence_the_blind_search_fails() {
    let model = model();
    let start = gait_from_walk(189, 3).walker();
    let front = start.foot[0].max(start.free_foot(&model)[0]);
    let terrain = fence_at(front + 0.09);
    let goal = front + 0.09 + WALL_WIDTH_M + 0.02;
    let search = SearchParams::gaitfarm();
    let p = WalkParams {
        max_backtracks: 20,
        max_steps: 200,
        ..WalkParams::default()
    };
    let blind = without_boxes(&model, &terrain, &search, &p, None).walk(start, goal);
    assert!(
        !blind.crossed(),
        "the blind search crossed: {:?}",
        blind.end
    );
    let a = AheadParams::default();
    let ahead = ahead_walk(&model, &terrain, &a, goal);
    assert!(ahead.crossed(), "{:?} {:?}", ahead.end, ahead.cause);
}

/// The terrain walker senses only the ground within its range: a fence
/// placed just beyond the range of every step start changes nothing of the
/// plan while it is out of sight, and a range that reaches it does.
#[test]
fn the_terrain_walkers_plan_ignores_the_ground_beyond_its_sensing_range() {
    let model = model();
    let start = gait_from_walk(189, 3).walker();
    let front = start.foot[0].max(start.free_foot(&model)[0]);
    let a = AheadParams {
        sensing_range_m: 0.05,
        ..AheadParams::default()
    };
    let near = fence_at(front + 0.03);
    let goal = front + 0.03 + WALL_WIDTH_M + 0.02;
    let alone = ahead_walk(&model, &near, &a, goal);
    // A second fence just beyond the range from the furthest front foot of
    // the walk over the first one alone.
    let furthest = alone
        .dots
        .iter()
        .map(|d| d.free[0].max(d.support[0]))
        .fold(front, f64::max);
    let mut far = near.clone();
    far.obstacles
        .push(fence_at(furthest + a.sensing_range_m + 0.005).obstacles[0]);
    let both = ahead_walk(&model, &far, &a, goal);
    assert_eq!(alone.commands, both.commands);
    assert_eq!(alone.dots, both.dots);
    // And the first step: a fence just beyond the range at the start is
    // not in it, one the range reaches changes it.
    let step = |range: f64, terrain: &Terrain| {
        let a = AheadParams {
            sensing_range_m: range,
            ..AheadParams::default()
        };
        ahead_walk(&model, terrain, &a, goal).commands[0].clone()
    };
    let close = fence_at(front + 0.015);
    assert_eq!(step(0.01, &close), step(0.01, &Terrain::flat()));
    assert_ne!(step(0.03, &close), step(0.03, &Terrain::flat()));
}

/// A slope rising `gradient` from `x` on, never ending (9.4.3).
fn slope_at(x: f64, gradient: f64) -> Terrain {
    Terrain {
        obstacles: vec![Obstacle {
            kind: ObstacleKind::Slope,
            x,
            height: gradient,
            width: 0.0,
        }],
    }
}

/// 9.4.3's slope trial at 50%: the slope starts 20 mm ahead of the front
/// foot and is crossed with both feet 30 mm up it. Read as it stands, the
/// profile puts the foot's goal on the slope's rise `profile-lead-m` ahead
/// (10 mm above the ground under it, beyond the 5 mm exchange window), so
/// every step end falls short of it, the walker shuffles and its support
/// leg falls forward; read over the plane of the slope under the foot, the
/// goal is the ground the foot lands on, and the walker climbs.
#[test]
fn the_terrain_walker_climbs_a_50_percent_slope_reading_the_profile_over_the_slope() {
    let model = model();
    let start = gait_from_walk(189, 3).walker();
    let front = start.foot[0].max(start.free_foot(&model)[0]);
    let x = front + 0.02;
    let terrain = slope_at(x, 0.5);
    let goal = x + 0.03;
    let a = AheadParams::default();
    assert!(a.profile_over_slope);
    let over = ahead_walk(&model, &terrain, &a, goal);
    assert!(over.crossed(), "{:?} {:?}", over.end, over.cause);
    let standing = AheadParams {
        profile_over_slope: false,
        ..a
    };
    let r = ahead_walk(&model, &terrain, &standing, goal);
    assert!(!r.crossed(), "the profile as it stands crossed too");
}
