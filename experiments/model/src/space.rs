//! The 24-dimensional state space of thesis 5.5.1 and random scenes in it.
//!
//! Dimensions, in order: the five angles θ ψ φ η ζ, their five rates, foot
//! height and hip height (derived from the angles, so never set directly),
//! then distance d, height h and width w of the nearest wall, ditch, step
//! and slope. The 22 others are the *base parameters* (5.2.1).

use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::{BipedState, Model, Obstacle, ObstacleKind, Terrain, Walker};

pub const DIMS: usize = 24;

/// Column-friendly names of the 24 dimensions.
pub const NAMES: [&str; DIMS] = [
    "theta",
    "psi",
    "phi",
    "eta",
    "zeta",
    "theta_rate",
    "psi_rate",
    "phi_rate",
    "eta_rate",
    "zeta_rate",
    "foot_height",
    "hip_height",
    "wall_d",
    "wall_h",
    "wall_w",
    "ditch_d",
    "ditch_h",
    "ditch_w",
    "step_d",
    "step_h",
    "step_w",
    "slope_d",
    "slope_h",
    "slope_w",
];

pub const FOOT_HEIGHT: usize = 10;
pub const HIP_HEIGHT: usize = 11;

/// The 22 base parameters (all but foot and hip height).
pub const BASE: [usize; 22] = [
    0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 12, 13, 14, 15, 16, 17, 18, 19, 20, 21, 22, 23,
];

/// The 10 parameters of the robot itself: angles and rates.
pub const ROBOT: [usize; 10] = [0, 1, 2, 3, 4, 5, 6, 7, 8, 9];

/// Whether `dim` is an obstacle's height or width (constant during a walk).
pub fn is_obstacle_size(dim: usize) -> bool {
    dim >= 12 && !(dim - 12).is_multiple_of(3)
}

/// Index of dimension `name`.
pub fn index(name: &str) -> Option<usize> {
    NAMES.iter().position(|n| *n == name)
}

/// The biped and its surroundings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Scene {
    pub walker: Walker,
    pub terrain: Terrain,
}

/// What an obstacle dimension (12..24) refers to.
fn obstacle_dim(dim: usize) -> (ObstacleKind, usize) {
    let k = (dim - 12) / 3;
    (ObstacleKind::ALL[k], (dim - 12) % 3)
}

/// Distance reported when no obstacle of a kind lies ahead, m.
pub const NO_OBSTACLE_M: f64 = 1.0;

impl Scene {
    /// The 24 numbers of this scene.
    pub fn vector(&self, model: &Model) -> [f64; DIMS] {
        let mut v = [0.0; DIMS];
        v[..10].copy_from_slice(&self.walker.state.to_array());
        v[FOOT_HEIGHT] = self.walker.clearance(model, &self.terrain);
        v[HIP_HEIGHT] = self.walker.hip_height(model);
        let x = self.walker.foot[0];
        for (k, kind) in ObstacleKind::ALL.iter().enumerate() {
            let (d, h, w) = match self.terrain.nearest(*kind, x) {
                Some((_, o)) => (o.x - x, o.height, o.width),
                None => (NO_OBSTACLE_M, 0.0, 0.0),
            };
            v[12 + 3 * k] = d;
            v[13 + 3 * k] = h;
            v[14 + 3 * k] = w;
        }
        v
    }

    /// Sets base parameter `dim` to `value` ("the robot can put itself into
    /// any position", 5.2.2). Setting an obstacle dimension edits the
    /// nearest obstacle of that kind; without one, nothing changes.
    ///
    /// # Panics
    /// For the derived dimensions (foot and hip height).
    pub fn set(&mut self, dim: usize, value: f64) {
        assert!(
            dim != FOOT_HEIGHT && dim != HIP_HEIGHT,
            "{} is derived",
            NAMES[dim]
        );
        if dim < 5 {
            self.walker.state.q[dim] = value;
        } else if dim < 10 {
            self.walker.state.v[dim - 5] = value;
        } else {
            let (kind, field) = obstacle_dim(dim);
            let x = self.walker.foot[0];
            if let Some((i, _)) = self.terrain.nearest(kind, x) {
                let o = &mut self.terrain.obstacles[i];
                match field {
                    0 => o.x = x + value,
                    1 => o.height = value,
                    _ => o.width = value,
                }
            }
        }
    }
}

impl Scene {
    /// Sets a derived dimension through the angle that moves it ("to start
    /// with the foot two inches above the ground the robot has to search for
    /// joint angles which generate such a state", 5.2.2): foot height through
    /// the free leg's roll φ, hip height through the support leg's pitch η.
    /// Out-of-reach targets are clamped to the nearest reachable value.
    pub fn set_derived(&mut self, model: &Model, dim: usize, value: f64) {
        let p = model.params();
        let (l, r2) = (p.leg_length_m, 2.0 * p.hip_half_width_m);
        let k = self.walker.kinematics(model);
        let support_z = self.walker.foot[2];
        let surface = self.terrain.surface(self.walker.foot[0] + k.foot_x).height;
        let q = &mut self.walker.state.q;
        let [theta, psi, phi, eta, zeta] = *q;
        let sign = |x: f64| if x < 0.0 { -1.0 } else { 1.0 };
        match dim {
            FOOT_HEIGHT => {
                // clearance = z_support + L cosθ cosη + 2r sinψ - L cosφ cosζ - surface
                let top = support_z + l * theta.cos() * eta.cos() + r2 * psi.sin() - surface;
                let c = ((top - value) / (l * zeta.cos())).clamp(-1.0, 1.0);
                q[2] = sign(phi) * c.acos();
            }
            HIP_HEIGHT => {
                let c = (value / (l * theta.cos())).clamp(-1.0, 1.0);
                q[3] = sign(eta) * c.acos();
            }
            _ => panic!("{} is not derived", NAMES[dim]),
        }
    }
}

crate::params! {
    /// The distribution of random robot states (5.3.1, 5.4: "random
    /// reproducible states").
    pub struct RandomStateParams {
        /// Intervals of θ ψ φ η ζ, rad (default: the outer bounds of the start
        /// cells of 6.2.2).
        angles_rad: [[f64; 2]; 5] = [[-0.15, 0.15], [-0.2, 0.2], [-0.2, 0.0], [-0.2, 0.2], [-0.2, 0.2]];
        /// Each rate is drawn from ±this, rad/s.
        max_rate_rad_s: f64 = 0.5, real(0.0, 100.0);
        /// Draws until the posture has not failed, at most this many times.
        max_draws: u64 = 1000, count(1, 1_000_000);
    }
    check(p, c) {
        for (i, a) in p.angles_rad.iter().enumerate() {
            c.interval(&format!("angles-rad[{i}]"), *a, -1.5, 1.5);
        }
    }
}

crate::params! {
    /// The environment of 5.5.1: one obstacle of each kind ahead of the robot.
    pub struct EnvironmentParams {
        /// Distance of each obstacle ahead of the support foot, m.
        distance_m: [f64; 2] = [0.0, 0.12], interval(-10.0, 10.0);
        wall_height_m: [f64; 2] = [0.005, 0.02], interval(0.0, 1.0);
        /// Not read by the simulator (a wall's width is fixed).
        wall_width_m: [f64; 2] = [0.005, 0.02], interval(0.0, 1.0);
        /// Not read by the simulator (ditches are bottomless).
        ditch_depth_m: [f64; 2] = [0.01, 0.05], interval(0.0, 1.0);
        ditch_width_m: [f64; 2] = [0.01, 0.04], interval(0.0, 1.0);
        step_height_m: [f64; 2] = [-0.015, 0.015], interval(-1.0, 1.0);
        step_width_m: [f64; 2] = [0.02, 0.2], interval(0.0, 10.0);
        /// Gradient, m/m.
        slope_gradient: [f64; 2] = [-0.3, 0.3], interval(-2.0, 2.0);
        /// Not read by the simulator (slopes continue).
        slope_length_m: [f64; 2] = [0.05, 0.5], interval(0.0, 10.0);
    }
}

fn draw(rng: &mut impl Rng, [lo, hi]: [f64; 2]) -> f64 {
    if lo == hi {
        lo
    } else {
        rng.random_range(lo..=hi)
    }
}

impl RandomStateParams {
    /// A random robot state whose posture has not failed in `terrain` (or the
    /// last draw, after `max_draws`).
    pub fn draw(&self, rng: &mut impl Rng, model: &Model, terrain: &Terrain) -> Walker {
        let mut w = Walker::at_origin(BipedState::default());
        for _ in 0..self.max_draws {
            let mut s = BipedState::default();
            for i in 0..5 {
                s.q[i] = draw(rng, self.angles_rad[i]);
                s.v[i] = draw(rng, [-self.max_rate_rad_s, self.max_rate_rad_s]);
            }
            w = Walker::at_origin(s);
            if w.posture_failure(model, terrain).is_none() {
                break;
            }
        }
        w
    }
}

impl EnvironmentParams {
    /// One obstacle of each kind at random distances ahead of x = 0.
    pub fn draw(&self, rng: &mut impl Rng) -> Terrain {
        let mut obstacles = Vec::with_capacity(4);
        for kind in ObstacleKind::ALL {
            let x = draw(rng, self.distance_m);
            let (h, w) = match kind {
                ObstacleKind::Wall => (self.wall_height_m, self.wall_width_m),
                ObstacleKind::Ditch => (self.ditch_depth_m, self.ditch_width_m),
                ObstacleKind::Step => (self.step_height_m, self.step_width_m),
                ObstacleKind::Slope => (self.slope_gradient, self.slope_length_m),
            };
            let (height, width) = (draw(rng, h), draw(rng, w));
            obstacles.push(Obstacle {
                kind,
                x,
                height,
                width,
            });
        }
        Terrain { obstacles }
    }
}

/// A random scene: obstacles first, then a robot state that has not failed.
pub fn random_scene(
    rng: &mut impl Rng,
    model: &Model,
    states: &RandomStateParams,
    env: &EnvironmentParams,
) -> Scene {
    let terrain = env.draw(rng);
    let walker = states.draw(rng, model, &terrain);
    Scene { walker, terrain }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ModelParams;

    #[test]
    fn setting_a_base_parameter_reads_back() {
        let model = Model::new(ModelParams::default());
        let mut rng = crate::base::rng::unit_rng(3, "space", "t", 0);
        let mut scene = random_scene(
            &mut rng,
            &model,
            &RandomStateParams::default(),
            &EnvironmentParams::default(),
        );
        for &d in &BASE {
            let mut s = scene.clone();
            s.set(d, 0.0123);
            assert_eq!(s.vector(&model)[d], 0.0123, "{}", NAMES[d]);
        }
        scene.set(0, 0.1);
        assert_eq!(scene.vector(&model)[0], 0.1);
        let now = scene.vector(&model);
        for (dim, target) in [(FOOT_HEIGHT, now[FOOT_HEIGHT] + 0.002), (HIP_HEIGHT, 0.300)] {
            let mut s = scene.clone();
            s.set_derived(&model, dim, target);
            assert!(
                (s.vector(&model)[dim] - target).abs() < 1e-9,
                "{}",
                NAMES[dim]
            );
        }
    }
}
