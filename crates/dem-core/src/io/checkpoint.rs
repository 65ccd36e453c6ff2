//! Checkpoints: the whole [`World`] (bodies, walls, contact history, Verlet state,
//! time, counters, energy account) as one file, written atomically.
//!
//! Format: three header lines, then the JSON of the world:
//!
//! ```text
//! dem-core checkpoint 1
//! length <bytes of the JSON>
//! fnv1a64 <16 hex digits of the FNV-1a hash of the JSON>
//! {…}
//! ```
//!
//! Every `f64` is written in its shortest round-tripping form and parsed back exactly,
//! so a run restarted from a checkpoint continues bitwise identically to one that was
//! not interrupted. A truncated, corrupt or foreign file is refused by the length, the
//! hash or the parser, with the reason in [`DemError::Checkpoint`].

use crate::World;
use crate::error::{DemError, Result};
use std::path::Path;

const MAGIC: &str = "dem-core checkpoint 1";

fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// The checkpoint of `world` as bytes.
pub fn to_bytes(world: &World) -> Result<Vec<u8>> {
    let json = serde_json::to_vec(world).map_err(|e| DemError::Checkpoint {
        path: String::new(),
        reason: format!("cannot serialise: {e}"),
    })?;
    let mut out = format!(
        "{MAGIC}\nlength {}\nfnv1a64 {:016x}\n",
        json.len(),
        fnv1a64(&json)
    )
    .into_bytes();
    out.extend_from_slice(&json);
    Ok(out)
}

/// A world from checkpoint bytes; `label` names the source in errors.
pub fn from_bytes(bytes: &[u8], label: &str) -> Result<World> {
    let bad = |reason: String| DemError::Checkpoint {
        path: label.to_owned(),
        reason,
    };
    let mut rest = bytes;
    let mut line = |what: &str| -> Result<String> {
        let end = rest
            .iter()
            .position(|&b| b == b'\n')
            .ok_or_else(|| bad(format!("truncated before the {what} line")))?;
        let l = String::from_utf8_lossy(&rest[..end]).into_owned();
        rest = &rest[end + 1..];
        Ok(l)
    };
    let magic = line("header")?;
    if magic != MAGIC {
        return Err(bad(format!("not a dem-core checkpoint (header '{magic}')")));
    }
    let len: usize = line("length")?
        .strip_prefix("length ")
        .and_then(|s| s.parse().ok())
        .ok_or_else(|| bad("malformed length line".into()))?;
    let hash = line("hash")?;
    let hash = hash
        .strip_prefix("fnv1a64 ")
        .and_then(|s| u64::from_str_radix(s, 16).ok())
        .ok_or_else(|| bad("malformed hash line".into()))?;
    if rest.len() != len {
        return Err(bad(format!(
            "truncated or padded: {} bytes of state, the header says {len}",
            rest.len()
        )));
    }
    if fnv1a64(rest) != hash {
        return Err(bad("corrupt: the hash of the state does not match".into()));
    }
    let mut world: World =
        serde_json::from_slice(rest).map_err(|e| bad(format!("cannot parse the state: {e}")))?;
    world.restore();
    Ok(world)
}

/// Writes the checkpoint of `world` to `path` atomically (temporary file, rename).
pub fn save(path: &Path, world: &World) -> Result<()> {
    let bytes = to_bytes(world).map_err(|e| match e {
        DemError::Checkpoint { reason, .. } => DemError::Checkpoint {
            path: path.display().to_string(),
            reason,
        },
        other => other,
    })?;
    super::write_atomic(path, &bytes)
}

/// Reads a checkpoint written by [`save`].
pub fn load(path: &Path) -> Result<World> {
    let bytes = std::fs::read(path).map_err(|e| DemError::Io {
        path: path.display().to_string(),
        source: e,
    })?;
    from_bytes(&bytes, &path.display().to_string())
}
