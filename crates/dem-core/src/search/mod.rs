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
//! A class spread thinly over a large box (the shrunken stones at the start of a
//! shrink-and-grow packing: contact cells outnumber the members by 10³–10⁵) takes the
//! coarser cell of about one member per cell of its bounding box instead, and stays a
//! dense array; only a class whose members would crowd such coarse cells (a cluster
//! and a stray body) is hashed. Any cell at least `2R_max,class + s` finds every
//! partner, and the list is sorted, so the cell size changes the cost, never the list.
//! Measured on a 20 × 20 × 8 cm PA 0/16 packing of 4-pebble clumps (92,512 pebbles,
//! 8,200 steps, 2 threads, timed one after the other by a program calling
//! `pavement_gen::pack`): 163 s hashed, 96 s coarse, with the stones in spatial order
//! (150 s coarse in the order of the drawing); the same contact count at the end, as
//! the list does not depend on the cell.
//!
//! Each grid keeps its members' positions and radii beside them in cell order, so a
//! query streams its candidates instead of gathering them from the body set, whose
//! storage order need not follow space; the pair list is sorted as 64-bit keys. On
//! the settled 20,000-sphere PA 0/16 bed (`settle-pa016-spheres`, storage in creation
//! order), the two took [`body_pairs`] from 14.0 to 12.0 ms on one thread (medians of
//! 21 calls, three runs each, old and new alternating, by a program outside the
//! repository), with the same 56,435 pairs.
//!
//! Ghost bodies (copies of bodies owned by another subdomain) are searched like the
//! others, but ghost–ghost pairs are not listed.
//!
//! **Periodic domains** ([`periodic_body_pairs`]): the grids also hold image copies of
//! the bodies within the cutoff `r_c = 2R_max + s` of a periodic face, shifted by
//! `±L_k` (and by both periods near an edge of a doubly periodic box), so that a body
//! near one face finds its partners near the opposite face in the cells around it. The
//! test of a candidate is the one of the open domain on the minimum-image separation,
//! `|min_image(x_j − x_i)| < R_i + R_j + s`, and an image counts as its body for the
//! once-per-pair rule (smaller class, then lower index), so the list is the one an
//! `O(N²)` minimum-image scan gives, bit for bit. With periods `L_k ≥ 2r_c` (checked
//! by the world) a body has at most one image within reach of another.

use crate::body::BodyFlags;
use crate::fast_hash::FastMap;
use crate::periodic::{PeriodicDomain, WallImages};
use crate::wall::{Wall, WallKind};
use nalgebra::Vector3;
use rayon::prelude::*;

const MAX_CLASSES: usize = 16;
/// A grid of at most this many cells is always dense (256 KiB of cell starts, cleared
/// and summed once per build): the PA 0/16 bed's 58 largest stones span 850 cells of
/// their class, more than `4N + 64 = 296`, and were hashed, 27 lookups per query of
/// every body (dense, the search of the settled 20,000-sphere bed went from 17.7 to
/// 16.7 ms, one sample each).
const DENSE_CELLS: usize = 1 << 16;

/// Most members one cell of a coarsened grid may hold ([`Grid::build`]): a uniform
/// random set at one member per cell has a fullest cell of about 9 members among
/// 10⁶ cells (Poisson tail: `10⁶ e⁻¹/9! ≈ 1`), and the four pebbles of a shrunken
/// clump share one cell, so 32 flags a set that is clustered, not sparse.
const MAX_COARSE_OCCUPANCY: u32 = 32;

/// A cell grid over the members of one size class: dense (an array of every cell of
/// the members' bounding box) when that box holds at most `max(4N + 64, 2¹⁶)` cells of
/// the contact size, or of a coarser size at about one member per cell when the
/// members are spread thinly over the box; hashed (only the occupied cells, in a hash
/// map) when they are clustered, so that one body far from the others (escaped
/// through a gap, thrown out by an explosion) costs one occupied cell instead of
/// coarsening every cell towards an `O(N²)` search.
struct Grid {
    origin: Vector3<f64>,
    inv_cell: f64,
    dims: [usize; 3],
    start: Vec<u32>,
    items: Vec<u32>,
    /// What the distance test reads of each of `items`, in the same order: the
    /// member's position and radius `[x, y, z, R]` (m). A query then streams the
    /// cells' candidates from one array instead of gathering them from the body set
    /// in storage order, which need not follow space.
    points: Vec<[f64; 4]>,
    r_max: f64,
    /// Occupied cells of a hashed grid: key → range of `items`; `None` when dense.
    cells: Option<FastMap<u64, (u32, u32)>>,
}

/// Cell coordinates of a hashed grid are clamped to `[0, 2²¹)` per axis (packed in
/// 63 bits): positions farther than two million cells from the lowest member share the
/// last cell, which stays correct (every candidate is tested by distance).
const HASH_AXIS: i64 = 1 << 21;

fn hash_key(c: [i64; 3]) -> u64 {
    ((c[2] as u64) << 42) | ((c[1] as u64) << 21) | c[0] as u64
}

impl Grid {
    /// The grid of `members` for partners within `2r_max + skin`: dense at that cell
    /// when its bounding box holds at most `max(4N + 64, 2¹⁶)` cells; else dense at the
    /// coarser cell of about one member per cell over the box, when no cell then holds
    /// more than [`MAX_COARSE_OCCUPANCY`] members; else hashed at the contact cell.
    /// `point(m)` is what the distance test reads of member `m` ([`Grid::points`]).
    fn build(
        members: &[u32],
        pos: &[Vector3<f64>],
        r_max: f64,
        skin: f64,
        point: impl Fn(u32) -> [f64; 4],
    ) -> Grid {
        let mut grid = Grid::cells_of(members, pos, r_max, skin);
        grid.points = grid.items.iter().map(|&m| point(m)).collect();
        grid
    }

    /// The cells and their members of [`Grid::build`], without the points.
    fn cells_of(members: &[u32], pos: &[Vector3<f64>], r_max: f64, skin: f64) -> Grid {
        let mut lo = Vector3::repeat(f64::INFINITY);
        let mut hi = Vector3::repeat(f64::NEG_INFINITY);
        for &m in members {
            let p = pos[m as usize];
            lo = lo.inf(&p);
            hi = hi.sup(&p);
        }
        let cell = 2.0 * r_max + skin;
        let extent = hi - lo;
        // Keep a large dense grid no larger than a few cells per member.
        let limit = (4 * members.len() + 64).max(DENSE_CELLS);
        if let Some(g) = Grid::dense(members, pos, lo, extent, cell, r_max, limit, u32::MAX) {
            return g;
        }
        // Too many contact-sized cells: the members are sparse (small bodies spread over
        // a large box, as the shrunken stones of a packing are) or clustered (one body
        // far from the others). Any cell at least the contact cell finds every partner
        // (the query covers the cells the reach overlaps), so a sparse set takes the
        // cell of one member per cell of its box and stays dense: 27 hash lookups per
        // query and grid cost more than a few more distance tests. A clustered set
        // would crowd its cluster into a few coarse cells, and is hashed instead.
        let volume: f64 = extent.iter().map(|e| e.max(cell)).product();
        let coarse = (volume / members.len() as f64).cbrt().max(cell);
        Grid::dense(
            members,
            pos,
            lo,
            extent,
            coarse,
            r_max,
            limit,
            MAX_COARSE_OCCUPANCY,
        )
        .unwrap_or_else(|| Grid::hashed(members, pos, lo, 1.0 / cell, r_max))
    }

    /// The dense grid of cell `cell` over the box `lo + [0, extent]`, or `None` when it
    /// would have more than `limit` cells or a cell would hold more than `max_occupancy`
    /// members.
    #[allow(clippy::too_many_arguments)]
    fn dense(
        members: &[u32],
        pos: &[Vector3<f64>],
        lo: Vector3<f64>,
        extent: Vector3<f64>,
        cell: f64,
        r_max: f64,
        limit: usize,
        max_occupancy: u32,
    ) -> Option<Grid> {
        let dims = [0, 1, 2].map(|k| ((extent[k] / cell).floor() as usize).saturating_add(1));
        let inv_cell = 1.0 / cell;
        if dims[0] as f64 * dims[1] as f64 * dims[2] as f64 > limit as f64 {
            return None;
        }
        let ncell = dims[0] * dims[1] * dims[2];
        let mut start = vec![0u32; ncell + 1];
        let cell_of = |p: &Vector3<f64>| -> usize {
            let c = [0, 1, 2].map(|k| (((p[k] - lo[k]) * inv_cell) as usize).min(dims[k] - 1));
            (c[2] * dims[1] + c[1]) * dims[0] + c[0]
        };
        let cells: Vec<usize> = members.iter().map(|&m| cell_of(&pos[m as usize])).collect();
        for &c in &cells {
            start[c + 1] += 1;
        }
        if start.iter().any(|&k| k > max_occupancy) {
            return None;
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
        Some(Grid {
            origin: lo,
            inv_cell,
            dims,
            start,
            items,
            points: Vec::new(),
            r_max,
            cells: None,
        })
    }

    /// The hashed form: members sorted by cell key (ties in member order), one map
    /// entry per occupied cell.
    fn hashed(
        members: &[u32],
        pos: &[Vector3<f64>],
        lo: Vector3<f64>,
        inv_cell: f64,
        r_max: f64,
    ) -> Grid {
        let coord = |p: &Vector3<f64>| -> [i64; 3] {
            [0, 1, 2].map(|k| (((p[k] - lo[k]) * inv_cell).floor() as i64).clamp(0, HASH_AXIS - 1))
        };
        let mut keyed: Vec<(u64, u32)> = members
            .iter()
            .map(|&m| (hash_key(coord(&pos[m as usize])), m))
            .collect();
        keyed.sort_unstable();
        let mut cells: FastMap<u64, (u32, u32)> =
            FastMap::with_capacity_and_hasher(keyed.len(), Default::default());
        let mut a = 0;
        while a < keyed.len() {
            let mut e = a + 1;
            while e < keyed.len() && keyed[e].0 == keyed[a].0 {
                e += 1;
            }
            cells.insert(keyed[a].0, (a as u32, e as u32));
            a = e;
        }
        Grid {
            origin: lo,
            inv_cell,
            dims: [HASH_AXIS as usize; 3],
            start: Vec::new(),
            items: keyed.into_iter().map(|(_, m)| m).collect(),
            points: Vec::new(),
            r_max,
            cells: Some(cells),
        }
    }

    /// Calls `f(j, point_j)` for every member `j` in the cells overlapping the cube of
    /// half-width `reach` around `p` (`point_j` from [`Grid::points`]).
    #[inline]
    fn for_each_near(&self, p: &Vector3<f64>, reach: f64, mut f: impl FnMut(u32, &[f64; 4])) {
        let mut lo = [0usize; 3];
        let mut hi = [0usize; 3];
        for k in 0..3 {
            // Cell coordinates of the cube's faces, unfloored: `⌊b⌋ < 0 ⇔ b < 0`,
            // `⌊a⌋ > d − 1 ⇔ a ≥ d`, and truncation is the floor of what is left
            // (non-negative). `f64::floor` is a libm call on baseline x86-64 (no
            // SSE4.1), six per grid and body: 7 % of a polydisperse search, sampled.
            let a = (p[k] - reach - self.origin[k]) * self.inv_cell;
            let b = (p[k] + reach - self.origin[k]) * self.inv_cell;
            if b < 0.0 || a >= self.dims[k] as f64 {
                return;
            }
            lo[k] = a.max(0.0) as usize;
            hi[k] = (b as usize).min(self.dims[k] - 1);
        }
        if let Some(cells) = &self.cells {
            for z in lo[2]..=hi[2] {
                for y in lo[1]..=hi[1] {
                    for x in lo[0]..=hi[0] {
                        if let Some(&(s, e)) = cells.get(&hash_key([x as i64, y as i64, z as i64]))
                        {
                            let (s, e) = (s as usize, e as usize);
                            for (&j, q) in self.items[s..e].iter().zip(&self.points[s..e]) {
                                f(j, q);
                            }
                        }
                    }
                }
            }
            return;
        }
        for z in lo[2]..=hi[2] {
            for y in lo[1]..=hi[1] {
                let row = (z * self.dims[1] + y) * self.dims[0];
                let s = self.start[row + lo[0]] as usize;
                let e = self.start[row + hi[0] + 1] as usize;
                for (&j, q) in self.items[s..e].iter().zip(&self.points[s..e]) {
                    f(j, q);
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
    let Classes {
        class,
        members,
        r_max,
    } = classes(radius);
    let grids: Vec<Option<Grid>> = (0..MAX_CLASSES)
        .map(|c| {
            (!members[c].is_empty()).then(|| {
                Grid::build(&members[c], pos, r_max[c], skin, |m| {
                    let (x, r) = (pos[m as usize], radius[m as usize]);
                    [x.x, x.y, x.z, r]
                })
            })
        })
        .collect();
    let mut pairs = per_body(n, |i, out| {
        let a = class[i] as usize;
        let (xi, ri, gi) = (pos[i], radius[i], flags[i].ghost);
        for (b, grid) in grids.iter().enumerate().skip(a) {
            let Some(grid) = grid else { continue };
            grid.for_each_near(&xi, ri + grid.r_max + skin, |j, q| {
                let j = j as usize;
                if (b == a && j <= i) || (gi && flags[j].ghost) {
                    return;
                }
                let cut = ri + q[3] + skin;
                if (Vector3::new(q[0], q[1], q[2]) - xi).norm_squared() < cut * cut {
                    out.push([i.min(j) as u32, i.max(j) as u32]);
                }
            });
        }
    });
    sort_pairs(&mut pairs);
    pairs
}

/// Sorts `pairs` in lexicographic order, as the key `i·2³² + j`: one integer compare
/// instead of two (the sort of the 56,000 pairs of the settled PA 0/16 bed was a
/// sixth of its search as `[u32; 2]`, sampled).
fn sort_pairs(pairs: &mut [[u32; 2]]) {
    let mut keys: Vec<u64> = pairs
        .iter()
        .map(|&[i, j]| (u64::from(i) << 32) | u64::from(j))
        .collect();
    keys.par_sort_unstable();
    for (p, k) in pairs.iter_mut().zip(&keys) {
        *p = [(k >> 32) as u32, *k as u32];
    }
}

/// Size classes of radius ratio 2: the class of each body, the members and the largest
/// radius of each class.
struct Classes {
    class: Vec<u8>,
    members: Vec<Vec<u32>>,
    r_max: [f64; MAX_CLASSES],
}

fn classes(radius: &[f64]) -> Classes {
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
    Classes {
        class,
        members,
        r_max,
    }
}

/// Every pair `[i, j]`, `i < j`, with `|min_image(x_j − x_i)| < R_i + R_j + skin` in
/// the periodic `domain`, except ghost–ghost pairs, sorted; the same as [`body_pairs`]
/// when no axis is periodic. Positions need not be wrapped. Every period should be at
/// least `2(2R_max + skin)` ([`PeriodicDomain::check_cutoff`]; the world refuses
/// shorter ones): only then is the minimum image the one image within reach.
pub fn periodic_body_pairs(
    domain: &PeriodicDomain,
    pos: &[Vector3<f64>],
    radius: &[f64],
    flags: &[BodyFlags],
    skin: f64,
) -> Vec<[u32; 2]> {
    if !domain.is_periodic() {
        return body_pairs(pos, radius, flags, skin);
    }
    let n = pos.len();
    if n < 2 {
        return Vec::new();
    }
    let Classes {
        class,
        members,
        r_max,
    } = classes(radius);
    // Grid positions: wrapped bodies, then their images near the faces. The margin
    // covers the round-off of wrapping and shifting (the decisive test below uses the
    // unwrapped positions), so no candidate within the cutoff is missed.
    let r_all = r_max.iter().copied().fold(0.0, f64::max);
    let span = [0, 1].map(|k| {
        domain
            .axis(k)
            .map_or(0.0, |p| p.lo().abs().max(p.hi().abs()))
    });
    let margin = 1e-9 * (r_all + skin) + 64.0 * f64::EPSILON * span[0].max(span[1]);
    let cut = 2.0 * r_all + skin + margin;
    let mut grid_pos: Vec<Vector3<f64>> = pos.iter().map(|x| domain.wrapped(*x)).collect();
    let mut origin: Vec<u32> = (0..n as u32).collect();
    let mut image_members: Vec<Vec<u32>> = vec![Vec::new(); MAX_CLASSES];
    let shifts = |x: &Vector3<f64>, k: usize| -> f64 {
        match domain.axis(k) {
            Some(p) if x[k] < p.lo() + cut => p.length(),
            Some(p) if x[k] >= p.hi() - cut => -p.length(),
            _ => 0.0,
        }
    };
    for i in 0..n {
        let x = grid_pos[i];
        let (sx, sy) = (shifts(&x, 0), shifts(&x, 1));
        // Each nonzero shift once: along x, along y, and along both near an edge.
        let images = [
            (sx != 0.0).then_some((sx, 0.0)),
            (sy != 0.0).then_some((0.0, sy)),
            (sx != 0.0 && sy != 0.0).then_some((sx, sy)),
        ];
        for (dx, dy) in images.into_iter().flatten() {
            image_members[class[i] as usize].push(grid_pos.len() as u32);
            grid_pos.push(x + Vector3::new(dx, dy, 0.0));
            origin.push(i as u32);
        }
    }
    let grids: Vec<Option<Grid>> = (0..MAX_CLASSES)
        .map(|c| {
            let mut all = members[c].clone();
            all.extend_from_slice(&image_members[c]);
            (!all.is_empty()).then(|| {
                // The test reads the body's own (unwrapped) position, as the
                // minimum-image scan does.
                Grid::build(&all, &grid_pos, r_max[c], skin, |g| {
                    let j = origin[g as usize] as usize;
                    let (x, r) = (pos[j], radius[j]);
                    [x.x, x.y, x.z, r]
                })
            })
        })
        .collect();
    let mut pairs = per_body(n, |i, out| {
        let a = class[i] as usize;
        let (xi, ri, gi) = (pos[i], radius[i], flags[i].ghost);
        let gxi = grid_pos[i];
        for (b, grid) in grids.iter().enumerate().skip(a) {
            let Some(grid) = grid else { continue };
            grid.for_each_near(&gxi, ri + grid.r_max + skin + margin, |g, q| {
                let j = origin[g as usize] as usize;
                if j == i || (b == a && j < i) || (gi && flags[j].ghost) {
                    return;
                }
                let cut = ri + q[3] + skin;
                if domain
                    .min_image(Vector3::new(q[0], q[1], q[2]) - xi)
                    .norm_squared()
                    < cut * cut
                {
                    out.push([i.min(j) as u32, i.max(j) as u32]);
                }
            });
        }
    });
    sort_pairs(&mut pairs);
    // Periods shorter than the limit may show a partner twice (itself and an image).
    pairs.dedup();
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
    periodic_wall_pairs(&PeriodicDomain::open(), pos, radius, flags, walls, skin)
}

/// [`wall_pairs`] in a periodic `domain`: each wall sees each body at its image nearest
/// the wall's centre ([`PeriodicDomain::image_near`], [`WallKind::image_centre`]).
pub fn periodic_wall_pairs(
    domain: &PeriodicDomain,
    pos: &[Vector3<f64>],
    radius: &[f64],
    flags: &[BodyFlags],
    walls: &[WallKind],
    skin: f64,
) -> Vec<[u32; 2]> {
    if walls.iter().all(|w| w.is_mesh()) {
        return Vec::new();
    }
    let images = WallImages::new(domain, walls);
    per_owned_body(flags, |i, out| {
        for (k, w) in walls.iter().enumerate() {
            if !w.is_mesh() && w.probe(&images.of(&pos[i], k)).distance - radius[i] < skin {
                out.push([i as u32, k as u32]);
            }
        }
    })
}

/// The pairs `probe(i, out)` pushes for every body `i` that is not a ghost (see
/// [`per_body`]).
fn per_owned_body(
    flags: &[BodyFlags],
    probe: impl Fn(usize, &mut Vec<[u32; 2]>) + Sync,
) -> Vec<[u32; 2]> {
    per_body(flags.len(), |i, out| {
        if !flags[i].ghost {
            probe(i, out);
        }
    })
}

/// The pairs `probe(i, out)` pushes for every body `i < n`, in parallel over the
/// bodies, one buffer per work item (no allocation per body); the buffers are joined
/// left to right, so the list is the serial loop's.
fn per_body(n: usize, probe: impl Fn(usize, &mut Vec<[u32; 2]>) + Sync) -> Vec<[u32; 2]> {
    (0..n)
        .into_par_iter()
        .with_min_len(crate::split::len(crate::split::SEARCH))
        .fold(Vec::new, |mut out, i| {
            probe(i, &mut out);
            out
        })
        .reduce(Vec::new, |mut a, b| {
            if a.is_empty() {
                return b;
            }
            a.extend_from_slice(&b);
            a
        })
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
    periodic_mesh_pairs(&PeriodicDomain::open(), pos, radius, flags, walls, skin)
}

/// [`mesh_pairs`] in a periodic `domain`: each mesh sees each body at its image nearest
/// the mesh's centre.
pub fn periodic_mesh_pairs(
    domain: &PeriodicDomain,
    pos: &[Vector3<f64>],
    radius: &[f64],
    flags: &[BodyFlags],
    walls: &[WallKind],
    skin: f64,
) -> Vec<[u32; 2]> {
    let images = WallImages::new(domain, walls);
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
    per_owned_body(flags, |i, out| {
        let reach = radius[i] + skin;
        for &(k, m, lo, hi) in &boxes {
            let x = images.of(&pos[i], k);
            let outside = (0..3).any(|a| x[a] < lo[a] - reach || x[a] > hi[a] + reach);
            if !outside && m.probe(&x).distance - radius[i] < skin {
                out.push([i as u32, k as u32]);
            }
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `n` points uniform in the box `[0, size]` from [`uniform`]`(seed)`.
    fn points_in_box(seed: u64, n: usize, size: [f64; 3]) -> Vec<Vector3<f64>> {
        let mut next = uniform(seed);
        (0..n)
            .map(|_| Vector3::new(next() * size[0], next() * size[1], next() * size[2]))
            .collect()
    }

    /// Uniform numbers in [0, 1) from a 64-bit LCG (Knuth's MMIX constants), seeded.
    fn uniform(seed: u64) -> impl FnMut() -> f64 {
        let mut s = seed;
        move || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        }
    }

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
        let mut next = uniform(12345);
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

    fn brute_periodic(
        d: &PeriodicDomain,
        pos: &[Vector3<f64>],
        radius: &[f64],
        skin: f64,
    ) -> Vec<[u32; 2]> {
        let mut v = Vec::new();
        for i in 0..pos.len() {
            for j in i + 1..pos.len() {
                let cut = radius[i] + radius[j] + skin;
                if d.min_image(pos[j] - pos[i]).norm_squared() < cut * cut {
                    v.push([i as u32, j as u32]);
                }
            }
        }
        v
    }

    #[test]
    fn periodic_grid_finds_exactly_the_brute_force_minimum_image_pairs() {
        // The polydisperse scatter of the open test (radii 1 to 11.2), positions drawn
        // over a range wider than the box (unwrapped input), in a box periodic in x,
        // in y, and in both; the list must be the O(N²) minimum-image scan's.
        let mut next = uniform(987654321);
        let mut pos = Vec::new();
        let mut radius = Vec::new();
        for _ in 0..700 {
            pos.push(Vector3::new(
                next() * 120.0 - 20.0,
                next() * 120.0 - 20.0,
                next() * 60.0,
            ));
            let u = next();
            radius.push(1.0 + 10.2 * u * u * u);
        }
        let flags = vec![BodyFlags::default(); pos.len()];
        let x = PeriodicDomain::open().with_x(0.0, 80.0).unwrap();
        let y = PeriodicDomain::open().with_y(-5.0, 75.0).unwrap();
        let xy = x.with_y(-5.0, 75.0).unwrap();
        for d in [x, y, xy] {
            for &skin in &[0.0, 0.3, 2.0] {
                // The limit of the world: L = 80 ≥ 2(2·11.2 + 2).
                assert!(d.check_cutoff(2.0 * 11.2 + skin).is_ok());
                let got = periodic_body_pairs(&d, &pos, &radius, &flags, skin);
                let want = brute_periodic(&d, &pos, &radius, skin);
                assert!(want.len() > brute(&pos, &radius, skin).len() / 2, "{d:?}");
                assert_eq!(got, want, "{d:?} skin {skin}");
            }
        }
        // Without a periodic axis it is the open search.
        let open = PeriodicDomain::open();
        assert_eq!(
            periodic_body_pairs(&open, &pos, &radius, &flags, 0.3),
            body_pairs(&pos, &radius, &flags, 0.3)
        );
    }

    #[test]
    fn a_pair_across_the_corner_of_a_doubly_periodic_box_is_found_once() {
        let d = PeriodicDomain::open()
            .with_x(0.0, 10.0)
            .unwrap()
            .with_y(0.0, 10.0)
            .unwrap();
        let pos = vec![Vector3::new(0.2, 0.2, 0.0), Vector3::new(9.9, 9.9, 0.0)];
        let radius = vec![0.5; 2];
        let flags = vec![BodyFlags::default(); 2];
        // Minimum-image distance √(0.3² + 0.3²) = 0.42 < 1.
        assert_eq!(
            periodic_body_pairs(&d, &pos, &radius, &flags, 0.0),
            vec![[0, 1]]
        );
    }

    #[test]
    fn one_body_far_away_keeps_the_grid_fine() {
        // 2,000 bodies in a 20-unit box and one at 10⁶ units: the pairs are the brute
        // force's, and a body of the bed still visits only the members of the cells
        // around it. The old grid coarsened its cells to keep 4N + 64 of them over the
        // whole span, putting the entire bed into one cell (2,000 visits per query).
        let mut pos = points_in_box(4242, 2000, [20.0; 3]);
        pos.push(Vector3::new(1.0e6, -3.0e5, 2.0e5));
        // A partner of the stray body, touching it: an escaped pair must still be found.
        pos.push(Vector3::new(1.0e6 + 0.3, -3.0e5, 2.0e5));
        let radius = vec![0.25; pos.len()];
        let flags = vec![BodyFlags::default(); pos.len()];
        let got = body_pairs(&pos, &radius, &flags, 0.1);
        assert_eq!(got, brute(&pos, &radius, 0.1));
        assert!(got.contains(&[2000, 2001]));
        let members: Vec<u32> = (0..pos.len() as u32).collect();
        let grid = Grid::build(&members, &pos, 0.25, 0.1, |m| {
            let x = pos[m as usize];
            [x.x, x.y, x.z, 0.25]
        });
        assert!(grid.cells.is_some(), "a span of 10⁶ cells must be hashed");
        let mut visits = 0;
        grid.for_each_near(&pos[0], 0.6, |_, _| visits += 1);
        // Density 2000/8000 per unit volume, 27 cells of 0.6³: about 1.5 expected.
        assert!(visits < 30, "{visits} members visited");
    }

    #[test]
    fn a_sparse_set_takes_a_coarse_dense_grid_and_finds_every_pair() {
        // 3,000 small bodies (r = 0.05) spread over a 100 × 100 × 20 box, as shrunken
        // stones are: contact cells of 0.2 would number 2.5·10⁷, far above the dense
        // limit, and were hashed (27 lookups per query). The coarse cell of one member
        // per cell is (2·10⁵/3000)^(1/3) = 4.05.
        let mut pos = points_in_box(99, 3000, [100.0, 100.0, 20.0]);
        // 40 touching pairs (centre distance at most √(0.08² + 0.04²) = 0.089 < 0.1),
        // some across cell faces of the coarse grid (asserted), so a query that
        // missed a neighbouring cell would lose them.
        for k in 0..40 {
            let p = pos[k];
            pos.push(p + Vector3::new(0.08, 0.02 * (k % 3) as f64, 0.0));
        }
        let radius = vec![0.05; pos.len()];
        let flags = vec![BodyFlags::default(); pos.len()];
        let members: Vec<u32> = (0..pos.len() as u32).collect();
        let grid = Grid::cells_of(&members, &pos, 0.05, 0.1);
        assert!(grid.cells.is_none(), "a sparse set must stay dense");
        let cell = 1.0 / grid.inv_cell;
        // Coarse cell: ((100·100·20)/3040)^(1/3) with the extents a little under the
        // box's (the members' bounding box), so within 1 % of 4.03.
        assert!((cell - 4.03).abs() < 0.05, "cell {cell}");
        let cell_of = |p: &Vector3<f64>| ((p - grid.origin) * grid.inv_cell).map(|c| c as i64);
        let straddling = (0..40)
            .filter(|&k| cell_of(&pos[k]) != cell_of(&pos[3000 + k]))
            .count();
        assert!(straddling >= 1, "no pair across a cell face");
        for skin in [0.0, 0.1] {
            let got = body_pairs(&pos, &radius, &flags, skin);
            let want = brute(&pos, &radius, skin);
            assert!(want.len() >= 40, "{} pairs", want.len());
            assert_eq!(got, want, "skin {skin}");
        }
    }

    #[test]
    fn a_sparse_periodic_set_on_coarse_grids_finds_the_minimum_image_pairs() {
        // 2,000 small bodies (r = 0.05) in a 60 × 60 × 10 box periodic in x and y:
        // contact cells of 0.2 would number 4.5·10⁶, so the grids (bodies and their
        // images near the faces) take the coarse cell. Pairs touching through the
        // faces and through the corner must come out as the O(N²) scan gives them.
        let mut pos = points_in_box(2024, 2000, [60.0, 60.0, 10.0]);
        pos.extend([
            Vector3::new(0.02, 30.0, 5.0),
            Vector3::new(59.95, 30.0, 5.0),
            Vector3::new(20.0, 0.03, 2.0),
            Vector3::new(20.0, 59.96, 2.0),
            Vector3::new(0.01, 0.01, 8.0),
            Vector3::new(59.98, 59.97, 8.0),
        ]);
        let radius = vec![0.05; pos.len()];
        let flags = vec![BodyFlags::default(); pos.len()];
        let d = PeriodicDomain::open()
            .with_x(0.0, 60.0)
            .unwrap()
            .with_y(0.0, 60.0)
            .unwrap();
        let members: Vec<u32> = (0..pos.len() as u32).collect();
        assert!(Grid::cells_of(&members, &pos, 0.05, 0.1).cells.is_none());
        for skin in [0.0, 0.1] {
            let got = periodic_body_pairs(&d, &pos, &radius, &flags, skin);
            assert_eq!(got, brute_periodic(&d, &pos, &radius, skin), "skin {skin}");
            // Minimum-image distances 0.07, 0.07 and √(0.03² + 0.04²) = 0.05 < 0.1.
            for pair in [[2000, 2001], [2002, 2003], [2004, 2005]] {
                assert!(got.contains(&pair), "{pair:?} at skin {skin}");
            }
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
