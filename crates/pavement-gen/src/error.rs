//! The error type of the crate.

/// Everything that can go wrong in `pavement-gen`. Each variant names the field or input
/// and the offending value.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PavementError {
    /// A parameter out of its admissible range (found at construction).
    #[error("invalid parameter `{field}` = {value}: {reason}")]
    InvalidParameter {
        /// Dotted path of the field, e.g. `mix.binder_content`.
        field: &'static str,
        /// The rejected value.
        value: f64,
        /// What the value must satisfy.
        reason: &'static str,
    },
    /// Sieve sizes not strictly descending (the coarsest sieve comes first).
    #[error(
        "gradation sieve {index} ({size_mm} mm) is not smaller than the one before ({previous_mm} mm)"
    )]
    SievesNotDescending {
        /// Position of the offending sieve in the list.
        index: usize,
        /// Its aperture, mm.
        size_mm: f64,
        /// The aperture of the sieve before it, mm.
        previous_mm: f64,
    },
    /// Cumulative percentages retained that fall from one sieve to the next.
    #[error(
        "gradation: cumulative % retained falls from {previous}% to {value}% at sieve {index} ({size_mm} mm)"
    )]
    NotMonotone {
        /// Position of the offending sieve.
        index: usize,
        /// Its aperture, mm.
        size_mm: f64,
        /// Its cumulative % retained.
        value: f64,
        /// The cumulative % retained on the sieve before.
        previous: f64,
    },
    /// Percentages that do not add up to 100 (by weight), or a cumulative curve that does
    /// not end at 100 % (the pan).
    #[error("gradation: the percentages by weight sum to {sum}%, not 100% (±{tolerance})")]
    NotHundred {
        /// The sum found, %.
        sum: f64,
        /// The accepted deviation, percentage points.
        tolerance: f64,
    },
    /// A percentage outside 0–100 or not finite.
    #[error("gradation: {what} = {value} at sieve {index} is outside 0–100 %")]
    PercentOutOfRange {
        /// Which list (`cumulative retained` or `retained by weight`).
        what: &'static str,
        /// Position of the sieve.
        index: usize,
        /// The value, %.
        value: f64,
    },
    /// Lists of different lengths, or too few sieves.
    #[error("gradation: {reason} ({sieves} sieves, {values} values)")]
    Shape {
        /// What is wrong.
        reason: &'static str,
        /// Number of sieves given.
        sieves: usize,
        /// Number of percentages given.
        values: usize,
    },
    /// The packing could not reach the requested air voids: the growth jammed.
    #[error(
        "target air voids {target} cannot be reached: the packing jammed at {densest} (densest reached) at growth stage {stage}"
    )]
    TargetTooDense {
        /// The requested air voids (fraction).
        target: f64,
        /// The densest air voids (fraction) reached before the packing jammed.
        densest: f64,
        /// The growth stage at which it jammed (1-based).
        stage: usize,
    },
    /// A fit that the data do not determine.
    #[error("cannot fit {what}: {reason}")]
    Fit {
        /// What was fitted.
        what: &'static str,
        /// Why not.
        reason: String,
    },
    /// A scene file that cannot be read: TOML syntax, an unknown key or a value of the
    /// wrong type, with the key and its line.
    #[error("scene: {0}")]
    Scene(String),
    /// A specimen file that cannot be read.
    #[error("specimen file: {0}")]
    Format(String),
    /// An I/O failure, with the path.
    #[error("{path}: {message}")]
    Io {
        /// The file.
        path: String,
        /// The operating system's message.
        message: String,
    },
    /// An error of the DEM engine.
    #[error("DEM engine: {0}")]
    Dem(#[from] dem_core::DemError),
    /// An error of the mortar laws.
    #[error("mortar model: {0}")]
    Mortar(#[from] mortar_model::MortarError),
}

/// `Result` with [`PavementError`].
pub type Result<T> = std::result::Result<T, PavementError>;

/// Checks that `value` is finite and strictly positive; names `field` otherwise.
pub(crate) fn positive(field: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(PavementError::InvalidParameter {
            field,
            value,
            reason: "must be finite and > 0",
        })
    }
}

/// Checks that `value` is a finite fraction in `[lo, hi)`.
pub(crate) fn fraction(field: &'static str, value: f64, lo: f64, hi: f64) -> Result<f64> {
    if value.is_finite() && value >= lo && value < hi {
        Ok(value)
    } else {
        Err(PavementError::InvalidParameter {
            field,
            value,
            reason: "must be a finite fraction in the stated range (see the field's docs)",
        })
    }
}
