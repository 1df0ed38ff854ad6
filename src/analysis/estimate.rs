//! [`Estimate`]: a fitted value with its standard error, as the fields of
//! [`Summary`](super::Summary) carry them.

/// A fitted or measured value with its standard error, in the units of the value (given by
/// the field that holds it). The error may be missing, or NaN when it could not be estimated
/// (one value, no spread); a field that could not be fitted at all is `None` instead of an
/// `Estimate`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    /// The value.
    pub value: f64,
    /// Its standard error.
    pub se: Option<f64>,
}

impl Estimate {
    /// A value with its standard error (kept as given, NaN included).
    pub fn new(value: f64, se: f64) -> Self {
        Self {
            value,
            se: Some(se),
        }
    }

    /// A value without a standard error.
    pub fn bare(value: f64) -> Self {
        Self { value, se: None }
    }

    /// The value and the standard error of an optional estimate, each `None` when missing:
    /// the two columns of `fits.json`.
    pub fn split(e: Option<Self>) -> (Option<f64>, Option<f64>) {
        (e.map(|e| e.value), e.and_then(|e| e.se))
    }

    /// The estimate of a value and its standard error, `None` without a value (an error
    /// without its value is dropped).
    pub fn join(value: Option<f64>, se: Option<f64>) -> Option<Self> {
        value.map(|value| Self { value, se })
    }

    /// `value +- se` with `prec` decimals, or the value alone when the error is missing or
    /// not finite.
    pub fn pm(&self, prec: usize) -> String {
        match self.se.filter(|e| e.is_finite()) {
            Some(e) => format!("{:.prec$} +- {e:.prec$}", self.value),
            None => format!("{:.prec$}", self.value),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn split_and_join_are_inverse_with_a_value() {
        for e in [
            None,
            Some(Estimate::new(1.5, 0.25)),
            Some(Estimate::bare(-2.0)),
        ] {
            let (v, se) = Estimate::split(e);
            assert_eq!(Estimate::join(v, se), e);
        }
        assert_eq!(Estimate::join(None, Some(0.1)), None);
    }

    #[test]
    fn pm_shows_a_finite_error_only() {
        assert_eq!(Estimate::new(12.345, 0.21).pm(2), "12.35 +- 0.21");
        assert_eq!(Estimate::new(12.345, f64::NAN).pm(2), "12.35");
        assert_eq!(Estimate::bare(0.5).pm(3), "0.500");
    }
}
