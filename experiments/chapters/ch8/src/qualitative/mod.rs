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

pub use cases::{Approach, Attempt, Case, CrossOutput, METRIC_CASES, ObstacleSpec, place};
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
             training are one unit per fence, training cases one unit per trial. A case \
             \"crosses fences of up to h\" (8.2, the `qualitative/*` metrics) when it crossed every \
             fence it tried of height at most h with both legs (0: not the lowest); the highest \
             fence crossed, lower ones crossed or not, and the highest with one leg across are \
             departure rows (`<case>.highest_both_legs_mm`, `.highest_one_leg_mm`). Transfer \
             (8.2.3) starts the biped \"several steps away from the fence\": the fence stands from \
             the start `transfer-steps` of the pair's first gait's strides plus `gap-m` ahead of \
             the front foot, and the biped walks toward it until the controller fails to execute \
             further steps or the next step would reach the fence (a foot at or beyond its near \
             edge; at most `transfer-max-steps`), then crosses from there, each fence with its own \
             walk: with `transfer-walk = \"controller\"` (the default) it executes the pair's first \
             gait under gaitfarm's controller (`[gaitfarm-control]`: the thesis uses its chapter 7 \
             gait controller, which holds a named gait at most a few executions on this model); \
             `\"controller-then-search\"` walks on with the `transfer-search` search where the \
             controller fails, `\"search\"` walks with the search alone; \
             `qualitative-transfer.csv` says what walked each step. Departures: the thesis's 16 \
             modifications are 14 here (it does not list them); the pairs are found by this \
             project's climb, not taken from the thesis's gaits; transfer walks with gaitfarm's \
             controller",
};
