//! The sizes genmat accepts, in one place. Every reader and every
//! command-line argument checks against these before it allocates, so a
//! bad number costs microseconds and kilobytes (README "Limits").

/// Largest prime base ([`crate::Field::MAX_BASE`]).
pub const MAX_BASE: u64 = crate::field::Field::MAX_BASE as u64;

/// Most columns m of a matrix: indices are `u64`, so `b^m <= 2^64`.
pub const MAX_COLS: usize = crate::net::MAX_COLS;

/// Most rows r of a matrix (in base 2; `b^r <= 2^64` in general).
pub const MAX_ROWS: usize = 64;

/// Most dimensions a spec may have (the size of the largest published
/// table genmat knows, Joe–Kuo's 21201).
pub const MAX_SPEC_DIMS: usize = 21201;

/// Most dimensions a matrix file may declare (a header saying more is an
/// error before anything is allocated).
pub const MAX_FILE_DIMS: usize = 1 << 20;

/// Most worker threads.
pub const MAX_THREADS: usize = 1024;

/// Longest time limit, in seconds (one week).
pub const MAX_TIME_LIMIT_SECS: f64 = 7.0 * 24.0 * 3600.0;
