//! The biped placed in the world: contact, support exchange and failure.

use serde::{Deserialize, Serialize};

use super::dynamics::Model;
use super::kinematics::Kinematics;
use super::state::{BipedState, Command};
use super::terrain::{ObstacleKind, Terrain};

/// Why a walk ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Failure {
    /// The support leg leaned beyond the fall limit (θ or η).
    Fell,
    /// The free leg pitched beyond its limit.
    FreeLegOverextended,
    /// The legs spread too far apart in roll (Fig. 6.14).
    LegsSpread,
    /// The free foot sank deeper into the ground than allowed.
    IntoGround,
    /// The free foot ran into an obstacle's face.
    HitObstacle(ObstacleKind),
}

impl Failure {
    pub fn name(self) -> &'static str {
        match self {
            Failure::Fell => "fell",
            Failure::FreeLegOverextended => "free-leg-overextended",
            Failure::LegsSpread => "legs-spread",
            Failure::IntoGround => "into-ground",
            Failure::HitObstacle(ObstacleKind::Wall) => "hit-wall",
            Failure::HitObstacle(ObstacleKind::Ditch) => "hit-ditch",
            Failure::HitObstacle(ObstacleKind::Step) => "hit-step",
            Failure::HitObstacle(ObstacleKind::Slope) => "hit-slope",
        }
    }
}

/// Why a support exchange is not possible now.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum NoExchange {
    /// The free foot is higher than the exchange window.
    FootUp,
    /// The free foot is over a ditch.
    NoGround,
}

/// The biped in the world.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Walker {
    pub state: BipedState,
    /// World position of the support foot, m.
    pub foot: [f64; 3],
    /// +1 or -1: world y = foot y + side · (y in the support leg's frame).
    pub side: f64,
}

impl Walker {
    /// The biped with its support foot at the world origin.
    pub fn at_origin(state: BipedState) -> Walker {
        Walker {
            state,
            foot: [0.0; 3],
            side: 1.0,
        }
    }

    pub fn kinematics(&self, model: &Model) -> Kinematics {
        Kinematics::of(model.params(), &self.state)
    }

    /// World position of the free foot, m.
    pub fn free_foot(&self, model: &Model) -> [f64; 3] {
        self.free_foot_of(&self.kinematics(model))
    }

    /// World position of the free foot given this walker's kinematics.
    pub fn free_foot_of(&self, k: &Kinematics) -> [f64; 3] {
        [
            self.foot[0] + k.foot_x,
            self.foot[1] + self.side * k.foot_y,
            self.foot[2] + k.foot_z,
        ]
    }

    /// World position of the support hip, m.
    pub fn hip(&self, model: &Model) -> [f64; 3] {
        let k = self.kinematics(model);
        [
            self.foot[0] + k.hip_x,
            self.foot[1] + self.side * k.hip_y,
            self.foot[2] + k.hip_height,
        ]
    }

    /// Free foot above the surface under it, m (over a ditch: above its rims).
    pub fn clearance(&self, model: &Model, terrain: &Terrain) -> f64 {
        let f = self.free_foot(model);
        f[2] - terrain.surface(f[0]).height
    }

    /// Hip above the ground under the support foot, m.
    pub fn hip_height(&self, model: &Model) -> f64 {
        self.kinematics(model).hip_height
    }

    /// The failure this posture is in, ignoring motion (checked after
    /// every slice and every exchange).
    pub fn posture_failure(&self, model: &Model, terrain: &Terrain) -> Option<Failure> {
        self.posture_failure_of(model, terrain, &self.kinematics(model))
    }

    /// [`Walker::posture_failure`] given this walker's kinematics.
    pub fn posture_failure_of(
        &self,
        model: &Model,
        terrain: &Terrain,
        k: &Kinematics,
    ) -> Option<Failure> {
        let p = model.params();
        let [theta, _psi, phi, eta, zeta] = self.state.q;
        if theta.abs() > p.failure.fall_rad || eta.abs() > p.failure.fall_rad {
            return Some(Failure::Fell);
        }
        if zeta.abs() > p.failure.free_leg_rad {
            return Some(Failure::FreeLegOverextended);
        }
        if (theta - phi).abs() > p.failure.roll_spread_rad {
            return Some(Failure::LegsSpread);
        }
        let f = self.free_foot_of(k);
        let s = terrain.surface(f[0]);
        if s.solid && f[2] - s.height < -p.contact.max_sink_m {
            return Some(Failure::IntoGround);
        }
        None
    }

    /// One slice under `u`, then the failure checks (including a face the
    /// free foot ran into during the slice).
    pub fn advance(&self, model: &Model, terrain: &Terrain, u: Command) -> Result<Walker, Failure> {
        let next = Walker {
            state: model.step(&self.state, u),
            ..*self
        };
        self.checked(model, terrain, next)
    }

    /// `next` (reached from `self` within one slice) if it has not failed.
    pub fn checked(
        &self,
        model: &Model,
        terrain: &Terrain,
        next: Walker,
    ) -> Result<Walker, Failure> {
        Self::checked_from(model, terrain, self.free_foot(model), next).map(|(w, _)| w)
    }

    /// [`Walker::checked`] for a predecessor whose free foot was at
    /// `from`; returns the kinematics of `next` too, so that callers that
    /// try many successors of one state compute each only once.
    pub fn checked_from(
        model: &Model,
        terrain: &Terrain,
        from: [f64; 3],
        next: Walker,
    ) -> Result<(Walker, Kinematics), Failure> {
        Self::checked_with(model, terrain, from, next, next.kinematics(model))
    }

    /// [`Walker::checked_from`] given `next`'s kinematics `k`.
    pub fn checked_with(
        model: &Model,
        terrain: &Terrain,
        from: [f64; 3],
        next: Walker,
        k: Kinematics,
    ) -> Result<(Walker, Kinematics), Failure> {
        let b = next.free_foot_of(&k);
        if let Some(kind) = terrain.blocking_face((from[0], from[2]), (b[0], b[2])) {
            return Err(Failure::HitObstacle(kind));
        }
        match next.posture_failure_of(model, terrain, &k) {
            Some(f) => Err(f),
            None => Ok((next, k)),
        }
    }

    /// Whether the free foot may take over the support now.
    pub fn can_exchange(&self, model: &Model, terrain: &Terrain) -> Result<(), NoExchange> {
        let f = self.free_foot(model);
        let s = terrain.surface(f[0]);
        if !s.solid {
            return Err(NoExchange::NoGround);
        }
        if f[2] - s.height > model.params().contact.exchange_window_m {
            return Err(NoExchange::FootUp);
        }
        Ok(())
    }

    /// The support exchange: the free foot becomes the support foot where
    /// it stands, the angles are renamed (4.6-4.9). The caller checks
    /// [`Walker::can_exchange`] first.
    pub fn exchange(&self, model: &Model) -> Walker {
        Walker {
            state: model.exchange(&self.state),
            foot: self.free_foot(model),
            side: -self.side,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{ModelParams, Obstacle};

    fn model() -> Model {
        Model::new(ModelParams::default())
    }

    #[test]
    fn a_foot_swung_into_a_fence_fails_with_the_fence_as_the_reason() {
        let m = model();
        // Free foot behind the body, just above the ground; the fence 3 cm ahead of it.
        let w = Walker::at_origin(BipedState {
            q: [0.0, 0.0, 0.0, 0.0, 0.1],
            v: [0.0, 0.0, 0.0, 0.0, -3.0],
        });
        let foot = w.free_foot(&m);
        let fence = Obstacle {
            kind: ObstacleKind::Wall,
            x: foot[0] + 0.002,
            height: 0.02,
            width: 0.0,
        };
        let terrain = Terrain {
            obstacles: vec![fence],
        };
        let mut w = w;
        let reason = loop {
            match w.advance(&m, &terrain, m.commands()[13]) {
                Ok(n) => w = n,
                Err(f) => break f,
            }
        };
        assert_eq!(reason, Failure::HitObstacle(ObstacleKind::Wall));
    }

    #[test]
    fn the_exchange_keeps_the_feet_where_they_are() {
        let m = model();
        let w = Walker::at_origin(BipedState::at_rest([0.05, 0.1, 0.03, 0.1, -0.1]));
        let (hip, foot) = (w.hip(&m), w.free_foot(&m));
        let n = w.exchange(&m);
        assert_eq!(n.foot, foot);
        // The new free foot is where the old support foot was.
        let back = n.free_foot(&m);
        for i in 0..3 {
            assert!((back[i] - w.foot[i]).abs() < 1e-12, "axis {i}: {back:?}");
        }
        // The hip line is continuous: the new support hip is the old free
        // hip, the old support hip plus the hip bar (2r cos ψ sideways, 2r
        // sin ψ up).
        let (r2, psi) = (2.0 * m.params().hip_half_width_m, w.state.q[1]);
        let free_hip = [
            hip[0],
            hip[1] + w.side * r2 * psi.cos(),
            hip[2] + r2 * psi.sin(),
        ];
        let new_hip = n.hip(&m);
        for i in 0..3 {
            assert!(
                (new_hip[i] - free_hip[i]).abs() < 1e-12,
                "axis {i}: {new_hip:?} vs {free_hip:?}"
            );
        }
    }
}
