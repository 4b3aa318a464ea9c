//! 7.1's last paragraph: search in the gait's direction until the biped
//! leans that way, then a few steps toward the gait's start, then control.

use serde::{Deserialize, Serialize};

use super::{Kind, StudyContext, control, leans, no_setup, prepare, start_of};
use model::base::rng::UnitRng;
use model::{Model, Terrain};
use skills::search::{Searcher, walk};
use stage::thesis;
use stage::{Artifacts, StageKey, StageOutput, Table, TypedStage};

/// The whole procedure from one start cell.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ProcedureOutcome {
    pub cell: u64,
    /// Steps of the direction search taken before leaning the gait's way.
    pub direction_steps: u64,
    pub leaning: bool,
    /// Steps toward the gait's start done (of `procedure_steps`).
    pub toward_steps: u64,
    pub search_failure: Option<String>,
    pub repeats: u64,
    pub failure: Option<String>,
}

#[derive(Debug)]
pub struct Procedure<K>(std::marker::PhantomData<K>);

impl<K: Kind> TypedStage for Procedure<K> {
    type Inputs = K::Inputs;
    type Context = StudyContext;
    type Output = ProcedureOutcome;
    const KEY: StageKey = StageKey {
        experiment: K::EXPERIMENT,
        stage: "procedure",
    };
    fn prepare(m: &K::Inputs, a: &Artifacts) -> StudyContext {
        prepare::<K>(m, a)
    }
    fn units(c: &StudyContext) -> u64 {
        c.setup.as_ref().map_or(0, |s| s.feasible.len() as u64)
    }
    fn run_unit(c: &StudyContext, unit: u64, _: &mut UnitRng) -> ProcedureOutcome {
        let s = c.setup.as_ref().expect("units exist only with a setup");
        let (cell, q) = s.feasible[unit as usize];
        let model = Model::new(c.model);
        let terrain = Terrain::flat();
        let mut w = start_of(q);
        let mut out = ProcedureOutcome {
            cell,
            direction_steps: 0,
            leaning: false,
            toward_steps: 0,
            search_failure: None,
            repeats: 0,
            failure: None,
        };
        let dir = Searcher::new(&model, &terrain, &s.direction, s.direction_weights, &w);
        while !leans(s.gait.direction, &w.state.q)
            && out.direction_steps < c.control.direction_steps
        {
            match dir.step(&w) {
                Ok(st) => w = st.end,
                Err(f) => {
                    out.search_failure = Some(f.name());
                    return out;
                }
            }
            out.direction_steps += 1;
        }
        out.leaning = leans(s.gait.direction, &w.state.q);
        if !out.leaning {
            return out;
        }
        let searcher = s
            .gait
            .searcher_toward_start(&model, &terrain, &s.toward, s.toward_weights);
        let tw = walk(&searcher, w, c.control.procedure_steps);
        out.toward_steps = tw.steps.len() as u64;
        if let Some(f) = tw.failure {
            out.search_failure = Some(f.name());
            return out;
        }
        let from = tw.steps.last().map_or(w, |st| st.end);
        let r = control(c, s, from, false);
        out.repeats = r.repeats;
        out.failure = r.failure.map(|f| f.name());
        out
    }
    fn gather(
        c: &StudyContext,
        outputs: Vec<ProcedureOutcome>,
        _: &mut Artifacts,
        out: &mut StageOutput,
    ) {
        if no_setup(c, out) {
            return;
        }
        let s = c.setup.as_ref().expect("checked");
        let e = K::EXPERIMENT;
        let reps = c.control.repetitions;
        let mut t = Table::new(
            format!("{e}-procedure"),
            &[
                "cell",
                "direction_steps",
                "leaning",
                "toward_steps",
                "search_failure",
                "repeats",
                "controlled",
                "failure",
            ],
        );
        for o in &outputs {
            t.push(vec![
                o.cell.into(),
                o.direction_steps.into(),
                i64::from(o.leaning).into(),
                o.toward_steps.into(),
                o.search_failure.clone().unwrap_or("none".into()).into(),
                o.repeats.into(),
                i64::from(o.repeats >= reps).into(),
                o.failure.clone().unwrap_or("none".into()).into(),
            ]);
        }
        out.tables.push(t);
        let n = outputs.len();
        let ok = outputs.iter().filter(|o| o.repeats >= reps).count();
        let leaning = outputs.iter().filter(|o| o.leaning).count();
        let reached = outputs
            .iter()
            .filter(|o| o.leaning && o.search_failure.is_none())
            .count();
        let mean = outputs.iter().map(|o| o.repeats as f64).sum::<f64>() / n.max(1) as f64;
        if K::PROCEDURE_METRICS && n > 0 {
            out.metrics
                .push(thesis::metric(e, "success_rate", ok as f64 / n as f64).with_count(ok, n));
        }
        out.notes.push(format!(
            "The whole procedure from each of {n} feasible start cells: search `{}` until the \
             biped leans the gait's way (at most {} steps; reached from {leaning}), then {} steps \
             toward the gait's start (completed from {reached}), then the {} controller: {ok} of \
             {n} held the gait for {reps} executions{}; on average {mean:.1} executions were \
             survived.",
            s.direction_name,
            c.control.direction_steps,
            c.control.procedure_steps,
            s.controller.name,
            K::PROCEDURE_THESIS,
        ));
    }
}
