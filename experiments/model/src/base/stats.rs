//! Small statistics the reports need.

/// z for a two-sided 95% interval.
pub const Z95: f64 = 1.959_963_984_540_054;

/// The Wilson score interval for `k` successes in `n` trials at `z`
/// (Wilson 1927): `(low, high)`, within [0, 1]. `None` when `n` is 0.
pub fn wilson(k: u64, n: u64, z: f64) -> Option<(f64, f64)> {
    if n == 0 {
        return None;
    }
    let n = n as f64;
    let p = k as f64 / n;
    let z2 = z * z;
    let centre = (p + z2 / (2.0 * n)) / (1.0 + z2 / n);
    let half = z / (1.0 + z2 / n) * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt();
    Some(((centre - half).max(0.0), (centre + half).min(1.0)))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Values of the closed form computed independently (in Python, to
    /// four places); 0 and n successes pin one bound at 0 or 1.
    #[test]
    fn wilson_matches_known_intervals() {
        let close =
            |a: (f64, f64), b: (f64, f64)| (a.0 - b.0).abs() < 5e-5 && (a.1 - b.1).abs() < 5e-5;
        // 29 of 175 (the thesis's 10.1).
        assert!(close(wilson(29, 175, Z95).unwrap(), (0.1179, 0.2279)));
        // 0 of 10: the lower bound is 0, the upper 0.2775.
        assert!(close(wilson(0, 10, Z95).unwrap(), (0.0, 0.2775)));
        // 10 of 10 mirrors it.
        assert!(close(wilson(10, 10, Z95).unwrap(), (0.7225, 1.0)));
        // 50 of 100.
        assert!(close(wilson(50, 100, Z95).unwrap(), (0.4038, 0.5962)));
        assert_eq!(wilson(0, 0, Z95), None);
    }
}
