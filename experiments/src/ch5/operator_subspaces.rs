//! stub
use serde::{Deserialize, Serialize};
use crate::manifest::Checker;
use crate::pipeline::Experiment;

#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case", default)]
pub struct OperatorSubspacesParams {}
impl OperatorSubspacesParams {
    pub(crate) fn check(&self, _c: &mut Checker) {}
}
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Subspaces {}
pub const EXPERIMENT: Experiment = Experiment { name: "operator-subspaces", section: "5", requires: &[], stages: &[], method: "" };
