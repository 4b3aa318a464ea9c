//! What chapters 9 and 10 carry: the setup of a course's walk, the courses,
//! and chapter 9's artifacts.

use serde::{Deserialize, Serialize};

use model::{Model, Terrain, Walker};

use super::outcome::CourseWalk;
use super::params::{AheadParams, WalkParams};
use super::walker::Walking;
use crate::obstacle_space::{Adjuster, ObstacleBox};
use crate::search::SearchParams;
use crate::step_feedback::StepFeedback;

/// What a stage's units need to walk a course, but the course and the
/// boxes: chapters 9 and 10 carry it in their contexts.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WalkSetup {
    /// The crossing model ([`model::ModelParams::crossing`]).
    pub model: model::ModelParams,
    pub search: SearchParams,
    /// The search's weights (its own, or the run's survival weights).
    pub weights: [f64; 7],
    /// θ of the VEFs, rad.
    pub theta: f64,
    pub params: WalkParams,
    /// Where every walk starts (before its exchange); `None`: no walks.
    pub start: Option<Walker>,
    /// The walk's gait under gaitfarm's controller (chapter 8's strong
    /// pair's first gait); `None`: the search walks the normal steps.
    pub gait: Option<StepFeedback>,
}

impl WalkSetup {
    /// gaitfarm's terrain walker on this walk's start, gait and limits: the
    /// search `t.search` of `searches` with the obstacle's profile in its
    /// goal (what 9.1 gives only the teacher), weighted by `survival`.
    pub fn ahead(
        &self,
        t: &AheadParams,
        searches: &std::collections::BTreeMap<String, SearchParams>,
        survival: [f64; 7],
    ) -> WalkSetup {
        let search = SearchParams {
            profile_lead_m: Some(t.profile_lead_m),
            profile_over_slope: t.profile_over_slope,
            ..searches[&t.search].clone()
        };
        WalkSetup {
            weights: crate::search::weights_for(&search.weights, survival),
            search,
            ..self.clone()
        }
    }

    /// Walks `terrain` until both feet stand beyond `goal_x`.
    ///
    /// # Panics
    /// Without a start: a stage has no units then.
    pub fn walk(
        &self,
        model: &Model,
        terrain: &Terrain,
        boxes: &[ObstacleBox],
        goal_x: f64,
    ) -> CourseWalk {
        Walking {
            model,
            terrain,
            search: &self.search,
            weights: self.weights,
            boxes,
            theta: self.theta,
            params: &self.params,
            gait: self.gait.as_ref(),
            ahead: None,
        }
        .walk(self.start.expect("units exist only with a start"), goal_x)
    }

    /// Walks `terrain` with gaitfarm's terrain walker (no boxes: it plans
    /// on the ground within its sensing range) until both feet stand
    /// beyond `goal_x`.
    ///
    /// # Panics
    /// Without a start: a stage has no units then.
    pub fn walk_ahead(
        &self,
        model: &Model,
        terrain: &Terrain,
        ahead: &AheadParams,
        goal_x: f64,
    ) -> CourseWalk {
        Walking {
            model,
            terrain,
            search: &self.search,
            weights: self.weights,
            boxes: &[],
            theta: self.theta,
            params: &self.params,
            gait: self.gait.as_ref(),
            ahead: Some(ahead),
        }
        .walk(self.start.expect("units exist only with a start"), goal_x)
    }
}

/// One walk over one obstacle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Course {
    /// e.g. `step up 10 mm at 27.5 mm`.
    pub name: String,
    /// `fence`, `step-up`, `step-down`, `trench` or `slope`.
    pub kind: String,
    pub terrain: Terrain,
    pub goal_x: f64,
}

/// What chapter 9 hands on: the start of its walks, the obstacle space and
/// the boundary adjuster with its test crossings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VirtualEvaluationArtifacts {
    /// Where every walk of this experiment starts (before its exchange).
    pub start: Walker,
    /// The walks' gait under gaitfarm's controller, when one was designed.
    pub gait: Option<StepFeedback>,
    /// The obstacle space's dimensions (indices into [`DIMS`](super::DIMS)).
    pub dims: Vec<usize>,
    /// The boxes as spanned by the annotated states (9.2.2).
    pub initial: Vec<ObstacleBox>,
    pub adjuster: Adjuster,
    pub max_rounds: u64,
    /// θ of the VEFs, rad.
    pub threshold: f64,
    /// The adjuster's test crossings.
    pub tests: Vec<Course>,
    /// Per round: candidates, the best score among them, boxes after it,
    /// and the test crossings walked.
    pub history: Vec<[u64; 4]>,
}
