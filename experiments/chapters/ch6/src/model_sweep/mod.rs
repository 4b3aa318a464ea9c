//! The sweep over readings of what the thesis leaves unprinted: each
//! reading (a model and a search) walks from every start cell. Its default
//! is the ablation of the model of record: each option and each departure
//! switched in turn, and three readings of gaitfarm's evaluation.
//!
//! Its files: this one holds the parameters ([`ModelSweepParams`],
//! [`Reading`]), what the experiment reads of the manifest ([`Inputs`]),
//! the stage [`Walks`] and [`EXPERIMENT`]; `readings` is the default
//! readings, the ablation; `tables` and `notes` are what the gather writes.

mod notes;
mod readings;
mod tables;

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use model::base::rng::UnitRng;
use model::{BipedState, Model, ModelParams, Terrain, Walker};
use skills::search::weights_for;
use skills::search::{Algorithm, SearchParams, Searcher, walk};
use skills::walks::record;
use stage::{Artifacts, Experiment, StageKey, StageOutput, TypedStage, erase};

use readings::ablation;

/// What `model-sweep` reads of the manifest (the catalogue builds it).
#[derive(Debug, Clone, PartialEq)]
pub struct Inputs {
    pub model: model::ModelParams,
    pub searches: std::collections::BTreeMap<String, skills::search::SearchParams>,
    pub model_sweep: ModelSweepParams,
}

/// One reading: a model and a search.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub struct Reading {
    pub name: String,
    /// The model (defaults: the model of record's defaults).
    #[serde(default)]
    pub model: ModelParams,
    /// A search named in `[searches]`.
    pub search: String,
}

model::params! {
    pub struct ModelSweepParams {
        /// Steps each walk is given (the thesis's success criterion: 20).
        steps: u64 = 20, count(1, 100_000);
        /// Every `cell-stride`-th start cell walks (1: all 392).
        cell_stride: u64 = 1, count(1, 100_000);
        /// The readings; empty: the ablation of the manifest's model and its
        /// `gaitfarm` search.
        readings: Vec<Reading> = Vec::new();
    }
    check(p, c, searches: &BTreeMap<String, SearchParams>) {
        c.custom(
            "readings",
            p.readings.len() <= 100_000,
            "at most 100,000 readings",
        );
        for (i, r) in p.readings.iter().enumerate() {
            c.section(&format!("model-sweep.readings[{i}]"), |c| {
                c.custom(
                    "search",
                    searches.contains_key(&r.search),
                    &format!("no search `{}` in [searches]", r.search),
                );
                c.section(&format!("model-sweep.readings[{i}].model"), |c| {
                    r.model.check(c)
                });
            });
        }
    }
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Context {
    steps: u64,
    readings: Vec<(String, ModelParams, SearchParams)>,
    survival: [f64; 7],
    starts: Vec<(u64, [f64; 5])>,
    cells: u64,
}

/// One (reading, cell) walk.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepWalk {
    pub reading: u32,
    pub cell: u64,
    pub steps: u64,
    pub failure: String,
    pub forward_m: f64,
    pub slices: u64,
}

#[derive(Debug)]
pub struct Walks;

impl TypedStage for Walks {
    type Inputs = Inputs;
    type Context = Context;
    type Output = SweepWalk;
    const KEY: StageKey = StageKey {
        experiment: "model-sweep",
        stage: "walks",
    };

    fn prepare(m: &Inputs, a: &Artifacts) -> Context {
        let p = &m.model_sweep;
        let readings = if p.readings.is_empty() {
            ablation(m)
        } else {
            p.readings
                .iter()
                .map(|r| (r.name.clone(), r.model, m.searches[&r.search].clone()))
                .collect()
        };
        let starts = a
            .start_positions
            .as_ref()
            .expect("start-positions runs before model-sweep");
        Context {
            steps: p.steps,
            readings,
            survival: a
                .weights
                .as_ref()
                .expect("survival-time runs before model-sweep")
                .inner7(),
            starts: starts.feasible().step_by(p.cell_stride as usize).collect(),
            cells: starts.cells.iter().step_by(p.cell_stride as usize).count() as u64,
        }
    }
    fn units(c: &Context) -> u64 {
        (c.readings.len() * c.starts.len()) as u64
    }
    fn run_unit(c: &Context, unit: u64, _: &mut UnitRng) -> SweepWalk {
        let (r, s) = (
            (unit as usize) / c.starts.len(),
            (unit as usize) % c.starts.len(),
        );
        let (_, model_params, search) = &c.readings[r];
        let (cell, q) = c.starts[s];
        let model = Model::new(*model_params);
        let terrain = Terrain::flat();
        let start = Walker::at_origin(BipedState::at_rest(q));
        let searcher = Searcher::new(
            &model,
            &terrain,
            search,
            weights_for(&search.weights, c.survival),
            &start,
        );
        let w = walk(&searcher, start, c.steps);
        let rec = record(&model, start, 0, cell, &w);
        SweepWalk {
            reading: r as u32,
            cell,
            steps: rec.steps,
            failure: rec.failure.map_or("none".into(), |f| f.name()),
            forward_m: rec.forward(rec.steps as usize),
            slices: rec.slices.iter().map(|&s| u64::from(s)).sum(),
        }
    }
    fn gather(c: &Context, walks: Vec<SweepWalk>, _: &mut Artifacts, out: &mut StageOutput) {
        let per = tables::walks_table(c, &walks);
        let ablation = tables::ablation_table(c, &walks);
        out.notes
            .push(notes::walked(c.steps, c.starts.len(), c.cells));
        out.notes
            .extend(notes::thesis(&thesis_walks(c, &walks), c.cells, c.steps));
        out.tables.push(ablation);
        out.tables.push(per);
    }
}

/// The thesis's own search under every reading tried (6.2.4: 35% plain,
/// 58% with backtracking): each such reading and how many of its walks
/// completed the steps.
fn thesis_walks<'a>(c: &'a Context, walks: &[SweepWalk]) -> Vec<(&'a str, usize)> {
    c.readings
        .iter()
        .enumerate()
        .filter(|(_, (name, _, s))| {
            name.starts_with("thesis search") && s.algorithm == Algorithm::Greedy
        })
        .map(|(i, (name, ..))| {
            let ok = walks
                .iter()
                .filter(|w| w.reading as usize == i && w.steps >= c.steps)
                .count();
            (name.as_str(), ok)
        })
        .collect()
}

pub const EXPERIMENT: Experiment = Experiment {
    name: "model-sweep",
    section: "6.2 (the unprinted details)",
    requires: &["start-positions", "survival-time"],
    stages: &[erase::<Walks>()],
    method: "Units are (reading, start cell) pairs, so a sweep of many readings is an ordinary run. By \
             default the readings are the ablation of the model of record: the model of record with \
             gaitfarm's search, then each model option and each of the search's departures from the \
             thesis switched back in turn, three readings of gaitfarm's evaluation (θ and η \
             unweighted, since no motor moves them and every state of a beam layer has the same; \
             the foot-placement term's k = 1, where its terms are the next support leg's capture \
             point; both), either foot first (when the walk from the exchange fails, the walk on \
             the start's own support leg, kept if it went further) alone and with both readings of \
             the evaluation (gaitfarm-capture's changes but its goal), and the thesis's own search; \
             then the thesis's own search \
             (plain and with backtracking) under each model option and under readings of its \
             evaluation (6.2.4 prints neither the units of the heights nor what ends a step): unit \
             weights instead of the survival-time weights, the free foot's and the hip's heights in m \
             or mm instead of leg lengths (`height-unit-m`), a step ended by a local minimum only from \
             0.2 s on (the thesis's step duration; `min-slices`), and gaitfarm's centred torques. All \
             readings start from the start positions of the model of record.",
};

#[cfg(test)]
mod tests {
    use super::*;
    use skills::search::{FirstSupport, WeightSource};

    fn inputs(weights: WeightSource) -> Inputs {
        let mut searches = skills::search::default_searches();
        searches
            .get_mut("gaitfarm")
            .expect("a default search")
            .weights = weights;
        Inputs {
            model: ModelParams::default(),
            searches,
            model_sweep: ModelSweepParams::default(),
        }
    }

    /// The capture-point readings change what their names say, and only
    /// that; under survival-time weights the θ and η readings are left out.
    #[test]
    fn the_readings_of_gaitfarms_evaluation_change_what_they_name() {
        let rows = ablation(&inputs(WeightSource::Unit));
        let of = |name: &str| {
            rows.iter()
                .find(|(n, ..)| n == &format!("search: {name}"))
                .map(|(_, _, s)| s.clone())
                .expect(name)
        };
        let base = SearchParams::gaitfarm();
        let unweighted = WeightSource::Fixed([0.0, 1.0, 1.0, 0.0, 1.0, 1.0, 1.0]);
        assert_eq!(
            of("θ and η unweighted"),
            SearchParams {
                weights: unweighted.clone(),
                ..base.clone()
            }
        );
        assert_eq!(
            of("foot-placement k = 1"),
            SearchParams {
                foot_placement: 1.0,
                ..base.clone()
            }
        );
        assert_eq!(
            of("θ and η unweighted, k = 1 (the capture-point evaluation)"),
            SearchParams {
                weights: unweighted.clone(),
                foot_placement: 1.0,
                ..base.clone()
            }
        );
        assert_eq!(
            of("either foot first"),
            SearchParams {
                first_support: FirstSupport::EitherFoot,
                ..base.clone()
            }
        );
        assert_eq!(
            of("the capture-point evaluation, either foot first"),
            SearchParams {
                weights: unweighted,
                foot_placement: 1.0,
                first_support: FirstSupport::EitherFoot,
                ..base
            }
        );
        let survival = ablation(&inputs(WeightSource::Survival));
        assert!(survival.iter().all(|(n, ..)| !n.contains("unweighted")));
        assert!(
            survival
                .iter()
                .all(|(n, ..)| n != "search: the capture-point evaluation, either foot first")
        );
        assert!(
            survival
                .iter()
                .any(|(n, ..)| n == "search: foot-placement k = 1")
        );
    }
}
