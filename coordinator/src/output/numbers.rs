//! Numbers for people: three significant digits, rates as percentages with
//! the counts behind them. Only what a person reads goes through here
//! (report.md, report.html, the terminal); the CSVs keep full precision.

use experiments::stage::Count;
use experiments::stage::thesis::ThesisValue;

/// `v` to three significant digits, trailing zeros dropped: `0.857`,
/// `5.96`, `16.3`, `392`, `12300`, `1.2e-5`. Whole numbers below a million
/// are printed whole (they are counts).
pub fn sig3(v: f64) -> String {
    if v.is_nan() {
        return "n/a".into();
    }
    if v.is_infinite() {
        return if v > 0.0 { "∞" } else { "-∞" }.into();
    }
    if v == 0.0 {
        return "0".into();
    }
    if v.fract() == 0.0 && v.abs() < 1e6 {
        return format!("{v:.0}");
    }
    let mut exponent = v.abs().log10().floor() as i32;
    if !(-4..6).contains(&exponent) {
        let s = format!("{v:.2e}");
        // 1.20e-5 -> 1.2e-5
        return match s.split_once('e') {
            Some((m, e)) => format!("{}e{e}", trim(m)),
            None => s,
        };
    }
    let scale = 10f64.powi(exponent - 2);
    let rounded = (v / scale).round() * scale;
    // Rounding may carry into a new digit (9.996 -> 10.0).
    if rounded.abs() >= 10f64.powi(exponent + 1) {
        exponent += 1;
    }
    let decimals = (2 - exponent).max(0) as usize;
    trim(&format!("{rounded:.decimals$}"))
}

/// Drops trailing zeros after a decimal point (and the point).
fn trim(s: &str) -> String {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_owned()
    } else {
        s.to_owned()
    }
}

/// A rate as a percentage of three significant digits: `63.5%`.
pub fn percent(rate: f64) -> String {
    if rate.is_finite() {
        format!("{}%", sig3(100.0 * rate))
    } else {
        sig3(rate)
    }
}

/// A measured value as a person reads it: a rate with its count as
/// `63.5% (249/392)`, anything else to three significant digits.
pub fn measured(value: f64, count: Option<Count>) -> String {
    match count {
        Some(c) => format!("{} ({}/{})", percent(value), c.hits, c.of),
        None => sig3(value),
    }
}

/// The thesis's value as a person reads it; as a percentage when the
/// measurement beside it is a rate.
pub fn thesis(value: ThesisValue, rate: bool) -> String {
    let one = |v: f64| if rate { percent(v) } else { sig3(v) };
    match value {
        ThesisValue::Value(v) => one(v),
        ThesisValue::Range(lo, hi) if rate => {
            format!("{}–{}%", sig3(100.0 * lo), sig3(100.0 * hi))
        }
        ThesisValue::Range(lo, hi) => format!("{}–{}", sig3(lo), sig3(hi)),
    }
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn three_significant_digits() {
        for (v, s) in [
            (0.8566666666666667, "0.857"),
            (0.18591620111731846, "0.186"),
            (5.955555555555556, "5.96"),
            (16.333333333333332, "16.3"),
            (392.0, "392"),
            (0.5, "0.5"),
            (-0.0000001, "-1e-7"),
            (0.00012345, "0.000123"),
            (12345.6, "12300"),
            (1234567.0, "1.23e6"),
            (9.996, "10"),
            (0.9996, "1"),
            (99.96, "100"),
            (0.0, "0"),
            (-2.5, "-2.5"),
            (f64::NAN, "n/a"),
        ] {
            assert_eq!(sig3(v), s, "{v}");
        }
    }

    #[test]
    fn rates_read_as_percentages_with_their_counts() {
        let c = Count::new(249, 392);
        assert_eq!(measured(c.rate(), Some(c)), "63.5% (249/392)");
        assert_eq!(measured(1.0, Some(Count::new(3, 3))), "100% (3/3)");
        assert_eq!(measured(0.0, Some(Count::new(0, 392))), "0% (0/392)");
        assert_eq!(measured(0.8566666666666667, None), "0.857");
        assert_eq!(thesis(ThesisValue::Range(0.4, 0.8), true), "40–80%");
        assert_eq!(thesis(ThesisValue::Value(0.35), true), "35%");
        assert_eq!(thesis(ThesisValue::Range(30.0, 36.0), false), "30–36");
    }
}
