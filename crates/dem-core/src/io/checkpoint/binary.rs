//! The binary form (format version 2): header, postcard state, trailer with length,
//! CRC-32 and end marker (layout in [`super`]).

use super::{BINARY_VERSION, SUPPORTED};
use crate::error::{DemError, Result};
use crate::na::{Point3, Vector3};
use crate::{BodyBuilder, Material, MaterialTable, PlaneWall, WallKind, World};
use std::io::{BufWriter, Write};
use std::sync::OnceLock;

/// The first eight bytes of a binary checkpoint.
pub(super) const MAGIC: [u8; 8] = [0x89, b'D', b'E', b'M', b'\r', b'\n', 0x1a, b'\n'];

/// The last four bytes of a binary checkpoint.
const END: [u8; 4] = [b'E', b'N', b'D', 0x89];

/// Magic, version, layout fingerprint.
const HEADER: usize = 20;

/// State length, CRC-32, end marker.
const TRAILER: usize = 16;

/// Bytes handed to the destination at a time: large enough that the per-write cost
/// vanishes, small beside any state worth checkpointing.
const BUFFER: usize = 1 << 20;

/// A writer that counts and checksums what reaches its destination, and keeps the
/// first error of the destination (postcard reports any writer error as a full
/// buffer; the cause is what the caller needs).
struct Tally<W> {
    inner: W,
    crc: crc32fast::Hasher,
    bytes: u64,
    failure: Option<std::io::Error>,
}

impl<W: Write> Write for Tally<W> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        match self.inner.write(buf) {
            Ok(n) => {
                self.crc.update(&buf[..n]);
                self.bytes += n as u64;
                Ok(n)
            }
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => Err(e),
            Err(e) => {
                let copy = std::io::Error::new(e.kind(), e.to_string());
                self.failure.get_or_insert(e);
                Err(copy)
            }
        }
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.inner.flush()
    }
}

fn u32_at(bytes: &[u8], at: usize) -> u32 {
    let mut a = [0; 4];
    a.copy_from_slice(&bytes[at..at + 4]);
    u32::from_le_bytes(a)
}

fn u64_at(bytes: &[u8], at: usize) -> u64 {
    let mut a = [0; 8];
    a.copy_from_slice(&bytes[at..at + 8]);
    u64::from_le_bytes(a)
}

/// Streams the binary checkpoint of `world` into `writer`; returns the bytes written.
pub(super) fn write<W: Write>(writer: W, world: &World, label: &str) -> Result<u64> {
    let io = |source| DemError::Io {
        path: label.to_owned(),
        source,
    };
    let mut header = [0u8; HEADER];
    header[..8].copy_from_slice(&MAGIC);
    header[8..12].copy_from_slice(&BINARY_VERSION.to_le_bytes());
    header[12..].copy_from_slice(&layout_fingerprint()?.to_le_bytes());
    let mut out = BufWriter::with_capacity(
        BUFFER,
        Tally {
            inner: writer,
            crc: crc32fast::Hasher::new(),
            bytes: 0,
            failure: None,
        },
    );
    out.write_all(&header).map_err(io)?;
    if let Err(e) = postcard::to_io(world, &mut out) {
        return Err(match out.get_mut().failure.take() {
            Some(source) => io(source),
            None => DemError::Checkpoint {
                path: label.to_owned(),
                reason: format!("cannot encode the state: {e}"),
            },
        });
    }
    let mut tally = out.into_inner().map_err(|e| io(e.into_error()))?;
    let state = tally.bytes - HEADER as u64;
    tally.write_all(&state.to_le_bytes()).map_err(io)?;
    let mut end = [0u8; 8];
    end[..4].copy_from_slice(&tally.crc.clone().finalize().to_le_bytes());
    end[4..].copy_from_slice(&END);
    tally.inner.write_all(&end).map_err(io)?;
    tally.inner.flush().map_err(io)?;
    Ok(tally.bytes + end.len() as u64)
}

/// Checks and decodes a binary checkpoint (its magic already matched): version,
/// trailer, length, checksum and layout first, then the state.
pub(super) fn decode(bytes: &[u8], label: &str) -> Result<World> {
    let len = bytes.len();
    let truncated = |part| DemError::CheckpointTruncated {
        path: label.to_owned(),
        len: len as u64,
        part,
    };
    let corrupt = |reason| DemError::CheckpointCorrupt {
        path: label.to_owned(),
        reason,
    };
    if len < 12 {
        return Err(truncated("the format version"));
    }
    let version = u32_at(bytes, 8);
    if version != BINARY_VERSION {
        return Err(DemError::CheckpointVersion {
            path: label.to_owned(),
            found: version,
            supported: SUPPORTED,
        });
    }
    if len < HEADER {
        return Err(truncated("the header"));
    }
    if len < HEADER + TRAILER || bytes[len - 4..] != END {
        return Err(truncated(
            "the state or the trailer (the end marker is missing)",
        ));
    }
    let declared = u64_at(bytes, len - TRAILER);
    let held = (len - HEADER - TRAILER) as u64;
    if declared != held {
        return Err(corrupt(format!(
            "the trailer declares {declared} bytes of state, the file holds {held}"
        )));
    }
    let stored = u32_at(bytes, len - 8);
    let computed = crc32fast::hash(&bytes[..len - 8]);
    if stored != computed {
        return Err(corrupt(format!(
            "the CRC-32 of the contents is {computed:08x}, the trailer stores {stored:08x}"
        )));
    }
    let found = u64_at(bytes, 12);
    let expected = layout_fingerprint()?;
    if found != expected {
        return Err(DemError::CheckpointLayout {
            path: label.to_owned(),
            found,
            expected,
        });
    }
    let bad = |reason| DemError::Checkpoint {
        path: label.to_owned(),
        reason,
    };
    let (world, rest) = postcard::take_from_bytes::<World>(&bytes[HEADER..len - TRAILER])
        .map_err(|e| bad(format!("the state does not decode: {e}")))?;
    if !rest.is_empty() {
        return Err(bad(format!(
            "{} bytes are left over after the state",
            rest.len()
        )));
    }
    Ok(world)
}

/// The fingerprint of this build's state layout: FNV-1a 64 of the field names and
/// nesting, in order, of the serde form of a world holding one sphere and one plane
/// (its JSON with every value dropped). It changes when a field of the world, of a set
/// the world holds, of a body or of a plane wall is added, removed, renamed or moved; a
/// binary checkpoint decodes only under the fingerprint that wrote it. Element types
/// of the vectors such a world leaves empty (contacts, bonds, clumps, mesh pairs) are
/// not covered: changing one raises the format version instead.
pub fn layout_fingerprint() -> Result<u64> {
    static LAYOUT: OnceLock<u64> = OnceLock::new();
    if let Some(&h) = LAYOUT.get() {
        return Ok(h);
    }
    let material = Material::new(1.0e9, 0.25, 1000.0)?;
    let mut world = World::new(MaterialTable::new(vec![material])?);
    // One sphere and one plane put an element in the per-body and per-wall vectors.
    world.add_body(BodyBuilder::sphere(0.001))?;
    let floor = PlaneWall::new(Point3::origin(), Vector3::z(), 0)?;
    world.add_wall(WallKind::Plane(floor))?;
    let json = serde_json::to_vec(&world).map_err(|e| DemError::Checkpoint {
        path: String::new(),
        reason: format!("cannot serialise the sample world: {e}"),
    })?;
    let h = super::json::fnv1a64(&skeleton(&json));
    Ok(*LAYOUT.get_or_init(|| h))
}

/// The keys and brackets of a compact JSON text in order, values dropped:
/// `{"a":1,"b":[{"c":true}]}` gives `{a,b,[{c,}]}`.
fn skeleton(json: &[u8]) -> Vec<u8> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < json.len() {
        match json[i] {
            b'"' => {
                let start = i + 1;
                i = start;
                while i < json.len() && json[i] != b'"' {
                    // An escaped character never ends the string.
                    i += if json[i] == b'\\' { 2 } else { 1 };
                }
                let end = i.min(json.len());
                i = end + 1;
                if json.get(i) == Some(&b':') {
                    out.extend_from_slice(&json[start..end]);
                    out.push(b',');
                }
            }
            b @ (b'{' | b'}' | b'[' | b']') => {
                out.push(b);
                i += 1;
            }
            _ => i += 1,
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::skeleton;

    #[test]
    fn the_skeleton_keeps_keys_and_nesting_and_drops_values() {
        let json = br#"{"a":1.5,"b":[{"c":"x:\"}"},{"c":null}],"d":{"e":[]}}"#;
        assert_eq!(skeleton(json), b"{a,b,[{c,}{c,}]d,{e,[]}}".to_vec());
    }
}
