//! Reading a manifest from TOML: the edge where text becomes an
//! [`experiments::Manifest`]. Every error names its file, line and column,
//! and (where there is one) the dotted path of the offending field, on one
//! line: `FILE:LINE:COL: field `PATH`: MESSAGE`.

use std::fmt;
use std::path::Path;

use experiments::Manifest;
use experiments::manifest::{EMBEDDED, THESIS};

/// The origin of the embedded default manifest.
pub const EMBEDDED_ORIGIN: &str = "<embedded thesis>";

/// A manifest with where it came from.
#[derive(Debug, Clone)]
pub struct LoadedManifest {
    /// `thesis` for the embedded manifest, else the file stem.
    pub name: String,
    /// The path as given, or `<embedded NAME>`.
    pub origin: String,
    /// The text it was parsed from.
    pub text: String,
    pub manifest: Manifest,
    /// The command line's `KEY=VALUE` overrides, in the order applied
    /// (the resolved `manifest.toml` lists them).
    pub overrides: Vec<String>,
}

/// A position in a manifest's text, 1-based.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Position {
    pub line: usize,
    pub col: usize,
}

/// Why a manifest could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum ManifestError {
    /// The file could not be read.
    #[error("{file}: cannot read: {error}")]
    Read { file: String, error: std::io::Error },
    /// No embedded manifest has this name.
    #[error("unknown embedded manifest `{name}` (known: {known})")]
    UnknownEmbedded { name: String, known: String },
    /// Bad TOML, an unknown key, a wrong type or an out-of-range value.
    #[error("{0}")]
    Invalid(Located),
    /// A command-line `KEY=VALUE` that names no field, has the wrong type
    /// or is out of range (or is not `KEY=VALUE` at all).
    #[error("override `{text}`: {}{message}", field.as_ref().map_or_else(String::new, |f| format!("field `{f}`: ")))]
    Override {
        text: String,
        field: Option<String>,
        message: String,
    },
}

/// An error at a place in a manifest's text.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Located {
    pub file: String,
    pub at: Position,
    /// Dotted kebab-case path, e.g. `model.contact.max-sink-m`; `None` for
    /// pure syntax errors.
    pub field: Option<String>,
    pub message: String,
}

impl fmt::Display for Located {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}:{}: ", self.file, self.at.line, self.at.col)?;
        if let Some(field) = &self.field {
            write!(f, "field `{field}`: ")?;
        }
        f.write_str(&self.message)
    }
}

/// Loads the manifest at `path`, or the embedded `thesis` manifest for `None`.
pub fn load(path: Option<&Path>) -> Result<LoadedManifest, ManifestError> {
    let Some(path) = path else {
        return embedded("thesis");
    };
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|error| ManifestError::Read {
        file: file.clone(),
        error,
    })?;
    let name = path
        .file_stem()
        .map_or_else(|| file.clone(), |s| s.to_string_lossy().into_owned());
    let manifest = parse(&file, &text)?;
    Ok(LoadedManifest {
        name,
        origin: file,
        text,
        manifest,
        overrides: Vec::new(),
    })
}

/// One of [`experiments::manifest::EMBEDDED`], by name.
pub fn embedded(name: &str) -> Result<LoadedManifest, ManifestError> {
    let Some((name, text)) = EMBEDDED.iter().find(|(n, _)| *n == name) else {
        let known = EMBEDDED
            .iter()
            .map(|(n, _)| *n)
            .collect::<Vec<_>>()
            .join(", ");
        return Err(ManifestError::UnknownEmbedded {
            name: name.to_owned(),
            known,
        });
    };
    let origin = if *name == "thesis" && *text == THESIS {
        EMBEDDED_ORIGIN.to_owned()
    } else {
        format!("<embedded {name}>")
    };
    let manifest = parse(&origin, text)?;
    Ok(LoadedManifest {
        name: (*name).to_owned(),
        origin,
        text: (*text).to_owned(),
        manifest,
        overrides: Vec::new(),
    })
}

/// Parses and validates manifest `text`; `file` names it in errors.
pub fn parse(file: &str, text: &str) -> Result<Manifest, ManifestError> {
    let invalid = |span: Option<std::ops::Range<usize>>, field: Option<String>, message: &str| {
        ManifestError::Invalid(Located {
            file: file.to_owned(),
            at: span.map_or(Position { line: 1, col: 1 }, |s| position(text, s.start)),
            field,
            message: one_line(message),
        })
    };
    let de = toml::Deserializer::parse(text).map_err(|e| invalid(e.span(), None, e.message()))?;
    let manifest: Manifest = serde_path_to_error::deserialize(de).map_err(|e| {
        let path = e.path().to_string();
        let table = (path != ".").then_some(path);
        // serde names a missing field in its message, at its table's path.
        let missing = e
            .inner()
            .message()
            .strip_prefix("missing field `")
            .and_then(|m| m.split_once('`'));
        let field = match (missing, &table) {
            (Some((name, _)), Some(t)) => Some(format!("{t}.{name}")),
            (Some((name, _)), None) => Some(name.to_owned()),
            (None, _) => table.clone(),
        };
        let span = e
            .inner()
            .span()
            .or_else(|| table.as_deref().and_then(|p| locate(text, p)));
        invalid(span, field, e.inner().message())
    })?;
    experiments::catalog::validate(&manifest).map_err(|e| {
        let span = locate(text, &e.path);
        invalid(span, Some(e.path), &e.message)
    })?;
    Ok(manifest)
}

/// One command-line override, `KEY=VALUE`: `KEY` a dotted path (`a.b-c`,
/// `a.b[2]` for an array's element), `VALUE` a TOML value; a bare word
/// that is not one is a string (`walk=search`).
#[derive(Debug, Clone)]
pub struct Override {
    /// As typed.
    pub text: String,
    pub key: String,
    pub value: toml_edit::Value,
}

impl Override {
    /// Parses `KEY=VALUE`.
    pub fn parse(text: &str) -> Result<Override, ManifestError> {
        let bad = |message: &str| ManifestError::Override {
            text: text.to_owned(),
            field: None,
            message: message.to_owned(),
        };
        let Some((key, value)) = text.split_once('=') else {
            return Err(bad(
                "expected KEY=VALUE (e.g. random-courses.spacing-m=0.12)",
            ));
        };
        let key = key.trim();
        let valid_key = !key.is_empty()
            && key.split('.').all(|part| {
                let name = part.split('[').next().unwrap_or("");
                !name.is_empty()
                    && name
                        .chars()
                        .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
            });
        if !valid_key {
            return Err(bad(&format!(
                "`{key}` is not a dotted key (e.g. random-courses.spacing-m)"
            )));
        }
        let value = value_of(value.trim());
        Ok(Override {
            text: text.to_owned(),
            key: key.to_owned(),
            value,
        })
    }
}

/// `text` as a TOML value, or as a string when it is not one.
fn value_of(text: &str) -> toml_edit::Value {
    text.parse::<toml_edit::Value>()
        .map(|mut v| {
            v.decor_mut().clear();
            v
        })
        .unwrap_or_else(|_| toml_edit::Value::from(text))
}

/// The positional arguments `[MANIFEST] [KEY=VALUE...]`: the first is the
/// manifest unless it holds a `=` and is not a file.
pub fn split_args(args: &[String]) -> (Option<std::path::PathBuf>, &[String]) {
    match args.first() {
        Some(first) if !first.contains('=') || Path::new(first).is_file() => {
            (Some(first.into()), &args[1..])
        }
        _ => (None, args),
    }
}

/// `manifest` with `overrides` applied, in order, each checked exactly as
/// the file is (unknown key, type, range), the first bad one named.
pub fn with_overrides(
    mut manifest: LoadedManifest,
    overrides: &[String],
) -> Result<LoadedManifest, ManifestError> {
    if overrides.is_empty() {
        return Ok(manifest);
    }
    let mut doc: toml_edit::DocumentMut =
        manifest.text.parse().map_err(|e: toml_edit::TomlError| {
            ManifestError::Invalid(Located {
                file: manifest.origin.clone(),
                at: Position { line: 1, col: 1 },
                field: None,
                message: one_line(e.message()),
            })
        })?;
    for text in overrides {
        let o = Override::parse(text)?;
        let fail = |field: Option<String>, message: String| ManifestError::Override {
            text: o.text.clone(),
            field,
            message: one_line(&message),
        };
        set(doc.as_table_mut(), &o.key, o.value.clone())
            .map_err(|m| fail(Some(o.key.clone()), m))?;
        match parse(&manifest.origin, &doc.to_string()) {
            Ok(m) => manifest.manifest = m,
            Err(ManifestError::Invalid(located)) => {
                return Err(fail(located.field.or(Some(o.key.clone())), located.message));
            }
            Err(e) => return Err(e),
        }
        manifest.overrides.push(format!("{}={}", o.key, o.value));
    }
    manifest.text = doc.to_string();
    Ok(manifest)
}

/// Sets `key` (a dotted path) in `table` to `value`, creating the tables
/// on the way; refuses a path through a value that is not a table.
fn set(table: &mut toml_edit::Table, key: &str, value: toml_edit::Value) -> Result<(), String> {
    let steps = steps(key);
    let mut item: &mut toml_edit::Item = table
        .entry(match steps.first() {
            Some(Step::Key(k)) => k,
            _ => return Err("the key must start with a name".into()),
        })
        .or_insert(toml_edit::Item::None);
    let mut path = match steps.first() {
        Some(Step::Key(k)) => (*k).to_owned(),
        _ => String::new(),
    };
    for step in &steps[1..] {
        item = match step {
            Step::Key(k) => {
                if item.is_none() {
                    *item = toml_edit::Item::Table(toml_edit::Table::new());
                }
                let Some(t) = item.as_table_like_mut() else {
                    return Err(format!("`{path}` is not a table, so it has no key `{k}`"));
                };
                path = format!("{path}.{k}");
                // (`get_mut` hides an `Item::None`: take the entry.)
                t.entry(k).or_insert(toml_edit::Item::None)
            }
            Step::Index(i) => {
                let Some(array) = item.as_array_mut() else {
                    return Err(format!(
                        "`{path}` is not an array, so it has no element [{i}]"
                    ));
                };
                let len = array.len();
                let Some(v) = array.get_mut(*i) else {
                    return Err(format!("`{path}` has {len} elements, so no [{i}]"));
                };
                *v = value;
                return Ok(());
            }
        };
    }
    *item = toml_edit::Item::Value(value);
    Ok(())
}

/// The run's `manifest.toml`: the overrides the command line applied, as
/// comments, then [`resolved_toml`].
pub fn resolved_file(m: &LoadedManifest) -> String {
    let mut out = String::new();
    for o in &m.overrides {
        out.push_str(&format!("# override: {o}\n"));
    }
    out + &resolved_toml(&m.manifest)
}

/// The full manifest, every default filled in, as TOML that parses back to
/// an equal [`Manifest`]. Deterministic: field order is the structs' order.
pub fn resolved_toml(m: &Manifest) -> String {
    // Serialising plain data with finite numbers into TOML cannot fail;
    // validated manifests hold only such data.
    let body = toml::to_string(m).expect("a manifest serialises to TOML");
    format!("# The resolved manifest of this run: every parameter, defaults filled in.\n{body}")
}

pub(crate) fn one_line(message: &str) -> String {
    message
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .collect::<Vec<_>>()
        .join("; ")
}

/// 1-based line and column (in characters) of byte `offset`.
pub(crate) fn position(text: &str, offset: usize) -> Position {
    let offset = offset.min(text.len());
    let before = text.get(..offset).unwrap_or(text);
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    Position {
        line,
        col: before[line_start..].chars().count() + 1,
    }
}

/// One step of a dotted path: `a.b[2]` is `Key(a), Key(b), Index(2)`.
#[derive(Debug, PartialEq)]
enum Step<'a> {
    Key(&'a str),
    Index(usize),
}

fn steps(path: &str) -> Vec<Step<'_>> {
    let mut out = Vec::new();
    for part in path.split('.') {
        let (key, mut rest) = part.split_once('[').map_or((part, ""), |(k, r)| (k, r));
        if !key.is_empty() {
            out.push(Step::Key(key));
        }
        while let Some((index, tail)) = rest.split_once(']') {
            if let Ok(i) = index.parse() {
                out.push(Step::Index(i));
            }
            rest = tail.strip_prefix('[').unwrap_or(tail);
        }
    }
    out
}

/// The span of the deepest key (or array element) of `path` present in
/// `text`: the offending key where it is written, else its table's header.
fn locate(text: &str, path: &str) -> Option<std::ops::Range<usize>> {
    let doc = toml_edit::Document::parse(text).ok()?;
    let mut item = doc.as_item();
    let mut best = None;
    for step in steps(path) {
        let next = match step {
            Step::Key(k) => {
                let (key, next) = item.as_table_like()?.get_key_value(k)?;
                best = key.span().or(best);
                next
            }
            Step::Index(i) => {
                if let Some(array) = item.as_array() {
                    let value = array.get(i)?;
                    best = value.span().or(best);
                    // Array elements are values, not items; stop here.
                    return best;
                }
                let table = item.as_array_of_tables()?.get(i)?;
                best = table.span().or(best);
                return best;
            }
        };
        item = next;
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    fn error(text: &str) -> String {
        let e = parse("bad.toml", text).unwrap_err();
        let message = e.to_string();
        assert!(!message.contains('\n'), "not one line: {message:?}");
        message
    }

    #[test]
    fn the_embedded_thesis_manifest_loads() {
        let m = load(None).unwrap();
        assert_eq!(m.name, "thesis");
        assert_eq!(m.origin, EMBEDDED_ORIGIN);
        assert_eq!(m.manifest.seed, 1991);
    }

    #[test]
    fn a_syntax_error_names_file_line_and_column() {
        let e = error("seed = 1991\n[model\ndt-s = 0.04\n");
        assert!(e.starts_with("bad.toml:2:"), "{e}");
        assert!(!e.contains("field `"), "{e}");
    }

    #[test]
    fn an_unknown_key_in_a_nested_table_names_its_line_and_path() {
        let e = error("seed = 1\n\n[model.contact]\nmax-sinkk = 1\n");
        assert!(e.starts_with("bad.toml:4:1: field `model.contact"), "{e}");
        assert!(e.contains("max-sinkk"), "{e}");
    }

    #[test]
    fn a_wrong_type_names_its_line_and_path() {
        let e = error("seed = 1\n[model]\nleg-length-m = 0.3\ndt-s = \"fast\"\n");
        assert!(e.starts_with("bad.toml:4:"), "{e}");
        assert!(e.contains("field `model.dt-s`"), "{e}");
    }

    #[test]
    fn an_out_of_range_value_names_its_line_and_path() {
        let e = error("seed = 1\n[model]\nleg-length-m = 0.3\ndt-s = -1\n");
        assert!(
            e.starts_with("bad.toml:4:1: field `model.dt-s`: must be"),
            "{e}"
        );
        let e = error("seed = 1\n[model.contact]\nmax-sink-m = nan\n");
        assert!(
            e.starts_with("bad.toml:3:1: field `model.contact.max-sink-m`"),
            "{e}"
        );
    }

    #[test]
    fn an_out_of_range_array_element_names_the_element() {
        let e = error(
            "seed = 1\n[model.torques]\nneutral-nm = [0.1, 99.0, 0.0]\nstep-nm = [0.1, 0.1, 0.1]\n",
        );
        assert!(
            e.starts_with("bad.toml:3:20: field `model.torques.neutral-nm[1]`"),
            "{e}"
        );
    }

    #[test]
    fn an_unknown_experiment_names_its_element() {
        let e = error("seed = 1\nexperiments = [\n  \"nope\",\n]\n");
        assert!(
            e.starts_with("bad.toml:3:3: field `experiments[0]`: unknown experiment `nope`"),
            "{e}"
        );
    }

    #[test]
    fn a_missing_seed_is_reported_with_a_location() {
        let e = error("[model]\ndt-s = 0.04\n");
        assert!(
            e.starts_with("bad.toml:1:1: field `seed`: missing field"),
            "{e}"
        );
        let e = error("seed = 1\n[model]\ntorques = { neutral-nm = [0.0, 0.0, 0.0] }\n");
        assert!(
            e.contains("field `model.torques.step-nm`: missing field"),
            "{e}"
        );
    }

    #[test]
    fn a_missing_file_cannot_be_read() {
        let e = load(Some(Path::new("/nonexistent/x.toml"))).unwrap_err();
        assert!(
            e.to_string()
                .starts_with("/nonexistent/x.toml: cannot read: "),
            "{e}"
        );
    }

    #[test]
    fn the_resolved_manifest_parses_back_to_the_same_manifest() {
        let thesis = load(None).unwrap().manifest;
        let mut changed = thesis.clone();
        changed.experiments = vec!["survival-time".to_owned()];
        changed.model.dt_s = 0.1 + 0.2;
        changed.model.torques.neutral_nm[2] = -0.0;
        for m in [thesis, changed] {
            let text = resolved_toml(&m);
            assert_eq!(parse("resolved.toml", &text).unwrap(), m, "{text}");
            assert_eq!(resolved_toml(&m), text);
        }
    }

    fn overridden(overrides: &[&str]) -> Result<LoadedManifest, ManifestError> {
        let o: Vec<String> = overrides.iter().map(|s| (*s).to_owned()).collect();
        with_overrides(load(None).unwrap(), &o)
    }

    fn override_error(o: &str) -> String {
        let e = overridden(&[o]).unwrap_err().to_string();
        assert!(!e.contains('\n'), "not one line: {e:?}");
        e
    }

    #[test]
    fn overrides_set_fields_by_dotted_path_and_are_recorded() {
        let m = overridden(&[
            "random-courses.spacing-m=0.12",
            "seed=5",
            "model.torques.neutral-nm[1]=0.5",
            "experiments=[\"survival-time\"]",
        ])
        .unwrap();
        assert_eq!(m.manifest.random_courses.spacing_m, 0.12);
        assert_eq!(m.manifest.seed, 5);
        assert_eq!(m.manifest.model.torques.neutral_nm[1], 0.5);
        assert_eq!(m.manifest.experiments, ["survival-time"]);
        let file = resolved_file(&m);
        assert!(
            file.starts_with("# override: random-courses.spacing-m=0.12\n# override: seed=5\n"),
            "{file}"
        );
        assert_eq!(parse("manifest.toml", &file).unwrap(), m.manifest);
        // A section the file does not write is created.
        let bare = LoadedManifest {
            text: "seed = 1\n".into(),
            ..load(None).unwrap()
        };
        let m = with_overrides(bare, &["random-courses.spacing-m=0.2".into()]).unwrap();
        assert_eq!(m.manifest.random_courses.spacing_m, 0.2);
        // So is a key the file's section leaves to its default.
        let partial = LoadedManifest {
            text: "seed = 1\n\n[random-courses]\ncourses = 3\n".into(),
            ..load(None).unwrap()
        };
        let m = with_overrides(partial, &["random-courses.spacing-m=0.2".into()]).unwrap();
        assert_eq!(m.manifest.random_courses.spacing_m, 0.2);
        assert_eq!(m.manifest.random_courses.courses, 3);
    }

    #[test]
    fn every_kind_of_bad_override_names_the_override_and_the_field() {
        // An unknown key, at the top and nested.
        let e = override_error("nope=1");
        assert!(
            e.starts_with("override `nope=1`: field `nope`")
                || e.starts_with("override `nope=1`: "),
            "{e}"
        );
        assert!(e.contains("unknown field `nope`"), "{e}");
        let e = override_error("random-courses.spacing=0.1");
        assert!(
            e.starts_with("override `random-courses.spacing=0.1`: field `random-courses"),
            "{e}"
        );
        assert!(e.contains("unknown field `spacing`"), "{e}");
        // A wrong type: a word, a float for an integer, a negative seed.
        let e = override_error("random-courses.spacing-m=abc");
        assert!(e.starts_with("override `random-courses.spacing-m=abc`: field `random-courses.spacing-m`: invalid type"), "{e}");
        let e = override_error("random-courses.courses=2.5");
        assert!(e.starts_with("override `random-courses.courses=2.5`: field `random-courses.courses`: invalid type"), "{e}");
        let e = override_error("seed=-1");
        assert!(e.starts_with("override `seed=-1`: field `seed`: "), "{e}");
        // Out of range.
        let e = override_error("random-courses.courses=2000000");
        assert!(
            e.starts_with(
                "override `random-courses.courses=2000000`: field `random-courses.courses`: must be"
            ),
            "{e}"
        );
        let e = override_error("model.dt-s=nan");
        assert!(
            e.starts_with("override `model.dt-s=nan`: field `model.dt-s`: must be"),
            "{e}"
        );
        // Through a value that is not a table, past an array's end.
        let e = override_error("seed.x=1");
        assert!(
            e.starts_with("override `seed.x=1`: field `seed.x`: `seed` is not a table"),
            "{e}"
        );
        let e = override_error("model.torques.neutral-nm[9]=0");
        assert!(e.contains("has 3 elements"), "{e}");
        // Not KEY=VALUE at all.
        let e = override_error("spacing");
        assert!(
            e.starts_with("override `spacing`: expected KEY=VALUE"),
            "{e}"
        );
        let e = override_error("=3");
        assert!(e.starts_with("override `=3`: "), "{e}");
        // The first bad override of several is the one named.
        let e = overridden(&["seed=3", "random-courses.courses=2000000"])
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("override `random-courses.courses=2000000`"),
            "{e}"
        );
    }

    #[test]
    fn the_first_argument_is_the_manifest_unless_it_is_an_override() {
        let a = |v: &[&str]| v.iter().map(|s| (*s).to_owned()).collect::<Vec<_>>();
        let args = a(&["m.toml", "seed=1"]);
        let (p, o) = split_args(&args);
        assert_eq!((p.as_deref(), o), (Some(Path::new("m.toml")), &args[1..]));
        let args = a(&["seed=1"]);
        assert_eq!(split_args(&args), (None, &args[..]));
    }

    #[test]
    fn dotted_paths_split_into_keys_and_indices() {
        use Step::*;
        assert_eq!(steps("a.b-c[2]"), [Key("a"), Key("b-c"), Index(2)]);
        assert_eq!(steps("experiments[0]"), [Key("experiments"), Index(0)]);
        assert_eq!(steps("x[1][0]"), [Key("x"), Index(1), Index(0)]);
    }
}
