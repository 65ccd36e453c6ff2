//! VTK XML output for ParaView: bodies and contacts as `.vtu` files, a time series as
//! `.pvd` collections.
//!
//! Bodies are points (vertex cells) with point data `id`, `radius` (m), `velocity`
//! (m/s), `angular_velocity` (rad/s), `force` (N) and `contacts` (touching contacts,
//! walls included); show them with ParaView's Point Gaussian representation scaled by
//! `radius`. Contacts are line cells between the two centres of each touching body pair,
//! with cell data `normal_force` (N), `force` (N, on the first body) and `overlap` (m).
//! Files are ASCII, written atomically.

use super::write_atomic;
use crate::World;
use crate::error::Result;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

fn vec_array(out: &mut String, name: &str, it: impl Iterator<Item = [f64; 3]>) {
    let _ = writeln!(
        out,
        "<DataArray type=\"Float64\" Name=\"{name}\" NumberOfComponents=\"3\" format=\"ascii\">"
    );
    for v in it {
        let _ = writeln!(out, "{:e} {:e} {:e}", v[0], v[1], v[2]);
    }
    out.push_str("</DataArray>\n");
}

fn scalar_array<T: std::fmt::LowerExp>(
    out: &mut String,
    ty: &str,
    name: &str,
    it: impl Iterator<Item = T>,
) {
    let _ = writeln!(
        out,
        "<DataArray type=\"{ty}\" Name=\"{name}\" format=\"ascii\">"
    );
    for v in it {
        let _ = writeln!(out, "{v:e}");
    }
    out.push_str("</DataArray>\n");
}

fn int_array(out: &mut String, name: &str, it: impl Iterator<Item = u64>) {
    let _ = writeln!(
        out,
        "<DataArray type=\"Int64\" Name=\"{name}\" format=\"ascii\">"
    );
    for v in it {
        let _ = writeln!(out, "{v}");
    }
    out.push_str("</DataArray>\n");
}

fn cells(out: &mut String, n: usize, per: usize, ty: u8) {
    int_array(out, "connectivity", 0..(n * per) as u64);
    int_array(out, "offsets", (1..=n as u64).map(|k| k * per as u64));
    let _ = writeln!(
        out,
        "<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">"
    );
    for _ in 0..n {
        let _ = writeln!(out, "{ty}");
    }
    out.push_str("</DataArray>\n");
}

/// The bodies of `world` as a VTK unstructured grid document (positions as stored:
/// wrapped into the box in a periodic domain).
pub fn bodies_vtu(world: &World) -> String {
    let b = world.bodies();
    let n = b.len();
    let counts = world.contact_counts();
    let mut s = String::new();
    s.push_str("<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n<UnstructuredGrid>\n");
    let _ = writeln!(s, "<Piece NumberOfPoints=\"{n}\" NumberOfCells=\"{n}\">");
    s.push_str("<PointData Scalars=\"radius\" Vectors=\"velocity\">\n");
    int_array(&mut s, "id", (0..n).map(|i| b.id(i)));
    scalar_array(&mut s, "Float64", "radius", (0..n).map(|i| b.radius(i)));
    vec_array(&mut s, "velocity", (0..n).map(|i| b.velocity(i).into()));
    vec_array(
        &mut s,
        "angular_velocity",
        (0..n).map(|i| b.angular_velocity(i).into()),
    );
    vec_array(&mut s, "force", (0..n).map(|i| b.force(i).into()));
    int_array(&mut s, "contacts", counts.iter().map(|&c| c as u64));
    s.push_str("</PointData>\n<Points>\n");
    vec_array(
        &mut s,
        "position",
        (0..n).map(|i| b.position(i).coords.into()),
    );
    s.push_str("</Points>\n<Cells>\n");
    cells(&mut s, n, 1, 1);
    s.push_str("</Cells>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n");
    s
}

/// The touching body pairs of `world` as a VTK unstructured grid of lines (from `x_i`
/// to `x_i + min_image(x_j − x_i)` in a periodic domain, so a pair across the boundary
/// is drawn as the short line out of the box, not across it).
pub fn contacts_vtu(world: &World) -> String {
    let b = world.bodies();
    let c = world.contacts();
    let touching: Vec<usize> = (0..c.len()).filter(|&k| c.state(k).overlap > 0.0).collect();
    let m = touching.len();
    let mut s = String::new();
    s.push_str("<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n<UnstructuredGrid>\n");
    let _ = writeln!(
        s,
        "<Piece NumberOfPoints=\"{}\" NumberOfCells=\"{m}\">",
        2 * m
    );
    s.push_str("<CellData Scalars=\"normal_force\">\n");
    scalar_array(
        &mut s,
        "Float64",
        "normal_force",
        touching.iter().map(|&k| c.state(k).normal_force),
    );
    vec_array(
        &mut s,
        "force",
        touching.iter().map(|&k| c.state(k).force.into()),
    );
    scalar_array(
        &mut s,
        "Float64",
        "overlap",
        touching.iter().map(|&k| c.state(k).overlap),
    );
    s.push_str("</CellData>\n<Points>\n");
    vec_array(
        &mut s,
        "position",
        touching.iter().flat_map(|&k| {
            // In a periodic domain the line runs to the minimum image of `j`.
            let (i, j) = c.pair(k);
            let xi = b.position(i).coords;
            let xj = xi + world.periodic().min_image(b.position(j).coords - xi);
            [xi.into(), xj.into()]
        }),
    );
    s.push_str("</Points>\n<Cells>\n");
    cells(&mut s, m, 2, 3);
    s.push_str("</Cells>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n");
    s
}

/// A time series of body and contact files with their `.pvd` collections, e.g.
/// `out/run_bodies_000000.vtu` … and `out/run_bodies.pvd`. Write frame 0 before the
/// first step so the series starts at the initial state.
#[derive(Debug, Clone)]
pub struct VtkSeries {
    dir: PathBuf,
    stem: String,
    frames: Vec<(f64, String, String)>,
}

impl VtkSeries {
    /// A series in directory `dir` with file names starting with `stem`.
    pub fn new(dir: &Path, stem: &str) -> VtkSeries {
        VtkSeries {
            dir: dir.to_path_buf(),
            stem: stem.to_owned(),
            frames: Vec::new(),
        }
    }

    /// Writes the current state as the next frame and refreshes both `.pvd` files.
    pub fn write(&mut self, world: &World) -> Result<()> {
        let k = self.frames.len();
        let bodies = format!("{}_bodies_{k:06}.vtu", self.stem);
        let contacts = format!("{}_contacts_{k:06}.vtu", self.stem);
        write_atomic(&self.dir.join(&bodies), bodies_vtu(world).as_bytes())?;
        write_atomic(&self.dir.join(&contacts), contacts_vtu(world).as_bytes())?;
        self.frames.push((world.time(), bodies, contacts));
        for (which, pick) in [("bodies", 0usize), ("contacts", 1)] {
            let mut pvd = String::from(
                "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n",
            );
            for (t, b, c) in &self.frames {
                let file = if pick == 0 { b } else { c };
                let _ = writeln!(
                    pvd,
                    "<DataSet timestep=\"{t:e}\" group=\"\" part=\"0\" file=\"{file}\"/>"
                );
            }
            pvd.push_str("</Collection>\n</VTKFile>\n");
            write_atomic(
                &self.dir.join(format!("{}_{which}.pvd", self.stem)),
                pvd.as_bytes(),
            )?;
        }
        Ok(())
    }

    /// Number of frames written.
    pub fn len(&self) -> usize {
        self.frames.len()
    }

    /// Whether no frame was written.
    pub fn is_empty(&self) -> bool {
        self.frames.is_empty()
    }
}
