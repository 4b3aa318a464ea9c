//! Stages that are not science: for testing and benchmarking the farm.

use serde::{Deserialize, Serialize};

use super::{Artifacts, StageKey, StageOutput, TypedStage};
use crate::base::rng::UnitRng;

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

/// Every diagnostics stage (workers look them up by key).
pub const STAGES: &[&dyn super::Stage] = &[ECHO, FAULTY];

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
