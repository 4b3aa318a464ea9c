//! gaitfarm's coordinator as a library: the executors, manifest loading,
//! the journal and run state, and the run directory. The `gaitfarm` binary
//! is a thin layer over it.

pub mod cache;
pub mod compare;
pub mod diagnostics;
pub mod exec;
pub mod interrupt;
pub mod journal;
pub mod manifest_file;
pub mod output;
pub mod plan;
pub mod rounds;
pub mod run;
pub mod run_files;
pub mod shard;
pub mod shell;
pub mod slurm;
pub mod state;
pub mod sweep;
pub mod sweep_error;
pub mod walk;
