//! Point location and interpolation of finite-element functions.
//!
//! [`Locator`] is a bounding-volume hierarchy over the cells' bounding boxes, split at
//! the median centroid along the longest axis down to leaves of at most 8 cells: a query
//! visits `O(log n)` nodes for a quasi-uniform mesh. A point is inside cell `K` when its
//! barycentric coordinates `λ = (1 − Σξ, ξ)`, `ξ = J^{−1}(x − x0)`, are all ≥ −1e-10.
//! The search keeps its node stack in a fixed array (the median split bounds the depth
//! by `log₂ n`), so a query allocates nothing.
//!
//! The locator also holds the cell-neighbour table: the cell across face `i` of cell
//! `c` (face `i` is the one opposite local vertex `i`, where `λ_i = 0`), used by the
//! walk of [`crate::moving_points::MovingPoints`] for points that move a little between
//! queries.
//!
//! [`PointCache`] stores, for a fixed set of points, the cell and reference coordinates
//! of each point, so that evaluating a field at the same points again (every DEM cycle)
//! costs one small dot product per point and no search.

use crate::element::ReferenceElement;
use crate::error::Result;
use crate::field::ScalarField;
use crate::mesh::Mesh;
use crate::moving_points::{LocatedField, MovingPoints};
use crate::space::{FunctionSpace, cell_geometry, check_len};
use nalgebra::{Matrix3, Point3, Vector3};
use rayon::prelude::*;
use std::sync::Arc;

const LEAF: usize = 8;
const INSIDE_TOL: f64 = 1e-10;
/// Node-stack capacity of the tree search: the median split halves the cell count at
/// each level, so the depth is at most `⌈log₂ n⌉ ≤ 64` and the stack (depth + 1 entries)
/// fits for any mesh that fits in memory.
const STACK: usize = 66;
/// No neighbour across this face (a boundary face).
pub const NO_NEIGHBOUR: usize = usize::MAX;

#[derive(Debug, Clone, Copy)]
struct Aabb {
    lo: [f64; 3],
    hi: [f64; 3],
}

impl Aabb {
    fn empty() -> Aabb {
        Aabb {
            lo: [f64::INFINITY; 3],
            hi: [f64::NEG_INFINITY; 3],
        }
    }
    fn grow(&mut self, o: &Aabb) {
        for k in 0..3 {
            self.lo[k] = self.lo[k].min(o.lo[k]);
            self.hi[k] = self.hi[k].max(o.hi[k]);
        }
    }
    fn contains(&self, x: &Point3<f64>, tol: f64) -> bool {
        (0..3).all(|k| x[k] >= self.lo[k] - tol && x[k] <= self.hi[k] + tol)
    }
}

#[derive(Debug, Clone)]
enum Node {
    Leaf { start: usize, end: usize, bb: Aabb },
    Inner { left: usize, right: usize, bb: Aabb },
}

/// The inverse affine map of one cell, `ξ = J^{−1}(x − x0)`, stored compactly (96 bytes)
/// because every query reads it.
#[derive(Debug, Clone, Copy)]
struct InverseMap {
    inv: Matrix3<f64>,
    origin: Point3<f64>,
}

/// A spatial index of the cells of a mesh, with its cell-neighbour table.
#[derive(Debug, Clone)]
pub struct Locator {
    mesh: Arc<Mesh>,
    order: Vec<usize>,
    nodes: Vec<Node>,
    maps: Vec<InverseMap>,
    /// `neighbours[c·(d+1) + i]`: the cell across face `i` of cell `c`, or
    /// [`NO_NEIGHBOUR`].
    neighbours: Vec<usize>,
    tol: f64,
}

/// Where a point lies: its cell and reference coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Location {
    /// The cell containing the point.
    pub cell: usize,
    /// Reference coordinates `ξ` of the point in that cell.
    pub xi: [f64; 3],
}

/// How a walk through the cells ended (see [`Locator::walk`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Walk {
    /// The point is in this cell, reached after `steps` moves to a neighbour.
    Found {
        /// The cell and reference coordinates, bitwise those [`Locator::locate`]
        /// computes for that cell.
        location: Location,
        /// Moves made (0 when the start cell contains the point).
        steps: usize,
    },
    /// The exit face of the current cell is a boundary face: the point is outside the
    /// mesh if the mesh is convex, and may be anywhere otherwise.
    Boundary,
    /// The step bound was reached before the point was found.
    Exhausted,
}

/// The cell-neighbour table: for each face of each cell (face `i` opposite vertex `i`),
/// the other cell sharing it. Faces are matched by their sorted node triples after one
/// parallel sort (deterministic: every entry is distinct).
fn neighbour_table(mesh: &Mesh) -> Vec<usize> {
    let npc = mesh.dim().nodes_per_cell();
    let nc = mesh.n_cells();
    let mut faces: Vec<([usize; 3], usize)> = Vec::with_capacity(nc * npc);
    for c in 0..nc {
        let cell = mesh.cell(c);
        for i in 0..npc {
            let mut key = [usize::MAX; 3];
            let mut m = 0;
            for (j, &v) in cell.iter().enumerate() {
                if j != i {
                    key[m] = v;
                    m += 1;
                }
            }
            key[..m].sort_unstable();
            faces.push((key, c * npc + i));
        }
    }
    faces.par_sort_unstable();
    let mut table = vec![NO_NEIGHBOUR; nc * npc];
    let mut k = 0;
    while k + 1 < faces.len() {
        if faces[k].0 == faces[k + 1].0 {
            let (a, b) = (faces[k].1, faces[k + 1].1);
            table[a] = b / npc;
            table[b] = a / npc;
            k += 2;
        } else {
            k += 1;
        }
    }
    table
}

impl Locator {
    /// Builds the index of `mesh` and its cell-neighbour table.
    pub fn new(mesh: Arc<Mesh>) -> Locator {
        let nc = mesh.n_cells();
        let maps: Vec<InverseMap> = (0..nc)
            .map(|c| {
                let g = cell_geometry(&mesh, c);
                InverseMap {
                    // the mesh invariant (positive measure) makes J invertible
                    inv: g.jacobian.try_inverse().unwrap_or_else(Matrix3::zeros),
                    origin: g.origin,
                }
            })
            .collect();
        let boxes: Vec<Aabb> = (0..nc)
            .map(|c| {
                let mut b = Aabb::empty();
                for &v in mesh.cell(c) {
                    let p = mesh.nodes()[v];
                    b.grow(&Aabb {
                        lo: [p.x, p.y, p.z],
                        hi: [p.x, p.y, p.z],
                    });
                }
                b
            })
            .collect();
        let mut all = Aabb::empty();
        boxes.iter().for_each(|b| all.grow(b));
        let diam = (0..3).map(|k| all.hi[k] - all.lo[k]).fold(0.0f64, f64::max);
        let mut order: Vec<usize> = (0..nc).collect();
        let mut nodes = Vec::new();
        build(&boxes, &mut order, 0, nc, &mut nodes);
        let neighbours = neighbour_table(&mesh);
        Locator {
            mesh,
            order,
            nodes,
            maps,
            neighbours,
            tol: 1e-12 * diam.max(f64::MIN_POSITIVE),
        }
    }

    /// The mesh indexed.
    pub fn mesh(&self) -> &Arc<Mesh> {
        &self.mesh
    }

    /// The cell across face `face` of cell `cell` (face `i` is opposite local vertex
    /// `i`), `None` on the boundary or for indices out of range.
    pub fn neighbour(&self, cell: usize, face: usize) -> Option<usize> {
        let npc = self.mesh.dim().nodes_per_cell();
        if face >= npc {
            return None;
        }
        self.neighbours
            .get(cell.checked_mul(npc)?.checked_add(face)?)
            .copied()
            .filter(|&n| n != NO_NEIGHBOUR)
    }

    /// Reference coordinates `ξ = J^{−1}(x − x0)` of `x` in cell `c` (`ξ₃ = 0` in 2D).
    #[inline]
    fn reference_coords(&self, c: usize, x: &Point3<f64>) -> [f64; 3] {
        let m = &self.maps[c];
        let xi = m.inv * (x - m.origin);
        let three = self.mesh.dim().n() == 3;
        [xi.x, xi.y, if three { xi.z } else { 0.0 }]
    }

    /// The inside test of every query: all `ξ_k ≥ −tol` and `Σξ ≤ 1 + tol`.
    #[inline]
    fn inside(&self, xi: &[f64; 3]) -> bool {
        let dim = self.mesh.dim().n();
        let s: f64 = xi[..dim].iter().sum();
        xi[..dim].iter().all(|&v| v >= -INSIDE_TOL) && s <= 1.0 + INSIDE_TOL
    }

    fn in_cell(&self, c: usize, x: &Point3<f64>) -> Option<[f64; 3]> {
        let xi = self.reference_coords(c, x);
        self.inside(&xi).then_some(xi)
    }

    /// Whether `x` is inside the bounding box of the whole mesh (to the search's
    /// tolerance). A point outside it is outside the mesh.
    #[inline]
    pub fn in_bounds(&self, x: &Point3<f64>) -> bool {
        match self.nodes.first() {
            Some(Node::Leaf { bb, .. } | Node::Inner { bb, .. }) => bb.contains(x, self.tol),
            None => false,
        }
    }

    /// The cell containing `x` and its reference coordinates, or `None` outside the mesh.
    /// Of several cells sharing `x` (on a face) the first found is returned. Allocates
    /// nothing.
    pub fn locate(&self, x: &Point3<f64>) -> Option<Location> {
        if self.nodes.is_empty() {
            return None;
        }
        let mut stack = [0usize; STACK];
        let mut top = 1;
        while top > 0 {
            top -= 1;
            match &self.nodes[stack[top]] {
                Node::Leaf { start, end, bb } => {
                    if bb.contains(x, self.tol) {
                        for &c in &self.order[*start..*end] {
                            if let Some(xi) = self.in_cell(c, x) {
                                return Some(Location { cell: c, xi });
                            }
                        }
                    }
                }
                Node::Inner { left, right, bb } => {
                    if bb.contains(x, self.tol) {
                        stack[top] = *right;
                        stack[top + 1] = *left;
                        top += 2;
                    }
                }
            }
        }
        None
    }

    /// Walks from cell `start` toward `x`: in the current cell compute the barycentric
    /// coordinates `λ = (1 − Σξ, ξ)`; if the inside test holds the point is found, else
    /// move to the neighbour across the face of the most negative `λ_i` (the face whose
    /// plane separates the cell from `x` the most; ties go to the lowest `i`), at most
    /// `max_steps` times. Allocates nothing. `start` out of range gives
    /// [`Walk::Exhausted`].
    pub fn walk(&self, start: usize, x: &Point3<f64>, max_steps: usize) -> Walk {
        let npc = self.mesh.dim().nodes_per_cell();
        if start >= self.maps.len() {
            return Walk::Exhausted;
        }
        let mut c = start;
        let mut steps = 0;
        loop {
            let xi = self.reference_coords(c, x);
            if self.inside(&xi) {
                return Walk::Found {
                    location: Location { cell: c, xi },
                    steps,
                };
            }
            if steps == max_steps {
                return Walk::Exhausted;
            }
            let lambda0 = 1.0 - xi[..npc - 1].iter().sum::<f64>();
            let (mut face, mut least) = (0, lambda0);
            for (k, &l) in xi[..npc - 1].iter().enumerate() {
                if l < least {
                    face = k + 1;
                    least = l;
                }
            }
            let next = self.neighbours[c * npc + face];
            if next == NO_NEIGHBOUR {
                return Walk::Boundary;
            }
            c = next;
            steps += 1;
        }
    }

    /// Locates every point of `points` once (in parallel), for repeated evaluation.
    pub fn cache(&self, points: &[Point3<f64>]) -> PointCache {
        let locations = points.par_iter().map(|p| self.locate(p)).collect();
        PointCache { locations }
    }
}

fn build(
    boxes: &[Aabb],
    order: &mut [usize],
    start: usize,
    end: usize,
    nodes: &mut Vec<Node>,
) -> usize {
    let mut bb = Aabb::empty();
    for &c in &order[start..end] {
        bb.grow(&boxes[c]);
    }
    let me = nodes.len();
    if end - start <= LEAF {
        nodes.push(Node::Leaf { start, end, bb });
        return me;
    }
    nodes.push(Node::Leaf { start, end, bb });
    let axis = (0..3)
        .max_by(|&a, &b| (bb.hi[a] - bb.lo[a]).total_cmp(&(bb.hi[b] - bb.lo[b])))
        .unwrap_or(0);
    let mid = (start + end) / 2;
    let centre = |c: usize| boxes[c].lo[axis] + boxes[c].hi[axis];
    order[start..end].select_nth_unstable_by(mid - start, |&a, &b| {
        centre(a).total_cmp(&centre(b)).then(a.cmp(&b))
    });
    let left = build(boxes, order, start, mid, nodes);
    let right = build(boxes, order, mid, end, nodes);
    nodes[me] = Node::Inner { left, right, bb };
    me
}

/// The locations of a fixed set of points (see [`Locator::cache`]).
#[derive(Debug, Clone, PartialEq)]
pub struct PointCache {
    /// One entry per point; `None` for a point outside the mesh.
    pub locations: Vec<Option<Location>>,
}

impl PointCache {
    /// Number of points.
    pub fn len(&self) -> usize {
        self.locations.len()
    }
    /// Whether there are no points.
    pub fn is_empty(&self) -> bool {
        self.locations.is_empty()
    }
}

/// A finite-element function `u_h = Σ u_i φ_i` with a locator, usable as a
/// [`ScalarField`] (constant in time). Outside the mesh its value is `outside`
/// (NaN unless set): a caller that may sample outside sets a far-field value.
#[derive(Debug, Clone)]
pub struct FeFunction {
    space: Arc<FunctionSpace>,
    locator: Arc<Locator>,
    values: Vec<f64>,
    outside: f64,
}

impl FeFunction {
    /// `values` are the DOF values on `space`; `locator` must index `space`'s mesh.
    pub fn new(
        space: Arc<FunctionSpace>,
        locator: Arc<Locator>,
        values: Vec<f64>,
    ) -> Result<FeFunction> {
        check_len(&space, "values", values.len())?;
        Ok(FeFunction {
            space,
            locator,
            values,
            outside: f64::NAN,
        })
    }
    /// The same function with value `v` outside the mesh.
    pub fn with_outside(mut self, v: f64) -> FeFunction {
        self.outside = v;
        self
    }
    /// DOF values.
    pub fn values_vec(&self) -> &[f64] {
        &self.values
    }
    /// The space.
    pub fn space(&self) -> &Arc<FunctionSpace> {
        &self.space
    }
    /// The locator.
    pub fn locator(&self) -> &Arc<Locator> {
        &self.locator
    }
    /// The value at a known location.
    pub fn value_at(&self, loc: &Location) -> f64 {
        eval_at(&self.space, &self.values, loc)
    }
    /// The values at cached points into `out` (parallel, no search).
    pub fn values_cached(&self, cache: &PointCache, out: &mut [f64]) {
        out.par_iter_mut()
            .zip(&cache.locations)
            .for_each(|(o, l)| *o = l.as_ref().map_or(self.outside, |l| self.value_at(l)));
    }
    /// The gradient at `x`, 1/m times the unit of the values (`None` outside).
    pub fn gradient(&self, x: &Point3<f64>) -> Option<Vector3<f64>> {
        let loc = self.locator.locate(x)?;
        let el = self.space.element();
        let n = el.n_basis();
        let mut g = vec![[0.0; 3]; n];
        el.gradients(&loc.xi, &mut g);
        let it = self.space.geometry(loc.cell).inv_transpose;
        let dofs = self.space.cell_dofs(loc.cell);
        let mut out = Vector3::zeros();
        for i in 0..n {
            out += self.values[dofs[i]] * (it * Vector3::new(g[i][0], g[i][1], g[i][2]));
        }
        Some(out)
    }
}

/// `Σ u[dofs_i] φ_i(ξ)` at a location.
pub fn eval_at(space: &FunctionSpace, u: &[f64], loc: &Location) -> f64 {
    let el = space.element();
    let mut phi = [0.0; 10];
    el.values(&loc.xi, &mut phi);
    let dofs = space.cell_dofs(loc.cell);
    dofs.iter().zip(&phi).map(|(&d, p)| u[d] * p).sum()
}

impl LocatedField for FeFunction {
    fn locator(&self) -> &Arc<Locator> {
        &self.locator
    }
    /// The value at `loc` (the outside value for a cell out of range).
    fn value_at_location(&self, loc: &Location, _t: f64) -> f64 {
        if loc.cell < self.space.mesh().n_cells() {
            self.value_at(loc)
        } else {
            self.outside
        }
    }
    fn outside_value(&self) -> f64 {
        self.outside
    }
}

impl ScalarField for FeFunction {
    fn value(&self, x: &Point3<f64>, _t: f64) -> f64 {
        self.locator
            .locate(x)
            .map_or(self.outside, |l| self.value_at(&l))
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
    use crate::element::Order;
    use crate::generate::cuboid;

    #[test]
    fn p2_interpolates_a_quadratic_exactly_at_located_points() {
        let mesh = Arc::new(cuboid([0.0; 3], [1.0, 0.5, 0.25], [4, 3, 2], None).unwrap());
        let space = Arc::new(FunctionSpace::new(mesh.clone(), Order::P2));
        let loc = Arc::new(Locator::new(mesh));
        let f = |p: &Point3<f64>| 1.0 + p.x * p.y - 2.0 * p.z * p.z + p.x;
        let u = FeFunction::new(space.clone(), loc.clone(), space.interpolate(f)).unwrap();
        let pts: Vec<Point3<f64>> = (0..50)
            .map(|i| {
                let s = i as f64 / 49.0;
                Point3::new(s, 0.5 * (1.0 - s) * s * 4.0 * 0.99, 0.25 * s)
            })
            .collect();
        let cache = loc.cache(&pts);
        let mut out = vec![0.0; pts.len()];
        u.values_cached(&cache, &mut out);
        for (p, v) in pts.iter().zip(&out) {
            assert!((v - f(p)).abs() < 1e-12, "{p:?}: {v} vs {}", f(p));
            assert!((u.value(p, 0.0) - f(p)).abs() < 1e-12);
        }
        assert!(u.value(&Point3::new(2.0, 0.0, 0.0), 0.0).is_nan());
        let g = u.gradient(&Point3::new(0.3, 0.2, 0.1)).unwrap();
        // ∇f = (y + 1, x, −4z)
        assert!((g - Vector3::new(1.2, 0.3, -0.4)).norm() < 1e-12);
    }
}
