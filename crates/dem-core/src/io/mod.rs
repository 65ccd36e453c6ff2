//! Input and output: checkpoints ([`checkpoint`]) and VTK XML files for ParaView
//! ([`vtk`]).

pub mod checkpoint;
pub mod vtk;

use crate::error::{DemError, Result};
use std::path::Path;

/// Writes `bytes` to `path` through a temporary sibling and a rename, so a reader (or
/// a crash) never leaves half a file under the final name.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let io = |e| DemError::Io {
        path: path.display().to_string(),
        source: e,
    };
    if let Some(dir) = path.parent()
        && !dir.as_os_str().is_empty()
    {
        std::fs::create_dir_all(dir).map_err(io)?;
    }
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".tmp");
    let tmp = std::path::PathBuf::from(tmp);
    std::fs::write(&tmp, bytes).map_err(io)?;
    std::fs::rename(&tmp, path).map_err(io)
}
