//! The layers of the science crate, enforced. Every path into the crate —
//! each leaf of every `use` item (`crate::`, `super::`, `self::`, nested
//! groups, over as many lines as it takes) and every path written inline
//! (`crate::chapters::ch6::f()`, `super::super::x`) — must point to the
//! module's own layer or a lower one; a chapter never reaches into another
//! chapter. ARCHITECTURE.md states these invariants.
//!
//! The check reads each file's whole text with comments and the contents of
//! string and character literals blanked out, splits it into tokens, and
//! resolves `super::` and `self::` against the module the path is written
//! in (the file's module, and any inline `mod name { … }` around it). A
//! name brought in by a `use` of the same file (`use crate::chapters;`,
//! then `chapters::ch6::f()`) is followed to what it names; names the crate
//! root re-exports are followed through `lib.rs`.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The layers from the bottom up, by the first segment of a module path
/// (`lib` is the crate root, `lib.rs`, and the items it defines).
const LAYERS: &[(&str, &[&str])] = &[
    ("base", &["base"]),
    ("model", &["model"]),
    ("space", &["space"]),
    ("skills", &["skills"]),
    ("stage", &["stage"]),
    ("chapters", &["chapters"]),
    ("catalogue", &["catalog", "manifest", "lib"]),
];

const TOP: usize = LAYERS.len() - 1;

fn layer_of(module: &str) -> Option<usize> {
    LAYERS.iter().position(|(_, ms)| ms.contains(&module))
}

/// A file's module path from its path inside `src/`: `skills/gaits.rs` is
/// `["skills", "gaits"]`, `chapters/ch7/study/mod.rs` is `["chapters",
/// "ch7", "study"]`, `lib.rs` is the root, `[]`.
fn module_path(file: &Path) -> Vec<String> {
    let mut parts: Vec<String> = file
        .with_extension("")
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect();
    if parts.last().is_some_and(|p| p == "mod") || parts == ["lib"] {
        parts.pop();
    }
    parts
}

/// `text` with comments and the contents of string, raw-string and
/// character literals replaced by spaces; newlines are kept, so line
/// numbers stay true. Lifetimes (`'a`) are left alone.
fn strip(text: &str) -> String {
    let c: Vec<char> = text.chars().collect();
    let mut out = String::with_capacity(text.len());
    let blank = |ch: char| if ch == '\n' { '\n' } else { ' ' };
    let ident = |ch: char| ch.is_alphanumeric() || ch == '_';
    let mut i = 0;
    while i < c.len() {
        let at = |k: usize| c.get(k).copied();
        if c[i] == '/' && at(i + 1) == Some('/') {
            while i < c.len() && c[i] != '\n' {
                out.push(' ');
                i += 1;
            }
        } else if c[i] == '/' && at(i + 1) == Some('*') {
            let mut depth = 0;
            while i < c.len() {
                if c[i] == '/' && at(i + 1) == Some('*') {
                    depth += 1;
                    out.push_str("  ");
                    i += 2;
                } else if c[i] == '*' && at(i + 1) == Some('/') {
                    depth -= 1;
                    out.push_str("  ");
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    out.push(blank(c[i]));
                    i += 1;
                }
            }
        } else if c[i] == 'r'
            && (i == 0 || !ident(c[i - 1]) || (c[i - 1] == 'b' && (i < 2 || !ident(c[i - 2]))))
            && {
                let mut k = i + 1;
                while at(k) == Some('#') {
                    k += 1;
                }
                at(k) == Some('"')
            }
        {
            // A raw string: r"…", r#"…"#, br"…".
            let mut hashes = 0;
            out.push('r');
            i += 1;
            while c[i] == '#' {
                hashes += 1;
                out.push('#');
                i += 1;
            }
            out.push('"');
            i += 1;
            while i < c.len() {
                if c[i] == '"' && (1..=hashes).all(|h| at(i + h) == Some('#')) {
                    out.push('"');
                    out.extend(std::iter::repeat_n('#', hashes));
                    i += 1 + hashes;
                    break;
                }
                out.push(blank(c[i]));
                i += 1;
            }
        } else if c[i] == '"' {
            out.push('"');
            i += 1;
            while i < c.len() && c[i] != '"' {
                if c[i] == '\\' {
                    out.push(' ');
                    i += 1;
                }
                if i < c.len() {
                    out.push(blank(c[i]));
                    i += 1;
                }
            }
            if i < c.len() {
                out.push('"');
                i += 1;
            }
        } else if c[i] == '\'' && (at(i + 1) == Some('\\') || at(i + 2) == Some('\'')) {
            // A character literal ('x', '\n', '\''); a lifetime has no closing quote.
            out.push('\'');
            i += 1;
            if c[i] == '\\' {
                out.push(' ');
                i += 1;
            }
            out.push(' ');
            i += 1;
            while i < c.len() && c[i] != '\'' {
                out.push(' ');
                i += 1;
            }
            if i < c.len() {
                out.push('\'');
                i += 1;
            }
        } else {
            out.push(c[i]);
            i += 1;
        }
    }
    out
}

#[derive(Clone, Debug, PartialEq)]
enum Tok {
    Ident(String),
    /// `::`
    Path,
    Open,
    Close,
    Comma,
    Semi,
    Star,
    Other(char),
}

/// The tokens of stripped code, each with its line (from 1).
fn tokens(code: &str) -> Vec<(Tok, usize)> {
    let c: Vec<char> = code.chars().collect();
    let mut out = Vec::new();
    let (mut i, mut line) = (0, 1);
    while i < c.len() {
        let ch = c[i];
        if ch == '\n' {
            line += 1;
            i += 1;
        } else if ch.is_whitespace() {
            i += 1;
        } else if ch.is_alphanumeric() || ch == '_' {
            let start = i;
            while i < c.len() && (c[i].is_alphanumeric() || c[i] == '_') {
                i += 1;
            }
            out.push((Tok::Ident(c[start..i].iter().collect()), line));
        } else {
            let tok = match ch {
                ':' if c.get(i + 1) == Some(&':') => {
                    i += 1;
                    Tok::Path
                }
                '{' => Tok::Open,
                '}' => Tok::Close,
                ',' => Tok::Comma,
                ';' => Tok::Semi,
                '*' => Tok::Star,
                other => Tok::Other(other),
            };
            out.push((tok, line));
            i += 1;
        }
    }
    out
}

/// One path as written: its segments, the line of its last segment, and
/// the name it binds (for a `use` leaf).
#[derive(Clone, Debug)]
struct Written {
    segments: Vec<String>,
    line: usize,
    binds: Option<String>,
}

fn ident(toks: &[(Tok, usize)], i: usize) -> Option<&str> {
    match toks.get(i) {
        Some((Tok::Ident(s), _)) => Some(s),
        _ => None,
    }
}

fn is(toks: &[(Tok, usize)], i: usize, tok: &Tok) -> bool {
    toks.get(i).is_some_and(|(t, _)| t == tok)
}

/// Parses a use tree at `toks[*i]` with the segments `prefix` before it,
/// pushing one path per leaf.
fn use_tree(toks: &[(Tok, usize)], i: &mut usize, prefix: Vec<String>, out: &mut Vec<Written>) {
    let mut path = prefix;
    if is(toks, *i, &Tok::Path) {
        *i += 1;
    }
    loop {
        match toks.get(*i) {
            Some((Tok::Ident(s), line)) => {
                path.push(s.clone());
                let line = *line;
                *i += 1;
                if is(toks, *i, &Tok::Path) {
                    *i += 1;
                    continue;
                }
                let mut binds = path.last().cloned();
                if ident(toks, *i) == Some("as") {
                    binds = ident(toks, *i + 1).map(str::to_owned);
                    *i += 2;
                }
                if path.len() > 1 && path.last().is_some_and(|s| s == "self") {
                    path.pop();
                    if binds.as_deref() == Some("self") {
                        binds = path.last().cloned();
                    }
                }
                out.push(Written {
                    segments: path,
                    line,
                    binds,
                });
                return;
            }
            Some((Tok::Open, _)) => {
                *i += 1;
                while *i < toks.len() && !is(toks, *i, &Tok::Close) {
                    let before = *i;
                    use_tree(toks, i, path.clone(), out);
                    if is(toks, *i, &Tok::Comma) {
                        *i += 1;
                    } else if *i == before {
                        *i += 1; // not a use tree: step over it
                    }
                }
                *i += 1;
                return;
            }
            Some((Tok::Star, line)) => {
                path.push("*".to_owned());
                out.push(Written {
                    segments: path,
                    line: *line,
                    binds: None,
                });
                *i += 1;
                return;
            }
            _ => return,
        }
    }
}

/// What a file says about paths: each `use` leaf and each inline path, with
/// the module it is written in.
struct Parsed {
    uses: Vec<(Vec<String>, Written)>,
    inline: Vec<(Vec<String>, Written)>,
}

fn parse(module: &[String], code: &str) -> Parsed {
    let toks = tokens(code);
    let mut parsed = Parsed {
        uses: Vec::new(),
        inline: Vec::new(),
    };
    // Inline modules open around the current token: (name, brace depth inside).
    let mut mods: Vec<(String, usize)> = Vec::new();
    let mut depth = 0;
    let here = |mods: &[(String, usize)]| -> Vec<String> {
        let mut m = module.to_vec();
        m.extend(mods.iter().map(|(n, _)| n.clone()));
        m
    };
    let mut i = 0;
    while i < toks.len() {
        match &toks[i].0 {
            Tok::Open => {
                depth += 1;
                i += 1;
            }
            Tok::Close => {
                if mods.last().is_some_and(|(_, d)| *d == depth) {
                    mods.pop();
                }
                depth -= 1;
                i += 1;
            }
            Tok::Ident(s)
                if s == "mod" && ident(&toks, i + 1).is_some() && is(&toks, i + 2, &Tok::Open) =>
            {
                depth += 1;
                mods.push((ident(&toks, i + 1).unwrap().to_owned(), depth));
                i += 3;
            }
            Tok::Ident(s) if s == "use" => {
                i += 1;
                let mut leaves = Vec::new();
                use_tree(&toks, &mut i, Vec::new(), &mut leaves);
                let m = here(&mods);
                parsed
                    .uses
                    .extend(leaves.into_iter().map(|w| (m.clone(), w)));
            }
            Tok::Ident(_) if is(&toks, i + 1, &Tok::Path) => {
                let after_path = i > 0 && is(&toks, i - 1, &Tok::Path);
                let after_dollar = i > 0 && is(&toks, i - 1, &Tok::Other('$'));
                let mut segments = Vec::new();
                let mut line = toks[i].1;
                while let Some(s) = ident(&toks, i) {
                    segments.push(s.to_owned());
                    line = toks[i].1;
                    i += 1;
                    if is(&toks, i, &Tok::Path) && ident(&toks, i + 1).is_some() {
                        i += 1;
                    } else {
                        break;
                    }
                }
                if !after_path && !after_dollar {
                    parsed.inline.push((
                        here(&mods),
                        Written {
                            segments,
                            line,
                            binds: None,
                        },
                    ));
                }
            }
            _ => i += 1,
        }
    }
    parsed
}

/// What the `use` items bind: by module path, each name and the crate path
/// it names.
type Bindings = BTreeMap<Vec<String>, BTreeMap<String, Vec<String>>>;

/// Where a path leads, from the crate root.
enum Resolved {
    Crate(Vec<String>),
    /// Outside the crate (`std::`, `serde::`) or a name of the module's own.
    Elsewhere,
    /// `super::` past the crate root.
    AboveRoot,
}

/// Resolves `segments`, written in `module`, with the names the `use`
/// items bind in each module (`bindings[module][name]`). A name is looked
/// up in `module` and the inline modules around it, down to the file's own
/// module (the first `floor` segments), since test modules `use super::*`.
fn resolve(floor: usize, module: &[String], segments: &[String], bindings: &Bindings) -> Resolved {
    let mut rest = segments;
    let mut at: Vec<String>;
    match segments.first().map(String::as_str) {
        Some("crate") => {
            at = Vec::new();
            rest = &segments[1..];
        }
        Some("self") | Some("super") => {
            at = module.to_vec();
            if rest[0] == "self" {
                rest = &rest[1..];
            }
            while rest.first().is_some_and(|s| s == "super") {
                if at.pop().is_none() {
                    return Resolved::AboveRoot;
                }
                rest = &rest[1..];
            }
        }
        Some(first) => {
            // A name a `use` of this module (or an enclosing inline one) binds.
            let mut m = module.to_vec();
            loop {
                if let Some(target) = bindings.get(&m).and_then(|b| b.get(first)) {
                    let mut full = target.clone();
                    full.extend(segments[1..].iter().cloned());
                    return Resolved::Crate(full);
                }
                if m.len() <= floor || m.pop().is_none() {
                    return Resolved::Elsewhere;
                }
            }
        }
        None => return Resolved::Elsewhere,
    }
    at.extend(rest.iter().cloned());
    Resolved::Crate(at)
}

/// The layer a crate path leads to; names the root re-exports are followed
/// through `lib.rs`'s bindings, other root names are `lib.rs`'s own items.
fn target_layer(target: &[String], bindings: &Bindings) -> Result<usize, String> {
    let Some(first) = target.first() else {
        return Ok(TOP);
    };
    if let Some(layer) = layer_of(first) {
        return Ok(layer);
    }
    match bindings.get(&Vec::new()).and_then(|b| b.get(first)) {
        Some(through) if through.first() != Some(first) => target_layer(through, bindings),
        _ if first.chars().next().is_some_and(char::is_lowercase) => Err(format!(
            "`crate::{first}` is in no layer of tests/layers.rs"
        )),
        _ => Ok(TOP),
    }
}

/// Every offence against the layer rules in `files` (paths inside `src/`,
/// with their text), each as `src/<file>:<line>: <what and which rule>`.
fn offences(files: &[(PathBuf, String)]) -> Vec<String> {
    let parsed: Vec<(PathBuf, Vec<String>, Parsed)> = files
        .iter()
        .map(|(file, text)| {
            let module = module_path(file);
            let parsed = parse(&module, &strip(text));
            (file.clone(), module, parsed)
        })
        .collect();

    // What each `use` binds, by module, resolved from the crate root. Paths
    // through other bindings (`use crate::chapters; use chapters::ch6;`)
    // are followed by resolving a few times over.
    let mut bindings: Bindings = BTreeMap::new();
    for _ in 0..4 {
        let mut next: Bindings = BTreeMap::new();
        for (_, file_module, p) in &parsed {
            for (module, w) in &p.uses {
                let (Some(name), Resolved::Crate(target)) = (
                    &w.binds,
                    resolve(file_module.len(), module, &w.segments, &bindings),
                ) else {
                    continue;
                };
                next.entry(module.clone())
                    .or_default()
                    .insert(name.clone(), target);
            }
        }
        // A relative `use` of a child module (`pub use params::X;` in
        // `model/mod.rs`) resolves through the child it names.
        for (_, _, p) in &parsed {
            for (module, w) in &p.uses {
                if let (Some(name), Some(first)) = (&w.binds, w.segments.first())
                    && !["crate", "self", "super"].contains(&first.as_str())
                    && !next.get(module).is_some_and(|b| b.contains_key(name))
                {
                    let mut child = module.clone();
                    child.push(first.clone());
                    if parsed.iter().any(|(_, m, _)| m.starts_with(&child)) {
                        child.extend(w.segments[1..].iter().cloned());
                        next.entry(module.clone())
                            .or_default()
                            .insert(name.clone(), child);
                    }
                }
            }
        }
        bindings = next;
    }

    let mut found = Vec::new();
    for (file, module, p) in &parsed {
        let at = |line: usize| format!("src/{}:{line}", file.display());
        let Some(my_layer) = module.first().map_or(Some(TOP), |m| layer_of(m)) else {
            found.push(format!(
                "{}: module `{}` belongs to no layer of tests/layers.rs",
                at(1),
                module.join("::")
            ));
            continue;
        };
        for (written_in, w) in p.uses.iter().chain(&p.inline) {
            let written = w.segments.join("::");
            let target = match resolve(module.len(), written_in, &w.segments, &bindings) {
                Resolved::Elsewhere => continue,
                Resolved::AboveRoot => {
                    found.push(format!(
                        "{}: `{written}` climbs above the crate root",
                        at(w.line)
                    ));
                    continue;
                }
                Resolved::Crate(target) => target,
            };
            let shown = if w.segments[0] == "crate" {
                format!("`{written}`")
            } else {
                format!("`{written}` (crate::{})", target.join("::"))
            };
            let layer = match target_layer(&target, &bindings) {
                Ok(layer) => layer,
                Err(e) => {
                    found.push(format!("{}: {e}", at(w.line)));
                    continue;
                }
            };
            let me = if module.is_empty() {
                "the crate root".to_owned()
            } else {
                module.join("::")
            };
            if layer > my_layer {
                found.push(format!(
                    "{}: {me} (layer {}) uses {shown} from the higher layer {}: imports go only downward",
                    at(w.line),
                    LAYERS[my_layer].0,
                    LAYERS[layer].0,
                ));
            }
            if module.len() >= 2
                && module[0] == "chapters"
                && target.first().is_some_and(|t| t == "chapters")
                && target.get(1) != module.get(1)
            {
                found.push(format!(
                    "{}: chapter {} uses {shown}, which is {}: a chapter never imports another chapter",
                    at(w.line),
                    module[1],
                    target
                        .get(1)
                        .map_or("the chapters module".to_owned(), |c| format!("chapter {c}")),
                ));
            }
        }
    }
    found.dedup();
    found
}

fn rust_files(src: &Path, dir: &Path, out: &mut Vec<(PathBuf, String)>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            rust_files(src, &path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            let text = std::fs::read_to_string(&path).unwrap();
            out.push((path.strip_prefix(src).unwrap().to_path_buf(), text));
        }
    }
}

#[test]
fn every_module_imports_only_from_its_own_layer_or_below() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &src, &mut files);
    files.sort();
    assert!(files.len() > 30, "the source tree was found");
    let found = offences(&files);
    assert!(found.is_empty(), "layer violations:\n{}", found.join("\n"));
}

/// The real tree's paths are seen at all: the check resolves its `use`
/// leaves, inline paths and `super::` paths into the crate, so an empty
/// list of offences means something.
#[test]
fn the_real_tree_is_read() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &src, &mut files);
    let none = BTreeMap::new();
    let (mut uses, mut inline, mut supers) = (0, 0, 0);
    for (file, text) in &files {
        let module = module_path(file);
        let p = parse(&module, &strip(text));
        let into_crate = |(m, w): &&(Vec<String>, Written)| {
            matches!(
                resolve(module.len(), m, &w.segments, &none),
                Resolved::Crate(_)
            )
        };
        uses += p.uses.iter().filter(into_crate).count();
        inline += p.inline.iter().filter(into_crate).count();
        supers += p
            .uses
            .iter()
            .chain(&p.inline)
            .filter(|(_, w)| w.segments[0] == "super")
            .count();
    }
    assert!(
        uses > 500 && inline > 100 && supers > 100,
        "{uses} use leaves, {inline} inline paths, {supers} super paths"
    );
}

fn file(path: &str, text: &str) -> (PathBuf, String) {
    (PathBuf::from(path), text.to_owned())
}

/// Asserts that `found` has an offence at `at` (`src/file:line`) naming
/// `rule`.
fn reported(found: &[String], at: &str, rule: &str) {
    assert!(
        found
            .iter()
            .any(|o| o.starts_with(&format!("{at}: ")) && o.contains(rule)),
        "no offence at {at} naming {rule:?} in:\n{}",
        found.join("\n")
    );
}

#[test]
fn a_multi_line_group_in_a_skill_is_read_to_its_end() {
    let found = offences(&[file(
        "skills/gaits.rs",
        "use crate::{\n    base::check::Checker,\n    chapters::ch6::x,\n};\n",
    )]);
    reported(
        &found,
        "src/skills/gaits.rs:3",
        "`crate::chapters::ch6::x` from the higher layer chapters",
    );
    assert_eq!(found.len(), 1, "{found:?}");
}

#[test]
fn super_paths_are_resolved_against_the_module() {
    let found = offences(&[
        file(
            "chapters/ch7/robustness.rs",
            "//! use crate::chapters::ch6::in_a_comment;\n\
             use super::super::ch6::x;\n\
             use super::study::Protocol;\n\
             fn f() { let s = \"crate::chapters::ch5::in_a_string\"; }\n",
        ),
        file(
            "chapters/ch7/study/mod.rs",
            "use super::super::super::stage::Artifacts;\nuse super::super::ch5::y;\n\
             mod inner {\n    use super::super::super::ch8::z;\n}\n",
        ),
    ]);
    reported(
        &found,
        "src/chapters/ch7/robustness.rs:2",
        "(crate::chapters::ch6::x), which is chapter ch6",
    );
    reported(
        &found,
        "src/chapters/ch7/study/mod.rs:2",
        "which is chapter ch5",
    );
    reported(
        &found,
        "src/chapters/ch7/study/mod.rs:4",
        "(crate::chapters::ch8::z), which is chapter ch8",
    );
    assert_eq!(found.len(), 3, "{found:?}");
}

#[test]
fn a_nested_group_is_read_past_its_inner_brace() {
    let found = offences(&[file(
        "chapters/ch7/x.rs",
        "use crate::{skills::{gaits::Gait, search}, chapters::{ch7::study, ch6::turning::f}};\n",
    )]);
    reported(
        &found,
        "src/chapters/ch7/x.rs:1",
        "`crate::chapters::ch6::turning::f`, which is chapter ch6",
    );
    assert_eq!(found.len(), 1, "{found:?}");
}

#[test]
fn a_model_file_may_not_reach_a_skill() {
    let found = offences(&[file(
        "model/walker.rs",
        "use crate::base::check::Checker;\nuse crate::skills;\n\
         fn f() { skills::search::run(); crate::stage::thesis::KEYS; }\n",
    )]);
    reported(
        &found,
        "src/model/walker.rs:2",
        "`crate::skills` from the higher layer skills",
    );
    // The binding `skills` is followed, and the inline path is seen too.
    reported(
        &found,
        "src/model/walker.rs:3",
        "(crate::skills::search::run) from the higher layer skills",
    );
    reported(
        &found,
        "src/model/walker.rs:3",
        "`crate::stage::thesis::KEYS` from the higher layer stage",
    );
    assert_eq!(found.len(), 3, "{found:?}");
}

#[test]
fn inline_paths_and_bound_names_are_followed() {
    let found = offences(&[file(
        "chapters/ch7/x.rs",
        "use crate::chapters;\nuse crate::chapters::ch6 as six;\n\
         fn f() {\n    let a = crate::chapters::ch6::foo(1);\n    chapters::ch5::g();\n    six::h();\n    \
         $crate::chapters::ch6::in_a_macro();\n    let c = '}'; let l: &'static str = \"}\";\n}\n",
    )]);
    reported(&found, "src/chapters/ch7/x.rs:2", "which is chapter ch6");
    reported(
        &found,
        "src/chapters/ch7/x.rs:4",
        "`crate::chapters::ch6::foo`, which is chapter ch6",
    );
    reported(
        &found,
        "src/chapters/ch7/x.rs:5",
        "(crate::chapters::ch5::g), which is chapter ch5",
    );
    reported(
        &found,
        "src/chapters/ch7/x.rs:6",
        "(crate::chapters::ch6::h), which is chapter ch6",
    );
    // `use crate::chapters;` names the chapters module itself.
    reported(&found, "src/chapters/ch7/x.rs:1", "the chapters module");
    assert_eq!(found.len(), 5, "{found:?}");
}

#[test]
fn root_reexports_are_followed_through_lib_rs() {
    let lib = file(
        "lib.rs",
        "pub mod stage;\npub use manifest::Manifest;\npub use stage::{Artifacts, Stage};\n\
         pub const BUILD_FINGERPRINT: &str = \"\";\n",
    );
    let found = offences(&[
        lib.clone(),
        file(
            "skills/a.rs",
            "use crate::{Artifacts, Manifest};\nconst F: &str = crate::BUILD_FINGERPRINT;\n",
        ),
        file("stage/b.rs", "use crate::Artifacts;\n"),
    ]);
    reported(
        &found,
        "src/skills/a.rs:1",
        "`crate::Artifacts` from the higher layer stage",
    );
    reported(
        &found,
        "src/skills/a.rs:1",
        "`crate::Manifest` from the higher layer catalogue",
    );
    reported(
        &found,
        "src/skills/a.rs:2",
        "from the higher layer catalogue",
    );
    assert_eq!(found.len(), 3, "{found:?}");
}

#[test]
fn strip_blanks_comments_and_literals_but_keeps_lines() {
    let text = "a /* b /* c */ d */ e // f\n\"g\\\"h\" r#\"i\"j\"# 'k' '\\'' 'l\nm";
    let stripped = strip(text);
    assert_eq!(stripped.lines().count(), text.lines().count());
    for gone in ["b", "c", "d", "f", "g", "h", "i", "j", "k"] {
        assert!(!stripped.contains(gone), "{gone} in {stripped:?}");
    }
    for kept in ["a", "e", "'l", "m"] {
        assert!(stripped.contains(kept), "{kept} not in {stripped:?}");
    }
}
