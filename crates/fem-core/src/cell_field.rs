//! A piecewise-constant (DG0) field: one value per cell of a mesh, as a [`ScalarField`].
//!
//! The Joule heat of an eddy-current solve is naturally a per-cell quantity (the power of
//! the cell over its volume). [`CellField`] keeps those values with a [`Locator`] of the
//! mesh that carries them, so that a heat solver on *another* mesh (or the same one,
//! moved along a path by [`crate::Moving`]) samples it at its own quadrature points. The
//! batched [`ScalarField::values`] locates the points in parallel; each point's value is
//! independent of the others, so the result does not depend on the thread count.
//!
//! [`Embedding`] says how a 3D point of the sampling problem maps to the 2D coordinates of
//! the mesh: a planar cross-section extruded along an axis, or an r–z half-plane revolved
//! about the z axis (an axisymmetric solution sampled by a 3D heat problem).

use crate::error::{FemError, Result};
use crate::field::ScalarField;
use crate::locate::{Location, Locator};
use crate::mesh::{Dim, Mesh};
use crate::moving_points::{LocatedField, MovingPoints};
use nalgebra::{Point3, Vector3};
use rayon::prelude::*;
use std::sync::Arc;

/// How a point `(x, y, z)` of the sampling problem maps to the coordinates of the mesh.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Embedding {
    /// The same coordinates (a 2D field sampled in 2D, a 3D field in 3D).
    #[default]
    Identity,
    /// A 2D cross-section in the mesh's `(x, y)` plane extruded along the sampling
    /// problem's `y` axis: `(x, y, z) ↦ (x, z)`. A planar coil long across the lane (along
    /// y) with depth z.
    ExtrudeY,
    /// An r–z half-plane (mesh `x = r ≥ 0`, mesh `y = z`) revolved about the z axis:
    /// `(x, y, z) ↦ (√(x² + y²), z)`.
    RevolveZ,
}

impl Embedding {
    /// The mesh point of sampling point `p`.
    pub fn map(self, p: &Point3<f64>) -> Point3<f64> {
        match self {
            Embedding::Identity => *p,
            Embedding::ExtrudeY => Point3::new(p.x, p.z, 0.0),
            Embedding::RevolveZ => Point3::new(p.x.hypot(p.y), p.z, 0.0),
        }
    }
}

/// One value per cell of a mesh; `outside` beyond it. The unit is the caller's (W/m³ for
/// Joule heat).
#[derive(Debug, Clone)]
pub struct CellField {
    locator: Arc<Locator>,
    values: Vec<f64>,
    outside: f64,
    embedding: Embedding,
}

impl CellField {
    /// `values[c]` on cell `c` of the mesh indexed by `locator`; 0 outside the mesh. Every
    /// value must be finite (the first that is not is an error naming the cell).
    pub fn new(locator: Arc<Locator>, values: Vec<f64>) -> Result<CellField> {
        let nc = locator.mesh().n_cells();
        if values.len() != nc {
            return Err(FemError::LengthMismatch {
                what: "cell field values (one per cell)",
                expected: nc,
                got: values.len(),
            });
        }
        if let Some(c) = values.iter().position(|v| !v.is_finite()) {
            return Err(FemError::NonFinite {
                what: "cell field value of cell",
                index: c,
                value: values[c],
            });
        }
        Ok(CellField {
            locator,
            values,
            outside: 0.0,
            embedding: Embedding::Identity,
        })
    }
    /// The same field with value `v` outside the mesh.
    pub fn with_outside(mut self, v: f64) -> CellField {
        self.outside = v;
        self
    }
    /// The same field sampled through `embedding` (for a 2D mesh sampled by a 3D problem).
    /// A 3D mesh only takes [`Embedding::Identity`].
    pub fn with_embedding(mut self, embedding: Embedding) -> Result<CellField> {
        if self.locator.mesh().dim() == Dim::Three && embedding != Embedding::Identity {
            return Err(FemError::InvalidParameter {
                field: "embedding",
                value: 0.0,
                reason: "a 3D mesh is sampled with Embedding::Identity only",
            });
        }
        self.embedding = embedding;
        Ok(self)
    }
    /// The value of every cell.
    pub fn cell_values(&self) -> &[f64] {
        &self.values
    }
    /// The mesh carrying the values.
    pub fn mesh(&self) -> &Arc<Mesh> {
        self.locator.mesh()
    }
    /// The value at mesh point `x` (no embedding applied).
    fn at_mesh_point(&self, x: &Point3<f64>) -> f64 {
        match self.locator.locate(x) {
            Some(l) => self.values[l.cell],
            None => self.outside,
        }
    }
}

impl LocatedField for CellField {
    fn locator(&self) -> &Arc<Locator> {
        &self.locator
    }
    /// The value of cell `loc.cell` (the outside value for a cell out of range).
    fn value_at_location(&self, loc: &Location, _t: f64) -> f64 {
        self.values.get(loc.cell).copied().unwrap_or(self.outside)
    }
    fn outside_value(&self) -> f64 {
        self.outside
    }
    fn mesh_point(&self, x: &Point3<f64>) -> Point3<f64> {
        self.embedding.map(x)
    }
}

impl ScalarField for CellField {
    fn value(&self, x: &Point3<f64>, _t: f64) -> f64 {
        self.at_mesh_point(&self.embedding.map(x))
    }
    fn values(&self, xs: &[Point3<f64>], _t: f64, out: &mut [f64]) {
        out[..xs.len()]
            .par_iter_mut()
            .zip(xs.par_iter())
            .for_each(|(o, x)| *o = self.at_mesh_point(&self.embedding.map(x)));
    }
    fn values_tracked(
        &self,
        cache: &mut MovingPoints,
        xs: &[Point3<f64>],
        shift: &Vector3<f64>,
        t: f64,
        out: &mut [f64],
    ) {
        cache.sample(self, xs, shift, t, out);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::assembly;
    use crate::element::Order;
    use crate::field::Moving;
    use crate::generate::rectangle;
    use crate::space::FunctionSpace;

    #[test]
    fn cell_values_are_returned_inside_and_integrate_exactly() {
        let mesh = Arc::new(rectangle([0.0, 0.0], [2.0, 1.0], [4, 2], None).unwrap());
        // value = cell index + 1
        let vals: Vec<f64> = (0..mesh.n_cells()).map(|c| c as f64 + 1.0).collect();
        let loc = Arc::new(Locator::new(mesh.clone()));
        let f = CellField::new(loc.clone(), vals.clone()).unwrap();
        // the centroid of each cell returns that cell's value
        for c in 0..mesh.n_cells() {
            let mut g = Point3::origin();
            for &v in mesh.cell(c) {
                g.coords += mesh.nodes()[v].coords / 3.0;
            }
            assert_eq!(f.value(&g, 0.0), vals[c]);
        }
        assert_eq!(f.value(&Point3::new(5.0, 0.5, 0.0), 0.0), 0.0);
        // the load of a DG0 field on its own mesh sums to Σ value·area exactly
        let space = FunctionSpace::new(mesh.clone(), Order::P1);
        let b = assembly::load(&space, &f, 0.0).unwrap();
        let want: f64 = (0..mesh.n_cells())
            .map(|c| vals[c] * mesh.cell_measure(c))
            .sum();
        assert!((b.iter().sum::<f64>() - want).abs() < 1e-12 * want);
        // batched equals pointwise, moved along a path
        let m = Moving::new(f.clone(), Vector3::new(0.1, 0.0, 0.0), Point3::origin());
        let pts: Vec<Point3<f64>> = (0..50)
            .map(|i| Point3::new(0.04 * i as f64, 0.013 * i as f64, 0.0))
            .collect();
        let mut out = vec![0.0; pts.len()];
        m.values(&pts, 3.0, &mut out);
        for (p, o) in pts.iter().zip(&out) {
            assert_eq!(*o, m.value(p, 3.0));
        }
        assert!(CellField::new(loc.clone(), vec![1.0; 3]).is_err());
        let mut bad = vals.clone();
        bad[5] = f64::NAN;
        let e = CellField::new(loc, bad).unwrap_err();
        assert!(e.to_string().contains("index 5"), "{e}");
    }

    #[test]
    fn embeddings_extrude_and_revolve() {
        let mesh = Arc::new(rectangle([0.0, -1.0], [1.0, 0.0], [1, 1], None).unwrap());
        let loc = Arc::new(Locator::new(mesh));
        // cell 0 is the lower-right triangle (below the diagonal), cell 1 the upper-left
        let f = CellField::new(loc, vec![10.0, 20.0]).unwrap();
        let rev = f.clone().with_embedding(Embedding::RevolveZ).unwrap();
        // r = √(0.6² + 0.6²) ≈ 0.85, z = −0.9: lower-right
        assert_eq!(rev.value(&Point3::new(0.6, 0.6, -0.9), 0.0), 10.0);
        assert_eq!(rev.value(&Point3::new(-0.6, 0.6, -0.9), 0.0), 10.0);
        // r = 0.1, z = −0.1: upper-left
        assert_eq!(rev.value(&Point3::new(0.0, -0.1, -0.1), 0.0), 20.0);
        let ext = f.with_embedding(Embedding::ExtrudeY).unwrap();
        assert_eq!(ext.value(&Point3::new(0.9, 123.0, -0.8), 0.0), 10.0);
    }
}
