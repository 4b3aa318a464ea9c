//! Experiments as stages of a pipeline.
//!
//! A [`Stage`] turns the manifest and the artifacts of earlier stages into a
//! *context* and a number of *units*; each unit is computed independently
//! (in-process or in a worker) from the context, its index and its own RNG;
//! the coordinator then *gathers* the unit outputs, in unit order, into
//! tables, metrics, figures and new [`Artifacts`] for later stages.
//!
//! Contexts and outputs cross process boundaries as bincode bytes, and the
//! in-process executor uses the very same bytes, so both paths compute the
//! same results by construction.

use serde::{Serialize, de::DeserializeOwned};

use crate::{Manifest, rng::UnitRng};

pub use crate::ch5::artifacts::Artifacts;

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
    /// Builds the context from the manifest and earlier stages' artifacts.
    fn prepare(&self, manifest: &Manifest, artifacts: &Artifacts) -> Prepared;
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
}

/// The typed form of a [`Stage`]; [`erase`] adapts it.
pub trait TypedStage: Send + Sync + 'static {
    type Context: Serialize + DeserializeOwned + Send + Sync + 'static;
    type Output: Serialize + DeserializeOwned + Send + 'static;
    const KEY: StageKey;
    fn prepare(manifest: &Manifest, artifacts: &Artifacts) -> Self::Context;
    fn units(context: &Self::Context) -> u64;
    fn run_unit(context: &Self::Context, unit: u64, rng: &mut UnitRng) -> Self::Output;
    fn gather(
        context: &Self::Context,
        outputs: Vec<Self::Output>,
        artifacts: &mut Artifacts,
        out: &mut StageOutput,
    );
}

fn config() -> impl bincode::config::Config {
    bincode::config::standard()
}

pub(crate) fn encode<T: Serialize>(value: &T) -> Vec<u8> {
    // Encoding plain data into a Vec cannot fail.
    bincode::serde::encode_to_vec(value, config()).expect("bincode encoding of plain data")
}

pub(crate) fn decode<T: DeserializeOwned>(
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
        let mut rng = crate::rng::unit_rng(self.seed, T::KEY.experiment, T::KEY.stage, unit);
        encode(&T::run_unit(&self.context, unit, &mut rng))
    }
}

impl<T: TypedStage> Stage for Erased<T> {
    fn key(&self) -> StageKey {
        T::KEY
    }
    fn prepare(&self, manifest: &Manifest, artifacts: &Artifacts) -> Prepared {
        let context = T::prepare(manifest, artifacts);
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

/// Every experiment, in pipeline order (prerequisites first).
pub fn catalog() -> &'static [Experiment] {
    static CATALOG: std::sync::OnceLock<Vec<Experiment>> = std::sync::OnceLock::new();
    CATALOG.get_or_init(|| {
        [
            crate::ch5::EXPERIMENTS,
            crate::ch6::EXPERIMENTS,
            crate::ch7::EXPERIMENTS,
            crate::ch8::EXPERIMENTS,
        ]
        .concat()
    })
}

/// Looks up an experiment by name.
pub fn experiment(name: &str) -> Option<&'static Experiment> {
    catalog().iter().find(|e| e.name == name)
}

/// Looks up a stage by its `experiment/stage` name (what workers receive).
pub fn stage(key: &str) -> Option<&'static dyn Stage> {
    catalog()
        .iter()
        .flat_map(|e| e.stages.iter().copied())
        .chain(diagnostics::STAGES.iter().copied())
        .find(|s| s.key().to_string() == key)
}

/// The experiments to run for `only` (all when empty), with their
/// prerequisites, in pipeline order. Unknown names are returned as errors.
pub fn select(only: &[String]) -> Result<Vec<&'static Experiment>, String> {
    if let Some(bad) = only.iter().find(|n| experiment(n).is_none()) {
        return Err(bad.clone());
    }
    let mut wanted: Vec<&str> = only.iter().map(String::as_str).collect();
    if wanted.is_empty() {
        wanted = catalog().iter().map(|e| e.name).collect();
    }
    // Close over prerequisites.
    let mut i = 0;
    while i < wanted.len() {
        let e = experiment(wanted[i]).expect("checked above");
        for r in e.requires {
            if !wanted.contains(r) {
                wanted.push(r);
            }
        }
        i += 1;
    }
    Ok(catalog()
        .iter()
        .filter(|e| wanted.contains(&e.name))
        .collect())
}

/// A cell of a results table.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    Int(i64),
    Float(f64),
    Text(String),
}

impl std::fmt::Display for Value {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Value::Int(v) => write!(f, "{v}"),
            // Shortest representation that round-trips: deterministic.
            Value::Float(v) => write!(f, "{v}"),
            Value::Text(v) => f.write_str(v),
        }
    }
}

impl From<f64> for Value {
    fn from(v: f64) -> Self {
        Value::Float(v)
    }
}
impl From<i64> for Value {
    fn from(v: i64) -> Self {
        Value::Int(v)
    }
}
impl From<u64> for Value {
    fn from(v: u64) -> Self {
        Value::Int(v as i64)
    }
}
impl From<usize> for Value {
    fn from(v: usize) -> Self {
        Value::Int(v as i64)
    }
}
impl From<&str> for Value {
    fn from(v: &str) -> Self {
        Value::Text(v.to_owned())
    }
}
impl From<String> for Value {
    fn from(v: String) -> Self {
        Value::Text(v)
    }
}

/// A tidy table: one observation per row, units in column names.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// File stem: written as `<name>.csv`.
    pub name: String,
    pub columns: Vec<String>,
    pub rows: Vec<Vec<Value>>,
}

impl Table {
    pub fn new(name: impl Into<String>, columns: &[&str]) -> Self {
        Table {
            name: name.into(),
            columns: columns.iter().map(|c| (*c).to_owned()).collect(),
            rows: Vec::new(),
        }
    }
    pub fn push(&mut self, row: Vec<Value>) {
        debug_assert_eq!(
            row.len(),
            self.columns.len(),
            "row width of table {}",
            self.name
        );
        self.rows.push(row);
    }
}

/// A headline number beside the thesis's.
#[derive(Debug, Clone, PartialEq)]
pub struct Metric {
    pub experiment: &'static str,
    /// The part of the THESIS_MAP.md key after `experiment/`.
    pub metric: &'static str,
    pub thesis: crate::thesis::ThesisValue,
    pub measured: f64,
}

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SeriesStyle {
    Line,
    Dashed,
    /// Filled circles.
    Points,
    /// Filled squares (figure 6.15's boxes).
    Squares,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// The legend's entry; an empty label has none.
    pub label: String,
    pub style: SeriesStyle,
    pub points: Vec<(f64, f64)>,
}

/// A figure to draw (the coordinator renders it as SVG).
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// File stem: written as `figures/<name>.svg`.
    pub name: String,
    /// Caption, naming the thesis figure it reproduces.
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series>,
}

/// What gathering a stage produces for the output directory.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct StageOutput {
    pub tables: Vec<Table>,
    pub metrics: Vec<Metric>,
    pub figures: Vec<Figure>,
    /// Paragraphs for report.md about what this run found.
    pub notes: Vec<String>,
    /// Whole files for the run directory (the gait library); a later
    /// stage's document replaces an earlier one of the same name.
    pub documents: Vec<Document>,
}

/// A file of the run directory that is neither a table nor a figure.
#[derive(Debug, Clone, PartialEq)]
pub struct Document {
    /// A plain file name, e.g. `gaits.toml`.
    pub name: String,
    pub text: String,
}

/// Stages that are not science: for testing and benchmarking the farm.
pub mod diagnostics {
    use serde::{Deserialize, Serialize};

    use super::{Artifacts, StageKey, StageOutput, TypedStage};
    use crate::{Manifest, rng::UnitRng};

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
        type Context = EchoContext;
        type Output = (u64, Vec<u8>);
        const KEY: StageKey = StageKey {
            experiment: "diagnostics",
            stage: "echo",
        };
        fn prepare(_: &Manifest, _: &Artifacts) -> EchoContext {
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
        fn gather(_: &EchoContext, _: Vec<(u64, Vec<u8>)>, _: &mut Artifacts, _: &mut StageOutput) {
        }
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
        type Context = FaultyContext;
        type Output = (u64, Vec<u8>);
        const KEY: StageKey = StageKey {
            experiment: "diagnostics",
            stage: "faulty",
        };
        fn prepare(m: &Manifest, a: &Artifacts) -> FaultyContext {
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
        fn gather(
            _: &FaultyContext,
            _: Vec<(u64, Vec<u8>)>,
            _: &mut Artifacts,
            _: &mut StageOutput,
        ) {
        }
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
}
