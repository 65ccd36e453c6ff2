//! The error type of the crate.

/// Everything that can go wrong in `fem-core`. Each variant names the item (node, cell,
/// facet, field, line) and the offending value.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum FemError {
    /// A parameter is out of its admissible range (found at construction).
    #[error("invalid parameter `{field}` = {value}: {reason}")]
    InvalidParameter {
        /// Name of the parameter, e.g. `grading.ratio`.
        field: &'static str,
        /// The rejected value.
        value: f64,
        /// What the value must satisfy.
        reason: &'static str,
    },
    /// A mesh that cannot be used: out-of-range index, inverted or degenerate cell,
    /// dangling boundary tag, non-finite coordinate.
    #[error("invalid mesh: {what} {index}: {reason}")]
    InvalidMesh {
        /// What is wrong: `node`, `cell`, `facet`.
        what: &'static str,
        /// Its index (0-based, in the order given).
        index: usize,
        /// Why it is refused, with the offending value.
        reason: String,
    },
    /// Vectors of mismatched lengths were passed together.
    #[error("length mismatch for `{what}`: expected {expected}, got {got}")]
    LengthMismatch {
        /// Which argument.
        what: &'static str,
        /// Expected length.
        expected: usize,
        /// Length given.
        got: usize,
    },
    /// A Gmsh file that cannot be read.
    #[error("gmsh file, line {line}: {reason}")]
    Gmsh {
        /// 1-based line number (ASCII) or 0 for binary data.
        line: usize,
        /// What is wrong.
        reason: String,
    },
    /// The sparse direct factorisation failed (not SPD for Cholesky, singular for LU).
    #[error("{solver} factorisation failed: {reason}")]
    Factorization {
        /// `cholesky` or `lu` or `ic0`.
        solver: &'static str,
        /// faer's diagnosis.
        reason: String,
    },
    /// An iterative solver did not reach its tolerance.
    #[error(
        "conjugate gradient did not converge: relative residual {residual:.3e} after {iterations} iterations (tolerance {tolerance:.1e})"
    )]
    NotConverged {
        /// Iterations done.
        iterations: usize,
        /// Relative residual reached.
        residual: f64,
        /// Relative residual asked for.
        tolerance: f64,
    },
    /// A non-finite number appeared in a computation.
    #[error("non-finite value in {what} at index {index}: {value}")]
    NonFinite {
        /// Where: `element matrix`, `right-hand side`, `solution`.
        what: &'static str,
        /// Cell, node or row index.
        index: usize,
        /// The value (NaN or ±inf).
        value: f64,
    },
    /// A file could not be written or read.
    #[error("i/o error on {path}: {reason}")]
    Io {
        /// The path.
        path: String,
        /// The operating system's message.
        reason: String,
    },
}

/// `Result` with [`FemError`].
pub type Result<T> = std::result::Result<T, FemError>;

/// Checks that `value` is finite and strictly positive; names `field` otherwise.
pub(crate) fn positive(field: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(FemError::InvalidParameter {
            field,
            value,
            reason: "must be finite and > 0",
        })
    }
}
