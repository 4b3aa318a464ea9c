//! 7.1: inertial control — the five angles, corrected from the 5.3.2
//! look-up table.

use serde::{Deserialize, Serialize};

use super::study::{Kind, Procedure, Starts, Trajectories};
use skills::control::Controller;
use stage::{Artifacts, Experiment, erase};

/// What `inertial-control` reads of the manifest (the catalogue builds it); its
/// default is the thesis's manifest.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Inputs {
    pub study: super::study::StudyInputs,
    pub inertial_control: InertialControlParams,
}

/// A tolerance per angle, rad.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub struct AngleTolerances {
    pub theta: f64,
    pub psi: f64,
    pub phi: f64,
    pub eta: f64,
    pub zeta: f64,
}

impl AngleTolerances {
    /// In the order θ ψ φ η ζ.
    pub fn to_array(self) -> [f64; 5] {
        [self.theta, self.psi, self.phi, self.eta, self.zeta]
    }
}

model::params! {
    pub struct InertialControlParams {
        /// Θ per angle (7.1: 0.01 η, 0.1 ζ, 0.01 θ, ψ, φ).
        tolerance_rad: AngleTolerances = AngleTolerances { theta: 0.01, psi: 0.01, phi: 0.01, eta: 0.01, zeta: 0.1, };
        /// The fixed correction (7.1: ±0.02 N m).
        correction_nm: f64 = 0.02, real(0.0, 1.0);
    }
    check(p, c) {
        for (name, v) in ["theta", "psi", "phi", "eta", "zeta"]
            .iter()
            .zip(p.tolerance_rad.to_array())
        {
            c.real(&format!("tolerance-rad.{name}"), v, 0.0, 1.0);
        }
    }
}

/// The inertial controller of a run.
pub fn controller(p: &InertialControlParams, a: &Artifacts) -> Result<Controller, String> {
    let lookup = a
        .lookup
        .as_ref()
        .ok_or("the run has no look-up table (5.3.2)")?;
    Ok(Controller::inertial(
        lookup,
        p.tolerance_rad.to_array(),
        p.correction_nm,
    ))
}

#[derive(Debug)]
pub struct Inertial;

impl Kind for Inertial {
    const EXPERIMENT: &'static str = "inertial-control";
    const FIGURES: [&'static str; 6] = ["7.1", "7.2", "7.3", "7.4", "7.5", "7.6"];
    const STEPS_METRIC: Option<(&'static str, u64)> = None;
    const PROCEDURE_METRICS: bool = true;
    const PROCEDURE_THESIS: &'static str = " (thesis, 7.1: 84% after at most 3 search steps)";
    type Inputs = Inputs;
    fn study(inputs: &Inputs) -> &super::study::StudyInputs {
        &inputs.study
    }
    fn controller(inputs: &Inputs, a: &Artifacts) -> Result<Controller, String> {
        controller(&inputs.inertial_control, a)
    }
}

pub const EXPERIMENT: Experiment = Experiment {
    name: "inertial-control",
    section: "7.1",
    requires: &["lookup-table", super::GAITS_FROM],
    stages: &[
        erase::<Trajectories<Inertial>>(),
        erase::<Starts<Inertial>>(),
        erase::<Procedure<Inertial>>(),
    ],
    method: "The gait of `[control] gait` (default `regular-forward`, else the first present of \
             most-regular, fast-forward, regular-backward, fast-backward) is executed repeatedly: \
             a support exchange, then its torque triples one 0.04 s slice each. Before each slice \
             the angles are compared with the state the gait's first execution passed through at \
             that slice (S_i); every angle that deviates by more than its tolerance (θ, ψ, φ, η \
             0.01 rad, ζ 0.1 rad) asks the 5.3.2 look-up table for the motor and direction that \
             move it back, and that motor's torque for the slice changes by ±0.02 N m, whatever \
             the size of the error. θ and η have no entry (no motor drives them) and are left \
             alone; requests of two angles on one motor add up (the run's look-up table, \
             `lookup-table.csv` and `inertial-controller.toml`, says which motor each angle asks). \
             A start counts as controllable when the controlled \
             gait survives 50 executions. Searching toward the gait's start uses gaitfarm's beam \
             search (`[control] search`) with the gait's start posture as its goal and unit \
             weights; a start \"leans the gait's way\" when its η has the sign of the gait's \
             direction. The whole procedure searches with the direction's own search (`gaitfarm` \
             or `gaitfarm-backward`) until the step end leans the gait's way (at most 5 steps), \
             then takes 3 steps toward the gait's start and controls; its success rate is over \
             every feasible start cell. The different start of figures 7.2-7.4 is the leaning \
             cell nearest the gait's start in the inner state space (the thesis does not say \
             which it used); each of these runs is repeated open loop and, as a diagnostic, with θ, η \
             and their rates put back on the reference after every exchange. Fig. 7.6 bins log10 \
             of the evaluation E (unit weights, the gait's start posture as goal, gaitfarm's \
             foot-placement term) of the posture where control began, over every start and n. \
             Departures: the thesis's greedy search is replaced by gaitfarm's \
             beam search (the greedy one walks from no cell in this model), and the gait is the \
             one gait-discovery and linearise selected from gaitfarm's walks.",
};
