//! `gaitfarm walk`: once the controller holds a gait, search is switched
//! off and the biped walks by the stored gait under its controller alone
//! (thesis 7.4: "in constant time and without search"). The walk itself is
//! the catalogue's pure `experiments::commands::WalkSession`; only the
//! files and the timing live here.

use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::{Duration, Instant};

use experiments::commands::{WalkSession, WalkSetupError, controller_experiment, files};

use crate::manifest_file::{self, ManifestError};
use crate::run_files::{self, RunFileError};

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
    RunFile(#[from] RunFileError),
    #[error("{file}: no gait `{name}` (its gaits: {known})")]
    UnknownGait {
        file: String,
        name: String,
        known: String,
    },
    #[error("{file}: {message}")]
    BadController { file: String, message: String },
}

impl ControllerChoice {
    /// The controller's name in its file's name; `None` for open loop.
    fn name(self) -> Option<&'static str> {
        match self {
            ControllerChoice::Inertial => Some("inertial"),
            ControllerChoice::Positional => Some("positional"),
            ControllerChoice::Gaitfarm => Some("gaitfarm"),
            ControllerChoice::None => None,
        }
    }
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
    let gaits = run_files::GAITS.read(dir)?;
    let controller = match args.controller.name() {
        Some(name) => {
            let writer = format!(
                "the controller is written by the {} experiment",
                controller_experiment(name)
            );
            Some(run_files::read_text(
                &dir.join(files::controller(name)),
                writer,
            )?)
        }
        None => None,
    };
    let setup = match (&controller, args.controller) {
        (Some(file), ControllerChoice::Gaitfarm) => {
            WalkSession::gaitfarm(&manifest, &gaits.text, args.gait.as_deref(), &file.text)
        }
        _ => WalkSession::new(&manifest, &gaits.text, args.gait.as_deref()),
    };
    let mut session = setup.map_err(|e| {
        let controller_file = || {
            controller
                .as_ref()
                .map_or(String::new(), |f| f.file.clone())
        };
        match e {
            WalkSetupError::UnknownGait { name, known } => WalkError::UnknownGait {
                file: gaits.file.clone(),
                name,
                known,
            },
            WalkSetupError::Gaits(e) => gaits.locate(e).into(),
            WalkSetupError::Controllers(message) => WalkError::BadController {
                file: controller_file(),
                message: manifest_file::one_line(&message),
            },
            WalkSetupError::NoController { name, known } => WalkError::BadController {
                file: controller_file(),
                message: format!("no controller for gait `{name}` (its gaits: {known})"),
            },
        }
    })?;
    if let (Some(file), false) = (&controller, args.controller == ControllerChoice::Gaitfarm) {
        session = session
            .with_controller(&file.text)
            .map_err(|e| WalkError::BadController {
                file: file.file.clone(),
                message: manifest_file::one_line(&e),
            })?;
    }

    // Search off: the walk repeated until half a second has passed.
    let mut runs = 0u64;
    let mut steps = 0u64;
    let t0 = Instant::now();
    let first = loop {
        let w = session.walk(args.steps);
        runs += 1;
        steps += w.steps;
        if t0.elapsed() >= Duration::from_millis(500) || runs >= 1_000_000 {
            break w;
        }
    };
    let off = t0.elapsed().as_secs_f64();

    let mut out = String::new();
    let _ = writeln!(out, "{}", session.describe());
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
    let _ = writeln!(out, "{}", session.compare_with_stored(&first));
    let _ = writeln!(
        out,
        "search off: {:.0} steps per second of wall time ({runs} walk{} in {off:.2} s)",
        steps as f64 / off,
        if runs == 1 { "" } else { "s" }
    );
    if let (true, Some(name)) = (args.search_steps > 0, session.search_name()) {
        let t1 = Instant::now();
        let steps = session.search_walk(args.search_steps);
        let on = t1.elapsed().as_secs_f64();
        let _ = writeln!(
            out,
            "search on (`{name}` from the gait's start): {steps} steps in {on:.3} s, {:.0} steps per second",
            steps as f64 / on
        );
    }
    Ok(out)
}
