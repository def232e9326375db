//! Where bytes go: every file the program writes is made in a temporary file beside its
//! destination and renamed into place only once complete ([`AtomicFile`]), and every
//! directory (a vector set, a report, a render) is made as a temporary directory beside its
//! destination and swapped into place once complete ([`StagedDir`]); so an error or a kill
//! part-way never leaves a half-written file or directory under the user's name.
//!
//! A destination that exists and is not a regular file (a device such as `/dev/null`,
//! `/dev/stdout` or `/dev/full`, a FIFO) is written in place instead: renaming a temporary
//! file over it would replace the device node with a plain file.

use crate::io::interrupt::{self, Temp};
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
    /// The temporary's registration, for a Ctrl-C that lands where no loop polls.
    _temp: Option<Temp>,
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
                    _temp: None,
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
        let (tmp, temp) = Temp::make(|| builder.tempfile_in(dir), |t| t.path())
            .map_err(|e| Error::io(path, e))?;
        Ok(AtomicFile {
            path: path.to_path_buf(),
            w: BufWriter::new(Sink::Temp(tmp)),
            _temp: Some(temp),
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
            // After a Ctrl-C nothing more is put in place: the temporary is dropped (removed).
            interrupt::commit(|| tmp.persist(&path))
                .ok_or(Error::Interrupted)?
                .map_err(|e| Error::io(&path, e.error))?;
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

/// Why a [`StagedDir`] could not be made or put in place: the path concerned and the error.
#[derive(Debug)]
pub struct StageError {
    pub path: PathBuf,
    pub source: std::io::Error,
    /// The final rename found the destination taken (made meanwhile by another process)
    /// where none was there to be replaced.
    pub taken: bool,
}

impl StageError {
    fn at(path: &Path) -> impl FnOnce(std::io::Error) -> StageError + '_ {
        move |source| StageError {
            path: path.to_path_buf(),
            source,
            taken: false,
        }
    }
}

/// A directory being written: a temporary directory beside the destination (same file
/// system, so the final rename is atomic), swapped into place by [`StagedDir::commit`] and
/// removed if dropped before. A process killed part-way leaves at most the hidden temporary
/// directory (named by the caller's prefix), never the destination half-made.
///
/// What may be replaced (only an earlier output of the same command, only with `--force`)
/// is the caller's policy, checked before the commit; how it is replaced is decided here,
/// once, for every command that writes a directory.
pub struct StagedDir {
    dest: PathBuf,
    tmp: tempfile::TempDir,
    /// The directory's registration, for a Ctrl-C that lands where no loop polls.
    _temp: Temp,
}

impl StagedDir {
    /// Starts writing `dest`, in a temporary directory `PREFIX*` in its parent directory.
    pub fn new(dest: &Path, prefix: &str) -> std::result::Result<StagedDir, StageError> {
        let parent = match dest.parent() {
            Some(p) if !p.as_os_str().is_empty() => p,
            _ => Path::new("."),
        };
        let (tmp, temp) = Temp::make(
            || tempfile::Builder::new().prefix(prefix).tempdir_in(parent),
            |t| t.path(),
        )
        .map_err(StageError::at(dest))?;
        Ok(StagedDir {
            dest: dest.to_path_buf(),
            tmp,
            _temp: temp,
        })
    }

    /// Where the directory goes.
    pub fn dest(&self) -> &Path {
        &self.dest
    }

    /// Where the files are written meanwhile.
    pub fn path(&self) -> &Path {
        self.tmp.path()
    }

    /// Creates the file `name` of the directory (`/` in it makes subdirectories).
    pub fn create(&self, name: &str) -> std::io::Result<File> {
        let path = self.tmp.path().join(name);
        if let Some(d) = path.parent() {
            std::fs::create_dir_all(d)?;
        }
        File::create(&path)
    }

    /// Renames the directory into place. With `replace`, an existing destination is swapped
    /// with the new one in one `renameat2(RENAME_EXCHANGE)` and then removed; where that call
    /// is missing, it is first renamed aside, then removed once the new one is in place (and
    /// put back if that fails). Without `replace`, a destination that appeared meanwhile
    /// makes the final rename fail with [`StageError::taken`].
    pub fn commit(self, replace: bool) -> std::result::Result<(), StageError> {
        // Under the interrupt's commit lock: a Ctrl-C's clean-up waits for the renames, and
        // after one nothing is put in place (the temporary directory is dropped, removed).
        let dest = self.dest.clone();
        interrupt::commit(move || self.put_in_place(replace)).unwrap_or_else(|| {
            Err(StageError {
                path: dest,
                source: interrupt::refused(),
                taken: false,
            })
        })
    }

    fn put_in_place(self, replace: bool) -> std::result::Result<(), StageError> {
        let dest = self.dest;
        let tmp = self.tmp.keep();
        if replace && dest.exists() {
            // One atomic swap where the system has it: a kill at any moment leaves `dest`
            // naming a complete directory, the old or the new (the old one is then at `tmp`).
            match exchange(&tmp, &dest) {
                Ok(true) => {
                    sync_parent(&dest);
                    return std::fs::remove_dir_all(&tmp).map_err(StageError::at(&tmp));
                }
                Ok(false) => {}
                Err(e) => {
                    let _ = std::fs::remove_dir_all(&tmp);
                    return Err(StageError::at(&dest)(e));
                }
            }
        }
        // Only a replacing commit moves an existing destination aside: without `replace`
        // one that appeared meanwhile (another export finished first) stays, and the
        // rename below fails on it.
        let old = if replace && dest.exists() {
            let aside = PathBuf::from(format!("{}.old", tmp.display()));
            if let Err(e) = std::fs::rename(&dest, &aside) {
                let _ = std::fs::remove_dir_all(&tmp);
                return Err(StageError::at(&dest)(e));
            }
            Some(aside)
        } else {
            None
        };
        if let Err(e) = std::fs::rename(&tmp, &dest) {
            if let Some(aside) = &old {
                let _ = std::fs::rename(aside, &dest);
            }
            let _ = std::fs::remove_dir_all(&tmp);
            // Renaming onto a non-empty directory fails: another process got there first.
            let taken = old.is_none()
                && matches!(
                    e.kind(),
                    std::io::ErrorKind::DirectoryNotEmpty | std::io::ErrorKind::AlreadyExists
                );
            return Err(StageError {
                path: dest,
                source: e,
                taken,
            });
        }
        if let Some(aside) = old {
            std::fs::remove_dir_all(&aside).map_err(StageError::at(&aside))?;
        }
        sync_parent(&dest);
        Ok(())
    }
}

/// Makes a rename in `path`'s directory durable; a failure here loses nothing already visible.
fn sync_parent(path: &Path) {
    if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty())
        && let Ok(d) = File::open(parent)
    {
        let _ = d.sync_all();
    }
}

/// Swaps the directories `a` and `b` in one step (Linux `renameat2(RENAME_EXCHANGE)`).
/// `Ok(false)` where the system or the file system has no such call: the caller falls back
/// to two renames.
#[cfg(target_os = "linux")]
fn exchange(a: &Path, b: &Path) -> std::io::Result<bool> {
    use rustix::fs::{CWD, RenameFlags, renameat_with};
    match renameat_with(CWD, a, CWD, b, RenameFlags::EXCHANGE) {
        Ok(()) => Ok(true),
        Err(e) if e == rustix::io::Errno::INVAL || e == rustix::io::Errno::NOSYS => Ok(false),
        Err(e) => Err(e.into()),
    }
}

#[cfg(not(target_os = "linux"))]
fn exchange(_: &Path, _: &Path) -> std::io::Result<bool> {
    Ok(false)
}
