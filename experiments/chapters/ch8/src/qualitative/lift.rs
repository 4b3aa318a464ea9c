//! `qualitative/lift`: the climb over modified gaits for foot height, one
//! unit per forward base step; its gather picks the first gait of each
//! pair (the one nearest each target).

use serde::{Deserialize, Serialize};

use model::base::rng::UnitRng;
use model::{Model, ModelParams, Terrain, Walker};
use skills::codes::CodeTable;
use skills::gaits::Direction;
use skills::lift::{Base, Climb, Lifted, QualitativeArtifacts, climb, nearest};
use stage::{Artifacts, StageKey, StageOutput, TypedStage};

use super::params::{Inputs, QualitativeParams};
use super::{figures, notes, tables};

/// The forward base steps: the named forward gaits (and, with
/// `candidate-bases`, gait discovery's candidates) whose recorded commands
/// are codes, each code sequence and start once.
fn bases_of(m: &Inputs, a: &Artifacts) -> Vec<Base> {
    let mut gaits: Vec<&skills::gaits::Gait> = Vec::new();
    if let Some(lib) = &a.gaits {
        gaits.extend(lib.gaits.iter());
    }
    if m.qualitative.candidate_bases
        && let Some(c) = &a.gait_candidates
    {
        gaits.extend(c.iter());
    }
    let mut out: Vec<Base> = Vec::new();
    for g in gaits {
        if g.direction != Direction::Forward {
            continue;
        }
        let neutral = m.searches.get(&g.search).and_then(|s| s.neutral_nm);
        let table = CodeTable::new(&m.model, neutral);
        let Some(codes) = table.codes(&g.recorded) else {
            continue;
        };
        if out.iter().any(|b| b.codes == codes && b.start == g.start) {
            continue;
        }
        out.push(Base {
            name: g.name.clone(),
            start: g.start,
            codes,
            table,
        });
    }
    out
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct LiftContext {
    model: ModelParams,
    params: QualitativeParams,
    bases: Vec<Base>,
    example_table: CodeTable,
}

#[derive(Debug)]
pub struct Lift;

impl TypedStage for Lift {
    type Context = LiftContext;
    type Output = Climb;
    type Inputs = Inputs;
    const KEY: StageKey = StageKey {
        experiment: "qualitative",
        stage: "lift",
    };
    fn prepare(m: &Inputs, a: &Artifacts) -> LiftContext {
        let neutral = m
            .searches
            .get(&m.qualitative.transfer_search)
            .and_then(|s| s.neutral_nm);
        LiftContext {
            model: m.model.crossing(),
            params: m.qualitative.clone(),
            bases: bases_of(m, a),
            example_table: CodeTable::new(&m.model, neutral),
        }
    }
    fn units(c: &LiftContext) -> u64 {
        c.bases.len() as u64
    }
    fn run_unit(c: &LiftContext, unit: u64, _: &mut UnitRng) -> Climb {
        let b = &c.bases[unit as usize];
        let model = Model::new(c.model);
        climb(
            &model,
            &Terrain::flat(),
            &b.table,
            &Walker::at_origin(b.start),
            (unit as usize, &b.codes),
            &c.params.lift,
        )
    }
    fn gather(c: &LiftContext, climbs: Vec<Climb>, a: &mut Artifacts, out: &mut StageOutput) {
        out.tables.push(tables::lift_table(&c.bases, &climbs));
        let pool: Vec<Lifted> = climbs
            .iter()
            .flat_map(|cl| cl.pool.iter().cloned())
            .collect();
        let targets = [c.params.lift.strong_m, c.params.lift.weak_m];
        let firsts: Vec<Option<(usize, Lifted)>> = targets
            .iter()
            .map(|&t| nearest(&pool, t).map(|l| (l.base, l.clone())))
            .collect();
        out.notes.push(notes::lift_note(
            &c.bases,
            &climbs,
            &pool,
            c.params.lift.max_depth,
        ));
        out.figures.extend(figures::example_figures(
            c.model,
            c.params.example_start_deg,
            &c.example_table,
        ));
        a.qualitative = Some(QualitativeArtifacts {
            firsts,
            bases: c.bases.clone(),
            pairs: Vec::new(),
            exemplars: None,
        });
    }
}
