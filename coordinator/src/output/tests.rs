use std::fs;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use experiments::Experiment;
use experiments::stage::thesis::ThesisValue;
use experiments::stage::{
    Animation, Count, Departure, Figure, Metric, Pose, Series, SeriesStyle, StageOutput, Table,
    Value,
};

use super::*;
use crate::manifest_file;

/// A directory under the system temp dir, removed on drop.
pub(crate) struct TempDir(PathBuf);

impl TempDir {
    pub(crate) fn new() -> Self {
        static NEXT: AtomicU64 = AtomicU64::new(0);
        let n = NEXT.fetch_add(1, Ordering::Relaxed);
        let path =
            std::env::temp_dir().join(format!("gaitfarm-output-test-{}-{n}", std::process::id()));
        let _ = fs::remove_dir_all(&path);
        fs::create_dir_all(&path).unwrap();
        TempDir(path)
    }
    pub(crate) fn path(&self) -> &Path {
        &self.0
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = fs::remove_dir_all(&self.0);
    }
}

static SYNTHETIC: Experiment = Experiment {
    name: "synthetic",
    section: "0.0",
    requires: &[],
    stages: &[],
    method: "A made-up experiment for testing the run directory.",
};

fn record(pid: u32) -> RunRecord {
    let mut table = Table::new("synthetic_rows", &["unit", "value", "label"]);
    table.push(vec![Value::Int(0), Value::Float(0.1 + 0.2), "plain".into()]);
    table.push(vec![
        Value::Int(1),
        Value::Float(-1e-7),
        "with, comma | pipe".into(),
    ]);
    let figure = Figure {
        name: "synthetic_curve".into(),
        title: "Fig. 0.1: survival <min/avg/max>".into(),
        x_label: "tests".into(),
        y_label: "survival time, s".into(),
        series: vec![
            Series {
                label: "max".into(),
                style: SeriesStyle::Line,
                points: vec![(0.0, 1.0), (1.0, 3.0)],
            },
            Series {
                label: "avg".into(),
                style: SeriesStyle::Dashed,
                points: vec![(0.0, 0.5), (1.0, 2.0)],
            },
            Series {
                label: "min".into(),
                style: SeriesStyle::Points,
                points: vec![(0.0, 0.1), (1.0, 1.0)],
            },
        ],
    };
    let metrics = vec![
        Metric {
            experiment: "synthetic",
            metric: "rate",
            thesis: ThesisValue::Range(0.4, 0.8),
            measured: 0.55,
            count: Some(Count::new(11, 20)),
        },
        Metric {
            experiment: "synthetic",
            metric: "count",
            thesis: ThesisValue::Value(19.0),
            measured: 17.0,
            count: None,
        },
        Metric {
            experiment: "synthetic",
            metric: "zero",
            thesis: ThesisValue::Value(0.0),
            measured: 0.123456,
            count: None,
        },
    ];
    let output = StageOutput {
        tables: vec![table],
        metrics,
        figures: vec![figure],
        notes: vec!["Found what was expected.".into()],
        documents: vec![],
        departures: vec![Departure::rate(
            "synthetic",
            "mine.success".into(),
            "gaitfarm's own way".into(),
            Count::new(249, 392),
        )],
        animations: vec![Animation {
            name: "synthetic-walk".into(),
            title: "A walk of <two> frames".into(),
            slice_s: 0.04,
            terrain: vec![(-0.1, Some(0.0)), (0.2, Some(0.0)), (0.25, None)],
            frames: vec![
                Pose {
                    joints: [
                        [0.0, 0.0, 0.0],
                        [0.01, 0.0, 0.3],
                        [0.01, 0.1, 0.3],
                        [0.02, 0.1, 0.01],
                    ],
                    side: 1.0,
                    step: 0,
                },
                Pose {
                    joints: [
                        [0.02, 0.1, 0.0],
                        [0.03, 0.1, 0.3],
                        [0.03, 0.0, 0.3],
                        [0.04, 0.0, 0.01],
                    ],
                    side: -1.0,
                    step: 1,
                },
            ],
        }],
    };
    RunRecord {
        manifest: manifest_file::load(None).unwrap(),
        results: vec![ExperimentResult {
            experiment: &SYNTHETIC,
            output,
            rounds: Vec::new(),
        }],
        workers: vec![WorkerRecord {
            index: 0,
            pid,
            units_done: 10,
            batches_done: 2,
            restarts: 0,
        }],
    }
}

fn read(dir: &Path, file: &str) -> String {
    fs::read_to_string(dir.join(file)).unwrap_or_else(|e| panic!("{file}: {e}"))
}

#[test]
fn a_run_directory_holds_every_file() {
    let tmp = TempDir::new();
    let dir = tmp.path().join("run");
    check_out_dir(&dir, false).unwrap();
    write_run(&dir, &record(42)).unwrap();
    let summary = read(&dir, "summary.csv");
    assert_eq!(
        summary,
        "experiment,metric,thesis,measured,kind\n\
         synthetic,rate,0.4..0.8,0.55,thesis\n\
         synthetic,count,19,17,thesis\n\
         synthetic,zero,0,0.123456,thesis\n\
         synthetic,mine.success,,0.6352040816326531,departure\n"
    );
    assert_eq!(
        read(&dir, "synthetic_rows.csv"),
        "unit,value,label\n0,0.30000000000000004,plain\n1,-0.0000001,\"with, comma | pipe\"\n"
    );
    assert_eq!(
        read(&dir, "workers.csv"),
        "slot,pid,units_done,batches_done,restarts\n0,42,10,2,0\n"
    );
    let manifest = read(&dir, "manifest.toml");
    assert_eq!(
        manifest_file::parse("manifest.toml", &manifest).unwrap(),
        record(0).manifest.manifest
    );
    let report = read(&dir, "report.md");
    for needle in [
        "`thesis` (`<embedded thesis>`), seed 1991",
        "| synthetic | rate | 40–80% | 55% (11/20) | in range |",
        "| synthetic | count | 19 | 17 | 0.89× |",
        "| synthetic | zero | 0 | 0.123 | +0.123 |",
        "| synthetic | gaitfarm's own way | mine.success | 63.5% (249/392) |",
        "`synthetic-walk`: A walk of <two> frames",
        "## synthetic (thesis 0.0)",
        "A made-up experiment",
        "Found what was expected.",
        "[synthetic_rows.csv](synthetic_rows.csv)",
        "| 1 | -1e-7 | with, comma \\| pipe |",
        r"![Fig. 0.1: survival \<min/avg/max\>](figures/synthetic_curve.svg)",
    ] {
        assert!(
            report.contains(needle),
            "report.md lacks {needle:?}:\n{report}"
        );
    }
    assert!(read(&dir, COMPLETE_MARKER).contains("figures/synthetic_curve.svg\n"));
    let leftovers: Vec<_> = fs::read_dir(tmp.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(leftovers, ["run"], "staging directory left behind");
}

#[test]
fn an_svg_figure_has_its_title_and_labels_as_text() {
    let svg = figures::svg(&record(0).results[0].output.figures[0]).unwrap();
    assert!(svg.starts_with("<svg"), "{}", &svg[..100.min(svg.len())]);
    assert!(svg.contains("<text"));
    for text in [
        "Fig. 0.1: survival &lt;min/avg/max&gt;",
        "survival time, s",
        "tests",
        "avg",
    ] {
        assert!(svg.contains(text), "svg lacks {text:?}");
    }
    assert!(
        svg.contains("stroke-dasharray") || svg.matches("<polyline").count() > 2,
        "no dashed series"
    );
    assert_eq!(
        svg,
        figures::svg(&record(0).results[0].output.figures[0]).unwrap()
    );
}

#[test]
fn identical_results_give_identical_bytes_whatever_the_workers() {
    let tmp = TempDir::new();
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    write_run(&a, &record(1)).unwrap();
    let mut other = record(2);
    other.workers.push(WorkerRecord {
        index: 1,
        pid: 3,
        units_done: 5,
        batches_done: 1,
        restarts: 1,
    });
    write_run(&b, &other).unwrap();
    for file in [
        "summary.csv",
        "synthetic_rows.csv",
        "report.md",
        "manifest.toml",
        "figures/synthetic_curve.svg",
    ] {
        assert_eq!(
            fs::read(a.join(file)).unwrap(),
            fs::read(b.join(file)).unwrap(),
            "{file} differs"
        );
    }
    assert_ne!(read(&a, "workers.csv"), read(&b, "workers.csv"));
}

#[test]
fn a_complete_run_is_not_overwritten_without_force() {
    let tmp = TempDir::new();
    let dir = tmp.path().join("run");
    write_run(&dir, &record(0)).unwrap();
    let err = check_out_dir(&dir, false).unwrap_err();
    assert!(matches!(err, OutDirError::HoldsCompleteRun { .. }), "{err}");
    check_out_dir(&dir, true).unwrap();
}

#[test]
fn a_forced_run_replaces_the_old_runs_files_and_keeps_the_users() {
    let tmp = TempDir::new();
    let dir = tmp.path().join("run");
    let mut old = record(0);
    old.results[0].output.tables[0].name = "old_rows".into();
    write_run(&dir, &old).unwrap();
    fs::write(dir.join("my-notes.txt"), "precious").unwrap();
    check_out_dir(&dir, true).unwrap();
    write_run(&dir, &record(0)).unwrap();
    assert!(!dir.join("old_rows.csv").exists(), "stale table kept");
    assert!(dir.join("synthetic_rows.csv").exists());
    assert_eq!(read(&dir, "my-notes.txt"), "precious");
    assert!(!read(&dir, COMPLETE_MARKER).contains("old_rows"));
}

#[test]
fn a_failed_render_leaves_the_old_run_untouched() {
    let tmp = TempDir::new();
    let dir = tmp.path().join("run");
    write_run(&dir, &record(0)).unwrap();
    let before = read(&dir, "summary.csv");
    let mut bad = record(0);
    bad.results[0].output.tables[0].name = "../escape".into();
    bad.results[0].output.metrics.clear();
    assert!(write_run(&dir, &bad).is_err());
    assert_eq!(read(&dir, "summary.csv"), before);
    assert!(dir.join(COMPLETE_MARKER).exists());
    let entries: Vec<_> = fs::read_dir(tmp.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(entries, ["run"]);
}

#[test]
fn an_output_dir_that_is_a_file_is_refused() {
    let tmp = TempDir::new();
    let file = tmp.path().join("file");
    fs::write(&file, "x").unwrap();
    assert!(matches!(
        check_out_dir(&file, true),
        Err(OutDirError::NotADirectory { .. })
    ));
    assert!(matches!(
        check_out_dir(&file.join("sub"), true),
        Err(OutDirError::NotADirectory { .. })
    ));
    check_out_dir(&tmp.path().join("new/deeper"), false).unwrap();
}

#[test]
fn comparisons_read_as_ratios_differences_or_ranges() {
    use numbers::comparison;
    assert_eq!(comparison(ThesisValue::Value(0.84), 0.84), "1.00×");
    assert_eq!(comparison(ThesisValue::Value(0.0), -0.25), "-0.250");
    assert_eq!(comparison(ThesisValue::Range(30.0, 36.0), 15.0), "0.50× lo");
    assert_eq!(comparison(ThesisValue::Range(30.0, 36.0), 72.0), "2.00× hi");
    assert_eq!(comparison(ThesisValue::Value(1.0), f64::NAN), "n/a");
}

#[test]
fn the_html_report_is_self_contained_with_figures_inline_and_walks_as_data() {
    let tmp = TempDir::new();
    let dir = tmp.path().join("run");
    write_run(&dir, &record(0)).unwrap();
    let html = read(&dir, "report.html");
    assert!(html.starts_with("<!DOCTYPE html>"));
    for needle in [
        "<nav id=\"toc\">",
        "<a href=\"#s-the-thesis-beside-this-run\">",
        "<a href=\"#s-synthetic-thesis-0-0\">",
        "<figure id=\"fig-synthetic_curve\"><svg",
        "Fig. 0.1: survival &lt;min/avg/max&gt;",
        "<td class=\"num\">63.5% (249/392)</td>",
        "data-walk=\"synthetic-walk\"",
        "<script type=\"application/json\" id=\"walks\">",
        "\"slice_s\":0.04",
        "[0,1,0,0,0,10,0,300,10,100,300,20,100,10]",
        "[200,0],[250,null]",
    ] {
        assert!(html.contains(needle), "report.html lacks {needle:?}");
    }
    // Nothing is fetched: no external script, style, image or font.
    for banned in ["src=\"http", "href=\"http", "<link", "@import", "url(http"] {
        assert!(!html.contains(banned), "report.html holds {banned:?}");
    }
    assert!(!html.contains("<?xml"), "an SVG prolog inside the page");
    assert_eq!(html, read(&dir, "report.html"));
}
