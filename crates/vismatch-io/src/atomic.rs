//! Replace-by-rename writing, so a failed write never damages an existing file: pictures
//! ([`write_picture`](crate::write_picture)) and the files that go with them
//! ([`write_file_atomically`]) alike.

use std::fs::{self, File, OpenOptions};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use crate::error::IoError;

/// Distinguishes temporary files of concurrent writes within one process.
static COUNTER: AtomicU64 = AtomicU64::new(0);

/// Removes the temporary file unless the write was committed, also on panic.
struct TempFile {
    path: PathBuf,
    committed: bool,
}

impl Drop for TempFile {
    fn drop(&mut self) {
        if !self.committed {
            // Best effort: the write already failed, and that error is the one to report.
            let _ = fs::remove_file(&self.path);
        }
    }
}

/// Writes `contents` to `path` as [`write_picture`](crate::write_picture) writes a picture: into
/// a new temporary file beside it, renamed over it when complete, so that a failure never leaves
/// a partial or clobbered file; devices and pipes are written in place. For the text that goes
/// with a picture (a mapping table, a JSON report), so every output of a run is replaced the
/// same way.
pub fn write_file_atomically(path: &Path, contents: &[u8]) -> Result<(), IoError> {
    write_atomically(path, |w| Ok(w.write_all(contents)?))
}

/// Runs `write` on a new temporary file next to `target`, then renames it over `target`.
///
/// The temporary file lives in the target's directory so that the rename stays on one file
/// system (and is atomic there). On any error it is removed and `target` is left untouched.
///
/// A target that exists but is not a regular file (`/dev/null`, `/dev/stdout`, a FIFO) is
/// written in place: renaming over it would replace the device with a file (as root,
/// `vismatch pcond in.hdr /dev/null` would turn `/dev/null` into a regular file that later
/// commands read as their input).
pub(crate) fn write_atomically<F>(target: &Path, write: F) -> Result<(), IoError>
where
    F: FnOnce(&mut BufWriter<File>) -> Result<(), IoError>,
{
    if fs::metadata(target).is_ok_and(|m| !m.is_file() && !m.is_dir()) {
        let mut out =
            BufWriter::with_capacity(1 << 16, OpenOptions::new().write(true).open(target)?);
        write(&mut out)?;
        out.flush()?;
        return Ok(());
    }
    let name = target.file_name().ok_or_else(|| {
        IoError::Io(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            "output path has no file name",
        ))
    })?;
    let dir = target.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let mut tmp_name = std::ffi::OsString::from(".");
    tmp_name.push(name);
    tmp_name.push(format!(
        ".{}-{}.tmp",
        std::process::id(),
        COUNTER.fetch_add(1, Ordering::Relaxed)
    ));
    let path = dir.join(tmp_name);
    let file = OpenOptions::new().write(true).create_new(true).open(&path)?;
    let mut guard = TempFile { path, committed: false };
    let mut out = BufWriter::with_capacity(1 << 16, file);
    write(&mut out)?;
    out.flush()?;
    drop(out.into_inner().map_err(|e| IoError::Io(e.into_error()))?);
    fs::rename(&guard.path, target)?;
    guard.committed = true;
    Ok(())
}
