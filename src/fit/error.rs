//! Why a fit was refused.

/// A fit that cannot give a trustworthy answer, with what is missing.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FitError {
    /// Fewer usable points than the model needs to estimate its parameters and their errors.
    #[error("{what}: too few usable points ({got}; need at least {need}){hint}")]
    TooFewPoints {
        /// Which fit.
        what: &'static str,
        /// Usable points found.
        got: usize,
        /// Points needed.
        need: usize,
        /// Extra context (which filter removed points), possibly empty.
        hint: String,
    },
    /// A NaN or infinite value in the input.
    #[error("{what}: non-finite value in {column} at point {index}")]
    NonFinite {
        /// Which fit.
        what: &'static str,
        /// Input column.
        column: &'static str,
        /// Index of the point.
        index: usize,
    },
    /// The response does not vary: R^2 and the fit are meaningless.
    #[error("{what}: the response {column} is constant ({value}); nothing to fit")]
    ConstantResponse {
        /// Which fit.
        what: &'static str,
        /// Column.
        column: &'static str,
        /// Its value.
        value: f64,
    },
    /// The design matrix is (numerically) rank deficient.
    #[error("{what}: singular design: {detail}")]
    SingularDesign {
        /// Which fit.
        what: &'static str,
        /// Which column or condition number.
        detail: String,
    },
    /// No discharge where a flow was required.
    #[error("{what}: no flow: {detail}")]
    NoFlow {
        /// Which fit.
        what: &'static str,
        /// Details.
        detail: String,
    },
    /// The nonlinear solver failed or did not converge.
    #[error("{what}: nonlinear fit failed: {detail}")]
    NotConverged {
        /// Which fit.
        what: &'static str,
        /// Solver message.
        detail: String,
    },
    /// Inputs of mismatched length or otherwise invalid.
    #[error("{what}: {detail}")]
    Invalid {
        /// Which fit.
        what: &'static str,
        /// Details.
        detail: String,
    },
}
