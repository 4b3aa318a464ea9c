//! Stages that are not science: for testing and benchmarking the farm.

use serde::{Deserialize, Serialize};

use super::{Artifacts, StageKey, StageOutput, TypedStage};
use model::base::rng::UnitRng;

/// `diagnostics/echo`: each unit returns `payload_bytes` bytes derived
/// from its index and RNG. With 0 bytes it measures pure dispatch cost.
#[derive(Debug)]
pub struct Echo;

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct EchoContext {
    pub units: u64,
    pub payload_bytes: u64,
}

impl TypedStage for Echo {
    type Inputs = ();
    type Context = EchoContext;
    type Output = (u64, Vec<u8>);
    const KEY: StageKey = StageKey {
        experiment: "diagnostics",
        stage: "echo",
    };
    fn prepare(_: &(), _: &Artifacts) -> EchoContext {
        EchoContext {
            units: 1000,
            payload_bytes: 0,
        }
    }
    fn units(c: &EchoContext) -> u64 {
        c.units
    }
    fn run_unit(c: &EchoContext, unit: u64, rng: &mut UnitRng) -> (u64, Vec<u8>) {
        use rand::Rng;
        (unit, (0..c.payload_bytes).map(|_| rng.random()).collect())
    }
    fn gather(_: &EchoContext, _: Vec<(u64, Vec<u8>)>, _: &mut Artifacts, _: &mut StageOutput) {}
}

/// The echo stage, erased. Not part of any experiment's pipeline.
pub const ECHO: &dyn super::Stage = super::erase::<Echo>();

/// Encodes an echo context (what `Stage::prepare` would produce).
pub fn echo_context(units: u64, payload_bytes: u64) -> super::Prepared {
    super::Prepared {
        context: super::encode(&EchoContext {
            units,
            payload_bytes,
        }),
        units,
    }
}

/// How a [`Faulty`] unit misbehaves.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Fault {
    /// Panics (a worker catches it and reports the batch as failed).
    Panic,
    /// `std::process::abort()`: kills the process computing it.
    Abort,
    /// Never returns (the farm's unit deadline must catch it).
    Hang,
}

/// `diagnostics/faulty`: the echo stage, except that the units in
/// `poisoned` misbehave as `fault` says, wherever they run. For testing
/// the farm's fault handling; never part of an experiment, and never to
/// be run in-process with `Abort` or `Hang`.
#[derive(Debug)]
pub struct Faulty;

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct FaultyContext {
    pub echo: EchoContext,
    pub poisoned: Vec<u64>,
    pub fault: Fault,
}

impl TypedStage for Faulty {
    type Inputs = ();
    type Context = FaultyContext;
    type Output = (u64, Vec<u8>);
    const KEY: StageKey = StageKey {
        experiment: "diagnostics",
        stage: "faulty",
    };
    fn prepare(m: &(), a: &Artifacts) -> FaultyContext {
        FaultyContext {
            echo: Echo::prepare(m, a),
            poisoned: Vec::new(),
            fault: Fault::Panic,
        }
    }
    fn units(c: &FaultyContext) -> u64 {
        c.echo.units
    }
    fn run_unit(c: &FaultyContext, unit: u64, rng: &mut UnitRng) -> (u64, Vec<u8>) {
        if c.poisoned.contains(&unit) {
            match c.fault {
                Fault::Panic => panic!("diagnostics/faulty: unit {unit} is poisoned"),
                Fault::Abort => std::process::abort(),
                Fault::Hang => loop {
                    std::thread::park();
                },
            }
        }
        Echo::run_unit(&c.echo, unit, rng)
    }
    fn gather(_: &FaultyContext, _: Vec<(u64, Vec<u8>)>, _: &mut Artifacts, _: &mut StageOutput) {}
}

/// The faulty stage, erased.
pub const FAULTY: &dyn super::Stage = super::erase::<Faulty>();

pub use crate::converge::{ConvergeParams, ConvergeState};

/// `diagnostics/converge`: a stage that runs in rounds. Each round's units
/// are the numbers still above the threshold; each unit multiplies its
/// number by a random factor in [0.25, 0.75). It repeats until every number
/// is at or below the threshold (and `settle-rounds` rounds found nothing
/// to do), or `max-rounds` rounds were taken, so how many rounds it takes
/// depends on the seed.
#[derive(Debug)]
pub struct Converge;

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ConvergeContext {
    /// The state before this round (its `round` is the previous round's).
    pub state: ConvergeState,
    /// This round's units: the numbers above the threshold, by index.
    pub above: Vec<u64>,
}

impl TypedStage for Converge {
    type Inputs = ConvergeParams;
    type Context = ConvergeContext;
    type Output = f64;
    const KEY: StageKey = StageKey {
        experiment: "diagnostics",
        stage: "converge",
    };
    const REPEATS: bool = true;
    fn prepare(params: &ConvergeParams, artifacts: &Artifacts) -> ConvergeContext {
        let state = artifacts.converge.clone().unwrap_or_else(|| {
            let n = params.numbers;
            ConvergeState {
                params: params.clone(),
                round: 0,
                values: (0..n)
                    .map(|i| params.start * (1.0 + i as f64 / n as f64))
                    .collect(),
                quiet_rounds: 0,
                history: Vec::new(),
            }
        });
        let above = (0..state.values.len() as u64)
            .filter(|&i| state.values[i as usize] > state.params.threshold)
            .collect();
        ConvergeContext { state, above }
    }
    fn units(c: &ConvergeContext) -> u64 {
        c.above.len() as u64
    }
    fn run_unit(c: &ConvergeContext, unit: u64, rng: &mut UnitRng) -> f64 {
        use rand::Rng;
        let mut acc = unit;
        for _ in 0..c.state.params.work {
            acc = std::hint::black_box(acc.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1));
        }
        std::hint::black_box(acc);
        c.state.values[c.above[unit as usize] as usize] * rng.random_range(0.25..0.75)
    }
    fn gather(c: &ConvergeContext, outputs: Vec<f64>, a: &mut Artifacts, out: &mut StageOutput) {
        let mut state = c.state.clone();
        state.round += 1;
        if outputs.is_empty() {
            state.quiet_rounds += 1;
        }
        for (&i, v) in c.above.iter().zip(outputs) {
            state.values[i as usize] = v;
            state.history.push((state.round, i, v));
        }
        if !state.again() {
            let mut table =
                super::Table::new("diagnostics-converge", &["round", "number", "value"]);
            for &(round, i, v) in &state.history {
                table.push(vec![round.into(), i.into(), v.into()]);
            }
            out.tables.push(table);
            out.notes.push(format!(
                "`diagnostics/converge` took {} rounds and {}.",
                state.round,
                if state.converged() {
                    "converged"
                } else {
                    "stopped at its round limit"
                }
            ));
        }
        a.converge = Some(state);
    }
    fn again(a: &Artifacts) -> bool {
        a.converge.as_ref().is_some_and(ConvergeState::again)
    }
}

/// The converge stage, erased.
pub const CONVERGE: &dyn super::Stage = super::erase::<Converge>();

/// `diagnostics/settled`: the stage after `diagnostics/converge`, which
/// reads its last round's numbers (one unit each, with a random draw).
#[derive(Debug)]
pub struct Settled;

impl TypedStage for Settled {
    type Inputs = ConvergeParams;
    type Context = Vec<f64>;
    type Output = (f64, u32);
    const KEY: StageKey = StageKey {
        experiment: "diagnostics",
        stage: "settled",
    };
    fn prepare(_: &ConvergeParams, a: &Artifacts) -> Vec<f64> {
        a.converge
            .as_ref()
            .map(|s| s.values.clone())
            .unwrap_or_default()
    }
    fn units(c: &Vec<f64>) -> u64 {
        c.len() as u64
    }
    fn run_unit(c: &Vec<f64>, unit: u64, rng: &mut UnitRng) -> (f64, u32) {
        use rand::Rng;
        (c[unit as usize], rng.random())
    }
    fn gather(_: &Vec<f64>, outputs: Vec<(f64, u32)>, a: &mut Artifacts, out: &mut StageOutput) {
        let rounds = a.converge.as_ref().map_or(0, |s| s.round);
        let mut table = super::Table::new(
            "diagnostics-settled",
            &["number", "value", "rounds", "draw"],
        );
        for (i, (v, draw)) in outputs.into_iter().enumerate() {
            table.push(vec![
                i.into(),
                v.into(),
                rounds.into(),
                u64::from(draw).into(),
            ]);
        }
        out.tables.push(table);
    }
}

/// The settled stage, erased.
pub const SETTLED: &dyn super::Stage = super::erase::<Settled>();

/// The hidden experiment `diagnostics` (`--only diagnostics`; never part of
/// a default run): a stage that runs in rounds, then one that reads its
/// result. Its inputs are the manifest's `[diagnostics.converge]`.
pub const EXPERIMENT: super::Experiment = super::Experiment {
    name: "diagnostics",
    section: "none: the farm's own test of stages that run in rounds",
    requires: &[],
    stages: &[CONVERGE, SETTLED],
    method: "Not science. `diagnostics/converge` halves numbers (by a random factor each) in \
             rounds until they fall below a threshold, so how many rounds it takes depends on the \
             data; `diagnostics/settled` then reads the last round's numbers.",
};

/// Every diagnostics stage (workers look them up by key).
pub const STAGES: &[&dyn super::Stage] = &[ECHO, FAULTY, CONVERGE, SETTLED];

/// Encodes a faulty context.
pub fn faulty_context(
    units: u64,
    payload_bytes: u64,
    poisoned: Vec<u64>,
    fault: Fault,
) -> super::Prepared {
    super::Prepared {
        context: super::encode(&FaultyContext {
            echo: EchoContext {
                units,
                payload_bytes,
            },
            poisoned,
            fault,
        }),
        units,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::round_seed;
    use model::base::rng::unit_rng;

    /// Runs `diagnostics/converge` round by round as the pipeline does;
    /// returns the units of each round.
    fn rounds(params: &ConvergeParams) -> (Vec<u64>, Artifacts) {
        let mut a = Artifacts::default();
        let mut units = Vec::new();
        let mut out = StageOutput::default();
        for round in 1.. {
            let c = Converge::prepare(params, &a);
            units.push(Converge::units(&c));
            let outputs = (0..Converge::units(&c))
                .map(|u| {
                    let seed = round_seed(7, round);
                    Converge::run_unit(&c, u, &mut unit_rng(seed, "diagnostics", "converge", u))
                })
                .collect();
            Converge::gather(&c, outputs, &mut a, &mut out);
            if !CONVERGE.again(&a) {
                break;
            }
        }
        assert_eq!(out.tables.len(), 1, "the table comes with the last round");
        (units, a)
    }

    #[test]
    fn converge_halves_until_settled_or_its_round_limit() {
        assert!(CONVERGE.repeats() && !SETTLED.repeats() && !ECHO.again(&Artifacts::default()));
        let settle = ConvergeParams {
            settle_rounds: 1,
            ..ConvergeParams::default()
        };
        let (units, a) = rounds(&settle);
        let state = a.converge.unwrap();
        assert_eq!(state.round, units.len() as u64);
        assert!(units.len() > 3 && units[0] == 16, "{units:?}");
        assert_eq!(*units.last().unwrap(), 0, "one settling round of 0 units");
        assert!(units.windows(2).all(|w| w[1] <= w[0]), "{units:?}");
        assert!(state.values.iter().all(|&v| v <= 1.0));
        // Nothing to do at all: one round of 0 units.
        let done = ConvergeParams {
            start: 0.5,
            ..ConvergeParams::default()
        };
        assert_eq!(rounds(&done).0, [0]);
        // The round limit ends it, converged or not.
        let limited = ConvergeParams {
            max_rounds: 2,
            ..ConvergeParams::default()
        };
        assert_eq!(rounds(&limited).0.len(), 2);
    }

    #[test]
    fn later_rounds_draw_other_numbers() {
        assert_eq!(round_seed(7, 1), 7);
        assert_ne!(round_seed(7, 2), round_seed(7, 3));
        assert_ne!(round_seed(7, 2), 7);
    }
}
