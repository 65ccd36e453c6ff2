//! Structured mesh generators: a rectangle of triangles and a box of tetrahedra, with
//! optional geometric grading toward one face (the heated surface).
//!
//! Each square is split into two triangles along its `(min, min)–(max, max)` diagonal; each
//! cube into six tetrahedra around its main diagonal (Kuhn/Freudenthal), which is
//! conforming across cubes. Boundary facets are tagged by the face they lie on:
//! [`XMIN`] = 1, [`XMAX`] = 2, [`YMIN`] = 3, [`YMAX`] = 4, [`ZMIN`] = 5, [`ZMAX`] = 6.
//! Every cell gets region tag 1; retag with [`Mesh::retag_regions`] (layers).
//!
//! Grading: along the graded axis the `n` element sizes form a geometric progression
//! whose largest-to-smallest ratio is `ratio`, the smallest at the chosen face.

use crate::error::{FemError, Result, positive};
use crate::mesh::{Dim, Mesh};
use nalgebra::Point3;
use serde::{Deserialize, Serialize};

/// Boundary tag of the face `x = x_min`.
pub const XMIN: u32 = 1;
/// Boundary tag of the face `x = x_max`.
pub const XMAX: u32 = 2;
/// Boundary tag of the face `y = y_min`.
pub const YMIN: u32 = 3;
/// Boundary tag of the face `y = y_max`.
pub const YMAX: u32 = 4;
/// Boundary tag of the face `z = z_min` (3D).
pub const ZMIN: u32 = 5;
/// Boundary tag of the face `z = z_max` (3D).
pub const ZMAX: u32 = 6;

/// Geometric grading of the element sizes along one axis.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Grading {
    /// 0 = x, 1 = y, 2 = z.
    pub axis: usize,
    /// `true`: smallest elements at the maximum face of the axis; `false`: at the minimum.
    pub toward_max: bool,
    /// Largest over smallest element size along the axis (≥ 1; 1 is uniform).
    pub ratio: f64,
}

/// Node coordinates along one axis from `lo` to `hi` (m) in `n` elements: `n + 1`
/// increasing values from `lo` to `hi`, uniform or, with `grading = Some((toward_max,
/// ratio))`, geometric with largest over smallest element `ratio`. Errors: `n` outside
/// `1..=2^20`, `lo`/`hi` not finite or `hi ≤ lo`, `ratio` not finite or below 1.
pub fn axis_nodes(lo: f64, hi: f64, n: usize, grading: Option<(bool, f64)>) -> Result<Vec<f64>> {
    check_count("axis_nodes.n", n)?;
    if !lo.is_finite() {
        return Err(FemError::InvalidParameter {
            field: "axis_nodes.lo",
            value: lo,
            reason: "must be finite",
        });
    }
    if !(hi.is_finite() && hi > lo) {
        return Err(FemError::InvalidParameter {
            field: "axis_nodes.hi",
            value: hi,
            reason: "must be finite and > lo",
        });
    }
    if let Some((_, ratio)) = grading
        && !(ratio.is_finite() && ratio >= 1.0)
    {
        return Err(FemError::InvalidParameter {
            field: "axis_nodes.ratio",
            value: ratio,
            reason: "must be finite and >= 1",
        });
    }
    let w: Vec<f64> = match grading {
        Some((toward_max, ratio)) if n > 1 && ratio != 1.0 => {
            let r = ratio.powf(1.0 / (n as f64 - 1.0));
            let mut w: Vec<f64> = (0..n).map(|i| r.powi(i as i32)).collect();
            if toward_max {
                w.reverse();
            }
            w
        }
        _ => vec![1.0; n],
    };
    let total: f64 = w.iter().sum();
    let mut x = Vec::with_capacity(n + 1);
    let mut acc = 0.0;
    x.push(lo);
    for wi in &w[..n - 1] {
        acc += wi;
        x.push(lo + (hi - lo) * acc / total);
    }
    x.push(hi);
    Ok(x)
}

fn check_grading(g: &Option<Grading>, dims: usize) -> Result<()> {
    if let Some(g) = g {
        if g.axis >= dims {
            return Err(FemError::InvalidParameter {
                field: "grading.axis",
                value: g.axis as f64,
                reason: "must be 0 (x), 1 (y) or 2 (z, 3D only)",
            });
        }
        if !(g.ratio.is_finite() && g.ratio >= 1.0) {
            return Err(FemError::InvalidParameter {
                field: "grading.ratio",
                value: g.ratio,
                reason: "must be finite and >= 1",
            });
        }
    }
    Ok(())
}

fn check_count(field: &'static str, n: usize) -> Result<()> {
    if n == 0 || n > 1 << 20 {
        return Err(FemError::InvalidParameter {
            field,
            value: n as f64,
            reason: "must be in 1..=2^20",
        });
    }
    Ok(())
}

/// Refuses meshes of more than 2³¹ cells (an allocation that cannot succeed).
fn check_total(cells_per_box: usize, n: &[usize]) -> Result<()> {
    let total = n.iter().fold(cells_per_box as f64, |a, &b| a * b as f64);
    if total > 2f64.powi(31) {
        return Err(FemError::InvalidParameter {
            field: "number of cells",
            value: total,
            reason: "must be at most 2^31",
        });
    }
    Ok(())
}

fn axes(lo: &[f64], hi: &[f64], n: &[usize], grading: &Option<Grading>) -> Result<Vec<Vec<f64>>> {
    let names = ["length_x", "length_y", "length_z"];
    let mut out = Vec::new();
    for a in 0..lo.len() {
        positive(names[a], hi[a] - lo[a])?;
        let g = grading
            .filter(|g| g.axis == a)
            .map(|g| (g.toward_max, g.ratio));
        out.push(axis_nodes(lo[a], hi[a], n[a], g)?);
    }
    Ok(out)
}

/// Grid lines through the breakpoints `points` (strictly increasing), each stretch
/// `[points[k], points[k+1]]` divided into elements growing geometrically from size
/// `sizes[k].0` at its start to at most `sizes[k].1` at its end (m; the last element
/// may be smaller to land on the breakpoint). For tensor meshes graded toward several
/// interfaces ([`rectangle_from_axes`]).
pub fn axis_segments(points: &[f64], sizes: &[(f64, f64)], growth: f64) -> Result<Vec<f64>> {
    if points.len() < 2 || sizes.len() != points.len() - 1 {
        return Err(FemError::LengthMismatch {
            what: "axis_segments sizes (one per stretch)",
            expected: points.len().saturating_sub(1),
            got: sizes.len(),
        });
    }
    if !(growth.is_finite() && growth >= 1.0) {
        return Err(FemError::InvalidParameter {
            field: "growth",
            value: growth,
            reason: "must be finite and >= 1",
        });
    }
    let mut out = vec![points[0]];
    for (k, w) in points.windows(2).enumerate() {
        let (a, b) = (w[0], w[1]);
        if !(a.is_finite() && b > a) {
            return Err(FemError::InvalidParameter {
                field: "points",
                value: b,
                reason: "breakpoints must be finite and strictly increasing",
            });
        }
        let (h0, hmax) = sizes[k];
        positive("sizes.start", h0)?;
        positive("sizes.max", hmax)?;
        let mut x = a;
        let mut h = h0.min(b - a);
        let mut count = 0usize;
        while x + h < b - 0.5 * h.min(hmax) {
            x += h;
            out.push(x);
            h = (h * growth).min(hmax);
            count += 1;
            if count > 1 << 20 {
                return Err(FemError::InvalidParameter {
                    field: "sizes.start",
                    value: h0,
                    reason: "more than 2^20 elements in one stretch",
                });
            }
        }
        out.push(b);
    }
    Ok(out)
}

/// A rectangle `[x0, x1] × [y0, y1]` of `2·nx·ny` triangles.
pub fn rectangle(
    min: [f64; 2],
    max: [f64; 2],
    n: [usize; 2],
    grading: Option<Grading>,
) -> Result<Mesh> {
    check_count("nx", n[0])?;
    check_count("ny", n[1])?;
    check_total(2, &n)?;
    check_grading(&grading, 2)?;
    let ax = axes(&min, &max, &n, &grading)?;
    rectangle_from_axes(&ax[0], &ax[1])
}

/// A tensor-product rectangle of triangles on the grid lines `xs × ys` (each strictly
/// increasing, at least 2 values): lets a caller put grid lines on material interfaces
/// (a coil's edges, a conductor's surface) and grade each stretch separately (see
/// [`axis_segments`]). Tags as in [`rectangle`].
pub fn rectangle_from_axes(xs: &[f64], ys: &[f64]) -> Result<Mesh> {
    for (name, a) in [("xs", xs), ("ys", ys)] {
        if a.len() < 2 {
            return Err(FemError::InvalidParameter {
                field: name,
                value: a.len() as f64,
                reason: "needs at least 2 grid lines",
            });
        }
        if let Some(w) = a.windows(2).find(|w| !(w[0].is_finite() && w[1] > w[0])) {
            return Err(FemError::InvalidParameter {
                field: name,
                value: w[1],
                reason: "grid lines must be finite and strictly increasing",
            });
        }
    }
    check_total(2, &[xs.len() - 1, ys.len() - 1])?;
    let (nx, ny) = (xs.len() - 1, ys.len() - 1);
    let id = |i: usize, j: usize| j * (nx + 1) + i;
    let mut nodes = Vec::with_capacity((nx + 1) * (ny + 1));
    for &y in ys {
        for &x in xs {
            nodes.push(Point3::new(x, y, 0.0));
        }
    }
    let mut cells = Vec::with_capacity(6 * nx * ny);
    for j in 0..ny {
        for i in 0..nx {
            let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            cells.extend_from_slice(&[a, b, c, a, c, d]);
        }
    }
    let mut facets = Vec::new();
    let mut tags = Vec::new();
    for i in 0..nx {
        facets.extend_from_slice(&[id(i, 0), id(i + 1, 0)]);
        tags.push(YMIN);
        facets.extend_from_slice(&[id(i, ny), id(i + 1, ny)]);
        tags.push(YMAX);
    }
    for j in 0..ny {
        facets.extend_from_slice(&[id(0, j), id(0, j + 1)]);
        tags.push(XMIN);
        facets.extend_from_slice(&[id(nx, j), id(nx, j + 1)]);
        tags.push(XMAX);
    }
    let ncell = 2 * nx * ny;
    Mesh::new(Dim::Two, nodes, cells, vec![1; ncell], facets, tags)
}

/// A box `[x0, x1] × [y0, y1] × [z0, z1]` of `6·nx·ny·nz` tetrahedra.
pub fn cuboid(
    min: [f64; 3],
    max: [f64; 3],
    n: [usize; 3],
    grading: Option<Grading>,
) -> Result<Mesh> {
    let g: Vec<Grading> = grading.into_iter().collect();
    cuboid_graded(min, max, n, &g)
}

/// A box graded along several axes at once (at most one [`Grading`] per axis), e.g.
/// toward the heated surface and toward a symmetry plane.
pub fn cuboid_graded(
    min: [f64; 3],
    max: [f64; 3],
    n: [usize; 3],
    gradings: &[Grading],
) -> Result<Mesh> {
    for (f, v) in ["nx", "ny", "nz"].into_iter().zip(n) {
        check_count(f, v)?;
    }
    check_total(6, &n)?;
    for (a, name) in ["length_x", "length_y", "length_z"].into_iter().enumerate() {
        positive(name, max[a] - min[a])?;
    }
    let mut ax = Vec::new();
    for a in 0..3 {
        let g: Vec<&Grading> = gradings.iter().filter(|g| g.axis == a).collect();
        if g.len() > 1 {
            return Err(FemError::InvalidParameter {
                field: "grading.axis",
                value: a as f64,
                reason: "at most one grading per axis",
            });
        }
        let g = g.first().map(|g| **g);
        check_grading(&g, 3)?;
        ax.push(
            axes(
                &min[a..a + 1],
                &max[a..a + 1],
                &n[a..a + 1],
                &g.map(|g| Grading { axis: 0, ..g }),
            )?
            .remove(0),
        );
    }
    for g in gradings {
        check_grading(&Some(*g), 3)?;
    }
    cuboid_from_axes(&ax[0], &ax[1], &ax[2])
}

/// A box of Kuhn tetrahedra (6 per grid cube) on the tensor grid of the strictly
/// increasing grid lines `xs`, `ys`, `zs` (e.g. from [`axis_segments`], so that material
/// interfaces lie on grid planes); faces tagged `XMIN`…`ZMAX`, every cell region 1.
pub fn cuboid_from_axes(xs: &[f64], ys: &[f64], zs: &[f64]) -> Result<Mesh> {
    for (a, name) in [(xs, "xs"), (ys, "ys"), (zs, "zs")] {
        if a.len() < 2 {
            return Err(FemError::InvalidParameter {
                field: name,
                value: a.len() as f64,
                reason: "needs at least 2 grid lines",
            });
        }
        if let Some(w) = a.windows(2).find(|w| !(w[0].is_finite() && w[1] > w[0])) {
            return Err(FemError::InvalidParameter {
                field: name,
                value: w[1],
                reason: "grid lines must be finite and strictly increasing",
            });
        }
    }
    let n = [xs.len() - 1, ys.len() - 1, zs.len() - 1];
    check_total(6, &n)?;
    let ax = [xs, ys, zs];
    let (nx, ny, nz) = (n[0], n[1], n[2]);
    let id = |i: usize, j: usize, k: usize| (k * (ny + 1) + j) * (nx + 1) + i;
    let mut nodes = Vec::with_capacity((nx + 1) * (ny + 1) * (nz + 1));
    for k in 0..=nz {
        for j in 0..=ny {
            for i in 0..=nx {
                nodes.push(Point3::new(ax[0][i], ax[1][j], ax[2][k]));
            }
        }
    }
    // The six Kuhn tetrahedra: from corner 000 add the axes in each order to reach 111.
    const PERMS: [[usize; 3]; 6] = [
        [0, 1, 2],
        [0, 2, 1],
        [1, 0, 2],
        [1, 2, 0],
        [2, 0, 1],
        [2, 1, 0],
    ];
    let mut cells = Vec::with_capacity(24 * nx * ny * nz);
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                for (p, perm) in PERMS.iter().enumerate() {
                    let mut c = [i, j, k];
                    let mut tet = [id(i, j, k); 4];
                    for (s, &a) in perm.iter().enumerate() {
                        c[a] += 1;
                        tet[s + 1] = id(c[0], c[1], c[2]);
                    }
                    // odd permutations give negative volume: swap two vertices
                    if matches!(p, 1 | 2 | 5) {
                        tet.swap(2, 3);
                    }
                    cells.extend_from_slice(&tet);
                }
            }
        }
    }
    let mut facets = Vec::new();
    let mut tags = Vec::new();
    // A face quad (a, b, c, d) in the order min-min, max-min, max-max, min-max of its two
    // free axes is split along a–c, as the Kuhn tetrahedra split it.
    let mut quad = |q: [usize; 4], tag: u32| {
        facets.extend_from_slice(&[q[0], q[1], q[2], q[0], q[2], q[3]]);
        tags.push(tag);
        tags.push(tag);
    };
    for k in 0..nz {
        for j in 0..ny {
            for (i, tag) in [(0, XMIN), (nx, XMAX)] {
                quad(
                    [
                        id(i, j, k),
                        id(i, j + 1, k),
                        id(i, j + 1, k + 1),
                        id(i, j, k + 1),
                    ],
                    tag,
                );
            }
        }
    }
    for k in 0..nz {
        for i in 0..nx {
            for (j, tag) in [(0, YMIN), (ny, YMAX)] {
                quad(
                    [
                        id(i, j, k),
                        id(i + 1, j, k),
                        id(i + 1, j, k + 1),
                        id(i, j, k + 1),
                    ],
                    tag,
                );
            }
        }
    }
    for j in 0..ny {
        for i in 0..nx {
            for (k, tag) in [(0, ZMIN), (nz, ZMAX)] {
                quad(
                    [
                        id(i, j, k),
                        id(i + 1, j, k),
                        id(i + 1, j + 1, k),
                        id(i, j + 1, k),
                    ],
                    tag,
                );
            }
        }
    }
    let ncell = 6 * nx * ny * nz;
    Mesh::new(Dim::Three, nodes, cells, vec![1; ncell], facets, tags)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axis_nodes_refuses_zero_elements_and_bad_ranges_by_name() {
        let e = axis_nodes(0.0, 1.0, 0, None).unwrap_err();
        assert!(e.to_string().contains("axis_nodes.n` = 0"), "{e}");
        let e = axis_nodes(1.0, 1.0, 3, None).unwrap_err();
        assert!(e.to_string().contains("axis_nodes.hi"), "{e}");
        let e = axis_nodes(f64::NAN, 1.0, 3, None).unwrap_err();
        assert!(e.to_string().contains("axis_nodes.lo"), "{e}");
        let e = axis_nodes(0.0, 1.0, 3, Some((true, 0.5))).unwrap_err();
        assert!(e.to_string().contains("axis_nodes.ratio"), "{e}");
        // one element: the two ends; three graded by 4 toward max: sizes 4:2:1 of 7
        assert_eq!(axis_nodes(0.0, 2.0, 1, None).unwrap(), vec![0.0, 2.0]);
        let x = axis_nodes(0.0, 7.0, 3, Some((true, 4.0))).unwrap();
        assert!(
            (x[1] - 4.0).abs() < 1e-14 && (x[2] - 6.0).abs() < 1e-14,
            "{x:?}"
        );
    }

    #[test]
    fn rectangle_and_box_measures_and_tags() {
        let m = rectangle([0.0, 0.0], [2.0, 1.0], [4, 3], None).unwrap();
        assert_eq!(m.n_cells(), 24);
        assert!((m.measure() - 2.0).abs() < 1e-14);
        let top: f64 = m.facets_with_tag(YMAX).map(|f| m.facet_measure(f)).sum();
        assert!((top - 2.0).abs() < 1e-14);
        let b = cuboid([0.0; 3], [1.0, 2.0, 0.5], [2, 3, 4], None).unwrap();
        assert_eq!(b.n_cells(), 6 * 24);
        assert!((b.measure() - 1.0).abs() < 1e-13);
        for (tag, area) in [(XMIN, 1.0), (YMAX, 0.5), (ZMAX, 2.0)] {
            let a: f64 = b.facets_with_tag(tag).map(|f| b.facet_measure(f)).sum();
            assert!((a - area).abs() < 1e-13, "tag {tag}: {a}");
        }
    }

    #[test]
    fn tensor_axes_land_on_breakpoints_and_grow() {
        let x = axis_segments(&[0.0, 1.0, 1.5], &[(0.1, 0.4), (0.05, 0.05)], 2.0).unwrap();
        assert_eq!(x[0], 0.0);
        assert!(x.contains(&1.0) && *x.last().unwrap() == 1.5);
        assert!(x.windows(2).all(|w| w[1] > w[0]));
        // the first stretch: 0.1, 0.2, 0.4, then 0.3 to land on 1
        assert!((x[1] - 0.1).abs() < 1e-15 && (x[2] - 0.3).abs() < 1e-15);
        let m = rectangle_from_axes(&x, &[0.0, 0.5, 2.0]).unwrap();
        assert!((m.measure() - 3.0).abs() < 1e-13);
        assert!(rectangle_from_axes(&[0.0, 0.0], &[0.0, 1.0]).is_err());
        let b = cuboid_from_axes(&x, &[0.0, 0.5, 2.0], &[0.0, 0.1, 0.3]).unwrap();
        assert!((b.measure() - 0.9).abs() < 1e-13);
        assert!(cuboid_from_axes(&x, &[0.0], &[0.0, 1.0]).is_err());
        assert!(axis_segments(&[0.0, 1.0], &[(0.1, 0.2)], 0.5).is_err());
    }

    #[test]
    fn grading_puts_the_smallest_element_at_the_chosen_face() {
        let x = axis_nodes(0.0, 1.0, 4, Some((true, 8.0))).unwrap();
        // sizes ∝ 8, 4, 2, 1 (ratio 2 per element), sum 15
        let expect = [0.0, 8.0 / 15.0, 12.0 / 15.0, 14.0 / 15.0, 1.0];
        for (a, b) in x.iter().zip(expect) {
            assert!((a - b).abs() < 1e-14);
        }
        let g = Grading {
            axis: 2,
            toward_max: true,
            ratio: 0.5,
        };
        assert!(cuboid([0.0; 3], [1.0; 3], [1, 1, 2], Some(g)).is_err());
    }
}
