//! report.html in a real browser: a small run's report is opened in
//! headless Chromium; the test fails on any console message (the page logs
//! none, so any is an error or an uncaught exception), checks that every
//! walk's animation advances (its `data-slice` grows with time) and saves a
//! screenshot of the animated walks. Without a browser it is skipped with a
//! message; `.ci/run` installs Debian's `chromium` and sets
//! `GAITFARM_REQUIRE_BROWSER`, so that in CI it always runs.
//! `GAITFARM_CHROMIUM` names another browser binary.

use std::path::{Path, PathBuf};
use std::process::Command;

use tests::{SMALL_MANIFEST, run_ok, write_file};

/// The browser: `$GAITFARM_CHROMIUM`, else the first of the usual names on
/// PATH.
fn browser() -> Option<PathBuf> {
    if let Some(b) = std::env::var_os("GAITFARM_CHROMIUM") {
        return Some(PathBuf::from(b));
    }
    let path = std::env::var_os("PATH")?;
    ["chromium", "chromium-browser", "google-chrome", "chrome"]
        .iter()
        .flat_map(|name| std::env::split_paths(&path).map(move |d| d.join(name)))
        .find(|p| p.is_file())
}

/// Runs the browser headless on `url` with `args`; returns (stdout, the
/// console messages it logged).
fn headless(browser: &Path, profile: &Path, args: &[&str], url: &str) -> (String, Vec<String>) {
    let out = Command::new(browser)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--no-first-run",
            "--disable-extensions",
            "--enable-logging=stderr",
            "--v=0",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .args(args)
        .arg(url)
        .output()
        .expect("starting the browser");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success(),
        "{} failed ({}):\n{stderr}",
        browser.display(),
        out.status
    );
    let console = stderr
        .lines()
        .filter(|l| l.contains(":CONSOLE"))
        .map(str::to_owned)
        .collect();
    (String::from_utf8_lossy(&out.stdout).into_owned(), console)
}

/// Each walk's name, `data-slice` and `data-frames` in a dumped DOM.
fn slices(dom: &str) -> Vec<(String, u64, u64)> {
    let mut out = Vec::new();
    for part in dom.split("<figure").skip(1) {
        let tag = &part[..part.find('>').unwrap_or(part.len())];
        let attr = |name: &str| {
            let key = format!("{name}=\"");
            tag.find(&key).map(|i| {
                let rest = &tag[i + key.len()..];
                rest[..rest.find('"').unwrap_or(rest.len())].to_owned()
            })
        };
        if let Some(walk) = attr("data-walk") {
            let number = |name: &str| -> u64 {
                attr(name)
                    .unwrap_or_else(|| {
                        panic!("walk {walk} has no {name}: the player did not start")
                    })
                    .parse()
                    .expect("a number")
            };
            out.push((walk.clone(), number("data-slice"), number("data-frames")));
        }
    }
    out
}

#[test]
fn report_html_animates_the_walks_in_a_real_browser_without_console_errors() {
    let Some(browser) = browser() else {
        assert!(
            std::env::var_os("GAITFARM_REQUIRE_BROWSER").is_none(),
            "GAITFARM_REQUIRE_BROWSER is set (as .ci/run sets it) but no Chromium was found"
        );
        eprintln!(
            "skipped: no Chromium on PATH (install Debian's `chromium`, or set GAITFARM_CHROMIUM); \
             .ci/run installs it"
        );
        return;
    };
    let tmp = tempfile::tempdir().unwrap();
    let manifest = write_file(tmp.path(), "small.toml", SMALL_MANIFEST);
    let out = tmp.path().join("run");
    let o = out.to_str().unwrap();
    run_ok(&["run", &manifest, "--workers", "0", "--out", o, "--quiet"]);
    let report = out.join("report.html");
    let url = format!("file://{}", report.display());
    let profile = tmp.path().join("profile");

    let (early, console_early) = headless(
        &browser,
        &profile,
        &["--virtual-time-budget=200", "--dump-dom"],
        &url,
    );
    let (late, console_late) = headless(
        &browser,
        &profile,
        &["--virtual-time-budget=600", "--dump-dom"],
        &url,
    );
    let console: Vec<String> = console_early.into_iter().chain(console_late).collect();
    assert!(
        console.is_empty(),
        "report.html logged to the console:\n{}",
        console.join("\n")
    );
    let (early, late) = (slices(&early), slices(&late));
    assert!(
        early.iter().any(|(w, ..)| w == "step-search-longest"),
        "no animation of the longest walk: {early:?}"
    );
    assert!(
        early.iter().any(|(w, ..)| w.starts_with("gait-discovery-")),
        "no animation of a named gait: {early:?}"
    );
    assert_eq!(early.len(), late.len());
    // 0.4 s more at 0.04 s a slice is about 10 slices further on; a walk of
    // more than 20 frames cannot have started again in between.
    let mut checked = 0;
    for ((walk, a, frames), (_, b, _)) in early.iter().zip(&late) {
        assert!(
            a < frames && b < frames,
            "walk {walk}: slice beyond its frames"
        );
        if *frames > 20 {
            assert!(b > a, "walk {walk} did not advance: slice {a} then {b}");
            checked += 1;
        }
    }
    assert!(
        checked > 0,
        "no walk long enough to watch advance: {early:?}"
    );

    // A screenshot of the animated walks, for a person to look at.
    let shot = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("report-html-walks.png");
    let _ = std::fs::remove_file(&shot);
    let (_, console) = headless(
        &browser,
        &profile,
        &[
            "--virtual-time-budget=1000",
            // Tall enough to show the headline and the first walks (headless
            // screenshots do not scroll to a fragment).
            "--window-size=1280,3400",
            "--hide-scrollbars",
            &format!("--screenshot={}", shot.display()),
        ],
        &url,
    );
    assert!(console.is_empty(), "{}", console.join("\n"));
    let png = std::fs::read(&shot).expect("the screenshot");
    assert!(png.starts_with(b"\x89PNG"), "not a PNG: {}", shot.display());
    eprintln!("screenshot of report.html: {}", shot.display());
}
