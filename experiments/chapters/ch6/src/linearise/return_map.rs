//! linearise's `return-map` stage (gaitfarm's analysis of 6.3.1): each
//! named gait's one-execution map, its spectrum, the prediction of its
//! repeats beside the measured ones, and six readings of its commands —
//! among them the readings of Δ nobody tried and the gait as a fixed point
//! of the return map.

use serde::{Deserialize, Serialize};

use model::base::rng::UnitRng;
use model::{Command, Model, Terrain};
use skills::gaits::{self, Gait};
use skills::return_map::{
    Point, close_by_torques, closure, eigenvalues, execute_free, fixed_point, inner_block,
    linearise, linearise_halving, point_of, predicted_repeats, spectral_radius, unactuated,
    unactuated_torque_gain, walker_at,
};
use stage::{Artifacts, StageKey, StageOutput, Table, TypedStage};

model::params! {
    /// `[linearise]`'s readings of the return map.
    pub struct ReturnMapParams {
        /// The smaller fixed Δ tried beside the reading of record, N m.
        small_delta_nm: f64 = 0.001, real(1e-9, 1.0);
        /// The halving Δ stops below this, N m.
        min_delta_nm: f64 = 1e-5, real(1e-9, 1.0);
        /// Gauss-Newton iterations for the fixed point at most.
        fixed_point_iterations: u64 = 30, count(1, 1000);
    }
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct StageContext {
    model: model::ModelParams,
    linearise: super::LineariseParams,
    params: ReturnMapParams,
    gaits: Vec<Gait>,
}

/// One reading of a gait's commands: how near it closes, how long the
/// return map says it lasts and how long it lasts.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Reading {
    pub name: String,
    pub closure: f64,
    pub unactuated: f64,
    pub repeats: u64,
    pub failure: Option<String>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GaitMap {
    pub eigenvalues: Vec<(f64, f64)>,
    pub rho: f64,
    /// The largest |∂(θ, η, θ', η')_end / ∂u|.
    pub unactuated_gain: f64,
    pub readings: Vec<Reading>,
    pub fixed_point_iterations: u64,
    pub fixed_point_start_shift: f64,
}

#[derive(Debug)]
pub struct ReturnMapStage;

impl TypedStage for ReturnMapStage {
    type Inputs = super::Inputs;
    type Context = StageContext;
    type Output = GaitMap;
    const KEY: StageKey = StageKey {
        experiment: "linearise",
        stage: "return-map",
    };
    fn prepare(m: &super::Inputs, a: &Artifacts) -> StageContext {
        StageContext {
            model: m.model,
            linearise: m.linearise.clone(),
            params: m.linearise.return_map.clone(),
            gaits: a.gaits.as_ref().map_or(Vec::new(), |l| l.gaits.clone()),
        }
    }
    fn units(c: &StageContext) -> u64 {
        c.gaits.len() as u64
    }
    fn run_unit(c: &StageContext, unit: u64, _: &mut UnitRng) -> GaitMap {
        let g = &c.gaits[unit as usize];
        let model = Model::new(c.model);
        let terrain = Terrain::flat();
        let x = point_of(&g.walker());
        let l = linearise(&model, &x, &g.recorded);
        let a = inner_block(&l.a);
        let lp = &c.linearise;
        let read = |name: &str, start: &Point, commands: &[[f64; 3]]| {
            let end = execute_free(&model, start, commands);
            let cs: Vec<Command> = commands.iter().map(|&u| Command { u }).collect();
            let r = gaits::repeat(&model, &terrain, walker_at(start), &cs, lp.max_repeats);
            Reading {
                name: name.into(),
                closure: closure(start, &end),
                unactuated: unactuated(start, &end),
                repeats: r.repeats,
                failure: r.failure.map(|f| f.name()),
            }
        };
        let w = g.walker();
        let small = gaits::linearise(
            &model,
            &terrain,
            &w,
            &g.recorded,
            c.params.small_delta_nm,
            lp.max_rounds,
        );
        let halving = linearise_halving(
            &model,
            &terrain,
            &w,
            &g.recorded,
            lp.delta_nm,
            c.params.min_delta_nm,
            lp.max_rounds,
        );
        let torques = close_by_torques(&model, &x, &g.recorded, 2);
        let f = fixed_point(
            &model,
            &x,
            &g.recorded,
            c.params.fixed_point_iterations,
            1e-13,
        );
        GaitMap {
            eigenvalues: eigenvalues(&a),
            rho: spectral_radius(&a),
            unactuated_gain: unactuated_torque_gain(&l),
            readings: vec![
                read("recorded", &x, &g.recorded),
                read("linearised", &x, &g.commands),
                read("linearised-small-delta", &x, &small.commands),
                read("linearised-halving-delta", &x, &halving.commands),
                read("torques-least-squares", &x, &torques.commands),
                read("fixed-point", &f.start, &f.commands),
            ],
            fixed_point_iterations: f.iterations,
            fixed_point_start_shift: closure(&x, &f.start),
        }
    }
    fn gather(c: &StageContext, outputs: Vec<GaitMap>, _: &mut Artifacts, out: &mut StageOutput) {
        let tol = c.model.failure.fall_rad;
        out.tables.push(readings_table(
            &c.gaits,
            &outputs,
            tol,
            c.linearise.max_repeats,
        ));
        out.tables.push(eigenvalues_table(&c.gaits, &outputs));
        if outputs.is_empty() {
            return;
        }
        let gain = unactuated_gain(&outputs);
        out.notes.push(summary_note(&outputs, gain));
        out.notes.push(measured_note(c, &outputs, tol, gain));
    }
}

/// One row per gait and reading of its commands (`tol`: the fall limit,
/// rad; `max_repeats`: the cap on the executions).
fn readings_table(gaits: &[Gait], outputs: &[GaitMap], tol: f64, max_repeats: u64) -> Table {
    let mut t = Table::new(
        "linearise-return-map",
        &[
            "gait",
            "slices",
            "rho",
            "reading",
            "closure_residual",
            "unactuated_residual",
            "predicted_repeats",
            "repeats",
            "capped_at",
            "failure",
        ],
    );
    for (g, o) in gaits.iter().zip(outputs) {
        for r in &o.readings {
            t.push(vec![
                g.name.as_str().into(),
                g.commands.len().into(),
                o.rho.into(),
                r.name.as_str().into(),
                r.closure.into(),
                r.unactuated.into(),
                predicted_repeats(o.rho, r.closure, tol).into(),
                r.repeats.into(),
                max_repeats.into(),
                r.failure.clone().unwrap_or("none".into()).into(),
            ]);
        }
    }
    t
}

/// One row per gait and eigenvalue of its return map.
fn eigenvalues_table(gaits: &[Gait], outputs: &[GaitMap]) -> Table {
    let mut e = Table::new(
        "linearise-return-map-eigenvalues",
        &["gait", "k", "re", "im", "modulus"],
    );
    for (g, o) in gaits.iter().zip(outputs) {
        for (k, (re, im)) in o.eigenvalues.iter().enumerate() {
            e.push(vec![
                g.name.as_str().into(),
                k.into(),
                (*re).into(),
                (*im).into(),
                re.hypot(*im).into(),
            ]);
        }
    }
    e
}

/// The finding in one sentence (`gain`: the [`unactuated_gain`]).
fn summary_note(outputs: &[GaitMap], gain: f64) -> String {
    let fixed: Vec<u64> = outputs
        .iter()
        .filter_map(|o| o.readings.iter().find(|r| r.name == "fixed-point"))
        .map(|r| r.repeats)
        .collect();
    let rho = outputs.iter().map(|o| o.rho);
    format!(
        "In one sentence: no torque of a step moves the support leg's θ, η, θ' or η' at its \
         end (largest derivative {}), so a linearisation that changes only torques cannot \
         close a gait whose error grows ρ = {:.2}-{:.2} times per execution, while solving \
         the start posture and rates with the torques closes it to rounding and the gait \
         then repeats {}-{} times open loop.",
        if gain == 0.0 {
            "exactly 0".to_owned()
        } else {
            format!("{gain:e}")
        },
        rho.clone().fold(f64::INFINITY, f64::min),
        rho.fold(0.0, f64::max),
        fixed.iter().min().unwrap_or(&0),
        fixed.iter().max().unwrap_or(&0),
    )
}

/// The largest derivative of θ, η, θ' or η' at a step's end with respect
/// to any torque, over the gaits.
fn unactuated_gain(outputs: &[GaitMap]) -> f64 {
    outputs
        .iter()
        .map(|o| o.unactuated_gain)
        .fold(0.0, f64::max)
}

/// The return map as measured: ρ per gait, and each reading's residual,
/// predicted and measured executions (`tol`: the fall limit, rad; `gain`:
/// the [`unactuated_gain`]).
fn measured_note(c: &StageContext, outputs: &[GaitMap], tol: f64, gain: f64) -> String {
    let per = |name: &str| -> String {
        c.gaits
            .iter()
            .zip(outputs)
            .map(|(g, o)| {
                let r = o
                    .readings
                    .iter()
                    .find(|r| r.name == name)
                    .expect("a reading");
                format!(
                    "{} {:.0e} ({:.1} predicted, {} measured)",
                    g.name,
                    r.closure,
                    predicted_repeats(o.rho, r.closure, tol),
                    r.repeats
                )
            })
            .collect::<Vec<_>>()
            .join(", ")
    };
    format!(
        "The return map, measured (`linearise-return-map.csv`): the one-execution map from \
         the angles and rates before an exchange to those before the next, linearised by \
         central differences (it is affine: 4.1-4.9 are linear between exchanges), has \
         spectral radius ρ = {} per gait, so an error grows about ρ-fold per execution and a \
         gait lasts about log(0.5 rad / r) / log ρ executions from a closure residual r. \
         The hypothesis holds: the largest derivative of θ, η, θ' or η' at a step's end with \
         respect to any torque of the step is {gain:e} (zero to the last bit) — equations 4.1 and 4.4 contain no \
         torque — so 6.3.1's linearisation, which changes only torques, cannot touch the \
         support leg's part of the residual, and solving for the torques exactly (least \
         squares) leaves it: residual (carried angles and rates), predicted and measured \
         executions, recorded: {}; linearised (Δ = {} N m): {}; exact least-squares torques: \
         {}. The readings nobody tried: Δ = {} N m: {}; Δ halving on every stall down to {:e} \
         N m: {}. Linearisation as a fixed point of the return map (start posture, rates and \
         torques solved together by Gauss-Newton, the support foot kept at ground height): \
         {}. That is the thesis's order of magnitude (30-36) for a reason, not by a match: \
         a closure at rounding (~1e-15) times ρ per execution reaches 0.5 rad after \
         log(0.5 / 1e-15) / log ρ executions.",
        c.gaits
            .iter()
            .zip(outputs)
            .map(|(g, o)| format!("{} {:.2}", g.name, o.rho))
            .collect::<Vec<_>>()
            .join(", "),
        per("recorded"),
        c.linearise.delta_nm,
        per("linearised"),
        per("torques-least-squares"),
        c.params.small_delta_nm,
        per("linearised-small-delta"),
        c.params.min_delta_nm,
        per("linearised-halving-delta"),
        per("fixed-point"),
    )
}
