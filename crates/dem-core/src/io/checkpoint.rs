//! Checkpoints: the whole [`World`] (bodies, walls, contact histories, bonds, clumps,
//! mesh contacts, periodic domain, Verlet state, time, counters, energy account) as one
//! file, from which a run continues bitwise identically to one never interrupted.
//!
//! # Formats
//!
//! **Binary (format version 2, written by [`save`] and [`write()`]).** All integers
//! little-endian:
//!
//! ```text
//! offset  bytes  field
//! 0       8      magic 89 44 45 4D 0D 0A 1A 0A  ("\x89DEM\r\n\x1a\n")
//! 8       4      format version, u32 = 2
//! 12      8      state layout fingerprint, u64 (see below)
//! 20      n      state: the World's serde form in postcard 1.x encoding
//! 20+n    8      n, u64
//! 28+n    4      CRC-32 (IEEE) of bytes 0 .. 28+n
//! 32+n    4      end marker 45 4E 44 89  ("END\x89")
//! ```
//!
//! The magic follows PNG's: the high byte `0x89` fails any 7-bit channel, `\r\n` and
//! `\n` catch newline translation, `0x1a` stops a DOS `type`. The state is the
//! [postcard](https://postcard.jamesmunns.com/wire-format.html) encoding of `World`'s
//! derived serde form: `f64` as its eight IEEE-754 bytes (every bit restored), integers
//! and lengths as varints. Its length is known only once it is written, so it sits in
//! the trailer; the writer streams through a buffer and never holds the file in memory.
//! Sizes and times against the JSON form are the `checkpoint-size-time` benchmark
//! (`docs/benchmarks.md`).
//!
//! **JSON (format version 1, written by [`save_json`] and [`write_json`]; the format of
//! earlier builds).** Three text lines, then the JSON of the world:
//!
//! ```text
//! dem-core checkpoint 1
//! length <bytes of the JSON>
//! fnv1a64 <16 hex digits of the FNV-1a 64 hash of the JSON>
//! {…}
//! ```
//!
//! Every `f64` is written in its shortest round-tripping form and parsed back exactly
//! (serde_json `float_roundtrip`), so this form restarts bitwise too. It is the form to
//! inspect (`tail -n +4 run.json | jq .time`) and to keep across builds: fields added
//! to the state later load with their defaults, which a binary file cannot do.
//! [`export_json`] turns a binary checkpoint into this form.
//!
//! # Reading
//!
//! [`load`] and [`from_bytes`] tell the two forms apart by their first bytes. The file
//! is read whole (peak memory: the file and the world it holds) so that every check runs
//! before a byte of the state is decoded, and each failure has its own [`DemError`]
//! variant naming the file:
//!
//! - [`DemError::CheckpointBadMagic`]: neither signature;
//! - [`DemError::CheckpointTruncated`]: the file ends inside the header, or the end
//!   marker is missing (a truncated binary file has lost its trailer), or the JSON is
//!   shorter than its declared length;
//! - [`DemError::CheckpointVersion`]: a format version other than 1 (text) or 2
//!   (binary), e.g. one of a later build;
//! - [`DemError::CheckpointLayout`]: a binary file of a build whose state layout
//!   differs (below);
//! - [`DemError::CheckpointCorrupt`]: the checksum (CRC-32 for binary, FNV-1a 64 for
//!   JSON) or the declared length disagrees with the bytes;
//! - [`DemError::Checkpoint`]: intact bytes that still do not decode as a `World`, or
//!   decode to a state no run could have made (lengths or indices that disagree, e.g.
//!   a contact with a body the world does not hold; `world/consistency.rs`).
//!
//! # Version policy
//!
//! The format version changes when the framing above changes; a reader refuses any
//! version it does not know rather than guess. Postcard is not self-describing: a
//! binary state decodes only into the field layout that wrote it. The header therefore
//! carries a fingerprint of that layout, the FNV-1a 64 hash of the sequence of field
//! names and nesting of the serde form of a world of one sphere and one plane
//! ([`layout_fingerprint`]); adding, removing, renaming or reordering a field of the
//! world, of one of the sets it holds, of a body or of a wall changes it, and a file of
//! another layout is refused by name instead of being misread. That world holds no
//! contact, bond, clump or mesh pair, so a field changed in one of those element types
//! does not move the fingerprint:
//! such a change must raise [`BINARY_VERSION`] (a file that still slips through fails to
//! decode, or leaves bytes over, and is refused as [`DemError::Checkpoint`]). Binary
//! checkpoints are for restarting runs of one build; to carry a state to a build with
//! another layout, export it to JSON with the build that wrote it.
//!
//! # Writing
//!
//! [`save`] and [`save_json`] write through [`super::write_durably`]: a temporary file
//! in the target's directory, flushed to the device, renamed over the target, then the
//! directory flushed. A crash or an error at any point leaves the old checkpoint or the
//! new one, whole.

mod binary;
mod json;

use crate::World;
use crate::error::{DemError, Result};
use std::io::{Read, Write};
use std::path::Path;

pub use binary::layout_fingerprint;

/// The format version of the binary form.
pub const BINARY_VERSION: u32 = 2;

/// The format version of the JSON form.
pub const JSON_VERSION: u32 = 1;

/// The format versions [`from_bytes`] reads, as error messages state them.
const SUPPORTED: &str = "1 (JSON) and 2 (binary)";

/// Writes the binary checkpoint of `world` to `writer`, streamed through an internal
/// buffer; returns the number of bytes written. `label` names the destination in errors.
pub fn write<W: Write>(writer: W, world: &World, label: &str) -> Result<u64> {
    binary::write(writer, world, label)
}

/// Writes the JSON checkpoint of `world` to `writer` (the world is serialised twice,
/// once to measure and hash it for the header, once to write it, so that nothing is
/// held in memory); returns the number of bytes written.
pub fn write_json<W: Write>(writer: W, world: &World, label: &str) -> Result<u64> {
    json::write(writer, world, label)
}

/// The binary checkpoint of `world` as bytes.
pub fn to_bytes(world: &World) -> Result<Vec<u8>> {
    let mut out = Vec::new();
    write(&mut out, world, "memory")?;
    Ok(out)
}

/// The JSON checkpoint of `world` as bytes.
pub fn to_json_bytes(world: &World) -> Result<Vec<u8>> {
    let mut out = Vec::new();
    write_json(&mut out, world, "memory")?;
    Ok(out)
}

/// A world from checkpoint bytes of either form; `label` names the source in errors.
pub fn from_bytes(bytes: &[u8], label: &str) -> Result<World> {
    let mut world = match detect(bytes, label)? {
        Form::Binary => binary::decode(bytes, label)?,
        Form::Json => json::decode(bytes, label)?,
    };
    world
        .check_decoded()
        .map_err(|reason| DemError::Checkpoint {
            path: label.to_owned(),
            reason: format!("the state is inconsistent: {reason}"),
        })?;
    world.restore();
    Ok(world)
}

/// Reads a checkpoint of either form from `reader` (the bytes are read whole, then
/// checked, then decoded).
pub fn read<R: Read>(mut reader: R, label: &str) -> Result<World> {
    let mut bytes = Vec::new();
    reader
        .read_to_end(&mut bytes)
        .map_err(|source| DemError::Io {
            path: label.to_owned(),
            source,
        })?;
    from_bytes(&bytes, label)
}

/// Writes the binary checkpoint of `world` to `path`, durably and atomically.
pub fn save(path: &Path, world: &World) -> Result<()> {
    let label = path.display().to_string();
    super::write_durably(path, |file| write(file, world, &label).map(|_| ()))
}

/// Writes the JSON checkpoint of `world` to `path`, durably and atomically.
pub fn save_json(path: &Path, world: &World) -> Result<()> {
    let label = path.display().to_string();
    super::write_durably(path, |file| write_json(file, world, &label).map(|_| ()))
}

/// Reads a checkpoint of either form written by [`save`] or [`save_json`] (or by an
/// earlier build).
pub fn load(path: &Path) -> Result<World> {
    let bytes = std::fs::read(path).map_err(|source| DemError::Io {
        path: path.display().to_string(),
        source,
    })?;
    from_bytes(&bytes, &path.display().to_string())
}

/// Converts the checkpoint `from` (either form) into a JSON checkpoint `to`, for
/// inspection or to carry a state to a build with another layout.
pub fn export_json(from: &Path, to: &Path) -> Result<()> {
    save_json(to, &load(from)?)
}

/// The two forms a checkpoint can take.
enum Form {
    Binary,
    Json,
}

/// Tells the form from the first bytes; refuses what is neither.
fn detect(bytes: &[u8], label: &str) -> Result<Form> {
    let starts = |sig: &[u8]| bytes.starts_with(sig);
    // A file shorter than a signature that matches it so far was cut inside it.
    let cut = |sig: &[u8]| bytes.len() < sig.len() && sig.starts_with(bytes);
    if starts(&binary::MAGIC) {
        Ok(Form::Binary)
    } else if starts(json::SIGNATURE.as_bytes()) {
        Ok(Form::Json)
    } else if cut(&binary::MAGIC) || cut(json::SIGNATURE.as_bytes()) {
        Err(DemError::CheckpointTruncated {
            path: label.to_owned(),
            len: bytes.len() as u64,
            part: "the signature",
        })
    } else {
        Err(DemError::CheckpointBadMagic {
            path: label.to_owned(),
            found: format!(
                "\"{}\"",
                bytes
                    .iter()
                    .take(16)
                    .flat_map(|b| std::ascii::escape_default(*b))
                    .map(char::from)
                    .collect::<String>()
            ),
        })
    }
}
