//! Verification of digital nets against the definition.
//!
//! [`brute`] is the independent oracle: it counts points per elementary
//! interval. The rank-based t-value computation builds on it in tests.

pub mod brute;
