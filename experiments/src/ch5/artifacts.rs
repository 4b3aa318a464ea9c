//! What stages hand to later stages.

use serde::{Deserialize, Serialize};

/// Artifacts of the stages run so far. Each later chapter adds its fields
/// (start positions, gaits, obstacle-space boxes, ...).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Artifacts {
    /// R(u1), R(u2), R(u3) as dimension indices (5.3.1).
    pub subspaces: Option<super::operator_subspaces::Subspaces>,
    /// look_up(parameter, ±) (5.3.2), read by chapter 7's controllers.
    pub lookup: Option<super::lookup_table::LookupTable>,
    /// The typical change of each dimension in a random test (5.4).
    pub ranges: Option<super::survival_time::Ranges>,
    /// Survival-time weights (5.5.3), read by chapter 6's search.
    pub weights: Option<super::survival_time::Weights>,
    /// The start positions of 6.2.2.
    pub start_positions: Option<crate::ch6::start_positions::StartPositions>,
    /// Every walk of the step search (6.2.4).
    pub walks: Option<crate::ch6::step_search::WalkLibrary>,
    /// The named gaits (6.3), linearised once `linearise` ran; chapter 7
    /// controls them.
    pub gaits: Option<crate::ch6::gaits::GaitLibrary>,
    /// The most linear steps of all long walks, for 6.3.1's statistics.
    pub gait_candidates: Option<Vec<crate::ch6::gaits::Gait>>,
    /// Which direct switches between the named gaits succeed (11.3.2).
    pub gait_graph: Option<crate::ch6::gait_switching::GaitGraph>,
    /// look_up(position, ±) of 7.2's positional controller.
    pub positional_lookup: Option<crate::ch7::positional_control::PositionalTable>,
    /// Chapter 8: the strong and weak pairs and the exemplars.
    pub qualitative: Option<crate::ch8::qualitative::QualitativeArtifacts>,
}
