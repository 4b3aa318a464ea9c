//! The numbers of `README.md` and `docs/*.md` that come from the default run
//! are checked against a run of it, so they cannot drift from its CSVs.
//!
//! A checked number is written as the document shows it, followed at once
//! by a marker, an HTML comment that names its source (it does not render):
//!
//! - `81.9%<!-- run: step-search/gaitfarm-capture.success_200_steps -->`: the
//!   `measured` column of `summary.csv` for that experiment and metric;
//! - `321<!-- run: step-search-summary.csv search=gaitfarm-capture success_long -->`:
//!   that column of the one row of the CSV whose columns have those values
//!   (`col!=value` excludes a value; a value with spaces is quoted, `"…"`);
//! - the last word may instead be `count()`, `sum(col)`, `min(col)`,
//!   `max(col)`, `mean(col)` or `median(col)` over the rows that match, or
//!   `num(col,N)`: the N-th number written in that (text) column of the one
//!   row that matches.
//!
//! The run's value is rounded to as many decimals as the document shows (in
//! scientific notation, `1e-2`, as many of the mantissa); a number followed
//! by `%` is compared with 100 times the run's (a rate as a percentage); a
//! comma groups thousands; `-` or `−` right before a number is its sign
//! unless a digit precedes it (`27-59` is a range).
//!
//! `GAITFARM_DOCS_RUN=DIR` checks the documents against the complete run in
//! DIR instead of running the default manifest (minutes of CPU).

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use tests::{csv_rows, run_ok};

const OPEN: &str = "<!-- run:";
const CLOSE: &str = "-->";

/// The markers in `README.md` and `docs/` when this test was written: fewer
/// means some were lost, or the parser no longer finds them.
const MARKERS_AT_LEAST: usize = 213;

/// The markers of the README alone (its headline table).
const README_MARKERS_AT_LEAST: usize = 43;

#[test]
fn documented_numbers_match_the_default_run() {
    let tmp = tempfile::tempdir().expect("temp dir");
    let run = match std::env::var_os("GAITFARM_DOCS_RUN") {
        Some(dir) => PathBuf::from(dir),
        None => {
            let out = tmp.path().join("run");
            let out_arg = out.to_str().expect("utf-8 temp path");
            run_ok(&["run", "--workers", "2", "--out", out_arg, "--quiet"]);
            out
        }
    };
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let checked = check_documents(&root, &run);
    assert!(
        checked.failures.is_empty(),
        "{} of {} documented numbers disagree with the run in {}:\n{}",
        checked.failures.len(),
        checked.markers,
        run.display(),
        checked.failures.join("\n")
    );
    assert!(
        checked.markers >= MARKERS_AT_LEAST,
        "found {} markers in README.md and docs/, expected at least {MARKERS_AT_LEAST}",
        checked.markers
    );
    assert!(
        checked.readme_markers >= README_MARKERS_AT_LEAST,
        "found {} markers in README.md, expected at least {README_MARKERS_AT_LEAST}",
        checked.readme_markers
    );
}

/// What checking the documents found.
struct Checked {
    markers: usize,
    readme_markers: usize,
    failures: Vec<String>,
}

/// Checks every marker of `README.md` and `docs/*.md` under `root` against
/// the run in `run`.
fn check_documents(root: &Path, run: &Path) -> Checked {
    let mut docs: Vec<PathBuf> = std::fs::read_dir(root.join("docs"))
        .expect("reading docs/")
        .map(|e| e.expect("dir entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    docs.sort();
    docs.insert(0, root.join("README.md"));
    let mut tables = Tables {
        run,
        rows: HashMap::new(),
    };
    let mut checked = Checked {
        markers: 0,
        readme_markers: 0,
        failures: Vec::new(),
    };
    for doc in &docs {
        let name = doc.strip_prefix(root).unwrap_or(doc).display().to_string();
        let text = std::fs::read_to_string(doc).unwrap_or_else(|e| panic!("{name}: {e}"));
        for (n, line) in text.lines().enumerate() {
            let at = format!("{name}:{}", n + 1);
            let (clean, markers) = match split_markers(line) {
                Ok(split) => split,
                Err(e) => {
                    checked.failures.push(format!("{at}: {e}"));
                    continue;
                }
            };
            for (pos, source) in markers {
                checked.markers += 1;
                if name == "README.md" {
                    checked.readme_markers += 1;
                }
                if let Err(e) = check_one(&clean[..pos], &source, &mut tables) {
                    checked.failures.push(format!("{at}: `{source}`: {e}"));
                }
            }
        }
    }
    checked
}

/// Checks the number that ends `before` against the run's value of `source`.
fn check_one(before: &str, source: &str, tables: &mut Tables) -> Result<(), String> {
    let shown = number_before(before).ok_or("no number right before the marker")?;
    let value = tables.resolve(source)?;
    let scaled = if shown.percent { value * 100.0 } else { value };
    let places = shown.decimals;
    let rounded = if shown.exponent {
        format!("{scaled:.places$e}")
    } else {
        format!("{scaled:.places$}")
    };
    if rounded.parse::<f64>().ok() == Some(shown.value) {
        Ok(())
    } else {
        let pct = if shown.percent { "%" } else { "" };
        Err(format!(
            "the document shows {}, the run's value {value} would be {rounded}{pct}",
            shown.text
        ))
    }
}

/// A line without its markers, and where in that text each marker stood
/// with the source it names.
fn split_markers(line: &str) -> Result<(String, Vec<(usize, String)>), String> {
    let mut text = String::new();
    let mut markers = Vec::new();
    let mut rest = line;
    while let Some(i) = rest.find(OPEN) {
        text.push_str(&rest[..i]);
        let after = &rest[i + OPEN.len()..];
        let end = after
            .find(CLOSE)
            .ok_or("a marker that does not end on its line")?;
        markers.push((text.len(), after[..end].trim().to_owned()));
        rest = &after[end + CLOSE.len()..];
    }
    text.push_str(rest);
    Ok((text, markers))
}

/// A number as a document shows it.
struct Shown {
    text: String,
    value: f64,
    decimals: usize,
    exponent: bool,
    percent: bool,
}

/// The number at the very end of `text`, if there is one.
fn number_before(text: &str) -> Option<Shown> {
    let (body, percent) = match text.strip_suffix('%') {
        Some(body) => (body, true),
        None => (text, false),
    };
    let chars: Vec<char> = body.chars().collect();
    let digit = |i: usize| chars.get(i).is_some_and(char::is_ascii_digit);
    let mut start = chars.len();
    while start > 0 {
        let c = chars[start - 1];
        if c.is_ascii_digit() || c == '.' || c == ',' {
            start -= 1;
        } else if matches!(c, '-' | '−')
            && start >= 3
            && chars[start - 2] == 'e'
            && digit(start - 3)
        {
            // An exponent's sign: `1e-2`.
            start -= 2;
        } else if c == 'e' && digit(start) && start >= 2 && digit(start - 2) {
            start -= 1;
        } else {
            break;
        }
    }
    while start < chars.len() && !chars[start].is_ascii_digit() {
        start += 1;
    }
    if start == chars.len() || !chars[chars.len() - 1].is_ascii_digit() {
        return None;
    }
    let negative = start > 0
        && matches!(chars[start - 1], '-' | '−')
        && !(start >= 2 && chars[start - 2].is_ascii_digit());
    let span: String = chars[start..].iter().collect();
    let plain: String = span
        .chars()
        .filter(|&c| c != ',')
        .map(|c| if c == '−' { '-' } else { c })
        .collect();
    let (mantissa, exponent) = match plain.split_once('e') {
        Some((m, _)) => (m, true),
        None => (plain.as_str(), false),
    };
    let decimals = mantissa.split_once('.').map_or(0, |(_, d)| d.len());
    let magnitude: f64 = plain.parse().ok()?;
    let sign = if negative { "-" } else { "" };
    Some(Shown {
        text: format!("{sign}{span}{}", if percent { "%" } else { "" }),
        value: if negative { -magnitude } else { magnitude },
        decimals,
        exponent,
        percent,
    })
}

/// The run's CSVs, each read once.
struct Tables<'a> {
    run: &'a Path,
    rows: HashMap<String, Vec<Vec<String>>>,
}

impl Tables<'_> {
    /// The rows of `file` in the run, header first.
    fn table(&mut self, file: &str) -> Result<&Vec<Vec<String>>, String> {
        let path = self.run.join(file);
        if !path.is_file() {
            return Err(format!("the run has no {file}"));
        }
        Ok(self
            .rows
            .entry(file.to_owned())
            .or_insert_with(|| csv_rows(&path)))
    }

    /// The run's value that `source` names.
    fn resolve(&mut self, source: &str) -> Result<f64, String> {
        let words = words(source)?;
        match words.as_slice() {
            [metric] if !metric.ends_with(".csv") => {
                let (experiment, metric) = metric
                    .split_once('/')
                    .ok_or("a summary metric is written experiment/metric")?;
                let filters = [
                    format!("experiment={experiment}"),
                    format!("metric={metric}"),
                ];
                self.select("summary.csv", &filters, "measured")
            }
            [file, filters @ .., selection] if file.ends_with(".csv") => {
                self.select(file, filters, selection)
            }
            _ => Err("a source is experiment/metric or FILE.csv [col=value…] SELECTION".into()),
        }
    }

    /// `selection` over the rows of `file` that pass `filters`.
    fn select(&mut self, file: &str, filters: &[String], selection: &str) -> Result<f64, String> {
        let table = self.table(file)?;
        let header = &table[0];
        let column = |name: &str| {
            header
                .iter()
                .position(|c| c == name)
                .ok_or_else(|| format!("{file} has no column `{name}`"))
        };
        let mut tests = Vec::new();
        for filter in filters {
            let (name, value, equal) = match filter.split_once("!=") {
                Some((n, v)) => (n, v, false),
                None => match filter.split_once('=') {
                    Some((n, v)) => (n, v, true),
                    None => return Err(format!("`{filter}` is not col=value or col!=value")),
                },
            };
            tests.push((column(name)?, value, equal));
        }
        let rows: Vec<&Vec<String>> = table[1..]
            .iter()
            .filter(|r| tests.iter().all(|&(c, v, eq)| (r[c] == v) == eq))
            .collect();
        let number = |cell: &str| {
            cell.parse::<f64>()
                .map_err(|_| format!("`{cell}` in {file} is not a number"))
        };
        let one = || match rows.as_slice() {
            [row] => Ok(*row),
            _ => Err(format!("{} rows of {file} match, not one", rows.len())),
        };
        let Some((function, args)) = selection.strip_suffix(')').and_then(|s| s.split_once('('))
        else {
            return number(&one()?[column(selection)?]);
        };
        if function == "count" {
            return Ok(rows.len() as f64);
        }
        if function == "num" {
            let (name, n) = args.split_once(',').ok_or("num(col,N)")?;
            let n: usize = n.trim().parse().map_err(|_| "num(col,N): N is 1, 2, …")?;
            let cell = &one()?[column(name.trim())?];
            return numbers_in(cell)
                .get(n.wrapping_sub(1))
                .copied()
                .ok_or_else(|| format!("`{cell}` has no number {n}"));
        }
        let c = column(args)?;
        let mut values = rows
            .iter()
            .map(|r| number(&r[c]))
            .collect::<Result<Vec<f64>, String>>()?;
        if values.is_empty() {
            return Err(format!("no row of {file} matches"));
        }
        values.sort_by(f64::total_cmp);
        let n = values.len();
        match function {
            "sum" => Ok(values.iter().sum()),
            "mean" => Ok(values.iter().sum::<f64>() / n as f64),
            "min" => Ok(values[0]),
            "max" => Ok(values[n - 1]),
            "median" if n % 2 == 1 => Ok(values[n / 2]),
            "median" => Ok((values[n / 2 - 1] + values[n / 2]) / 2.0),
            _ => Err(format!("unknown selection `{selection}`")),
        }
    }
}

/// A source's words: split at white space, but not inside double quotes.
fn words(source: &str) -> Result<Vec<String>, String> {
    let mut words = Vec::new();
    let mut word = String::new();
    let (mut quoted, mut started) = (false, false);
    for c in source.chars() {
        match c {
            '"' => (quoted, started) = (!quoted, true),
            c if c.is_whitespace() && !quoted => {
                if started {
                    words.push(std::mem::take(&mut word));
                    started = false;
                }
            }
            c => {
                word.push(c);
                started = true;
            }
        }
    }
    if quoted {
        return Err("an unclosed quote".into());
    }
    if started {
        words.push(word);
    }
    Ok(words)
}

/// The numbers written in `text`, in order (`-0.003 ≥ psi ≥ -0.044` holds
/// two).
fn numbers_in(text: &str) -> Vec<f64> {
    let mut numbers = Vec::new();
    let mut current = String::new();
    for c in text.chars().chain([' ']) {
        let sign = (c == '-' || c == '−') && current.is_empty();
        if c.is_ascii_digit() || (c == '.' && !current.is_empty()) || sign {
            current.push(if c == '−' { '-' } else { c });
        } else if !current.is_empty() {
            if let Ok(x) = current.parse() {
                numbers.push(x);
            }
            current.clear();
        }
    }
    numbers
}
