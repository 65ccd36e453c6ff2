//! Convex polyhedra: the convex hull of a point set, exact volume, centroid and inertia,
//! and point containment.
//!
//! # Hull
//!
//! Incremental hull (e.g. O'Rourke, *Computational Geometry in C*, 2nd ed., §4.3): a
//! starting tetrahedron of four points in general position, then each further point
//! removes the faces it sees and joins the horizon to itself. Faces are triangles,
//! counter-clockwise seen from outside. Points within `10⁻¹⁰` of the size of the set
//! from a face plane count as not seeing it, so nearly coplanar points leave no sliver.
//!
//! # Mass properties
//!
//! With the faces `(a, b, c)` oriented outwards, the solid is the signed sum of the
//! tetrahedra `(0, a, b, c)`: volume `det[a b c]/6`, first moment `V (a + b + c)/4`,
//! second moment `∫ x xᵀ dV = det[a b c]/120 · (a aᵀ + b bᵀ + c cᵀ + s sᵀ)`,
//! `s = a + b + c` (Tonon, *J. Math. Stat.* 1 (2005) 8–11), all exact. The inertia per
//! unit density about the centroid is `I = tr(S_c) E − S_c`, `S_c = S − V c cᵀ`.

use crate::error::{PavementError, Result};
use nalgebra::{Matrix3, Point3, SymmetricEigen, Vector3};
use serde::{Deserialize, Serialize};

/// A convex polyhedron: vertices, outward triangular faces and their planes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Polyhedron {
    vertices: Vec<Point3<f64>>,
    faces: Vec<[u32; 3]>,
}

/// Volume, centroid and inertia per unit density of a solid.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SolidProperties {
    /// Volume, m³.
    pub volume: f64,
    /// Centroid, m.
    pub centroid: Point3<f64>,
    /// Inertia tensor about the centroid per unit density, m⁵.
    pub inertia: Matrix3<f64>,
}

impl SolidProperties {
    /// Principal moments per unit density, ascending (m⁵).
    pub fn principal_moments(&self) -> Vector3<f64> {
        let mut m = SymmetricEigen::new(self.inertia).eigenvalues;
        m.as_mut_slice().sort_by(f64::total_cmp);
        m
    }
}

impl Polyhedron {
    /// The convex hull of `points` (at least four, not all coplanar, finite).
    pub fn hull(points: &[Point3<f64>]) -> Result<Polyhedron> {
        if points.len() < 4 {
            return Err(PavementError::InvalidParameter {
                field: "hull.points",
                value: points.len() as f64,
                reason: "a hull needs at least four points",
            });
        }
        if let Some(p) = points
            .iter()
            .find(|p| !p.coords.iter().all(|x| x.is_finite()))
        {
            return Err(PavementError::InvalidParameter {
                field: "hull.points",
                value: p
                    .coords
                    .iter()
                    .cloned()
                    .find(|x| !x.is_finite())
                    .unwrap_or(f64::NAN),
                reason: "every coordinate must be finite",
            });
        }
        let scale = points
            .iter()
            .map(|p| (p - points[0]).norm())
            .fold(0.0, f64::max);
        let eps = 1e-10 * scale.max(f64::MIN_POSITIVE);
        let degenerate = || PavementError::InvalidParameter {
            field: "hull.points",
            value: points.len() as f64,
            reason: "the points are (nearly) coplanar",
        };
        // Starting tetrahedron: farthest from p0, from the line, from the plane.
        let i0 = 0;
        let i1 = far(points, |p| (p - points[i0]).norm());
        let u = points[i1] - points[i0];
        let i2 = far(points, |p| u.cross(&(p - points[i0])).norm());
        let nrm = u.cross(&(points[i2] - points[i0]));
        let i3 = far(points, |p| nrm.dot(&(p - points[i0])).abs());
        if nrm.norm() <= eps * scale
            || nrm.dot(&(points[i3] - points[i0])).abs() <= eps * nrm.norm()
        {
            return Err(degenerate());
        }
        let inner = Point3::from(
            (points[i0].coords + points[i1].coords + points[i2].coords + points[i3].coords) / 4.0,
        );
        let mut faces: Vec<[usize; 3]> = Vec::new();
        for f in [[i0, i1, i2], [i0, i1, i3], [i0, i2, i3], [i1, i2, i3]] {
            faces.push(orient(points, f, &inner));
        }
        for (p, q) in points.iter().enumerate() {
            if [i0, i1, i2, i3].contains(&p) {
                continue;
            }
            let sees = |f: &[usize; 3]| {
                let n = normal(points, f);
                n.dot(&(q - points[f[0]])) > eps * n.norm()
            };
            let visible: Vec<bool> = faces.iter().map(sees).collect();
            if !visible.iter().any(|&v| v) {
                continue;
            }
            // Horizon: edges of visible faces whose twin belongs to a hidden face.
            let mut horizon = Vec::new();
            for (f, face) in faces.iter().enumerate() {
                if !visible[f] {
                    continue;
                }
                for e in 0..3 {
                    let (a, b) = (face[e], face[(e + 1) % 3]);
                    let twin_hidden = faces.iter().enumerate().any(|(g, h)| {
                        !visible[g] && (0..3).any(|k| h[k] == b && h[(k + 1) % 3] == a)
                    });
                    if twin_hidden {
                        horizon.push((a, b));
                    }
                }
            }
            let mut kept: Vec<[usize; 3]> = faces
                .iter()
                .zip(&visible)
                .filter(|(_, v)| !**v)
                .map(|(f, _)| *f)
                .collect();
            kept.extend(horizon.into_iter().map(|(a, b)| [a, b, p]));
            faces = kept;
        }
        // Keep only the vertices in use, renumbered in order of first appearance.
        let mut map = vec![u32::MAX; points.len()];
        let mut vertices = Vec::new();
        let faces = faces
            .iter()
            .map(|f| {
                f.map(|i| {
                    if map[i] == u32::MAX {
                        map[i] = vertices.len() as u32;
                        vertices.push(points[i]);
                    }
                    map[i]
                })
            })
            .collect();
        Ok(Polyhedron { vertices, faces })
    }

    /// Vertices, m.
    pub fn vertices(&self) -> &[Point3<f64>] {
        &self.vertices
    }
    /// Triangular faces (vertex indices, counter-clockwise from outside).
    pub fn faces(&self) -> &[[u32; 3]] {
        &self.faces
    }

    /// Outward unit normal and offset `h` of each face plane (`n·x ≤ h` inside).
    pub fn planes(&self) -> Vec<(Vector3<f64>, f64)> {
        self.faces
            .iter()
            .map(|f| {
                let [a, b, c] = f.map(|i| self.vertices[i as usize]);
                let n = (b - a).cross(&(c - a)).normalize();
                (n, n.dot(&a.coords))
            })
            .collect()
    }

    /// Whether `x` lies inside or on the polyhedron (planes from [`Polyhedron::planes`]).
    pub fn contains(planes: &[(Vector3<f64>, f64)], x: &Point3<f64>) -> bool {
        planes.iter().all(|(n, h)| n.dot(&x.coords) <= *h)
    }

    /// Exact volume, centroid and inertia per unit density (module docs).
    pub fn properties(&self) -> SolidProperties {
        let mut v = 0.0;
        let mut first = Vector3::zeros();
        let mut second = Matrix3::zeros();
        for f in &self.faces {
            let [a, b, c] = f.map(|i| self.vertices[i as usize].coords);
            let det = a.dot(&b.cross(&c));
            let s = a + b + c;
            v += det / 6.0;
            first += det / 24.0 * s;
            second += det / 120.0
                * (a * a.transpose() + b * b.transpose() + c * c.transpose() + s * s.transpose());
        }
        let centroid = first / v;
        let sc = second - v * centroid * centroid.transpose();
        SolidProperties {
            volume: v,
            centroid: Point3::from(centroid),
            inertia: Matrix3::identity() * sc.trace() - sc,
        }
    }

    /// The same polyhedron moved by `t` and each coordinate then scaled by `s` (m).
    pub fn transformed(&self, t: &Vector3<f64>, s: &Vector3<f64>) -> Polyhedron {
        Polyhedron {
            vertices: self
                .vertices
                .iter()
                .map(|p| Point3::from((p.coords + t).component_mul(s)))
                .collect(),
            faces: self.faces.clone(),
        }
    }

    /// Axis-aligned bounding box (min, max), m.
    pub fn bounding_box(&self) -> (Point3<f64>, Point3<f64>) {
        let mut lo = self.vertices[0];
        let mut hi = self.vertices[0];
        for p in &self.vertices {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        (lo, hi)
    }
}

fn far(points: &[Point3<f64>], f: impl Fn(&Point3<f64>) -> f64) -> usize {
    let mut best = (0, f64::NEG_INFINITY);
    for (i, p) in points.iter().enumerate() {
        let d = f(p);
        if d > best.1 {
            best = (i, d);
        }
    }
    best.0
}

fn normal(points: &[Point3<f64>], f: &[usize; 3]) -> Vector3<f64> {
    (points[f[1]] - points[f[0]]).cross(&(points[f[2]] - points[f[0]]))
}

/// The face turned so that its normal points away from `inner`.
fn orient(points: &[Point3<f64>], f: [usize; 3], inner: &Point3<f64>) -> [usize; 3] {
    if normal(points, &f).dot(&(inner - points[f[0]])) > 0.0 {
        [f[0], f[2], f[1]]
    } else {
        f
    }
}
