//! The evaluation E of 6.2.4 with its options, and the goals it measures
//! against: the start posture (the thesis's), a symmetric cycle's exchange
//! posture, or another walker's posture (a search toward it).

use serde::{Deserialize, Serialize};

use model::kinematics::Kinematics;
use model::{Model, Terrain, Walker};

use super::params::{GoalKind, SearchParams};

/// Goal values of θ ψ φ η ζ, foot height and hip height (m).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Goal(pub [f64; 7]);

impl Goal {
    /// The posture of `w` as a goal (the thesis's start-posture goal).
    pub fn posture_of(model: &Model, terrain: &Terrain, w: &Walker) -> Goal {
        let q = w.state.q;
        Goal([
            q[0],
            q[1],
            q[2],
            q[3],
            q[4],
            w.clearance(model, terrain),
            w.hip_height(model),
        ])
    }
}

/// The evaluation of 6.2.4 with its options.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Evaluation {
    pub weights: [f64; 7],
    /// Weights of the five rates (goal: at rest); zero in the thesis's
    /// evaluation, random in the "dynamic" weightings of Fig. 6.5.
    pub rate_weights: [f64; 5],
    pub goal: Goal,
    pub foot_placement: f64,
    /// The heights' unit, m (`None`: the leg length).
    pub height_unit_m: Option<f64>,
    /// See [`SearchParams::profile_lead_m`].
    pub profile_lead_m: Option<f64>,
    /// See [`SearchParams::profile_over_slope`].
    pub profile_over_slope: bool,
}

const OMEGA_ROLL: f64 = 5.830_951_894_845_301; // √34
const OMEGA_PITCH: f64 = 6.115_553_940_568_498; // √37.4

impl Evaluation {
    /// E(s): weighted squared errors over the inner state space.
    pub fn eval(&self, model: &Model, terrain: &Terrain, w: &Walker) -> f64 {
        self.eval_of(model, terrain, w, &w.kinematics(model))
    }

    /// [`Evaluation::eval`] given the walker's kinematics.
    pub fn eval_of(&self, model: &Model, terrain: &Terrain, w: &Walker, kin: &Kinematics) -> f64 {
        let l = self
            .height_unit_m
            .unwrap_or_else(|| model.params().leg_length_m);
        let q = w.state.q;
        let v = w.state.v;
        let g = self.goal.0;
        let k = self.foot_placement;
        let mut e = [0.0; 7];
        for i in 0..5 {
            e[i] = q[i] - g[i];
        }
        e[2] += k * v[0] / OMEGA_ROLL;
        e[4] += k * v[3] / OMEGA_PITCH;
        let foot = w.free_foot_of(kin);
        let ground = match self.profile_lead_m {
            None => terrain.surface(foot[0]).height,
            Some(lead) => {
                let ground = if self.profile_over_slope {
                    profile_over_slope(terrain, foot[0], lead)
                } else {
                    profile_height(terrain, foot[0], lead)
                };
                // The hip roll lifts the free foot by 2r sin ψ
                // (`Kinematics::foot_z`): its goal is the roll that lifts
                // the foot to the ground ahead.
                let rise = ground - terrain.surface(w.foot[0]).height;
                let r2 = 2.0 * model.params().hip_half_width_m;
                e[1] = q[1] - (g[1].sin() + rise / r2).clamp(-1.0, 1.0).asin();
                ground
            }
        };
        e[5] = (foot[2] - ground - g[5]) / l;
        e[6] = (kin.hip_height - g[6]) / l;
        let rates: f64 = v
            .iter()
            .zip(&self.rate_weights)
            .map(|(v, w)| w * v * v)
            .sum();
        e.iter()
            .zip(&self.weights)
            .map(|(e, w)| w * e * e)
            .sum::<f64>()
            + rates
    }
}

/// The highest ground from `x` to `lead` ahead of it, sampled every
/// millimetre (the obstacle's profile as the teacher's goal reads it; a
/// fence stands `WALL_WIDTH_M` wide on the terrain, so the samples see it).
pub fn profile_height(terrain: &Terrain, x: f64, lead: f64) -> f64 {
    let mm = (lead / 0.001).round() as u64;
    (0..=mm)
        .map(|k| terrain.surface(x + k as f64 * 0.001).height)
        .fold(f64::NEG_INFINITY, f64::max)
}

/// [`profile_height`] over the plane of the slope under `x`: the highest
/// ground from `x` to `lead` ahead of it less the rise of the gradient at
/// `x` continued, plus nothing (the ground under `x` where that is the
/// highest). On level ground it is [`profile_height`]; on an even slope the
/// ground under `x`; where the gradient grows ahead (a slope's foot, a step,
/// a fence) the ground that stands above the slope continued.
pub fn profile_over_slope(terrain: &Terrain, x: f64, lead: f64) -> f64 {
    let mm = (lead / 0.001).round() as u64;
    let g = terrain.gradient(x);
    (0..=mm)
        .map(|k| {
            let d = k as f64 * 0.001;
            terrain.surface(x + d).height - g * d
        })
        .fold(f64::NEG_INFINITY, f64::max)
}

/// Builds the goal of a search from the start walker.
pub fn goal(p: &SearchParams, model: &Model, terrain: &Terrain, start: &Walker) -> Goal {
    let q0 = start.state.q;
    let hh0 = start.hip_height(model);
    match p.goal {
        GoalKind::StartPosture => Goal::posture_of(model, terrain, start),
        GoalKind::SymmetricCycle => {
            let (l, k, step_m) = (model.params().leg_length_m, p.foot_placement, p.goal_step_m);
            // Half a slice-quantised step of 0.2 s: the fall over 0.1 s.
            let a = (step_m / (2.0 * l)).asin();
            let eta = a;
            let zeta = -a + k * (OMEGA_PITCH * 0.1).tanh().recip() * a;
            let ts = 0.5 * (q0[0] - q0[2]);
            let theta = ts;
            let phi = -ts + k * (OMEGA_ROLL * 0.1).tanh() * ts;
            Goal([theta, 0.0, phi, eta, zeta, 0.0, hh0])
        }
    }
}
