//! The range arguments of the command line: `START:STOP:STEP` (speeds) and `START:STOP:COUNT`
//! (grid axes), with the library's size limits.

use ridehold_optim::studies::MAX_RANGE_POINTS;

/// An evenly spaced range `start, start + step, ..., <= stop` (sweeps) parsed from `START:STOP:STEP`.
///
/// # Errors
/// One line naming `what` for a malformed or empty range.
pub fn stepped_range(what: &str, text: &str) -> Result<Vec<f64>, String> {
    let bad = |reason: &str| format!("{what}: {reason}");
    let parts: Vec<&str> = text.split(':').collect();
    if parts.len() != 3 {
        return Err(bad(&format!("expected START:STOP:STEP, got {text:?}")));
    }
    let num = |s: &str| {
        s.trim()
            .parse::<f64>()
            .map_err(|_| bad(&format!("{s:?} is not a number")))
    };
    let (a, b, h) = (num(parts[0])?, num(parts[1])?, num(parts[2])?);
    if !(a.is_finite() && b.is_finite() && h.is_finite()) || h <= 0.0 || b < a {
        return Err(bad("needs finite START <= STOP and STEP > 0"));
    }
    // counted in floating point first: a huge count must not wrap
    let count = ((b - a) / h + 1e-9).floor() + 1.0;
    if count.is_nan() || count > MAX_RANGE_POINTS as f64 {
        return Err(bad(&format!(
            "{count:.3e} points, more than the limit of {MAX_RANGE_POINTS}"
        )));
    }
    let n = count as usize;
    Ok((0..n).map(|i| a + i as f64 * h).collect())
}

/// `count` evenly spaced values from `start` to `stop` inclusive, parsed from `START:STOP:COUNT`.
///
/// # Errors
/// One line naming `what` for a malformed range or a count outside 2 to the limit.
pub fn counted_range(what: &str, text: &str) -> Result<Vec<f64>, String> {
    let bad = |reason: &str| format!("{what}: {reason}");
    let parts: Vec<&str> = text.split(':').collect();
    if parts.len() != 3 {
        return Err(bad(&format!("expected START:STOP:COUNT, got {text:?}")));
    }
    let num = |s: &str| {
        s.trim()
            .parse::<f64>()
            .map_err(|_| bad(&format!("{s:?} is not a number")))
    };
    let (a, b) = (num(parts[0])?, num(parts[1])?);
    let n: usize = parts[2]
        .trim()
        .parse()
        .map_err(|_| bad(&format!("{:?} is not a whole number", parts[2])))?;
    if !(a.is_finite() && b.is_finite()) || b <= a || !(2..=MAX_RANGE_POINTS).contains(&n) {
        return Err(bad(&format!(
            "needs finite START < STOP and 2 <= COUNT <= {MAX_RANGE_POINTS}"
        )));
    }
    Ok((0..n)
        .map(|i| a + (b - a) * i as f64 / (n - 1) as f64)
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_are_parsed_and_bounded() {
        assert_eq!(
            stepped_range("--speeds", "1:3:1").unwrap(),
            vec![1.0, 2.0, 3.0]
        );
        assert_eq!(counted_range("--x", "0:1:3").unwrap(), vec![0.0, 0.5, 1.0]);
        for bad in [
            "1:3",
            "a:3:1",
            "3:1:1",
            "1:3:0",
            "1:1e300:1e-300",
            "1:inf:1",
        ] {
            let e = stepped_range("--speeds", bad).unwrap_err();
            assert!(e.starts_with("--speeds: "), "{bad}: {e}");
        }
        for bad in ["0:1:1", "0:1:1000001", "1:0:3", "0:1:x"] {
            let e = counted_range("--x", bad).unwrap_err();
            assert!(e.starts_with("--x: "), "{bad}: {e}");
        }
    }
}
