//! The layers of the science crate, enforced: every `crate::` path in the
//! source (imports, and paths written inline) must point to the same layer
//! or a lower one, a chapter never reaches into another chapter, and a skill
//! never reaches into a chapter. ARCHITECTURE.md states these invariants.

use std::path::{Path, PathBuf};

/// The layers from the bottom up, by the first segment of a module path.
const LAYERS: &[(&str, &[&str])] = &[
    ("base", &["base"]),
    ("model", &["model"]),
    ("space", &["space"]),
    ("skills", &["skills"]),
    ("stage", &["stage"]),
    ("chapters", &["chapters"]),
    ("catalogue", &["catalog", "manifest", "lib"]),
];

/// Names the crate root re-exports, and the layer each comes from.
const ROOT_REEXPORTS: &[(&str, &str)] = &[
    ("Manifest", "manifest"),
    ("BUILD_FINGERPRINT", "lib"),
    ("Artifacts", "stage"),
    ("Experiment", "stage"),
    ("Stage", "stage"),
    ("StageKey", "stage"),
];

fn layer_of(module: &str) -> Option<usize> {
    LAYERS.iter().position(|(_, ms)| ms.contains(&module))
}

/// A module's path inside `src/`, e.g. `["chapters", "ch6", "turning"]`.
fn module_path(src: &Path, file: &Path) -> Vec<String> {
    let rel = file.strip_prefix(src).unwrap().with_extension("");
    let mut parts: Vec<String> = rel
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect();
    if parts.last().is_some_and(|p| p == "mod") {
        parts.pop();
    }
    parts
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// Every `crate::a::b` path in `line` (outside comments), as its first two
/// segments. Grouped imports (`crate::{a, b::c}`) give one path each.
fn crate_paths(line: &str) -> Vec<(String, Option<String>)> {
    let code = line.split("//").next().unwrap_or("");
    let mut found = Vec::new();
    let mut rest = code;
    while let Some(i) = rest.find("crate::") {
        let before = rest[..i].chars().last();
        rest = &rest[i + "crate::".len()..];
        // `$crate::` and identifiers ending in `crate` are not the crate root.
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_' || c == '$') {
            continue;
        }
        let segments = |s: &str| -> (String, Option<String>) {
            let mut it = s.split("::").map(|p| {
                p.chars()
                    .take_while(|c| c.is_alphanumeric() || *c == '_')
                    .collect::<String>()
            });
            let first = it.next().unwrap_or_default();
            let second = it.next().filter(|s| !s.is_empty());
            (first, second)
        };
        if let Some(group) = rest.strip_prefix('{') {
            let end = group.find('}').unwrap_or(group.len());
            for item in group[..end].split(',') {
                let item = item.trim();
                if !item.is_empty() {
                    found.push(segments(item));
                }
            }
        } else {
            found.push(segments(rest));
        }
    }
    found
}

#[test]
fn every_module_imports_only_from_its_own_layer_or_below() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    files.sort();
    assert!(files.len() > 30, "the source tree was found");
    let mut offences = Vec::new();
    for file in &files {
        let me = module_path(&src, file);
        let my_layer = layer_of(&me[0]).unwrap_or_else(|| {
            panic!(
                "{}: module `{}` belongs to no layer of tests/layers.rs",
                file.display(),
                me[0]
            )
        });
        let text = std::fs::read_to_string(file).unwrap();
        for (n, line) in text.lines().enumerate() {
            for (first, second) in crate_paths(line) {
                let target = ROOT_REEXPORTS
                    .iter()
                    .find(|(name, _)| *name == first)
                    .map_or(first.as_str(), |(_, m)| m);
                let Some(layer) = layer_of(target) else {
                    offences.push(format!(
                        "{}:{}: `crate::{first}` is in no layer",
                        file.display(),
                        n + 1
                    ));
                    continue;
                };
                let at = format!("{}:{}", file.display(), n + 1);
                if layer > my_layer {
                    offences.push(format!(
                        "{at}: {} (layer {}) imports `crate::{first}` (layer {}) from above",
                        me.join("::"),
                        LAYERS[my_layer].0,
                        LAYERS[layer].0
                    ));
                }
                if me[0] == "chapters"
                    && target == "chapters"
                    && second.as_deref() != me.get(1).map(String::as_str)
                {
                    offences.push(format!(
                        "{at}: chapter {} imports chapter {}",
                        me[1],
                        second.unwrap_or_default()
                    ));
                }
            }
        }
    }
    assert!(
        offences.is_empty(),
        "layer violations:\n{}",
        offences.join("\n")
    );
}

#[test]
fn the_path_scanner_sees_grouped_and_inline_paths() {
    assert_eq!(
        crate_paths("use crate::{base::check::Checker, stage::thesis};"),
        [
            ("base".to_owned(), Some("check".to_owned())),
            ("stage".to_owned(), Some("thesis".to_owned()))
        ]
    );
    assert_eq!(
        crate_paths("    let m = crate::chapters::ch6::turning::f(); // crate::catalog"),
        [("chapters".to_owned(), Some("ch6".to_owned()))]
    );
    assert_eq!(crate_paths("$crate::x::y"), []);
}
