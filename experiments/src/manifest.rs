//! The manifest: every parameter of a run, with the thesis's values as
//! defaults. Parsing from TOML happens at the edge (the coordinator); this
//! module only defines the data and checks its ranges.

use serde::{Deserialize, Serialize};

use crate::ch5::{
    lookup_table::LookupTableParams, operator_subspaces::OperatorSubspacesParams,
    survival_time::SurvivalTimeParams,
};
use crate::ch6::{
    search::SearchParams,
    start_positions::StartPositionsParams,
    step_search::{StepSearchParams, default_searches},
};
use crate::model::ModelParams;
use crate::space::{EnvironmentParams, RandomStateParams};
use std::collections::BTreeMap;

/// The default manifest, `thesis`: runs every implemented experiment.
pub const THESIS: &str = include_str!("../manifests/thesis.toml");

/// The embedded manifests by name.
pub const EMBEDDED: &[(&str, &str)] = &[("thesis", THESIS)];

/// A whole run's parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub struct Manifest {
    /// Seeds every unit's RNG, with the experiment, stage and unit index.
    pub seed: u64,
    /// Experiments to run; empty runs all (the CLI's `--only` overrides it).
    #[serde(default)]
    pub experiments: Vec<String>,
    #[serde(default)]
    pub model: ModelParams,
    #[serde(default)]
    pub random_states: RandomStateParams,
    #[serde(default)]
    pub environment: EnvironmentParams,
    #[serde(default)]
    pub farm: FarmParams,
    #[serde(default)]
    pub operator_subspaces: OperatorSubspacesParams,
    #[serde(default)]
    pub lookup_table: LookupTableParams,
    #[serde(default)]
    pub survival_time: SurvivalTimeParams,
    #[serde(default)]
    pub start_positions: StartPositionsParams,
    /// Named searches (6.2.4): the thesis's and gaitfarm's by default.
    #[serde(default = "default_searches")]
    pub searches: BTreeMap<String, SearchParams>,
    #[serde(default)]
    pub step_search: StepSearchParams,
    #[serde(default)]
    pub weightings: crate::ch6::weightings::WeightingsParams,
    #[serde(default)]
    pub model_sweep: crate::ch6::model_sweep::ModelSweepParams,
    #[serde(default)]
    pub gait_discovery: crate::ch6::gait_discovery::GaitDiscoveryParams,
    #[serde(default)]
    pub linearise: crate::ch6::linearise::LineariseParams,
    #[serde(default)]
    pub interleave: crate::ch6::interleave::InterleaveParams,
    #[serde(default)]
    pub turning: crate::ch6::turning::TurningParams,
    #[serde(default)]
    pub gait_switching: crate::ch6::gait_switching::GaitSwitchingParams,
    #[serde(default)]
    pub control: crate::ch7::study::ControlParams,
    #[serde(default)]
    pub inertial_control: crate::ch7::inertial_control::InertialControlParams,
    #[serde(default)]
    pub positional_control: crate::ch7::positional_control::PositionalControlParams,
    #[serde(default)]
    pub robustness: crate::ch7::robustness::RobustnessParams,
    #[serde(default)]
    pub gaitfarm_control: crate::ch7::step_feedback::GaitfarmControlParams,
}

/// How work is spread over workers. None of it changes any result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case", default)]
pub struct FarmParams {
    /// Units per batch sent to a worker; 0 chooses automatically.
    pub batch_size: u64,
    /// Batches kept in flight per worker, so a worker never waits.
    pub batches_in_flight: u64,
    /// Seconds a unit may take before its worker counts as hung and is
    /// replaced; a batch of n units may take n times this.
    pub unit_deadline_s: f64,
}

impl Default for FarmParams {
    fn default() -> Self {
        FarmParams {
            batch_size: 0,
            batches_in_flight: 2,
            unit_deadline_s: 60.0,
        }
    }
}

/// A value out of range: `path` is the dotted TOML path of the field.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{path}: {message}")]
pub struct Invalid {
    pub path: String,
    pub message: String,
}

/// Collects range checks with their paths.
#[derive(Debug, Default)]
pub struct Checker {
    prefix: String,
    errors: Vec<Invalid>,
}

impl Checker {
    pub fn section(&mut self, name: &str, f: impl FnOnce(&mut Checker)) {
        let saved = std::mem::replace(&mut self.prefix, name.to_owned());
        f(self);
        self.prefix = saved;
    }
    fn fail(&mut self, field: &str, message: String) {
        let path = if self.prefix.is_empty() {
            field.to_owned()
        } else {
            format!("{}.{field}", self.prefix)
        };
        self.errors.push(Invalid { path, message });
    }
    /// A finite number within `[lo, hi]`.
    pub fn real(&mut self, field: &str, v: f64, lo: f64, hi: f64) {
        if !v.is_finite() || v < lo || v > hi {
            self.fail(
                field,
                format!("must be a finite number in [{lo}, {hi}], got {v}"),
            );
        }
    }
    /// A count within `[lo, hi]` (the upper bound keeps runs within memory and time).
    pub fn count(&mut self, field: &str, v: u64, lo: u64, hi: u64) {
        if v < lo || v > hi {
            self.fail(
                field,
                format!("must be an integer in [{lo}, {hi}], got {v}"),
            );
        }
    }
    /// A non-empty interval `[lo, hi]` inside `[min, max]`.
    pub fn interval(&mut self, field: &str, v: [f64; 2], min: f64, max: f64) {
        if !(v[0].is_finite() && v[1].is_finite()) || v[0] > v[1] || v[0] < min || v[1] > max {
            self.fail(
                field,
                format!(
                    "must be an interval [lo, hi] with {min} <= lo <= hi <= {max}, got [{}, {}]",
                    v[0], v[1]
                ),
            );
        }
    }
    pub fn custom(&mut self, field: &str, ok: bool, message: &str) {
        if !ok {
            self.fail(field, message.to_owned());
        }
    }
}

impl Manifest {
    /// The first out-of-range value, if any.
    pub fn validate(&self) -> Result<(), Invalid> {
        let mut c = Checker::default();
        for (i, name) in self.experiments.iter().enumerate() {
            c.custom(
                &format!("experiments[{i}]"),
                crate::pipeline::experiment(name).is_some(),
                &format!("unknown experiment `{name}` (see `gaitfarm stages`)"),
            );
        }
        c.section("model", |c| self.model.check(c));
        c.section("random-states", |c| self.random_states.check(c));
        c.section("environment", |c| self.environment.check(c));
        c.section("farm", |c| {
            c.count("batch-size", self.farm.batch_size, 0, 1_000_000);
            c.count("batches-in-flight", self.farm.batches_in_flight, 1, 64);
            c.real("unit-deadline-s", self.farm.unit_deadline_s, 0.01, 86_400.0);
        });
        c.section("operator-subspaces", |c| self.operator_subspaces.check(c));
        c.section("lookup-table", |c| self.lookup_table.check(c));
        c.section("survival-time", |c| self.survival_time.check(c));
        c.section("start-positions", |c| self.start_positions.check(c));
        for (name, s) in &self.searches {
            c.section(&format!("searches.{name}"), |c| s.check(c));
        }
        c.section("step-search", |c| self.step_search.check(c, &self.searches));
        c.section("weightings", |c| self.weightings.check(c, &self.searches));
        c.section("model-sweep", |c| self.model_sweep.check(c, &self.searches));
        c.section("gait-discovery", |c| {
            self.gait_discovery.check(c, &self.step_search.searches)
        });
        c.section("linearise", |c| self.linearise.check(c));
        c.section("interleave", |c| self.interleave.check(c, &self.searches));
        c.section("turning", |c| self.turning.check(c, &self.searches));
        c.section("gait-switching", |c| {
            self.gait_switching.check(c, &self.searches)
        });
        c.section("control", |c| self.control.check(c, &self.searches));
        c.section("inertial-control", |c| self.inertial_control.check(c));
        c.section("positional-control", |c| self.positional_control.check(c));
        c.section("robustness", |c| self.robustness.check(c));
        c.section("gaitfarm-control", |c| self.gaitfarm_control.check(c));
        match c.errors.into_iter().next() {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_embedded_manifest_parses_and_validates() {
        let m: Manifest = toml::from_str(THESIS).unwrap();
        m.validate().unwrap();
    }

    /// The embedded manifest spells out every default, so what
    /// `gaitfarm manifest show` prints is what an empty manifest runs.
    #[test]
    fn the_embedded_manifest_is_the_defaults_spelled_out() {
        let spelled: Manifest = toml::from_str(THESIS).unwrap();
        let defaults: Manifest = toml::from_str("seed = 1991").unwrap();
        assert_eq!(spelled, defaults);
    }

    #[test]
    fn an_out_of_range_value_is_named_by_its_path() {
        let mut m: Manifest = toml::from_str(THESIS).unwrap();
        m.model.contact.max_sink_m = f64::NAN;
        assert_eq!(m.validate().unwrap_err().path, "model.contact.max-sink-m");
    }
}
