//! `gaitfarm slurm`: a run as a chain of Slurm jobs over a run directory on
//! a shared file system. Each stage is one array job of N shard tasks
//! (`gaitfarm run --resume DIR --stage S --shard K/N`), followed by a
//! gather job (`gaitfarm gather`) that depends on it (`afterok`); the next
//! stage's array depends on that gather. Everything goes in `DIR/slurm/`:
//!
//! ```text
//! DIR/slurm/
//!   NN-<experiment>__<stage>.array.sbatch   step NN: the stage's shards
//!   NN-<experiment>__<stage>.gather.sbatch  step NN: its gather
//!   submit.sh       submits the steps from FIRST (default 0), each after
//!                   the previous, the first after job AFTER if given
//!   logs/           one log per task and per gather
//!   failed.log      one line per failed task, with the command to rerun it
//!   jobs.txt        `step script job-id` per submitted job (appended by
//!                   submit.sh, whoever runs it)
//! ```
//!
//! **A stage that runs in rounds** has as many rounds as its data asks
//! for, unknown when the chain is submitted, so the chain extends itself:
//! its two scripts take the round as their argument (`--round R`; logs
//! `….round-R.shard-K.log` and `….round-R.log`), `submit.sh` stops after
//! submitting a round's gather, and that gather job, once it succeeded,
//! runs `submit.sh` again: for round R+1's array and gather when the stage
//! asked for another round, else for the steps after the stage, each time
//! after itself (`afterok` on the running gather job). The chain after a
//! repeating stage is therefore submitted by its last round's gather and
//! waits for it.
//!
//! A shard task computes only its shard's units that are not journaled yet,
//! so rerunning a task, or the whole chain, repeats no finished work.

use std::fmt::Write as _;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{Context, bail};

use crate::plan::RunPlan;
use crate::rounds::stage_stem;
use crate::shell::{join, quote};

/// What to write (and submit).
#[derive(Debug)]
pub struct SlurmPlan {
    /// Absolute paths: tasks run elsewhere, in other directories.
    pub gaitfarm: PathBuf,
    pub dir: PathBuf,
    pub shards: u64,
    /// Workers per task; `None`: `$SLURM_CPUS_PER_TASK` (else 1).
    pub workers: Option<usize>,
    /// Passed to every `sbatch`.
    pub sbatch_options: Vec<String>,
}

/// One job script of the chain.
#[derive(Debug)]
struct Step {
    file: String,
    text: String,
    /// A step of a stage that runs in rounds (its script takes the round).
    repeats: bool,
}

/// The steps of a stage that runs in rounds: what its gather submits.
#[derive(Debug, Clone, Copy)]
struct Repeat<'a> {
    /// The step of the stage's array (the next round's first step).
    array_step: usize,
    /// The first step after the stage.
    after_step: usize,
    /// The stage's marker, which exists once its last round is gathered.
    done_marker: &'a Path,
}

/// Writes the chain's scripts for `plan`'s stages into `DIR/slurm/`;
/// returns the path of `submit.sh`.
pub fn write(run: &RunPlan, slurm: &SlurmPlan) -> anyhow::Result<PathBuf> {
    let here = slurm.dir.join("slurm");
    let logs = here.join("logs");
    fs::create_dir_all(&logs).with_context(|| format!("creating {}", logs.display()))?;
    let stages = run.stages();
    let width = (stages.len() * 2).to_string().len().max(2);
    let mut steps = Vec::new();
    for (_, stage) in &stages {
        let key = stage.key();
        let name = stage_stem(&key);
        let n = steps.len();
        let array = format!("{n:0width$}-{name}.array.sbatch");
        let gather = format!("{:0width$}-{name}.gather.sbatch", n + 1);
        let repeats = stage.repeats();
        let marker = crate::state::RunState::path(&slurm.dir)
            .join("gathered")
            .join(&name);
        let repeat = repeats.then_some(Repeat {
            array_step: n,
            after_step: n + 2,
            done_marker: &marker,
        });
        steps.push(Step {
            text: array_script(slurm, &here, &key.to_string(), &array, n + 1, repeats),
            file: array,
            repeats,
        });
        steps.push(Step {
            text: gather_script(slurm, &here, &key.to_string(), &gather, repeat),
            file: gather,
            repeats,
        });
    }
    for step in &steps {
        let path = here.join(&step.file);
        fs::write(&path, &step.text).with_context(|| format!("writing {}", path.display()))?;
    }
    let submit = here.join("submit.sh");
    fs::write(&submit, submit_script(slurm, &steps))
        .with_context(|| format!("writing {}", submit.display()))?;
    Ok(submit)
}

/// What a failed task or gather appends to `failed.log` and its log.
fn report_failure(here: &Path, what: &str, log: &str, rerun: &str) -> String {
    let failed = quote(&here.join("failed.log").to_string_lossy());
    format!(
        "if [ \"$status\" -ne 0 ]; then\n  \
         line=\"gaitfarm: {what} failed (exit $status) on $(hostname); log: {log}; {rerun}\"\n  \
         echo \"$line\" >&2\n  \
         echo \"$line\" >> {failed}\n\
         fi\nexit \"$status\"\n"
    )
}

fn array_script(
    slurm: &SlurmPlan,
    here: &Path,
    stage: &str,
    file: &str,
    next_step: usize,
    repeats: bool,
) -> String {
    let n = slurm.shards;
    let stem = file.trim_end_matches(".sbatch");
    // A round's logs: `….round-R.shard-K.log` (submit.sh names them).
    let (log_stem, round_arg, what) = if repeats {
        (
            format!("{stem}.round-${{round}}"),
            " --round \"$round\"",
            format!("stage {stage} round $round"),
        )
    } else {
        (stem.to_owned(), "", format!("stage {stage}"))
    };
    let log = here.join("logs").join(format!(
        "{}.shard-%a.log",
        if repeats {
            format!("{stem}.round-1")
        } else {
            stem.to_owned()
        }
    ));
    let task_log = here
        .join("logs")
        .join(format!("{log_stem}.shard-${{SLURM_ARRAY_TASK_ID}}.log"));
    let workers = slurm.workers.map_or_else(
        || "\"${SLURM_CPUS_PER_TASK:-1}\"".to_owned(),
        |w| w.to_string(),
    );
    let dir = slurm.dir.to_string_lossy();
    let command = format!(
        "{} run --resume {} --stage {}{round_arg} --shard \"$shard\" --workers {workers} --quiet",
        quote(&slurm.gaitfarm.to_string_lossy()),
        quote(&dir),
        quote(stage)
    );
    let script = here.join(file);
    let submit = here.join("submit.sh");
    // Escaped for the double-quoted `line=` of report_failure.
    let rerun = if repeats {
        let rerun_log = here
            .join("logs")
            .join(format!("{stem}.round-$round.shard-%a.log"));
        format!(
            "rerun just this shard, then the round's gather and what follows it, with: \
             rerun=\\$(sbatch --parsable --array=${{SLURM_ARRAY_TASK_ID}} --output={} {} $round) && bash {} {next_step} \\$rerun $round \
             (several failed shards: --array=K1,K2,...; without Slurm: {} run --resume {} --stage {} --round $round --shard $shard)",
            quote(&rerun_log.to_string_lossy()),
            quote(&script.to_string_lossy()),
            quote(&submit.to_string_lossy()),
            quote(&slurm.gaitfarm.to_string_lossy()),
            quote(&dir),
            quote(stage),
        )
    } else {
        format!(
            "rerun just this shard, then the gathers and stages after it, with: \
             rerun=\\$(sbatch --parsable --array=${{SLURM_ARRAY_TASK_ID}} {}) && bash {} {next_step} \\$rerun \
             (several failed shards: --array=K1,K2,...; without Slurm: {} run --resume {} --stage {} --shard $shard)",
            quote(&script.to_string_lossy()),
            quote(&submit.to_string_lossy()),
            quote(&slurm.gaitfarm.to_string_lossy()),
            quote(&dir),
            quote(stage),
        )
    };
    let mut s = String::new();
    let _ = writeln!(s, "#!/bin/bash");
    let _ = writeln!(s, "#SBATCH --job-name=gaitfarm-{}", stage.replace('/', "-"));
    let _ = writeln!(s, "#SBATCH --array=0-{}", n - 1);
    let _ = writeln!(s, "#SBATCH --output={}", log.display());
    if repeats {
        let _ = writeln!(
            s,
            "# gaitfarm: round R (the argument, default 1) of stage {stage}, which runs in rounds,\n\
             # shard $SLURM_ARRAY_TASK_ID of {n}, of the run in {dir}."
        );
    } else {
        let _ = writeln!(
            s,
            "# gaitfarm: stage {stage}, shard $SLURM_ARRAY_TASK_ID of {n}, of the run in {dir}."
        );
    }
    let _ = writeln!(s, "set -uo pipefail");
    if repeats {
        let _ = writeln!(s, "round=\"${{1:-1}}\"");
    }
    let _ = writeln!(s, "shard=\"${{SLURM_ARRAY_TASK_ID}}/{n}\"");
    let _ = writeln!(s, "{command}");
    let _ = writeln!(s, "status=$?");
    s + &report_failure(
        here,
        &format!("{what} shard $shard"),
        &task_log.to_string_lossy(),
        &rerun,
    )
}

fn gather_script(
    slurm: &SlurmPlan,
    here: &Path,
    stage: &str,
    file: &str,
    repeat: Option<Repeat<'_>>,
) -> String {
    let stem = file.trim_end_matches(".sbatch");
    let (log, task_log) = match repeat {
        None => {
            let log = here.join("logs").join(format!("{stem}.log"));
            (log.clone(), log)
        }
        Some(_) => (
            here.join("logs").join(format!("{stem}.round-1.log")),
            here.join("logs").join(format!("{stem}.round-$round.log")),
        ),
    };
    let dir = slurm.dir.to_string_lossy();
    let mut command = join([
        slurm.gaitfarm.to_string_lossy().as_ref(),
        "gather",
        "--out",
        &dir,
        "--stage",
        stage,
        "--quiet",
    ]);
    if repeat.is_some() {
        command += " --round \"$round\"";
    }
    let mut s = String::new();
    let _ = writeln!(s, "#!/bin/bash");
    let _ = writeln!(
        s,
        "#SBATCH --job-name=gaitfarm-gather-{}",
        stage.replace('/', "-")
    );
    let _ = writeln!(s, "#SBATCH --output={}", log.display());
    match repeat {
        None => {
            let _ = writeln!(
                s,
                "# gaitfarm: checks and gathers stage {stage} of the run in {dir}."
            );
        }
        Some(_) => {
            let _ = writeln!(
                s,
                "# gaitfarm: checks and gathers round R (the argument, default 1) of stage {stage},\n\
                 # which runs in rounds, of the run in {dir}; then submits the next round, or,\n\
                 # after the stage's last round, the steps after it."
            );
        }
    }
    let _ = writeln!(s, "set -uo pipefail");
    if repeat.is_some() {
        let _ = writeln!(s, "round=\"${{1:-1}}\"");
    }
    let _ = writeln!(s, "{command}");
    let _ = writeln!(s, "status=$?");
    let what = match repeat {
        None => format!("the gather of stage {stage}"),
        Some(r) => {
            let submit = quote(&here.join("submit.sh").to_string_lossy());
            let _ = writeln!(
                s,
                "if [ \"$status\" -eq 0 ]; then\n  \
                 if [ -e {marker} ]; then\n    \
                 # The stage's last round: the chain after it, after this job.\n    \
                 bash {submit} {after} \"$SLURM_JOB_ID\"\n  \
                 else\n    \
                 # Another round, after this job.\n    \
                 bash {submit} {array} \"$SLURM_JOB_ID\" $((round + 1))\n  \
                 fi\n  \
                 status=$?\n\
                 fi",
                marker = quote(&r.done_marker.to_string_lossy()),
                after = r.after_step,
                array = r.array_step,
            );
            format!("the gather of stage {stage} round $round")
        }
    };
    let mut rerun =
        "its log names the units and shards that are missing; rerun those shards".to_owned();
    if let Some(r) = repeat {
        // Escaped for the double-quoted `line=` of report_failure.
        let _ = write!(
            rerun,
            ", then this gather and what follows it with: bash {} {} \\\"\\\" $round",
            quote(&here.join("submit.sh").to_string_lossy()),
            r.array_step + 1
        );
    }
    s + &report_failure(here, &what, &task_log.to_string_lossy(), &rerun)
}

fn submit_script(slurm: &SlurmPlan, steps: &[Step]) -> String {
    let files: Vec<&str> = steps.iter().map(|s| s.file.as_str()).collect();
    let repeats: Vec<&str> = steps
        .iter()
        .map(|s| if s.repeats { "1" } else { "0" })
        .collect();
    format!(
        r#"#!/bin/bash
# Submits gaitfarm's chain of Slurm jobs for the run in {dir}.
# Usage: submit.sh [FIRST [AFTER [ROUND]]]: the steps from FIRST (default 0) on,
# each after the one before (afterok), the first after job AFTER if given.
# A stage that runs in rounds is submitted as its round ROUND (default 1);
# submitting stops after a round's gather, which submits what follows it.
# Prints one line per job: STEP SCRIPT JOB-ID (also appended to jobs.txt).
set -euo pipefail
here={here}
steps=({steps})
repeats=({repeats})
options=({options})
first=${{1:-0}}
dep=${{2:-}}
round=${{3:-1}}
for ((i = first; i < ${{#steps[@]}}; i++)); do
  args=(--parsable)
  if [ -n "$dep" ]; then
    args+=(--dependency="afterok:$dep" --kill-on-invalid-dep=yes)
  fi
  script_args=()
  name=${{steps[i]}}
  if [ "${{repeats[i]}}" = 1 ]; then
    stem=${{steps[i]%.sbatch}}
    case ${{steps[i]}} in
      *.array.sbatch) args+=(--output="$here/logs/$stem.round-$round.shard-%a.log") ;;
      *) args+=(--output="$here/logs/$stem.round-$round.log") ;;
    esac
    script_args=("$round")
    name="${{steps[i]}}:round-$round"
  fi
  id=$(sbatch "${{args[@]}}" ${{options[@]+"${{options[@]}}"}} "$here/${{steps[i]}}" ${{script_args[@]+"${{script_args[@]}}"}})
  id=${{id%%;*}}
  echo "$i $name $id" | tee -a "$here/jobs.txt"
  dep=$id
  if [ "${{repeats[i]}}" = 1 ] && [[ ${{steps[i]}} == *.gather.sbatch ]]; then
    break
  fi
done
"#,
        dir = slurm.dir.display(),
        here = quote(&slurm.dir.join("slurm").to_string_lossy()),
        steps = join(files),
        repeats = repeats.join(" "),
        options = join(&slurm.sbatch_options),
    )
}

/// A submitted job.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Job {
    pub step: usize,
    pub script: String,
    pub id: String,
}

/// Runs `submit.sh` and returns the jobs it submitted (which it also
/// appends to `DIR/slurm/jobs.txt`).
pub fn submit(submit: &Path) -> anyhow::Result<Vec<Job>> {
    let out = Command::new("bash")
        .arg(submit)
        .output()
        .with_context(|| format!("running {}", submit.display()))?;
    let stdout = String::from_utf8_lossy(&out.stdout);
    if !out.status.success() {
        bail!(
            "{} failed ({}): {}; submitted so far: {}",
            submit.display(),
            out.status,
            String::from_utf8_lossy(&out.stderr).trim(),
            stdout.trim()
        );
    }
    parse_jobs(&stdout)
}

fn parse_jobs(stdout: &str) -> anyhow::Result<Vec<Job>> {
    stdout
        .lines()
        .map(|line| {
            let mut words = line.split_whitespace();
            let (Some(step), Some(script), Some(id), None) =
                (words.next(), words.next(), words.next(), words.next())
            else {
                bail!("unexpected line from submit.sh: {line:?}");
            };
            let step = step.parse().with_context(|| format!("step in {line:?}"))?;
            anyhow::ensure!(
                id.chars().all(|c| c.is_ascii_digit()),
                "job id {id:?} is not a number"
            );
            Ok(Job {
                step,
                script: script.to_owned(),
                id: id.to_owned(),
            })
        })
        .collect()
}

/// Whether `sbatch` is on `PATH`.
pub fn have_sbatch() -> bool {
    std::env::var_os("PATH")
        .is_some_and(|paths| std::env::split_paths(&paths).any(|d| d.join("sbatch").is_file()))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The chain of a stage in rounds: its scripts take the round, submit.sh
    /// stops after its gather, and the gather goes on from the stage's
    /// marker. (The real thing runs in `tests/tests/slurm.rs`.)
    #[test]
    fn a_stage_in_rounds_is_a_chain_that_extends_itself() {
        let tmp = crate::output::tests::TempDir::new();
        let manifest = crate::manifest_file::load(None).unwrap();
        let run = RunPlan::new(manifest, &["diagnostics".into()], tmp.path().into(), 0).unwrap();
        let plan = SlurmPlan {
            gaitfarm: "/bin/gaitfarm".into(),
            dir: tmp.path().into(),
            shards: 3,
            workers: Some(0),
            sbatch_options: Vec::new(),
        };
        let submit = write(&run, &plan).unwrap();
        let here = tmp.path().join("slurm");
        let read = |f: &str| fs::read_to_string(here.join(f)).unwrap();
        let array = read("00-diagnostics__converge.array.sbatch");
        assert!(array.contains("--stage diagnostics/converge --round \"$round\" --shard"));
        let gather = read("01-diagnostics__converge.gather.sbatch");
        assert!(gather.contains("--round \"$round\""));
        assert!(gather.contains("gathered/diagnostics__converge"));
        assert!(gather.contains("submit.sh 0 \"$SLURM_JOB_ID\" $((round + 1))"));
        assert!(gather.contains("submit.sh 2 \"$SLURM_JOB_ID\""));
        let settled = read("02-diagnostics__settled.array.sbatch");
        assert!(!settled.contains("--round"));
        assert!(read("submit.sh").contains("repeats=(1 1 0 0)"));
        for f in [
            submit.clone(),
            here.join("00-diagnostics__converge.array.sbatch"),
            here.join("01-diagnostics__converge.gather.sbatch"),
        ] {
            let ok = Command::new("bash").arg("-n").arg(&f).status().unwrap();
            assert!(ok.success(), "{} does not parse", f.display());
        }
    }

    #[test]
    fn submit_output_parses_into_jobs() {
        let jobs = parse_jobs("0 00-a__b.array.sbatch 17\n1 01-a__b.gather.sbatch 18\n").unwrap();
        assert_eq!(
            jobs[1],
            Job {
                step: 1,
                script: "01-a__b.gather.sbatch".into(),
                id: "18".into()
            }
        );
        assert!(parse_jobs("0 x 17;cluster\n").is_err());
        assert!(parse_jobs("garbage\n").is_err());
    }
}
