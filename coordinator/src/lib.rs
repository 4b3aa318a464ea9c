//! gaitfarm's coordinator as a library: the executors, manifest loading and
//! the run directory. The `gaitfarm` binary is a thin layer over it.

pub mod exec;
pub mod manifest_file;
pub mod output;
pub mod run;
