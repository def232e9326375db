//! The thread pool a whole-design run (`certify`, `verify --exhaustive`) runs in: its size
//! from the options, the run's wall time, and the Ctrl-C check after it, written once.

use std::time::Instant;

/// What [`in_pool`] hands back beside the run's value.
pub struct Pooled<T> {
    pub value: T,
    /// Threads the pool had (what the report says was used).
    pub threads: usize,
    /// Wall time of the run inside the pool.
    pub elapsed_s: f64,
}

/// Runs `run` in a pool of `threads` threads. No count given: rayon's own default,
/// RAYON_NUM_THREADS if set (as a SLURM task sets it to its CPUs), else every core.
/// Ctrl-C during the run makes its result partial: an error then, never a figure.
pub fn in_pool<T: Send>(
    threads: Option<usize>,
    run: impl FnOnce() -> crate::Result<T> + Send,
) -> crate::Result<Pooled<T>> {
    let builder = match threads {
        Some(t) => rayon::ThreadPoolBuilder::new().num_threads(t.max(1)),
        None => rayon::ThreadPoolBuilder::new(),
    };
    let pool = builder
        .build()
        .map_err(|e| crate::Error::Config(format!("thread pool: {e}")))?;
    let threads = pool.current_num_threads();
    let start = Instant::now();
    let value = pool.install(run)?;
    crate::io::interrupt::check()?;
    Ok(Pooled {
        value,
        threads,
        elapsed_s: start.elapsed().as_secs_f64(),
    })
}
