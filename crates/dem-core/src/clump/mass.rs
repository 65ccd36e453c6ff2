//! Mass properties of the union of overlapping pebbles, and the principal frame.
//!
//! # Method
//!
//! The moments of a uniform solid `Ω` of density `ρ` are `V = ∫_Ω dV`,
//! `c = (1/V)∫_Ω x dV` and `S = ∫_Ω x xᵀ dV`; the inertia tensor about the centre of
//! mass is `I = ρ·(tr(S_c)·E − S_c)` with `S_c = S − V c cᵀ` (parallel-axis theorem,
//! e.g. Goldstein, *Classical Mechanics*, §5.3).
//!
//! The union of the pebbles is written as `1_Ω = Σ_i 1_{B_i} − (k − 1)⁺`, where `k(x)`
//! counts the pebbles holding `x`. The sum over pebbles is exact: a sphere of radius
//! `R` at `p` has `V = 4πR³/3`, first moment `V p` and `S = V·(R²/5·E + p pᵀ)`. Only the
//! overlap correction `(k − 1)⁺` is integrated numerically, over the box bounding
//! every pairwise intersection (empty, hence exact, when no pebbles overlap):
//!
//! - along `x`, exactly: on a column `(y, z)` each pebble holds an interval
//!   `x_i ± √(R_i² − ρ_i²)`; a sweep over the sorted end points gives `k(x)`
//!   piecewise, and `∫ w·{1, x, x²} dx` is integrated in closed form;
//! - over `(y, z)`, the midpoint rule on a regular grid of cells of side
//!   `h = D/resolution` (adjusted to fit the box, and at least 16 cells along each of
//!   its sides so that a small overlap is never missed), `D` the longest edge of the
//!   clump's bounding box; the integrals of `y²`, `z²` over a cell include the cell's own
//!   `h²/12` term.
//!
//! The result is deterministic (no randomness, a fixed order of summation). Its error
//! comes from the column-length function, which is smooth inside the overlap's shadow
//! and has a square-root edge at its rim; the grid aliases with that rim, so the error
//! is not monotone under a single doubling but falls by about 10–20 per fourfold
//! refinement (order ≈ 1.5–2). Measured on two equal spheres whose centres are 0.2 R
//! to 1.6 R apart, grid-aligned and along a diagonal, against the closed forms of a
//! body of revolution: the relative error of the volume and of each principal moment
//! is below 3·10⁻⁴ at `resolution = 100`, 5·10⁻⁵ at 200 and 2·10⁻⁵ at 400 (tested in
//! `tests/it/clump.rs` and the `clump-mass-two-overlapping` and
//! `clump-inertia-convergence` cases). Clumps of many small pebbles need a finer grid,
//! since the resolution counts cells along the whole clump: on the 15-pebble
//! [`ClumpTemplate::ellipsoid`] clumps of `L:W:H` = 1:0.8:0.6 and 1:0.5:0.25 (smallest
//! pebble `c²/a`), against the same method at 1600, the principal moments are within
//! 3·10⁻³ at 100, 10⁻³ at 200 and 1.5·10⁻⁴ at 400 (tested in `tests/it/clump.rs`).
//!
//! # Principal frame
//!
//! `I = Q Λ Qᵀ` by the symmetric eigendecomposition, moments sorted ascending
//! (`I₁ ≤ I₂ ≤ I₃`), the columns of `Q` made a right-handed frame (`det Q = +1`). The
//! quaternion `q` of `Q` maps principal-frame vectors to the template's body frame:
//! `x_body = c + q·x_principal`.

use super::template::{ClumpTemplate, Pebble};
use crate::error::{DemError, Result, positive};
use nalgebra::{Matrix3, Point3, Rotation3, SymmetricEigen, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Fewest grid columns along each side of the overlap box, so that a small overlap is
/// resolved even on a coarse grid.
const MIN_CELLS: f64 = 16.0;

/// Largest number of grid columns one evaluation may use.
const MAX_COLUMNS: f64 = 1.0e8;

/// Mass properties of a clump in its template's body frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MassProperties {
    /// Volume of the union of the pebbles, m³.
    pub volume: f64,
    /// Mass `ρ V`, kg.
    pub mass: f64,
    /// Centre of mass in the body frame, m.
    pub centre: Point3<f64>,
    /// Inertia tensor about the centre of mass, body-frame axes, kg·m².
    pub inertia: Matrix3<f64>,
}

/// Principal moments and axes of a clump.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PrincipalFrame {
    /// Principal moments `I₁ ≤ I₂ ≤ I₃`, kg·m².
    pub moments: Vector3<f64>,
    /// Rotation from the principal frame to the template's body frame (dimensionless).
    pub orientation: UnitQuaternion<f64>,
}

/// A template re-expressed in its principal frame, with what maps it back.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PrincipalClump {
    /// Pebbles about the centre of mass, along the principal axes, m.
    pub template: ClumpTemplate,
    /// Mass, kg.
    pub mass: f64,
    /// Volume, m³.
    pub volume: f64,
    /// Principal moments `I₁ ≤ I₂ ≤ I₃`, kg·m².
    pub moments: Vector3<f64>,
    /// Centre of mass in the original body frame, m.
    pub centre: Point3<f64>,
    /// `x_original = centre + orientation·x_principal` (dimensionless rotation).
    pub orientation: UnitQuaternion<f64>,
}

/// Volume, first moment and second-moment matrix (about the body origin) of a solid.
#[derive(Debug, Clone, Copy)]
struct Moments {
    volume: f64,
    first: Vector3<f64>,
    second: Matrix3<f64>,
}

impl Moments {
    fn zero() -> Moments {
        Moments {
            volume: 0.0,
            first: Vector3::zeros(),
            second: Matrix3::zeros(),
        }
    }
    fn sphere(p: &Pebble) -> Moments {
        let v = 4.0 / 3.0 * PI * p.radius.powi(3);
        let c = p.centre.coords;
        Moments {
            volume: v,
            first: v * c,
            second: v * (Matrix3::identity() * (p.radius * p.radius / 5.0) + c * c.transpose()),
        }
    }
}

impl ClumpTemplate {
    /// Mass properties of the union of the pebbles for a uniform density `density`
    /// (kg/m³), with the overlap correction integrated on a grid of `resolution` cells
    /// along the clump's longest extent (see the module docs for the method and its
    /// error: 100 for a few large pebbles, 400 for many small ones; the result is exact
    /// without overlaps).
    pub fn mass_properties(&self, density: f64, resolution: usize) -> Result<MassProperties> {
        positive("clump.density", density)?;
        if resolution == 0 {
            return Err(DemError::InvalidParameter {
                field: "clump.resolution",
                value: 0.0,
                reason: "must be at least 1",
            });
        }
        let mut m = Moments::zero();
        for p in self.pebbles() {
            let s = Moments::sphere(p);
            m.volume += s.volume;
            m.first += s.first;
            m.second += s.second;
        }
        let excess = self.overlap_excess(resolution)?;
        m.volume -= excess.volume;
        m.first -= excess.first;
        m.second -= excess.second;
        if !(m.volume.is_finite() && m.volume > 0.0) {
            return Err(DemError::InvalidParameter {
                field: "clump.pebble.radius",
                value: self.bounding_radius(),
                reason: "pebble sizes give a volume outside the floating-point range",
            });
        }
        let centre = m.first / m.volume;
        let sc = m.second - m.volume * centre * centre.transpose();
        let inertia = density * (Matrix3::identity() * sc.trace() - sc);
        Ok(MassProperties {
            volume: m.volume,
            mass: density * m.volume,
            centre: Point3::from(centre),
            inertia: 0.5 * (inertia + inertia.transpose()),
        })
    }

    /// Principal moments and axes for `density` (kg/m³) and `resolution` (see
    /// [`ClumpTemplate::mass_properties`]).
    pub fn principal_frame(&self, density: f64, resolution: usize) -> Result<PrincipalFrame> {
        let mp = self.mass_properties(density, resolution)?;
        principal_axes(&mp.inertia)
    }

    /// The template moved to its centre of mass and turned to its principal axes,
    /// for `density` (kg/m³) and `resolution` (see [`ClumpTemplate::mass_properties`]).
    pub fn to_principal(&self, density: f64, resolution: usize) -> Result<PrincipalClump> {
        let mp = self.mass_properties(density, resolution)?;
        let frame = principal_axes(&mp.inertia)?;
        let back = frame.orientation.inverse();
        let pebbles = self
            .pebbles()
            .iter()
            .map(|p| Pebble {
                centre: Point3::from(back * (p.centre - mp.centre)),
                radius: p.radius,
            })
            .collect();
        Ok(PrincipalClump {
            template: ClumpTemplate::new(pebbles)?,
            mass: mp.mass,
            volume: mp.volume,
            moments: frame.moments,
            centre: mp.centre,
            orientation: frame.orientation,
        })
    }

    /// `∫ (k − 1)⁺ {1, x, x xᵀ} dV` over the box of all pairwise intersections.
    fn overlap_excess(&self, resolution: usize) -> Result<Moments> {
        let peb = self.pebbles();
        let mut lo = Vector3::repeat(f64::INFINITY);
        let mut hi = Vector3::repeat(f64::NEG_INFINITY);
        for (i, a) in peb.iter().enumerate() {
            for b in &peb[i + 1..] {
                if (a.centre - b.centre).norm() < a.radius + b.radius {
                    let ra = Vector3::repeat(a.radius);
                    let rb = Vector3::repeat(b.radius);
                    let l = (a.centre.coords - ra).sup(&(b.centre.coords - rb));
                    let h = (a.centre.coords + ra).inf(&(b.centre.coords + rb));
                    lo = lo.inf(&l);
                    hi = hi.sup(&h);
                }
            }
        }
        let mut out = Moments::zero();
        if !(lo.y < hi.y && lo.z < hi.z) {
            return Ok(out);
        }
        let (blo, bhi) = self.bounding_box();
        let size = (bhi - blo).max();
        let h = size / resolution as f64;
        let ny = ((hi.y - lo.y) / h).ceil().max(MIN_CELLS);
        let nz = ((hi.z - lo.z) / h).ceil().max(MIN_CELLS);
        if ny * nz > MAX_COLUMNS {
            return Err(DemError::InvalidParameter {
                field: "clump.resolution",
                value: resolution as f64,
                reason: "needs more than 1e8 grid columns: lower it",
            });
        }
        let (ny, nz) = (ny as usize, nz as usize);
        let hy = (hi.y - lo.y) / ny as f64;
        let hz = (hi.z - lo.z) / nz as f64;
        let area = hy * hz;
        let mut events: Vec<(f64, i32)> = Vec::with_capacity(2 * peb.len());
        for j in 0..ny {
            let y = lo.y + (j as f64 + 0.5) * hy;
            for l in 0..nz {
                let z = lo.z + (l as f64 + 0.5) * hz;
                events.clear();
                for p in peb {
                    let dy = y - p.centre.y;
                    let dz = z - p.centre.z;
                    let q = p.radius * p.radius - dy * dy - dz * dz;
                    if q > 0.0 {
                        let half = q.sqrt();
                        events.push((p.centre.x - half, 1));
                        events.push((p.centre.x + half, -1));
                    }
                }
                if events.len() < 4 {
                    continue;
                }
                // Ends before starts at equal x: touching intervals do not overlap.
                events.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
                let (mut i0, mut i1, mut i2) = (0.0, 0.0, 0.0);
                let mut k = 0i32;
                for w in events.windows(2) {
                    k += w[0].1;
                    if k >= 2 {
                        let (x0, x1) = (w[0].0, w[1].0);
                        let weight = f64::from(k - 1);
                        i0 += weight * (x1 - x0);
                        i1 += weight * 0.5 * (x1 * x1 - x0 * x0);
                        i2 += weight * (x1 * x1 * x1 - x0 * x0 * x0) / 3.0;
                    }
                }
                if i0 == 0.0 {
                    continue;
                }
                let yy = y * y + hy * hy / 12.0;
                let zz = z * z + hz * hz / 12.0;
                out.volume += area * i0;
                out.first += area * Vector3::new(i1, y * i0, z * i0);
                let (sxy, sxz, syz) = (y * i1, z * i1, y * z * i0);
                out.second +=
                    area * Matrix3::new(i2, sxy, sxz, sxy, yy * i0, syz, sxz, syz, zz * i0);
            }
        }
        Ok(out)
    }
}

/// Principal moments (ascending, kg·m²) and a right-handed principal frame of a
/// symmetric inertia tensor (kg·m², every entry finite).
pub fn principal_axes(inertia: &Matrix3<f64>) -> Result<PrincipalFrame> {
    if let Some(&bad) = inertia.iter().find(|x| !x.is_finite()) {
        return Err(DemError::InvalidParameter {
            field: "clump.inertia",
            value: bad,
            reason: "every entry must be finite",
        });
    }
    let sym = 0.5 * (inertia + inertia.transpose());
    let eig =
        SymmetricEigen::try_new(sym, f64::EPSILON, 10_000).ok_or(DemError::InvalidParameter {
            field: "clump.inertia",
            value: sym.norm(),
            reason: "the eigendecomposition did not converge",
        })?;
    let mut order = [0usize, 1, 2];
    order.sort_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]));
    let mut q = Matrix3::from_columns(&[
        eig.eigenvectors.column(order[0]).into_owned(),
        eig.eigenvectors.column(order[1]).into_owned(),
        eig.eigenvectors.column(order[2]).into_owned(),
    ]);
    if q.determinant() < 0.0 {
        q.set_column(2, &(-q.column(2).into_owned()));
    }
    let rot = Rotation3::from_matrix(&q);
    Ok(PrincipalFrame {
        moments: Vector3::new(
            eig.eigenvalues[order[0]],
            eig.eigenvalues[order[1]],
            eig.eigenvalues[order[2]],
        ),
        orientation: UnitQuaternion::from_rotation_matrix(&rot),
    })
}
