//! Calibration of the coil current to a target temperature rise.
//!
//! The Joule heat scales with the square of the coil current, `q_I = (I/I₀)² q_{I₀}`
//! (the eddy-current problem is linear). Given the heat of one solve at current `I₀` and
//! a function that runs a heat solve for a source and returns the temperature rise it
//! produces (at the surface point, after the heating time, as the paper reports: about
//! +30 °C from 60 °C and +22 °C from 120 °C), [`calibrate_current`] finds the scale
//! `s = (I/I₀)²` with `rise(s·q_{I₀}) = target` by the secant method on `s`. For a linear
//! heat problem the first step is exact (`s = target / rise(1)`); radiation or
//! temperature-dependent properties make a few more steps necessary.
//!
//! Because σ of the mix multiplies `q` (thin regime, skin depth ≫ lift), a wrong guess
//! of σ changes `q_{I₀}` by a factor and the calibrated current by its square root, while
//! the calibrated heat, and every temperature computed with it, stay the same.

use crate::error::{EmError, Result, positive};
use fem_core::{ScalarField, Scaled};
use std::sync::Arc;

/// The result of a calibration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Calibration {
    /// The coil current giving the target rise, A (peak; the same kind as `I₀`).
    pub current: f64,
    /// `(I/I₀)²`, the factor on the reference heat.
    pub scale: f64,
    /// The temperature rise of the last heat solve, K.
    pub rise: f64,
    /// Heat solves run.
    pub evaluations: usize,
}

/// The heat source `scale · q` as a shareable field.
pub fn scaled_heat(q: Arc<dyn ScalarField>, scale: f64) -> Arc<dyn ScalarField> {
    Arc::new(Scaled {
        inner: q,
        factor: scale,
    })
}

/// Finds the coil current `I` whose heat `(I/I₀)² q_{I₀}` gives `rise_of(source) =
/// target_rise` within `rel_tol` (relative). `reference_heat` is the heat of a solve at
/// `reference_current` `I₀` (A); `rise_of` runs a heat solve with the given source and
/// returns the temperature rise (K); at most `max_evaluations` runs.
pub fn calibrate_current<E, G>(
    reference_heat: Arc<dyn ScalarField>,
    reference_current: f64,
    target_rise: f64,
    rel_tol: f64,
    max_evaluations: usize,
    mut rise_of: G,
) -> Result<Calibration>
where
    E: std::fmt::Display,
    G: FnMut(Arc<dyn ScalarField>) -> std::result::Result<f64, E>,
{
    positive("reference_current", reference_current)?;
    positive("target_rise", target_rise)?;
    positive("rel_tol", rel_tol)?;
    if max_evaluations < 2 {
        return Err(EmError::InvalidParameter {
            field: "max_evaluations",
            value: max_evaluations as f64,
            reason: "must be >= 2",
        });
    }
    let evals = std::cell::Cell::new(0usize);
    let mut run = |s: f64| -> Result<f64> {
        evals.set(evals.get() + 1);
        let r =
            rise_of(scaled_heat(reference_heat.clone(), s)).map_err(|e| EmError::Calibration {
                reason: format!("heat solve at scale {s:.6e} failed: {e}"),
            })?;
        if !r.is_finite() {
            return Err(EmError::Calibration {
                reason: format!("heat solve at scale {s:.6e} returned a rise of {r}"),
            });
        }
        Ok(r)
    };
    let (mut s0, mut r0) = (1.0, run(1.0)?);
    if r0 <= 0.0 {
        return Err(EmError::Calibration {
            reason: format!(
                "the reference heat raises the temperature by {r0:.3e} K (must be > 0: is there a conductor under the coil?)"
            ),
        });
    }
    // linear guess: rise ∝ s
    let mut s1 = target_rise / r0 * s0;
    let mut r1 = run(s1)?;
    loop {
        if (r1 - target_rise).abs() <= rel_tol * target_rise {
            return Ok(Calibration {
                current: reference_current * s1.sqrt(),
                scale: s1,
                rise: r1,
                evaluations: evals.get(),
            });
        }
        if evals.get() >= max_evaluations {
            return Err(EmError::Calibration {
                reason: format!(
                    "no convergence after {} heat solves: rise {r1:.6e} K at scale {s1:.6e}, target {target_rise} K",
                    evals.get()
                ),
            });
        }
        let slope = (r1 - r0) / (s1 - s0);
        if !(slope.is_finite() && slope > 0.0) {
            return Err(EmError::Calibration {
                reason: format!(
                    "the rise does not grow with the heat (slope {slope:.3e} K per unit scale)"
                ),
            });
        }
        let s2 = (s1 + (target_rise - r1) / slope).max(0.1 * s1);
        (s0, r0) = (s1, r1);
        s1 = s2;
        r1 = run(s1)?;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fem_core::Constant;
    use nalgebra::Point3;

    #[test]
    fn linear_response_is_calibrated_in_two_solves_and_nonlinear_by_secant() {
        let q: Arc<dyn ScalarField> = Arc::new(Constant(2.0));
        let p = Point3::origin();
        // a linear "heat solve": rise = 5 K per W/m³
        let c = calibrate_current(q.clone(), 10.0, 30.0, 1e-9, 10, |s| {
            Ok::<f64, String>(5.0 * s.value(&p, 0.0))
        })
        .unwrap();
        // 5·2·(I/10)² = 30 → I = 10·√3
        assert!((c.current - 10.0 * 3f64.sqrt()).abs() < 1e-12 * c.current);
        assert_eq!(c.evaluations, 2);
        // a saturating response rise = 40·(1 − e^{−q/20}): q* = −20 ln(1 − 30/40)
        let c = calibrate_current(q.clone(), 1.0, 30.0, 1e-10, 30, |s| {
            Ok::<f64, String>(40.0 * (1.0 - (-s.value(&p, 0.0) / 20.0).exp()))
        })
        .unwrap();
        let want_q = -20.0 * (0.25f64).ln();
        assert!((2.0 * c.scale - want_q).abs() < 1e-8 * want_q, "{c:?}");
        assert!(c.evaluations > 2);
        // a source that heats nothing is refused by name
        let e = calibrate_current(q.clone(), 1.0, 30.0, 1e-6, 10, |_| Ok::<f64, String>(0.0))
            .unwrap_err();
        assert!(e.to_string().contains("conductor under the coil"), "{e}");
        let e = calibrate_current(q, 1.0, 30.0, 1e-6, 10, |_| Err::<f64, _>("boom")).unwrap_err();
        assert!(e.to_string().contains("boom"), "{e}");
    }
}
