//! 9.1's teacher (`virtual-evaluation/teach`): exemplars of the obstacle
//! kinds chapter 8 crossed none of.
//!
//! Section 9.1 lets an exemplar come from "the help of a teacher or human
//! operator". gaitfarm's teacher (a departure) is the normal search with the
//! obstacle's profile in its goal ([`SearchParams::profile_lead_m`]): the
//! free foot's height is measured above the highest ground just ahead of
//! it, and the hip roll's goal lifts the foot to that ground. Each unit
//! walks one obstacle at a position drawn from its generator, with the
//! walker of chapter 9 (no boxes); a crossing that replays as recorded is an
//! exemplar. The learner sees only the exemplars, never the teacher's goal.

use serde::{Deserialize, Serialize};

use model::base::rng::UnitRng;
use model::{Model, Walker};
use skills::exemplars::{Exemplar, ExemplarLibrary, ExemplarStep};
use skills::obstacle_walk::{Course, CourseWalk, WalkSetup};
use skills::search::SearchParams;
use stage::{Artifacts, Document, StageKey, StageOutput, Table, TypedStage, Value};

use crate::common::{chapter8_exemplars, kind_of, placed, replays, walk_setup, walks_start};
use crate::params::{Inputs, VirtualEvaluationParams};

pub use crate::params::TeacherParams;

/// The teacher's exemplars' file in a run directory.
pub const TEACHER_EXEMPLARS_FILE: &str = "teacher-exemplars.toml";

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TeachContext {
    /// The walker of chapter 9, its search with the obstacle's profile in
    /// its goal.
    pub walk: WalkSetup,
    pub params: VirtualEvaluationParams,
    /// The kinds taught, one entry per unit.
    pub units: Vec<String>,
    /// The kinds asked for that chapter 8 crossed none of, and those it
    /// crossed some of.
    pub needed: Vec<String>,
    pub not_needed: Vec<String>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TeachOutput {
    pub course: Course,
    pub gap_m: f64,
    pub walk: CourseWalk,
    /// The crossing as an exemplar, when it crossed and replays.
    pub exemplar: Option<Exemplar>,
}

/// The teacher's search: the normal search with the obstacle's profile in
/// its goal.
pub fn teacher_search(normal: &SearchParams, p: &TeacherParams) -> SearchParams {
    SearchParams {
        profile_lead_m: Some(p.profile_lead_m),
        ..normal.clone()
    }
}

/// A crossing walked from `start` as an exemplar: its steps' torques, and
/// the states they pass through, executed again from the start. `unit`
/// keeps two draws of the same rounded gap apart in its name.
fn exemplar_of(
    model: &Model,
    course: &Course,
    unit: u64,
    start: Walker,
    walk: &CourseWalk,
) -> Exemplar {
    let o = course.terrain.obstacles[0];
    let mut w = start;
    let steps = walk
        .commands
        .iter()
        .map(|commands| {
            w = w.exchange(model);
            let mut states = vec![w];
            for &u in commands {
                w = Walker {
                    state: model.step(&w.state, u),
                    ..w
                };
                states.push(w);
            }
            ExemplarStep {
                gait: "teacher".into(),
                origin: 0,
                modifications: Vec::new(),
                commands: commands.iter().map(|u| u.u).collect(),
                states,
            }
        })
        .collect();
    Exemplar {
        name: format!("teacher/{}-{}", course.name.replace(' ', "-"), unit + 1),
        case: "teacher".into(),
        obstacle: course
            .name
            .split(" at ")
            .next()
            .unwrap_or(&course.name)
            .into(),
        terrain: course.terrain.clone(),
        beyond_x_m: o.beyond_x(),
        start,
        steps,
    }
}

#[derive(Debug)]
pub struct Teach;

impl TypedStage for Teach {
    type Inputs = Inputs;
    type Context = TeachContext;
    type Output = TeachOutput;
    const KEY: StageKey = StageKey {
        experiment: "virtual-evaluation",
        stage: "teach",
    };

    fn prepare(m: &Inputs, a: &Artifacts) -> TeachContext {
        let p = &m.virtual_evaluation;
        let taught: Vec<String> = chapter8_exemplars(a).iter().map(kind_of).collect();
        let (needed, not_needed): (Vec<String>, Vec<String>) = p
            .teacher
            .kinds
            .iter()
            .cloned()
            .partition(|k| !taught.contains(k));
        let (start, gait) = walks_start(m, a);
        let mut walk = walk_setup(m, a, None);
        walk.search = teacher_search(&walk.search, &p.teacher);
        walk.start = start;
        walk.gait = gait.ok();
        let units = if start.is_some() {
            needed
                .iter()
                .flat_map(|k| (0..p.teacher.exemplars).map(move |_| k.clone()))
                .collect()
        } else {
            Vec::new()
        };
        TeachContext {
            walk,
            params: p.clone(),
            units,
            needed,
            not_needed,
        }
    }

    fn units(c: &TeachContext) -> u64 {
        c.units.len() as u64
    }

    fn run_unit(c: &TeachContext, unit: u64, rng: &mut UnitRng) -> TeachOutput {
        use rand::Rng;
        let model = Model::new(c.walk.model);
        let start = c.walk.start.expect("units exist only with a start");
        let [lo, hi] = c.params.teacher.gap_m;
        let gap = rng.random_range(lo..=hi);
        let course = placed(&c.params, &model, &start, &c.units[unit as usize], gap);
        let walk = c.walk.walk(&model, &course.terrain, &[], course.goal_x);
        let exemplar = walk
            .crossed()
            .then(|| exemplar_of(&model, &course, unit, start, &walk))
            .filter(|ex| replays(&model, &ex.terrain, ex));
        TeachOutput {
            course,
            gap_m: gap,
            walk,
            exemplar,
        }
    }

    fn gather(
        c: &TeachContext,
        outputs: Vec<TeachOutput>,
        a: &mut Artifacts,
        out: &mut StageOutput,
    ) {
        let table = teacher_table(&outputs);
        let exemplars: Vec<Exemplar> = outputs.into_iter().filter_map(|o| o.exemplar).collect();
        out.notes.push(teacher_note(c, exemplars.len()));
        out.tables.push(table);
        if !c.units.is_empty() {
            out.documents.push(exemplars_document(c, &exemplars));
        }
        a.teacher = Some(exemplars);
    }
}

/// The teacher's walks: where, how they ended and which are exemplars.
fn teacher_table(outputs: &[TeachOutput]) -> Table {
    let mut table = Table::new(
        "virtual-evaluation-teacher",
        &[
            "course",
            "kind",
            "gap_mm",
            "end",
            "backtracks",
            "steps",
            "exemplar",
        ],
    );
    for o in outputs {
        table.push(vec![
            Value::Text(o.course.name.clone()),
            Value::Text(o.course.kind.clone()),
            Value::Float(o.gap_m * 1000.0),
            Value::Text(o.walk.end.name().into()),
            Value::Int(o.walk.backtracks as i64),
            Value::Int(o.walk.steps as i64),
            Value::Text(o.exemplar.is_some().to_string()),
        ]);
    }
    table
}

/// The note of the teacher: off, not needed, taught nothing, or what it
/// taught.
fn teacher_note(c: &TeachContext, exemplars: usize) -> String {
    let kinds = c.params.teacher.kinds.join(", ");
    if c.params.teacher.kinds.is_empty() {
        "The teacher of 9.1 (gaitfarm's) is off (`teacher.kinds = []`).".into()
    } else if c.needed.is_empty() {
        format!(
            "The teacher of 9.1 (gaitfarm's) was not needed: chapter 8 crossed some of every \
             kind asked for ({kinds})."
        )
    } else if c.units.is_empty() {
        format!(
            "The teacher of 9.1 (gaitfarm's) taught nothing: chapter 8 crossed none of {} but \
             made no strong pair for the walks to start from, or `teacher.exemplars` is 0.",
            c.needed.join(", ")
        )
    } else {
        format!(
            "The teacher of 9.1 (gaitfarm's: the normal search with the obstacle's profile \
             `teacher.profile-lead-m` = {} mm ahead of the free foot in its goal) walked {} \
             obstacles of the kinds chapter 8 crossed none of; {} crossings replay as recorded \
             and join chapter 8's as exemplars (`{TEACHER_EXEMPLARS_FILE}`).{}",
            c.params.teacher.profile_lead_m * 1000.0,
            c.units.len(),
            exemplars,
            if c.not_needed.is_empty() {
                String::new()
            } else {
                format!(
                    " Chapter 8 crossed some of {}, which the teacher did not teach.",
                    c.not_needed.join(", ")
                )
            }
        )
    }
}

/// The teacher's exemplars' file.
fn exemplars_document(c: &TeachContext, exemplars: &[Exemplar]) -> Document {
    Document {
        name: TEACHER_EXEMPLARS_FILE.into(),
        text: ExemplarLibrary::new(c.walk.model.dt_s, exemplars.to_vec()).to_toml_headed(
            "# gaitfarm's teacher's exemplars (thesis 9.1, a departure): the crossings of the\n\
             # kinds chapter 8 crossed none of, walked by the normal search with the obstacle's\n\
             # profile in its goal. Each step's `gait` is \"teacher\" (planned by the search, no\n\
             # codes); its torques u1, u2, u3 in N m per 0.04 s slice and the walkers it passed\n\
             # through (angles in rad, rates in rad/s, support foot in m). `gaitfarm exemplars\n\
             # show DIR` lists them after chapter 8's.\n",
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use model::ModelParams;
    use skills::gaits::testing::gait_from_walk;
    use skills::obstacle_walk::{NormalWalk, WalkParams};

    fn setup(search: SearchParams, start: Walker) -> WalkSetup {
        WalkSetup {
            model: ModelParams::default().crossing(),
            search,
            weights: [1.0; 7],
            theta: 0.03,
            params: WalkParams {
                normal: NormalWalk::Search,
                ..WalkParams::default()
            },
            start: Some(start),
            gait: None,
        }
    }

    /// The teacher crosses steps up that the normal search does not, and
    /// its crossings replay as the exemplars record them.
    #[test]
    fn the_teacher_crosses_steps_up_the_normal_search_cannot_and_its_exemplars_replay() {
        let model = Model::new(ModelParams::default().crossing());
        let start = gait_from_walk(189, 3).walker();
        let p = VirtualEvaluationParams::default();
        let normal = SearchParams::gaitfarm();
        let teacher = setup(teacher_search(&normal, &p.teacher), start);
        let plain = setup(normal, start);
        let (mut taught, mut plain_crossed) = (0, 0);
        for gap in [0.01, 0.025, 0.04] {
            let course = placed(&p, &model, &start, "step-up", gap);
            let walk = |s: &WalkSetup| s.walk(&model, &course.terrain, &[], course.goal_x);
            plain_crossed += u32::from(walk(&plain).crossed());
            let w = walk(&teacher);
            if w.crossed() {
                taught += 1;
                let ex = exemplar_of(&model, &course, 0, start, &w);
                assert!(replays(&model, &ex.terrain, &ex), "{}", course.name);
                assert_eq!(ex.steps.len() as u64, w.steps);
                let last = ex.steps.last().unwrap().states.last().unwrap();
                assert!(last.foot[0].min(last.free_foot(&model)[0]) > course.goal_x);
            }
        }
        assert_eq!(plain_crossed, 0);
        assert!(taught >= 2, "the teacher crossed {taught} of 3");
    }
}
