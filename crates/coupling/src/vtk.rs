//! VTK documents of a run for ParaView (strings; the caller writes them): the bonds as
//! lines with their temperature and state, and the drum as a surface. The stones
//! themselves are [`dem_core::io::vtk::bodies_vtu`].

use crate::run::CaseRun;
use dem_core::WallKind;
use std::fmt::Write;

fn header(s: &mut String, points: usize, cells: usize) {
    s.push_str("<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n<UnstructuredGrid>\n");
    let _ = writeln!(
        s,
        "<Piece NumberOfPoints=\"{points}\" NumberOfCells=\"{cells}\">"
    );
}

fn floats(s: &mut String, name: &str, comps: usize, v: impl Iterator<Item = f64>) {
    let _ = writeln!(
        s,
        "<DataArray type=\"Float64\" Name=\"{name}\" NumberOfComponents=\"{comps}\" format=\"ascii\">"
    );
    for x in v {
        let _ = write!(s, "{x:.9e} ");
    }
    s.push_str("\n</DataArray>\n");
}

fn ints(s: &mut String, ty: &str, name: &str, v: impl Iterator<Item = u64>) {
    let _ = writeln!(
        s,
        "<DataArray type=\"{ty}\" Name=\"{name}\" format=\"ascii\">"
    );
    for x in v {
        let _ = write!(s, "{x} ");
    }
    s.push_str("\n</DataArray>\n");
}

fn footer(s: &mut String) {
    s.push_str("</Piece>\n</UnstructuredGrid>\n</VTKFile>\n");
}

/// Every bond of the run as a line between the two bodies' centres (through the nearest
/// image across a periodic side), with cell data
/// `intact` (1/0) and `temperature` (°C, the field at the line's midpoint now).
pub fn bonds_vtu(run: &CaseRun) -> String {
    let w = run.world();
    let b = w.bodies();
    let t = w.time();
    let lines: Vec<(usize, usize, bool)> = w
        .bonds()
        .iter()
        .filter_map(|(ids, bond)| {
            Some((b.index_of(ids[0])?, b.index_of(ids[1])?, bond.is_intact()))
        })
        .collect();
    // The second end through the nearest image: a bond across a periodic side is drawn
    // as the short line it is, out past the side, not across the slab.
    let ends = |i: usize, j: usize| {
        let a = b.position(i);
        (a, a + w.periodic().min_image(b.position(j) - a))
    };
    let m = lines.len();
    let mut s = String::new();
    header(&mut s, 2 * m, m);
    s.push_str("<Points>\n");
    floats(
        &mut s,
        "position",
        3,
        lines.iter().flat_map(|&(i, j, _)| {
            let (a, c) = ends(i, j);
            [a.x, a.y, a.z, c.x, c.y, c.z]
        }),
    );
    s.push_str("</Points>\n<Cells>\n");
    ints(&mut s, "Int64", "connectivity", 0..2 * m as u64);
    ints(&mut s, "Int64", "offsets", (1..=m as u64).map(|k| 2 * k));
    ints(&mut s, "UInt8", "types", std::iter::repeat_n(3, m));
    s.push_str("</Cells>\n<CellData Scalars=\"temperature\">\n");
    floats(
        &mut s,
        "temperature",
        1,
        lines.iter().map(|&(i, j, _)| {
            let (a, c) = ends(i, j);
            run.state().field.at(&nalgebra::center(&a, &c), t)
        }),
    );
    ints(
        &mut s,
        "UInt8",
        "intact",
        lines.iter().map(|&(_, _, ok)| u64::from(ok)),
    );
    s.push_str("</CellData>\n");
    footer(&mut s);
    s
}

/// The `.pvd` collection of the series `{stem}_{k:04}.vtu`, frame `k` at `times[k]`
/// (s; [`crate::RunState::frames`], so that a resumed run lists every frame at its
/// own time).
pub fn pvd(stem: &str, times: &[f64]) -> String {
    let mut s = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n",
    );
    for (k, t) in times.iter().enumerate() {
        let _ = writeln!(
            s,
            "<DataSet timestep=\"{t:.6e}\" file=\"{stem}_{k:04}.vtu\"/>"
        );
    }
    s.push_str("</Collection>\n</VTKFile>\n");
    s
}

/// A triangle mesh wall in its world pose (`x = o + Q x_b`).
fn mesh_vtu(m: &dem_core::wall::MeshWall) -> String {
    let (o, q) = (m.origin(), m.rotation());
    let tris = m.triangles();
    let mut s = String::new();
    header(&mut s, m.vertices().len(), tris.len());
    s.push_str("<Points>\n");
    floats(
        &mut s,
        "position",
        3,
        m.vertices().iter().flat_map(|v| {
            let x = o + q * v;
            [x.x, x.y, x.z]
        }),
    );
    s.push_str("</Points>\n<Cells>\n");
    ints(
        &mut s,
        "Int64",
        "connectivity",
        tris.iter().flat_map(|t| t.map(u64::from)),
    );
    ints(
        &mut s,
        "Int64",
        "offsets",
        (1..=tris.len() as u64).map(|k| 3 * k),
    );
    ints(&mut s, "UInt8", "types", std::iter::repeat_n(5, tris.len()));
    s.push_str("</Cells>\n");
    footer(&mut s);
    s
}

/// The drum as a surface: the analytic drum as `n = 72` quads around its axis (its
/// curved face), a faceted drum as its own triangles in their world pose.
pub fn drum_vtu(run: &CaseRun) -> String {
    let w = run.world();
    let c = match w.walls().get(run.state().drum) {
        WallKind::Cylinder(c) => c,
        WallKind::Mesh(m) => return mesh_vtu(m),
        WallKind::Plane(_) => return String::new(),
    };
    let n = 72usize;
    let (o, r, half) = (c.centre(), c.radius(), 0.5 * c.width());
    let mut s = String::new();
    header(&mut s, 2 * n, n);
    s.push_str("<Points>\n");
    floats(
        &mut s,
        "position",
        3,
        (0..n).flat_map(|k| {
            let a = 2.0 * std::f64::consts::PI * k as f64 / n as f64;
            let (x, z) = (o.x + r * a.cos(), o.z + r * a.sin());
            [x, o.y - half, z, x, o.y + half, z]
        }),
    );
    s.push_str("</Points>\n<Cells>\n");
    ints(
        &mut s,
        "Int64",
        "connectivity",
        (0..n as u64).flat_map(|k| {
            let m = n as u64;
            let (a, b) = (2 * k, 2 * ((k + 1) % m));
            [a, a + 1, b + 1, b]
        }),
    );
    ints(&mut s, "Int64", "offsets", (1..=n as u64).map(|k| 4 * k));
    ints(&mut s, "UInt8", "types", std::iter::repeat_n(9, n));
    s.push_str("</Cells>\n");
    footer(&mut s);
    s
}
