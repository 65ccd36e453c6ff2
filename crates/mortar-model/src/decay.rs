//! The form `a·exp(−b·T)` shared by eqs. (2), (4) and (6): modulus, tensile strength and
//! critical strain all decay exponentially with temperature (°C).

use crate::error::{Result, finite, positive, temperature};

/// Validates the coefficients of an exponential law: `scale > 0`, `rate` finite.
pub(crate) fn validate(
    scale_field: &'static str,
    scale: f64,
    rate_field: &'static str,
    rate: f64,
) -> Result<()> {
    positive(scale_field, scale)?;
    finite(rate_field, rate)?;
    Ok(())
}

/// `scale·exp(−rate_per_c·T)` at a finite `temperature_c` (°C).
pub(crate) fn eval(scale: f64, rate_per_c: f64, temperature_c: f64) -> Result<f64> {
    let t = temperature(temperature_c)?;
    Ok(scale * (-rate_per_c * t).exp())
}
