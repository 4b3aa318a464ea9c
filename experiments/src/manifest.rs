//! The manifest: every parameter of a run, with the thesis's values as
//! defaults. Parsing from TOML happens at the edge (the coordinator); this
//! module only defines the data and checks its ranges.

use serde::{Deserialize, Serialize};

use ch5::{
    lookup_table::LookupTableParams, operator_subspaces::OperatorSubspacesParams,
    survival_time::SurvivalTimeParams,
};
use ch6::step_search::StepSearchParams;
use model::ModelParams;
use model::base::check::Checker;
pub use model::base::check::Invalid;
use model::space::{EnvironmentParams, RandomStateParams};
use skills::search::{SearchParams, default_searches};
use skills::starts::StartPositionsParams;
use std::collections::BTreeMap;

/// The default manifest, `thesis`: runs every implemented experiment.
pub const THESIS: &str = include_str!("../manifests/thesis.toml");

/// gaitfarm's sweep of chapter 10's failure rate (10,000 courses).
pub const COURSES_SWEEP: &str = include_str!("../manifests/courses-sweep.toml");

/// 10.2's rough terrain in a larger sample: 200 surfaces, both walkers.
pub const ROUGH_TERRAIN_200: &str = include_str!("../manifests/rough-terrain-200.toml");

/// The embedded manifests by name.
pub const EMBEDDED: &[(&str, &str)] = &[
    ("thesis", THESIS),
    ("courses-sweep", COURSES_SWEEP),
    ("rough-terrain-200", ROUGH_TERRAIN_200),
];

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
    /// The hidden `diagnostics` experiment's parameters (farm tests only;
    /// left out of the resolved manifest while they are the defaults).
    #[serde(default, skip_serializing_if = "DiagnosticsParams::is_default")]
    pub diagnostics: DiagnosticsParams,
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
    pub weightings: ch6::weightings::WeightingsParams,
    #[serde(default)]
    pub model_sweep: ch6::model_sweep::ModelSweepParams,
    #[serde(default)]
    pub gait_discovery: ch6::gait_discovery::GaitDiscoveryParams,
    #[serde(default)]
    pub linearise: ch6::linearise::LineariseParams,
    #[serde(default)]
    pub interleave: ch6::interleave::InterleaveParams,
    #[serde(default)]
    pub turning: ch6::turning::TurningParams,
    #[serde(default)]
    pub gait_switching: ch6::gait_switching::GaitSwitchingParams,
    #[serde(default)]
    pub control: ch7::study::ControlParams,
    #[serde(default)]
    pub inertial_control: ch7::inertial_control::InertialControlParams,
    #[serde(default)]
    pub positional_control: skills::control::positional::PositionalControlParams,
    #[serde(default)]
    pub robustness: ch7::robustness::RobustnessParams,
    #[serde(default)]
    pub qualitative: ch8::qualitative::QualitativeParams,
    #[serde(default)]
    pub gaitfarm_control: skills::step_feedback::GaitfarmControlParams,
    #[serde(default)]
    pub virtual_evaluation: ch9::virtual_evaluation::VirtualEvaluationParams,
    #[serde(default)]
    pub terrain_walker: skills::obstacle_walk::AheadParams,
    #[serde(default)]
    pub random_courses: ch10::random_courses::RandomCoursesParams,
    #[serde(default)]
    pub rough_terrain: ch10::random_courses::RoughTerrainParams,
    #[serde(default)]
    pub course_sweep: ch10::course_sweep::CourseSweepParams,
}

model::params! {
    /// How work is spread over workers. None of it changes any result.
    pub struct FarmParams {
        /// Units per batch sent to a worker; 0 chooses automatically.
        batch_size: u64 = 0, count(0, 1_000_000);
        /// Batches kept in flight per worker, so a worker never waits.
        batches_in_flight: u64 = 2, count(1, 64);
        /// Seconds a worker holding work may go without sending a result
        /// before it counts as hung and is replaced (workers stream each
        /// unit's output, so this is also the longest a unit may take).
        unit_deadline_s: f64 = 60.0, real(0.01, 86_400.0);
    }
}

/// `[diagnostics]`: parameters of the hidden `diagnostics` experiment.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case", default)]
pub struct DiagnosticsParams {
    pub converge: stage::diagnostics::ConvergeParams,
}

impl DiagnosticsParams {
    fn is_default(&self) -> bool {
        *self == DiagnosticsParams::default()
    }
}

impl Manifest {
    /// The first out-of-range value, if any; `known` tells the experiment
    /// names that exist (`catalog::validate` passes the catalogue's).
    pub fn validate(&self, known: impl Fn(&str) -> bool) -> Result<(), Invalid> {
        let mut c = Checker::default();
        for (i, name) in self.experiments.iter().enumerate() {
            c.custom(
                &format!("experiments[{i}]"),
                known(name),
                &format!("unknown experiment `{name}` (see `gaitfarm stages`)"),
            );
        }
        c.section("model", |c| self.model.check(c));
        c.section("random-states", |c| self.random_states.check(c));
        c.section("environment", |c| self.environment.check(c));
        c.section("farm", |c| self.farm.check(c));
        c.section("diagnostics.converge", |c| {
            self.diagnostics.converge.check(c)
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
        c.section("qualitative", |c| self.qualitative.check(c, &self.searches));
        c.section("gaitfarm-control", |c| self.gaitfarm_control.check(c));
        c.section("virtual-evaluation", |c| {
            self.virtual_evaluation.check(c, &self.searches)
        });
        c.section("terrain-walker", |c| {
            self.terrain_walker.check(c, &self.searches)
        });
        c.section("random-courses", |c| {
            self.random_courses.check(c, &self.searches)
        });
        c.section("rough-terrain", |c| self.rough_terrain.check(c));
        c.section("course-sweep", |c| self.course_sweep.check(c));
        match c.into_errors().into_iter().next() {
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
        crate::catalog::validate(&m).unwrap();
    }

    /// The embedded manifest spells out every default, so what
    /// `gaitfarm manifest show` prints is what an empty manifest runs.
    #[test]
    fn the_embedded_manifest_is_the_defaults_spelled_out() {
        let spelled: Manifest = toml::from_str(THESIS).unwrap();
        let defaults: Manifest = toml::from_str("seed = 1991").unwrap();
        assert_eq!(spelled, defaults);
    }

    /// ... and it names every parameter the declarations give: its keys
    /// are exactly the resolved defaults' keys, section by section.
    #[test]
    fn the_embedded_manifest_names_every_declared_parameter() {
        fn keys(prefix: &str, v: &toml::Value, out: &mut Vec<String>) {
            if let toml::Value::Table(t) = v {
                for (k, v) in t {
                    let path = format!("{prefix}{k}");
                    keys(&format!("{path}."), v, out);
                    out.push(path);
                }
            }
        }
        let spelled: toml::Value = toml::from_str(THESIS).unwrap();
        let defaults: Manifest = toml::from_str("seed = 1991").unwrap();
        let resolved: toml::Value = toml::Value::try_from(&defaults).unwrap();
        let (mut a, mut b) = (Vec::new(), Vec::new());
        keys("", &spelled, &mut a);
        keys("", &resolved, &mut b);
        a.sort();
        b.sort();
        let missing: Vec<_> = b.iter().filter(|k| !a.contains(k)).collect();
        let extra: Vec<_> = a.iter().filter(|k| !b.contains(k)).collect();
        assert!(
            missing.is_empty() && extra.is_empty(),
            "thesis.toml lacks {missing:?} and has undeclared {extra:?}"
        );
    }

    /// The shipped sweep parses, validates and walks 10,000 courses.
    #[test]
    fn the_courses_sweep_manifest_walks_ten_thousand_courses() {
        let m: Manifest = toml::from_str(COURSES_SWEEP).unwrap();
        crate::catalog::validate(&m).unwrap();
        let s = &m.course_sweep;
        assert_eq!(s.courses * s.points().len() as u64, 10_000);
        assert_eq!(m.experiments, ["course-sweep"]);
    }

    #[test]
    fn the_rough_terrain_manifest_walks_200_surfaces_and_is_otherwise_the_default() {
        let m: Manifest = toml::from_str(ROUGH_TERRAIN_200).unwrap();
        crate::catalog::validate(&m).unwrap();
        assert_eq!(m.rough_terrain.surfaces, 200);
        assert_eq!(m.experiments, ["rough-terrain"]);
        let defaults: Manifest = toml::from_str("seed = 1991").unwrap();
        assert_eq!(
            m.rough_terrain.max_gradient,
            defaults.rough_terrain.max_gradient
        );
    }

    #[test]
    fn an_out_of_range_value_is_named_by_its_path() {
        let mut m: Manifest = toml::from_str(THESIS).unwrap();
        m.model.contact.max_sink_m = f64::NAN;
        assert_eq!(
            crate::catalog::validate(&m).unwrap_err().path,
            "model.contact.max-sink-m"
        );
    }
}
