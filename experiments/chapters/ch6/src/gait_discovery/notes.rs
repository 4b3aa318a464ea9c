//! The experiment's notes: the directions no walk took, and what was
//! taken into the library and the pool.

use skills::gaits::Direction;

/// No long walk moved `dir`, so the library has no `regular` or `fast`
/// gait of it.
pub(super) fn no_walk(dir: Direction, regular: &str, fast: &str) -> String {
    format!(
        "No long walk moved {}: the library has no `{regular}` or `{fast}` gait.",
        dir.name()
    )
}

/// The walks replayed (`walks` of `long_steps` steps), the `gaits` and
/// `candidates` taken, and the `span` of the candidates' start-to-end
/// distances.
pub(super) fn library(
    walks: usize,
    long_steps: u64,
    gaits: usize,
    candidates: usize,
    span: Option<(f64, f64)>,
) -> String {
    format!(
        "{} long walks ({} steps) replayed; {} named gaits and {} candidate steps (most linear \
         first, start-to-end distance {}) taken into the library and the pool.",
        walks,
        long_steps,
        gaits,
        candidates,
        match span {
            Some((first, last)) => format!("{first:.4} to {last:.4}"),
            None => "none".into(),
        }
    )
}
