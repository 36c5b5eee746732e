//! Dimension lists: `0-9,21190-21200` style, 0-based, the same in every
//! subcommand (`10` is dimension 10 alone, not ten dimensions).

use crate::error::{Error, Result};

/// Parse a dimension list: comma-separated 0-based indices and inclusive
/// ranges `a-b`. Order is kept; a dimension named twice is an error.
///
/// # Errors
/// On an empty list, a token that is not an index or range, a range whose
/// end is below its start, a repeated dimension, or more than
/// [`crate::limits::MAX_FILE_DIMS`] dimensions in all (checked before any
/// is stored).
pub fn parse_dim_list(text: &str) -> Result<Vec<usize>> {
    let mut dims = Vec::new();
    let bad = |tok: &str, why: &str| {
        Error::invalid(format!(
            "dimension list `{text}`: `{tok}` {why}; expected 0-based indices and ranges like `0-9,21190-21200`"
        ))
    };
    for tok in text.split(',').map(str::trim) {
        if tok.is_empty() {
            return Err(bad(tok, "is empty"));
        }
        let num = |s: &str| {
            s.trim()
                .parse::<usize>()
                .map_err(|_| bad(tok, "is not an index"))
        };
        let (a, b) = match tok.split_once('-') {
            Some((a, b)) => (num(a)?, num(b)?),
            None => {
                let a = num(tok)?;
                (a, a)
            }
        };
        if b < a {
            return Err(bad(tok, "ends before it starts"));
        }
        let max = crate::limits::MAX_FILE_DIMS;
        if a >= max || b - a >= max - dims.len() {
            return Err(Error::invalid(format!(
                "dimension list `{text}`: more than {max} dimensions, or an index of {max} or more"
            )));
        }
        dims.extend(a..=b);
    }
    let mut seen = dims.clone();
    seen.sort_unstable();
    if let Some(w) = seen.windows(2).find(|w| w[0] == w[1]) {
        return Err(Error::invalid(format!(
            "dimension list `{text}` names dimension {} twice",
            w[0]
        )));
    }
    Ok(dims)
}

/// Check that every dimension is below `n_dims`.
pub fn check_dims(dims: &[usize], n_dims: usize, what: &str) -> Result<()> {
    match dims.iter().find(|&&d| d >= n_dims) {
        Some(d) => Err(Error::invalid(format!(
            "dimension {d} does not exist: {what} has {n_dims} dimensions (0 to {})",
            n_dims.saturating_sub(1)
        ))),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_and_singles() {
        assert_eq!(parse_dim_list("10").unwrap(), vec![10]);
        assert_eq!(parse_dim_list("0-3,7").unwrap(), vec![0, 1, 2, 3, 7]);
        assert_eq!(parse_dim_list("21199-21200").unwrap(), vec![21199, 21200]);
        for bad in [
            "",
            "a",
            "3-1",
            "1,,2",
            "1,1",
            "0-2,2",
            "-1",
            "0-18446744073709551615",
            "0-4294967295",
            "18446744073709551615",
        ] {
            assert!(parse_dim_list(bad).is_err(), "`{bad}` accepted");
        }
    }
}
