//! The report: the thesis's numbers beside this run's, then one section per
//! experiment. It is built once as a list of [`Block`]s and rendered twice,
//! as `report.md` and as the self-contained `report.html`
//! ([`super::html`]). It reads only the manifest and the results (never
//! workers, clocks or pids), so it is byte-identical for identical results.
//! Numbers are shown to three significant digits ([`super::numbers`]).

use std::fmt::Write;

use experiments::stage::{Table, Value};

use super::headline::{self, Kind};
use super::numbers::sig3;
use super::{ExperimentResult, RunRecord};

/// Tables up to this many rows are shown inline as well as linked.
pub const INLINE_ROWS: usize = 30;

/// A piece of the report.
#[derive(Debug, Clone, PartialEq)]
pub enum Block {
    /// A heading (level 1-3) with its anchor for the table of contents.
    Heading { level: u8, text: String, id: String },
    /// A paragraph of markdown inline text (code spans, emphasis, links).
    Paragraph(String),
    /// A table: an optional CSV it comes from (name, rows), then the cells
    /// shown inline (none when it is too long to show).
    Table {
        csv: Option<(String, usize)>,
        columns: Vec<String>,
        rows: Vec<Vec<String>>,
        /// Per column: right-aligned (numbers).
        right: Vec<bool>,
    },
    /// A figure of `figures/<name>.svg`.
    Figure { name: String, title: String },
    /// The animated walks (shown in report.html only).
    Animations,
}

/// The anchor of a heading: lower-case letters, digits and dashes.
pub fn anchor(text: &str) -> String {
    let mut id = String::from("s-");
    for c in text.chars() {
        if c.is_ascii_alphanumeric() {
            id.push(c.to_ascii_lowercase());
        } else if !id.ends_with('-') {
            id.push('-');
        }
    }
    id.trim_end_matches('-').to_owned()
}

fn heading(level: u8, text: impl Into<String>) -> Block {
    let text = text.into();
    Block::Heading {
        level,
        id: anchor(&text),
        text,
    }
}

/// The report as blocks.
pub fn blocks(run: &RunRecord) -> Vec<Block> {
    let mut b = Vec::new();
    intro(run, &mut b);
    thesis_beside_run(run, &mut b);
    animations(run, &mut b);
    model_of_record(run, &mut b);
    for r in &run.results {
        experiment(r, &mut b);
    }
    b
}

/// The title and what the run is.
fn intro(run: &RunRecord, b: &mut Vec<Block>) {
    let m = &run.manifest;
    let names: Vec<String> = run
        .results
        .iter()
        .map(|r| format!("`{}`", r.experiment.name))
        .collect();
    b.push(heading(1, "gaitfarm: reproducing Vogel (1991)"));
    b.push(Block::Paragraph(format!(
        "This run reproduces experiments of T. U. Vogel, *Learning in large state spaces with \
         an application to biped robot walking* (1991). Manifest `{}` ({}), seed {}; the \
         resolved parameters are in [manifest.toml](manifest.toml). Experiments: {}.",
        m.name,
        code(&m.origin),
        m.manifest.seed,
        if names.is_empty() {
            "none".to_owned()
        } else {
            names.join(", ")
        },
    )));
}

/// The thesis's metrics beside this run's, then gaitfarm's departures.
fn thesis_beside_run(run: &RunRecord, b: &mut Vec<Block>) {
    b.push(heading(2, "The thesis beside this run"));
    let rows = headline::rows(&run.results);
    if rows.is_empty() {
        b.push(Block::Paragraph("No metrics were measured.".into()));
    } else {
        b.push(Block::Paragraph(
            "All of these numbers are also in [summary.csv](summary.csv), at full precision; \
             here they have three significant digits, and rates are percentages with the \
             counts behind them."
                .into(),
        ));
    }
    let thesis: Vec<&headline::Row> = rows.iter().filter(|r| r.kind == Kind::Thesis).collect();
    if !thesis.is_empty() {
        b.push(heading(3, "The thesis's metrics"));
        b.push(Block::Table {
            csv: None,
            columns: [
                "experiment",
                "metric",
                "thesis",
                "measured",
                "measured vs thesis",
            ]
            .map(String::from)
            .to_vec(),
            rows: thesis
                .iter()
                .map(|r| {
                    vec![
                        r.experiment.to_owned(),
                        r.metric.clone(),
                        r.thesis_text(),
                        r.measured_text(),
                        r.comparison_text(),
                    ]
                })
                .collect(),
            right: vec![false, false, true, true, false],
        });
    }
    let departures: Vec<&headline::Row> =
        rows.iter().filter(|r| r.kind == Kind::Departure).collect();
    if !departures.is_empty() {
        b.push(heading(3, "gaitfarm's departures from the thesis"));
        b.push(Block::Paragraph(
            "Numbers of what gaitfarm does where the thesis's own method does not work on this \
             model; the thesis has no value for them (`kind` is `departure` in summary.csv)."
                .into(),
        ));
        b.push(Block::Table {
            csv: None,
            columns: ["experiment", "by", "metric", "measured"]
                .map(String::from)
                .to_vec(),
            rows: departures
                .iter()
                .map(|r| {
                    vec![
                        r.experiment.to_owned(),
                        r.by.clone(),
                        r.metric.clone(),
                        r.measured_text(),
                    ]
                })
                .collect(),
            right: vec![false, false, false, true],
        });
    }
}

/// The list of animated walks, when there are any.
fn animations(run: &RunRecord, b: &mut Vec<Block>) {
    if run.results.iter().any(|r| !r.output.animations.is_empty()) {
        b.push(heading(2, "Walks, animated"));
        b.push(Block::Paragraph(
            "[report.html](report.html) animates these walks slice by slice (0.04 s per slice), \
             the biped as a stick figure in pitch (side) and roll (front) view:"
                .into(),
        ));
        let list: Vec<String> = run
            .results
            .iter()
            .flat_map(|r| &r.output.animations)
            .map(|a| format!("`{}`: {}", a.name, a.title))
            .collect();
        for item in list {
            b.push(Block::Paragraph(format!("- {item}")));
        }
        b.push(Block::Animations);
    }
}

/// The model's options as this run used them.
fn model_of_record(run: &RunRecord, b: &mut Vec<Block>) {
    b.push(heading(2, "The model of record"));
    b.push(Block::Paragraph(
        "Every detail the thesis leaves unprinted is a named option of the model; these are the \
         values this run used (`[model]` in manifest.toml), what the thesis says and why."
            .into(),
    ));
    b.push(table(&run.manifest.manifest.model.record_table()));
}

/// One experiment's section: its method, notes, rounds, tables, figures.
fn experiment(r: &ExperimentResult, b: &mut Vec<Block>) {
    let e = r.experiment;
    b.push(heading(2, format!("{} (thesis {})", e.name, e.section)));
    for text in std::iter::once(e.method).chain(r.output.notes.iter().map(String::as_str)) {
        let text = text.trim();
        if !text.is_empty() {
            b.push(Block::Paragraph(text.to_owned()));
        }
    }
    for (key, n) in &r.rounds {
        let s = if *n == 1 { "" } else { "s" };
        b.push(Block::Paragraph(format!(
            "Stage `{key}` runs in rounds, as many as its data asks for (up to its own \
             limit): this run took {n} round{s}."
        )));
    }
    for t in &r.output.tables {
        b.push(table(t));
    }
    for figure in &r.output.figures {
        b.push(Block::Figure {
            name: figure.name.clone(),
            title: figure.title.clone(),
        });
    }
}

/// A results table as a block: numbers to three significant digits.
fn table(t: &Table) -> Block {
    let inline = t.rows.len() <= INLINE_ROWS && !t.columns.is_empty();
    let right = t
        .columns
        .iter()
        .enumerate()
        .map(|(i, _)| {
            !t.rows.is_empty()
                && t.rows
                    .iter()
                    .all(|r| matches!(r.get(i), Some(Value::Int(_) | Value::Float(_))))
        })
        .collect();
    Block::Table {
        csv: Some((t.name.clone(), t.rows.len())),
        columns: if inline {
            t.columns.clone()
        } else {
            Vec::new()
        },
        rows: if inline {
            t.rows
                .iter()
                .map(|r| r.iter().map(readable).collect())
                .collect()
        } else {
            Vec::new()
        },
        right,
    }
}

/// A table cell as a person reads it.
pub fn readable(v: &Value) -> String {
    match v {
        Value::Float(f) => sig3(*f),
        other => other.to_string(),
    }
}

/// Renders `report.md`.
pub fn markdown(run: &RunRecord) -> String {
    let mut md = String::new();
    for block in blocks(run) {
        match block {
            Block::Heading { level, text, .. } => {
                let _ = writeln!(md, "{} {text}\n", "#".repeat(usize::from(level)));
            }
            Block::Paragraph(text) => {
                md.push_str(&text);
                // A list item runs on into the next one.
                md.push_str(if text.starts_with("- ") { "\n" } else { "\n\n" });
            }
            Block::Table {
                csv,
                columns,
                rows,
                right,
            } => {
                if let Some((name, n)) = csv {
                    let _ = writeln!(
                        md,
                        "**Table `{name}`** ({n} row{s}): [{name}.csv]({name}.csv)\n",
                        s = if n == 1 { "" } else { "s" },
                    );
                }
                if columns.is_empty() {
                    continue;
                }
                let row = |cells: Vec<String>| format!("| {} |\n", cells.join(" | "));
                md.push_str(&row(columns.iter().map(|c| cell(c)).collect()));
                md.push_str(&row(right
                    .iter()
                    .map(|&r| if r { "---:" } else { "---" }.to_owned())
                    .collect()));
                for r in &rows {
                    md.push_str(&row(r.iter().map(|v| cell(v)).collect()));
                }
                md.push('\n');
            }
            Block::Figure { name, title } => {
                let _ = writeln!(md, "![{}](figures/{name}.svg)\n", escape(&title));
            }
            Block::Animations => md.push('\n'),
        }
    }
    md
}

/// Inline text with markdown's special characters escaped.
fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        if "\\`*_[]<>|".contains(c) {
            out.push('\\');
        }
        out.push(if c == '\n' { ' ' } else { c });
    }
    out
}

/// An inline code span for `text` (which holds no backtick in practice).
fn code(text: &str) -> String {
    format!("`{}`", text.replace('`', "'"))
}

/// A markdown table cell: pipes escaped, on one line.
fn cell(text: &str) -> String {
    text.replace('|', "\\|").replace(['\n', '\r'], " ")
}
