//! A run: the selected experiments' stages in pipeline order. Each stage's
//! missing units are computed by an executor and journaled as they arrive;
//! the stage is then gathered from its journal, in unit order, into the
//! artifacts of the next. Gathering only ever reads the journal, so a run
//! that was resumed, or computed in shards on many machines, writes the
//! same bytes as one that ran straight through.
//!
//! A stage that runs in rounds is walked round by round: each round is
//! prepared from the artifacts the round before left, computed into its
//! own journal, gathered and marked; the stage's `again` then decides
//! whether another follows (see [`crate::rounds`]).

use std::collections::BTreeMap;
use std::fs;

use anyhow::{Context, bail};
use experiments::stage::{Artifacts, Prepared, Stage, StageOutput, round_seed};

use crate::exec::farm::{Farm, UnitsFailed, failures_csv};
use crate::exec::{self, Executor, inprocess::InProcess};
use crate::interrupt::{self, Interrupted};
use crate::journal::{self, Header, StageRecords};
use crate::output::{self, ExperimentResult, Progress, RunRecord};
use crate::plan::{BadInput, RunPlan, Target};
use crate::rounds::Round;
use crate::shard::Shard;
use crate::shell;
use crate::state::{Opened, RunState, StateError};

/// Units that failed every attempt, written by a run that had some.
pub const FAILURES_CSV: &str = "failures.csv";

/// How a run ended without success.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// Nothing was run (exit code 2).
    #[error(transparent)]
    Bad(#[from] BadInput),
    /// Stopped by a signal; the journal is kept (exit code 130).
    #[error("{hint}")]
    Interrupted { hint: String },
    /// The run failed (exit code 1).
    #[error(transparent)]
    Failed(#[from] anyhow::Error),
}

impl From<StateError> for RunError {
    fn from(e: StateError) -> Self {
        RunError::Bad(BadInput::State(e))
    }
}

/// Runs the whole plan, or one shard of one stage (`Target::Shard`).
pub fn run(plan: RunPlan) -> Result<(), RunError> {
    let started = std::time::Instant::now();
    // Bad input first: nothing is written before these pass.
    let worker = (plan.workers > 0)
        .then(exec::find_worker)
        .transpose()
        .map_err(BadInput::from)?;
    // Where the farm's shared-memory state goes: refused (exit 2) when
    // another user could tamper with it.
    let ipc_state = worker
        .as_ref()
        .map(|_| protocol::state::StateDir::for_current_user())
        .transpose()
        .map_err(BadInput::from)?;
    output::check_out_dir(&plan.out, plan.force).map_err(BadInput::from)?;
    RunState::check(&plan.out, &plan.manifest, plan.force)?;
    if let Target::Shard { stage, round, .. } = plan.target {
        require_gathered_before(
            &plan,
            &RunState::existing(&plan.out, &plan.manifest),
            stage,
            round,
        )?;
    }

    let hint = match plan.target {
        Target::Whole => format!(
            "interrupted: the results so far are journaled in {}; resume with `gaitfarm run --resume {}`",
            plan.out.display(),
            shell::quote(&plan.out.to_string_lossy())
        ),
        Target::Shard { .. } => format!(
            "interrupted: the shard's results so far are journaled in {}; run `{}` again to finish it",
            plan.out.display(),
            shell::this_command()
        ),
        Target::Gather { .. } => unreachable!("gather runs through `gather`"),
    };
    interrupt::install(hint.clone()).context("handling Ctrl-C")?;
    let mut exec: Box<dyn Executor> = match worker.zip(ipc_state) {
        None => Box::new(InProcess::new()),
        Some((exe, ipc_state)) => Box::new(
            Farm::start_in(plan.workers, &plan.manifest.manifest.farm, exe, ipc_state)
                .context("starting the workers")?,
        ),
    };
    let whole = plan.target == Target::Whole;
    let (state, opened) = RunState::open(&plan.out, &plan.manifest, &plan.only, whole, plan.force)?;
    if opened == Opened::Resumed && !plan.quiet {
        eprintln!("resuming the partial run in {}", plan.out.display());
    }
    let mut cached = CacheUse::default();
    let result = drive(&plan, &state, Some(exec.as_mut()), &mut cached);
    let stopped = exec.shutdown();
    cached.print(&plan);
    let results = match result {
        Err(e) if e.downcast_ref::<Interrupted>().is_some() || interrupt::requested() => {
            return Err(RunError::Interrupted { hint });
        }
        r => r?,
    };
    stopped.context("stopping the workers")?;
    if let Target::Shard {
        stage,
        round,
        shard,
    } = plan.target
    {
        if !plan.quiet {
            let label = round_of(plan.stages()[stage].1, round).label();
            eprintln!("stage {label} shard {shard}: done");
        }
        return Ok(());
    }
    // Every unit succeeded this time: an earlier run's failures are stale.
    let _ = fs::remove_file(plan.out.join(FAILURES_CSV));
    let record = RunRecord {
        manifest: plan.manifest,
        results,
        workers: exec.workers(),
    };
    output::write_run(&plan.out, &record)
        .with_context(|| format!("writing results to {}", plan.out.display()))?;
    print_end(&plan.out, plan.quiet, &record, Some(started.elapsed()));
    Ok(())
}

/// The end of a run on the terminal: the headline numbers in readable form,
/// the path of the report and the wall time; with `--quiet` only the path.
fn print_end(
    out: &std::path::Path,
    quiet: bool,
    record: &RunRecord,
    wall: Option<std::time::Duration>,
) {
    let report = out.join("report.md");
    if quiet {
        println!("{}", report.display());
        return;
    }
    let rows = output::headline::rows(&record.results);
    let table = output::headline::text(&rows);
    if !table.is_empty() {
        println!("{table}");
    }
    println!(
        "report: {} (and {})",
        report.display(),
        out.join("report.html").display()
    );
    if let Some(wall) = wall {
        println!("wall time: {:.1} s", wall.as_secs_f64());
    }
}

/// Checks and gathers one stage, or one round of one (`Target::Gather`),
/// from its journals; after the run's last stage (its last round), writes
/// the run directory's files.
pub fn gather(plan: RunPlan) -> Result<(), RunError> {
    let Target::Gather { stage, round } = plan.target else {
        unreachable!("gather needs Target::Gather");
    };
    let state = RunState::existing(&plan.out, &plan.manifest);
    require_gathered_before(&plan, &state, stage, round)?;
    let results = drive(&plan, &state, None, &mut CacheUse::default())?;
    let stages = plan.stages();
    let s = stages[stage].1;
    let label = round_of(s, round).label();
    if s.repeats() && !state.is_gathered(&s.key()) {
        if !plan.quiet {
            eprintln!("stage {label}: gathered; round {} comes next", round + 1);
        }
        return Ok(());
    }
    let done = if s.repeats() {
        format!("{label}: gathered, the stage's last round")
    } else {
        format!("{label}: gathered")
    };
    if stage + 1 < stages.len() {
        if !plan.quiet {
            eprintln!("stage {done}");
        }
        return Ok(());
    }
    let record = RunRecord {
        manifest: plan.manifest,
        results,
        workers: Vec::new(),
    };
    output::write_run(&plan.out, &record)
        .with_context(|| format!("writing results to {}", plan.out.display()))?;
    if !plan.quiet {
        eprintln!("stage {done}; results in {}", plan.out.display());
    }
    print_end(&plan.out, plan.quiet, &record, None);
    Ok(())
}

/// Refuses unless every stage before `stage` was gathered and, for a
/// stage that runs in rounds, `round` may run now.
fn require_gathered_before(
    plan: &RunPlan,
    state: &RunState,
    stage: usize,
    round: u32,
) -> Result<(), StateError> {
    let stages = plan.stages();
    stages[..stage]
        .iter()
        .try_for_each(|(_, s)| state.require_gathered(&s.key(), s.repeats()))?;
    let s = stages[stage].1;
    if s.repeats() {
        state.require_round(&s.key(), round)?;
    }
    Ok(())
}

/// Round `round` of `stage`, or the whole stage if it does not repeat.
fn round_of(stage: &dyn Stage, round: u32) -> Round {
    if stage.repeats() {
        Round::nth(stage.key(), round)
    } else {
        Round::whole(stage.key())
    }
}

/// What the stage cache gave a run: the stages reused, the entries that
/// could not be trusted (recomputed), the stages stored.
#[derive(Debug, Default)]
struct CacheUse {
    reused: Vec<String>,
    bad: Vec<String>,
    stored: usize,
    computed: usize,
}

impl CacheUse {
    /// Says on stderr what was reused and how large the cache is.
    fn print(&self, plan: &RunPlan) {
        let Some(cache) = &plan.cache else {
            return;
        };
        // Said even with --quiet (a sweep's points run quietly).
        if !self.reused.is_empty() {
            eprintln!(
                "reused from the cache: {} of {} stage(s): {}",
                self.reused.len(),
                self.reused.len() + self.computed,
                self.reused.join(", ")
            );
        }
        if plan.quiet {
            return;
        }
        let (entries, bytes) = cache.size();
        eprintln!(
            "cache: {} ({entries} entries, {}; `gaitfarm cache prune` shrinks it)",
            cache.dir().display(),
            crate::cache::human(bytes)
        );
    }
}

/// What a run does with one stage.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Role {
    /// Compute the missing units (of one shard, or all), journal them.
    Compute(Option<Shard>),
    /// Only gather (the units must all be journaled).
    Gather,
}

/// Walks the plan's stages (and rounds) up to its target; returns the
/// results of the experiments whose stages were all gathered.
fn drive(
    plan: &RunPlan,
    state: &RunState,
    mut exec: Option<&mut dyn Executor>,
    cached: &mut CacheUse,
) -> anyhow::Result<Vec<ExperimentResult>> {
    let progress = Progress::new(plan.quiet);
    let stages = plan.stages();
    let mut artifacts = Artifacts::default();
    let mut results = Vec::new();
    let mut output = StageOutput::default();
    let mut rounds = Vec::new();
    for (i, &(experiment, stage)) in stages.iter().enumerate() {
        let key = stage.key();
        let mut round = 1;
        // Rounds of a repeating stage; a stage that does not repeat has one.
        let stop = loop {
            let this = round_of(stage, round);
            let role = match plan.target {
                Target::Whole => Role::Compute(None),
                Target::Shard {
                    stage,
                    round: r,
                    shard,
                } if stage == i && r == round => Role::Compute(Some(shard)),
                Target::Shard { .. } | Target::Gather { .. } => Role::Gather,
            };
            let target = plan.target == (Target::Gather { stage: i, round });
            let prepared = plan.prepare(experiment, stage, &artifacts);
            let header = Header {
                manifest: state.digest.clone(),
                stage: this.label(),
                shard: None,
                units: prepared.units,
                // The science's build is part of what a result depends on.
                context: journal::digest(
                    &[
                        prepared.context.as_slice(),
                        experiments::BUILD_FINGERPRINT.as_bytes(),
                    ]
                    .concat(),
                ),
            };
            let mut records = journal::read_stage(&state.journal_dir(), &this, &header)?;
            if !plan.quiet {
                for (path, bytes) in &records.torn {
                    eprintln!(
                        "{}: ignoring a torn or corrupt tail of {bytes} bytes; its units are computed again",
                        path.display()
                    );
                }
            }
            check_doubled(&this, &records)?;
            // Only a whole run uses the cache (and never for the farm's
            // own diagnostics, whose point is to compute).
            let cache = plan
                .cache
                .as_ref()
                .filter(|_| role == Role::Compute(None) && prepared.units > 0)
                .filter(|_| experiment.name != experiments::stage::diagnostics::EXPERIMENT.name);
            let cache_key = cache.map(|_| {
                crate::cache::key(
                    &this.label(),
                    prepared.units,
                    &header.context,
                    round_seed(plan.manifest.manifest.seed, this.number.unwrap_or(1)),
                )
            });
            let mut reused = false;
            if let (Some(cache), Some(key)) = (cache, &cache_key)
                && (records.outputs.len() as u64) < prepared.units
            {
                match cache.get(key, &this.label(), prepared.units) {
                    crate::cache::Lookup::Hit(outputs) => {
                        reuse(state, &this, &header, outputs, &mut records.outputs)?;
                        cached.reused.push(this.label());
                        reused = true;
                    }
                    crate::cache::Lookup::Miss => {}
                    crate::cache::Lookup::Bad(why) => {
                        eprintln!("{why}; computing stage {} again", this.label());
                        cached.bad.push(why);
                    }
                }
            }
            if cache.is_some() && !reused {
                cached.computed += 1;
            }
            if let Role::Compute(shard) = role {
                let exec = exec
                    .as_deref_mut()
                    .context("no executor to compute units")?;
                compute(
                    plan,
                    state,
                    exec,
                    stage,
                    &this,
                    &prepared,
                    Header { shard, ..header },
                    &mut records.outputs,
                    &progress,
                )
                .with_context(|| format!("running stage {}", this.label()))?;
                if shard.is_some() {
                    // A shard computes and journals; the gather job merges.
                    return Ok(results);
                }
            }
            let outputs = complete(plan, &this, prepared.units, records)?;
            if let (Some(cache), Some(key), false) = (cache, &cache_key, reused)
                && !cache.contains(key)
            {
                match cache.put(key, &this.label(), outputs.iter()) {
                    Ok(()) => cached.stored += 1,
                    // A cache that cannot be written costs only time.
                    Err(e) => eprintln!(
                        "cache {}: cannot store stage {}: {e}",
                        cache.dir().display(),
                        this.label()
                    ),
                }
            }
            stage
                .gather(&prepared.context, &outputs, &mut artifacts, &mut output)
                .with_context(|| format!("gathering stage {}", this.label()))?;
            let mark = role == Role::Compute(None) || target;
            let again = stage.again(&artifacts);
            if mark && this.number.is_some() {
                state.mark_round_gathered(&this)?;
            }
            if !again {
                if mark {
                    state.mark_gathered(&key, this.number)?;
                }
                if let Some(n) = this.number {
                    rounds.push((key, n));
                }
                break target;
            }
            if target {
                // The next round is the next gather's.
                progress.finish();
                return Ok(results);
            }
            round += 1;
        };
        if stages
            .get(i + 1)
            .is_none_or(|(e, _)| e.name != experiment.name)
        {
            results.push(ExperimentResult {
                experiment,
                output: std::mem::take(&mut output),
                rounds: std::mem::take(&mut rounds),
            });
        }
        if stop {
            break;
        }
    }
    progress.finish();
    Ok(results)
}

/// Journals the cached `cached` outputs the journal lacks and adds them
/// to `outputs`, so the run directory holds what a computed run holds.
fn reuse(
    state: &RunState,
    this: &Round,
    header: &Header,
    cached: Vec<Vec<u8>>,
    outputs: &mut BTreeMap<u64, Vec<u8>>,
) -> anyhow::Result<()> {
    let path = state.journal_dir().join(journal::file_name(this, None));
    let mut writer = journal::Writer::open(&path, header)?;
    for (unit, output) in (0u64..).zip(cached) {
        if outputs.contains_key(&unit) {
            continue;
        }
        writer.append(unit, &output)?;
        outputs.insert(unit, output);
    }
    writer.sync()?;
    Ok(())
}

/// Computes the units of `header.shard` (all units for `None`) that are
/// not in `outputs`, journaling each as it arrives.
#[allow(clippy::too_many_arguments)]
fn compute(
    plan: &RunPlan,
    state: &RunState,
    exec: &mut dyn Executor,
    stage: &'static dyn Stage,
    this: &Round,
    prepared: &Prepared,
    header: Header,
    outputs: &mut BTreeMap<u64, Vec<u8>>,
    progress: &Progress,
) -> anyhow::Result<()> {
    let wanted: Vec<u64> = match header.shard {
        None => (0..prepared.units).collect(),
        Some(s) => s.units(prepared.units).collect(),
    };
    let missing: Vec<u64> = wanted
        .iter()
        .copied()
        .filter(|u| !outputs.contains_key(u))
        .collect();
    let label = match header.shard {
        None => this.label(),
        Some(s) => format!("{} [{s}]", this.label()),
    };
    let bar = progress.stage(&label, wanted.len() as u64);
    let mut done = (wanted.len() - missing.len()) as u64;
    bar.set(done);
    if !missing.is_empty() {
        let path = state
            .journal_dir()
            .join(journal::file_name(this, header.shard));
        let mut writer = journal::Writer::open(&path, &header)?;
        // A journal that cannot be written fails the stage (the executor
        // cannot be stopped from here; outputs after the error are dropped).
        let mut failed = None;
        let result = exec.run_units(
            stage,
            prepared,
            // Round r's units draw from their own streams (round 1: the seed).
            round_seed(plan.manifest.manifest.seed, this.number.unwrap_or(1)),
            &missing,
            &mut |unit, output| {
                if failed.is_some() {
                    return;
                }
                if let Err(e) = writer.append(unit, &output) {
                    failed = Some(e);
                    return;
                }
                outputs.insert(unit, output);
                done += 1;
                bar.set(done);
            },
        );
        // Whatever happened, what was journaled reaches the disk.
        writer.sync()?;
        if let Some(e) = failed {
            return Err(e.into());
        }
        if let Err(e) = result {
            return Err(match e.downcast::<UnitsFailed>() {
                Ok(units) => record_failures(plan, units),
                Err(e) => e,
            });
        }
    }
    bar.finish();
    Ok(())
}

/// Writes `DIR/failures.csv` for units that failed every attempt; the
/// other outputs are journaled, so a rerun retries only these.
fn record_failures(plan: &RunPlan, units: UnitsFailed) -> anyhow::Error {
    let path = plan.out.join(FAILURES_CSV);
    if let Err(e) = fs::write(&path, failures_csv(&units.failures)) {
        return anyhow::Error::new(e).context(format!("writing {}", path.display()));
    }
    anyhow::anyhow!(
        "{units}; see {}; every other result is journaled: rerun (or \
         `gaitfarm run --resume {}`) to retry only those",
        path.display(),
        shell::quote(&plan.out.to_string_lossy())
    )
}

fn check_doubled(this: &Round, records: &StageRecords) -> anyhow::Result<()> {
    let key = this.label();
    if records.doubled.is_empty() {
        return Ok(());
    }
    let files: Vec<String> = records
        .files
        .iter()
        .map(|f| f.display().to_string())
        .collect();
    bail!(
        "stage {key}: {} unit(s) are journaled more than once ({}): shards of different splits \
         overlap; remove the files of the wrong split among {}",
        records.doubled.len(),
        list(&records.doubled),
        files.join(", ")
    )
}

/// The outputs in unit order, or an error naming the missing units and the
/// shards (of the splits seen) that hold them.
fn complete(
    plan: &RunPlan,
    this: &Round,
    units: u64,
    records: StageRecords,
) -> anyhow::Result<Vec<Vec<u8>>> {
    let key = this.label();
    let missing: Vec<u64> = (0..units)
        .filter(|u| !records.outputs.contains_key(u))
        .collect();
    if missing.is_empty() {
        return Ok(records.outputs.into_values().collect());
    }
    let mut counts: Vec<u64> = records.shards.iter().map(|s| s.count).collect();
    counts.sort_unstable();
    counts.dedup();
    let mut rerun = Vec::new();
    for count in counts {
        let mut lacking: Vec<u64> = missing.iter().map(|u| u % count).collect();
        lacking.sort_unstable();
        lacking.dedup();
        rerun.extend(lacking.into_iter().map(|index| Shard { index, count }));
    }
    let hint = if rerun.is_empty() {
        let round = this
            .number
            .map_or_else(String::new, |r| format!(" --round {r}"));
        format!(
            "run its shards (`gaitfarm run ... --out {} --stage {}{round} --shard K/N`)",
            shell::quote(&plan.out.to_string_lossy()),
            this.key
        )
    } else {
        let shards: Vec<String> = rerun.iter().map(ToString::to_string).collect();
        format!("rerun shard(s) {} of it", shards.join(", "))
    };
    bail!(
        "stage {key}: {} of {units} units are missing ({}); {hint}",
        missing.len(),
        list(&missing)
    )
}

/// The first few numbers of `units`, comma-separated.
fn list(units: &[u64]) -> String {
    let mut s: Vec<String> = units.iter().take(10).map(ToString::to_string).collect();
    if units.len() > 10 {
        s.push(format!("… {} more", units.len() - 10));
    }
    format!("unit {}", s.join(", "))
}
