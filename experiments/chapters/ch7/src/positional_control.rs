//! 7.2: positional control — the free foot's height and forward position
//! and the hip's sideways position, corrected from a look-up table of their
//! own.

use serde::{Deserialize, Serialize};

use super::study::{Kind, Procedure, Starts, Trajectories};
use model::base::rng::UnitRng;
use model::space;
use model::{Command, Model};
use skills::control::positional::{PositionalControlParams, PositionalEntry, PositionalTable};
use skills::control::{Controller, Quantity};
use stage::{Artifacts, Experiment, StageKey, StageOutput, Table, TypedStage, erase};

/// What `positional-control` reads of the manifest (the catalogue builds it); its
/// default is the thesis's manifest.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Inputs {
    pub study: super::study::StudyInputs,
    pub random_states: model::space::RandomStateParams,
    pub environment: model::space::EnvironmentParams,
    pub positional_control: skills::control::positional::PositionalControlParams,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct LookupContext {
    params: PositionalControlParams,
    model: model::ModelParams,
    states: space::RandomStateParams,
    env: space::EnvironmentParams,
}

/// Change of each position against the neutral command after one slice,
/// per motor (u1..u3), level (-1, +1) and position (foot height, hip y,
/// foot x), m.
pub type PositionEffects = [[[f64; 3]; 2]; 3];

#[derive(Debug)]
pub struct Lookup;

impl TypedStage for Lookup {
    type Inputs = Inputs;
    type Context = LookupContext;
    type Output = PositionEffects;
    const KEY: StageKey = StageKey {
        experiment: "positional-control",
        stage: "lookup",
    };
    fn prepare(m: &Inputs, _: &Artifacts) -> LookupContext {
        LookupContext {
            params: m.positional_control.clone(),
            model: m.study.model,
            states: m.random_states.clone(),
            env: m.environment.clone(),
        }
    }
    fn units(c: &LookupContext) -> u64 {
        c.params.lookup_states
    }
    fn run_unit(c: &LookupContext, _: u64, rng: &mut UnitRng) -> PositionEffects {
        let model = Model::new(c.model);
        let scene = space::random_scene(rng, &model, &c.states, &c.env);
        let s = scene.walker.state;
        let positions = |u: Command| {
            let n = model.step(&s, u);
            Quantity::POSITIONS.map(|q| q.of(&c.model, &n))
        };
        let t = &c.model.torques;
        let base = positions(Command::neutral(t));
        let mut out = [[[0.0; 3]; 2]; 3];
        for (m, per_motor) in out.iter_mut().enumerate() {
            for (l, level) in [-1i8, 1].into_iter().enumerate() {
                let mut levels = [0i8; 3];
                levels[m] = level;
                let p = positions(Command::from_levels(t, levels));
                for i in 0..3 {
                    per_motor[l][i] = p[i] - base[i];
                }
            }
        }
        out
    }
    fn gather(
        c: &LookupContext,
        outputs: Vec<PositionEffects>,
        artifacts: &mut Artifacts,
        out: &mut StageOutput,
    ) {
        let table = build_table(&c.params, &c.model.torques, &outputs);
        let mut t = Table::new(
            "positional-control-lookup",
            &[
                "quantity",
                "direction",
                "motor",
                "level",
                "agreement",
                "effect_m_per_nm",
            ],
        );
        for e in &table.entries {
            t.push(vec![
                e.quantity.name().into(),
                (if e.increase { "+" } else { "-" }).into(),
                format!("u{}", e.motor + 1).into(),
                i64::from(e.level).into(),
                e.agreement.into(),
                e.effect_m_per_nm.into(),
            ]);
        }
        out.tables.push(t);
        let missing: Vec<&str> = Quantity::POSITIONS
            .iter()
            .filter(|q| table.look_up(**q, true).is_none())
            .map(|q| q.name())
            .collect();
        out.notes.push(format!(
            "The positional look-up table, from {} random states: {} entries.{}",
            outputs.len(),
            table.entries.len(),
            if missing.is_empty() {
                String::new()
            } else {
                format!(
                    " No motor moves {} within a slice (the support hip's sideways position is \
                     L sin θ, and no motor drives θ, eq. 4.1), so the positional controller \
                     leaves it alone, as the inertial one leaves θ and η.",
                    missing.join(", ")
                )
            }
        ));
        artifacts.positional_lookup = Some(table);
    }
}

/// Per position: the motor of strongest mean effect per N m (none below
/// `min_effect_m_per_nm`); per direction, the level that moved the position
/// that way in the most states (ties: -1).
pub fn build_table(
    p: &PositionalControlParams,
    torques: &model::Torques,
    outputs: &[PositionEffects],
) -> PositionalTable {
    let n = outputs.len().max(1) as f64;
    let mut table = PositionalTable::default();
    for (qi, &quantity) in Quantity::POSITIONS.iter().enumerate() {
        let strength = |m: usize| {
            outputs
                .iter()
                .map(|o| o[m][0][qi].abs() + o[m][1][qi].abs())
                .sum::<f64>()
                / (2.0 * n * torques.step_nm[m])
        };
        let Some(motor) = (0..3)
            .filter(|&m| strength(m) >= p.min_effect_m_per_nm)
            .max_by(|&a, &b| strength(a).total_cmp(&strength(b)))
        else {
            continue;
        };
        for increase in [true, false] {
            let share = |l: usize| {
                outputs
                    .iter()
                    .filter(|o| {
                        let d = o[motor][l][qi];
                        if increase { d > 0.0 } else { d < 0.0 }
                    })
                    .count() as f64
                    / n
            };
            let l = if share(1) > share(0) { 1 } else { 0 };
            table.entries.push(PositionalEntry {
                quantity,
                increase,
                motor,
                level: [-1i8, 1][l],
                agreement: share(l),
                effect_m_per_nm: strength(motor),
            });
        }
    }
    table
}

/// The positional controller of a run.
pub fn controller(p: &PositionalControlParams, a: &Artifacts) -> Result<Controller, String> {
    let table = a
        .positional_lookup
        .as_ref()
        .ok_or("the run has no positional look-up table")?;
    Ok(Controller::positional(table, p))
}

#[derive(Debug)]
pub struct Positional;

impl Kind for Positional {
    const EXPERIMENT: &'static str = "positional-control";
    const FIGURES: [&'static str; 6] = ["7.7", "7.8", "7.9", "7.10", "7.11", "7.6p"];
    const STEPS_METRIC: Option<(&'static str, u64)> = Some(("success_rate_2_steps", 2));
    const PROCEDURE_METRICS: bool = false;
    /// 7.2 reports only the share controllable after 2 search steps (83%),
    /// which is this experiment's `success_rate_2_steps`, not the procedure.
    const PROCEDURE_THESIS: &'static str = " (7.2 reports no number for the whole procedure)";
    type Inputs = Inputs;
    fn study(inputs: &Inputs) -> &super::study::StudyInputs {
        &inputs.study
    }
    fn controller(inputs: &Inputs, a: &Artifacts) -> Result<Controller, String> {
        controller(&inputs.positional_control, a)
    }
}

pub const EXPERIMENT: Experiment = Experiment {
    name: "positional-control",
    section: "7.2",
    requires: &["inertial-control"],
    stages: &[
        erase::<Lookup>(),
        erase::<Trajectories<Positional>>(),
        erase::<Starts<Positional>>(),
        erase::<Procedure<Positional>>(),
    ],
    method: "The protocol of inertial-control with another controller. Its quantities, in the \
             support leg's frame, are the free foot's height above the support foot (tolerance \
             2 mm), the support hip's sideways position L sin θ (1 mm) and the free foot's forward \
             position (1.5 mm); the correction is ±0.01 N m. Its look-up table (stage `lookup`, \
             built like 5.3.2's) comes from random states of the 5.3 sampler: each motor is set one \
             step above and below its neutral torque for one slice and the positions are compared \
             with the neutral command's; per position the motor of strongest mean effect per N m \
             is chosen (5.3.2 first prefers the smallest operator subspace, which positions do \
             not have), and per direction the level that moved it that way in most states. A \
             motor whose mean effect is below 1e-6 m per N m moves nothing. The thesis names the \
             hip's parameter `hip-y-displacement` without a frame; this reading takes the support \
             hip's sideways position. The evaluation histogram (the thesis shows it only for the \
             inertial controller) is labelled 7.6p. The whole procedure is run as well, without a \
             thesis number to compare.",
};

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn foot_x_is_raised_by_less_free_leg_torque_and_hip_y_has_no_motor() {
        let m = Inputs::default();
        let ctx = Lookup::prepare(&m, &Artifacts::default());
        let outputs: Vec<PositionEffects> = (0..50)
            .map(|u| Lookup::run_unit(&ctx, u, &mut model::base::rng::unit_rng(3, "p", "l", u)))
            .collect();
        let t = build_table(&m.positional_control, &m.study.model.torques, &outputs);
        let e = |q, up| t.look_up(q, up).map(|e| (e.motor, e.level));
        // foot x = L (sin η - sin ζ), and u1 drives ζ up.
        assert_eq!(e(Quantity::FootX, true), Some((0, -1)));
        assert_eq!(e(Quantity::FootX, false), Some((0, 1)));
        assert!(e(Quantity::FootHeight, true).is_some());
        assert_eq!(e(Quantity::HipY, true), None);
        assert_eq!(e(Quantity::HipY, false), None);
    }
}
