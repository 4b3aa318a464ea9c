//! The science behind the `gaitfarm` commands that read a run directory
//! (`gaits show`, `exemplars show`, `obstacles show`, `walk`) and the names
//! the report's figures colour by. The farm reads the files and keeps the
//! clock; everything here takes text and returns text or data, so the
//! coordinator needs to know no skill and no chapter.

use std::fmt::Write as _;

use model::{Model, Terrain};
use skills::control::{Controller, GaitController, GaitControllers};
use skills::exemplars::ExemplarLibrary;
use skills::gaits::{Gait, GaitLibrary};
use skills::obstacle_space::ObstacleSpaces;
use skills::search::Searcher;

use crate::Manifest;

/// The files of a run directory that the science commands read.
pub mod files {
    /// The gait library (`gaits.toml`), written by gait discovery.
    pub const GAITS: &str = skills::gaits::LIBRARY_FILE;
    /// Chapter 8's crossings (`exemplars.toml`).
    pub const EXEMPLARS: &str = skills::exemplars::EXEMPLARS_FILE;
    /// Chapter 9's teacher's crossings (`teacher-exemplars.toml`).
    pub const TEACHER_EXEMPLARS: &str = ch9::teacher::TEACHER_EXEMPLARS_FILE;
    /// Chapter 9's obstacle spaces (`obstacle-spaces.toml`).
    pub const OBSTACLE_SPACES: &str = skills::obstacle_space::OBSTACLE_SPACES_FILE;

    /// The file of the controller named `name` (`inertial`, `positional`,
    /// `gaitfarm`).
    pub fn controller(name: &str) -> String {
        skills::control::controller_file(name)
    }
}

/// A run file that does not parse: the message and the byte offset where
/// the parser stopped (0 when it names no place).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ParseError {
    pub offset: usize,
    pub message: String,
}

impl ParseError {
    fn at(span: Option<std::ops::Range<usize>>, message: String) -> ParseError {
        ParseError {
            offset: span.map_or(0, |s| s.start),
            message,
        }
    }
}

/// The named gaits (6.3) and the default manifest's searches, in the order
/// the report's palette gives them colours.
pub fn gait_names() -> &'static [&'static str] {
    &skills::gaits::GAIT_NAMES
}

/// The searches of the default manifest, by name.
pub fn default_search_names() -> Vec<String> {
    skills::search::default_searches().into_keys().collect()
}

/// `gaitfarm gaits show`: one line per gait of `gaits.toml`'s text.
pub fn show_gaits(text: &str) -> Result<String, ParseError> {
    let lib = parse_gaits(text)?;
    let dt = lib.slice_s;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{:<18} {:<9} {:>8} {:>7} {:>6} {:>8} {:>8}  {:<18} selection",
        "gait", "direction", "step_mm", "slices", "time_s", "rec_rep", "lin_rep", "from"
    );
    for g in &lib.gaits {
        let _ = writeln!(
            out,
            "{:<18} {:<9} {:>8.1} {:>7} {:>6.2} {:>8} {:>8}  {:<18} {}",
            g.name,
            g.direction.name(),
            1000.0 * g.step_length_m,
            g.commands.len(),
            g.commands.len() as f64 * dt,
            g.recorded_repeats,
            if g.linearised {
                g.repeats.to_string()
            } else {
                "-".into()
            },
            format!("{} cell {} step {}", g.search, g.cell, g.step),
            g.selection
        );
    }
    if lib.gaits.is_empty() {
        out.push_str("(no gaits: gait discovery found no usable step)\n");
    }
    Ok(out)
}

fn parse_gaits(text: &str) -> Result<GaitLibrary, ParseError> {
    GaitLibrary::from_toml(text).map_err(|e| ParseError::at(e.span, e.message))
}

/// `gaitfarm exemplars show`: one line per exemplar of an exemplars file's
/// text (chapter 8's or the teacher's, the same format).
pub fn show_exemplars(text: &str) -> Result<String, ParseError> {
    let lib = ExemplarLibrary::from_toml(text).map_err(|e| ParseError::at(e.span, e.message))?;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{:<44} {:<18} {:>5} {:>7} {:>8}  gaits",
        "exemplar", "obstacle", "steps", "slices", "time_s"
    );
    for x in &lib.exemplars {
        let slices: usize = x.steps.iter().map(|s| s.commands.len()).sum();
        let gaits: Vec<String> = x
            .steps
            .iter()
            .map(|s| {
                if s.modifications.is_empty() {
                    s.gait.clone()
                } else {
                    format!("{} [{}]", s.gait, s.modifications.join(" "))
                }
            })
            .collect();
        let _ = writeln!(
            out,
            "{:<44} {:<18} {:>5} {:>7} {:>8.2}  {}",
            x.name,
            x.obstacle,
            x.steps.len(),
            slices,
            slices as f64 * lib.slice_s,
            gaits.join("; ")
        );
    }
    if lib.exemplars.is_empty() {
        out.push_str("(no exemplars: no crossing got both feet beyond its obstacle)\n");
    }
    Ok(out)
}

/// `gaitfarm obstacles show`: one line per bound of each box of
/// `obstacle-spaces.toml`'s text.
pub fn show_obstacles(text: &str) -> Result<String, ParseError> {
    let spaces = ObstacleSpaces::from_toml(text).map_err(|e| ParseError::at(e.span, e.message))?;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{} box(es) after {} round(s) of the boundary adjuster ({}), θ = {} rad",
        spaces.boxes.len(),
        spaces.rounds,
        if spaces.converged {
            "converged"
        } else {
            "stopped at max-rounds"
        },
        spaces.threshold_rad
    );
    let _ = writeln!(
        out,
        "{:<9} {:<16} {:>12} {:>12}",
        "vef", "dimension", "min", "max"
    );
    for b in &spaces.boxes {
        if b.bounds.is_empty() {
            let _ = writeln!(out, "{:<9} (no bound: everywhere)", b.vef);
        }
        for x in &b.bounds {
            let _ = writeln!(
                out,
                "{:<9} {:<16} {:>12.5} {:>12.5}",
                b.vef, x.dimension, x.min, x.max
            );
        }
    }
    if spaces.boxes.is_empty() {
        out.push_str("(no boxes: the biped walks by the normal search everywhere)\n");
    }
    Ok(out)
}

/// Why `gaitfarm walk` cannot walk.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum WalkSetupError {
    /// `gaits.toml` does not parse.
    Gaits(ParseError),
    /// No gait of that name (`known`: the library's, comma-separated, or
    /// `none`).
    UnknownGait { name: String, known: String },
    /// `gaitfarm-controller.toml` does not parse (the parser's message).
    Controllers(String),
    /// `gaitfarm-controller.toml` has no controller for the gait (`known`:
    /// its gaits).
    NoController { name: String, known: String },
}

/// Which experiment writes the controller named `name` (for errors).
pub fn controller_experiment(name: &str) -> &'static str {
    match name {
        "inertial" => "inertial-control",
        "positional" => "positional-control",
        _ => "gaitfarm-control",
    }
}

/// `gaitfarm walk`'s science: a run's gait under a controller with search
/// off (thesis 7.4), and the search walked from the gait's start for
/// comparison. The caller keeps the clock.
#[derive(Debug)]
pub struct WalkSession {
    model: Model,
    gait: Gait,
    controller: Option<Controller>,
    /// gaitfarm's controller of the gait, with its design, when the walk
    /// is under it.
    held: Option<GaitController>,
    search: Option<(String, skills::search::SearchParams)>,
}

/// One walk by the gait alone.
#[derive(Debug, Clone, PartialEq)]
pub struct GaitWalk {
    /// Gait executions (steps) completed.
    pub steps: u64,
    /// Why it stopped early, if it did.
    pub failure: Option<String>,
    /// Forward displacement of the support foot, m.
    pub distance_m: f64,
    /// Slices in which the controller changed a torque.
    pub corrected_slices: u64,
}

/// How far a held step may be from the stored one before the walk says so.
pub const STEP_TOLERANCE: f64 = 0.10;

impl WalkSession {
    /// Sets up the walk, open loop, from the run's resolved manifest and
    /// its `gaits.toml` text. `gait`: a gait by name; none, the manifest's
    /// `[control] gait` (or its fallbacks).
    pub fn new(
        manifest: &Manifest,
        gaits_toml: &str,
        gait: Option<&str>,
    ) -> Result<WalkSession, WalkSetupError> {
        let lib = parse_gaits(gaits_toml).map_err(WalkSetupError::Gaits)?;
        let found = match gait {
            Some(name) => lib.get(name),
            None => ch7::study::pick(&manifest.control.gait, &lib),
        };
        let Some(found) = found else {
            return Err(WalkSetupError::UnknownGait {
                name: gait.unwrap_or(&manifest.control.gait).to_owned(),
                known: if lib.gaits.is_empty() {
                    "none".into()
                } else {
                    lib.gaits
                        .iter()
                        .map(|g| g.name.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                },
            });
        };
        let search = manifest
            .searches
            .get(&manifest.control.search)
            .map(|p| (manifest.control.search.clone(), p.clone()));
        Ok(WalkSession {
            model: Model::new(manifest.model),
            gait: found.clone(),
            controller: None,
            held: None,
            search,
        })
    }

    /// Sets up the walk under gaitfarm's controller of the gait, from
    /// `gaitfarm-controller.toml`'s text (`controllers_toml`): the gait by
    /// name, from `gaits.toml` or else that file (the gait chapters 8-10
    /// walk is only there); none, the manifest's `[control] gait`. A gait
    /// designed on the crossing model is walked on it.
    pub fn gaitfarm(
        manifest: &Manifest,
        gaits_toml: &str,
        gait: Option<&str>,
        controllers_toml: &str,
    ) -> Result<WalkSession, WalkSetupError> {
        let all =
            GaitControllers::from_toml(controllers_toml).map_err(WalkSetupError::Controllers)?;
        let stored = gait.and_then(|name| all.get(name));
        let mut session = match (WalkSession::new(manifest, gaits_toml, gait), stored) {
            (Ok(s), _) => s,
            // Not a library gait: the file's stored one.
            (Err(WalkSetupError::UnknownGait { .. }), Some(held)) => WalkSession {
                model: Model::new(manifest.model),
                gait: held.stored.clone(),
                controller: None,
                held: None,
                search: manifest
                    .searches
                    .get(&manifest.control.search)
                    .map(|p| (manifest.control.search.clone(), p.clone())),
            },
            (Err(e), _) => return Err(e),
        };
        let Some(held) = all.get(&session.gait.name) else {
            return Err(WalkSetupError::NoController {
                name: session.gait.name.clone(),
                known: all.names(),
            });
        };
        if held.crossing {
            session.model = Model::new(manifest.model.crossing());
        }
        session.controller = Some(held.controller());
        session.held = Some(held.clone());
        Ok(session)
    }

    /// Corrects the walk by the controller in `controller_toml`, a
    /// controller file's text; the parser's message when it does not parse.
    pub fn with_controller(mut self, controller_toml: &str) -> Result<Self, String> {
        self.controller = Some(Controller::from_toml(controller_toml)?);
        Ok(self)
    }

    /// The report's first line: the gait, its slices and the controller.
    pub fn describe(&self) -> String {
        format!(
            "gait `{}` ({}, {} slices of {} s), controller: {}{}",
            self.gait.name,
            self.gait.direction.name(),
            self.gait.commands.len(),
            self.model.params().dt_s,
            self.controller
                .as_ref()
                .map_or("none (open loop)", |c| c.name.as_str()),
            match &self.held {
                Some(h) if h.crossing => {
                    " (its own, designed and walked on the crossing model of chapters 8-10)"
                }
                Some(_) => " (its own)",
                None => "",
            }
        )
    }

    /// The walk's mean step and speed beside the stored gait's; under
    /// gaitfarm's controller, whether the held step is within
    /// [`STEP_TOLERANCE`] of the stored one and, where it is not, why.
    pub fn compare_with_stored(&self, w: &GaitWalk) -> String {
        let duration = self.gait.duration_s(&self.model);
        let stored = self.gait.step_length_m;
        let mut out = String::new();
        let walked = if w.steps == 0 {
            "no step".to_owned()
        } else {
            let step = w.distance_m / w.steps as f64;
            format!(
                "mean step {:+.1} mm, {:+.1} mm/s",
                1000.0 * step,
                1000.0 * step / duration
            )
        };
        let _ = write!(
            out,
            "walked: {walked}; stored gait: step {:+.1} mm, {:+.1} mm/s",
            1000.0 * stored,
            1000.0 * stored / duration
        );
        let Some(h) = &self.held else {
            return out;
        };
        let held = h.held_step_m;
        let off = (held - stored).abs() / stored.abs().max(1e-12);
        if off <= STEP_TOLERANCE {
            let _ = write!(
                out,
                "\nheld step {:+.1} mm: within {:.0}% of the stored step ({:.1}% off)",
                1000.0 * held,
                100.0 * STEP_TOLERANCE,
                100.0 * off
            );
        } else {
            let _ = write!(
                out,
                "\nheld step {:+.1} mm: NOT within {:.0}% of the stored step ({:.1}% off), because \
                 the controller holds the gait's fixed point (the start and torques nearest the \
                 stored gait for which one execution ends where it began), and the stored gait \
                 does not close: to close, its start moves by {:.4} (angles and rates) and its \
                 torques by up to {:.3} N m, and that fixed point steps {:+.1} mm",
                1000.0 * held,
                100.0 * STEP_TOLERANCE,
                100.0 * off,
                h.start_shift,
                h.torque_shift_nm,
                1000.0 * held
            );
        }
        out
    }

    /// Walks the gait up to `steps` executions from its own start on the
    /// flat, corrected by the controller.
    pub fn walk(&self, steps: u64) -> GaitWalk {
        let w = skills::walk::long_walk(&self.model, &self.gait, self.controller.as_ref(), steps);
        GaitWalk {
            steps: w.steps,
            failure: w.failure,
            distance_m: w.distance_m,
            corrected_slices: w.corrected_slices,
        }
    }

    /// The manifest's `[control] search`, when it names a search.
    pub fn search_name(&self) -> Option<&str> {
        self.search.as_ref().map(|(name, _)| name.as_str())
    }

    /// Walks `steps` steps of that search from the gait's start on the
    /// flat; the number of steps it took (0 without a search).
    pub fn search_walk(&self, steps: u64) -> usize {
        let Some((_, p)) = &self.search else {
            return 0;
        };
        let terrain = Terrain::flat();
        let start = self.gait.walker();
        let searcher = Searcher::new(&self.model, &terrain, p, [1.0; 7], &start);
        skills::search::walk(&searcher, start, steps).steps.len()
    }
}
