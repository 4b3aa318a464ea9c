//! `gaitfarm sweep`: a multirun over a grid of overrides and seeds, as
//! Hydra's `-m` is. `KEY=V1,V2,...` and `KEY=range(a,b,step)` are axes,
//! `KEY=V` a fixed override, `--seeds 1..10` the axis `seed`; every point
//! of their cartesian product (the first axis outermost, seeds innermost)
//! is one run of the manifest with the point's overrides, in its own
//! directory `DIR/<override_dirname>` (the point's overrides sorted by
//! key, `KEY=VALUE` joined with `,`, as Hydra names them).
//!
//! `DIR/sweep.toml` lists the points and is written before any runs; a
//! sweep started again on the same directory with the same arguments
//! skips the points that are complete and resumes a partial one; other
//! arguments are refused (unless `--force`). At the end `DIR/sweep.csv`
//! holds one tidy row per point and metric, the swept keys as columns
//! (with seeds swept: one row per point of the other keys, with the
//! seeds' mean, spread and 95% interval of the mean), and `--plot METRIC`
//! draws `DIR/figures/METRIC-by-KEY.svg` per swept key.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::Context;
use experiments::stage::figure::{Figure, Series, SeriesStyle};
use serde::{Deserialize, Serialize};

use crate::compare::{self, stats};
use crate::manifest_file::{self, LoadedManifest};
use crate::output::rundir::holds_complete_run;
use crate::plan::{BadInput, RunPlan};
use crate::run::{self, RunError};
pub use crate::sweep_error::{MAX_POINTS, SWEEP_TOML, SweepError};

/// The sweep's tidy table.
pub const SWEEP_CSV: &str = "sweep.csv";

#[derive(Debug, clap::Args)]
pub struct SweepArgs {
    /// A manifest file (the embedded `thesis` manifest when omitted), then
    /// `KEY=V1,V2,...` or `KEY=range(a,b,step)` (axes: their cartesian
    /// product is run) and `KEY=V` (the same for every point).
    #[arg(value_name = "MANIFEST] [KEY=VALUES")]
    pub args: Vec<String>,
    /// Seeds: `A..B` (inclusive) or `A,B,C`; the innermost axis `seed`.
    #[arg(long, value_name = "A..B")]
    pub seeds: Option<String>,
    /// The sweep's directory: one run directory per point, sweep.toml,
    /// sweep.csv and figures/.
    #[arg(long, short = 'o')]
    pub out: PathBuf,
    /// Worker processes per run; 0 computes in this process. Default: the
    /// number of cores.
    #[arg(long, short = 'w')]
    pub workers: Option<usize>,
    /// Only these experiments (and their prerequisites), comma-separated.
    #[arg(long, value_delimiter = ',')]
    pub only: Vec<String>,
    /// A metric (`metric` or `experiment/metric` of summary.csv) to draw
    /// against each swept key, with 95% intervals over the seeds.
    #[arg(long, value_name = "METRIC")]
    pub plot: Vec<String>,
    /// Start the sweep afresh: replace DIR's sweep and every point's run.
    #[arg(long)]
    pub force: bool,
    #[command(flatten)]
    pub cache: crate::cache::CacheArgs,
    /// Print no line per point (only the reuse of cached stages, each
    /// point's report path and at the end sweep.csv's path).
    #[arg(long, short = 'q')]
    pub quiet: bool,
}

/// One swept key and its values, as typed.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Axis {
    pub key: String,
    pub values: Vec<String>,
}

/// One point: its directory (under the sweep's) and its overrides.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Point {
    pub dir: String,
    pub overrides: Vec<String>,
}

/// `sweep.toml`.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", deny_unknown_fields)]
pub struct SweepFile {
    /// The manifest's origin (as given) and the digest of its resolved
    /// form before overrides.
    pub manifest: String,
    pub manifest_digest: String,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub only: Vec<String>,
    /// Overrides every point shares.
    #[serde(default)]
    pub fixed: Vec<String>,
    /// The swept keys, outermost first (`seed` last when seeds are swept).
    pub axes: Vec<Axis>,
    pub points: Vec<Point>,
}

impl SweepFile {
    /// The swept keys other than `seed`.
    fn keys(&self) -> Vec<&str> {
        self.axes
            .iter()
            .map(|a| a.key.as_str())
            .filter(|k| *k != "seed")
            .collect()
    }

    fn seeds_swept(&self) -> bool {
        self.axes.iter().any(|a| a.key == "seed")
    }
}

/// Splits `text` at the commas outside brackets, braces and quotes.
fn split_top(text: &str) -> Vec<String> {
    let (mut out, mut cur, mut depth, mut quote) = (Vec::new(), String::new(), 0i32, None);
    for c in text.chars() {
        match (quote, c) {
            (Some(q), c) if c == q => quote = None,
            (Some(_), _) => {}
            (None, '"' | '\'') => quote = Some(c),
            (None, '[' | '{' | '(') => depth += 1,
            (None, ']' | '}' | ')') => depth -= 1,
            (None, ',') if depth == 0 => {
                out.push(std::mem::take(&mut cur));
                continue;
            }
            _ => {}
        }
        cur.push(c);
    }
    out.push(cur);
    out.into_iter().map(|s| s.trim().to_owned()).collect()
}

/// The values of `range(a,b,step)` (b excluded, as Python's and Hydra's),
/// formatted with no more decimals than `a` and `step` have.
fn range_values(text: &str, inner: &str) -> Result<Vec<String>, SweepError> {
    let bad = |m: &str| SweepError::Axis {
        text: text.to_owned(),
        message: m.to_owned(),
    };
    let parts: Vec<&str> = inner.split(',').map(str::trim).collect();
    let (a, b, step) = match parts.as_slice() {
        [a, b] => (*a, *b, "1"),
        [a, b, s] => (*a, *b, *s),
        _ => return Err(bad("expected range(start, stop[, step])")),
    };
    let num = |s: &str| {
        s.parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| bad(&format!("`{s}` is not a number")))
    };
    let (x0, x1, dx) = (num(a)?, num(b)?, num(step)?);
    if dx == 0.0 || (x1 - x0) / dx < 0.0 {
        return Err(bad(
            "the step must be non-zero and lead from start towards stop",
        ));
    }
    let decimals = |s: &str| s.split_once('.').map_or(0, |(_, d)| d.len());
    let places = decimals(a).max(decimals(step));
    let n = ((x1 - x0) / dx - 1e-9).ceil().max(0.0) as usize;
    if n > MAX_POINTS {
        return Err(SweepError::TooMany { points: n });
    }
    Ok((0..n)
        .map(|i| {
            let v = x0 + i as f64 * dx;
            if places == 0 {
                format!("{}", v.round() as i64)
            } else {
                let s = format!("{v:.places$}");
                let s = s.trim_end_matches('0');
                s.strip_suffix('.').unwrap_or(s).to_owned()
            }
        })
        .collect())
}

/// The seeds of `--seeds`: `A..B` (inclusive) or `A,B,C`.
pub fn parse_seeds(text: &str) -> Result<Vec<String>, SweepError> {
    let bad = || SweepError::Seeds {
        text: text.to_owned(),
    };
    let seeds: Vec<u64> = match text.split_once("..") {
        Some((a, b)) => {
            let a: u64 = a.trim().parse().map_err(|_| bad())?;
            let b: u64 = b
                .trim()
                .trim_start_matches('=')
                .parse()
                .map_err(|_| bad())?;
            if b < a || b - a >= MAX_POINTS as u64 {
                return Err(bad());
            }
            (a..=b).collect()
        }
        None => text
            .split(',')
            .map(|s| s.trim().parse().map_err(|_| bad()))
            .collect::<Result<_, _>>()?,
    };
    Ok(seeds.iter().map(ToString::to_string).collect())
}

/// The fixed overrides and the axes of the `KEY=...` arguments.
pub fn parse_axes(
    args: &[String],
    seeds: Option<&str>,
) -> Result<(Vec<String>, Vec<Axis>), BadInput> {
    let mut fixed = Vec::new();
    let mut axes: Vec<Axis> = Vec::new();
    let mut keys: Vec<String> = Vec::new();
    for text in args {
        let o = manifest_file::Override::parse(text)?;
        if keys.contains(&o.key) {
            return Err(SweepError::KeyTwice { key: o.key }.into());
        }
        keys.push(o.key.clone());
        let (_, raw) = text.split_once('=').expect("an override has `=`");
        let raw = raw.trim();
        let values = match raw.strip_prefix("range(").and_then(|r| r.strip_suffix(')')) {
            Some(inner) => range_values(text, inner)?,
            None => split_top(raw),
        };
        if values.iter().any(String::is_empty) {
            return Err(SweepError::Axis {
                text: text.clone(),
                message: "an empty value".into(),
            }
            .into());
        }
        match values.as_slice() {
            [one] if !raw.starts_with("range(") => fixed.push(format!("{}={one}", o.key)),
            _ => axes.push(Axis { key: o.key, values }),
        }
    }
    if let Some(seeds) = seeds {
        if keys.iter().any(|k| k == "seed") {
            return Err(SweepError::SeedTwice.into());
        }
        axes.push(Axis {
            key: "seed".into(),
            values: parse_seeds(seeds)?,
        });
    }
    Ok((fixed, axes))
}

/// Every point of the grid, the first axis outermost.
pub fn points(fixed: &[String], axes: &[Axis]) -> Result<Vec<Point>, SweepError> {
    let total = axes
        .iter()
        .try_fold(1usize, |n, a| n.checked_mul(a.values.len()))
        .filter(|n| *n <= MAX_POINTS)
        .ok_or(SweepError::TooMany { points: usize::MAX })?;
    let mut out = Vec::with_capacity(total);
    for mut i in 0..total {
        let mut chosen = vec![String::new(); axes.len()];
        for (j, a) in axes.iter().enumerate().rev() {
            let n = a.values.len();
            chosen[j] = format!("{}={}", a.key, a.values[i % n]);
            i /= n;
        }
        let overrides: Vec<String> = fixed.iter().cloned().chain(chosen).collect();
        out.push(Point {
            dir: dirname(&overrides),
            overrides,
        });
    }
    Ok(out)
}

/// Hydra's `override_dirname`: the overrides sorted by key, joined by
/// `,`; a `/` in a value becomes `%2F`.
pub fn dirname(overrides: &[String]) -> String {
    let mut sorted: Vec<&String> = overrides.iter().collect();
    sorted.sort_by_key(|o| o.split_once('=').map_or(o.as_str(), |(k, _)| k));
    let joined = sorted
        .iter()
        .map(|s| s.as_str())
        .collect::<Vec<_>>()
        .join(",");
    let name = joined.replace('/', "%2F");
    if name.is_empty() { "base".into() } else { name }
}

/// What `sweep` needs besides its arguments.
#[derive(Debug)]
pub struct Prepared {
    pub file: SweepFile,
    /// Each point's manifest, overrides applied and checked.
    pub manifests: Vec<LoadedManifest>,
}

/// Parses and checks every point (nothing is written): a bad value in any
/// point is one line naming the override and the field.
pub fn prepare(args: &SweepArgs) -> Result<Prepared, BadInput> {
    prepare_parts(&args.args, args.seeds.as_deref(), &args.only)
}

/// [`prepare`] from the positional arguments, `--seeds` and `--only`.
pub fn prepare_parts(
    args: &[String],
    seeds: Option<&str>,
    only: &[String],
) -> Result<Prepared, BadInput> {
    let (path, rest) = manifest_file::split_args(args);
    let base = manifest_file::load(path.as_deref())?;
    let (fixed, axes) = parse_axes(rest, seeds)?;
    let points = points(&fixed, &axes)?;
    let mut manifests = Vec::with_capacity(points.len());
    for p in &points {
        let m = manifest_file::with_overrides(base.clone(), &p.overrides)?;
        RunPlan::new(m.clone(), only, PathBuf::new(), 0)?;
        manifests.push(m);
    }
    let file = SweepFile {
        manifest: base.origin.clone(),
        manifest_digest: crate::journal::digest(
            manifest_file::resolved_toml(&base.manifest).as_bytes(),
        ),
        only: only.to_vec(),
        fixed,
        axes,
        points,
    };
    Ok(Prepared { file, manifests })
}

/// Reads `DIR/sweep.toml`.
pub fn read(dir: &Path) -> Result<SweepFile, SweepError> {
    let path = dir.join(SWEEP_TOML);
    let text = std::fs::read_to_string(&path).map_err(|e| SweepError::Read {
        path: path.clone(),
        message: e.to_string(),
    })?;
    toml::from_str(&text).map_err(|e| SweepError::Read {
        path,
        message: manifest_file::one_line(e.message()),
    })
}

fn sweep_text(file: &SweepFile) -> String {
    let body = toml::to_string(file).expect("a sweep serialises to TOML");
    format!(
        "# gaitfarm sweep: each point is a run directory beside this file, named by its overrides.\n{body}"
    )
}

/// Writes `dir/sweep.toml` for `file`, unless `dir` holds another sweep
/// (refused unless `force`) or is a non-empty directory of something else.
pub fn begin(dir: &Path, file: &SweepFile, force: bool) -> Result<(), RunError> {
    let sweep_path = dir.join(SWEEP_TOML);
    let text = sweep_text(file);
    if sweep_path.is_file() && !force {
        if std::fs::read_to_string(&sweep_path).ok().as_deref() != Some(text.as_str()) {
            return Err(BadInput::from(SweepError::OtherSweep {
                dir: dir.to_owned(),
                file: sweep_path,
            })
            .into());
        }
    } else if !sweep_path.is_file() && std::fs::read_dir(dir).is_ok_and(|mut d| d.next().is_some())
    {
        return Err(BadInput::from(SweepError::NotASweep {
            dir: dir.to_owned(),
        })
        .into());
    }
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    if force {
        let _ = std::fs::remove_file(dir.join(SWEEP_CSV));
    }
    std::fs::write(&sweep_path, &text)
        .with_context(|| format!("writing {}", sweep_path.display()))?;
    Ok(())
}

/// `gaitfarm sweep`.
pub fn sweep(args: &SweepArgs) -> Result<(), RunError> {
    let prepared = prepare(args)?;
    let cache = args.cache.open().map_err(BadInput::from)?;
    let workers = args
        .workers
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, std::num::NonZero::get));
    let dir = &args.out;
    begin(dir, &prepared.file, args.force)?;
    let n = prepared.file.points.len();
    for (i, (point, manifest)) in prepared
        .file
        .points
        .iter()
        .zip(prepared.manifests)
        .enumerate()
    {
        let out = dir.join(&point.dir);
        if !args.force && holds_complete_run(&out) {
            if !args.quiet {
                eprintln!("point {}/{n} {}: complete, skipped", i + 1, point.dir);
            }
            continue;
        }
        if !args.quiet {
            eprintln!("point {}/{n} {}", i + 1, point.dir);
        }
        let mut plan = RunPlan::new(manifest, &args.only, out, workers)?;
        plan.force = args.force;
        plan.quiet = true;
        plan.cache = cache.clone();
        run::run(plan)?;
    }
    let csv = table(dir, &prepared.file)?;
    let csv_path = dir.join(SWEEP_CSV);
    std::fs::write(&csv_path, csv).with_context(|| format!("writing {}", csv_path.display()))?;
    for metric in &args.plot {
        for (name, svg) in plots(dir, &prepared.file, metric)? {
            let figures = dir.join("figures");
            let path = figures.join(format!("{name}.svg"));
            std::fs::create_dir_all(&figures)
                .and_then(|()| std::fs::write(&path, svg))
                .with_context(|| format!("writing {}", path.display()))?;
        }
    }
    if let (Some(cache), false) = (&cache, args.quiet) {
        let (entries, bytes) = cache.size();
        eprintln!(
            "cache: {} ({entries} entries, {}; `gaitfarm cache prune` shrinks it)",
            cache.dir().display(),
            crate::cache::human(bytes)
        );
    }
    println!("{}", csv_path.display());
    Ok(())
}

/// A figure's (x, y) points.
type Points = Vec<(f64, f64)>;

/// One point's metrics: (experiment, metric) → (kind, thesis, measured).
type Metrics = BTreeMap<(String, String), (String, String, f64)>;

fn metrics_of(dir: &Path) -> Result<(Vec<(String, String)>, Metrics), BadInput> {
    let rows = compare::gather(&[dir.to_owned()])?;
    let order = rows
        .iter()
        .map(|c| (c.experiment.clone(), c.metric.clone()))
        .collect();
    let map = rows
        .into_iter()
        .map(|c| {
            let v = c.values.first().copied().unwrap_or(f64::NAN);
            ((c.experiment, c.metric), (c.kind, c.thesis, v))
        })
        .collect();
    Ok((order, map))
}

/// The value of `key` among `overrides`.
fn value_of<'a>(overrides: &'a [String], key: &str) -> &'a str {
    overrides
        .iter()
        .find_map(|o| o.split_once('=').filter(|(k, _)| *k == key).map(|(_, v)| v))
        .unwrap_or("")
}

/// The groups of points that differ only in their seed, in point order:
/// the swept keys' values and the points' directories.
fn groups(file: &SweepFile) -> Vec<(Vec<String>, Vec<&Point>)> {
    let keys = file.keys();
    let mut out: Vec<(Vec<String>, Vec<&Point>)> = Vec::new();
    for p in &file.points {
        let values: Vec<String> = keys
            .iter()
            .map(|k| value_of(&p.overrides, k).to_owned())
            .collect();
        match out.iter_mut().find(|(v, _)| *v == values) {
            Some((_, ps)) => ps.push(p),
            None => out.push((values, vec![p])),
        }
    }
    out
}

/// Every metric of every group: values over the group's points.
#[allow(clippy::type_complexity)]
fn collected(
    dir: &Path,
    file: &SweepFile,
) -> Result<
    Vec<(
        Vec<String>,
        Vec<((String, String), (String, String, Vec<f64>))>,
    )>,
    BadInput,
> {
    let mut out = Vec::new();
    for (values, points) in groups(file) {
        let mut order: Vec<(String, String)> = Vec::new();
        let mut per: BTreeMap<(String, String), (String, String, Vec<f64>)> = BTreeMap::new();
        for p in points {
            let (o, m) = metrics_of(&dir.join(&p.dir))?;
            for k in o {
                if !order.contains(&k) {
                    order.push(k);
                }
            }
            for (k, (kind, thesis, v)) in m {
                per.entry(k)
                    .or_insert_with(|| (kind, thesis, Vec::new()))
                    .2
                    .push(v);
            }
        }
        let rows = order
            .into_iter()
            .map(|k| {
                let v = per.remove(&k).expect("every key was collected");
                (k, v)
            })
            .collect();
        out.push((values, rows));
    }
    Ok(out)
}

/// `sweep.csv`.
pub fn table(dir: &Path, file: &SweepFile) -> Result<Vec<u8>, BadInput> {
    let keys = file.keys();
    let seeds = file.seeds_swept();
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut header: Vec<&str> = keys.clone();
    header.extend(["experiment", "metric", "kind", "thesis"]);
    if seeds {
        header.extend(["seeds", "mean", "sd", "min", "max", "ci95_lo", "ci95_hi"]);
    } else {
        header.push("measured");
    }
    let csv_err = |e: csv::Error| {
        BadInput::from(SweepError::Read {
            path: dir.join(SWEEP_CSV),
            message: e.to_string(),
        })
    };
    w.write_record(&header).map_err(csv_err)?;
    let num = |x: f64| {
        if x.is_finite() {
            format!("{x}")
        } else {
            String::new()
        }
    };
    for (values, rows) in collected(dir, file)? {
        for ((experiment, metric), (kind, thesis, vs)) in rows {
            let mut row: Vec<String> = values.clone();
            row.extend([experiment, metric, kind, thesis]);
            if seeds {
                let s = stats(&vs);
                row.push(s.n.to_string());
                row.extend([s.mean, s.sd, s.min, s.max, s.lo, s.hi].map(num));
            } else {
                row.push(num(vs.first().copied().unwrap_or(f64::NAN)));
            }
            w.write_record(&row).map_err(csv_err)?;
        }
    }
    w.into_inner().map_err(|e| {
        BadInput::from(SweepError::Read {
            path: dir.join(SWEEP_CSV),
            message: e.to_string(),
        })
    })
}

/// File-name-safe `text`.
fn stem(text: &str) -> String {
    text.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// The figures of `--plot METRIC`: per swept key, the metric's mean over
/// the seeds against the key's values with its 95% interval, one series
/// per combination of the other keys.
pub fn plots(
    dir: &Path,
    file: &SweepFile,
    metric: &str,
) -> Result<Vec<(String, String)>, RunError> {
    let wanted = |e: &str, m: &str| m == metric || format!("{e}/{m}") == metric;
    let data = collected(dir, file)?;
    if !data
        .iter()
        .any(|(_, rows)| rows.iter().any(|((e, m), _)| wanted(e, m)))
    {
        return Err(BadInput::from(SweepError::UnknownMetric {
            metric: metric.to_owned(),
        })
        .into());
    }
    let keys = file.keys();
    let mut out = Vec::new();
    for (ki, key) in keys.iter().enumerate() {
        let axis = file
            .axes
            .iter()
            .find(|a| a.key == *key)
            .expect("a swept key");
        let numeric = axis.values.iter().all(|v| v.parse::<f64>().is_ok());
        let x_of = |v: &str| {
            if numeric {
                v.parse::<f64>().unwrap_or(f64::NAN)
            } else {
                axis.values.iter().position(|a| a == v).unwrap_or(0) as f64
            }
        };
        // Series by the other keys' values.
        let mut series: BTreeMap<String, (Points, Points)> = BTreeMap::new();
        for (values, rows) in &data {
            let label = keys
                .iter()
                .zip(values)
                .enumerate()
                .filter(|(j, _)| *j != ki)
                .map(|(_, (k, v))| format!("{k}={v}"))
                .collect::<Vec<_>>()
                .join(", ");
            for ((e, m), (_, _, vs)) in rows {
                if !wanted(e, m) {
                    continue;
                }
                let s = stats(vs);
                let x = x_of(&values[ki]);
                let entry = series.entry(label.clone()).or_default();
                entry.0.push((x, s.mean));
                if s.lo.is_finite() {
                    entry.1.push((x, s.lo));
                    entry.1.push((x, s.hi));
                }
            }
        }
        let mut fig_series = Vec::new();
        for (label, (mut means, bars)) in series {
            means.sort_by(|a, b| a.0.total_cmp(&b.0));
            fig_series.push(Series {
                label: if label.is_empty() {
                    "mean".into()
                } else {
                    label
                },
                style: SeriesStyle::Line,
                points: means.clone(),
            });
            fig_series.push(Series {
                label: String::new(),
                style: SeriesStyle::Points,
                points: means,
            });
            if !bars.is_empty() {
                fig_series.push(Series {
                    label: String::new(),
                    style: SeriesStyle::ErrorBars,
                    points: bars,
                });
            }
        }
        let interval = if file.seeds_swept() {
            "mean over the seeds, bars: 95% interval of the mean"
        } else {
            "one seed: no interval"
        };
        let x_label = if numeric {
            (*key).to_owned()
        } else {
            format!("{key} ({})", axis.values.join(", "))
        };
        let figure = Figure {
            name: format!("{}-by-{}", stem(metric), stem(key)),
            title: format!("gaitfarm sweep: {metric} against {key} ({interval})"),
            x_label,
            y_label: metric.to_owned(),
            series: fig_series,
        };
        let svg = crate::output::figures::svg(&figure).map_err(RunError::Failed)?;
        out.push((figure.name, svg));
    }
    Ok(out)
}

/// The run directories of the sweep in `dir`, in point order (for
/// `gaitfarm compare`).
pub fn run_dirs(dir: &Path) -> Result<Vec<PathBuf>, SweepError> {
    Ok(read(dir)?.points.iter().map(|p| dir.join(&p.dir)).collect())
}

/// For `gaitfarm compare`: `dir`'s points' run directories when it is a
/// sweep's directory (a `sweep.toml` and no `summary.csv` of its own).
pub fn compare_dirs(dir: &Path) -> Option<Result<Vec<PathBuf>, (PathBuf, String)>> {
    (dir.join(SWEEP_TOML).is_file() && !dir.join("summary.csv").is_file())
        .then(|| run_dirs(dir).map_err(|e| (dir.join(SWEEP_TOML), e.to_string())))
}

/// A readable summary line of a sweep's shape, e.g. `2 × 2 × 2 seeds`.
pub fn shape(file: &SweepFile) -> String {
    let mut s = String::new();
    for (i, a) in file.axes.iter().enumerate() {
        if i > 0 {
            s.push_str(" × ");
        }
        let _ = write!(s, "{} {}", a.values.len(), a.key);
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn strings(v: &[&str]) -> Vec<String> {
        v.iter().map(|s| (*s).to_owned()).collect()
    }

    #[test]
    fn axes_ranges_and_seeds() {
        let (fixed, axes) = parse_axes(
            &strings(&["a.b=1,2", "c=range(0.1,0.3,0.05)", "d=x", "e=[1,2]"]),
            Some("1..3"),
        )
        .unwrap();
        assert_eq!(fixed, ["d=x", "e=[1,2]"]);
        assert_eq!(axes[0].values, ["1", "2"]);
        assert_eq!(axes[1].values, ["0.1", "0.15", "0.2", "0.25"]);
        assert_eq!(axes[2].key, "seed");
        assert_eq!(axes[2].values, ["1", "2", "3"]);
        assert_eq!(parse_seeds("4,9").unwrap(), ["4", "9"]);
        assert!(parse_seeds("3..1").is_err());
        assert!(parse_axes(&strings(&["seed=1,2"]), Some("1..2")).is_err());
        assert!(parse_axes(&strings(&["a=1,2", "a=3"]), None).is_err());
        assert!(parse_axes(&strings(&["a=range(1,5,0)"]), None).is_err());
    }

    #[test]
    fn points_are_the_cartesian_product_named_by_sorted_overrides() {
        let (fixed, axes) = parse_axes(&strings(&["z=1,2", "a=x,y", "m=0"]), Some("7..8")).unwrap();
        let p = points(&fixed, &axes).unwrap();
        assert_eq!(p.len(), 8);
        assert_eq!(p[0].overrides, ["m=0", "z=1", "a=x", "seed=7"]);
        assert_eq!(p[0].dir, "a=x,m=0,seed=7,z=1");
        assert_eq!(p[1].dir, "a=x,m=0,seed=8,z=1");
        assert_eq!(p[7].dir, "a=y,m=0,seed=8,z=2");
        assert_eq!(dirname(&strings(&["k=a/b"])), "k=a%2Fb");
    }
}
