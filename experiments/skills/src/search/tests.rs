use super::*;
use crate::starts::{StartPositionsParams, find_posture};
use model::{BipedState, ModelParams};

fn start(cell: u64) -> Walker {
    let model = Model::new(ModelParams::default());
    let p = StartPositionsParams::default();
    let (q, _) = find_posture(&model, &p.cell(cell), p.grid);
    Walker::at_origin(BipedState::at_rest(q.expect("feasible cell")))
}

const SURVIVAL: [f64; 7] = [2.3, 3.1, 1.4, 3.3, 2.4, 1.0, 1.0];

fn walk_with(params: &SearchParams, weights: [f64; 7], cell: u64, steps: u64) -> Walk {
    let model = Model::new(ModelParams::default());
    let terrain = Terrain::flat();
    let s = start(cell);
    walk(
        &Searcher::new(&model, &terrain, params, weights, &s),
        s,
        steps,
    )
}

#[test]
fn the_thesis_search_reads_its_weights() {
    let p = SearchParams::thesis(false);
    let differs = (0..392).step_by(13).any(|cell| {
        let a = walk_with(&p, SURVIVAL, cell, 3);
        let b = walk_with(&p, [1.0, 0.1, 1.0, 0.1, 3.0, 0.5, 0.5], cell, 3);
        a != b
    });
    assert!(differs, "changing the weights changed no walk");
}

#[test]
fn backtracking_never_completes_fewer_steps_than_plain_search() {
    for cell in (0..392).step_by(9) {
        let plain = walk_with(&SearchParams::thesis(false), SURVIVAL, cell, 20);
        let back = walk_with(&SearchParams::thesis(true), SURVIVAL, cell, 20);
        assert!(back.steps.len() >= plain.steps.len(), "cell {cell}");
    }
}

#[test]
fn a_recorded_walk_replayed_command_by_command_reproduces_its_states() {
    let model = Model::new(ModelParams::default());
    let p = SearchParams::gaitfarm();
    let s = start(200);
    let w = walk_with(&p, SURVIVAL, 200, 10);
    assert!(!w.steps.is_empty());
    let mut torques = model.params().torques;
    torques.neutral_nm = p.neutral_nm.unwrap();
    let ends = replay(&model, &Command::all(&torques), s, &w);
    let recorded: Vec<Walker> = w.steps.iter().map(|s| s.end).collect();
    assert_eq!(ends, recorded);
}

/// Replays `w` from `start` with `p`'s commands and checks every step
/// end against the recorded one.
fn assert_replays(p: &SearchParams, start: Walker, w: &Walk) {
    let model = Model::new(ModelParams::default());
    let mut torques = model.params().torques;
    torques.neutral_nm = p.neutral_nm.unwrap();
    let ends = replay(&model, &Command::all(&torques), start, w);
    let recorded: Vec<Walker> = w.steps.iter().map(|s| s.end).collect();
    assert_eq!(ends, recorded);
}

/// Cell 11 (θ = -0.098) falls within 10 steps when its free leg takes
/// the first step; standing on the other leg first, it walks on, and
/// the walk replays from the walker `Walk::first` gives.
#[test]
fn either_foot_first_walks_on_where_the_exchange_fails_and_replays() {
    let either = SearchParams::gaitfarm_capture();
    let exchange = SearchParams {
        first_support: FirstSupport::Exchange,
        ..either.clone()
    };
    let w = weights_for(&either.weights, [1.0; 7]);
    let lost = walk_with(&exchange, w, 11, 10);
    assert!(lost.failure.is_some() && !lost.kept_support, "{lost:?}");
    let kept = walk_with(&either, w, 11, 10);
    assert!(kept.failure.is_none() && kept.kept_support);
    assert_replays(&either, start(11), &kept);
    // From a moving biped's step end the walk always exchanges.
    let model = Model::new(ModelParams::default());
    let (terrain, moving) = (Terrain::flat(), lost.steps[0].end);
    assert_ne!(moving.state.v, [0.0; 5]);
    let from_moving =
        |p: &SearchParams| walk(&Searcher::new(&model, &terrain, p, w, &moving), moving, 10);
    let plain = from_moving(&exchange);
    assert!(plain.failure.is_some());
    assert_eq!(from_moving(&either), plain);
    // A walk that needs no second try is the exchange's.
    let fine = walk_with(&either, w, 189, 10);
    assert!(fine.failure.is_none() && !fine.kept_support);
    assert_eq!(fine.steps, walk_with(&exchange, w, 189, 10).steps);
}

/// Taking back steps never walks fewer, and what it walks replays. Of
/// the 392 cells' 12-step walks, only cell 142's changes: 9 steps
/// where the plain walk dies after 8 — the walks that fail are lost
/// long before the step that finds no end.
#[test]
fn step_backtracks_take_back_steps_and_the_walk_replays() {
    let plain = SearchParams::gaitfarm();
    let back = SearchParams {
        step_backtracks: 20,
        ..plain.clone()
    };
    for cell in [142, 0, 189] {
        let a = walk_with(&plain, [1.0; 7], cell, 12);
        let b = walk_with(&back, [1.0; 7], cell, 12);
        assert!(b.steps.len() >= a.steps.len(), "cell {cell}");
        assert_replays(&back, start(cell), &b);
        if cell == 142 {
            assert_eq!((a.steps.len(), b.steps.len()), (8, 9));
            assert!(b.failure.is_some());
        }
    }
}

#[test]
fn the_profile_is_the_highest_ground_within_the_lead() {
    use model::{Obstacle, ObstacleKind};
    let step = |height| Terrain {
        obstacles: vec![Obstacle {
            kind: ObstacleKind::Step,
            x: 0.1,
            height,
            width: 1.0,
        }],
    };
    let up = step(0.01);
    assert_eq!(profile_height(&up, 0.07, 0.02), 0.0);
    assert_eq!(profile_height(&up, 0.085, 0.02), 0.01);
    assert_eq!(profile_height(&up, 0.12, 0.02), 0.01);
    let down = step(-0.01);
    assert_eq!(profile_height(&down, 0.09, 0.02), 0.0);
    assert_eq!(profile_height(&down, 0.1, 0.02), -0.01);
    // A fence stands 10 mm wide on the terrain.
    let fence = Terrain {
        obstacles: vec![Obstacle {
            kind: ObstacleKind::Wall,
            x: 0.1,
            height: 0.01,
            width: 0.0,
        }],
    };
    assert_eq!(profile_height(&fence, 0.07, 0.02), 0.0);
    assert_eq!(profile_height(&fence, 0.085, 0.02), 0.01);
    assert_eq!(profile_height(&fence, 0.1, 0.02), 0.01);
    assert_eq!(profile_height(&fence, 0.111, 0.02), 0.0);
}

/// Over the plane of the slope under the foot, the profile of level
/// ground is the ground as it stands; on an even slope it is the ground
/// under the foot; before a slope's foot and a fence on a slope it is the
/// ground that stands above the slope continued.
#[test]
fn the_profile_over_the_slope_reads_only_what_rises_above_the_slope() {
    use model::{Obstacle, ObstacleKind};
    let slope = Obstacle {
        kind: ObstacleKind::Slope,
        x: 0.1,
        height: 1.2,
        width: 0.0,
    };
    let fence = Obstacle {
        kind: ObstacleKind::Wall,
        x: 0.15,
        height: 0.01,
        width: 0.0,
    };
    let up = Terrain {
        obstacles: vec![slope],
    };
    let close = |a: f64, b: f64| (a - b).abs() < 1e-12;
    // On the slope: the ground under the foot, not the rise 20 mm ahead.
    assert!(close(profile_over_slope(&up, 0.12, 0.02), 1.2 * 0.02));
    assert!(close(profile_height(&up, 0.12, 0.02), 1.2 * 0.04));
    // Before its foot: the slope's rise within the lead, as it stands.
    assert!(close(profile_over_slope(&up, 0.09, 0.02), 1.2 * 0.01));
    assert!(close(
        profile_over_slope(&up, 0.09, 0.02),
        profile_height(&up, 0.09, 0.02)
    ));
    // A fence on the slope stands its height above the slope continued.
    let both = Terrain {
        obstacles: vec![slope, fence],
    };
    assert!(close(
        profile_over_slope(&both, 0.14, 0.02),
        1.2 * 0.04 + 0.01
    ));
    // Level ground with a fence: the ground as it stands.
    let level = Terrain {
        obstacles: vec![fence],
    };
    for x in [0.12, 0.135, 0.15, 0.161] {
        assert_eq!(
            profile_over_slope(&level, x, 0.02),
            profile_height(&level, x, 0.02)
        );
    }
}

/// The teacher's evaluation equals the normal one on flat ground; in
/// front of a step up it prefers a free foot (and a hip roll) raised
/// toward the step's top.
#[test]
fn the_teachers_goal_follows_the_obstacles_profile() {
    use model::{Obstacle, ObstacleKind};
    let model = Model::new(ModelParams::default());
    let s = start(200).exchange(&model);
    let plain = SearchParams::gaitfarm();
    let teacher = SearchParams {
        profile_lead_m: Some(0.02),
        ..plain.clone()
    };
    let flat = Terrain::flat();
    let e =
        |p: &SearchParams, t: &Terrain, w: &Walker| Searcher::new(&model, t, p, [1.0; 7], &s).e(w);
    assert_eq!(e(&teacher, &flat, &s), e(&plain, &flat, &s));
    let foot = s.free_foot(&model)[0];
    let up = Terrain {
        obstacles: vec![Obstacle {
            kind: ObstacleKind::Step,
            x: foot + 0.01,
            height: 0.01,
            width: 1.0,
        }],
    };
    // The same posture with the free hip rolled up by 0.1 rad: its foot
    // 7.5 mm higher.
    let mut raised = s;
    raised.state.q[1] += 0.1;
    let gain = |p: &SearchParams| e(p, &up, &s) - e(p, &up, &raised);
    assert!(gain(&teacher) > 0.0, "the teacher prefers the raised foot");
    assert!(gain(&plain) < 0.0, "the normal search prefers it down");
    // A step down ahead changes nothing until the foot is past its edge.
    let down = |x| Terrain {
        obstacles: vec![Obstacle {
            kind: ObstacleKind::Step,
            x,
            height: -0.01,
            width: 1.0,
        }],
    };
    let ahead = down(foot + 0.01);
    assert_eq!(e(&teacher, &ahead, &s), e(&plain, &ahead, &s));
    let past = down(foot - 0.001);
    assert_ne!(e(&teacher, &past, &s), e(&plain, &past, &s));
}

/// Pins gaitfarm's search from one start so a refactor cannot change
/// behaviour unnoticed.
#[test]
fn gaitfarm_search_first_steps_from_cell_200_are_pinned() {
    let w = walk_with(&SearchParams::gaitfarm(), SURVIVAL, 200, 4);
    let summary: Vec<String> = w
        .steps
        .iter()
        .map(|s| {
            format!(
                "{:?} x={:.4} E={:.5}",
                s.commands, s.end.foot[0], s.evaluation
            )
        })
        .collect();
    expect_test::expect![[r#"
        (
            [
                "[18] x=-0.0476 E=0.06238",
                "[23, 23] x=-0.0069 E=0.12509",
                "[21, 18] x=-0.0516 E=0.08796",
                "[23] x=-0.0266 E=0.18642",
            ],
            None,
        )
    "#]]
    .assert_debug_eq(&(summary, w.failure));
}
