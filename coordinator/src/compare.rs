//! `gaitfarm compare DIR…`: several runs' `summary.csv` side by side, e.g.
//! one manifest under ten seeds (`gaitfarm run --seed N`). Per metric: how
//! many runs have it, the mean, min and max, and the 95% interval of the
//! mean (Student's t over the runs' values), beside the thesis's value.

use std::fmt::Write;
use std::path::{Path, PathBuf};

use crate::output::numbers::sig3;

#[derive(Debug, clap::Args)]
pub struct CompareArgs {
    /// Run directories (each holding a summary.csv), or sweep directories
    /// (`gaitfarm sweep --out`), which stand for all their points' runs.
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    /// Also write the comparison, at full precision, as this CSV file.
    #[arg(long, short = 'o', value_name = "FILE.csv")]
    pub out: Option<PathBuf>,
}

/// A summary that cannot be read or a comparison that cannot be written.
#[derive(Debug, thiserror::Error)]
pub enum CompareError {
    #[error("{path}: {source}")]
    Io {
        path: String,
        #[source]
        source: std::io::Error,
    },
    #[error("{path}:{line}: {message}")]
    Bad {
        path: String,
        line: u64,
        message: String,
    },
}

/// The header every summary.csv starts with (`kind` came later).
const PREFIX: [&str; 4] = ["experiment", "metric", "thesis", "measured"];

/// The header of the comparison's CSV.
pub const COMPARE_HEADER: [&str; 11] = [
    "experiment",
    "metric",
    "kind",
    "thesis",
    "runs",
    "mean",
    "sd",
    "min",
    "max",
    "ci95_lo",
    "ci95_hi",
];

/// One metric over the runs.
#[derive(Debug, Clone, PartialEq)]
pub struct Compared {
    pub experiment: String,
    pub metric: String,
    pub kind: String,
    pub thesis: String,
    /// One per run that has the metric (NaN where it measured none).
    pub values: Vec<f64>,
}

/// Statistics of a metric's finite values over the runs (NaN where there
/// are too few values).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stats {
    pub n: usize,
    pub mean: f64,
    /// The sample standard deviation.
    pub sd: f64,
    pub min: f64,
    pub max: f64,
    /// The 95% interval of the mean.
    pub lo: f64,
    pub hi: f64,
}

/// The statistics of the finite `values`.
pub fn stats(values: &[f64]) -> Stats {
    let v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    let n = v.len();
    let nan = f64::NAN;
    let mut st = Stats {
        n,
        mean: nan,
        sd: nan,
        min: nan,
        max: nan,
        lo: nan,
        hi: nan,
    };
    if n == 0 {
        return st;
    }
    st.mean = v.iter().sum::<f64>() / n as f64;
    st.min = v.iter().copied().fold(f64::INFINITY, f64::min);
    st.max = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if n >= 2 {
        let var = v.iter().map(|x| (x - st.mean).powi(2)).sum::<f64>() / (n - 1) as f64;
        st.sd = var.sqrt();
        let half = t975(n - 1) * st.sd / (n as f64).sqrt();
        st.lo = st.mean - half;
        st.hi = st.mean + half;
    }
    st
}

/// The 97.5% quantile of Student's t with `df` degrees of freedom.
fn t975(df: usize) -> f64 {
    const T: [f64; 30] = [
        12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160,
        2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056,
        2.052, 2.048, 2.045, 2.042,
    ];
    match df {
        0 => f64::NAN,
        1..=30 => T[df - 1],
        31..=60 => 2.000,
        61..=120 => 1.980,
        _ => 1.960,
    }
}

/// One row of a summary.csv.
struct SummaryRow {
    experiment: String,
    metric: String,
    kind: String,
    thesis: String,
    measured: f64,
}

/// Reads one run's summary.csv.
fn read_summary(dir: &Path) -> Result<Vec<SummaryRow>, CompareError> {
    let path = dir.join("summary.csv");
    let shown = path.display().to_string();
    let text = std::fs::read_to_string(&path).map_err(|source| CompareError::Io {
        path: shown.clone(),
        source,
    })?;
    let bad = |line: u64, message: String| CompareError::Bad {
        path: shown.clone(),
        line,
        message,
    };
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .from_reader(text.as_bytes());
    let mut rows = Vec::new();
    let mut kind_at = None;
    for (i, record) in reader.records().enumerate() {
        let line = i as u64 + 1;
        let record = record.map_err(|e| bad(line, e.to_string()))?;
        if i == 0 {
            let header: Vec<&str> = record.iter().collect();
            if header.len() < PREFIX.len() || header[..PREFIX.len()] != PREFIX {
                return Err(bad(
                    line,
                    format!("header: expected `{}…`", PREFIX.join(",")),
                ));
            }
            kind_at = header.iter().position(|h| *h == "kind");
            continue;
        }
        let field = |k: usize| record.get(k).unwrap_or("").to_owned();
        if record.len() < PREFIX.len() {
            return Err(bad(
                line,
                format!(
                    "{} fields, expected at least {}",
                    record.len(),
                    PREFIX.len()
                ),
            ));
        }
        let measured = field(3);
        let value: f64 = measured.parse().map_err(|_| {
            bad(
                line,
                format!("field `measured`: `{measured}` is not a number"),
            )
        })?;
        let kind = kind_at.map_or_else(|| "thesis".to_owned(), field);
        rows.push(SummaryRow {
            experiment: field(0),
            metric: field(1),
            kind,
            thesis: field(2),
            measured: value,
        });
    }
    Ok(rows)
}

/// Reads every run's summary and gathers each metric's values, in the
/// order the metrics first appear.
pub fn gather(dirs: &[PathBuf]) -> Result<Vec<Compared>, CompareError> {
    let mut out: Vec<Compared> = Vec::new();
    for dir in dirs {
        for r in read_summary(dir)? {
            match out
                .iter_mut()
                .find(|c| c.experiment == r.experiment && c.metric == r.metric)
            {
                Some(c) => c.values.push(r.measured),
                None => out.push(Compared {
                    experiment: r.experiment,
                    metric: r.metric,
                    kind: r.kind,
                    thesis: r.thesis,
                    values: vec![r.measured],
                }),
            }
        }
    }
    Ok(out)
}

/// The comparison as a readable table (three significant digits).
pub fn text(compared: &[Compared], runs: usize) -> String {
    let mut t = String::new();
    let _ = writeln!(
        t,
        "{runs} run(s); mean, min, max and the 95% interval of the mean (Student's t) per metric\n"
    );
    let header = [
        "experiment",
        "metric",
        "kind",
        "thesis",
        "runs",
        "mean",
        "min",
        "max",
        "95% interval",
    ];
    let rows: Vec<Vec<String>> = compared
        .iter()
        .map(|c| {
            let Stats {
                n,
                mean,
                min,
                max,
                lo,
                hi,
                ..
            } = stats(&c.values);
            vec![
                c.experiment.clone(),
                c.metric.clone(),
                c.kind.clone(),
                readable_thesis(&c.thesis),
                n.to_string(),
                sig3(mean),
                sig3(min),
                sig3(max),
                if lo.is_finite() {
                    format!("{} – {}", sig3(lo), sig3(hi))
                } else {
                    "n/a".into()
                },
            ]
        })
        .collect();
    let widths: Vec<usize> = (0..header.len())
        .map(|i| {
            rows.iter()
                .map(|r| r[i].chars().count())
                .chain([header[i].len()])
                .max()
                .unwrap_or(0)
        })
        .collect();
    let mut line = |cells: Vec<&str>| {
        let mut l = String::new();
        for (i, c) in cells.iter().enumerate() {
            let pad = " ".repeat(widths[i] - c.chars().count());
            if i >= 4 {
                l.push_str(&pad);
                l.push_str(c);
            } else {
                l.push_str(c);
                l.push_str(&pad);
            }
            l.push_str("  ");
        }
        let _ = writeln!(t, "{}", l.trim_end());
    };
    line(header.to_vec());
    for r in &rows {
        line(r.iter().map(String::as_str).collect());
    }
    t
}

/// A summary's thesis cell (`0.35`, `30..36` or empty) to three
/// significant digits.
fn readable_thesis(cell: &str) -> String {
    let one = |v: &str| v.parse::<f64>().map_or_else(|_| v.to_owned(), sig3);
    match cell.split_once("..") {
        Some((lo, hi)) => format!("{}–{}", one(lo), one(hi)),
        None if cell.is_empty() => String::new(),
        None => one(cell),
    }
}

/// The comparison as CSV, at full precision.
pub fn csv(compared: &[Compared]) -> anyhow::Result<Vec<u8>> {
    let mut w = csv::WriterBuilder::new()
        .terminator(csv::Terminator::Any(b'\n'))
        .from_writer(Vec::new());
    w.write_record(COMPARE_HEADER)?;
    for c in compared {
        let st = stats(&c.values);
        let mut row = vec![
            c.experiment.clone(),
            c.metric.clone(),
            c.kind.clone(),
            c.thesis.clone(),
            st.n.to_string(),
        ];
        row.extend([st.mean, st.sd, st.min, st.max, st.lo, st.hi].map(|v| v.to_string()));
        w.write_record(row)?;
    }
    Ok(w.into_inner().map_err(|e| e.into_error())?)
}

/// A sweep's listing of its points' run directories: for a directory,
/// `None` when it is not a sweep's, else its run directories or why they
/// cannot be read (with the listing's path). The caller gives it, so that
/// this module does not depend on the sweep's.
pub type SweepDirs<'a> = &'a dyn Fn(&Path) -> Option<Result<Vec<PathBuf>, (PathBuf, String)>>;

/// `gaitfarm compare`: the readable table (and the CSV with `--out`).
pub fn run(args: &CompareArgs, sweep_dirs: SweepDirs) -> Result<String, CompareError> {
    // A sweep's directory stands for its points' run directories.
    let mut dirs = Vec::new();
    for dir in &args.dirs {
        match sweep_dirs(dir) {
            Some(listed) => dirs.extend(listed.map_err(|(path, message)| CompareError::Bad {
                path: path.display().to_string(),
                line: 1,
                message,
            })?),
            None => dirs.push(dir.clone()),
        }
    }
    let compared = gather(&dirs)?;
    if let Some(out) = &args.out {
        let bytes = csv(&compared).map_err(|e| CompareError::Io {
            path: out.display().to_string(),
            source: std::io::Error::other(e.to_string()),
        })?;
        std::fs::write(out, bytes).map_err(|source| CompareError::Io {
            path: out.display().to_string(),
            source,
        })?;
    }
    Ok(text(&compared, dirs.len()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn statistics_of_a_sample() {
        let s = stats(&[1.0, 2.0, 3.0, f64::NAN]);
        assert_eq!((s.n, s.mean, s.sd, s.min, s.max), (3, 2.0, 1.0, 1.0, 3.0));
        let half = 4.303 / 3f64.sqrt();
        assert!((s.lo - (2.0 - half)).abs() < 1e-12 && (s.hi - (2.0 + half)).abs() < 1e-12);
        let one = stats(&[5.0]);
        assert_eq!(one.n, 1);
        assert!(one.sd.is_nan() && one.lo.is_nan());
    }

    #[test]
    fn summaries_with_and_without_kind_are_read_and_bad_ones_located() {
        let tmp = crate::output::tests::TempDir::new();
        let (a, b, c) = (
            tmp.path().join("a"),
            tmp.path().join("b"),
            tmp.path().join("c"),
        );
        for d in [&a, &b, &c] {
            std::fs::create_dir_all(d).unwrap();
        }
        std::fs::write(
            a.join("summary.csv"),
            "experiment,metric,thesis,measured,kind\nx,r,0.35,0.5,thesis\nx,g.s,,0.6,departure\n",
        )
        .unwrap();
        std::fs::write(
            b.join("summary.csv"),
            "experiment,metric,thesis,measured\nx,r,0.35,0.7\n",
        )
        .unwrap();
        std::fs::write(
            c.join("summary.csv"),
            "experiment,metric,thesis,measured\nx,r,0.35,zero\n",
        )
        .unwrap();
        let got = gather(&[a.clone(), b.clone()]).unwrap();
        assert_eq!(got.len(), 2);
        assert_eq!(got[0].values, [0.5, 0.7]);
        assert_eq!(got[1].kind, "departure");
        assert_eq!(got[1].thesis, "");
        let err = gather(&[a, c.clone()]).unwrap_err().to_string();
        assert!(
            err.contains("summary.csv:2:") && err.contains("`measured`"),
            "{err}"
        );
        let err = gather(&[tmp.path().join("none")]).unwrap_err().to_string();
        assert!(err.contains("none/summary.csv"), "{err}");
        assert!(text(&got, 2).contains("95% interval"));
        assert_eq!(readable_thesis("0.4..0.8"), "0.4–0.8");
        assert_eq!(readable_thesis("0.8566666666666667"), "0.857");
        assert_eq!(readable_thesis(""), "");
    }
}
