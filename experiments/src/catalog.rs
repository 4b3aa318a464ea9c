//! The catalogue: every experiment in pipeline order, each with the inputs
//! it reads of the manifest. This is the top of the crate: it knows every
//! chapter and the manifest, and nothing below it knows the catalogue.

use std::any::Any;

use crate::manifest::Manifest;
use stage::{Artifacts, Experiment, Prepared, Stage, diagnostics};

/// An experiment's own inputs, built from the manifest.
trait FromManifest: Any + Send + Sync {
    fn from_manifest(m: &Manifest) -> Self;
}

/// `inputs!(Type { field, ... })`: `Type` copies those manifest fields.
macro_rules! inputs {
    ($($ty:path { $($field:ident),* $(,)? })*) => {$(
        impl FromManifest for $ty {
            fn from_manifest(m: &Manifest) -> Self {
                Self { $($field: m.$field.clone()),* }
            }
        }
    )*};
}

inputs! {
    ch5::operator_subspaces::Inputs { model, random_states, environment, operator_subspaces }
    ch5::lookup_table::Inputs { model, random_states, environment, lookup_table }
    ch5::survival_time::Inputs { model, random_states, environment, survival_time }
    ch6::start_positions::Inputs { model, start_positions }
    ch6::step_search::Inputs { model, searches, step_search }
    ch6::weightings::Inputs { model, searches, weightings }
    ch6::model_sweep::Inputs { model, searches, model_sweep }
    ch6::gait_discovery::Inputs { model, searches, step_search, gait_discovery }
    ch6::linearise::Inputs { model, linearise }
    ch6::interleave::Inputs { model, searches, interleave }
    ch6::turning::Inputs { model, searches, turning }
    ch6::gait_switching::Inputs { model, searches, gait_switching }
    ch7::study::StudyInputs { model, searches, control }
    ch7::robustness::Inputs { model, searches, control, robustness, inertial_control, positional_control, gaitfarm_control }
    ch8::qualitative::Inputs { model, searches, qualitative, gaitfarm_control }
    ch9::virtual_evaluation::Inputs { model, searches, virtual_evaluation, gaitfarm_control, terrain_walker }
    ch10::random_courses::Inputs { model, searches, random_courses, rough_terrain, terrain_walker }
    ch10::course_sweep::Inputs { model, searches, random_courses, course_sweep, terrain_walker }
}

impl FromManifest for ch7::inertial_control::Inputs {
    fn from_manifest(m: &Manifest) -> Self {
        Self {
            study: FromManifest::from_manifest(m),
            inertial_control: m.inertial_control.clone(),
        }
    }
}

impl FromManifest for ch7::positional_control::Inputs {
    fn from_manifest(m: &Manifest) -> Self {
        Self {
            study: FromManifest::from_manifest(m),
            random_states: m.random_states.clone(),
            environment: m.environment.clone(),
            positional_control: m.positional_control.clone(),
        }
    }
}

impl FromManifest for ch7::gaitfarm_control::Inputs {
    fn from_manifest(m: &Manifest) -> Self {
        Self {
            study: FromManifest::from_manifest(m),
            gaitfarm_control: m.gaitfarm_control.clone(),
            inertial_control: m.inertial_control.clone(),
            positional_control: m.positional_control.clone(),
            robustness: m.robustness.clone(),
        }
    }
}

/// An experiment and how its inputs are built.
struct Entry {
    experiment: Experiment,
    inputs: fn(&Manifest) -> Box<dyn Any + Send + Sync>,
}

fn boxed<I: FromManifest>(m: &Manifest) -> Box<dyn Any + Send + Sync> {
    Box::new(I::from_manifest(m))
}

const fn entry<I: FromManifest>(experiment: Experiment) -> Entry {
    Entry {
        experiment,
        inputs: boxed::<I>,
    }
}

/// Every experiment with its inputs, in pipeline order (prerequisites first).
const ENTRIES: &[Entry] = &[
    entry::<ch5::operator_subspaces::Inputs>(ch5::operator_subspaces::EXPERIMENT),
    entry::<ch5::lookup_table::Inputs>(ch5::lookup_table::EXPERIMENT),
    entry::<ch5::survival_time::Inputs>(ch5::survival_time::EXPERIMENT),
    entry::<ch6::start_positions::Inputs>(ch6::start_positions::EXPERIMENT),
    entry::<ch6::step_search::Inputs>(ch6::step_search::EXPERIMENT),
    entry::<ch6::weightings::Inputs>(ch6::weightings::EXPERIMENT),
    entry::<ch6::model_sweep::Inputs>(ch6::model_sweep::EXPERIMENT),
    entry::<ch6::gait_discovery::Inputs>(ch6::gait_discovery::EXPERIMENT),
    entry::<ch6::linearise::Inputs>(ch6::linearise::EXPERIMENT),
    entry::<ch6::interleave::Inputs>(ch6::interleave::EXPERIMENT),
    entry::<ch6::turning::Inputs>(ch6::turning::EXPERIMENT),
    entry::<ch6::gait_switching::Inputs>(ch6::gait_switching::EXPERIMENT),
    entry::<ch7::inertial_control::Inputs>(ch7::inertial_control::EXPERIMENT),
    entry::<ch7::positional_control::Inputs>(ch7::positional_control::EXPERIMENT),
    // Chapter 8 before gaitfarm's controller, which designs one for the gait
    // chapters 8-10 walk too when the run has chapter 8.
    entry::<ch8::qualitative::Inputs>(ch8::qualitative::EXPERIMENT),
    entry::<ch7::gaitfarm_control::Inputs>(ch7::gaitfarm_control::EXPERIMENT),
    entry::<ch7::robustness::Inputs>(ch7::robustness::EXPERIMENT),
    entry::<ch9::virtual_evaluation::Inputs>(ch9::virtual_evaluation::EXPERIMENT),
    entry::<ch10::random_courses::Inputs>(ch10::random_courses::EXPERIMENT),
    entry::<ch10::random_courses::Inputs>(ch10::random_courses::ROUGH_EXPERIMENT),
    entry::<ch10::course_sweep::Inputs>(ch10::course_sweep::EXPERIMENT),
];

/// Every experiment, in pipeline order (prerequisites first).
pub fn catalog() -> &'static [Experiment] {
    static CATALOG: std::sync::OnceLock<Vec<Experiment>> = std::sync::OnceLock::new();
    CATALOG.get_or_init(|| ENTRIES.iter().map(|e| e.experiment).collect())
}

/// Prepares `stage` of `experiment` from the manifest (through the
/// experiment's own inputs) and the artifacts of earlier stages.
pub fn prepare(
    experiment: &Experiment,
    stage: &dyn Stage,
    manifest: &Manifest,
    artifacts: &Artifacts,
) -> Prepared {
    let entry = ENTRIES
        .iter()
        .find(|e| e.experiment.name == experiment.name)
        .unwrap_or_else(|| panic!("experiment `{}` is not in the catalogue", experiment.name));
    stage.prepare(&*(entry.inputs)(manifest), artifacts)
}

/// Looks up an experiment by name.
pub fn experiment(name: &str) -> Option<&'static Experiment> {
    catalog().iter().find(|e| e.name == name)
}

/// Checks `manifest`: its experiments are the catalogue's (or the hidden
/// `diagnostics`), its values in range; the first problem, if any.
pub fn validate(manifest: &Manifest) -> Result<(), crate::manifest::Invalid> {
    manifest.validate(|name| experiment(name).is_some() || name == diagnostics::EXPERIMENT.name)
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

#[cfg(test)]
mod tests {
    use super::*;

    /// Every stage is handed inputs of the type it expects (a mismatch
    /// would panic at `prepare`), and the inputs the chapters' tests build
    /// by `Default` are the thesis's manifest.
    #[test]
    fn each_experiment_builds_the_inputs_its_stages_read() {
        let m: Manifest = toml::from_str(crate::manifest::THESIS).unwrap();
        for e in ENTRIES {
            let inputs = (e.inputs)(&m);
            for s in e.experiment.stages {
                assert_eq!((*inputs).type_id(), s.inputs_type(), "stage {}", s.key());
            }
        }
        fn thesis<I: FromManifest + Default + PartialEq + std::fmt::Debug>(m: &Manifest) {
            assert_eq!(I::from_manifest(m), I::default());
        }
        thesis::<ch5::operator_subspaces::Inputs>(&m);
        thesis::<ch5::lookup_table::Inputs>(&m);
        thesis::<ch5::survival_time::Inputs>(&m);
        thesis::<ch7::inertial_control::Inputs>(&m);
        thesis::<ch7::positional_control::Inputs>(&m);
        thesis::<ch9::virtual_evaluation::Inputs>(&m);
        thesis::<ch10::random_courses::Inputs>(&m);
        thesis::<ch10::course_sweep::Inputs>(&m);
    }
}
