//! Ctrl-C (SIGINT): a run stops cleanly, leaves no temporary file or directory behind, and
//! ends with one `error: interrupted` line and a non-zero status.
//!
//! [`install`] sets a handler (the `ctrlc` crate) that raises a flag. The long loops (the
//! sweep's points, sim's samples, verify's exponents) poll it with [`check`] and return
//! [`Error::Interrupted`], so the run unwinds as from any error: the temporaries of
//! [`crate::io::output`] are removed by their destructors and the binary prints the line.
//! Work that does not poll (a loop in a module that does not know about this one) is
//! covered by the handler itself: after a short grace it removes every temporary still
//! registered here ([`Temp`]) and exits. A commit (the rename of a complete output into
//! place) runs under [`commit`], which the handler waits for and which refuses to start
//! once the flag is up: an output is either wholly in place or not there at all.

use crate::{Error, Result};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

static INTERRUPTED: AtomicBool = AtomicBool::new(false);
/// Whether the `error: interrupted` line was printed (by the handler or the binary).
static REPORTED: AtomicBool = AtomicBool::new(false);
/// The temporary files and directories of the outputs being written.
static TEMPS: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());
/// Held while an output is renamed into place, and by the handler from its clean-up on.
static COMMIT: Mutex<()> = Mutex::new(());

/// How long the handler leaves the run to unwind by itself before cleaning up for it: a
/// polling loop stops within a point or a batch of samples, well within this.
const GRACE: Duration = Duration::from_millis(1500);

/// The exit status of an interrupted run (128 + SIGINT, as a shell reports it).
pub const EXIT_STATUS: i32 = 130;

/// Installs the handler (once, in the binary; a library user keeps the default of dying).
pub fn install() {
    let _ = ctrlc::set_handler(|| {
        if INTERRUPTED.swap(true, Ordering::SeqCst) {
            // A second Ctrl-C: the user is in a hurry; clean up now.
            exit_now();
        }
        std::thread::sleep(GRACE);
        exit_now();
    });
}

/// Whether an interrupt arrived.
pub fn interrupted() -> bool {
    INTERRUPTED.load(Ordering::Relaxed)
}

/// [`Error::Interrupted`] once an interrupt arrived.
pub fn check() -> Result<()> {
    if interrupted() {
        Err(Error::Interrupted)
    } else {
        Ok(())
    }
}

/// Prints the one line, unless it was printed already.
pub fn report() {
    if !REPORTED.swap(true, Ordering::SeqCst) {
        let _ = writeln!(std::io::stderr(), "error: interrupted");
    }
}

/// The handler's clean-up: waits for a commit in progress, removes every registered
/// temporary, prints the line and exits. The locks are never released: no temporary is
/// made, and nothing is committed, after the clean-up.
fn exit_now() -> ! {
    let _commit = COMMIT.lock().unwrap_or_else(|e| e.into_inner());
    let temps = TEMPS.lock().unwrap_or_else(|e| e.into_inner());
    for p in temps.iter() {
        if p.is_dir() {
            let _ = std::fs::remove_dir_all(p);
        } else {
            let _ = std::fs::remove_file(p);
        }
    }
    report();
    std::process::exit(EXIT_STATUS);
}

/// A registered temporary path: listed for the handler from its creation, unlisted when
/// dropped (the owner removes or renames the path itself).
#[derive(Debug)]
pub struct Temp(PathBuf);

impl Temp {
    /// Makes a temporary with `make` and registers the path `path_of` gives, both under the
    /// registry's lock, so that the handler's clean-up cannot fall between the two.
    pub fn make<T, E>(
        make: impl FnOnce() -> std::result::Result<T, E>,
        path_of: impl FnOnce(&T) -> &Path,
    ) -> std::result::Result<(T, Temp), E> {
        let mut temps = TEMPS.lock().unwrap_or_else(|e| e.into_inner());
        let t = make()?;
        let p = path_of(&t).to_path_buf();
        temps.push(p.clone());
        Ok((t, Temp(p)))
    }
}

impl Drop for Temp {
    fn drop(&mut self) {
        let mut temps = TEMPS.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(i) = temps.iter().position(|p| *p == self.0) {
            temps.swap_remove(i);
        }
    }
}

/// Runs `f` (the renames that put an output in place) unless an interrupt arrived (then
/// `None`); the handler's clean-up waits for it to finish.
pub fn commit<T>(f: impl FnOnce() -> T) -> Option<T> {
    let _guard = COMMIT.lock().unwrap_or_else(|e| e.into_inner());
    if interrupted() {
        return None;
    }
    Some(f())
}

/// The I/O error of a commit refused by [`commit`].
pub fn refused() -> std::io::Error {
    std::io::Error::new(std::io::ErrorKind::Interrupted, "interrupted")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn temporaries_are_listed_while_alive() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("t");
        let (_, t) = Temp::make(
            || std::fs::write(&p, b"x").map(|()| p.clone()),
            |p| p.as_path(),
        )
        .unwrap();
        assert!(TEMPS.lock().unwrap().contains(&p));
        drop(t);
        assert!(!TEMPS.lock().unwrap().contains(&p));
    }
}
