//! Specimen files: a compact versioned binary form, JSON, and VTK for ParaView.
//!
//! # Binary form (version 1, little-endian)
//!
//! | bytes | content |
//! |---|---|
//! | 8 | magic `PAVESPEC` |
//! | 4 | version `u32` = 1 |
//! | 4 + m | header length `u32`, then the header as JSON (mix, slab, model, seed, box) |
//! | 8 | stone count `u64` |
//! | 76 per stone | class `u16`, shape `u16`, size, volume, origin `x y z`, rotation `w i j k` (`f64`) |
//! | 8 | FNV-1a 64 checksum of every byte before it |
//!
//! 76 bytes a stone: a 60,000-stone slab is 4.6 MB. Every `f64` is stored bit for bit,
//! so a specimen read back is identical to the one written.

use crate::error::{PavementError, Result};
use crate::mix::MixDesign;
use crate::shape::StoneModel;
use crate::slab::Slab;
use crate::specimen::{Specimen, StoneGeometry};
use crate::stones::Stone;
use dem_core::na::{Point3, Quaternion, UnitQuaternion};
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::Path;

/// The magic bytes of a specimen file.
pub const MAGIC: &[u8; 8] = b"PAVESPEC";
/// The version written.
pub const VERSION: u32 = 1;
const STONE_BYTES: usize = 76;

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Header {
    mix: MixDesign,
    slab: Slab,
    model: StoneModel,
    seed: u64,
    box_size: [f64; 3],
}

/// Largest departure of a stored orientation's norm from 1 that is read: a written
/// unit quaternion departs by a few 1e-16; 1e-9 also passes quaternions written with
/// nine digits by another tool, and refuses anything that is not a rotation.
const QUATERNION_TOLERANCE: f64 = 1.0e-9;

fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h
}

/// The binary form of `specimen` (module docs).
pub fn to_bytes(specimen: &Specimen) -> Result<Vec<u8>> {
    let header = serde_json::to_vec(&Header {
        mix: specimen.mix.clone(),
        slab: specimen.slab,
        model: specimen.model,
        seed: specimen.seed,
        box_size: specimen.box_size,
    })
    .map_err(|e| PavementError::Format(e.to_string()))?;
    let n = specimen.stones.len();
    let mut out = Vec::with_capacity(32 + header.len() + n * STONE_BYTES);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&VERSION.to_le_bytes());
    out.extend_from_slice(&(header.len() as u32).to_le_bytes());
    out.extend_from_slice(&header);
    out.extend_from_slice(&(n as u64).to_le_bytes());
    for i in 0..n {
        let s = &specimen.stones[i];
        out.extend_from_slice(&(s.class as u16).to_le_bytes());
        out.extend_from_slice(&(s.shape as u16).to_le_bytes());
        let q = specimen.orientation[i].quaternion();
        let o = specimen.origin[i];
        for x in [s.size, s.volume, o.x, o.y, o.z, q.w, q.i, q.j, q.k] {
            out.extend_from_slice(&x.to_le_bytes());
        }
    }
    let h = fnv1a(&out);
    out.extend_from_slice(&h.to_le_bytes());
    Ok(out)
}

/// Reads the binary form, checking magic, version, lengths, checksum and every value.
pub fn from_bytes(bytes: &[u8]) -> Result<Specimen> {
    let bad = |m: &str| PavementError::Format(m.to_string());
    if bytes.len() < 32 || &bytes[..8] != MAGIC {
        return Err(bad("not a specimen file (magic PAVESPEC missing)"));
    }
    let (body, sum) = bytes.split_at(bytes.len() - 8);
    if fnv1a(body) != u64::from_le_bytes(sum.try_into().map_err(|_| bad("truncated"))?) {
        return Err(bad("checksum mismatch: the file is damaged"));
    }
    let u32_at = |k: usize| u32::from_le_bytes(body[k..k + 4].try_into().unwrap_or([0; 4]));
    let version = u32_at(8);
    if version != VERSION {
        return Err(PavementError::Format(format!(
            "version {version} is not supported (this build reads {VERSION})"
        )));
    }
    let hl = u32_at(12) as usize;
    let mut k = 16 + hl;
    if body.len() < k + 8 {
        return Err(bad("truncated header"));
    }
    let header: Header =
        serde_json::from_slice(&body[16..k]).map_err(|e| PavementError::Format(e.to_string()))?;
    let n = u64::from_le_bytes(body[k..k + 8].try_into().unwrap_or([0; 8])) as usize;
    k += 8;
    if n.checked_mul(STONE_BYTES).and_then(|b| b.checked_add(k)) != Some(body.len()) {
        return Err(bad("stone count does not match the file length"));
    }
    header.mix.validate()?;
    header.slab.validate()?;
    if let StoneModel::Clumps { pebbles } = header.model
        && !(1..=crate::scene::MAX_PEBBLES).contains(&pebbles)
    {
        return Err(PavementError::Format(format!(
            "stone model: {pebbles} pebbles per clump (1 to {} allowed)",
            crate::scene::MAX_PEBBLES
        )));
    }
    if let Some(v) = header
        .box_size
        .iter()
        .find(|v| !(v.is_finite() && **v > 0.0))
    {
        return Err(PavementError::Format(format!(
            "box_size: {v} m (each side must be finite and > 0)"
        )));
    }
    let classes = header
        .mix
        .gradation
        .stone_classes(header.mix.cut_size_mm)?
        .len();
    let mut stones = Vec::with_capacity(n);
    let mut origin = Vec::with_capacity(n);
    let mut orientation = Vec::with_capacity(n);
    for i in 0..n {
        let r = &body[k + i * STONE_BYTES..k + (i + 1) * STONE_BYTES];
        let class = u16::from_le_bytes([r[0], r[1]]) as u32;
        let shape = u16::from_le_bytes([r[2], r[3]]) as u32;
        let f: Vec<f64> = (0..9)
            .map(|j| f64::from_le_bytes(r[4 + 8 * j..12 + 8 * j].try_into().unwrap_or([0; 8])))
            .collect();
        let fields = ["size", "volume", "x", "y", "z", "qw", "qi", "qj", "qk"];
        if let Some(j) = f.iter().position(|x| !x.is_finite()) {
            return Err(PavementError::Format(format!(
                "stone {i}: {} = {} (must be finite)",
                fields[j], f[j]
            )));
        }
        if let Some(j) = (0..2).find(|&j| f[j] <= 0.0) {
            return Err(PavementError::Format(format!(
                "stone {i}: {} = {} (must be > 0)",
                fields[j], f[j]
            )));
        }
        if shape >= 5 {
            return Err(PavementError::Format(format!(
                "stone {i}: shape {shape} (the shapes of Fig. 3 are 0 to 4)"
            )));
        }
        if class as usize >= classes {
            return Err(PavementError::Format(format!(
                "stone {i}: class {class} (the mix has {classes} stone classes)"
            )));
        }
        // Written from a unit quaternion: its norm is 1 to rounding (a few 1e-16).
        let norm = (f[5] * f[5] + f[6] * f[6] + f[7] * f[7] + f[8] * f[8]).sqrt();
        if (norm - 1.0).abs() > QUATERNION_TOLERANCE {
            return Err(PavementError::Format(format!(
                "stone {i}: orientation quaternion of norm {norm} (must be a unit quaternion)"
            )));
        }
        stones.push(Stone {
            class,
            shape,
            size: f[0],
            volume: f[1],
        });
        origin.push(Point3::new(f[2], f[3], f[4]));
        // Stored from a unit quaternion: taken as is, so the bits survive.
        orientation.push(UnitQuaternion::new_unchecked(Quaternion::new(
            f[5], f[6], f[7], f[8],
        )));
    }
    Ok(Specimen {
        mix: header.mix,
        slab: header.slab,
        model: header.model,
        seed: header.seed,
        box_size: header.box_size,
        stones,
        origin,
        orientation,
    })
}

/// Writes the binary form to `path`.
pub fn save(path: &Path, specimen: &Specimen) -> Result<()> {
    let bytes = to_bytes(specimen)?;
    std::fs::write(path, bytes).map_err(|e| io_err(path, e))
}

/// Reads a binary specimen file.
pub fn load(path: &Path) -> Result<Specimen> {
    let bytes = std::fs::read(path).map_err(|e| io_err(path, e))?;
    from_bytes(&bytes)
}

fn io_err(path: &Path, e: std::io::Error) -> PavementError {
    PavementError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

/// The specimen as JSON (serde form of [`Specimen`]).
pub fn to_json(specimen: &Specimen) -> Result<String> {
    serde_json::to_string(specimen).map_err(|e| PavementError::Format(e.to_string()))
}

/// VTK XML unstructured grid of the stones' polyhedra (triangles, cell data `stone`
/// and `class`); for spheres, the pebbles file of `dem_core::io::vtk::bodies_vtu` is
/// the whole picture and this lists none.
pub fn polyhedra_vtu(specimen: &Specimen, geometry: &StoneGeometry) -> String {
    let mut pts = String::new();
    let mut conn = String::new();
    let mut offs = String::new();
    let mut stone = String::new();
    let mut class = String::new();
    let (mut np, mut nc) = (0usize, 0usize);
    if let StoneModel::Clumps { .. } = specimen.model {
        for (i, s) in specimen.stones.iter().enumerate() {
            let poly = &geometry.shapes[s.shape as usize].polyhedron;
            let (o, q) = (specimen.origin[i], specimen.orientation[i]);
            for v in poly.vertices() {
                let x = o + q * (v.coords * s.size);
                let _ = write!(pts, "{:e} {:e} {:e} ", x.x, x.y, x.z);
            }
            for f in poly.faces() {
                let _ = write!(
                    conn,
                    "{} {} {} ",
                    np + f[0] as usize,
                    np + f[1] as usize,
                    np + f[2] as usize
                );
                nc += 1;
                let _ = write!(offs, "{} ", 3 * nc);
                let _ = write!(stone, "{i} ");
                let _ = write!(class, "{} ", s.class);
            }
            np += poly.vertices().len();
        }
    }
    let types = "5 ".repeat(nc);
    format!(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n<UnstructuredGrid>\n<Piece NumberOfPoints=\"{np}\" NumberOfCells=\"{nc}\">\n<Points><DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">{pts}</DataArray></Points>\n<Cells>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">{conn}</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">{offs}</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">{types}</DataArray>\n</Cells>\n<CellData><DataArray type=\"Int64\" Name=\"stone\" format=\"ascii\">{stone}</DataArray><DataArray type=\"Int64\" Name=\"class\" format=\"ascii\">{class}</DataArray></CellData>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n"
    )
}
