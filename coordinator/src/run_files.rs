//! The science files of a run directory (`gaits.toml`, `exemplars.toml`,
//! `teacher-exemplars.toml`, `obstacle-spaces.toml`, the controllers):
//! reading them with located errors, and the `show` commands. What a file
//! means is the catalogue's (`experiments::commands`); this module only
//! reads bytes and places errors.

use std::path::{Path, PathBuf};

use experiments::commands::{self, ParseError, files};

use crate::manifest_file::{Located, one_line, position};

/// Why a run directory's file could not be used.
#[derive(Debug, thiserror::Error)]
pub enum RunFileError {
    #[error("{file}: cannot read: {error} ({writer})")]
    Read {
        file: String,
        /// Which experiment writes the file, as the message gives it.
        writer: String,
        error: std::io::Error,
    },
    #[error("{0}")]
    Invalid(Located),
}

/// A file of a run directory and what writes it.
#[derive(Debug, Clone, Copy)]
pub struct RunFile {
    pub name: &'static str,
    /// Ends the "cannot read" message: `the library is written by the
    /// gait-discovery experiment`.
    pub writer: &'static str,
}

pub const GAITS: RunFile = RunFile {
    name: files::GAITS,
    writer: "the library is written by the gait-discovery experiment",
};
pub const EXEMPLARS: RunFile = RunFile {
    name: files::EXEMPLARS,
    writer: "the exemplars are written by the qualitative experiment",
};
pub const TEACHER_EXEMPLARS: RunFile = RunFile {
    name: files::TEACHER_EXEMPLARS,
    writer: "the exemplars are written by the qualitative experiment",
};
pub const OBSTACLE_SPACES: RunFile = RunFile {
    name: files::OBSTACLE_SPACES,
    writer: "the obstacle spaces are written by the virtual-evaluation experiment",
};

impl RunFile {
    /// The file in run directory `dir`.
    pub fn path(self, dir: &Path) -> PathBuf {
        dir.join(self.name)
    }

    /// Its text.
    pub fn read(self, dir: &Path) -> Result<Text, RunFileError> {
        read_text(&self.path(dir), self.writer.to_owned())
    }
}

/// A file's text and its path, to place a parse error.
#[derive(Debug)]
pub struct Text {
    pub file: String,
    pub text: String,
}

impl Text {
    /// Places a parse error of this text at its line and column.
    pub fn locate(&self, e: ParseError) -> RunFileError {
        RunFileError::Invalid(Located {
            file: self.file.clone(),
            at: position(&self.text, e.offset),
            field: None,
            message: one_line(&e.message),
        })
    }
}

/// Reads `path`; `writer` ends the "cannot read" message.
pub fn read_text(path: &Path, writer: String) -> Result<Text, RunFileError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|error| RunFileError::Read {
        file: file.clone(),
        writer,
        error,
    })?;
    Ok(Text { file, text })
}

/// `gaitfarm gaits show DIR`.
pub fn show_gaits(dir: &Path) -> Result<String, RunFileError> {
    let t = GAITS.read(dir)?;
    commands::show_gaits(&t.text).map_err(|e| t.locate(e))
}

/// `gaitfarm exemplars show DIR`: chapter 8's, then the teacher's when it
/// wrote any.
pub fn show_exemplars(dir: &Path) -> Result<String, RunFileError> {
    let t = EXEMPLARS.read(dir)?;
    let mut out = commands::show_exemplars(&t.text).map_err(|e| t.locate(e))?;
    if TEACHER_EXEMPLARS.path(dir).exists() {
        let t = TEACHER_EXEMPLARS.read(dir)?;
        let teacher = commands::show_exemplars(&t.text).map_err(|e| t.locate(e))?;
        out.push_str("\nThe teacher's (chapter 9, gaitfarm's):\n");
        out.push_str(&teacher);
    }
    Ok(out)
}

/// `gaitfarm obstacles show DIR`.
pub fn show_obstacles(dir: &Path) -> Result<String, RunFileError> {
    let t = OBSTACLE_SPACES.read(dir)?;
    commands::show_obstacles(&t.text).map_err(|e| t.locate(e))
}
