//! 10.2's stage: rough terrain, each surface one unit with its own RNG,
//! walked like a random course.

use serde::{Deserialize, Serialize};

use crate::common::{CoursesContext, context, course_start};
use crate::params::{Inputs, RoughTerrainParams};
use model::base::rng::UnitRng;
use model::{Model, Terrain};
use skills::obstacle_walk::CourseWalk;
use stage::readout::{Count, Departure};
use stage::thesis::metric;
use stage::{Artifacts, Experiment, StageKey, StageOutput, Table, TypedStage, Value, erase};

const ROUGH: &str = "rough-terrain";

/// The rough surfaces' context: the courses' walker and the surfaces.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RoughContext {
    pub courses: CoursesContext,
    pub rough: RoughTerrainParams,
}

/// One rough surface walked by both walkers.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RoughWalks {
    /// The thesis's walker (chapter 9's boxes).
    pub thesis: CourseWalk,
    /// gaitfarm's terrain walker.
    pub ahead: CourseWalk,
}

#[derive(Debug)]
pub struct Rough;

impl TypedStage for Rough {
    type Inputs = Inputs;
    type Context = RoughContext;
    type Output = RoughWalks;
    const KEY: StageKey = StageKey {
        experiment: ROUGH,
        stage: "surfaces",
    };

    fn prepare(m: &Inputs, a: &Artifacts) -> RoughContext {
        RoughContext {
            courses: context(
                &m.model,
                &m.searches,
                &m.random_courses,
                &m.terrain_walker,
                a,
            ),
            rough: m.rough_terrain.clone(),
        }
    }

    fn units(c: &RoughContext) -> u64 {
        c.courses.units(c.rough.surfaces)
    }

    fn run_unit(c: &RoughContext, _unit: u64, rng: &mut UnitRng) -> RoughWalks {
        let (walk, p) = (&c.courses.walk, &c.courses.params);
        let model = Model::new(walk.model);
        let start = walk.start.expect("units exist only with a start");
        let x0 = course_start(&model, &start, p, p.spacing_m);
        let r = &c.rough;
        let terrain = Terrain::rough(
            rng,
            x0,
            r.length_m,
            (r.min_segment_m, r.segment_m),
            r.max_gradient,
        );
        let goal = x0 + r.length_m;
        RoughWalks {
            thesis: walk.walk(&model, &terrain, &c.courses.boxes, goal),
            ahead: c
                .courses
                .ahead
                .walk_ahead(&model, &terrain, &c.courses.terrain_walker, goal),
        }
    }

    fn gather(
        c: &RoughContext,
        outputs: Vec<RoughWalks>,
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
                "walker",
            ],
        );
        let rows = outputs
            .iter()
            .enumerate()
            .flat_map(|(i, o)| [(i, "thesis", &o.thesis), (i, "terrain-walker", &o.ahead)]);
        for (i, who, w) in rows {
            table.push(vec![
                Value::Int(i as i64),
                Value::Text(w.end.name().into()),
                Value::Int(i64::from(w.crossed())),
                Value::Int(w.backtracks as i64),
                Value::Int(w.steps as i64),
                Value::Int(w.vef_slices as i64),
                Value::Int(w.gait_steps as i64),
                Value::Text(who.into()),
            ]);
        }
        let n = outputs.len();
        let fails = outputs.iter().filter(|o| !o.thesis.crossed()).count();
        let ahead = outputs.iter().filter(|o| !o.ahead.crossed()).count();
        if n > 0 {
            out.metrics
                .push(metric(ROUGH, "failure_rate", fails as f64 / n as f64).with_count(fails, n));
            let t = &c.courses.terrain_walker;
            out.departures.push(Departure::rate(
                ROUGH,
                "terrain-walker.failure_rate".into(),
                format!(
                    "gaitfarm's terrain walker (search `{}`, sensing range {} mm)",
                    t.search,
                    (1000.0 * t.sensing_range_m).round()
                ),
                Count {
                    hits: ahead as u64,
                    of: n as u64,
                },
            ));
        }
        out.tables.push(table);
    }
}

pub const ROUGH_EXPERIMENT: Experiment = Experiment {
    name: ROUGH,
    section: "10.2",
    requires: &["virtual-evaluation"],
    stages: &[erase::<Rough>()],
    method: "Rough terrain (10.2): `surfaces` surfaces of concatenated slopes, each segment's \
             width drawn uniformly from `min-segment-m` to `segment-m` and its gradient from \
             ±`max-gradient` (10.2: width and steepness vary randomly), each surface one unit with \
             its own RNG, walked like a random course (same walker, boxes and backtracks) for \
             `length-m`, and by gaitfarm's terrain walker (`[terrain-walker]`, a departure) on the \
             same surface.",
};
