//! `report.md`: the thesis's numbers beside this run's, then one section per
//! experiment. It reads only the manifest and the results (never workers,
//! clocks or pids), so it is byte-identical for identical results.

use std::fmt::Write;

use experiments::stage::thesis::ThesisValue;
use experiments::stage::{Metric, Table};

use super::RunRecord;

/// Tables up to this many rows are shown inline as well as linked.
pub const INLINE_ROWS: usize = 30;

/// Renders the report.
pub fn markdown(run: &RunRecord) -> String {
    let mut md = String::new();
    let m = &run.manifest;
    let names: Vec<String> = run
        .results
        .iter()
        .map(|r| format!("`{}`", r.experiment.name))
        .collect();
    // Writing to a String cannot fail.
    let _ = writeln!(md, "# gaitfarm: reproducing Vogel (1991)\n");
    let _ = writeln!(
        md,
        "This run reproduces experiments of T. U. Vogel, *Learning in large state spaces with \
         an application to biped robot walking* (1991). Manifest `{}` ({}), seed {}; the \
         resolved parameters are in [manifest.toml](manifest.toml). Experiments: {}.\n",
        m.name,
        code(&m.origin),
        m.manifest.seed,
        if names.is_empty() {
            "none".to_owned()
        } else {
            names.join(", ")
        },
    );

    let _ = writeln!(md, "## The thesis beside this run\n");
    let metrics: Vec<&Metric> = run.results.iter().flat_map(|r| &r.output.metrics).collect();
    if metrics.is_empty() {
        let _ = writeln!(md, "No metrics were measured.\n");
    } else {
        let _ = writeln!(md, "All metrics are also in [summary.csv](summary.csv).\n");
        let _ = writeln!(
            md,
            "| experiment | metric | thesis | measured | measured vs thesis |"
        );
        let _ = writeln!(md, "|---|---|---:|---:|---|");
        for m in metrics {
            let _ = writeln!(
                md,
                "| {} | {} | {} | {} | {} |",
                cell(m.experiment),
                cell(m.metric),
                m.thesis,
                m.measured,
                comparison(m.thesis, m.measured)
            );
        }
        md.push('\n');
    }

    let _ = writeln!(md, "## The model of record\n");
    push_paragraph(
        &mut md,
        "Every detail the thesis leaves unprinted is a named option of the model; these are the \
         values this run used (`[model]` in manifest.toml), what the thesis says and why.",
    );
    push_table(&mut md, &run.manifest.manifest.model.record_table());

    for r in &run.results {
        let e = r.experiment;
        let _ = writeln!(md, "## {} (thesis {})\n", e.name, e.section);
        push_paragraph(&mut md, e.method);
        for note in &r.output.notes {
            push_paragraph(&mut md, note);
        }
        for table in &r.output.tables {
            push_table(&mut md, table);
        }
        for figure in &r.output.figures {
            let _ = writeln!(
                md,
                "![{}](figures/{}.svg)\n",
                escape(&figure.title),
                figure.name
            );
        }
    }
    md
}

/// How a measurement compares: the ratio to the thesis's value, the
/// difference where the thesis says 0, or where it falls against a range.
pub fn comparison(thesis: ThesisValue, measured: f64) -> String {
    let ratio = |t: f64| format!("{:.2}×", measured / t);
    match thesis {
        _ if !measured.is_finite() => "n/a".to_owned(),
        ThesisValue::Value(t) if t == 0.0 => format!("{:+.3}", measured - t),
        ThesisValue::Value(t) => ratio(t),
        ThesisValue::Range(lo, hi) if (lo..=hi).contains(&measured) => "in range".to_owned(),
        ThesisValue::Range(lo, _) if measured < lo => {
            if lo == 0.0 {
                format!("{:+.3} below", measured - lo)
            } else {
                format!("{} lo", ratio(lo))
            }
        }
        ThesisValue::Range(_, hi) => {
            if hi == 0.0 {
                format!("{:+.3} above", measured - hi)
            } else {
                format!("{} hi", ratio(hi))
            }
        }
    }
}

fn push_paragraph(md: &mut String, text: &str) {
    let text = text.trim();
    if !text.is_empty() {
        md.push_str(text);
        md.push_str("\n\n");
    }
}

fn push_table(md: &mut String, table: &Table) {
    let _ = writeln!(
        md,
        "**Table `{name}`** ({rows} row{s}): [{name}.csv]({name}.csv)\n",
        name = table.name,
        rows = table.rows.len(),
        s = if table.rows.len() == 1 { "" } else { "s" },
    );
    if table.rows.len() > INLINE_ROWS || table.columns.is_empty() {
        return;
    }
    let row = |cells: Vec<String>| format!("| {} |\n", cells.join(" | "));
    md.push_str(&row(table.columns.iter().map(|c| cell(c)).collect()));
    md.push_str(&row(table
        .columns
        .iter()
        .map(|_| "---".to_owned())
        .collect()));
    for r in &table.rows {
        md.push_str(&row(r.iter().map(|v| cell(&v.to_string())).collect()));
    }
    md.push('\n');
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
