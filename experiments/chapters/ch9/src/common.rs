//! The helpers the stages share: where the walks start and how they walk,
//! the obstacles they are tested on, chapter 8's exemplars and how the
//! tables and figures name kinds and VEFs.

use model::{Command, Model, Obstacle, ObstacleKind, Terrain, Walker};
use skills::exemplars::Exemplar;
use skills::gaits::execute;
use skills::obstacle_walk::{Course, VirtualEvaluationArtifacts, WalkSetup};
use skills::search::weights_for;
use skills::step_feedback::StepFeedback;
use skills::vef::Vef;
use stage::Artifacts;

use crate::params::{Inputs, VirtualEvaluationParams};

pub(crate) fn course(kind: &str, o: Obstacle, margin: f64, name: String) -> Course {
    Course {
        name,
        kind: kind.into(),
        goal_x: o.beyond_x() + margin,
        terrain: Terrain { obstacles: vec![o] },
    }
}

/// The front foot of `start`, world x.
pub(crate) fn front(model: &Model, start: &Walker) -> f64 {
    start.foot[0].max(start.free_foot(model)[0])
}

pub(crate) fn obstacle(kind: ObstacleKind, x: f64, height: f64, width: f64) -> Obstacle {
    Obstacle {
        kind,
        x,
        height,
        width,
    }
}

/// A test or trial obstacle of `kind` `gap` ahead of the front foot.
pub(crate) fn placed(
    p: &VirtualEvaluationParams,
    model: &Model,
    start: &Walker,
    kind: &str,
    gap: f64,
) -> Course {
    let x = front(model, start) + gap;
    let mm = gap * 1000.0;
    let (o, name) = match kind {
        "fence" => (
            obstacle(ObstacleKind::Wall, x, p.fence_height_m, 0.0),
            format!("fence {} mm at {mm:.1} mm", p.fence_height_m * 1000.0),
        ),
        "step-up" => (
            obstacle(ObstacleKind::Step, x, p.step_height_m, 1.0),
            format!("step up {} mm at {mm:.1} mm", p.step_height_m * 1000.0),
        ),
        "step-down" => (
            obstacle(ObstacleKind::Step, x, -p.step_height_m, 1.0),
            format!("step down {} mm at {mm:.1} mm", p.step_height_m * 1000.0),
        ),
        "trench" => (
            obstacle(ObstacleKind::Ditch, x, 0.0, p.trench_width_m),
            format!("trench {} mm at {mm:.1} mm", p.trench_width_m * 1000.0),
        ),
        _ => unreachable!("obstacle kinds are listed here"),
    };
    course(kind, o, p.goal_margin_m, name)
}

/// Chapter 8's exemplars.
pub(crate) fn chapter8_exemplars(a: &Artifacts) -> Vec<Exemplar> {
    a.qualitative
        .as_ref()
        .and_then(|q| q.exemplars.as_ref())
        .map(|l| l.exemplars.clone())
        .unwrap_or_default()
}

/// Where this experiment's walks start (chapter 8's strong pair's start),
/// and the gait they walk under gaitfarm's controller where it holds it
/// (that pair's first gait), or why there is none.
pub(crate) fn walks_start(
    m: &Inputs,
    a: &Artifacts,
) -> (Option<Walker>, Result<StepFeedback, String>) {
    let q = a.qualitative.as_ref();
    let pair = q.and_then(|q| q.pairs.iter().flatten().next());
    let start = pair
        .map(|p| Walker::at_origin(p.start))
        .or_else(|| chapter8_exemplars(a).first().map(|e| e.start));
    let gait = match pair {
        Some(p) => skills::step_feedback::design(
            &Model::new(m.model.crossing()),
            &p.first_gait(),
            &m.gaitfarm_control,
            Some(p.table.range()),
        )
        .map(|d| d.feedback),
        None => Err("chapter 8 made no strong pair".into()),
    };
    (start, gait)
}

/// Whether `ex`'s recorded torques execute on `terrain` from its start.
pub(crate) fn replays(model: &Model, terrain: &Terrain, ex: &Exemplar) -> bool {
    let mut w = ex.start;
    for step in &ex.steps {
        let commands: Vec<Command> = step.commands.iter().map(|&u| Command { u }).collect();
        match execute(model, terrain, &w, &commands) {
            Ok(end) => w = end,
            Err(_) => return false,
        }
    }
    w.exchange(model).posture_failure(model, terrain).is_none()
}

/// The obstacle kind of an exemplar, as the tables name it.
pub(crate) fn kind_of(ex: &Exemplar) -> String {
    match ex.terrain.obstacles.first() {
        Some(o) => match o.kind {
            ObstacleKind::Wall => "fence".into(),
            ObstacleKind::Ditch => "trench".into(),
            ObstacleKind::Step if o.height >= 0.0 => "step-up".into(),
            ObstacleKind::Step => "step-down".into(),
            ObstacleKind::Slope => "slope".into(),
        },
        None => "none".into(),
    }
}

/// How this experiment's units walk: the crossing model, the normal
/// search with the run's survival weights, θ and the walker's settings.
pub(crate) fn walk_setup(
    m: &Inputs,
    a: &Artifacts,
    v: Option<&VirtualEvaluationArtifacts>,
) -> WalkSetup {
    let search = m.searches[&m.virtual_evaluation.search].clone();
    WalkSetup {
        model: m.model.crossing(),
        weights: weights_for(&search.weights, survival(a)),
        search,
        theta: m.virtual_evaluation.threshold,
        params: m.virtual_evaluation.walk,
        start: v.map(|v| v.start),
        gait: v.and_then(|v| v.gait.clone()),
    }
}

/// The run's survival weights of the inner state (ones without chapter 5).
pub(crate) fn survival(a: &Artifacts) -> [f64; 7] {
    a.weights.as_ref().map_or([1.0; 7], |w| w.inner7())
}

/// The label of a slice chosen under `vef` in the figures' legends.
pub(crate) fn legend(v: Option<&Vef>) -> String {
    match v {
        None => "normal (00000)".into(),
        Some(v) if v.is_normal() => "normal (00000)".into(),
        Some(v) => v.to_string(),
    }
}
