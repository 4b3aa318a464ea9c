//! The experiment's notes: how many of the turning walks turned.

use super::TurningParams;

/// There was no turn to walk.
pub(super) const NO_TURNS: &str = "No turns to walk (no gaits for them): the tables are empty.";

/// `turned` of the `walks` turning walks turned.
pub(super) fn turned(turned: usize, walks: usize, p: &TurningParams) -> String {
    format!(
        "{turned} of {} turning walks turned: {} steps one way, the search toward the \
         other gait's start reached it within {} (inner-state distance) and the walk then \
         completed {} steps whose net displacement has the other gait's direction.",
        walks, p.walk_steps, p.tolerance, p.after_steps
    )
}
