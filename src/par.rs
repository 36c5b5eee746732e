//! The one place that chooses between rayon and a plain loop.

use crate::error::Result;

/// `f` over every item, on rayon's pool with the `parallel` feature, in
/// order either way (results keep the items' order).
pub(crate) fn map_in_order<T: Send, U: Send>(
    items: Vec<T>,
    f: impl Fn(T) -> U + Sync + Send,
) -> Vec<U> {
    #[cfg(feature = "parallel")]
    {
        use rayon::prelude::*;
        items.into_par_iter().map(f).collect()
    }
    #[cfg(not(feature = "parallel"))]
    {
        items.into_iter().map(f).collect()
    }
}

/// Run `f` with `threads` workers, at most [`useful_threads`] (or the
/// global pool).
///
/// # Errors
/// [`crate::Error::Input`] for 0 or more than [`crate::limits::MAX_THREADS`]
/// threads; [`crate::Error::Internal`] when the pool cannot start.
pub(crate) fn with_threads<R: Send>(
    threads: Option<usize>,
    f: impl FnOnce() -> R + Send,
) -> Result<R> {
    if let Some(n) = threads
        && !(1..=crate::limits::MAX_THREADS).contains(&n)
    {
        return Err(crate::error::Error::invalid(format!(
            "threads = {n}: expected 1 to {}",
            crate::limits::MAX_THREADS
        )));
    }
    #[cfg(feature = "parallel")]
    if let Some(n) = threads {
        // Threads past what the machine runs at once add no speed, only
        // their start-up and, in the solver, restarts judged in one batch
        // (1024 on 2 cores overran a 0.05 s limit by 2 s); every result is
        // the same on any count, so the pool stops at `useful_threads`.
        let n = n.clamp(1, useful_threads());
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .map_err(|e| crate::error::Error::Internal(format!("cannot start {n} threads: {e}")))?;
        return Ok(pool.install(f));
    }
    let _ = threads;
    Ok(f())
}

/// The most worker threads a pool is given: the machine's parallelism,
/// and at least 4 (so that a small machine still runs a pool of a few).
#[cfg_attr(not(feature = "parallel"), allow(dead_code))]
pub(crate) fn useful_threads() -> usize {
    std::thread::available_parallelism()
        .map_or(1, std::num::NonZeroUsize::get)
        .max(4)
}

/// Worker threads of the current pool (1 without the `parallel` feature).
pub(crate) fn threads() -> usize {
    #[cfg(feature = "parallel")]
    {
        rayon::current_num_threads()
    }
    #[cfg(not(feature = "parallel"))]
    {
        1
    }
}
