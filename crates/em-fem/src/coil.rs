//! Stranded coils: uniform current density over each cross-section, no eddy currents
//! inside (the strands are thin and insulated), driven by a current or a voltage.
//!
//! A coil is a set of *sections*, each a mesh region carrying the coil's `turns` in the
//! direction `+1` or `−1` (out of or into the plane in 2D planar; `+φ` or `−φ` in
//! axisymmetric). A section of cross-section `S` (m², the area of its region) carries the
//! current density `J = ±N I / S` (A/m²). The paper's single-turn coil, long across the
//! lane, is in 2D planar a pair of sections: the go conductor `+1` and the return `−1`.
//!
//! In 3D ([`crate::Formulation::ThreeD`]) a section is a region of tetrahedra and the
//! coil also needs the *direction* of its current, from its winding path
//! ([`CoilPath`], [`Coil::with_path`]): `J = ±(N I / S) t(x)` with `|t| = 1` and `S` the
//! winding cross-section of the path (not of the mesh region). Both paths give a
//! uniform, exactly divergence-free `t` with zero normal component on the winding's
//! walls: the azimuthal `φ̂` of a circular winding, and for a rectangular frame the
//! bar directions joined at *mitred* corners (the corner square is split along the
//! diagonal from the inner to the outer corner; the normal component of `t` is the same
//! on both sides of it, `1/√2`). Where the mesh only approximates the winding (chords of
//! a circle, cells cut by a mitre), the discrete source is made divergence-free by the
//! projection described in [`crate::three_d`].

use crate::error::{EmError, Result};
use fem_core::c64;
use nalgebra::{Point3, Vector3};

/// The winding path of a 3D coil: where its current flows and across which section.
/// Every winding has a vertical axis through `center`; seen from +z the current runs
/// counter-clockwise for direction `+1`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum CoilPath {
    /// A circular winding of rectangular cross-section: `r1 < ρ < r2`, `z1 < z < z2`
    /// (ρ the distance from the axis), `t = φ̂`, `S = (r2 − r1)(z2 − z1)`.
    Circular {
        /// A point of the axis, m (its z is ignored).
        center: Point3<f64>,
        /// Inner radius, m (> 0).
        r1: f64,
        /// Outer radius, m (> r1).
        r2: f64,
        /// Bottom of the winding, m.
        z1: f64,
        /// Top of the winding, m (> z1).
        z2: f64,
    },
    /// A rectangular frame with mitred corners: the inner opening is
    /// `|x − cx| < half_x`, `|y − cy| < half_y`, the bars are `width` wide, between
    /// `z1` and `z2`; `S = width·(z2 − z1)`.
    Rectangular {
        /// Centre of the opening, m (its z is ignored).
        center: Point3<f64>,
        /// Half the opening along x, m (> 0).
        half_x: f64,
        /// Half the opening along y, m (> 0).
        half_y: f64,
        /// Width of the bars, m (> 0).
        width: f64,
        /// Bottom of the winding, m.
        z1: f64,
        /// Top of the winding, m (> z1).
        z2: f64,
    },
    /// A racetrack: a rectangular frame whose corners are quarter annuli (the TEAM 7
    /// coil; Fujiwara & Nakata 1990). The inner opening is `|x − cx| < half_x`,
    /// `|y − cy| < half_y` with its corners rounded to `radius`; the bars are `width`
    /// wide, so the outer corners have the radius `radius + width`, and they lie between
    /// `z1` and `z2`; `S = width·(z2 − z1)`. In the straight bars `t` is the bar's
    /// direction; in a corner it is the azimuthal `φ̂` about the corner's centre
    /// `(cx ± (half_x − radius), cy ± (half_y − radius))`: uniform, divergence-free, and
    /// tangential to every wall, including across the joins.
    Racetrack {
        /// Centre of the opening, m (its z is ignored).
        center: Point3<f64>,
        /// Half the opening along x, m (≥ radius).
        half_x: f64,
        /// Half the opening along y, m (≥ radius).
        half_y: f64,
        /// Radius of the opening's corners, m (> 0).
        radius: f64,
        /// Width of the bars, m (> 0).
        width: f64,
        /// Bottom of the winding, m.
        z1: f64,
        /// Top of the winding, m (> z1).
        z2: f64,
    },
}

/// A winding's plan (see [`CoilPath::plan`]).
enum Plan {
    /// `r1 ≤ ρ ≤ r2` about `center`.
    Annulus {
        center: Point3<f64>,
        r1: f64,
        r2: f64,
    },
    /// A frame of bars `width` wide round the opening of half sides `half`, whose
    /// inner and outer corners are rounded to `radii` (0: sharp).
    Frame {
        center: Point3<f64>,
        half: [f64; 2],
        radii: [f64; 2],
        width: f64,
    },
}

impl CoilPath {
    fn check(&self) -> std::result::Result<(), String> {
        let (plan, z1, z2) = self.plan();
        let z_ok = z1.is_finite() && z2.is_finite() && z2 > z1;
        let finite = |c: &Point3<f64>| c.coords.iter().all(|v| v.is_finite());
        let (ok, what) = match plan {
            Plan::Annulus { center, r1, r2 } => (
                finite(&center) && r1.is_finite() && r1 > 0.0 && r2.is_finite() && r2 > r1,
                format!(
                    "circular path r1 = {r1}, r2 = {r2}, z1 = {z1}, z2 = {z2}: needs 0 < r1 < r2, z1 < z2, finite"
                ),
            ),
            Plan::Frame {
                center,
                half: [half_x, half_y],
                radii: [radius, _],
                width,
            } => {
                let sizes = finite(&center)
                    && half_x.is_finite()
                    && half_x > 0.0
                    && half_y.is_finite()
                    && half_y > 0.0
                    && width.is_finite()
                    && width > 0.0;
                if matches!(self, CoilPath::Racetrack { .. }) {
                    (
                        sizes
                            && radius.is_finite()
                            && radius > 0.0
                            && half_x >= radius
                            && half_y >= radius,
                        format!(
                            "racetrack path half_x = {half_x}, half_y = {half_y}, radius = {radius}, width = {width}, z1 = {z1}, z2 = {z2}: needs 0 < radius <= half_x, half_y, width > 0, z1 < z2, finite"
                        ),
                    )
                } else {
                    (
                        sizes,
                        format!(
                            "rectangular path half_x = {half_x}, half_y = {half_y}, width = {width}, z1 = {z1}, z2 = {z2}: needs positive sizes, z1 < z2, finite"
                        ),
                    )
                }
            }
        };
        if ok && z_ok { Ok(()) } else { Err(what) }
    }
    /// The winding cross-section `S`, m².
    pub fn cross_section(&self) -> f64 {
        match *self {
            CoilPath::Circular { r1, r2, z1, z2, .. } => (r2 - r1) * (z2 - z1),
            CoilPath::Rectangular { width, z1, z2, .. }
            | CoilPath::Racetrack { width, z1, z2, .. } => width * (z2 - z1),
        }
    }
    /// The winding's volume, m³ (its plan area times `z2 − z1`; a rounded rectangle of
    /// half sides `a`, `b` and corner radius `r` has the area `4ab − (4 − π)r²`).
    pub fn volume(&self) -> f64 {
        use std::f64::consts::PI;
        let (plan, z1, z2) = self.plan();
        let area = match plan {
            Plan::Annulus { r1, r2, .. } => PI * (r2 * r2 - r1 * r1),
            Plan::Frame {
                half: [a, b],
                radii: [r_in, r_out],
                width: w,
                ..
            } => {
                let rounded = |a: f64, b: f64, r: f64| 4.0 * a * b - (4.0 - PI) * r * r;
                rounded(a + w, b + w, r_out) - rounded(a, b, r_in)
            }
        };
        area * (z2 - z1)
    }
    /// The plan of the winding and its z range: the one place that unpacks the
    /// variants for the geometric queries below.
    fn plan(&self) -> (Plan, f64, f64) {
        match *self {
            CoilPath::Circular {
                center,
                r1,
                r2,
                z1,
                z2,
            } => (Plan::Annulus { center, r1, r2 }, z1, z2),
            CoilPath::Rectangular {
                center,
                half_x,
                half_y,
                width,
                z1,
                z2,
            } => (
                Plan::Frame {
                    center,
                    half: [half_x, half_y],
                    radii: [0.0, 0.0],
                    width,
                },
                z1,
                z2,
            ),
            CoilPath::Racetrack {
                center,
                half_x,
                half_y,
                radius,
                width,
                z1,
                z2,
            } => (
                Plan::Frame {
                    center,
                    half: [half_x, half_y],
                    radii: [radius, radius + width],
                    width,
                },
                z1,
                z2,
            ),
        }
    }
    /// The axis-aligned box `(lo, hi)` that holds the winding, m.
    pub fn bounding_box(&self) -> (Point3<f64>, Point3<f64>) {
        let (plan, z1, z2) = self.plan();
        let (c, ax, ay) = match plan {
            Plan::Annulus { center, r2, .. } => (center, r2, r2),
            Plan::Frame {
                center,
                half,
                width,
                ..
            } => (center, half[0] + width, half[1] + width),
        };
        (
            Point3::new(c.x - ax, c.y - ay, z1),
            Point3::new(c.x + ax, c.y + ay, z2),
        )
    }
    /// A signed distance to the winding's walls, m: negative inside (exactly minus the
    /// distance to the nearest wall), positive outside and there never more than the
    /// true distance (exact except near the concave edges of the opening), so that a
    /// ball of radius `ρ` about `x` lies wholly outside when the value exceeds `ρ` and
    /// wholly inside when it is below `−ρ`. Built from the exact distances of the
    /// plan's shapes (annulus, box, rounded box: `|max(q, 0)| + min(max(q_x, q_y), 0)
    /// − r` with `q = (|u| − a + r, |v| − b + r)`), their intersection as the maximum,
    /// and the extrusion between `z1` and `z2`.
    pub fn signed_distance(&self, x: &Point3<f64>) -> f64 {
        // a box of half sides a, b with corners rounded to r (r = 0: sharp)
        let rounded = |u: f64, v: f64, a: f64, b: f64, r: f64| {
            let (qx, qy) = (u.abs() - a + r, v.abs() - b + r);
            qx.max(0.0).hypot(qy.max(0.0)) + qx.max(qy).min(0.0) - r
        };
        let (plan, z1, z2) = self.plan();
        let plan = match plan {
            Plan::Annulus { center, r1, r2 } => {
                let rho = (x.x - center.x).hypot(x.y - center.y);
                (r1 - rho).max(rho - r2)
            }
            Plan::Frame {
                center,
                half: [a, b],
                radii: [r_in, r_out],
                width,
            } => {
                let (u, v) = (x.x - center.x, x.y - center.y);
                let outer = rounded(u, v, a + width, b + width, r_out);
                outer.max(-rounded(u, v, a, b, r_in))
            }
        };
        let dz = (z1 - x.z).max(x.z - z2);
        if plan <= 0.0 && dz <= 0.0 {
            plan.max(dz)
        } else {
            plan.max(0.0).hypot(dz.max(0.0))
        }
    }
    /// Whether `x` lies inside the winding (walls included), where the coil's current
    /// flows.
    pub fn contains(&self, x: &Point3<f64>) -> bool {
        self.signed_distance(x) <= 0.0
    }
    /// The unit current direction `t(x)` at `x` (for direction +1).
    pub fn direction(&self, x: &Point3<f64>) -> Vector3<f64> {
        match *self {
            CoilPath::Circular { center, .. } => {
                let (u, v) = (x.x - center.x, x.y - center.y);
                let rho = u.hypot(v);
                if rho > 0.0 {
                    Vector3::new(-v / rho, u / rho, 0.0)
                } else {
                    Vector3::zeros()
                }
            }
            CoilPath::Rectangular {
                center,
                half_x,
                half_y,
                ..
            } => {
                let (u, v) = (x.x - center.x, x.y - center.y);
                // how far beyond the opening along each axis; in a corner square the
                // mitre du = dv divides the horizontal bar's part from the vertical one's
                let (du, dv) = (u.abs() - half_x, v.abs() - half_y);
                let horizontal = dv > 0.0 && (du <= 0.0 || dv > du);
                if horizontal {
                    Vector3::new(if v < 0.0 { 1.0 } else { -1.0 }, 0.0, 0.0)
                } else {
                    Vector3::new(0.0, if u > 0.0 { 1.0 } else { -1.0 }, 0.0)
                }
            }
            CoilPath::Racetrack {
                center,
                half_x,
                half_y,
                radius,
                ..
            } => {
                let (u, v) = (x.x - center.x, x.y - center.y);
                let (a, b) = (half_x - radius, half_y - radius);
                if u.abs() <= a {
                    Vector3::new(if v < 0.0 { 1.0 } else { -1.0 }, 0.0, 0.0)
                } else if v.abs() <= b {
                    Vector3::new(0.0, if u > 0.0 { 1.0 } else { -1.0 }, 0.0)
                } else {
                    // φ̂ about the corner's centre
                    let (du, dv) = (u - a.copysign(u), v - b.copysign(v));
                    let rho = du.hypot(dv);
                    Vector3::new(-dv / rho, du / rho, 0.0)
                }
            }
        }
    }
}

/// How a coil is driven (phasors: peak amplitude and phase, `e^{jωt}` convention).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Drive {
    /// The terminal current, A (peak).
    Current(c64),
    /// The terminal voltage, V (peak); V/m per unit length in 2D planar. The current
    /// follows from the computed impedance matrix (the problem is linear).
    Voltage(c64),
}

/// A stranded coil. Build with [`Coil::new`] and the `with_*` methods.
#[derive(Debug, Clone, PartialEq)]
pub struct Coil {
    pub(crate) name: String,
    pub(crate) sections: Vec<(u32, f64)>,
    pub(crate) turns: f64,
    pub(crate) drive: Drive,
    pub(crate) resistance: f64,
    pub(crate) path: Option<CoilPath>,
}

impl Coil {
    /// A coil named `name` (for errors and outputs) of `turns` turns, driven by `drive`,
    /// with sections `(region, direction)`, direction `+1.0` or `−1.0`.
    pub fn new(name: &str, sections: &[(u32, f64)], turns: f64, drive: Drive) -> Result<Coil> {
        let bad = |reason: String| EmError::InvalidCoil {
            coil: name.to_owned(),
            reason,
        };
        if sections.is_empty() {
            return Err(bad(
                "has no sections (a 3D winding that is not meshed: Coil::unmeshed)".into(),
            ));
        }
        for (i, &(r, d)) in sections.iter().enumerate() {
            if d != 1.0 && d != -1.0 {
                return Err(bad(format!(
                    "section {i} (region {r}): direction {d} is not +1 or -1"
                )));
            }
            if sections[..i].iter().any(|s| s.0 == r) {
                return Err(bad(format!("region {r} is listed twice")));
            }
        }
        check_turns_and_drive(name, turns, drive)?;
        Ok(Coil {
            name: name.to_owned(),
            sections: sections.to_vec(),
            turns,
            drive,
            resistance: 0.0,
            path: None,
        })
    }
    /// A 3D coil whose winding is *not* a region of the mesh: its current density
    /// `J = (N I/S) t(x)` inside the winding of `path` ([`CoilPath::contains`]) and zero
    /// outside is integrated against the edge basis on every cell the winding crosses,
    /// by the adaptive subdivided rule of [`crate::three_d::WINDING_MAX_LEVEL`]. The
    /// Galerkin solution sees the current only through that load, so the coil needs no
    /// conforming mesh (it can be moved or reshaped on the same mesh) at the cost of
    /// the rule's error where the winding's walls cut cells, measured in the TEAM 7
    /// case (`em-team7`). The cells it crosses must be non-conducting (air); the
    /// direction is the path's (counter-clockwise from +z; reverse it with a negative
    /// current).
    pub fn unmeshed(name: &str, path: CoilPath, turns: f64, drive: Drive) -> Result<Coil> {
        check_turns_and_drive(name, turns, drive)?;
        Coil {
            name: name.to_owned(),
            sections: Vec::new(),
            turns,
            drive,
            resistance: 0.0,
            path: None,
        }
        .with_path(path)
    }
    /// Whether the winding is integrated over the cells it crosses ([`Coil::unmeshed`])
    /// rather than carried by mesh regions.
    pub fn is_unmeshed(&self) -> bool {
        self.sections.is_empty()
    }
    /// The same coil with a winding resistance `r` ≥ 0 (Ω; Ω/m in 2D planar) added to
    /// its self-impedance (a stranded coil has no eddy loss of its own in the model).
    pub fn with_resistance(mut self, r: f64) -> Result<Coil> {
        if !(r.is_finite() && r >= 0.0) {
            return Err(EmError::InvalidCoil {
                coil: self.name.clone(),
                reason: format!("resistance = {r} must be finite and >= 0"),
            });
        }
        self.resistance = r;
        Ok(self)
    }
    /// The same coil with the winding path that gives its current direction and
    /// cross-section in 3D (required by [`crate::Formulation::ThreeD`], refused in 2D).
    pub fn with_path(mut self, path: CoilPath) -> Result<Coil> {
        path.check().map_err(|reason| EmError::InvalidCoil {
            coil: self.name.clone(),
            reason,
        })?;
        self.path = Some(path);
        Ok(self)
    }
    /// The winding path (3D), if given.
    pub fn path(&self) -> Option<&CoilPath> {
        self.path.as_ref()
    }
    /// The coil's name.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// The sections `(region, direction)` (none for [`Coil::unmeshed`]).
    pub fn sections(&self) -> &[(u32, f64)] {
        &self.sections
    }
    /// Number of turns.
    pub fn turns(&self) -> f64 {
        self.turns
    }
    /// The drive.
    pub fn drive(&self) -> Drive {
        self.drive
    }
}

fn check_turns_and_drive(name: &str, turns: f64, drive: Drive) -> Result<()> {
    let bad = |reason: String| EmError::InvalidCoil {
        coil: name.to_owned(),
        reason,
    };
    if !(turns.is_finite() && turns > 0.0) {
        return Err(bad(format!("turns = {turns} must be finite and > 0")));
    }
    let (Drive::Current(v) | Drive::Voltage(v)) = drive;
    if !(v.re.is_finite() && v.im.is_finite()) {
        return Err(bad("drive amplitude is not finite".into()));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coils_are_validated_by_name() {
        let one = Drive::Current(c64::new(1.0, 0.0));
        assert!(Coil::new("pair", &[(3, 1.0), (4, -1.0)], 1.0, one).is_ok());
        let e = Coil::new("c", &[], 1.0, one).unwrap_err();
        assert!(e.to_string().contains("coil `c`: has no sections"), "{e}");
        assert!(Coil::new("c", &[(3, 2.0)], 1.0, one).is_err());
        assert!(Coil::new("c", &[(3, 1.0), (3, -1.0)], 1.0, one).is_err());
        assert!(Coil::new("c", &[(3, 1.0)], 0.0, one).is_err());
        let c = Coil::new("c", &[(3, 1.0)], 1.0, one).unwrap();
        assert!(c.clone().with_resistance(-1.0).is_err());
        assert_eq!(c.clone().with_resistance(2.0).unwrap().resistance, 2.0);
        let bad = CoilPath::Circular {
            center: Point3::origin(),
            r1: 0.02,
            r2: 0.01,
            z1: 0.0,
            z2: 0.01,
        };
        let e = c.with_path(bad).unwrap_err();
        assert!(e.to_string().contains("r1 = 0.02, r2 = 0.01"), "{e}");
    }

    #[test]
    fn rectangular_path_is_divergence_free_across_the_mitre() {
        // the normal flux of t through the mitre of each corner is the same from both
        // sides, and t is tangential to the frame's walls
        let p = CoilPath::Rectangular {
            center: Point3::new(0.1, -0.2, 0.0),
            half_x: 0.05,
            half_y: 0.1,
            width: 0.02,
            z1: 0.0,
            z2: 0.01,
        };
        let c = Point3::new(0.1, -0.2, 0.0);
        for (sx, sy) in [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)] {
            // a point of the mitre (from the inner corner along (sx, sy) to the outer
            // one), halfway, and the mitre's normal
            let m = Point3::new(c.x + sx * 0.06, c.y + sy * 0.11, 0.0);
            let n = Vector3::new(sx, -sy, 0.0) / 2f64.sqrt();
            let e = 1e-9;
            let a = p.direction(&(m + n * e));
            let b = p.direction(&(m - n * e));
            assert!((a.dot(&n) - b.dot(&n)).abs() < 1e-15, "corner ({sx}, {sy})");
            assert!(a != b, "the mitre turns the current");
            // the outer walls: x = cx ± (half_x + width) has no normal current
            let wall = Point3::new(c.x + sx * 0.07, c.y + sy * 0.05, 0.0);
            assert_eq!(p.direction(&wall).x, 0.0);
        }
        // counter-clockwise seen from +z: +x along the bottom bar
        assert_eq!(p.direction(&Point3::new(0.1, -0.31, 0.0)), Vector3::x());
        assert!((p.cross_section() - 2e-4).abs() < 1e-18);
    }
}
