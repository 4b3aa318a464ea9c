//! Walking over obstacles with everything chapter 9 learns: the normal
//! search outside the obstacle spaces, a box's virtual evaluation function
//! inside it, and step-length adjustment by backtracking (9.3).
//!
//! The biped sees an obstacle when the ground between its feet and
//! `look-ahead-m` ahead of the front one differs from the ground under its
//! support foot by more than `detect-m` (10.2's 2 mm), or has no ground.
//! Until then the obstacle dimensions of its state read "no obstacle".
//!
//! Readings of what the thesis leaves open (named in the report):
//! * **The normal search** is gaitfarm's beam search on the real terrain
//!   (the thesis's greedy search walks from no start cell). It plans a
//!   whole step at its start and follows it; after a stretch under a VEF
//!   it plans the rest of the step from where the biped is.
//! * **The standard transition** of a state (9.1) is the first slice of
//!   the step the same search plans from that state on flat ground (at the
//!   support foot's height), with the walk's goal; when the beam finds no
//!   step end from there, the successor of least evaluation.
//! * **No candidate matches the VEF** (9.1.2 leaves it open): the
//!   candidates whose difference from the standard successor differs from
//!   the VEF in the fewest parameters, then the furthest of them.
//! * **The normal gait** (gaitfarm's controller, a departure): where no
//!   obstacle is in sight and no box holds the biped, and `normal` is
//!   `controller`, a step is one execution of the walk's gait (chapter 8's
//!   strong pair's first gait) under gaitfarm's step-to-step controller,
//!   taken when the controller holds it: the execution completes on the
//!   real terrain, and the controller then completes `hold-check` more on
//!   flat ground (predicted with the model, as the search predicts). Where
//!   it does not hold, the search plans the step. Step-length adjustment
//!   returns to a gait step as to a search step.
//! * **A wider beam near obstacles** (gaitfarm's): while an obstacle is in
//!   sight, and wherever the normal search finds no step, the step is
//!   planned with a beam and candidate step ends `widen` times wider. The
//!   search's own beam, pruned by the evaluation, keeps only the strides
//!   that run into the obstacle and then finds no step end.
//! * **Step-length adjustment** (9.3): skipping the first local minimum has
//!   no analogue in a beam, which looks at every step end at once. A
//!   backtrack returns to the start of the last step planned by the normal
//!   search (before the biped met the obstacle) and plans it again with a
//!   different length: first at least `length-change` slices longer (the
//!   thesis's longer step), then at least as many shorter; when both were
//!   tried it goes back one more normal step.

mod artifact;
mod outcome;
mod params;
mod space;
#[cfg(test)]
mod tests;
mod transition;
mod walker;

pub use artifact::{Course, VirtualEvaluationArtifacts, WalkSetup};
pub use outcome::{Cause, CourseWalk, Dot, WalkEnd};
pub use params::{AheadParams, NormalWalk, WalkParams};
pub use space::{
    DIMS, DISTANCE, FOOT_HEIGHT, INNER, NO_OBSTACLE_M, OBSTACLE_HEIGHT, OBSTACLE_WIDTH,
    coordinates, inner,
};
pub use transition::{standard_successor, vef_successor};
pub use walker::Walking;
