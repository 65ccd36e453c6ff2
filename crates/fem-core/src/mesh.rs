//! Simplicial meshes: triangles in 2D, tetrahedra in 3D, with region and boundary tags.
//!
//! A [`Mesh`] holds node coordinates (always as `Point3<f64>`; `z = 0` in 2D), cells
//! (3 node indices for a triangle, 4 for a tetrahedron), one region tag per cell (the
//! material), and tagged boundary facets (2 nodes in 2D, 3 in 3D).
//!
//! Invariants, checked by [`Mesh::new`]:
//! - every coordinate is finite, every index is in range, every node belongs to a cell;
//! - every cell has a positive signed measure: for a triangle
//!   `det[x1−x0, x2−x0] > 0`, for a tetrahedron `det[x1−x0, x2−x0, x3−x0] > 0`
//!   (counter-clockwise, right-handed); a negative one is *inverted*, one below
//!   `1e-12·h^d` (h the longest edge) is *degenerate*;
//! - every tagged facet is a face of exactly one cell (a facet that is no face, or an
//!   interior face, is a *dangling tag*).

use crate::error::{FemError, Result};
use nalgebra::{Matrix2, Matrix3, Point3};
use serde::{Deserialize, Serialize};
use std::collections::HashMap;

/// Spatial dimension of a mesh.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Dim {
    /// Triangles in the `(x, y)` plane.
    Two,
    /// Tetrahedra.
    Three,
}

impl Dim {
    /// 2 or 3.
    pub fn n(self) -> usize {
        match self {
            Dim::Two => 2,
            Dim::Three => 3,
        }
    }
    /// Nodes per cell: 3 (triangle) or 4 (tetrahedron).
    pub fn nodes_per_cell(self) -> usize {
        self.n() + 1
    }
    /// Nodes per boundary facet: 2 (edge) or 3 (triangle).
    pub fn nodes_per_facet(self) -> usize {
        self.n()
    }
}

/// A validated simplicial mesh. See the module docs for its invariants.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Mesh {
    dim: Dim,
    nodes: Vec<Point3<f64>>,
    cells: Vec<usize>,
    regions: Vec<u32>,
    facets: Vec<usize>,
    facet_tags: Vec<u32>,
    /// For each facet, the cell it bounds.
    facet_cells: Vec<usize>,
}

impl Mesh {
    /// Builds and validates a mesh.
    ///
    /// - `nodes`: coordinates in m (`z` ignored and set to 0 in 2D);
    /// - `cells`: flat node indices, `dim.nodes_per_cell()` per cell;
    /// - `regions`: one tag per cell (material of the cell);
    /// - `facets`: flat node indices of tagged boundary facets, `dim.nodes_per_facet()`
    ///   each, and `facet_tags` one tag per facet.
    pub fn new(
        dim: Dim,
        mut nodes: Vec<Point3<f64>>,
        cells: Vec<usize>,
        regions: Vec<u32>,
        facets: Vec<usize>,
        facet_tags: Vec<u32>,
    ) -> Result<Mesh> {
        let npc = dim.nodes_per_cell();
        let npf = dim.nodes_per_facet();
        if !cells.len().is_multiple_of(npc) {
            return Err(FemError::LengthMismatch {
                what: "cells (multiple of nodes per cell)",
                expected: (cells.len() / npc + 1) * npc,
                got: cells.len(),
            });
        }
        let ncell = cells.len() / npc;
        if ncell == 0 {
            return Err(FemError::InvalidMesh {
                what: "cell",
                index: 0,
                reason: "the mesh has no cells".into(),
            });
        }
        if regions.len() != ncell {
            return Err(FemError::LengthMismatch {
                what: "regions",
                expected: ncell,
                got: regions.len(),
            });
        }
        if !facets.len().is_multiple_of(npf) || facets.len() / npf != facet_tags.len() {
            return Err(FemError::LengthMismatch {
                what: "facet_tags",
                expected: facets.len() / npf,
                got: facet_tags.len(),
            });
        }
        for (i, p) in nodes.iter_mut().enumerate() {
            if dim == Dim::Two {
                p.z = 0.0;
            }
            if !(p.x.is_finite() && p.y.is_finite() && p.z.is_finite()) {
                return Err(FemError::InvalidMesh {
                    what: "node",
                    index: i,
                    reason: format!("non-finite coordinate ({}, {}, {})", p.x, p.y, p.z),
                });
            }
        }
        let nn = nodes.len();
        let mut used = vec![false; nn];
        for (c, cell) in cells.chunks(npc).enumerate() {
            for &v in cell {
                if v >= nn {
                    return Err(FemError::InvalidMesh {
                        what: "cell",
                        index: c,
                        reason: format!("node index {v} out of range (mesh has {nn} nodes)"),
                    });
                }
                used[v] = true;
            }
            let vol = signed_measure(dim, &nodes, cell);
            let h = longest_edge(&nodes, cell);
            let scale = h.powi(dim.n() as i32);
            if vol < -1e-12 * scale {
                return Err(FemError::InvalidMesh {
                    what: "cell",
                    index: c,
                    reason: format!(
                        "inverted (signed measure {vol:.3e} < 0; nodes {cell:?} must be ordered counter-clockwise / right-handed)"
                    ),
                });
            }
            if vol.abs() <= 1e-12 * scale {
                return Err(FemError::InvalidMesh {
                    what: "cell",
                    index: c,
                    reason: format!(
                        "degenerate (signed measure {vol:.3e} for longest edge {h:.3e}); nodes {cell:?}"
                    ),
                });
            }
        }
        if let Some(i) = used.iter().position(|u| !u) {
            return Err(FemError::InvalidMesh {
                what: "node",
                index: i,
                reason: "belongs to no cell".into(),
            });
        }
        // Count, for every tagged facet, the cells having it as a face: a hash of the
        // (few) boundary facets, probed with every face of every cell.
        let key = |f: &[usize]| {
            let mut k = [usize::MAX; 3];
            k[..f.len()].copy_from_slice(f);
            k[..f.len()].sort_unstable();
            k
        };
        let mut wanted: HashMap<[usize; 3], usize> = HashMap::with_capacity(facet_tags.len());
        for (i, f) in facets.chunks(npf).enumerate() {
            if let Some(&v) = f.iter().find(|&&v| v >= nn) {
                return Err(FemError::InvalidMesh {
                    what: "facet",
                    index: i,
                    reason: format!("node index {v} out of range (mesh has {nn} nodes)"),
                });
            }
            wanted.insert(key(f), i);
        }
        let mut owners = vec![(usize::MAX, 0usize); facet_tags.len()];
        if !wanted.is_empty() {
            let mut face = [0usize; 3];
            for (c, cell) in cells.chunks(npc).enumerate() {
                for skip in 0..npc {
                    let mut m = 0;
                    for (j, &v) in cell.iter().enumerate() {
                        if j != skip {
                            face[m] = v;
                            m += 1;
                        }
                    }
                    if let Some(&i) = wanted.get(&key(&face[..m])) {
                        owners[i].0 = owners[i].0.min(c);
                        owners[i].1 += 1;
                    }
                }
            }
        }
        let mut facet_cells = Vec::with_capacity(facet_tags.len());
        for (i, f) in facets.chunks(npf).enumerate() {
            match owners[i] {
                (c, 1) => facet_cells.push(c),
                (_, 0) => {
                    return Err(FemError::InvalidMesh {
                        what: "facet",
                        index: i,
                        reason: format!(
                            "dangling tag {}: facet {f:?} is not a face of any cell",
                            facet_tags[i]
                        ),
                    });
                }
                (_, n) => {
                    return Err(FemError::InvalidMesh {
                        what: "facet",
                        index: i,
                        reason: format!(
                            "dangling tag {}: facet {f:?} is an interior face shared by {n} cells",
                            facet_tags[i]
                        ),
                    });
                }
            }
        }
        Ok(Mesh {
            dim,
            nodes,
            cells,
            regions,
            facets,
            facet_tags,
            facet_cells,
        })
    }

    /// Spatial dimension.
    pub fn dim(&self) -> Dim {
        self.dim
    }
    /// Node coordinates, m.
    pub fn nodes(&self) -> &[Point3<f64>] {
        &self.nodes
    }
    /// Number of nodes.
    pub fn n_nodes(&self) -> usize {
        self.nodes.len()
    }
    /// Number of cells.
    pub fn n_cells(&self) -> usize {
        self.regions.len()
    }
    /// Node indices of cell `c`.
    pub fn cell(&self, c: usize) -> &[usize] {
        let n = self.dim.nodes_per_cell();
        &self.cells[c * n..(c + 1) * n]
    }
    /// Region (material) tag of every cell.
    pub fn regions(&self) -> &[u32] {
        &self.regions
    }
    /// Number of tagged boundary facets.
    pub fn n_facets(&self) -> usize {
        self.facet_tags.len()
    }
    /// Node indices of tagged facet `f`.
    pub fn facet(&self, f: usize) -> &[usize] {
        let n = self.dim.nodes_per_facet();
        &self.facets[f * n..(f + 1) * n]
    }
    /// Boundary tag of every facet.
    pub fn facet_tags(&self) -> &[u32] {
        &self.facet_tags
    }
    /// The cell that facet `f` bounds.
    pub fn facet_cell(&self, f: usize) -> usize {
        self.facet_cells[f]
    }
    /// The facets carrying boundary tag `tag`, in storage order.
    pub fn facets_with_tag(&self, tag: u32) -> impl Iterator<Item = usize> + '_ {
        (0..self.n_facets()).filter(move |&f| self.facet_tags[f] == tag)
    }
    /// Area (2D) or volume (3D) of cell `c`, m² or m³.
    pub fn cell_measure(&self, c: usize) -> f64 {
        let f = if self.dim == Dim::Two { 0.5 } else { 1.0 / 6.0 };
        f * signed_measure(self.dim, &self.nodes, self.cell(c))
    }
    /// Length (2D) or area (3D) of facet `f`, m or m².
    pub fn facet_measure(&self, f: usize) -> f64 {
        let v = self.facet(f);
        let p = &self.nodes;
        match self.dim {
            Dim::Two => (p[v[1]] - p[v[0]]).norm(),
            Dim::Three => 0.5 * (p[v[1]] - p[v[0]]).cross(&(p[v[2]] - p[v[0]])).norm(),
        }
    }
    /// Sum of the cell measures, m² or m³.
    pub fn measure(&self) -> f64 {
        (0..self.n_cells()).map(|c| self.cell_measure(c)).sum()
    }
    /// Longest edge of cell `c`, m (the element size `h`).
    pub fn cell_size(&self, c: usize) -> f64 {
        longest_edge(&self.nodes, self.cell(c))
    }
    /// Replaces the region tag of every cell by `f(centroid, old tag)`.
    pub fn retag_regions(&mut self, f: impl Fn(&Point3<f64>, u32) -> u32) {
        let npc = self.dim.nodes_per_cell();
        for c in 0..self.n_cells() {
            let cell = &self.cells[c * npc..(c + 1) * npc];
            let mut g = Point3::origin();
            for &v in cell {
                g.coords += self.nodes[v].coords;
            }
            g.coords /= npc as f64;
            self.regions[c] = f(&g, self.regions[c]);
        }
    }
}

/// `det[x1−x0, …]`: twice the area (2D) or six times the volume (3D), signed.
pub(crate) fn signed_measure(dim: Dim, p: &[Point3<f64>], cell: &[usize]) -> f64 {
    let a = p[cell[0]];
    match dim {
        Dim::Two => {
            let e1 = p[cell[1]] - a;
            let e2 = p[cell[2]] - a;
            Matrix2::new(e1.x, e2.x, e1.y, e2.y).determinant()
        }
        Dim::Three => {
            let e1 = p[cell[1]] - a;
            let e2 = p[cell[2]] - a;
            let e3 = p[cell[3]] - a;
            Matrix3::from_columns(&[e1, e2, e3]).determinant()
        }
    }
}

fn longest_edge(p: &[Point3<f64>], cell: &[usize]) -> f64 {
    let mut h: f64 = 0.0;
    for i in 0..cell.len() {
        for j in i + 1..cell.len() {
            h = h.max((p[cell[i]] - p[cell[j]]).norm());
        }
    }
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tri(nodes: Vec<[f64; 2]>, cells: Vec<usize>) -> Result<Mesh> {
        let n = cells.len() / 3;
        Mesh::new(
            Dim::Two,
            nodes.iter().map(|p| Point3::new(p[0], p[1], 0.0)).collect(),
            cells,
            vec![1; n],
            vec![],
            vec![],
        )
    }

    #[test]
    fn unit_triangle_has_area_half() {
        let m = tri(vec![[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]], vec![0, 1, 2]).unwrap();
        assert_eq!(m.cell_measure(0), 0.5);
    }

    #[test]
    fn refuses_inverted_degenerate_and_dangling() {
        let e = tri(vec![[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]], vec![0, 2, 1]).unwrap_err();
        assert!(e.to_string().contains("inverted"), "{e}");
        let e = tri(vec![[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]], vec![0, 1, 2]).unwrap_err();
        assert!(e.to_string().contains("degenerate"), "{e}");
        let e = tri(vec![[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]], vec![0, 1, 5]).unwrap_err();
        assert!(e.to_string().contains("out of range"), "{e}");
        let nodes: Vec<Point3<f64>> = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0]]
            .iter()
            .map(|p| Point3::new(p[0], p[1], 0.0))
            .collect();
        // the diagonal 1–2 is shared by both triangles: an interior face
        let e = Mesh::new(
            Dim::Two,
            nodes.clone(),
            vec![0, 1, 2, 1, 3, 2],
            vec![1, 1],
            vec![1, 2],
            vec![7],
        )
        .unwrap_err();
        assert!(e.to_string().contains("dangling tag 7"), "{e}");
        let e = Mesh::new(
            Dim::Two,
            nodes,
            vec![0, 1, 2, 1, 3, 2],
            vec![1, 1],
            vec![0, 3],
            vec![4],
        )
        .unwrap_err();
        assert!(e.to_string().contains("not a face"), "{e}");
    }
}
