//! 7.4: once the controller holds the gait, search is switched off and the
//! biped walks by executing the stored gait under control — "in constant
//! time and without search". `gaitfarm walk` times this function.

use serde::{Deserialize, Serialize};

use crate::control::{Controller, Plant, Track, run_controlled};
use crate::gaits::Gait;
use model::{Model, Terrain};

/// A long walk on the flat by a controlled gait.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LongWalk {
    /// Gait executions (steps) completed.
    pub steps: u64,
    /// Why it stopped early, if it did.
    pub failure: Option<String>,
    /// Forward displacement of the support foot, m.
    pub distance_m: f64,
    /// Slices in which the controller changed a torque.
    pub corrected_slices: u64,
}

/// Executes `gait` up to `steps` times from its own start on the flat,
/// corrected by `controller` (none: open loop).
pub fn long_walk(
    model: &Model,
    gait: &Gait,
    controller: Option<&Controller>,
    steps: u64,
) -> LongWalk {
    let track = Track::of(model, gait);
    let start = gait.walker();
    let r = run_controlled(
        model,
        &Terrain::flat(),
        &track,
        controller,
        &Plant::default(),
        start,
        steps,
        false,
    );
    LongWalk {
        steps: r.repeats,
        failure: r.failure.map(|f| f.name()),
        distance_m: r.end.foot[0] - start.foot[0],
        corrected_slices: r.corrected_slices,
    }
}
