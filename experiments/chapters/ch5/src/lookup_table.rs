//! 5.3.2: the look-up table look_up(parameter, ±) -> (motor, torque).
//!
//! For every parameter of some R(u_j), the motors whose subspace contains it
//! are ordered by subspace size; among the smallest, the one with the
//! strongest effect per N m is chosen, and for each direction the torque
//! level that moved the parameter that way (against the neutral command) in
//! the most random states is stored.

use serde::{Deserialize, Serialize};
use skills::lookup::{LookupEntry, LookupTable};

use model::base::rng::UnitRng;
use model::space::{self, NAMES, ROBOT};
use model::{Command, Model};
use stage::{Artifacts, Experiment, StageKey, StageOutput, Table, TypedStage, erase};

/// What `lookup-table` reads of the manifest (the catalogue builds it); its
/// default is the thesis's manifest.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Inputs {
    pub model: model::ModelParams,
    pub random_states: model::space::RandomStateParams,
    pub environment: model::space::EnvironmentParams,
    pub lookup_table: LookupTableParams,
}

model::params! {
    pub struct LookupTableParams {
        /// Random states the torques are tried in.
        states: u64 = 400, count(1, 10_000_000);
        /// Slices each torque is held before comparing with the neutral command.
        slices: u64 = 1, count(1, 1000);
    }
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Context {
    params: LookupTableParams,
    model: model::ModelParams,
    states: space::RandomStateParams,
    env: space::EnvironmentParams,
    subspaces: skills::subspaces::Subspaces,
}

/// Change of each robot parameter against the neutral command, per motor
/// (u1..u3) and level (-1, +1).
pub type Effects = [[[f64; 10]; 2]; 3];

#[derive(Debug)]
pub struct Trials;

impl TypedStage for Trials {
    type Inputs = Inputs;
    type Context = Context;
    type Output = Effects;
    const KEY: StageKey = StageKey {
        experiment: "lookup-table",
        stage: "trials",
    };

    fn prepare(m: &Inputs, a: &Artifacts) -> Context {
        Context {
            params: m.lookup_table.clone(),
            model: m.model,
            states: m.random_states.clone(),
            env: m.environment.clone(),
            subspaces: a
                .subspaces
                .clone()
                .expect("operator-subspaces runs before lookup-table"),
        }
    }
    fn units(c: &Context) -> u64 {
        c.params.states
    }
    fn run_unit(c: &Context, _unit: u64, rng: &mut UnitRng) -> Effects {
        let model = Model::new(c.model);
        let scene = space::random_scene(rng, &model, &c.states, &c.env);
        // The pure dynamics: the table is about what a torque does, not
        // about whether the biped survives it.
        let hold = |u: Command| {
            let mut s = scene.walker.state;
            for _ in 0..c.params.slices {
                s = model.step(&s, u);
            }
            s.to_array()
        };
        let t = &c.model.torques;
        let base = hold(Command::neutral(t));
        let mut out = [[[0.0; 10]; 2]; 3];
        for (m, per_motor) in out.iter_mut().enumerate() {
            for (l, level) in [-1i8, 1].into_iter().enumerate() {
                let mut levels = [0i8; 3];
                levels[m] = level;
                let s = hold(Command::from_levels(t, levels));
                for i in 0..10 {
                    per_motor[l][i] = s[i] - base[i];
                }
            }
        }
        out
    }
    fn gather(
        c: &Context,
        outputs: Vec<Effects>,
        artifacts: &mut Artifacts,
        out: &mut StageOutput,
    ) {
        let n = outputs.len() as f64;
        let t = &c.model.torques;
        let mut table = Table::new(
            "lookup-table",
            &[
                "parameter",
                "direction",
                "motor",
                "torque_nm",
                "agreement",
                "mean_effect_per_nm",
            ],
        );
        let mut lut = LookupTable::default();
        for &p in &ROBOT {
            let mut ops: Vec<usize> = (0..3).filter(|&m| c.subspaces.contains(m, p)).collect();
            if ops.is_empty() {
                continue;
            }
            let smallest = ops
                .iter()
                .map(|&m| c.subspaces.motors[m].len())
                .min()
                .unwrap_or(0);
            ops.retain(|&m| c.subspaces.motors[m].len() == smallest);
            // Strongest mean |effect| per N m among the smallest subspaces.
            let strength = |m: usize| {
                outputs
                    .iter()
                    .map(|o| o[m][0][p].abs() + o[m][1][p].abs())
                    .sum::<f64>()
                    / (2.0 * n * t.step_nm[m])
            };
            let motor = ops
                .iter()
                .copied()
                .max_by(|&a, &b| strength(a).total_cmp(&strength(b)))
                .unwrap_or(0);
            for increase in [true, false] {
                let share = |l: usize| {
                    outputs
                        .iter()
                        .filter(|o| {
                            if increase {
                                o[motor][l][p] > 0.0
                            } else {
                                o[motor][l][p] < 0.0
                            }
                        })
                        .count() as f64
                        / n
                };
                // Ties go to the lower torque level: less risk of overshoot.
                let l = if share(1) > share(0) { 1 } else { 0 };
                let level = [-1i8, 1][l];
                let e = LookupEntry {
                    param: p,
                    increase,
                    motor,
                    level,
                    torque_nm: t.neutral_nm[motor] + f64::from(level) * t.step_nm[motor],
                    agreement: share(l),
                };
                table.push(vec![
                    NAMES[p].into(),
                    (if increase { "+" } else { "-" }).into(),
                    format!("u{}", motor + 1).into(),
                    e.torque_nm.into(),
                    e.agreement.into(),
                    strength(motor).into(),
                ]);
                lut.entries.push(e);
            }
        }
        out.tables.push(table);
        let worst = lut.entries.iter().map(|e| e.agreement).fold(1.0, f64::min);
        out.notes.push(format!(
            "{} entries for {} parameters; every entry moved its parameter the stated way in at \
             least {:.0}% of {} random states.{}",
            lut.entries.len(),
            lut.entries.len() / 2,
            100.0 * worst,
            outputs.len(),
            if worst >= 1.0 {
                " That every entry agrees in every state follows from the model, not from the \
                 table: the dynamics (eq. 4.1-4.5) are linear in the torques, so a step of one \
                 motor's torque changes a parameter by the same signed amount from any state."
            } else {
                ""
            }
        ));
        artifacts.lookup = Some(lut);
    }
}

pub const EXPERIMENT: Experiment = Experiment {
    name: "lookup-table",
    section: "5.3.2",
    requires: &["operator-subspaces"],
    stages: &[erase::<Trials>()],
    method: "In each random state every motor is set one step above and one step below its \
             neutral torque (the others neutral) for one slice, and the resulting angles and rates \
             are compared with the neutral command's. The motor is the one of smallest subspace, \
             then strongest effect per N m, as 5.3.2 prescribes; the stored torque is the level that \
             moved the parameter the required way in most states. The thesis gives no numbers here; \
             the table is the artifact chapter 7's controllers read.",
};

#[cfg(test)]
mod tests {
    use super::*;
    use model::space::index;
    use skills::subspaces::Subspaces;

    #[test]
    fn each_parameter_is_raised_and_lowered_by_its_own_motor() {
        let m = Inputs::default();
        let d = |n| index(n).unwrap();
        let subspaces = Subspaces {
            motors: [
                vec![d("zeta"), d("zeta_rate")],
                vec![d("psi"), d("psi_rate")],
                vec![d("psi"), d("phi"), d("psi_rate"), d("phi_rate")],
            ],
        };
        let arts = Artifacts {
            subspaces: Some(subspaces),
            ..Artifacts::default()
        };
        let ctx = Trials::prepare(&m, &arts);
        let outputs = (0..40)
            .map(|u| Trials::run_unit(&ctx, u, &mut model::base::rng::unit_rng(9, "lt", "t", u)))
            .collect();
        let mut arts = arts;
        Trials::gather(&ctx, outputs, &mut arts, &mut StageOutput::default());
        let lut = arts.lookup.unwrap();
        let up = |n| lut.look_up(d(n), true).map(|e| (e.motor, e.level));
        let down = |n| lut.look_up(d(n), false).map(|e| (e.motor, e.level));
        assert_eq!(up("zeta"), Some((0, 1)));
        assert_eq!(down("zeta"), Some((0, -1)));
        // ψ: u2 (subspace of 2) wins over u3 (subspace of 4).
        assert_eq!(up("psi"), Some((1, 1)));
        assert_eq!(up("phi"), Some((2, 1)));
        assert_eq!(lut.look_up(d("theta"), true), None, "θ is not controllable");
    }
}
