//! Location of points that move a little between queries: the bond contact points of a
//! DEM specimen, sampled in a temperature field every DEM cycle.
//!
//! [`MovingPoints`] keeps, for every point, the cell that contained it at the last
//! [`MovingPoints::update`] and its reference coordinates there. The next update starts
//! from that cell:
//!
//! 1. **Bounds.** A point outside the mesh's bounding box is outside the mesh (no search).
//! 2. **Walk** ([`Locator::walk`]). In the current cell compute the barycentric
//!    coordinates `λ = (1 − Σξ, ξ)`, `ξ = J^{−1}(x − x0)`. If the inside test of the
//!    tree search holds (all `ξ_k ≥ −1e-10`, `Σξ ≤ 1 + 1e-10`), the point is found; else
//!    step to the neighbour across the face of the most negative `λ_i` (face `i` is
//!    opposite vertex `i`; the neighbour table is built once by [`Locator::new`]). At
//!    most [`MovingPoints::max_steps`] steps.
//! 3. **Fallback.** If the walk reaches a boundary face (the point left the mesh, or the
//!    mesh is not convex) or runs out of steps (the point jumped many cells), the tree
//!    search [`Locator::locate`] decides; `None` marks the point outside, and the field's
//!    outside value is returned for it. A point with no previous cell (the first update,
//!    or a point appended since) goes to the tree search directly.
//!
//! Invariants:
//! - A located point's cell passes the same inside test as the tree search with the same
//!   arithmetic, so its coordinates are bitwise those [`Locator::locate`] gives for that
//!   cell; for a point strictly inside one cell, walk and tree search give the same cell
//!   and the same bits. A point on a shared face (within the tolerance) may be given
//!   either cell: both are valid, and a continuous field has the same value there to
//!   rounding.
//! - The previous cell is only a starting guess: any guess, however far, gives a correct
//!   answer (by the walk, or by the fallback), so the result never depends on the history
//!   except on shared faces as above.
//! - Each point is located alone into its own slot, so splitting the points over rayon
//!   work items of [`MovingPoints::chunk_len`] points gives the same bits for any thread
//!   count; the counters of [`WalkStats`] are integer sums.
//! - Neither path allocates per point: the walk needs a few scalars, the tree search a
//!   fixed-size node stack.
//!
//! Cost: a point that stays in its cell costs one 3×3 inverse-map product (the same as
//! a cached evaluation) plus the field's evaluation; each cell crossed adds one more.
//! Points moving micrometres per cycle in centimetre cells cross a face on a small
//! fraction of cycles, so the update is `O(1)` per point against the tree search's
//! `O(log n)` with its scattered memory reads. What remains is memory traffic: each
//! point reads its cell's inverse map and DOFs. Points stored in random order miss the
//! cache on every read; points stored in spatial order (sorted once by cell or Morton
//! key, as a coupling can order its contact list) hit it. The `field-sampling-moving`
//! benchmark (10⁶ points moving ±5 µm per cycle in 1.2·10⁵ tetrahedra, one thread, on a
//! shared machine with other builds running) measured 0.6 µs per point per cycle in
//! random order against 3.0 µs for the tree search, and 0.11 µs in Morton order; no
//! point needed the fallback.
//!
//! Evaluation goes through one place, [`MovingPoints::values`], for every field that
//! implements [`LocatedField`] (a field with a [`Locator`] and a value at a
//! [`Location`]); [`crate::ScalarField::values_tracked`] is the object-safe entry point
//! that fields with a locator override by [`MovingPoints::sample`].

use crate::error::{FemError, Result};
use crate::locate::{Location, Locator, Walk};
use nalgebra::{Point3, Vector3};
use rayon::prelude::*;
use std::sync::Arc;

/// Default step bound of the walk: points moving micrometres per cycle cross at most one
/// or two faces; a longer walk is a jump, for which the tree search is cheaper.
pub const DEFAULT_MAX_STEPS: usize = 16;
/// Default points per parallel work item.
pub const DEFAULT_CHUNK: usize = 4096;

/// A field that is evaluated at located points: the fields of the crate with a
/// [`Locator`] (finite-element functions, cell fields, temperature histories).
pub trait LocatedField: Send + Sync {
    /// The locator of the mesh carrying the field.
    fn locator(&self) -> &Arc<Locator>;
    /// The value at a location of that locator at time `t` (s).
    fn value_at_location(&self, loc: &Location, t: f64) -> f64;
    /// The value returned for a point outside the mesh.
    fn outside_value(&self) -> f64;
    /// The mesh point of a sampling point (identity unless the field is sampled through
    /// an embedding, as a 2D cell field sampled in 3D).
    fn mesh_point(&self, x: &Point3<f64>) -> Point3<f64> {
        *x
    }
}

/// The state of one point: its last cell (a start guess even when the point is outside)
/// and, when inside, its reference coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Slot {
    /// Last cell found, `usize::MAX` if none yet.
    cell: usize,
    xi: [f64; 3],
    inside: bool,
}

const NONE: Slot = Slot {
    cell: usize::MAX,
    xi: [0.0; 3],
    inside: false,
};

/// What one update did, summed over the points.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct WalkStats {
    /// Points updated.
    pub points: usize,
    /// Points found by the walk from their previous cell.
    pub walked: usize,
    /// Neighbour steps made by the walks.
    pub steps: usize,
    /// Points whose walk failed (boundary face or step bound) and were searched in the
    /// tree.
    pub fallbacks: usize,
    /// Points with no previous cell, searched in the tree.
    pub searched: usize,
    /// Points found outside the mesh.
    pub outside: usize,
}

impl WalkStats {
    fn plus(mut self, o: WalkStats) -> WalkStats {
        self.points += o.points;
        self.walked += o.walked;
        self.steps += o.steps;
        self.fallbacks += o.fallbacks;
        self.searched += o.searched;
        self.outside += o.outside;
        self
    }
}

/// The locations of a set of moving points in one mesh, updated by walking from the
/// previous cell (module docs).
#[derive(Debug, Clone)]
pub struct MovingPoints {
    locator: Option<Arc<Locator>>,
    slots: Vec<Slot>,
    max_steps: usize,
    chunk: usize,
    last: WalkStats,
}

impl Default for MovingPoints {
    fn default() -> MovingPoints {
        MovingPoints::new()
    }
}

impl MovingPoints {
    /// An empty set: no points, no locator yet; the step bound [`DEFAULT_MAX_STEPS`] and
    /// work items of [`DEFAULT_CHUNK`] points.
    pub fn new() -> MovingPoints {
        MovingPoints {
            locator: None,
            slots: Vec::new(),
            max_steps: DEFAULT_MAX_STEPS,
            chunk: DEFAULT_CHUNK,
            last: WalkStats::default(),
        }
    }
    /// The same set with walks of at most `n` steps (0: the tree search always decides
    /// when the previous cell no longer contains the point).
    pub fn with_max_steps(mut self, n: usize) -> MovingPoints {
        self.max_steps = n;
        self
    }
    /// The same set split into work items of `n` points (at least 1). Results do not
    /// depend on it (module docs); only how the work spreads over threads does.
    pub fn with_chunk_len(mut self, n: usize) -> MovingPoints {
        self.chunk = n.max(1);
        self
    }
    /// The step bound of the walk.
    pub fn max_steps(&self) -> usize {
        self.max_steps
    }
    /// Points per parallel work item.
    pub fn chunk_len(&self) -> usize {
        self.chunk
    }
    /// Number of points.
    pub fn len(&self) -> usize {
        self.slots.len()
    }
    /// Whether there are no points.
    pub fn is_empty(&self) -> bool {
        self.slots.is_empty()
    }
    /// The locator of the last update.
    pub fn locator(&self) -> Option<&Arc<Locator>> {
        self.locator.as_ref()
    }
    /// The location of point `i` at the last update, `None` outside the mesh or for `i`
    /// out of range.
    pub fn location(&self, i: usize) -> Option<Location> {
        let s = self.slots.get(i)?;
        s.inside.then_some(Location {
            cell: s.cell,
            xi: s.xi,
        })
    }
    /// The counters of the last update.
    pub fn last_stats(&self) -> WalkStats {
        self.last
    }

    /// Relocates every point of `points` in `locator`'s mesh, walking from each point's
    /// previous cell. Point `i` continues slot `i`; slots are added or dropped to match
    /// `points.len()`. A locator other than the previous one (not the same `Arc`)
    /// discards the previous cells.
    pub fn update(&mut self, locator: &Arc<Locator>, points: &[Point3<f64>]) -> WalkStats {
        self.update_mapped(locator, points, |x| *x)
    }

    /// [`MovingPoints::update`] for the points `x − shift`: the points in the frame of a
    /// field carried rigidly by `shift` (m), as [`crate::Moving`] does.
    pub fn update_shifted(
        &mut self,
        locator: &Arc<Locator>,
        points: &[Point3<f64>],
        shift: &Vector3<f64>,
    ) -> WalkStats {
        self.update_mapped(locator, points, |x| Point3::from(x.coords - shift))
    }

    /// [`MovingPoints::update`] for the points `map(x)`.
    pub fn update_mapped<M>(
        &mut self,
        locator: &Arc<Locator>,
        points: &[Point3<f64>],
        map: M,
    ) -> WalkStats
    where
        M: Fn(&Point3<f64>) -> Point3<f64> + Sync,
    {
        self.rebind(locator, points.len());
        let max_steps = self.max_steps;
        let per_item: Vec<WalkStats> = self
            .slots
            .par_chunks_mut(self.chunk)
            .zip(points.par_chunks(self.chunk))
            .map(|(slots, xs)| {
                let mut st = WalkStats::default();
                for (slot, x) in slots.iter_mut().zip(xs) {
                    relocate(locator, slot, &map(x), max_steps, &mut st);
                }
                st
            })
            .collect();
        self.last = per_item
            .into_iter()
            .fold(WalkStats::default(), WalkStats::plus);
        self.last
    }

    /// The values of `field` at the points of the last update, time `t` (s), into `out`
    /// (entry `i` for point `i`; entries beyond the shorter of the two untouched). The
    /// one evaluation loop of every [`LocatedField`]. Errors if the last update used a
    /// locator other than the field's (the cells would index another mesh).
    pub fn values<F: LocatedField + ?Sized>(
        &self,
        field: &F,
        t: f64,
        out: &mut [f64],
    ) -> Result<()> {
        let same = self
            .locator
            .as_ref()
            .is_some_and(|l| Arc::ptr_eq(l, field.locator()));
        if !same && !self.slots.is_empty() {
            return Err(FemError::InvalidParameter {
                field: "moving points locator",
                value: self.slots.len() as f64,
                reason: "the points were located with another locator than the field's",
            });
        }
        let outside = field.outside_value();
        out.par_chunks_mut(self.chunk)
            .zip(self.slots.par_chunks(self.chunk))
            .for_each(|(o, s)| {
                for (o, s) in o.iter_mut().zip(s) {
                    *o = evaluate(field, s, outside, t);
                }
            });
        Ok(())
    }

    /// Updates with the points `field.mesh_point(x − shift)` in `field`'s locator, then
    /// writes the field's values at time `t` into `out`: what
    /// [`crate::ScalarField::values_tracked`] does for a [`LocatedField`].
    pub fn sample<F: LocatedField + ?Sized>(
        &mut self,
        field: &F,
        points: &[Point3<f64>],
        shift: &Vector3<f64>,
        t: f64,
        out: &mut [f64],
    ) -> WalkStats {
        let locator = field.locator();
        if out.len() < points.len() {
            // every point is relocated even when fewer values are asked for
            let stats = self.update_mapped(locator, points, |x| {
                field.mesh_point(&Point3::from(x.coords - shift))
            });
            // the update just used the field's own locator, so the check cannot fail
            let _ = self.values(field, t, out);
            return stats;
        }
        // one pass: each point is relocated and evaluated while its slot and cell are in
        // cache (the same result as `update_mapped` then `values`)
        self.rebind(locator, points.len());
        let (max_steps, outside) = (self.max_steps, field.outside_value());
        let per_item: Vec<WalkStats> = self
            .slots
            .par_chunks_mut(self.chunk)
            .zip(points.par_chunks(self.chunk))
            .zip(out.par_chunks_mut(self.chunk))
            .map(|((slots, xs), o)| {
                let mut st = WalkStats::default();
                for ((slot, x), o) in slots.iter_mut().zip(xs).zip(o.iter_mut()) {
                    let y = field.mesh_point(&Point3::from(x.coords - shift));
                    relocate(locator, slot, &y, max_steps, &mut st);
                    *o = evaluate(field, slot, outside, t);
                }
                st
            })
            .collect();
        self.last = per_item
            .into_iter()
            .fold(WalkStats::default(), WalkStats::plus);
        self.last
    }

    /// Adopts `locator` (discarding the cells if it is another one) and sizes the slots.
    fn rebind(&mut self, locator: &Arc<Locator>, n: usize) {
        let same = self
            .locator
            .as_ref()
            .is_some_and(|l| Arc::ptr_eq(l, locator));
        if !same {
            self.slots.clear();
            self.locator = Some(locator.clone());
        }
        self.slots.resize(n, NONE);
    }
}

/// The value of `field` for one slot: the one evaluation of every batched path.
#[inline]
fn evaluate<F: LocatedField + ?Sized>(field: &F, s: &Slot, outside: f64, t: f64) -> f64 {
    if s.inside {
        field.value_at_location(
            &Location {
                cell: s.cell,
                xi: s.xi,
            },
            t,
        )
    } else {
        outside
    }
}

/// Relocates one point: bounds, walk from the previous cell, tree search as fallback.
#[inline]
fn relocate(loc: &Locator, slot: &mut Slot, x: &Point3<f64>, max_steps: usize, st: &mut WalkStats) {
    st.points += 1;
    if !loc.in_bounds(x) {
        slot.inside = false;
        st.outside += 1;
        return;
    }
    if slot.cell != usize::MAX {
        match loc.walk(slot.cell, x, max_steps) {
            Walk::Found { location, steps } => {
                st.walked += 1;
                st.steps += steps;
                *slot = Slot {
                    cell: location.cell,
                    xi: location.xi,
                    inside: true,
                };
                return;
            }
            Walk::Boundary | Walk::Exhausted => st.fallbacks += 1,
        }
    } else {
        st.searched += 1;
    }
    match loc.locate(x) {
        Some(l) => {
            *slot = Slot {
                cell: l.cell,
                xi: l.xi,
                inside: true,
            }
        }
        None => {
            // keep the previous cell as the start guess for when the point returns
            slot.inside = false;
            st.outside += 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cell_field::{CellField, Embedding};
    use crate::element::Order;
    use crate::field::{Moving, ScalarField};
    use crate::generate::{cuboid, rectangle};
    use crate::locate::FeFunction;
    use crate::mesh::{Dim, Mesh};
    use crate::space::FunctionSpace;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn square() -> Arc<Mesh> {
        Arc::new(rectangle([0.0, 0.0], [1.0, 0.7], [13, 9], None).unwrap())
    }
    fn slab() -> Arc<Mesh> {
        Arc::new(cuboid([0.0; 3], [1.0, 0.8, 0.3], [7, 6, 3], None).unwrap())
    }
    fn random_points(rng: &mut ChaCha8Rng, hi: [f64; 3], n: usize) -> Vec<Point3<f64>> {
        (0..n)
            .map(|_| {
                Point3::new(
                    rng.random_range(0.0..hi[0]),
                    rng.random_range(0.0..hi[1]),
                    if hi[2] > 0.0 {
                        rng.random_range(0.0..hi[2])
                    } else {
                        0.0
                    },
                )
            })
            .collect()
    }

    #[test]
    fn walk_from_a_far_cell_lands_where_the_tree_search_does() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        for (mesh, hi) in [(square(), [1.0, 0.7, 0.0]), (slab(), [1.0, 0.8, 0.3])] {
            let loc = Locator::new(mesh.clone());
            let nc = mesh.n_cells();
            let mut max_steps = 0;
            for x in random_points(&mut rng, hi, 400) {
                let want = loc.locate(&x).expect("inside the box mesh");
                // start from a random cell, mostly far from the point
                let start = rng.random_range(0..nc);
                match loc.walk(start, &x, 10 * nc) {
                    Walk::Found { location, steps } => {
                        // the same cell passes the same inside test with the same
                        // arithmetic: bitwise the same coordinates
                        assert_eq!(location, want, "{x:?} from cell {start}");
                        max_steps = max_steps.max(steps);
                    }
                    other => panic!("{x:?} from cell {start}: {other:?}"),
                }
            }
            // the walks crossed the mesh, not just the start cell
            assert!(max_steps >= 5, "{:?}: longest walk {max_steps}", mesh.dim());
        }
    }

    #[test]
    fn neighbour_table_is_symmetric_and_counts_the_boundary() {
        for mesh in [square(), slab()] {
            let loc = Locator::new(mesh.clone());
            let npc = mesh.dim().nodes_per_cell();
            let mut boundary = 0;
            for c in 0..mesh.n_cells() {
                for f in 0..npc {
                    match loc.neighbour(c, f) {
                        Some(n) => assert!((0..npc).any(|g| loc.neighbour(n, g) == Some(c))),
                        None => boundary += 1,
                    }
                }
            }
            // boundary faces: 2·(13 + 9) edges; 2 triangles per rectangle face of the box
            let want = match mesh.dim() {
                Dim::Two => 2 * (13 + 9),
                Dim::Three => 2 * 2 * (7 * 6 + 6 * 3 + 7 * 3),
            };
            assert_eq!(boundary, want);
            assert_eq!(loc.neighbour(0, npc), None);
            assert_eq!(loc.neighbour(usize::MAX, 0), None);
        }
    }

    /// An L-shaped mesh: the square [0, 2]² of 4 × 4 cells without its upper-right
    /// quadrant (not convex: its bounding box contains points outside it).
    fn l_shape() -> Arc<Mesh> {
        let sq = rectangle([0.0, 0.0], [2.0, 2.0], [4, 4], None).unwrap();
        let keep: Vec<usize> = (0..sq.n_cells())
            .filter(|&c| {
                let g = sq
                    .cell(c)
                    .iter()
                    .fold(Point3::origin(), |a, &v| a + sq.nodes()[v].coords / 3.0);
                !(g.x > 1.0 && g.y > 1.0)
            })
            .collect();
        let mut index = vec![usize::MAX; sq.n_nodes()];
        let mut nodes = Vec::new();
        let mut cells = Vec::new();
        for &c in &keep {
            for &v in sq.cell(c) {
                if index[v] == usize::MAX {
                    index[v] = nodes.len();
                    nodes.push(sq.nodes()[v]);
                }
                cells.push(index[v]);
            }
        }
        Arc::new(Mesh::new(Dim::Two, nodes, cells, vec![0; keep.len()], vec![], vec![]).unwrap())
    }

    #[test]
    fn points_leaving_the_mesh_get_the_outside_value() {
        let mesh = l_shape();
        let space = Arc::new(FunctionSpace::new(mesh.clone(), Order::P1));
        let loc = Arc::new(Locator::new(mesh));
        let f = |p: &Point3<f64>| 3.0 + p.x - 2.0 * p.y;
        let u = FeFunction::new(space.clone(), loc.clone(), space.interpolate(f))
            .unwrap()
            .with_outside(-7.0);
        let start = [
            Point3::new(0.5, 1.5, 0.0),
            Point3::new(1.5, 0.5, 0.0),
            Point3::new(1.9, 0.3, 0.0),
        ];
        let mut cache = MovingPoints::new();
        let mut out = [0.0; 3];
        u.values_tracked(&mut cache, &start, &Vector3::zeros(), 0.0, &mut out);
        assert_eq!(cache.last_stats().searched, 3);
        for (o, p) in out.iter().zip(&start) {
            // P1 interpolates a linear function exactly, to rounding
            assert!((o - f(p)).abs() < 1e-13, "{p:?}: {o}");
        }
        // into the notch (inside the bounding box, outside the mesh), beyond x = 2, and
        // from one arm of the L to the other around the notch
        let moved = [
            Point3::new(1.5, 1.5, 0.0),
            Point3::new(2.5, 0.5, 0.0),
            Point3::new(0.3, 1.9, 0.0),
        ];
        u.values_tracked(&mut cache, &moved, &Vector3::zeros(), 0.0, &mut out);
        assert_eq!(out[0], -7.0);
        assert_eq!(out[1], -7.0);
        assert!((out[2] - f(&moved[2])).abs() < 1e-13, "{}", out[2]);
        let st = cache.last_stats();
        assert_eq!(st.outside, 2);
        // the notch point walks to the notch's boundary and the tree search says outside
        assert!(st.fallbacks >= 1, "{st:?}");
        assert_eq!(cache.location(0), None);
        assert_eq!(cache.location(2), loc.locate(&moved[2]));
        // and back inside: found again
        u.values_tracked(&mut cache, &start, &Vector3::zeros(), 0.0, &mut out);
        assert!((out[0] - f(&start[0])).abs() < 1e-13);
        assert_eq!(cache.last_stats().outside, 0);
    }

    #[test]
    fn jumps_across_many_cells_fall_back_to_the_tree_search() {
        let mesh = slab();
        let loc = Arc::new(Locator::new(mesh));
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let a = random_points(&mut rng, [1.0, 0.8, 0.3], 300);
        // every point jumps to an unrelated place, most of them many cells away
        let b = random_points(&mut rng, [1.0, 0.8, 0.3], 300);
        let mut cache = MovingPoints::new().with_max_steps(2);
        cache.update(&loc, &a);
        let st = cache.update(&loc, &b);
        assert!(st.fallbacks > 100, "{st:?}");
        assert_eq!(st.walked + st.fallbacks, 300);
        for (i, x) in b.iter().enumerate() {
            assert_eq!(cache.location(i), loc.locate(x), "point {i}");
        }
        // with an unbounded walk no point needs the fallback in a convex mesh
        let mut long = MovingPoints::new().with_max_steps(usize::MAX);
        long.update(&loc, &a);
        let st = long.update(&loc, &b);
        assert_eq!(st.fallbacks, 0, "{st:?}");
        for (i, x) in b.iter().enumerate() {
            assert_eq!(long.location(i), loc.locate(x), "point {i}");
        }
    }

    #[test]
    fn tracked_values_match_pointwise_values_bitwise() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let mesh = slab();
        let loc = Arc::new(Locator::new(mesh.clone()));
        for order in [Order::P1, Order::P2] {
            let space = Arc::new(FunctionSpace::new(mesh.clone(), order));
            let vals = space.interpolate(|p| (3.0 * p.x).sin() + p.y * p.z);
            let u = FeFunction::new(space, loc.clone(), vals)
                .unwrap()
                .with_outside(20.0);
            // a coil-like rigid motion: the field moves along x at 0.01 m/s
            let m = Moving::new(
                u.clone(),
                Vector3::new(0.01, 0.0, 0.0),
                Point3::new(-0.05, 0.0, 0.0),
            );
            let mut pts = random_points(&mut rng, [1.0, 0.8, 0.3], 500);
            let mut cache = MovingPoints::new();
            let mut mcache = MovingPoints::new();
            let mut out = vec![0.0; pts.len()];
            for cycle in 0..5 {
                let t = 2.0 * cycle as f64;
                u.values_tracked(&mut cache, &pts, &Vector3::zeros(), t, &mut out);
                for (x, o) in pts.iter().zip(&out) {
                    assert_eq!(o.to_bits(), u.value(x, t).to_bits(), "{x:?}");
                }
                let d: &dyn ScalarField = &m;
                d.values_tracked(&mut mcache, &pts, &Vector3::zeros(), t, &mut out);
                for (x, o) in pts.iter().zip(&out) {
                    assert_eq!(o.to_bits(), m.value(x, t).to_bits(), "{x:?} at {t}");
                }
                for p in &mut pts {
                    p.coords += Vector3::new(
                        rng.random_range(-0.02..0.02),
                        rng.random_range(-0.02..0.02),
                        rng.random_range(-0.02..0.02),
                    );
                }
            }
            // the field moved by 0.08 m: points near x = 0 left it
            assert!(out.contains(&20.0));
        }
        // a 2D cell field revolved about z and moved: the embedding applies after the shift
        let rz = Arc::new(rectangle([0.0, -0.5], [1.0, 0.0], [8, 4], None).unwrap());
        let cl = Arc::new(Locator::new(rz.clone()));
        let cf = CellField::new(cl, (0..rz.n_cells()).map(|c| c as f64).collect())
            .unwrap()
            .with_embedding(Embedding::RevolveZ)
            .unwrap();
        let m = Moving::new(cf, Vector3::new(0.0, 0.02, 0.0), Point3::origin());
        let pts: Vec<Point3<f64>> = (0..300)
            .map(|_| {
                Point3::new(
                    rng.random_range(-0.8..0.8),
                    rng.random_range(-0.8..0.8),
                    rng.random_range(-0.6..0.1),
                )
            })
            .collect();
        let mut cache = MovingPoints::new();
        let mut out = vec![0.0; pts.len()];
        for t in [0.0, 1.0, 5.0] {
            m.values_tracked(&mut cache, &pts, &Vector3::zeros(), t, &mut out);
            for (x, o) in pts.iter().zip(&out) {
                assert_eq!(o.to_bits(), m.value(x, t).to_bits(), "{x:?} at {t}");
            }
        }
    }

    #[test]
    fn values_refuse_a_cache_of_another_locator() {
        let mesh = square();
        let a = Arc::new(Locator::new(mesh.clone()));
        let b = Arc::new(Locator::new(mesh.clone()));
        let space = Arc::new(FunctionSpace::new(mesh, Order::P1));
        let u = FeFunction::new(space.clone(), b, vec![1.0; space.n_dofs()]).unwrap();
        let mut cache = MovingPoints::new();
        cache.update(&a, &[Point3::new(0.5, 0.5, 0.0)]);
        let mut out = [0.0];
        let e = cache.values(&u, 0.0, &mut out).unwrap_err();
        assert!(e.to_string().contains("another locator"), "{e}");
        // through the trait the cache follows the field's locator
        u.values_tracked(
            &mut cache,
            &[Point3::new(0.5, 0.5, 0.0)],
            &Vector3::zeros(),
            0.0,
            &mut out,
        );
        assert_eq!(out[0], 1.0);
    }

    fn bits(cache: &MovingPoints) -> Vec<u64> {
        (0..cache.len())
            .flat_map(|i| match cache.location(i) {
                Some(l) => [
                    l.cell as u64,
                    l.xi[0].to_bits(),
                    l.xi[1].to_bits(),
                    l.xi[2].to_bits(),
                ],
                None => [u64::MAX; 4],
            })
            .collect()
    }

    #[test]
    fn one_and_two_threads_give_identical_bits() {
        let mesh = slab();
        let loc = Arc::new(Locator::new(mesh.clone()));
        let space = Arc::new(FunctionSpace::new(mesh, Order::P1));
        let u = FeFunction::new(space.clone(), loc.clone(), space.interpolate(|p| p.x * p.y))
            .unwrap()
            .with_outside(-1.0);
        let run = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| {
                let mut rng = ChaCha8Rng::seed_from_u64(5);
                let mut pts = random_points(&mut rng, [1.0, 0.8, 0.3], 3000);
                // 3000 points in work items of 64: 47 items to spread over the threads
                let mut cache = MovingPoints::new().with_chunk_len(64);
                let mut out = vec![0.0; pts.len()];
                let mut stats = Vec::new();
                for _ in 0..4 {
                    u.values_tracked(&mut cache, &pts, &Vector3::zeros(), 0.0, &mut out);
                    stats.push(cache.last_stats());
                    for p in &mut pts {
                        p.coords += Vector3::new(
                            rng.random_range(-0.05..0.05),
                            rng.random_range(-0.05..0.05),
                            rng.random_range(-0.05..0.05),
                        );
                    }
                }
                let vals: Vec<u64> = out.iter().map(|v| v.to_bits()).collect();
                (bits(&cache), vals, stats)
            })
        };
        let (one, two) = (run(1), run(2));
        assert_eq!(one.0, two.0);
        assert_eq!(one.1, two.1);
        assert_eq!(one.2, two.2);
        // the moves crossed cells and left the slab: both paths were compared
        let last = one.2[3];
        assert!(last.steps > 0 && last.outside > 0, "{last:?}");
    }
}
