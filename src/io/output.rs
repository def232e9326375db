//! Where bytes go: every file the program writes is made in a temporary file beside its
//! destination and renamed into place only once complete, so an error or a kill part-way
//! never leaves a half-written file under the user's name.
//!
//! A destination that exists and is not a regular file (a device such as `/dev/null`,
//! `/dev/stdout` or `/dev/full`, a FIFO) is written in place instead: renaming a temporary
//! file over it would replace the device node with a plain file.

use crate::{Error, Result};
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use tempfile::NamedTempFile;

/// Where an [`AtomicFile`]'s bytes go.
pub enum Sink {
    /// A temporary file beside the destination, renamed into place on commit.
    Temp(NamedTempFile),
    /// An existing non-regular file (a device, a FIFO), written directly.
    Direct(File),
}

impl Write for Sink {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        match self {
            Sink::Temp(f) => f.write(buf),
            Sink::Direct(f) => f.write(buf),
        }
    }
    fn flush(&mut self) -> std::io::Result<()> {
        match self {
            Sink::Temp(f) => f.flush(),
            Sink::Direct(f) => f.flush(),
        }
    }
}

/// A file being written; it appears at its path on [`AtomicFile::commit`], and not at all
/// if dropped before.
pub struct AtomicFile {
    path: PathBuf,
    w: BufWriter<Sink>,
}

impl AtomicFile {
    /// Starts writing `path` (the temporary file lives in the same directory, so the final
    /// rename stays on one file system).
    pub fn create(path: &Path) -> Result<AtomicFile> {
        let dir = match path.parent() {
            Some(p) if !p.as_os_str().is_empty() => p,
            _ => Path::new("."),
        };
        let io_err = |kind, msg: String| Error::io(path, std::io::Error::new(kind, msg));
        if let Ok(meta) = std::fs::metadata(path) {
            if meta.is_dir() {
                return Err(io_err(
                    std::io::ErrorKind::IsADirectory,
                    "is a directory".into(),
                ));
            }
            if !meta.is_file() {
                let f = File::options()
                    .write(true)
                    .open(path)
                    .map_err(|e| Error::io(path, e))?;
                return Ok(AtomicFile {
                    path: path.to_path_buf(),
                    w: BufWriter::new(Sink::Direct(f)),
                });
            }
        }
        if !dir.is_dir() {
            return Err(if dir.exists() {
                io_err(
                    std::io::ErrorKind::NotADirectory,
                    format!("{} is not a directory", dir.display()),
                )
            } else {
                io_err(
                    std::io::ErrorKind::NotFound,
                    format!("the directory {} does not exist", dir.display()),
                )
            });
        }
        let mut builder = tempfile::Builder::new();
        builder.prefix(".chebrdf-");
        // A temporary file is private (0600) by default, and the rename keeps its mode: ask
        // for what `File::create` gives (0666 less the umask), as for any file a user writes.
        #[cfg(unix)]
        builder.permissions(std::os::unix::fs::PermissionsExt::from_mode(0o666));
        let tmp = builder.tempfile_in(dir).map_err(|e| Error::io(path, e))?;
        Ok(AtomicFile {
            path: path.to_path_buf(),
            w: BufWriter::new(Sink::Temp(tmp)),
        })
    }

    /// The writer, for streaming output.
    pub fn writer(&mut self) -> &mut BufWriter<Sink> {
        &mut self.w
    }

    /// Flushes and syncs without renaming: call it on every file of a run before committing
    /// any, so that a late write error (a full disk) leaves none of them behind.
    pub fn flush(&mut self) -> Result<()> {
        self.w.flush().map_err(|e| Error::io(&self.path, e))?;
        if let Sink::Temp(tmp) = self.w.get_ref() {
            tmp.as_file()
                .sync_all()
                .map_err(|e| Error::io(&self.path, e))?;
        }
        Ok(())
    }

    /// Flushes, syncs and renames the file into place.
    pub fn commit(mut self) -> Result<()> {
        self.flush()?;
        let path = self.path;
        let sink = self
            .w
            .into_inner()
            .map_err(|e| Error::io(&path, e.into_error()))?;
        if let Sink::Temp(tmp) = sink {
            tmp.persist(&path).map_err(|e| Error::io(&path, e.error))?;
        }
        Ok(())
    }
}

/// Writes `bytes` to `path` atomically.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let mut f = AtomicFile::create(path)?;
    f.writer()
        .write_all(bytes)
        .map_err(|e| Error::io(path, e))?;
    f.commit()
}
