//! Replacing a file so that a reader, or a crash, sees either the old file or the new
//! one, never a mixture.
//!
//! The new contents go to a temporary file of a unique name in the target's directory
//! (same file system, so the rename is atomic), which is renamed over the target. For
//! durability ([`write_durably`]) the temporary file is flushed to the device
//! (`fsync`) before the rename, and the directory after it, so that after a crash at
//! any point the target holds the old contents or the new ones in full (POSIX
//! `rename(2)` replaces the name atomically; ext4, XFS and btrfs document the
//! fsync-then-rename idiom). A failure at any stage removes the temporary file and
//! leaves the target as it was.

use crate::error::{DemError, Result};
use std::fs::File;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// Distinguishes temporary files of concurrent writers in one process.
static SERIAL: AtomicU64 = AtomicU64::new(0);

fn io_error(path: &Path) -> impl Fn(std::io::Error) -> DemError + '_ {
    move |source| DemError::Io {
        path: path.display().to_string(),
        source,
    }
}

/// Writes `path` through `write`, which is given the open temporary file, then flushes
/// the file to the device, renames it over `path` and flushes the directory. On any
/// error (from `write` or the file system) the temporary file is removed and `path`
/// keeps its old contents. Creates the directory if needed.
pub fn write_durably<F>(path: &Path, write: F) -> Result<()>
where
    F: FnOnce(&mut File) -> Result<()>,
{
    replace(path, true, write)
}

/// Writes `bytes` to `path` through a temporary sibling and a rename, so a reader never
/// sees half a file under the final name; no flush to the device (output that a crash
/// may lose, such as VTK frames).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    replace(path, false, |file| {
        std::io::Write::write_all(file, bytes).map_err(io_error(path))
    })
}

fn replace<F>(path: &Path, durable: bool, write: F) -> Result<()>
where
    F: FnOnce(&mut File) -> Result<()>,
{
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    std::fs::create_dir_all(&dir).map_err(io_error(&dir))?;
    let name = path
        .file_name()
        .ok_or_else(|| DemError::Io {
            path: path.display().to_string(),
            source: std::io::Error::new(std::io::ErrorKind::InvalidInput, "no file name"),
        })?
        .to_string_lossy();
    let tmp = dir.join(format!(
        ".{name}.{}.{}.tmp",
        std::process::id(),
        SERIAL.fetch_add(1, Ordering::Relaxed)
    ));
    let mut file = std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&tmp)
        .map_err(io_error(&tmp))?;
    let written = write(&mut file).and_then(|()| {
        if durable {
            file.sync_all().map_err(io_error(&tmp))
        } else {
            Ok(())
        }
    });
    drop(file);
    if let Err(e) = written.and_then(|()| std::fs::rename(&tmp, path).map_err(io_error(path))) {
        // The temporary file is ours and useless now; failing to remove it changes
        // nothing for the target, so the first error is the one reported.
        let _ = std::fs::remove_file(&tmp);
        return Err(e);
    }
    if durable {
        sync_dir(&dir)?;
    }
    Ok(())
}

/// Flushes the directory entry of the rename to the device.
#[cfg(unix)]
fn sync_dir(dir: &Path) -> Result<()> {
    File::open(dir)
        .and_then(|d| d.sync_all())
        .map_err(io_error(dir))
}

/// Directories cannot be opened as files here; the rename is as durable as the
/// platform makes it.
#[cfg(not(unix))]
fn sync_dir(_dir: &Path) -> Result<()> {
    Ok(())
}
