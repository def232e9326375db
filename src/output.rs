//! Where bytes go: every file the program writes is made in a temporary file beside its
//! destination and renamed into place only once complete, so an error or a kill part-way
//! never leaves a half-written file under the user's name.

use crate::{Error, Result};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use tempfile::NamedTempFile;

/// A file being written; it appears at its path on [`AtomicFile::commit`], and not at all
/// if dropped before.
pub struct AtomicFile {
    path: PathBuf,
    w: BufWriter<NamedTempFile>,
}

impl AtomicFile {
    /// Starts writing `path` (the temporary file lives in the same directory, so the final
    /// rename stays on one file system).
    pub fn create(path: &Path) -> Result<AtomicFile> {
        let dir = match path.parent() {
            Some(p) if !p.as_os_str().is_empty() => p,
            _ => Path::new("."),
        };
        if path.is_dir() {
            return Err(Error::io(
                path,
                std::io::Error::new(std::io::ErrorKind::IsADirectory, "is a directory"),
            ));
        }
        let tmp = tempfile::Builder::new()
            .prefix(".chebrdf-")
            .tempfile_in(dir)
            .map_err(|e| Error::io(path, e))?;
        Ok(AtomicFile {
            path: path.to_path_buf(),
            w: BufWriter::new(tmp),
        })
    }

    /// The writer, for streaming output.
    pub fn writer(&mut self) -> &mut BufWriter<NamedTempFile> {
        &mut self.w
    }

    /// Flushes, syncs and renames the file into place.
    pub fn commit(self) -> Result<()> {
        let path = self.path;
        let tmp = self.w.into_inner().map_err(|e| Error::io(&path, e.into_error()))?;
        tmp.as_file().sync_all().map_err(|e| Error::io(&path, e))?;
        tmp.persist(&path).map_err(|e| Error::io(&path, e.error))?;
        Ok(())
    }
}

/// Writes `bytes` to `path` atomically.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let mut f = AtomicFile::create(path)?;
    f.writer().write_all(bytes).map_err(|e| Error::io(path, e))?;
    f.commit()
}
