//! Mesh topology shared by every space that needs it: the oriented global edges.
//!
//! One numbering serves both the P2 Lagrange space (one DOF per edge midpoint) and the
//! Nédélec edge space (one DOF per edge): edges are numbered in the order first met
//! walking the cells in storage order and their local edges in the order of
//! [`crate::element::EDGES`]; deterministic for a given mesh. A global edge runs from
//! its lower to its higher global node index, so its orientation depends on the global
//! vertex numbers only (never on which cell is looked at); a local edge `(a, b)` of a
//! cell whose global nodes run the other way takes the sign −1.

use crate::element::{EDGES, n_edges};
use crate::mesh::Mesh;
use std::collections::HashMap;

/// The oriented global edges of a mesh: edge `i` runs from node `nodes(i).0` to
/// `nodes(i).1` (lower index first), numbered in the order first met walking the cells.
#[derive(Debug, Clone)]
pub struct EdgeMap {
    edges: Vec<(usize, usize)>,
    index: HashMap<(usize, usize), usize>,
    cell_edges: Vec<usize>,
    cell_signs: Vec<f64>,
    per_cell: usize,
}

impl EdgeMap {
    /// The edges of `mesh`.
    pub fn new(mesh: &Mesh) -> EdgeMap {
        let d = mesh.dim().n();
        let per_cell = n_edges(d);
        let mut index: HashMap<(usize, usize), usize> = HashMap::new();
        let mut edges = Vec::new();
        let mut cell_edges = Vec::with_capacity(mesh.n_cells() * per_cell);
        let mut cell_signs = Vec::with_capacity(mesh.n_cells() * per_cell);
        for c in 0..mesh.n_cells() {
            let v = mesh.cell(c);
            for &(a, b) in &EDGES[..per_cell] {
                let (va, vb) = (v[a], v[b]);
                let key = (va.min(vb), va.max(vb));
                let next = edges.len();
                let id = *index.entry(key).or_insert_with(|| {
                    edges.push(key);
                    next
                });
                cell_edges.push(id);
                cell_signs.push(if va < vb { 1.0 } else { -1.0 });
            }
        }
        EdgeMap {
            edges,
            index,
            cell_edges,
            cell_signs,
            per_cell,
        }
    }
    /// Number of edges.
    pub fn n_edges(&self) -> usize {
        self.edges.len()
    }
    /// The end nodes of edge `i`, lower index first.
    pub fn nodes(&self, i: usize) -> (usize, usize) {
        self.edges[i]
    }
    /// The edge joining nodes `a` and `b` (either order), if the mesh has it.
    pub fn find(&self, a: usize, b: usize) -> Option<usize> {
        self.index.get(&(a.min(b), a.max(b))).copied()
    }
    /// Edges per cell (3 or 6).
    pub fn per_cell(&self) -> usize {
        self.per_cell
    }
    /// Global edges of cell `c`, in local edge order.
    pub fn cell_edges(&self, c: usize) -> &[usize] {
        &self.cell_edges[c * self.per_cell..(c + 1) * self.per_cell]
    }
    /// Orientation signs (±1) of the local edges of cell `c` against the global ones.
    pub fn cell_signs(&self, c: usize) -> &[f64] {
        &self.cell_signs[c * self.per_cell..(c + 1) * self.per_cell]
    }
    /// The edges of the tagged facets with boundary tag `tag`, sorted, without repeats.
    pub fn facet_edges(&self, mesh: &Mesh, tag: u32) -> Vec<usize> {
        let nfe = n_edges(mesh.dim().n() - 1);
        let mut out: Vec<usize> = mesh
            .facets_with_tag(tag)
            .flat_map(|f| {
                let v = mesh.facet(f);
                EDGES[..nfe]
                    .iter()
                    .filter_map(|&(a, b)| self.find(v[a], v[b]))
                    .collect::<Vec<_>>()
            })
            .collect();
        out.sort_unstable();
        out.dedup();
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generate::cuboid;

    #[test]
    fn edges_are_oriented_by_global_numbers_and_counted_by_euler() {
        let mesh = cuboid([0.0; 3], [1.0; 3], [2, 3, 1], None).unwrap();
        let e = EdgeMap::new(&mesh);
        // Euler for a ball: V − E + F − T = 1, and 4T = 2F − F_boundary; the Kuhn
        // split of an nx×ny×nz box has E = grid edges + face diagonals + body diagonals
        let (nx, ny, nz) = (2usize, 3usize, 1usize);
        let grid = nx * (ny + 1) * (nz + 1) + ny * (nx + 1) * (nz + 1) + nz * (nx + 1) * (ny + 1);
        let faces = nx * ny * (nz + 1) + ny * nz * (nx + 1) + nx * nz * (ny + 1);
        assert_eq!(e.n_edges(), grid + faces + nx * ny * nz);
        for c in 0..mesh.n_cells() {
            let v = mesh.cell(c);
            for (k, (&g, &s)) in e.cell_edges(c).iter().zip(e.cell_signs(c)).enumerate() {
                let (a, b) = EDGES[k];
                let (lo, hi) = e.nodes(g);
                assert!(lo < hi);
                assert_eq!(s, if v[a] < v[b] { 1.0 } else { -1.0 });
                assert_eq!(e.find(v[b], v[a]), Some(g));
            }
        }
        // the boundary of the box: every edge on a face, and no more
        let mut bd: Vec<usize> = (1..=6).flat_map(|t| e.facet_edges(&mesh, t)).collect();
        bd.sort_unstable();
        bd.dedup();
        let p = mesh.nodes();
        let on_face = |i: usize| {
            let (a, b) = e.nodes(i);
            (0..3).any(|k| {
                [0.0, 1.0]
                    .iter()
                    .any(|&w| (p[a][k] - w).abs() < 1e-12 && (p[b][k] - w).abs() < 1e-12)
            })
        };
        let want: Vec<usize> = (0..e.n_edges()).filter(|&i| on_face(i)).collect();
        assert_eq!(bd, want);
    }
}
