//! Gmsh MSH 4.1 reader, ASCII and binary (Gmsh reference manual, §10.1 "MSH file
//! format", version 4.1).
//!
//! Read: `$MeshFormat`, `$PhysicalNames`, `$Entities`, `$Nodes`, `$Elements`; other
//! sections are skipped. The mesh dimension is the highest of the triangles (type 2, or
//! 9 = 6-node) and tetrahedra (type 4, or 11 = 10-node) present; of a second-order element
//! only the corner nodes are kept (straight-sided cells). Cells take as region tag the
//! first physical tag of their entity (0 if it has none); elements one dimension lower
//! (lines in 2D, type 1 or 8; triangles in 3D) whose entity has a physical tag become
//! boundary facets with that tag. Nodes used by no cell (geometry points) are dropped.
//! Cells with negative orientation are reordered (Gmsh does not guarantee one
//! orientation); degenerate cells and facets that are not faces of the mesh are refused
//! by [`Mesh::new`].
//!
//! Export from Gmsh with `-format msh41` (and `-bin` for binary); physical groups are
//! required for boundary tags.

use crate::error::{FemError, Result};
use crate::mesh::{Dim, Mesh, signed_measure};
use nalgebra::Point3;
use std::collections::{BTreeMap, HashMap};
use std::path::Path;

/// A mesh read from Gmsh with the names of its physical groups.
#[derive(Debug, Clone)]
pub struct GmshMesh {
    /// The mesh (region tags and facet tags are physical tags).
    pub mesh: Mesh,
    /// `(dimension, physical tag) → name` from `$PhysicalNames`.
    pub physical_names: BTreeMap<(u32, u32), String>,
    /// The coordinate plane a 2D mesh was drawn in; its coordinates are mapped to the
    /// mesh's `(x, y)` (an r–z drawing in the xz plane becomes `x = r`, `y = z`).
    pub plane: Plane,
}

/// The coordinate plane of a 2D Gmsh mesh.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Plane {
    /// `z` constant: `(x, y) ↦ (x, y)` (also the value for 3D meshes).
    Xy,
    /// `y` constant: `(x, z) ↦ (x, y)`; the usual r–z drawing of an axisymmetric problem.
    Xz,
    /// `x` constant: `(y, z) ↦ (x, y)`.
    Yz,
}

impl Plane {
    /// The plane in which all of `p` lie (`z` constant is preferred), or an error if the
    /// points span three dimensions.
    fn of(p: &[Point3<f64>]) -> Result<Plane> {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for q in p {
            for k in 0..3 {
                lo[k] = lo[k].min(q[k]);
                hi[k] = hi[k].max(q[k]);
            }
        }
        let span: Vec<f64> = (0..3).map(|k| (hi[k] - lo[k]).max(0.0)).collect();
        let diam = span.iter().cloned().fold(0.0f64, f64::max);
        let flat = |k: usize| span[k] <= 1e-12 * diam;
        if flat(2) {
            Ok(Plane::Xy)
        } else if flat(1) {
            Ok(Plane::Xz)
        } else if flat(0) {
            Ok(Plane::Yz)
        } else {
            Err(err(
                0,
                format!(
                    "a 2D mesh must lie in a coordinate plane (x, y, or z constant); its extents are {:.3e}, {:.3e}, {:.3e}",
                    span[0], span[1], span[2]
                ),
            ))
        }
    }
    /// The mesh coordinates `(u, v, 0)` of a point in this plane.
    pub fn to_xy(self, p: &Point3<f64>) -> Point3<f64> {
        match self {
            Plane::Xy => Point3::new(p.x, p.y, 0.0),
            Plane::Xz => Point3::new(p.x, p.z, 0.0),
            Plane::Yz => Point3::new(p.y, p.z, 0.0),
        }
    }
}

impl GmshMesh {
    /// The physical tag named `name` of dimension `dim`, if any.
    pub fn tag(&self, dim: u32, name: &str) -> Option<u32> {
        self.physical_names
            .iter()
            .find(|(k, v)| k.0 == dim && v.as_str() == name)
            .map(|(k, _)| k.1)
    }
}

fn err(line: usize, reason: impl Into<String>) -> FemError {
    FemError::Gmsh {
        line,
        reason: reason.into(),
    }
}

/// Reads a `.msh` file (MSH 4.1, ASCII or binary).
pub fn read(path: &Path) -> Result<GmshMesh> {
    let bytes = std::fs::read(path).map_err(|e| FemError::Io {
        path: path.display().to_string(),
        reason: e.to_string(),
    })?;
    parse(&bytes)
}

/// A cursor over the file: text lines for section markers, and numbers either as ASCII
/// tokens or as little-endian binary values.
struct Cursor<'a> {
    b: &'a [u8],
    pos: usize,
    binary: bool,
    size_t: usize,
}

impl<'a> Cursor<'a> {
    fn line_no(&self) -> usize {
        1 + self.b[..self.pos.min(self.b.len())]
            .iter()
            .filter(|&&c| c == b'\n')
            .count()
    }
    fn next_line(&mut self) -> Option<&'a str> {
        if self.pos >= self.b.len() {
            return None;
        }
        let start = self.pos;
        let end = self.b[start..]
            .iter()
            .position(|&c| c == b'\n')
            .map_or(self.b.len(), |k| start + k);
        self.pos = (end + 1).min(self.b.len() + 1);
        std::str::from_utf8(&self.b[start..end])
            .ok()
            .map(|s| s.trim_end_matches('\r'))
    }
    fn token(&mut self) -> Result<&'a str> {
        while self.pos < self.b.len() && self.b[self.pos].is_ascii_whitespace() {
            self.pos += 1;
        }
        let start = self.pos;
        while self.pos < self.b.len() && !self.b[self.pos].is_ascii_whitespace() {
            self.pos += 1;
        }
        if start == self.pos {
            return Err(err(self.line_no(), "unexpected end of file"));
        }
        std::str::from_utf8(&self.b[start..self.pos])
            .map_err(|_| err(self.line_no(), "invalid text"))
    }
    fn raw(&mut self, n: usize) -> Result<&'a [u8]> {
        if self.pos + n > self.b.len() {
            return Err(err(0, "binary data truncated"));
        }
        let s = &self.b[self.pos..self.pos + n];
        self.pos += n;
        Ok(s)
    }
    fn int(&mut self) -> Result<i64> {
        if self.binary {
            let r = self.raw(4)?;
            Ok(i32::from_le_bytes([r[0], r[1], r[2], r[3]]) as i64)
        } else {
            let t = self.token()?;
            t.parse()
                .map_err(|_| err(self.line_no(), format!("expected an integer, found '{t}'")))
        }
    }
    fn size(&mut self) -> Result<usize> {
        if self.binary {
            let r = self.raw(self.size_t)?;
            let mut a = [0u8; 8];
            a[..self.size_t].copy_from_slice(r);
            Ok(u64::from_le_bytes(a) as usize)
        } else {
            let t = self.token()?;
            t.parse()
                .map_err(|_| err(self.line_no(), format!("expected a count, found '{t}'")))
        }
    }
    fn real(&mut self) -> Result<f64> {
        if self.binary {
            let r = self.raw(8)?;
            let mut a = [0u8; 8];
            a.copy_from_slice(r);
            Ok(f64::from_le_bytes(a))
        } else {
            let t = self.token()?;
            t.parse()
                .map_err(|_| err(self.line_no(), format!("expected a number, found '{t}'")))
        }
    }
    /// Skips to the line after `$End<name>`.
    fn end_section(&mut self, name: &str) -> Result<()> {
        let want = format!("$End{name}");
        // binary data ends with a newline before the end marker; scan lines
        loop {
            match self.next_line() {
                Some(l) if l.trim() == want => return Ok(()),
                Some(_) => {}
                None => return Err(err(self.line_no(), format!("missing {want}"))),
            }
        }
    }
}

struct Block {
    dim: u32,
    entity: i64,
    etype: i64,
    conn: Vec<usize>,
}

/// Parses the bytes of a `.msh` file.
pub fn parse(bytes: &[u8]) -> Result<GmshMesh> {
    let mut c = Cursor {
        b: bytes,
        pos: 0,
        binary: false,
        size_t: 8,
    };
    let mut names = BTreeMap::new();
    // (dim, entity tag) → first physical tag
    let mut entity_phys: HashMap<(u32, i64), u32> = HashMap::new();
    let mut nodes: HashMap<usize, Point3<f64>> = HashMap::new();
    let mut blocks: Vec<Block> = Vec::new();
    let mut seen_format = false;
    while let Some(line) = c.next_line() {
        let l = line.trim();
        match l {
            "$MeshFormat" => {
                let hdr = c
                    .next_line()
                    .ok_or_else(|| err(c.line_no(), "missing format line"))?;
                let f: Vec<&str> = hdr.split_whitespace().collect();
                if f.len() < 3 || !f[0].starts_with("4.1") {
                    return Err(err(
                        c.line_no(),
                        format!(
                            "unsupported MSH version '{hdr}' (need 4.1; export with -format msh41)"
                        ),
                    ));
                }
                c.binary = f[1] == "1";
                c.size_t = f[2]
                    .parse()
                    .map_err(|_| err(c.line_no(), "bad data size"))?;
                if !(c.size_t == 4 || c.size_t == 8) {
                    return Err(err(
                        c.line_no(),
                        format!("unsupported size_t of {} bytes", c.size_t),
                    ));
                }
                if c.binary {
                    let one = c.int()?;
                    if one != 1 {
                        return Err(err(c.line_no(), "binary file is not little-endian"));
                    }
                }
                c.end_section("MeshFormat")?;
                seen_format = true;
            }
            "$PhysicalNames" => {
                let n: usize = c
                    .next_line()
                    .and_then(|s| s.trim().parse().ok())
                    .ok_or_else(|| err(c.line_no(), "bad physical-name count"))?;
                for _ in 0..n {
                    let s = c
                        .next_line()
                        .ok_or_else(|| err(c.line_no(), "missing physical name"))?;
                    let mut it = s.splitn(3, ' ');
                    let d = it.next().and_then(|x| x.trim().parse().ok());
                    let t = it.next().and_then(|x| x.trim().parse().ok());
                    let name = it.next().unwrap_or("").trim().trim_matches('"').to_owned();
                    match (d, t) {
                        (Some(d), Some(t)) => {
                            names.insert((d, t), name);
                        }
                        _ => return Err(err(c.line_no(), format!("bad physical name line '{s}'"))),
                    }
                }
                c.end_section("PhysicalNames")?;
            }
            "$Entities" => {
                if !seen_format {
                    return Err(err(c.line_no(), "$Entities before $MeshFormat"));
                }
                let counts = [c.size()?, c.size()?, c.size()?, c.size()?];
                for (d, &n) in counts.iter().enumerate() {
                    for _ in 0..n {
                        let tag = c.int()?;
                        let nbox = if d == 0 { 3 } else { 6 };
                        for _ in 0..nbox {
                            c.real()?;
                        }
                        let np = c.size()?;
                        let mut first = None;
                        for _ in 0..np {
                            let p = c.int()?;
                            if first.is_none() {
                                first = Some(p.unsigned_abs() as u32);
                            }
                        }
                        if d > 0 {
                            let nb = c.size()?;
                            for _ in 0..nb {
                                c.int()?;
                            }
                        }
                        if let Some(p) = first {
                            entity_phys.insert((d as u32, tag), p);
                        }
                    }
                }
                c.end_section("Entities")?;
            }
            "$Nodes" => {
                let nblocks = c.size()?;
                let _n = c.size()?;
                c.size()?;
                c.size()?;
                for _ in 0..nblocks {
                    c.int()?;
                    c.int()?;
                    let parametric = c.int()?;
                    if parametric != 0 {
                        return Err(err(c.line_no(), "parametric nodes are not supported"));
                    }
                    let m = c.size()?;
                    // counts come from the file: never trust them for an allocation
                    let mut tags = Vec::with_capacity(m.min(c.b.len()));
                    for _ in 0..m {
                        tags.push(c.size()?);
                    }
                    for t in tags {
                        let p = Point3::new(c.real()?, c.real()?, c.real()?);
                        nodes.insert(t, p);
                    }
                }
                c.end_section("Nodes")?;
            }
            "$Elements" => {
                let nblocks = c.size()?;
                c.size()?;
                c.size()?;
                c.size()?;
                for _ in 0..nblocks {
                    let dim = c.int()?;
                    let entity = c.int()?;
                    let etype = c.int()?;
                    let m = c.size()?;
                    let npe = match etype {
                        1 => 2,
                        2 => 3,
                        4 => 4,
                        8 => 3,
                        9 => 6,
                        11 => 10,
                        15 => 1,
                        3 => 4,
                        5 => 8,
                        6 => 6,
                        7 => 5,
                        other => {
                            return Err(err(
                                c.line_no(),
                                format!("unsupported element type {other}"),
                            ));
                        }
                    };
                    let mut conn = Vec::with_capacity(m.saturating_mul(npe).min(c.b.len()));
                    for _ in 0..m {
                        c.size()?;
                        for _ in 0..npe {
                            conn.push(c.size()?);
                        }
                    }
                    // the block's declared dimension must be its element type's: a
                    // triangle block declared 3D would be read as (short) tetrahedra
                    let type_dim = match etype {
                        15 => 0,
                        1 | 8 => 1,
                        2 | 9 | 3 => 2,
                        _ => 3,
                    };
                    if dim != type_dim {
                        return Err(err(
                            c.line_no(),
                            format!(
                                "element block of entity {entity} declares dimension {dim} but holds element type {etype} of dimension {type_dim}"
                            ),
                        ));
                    }
                    if matches!(etype, 3 | 5 | 6 | 7) {
                        return Err(err(
                            c.line_no(),
                            format!(
                                "element type {etype} (quadrangle, hexahedron, prism or pyramid) is not simplicial"
                            ),
                        ));
                    }
                    blocks.push(Block {
                        dim: dim as u32,
                        entity,
                        etype,
                        conn,
                    });
                }
                c.end_section("Elements")?;
            }
            s if s.starts_with("$End") || s.is_empty() => {}
            s if s.starts_with('$') => {
                let name = s[1..].to_owned();
                c.end_section(&name)?;
            }
            _ => {}
        }
    }
    if !seen_format {
        return Err(err(1, "no $MeshFormat section: not an MSH file"));
    }
    build(names, entity_phys, nodes, blocks)
}

fn corners(etype: i64) -> Option<(u32, usize, usize)> {
    // (dimension, nodes per element in file, corner nodes kept)
    match etype {
        1 => Some((1, 2, 2)),
        8 => Some((1, 3, 2)),
        2 => Some((2, 3, 3)),
        9 => Some((2, 6, 3)),
        4 => Some((3, 4, 4)),
        11 => Some((3, 10, 4)),
        _ => None,
    }
}

fn build(
    physical_names: BTreeMap<(u32, u32), String>,
    entity_phys: HashMap<(u32, i64), u32>,
    nodes: HashMap<usize, Point3<f64>>,
    blocks: Vec<Block>,
) -> Result<GmshMesh> {
    let d = blocks
        .iter()
        .filter_map(|b| corners(b.etype).map(|c| c.0))
        .filter(|&d| d >= 2)
        .max()
        .ok_or_else(|| err(0, "no triangles or tetrahedra in the file"))?;
    let dim = if d == 3 { Dim::Three } else { Dim::Two };
    let mut index: HashMap<usize, usize> = HashMap::new();
    let mut coords = Vec::new();
    let mut cells = Vec::new();
    let mut regions = Vec::new();
    for b in blocks.iter().filter(|b| b.dim == d) {
        let Some((_, npe, keep)) = corners(b.etype) else {
            continue;
        };
        let region = entity_phys.get(&(b.dim, b.entity)).copied().unwrap_or(0);
        for e in b.conn.chunks(npe) {
            for &t in &e[..keep] {
                let next = coords.len();
                let i = *index.entry(t).or_insert(next);
                if i == next {
                    let p = *nodes.get(&t).ok_or_else(|| {
                        err(
                            0,
                            format!("element refers to node tag {t}, which is not in $Nodes"),
                        )
                    })?;
                    coords.push(p);
                }
                cells.push(i);
            }
            regions.push(region);
        }
    }
    let plane = if dim == Dim::Two {
        let plane = Plane::of(&coords)?;
        for p in coords.iter_mut() {
            *p = plane.to_xy(p);
        }
        plane
    } else {
        Plane::Xy
    };
    let npc = dim.nodes_per_cell();
    let mut cells_ok = cells;
    for c in 0..regions.len() {
        let cell = &mut cells_ok[c * npc..(c + 1) * npc];
        if signed_measure(dim, &coords, cell) < 0.0 {
            cell.swap(npc - 2, npc - 1);
        }
    }
    let mut facets = Vec::new();
    let mut tags = Vec::new();
    for b in blocks.iter().filter(|b| b.dim + 1 == d) {
        let Some((_, npe, keep)) = corners(b.etype) else {
            continue;
        };
        let Some(&tag) = entity_phys.get(&(b.dim, b.entity)) else {
            continue;
        };
        for e in b.conn.chunks(npe) {
            for &t in &e[..keep] {
                let i = *index.get(&t).ok_or_else(|| {
                    err(0, format!("boundary element with physical tag {tag} uses node tag {t}, which belongs to no cell"))
                })?;
                facets.push(i);
            }
            tags.push(tag);
        }
    }
    let mesh = Mesh::new(dim, coords, cells_ok, regions, facets, tags)?;
    Ok(GmshMesh {
        mesh,
        physical_names,
        plane,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two triangles of the unit square, a physical surface 7 and a physical line 3
    /// along y = 0, as Gmsh 4.1 writes them.
    const SQUARE: &str = r#"$MeshFormat
4.1 0 8
$EndMeshFormat
$PhysicalNames
2
1 3 "bottom"
2 7 "asphalt"
$EndPhysicalNames
$Entities
4 1 1 0
1 0 0 0 0
2 1 0 0 0
3 1 1 0 0
4 0 1 0 0
1 0 0 0 1 0 0 1 3 2 1 -2
1 0 0 0 1 1 0 1 7 4 1 2 3 4
$EndEntities
$Nodes
2 5 1 5
0 1 0 1
1
0 0 0
2 1 0 4
2
3
4
5
1 0 0
1 1 0
0 1 0
7 7 0
$EndNodes
$Elements
2 3 1 3
1 1 1 1
1 1 2
2 1 2 2
2 1 2 3
3 1 3 4
$EndElements
"#;

    #[test]
    fn ascii_square_with_physical_groups() {
        let g = parse(SQUARE.as_bytes()).unwrap();
        let m = &g.mesh;
        assert_eq!(m.n_cells(), 2);
        assert_eq!(m.n_nodes(), 4, "node 5 belongs to no cell and is dropped");
        assert!((m.measure() - 1.0).abs() < 1e-15);
        assert_eq!(m.regions(), &[7, 7]);
        assert_eq!(m.facet_tags(), &[3]);
        assert_eq!(m.facet_measure(0), 1.0);
        assert_eq!(g.tag(2, "asphalt"), Some(7));
        assert_eq!(g.tag(1, "bottom"), Some(3));
    }

    #[test]
    fn an_rz_drawing_in_the_xz_plane_is_mapped_to_x_y() {
        // the same square drawn with y = 0 (r along x, z up), as an axisymmetric model is
        let xz = SQUARE.replace("1 0 0\n1 1 0\n0 1 0\n7 7 0", "1 0 0\n1 0 1\n0 0 1\n7 0 7");
        let g = parse(xz.as_bytes()).unwrap();
        assert_eq!(g.plane, Plane::Xz);
        assert!((g.mesh.measure() - 1.0).abs() < 1e-15);
        assert_eq!(g.mesh.nodes()[2], Point3::new(1.0, 1.0, 0.0));
        assert_eq!(parse(SQUARE.as_bytes()).unwrap().plane, Plane::Xy);
        // a surface mesh that is not planar is refused by name
        let skew = SQUARE.replace("0 1 0\n7 7 0", "0 1 1\n7 7 0");
        let e = parse(skew.as_bytes()).unwrap_err();
        assert!(e.to_string().contains("coordinate plane"), "{e}");
    }

    #[test]
    fn binary_matches_ascii() {
        // the same mesh written in binary with 8-byte size_t
        let mut b: Vec<u8> = b"$MeshFormat\n4.1 1 8\n".to_vec();
        b.extend(1i32.to_le_bytes());
        b.extend(b"\n$EndMeshFormat\n$Entities\n");
        let sz = |v: usize| (v as u64).to_le_bytes();
        for n in [0usize, 1, 1, 0] {
            b.extend(sz(n));
        }
        // curve 1: tag, box, 1 physical (3), 2 bounding points
        b.extend(1i32.to_le_bytes());
        for x in [0.0f64, 0.0, 0.0, 1.0, 0.0, 0.0] {
            b.extend(x.to_le_bytes());
        }
        b.extend(sz(1));
        b.extend(3i32.to_le_bytes());
        b.extend(sz(2));
        b.extend(1i32.to_le_bytes());
        b.extend((-2i32).to_le_bytes());
        // surface 1: physical 7
        b.extend(1i32.to_le_bytes());
        for x in [0.0f64, 0.0, 0.0, 1.0, 1.0, 0.0] {
            b.extend(x.to_le_bytes());
        }
        b.extend(sz(1));
        b.extend(7i32.to_le_bytes());
        b.extend(sz(0));
        b.extend(b"\n$EndEntities\n$Nodes\n");
        for v in [1usize, 4, 1, 4] {
            b.extend(sz(v));
        }
        for v in [2i32, 1, 0] {
            b.extend(v.to_le_bytes());
        }
        b.extend(sz(4));
        for t in 1..=4usize {
            b.extend(sz(t));
        }
        for x in [
            0.0f64, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 1.0, 0.0,
        ] {
            b.extend(x.to_le_bytes());
        }
        b.extend(b"\n$EndNodes\n$Elements\n");
        for v in [2usize, 3, 1, 3] {
            b.extend(sz(v));
        }
        for v in [1i32, 1, 1] {
            b.extend(v.to_le_bytes());
        }
        b.extend(sz(1));
        for v in [1usize, 1, 2] {
            b.extend(sz(v));
        }
        for v in [2i32, 1, 2] {
            b.extend(v.to_le_bytes());
        }
        b.extend(sz(2));
        for v in [2usize, 1, 2, 3, 3, 1, 3, 4] {
            b.extend(sz(v));
        }
        b.extend(b"\n$EndElements\n");
        let g = parse(&b).unwrap();
        let a = parse(SQUARE.as_bytes()).unwrap();
        assert_eq!(g.mesh, a.mesh);
    }

    #[test]
    fn ascii_tetrahedron_with_a_tagged_face_and_an_inverted_input_order() {
        // one tetrahedron written with negative orientation (Gmsh does not promise one),
        // physical volume 2, physical surface 9 on its z = 0 face
        let msh = "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Entities\n0 0 1 1\n\
                   5 0 0 0 1 1 0 1 9 0\n1 0 0 0 1 1 1 1 2 1 5\n$EndEntities\n\
                   $Nodes\n1 4 1 4\n3 1 0 4\n1\n2\n3\n4\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n$EndNodes\n\
                   $Elements\n2 2 1 2\n2 5 2 1\n1 1 2 3\n3 1 4 1\n2 1 3 2 4\n$EndElements\n";
        let g = parse(msh.as_bytes()).unwrap();
        assert_eq!(g.mesh.dim(), Dim::Three);
        assert!((g.mesh.measure() - 1.0 / 6.0).abs() < 1e-15);
        assert_eq!(g.mesh.regions(), &[2]);
        assert_eq!(g.mesh.facet_tags(), &[9]);
        assert!((g.mesh.facet_measure(0) - 0.5).abs() < 1e-15);
    }

    #[test]
    fn refuses_old_versions_and_non_simplicial_elements() {
        // absurd counts in a truncated file are an error, not an allocation failure
        let e = parse(b"$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n1 99999999999999 1 9\n0 1 0 99999999999999\n1\n").unwrap_err();
        assert!(e.to_string().contains("end of file"), "{e}");
        let quad = "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Elements\n1 1 1 1\n2 1 3 1\n1 1 2 3 4\n$EndElements\n";
        let e = parse(quad.as_bytes()).unwrap_err();
        assert!(e.to_string().contains("not simplicial"), "{e}");
        let e = parse(b"$MeshFormat\n2.2 0 8\n$EndMeshFormat\n").unwrap_err();
        assert!(e.to_string().contains("4.1"), "{e}");
        // a triangle block declared 3D next to a tetrahedron: refused by name (it used
        // to be read as a short tetrahedron and misalign the cell array)
        let mixed = "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n1 4 1 4\n3 1 0 4\n1\n2\n3\n4\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n$EndNodes\n$Elements\n2 2 1 2\n3 1 4 1\n1 1 2 3 4\n3 1 2 1\n2 1 2 3\n$EndElements\n";
        let e = parse(mixed.as_bytes()).unwrap_err();
        assert!(
            e.to_string().contains("declares dimension 3")
                && e.to_string().contains("element type 2 of dimension 2"),
            "{e}"
        );
        assert!(matches!(e, FemError::Gmsh { .. }), "{e:?}");
        let e = parse(b"hello").unwrap_err();
        assert!(e.to_string().contains("MeshFormat"), "{e}");
    }
}
