//! What chapter 10's stages share: a course's obstacles drawn and laid,
//! chapter 9's walker, start and boxes in a context, a course walked, and
//! what ended a failed walk.

use std::collections::BTreeMap;

use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::params::{ObstacleCount, RandomCoursesParams};
use model::base::rng::UnitRng;
use model::{Failure, Model, ModelParams, Obstacle, ObstacleKind, Terrain};
use skills::obstacle_space::ObstacleBox;
use skills::obstacle_walk::{AheadParams, Cause, CourseWalk, WalkSetup};
use skills::search::{SearchParams, weights_for};
use stage::Artifacts;

/// One obstacle of a course, as drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Kind {
    Fence,
    StepUp,
    StepDown,
    SlopeUp,
    SlopeDown,
}

impl Kind {
    const ALL: [Kind; 5] = [
        Kind::Fence,
        Kind::StepUp,
        Kind::StepDown,
        Kind::SlopeUp,
        Kind::SlopeDown,
    ];

    pub(crate) fn name(self) -> &'static str {
        match self {
            Kind::Fence => "fence",
            Kind::StepUp => "step-up",
            Kind::StepDown => "step-down",
            Kind::SlopeUp => "slope-up",
            Kind::SlopeDown => "slope-down",
        }
    }
}

/// A course's terrain for `kinds` spaced `spacing` apart from `x0`; the
/// world x where each obstacle starts and where it is crossed.
pub fn lay(
    p: &RandomCoursesParams,
    kinds: &[Kind],
    x0: f64,
    spacing: f64,
) -> (Terrain, Vec<(f64, f64)>) {
    let mut obstacles = Vec::new();
    let mut marks = Vec::new();
    let mut x = x0;
    for &k in kinds {
        let (len, beyond) = match k {
            Kind::Fence => {
                let o = Obstacle {
                    kind: ObstacleKind::Wall,
                    x,
                    height: p.fence_height_m,
                    width: 0.0,
                };
                obstacles.push(o);
                (o.far_x() - x, o.beyond_x())
            }
            Kind::StepUp | Kind::StepDown => {
                let h = if k == Kind::StepUp {
                    p.step_height_m
                } else {
                    -p.step_height_m
                };
                obstacles.push(Obstacle {
                    kind: ObstacleKind::Step,
                    x,
                    height: h,
                    width: 100.0,
                });
                (0.0, x)
            }
            Kind::SlopeUp | Kind::SlopeDown => {
                let g = if k == Kind::SlopeUp {
                    p.slope_gradient
                } else {
                    -p.slope_gradient
                };
                for (at, gg) in [(x, g), (x + p.slope_length_m, -g)] {
                    obstacles.push(Obstacle {
                        kind: ObstacleKind::Slope,
                        x: at,
                        height: gg,
                        width: 0.0,
                    });
                }
                (p.slope_length_m, x + p.slope_length_m)
            }
        };
        marks.push((x, beyond));
        x += len + spacing;
    }
    (Terrain { obstacles }, marks)
}

/// Where a course laid `spacing` apart starts: its first obstacle
/// `first-gap-m` (by default the spacing) ahead of the front foot of
/// chapter 9's start.
pub fn course_start(
    model: &Model,
    start: &model::Walker,
    p: &RandomCoursesParams,
    spacing: f64,
) -> f64 {
    start.foot[0].max(start.free_foot(model)[0]) + p.first_gap(spacing)
}

/// A course's obstacles: with `obstacle-count = "up-to"` a number drawn
/// uniformly from 1 to `obstacles`, else `obstacles`, each kind drawn
/// uniformly from the five, as many as fit `length-m` (from the first
/// obstacle's near edge) at the wide spacing.
pub fn draw(p: &RandomCoursesParams, rng: &mut UnitRng) -> Vec<Kind> {
    let n = match p.obstacle_count {
        ObstacleCount::UpTo => rng.random_range(1..=p.obstacles),
        ObstacleCount::Exactly => p.obstacles,
    };
    let x0 = 0.0;
    let mut kinds: Vec<Kind> = Vec::new();
    while (kinds.len() as u64) < n {
        let k = Kind::ALL[rng.random_range(0..Kind::ALL.len())];
        let mut trial = kinds.clone();
        trial.push(k);
        let (_, marks) = lay(p, &trial, x0, p.wide_spacing_m);
        if marks.last().is_some_and(|m| m.1 - x0 > p.length_m) {
            break;
        }
        kinds = trial;
    }
    kinds
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CoursesContext {
    pub walk: WalkSetup,
    pub params: RandomCoursesParams,
    /// Chapter 9's adjusted boxes.
    pub boxes: Vec<ObstacleBox>,
    /// gaitfarm's terrain walker: chapter 9's start and gait with its own
    /// search (the obstacle's profile in its goal), and what it sees and
    /// plans.
    pub ahead: WalkSetup,
    pub terrain_walker: AheadParams,
}

impl CoursesContext {
    /// `n` units when chapter 9 gave the walks a start, else none.
    pub fn units(&self, n: u64) -> u64 {
        if self.walk.start.is_some() { n } else { 0 }
    }
}

/// What every chapter 10 walk needs: chapter 9's walker, start and boxes
/// with `[random-courses]`'s search and walk parameters.
pub(crate) fn context(
    model: &ModelParams,
    searches: &BTreeMap<String, SearchParams>,
    p: &RandomCoursesParams,
    t: &AheadParams,
    a: &Artifacts,
) -> CoursesContext {
    let v = a.virtual_evaluation.as_ref();
    let search = searches[&p.search].clone();
    let survival = a.weights.as_ref().map_or([1.0; 7], |w| w.inner7());
    let walk = WalkSetup {
        model: model.crossing(),
        weights: weights_for(&search.weights, survival),
        search,
        theta: v.map_or(0.0, |v| v.threshold),
        params: p.walk,
        start: v.map(|v| v.start),
        gait: v.and_then(|v| v.gait.clone()),
    };
    let ahead = walk.ahead(t, searches, survival);
    CoursesContext {
        walk,
        params: p.clone(),
        boxes: v.map(|v| v.adjuster.boxes.clone()).unwrap_or_default(),
        ahead,
        terrain_walker: t.clone(),
    }
}

/// A course laid at one spacing: its terrain, where each obstacle starts
/// and where it is crossed, and the walk over it.
pub type LaidWalk = (Terrain, Vec<(f64, f64)>, CourseWalk);

/// One course walked with both spacings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CourseOutput {
    pub kinds: Vec<Kind>,
    /// Per spacing (`spacing-m`, then `wide-spacing-m`): the thesis's
    /// walker.
    pub walks: Vec<LaidWalk>,
    /// Per spacing, on the same terrain: gaitfarm's terrain walker.
    pub ahead: Vec<CourseWalk>,
}

/// The obstacle a walk that stopped with its feet from `rear` to `front`
/// is charged with, of the obstacles extending over `marks` (near edge,
/// far edge): the one whose extent is nearest the feet (the first of
/// equals), and where the feet were against it (`before`, `astride`,
/// `after`). `None` without obstacles.
pub fn charge(marks: &[(f64, f64)], rear: f64, front: f64) -> Option<(usize, &'static str)> {
    let place = |(near, far): (f64, f64)| {
        if front < near {
            ("before", near - front)
        } else if rear > far {
            ("after", rear - far)
        } else {
            ("astride", 0.0)
        }
    };
    (0..marks.len())
        .min_by(|&a, &b| {
            place(marks[a])
                .1
                .total_cmp(&place(marks[b]).1)
                .then(a.cmp(&b))
        })
        .map(|k| (k, place(marks[k]).0))
}

/// What ended a failed walk, in the terms of 10.1: the legs spread around
/// the roll axis (the roll-spread limit, or the support leg's roll beyond
/// the fall limit), the biped falling back or forward in pitch, and the
/// walker's own ends. `None` for a crossed walk.
pub fn failure_class(w: &CourseWalk, fall_rad: f64) -> Option<&'static str> {
    let [theta, _psi, _phi, eta, _zeta] = w.last.q;
    Some(match w.cause? {
        Cause::Model(Failure::LegsSpread) => "legs-spread-in-roll",
        Cause::Model(Failure::Fell) if theta.abs() > fall_rad => "fell-in-roll",
        Cause::Model(Failure::Fell) if eta < 0.0 => "fell-backward",
        Cause::Model(Failure::Fell) => "fell-forward",
        Cause::Model(Failure::HitObstacle(_)) => "hit-obstacle",
        Cause::Model(Failure::FreeLegOverextended) => "free-leg-overextended",
        Cause::Model(Failure::IntoGround) => "foot-into-ground",
        Cause::NoSurvivingCommand => "no-surviving-command",
        Cause::NoExchange => "foot-not-down",
        Cause::NoStep => "no-step",
        Cause::Stuck => "stuck",
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::ObstacleCount;

    /// A walk that stopped standing on a step up (both feet just beyond its
    /// edge) is charged with the step up, not with the fence after it; one
    /// that stopped astride the fence or in front of it, with the fence.
    #[test]
    fn a_failure_is_charged_to_the_obstacle_nearest_the_feet() {
        let p = RandomCoursesParams::default();
        let kinds = [Kind::StepUp, Kind::Fence, Kind::SlopeUp];
        let (terrain, marks) = lay(&p, &kinds, 0.09, p.spacing_m);
        let step = marks[0].0;
        // On the step: the ground under both feet is the step's.
        let (rear, front) = (step + 0.004, step + 0.017);
        assert_eq!(terrain.surface(rear).height, p.step_height_m);
        assert_eq!(charge(&marks, rear, front), Some((0, "after")));
        // The rule it replaces, the first far edge beyond the rear foot,
        // names the fence.
        assert_eq!(marks.iter().position(|m| m.1 > rear), Some(1));
        let fence = marks[1].0;
        assert_eq!(
            charge(&marks, fence - 0.01, fence + 0.005),
            Some((1, "astride"))
        );
        assert_eq!(
            charge(&marks, fence - 0.03, fence - 0.01),
            Some((1, "before"))
        );
        // Past the last obstacle: charged to it.
        let last = marks[2].1;
        assert_eq!(charge(&marks, last + 0.01, last + 0.02), Some((2, "after")));
        // Before any obstacle, or with no dots: the first.
        assert_eq!(
            charge(&marks, f64::NEG_INFINITY, f64::NEG_INFINITY),
            Some((0, "before"))
        );
        assert_eq!(charge(&[], 0.0, 0.0), None);
    }

    /// The generator follows the manifest: over 10,000 draws the five kinds
    /// are uniform and, with `up-to`, so are the counts 1-4 (χ² below its
    /// 0.1% quantile: 18.47 with 4 degrees of freedom, 16.27 with 3);
    /// `exactly` always draws `obstacles`; laid, the obstacles stand the
    /// spacing apart.
    #[test]
    fn the_generator_draws_kinds_counts_and_spacings_as_the_manifest_says() {
        let chi2 = |counts: &[u64]| {
            let n: u64 = counts.iter().sum();
            let e = n as f64 / counts.len() as f64;
            counts
                .iter()
                .map(|&c| (c as f64 - e).powi(2) / e)
                .sum::<f64>()
        };
        let p = RandomCoursesParams::default();
        let (mut kinds, mut counts) = ([0u64; 5], [0u64; 4]);
        for unit in 0..10_000 {
            let mut rng = model::base::rng::unit_rng(1991, "t", "t", unit);
            let drawn = draw(&p, &mut rng);
            counts[drawn.len() - 1] += 1;
            for k in &drawn {
                kinds[Kind::ALL.iter().position(|a| a == k).unwrap()] += 1;
            }
            let (_, marks) = lay(&p, &drawn, 0.1, p.spacing_m);
            for w in marks.windows(2) {
                assert!((w[1].0 - w[0].1 - p.spacing_m).abs() < 1e-12);
            }
        }
        assert!(chi2(&kinds) < 18.47, "kinds {kinds:?}");
        assert!(chi2(&counts) < 16.27, "counts {counts:?}");
        let exactly = RandomCoursesParams {
            obstacle_count: ObstacleCount::Exactly,
            obstacles: 3,
            ..p.clone()
        };
        for unit in 0..100 {
            let mut rng = model::base::rng::unit_rng(1991, "t", "t", unit);
            assert_eq!(draw(&exactly, &mut rng).len(), 3);
        }
        // A spacing too short to hold an obstacle is refused.
        let short = RandomCoursesParams {
            spacing_m: 0.005,
            ..p
        };
        let mut c = model::base::check::Checker::default();
        short.check(&mut c, &skills::search::default_searches());
        assert!(format!("{c:?}").contains("spacing-m"), "{c:?}");
    }

    #[test]
    fn a_course_lays_its_obstacles_spacing_apart() {
        let p = RandomCoursesParams::default();
        let kinds = [Kind::Fence, Kind::StepUp, Kind::SlopeDown, Kind::StepDown];
        let (terrain, marks) = lay(&p, &kinds, 0.02, p.spacing_m);
        assert_eq!(marks.len(), 4);
        assert!((marks[1].0 - (marks[0].0 + 0.01 + p.spacing_m)).abs() < 1e-12);
        assert!((marks[2].0 - (marks[1].0 + p.spacing_m)).abs() < 1e-12);
        // After the step up the ground is 10 mm higher; the slope ends on
        // level ground; the step down returns 10 mm.
        let between = |i: usize| terrain.surface(marks[i].1 + 0.005).height;
        assert!((between(1) - 0.01).abs() < 1e-12);
        let after_slope = terrain.surface(marks[2].1 + 0.01).height;
        assert!((after_slope - (0.01 - p.slope_gradient * p.slope_length_m)).abs() < 1e-9);
        assert!((terrain.surface(marks[3].1 + 0.01).height - (after_slope - 0.01)).abs() < 1e-9);
        assert_eq!(terrain.surface(marks[0].0 + 0.005).height, p.fence_height_m);
    }
}
