//! `qualitative/pairs`: the second gait of each pair, climbed from where
//! the first ends; its gather makes the strong and weak pairs.

use serde::{Deserialize, Serialize};

use model::base::rng::UnitRng;
use model::{Model, ModelParams, Terrain};
use skills::codes::Codes;
use skills::lift::{Base, Lifted, Pair, climb, nearest};
use stage::readout::Departure;
use stage::{Artifacts, StageKey, StageOutput, TypedStage};

use super::params::{Inputs, QualitativeParams, STRENGTHS};
use super::{notes, tables};

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct PairsContext {
    model: ModelParams,
    params: QualitativeParams,
    bases: Vec<Base>,
    firsts: Vec<Option<(usize, Lifted)>>,
}

#[derive(Debug)]
pub struct Pairs;

impl TypedStage for Pairs {
    type Context = PairsContext;
    type Output = Option<Lifted>;
    type Inputs = Inputs;
    const KEY: StageKey = StageKey {
        experiment: "qualitative",
        stage: "pairs",
    };
    fn prepare(m: &Inputs, a: &Artifacts) -> PairsContext {
        let q = a.qualitative.as_ref().expect("qualitative/lift runs first");
        PairsContext {
            model: m.model.crossing(),
            params: m.qualitative.clone(),
            bases: q.bases.clone(),
            firsts: q.firsts.clone(),
        }
    }
    fn units(c: &PairsContext) -> u64 {
        c.firsts.len() as u64
    }
    fn run_unit(c: &PairsContext, unit: u64, _: &mut UnitRng) -> Option<Lifted> {
        let (bi, first) = c.firsts[unit as usize].as_ref()?;
        let table = &c.bases[*bi].table;
        let model = Model::new(c.model);
        let flat = Terrain::flat();
        let mut pool = Vec::new();
        let n = c.bases.len();
        let mut from: Vec<(usize, &[Codes])> = vec![(n, &first.codes)];
        from.extend(
            c.bases
                .iter()
                .enumerate()
                .map(|(i, b)| (i, b.codes.as_slice())),
        );
        for (i, codes) in from {
            let cl = climb(&model, &flat, table, &first.end, (i, codes), &c.params.lift);
            pool.extend(cl.pool);
        }
        let target = [c.params.lift.strong_m, c.params.lift.weak_m][unit as usize];
        nearest(&pool, target).cloned()
    }
    fn gather(
        c: &PairsContext,
        seconds: Vec<Option<Lifted>>,
        a: &mut Artifacts,
        out: &mut StageOutput,
    ) {
        let mut t = tables::gaits_table();
        let mut pairs = Vec::new();
        for (k, second) in seconds.into_iter().enumerate() {
            let first = c.firsts[k].as_ref();
            tables::gait_rows(&mut t, k, &c.bases, first.map(|f| &f.1), second.as_ref());
            pairs.push(match (first, second) {
                (Some((bi, f)), Some(s)) => Some(pair(c, k, *bi, f, s, out)),
                _ => {
                    out.notes.push(notes::no_pair_note(k));
                    None
                }
            });
        }
        out.tables.push(t);
        out.tables.push(tables::code_table(&pairs));
        if let Some(note) = notes::code_note(&pairs) {
            out.notes.push(note);
        }
        a.qualitative.get_or_insert_with(Default::default).pairs = pairs;
    }
}

/// Pair `k` of its first gait `f` (climbed from base `bi`) and second `s`,
/// with its note and its departures.
fn pair(
    c: &PairsContext,
    k: usize,
    bi: usize,
    f: &Lifted,
    s: Lifted,
    out: &mut StageOutput,
) -> Pair {
    out.notes
        .push(notes::pair_note(&c.bases, &c.params, k, f, &s));
    for (leg, l) in [("first", f), ("second", &s)] {
        out.departures.push(Departure::new(
            "qualitative",
            format!("{}_pair.{leg}_peak_clearance_mm", STRENGTHS[k]),
            "gaitfarm's climb over modified gaits for foot height".into(),
            1000.0 * l.peak_m,
        ));
    }
    Pair {
        strength: STRENGTHS[k].into(),
        base: c.bases[bi].name.clone(),
        start: c.bases[bi].start,
        table: c.bases[bi].table,
        first: f.clone(),
        second: s,
    }
}
