//! An analytic finite cylinder wall: a roller drum seen from outside.
//!
//! The drum is the solid `D = {x : |s| ≤ w/2, ρ ≤ R}` with axial coordinate
//! `s = (x − p)·â` and radial distance `ρ = |x − p − s â|`, for the axis point `p`
//! (the middle of the drum), unit axis `â`, radius `R` and width `w`. Its surface is
//! the mantle plus two **flat end caps**; the circular rims where they meet are sharp
//! edges. Bodies live outside (a roller rolls on the specimen from above).
//!
//! # Closest point
//!
//! For a point `x` outside `D` the closest point of `D` is found by clamping the
//! cylindrical coordinates (`D` is the product of a disc and a segment, both convex):
//! `s* = clamp(s, −w/2, w/2)`, `ρ* = min(ρ, R)`, `y = p + s* â + ρ* ê_ρ`. This covers
//! the three regions: mantle (`|s| ≤ w/2`, `ρ > R`: `y` on the mantle, normal `ê_ρ`),
//! end cap (`|s| > w/2`, `ρ ≤ R`: normal `±â`) and rim (both clamped: the nearest point
//! is on the rim circle, normal along `x − y`). The signed distance is `d = |x − y|`.
//! For `x` inside, `d = −min(R − ρ, w/2 − |s|)` and the nearest face gives the normal.
//!
//! A sphere of radius `r` centred at `x` overlaps by `δ = r − d` when positive; the
//! outward normal (from the drum to the sphere) is `n̂ = (x − y)/|x − y|` outside. The
//! contact point is taken on the drum surface, `y`, and the drum's surface velocity
//! there is that of a rigid body, `v + ω × (y − p)` with `ω = Ω â` (kinematic).

use super::{Wall, WallProbe};
use crate::error::{DemError, Result, finite_vec, positive};
use nalgebra::{Point3, Vector3};
use serde::{Deserialize, Serialize};

/// A finite solid cylinder with flat end caps, kinematic (prescribed velocity and spin).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CylinderWall {
    centre: Vector3<f64>,
    axis: Vector3<f64>,
    radius: f64,
    width: f64,
    velocity: Vector3<f64>,
    spin: f64,
    material: usize,
    built_at: Vector3<f64>,
}

/// A sphere's contact with a [`CylinderWall`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CylinderContact {
    /// Overlap `δ = r − d`, m (positive in contact).
    pub overlap: f64,
    /// Unit normal of the drum surface, from the drum towards the sphere.
    pub normal: Vector3<f64>,
    /// Contact point on the drum surface, m.
    pub point: Point3<f64>,
    /// Velocity of the drum surface at the contact point, m/s.
    pub velocity: Vector3<f64>,
}

impl CylinderWall {
    /// A fixed drum with its axis through `centre` (the middle of its width, m) along
    /// `axis` (any length > 0), radius `radius` (m) and width `width` (m), made of
    /// material `material`.
    pub fn new(
        centre: Point3<f64>,
        axis: Vector3<f64>,
        radius: f64,
        width: f64,
        material: usize,
    ) -> Result<CylinderWall> {
        finite_vec("cylinder.centre", &centre.coords)?;
        finite_vec("cylinder.axis", &axis)?;
        let len = axis.norm();
        if len.is_nan() || len <= 0.0 {
            return Err(DemError::InvalidParameter {
                field: "cylinder.axis",
                value: len,
                reason: "must have a positive length",
            });
        }
        Ok(CylinderWall {
            centre: centre.coords,
            axis: axis / len,
            radius: positive("cylinder.radius", radius)?,
            width: positive("cylinder.width", width)?,
            velocity: Vector3::zeros(),
            spin: 0.0,
            material,
            built_at: centre.coords,
        })
    }

    /// The same drum translating with velocity `v` (m/s).
    pub fn with_velocity(mut self, v: Vector3<f64>) -> Result<CylinderWall> {
        self.velocity = finite_vec("cylinder.velocity", &v)?;
        Ok(self)
    }

    /// The same drum spinning at `spin` rad/s about its axis (right-hand rule on the
    /// unit axis).
    pub fn with_spin(mut self, spin: f64) -> Result<CylinderWall> {
        if !spin.is_finite() {
            return Err(DemError::InvalidParameter {
                field: "cylinder.spin",
                value: spin,
                reason: "must be finite",
            });
        }
        self.spin = spin;
        Ok(self)
    }

    /// Middle of the axis, m.
    pub fn centre(&self) -> Point3<f64> {
        Point3::from(self.centre)
    }
    /// Unit axis.
    pub fn axis(&self) -> Vector3<f64> {
        self.axis
    }
    /// Radius, m.
    pub fn radius(&self) -> f64 {
        self.radius
    }
    /// Width along the axis, m.
    pub fn width(&self) -> f64 {
        self.width
    }
    /// Translation velocity, m/s.
    pub fn velocity(&self) -> Vector3<f64> {
        self.velocity
    }
    /// Spin about the axis, rad/s.
    pub fn spin(&self) -> f64 {
        self.spin
    }
    /// Sets the translation velocity (m/s; written by a force-driven
    /// [`crate::wall::motion`]).
    pub(crate) fn set_spin(&mut self, spin: f64) {
        self.spin = spin;
    }
    /// Moves the drum by `d` (m) at once (a scripted teleport, not a motion).
    pub(crate) fn translate(&mut self, d: &Vector3<f64>) {
        self.centre += d;
    }
    pub(crate) fn set_velocity(&mut self, v: Vector3<f64>) {
        self.velocity = v;
    }

    /// Closest surface point to `x` (m), the signed distance (m, negative inside) and
    /// the outward unit normal there.
    pub fn closest(&self, x: &Point3<f64>) -> (Point3<f64>, f64, Vector3<f64>) {
        let rel = x.coords - self.centre;
        let s = rel.dot(&self.axis);
        let radial = rel - s * self.axis;
        let rho = radial.norm();
        let half = 0.5 * self.width;
        let e_rho = if rho > 0.0 {
            radial / rho
        } else {
            any_perpendicular(&self.axis)
        };
        let inside = s.abs() <= half && rho <= self.radius;
        if inside {
            let to_mantle = self.radius - rho;
            let to_cap = half - s.abs();
            if to_mantle <= to_cap {
                let y = self.centre + s * self.axis + self.radius * e_rho;
                (Point3::from(y), -to_mantle, e_rho)
            } else {
                let sign = if s >= 0.0 { 1.0 } else { -1.0 };
                let y = self.centre + sign * half * self.axis + radial;
                (Point3::from(y), -to_cap, sign * self.axis)
            }
        } else {
            let sc = s.clamp(-half, half);
            let rc = rho.min(self.radius);
            let y = self.centre + sc * self.axis + rc * e_rho;
            let d = x.coords - y;
            let dist = d.norm();
            (Point3::from(y), dist, d / dist)
        }
    }

    /// Velocity of the drum's material point at `y` (m), m/s: `v + Ω â × (y − p)`.
    pub fn surface_velocity(&self, y: &Point3<f64>) -> Vector3<f64> {
        self.velocity + (self.spin * self.axis).cross(&(y.coords - self.centre))
    }

    /// The contact of a sphere of radius `radius` (m) centred at `centre` (m), or `None`
    /// when it does not touch (`δ ≤ 0`).
    pub fn contact(&self, centre: &Point3<f64>, radius: f64) -> Option<CylinderContact> {
        let (y, d, n) = self.closest(centre);
        let overlap = radius - d;
        (overlap > 0.0).then(|| CylinderContact {
            overlap,
            normal: n,
            point: y,
            velocity: self.surface_velocity(&y),
        })
    }
}

/// A unit vector perpendicular to the unit vector `a` (deterministic).
fn any_perpendicular(a: &Vector3<f64>) -> Vector3<f64> {
    let seed_axis = if a.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    a.cross(&seed_axis).normalize()
}

impl Wall for CylinderWall {
    fn probe(&self, centre: &Vector3<f64>) -> WallProbe {
        let (y, d, n) = self.closest(&Point3::from(*centre));
        WallProbe {
            distance: d,
            normal: -n,
            velocity: self.surface_velocity(&y),
        }
    }
    fn advance(&mut self, dt: f64) {
        // Spin about its own axis leaves the solid where it is; translation moves it.
        self.centre += self.velocity * dt;
    }
    fn travel(&self) -> f64 {
        (self.centre - self.built_at).norm()
    }
    fn mark_built(&mut self) {
        self.built_at = self.centre;
    }
    fn material(&self) -> usize {
        self.material
    }
}
