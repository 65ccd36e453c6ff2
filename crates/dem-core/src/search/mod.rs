//! Neighbour search: cell grids per size class, with a Verlet skin.
//!
//! Pairs whose surfaces are closer than the skin `s` are listed:
//! `|x_j − x_i| < R_i + R_j + s`. The list stays valid while no body has moved more
//! than `s/2` since it was built (two bodies then close by less than `s`), and no wall
//! has moved more than `s/2`; [`crate::World`] rebuilds it only then.
//!
//! Polydispersity (porous asphalt spans 2 to 22.4 mm, a size ratio of 11) is handled by
//! binning bodies into size classes of radius ratio 2 (`class = ⌊log₂(R/R_min)⌋`), each
//! with its own grid of cell size `2R_max,class + s` (as LAMMPS's `multi` lists and
//! MFiX's multi-grid do). A body of class `a` looks for partners in its own grid and in
//! the grids of the larger classes `b > a`, in the 27 cells around it: its reach
//! `R_i + R_max,b + s` never exceeds the cell size of `b`. Each pair is found once, from
//! its smaller body (or the lower index within a class), so small bodies never scan
//! the fine grid for big partners and big bodies never see many small cells.
//!
//! Ghost bodies (copies of bodies owned by another subdomain) are searched like the
//! others, but ghost–ghost pairs are not listed.

use crate::body::BodyFlags;
use crate::wall::{Wall, WallKind};
use nalgebra::Vector3;
use rayon::prelude::*;

const MAX_CLASSES: usize = 16;

struct Grid {
    origin: Vector3<f64>,
    inv_cell: f64,
    dims: [usize; 3],
    start: Vec<u32>,
    items: Vec<u32>,
    r_max: f64,
}

impl Grid {
    fn build(members: &[u32], pos: &[Vector3<f64>], r_max: f64, skin: f64) -> Grid {
        let mut lo = Vector3::repeat(f64::INFINITY);
        let mut hi = Vector3::repeat(f64::NEG_INFINITY);
        for &m in members {
            let p = pos[m as usize];
            lo = lo.inf(&p);
            hi = hi.sup(&p);
        }
        let mut cell = 2.0 * r_max + skin;
        let extent = hi - lo;
        let count = |c: f64| -> [usize; 3] {
            [0, 1, 2].map(|k| ((extent[k] / c).floor() as usize).saturating_add(1))
        };
        let mut dims = count(cell);
        // Keep the grid no larger than a few cells per member (a stray body far away
        // must not allocate a huge empty grid).
        let limit = (4 * members.len() + 64) as f64;
        let total = |d: [usize; 3]| d[0] as f64 * d[1] as f64 * d[2] as f64;
        while total(dims) > limit {
            cell *= (total(dims) / limit).cbrt().max(1.01);
            dims = count(cell);
        }
        let inv_cell = 1.0 / cell;
        let ncell = dims[0] * dims[1] * dims[2];
        let mut start = vec![0u32; ncell + 1];
        let cell_of = |p: &Vector3<f64>| -> usize {
            let c = [0, 1, 2]
                .map(|k| (((p[k] - lo[k]) * inv_cell).floor().max(0.0) as usize).min(dims[k] - 1));
            (c[2] * dims[1] + c[1]) * dims[0] + c[0]
        };
        let cells: Vec<usize> = members.iter().map(|&m| cell_of(&pos[m as usize])).collect();
        for &c in &cells {
            start[c + 1] += 1;
        }
        for k in 0..ncell {
            start[k + 1] += start[k];
        }
        let mut fill = start.clone();
        let mut items = vec![0u32; members.len()];
        for (&m, &c) in members.iter().zip(&cells) {
            items[fill[c] as usize] = m;
            fill[c] += 1;
        }
        Grid {
            origin: lo,
            inv_cell,
            dims,
            start,
            items,
            r_max,
        }
    }

    /// Calls `f(j)` for every member in the cells overlapping the cube of half-width
    /// `reach` around `p`.
    #[inline]
    fn for_each_near(&self, p: &Vector3<f64>, reach: f64, mut f: impl FnMut(u32)) {
        let mut lo = [0usize; 3];
        let mut hi = [0usize; 3];
        for k in 0..3 {
            let a = ((p[k] - reach - self.origin[k]) * self.inv_cell).floor();
            let b = ((p[k] + reach - self.origin[k]) * self.inv_cell).floor();
            if b < 0.0 || a > (self.dims[k] - 1) as f64 {
                return;
            }
            lo[k] = a.max(0.0) as usize;
            hi[k] = (b as usize).min(self.dims[k] - 1);
        }
        for z in lo[2]..=hi[2] {
            for y in lo[1]..=hi[1] {
                let row = (z * self.dims[1] + y) * self.dims[0];
                let s = self.start[row + lo[0]] as usize;
                let e = self.start[row + hi[0] + 1] as usize;
                for &j in &self.items[s..e] {
                    f(j);
                }
            }
        }
    }
}

/// Every pair `[i, j]`, `i < j`, with `|x_j − x_i| < R_i + R_j + skin`, except
/// ghost–ghost pairs, sorted.
pub fn body_pairs(
    pos: &[Vector3<f64>],
    radius: &[f64],
    flags: &[BodyFlags],
    skin: f64,
) -> Vec<[u32; 2]> {
    let n = pos.len();
    if n < 2 {
        return Vec::new();
    }
    let r_min = radius.iter().copied().fold(f64::INFINITY, f64::min);
    let class_of = |r: f64| ((r / r_min).log2().floor().max(0.0) as usize).min(MAX_CLASSES - 1);
    let mut members: Vec<Vec<u32>> = vec![Vec::new(); MAX_CLASSES];
    let mut r_max = [0.0f64; MAX_CLASSES];
    let class: Vec<u8> = radius
        .iter()
        .enumerate()
        .map(|(i, &r)| {
            let c = class_of(r);
            members[c].push(i as u32);
            r_max[c] = r_max[c].max(r);
            c as u8
        })
        .collect();
    let grids: Vec<Option<Grid>> = (0..MAX_CLASSES)
        .map(|c| (!members[c].is_empty()).then(|| Grid::build(&members[c], pos, r_max[c], skin)))
        .collect();
    let mut pairs: Vec<[u32; 2]> = (0..n)
        .into_par_iter()
        .with_min_len(512)
        .flat_map_iter(|i| {
            let mut out = Vec::new();
            let a = class[i] as usize;
            let (xi, ri, gi) = (pos[i], radius[i], flags[i].ghost);
            for (b, grid) in grids.iter().enumerate().skip(a) {
                let Some(grid) = grid else { continue };
                grid.for_each_near(&xi, ri + grid.r_max + skin, |j| {
                    let j = j as usize;
                    if (b == a && j <= i) || (gi && flags[j].ghost) {
                        return;
                    }
                    let cut = ri + radius[j] + skin;
                    if (pos[j] - xi).norm_squared() < cut * cut {
                        out.push([i.min(j) as u32, i.max(j) as u32]);
                    }
                });
            }
            out
        })
        .collect();
    pairs.par_sort_unstable();
    pairs
}

/// Every (body, wall) pair with the body's surface closer than `skin` to the wall,
/// ghosts excluded, sorted by body then wall.
pub fn wall_pairs(
    pos: &[Vector3<f64>],
    radius: &[f64],
    flags: &[BodyFlags],
    walls: &[WallKind],
    skin: f64,
) -> Vec<[u32; 2]> {
    let mut out = Vec::new();
    for (i, x) in pos.iter().enumerate() {
        if flags[i].ghost {
            continue;
        }
        for (k, w) in walls.iter().enumerate() {
            if !w.is_mesh() && w.probe(x).distance - radius[i] < skin {
                out.push([i as u32, k as u32]);
            }
        }
    }
    out
}

/// Every (body, mesh wall) candidate with the body's surface closer than `skin` to the
/// mesh (its nearest point), ghosts excluded, sorted by body then wall. The mesh's
/// world box, loosened by the radius and the skin, screens the bodies first.
pub fn mesh_pairs(
    pos: &[Vector3<f64>],
    radius: &[f64],
    flags: &[BodyFlags],
    walls: &[WallKind],
    skin: f64,
) -> Vec<[u32; 2]> {
    let boxes: Vec<(usize, &crate::wall::MeshWall, Vector3<f64>, Vector3<f64>)> = walls
        .iter()
        .enumerate()
        .filter_map(|(k, w)| match w {
            WallKind::Mesh(m) => {
                let (lo, hi) = m.world_box();
                Some((k, m, lo, hi))
            }
            _ => None,
        })
        .collect();
    if boxes.is_empty() {
        return Vec::new();
    }
    (0..pos.len())
        .into_par_iter()
        .with_min_len(512)
        .flat_map_iter(|i| {
            let mut out = Vec::new();
            let (x, reach) = (pos[i], radius[i] + skin);
            if !flags[i].ghost {
                for &(k, m, lo, hi) in &boxes {
                    let outside = (0..3).any(|a| x[a] < lo[a] - reach || x[a] > hi[a] + reach);
                    if !outside && m.probe(&x).distance - radius[i] < skin {
                        out.push([i as u32, k as u32]);
                    }
                }
            }
            out
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn brute(pos: &[Vector3<f64>], radius: &[f64], skin: f64) -> Vec<[u32; 2]> {
        let mut v = Vec::new();
        for i in 0..pos.len() {
            for j in i + 1..pos.len() {
                let cut = radius[i] + radius[j] + skin;
                if (pos[j] - pos[i]).norm_squared() < cut * cut {
                    v.push([i as u32, j as u32]);
                }
            }
        }
        v
    }

    #[test]
    fn polydisperse_grid_finds_exactly_the_brute_force_pairs() {
        // A deterministic scatter of radii from 1 to 11.2 (size ratio 11.2) in a box;
        // the grid must list exactly the pairs an O(N²) scan lists.
        let mut pos = Vec::new();
        let mut radius = Vec::new();
        let mut s: u64 = 12345;
        let mut next = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        for _ in 0..600 {
            pos.push(Vector3::new(next() * 80.0, next() * 80.0, next() * 80.0));
            let u = next();
            radius.push(1.0 + 10.2 * u * u * u);
        }
        let flags = vec![BodyFlags::default(); pos.len()];
        for &skin in &[0.0, 0.3, 2.0] {
            let got = body_pairs(&pos, &radius, &flags, skin);
            assert_eq!(got, brute(&pos, &radius, skin), "skin {skin}");
        }
    }

    #[test]
    fn ghost_pairs_are_skipped() {
        let pos = vec![
            Vector3::new(0.0, 0.0, 0.0),
            Vector3::new(1.5, 0.0, 0.0),
            Vector3::new(3.0, 0.0, 0.0),
        ];
        let radius = vec![1.0; 3];
        let mut flags = vec![BodyFlags::default(); 3];
        flags[1].ghost = true;
        flags[2].ghost = true;
        assert_eq!(body_pairs(&pos, &radius, &flags, 0.0), vec![[0, 1]]);
    }
}
