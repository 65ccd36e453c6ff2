//! The [`ScalarField`] seam: a scalar value at a point and a time.
//!
//! Joule heat density (W/m³) and temperature (°C) are both scalar fields. The trait is
//! object safe (`&dyn ScalarField`, `Arc<dyn ScalarField>`), implemented by closures
//! `Fn(&Point3<f64>, f64) -> f64` wrapped in [`FnField`], by [`Constant`], by [`Moving`] (a field carried at a
//! constant velocity) and by finite-element functions
//! ([`crate::locate::FeFunction`]). The batched form [`ScalarField::values`] evaluates
//! many points at once; implementations with a cheaper batched path (cached point
//! locations) override it.

use nalgebra::{Point3, Vector3};
use std::sync::Arc;

/// A scalar field `f(x, t)`: `x` in m, `t` in s; the unit of the value is the
/// implementor's (documented there).
pub trait ScalarField: Send + Sync {
    /// The value at point `x` and time `t`.
    fn value(&self, x: &Point3<f64>, t: f64) -> f64;

    /// The values at `xs` and time `t` into `out` (same length; extra entries untouched).
    fn values(&self, xs: &[Point3<f64>], t: f64, out: &mut [f64]) {
        for (o, x) in out.iter_mut().zip(xs) {
            *o = self.value(x, t);
        }
    }
}

/// A closure `Fn(&Point3<f64>, f64) -> f64` as a [`ScalarField`].
#[derive(Clone, Copy)]
pub struct FnField<F>(pub F);

impl<F> std::fmt::Debug for FnField<F> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("FnField(..)")
    }
}

impl<F> ScalarField for FnField<F>
where
    F: Fn(&Point3<f64>, f64) -> f64 + Send + Sync,
{
    fn value(&self, x: &Point3<f64>, t: f64) -> f64 {
        (self.0)(x, t)
    }
}

impl<S: ScalarField + ?Sized> ScalarField for &S {
    fn value(&self, x: &Point3<f64>, t: f64) -> f64 {
        (**self).value(x, t)
    }
    fn values(&self, xs: &[Point3<f64>], t: f64, out: &mut [f64]) {
        (**self).values(xs, t, out)
    }
}

impl<S: ScalarField + ?Sized> ScalarField for Box<S> {
    fn value(&self, x: &Point3<f64>, t: f64) -> f64 {
        (**self).value(x, t)
    }
    fn values(&self, xs: &[Point3<f64>], t: f64, out: &mut [f64]) {
        (**self).values(xs, t, out)
    }
}

impl<S: ScalarField + ?Sized> ScalarField for Arc<S> {
    fn value(&self, x: &Point3<f64>, t: f64) -> f64 {
        (**self).value(x, t)
    }
    fn values(&self, xs: &[Point3<f64>], t: f64, out: &mut [f64]) {
        (**self).values(xs, t, out)
    }
}

/// A field with the same value everywhere and always.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Constant(pub f64);

impl ScalarField for Constant {
    fn value(&self, _x: &Point3<f64>, _t: f64) -> f64 {
        self.0
    }
}

/// A field defined in a frame that moves at constant velocity `v` (m/s), starting at
/// `origin` (m) at `t = 0`: `f(x, t) = inner(x − origin − v·t, t)`. The heat source of a
/// coil moving with the roller is `Moving::new(joule_heat_in_coil_frame, v, x_start)`.
#[derive(Debug, Clone)]
pub struct Moving<F> {
    /// The field in the moving frame.
    pub inner: F,
    /// Velocity of the frame, m/s.
    pub velocity: Vector3<f64>,
    /// Position of the frame's origin at `t = 0`, m.
    pub origin: Point3<f64>,
}

impl<F: ScalarField> Moving<F> {
    /// `inner` carried at `velocity` from `origin`.
    pub fn new(inner: F, velocity: Vector3<f64>, origin: Point3<f64>) -> Moving<F> {
        Moving {
            inner,
            velocity,
            origin,
        }
    }
    /// The point of the moving frame that is at `x` at time `t`.
    pub fn frame_point(&self, x: &Point3<f64>, t: f64) -> Point3<f64> {
        Point3::from(x - self.origin - self.velocity * t)
    }
}

impl<F: ScalarField> ScalarField for Moving<F> {
    fn value(&self, x: &Point3<f64>, t: f64) -> f64 {
        self.inner.value(&self.frame_point(x, t), t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn moving_field_is_shifted_by_velocity_times_time() {
        let bump = FnField(|x: &Point3<f64>, _t: f64| (-x.coords.norm_squared()).exp());
        let m = Moving::new(
            bump,
            Vector3::new(2.0, 0.0, 0.0),
            Point3::new(1.0, 0.0, 0.0),
        );
        // at t = 3 the bump centre is at x = 1 + 2·3 = 7
        assert_eq!(m.value(&Point3::new(7.0, 0.0, 0.0), 3.0), 1.0);
        let d: &dyn ScalarField = &m;
        let mut out = [0.0; 2];
        d.values(
            &[Point3::new(7.0, 0.0, 0.0), Point3::new(8.0, 0.0, 0.0)],
            3.0,
            &mut out,
        );
        assert_eq!(out, [1.0, (-1.0f64).exp()]);
        assert_eq!(Constant(4.5).value(&Point3::origin(), 1.0), 4.5);
    }
}
