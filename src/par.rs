//! The one place that chooses between rayon and a plain loop.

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
