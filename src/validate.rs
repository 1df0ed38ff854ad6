//! Range checks shared by every parameter validator (scene, theory): one definition of "inside
//! the physical range", each module turning a refusal into its own error type.

/// A parameter outside its physical range (or not finite).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct OutOfRange {
    /// Parameter name, as in the paper.
    pub name: &'static str,
    /// Offending value.
    pub value: f64,
    /// What was expected instead.
    pub expected: &'static str,
}

/// Refuses non-finite values and values outside `(lo, hi)` (open interval).
pub(crate) fn check_open(
    name: &'static str,
    value: f64,
    lo: f64,
    hi: f64,
    expected: &'static str,
) -> Result<(), OutOfRange> {
    check(
        value.is_finite() && value > lo && value < hi,
        name,
        value,
        expected,
    )
}

/// Refuses non-finite values and values outside `[lo, hi)`.
pub(crate) fn check_closed_open(
    name: &'static str,
    value: f64,
    lo: f64,
    hi: f64,
    expected: &'static str,
) -> Result<(), OutOfRange> {
    check(
        value.is_finite() && value >= lo && value < hi,
        name,
        value,
        expected,
    )
}

fn check(
    inside: bool,
    name: &'static str,
    value: f64,
    expected: &'static str,
) -> Result<(), OutOfRange> {
    if inside {
        Ok(())
    } else {
        Err(OutOfRange {
            name,
            value,
            expected,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn open_and_half_open_bounds_differ_only_at_lo() {
        assert!(check_open("x", 0.0, 0.0, 1.0, "x in (0, 1)").is_err());
        assert!(check_closed_open("x", 0.0, 0.0, 1.0, "x in [0, 1)").is_ok());
        assert!(check_open("x", 1.0, 0.0, 1.0, "").is_err());
        assert!(check_closed_open("x", f64::NAN, 0.0, 1.0, "").is_err());
        assert!(check_open("x", f64::INFINITY, 0.0, f64::INFINITY, "").is_err());
    }
}
