//! The Biper3 model (thesis chapter 4), its world, and the 24-D state
//! space (5.5.1): the floor of gaitfarm's science. Pure: no I/O, no clock,
//! and no randomness that was not handed in as a seeded generator. It
//! knows nothing of skills, stages or the manifest.
//!
//! * [`base`]: range checks with dotted TOML paths, tidy tables, per-unit
//!   RNGs, the Wilson score interval.
//! * [`space`]: the 24-D state space, random scenes, base and derived
//!   parameters.
//!
//! * [`state`]: the five angles and their rates, the motor commands.
//! * [`dynamics`]: equations 4.1-4.5, stepping over 0.04 s slices, the
//!   support exchange 4.6-4.9.
//! * [`kinematics`]: foot and hip positions from the angles.
//! * [`terrain`]: the ground and its obstacles.
//! * [`walker`]: the biped placed in the world, failure and contact rules.
//!
//! # Readings of what the thesis leaves open
//! * **ψ equation.** Printed as ψ'' = 201 u3 - 201 u2 - 132, which sags at
//!   every allowed torque. Rederived from Fig. 4.2 the body is held up by the
//!   support-hip motor: ψ'' = 201 u2 - 201 u3 - 132 ([`PsiReading::HipHolds`],
//!   default; balance at u2 = 0.657 Nm). [`PsiReading::AsPrinted`] is kept.
//! * **ψ at the exchange.** Mirrored (ψ := -ψ, ψ' := -ψ'), which keeps the
//!   hip geometrically continuous ([`PsiAtExchange::Mirror`], default);
//!   [`PsiAtExchange::Keep`] is kept as an option.
//! * **Integrator.** Semi-implicit Euler at 0.04 s (default, the reading the
//!   prototypes found walks best) or the exact zero-order-hold step.
//! * **Contact.** The free foot may sink up to 10 mm; a support exchange
//!   needs it within 5 mm of the ground (see `ContactParams`).

pub mod base;
pub mod dynamics;
pub mod kinematics;
pub mod params;
pub mod space;
pub mod state;
pub mod terrain;
pub mod walker;

pub use dynamics::{Disturbance, Model, Perception};
pub use params::{
    ContactParams, FailureParams, Integrator, ModelParams, PsiAtExchange, PsiReading, TorqueCodes,
    Torques,
};
pub use state::{BipedState, Command, Joint};
pub use terrain::{Obstacle, ObstacleKind, Terrain};
pub use walker::{Failure, Walker};
