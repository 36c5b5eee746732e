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

/// Largest search effort (`--effort`): it scales candidates and passes
/// linearly, so 1000 is about a thousand times the default's time.
pub const MAX_EFFORT: f64 = 1000.0;

/// The wall-clock cap `genmat solve` puts on a run without
/// `--time-limit`, in seconds (ten minutes): past it the run behaves as at
/// a time limit (exit 0 with the best net so far, or exit 4).
pub const DEFAULT_CAP_SECS: f64 = 600.0;

/// The cap `genmat explain` puts on each variant it solves without a time
/// limit, in seconds: a variant is a new spec, and the search can take
/// far longer on it than on the spec as written (MatBuilder's `rendering`
/// without `net 4 0 1` finds no net in minutes, where the profile solves
/// in 0.15 s; its own net meets that variant). Past it the variant is
/// reported as ended by the time limit.
pub const EXPLAIN_VARIANT_CAP_SECS: f64 = 30.0;

/// Longest time limit, in seconds (one week).
pub const MAX_TIME_LIMIT_SECS: f64 = 7.0 * 24.0 * 3600.0;

/// Most conditions a spec may have (after `all-pairs` and the like
/// expand): a count, since every condition costs a check of its own.
pub const MAX_CONDITIONS: usize = 100_000;

/// Most orders a merit scores (`[merit] orders`): the screen keeps one
/// fixed-size slot per order, and the projections of order q grow as
/// C(s, q).
pub const MAX_MERIT_ORDER: usize = 8;

/// Most projections a merit scores (`[merit]` orders over its dims, the
/// window and the far pairs counted): the evaluator keeps each one's
/// t-values at every scored prefix, about 200 bytes a projection, so
/// this is about 400 MB. `orders = [2, 3, 4]` over 200 dimensions asks for
/// 66 million and ran past 12 GB before the check.
pub const MAX_MERIT_PROJECTIONS: f64 = 2e6;

/// Most projections `compare` measures (every order up to `--max-order`
/// over the compared dimensions). They stream through in chunks of
/// 16,384, so memory stays small. This bounds the time: the t-values of
/// both nets at every prefix. (`--max-order 40` over 40 dimensions, 1.1e12
/// projections, aborted on allocation when they were all held.)
pub const MAX_COMPARE_PROJECTIONS: f64 = 1.5e7;

/// Memory the column search may hold for the rank conditions that hard
/// conditions are lowered to, in bytes (2 GiB of the 24 a machine here
/// has): each kept shape of each prefix is one rank condition of k − t
/// rows, [`lowered_bytes`] each.
pub const MAX_LOWERED_BYTES: f64 = 2.0 * (1u64 << 30) as f64;

/// Bytes one lowered rank condition of `rows` rows takes: 16 a row (a
/// dimension and a row index) and about 48 of bookkeeping.
pub fn lowered_bytes(rows: usize) -> f64 {
    48.0 + 16.0 * rows as f64
}

/// Most shapes (summed over prefix sizes) a spec's soft conditions may
/// name. They are never held in memory: every scoring of a candidate that
/// touches one counts its shapes as a stream, so this protects time. The
/// spec checker takes about 0.3 µs a shape (9 dimensions, m = 16,
/// `max_unbalance = 2`: 2.0e6 shapes in 0.57 s on 2 cores), so 1e8 shapes
/// are about 30 s for the final check alone, and a solve scores dozens of
/// candidates: such a spec does not solve in a minute.
pub const MAX_SOFT_SHAPES: f64 = 1e8;

/// Most compositions enumerated to count a hard condition's kept shapes
/// exactly, when the upper bound (every composition) is over the memory
/// budget: about a second of enumeration.
pub const MAX_ENUMERATED_SHAPES: f64 = 1e8;

/// Most points the brute-force counter visits
/// ([`crate::verify::brute::t_value`]): it counts every point per shape.
pub const MAX_BRUTE_POINTS: u128 = 1 << 24;

/// The most points times dimensions one Walsh profile visits: above it
/// [`crate::verify::walsh::walsh_profile`] returns `None` (2^16 points
/// over 9 dimensions is about 2^19.2; the cap is about a second of work).
pub const MAX_WALSH_WORK: u128 = 1 << 30;

/// The most pairs outside the window the default merit scores at its last
/// prefix ([`crate::spec::Merit::all_pairs_at`]): every pair of up to about
/// 260 dimensions. Past that the search cannot afford enough candidates to
/// lower them (m = 20: 200 dimensions, worst pair 19 -> 11 in 13 s instead
/// of 7; 450 dimensions, 48 s instead of 17 and still 17).
pub const MAX_FAR_PAIRS: usize = 30_000;

/// The most replicates an error study takes: at 2^24 points each, 100,000
/// of them are days of work, so more is taken for a typo.
pub const MAX_REPLICATES: usize = 100_000;

/// The largest N = 2^k an error study goes to.
pub const MAX_STUDY_LOG2_N: u32 = 24;

/// A solve evaluates its merit in full about this many times whatever
/// the time limit (the first net, the Joe–Kuo floor, the final check).
pub const FULL_EVALUATIONS: f64 = 3.0;
