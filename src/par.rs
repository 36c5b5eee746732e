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

/// Run `f` with `threads` workers (or the global pool).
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
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(n.max(1))
            .build()
            .map_err(|e| crate::error::Error::Internal(format!("cannot start {n} threads: {e}")))?;
        return Ok(pool.install(f));
    }
    let _ = threads;
    Ok(f())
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
