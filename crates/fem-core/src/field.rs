//! The [`ScalarField`] seam: a scalar value at a point and a time.
//!
//! Joule heat density (W/m³) and temperature (°C) are both scalar fields. The trait is
//! object safe (`&dyn ScalarField`, `Arc<dyn ScalarField>`), implemented by closures
//! `Fn(&Point3<f64>, f64) -> f64` wrapped in [`FnField`], by [`Constant`], by [`Moving`] (a field carried along a
//! [`Trajectory`]), by [`Scaled`], by [`crate::cell_field::CellField`] (one value per cell) and by finite-element functions
//! ([`crate::locate::FeFunction`]). The batched form [`ScalarField::values`] evaluates
//! many points at once; implementations with a cheaper batched path (cached point
//! locations) override it. [`ScalarField::values_tracked`] evaluates points that move a
//! little between calls, keeping their cells in a [`MovingPoints`] (walk from the
//! previous cell, tree search as fallback: [`crate::moving_points`]).

use crate::error::{FemError, Result};
use crate::moving_points::MovingPoints;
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

    /// The values at the points `x − shift` (`x` in `xs`, `shift` in m) and time `t` into
    /// `out` (entry `i` for point `i`; entries beyond the shorter of the two untouched),
    /// for points that move a little between calls (DEM contact points sampled every
    /// cycle).
    ///
    /// Contract: the result is that of [`ScalarField::value`] at `x − shift` for every
    /// point (bitwise for a field with a locator, whose cell passes the same inside test:
    /// see [`crate::moving_points`]; a point on a shared face may take either cell).
    /// `cache` is only a speed-up: a field with a locator (a [`crate::LocatedField`])
    /// relocates the points in it by walking from their previous cells; any other field
    /// ignores it and evaluates point by point (this default). Wrappers ([`Moving`],
    /// [`Scaled`], references, `Box`, `Arc`) pass the cache on, [`Moving`] adding its
    /// frame's position to `shift`. One cache serves one field's points: a field with
    /// another locator discards the cached cells.
    fn values_tracked(
        &self,
        cache: &mut MovingPoints,
        xs: &[Point3<f64>],
        shift: &Vector3<f64>,
        t: f64,
        out: &mut [f64],
    ) {
        let _ = cache;
        for (o, x) in out.iter_mut().zip(xs) {
            *o = self.value(&Point3::from(x.coords - shift), t);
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
    fn values_tracked(
        &self,
        cache: &mut MovingPoints,
        xs: &[Point3<f64>],
        shift: &Vector3<f64>,
        t: f64,
        out: &mut [f64],
    ) {
        (**self).values_tracked(cache, xs, shift, t, out)
    }
}

impl<S: ScalarField + ?Sized> ScalarField for Box<S> {
    fn value(&self, x: &Point3<f64>, t: f64) -> f64 {
        (**self).value(x, t)
    }
    fn values(&self, xs: &[Point3<f64>], t: f64, out: &mut [f64]) {
        (**self).values(xs, t, out)
    }
    fn values_tracked(
        &self,
        cache: &mut MovingPoints,
        xs: &[Point3<f64>],
        shift: &Vector3<f64>,
        t: f64,
        out: &mut [f64],
    ) {
        (**self).values_tracked(cache, xs, shift, t, out)
    }
}

impl<S: ScalarField + ?Sized> ScalarField for Arc<S> {
    fn value(&self, x: &Point3<f64>, t: f64) -> f64 {
        (**self).value(x, t)
    }
    fn values(&self, xs: &[Point3<f64>], t: f64, out: &mut [f64]) {
        (**self).values(xs, t, out)
    }
    fn values_tracked(
        &self,
        cache: &mut MovingPoints,
        xs: &[Point3<f64>],
        shift: &Vector3<f64>,
        t: f64,
        out: &mut [f64],
    ) {
        (**self).values_tracked(cache, xs, shift, t, out)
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

/// The position of a moving frame's origin as a function of time: the coil's path.
///
/// Implemented by [`ConstantVelocity`] (the classic moving source), [`StartStop`] (at rest
/// at `start` until `t_start`, moving at a constant velocity until `t_stop`, at rest
/// after) and closures `Fn(f64) -> Point3<f64>` wrapped in [`FnPath`].
pub trait Trajectory: Send + Sync {
    /// Position of the frame's origin at time `t` (s), m.
    fn position(&self, t: f64) -> Point3<f64>;
}

/// Motion at constant velocity from `origin` at `t = 0`: `x(t) = origin + v t`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConstantVelocity {
    /// Position at `t = 0`, m.
    pub origin: Point3<f64>,
    /// Velocity, m/s.
    pub velocity: Vector3<f64>,
}

impl Trajectory for ConstantVelocity {
    fn position(&self, t: f64) -> Point3<f64> {
        self.origin + self.velocity * t
    }
}

/// A path with a start, a speed and a stop: at rest at `start` for `t ≤ t_start`, then
/// moving at `velocity` until `t_stop`, at rest at `start + velocity·(t_stop − t_start)`
/// afterwards. A roller pass that starts, travels and parks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StartStop {
    /// Position before the motion starts, m.
    pub start: Point3<f64>,
    /// Velocity while moving, m/s.
    pub velocity: Vector3<f64>,
    /// Time the motion starts, s.
    pub t_start: f64,
    /// Time the motion stops, s (≥ `t_start`).
    pub t_stop: f64,
}

impl StartStop {
    /// Validated: finite entries, `t_stop ≥ t_start`.
    pub fn new(
        start: Point3<f64>,
        velocity: Vector3<f64>,
        t_start: f64,
        t_stop: f64,
    ) -> Result<StartStop> {
        if !(start.iter().all(|v| v.is_finite()) && velocity.iter().all(|v| v.is_finite())) {
            return Err(FemError::InvalidParameter {
                field: "path.start / path.velocity",
                value: f64::NAN,
                reason: "must be finite",
            });
        }
        if !t_start.is_finite() {
            return Err(FemError::InvalidParameter {
                field: "path.t_start",
                value: t_start,
                reason: "must be finite",
            });
        }
        if !(t_stop.is_finite() && t_stop >= t_start) {
            return Err(FemError::InvalidParameter {
                field: "path.t_stop",
                value: t_stop,
                reason: "must be finite and >= t_start",
            });
        }
        Ok(StartStop {
            start,
            velocity,
            t_start,
            t_stop,
        })
    }
}

impl Trajectory for StartStop {
    fn position(&self, t: f64) -> Point3<f64> {
        let tau = t.clamp(self.t_start, self.t_stop) - self.t_start;
        self.start + self.velocity * tau
    }
}

/// A closure `Fn(f64) -> Point3<f64>` (time in s to position in m) as a [`Trajectory`].
#[derive(Clone, Copy)]
pub struct FnPath<F>(pub F);

impl<F> std::fmt::Debug for FnPath<F> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("FnPath(..)")
    }
}

impl<F: Fn(f64) -> Point3<f64> + Send + Sync> Trajectory for FnPath<F> {
    fn position(&self, t: f64) -> Point3<f64> {
        (self.0)(t)
    }
}

/// A field defined in a frame whose origin moves along `path`:
/// `f(x, t) = inner(x − path(t), t)`. The heat source of a coil moving with the roller is
/// `Moving::new(joule_heat_in_coil_frame, v, x_start)` (constant velocity) or
/// `Moving::along(joule_heat_in_coil_frame, StartStop::new(..)?)` (a general path).
/// The field is carried rigidly (translation only): valid when the motion induces no
/// currents of its own (magnetic Reynolds number ≪ 1).
#[derive(Debug, Clone)]
pub struct Moving<F, P = ConstantVelocity> {
    /// The field in the moving frame.
    pub inner: F,
    /// The path of the frame's origin.
    pub path: P,
}

impl<F: ScalarField> Moving<F, ConstantVelocity> {
    /// `inner` carried at constant `velocity` (m/s) from `origin` (m) at `t = 0`.
    pub fn new(inner: F, velocity: Vector3<f64>, origin: Point3<f64>) -> Moving<F> {
        Moving {
            inner,
            path: ConstantVelocity { origin, velocity },
        }
    }
}

impl<F: ScalarField, P: Trajectory> Moving<F, P> {
    /// `inner` carried along `path`.
    pub fn along(inner: F, path: P) -> Moving<F, P> {
        Moving { inner, path }
    }
    /// The point of the moving frame that is at `x` at time `t`.
    pub fn frame_point(&self, x: &Point3<f64>, t: f64) -> Point3<f64> {
        Point3::from(x - self.path.position(t))
    }
}

impl<F: ScalarField, P: Trajectory> ScalarField for Moving<F, P> {
    fn value(&self, x: &Point3<f64>, t: f64) -> f64 {
        self.inner.value(&self.frame_point(x, t), t)
    }
    fn values(&self, xs: &[Point3<f64>], t: f64, out: &mut [f64]) {
        // one shift for the whole batch, then the inner field's batched path
        let o = self.path.position(t).coords;
        let shifted: Vec<Point3<f64>> = xs.iter().map(|x| Point3::from(x.coords - o)).collect();
        self.inner.values(&shifted, t, out);
    }
    fn values_tracked(
        &self,
        cache: &mut MovingPoints,
        xs: &[Point3<f64>],
        shift: &Vector3<f64>,
        t: f64,
        out: &mut [f64],
    ) {
        // f(x, t) = inner(x − path(t), t): the frame's position adds to the shift
        let s = shift + self.path.position(t).coords;
        self.inner.values_tracked(cache, xs, &s, t, out);
    }
}

/// A field scaled by a constant factor: `f(x, t) = factor · inner(x, t)`. Joule heat
/// scales with the square of the coil current, so a unit-current solution times `I²`
/// is the heat at current `I`.
#[derive(Debug, Clone)]
pub struct Scaled<F> {
    /// The field scaled.
    pub inner: F,
    /// The factor (unit of the result over unit of `inner`).
    pub factor: f64,
}

impl<F: ScalarField> ScalarField for Scaled<F> {
    fn value(&self, x: &Point3<f64>, t: f64) -> f64 {
        self.factor * self.inner.value(x, t)
    }
    fn values(&self, xs: &[Point3<f64>], t: f64, out: &mut [f64]) {
        self.inner.values(xs, t, out);
        for o in out.iter_mut().take(xs.len()) {
            *o *= self.factor;
        }
    }
    fn values_tracked(
        &self,
        cache: &mut MovingPoints,
        xs: &[Point3<f64>],
        shift: &Vector3<f64>,
        t: f64,
        out: &mut [f64],
    ) {
        self.inner.values_tracked(cache, xs, shift, t, out);
        for o in out.iter_mut().take(xs.len()) {
            *o *= self.factor;
        }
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

    #[test]
    fn start_stop_path_rests_moves_and_parks() {
        let p = StartStop::new(
            Point3::new(1.0, 0.0, 0.0),
            Vector3::new(0.5, 0.0, 0.0),
            2.0,
            6.0,
        )
        .unwrap();
        assert_eq!(p.position(0.0), Point3::new(1.0, 0.0, 0.0));
        assert_eq!(p.position(4.0), Point3::new(2.0, 0.0, 0.0));
        // parked after t_stop at 1 + 0.5·4 = 3
        assert_eq!(p.position(100.0), Point3::new(3.0, 0.0, 0.0));
        let bump = FnField(|x: &Point3<f64>, _t: f64| (-x.coords.norm_squared()).exp());
        let m = Moving::along(bump, p);
        assert_eq!(m.value(&Point3::new(3.0, 0.0, 0.0), 10.0), 1.0);
        let mut out = [0.0; 1];
        m.values(&[Point3::new(2.0, 1.0, 0.0)], 4.0, &mut out);
        assert_eq!(out[0], (-1.0f64).exp());
        let curve = Moving::along(
            Constant(2.0),
            FnPath(|t: f64| Point3::new(t.cos(), t.sin(), 0.0)),
        );
        assert_eq!(curve.value(&Point3::origin(), 1.0), 2.0);
        let s = Scaled {
            inner: Constant(3.0),
            factor: 4.0,
        };
        assert_eq!(s.value(&Point3::origin(), 0.0), 12.0);
        assert!(StartStop::new(Point3::origin(), Vector3::zeros(), 1.0, 0.5).is_err());
        assert!(StartStop::new(Point3::origin(), Vector3::zeros(), f64::NAN, 0.5).is_err());
    }
}
