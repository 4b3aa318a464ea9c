//! 10.2's stage: rough terrain, each surface one unit with its own RNG,
//! walked like a random course.

use serde::{Deserialize, Serialize};

use crate::common::{CoursesContext, context, course_start};
use crate::params::{Inputs, RoughTerrainParams};
use model::base::rng::UnitRng;
use model::{Model, Terrain};
use skills::obstacle_walk::CourseWalk;
use stage::thesis::metric;
use stage::{Artifacts, Experiment, StageKey, StageOutput, Table, TypedStage, Value, erase};

const ROUGH: &str = "rough-terrain";

/// The rough surfaces' context: the courses' walker and the surfaces.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RoughContext {
    pub courses: CoursesContext,
    pub rough: RoughTerrainParams,
}

#[derive(Debug)]
pub struct Rough;

impl TypedStage for Rough {
    type Inputs = Inputs;
    type Context = RoughContext;
    type Output = CourseWalk;
    const KEY: StageKey = StageKey {
        experiment: ROUGH,
        stage: "surfaces",
    };

    fn prepare(m: &Inputs, a: &Artifacts) -> RoughContext {
        RoughContext {
            courses: context(&m.model, &m.searches, &m.random_courses, a),
            rough: m.rough_terrain.clone(),
        }
    }

    fn units(c: &RoughContext) -> u64 {
        c.courses.units(c.rough.surfaces)
    }

    fn run_unit(c: &RoughContext, _unit: u64, rng: &mut UnitRng) -> CourseWalk {
        let (walk, p) = (&c.courses.walk, &c.courses.params);
        let model = Model::new(walk.model);
        let start = walk.start.expect("units exist only with a start");
        let x0 = course_start(&model, &start, p);
        let r = &c.rough;
        let terrain = Terrain::rough(rng, x0, r.length_m, r.segment_m, r.max_gradient);
        walk.walk(&model, &terrain, &c.courses.boxes, x0 + r.length_m)
    }

    fn gather(
        _c: &RoughContext,
        outputs: Vec<CourseWalk>,
        _a: &mut Artifacts,
        out: &mut StageOutput,
    ) {
        let mut table = Table::new(
            "rough-terrain",
            &[
                "surface",
                "outcome",
                "crossed",
                "backtracks",
                "steps",
                "vef_slices",
                "gait_steps",
            ],
        );
        for (i, w) in outputs.iter().enumerate() {
            table.push(vec![
                Value::Int(i as i64),
                Value::Text(w.end.name().into()),
                Value::Int(i64::from(w.crossed())),
                Value::Int(w.backtracks as i64),
                Value::Int(w.steps as i64),
                Value::Int(w.vef_slices as i64),
                Value::Int(w.gait_steps as i64),
            ]);
        }
        let n = outputs.len();
        let fails = outputs.iter().filter(|w| !w.crossed()).count();
        if n > 0 {
            out.metrics
                .push(metric(ROUGH, "failure_rate", fails as f64 / n as f64).with_count(fails, n));
        }
        out.tables.push(table);
    }
}

pub const ROUGH_EXPERIMENT: Experiment = Experiment {
    name: ROUGH,
    section: "10.2",
    requires: &["virtual-evaluation"],
    stages: &[erase::<Rough>()],
    method: "Rough terrain (10.2): `surfaces` surfaces of concatenated slopes (`segment-m` long, \
             gradients drawn uniformly from ±`max-gradient`), each one unit with its own RNG, walked \
             like a random course (same walker, boxes and backtracks) for `length-m`.",
};
