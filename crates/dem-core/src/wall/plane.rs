//! An infinite plane wall, fixed or moving with a prescribed velocity.
//!
//! The plane is `{x : (x − p)·n̂ = 0}`; bodies live on the side `n̂` points to. A sphere
//! of radius `R` centred at `x` overlaps it by `δ = R − (x − p)·n̂` when positive.

use super::{Wall, WallProbe};
use crate::error::{DemError, Result, finite_vec};
use nalgebra::{Point3, Vector3};
use serde::{Deserialize, Serialize};

/// An infinite plane.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PlaneWall {
    point: Vector3<f64>,
    normal: Vector3<f64>,
    velocity: Vector3<f64>,
    material: usize,
    built_at: Vector3<f64>,
}

impl PlaneWall {
    /// A fixed plane through `point` with `normal` (any length > 0; bodies live on the
    /// side it points to), made of material `material`.
    pub fn new(point: Point3<f64>, normal: Vector3<f64>, material: usize) -> Result<PlaneWall> {
        finite_vec("plane.point", &point.coords)?;
        finite_vec("plane.normal", &normal)?;
        let len = normal.norm();
        if len.is_nan() || len <= 0.0 {
            return Err(DemError::InvalidParameter {
                field: "plane.normal",
                value: len,
                reason: "must have a positive length",
            });
        }
        Ok(PlaneWall {
            point: point.coords,
            normal: normal / len,
            velocity: Vector3::zeros(),
            material,
            built_at: point.coords,
        })
    }

    /// The same plane moving with constant velocity `v` (m/s).
    pub fn with_velocity(mut self, v: Vector3<f64>) -> Result<PlaneWall> {
        self.velocity = finite_vec("plane.velocity", &v)?;
        Ok(self)
    }

    /// A point of the plane (it moves with the plane), m.
    pub fn point(&self) -> Point3<f64> {
        Point3::from(self.point)
    }
    /// Unit normal, towards the bodies.
    pub fn normal(&self) -> Vector3<f64> {
        self.normal
    }
    /// Velocity, m/s.
    pub fn velocity(&self) -> Vector3<f64> {
        self.velocity
    }
    /// Sets the velocity (m/s; written by a force-driven [`crate::wall::motion`]).
    /// Moves the plane by `d` (m) at once (a scripted teleport, not a motion).
    pub(crate) fn translate(&mut self, d: &Vector3<f64>) {
        self.point += d;
    }
    pub(crate) fn set_velocity(&mut self, v: Vector3<f64>) {
        self.velocity = v;
    }
}

impl Wall for PlaneWall {
    #[inline(always)]
    fn probe(&self, centre: &Vector3<f64>) -> WallProbe {
        WallProbe {
            distance: (centre - self.point).dot(&self.normal),
            normal: -self.normal,
            velocity: self.velocity,
        }
    }
    fn advance(&mut self, dt: f64) {
        self.point += self.velocity * dt;
    }
    fn travel(&self) -> f64 {
        // Motion within the plane does not move its surface.
        (self.point - self.built_at).dot(&self.normal).abs()
    }
    fn mark_built(&mut self) {
        self.built_at = self.point;
    }
    fn material(&self) -> usize {
        self.material
    }
}
