//! The error type of the crate.

/// Everything that can go wrong in `mortar-model`. Each variant names the field or input
/// and the offending value.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum MortarError {
    /// A law's coefficient is out of its admissible range (found at construction).
    #[error("invalid parameter `{field}` = {value}: {reason}")]
    InvalidParameter {
        /// Dotted path of the field, e.g. `modulus.e0`.
        field: &'static str,
        /// The rejected value.
        value: f64,
        /// What the value must satisfy.
        reason: &'static str,
    },
    /// A function argument is out of its admissible range.
    #[error("invalid input `{name}` = {value}: {reason}")]
    InvalidInput {
        /// Name of the argument, e.g. `bond_length`.
        name: &'static str,
        /// The rejected value.
        value: f64,
        /// What the value must satisfy.
        reason: &'static str,
    },
    /// A temperature outside the documented validity range of a law.
    #[error(
        "temperature {temperature_c} °C is outside the validity range [{min_c}, {max_c}] °C of {law}"
    )]
    TemperatureOutOfRange {
        /// The rejected temperature, °C.
        temperature_c: f64,
        /// Lowest valid temperature, °C.
        min_c: f64,
        /// Highest valid temperature, °C.
        max_c: f64,
        /// The law that refuses it (with its equation number).
        law: &'static str,
    },
    /// A least-squares fit that cannot be made from the data given.
    #[error("cannot fit {what}: {reason}")]
    Fit {
        /// What was being fitted.
        what: &'static str,
        /// Why the data do not determine it.
        reason: String,
    },
}

/// `Result` with [`MortarError`].
pub type Result<T> = std::result::Result<T, MortarError>;

/// Checks that `value` is finite and strictly positive; names `field` otherwise.
pub(crate) fn positive(field: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(MortarError::InvalidParameter {
            field,
            value,
            reason: "must be finite and > 0",
        })
    }
}

/// Checks that `value` is finite and not negative; names `field` otherwise.
pub(crate) fn non_negative(field: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(MortarError::InvalidParameter {
            field,
            value,
            reason: "must be finite and >= 0",
        })
    }
}

/// Checks that `value` is finite; names `field` otherwise.
pub(crate) fn finite(field: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(MortarError::InvalidParameter {
            field,
            value,
            reason: "must be finite",
        })
    }
}

/// Checks a function argument: finite and `> 0` (`strict`) or `>= 0`.
pub(crate) fn input(name: &'static str, value: f64, strict: bool) -> Result<f64> {
    let ok = value.is_finite() && if strict { value > 0.0 } else { value >= 0.0 };
    if ok {
        Ok(value)
    } else {
        Err(MortarError::InvalidInput {
            name,
            value,
            reason: if strict {
                "must be finite and > 0"
            } else {
                "must be finite and >= 0"
            },
        })
    }
}

/// Checks that a temperature argument is finite.
pub(crate) fn temperature(value: f64) -> Result<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(MortarError::InvalidInput {
            name: "temperature_c",
            value,
            reason: "must be finite",
        })
    }
}
