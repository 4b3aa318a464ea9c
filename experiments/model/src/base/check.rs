//! Range checks with the dotted TOML path of each field, used by every
//! layer that owns parameters (the model, the state space, skills and
//! experiments); the manifest collects them.

/// A value out of range: `path` is the dotted TOML path of the field.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{path}: {message}")]
pub struct Invalid {
    pub path: String,
    pub message: String,
}

/// Collects range checks with their paths.
#[derive(Debug, Default)]
pub struct Checker {
    prefix: String,
    errors: Vec<Invalid>,
}

impl Checker {
    pub fn section(&mut self, name: &str, f: impl FnOnce(&mut Checker)) {
        let saved = std::mem::replace(&mut self.prefix, name.to_owned());
        f(self);
        self.prefix = saved;
    }
    /// Checks a nested part under `field` of the current section: its
    /// paths read `section.field.key`.
    pub fn nested(&mut self, field: &str, f: impl FnOnce(&mut Checker)) {
        let inner = if self.prefix.is_empty() {
            field.to_owned()
        } else {
            format!("{}.{field}", self.prefix)
        };
        let saved = std::mem::replace(&mut self.prefix, inner);
        f(self);
        self.prefix = saved;
    }
    fn fail(&mut self, field: &str, message: String) {
        let path = if self.prefix.is_empty() {
            field.to_owned()
        } else {
            format!("{}.{field}", self.prefix)
        };
        self.errors.push(Invalid { path, message });
    }
    /// A finite number within `[lo, hi]`.
    pub fn real(&mut self, field: &str, v: f64, lo: f64, hi: f64) {
        if !v.is_finite() || v < lo || v > hi {
            self.fail(
                field,
                format!("must be a finite number in [{lo}, {hi}], got {v}"),
            );
        }
    }
    /// A count within `[lo, hi]` (the upper bound keeps runs within memory and time).
    pub fn count(&mut self, field: &str, v: u64, lo: u64, hi: u64) {
        if v < lo || v > hi {
            self.fail(
                field,
                format!("must be an integer in [{lo}, {hi}], got {v}"),
            );
        }
    }
    /// A non-empty interval `[lo, hi]` inside `[min, max]`.
    pub fn interval(&mut self, field: &str, v: [f64; 2], min: f64, max: f64) {
        if !(v[0].is_finite() && v[1].is_finite()) || v[0] > v[1] || v[0] < min || v[1] > max {
            self.fail(
                field,
                format!(
                    "must be an interval [lo, hi] with {min} <= lo <= hi <= {max}, got [{}, {}]",
                    v[0], v[1]
                ),
            );
        }
    }
    pub fn custom(&mut self, field: &str, ok: bool, message: &str) {
        if !ok {
            self.fail(field, message.to_owned());
        }
    }
}

impl Checker {
    /// The checks that failed, in the order they were made.
    pub fn into_errors(self) -> Vec<Invalid> {
        self.errors
    }
}
