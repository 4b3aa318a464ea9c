//! `gaitfarm walk`: once the controller holds a gait, search is switched
//! off and the biped walks by the stored gait under its controller alone
//! (thesis 7.4: "in constant time and without search"). The walk itself is
//! the pure `experiments::skills::walk::long_walk`; only the timing lives here.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use experiments::model::{Model, Terrain};
use experiments::skills::control::{Controller, controller_file};
use experiments::skills::gaits::LIBRARY_FILE;
use experiments::skills::search::{Searcher, walk};
use experiments::skills::walk::long_walk;

use crate::gaits_file::{self, GaitsError};
use crate::manifest_file::{self, ManifestError};

/// Which controller corrects the gait.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ControllerChoice {
    /// 7.1's: the five angles (`DIR/inertial-controller.toml`).
    Inertial,
    /// 7.2's: foot height, hip y, foot x (`DIR/positional-controller.toml`).
    Positional,
    /// gaitfarm's step-to-step feedback, a departure
    /// (`DIR/gaitfarm-controller.toml`).
    Gaitfarm,
    /// Open loop: the gait's commands as stored.
    None,
}

/// `gaitfarm walk`'s arguments.
#[derive(Debug, clap::Args)]
pub struct WalkArgs {
    /// A run directory (the `--out` of `gaitfarm run`) holding `gaits.toml`,
    /// `manifest.toml` and the controllers' files.
    pub dir: PathBuf,
    /// The gait, by name; default: the manifest's `[control] gait` (or its
    /// fallbacks).
    #[arg(long)]
    pub gait: Option<String>,
    /// Gait executions (steps) to walk at most.
    #[arg(long, default_value_t = 10_000)]
    pub steps: u64,
    #[arg(long, value_enum, default_value_t = ControllerChoice::Inertial)]
    pub controller: ControllerChoice,
    /// Steps of the search walked for comparison (0: none).
    #[arg(long, default_value_t = 20)]
    pub search_steps: u64,
}

/// Bad input to `gaitfarm walk`.
#[derive(Debug, thiserror::Error)]
pub enum WalkError {
    #[error("{dir}: not a run directory (no such directory)")]
    NoDir { dir: String },
    #[error(transparent)]
    Manifest(#[from] ManifestError),
    #[error(transparent)]
    Gaits(#[from] GaitsError),
    #[error("{file}: no gait `{name}` (its gaits: {known})")]
    UnknownGait {
        file: String,
        name: String,
        known: String,
    },
    #[error(
        "{file}: cannot read: {error} (the controller is written by the {experiment} experiment)"
    )]
    ReadController {
        file: String,
        experiment: &'static str,
        error: std::io::Error,
    },
    #[error("{file}: {message}")]
    BadController { file: String, message: String },
}

fn load_controller(dir: &Path, name: &str) -> Result<Controller, WalkError> {
    let p = dir.join(controller_file(name));
    let file = p.display().to_string();
    let text = std::fs::read_to_string(&p).map_err(|error| WalkError::ReadController {
        file: file.clone(),
        experiment: match name {
            "inertial" => "inertial-control",
            "positional" => "positional-control",
            _ => "gaitfarm-control",
        },
        error,
    })?;
    Controller::from_toml(&text).map_err(|e| WalkError::BadController {
        file,
        message: manifest_file::one_line(&e),
    })
}

/// Runs the walk and returns the report to print.
pub fn run(args: &WalkArgs) -> Result<String, WalkError> {
    let dir = &args.dir;
    if !dir.is_dir() {
        return Err(WalkError::NoDir {
            dir: dir.display().to_string(),
        });
    }
    let manifest = manifest_file::load(Some(&dir.join("manifest.toml")))?.manifest;
    let lib = gaits_file::load(dir)?;
    let gait = match &args.gait {
        Some(name) => lib.get(name),
        None => experiments::chapters::ch7::study::pick(&manifest.control.gait, &lib),
    }
    .ok_or_else(|| WalkError::UnknownGait {
        file: dir.join(LIBRARY_FILE).display().to_string(),
        name: args.gait.clone().unwrap_or(manifest.control.gait.clone()),
        known: if lib.gaits.is_empty() {
            "none".into()
        } else {
            lib.gaits
                .iter()
                .map(|g| g.name.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        },
    })?;
    let controller = match args.controller {
        ControllerChoice::Inertial => Some(load_controller(dir, "inertial")?),
        ControllerChoice::Positional => Some(load_controller(dir, "positional")?),
        ControllerChoice::Gaitfarm => Some(load_controller(dir, "gaitfarm")?),
        ControllerChoice::None => None,
    };
    let model = Model::new(manifest.model);

    // Search off: the walk repeated until half a second has passed.
    let mut runs = 0u64;
    let mut steps = 0u64;
    let t0 = Instant::now();
    let first = loop {
        let w = long_walk(&model, gait, controller.as_ref(), args.steps);
        runs += 1;
        steps += w.steps;
        if t0.elapsed() >= Duration::from_millis(500) || runs >= 1_000_000 {
            break w;
        }
    };
    let off = t0.elapsed().as_secs_f64();

    let mut out = String::new();
    let _ = writeln!(
        out,
        "gait `{}` ({}, {} slices of {} s), controller: {}",
        gait.name,
        gait.direction.name(),
        gait.commands.len(),
        manifest.model.dt_s,
        controller
            .as_ref()
            .map_or("none (open loop)", |c| c.name.as_str())
    );
    let _ = writeln!(
        out,
        "walked {} of {} steps ({}), {:.1} mm forward, {} slices corrected",
        first.steps,
        args.steps,
        first
            .failure
            .as_deref()
            .map_or("no failure".to_owned(), |f| format!("then {f}")),
        1000.0 * first.distance_m,
        first.corrected_slices
    );
    let _ = writeln!(
        out,
        "search off: {:.0} steps per second of wall time ({runs} walk{} in {off:.2} s)",
        steps as f64 / off,
        if runs == 1 { "" } else { "s" }
    );
    if args.search_steps > 0 {
        let name = &manifest.control.search;
        if let Some(p) = manifest.searches.get(name) {
            let terrain = Terrain::flat();
            let start = gait.walker();
            let searcher = Searcher::new(&model, &terrain, p, [1.0; 7], &start);
            let t1 = Instant::now();
            let w = walk(&searcher, start, args.search_steps);
            let on = t1.elapsed().as_secs_f64();
            let _ = writeln!(
                out,
                "search on (`{name}` from the gait's start): {} steps in {on:.3} s, {:.0} steps per second",
                w.steps.len(),
                w.steps.len() as f64 / on
            );
        }
    }
    Ok(out)
}
