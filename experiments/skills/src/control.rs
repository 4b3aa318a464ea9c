//! 7.1, 7.2: look-up-table bang-bang control of a gait's execution.
//!
//! While a gait executes, the (perceived) state before each slice is
//! compared with the state the gait's first execution passed through at
//! that slice (`Gait::reference`, the thesis's S_i). Every watched quantity
//! that deviates by more than its tolerance asks the look-up table for the
//! motor and direction that move it back, and that motor's torque for the
//! slice is changed by a fixed ± correction, whatever the size of the
//! error. Quantities without an entry (θ and η, which no motor drives) are
//! left alone. When several quantities ask for the same motor their
//! corrections add up (opposite requests cancel).

use serde::{Deserialize, Serialize};

pub mod positional;

use crate::estimator::Estimator;
use crate::gaits::{Gait, GaitFailure, check_end, start_step};
use crate::lookup::LookupTable;
use crate::step_feedback::{self, Design, GaitfarmControlParams};
use model::Walker;
use model::kinematics::Kinematics;
use model::{BipedState, Command, Disturbance, Model, ModelParams, Perception, Terrain};

/// What a controller watches: an angle of the inner state space (7.1) or a
/// position of the hip or the free foot (7.2), in the support leg's frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Quantity {
    Theta,
    Psi,
    Phi,
    Eta,
    Zeta,
    /// Free foot above the support foot, m.
    FootHeight,
    /// The support hip toward the free side, m: L sin θ.
    HipY,
    /// Free foot ahead of the support foot, m.
    FootX,
}

impl Quantity {
    /// The five angles, in the thesis's order.
    pub const ANGLES: [Quantity; 5] = [
        Quantity::Theta,
        Quantity::Psi,
        Quantity::Phi,
        Quantity::Eta,
        Quantity::Zeta,
    ];
    /// The positions of 7.2.
    pub const POSITIONS: [Quantity; 3] = [Quantity::FootHeight, Quantity::HipY, Quantity::FootX];

    pub fn name(self) -> &'static str {
        match self {
            Quantity::Theta => "theta",
            Quantity::Psi => "psi",
            Quantity::Phi => "phi",
            Quantity::Eta => "eta",
            Quantity::Zeta => "zeta",
            Quantity::FootHeight => "foot_height",
            Quantity::HipY => "hip_y",
            Quantity::FootX => "foot_x",
        }
    }

    /// rad or m.
    pub fn unit(self) -> &'static str {
        match self {
            Quantity::FootHeight | Quantity::HipY | Quantity::FootX => "m",
            _ => "rad",
        }
    }

    /// Its value in state `s`.
    pub fn of(self, p: &ModelParams, s: &BipedState) -> f64 {
        match self {
            Quantity::Theta => s.q[0],
            Quantity::Psi => s.q[1],
            Quantity::Phi => s.q[2],
            Quantity::Eta => s.q[3],
            Quantity::Zeta => s.q[4],
            Quantity::FootHeight => Kinematics::of(p, s).foot_z,
            Quantity::HipY => Kinematics::of(p, s).hip_y,
            Quantity::FootX => Kinematics::of(p, s).foot_x,
        }
    }
}

/// Which motor to push, and which way, to move a quantity one way.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub struct Action {
    /// 0, 1, 2 for u1, u2, u3.
    pub motor: usize,
    /// +1: more torque, -1: less.
    pub sign: i8,
}

/// One watched quantity: its tolerance and its look-up entries.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub struct Rule {
    pub quantity: Quantity,
    /// Θ: a deviation beyond this (rad or m) triggers a correction.
    pub tolerance: f64,
    /// look_up(quantity, +): what raises it; `None` when nothing does.
    pub raise: Option<Action>,
    /// look_up(quantity, -).
    pub lower: Option<Action>,
}

/// A bang-bang look-up-table controller.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub struct Controller {
    /// `inertial` or `positional`.
    pub name: String,
    /// The fixed correction, N m.
    pub correction_nm: f64,
    #[serde(rename = "rule")]
    pub rules: Vec<Rule>,
    /// gaitfarm's step-to-step feedback (a departure; none for the
    /// thesis's controllers): it replaces the execution's torques.
    // No `skip_serializing_if`: contexts travel as bincode, which is not
    // self-describing; TOML leaves a `None` out by itself.
    #[serde(default)]
    pub step: Option<step_feedback::StepFeedback>,
}

/// The file a run directory holds a controller in.
pub fn controller_file(name: &str) -> String {
    format!("{name}-controller.toml")
}

/// gaitfarm's controllers, one per gait (`gaitfarm-controller.toml`): every
/// named gait's and the gait chapters 8-10 walk, each designed for its own
/// gait.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub struct GaitControllers {
    #[serde(rename = "gait", default)]
    pub gaits: Vec<GaitController>,
}

/// gaitfarm's controller of one gait.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub struct GaitController {
    /// The gait's name: `gaits.toml`'s, or chapter 8's strong pair's first
    /// gait (`strong-first`, the gait chapters 8-10 walk).
    pub name: String,
    /// Designed on the crossing model (chapters 8-10: the free foot may sink
    /// at most `model.contact.crossing-max-sink-m`), and walked on it.
    pub crossing: bool,
    /// One execution of the fixed point the controller holds: its step, m.
    pub held_step_m: f64,
    /// The fixed point's distance from the stored gait: start (angles and
    /// rates) and the largest torque change, N m.
    pub start_shift: f64,
    pub torque_shift_nm: f64,
    /// The gait as stored (its start, torques and step length).
    pub stored: Gait,
    pub feedback: step_feedback::StepFeedback,
}

impl GaitController {
    /// The controller `run_controlled` takes.
    pub fn controller(&self) -> Controller {
        Controller {
            name: step_feedback::NAME.into(),
            correction_nm: 0.0,
            rules: Vec::new(),
            step: Some(self.feedback.clone()),
        }
    }
}

impl GaitControllers {
    pub fn get(&self, gait: &str) -> Option<&GaitController> {
        self.gaits.iter().find(|g| g.name == gait)
    }

    /// The names of its gaits, comma-separated (`none` without any).
    pub fn names(&self) -> String {
        if self.gaits.is_empty() {
            return "none".into();
        }
        self.gaits
            .iter()
            .map(|g| g.name.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    }

    pub fn to_toml(&self) -> String {
        let body = toml::to_string(self).expect("controllers are plain data");
        format!(
            "# gaitfarm's step-to-step controllers (a departure from thesis 7.1-7.2), one per gait\n\
             # (`[[gait]]`, by `name`). Each holds its gait's fixed point (`feedback.start`, the\n\
             # state before the exchange, and `feedback.commands`): before each exchange the next\n\
             # execution's torques are `commands` - K (x - start), each offset clamped to\n\
             # ± max-offset-nm; x: the 10 angles and rates (rad, rad/s) and the support foot's height\n\
             # (m); K (`gain`): one row per torque (slice i, motor m: row 3i + m). `held-step-m` is\n\
             # the fixed point's step, `stored` the gait as stored.\n\
             # `gaitfarm walk DIR --gait NAME --controller gaitfarm` walks NAME under its own.\n{body}"
        )
    }

    pub fn from_toml(text: &str) -> Result<Self, String> {
        toml::from_str(text).map_err(|e| e.to_string())
    }
}

impl Controller {
    /// 7.1's inertial controller: the five angles with `tolerances` (θ ψ φ
    /// η ζ, rad), directions from the 5.3.2 look-up table.
    pub fn inertial(lookup: &LookupTable, tolerances: [f64; 5], correction_nm: f64) -> Controller {
        let action = |p: usize, increase: bool| {
            lookup.look_up(p, increase).map(|e| Action {
                motor: e.motor,
                sign: e.level.signum(),
            })
        };
        Controller {
            name: "inertial".into(),
            correction_nm,
            rules: Quantity::ANGLES
                .iter()
                .enumerate()
                .map(|(p, &quantity)| Rule {
                    quantity,
                    tolerance: tolerances[p],
                    raise: action(p, true),
                    lower: action(p, false),
                })
                .collect(),
            step: None,
        }
    }

    /// The controlled quantities' values in `s`, in rule order.
    pub fn observe(&self, p: &ModelParams, s: &BipedState) -> Vec<f64> {
        self.rules.iter().map(|r| r.quantity.of(p, s)).collect()
    }

    /// The torque changes for the next slice, given the perceived state's
    /// quantities and the reference's (both in rule order).
    pub fn correction(&self, observed: &[f64], reference: &[f64]) -> [f64; 3] {
        let mut du = [0.0; 3];
        for ((rule, &value), &goal) in self.rules.iter().zip(observed).zip(reference) {
            let deviation = value - goal;
            if deviation.abs() <= rule.tolerance {
                continue;
            }
            let action = if deviation < 0.0 {
                rule.raise
            } else {
                rule.lower
            };
            if let Some(a) = action {
                du[a.motor] += f64::from(a.sign) * self.correction_nm;
            }
        }
        du
    }

    /// The controller as a TOML file (`<name>-controller.toml`).
    pub fn to_toml(&self) -> String {
        let body = toml::to_string(self).expect("a controller is plain data");
        if self.step.is_some() {
            return format!(
                "# gaitfarm's step-to-step controller `{}` (a departure from thesis 7.1-7.2): before\n\
                 # each exchange the next execution's torques are `commands` - K (x - start), each\n\
                 # offset clamped to ± max-offset-nm; x: the 10 angles and rates (rad, rad/s) and the\n\
                 # support foot's height (m); K (`gain`): one row per torque (slice i, motor m: row\n\
                 # 3i + m). `gaitfarm walk DIR --controller {}` reads it.\n{body}",
                self.name, self.name
            );
        }
        format!(
            "# gaitfarm's {} bang-bang controller (thesis 7.1, 7.2): for each watched quantity,\n\
             # its tolerance (rad or m) and the motor (0: u1, 1: u2, 2: u3) and direction that\n\
             # raise or lower it; `gaitfarm walk DIR --controller {}` reads it.\n{body}",
            self.name, self.name
        )
    }

    pub fn from_toml(text: &str) -> Result<Self, String> {
        toml::from_str(text).map_err(|e| e.to_string())
    }
}

/// The real robot beside the model the controller was built on (7.3).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Plant {
    /// After every slice all rates are scaled by 1 + this.
    pub responsiveness: f64,
    /// Added to every angle the controller perceives, rad.
    pub perception_offset_rad: f64,
    /// A diagnostic no robot could do: after every exchange, θ, η and their
    /// rates are put back on the reference's, so that only the controlled
    /// quantities can deviate.
    pub reset_falls: bool,
    /// The motors' range, N m per motor (low, high): every torque is
    /// clamped to it (none: a controller's own range, if it has one).
    pub torque_range_nm: Option<step_feedback::TorqueRange>,
    /// Noisy senses: at every slice every perceived angle is offset by an
    /// independent uniform draw in ± this, rad (0: none) ...
    pub angle_noise_rad: f64,
    /// ... and every perceived rate in ± this, rad/s.
    pub rate_noise_rad_s: f64,
    /// Random responsiveness: at every slice the rates are scaled by 1 +
    /// `responsiveness` + a uniform draw in ± this.
    pub responsiveness_noise: f64,
    /// The seed of the noise (one per trial).
    pub noise_seed: u64,
}

/// What the controller perceives, slice by slice: the plant's constant
/// offsets and its per-slice noise.
struct Senses {
    perception: Perception,
    angle: f64,
    rate: f64,
    rng: model::base::rng::UnitRng,
}

impl Senses {
    fn of(plant: &Plant) -> Senses {
        Senses {
            perception: plant.perception(),
            angle: plant.angle_noise_rad,
            rate: plant.rate_noise_rad_s,
            rng: model::base::rng::unit_rng(plant.noise_seed, "control", "senses", 0),
        }
    }
    /// One reading of `s` (a fresh draw of the noise).
    fn read(&mut self, s: &BipedState) -> BipedState {
        use rand::Rng as _;
        let mut p = self.perception.perceive(s);
        if self.angle > 0.0 {
            for q in &mut p.q {
                *q += self.rng.random_range(-self.angle..=self.angle);
            }
        }
        if self.rate > 0.0 {
            for v in &mut p.v {
                *v += self.rng.random_range(-self.rate..=self.rate);
            }
        }
        p
    }
}

impl Plant {
    fn disturbance(&self) -> Disturbance {
        Disturbance {
            responsiveness: self.responsiveness,
            ..Disturbance::default()
        }
    }
    fn perception(&self) -> Perception {
        Perception {
            angle_offsets: [self.perception_offset_rad; 5],
            rate_offsets: [0.0; 5],
        }
    }
}

/// A gait prepared for controlled execution: its commands and, per slice,
/// the reference values of a controller's quantities.
#[derive(Debug, Clone, PartialEq)]
pub struct Track {
    pub commands: Vec<Command>,
    /// The reference states S_i before each slice (after the exchange,
    /// then after each slice but the last).
    pub states: Vec<BipedState>,
}

impl Track {
    pub fn of(model: &Model, gait: &crate::gaits::Gait) -> Track {
        let mut states: Vec<BipedState> = gait.reference(model).iter().map(|w| w.state).collect();
        states.pop();
        Track {
            commands: gait.commands(),
            states,
        }
    }
}

/// Deviations of the five angles and the three positions from the
/// reference, recorded before each slice: `[θ ψ φ η ζ foot_height hip_y foot_x]`.
pub type Deviation = [f64; 8];

fn deviation(p: &ModelParams, s: &BipedState, r: &BipedState) -> Deviation {
    let mut d = [0.0; 8];
    for (i, q) in Quantity::ANGLES
        .iter()
        .chain(&Quantity::POSITIONS)
        .enumerate()
    {
        d[i] = q.of(p, s) - q.of(p, r);
    }
    d
}

/// Executions of a gait in a row under control.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ControlledRun {
    /// Completed executions.
    pub repeats: u64,
    /// `None` when all asked-for executions completed.
    pub failure: Option<GaitFailure>,
    /// Slices in which the controller changed a torque.
    pub corrected_slices: u64,
    /// Slices whose torques the motors' range clamped.
    pub clamped_slices: u64,
    /// Per completed or failed execution, the deviations before each slice
    /// reached (true state minus reference); empty unless recorded.
    pub deviations: Vec<Vec<Deviation>>,
    /// The walker at the end (the last completed execution's end).
    pub end: Walker,
}

/// The torques gaitfarm's feedback `f` plans for the next execution from
/// `w` (a walker before its exchange), as perceived, its support foot's
/// height taken above the ground under it.
fn planned_commands(
    f: &step_feedback::StepFeedback,
    memory: &mut step_feedback::Memory,
    senses: &mut Senses,
    estimator: Option<&mut Estimator>,
    terrain: &Terrain,
    w: &Walker,
) -> Vec<Command> {
    let mut seen = *w;
    seen.state = senses.read(&w.state);
    if let Some(e) = estimator {
        seen.state = e.read_before_exchange(&seen.state);
    }
    let mut x = crate::return_map::point_of(&seen);
    x[crate::return_map::HEIGHT] -= terrain.surface(w.foot[0]).height;
    f.commands_with(memory, &x)
}

/// The walker after the exchange that starts an execution from `w`; with
/// `reset-falls`, θ, η and their rates put back on the reference's.
fn start_execution(
    model: &Model,
    terrain: &Terrain,
    track: &Track,
    plant: &Plant,
    w: &Walker,
) -> Result<Walker, GaitFailure> {
    let mut cur = start_step(model, terrain, w)?;
    if plant.reset_falls
        && let Some(r) = track.states.first()
    {
        for i in [0, 3] {
            cur.state.q[i] = r.q[i];
            cur.state.v[i] = r.v[i];
        }
    }
    Ok(cur)
}

/// Executes the gait up to `max` times from `start` (a posture before its
/// exchange), corrected by `controller` (none: open loop), on `plant`;
/// the deviations are kept when `record` is set.
#[allow(clippy::too_many_arguments)]
pub fn run_controlled(
    model: &Model,
    terrain: &Terrain,
    track: &Track,
    controller: Option<&Controller>,
    plant: &Plant,
    start: Walker,
    max: u64,
    record: bool,
) -> ControlledRun {
    let p = model.params();
    let disturbance = plant.disturbance();
    let mut senses = Senses::of(plant);
    // gaitfarm's feedback holds its own fixed point: its orbit is the
    // reference.
    let feedback = controller.and_then(|c| c.step.as_ref());
    let own;
    let track = match feedback {
        Some(f) => {
            own = Track {
                commands: f.commands.iter().map(|&u| Command { u }).collect(),
                states: f.reference(model),
            };
            &own
        }
        None => track,
    };
    let references: Vec<Vec<f64>> = controller.map_or(Vec::new(), |c| {
        track.states.iter().map(|s| c.observe(p, s)).collect()
    });
    // The disturbance draws no noise; the RNG is only there for the type.
    let mut rng = model::base::rng::unit_rng(0, "control", "noiseless", 0);
    let mut responsiveness_rng =
        model::base::rng::unit_rng(plant.noise_seed, "control", "responsiveness", 0);
    let mut run = ControlledRun {
        repeats: 0,
        failure: None,
        corrected_slices: 0,
        clamped_slices: 0,
        deviations: Vec::new(),
        end: start,
    };
    let range = plant
        .torque_range_nm
        .or_else(|| feedback.and_then(|f| f.torque_range_nm));
    let mut memory = step_feedback::Memory::default();
    let mut estimator = feedback
        .and_then(|f| f.estimator.as_ref())
        .map(|e| Estimator::design(model, track.commands.len(), e));
    let mut w = start;
    'executions: while run.repeats < max {
        let mut trace = Vec::with_capacity(track.commands.len());
        let planned: Option<Vec<Command>> = feedback.map(|f| {
            planned_commands(f, &mut memory, &mut senses, estimator.as_mut(), terrain, &w)
        });
        let commands = planned.as_deref().unwrap_or(&track.commands);
        let mut cur = match start_execution(model, terrain, track, plant, &w) {
            Ok(n) => n,
            Err(f) => {
                run.failure = Some(f);
                break;
            }
        };
        // gaitfarm's within-step feedback: the execution's own prediction
        // from the perceived state after the exchange, under the planned
        // torques.
        if let Some(e) = estimator.as_mut() {
            e.exchange(model);
        }
        let within = feedback.is_some_and(|f| !f.within.is_empty());
        let mut predicted: Option<BipedState> = None;
        for (i, u) in commands.iter().enumerate() {
            // One reading per slice, for every use of it (through the
            // estimator where the controller has one).
            let seen =
                (within || estimator.is_some() || controller.is_some_and(|c| !c.rules.is_empty()))
                    .then(|| {
                        let y = senses.read(&cur.state);
                        match estimator.as_mut() {
                            Some(e) => e.read_slice(i, &y),
                            None => y,
                        }
                    });
            if within && i == 0 {
                predicted = seen;
            }
            if record {
                trace.push(deviation(p, &cur.state, &track.states[i]));
            }
            let mut u = *u;
            let mut clamped = feedback.is_some() && memory.clamped.get(i) == Some(&true);
            if let (Some(f), Some(z)) = (feedback, predicted.as_mut()) {
                let (seen, at) = (seen.expect("read").to_array(), z.to_array());
                let d: [f64; 10] = std::array::from_fn(|j| seen[j] - at[j]);
                *z = model.step(z, u);
                let (v, c) = f.within_command_limited(i, u, &d);
                u = v;
                clamped |= c;
            }
            if let (Some(c), Some(seen)) = (controller.filter(|c| !c.rules.is_empty()), seen) {
                let du = c.correction(&c.observe(p, &seen), &references[i]);
                for (m, d) in u.u.iter_mut().zip(du) {
                    *m += d;
                }
            }
            let (v, c) = step_feedback::limit(range.as_ref(), u.u);
            u.u = v;
            if let Some(e) = estimator.as_mut() {
                e.predict(model, u);
            }
            if c || clamped {
                run.clamped_slices += 1;
            }
            if u != track.commands[i] {
                run.corrected_slices += 1;
            }
            let slice_disturbance = if plant.responsiveness_noise > 0.0 {
                use rand::Rng as _;
                let r = plant.responsiveness_noise;
                Disturbance {
                    responsiveness: disturbance.responsiveness
                        + responsiveness_rng.random_range(-r..=r),
                    ..disturbance
                }
            } else {
                disturbance
            };
            let next = Walker {
                state: model.step_disturbed(&cur.state, u, &slice_disturbance, &mut rng),
                ..cur
            };
            match cur.checked(model, terrain, next) {
                Ok(n) => cur = n,
                Err(f) => {
                    if record {
                        run.deviations.push(trace);
                    }
                    run.failure = Some(GaitFailure::During(f));
                    break 'executions;
                }
            }
        }
        if record {
            run.deviations.push(trace);
        }
        // An execution counts only as a proper step, ending with both feet
        // on the ground.
        if let Err(f) = check_end(model, terrain, &cur) {
            run.failure = Some(f);
            break;
        }
        run.repeats += 1;
        w = cur;
        run.end = cur;
    }
    run
}

/// gaitfarm's controller for a gait, and its design.
pub fn gaitfarm(
    model: &Model,
    gait: &Gait,
    p: &GaitfarmControlParams,
    range: Option<step_feedback::TorqueRange>,
) -> Result<(Controller, Design), String> {
    let d = step_feedback::design(model, gait, p, range)?;
    Ok((
        Controller {
            name: step_feedback::NAME.into(),
            correction_nm: 0.0,
            rules: Vec::new(),
            step: Some(d.feedback.clone()),
        },
        d,
    ))
}
