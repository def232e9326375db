//! Where the bytes go: the vector set is written into a [`StagedDir`] beside the
//! destination, each file hashed as it is written ([`StagedFile`]), and renamed into place
//! only once complete and synced (all files at once, at the commit), so a failed export never
//! leaves a half-written set.

use super::layout::Layout;
use super::set::FileInfo;
use super::{ExportError, Result, check_destination, io, is_vector_set};
use crate::io::output;
use sha2::{Digest, Sha256};
use std::fmt::Write as _;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

/// The vector set being written: an [`output::StagedDir`] named `.NAME.partial-*` until
/// it is complete, with the export's own policy on what it may replace and its errors.
pub struct StagedDir {
    dir: output::StagedDir,
    /// Files written and flushed but not yet synced: [`StagedDir::commit`] syncs them all
    /// at once, in parallel, rather than one `fsync` after another as each file is closed
    /// (their latencies were about a sixth of a 200 000-sample export's wall time).
    unsynced: Unsynced,
}

type Unsynced = Arc<Mutex<Vec<(PathBuf, File)>>>;

/// A file of a staged directory, hashed as it is written.
pub struct StagedFile {
    path: PathBuf,
    w: BufWriter<File>,
    hash: Sha256,
    bytes: u64,
    lines: u64,
    unsynced: Unsynced,
}

impl StagedFile {
    pub fn write(&mut self, b: &[u8]) -> Result<()> {
        let lines = b.iter().filter(|&&c| c == b'\n').count() as u64;
        self.write_lines(b, lines)
    }

    /// [`StagedFile::write`] of bytes known to hold `lines` newlines (the export's line
    /// buffers: counting them again was a few percent of its time).
    pub fn write_lines(&mut self, b: &[u8], lines: u64) -> Result<()> {
        debug_assert_eq!(lines, b.iter().filter(|&&c| c == b'\n').count() as u64);
        self.hash.update(b);
        self.bytes += b.len() as u64;
        self.lines += lines;
        self.w.write_all(b).map_err(io(&self.path))
    }

    /// Flushes (the sync follows in [`StagedDir::commit`]); the file's entry for the
    /// manifest.
    pub fn finish(self, layout: Option<Layout>) -> Result<FileInfo> {
        let f = self
            .w
            .into_inner()
            .map_err(|e| io(&self.path)(e.into_error()))?;
        self.unsynced
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .push((self.path.clone(), f));
        Ok(FileInfo {
            sha256: hex(&self.hash.finalize()),
            bytes: self.bytes,
            lines: self.lines,
            layout,
        })
    }
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().fold(String::new(), |mut s, b| {
        let _ = write!(s, "{b:02x}");
        s
    })
}

impl StagedDir {
    pub fn new(dest: &Path) -> Result<StagedDir> {
        let parent = match dest.parent() {
            Some(p) if !p.as_os_str().is_empty() => p,
            _ => Path::new("."),
        };
        let name = dest
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "vectors".into());
        if !parent.is_dir() {
            let what = if parent.exists() {
                "is not a directory"
            } else {
                "does not exist"
            };
            return Err(io(dest)(std::io::Error::new(
                std::io::ErrorKind::NotFound,
                format!("the parent directory {} {what}", parent.display()),
            )));
        }
        output::StagedDir::new(dest, &format!(".{name}.partial-"))
            .map(|dir| StagedDir {
                dir,
                unsynced: Unsynced::default(),
            })
            .map_err(staged)
    }

    /// Starts a file of the set (streamed).
    pub fn create(&self, name: &str) -> Result<StagedFile> {
        let path = self.dir.path().join(name);
        let f = self.dir.create(name).map_err(io(&path))?;
        Ok(StagedFile {
            path,
            w: BufWriter::new(f),
            hash: Sha256::new(),
            bytes: 0,
            lines: 0,
            unsynced: Arc::clone(&self.unsynced),
        })
    }

    /// Writes a whole file of the set.
    pub fn write(&self, name: &str, bytes: &[u8], layout: Option<Layout>) -> Result<FileInfo> {
        let mut f = self.create(name)?;
        f.write(bytes)?;
        f.finish(layout)
    }

    /// Puts the set in place ([`output::StagedDir::commit`]); with `replace` (`--force`) an
    /// existing vector set is replaced. Without it, losing a race to another export (the
    /// destination appeared meanwhile) is [`ExportError::Exists`].
    pub fn commit(self, replace: bool) -> Result<()> {
        // Every file on disk before the set is renamed into place; the syncs overlap.
        let files = std::mem::take(&mut *self.unsynced.lock().unwrap_or_else(|e| e.into_inner()));
        std::thread::scope(|s| {
            let syncs: Vec<_> = files
                .iter()
                .map(|(p, f)| s.spawn(move || f.sync_all().map_err(io(p))))
                .collect();
            syncs
                .into_iter()
                .try_for_each(|h| h.join().unwrap_or_else(|e| std::panic::resume_unwind(e)))
        })?;
        let dest = self.dir.dest().to_path_buf();
        // Checked again: the destination may have appeared while the set was made.
        check_destination(&dest, replace)?;
        self.dir.commit(replace).map_err(|e| {
            if e.taken && is_vector_set(&dest) {
                ExportError::Exists(dest)
            } else {
                staged(e)
            }
        })
    }
}

fn staged(e: output::StageError) -> ExportError {
    ExportError::Io {
        path: e.path,
        source: e.source,
    }
}
