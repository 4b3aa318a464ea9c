//! The sweep over readings of what the thesis leaves unprinted: each
//! reading (a model and a search) walks from every start cell. Its default
//! is the ablation of the model of record: each option and each departure
//! switched in turn, and three readings of gaitfarm's evaluation.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use model::base::check::Checker;
use model::base::rng::UnitRng;
use model::{
    BipedState, Integrator, Model, ModelParams, PsiAtExchange, PsiReading, Terrain, Walker,
};
use skills::search::weights_for;
use skills::search::{
    Algorithm, FirstSupport, GoalKind, SearchParams, Searcher, WeightSource, walk,
};
use skills::walks::record;
use stage::{Artifacts, Experiment, StageKey, StageOutput, Table, TypedStage, erase};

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

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case", default)]
pub struct ModelSweepParams {
    /// Steps each walk is given (the thesis's success criterion: 20).
    pub steps: u64,
    /// Every `cell-stride`-th start cell walks (1: all 392).
    pub cell_stride: u64,
    /// The readings; empty: the ablation of the manifest's model and its
    /// `gaitfarm` search.
    pub readings: Vec<Reading>,
}

impl Default for ModelSweepParams {
    fn default() -> Self {
        ModelSweepParams {
            steps: 20,
            cell_stride: 1,
            readings: Vec::new(),
        }
    }
}

impl ModelSweepParams {
    pub fn check(&self, c: &mut Checker, searches: &BTreeMap<String, SearchParams>) {
        c.count("steps", self.steps, 1, 100_000);
        c.count("cell-stride", self.cell_stride, 1, 100_000);
        c.custom(
            "readings",
            self.readings.len() <= 100_000,
            "at most 100,000 readings",
        );
        for (i, r) in self.readings.iter().enumerate() {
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

/// A change to a search's settings.
type Change<'a> = dyn Fn(&mut SearchParams) + 'a;

/// The ablation: (name, model, search) with one change each.
fn ablation(m: &Inputs) -> Vec<(String, ModelParams, SearchParams)> {
    let base = m.model;
    let search = m
        .searches
        .get("gaitfarm")
        .cloned()
        .unwrap_or_else(SearchParams::gaitfarm);
    let mut out = vec![(
        "model of record, gaitfarm search".to_owned(),
        base,
        search.clone(),
    )];
    let model = |name: &str, f: &dyn Fn(&mut ModelParams)| {
        let mut p = base;
        f(&mut p);
        (format!("model: {name}"), p, search.clone())
    };
    out.push(model("exact zero-order-hold integrator", &|p| {
        p.integrator = Integrator::Exact
    }));
    out.push(model("ψ kept at the exchange", &|p| {
        p.psi_at_exchange = PsiAtExchange::Keep
    }));
    out.push(model("ψ equation as printed", &|p| {
        p.psi_reading = PsiReading::AsPrinted
    }));
    // The crossing limit of chapters 8-10 (2 mm in the model of record).
    out.push(model(
        &format!(
            "foot may sink {} mm (the crossing limit)",
            1000.0 * base.contact.crossing_max_sink_m
        ),
        &|p| p.contact.max_sink_m = p.contact.crossing_max_sink_m,
    ));
    out.push(model("foot may sink 5 mm", &|p| {
        p.contact.max_sink_m = 0.005
    }));
    out.push(model("exchange window 2 mm", &|p| {
        p.contact.exchange_window_m = 0.002
    }));
    out.push(model("fall limit 0.35 rad", &|p| p.failure.fall_rad = 0.35));
    let departure = |name: &str, f: &dyn Fn(&mut SearchParams)| {
        let mut s = search.clone();
        f(&mut s);
        (format!("search: {name}"), base, s)
    };
    out.push(departure("greedy instead of beam", &|s| {
        s.algorithm = Algorithm::Greedy
    }));
    out.push(departure("beam of 5", &|s| s.beam_width = 5));
    out.push(departure("start-posture goal", &|s| {
        s.goal = GoalKind::StartPosture
    }));
    out.push(departure("no foot-placement term", &|s| {
        s.foot_placement = 0.0
    }));
    out.push(departure(
        "printed torques (u1 0.1, u2 0.6 neutral)",
        &|s| s.neutral_nm = None,
    ));
    out.push(departure("survival-time weights", &|s| {
        s.weights = WeightSource::Survival
    }));
    out.push(departure("no continuation check", &|s| s.lookahead = 0));
    // No motor moves θ or η (4.1, 4.4): every state of a beam layer has
    // the same, so their terms rank only one step length against another.
    // With k = 1 the foot-placement terms are the next support leg's
    // divergent components, θ + θ'/ω and η + η'/ω (the capture point).
    // (Under the survival-time weights, which the run computes later, the
    // θ and η readings are left out.)
    let unweighted = match search.weights {
        WeightSource::Unit => Some([1.0; 7]),
        WeightSource::Fixed(w) => Some(w),
        WeightSource::Survival => None,
    }
    .map(|mut w| {
        w[0] = 0.0;
        w[3] = 0.0;
        WeightSource::Fixed(w)
    });
    if let Some(w) = &unweighted {
        out.push(departure("θ and η unweighted", &|s| {
            s.weights = w.clone()
        }));
    }
    out.push(departure("foot-placement k = 1", &|s| {
        s.foot_placement = 1.0
    }));
    if let Some(w) = &unweighted {
        out.push(departure(
            "θ and η unweighted, k = 1 (the capture-point evaluation)",
            &|s| {
                s.weights = w.clone();
                s.foot_placement = 1.0;
            },
        ));
    }
    // The walks that fail are not lost at a later step's choice of end
    // (taking back up to 100 steps per walk, `step-backtracks`, changes
    // one walk by one step); standing on the other foot first rescues
    // some of them.
    out.push(departure("either foot first", &|s| {
        s.first_support = FirstSupport::EitherFoot
    }));
    if let Some(w) = &unweighted {
        out.push(departure(
            "the capture-point evaluation, either foot first",
            &|s| {
                s.weights = w.clone();
                s.foot_placement = 1.0;
                s.first_support = FirstSupport::EitherFoot;
            },
        ));
    }
    out.push(("thesis search".into(), base, SearchParams::thesis(false)));
    out.push((
        "thesis search with backtracking".into(),
        base,
        SearchParams::thesis(true),
    ));
    // The thesis's own greedy search, plain and with backtracking, under
    // every model reading above and under readings of its evaluation.
    let models: Vec<(String, ModelParams)> = out
        .iter()
        .filter(|(name, ..)| name.starts_with("model: "))
        .map(|(name, p, _)| (name["model: ".len()..].to_owned(), *p))
        .collect();
    let evaluations: [(&str, &Change<'_>); 5] = [
        ("unit weights", &|s| s.weights = WeightSource::Unit),
        ("heights in m", &|s| s.height_unit_m = Some(1.0)),
        ("heights in mm", &|s| s.height_unit_m = Some(0.001)),
        (
            // 6.2.4's step lasts about 0.2 s: a local minimum ends a step
            // only from then on.
            "a step ends at a local minimum after 0.2 s",
            &|s| s.min_slices = (0.2 / base.dt_s).round().max(1.0) as u64,
        ),
        ("centred torques (gaitfarm's)", &|s| {
            s.neutral_nm = SearchParams::gaitfarm().neutral_nm
        }),
    ];
    for backtrack in [false, true] {
        let label = if backtrack {
            "thesis search with backtracking"
        } else {
            "thesis search"
        };
        for (name, p) in &models {
            out.push((
                format!("{label}, model: {name}"),
                *p,
                SearchParams::thesis(backtrack),
            ));
        }
        for (name, f) in &evaluations {
            let mut s = SearchParams::thesis(backtrack);
            f(&mut s);
            out.push((format!("{label}, evaluation: {name}"), base, s));
        }
    }
    out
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
        let mut per = Table::new(
            "model-sweep",
            &["reading", "cell", "steps", "failure", "forward_mm"],
        );
        for w in &walks {
            per.push(vec![
                c.readings[w.reading as usize].0.as_str().into(),
                w.cell.into(),
                w.steps.into(),
                w.failure.as_str().into(),
                (1000.0 * w.forward_m).into(),
            ]);
        }
        let mut ablation = Table::new(
            "model-sweep-ablation",
            &[
                "reading",
                "walked_all_steps",
                "share_of_cells",
                "mean_steps",
                "mean_step_s",
                "net_forward_per_step_mm",
            ],
        );
        for (i, (name, model, _)) in c.readings.iter().enumerate() {
            let mine: Vec<&SweepWalk> = walks.iter().filter(|w| w.reading as usize == i).collect();
            let ok: Vec<&&SweepWalk> = mine.iter().filter(|w| w.steps >= c.steps).collect();
            let steps: u64 = ok.iter().map(|w| w.steps).sum();
            let slices: u64 = ok.iter().map(|w| w.slices).sum();
            let fwd: f64 = ok.iter().map(|w| w.forward_m).sum();
            let per_step = |x: f64| {
                if steps == 0 {
                    f64::NAN
                } else {
                    x / steps as f64
                }
            };
            ablation.push(vec![
                name.as_str().into(),
                ok.len().into(),
                (ok.len() as f64 / c.cells as f64).into(),
                (mine.iter().map(|w| w.steps).sum::<u64>() as f64 / mine.len().max(1) as f64)
                    .into(),
                per_step(slices as f64 * model.dt_s).into(),
                (1000.0 * per_step(fwd)).into(),
            ]);
        }
        out.notes.push(format!(
            "Each reading walked {} steps from {} start cells; `walked_all_steps` counts the cells that \
             completed them (rates over all {} cells, infeasible ones counting as failures).",
            c.steps,
            c.starts.len(),
            c.cells
        ));
        // The thesis's own search under every reading tried (6.2.4: 35%
        // plain, 58% with backtracking).
        let thesis: Vec<(&str, usize)> = c
            .readings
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
            .collect();
        if !thesis.is_empty() {
            let walking: Vec<String> = thesis
                .iter()
                .filter(|(_, ok)| *ok > 0)
                .map(|(name, ok)| format!("{name} {ok}/{}", c.cells))
                .collect();
            out.notes.push(format!(
                "The thesis's own greedy search ran under {} readings (the model of record, every model \
                 reading of the ablation, and readings of its evaluation: unit weights, the heights in \
                 m or mm instead of leg lengths, a step ended only by a local minimum after 0.2 s, \
                 centred torques), plain and with backtracking. {}",
                thesis.len(),
                if walking.is_empty() {
                    format!(
                        "It walks {} steps from no start cell under any of them (thesis 35% and 58%).",
                        c.steps
                    )
                } else {
                    format!(
                        "It walks {} steps from some cells under: {} (thesis 35% and 58%); under the \
                         others from none.",
                        c.steps,
                        walking.join(", ")
                    )
                }
            ));
        }
        out.tables.push(ablation);
        out.tables.push(per);
    }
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
