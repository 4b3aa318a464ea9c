//! The stage API that every chapter implements.
//!
//! A [`Stage`] turns its experiment's [`TypedStage::Inputs`] (the
//! parameters it reads, built from the manifest by [`crate::catalog`]) and
//! the artifacts of earlier stages into a *context* and a number of *units*; each unit is computed independently
//! (in-process or in a worker) from the context, its index and its own RNG;
//! the coordinator then *gathers* the unit outputs, in unit order, into
//! tables, metrics, figures and new [`Artifacts`] for later stages.
//!
//! Contexts and outputs cross process boundaries as bincode bytes, and the
//! in-process executor uses the very same bytes, so both paths compute the
//! same results by construction.
//!
//! **Stages that run in rounds.** A stage whose amount of work depends on
//! its data (chapter 9's boundary adjuster) sets [`TypedStage::REPEATS`]:
//! after each *round* is gathered, the pipeline asks [`TypedStage::again`]
//! and, while it answers true, prepares the stage once more from the
//! artifacts that round's gather left, runs its units and gathers them; the
//! stage after it sees the artifacts of the last round (like a Snakemake
//! checkpoint, which re-evaluates the workflow after a data-dependent
//! step). Rounds are numbered from 1; round 1 is prepared exactly like any
//! other stage. A stage keeps what it needs between rounds (its round, its
//! limit) in its artifacts, since `prepare` and `again` see nothing else.
//! Round `r`'s units draw from [`round_seed`]`(seed, r)`, so rounds do not
//! repeat each other's random numbers; each round's gather adds to the
//! experiment's [`StageOutput`], so a repeating stage usually writes its
//! tables in the round after which `again` is false.

use std::any::Any;

use serde::{Serialize, de::DeserializeOwned};

use model::base::rng::UnitRng;

pub mod artifacts;
pub mod converge;
pub mod diagnostics;
pub mod figure;
pub mod output;
pub mod readout;
pub mod thesis;

pub use artifacts::Artifacts;
/// Tables are the foundation's (`model::base::table`); a stage's output holds them.
pub use model::base::table::{Table, Value};
pub use output::{Document, Figure, Metric, Series, SeriesStyle, StageOutput};
pub use readout::{Animation, Count, Departure, Pose};

/// Names a stage: `experiment/stage`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct StageKey {
    pub experiment: &'static str,
    pub stage: &'static str,
}

impl std::fmt::Display for StageKey {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.experiment, self.stage)
    }
}

/// A stage ready to run: its encoded context and how many units it has.
#[derive(Debug, Clone)]
pub struct Prepared {
    pub context: Vec<u8>,
    pub units: u64,
}

/// A decoded context that computes units.
pub trait UnitRunner: Send + Sync {
    /// Computes unit `unit` (with its own RNG) and returns its encoded output.
    fn run(&self, unit: u64) -> Vec<u8>;
}

/// A context or output that failed to decode.
#[derive(Debug, thiserror::Error)]
#[error("cannot decode {what} of stage {stage}: {source}")]
pub struct DecodeError {
    pub stage: StageKey,
    pub what: &'static str,
    #[source]
    pub source: bincode::error::DecodeError,
}

/// One stage of an experiment, type-erased so that workers can look it up
/// by name and run it on bytes.
pub trait Stage: Send + Sync {
    fn key(&self) -> StageKey;
    /// Builds the context from the experiment's inputs (which must be the
    /// stage's [`TypedStage::Inputs`]) and earlier stages' artifacts.
    fn prepare(&self, inputs: &dyn Any, artifacts: &Artifacts) -> Prepared;
    /// The type of the inputs `prepare` expects.
    fn inputs_type(&self) -> std::any::TypeId;
    /// Decodes a context once; the runner then computes any of its units.
    fn load(&self, context: &[u8], seed: u64) -> Result<Box<dyn UnitRunner>, DecodeError>;
    /// Gathers the outputs (indexed by unit) into results and artifacts.
    fn gather(
        &self,
        context: &[u8],
        outputs: &[Vec<u8>],
        artifacts: &mut Artifacts,
        out: &mut StageOutput,
    ) -> Result<(), DecodeError>;
    /// Whether the stage runs in rounds ([`TypedStage::REPEATS`]).
    fn repeats(&self) -> bool;
    /// After a round was gathered into `artifacts`: whether another round
    /// follows ([`TypedStage::again`]; always false unless it repeats).
    fn again(&self, artifacts: &Artifacts) -> bool;
}

/// The typed form of a [`Stage`]; [`erase`] adapts it.
pub trait TypedStage: Send + Sync + 'static {
    /// What the stage reads of the manifest: its experiment's own
    /// parameter struct, which the catalogue builds.
    type Inputs: 'static;
    type Context: Serialize + DeserializeOwned + Send + Sync + 'static;
    type Output: Serialize + DeserializeOwned + Send + 'static;
    const KEY: StageKey;
    fn prepare(inputs: &Self::Inputs, artifacts: &Artifacts) -> Self::Context;
    fn units(context: &Self::Context) -> u64;
    fn run_unit(context: &Self::Context, unit: u64, rng: &mut UnitRng) -> Self::Output;
    fn gather(
        context: &Self::Context,
        outputs: Vec<Self::Output>,
        artifacts: &mut Artifacts,
        out: &mut StageOutput,
    );
    /// Whether the stage runs in rounds: after each round is gathered, the
    /// pipeline asks `again` and, while it answers true, prepares and runs
    /// the stage once more from the updated artifacts (a data-dependent
    /// loop, like a Snakemake checkpoint). A stage that repeats must bound
    /// its own rounds (e.g. a manifest limit it keeps in its artifacts).
    const REPEATS: bool = false;
    fn again(_artifacts: &Artifacts) -> bool {
        false
    }
}

/// The seed of round `round`'s unit RNGs under the run's `seed`: the seed
/// itself for round 1 (a stage's only round, for stages that do not
/// repeat), a stable mix of both for later rounds.
pub fn round_seed(seed: u64, round: u32) -> u64 {
    if round <= 1 {
        return seed;
    }
    // SplitMix64's finaliser over the seed and the round.
    let mut z = seed ^ u64::from(round).wrapping_mul(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

fn config() -> impl bincode::config::Config {
    bincode::config::standard()
}

pub fn encode<T: Serialize>(value: &T) -> Vec<u8> {
    // Encoding plain data into a Vec cannot fail.
    bincode::serde::encode_to_vec(value, config()).expect("bincode encoding of plain data")
}

pub fn decode<T: DeserializeOwned>(
    stage: StageKey,
    what: &'static str,
    bytes: &[u8],
) -> Result<T, DecodeError> {
    bincode::serde::decode_from_slice(bytes, config())
        .map(|(v, _)| v)
        .map_err(|source| DecodeError {
            stage,
            what,
            source,
        })
}

struct Erased<T>(std::marker::PhantomData<fn() -> T>);

struct Runner<T: TypedStage> {
    context: T::Context,
    seed: u64,
}

impl<T: TypedStage> UnitRunner for Runner<T> {
    fn run(&self, unit: u64) -> Vec<u8> {
        let mut rng = model::base::rng::unit_rng(self.seed, T::KEY.experiment, T::KEY.stage, unit);
        encode(&T::run_unit(&self.context, unit, &mut rng))
    }
}

impl<T: TypedStage> Stage for Erased<T> {
    fn key(&self) -> StageKey {
        T::KEY
    }
    fn inputs_type(&self) -> std::any::TypeId {
        std::any::TypeId::of::<T::Inputs>()
    }
    fn prepare(&self, inputs: &dyn Any, artifacts: &Artifacts) -> Prepared {
        let inputs = inputs
            .downcast_ref::<T::Inputs>()
            .unwrap_or_else(|| panic!("stage {} was handed another experiment's inputs", T::KEY));
        let context = T::prepare(inputs, artifacts);
        Prepared {
            units: T::units(&context),
            context: encode(&context),
        }
    }
    fn load(&self, context: &[u8], seed: u64) -> Result<Box<dyn UnitRunner>, DecodeError> {
        let context = decode(T::KEY, "context", context)?;
        Ok(Box::new(Runner::<T> { context, seed }))
    }
    fn gather(
        &self,
        context: &[u8],
        outputs: &[Vec<u8>],
        artifacts: &mut Artifacts,
        out: &mut StageOutput,
    ) -> Result<(), DecodeError> {
        let context = decode(T::KEY, "context", context)?;
        let outputs = outputs
            .iter()
            .map(|o| decode(T::KEY, "unit output", o))
            .collect::<Result<Vec<T::Output>, _>>()?;
        T::gather(&context, outputs, artifacts, out);
        Ok(())
    }
    fn repeats(&self) -> bool {
        T::REPEATS
    }
    fn again(&self, artifacts: &Artifacts) -> bool {
        T::REPEATS && T::again(artifacts)
    }
}

/// Erases a typed stage for the pipeline's catalogue.
pub const fn erase<T: TypedStage>() -> &'static dyn Stage {
    &Erased::<T>(std::marker::PhantomData)
}

/// An experiment: a named sequence of stages with prerequisites.
#[derive(Clone, Copy)]
pub struct Experiment {
    /// The name used in manifests, `--only` and metric keys.
    pub name: &'static str,
    /// Thesis section(s) it reproduces, e.g. "5.3.1".
    pub section: &'static str,
    /// Experiments whose artifacts this one reads.
    pub requires: &'static [&'static str],
    pub stages: &'static [&'static dyn Stage],
    /// How it is computed and how it departs from the thesis (for report.md).
    pub method: &'static str,
}

impl std::fmt::Debug for Experiment {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Experiment")
            .field("name", &self.name)
            .finish_non_exhaustive()
    }
}
