//! VTK XML output: unstructured grids (`.vtu`) and time series (`.pvd`), read by
//! ParaView and VisIt (VTK file formats, Kitware, "XML File Formats").
//!
//! Two encodings ([`VtuEncoding`]): ASCII (each value in Rust's shortest round-trip form,
//! lossless and readable) and inline binary (`format="binary"`: each array's
//! little-endian bytes, preceded by their count as a `UInt64` header, base64-encoded in
//! one stream, as VTK's own writers do with `header_type="UInt64"`), lossless too, about
//! half the ASCII size for `f64` data of full precision, and written without formatting
//! numbers.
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

/// How the arrays of a `.vtu` document are written.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum VtuEncoding {
    /// Text (`format="ascii"`).
    #[default]
    Ascii,
    /// Inline base64 of the little-endian bytes behind a `UInt64` byte count
    /// (`format="binary"`, `header_type="UInt64"`).
    Base64,
}

const B64: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

/// Standard base64 (RFC 4648 §4, with `=` padding) of `bytes`, appended to `out`.
fn base64_into(out: &mut String, bytes: &[u8]) {
    out.reserve(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            chunk.get(1).copied().unwrap_or(0),
            chunk.get(2).copied().unwrap_or(0),
        ];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for k in 0..4 {
            if k <= chunk.len() {
                out.push(B64[((n >> (18 - 6 * k)) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
}

/// One `<DataArray>` in inline binary: the `UInt64` byte count, then `data`.
fn binary_array(s: &mut String, ty: &str, name: Option<&str>, components: usize, data: &[u8]) {
    let name = name.map_or(String::new(), |n| format!(" Name=\"{n}\""));
    let comps = if components > 1 {
        format!(" NumberOfComponents=\"{components}\"")
    } else {
        String::new()
    };
    let _ = writeln!(
        s,
        "<DataArray type=\"{ty}\"{name}{comps} format=\"binary\">"
    );
    let mut block = Vec::with_capacity(8 + data.len());
    block.extend_from_slice(&(data.len() as u64).to_le_bytes());
    block.extend_from_slice(data);
    base64_into(s, &block);
    let _ = writeln!(s, "\n</DataArray>");
}

fn f64_bytes<'a>(v: impl IntoIterator<Item = &'a f64>) -> Vec<u8> {
    v.into_iter().flat_map(|x| x.to_le_bytes()).collect()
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

fn write_vectors(s: &mut String, name: &str, v: &[[f64; 3]], enc: VtuEncoding) {
    if enc == VtuEncoding::Base64 {
        binary_array(s, "Float64", Some(name), 3, &f64_bytes(v.iter().flatten()));
        return;
    }
    let _ = writeln!(
        s,
        "<DataArray type=\"Float64\" Name=\"{name}\" NumberOfComponents=\"3\" format=\"ascii\">"
    );
    for x in v {
        let _ = writeln!(s, "{:e} {:e} {:e}", x[0], x[1], x[2]);
    }
    let _ = writeln!(s, "</DataArray>");
}

/// The `.vtu` document of `mesh` with scalar and vector data, as a string (ASCII).
pub fn vtu_document(mesh: &Mesh, data: &VtuData) -> Result<String> {
    vtu_document_encoded(mesh, data, VtuEncoding::Ascii)
}

/// The `.vtu` document of `mesh` with scalar and vector data in `encoding`, as a string.
pub fn vtu_document_encoded(mesh: &Mesh, data: &VtuData, encoding: VtuEncoding) -> Result<String> {
    let bin = encoding == VtuEncoding::Base64;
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
    let header = if bin { " header_type=\"UInt64\"" } else { "" };
    let _ = writeln!(
        s,
        "<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\"{header}>"
    );
    let _ = writeln!(s, "<UnstructuredGrid>");
    let _ = writeln!(s, "<Piece NumberOfPoints=\"{nn}\" NumberOfCells=\"{nc}\">");
    let _ = writeln!(s, "<PointData>");
    for (name, v) in point_data {
        if bin {
            binary_array(&mut s, "Float64", Some(name), 1, &f64_bytes(&v[..nn]));
            continue;
        }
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
        write_vectors(&mut s, name, &v[..nn], encoding);
    }
    let _ = writeln!(s, "</PointData>");
    let _ = writeln!(s, "<CellData>");
    if bin {
        let bytes: Vec<u8> = mesh
            .regions()
            .iter()
            .flat_map(|&r| (r as i32).to_le_bytes())
            .collect();
        binary_array(&mut s, "Int32", Some("region"), 1, &bytes);
    } else {
        let _ = writeln!(
            s,
            "<DataArray type=\"Int32\" Name=\"region\" format=\"ascii\">"
        );
        for r in mesh.regions() {
            let _ = write!(s, "{r} ");
        }
        let _ = writeln!(s, "\n</DataArray>");
    }
    for (name, v) in cell_data {
        if bin {
            binary_array(&mut s, "Float64", Some(name), 1, &f64_bytes(v.iter()));
            continue;
        }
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
        write_vectors(&mut s, name, v, encoding);
    }
    let _ = writeln!(s, "</CellData>");
    let npc = mesh.dim().nodes_per_cell();
    // VTK cell types: 5 = triangle, 10 = tetrahedron
    let ty: u8 = match mesh.dim() {
        Dim::Two => 5,
        Dim::Three => 10,
    };
    if bin {
        let points: Vec<u8> = mesh
            .nodes()
            .iter()
            .flat_map(|p| [p.x, p.y, p.z])
            .flat_map(f64::to_le_bytes)
            .collect();
        s.push_str("<Points>\n");
        binary_array(&mut s, "Float64", None, 3, &points);
        s.push_str("</Points>\n<Cells>\n");
        // indices as Int32 while they fit (8 base64 characters less per index)
        let ints = |v: &mut dyn Iterator<Item = usize>| -> (&'static str, Vec<u8>) {
            if nc * npc <= i32::MAX as usize && nn <= i32::MAX as usize {
                ("Int32", v.flat_map(|x| (x as i32).to_le_bytes()).collect())
            } else {
                ("Int64", v.flat_map(|x| (x as i64).to_le_bytes()).collect())
            }
        };
        let (t, conn) = ints(&mut (0..nc).flat_map(|c| mesh.cell(c).iter().copied()));
        binary_array(&mut s, t, Some("connectivity"), 1, &conn);
        let (t, offsets) = ints(&mut (0..nc).map(|c| (c + 1) * npc));
        binary_array(&mut s, t, Some("offsets"), 1, &offsets);
        binary_array(&mut s, "UInt8", Some("types"), 1, &vec![ty; nc]);
        s.push_str("</Cells>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n");
        return Ok(s);
    }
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
    for c in 0..nc {
        let _ = write!(s, "{} ", (c + 1) * npc);
    }
    let _ = writeln!(s, "\n</DataArray>");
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

/// Writes `mesh` with scalar and vector data to `path` (`.vtu`, ASCII).
pub fn write_vtu_data(path: &Path, mesh: &Mesh, data: &VtuData) -> Result<()> {
    write_vtu_data_encoded(path, mesh, data, VtuEncoding::Ascii)
}

/// Writes `mesh` with scalar and vector data to `path` (`.vtu`) in `encoding`.
pub fn write_vtu_data_encoded(
    path: &Path,
    mesh: &Mesh,
    data: &VtuData,
    encoding: VtuEncoding,
) -> Result<()> {
    let s = vtu_document_encoded(mesh, data, encoding)?;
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
    use std::f64::consts::PI;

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

    #[test]
    fn base64_matches_the_rfc_4648_test_vectors() {
        // RFC 4648 §10
        for (plain, coded) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            let mut s = String::new();
            base64_into(&mut s, plain.as_bytes());
            assert_eq!(s, coded);
        }
    }

    /// Base64 decoding, written here independently of the encoder.
    fn unbase64(t: &str) -> Vec<u8> {
        let val = |c: u8| match c {
            b'A'..=b'Z' => c - b'A',
            b'a'..=b'z' => c - b'a' + 26,
            b'0'..=b'9' => c - b'0' + 52,
            b'+' => 62,
            b'/' => 63,
            _ => panic!("not base64: {c}"),
        };
        let t: Vec<u8> = t.bytes().filter(|c| !c.is_ascii_whitespace()).collect();
        let mut out = Vec::new();
        for q in t.chunks(4) {
            let pad = q.iter().filter(|&&c| c == b'=').count();
            let n = q
                .iter()
                .map(|&c| if c == b'=' { 0 } else { u32::from(val(c)) })
                .fold(0u32, |n, v| (n << 6) | v);
            out.extend_from_slice(&n.to_be_bytes()[1..4 - pad]);
        }
        out
    }

    /// The payload of the binary `<DataArray>` named `name`, its byte-count header checked.
    fn binary_payload(doc: &str, name: &str) -> Vec<u8> {
        let start = doc.find(&format!("Name=\"{name}\"")).unwrap();
        let body = &doc[start..];
        let open = body.find('>').unwrap() + 1;
        let close = body.find("</DataArray>").unwrap();
        let raw = unbase64(&body[open..close]);
        let (head, data) = raw.split_at(8);
        assert_eq!(
            u64::from_le_bytes(head.try_into().unwrap()) as usize,
            data.len()
        );
        data.to_vec()
    }

    #[test]
    fn base64_vtu_carries_the_same_bits_as_the_data() {
        let m = rectangle([0.0, 0.0], [1.0, 1.0], [30, 20], None).unwrap();
        let t: Vec<f64> = (0..m.n_nodes())
            .map(|i| (i as f64 + 0.1).sqrt() * PI)
            .collect();
        let q: Vec<f64> = (0..m.n_cells()).map(|c| -1.0 / (c as f64 + 3.0)).collect();
        let b: Vec<[f64; 3]> = (0..m.n_cells())
            .map(|c| [c as f64, 1e-300, f64::MAX])
            .collect();
        let d = VtuData {
            point: &[("T", &t)],
            cell: &[("q", &q)],
            cell_vectors: &[("B", &b)],
            ..VtuData::default()
        };
        let doc = vtu_document_encoded(&m, &d, VtuEncoding::Base64).unwrap();
        assert!(doc.contains("header_type=\"UInt64\""));
        assert!(!doc.contains("format=\"ascii\""));
        let f64s = |bytes: Vec<u8>| -> Vec<u64> {
            bytes
                .chunks_exact(8)
                .map(|c| u64::from_le_bytes(c.try_into().unwrap()))
                .collect()
        };
        let bits = |v: &[f64]| -> Vec<u64> { v.iter().map(|x| x.to_bits()).collect() };
        assert_eq!(f64s(binary_payload(&doc, "T")), bits(&t));
        assert_eq!(f64s(binary_payload(&doc, "q")), bits(&q));
        let flat: Vec<f64> = b.iter().flatten().copied().collect();
        assert_eq!(f64s(binary_payload(&doc, "B")), bits(&flat));
        let conn: Vec<u32> = binary_payload(&doc, "connectivity")
            .chunks_exact(4)
            .map(|c| u32::from_le_bytes(c.try_into().unwrap()))
            .collect();
        let want: Vec<u32> = (0..m.n_cells())
            .flat_map(|c| m.cell(c).iter().map(|&v| v as u32))
            .collect();
        assert_eq!(conn, want);
        assert!(doc.contains("<DataArray type=\"Int32\" Name=\"connectivity\""));
        let regions = binary_payload(&doc, "region");
        assert_eq!(regions.len(), 4 * m.n_cells());
        assert_eq!(binary_payload(&doc, "types"), vec![5u8; m.n_cells()]);
        // a float array takes 10.7 characters per value in base64 against about 20 in
        // ASCII (these values have 16–17 significant digits): under 60 % of the room
        let ascii = vtu_document(&m, &d).unwrap();
        let text = |doc: &str| {
            let a = doc.find("Name=\"T\"").unwrap();
            doc[a..].find("</DataArray>").unwrap()
        };
        assert!(
            text(&doc) < text(&ascii) * 3 / 5,
            "{} vs {}",
            text(&doc),
            text(&ascii)
        );
    }
}
