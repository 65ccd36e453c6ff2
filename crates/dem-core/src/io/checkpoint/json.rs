//! The JSON form (format version 1): three header lines (signature, length, FNV-1a 64
//! hash), then the JSON of the world (layout in [`super`]).

use super::{JSON_VERSION, SUPPORTED};
use crate::World;
use crate::error::{DemError, Result};
use std::io::{BufWriter, Write};

/// The start of the first line, before the format version.
pub(super) const SIGNATURE: &str = "dem-core checkpoint ";

const FNV_OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
const FNV_PRIME: u64 = 0x0000_0100_0000_01b3;

/// FNV-1a 64 of `bytes` (Fowler, Noll & Vo; the offset basis and prime of the 64-bit
/// variant).
pub(super) fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut m = Measure::default();
    m.add(bytes);
    m.hash()
}

/// Length and FNV-1a 64 of what is written into it; stores nothing.
#[derive(Default)]
struct Measure {
    hash: Option<u64>,
    len: u64,
}

impl Measure {
    fn add(&mut self, bytes: &[u8]) {
        let mut h = self.hash.unwrap_or(FNV_OFFSET);
        for &b in bytes {
            h ^= b as u64;
            h = h.wrapping_mul(FNV_PRIME);
        }
        self.hash = Some(h);
        self.len += bytes.len() as u64;
    }

    fn hash(&self) -> u64 {
        self.hash.unwrap_or(FNV_OFFSET)
    }
}

impl Write for Measure {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.add(buf);
        Ok(buf.len())
    }

    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

/// The JSON error of writing into `label`: an I/O error of the destination as such,
/// anything else as a state that cannot be encoded.
fn encode_error(label: &str, e: serde_json::Error) -> DemError {
    if e.is_io() {
        DemError::Io {
            path: label.to_owned(),
            source: e.into(),
        }
    } else {
        DemError::Checkpoint {
            path: label.to_owned(),
            reason: format!("cannot encode the state: {e}"),
        }
    }
}

/// Writes the JSON checkpoint of `world` to `writer`: a first pass measures and hashes
/// the JSON for the header, a second writes it; returns the bytes written.
pub(super) fn write<W: Write>(writer: W, world: &World, label: &str) -> Result<u64> {
    let mut measure = Measure::default();
    serde_json::to_writer(&mut measure, world).map_err(|e| encode_error(label, e))?;
    let header = format!(
        "{SIGNATURE}{JSON_VERSION}\nlength {}\nfnv1a64 {:016x}\n",
        measure.len,
        measure.hash()
    );
    let io = |source| DemError::Io {
        path: label.to_owned(),
        source,
    };
    let mut out = BufWriter::with_capacity(1 << 20, writer);
    out.write_all(header.as_bytes()).map_err(io)?;
    serde_json::to_writer(&mut out, world).map_err(|e| encode_error(label, e))?;
    out.into_inner()
        .map_err(|e| io(e.into_error()))?
        .flush()
        .map_err(io)?;
    Ok(header.len() as u64 + measure.len)
}

/// Splits the first line (without its `\n`) off `rest`; `None` when there is no `\n`.
fn split_line<'a>(rest: &mut &'a [u8]) -> Option<&'a [u8]> {
    let end = rest.iter().position(|&b| b == b'\n')?;
    let line = &rest[..end];
    *rest = &rest[end + 1..];
    Some(line)
}

/// Checks and decodes a JSON checkpoint (its signature already matched): version,
/// length and hash first, then the JSON.
pub(super) fn decode(bytes: &[u8], label: &str) -> Result<World> {
    let truncated = |part| DemError::CheckpointTruncated {
        path: label.to_owned(),
        len: bytes.len() as u64,
        part,
    };
    let corrupt = |reason: String| DemError::CheckpointCorrupt {
        path: label.to_owned(),
        reason,
    };
    let mut rest = bytes;
    let mut field = |name: &str| -> Result<String> {
        let line = split_line(&mut rest).ok_or_else(|| truncated("the text header"))?;
        let line = String::from_utf8_lossy(line);
        line.strip_prefix(name)
            .map(str::to_owned)
            .ok_or_else(|| corrupt(format!("malformed header line '{line}'")))
    };
    let version = field(SIGNATURE)?;
    let version: u32 = version
        .parse()
        .map_err(|_| corrupt(format!("malformed format version '{version}'")))?;
    if version != JSON_VERSION {
        return Err(DemError::CheckpointVersion {
            path: label.to_owned(),
            found: version,
            supported: SUPPORTED,
        });
    }
    let len = field("length ")?;
    let len: u64 = len
        .parse()
        .map_err(|_| corrupt(format!("malformed length '{len}'")))?;
    let hash = field("fnv1a64 ")?;
    let hash =
        u64::from_str_radix(&hash, 16).map_err(|_| corrupt(format!("malformed hash '{hash}'")))?;
    let held = rest.len() as u64;
    if held < len {
        return Err(truncated("the JSON state"));
    }
    if held > len {
        return Err(corrupt(format!(
            "the header declares {len} bytes of state, the file holds {held}"
        )));
    }
    let computed = fnv1a64(rest);
    if computed != hash {
        return Err(corrupt(format!(
            "the FNV-1a 64 hash of the state is {computed:016x}, the header states {hash:016x}"
        )));
    }
    serde_json::from_slice(rest).map_err(|e| DemError::Checkpoint {
        path: label.to_owned(),
        reason: format!("cannot parse the state: {e}"),
    })
}
