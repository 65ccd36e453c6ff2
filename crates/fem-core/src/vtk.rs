//! VTK XML output: unstructured grids (`.vtu`, ASCII) and time series (`.pvd`), read by
//! ParaView and VisIt (VTK file formats, Kitware, "XML File Formats").
//!
//! Scalars and 3-vectors ([`VtuData`]) are written. Point data are given per mesh node (for a P2 field, its first `n_nodes` DOF values,
//! the vertex values); cell data per cell. The region tag of every cell is written as the
//! cell field `region`.

use crate::error::{FemError, Result};
use crate::mesh::{Dim, Mesh};
use std::fmt::Write as _;
use std::path::Path;

/// A named data array: one value per node (point data) or per cell (cell data).
pub type DataArray<'a> = (&'a str, &'a [f64]);

/// A named vector array: one 3-vector per node or per cell (e.g. B in T, J in A/m²;
/// the real and imaginary parts of a phasor as two arrays).
pub type VectorArray<'a> = (&'a str, &'a [[f64; 3]]);

/// Everything written with a mesh: scalar and vector arrays on nodes and on cells.
#[derive(Debug, Clone, Copy, Default)]
pub struct VtuData<'a> {
    /// Scalars per node.
    pub point: &'a [DataArray<'a>],
    /// Scalars per cell.
    pub cell: &'a [DataArray<'a>],
    /// 3-vectors per node.
    pub point_vectors: &'a [VectorArray<'a>],
    /// 3-vectors per cell.
    pub cell_vectors: &'a [VectorArray<'a>],
}

fn io_err(path: &Path, e: std::io::Error) -> FemError {
    FemError::Io {
        path: path.display().to_string(),
        reason: e.to_string(),
    }
}

/// The `.vtu` document of `mesh` with point and cell data, as a string.
pub fn vtu_string(
    mesh: &Mesh,
    point_data: &[DataArray],
    cell_data: &[DataArray],
) -> Result<String> {
    vtu_document(
        mesh,
        &VtuData {
            point: point_data,
            cell: cell_data,
            ..VtuData::default()
        },
    )
}

fn write_vectors(s: &mut String, name: &str, v: &[[f64; 3]]) {
    let _ = writeln!(
        s,
        "<DataArray type=\"Float64\" Name=\"{name}\" NumberOfComponents=\"3\" format=\"ascii\">"
    );
    for x in v {
        let _ = writeln!(s, "{:e} {:e} {:e}", x[0], x[1], x[2]);
    }
    let _ = writeln!(s, "</DataArray>");
}

/// The `.vtu` document of `mesh` with scalar and vector data, as a string.
pub fn vtu_document(mesh: &Mesh, data: &VtuData) -> Result<String> {
    let point_data = data.point;
    let cell_data = data.cell;
    let nn = mesh.n_nodes();
    let nc = mesh.n_cells();
    for (name, v) in point_data {
        if v.len() < nn {
            return Err(FemError::LengthMismatch {
                what: "vtk point data (one value per node)",
                expected: nn,
                got: v.len(),
            });
        }
        let _ = name;
    }
    for (_, v) in data.point_vectors {
        if v.len() < nn {
            return Err(FemError::LengthMismatch {
                what: "vtk point vectors (one per node)",
                expected: nn,
                got: v.len(),
            });
        }
    }
    for (_, v) in data.cell_vectors {
        if v.len() != nc {
            return Err(FemError::LengthMismatch {
                what: "vtk cell vectors (one per cell)",
                expected: nc,
                got: v.len(),
            });
        }
    }
    for (_, v) in cell_data {
        if v.len() != nc {
            return Err(FemError::LengthMismatch {
                what: "vtk cell data (one value per cell)",
                expected: nc,
                got: v.len(),
            });
        }
    }
    let mut s = String::new();
    let _ = writeln!(s, "<?xml version=\"1.0\"?>");
    let _ = writeln!(
        s,
        "<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">"
    );
    let _ = writeln!(s, "<UnstructuredGrid>");
    let _ = writeln!(s, "<Piece NumberOfPoints=\"{nn}\" NumberOfCells=\"{nc}\">");
    let _ = writeln!(s, "<PointData>");
    for (name, v) in point_data {
        let _ = writeln!(
            s,
            "<DataArray type=\"Float64\" Name=\"{name}\" format=\"ascii\">"
        );
        for x in &v[..nn] {
            let _ = write!(s, "{x:e} ");
        }
        let _ = writeln!(s, "\n</DataArray>");
    }
    for (name, v) in data.point_vectors {
        write_vectors(&mut s, name, &v[..nn]);
    }
    let _ = writeln!(s, "</PointData>");
    let _ = writeln!(s, "<CellData>");
    let _ = writeln!(
        s,
        "<DataArray type=\"Int32\" Name=\"region\" format=\"ascii\">"
    );
    for r in mesh.regions() {
        let _ = write!(s, "{r} ");
    }
    let _ = writeln!(s, "\n</DataArray>");
    for (name, v) in cell_data {
        let _ = writeln!(
            s,
            "<DataArray type=\"Float64\" Name=\"{name}\" format=\"ascii\">"
        );
        for x in v.iter() {
            let _ = write!(s, "{x:e} ");
        }
        let _ = writeln!(s, "\n</DataArray>");
    }
    for (name, v) in data.cell_vectors {
        write_vectors(&mut s, name, v);
    }
    let _ = writeln!(s, "</CellData>");
    let _ = writeln!(s, "<Points>");
    let _ = writeln!(
        s,
        "<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">"
    );
    for p in mesh.nodes() {
        let _ = writeln!(s, "{:e} {:e} {:e}", p.x, p.y, p.z);
    }
    let _ = writeln!(s, "</DataArray>\n</Points>");
    let _ = writeln!(s, "<Cells>");
    let _ = writeln!(
        s,
        "<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">"
    );
    for c in 0..nc {
        for v in mesh.cell(c) {
            let _ = write!(s, "{v} ");
        }
        s.push('\n');
    }
    let _ = writeln!(s, "</DataArray>");
    let _ = writeln!(
        s,
        "<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">"
    );
    let npc = mesh.dim().nodes_per_cell();
    for c in 0..nc {
        let _ = write!(s, "{} ", (c + 1) * npc);
    }
    let _ = writeln!(s, "\n</DataArray>");
    // VTK cell types: 5 = triangle, 10 = tetrahedron
    let ty = match mesh.dim() {
        Dim::Two => 5,
        Dim::Three => 10,
    };
    let _ = writeln!(
        s,
        "<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">"
    );
    for _ in 0..nc {
        let _ = write!(s, "{ty} ");
    }
    let _ = writeln!(
        s,
        "\n</DataArray>\n</Cells>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>"
    );
    Ok(s)
}

/// Writes `mesh` with its data to `path` (`.vtu`).
pub fn write_vtu(
    path: &Path,
    mesh: &Mesh,
    point_data: &[DataArray],
    cell_data: &[DataArray],
) -> Result<()> {
    let s = vtu_string(mesh, point_data, cell_data)?;
    std::fs::write(path, s).map_err(|e| io_err(path, e))
}

/// Writes `mesh` with scalar and vector data to `path` (`.vtu`).
pub fn write_vtu_data(path: &Path, mesh: &Mesh, data: &VtuData) -> Result<()> {
    let s = vtu_document(mesh, data)?;
    std::fs::write(path, s).map_err(|e| io_err(path, e))
}

/// Writes a `.pvd` collection of `(time in s, .vtu file name relative to the .pvd)`.
pub fn write_pvd(path: &Path, steps: &[(f64, String)]) -> Result<()> {
    let mut s = String::new();
    let _ = writeln!(s, "<?xml version=\"1.0\"?>");
    let _ = writeln!(
        s,
        "<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>"
    );
    for (t, f) in steps {
        let _ = writeln!(s, "<DataSet timestep=\"{t:e}\" part=\"0\" file=\"{f}\"/>");
    }
    let _ = writeln!(s, "</Collection>\n</VTKFile>");
    std::fs::write(path, s).map_err(|e| io_err(path, e))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generate::rectangle;

    #[test]
    fn vtu_has_counts_connectivity_and_refuses_short_data() {
        let m = rectangle([0.0, 0.0], [1.0, 1.0], [1, 1], None).unwrap();
        let t = [1.0, 2.0, 3.0, 4.0];
        let s = vtu_string(&m, &[("T", &t)], &[]).unwrap();
        assert!(s.contains("NumberOfPoints=\"4\" NumberOfCells=\"2\""));
        assert!(s.contains("0 1 3 \n0 3 2 \n"));
        assert!(s.contains("3 6 "));
        assert!(vtu_string(&m, &[("T", &t[..3])], &[]).is_err());
        let b = [[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]];
        let d = VtuData {
            cell_vectors: &[("B", &b)],
            point_vectors: &[("A", &[[0.5, 0.0, 0.0]; 4])],
            ..VtuData::default()
        };
        let s = vtu_document(&m, &d).unwrap();
        assert!(s.contains("Name=\"B\" NumberOfComponents=\"3\""));
        assert!(s.contains("4e0 5e0 6e0\n"));
        assert!(s.contains("Name=\"A\" NumberOfComponents=\"3\""));
        let short = VtuData {
            cell_vectors: &[("B", &b[..1])],
            ..VtuData::default()
        };
        assert!(vtu_document(&m, &short).is_err());
    }
}
