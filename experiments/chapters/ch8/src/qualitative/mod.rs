//! Chapter 8's experiments: lifting gaits, then crossing fences of 2 to 20
//! mm (strong and weak pairs, without and with training, 5 mm closer and
//! further, transfer) and every other obstacle kind, by searching over
//! modified gaits.
//!
//! Its files:
//! * `params`: the experiment's parameters ([`QualitativeParams`],
//!   [`TransferWalk`]) and what it reads of the manifest ([`Inputs`]);
//! * `cases`: the cases ([`Case`], [`ObstacleSpec`], [`METRIC_CASES`]), what
//!   a crossing unit returns ([`CrossOutput`], [`Attempt`]) and where an
//!   obstacle is placed ([`place`]);
//! * `lift`, `pairs`, `cross`: the stages [`Lift`], [`Pairs`], [`Cross`],
//!   each with its context, its units and its gather;
//! * `tables`, `figures`, `notes`: what the gathers write.
//!
//! No file imports a stage or this one: the stages import `params`,
//! `cases` and the writers; the writers import only `params` and `cases`;
//! `cases` imports only `params`. This file declares them, re-exports what
//! is public, and holds [`EXPERIMENT`].

mod cases;
mod cross;
mod figures;
mod lift;
mod notes;
mod pairs;
mod params;
mod tables;

pub use cases::{Attempt, Case, CrossOutput, METRIC_CASES, ObstacleSpec, place};
pub use cross::{Cross, CrossContext, approach};
pub use lift::{Lift, LiftContext};
pub use pairs::{Pairs, PairsContext};
pub use params::{Inputs, QualitativeParams, TransferWalk};

use stage::{Experiment, erase};

pub const EXPERIMENT: Experiment = Experiment {
    name: "qualitative",
    section: "8.1-8.3 (figures 8.1-8.17)",
    requires: &["linearise"],
    stages: &[erase::<Lift>(), erase::<Pairs>(), erase::<Cross>()],
    method: "Gaits are code triplets (8.1.2; `model.codes`). First a hill-climbing search over gaits \
             for foot height, with the modifications of 8.1.1 as operators, makes the strong and weak \
             pairs from the library's forward steps (`qualitative/lift`, `qualitative/pairs`: the gaits \
             whose peak clearance is nearest 10 mm and 6 mm; the second gait of a pair is climbed from \
             where the first ends). Everything in this experiment runs under the crossing sink limit \
             (`model.contact.crossing-max-sink-m`). Each crossing (`qualitative/cross`) starts from the \
             pair's start posture with the obstacle's near edge `gap-m` ahead of the front foot; each \
             step evaluates the repertoire, then every modification of every repertoire gait, then \
             hill-climbs from the best, until a depth holds an executable gait (every command runs and \
             the step ends where an exchange is feasible); the best executable one is executed. The \
             evaluation is the swinging foot's forward displacement; ties go to the first generated. A \
             trial stops when both feet stand beyond the obstacle, when no depth up to `max-depth` has \
             an executable gait, or after `max-steps` steps. Training keeps every executed gait in the \
             repertoire for the rest of the trial, whose fences grow from 2 to 20 mm. Cases without \
             training are one unit per fence, training cases one unit per trial. Transfer walks \
             `transfer-steps` steps toward the fence from the pair's start, then crosses from there: \
             with `transfer-walk = \"controller\"` (the default) it executes the pair's first gait \
             under gaitfarm's controller (`[gaitfarm-control]`: the thesis uses its chapter 7 gait \
             controller, which holds a named gait at most a few executions on this model) for as \
             many steps as the controller holds it, and the `transfer-search` search for the rest; \
             `qualitative-transfer.csv` says what walked each step. Departures: the thesis's 16 modifications are 14 here (it does not list \
             them); the pairs are found by this project's climb, not taken from the thesis's gaits; \
             transfer walks with gaitfarm's controller.",
};
