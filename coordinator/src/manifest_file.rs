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

    #[test]
    fn dotted_paths_split_into_keys_and_indices() {
        use Step::*;
        assert_eq!(steps("a.b-c[2]"), [Key("a"), Key("b-c"), Index(2)]);
        assert_eq!(steps("experiments[0]"), [Key("experiments"), Index(0)]);
        assert_eq!(steps("x[1][0]"), [Key("x"), Index(1), Index(0)]);
    }
}
