//! The named searches: the thesis's, gaitfarm's beam and capture searches,
//! and the searches a manifest has by default.

use std::collections::BTreeMap;

use super::params::{Algorithm, FirstSupport, GoalKind, SearchParams, WeightSource};

impl SearchParams {
    /// The thesis's search: greedy, survival weights, start-posture goal.
    pub fn thesis(backtrack: bool) -> Self {
        SearchParams {
            algorithm: Algorithm::Greedy,
            backtrack,
            beam_width: 20,
            candidates: 4,
            lookahead: 2,
            weights: WeightSource::Survival,
            goal: GoalKind::StartPosture,
            goal_step_m: 0.012,
            foot_placement: 0.0,
            neutral_nm: None,
            min_slices: 1,
            max_slices: 12,
            height_unit_m: None,
            profile_lead_m: None,
            profile_over_slope: false,
            step_backtracks: 0,
            first_support: FirstSupport::Exchange,
        }
    }

    /// gaitfarm's capture search (issue 16's): the beam of
    /// [`SearchParams::gaitfarm`] with the capture-point evaluation (θ and
    /// η unweighted: no motor moves them, so within a beam layer they only
    /// rank one step length against another; foot-placement k = 1, which
    /// makes the placement terms the next support leg's divergent
    /// components θ + θ'/ω and η + η'/ω), either foot first, and an 18 mm
    /// step goal.
    pub fn gaitfarm_capture() -> Self {
        SearchParams {
            weights: WeightSource::Fixed([0.0, 1.0, 1.0, 0.0, 1.0, 1.0, 1.0]),
            foot_placement: 1.0,
            goal_step_m: 0.018,
            first_support: FirstSupport::EitherFoot,
            ..Self::gaitfarm()
        }
    }

    /// gaitfarm's search: a beam over the 27 commands with a foot-placement
    /// term and a symmetric-cycle goal (a departure from 6.2.4).
    pub fn gaitfarm() -> Self {
        SearchParams {
            algorithm: Algorithm::Beam,
            backtrack: false,
            beam_width: 20,
            candidates: 4,
            lookahead: 2,
            weights: WeightSource::Unit,
            goal: GoalKind::SymmetricCycle,
            goal_step_m: 0.012,
            foot_placement: 1.5,
            neutral_nm: Some([0.0, 0.657, 0.0]),
            min_slices: 1,
            max_slices: 12,
            height_unit_m: None,
            profile_lead_m: None,
            profile_over_slope: false,
            step_backtracks: 0,
            first_support: FirstSupport::Exchange,
        }
    }
}

/// The searches of a manifest: the thesis's plain and backtracking searches,
/// gaitfarm's beam search, forward and backward (the backward walks give
/// gait discovery its backward gaits), and gaitfarm's capture search.
pub fn default_searches() -> BTreeMap<String, SearchParams> {
    BTreeMap::from([
        ("thesis".to_owned(), SearchParams::thesis(false)),
        ("thesis-backtrack".to_owned(), SearchParams::thesis(true)),
        ("gaitfarm".to_owned(), SearchParams::gaitfarm()),
        (
            "gaitfarm-backward".to_owned(),
            SearchParams {
                goal_step_m: -0.012,
                ..SearchParams::gaitfarm()
            },
        ),
        (
            "gaitfarm-capture".to_owned(),
            SearchParams::gaitfarm_capture(),
        ),
    ])
}
