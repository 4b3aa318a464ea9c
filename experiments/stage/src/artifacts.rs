//! What stages hand to later stages. It holds only skill types (and the
//! diagnostics stages' own state), so every chapter can read and extend it
//! without importing another chapter.

use serde::{Deserialize, Serialize};

/// Artifacts of the stages run so far. Each later chapter adds its fields
/// (start positions, gaits, obstacle-space boxes, ...).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Artifacts {
    /// R(u1), R(u2), R(u3) as dimension indices (5.3.1).
    pub subspaces: Option<skills::subspaces::Subspaces>,
    /// look_up(parameter, ±) (5.3.2), read by chapter 7's controllers.
    pub lookup: Option<skills::lookup::LookupTable>,
    /// The typical change of each dimension in a random test (5.4).
    pub ranges: Option<skills::weights::Ranges>,
    /// Survival-time weights (5.5.3), read by chapter 6's search.
    pub weights: Option<skills::weights::Weights>,
    /// The start positions of 6.2.2.
    pub start_positions: Option<skills::starts::StartPositions>,
    /// Every walk of the step search (6.2.4).
    pub walks: Option<skills::walks::WalkLibrary>,
    /// The named gaits (6.3), linearised once `linearise` ran; chapter 7
    /// controls them.
    pub gaits: Option<skills::gaits::GaitLibrary>,
    /// The most linear steps of all long walks, for 6.3.1's statistics.
    pub gait_candidates: Option<Vec<skills::gaits::Gait>>,
    /// Which direct switches between the named gaits succeed (11.3.2).
    pub gait_graph: Option<skills::switching::GaitGraph>,
    /// look_up(position, ±) of 7.2's positional controller.
    pub positional_lookup: Option<skills::control::positional::PositionalTable>,
    /// Chapter 8: the strong and weak pairs and the exemplars.
    pub qualitative: Option<skills::lift::QualitativeArtifacts>,
    /// Chapter 9: the teacher's exemplars (9.1), for the obstacle kinds
    /// chapter 8 crossed none of.
    pub teacher: Option<Vec<skills::exemplars::Exemplar>>,
    /// Chapter 9: the obstacle space, its boxes and their adjuster.
    pub virtual_evaluation: Option<skills::obstacle_walk::VirtualEvaluationArtifacts>,
    /// The farm's test of stages in rounds: `diagnostics/converge`'s state.
    pub converge: Option<crate::converge::ConvergeState>,
}
