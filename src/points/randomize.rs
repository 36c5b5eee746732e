//! Randomizations of digital nets: one type per randomization, each behind
//! the [`Scrambler`] trait, used by every path that makes points — random
//! access and the fast fills ([`Net32`](super::Net32)), and the general
//! streaming path ([`RandomizedStream`](super::RandomizedStream)) — so each
//! is written once.
//!
//! | type | what | keeps every projection's t |
//! |---|---|---|
//! | [`NoScramble`] | the net itself | yes |
//! | [`DigitalShift`] | `y_k + e_k mod b` per digit (base 2: XOR of a 64-bit mask) | yes |
//! | [`Owen`] | nested uniform scrambling: base 2 hash based, other bases exact | yes |
//! | [`OwenExact`] | nested uniform scrambling with one drawn permutation per digit prefix, in any base | yes |
//! | [`Lms`] | linear matrix scrambling `L·y + e`, L lower triangular with nonzero diagonal | yes |
//! | [`Rotation`] | Cranley–Patterson rotation `x + u mod 1` | not in general |
//!
//! **Seeds.** A scrambler is a type; its state for one dimension is a
//! [`Scrambler::Key`] drawn from `(seed, dimension)` by [`Scrambler::key`],
//! where `dimension` is the net's own dimension number (a selection of
//! dimensions is scrambled as in the whole net). Different seeds or
//! dimensions give independent keys (SplitMix64 of distinct inputs).
//!
//! **Base-2 Owen scrambling** ([`Owen`]) is hash based, after Laine and
//! Karras (2011) and Burley ("Practical Hash-based Owen Scrambling", JCGT
//! 9(4), 2020): on the bit-reversed coordinate (digit 0 in bit 0), adding a
//! constant, multiplying by an odd constant and `x ^= x * even` each change
//! bit k by a function of bits 0..k only — so after reversing back, every
//! digit is flipped by a function of the digits above it: a nested
//! scramble. genmat's hash (its own steps and constants; the key enters
//! four times) works on 32 digits at a time; digits 32..63 are scrambled
//! again with a key hashed from all 32 digits above them. Its quality,
//! measured in `tests/scramble.rs` over 4096 seeds: for every digit k < 12
//! and 256 prefixes of k digits each (all of them for k <= 8), the flip is
//! 1 with frequency within 0.5 ± 0.04, and agrees with the flip of another
//! prefix, and with the same prefix's flip in another dimension, with
//! frequency within 0.5 ± 0.04 (± 0.04 is 5 standard deviations of a fair
//! coin; the worst seen is 0.034 over 144,000 pairs up to k = 24, what fair
//! coins give); and the mean and variance of scrambled estimators equal
//! those of [`OwenExact`]'s exact nested uniform scramble within sampling
//! error.

use crate::error::{Error, Result};
use crate::field::{Digit, Field};
use crate::net::{DigitalNet, GenMatrix};

/// Which randomization, by name (the command line's `--randomize`); each
/// names one [`Scrambler`] type ([`Randomization::with`] runs generic code
/// with it).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Randomization {
    /// None: the net itself ([`NoScramble`]).
    #[default]
    None,
    /// Random digital shift ([`DigitalShift`]).
    Shift,
    /// Owen (nested uniform) scrambling, hash based in base 2 ([`Owen`]).
    Owen,
    /// Owen scrambling with exact per-prefix permutations ([`OwenExact`]).
    OwenExact,
    /// Linear matrix scrambling plus a digital shift ([`Lms`]).
    Lms,
    /// Cranley–Patterson rotation ([`Rotation`]).
    Rotation,
}

impl std::str::FromStr for Randomization {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        Ok(match s {
            "none" => Randomization::None,
            "shift" => Randomization::Shift,
            "owen" => Randomization::Owen,
            "owen-exact" => Randomization::OwenExact,
            "lms" => Randomization::Lms,
            "rotation" => Randomization::Rotation,
            other => {
                return Err(Error::invalid(format!(
                    "unknown randomization `{other}`: expected none, shift, owen, owen-exact, lms or rotation"
                )));
            }
        })
    }
}

/// Generic code to run with the [`Scrambler`] a [`Randomization`] names.
pub trait WithScrambler {
    /// What it returns.
    type Output;
    /// Run with scrambler `S`.
    fn run<S: Scrambler>(self) -> Self::Output;
}

impl Randomization {
    /// Run `w` with this randomization's scrambler type: the one place a
    /// run-time choice becomes a type.
    pub fn with<W: WithScrambler>(self, w: W) -> W::Output {
        match self {
            Randomization::None => w.run::<NoScramble>(),
            Randomization::Shift => w.run::<DigitalShift>(),
            Randomization::Owen => w.run::<Owen>(),
            Randomization::OwenExact => w.run::<OwenExact>(),
            Randomization::Lms => w.run::<Lms>(),
            Randomization::Rotation => w.run::<Rotation>(),
        }
    }
}

/// SplitMix64's constants: the increment, and the two multipliers of
/// its finalizer (shared by [`mix64`] and the four-lane key kernel).
const MIX_GAMMA: u64 = 0x9e37_79b9_7f4a_7c15;
const MIX_M1: u64 = 0xbf58_476d_1ce4_e5b9;
const MIX_M2: u64 = 0x94d0_49bb_1331_11eb;

/// SplitMix64: a fast, well-mixed hash of a 64-bit value.
#[inline]
pub fn mix64(mut z: u64) -> u64 {
    z = z.wrapping_add(MIX_GAMMA);
    z = (z ^ (z >> 30)).wrapping_mul(MIX_M1);
    z = (z ^ (z >> 27)).wrapping_mul(MIX_M2);
    z ^ (z >> 31)
}

/// What the seed is offset by, before hashing, for dimension `dim`: the
/// hash every scrambler's key starts from is `mix64(seed + dim_salt(dim))`
/// ([`Scrambler::key`]). A table keeps its dimensions' salts, so a key
/// drawn per call costs one [`mix64`] and no multiply by the dimension.
#[inline]
pub fn dim_salt(dim: usize) -> u64 {
    (dim as u64)
        .wrapping_add(1)
        .wrapping_mul(0xd1b5_4a32_d192_ed03)
}

/// `x`, through an empty `asm!` block the compiler cannot look into: it
/// keeps the four key hashes of a 4-wide sample in general registers.
/// Left alone, LLVM vectorizes them, and x86-64 has no 64-bit vector
/// multiply below AVX-512, so each multiply becomes three 32 x 32 -> 64
/// ones and shuffles: measured 1.2-1.4x slower per call (BENCHMARKS.md).
#[inline(always)]
fn scalar(x: u64) -> u64 {
    #[cfg(target_arch = "x86_64")]
    {
        let mut x = x;
        // SAFETY: the block is empty (the operand appears only in a
        // comment): it reads and writes `x` in its register and touches
        // no memory, stack or flags.
        unsafe {
            std::arch::asm!("/* {0} */", inout(reg) x, options(pure, nomem, nostack, preserves_flags));
        }
        x
    }
    #[cfg(not(target_arch = "x86_64"))]
    x
}

/// The hash a key is drawn from: `mix64(seed + salt)` for the dimension's
/// [`dim_salt`].
#[inline(always)]
pub(crate) fn salted_hash(seed: u64, salt: u64) -> u64 {
    mix64(seed.wrapping_add(salt))
}

/// [`salted_hash`] of four dimensions, each in a general register (see
/// [`scalar`]).
#[inline(always)]
pub(crate) fn salted_hashes(seed: u64, salts: &[u64; 4]) -> [u64; 4] {
    salts.map(|salt| scalar(salted_hash(seed, salt)))
}

/// The per-dimension hash every scrambler's key starts from.
#[inline]
fn dim_hash(seed: u64, dim: usize) -> u64 {
    salted_hash(seed, dim_salt(dim))
}

/// One randomization of the coordinates of a digital net.
///
/// A coordinate is handled as the exact fraction `floor(x · 2^64)` (base 2:
/// digit k in bit 63 - k), as its top 32 digits (`u32`, digit k in bit
/// 31 - k, pbrt's layout), or in base b as its digits, most significant
/// first. The laws every implementation keeps (tested for each type):
///
/// - `apply32(key, x) == (apply64(key, (x as u64) << 32) >> 32) as u32`
///   (with `x` bit-reversed first when [`REVERSED_INPUT`](Self::REVERSED_INPUT));
/// - for [`Scrambler::AFFINE`] types, `apply(x) = A·x + apply(0)` with A
///   linear over GF(b), so fills fold A into the generator columns;
/// - the same `(seed, dim)` always gives the same key.
pub trait Scrambler: Copy + Default + Send + Sync + std::fmt::Debug + 'static {
    /// The state of one dimension, from `(seed, dim)`.
    type Key: Clone + Send + Sync + std::fmt::Debug;
    /// The randomization's name on the command line.
    const NAME: &'static str;
    /// `apply(x) - apply(0)` is linear in the digits of x.
    const AFFINE: bool;
    /// [`apply32`](Self::apply32) takes its input with the digits reversed
    /// (digit 0 in bit 0): the tables of [`Net32`](super::Net32) built for
    /// this scrambler store columns that way, saving a bit reversal.
    const REVERSED_INPUT: bool = false;
    /// The key of dimension `dim` under `seed`: [`key_of_hash`](Self::key_of_hash)
    /// of `mix64(seed + dim_salt(dim))` ([`mix64`], [`dim_salt`]).
    #[inline(always)]
    fn key(seed: u64, dim: usize) -> Self::Key {
        Self::key_of_hash(dim_hash(seed, dim))
    }
    /// The key whose dimension and seed hash to `hash`.
    fn key_of_hash(hash: u64) -> Self::Key;
    /// Base 2: scramble a 64-digit fraction.
    fn apply64(key: &Self::Key, x: u64) -> u64;
    /// Base 2: scramble 32 digits (see the laws above).
    fn apply32(key: &Self::Key, x: u32) -> u32;
    /// The keys of a fill's dimensions, laid out for
    /// [`apply32_points`](Self::apply32_points).
    type Block: Send + Sync;
    /// Lay out the keys of dimensions `0..keys.len()`.
    fn block(keys: &[Self::Key]) -> Self::Block;
    /// Base 2: scramble whole points in place — `xs` holds points of
    /// `keys.len()` coordinates each, as [`apply32`](Self::apply32) takes
    /// them — exactly as `apply32` would, coordinate by coordinate, in a
    /// loop the compiler can vectorize.
    fn apply32_points(block: &Self::Block, xs: &mut [u32]);
    /// Base 2: four coordinates at once, exactly `apply32(&keys[l], x[l])`
    /// lane by lane (a type may override it with lane-parallel code).
    #[inline(always)]
    fn apply32_x4(keys: &[Self::Key; 4], x: [u32; 4]) -> [u32; 4] {
        std::array::from_fn(|l| Self::apply32(&keys[l], x[l]))
    }
    /// [`apply32_x4`](Self::apply32_x4) as `f32` values in `[0, 1)`,
    /// exactly [`u32_to_f32`](super::u32_to_f32) of each lane.
    #[inline(always)]
    fn apply32_x4_f32(keys: &[Self::Key; 4], x: [u32; 4]) -> [f32; 4] {
        Self::apply32_x4(keys, x).map(super::u32_to_f32)
    }
    /// [`apply32_x4`](Self::apply32_x4) with the keys of the four
    /// dimensions whose [`dim_salt`]s are `salts`, drawn here under `seed`
    /// (a type may override it to draw them where it hashes).
    #[inline(always)]
    fn apply32_x4_salted(seed: u64, salts: &[u64; 4], x: [u32; 4]) -> [u32; 4] {
        Self::apply32_x4(&salted_hashes(seed, salts).map(Self::key_of_hash), x)
    }
    /// [`apply32_x4_salted`](Self::apply32_x4_salted) as `f32` values, as
    /// [`apply32_x4_f32`](Self::apply32_x4_f32) makes them.
    #[inline(always)]
    fn apply32_x4_f32_salted(seed: u64, salts: &[u64; 4], x: [u32; 4]) -> [f32; 4] {
        Self::apply32_x4_f32(&salted_hashes(seed, salts).map(Self::key_of_hash), x)
    }
    /// Base b: scramble the digits `y` (most significant first) in place.
    fn apply_digits(key: &Self::Key, field: Field, y: &mut [Digit]);
    /// Base b: the scrambled coordinate's fraction from its digits;
    /// `to_fraction` is the exact conversion. By default
    /// [`apply_digits`](Self::apply_digits), then the conversion.
    fn fraction_base_b(
        key: &Self::Key,
        field: Field,
        y: &mut [Digit],
        to_fraction: impl Fn(&[Digit]) -> u64,
    ) -> u64 {
        Self::apply_digits(key, field, y);
        to_fraction(y)
    }
}

/// [`Scrambler::apply32_points`] by [`Scrambler::apply32`], coordinate by
/// coordinate.
fn per_coordinate<S: Scrambler>(keys: &[S::Key], xs: &mut [u32]) {
    for p in xs.chunks_exact_mut(keys.len()) {
        for (x, k) in p.iter_mut().zip(keys) {
            *x = S::apply32(k, *x);
        }
    }
}

/// No randomization: the net's own points.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoScramble;

impl Scrambler for NoScramble {
    type Key = ();
    const NAME: &'static str = "none";
    const AFFINE: bool = true;
    #[inline]
    fn key_of_hash(_: u64) {}
    #[inline]
    fn apply64(_: &(), x: u64) -> u64 {
        x
    }
    #[inline]
    fn apply32(_: &(), x: u32) -> u32 {
        x
    }
    type Block = ();
    fn block(_: &[()]) {}
    #[inline]
    fn apply32_points(_: &(), _: &mut [u32]) {}
    #[inline]
    fn apply_digits(_: &(), _: Field, _: &mut [Digit]) {}
}

/// A random digital shift: digit k becomes `y_k + e_k mod b` with `e_k`
/// uniform; in base 2 an XOR with a uniform 64-bit mask (the key).
#[derive(Clone, Copy, Debug, Default)]
pub struct DigitalShift;

/// Digit k of a shift drawn from a key.
#[inline]
fn shift_digit(key: u64, field: Field, k: usize) -> Digit {
    field.reduce(mix64(key ^ (k as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15)))
}

impl Scrambler for DigitalShift {
    type Key = u64;
    const NAME: &'static str = "shift";
    const AFFINE: bool = true;
    #[inline(always)]
    fn key_of_hash(hash: u64) -> u64 {
        hash
    }
    #[inline]
    fn apply64(key: &u64, x: u64) -> u64 {
        x ^ key
    }
    #[inline]
    fn apply32(key: &u64, x: u32) -> u32 {
        x ^ (key >> 32) as u32
    }
    type Block = Vec<u32>;
    fn block(keys: &[u64]) -> Vec<u32> {
        keys.iter().map(|k| (k >> 32) as u32).collect()
    }
    #[inline(always)]
    fn apply32_points(block: &Vec<u32>, xs: &mut [u32]) {
        for p in xs.chunks_exact_mut(block.len()) {
            for (x, &e) in p.iter_mut().zip(block) {
                *x ^= e;
            }
        }
    }
    fn apply_digits(key: &u64, field: Field, y: &mut [Digit]) {
        for (k, d) in y.iter_mut().enumerate() {
            *d = field.add(*d, shift_digit(*key, field, k));
        }
    }
}

/// [`owen_hash32`]'s constant odd multiplier (its vector kernels share it).
const OWEN_ODD: u32 = 0x2c1b_3c6d;
/// [`owen_hash32`]'s constant even multiplier, of its last `x ^= x * even`.
const OWEN_EVEN: u32 = 0xb82f_1e52;

/// The 32-digit nested hash on a bit-reversed coordinate (digit 0 in bit
/// 0): each step changes bit k by a function of bits 0..k only (adding,
/// multiplying by an odd number, `x ^= x * even`). `a` and `b` are the two
/// halves of the key; the seed enters through both additions and both
/// even multipliers, which is what makes the flips of different prefixes
/// independent (with constant even multipliers, as in the first hashes of
/// this kind, flips of some prefix pairs agree 58 % of the time).
#[inline(always)]
fn owen_hash32(v: u32, a: u32, b: u32) -> u32 {
    let mut x = v.wrapping_add(a);
    x ^= x.wrapping_mul(b & !1);
    x = x.wrapping_mul(OWEN_ODD);
    x = x.wrapping_add(b.rotate_left(13));
    x ^= x.wrapping_mul(a.rotate_left(7) & !1);
    x ^= x.wrapping_mul(OWEN_EVEN);
    x
}

/// [`Owen`]'s four-lane hash in vector registers: the same steps as the
/// portable lanes, so the same values (tested in `tests/scramble.rs`
/// against the coordinate-by-coordinate path whatever the build). Three
/// kernels: SSE2 (every x86-64: each 32-bit multiply is two 32 x 32 -> 64
/// multiplies of the even and odd lanes, the bit reversal five
/// shift-and-mask swaps); SSE4.1 with SSSE3 (`pmulld`, and the reversal
/// by a byte shuffle and nibble lookups); and that one with AVX-512F, DQ
/// and VL, which draws keys from salts with the four SplitMix64 hashes in
/// one register (`vpmullq`) and converts to `f32` inside the call. A build
/// that targets a kernel's features uses it inline; any other build picks
/// the best one the CPU has at run time (detected once, then one load and
/// one compare a call), at the price of a call that is not inlined. All
/// three give the same bits.
///
/// The kernels that are called, not inlined, are `extern "C"`: the C
/// calling convention passes `__m128i` operands and the result in `xmm`
/// registers, where the Rust one passes them through memory, which puts a
/// store and a load on both ends of every call (measured in
/// BENCHMARKS.md). They are never called from C, so the lint on types
/// that are not FFI-safe does not apply.
#[cfg(target_arch = "x86_64")]
#[allow(improper_ctypes_definitions)]
mod owen_sse {
    use std::arch::x86_64::*;

    use std::sync::atomic::{AtomicU8, Ordering};

    /// What the build targets: SSE4.1 and SSSE3 ...
    const BUILT_V2: bool = cfg!(all(target_feature = "sse4.1", target_feature = "ssse3"));
    /// ... and AVX-512F, DQ and VL with them.
    const BUILT_V4: bool = BUILT_V2
        && cfg!(all(
            target_feature = "avx512f",
            target_feature = "avx512dq",
            target_feature = "avx512vl"
        ));

    /// The kernels this CPU runs, detected on the first call: 1 for the
    /// SSE4.1 + SSSE3 hash, 2 for that with the keys drawn by AVX-512F,
    /// DQ and VL, 0 for neither. One load and one compare a call, where
    /// `is_x86_feature_detected!` for five features takes five of each.
    #[inline(always)]
    fn level() -> u8 {
        match LEVEL.load(Ordering::Relaxed) {
            u8::MAX => detect(),
            l => l,
        }
    }

    /// [`level`]'s value, `u8::MAX` until the first call has detected it.
    static LEVEL: AtomicU8 = AtomicU8::new(u8::MAX);

    #[cold]
    #[inline(never)]
    fn detect() -> u8 {
        let v2 = std::is_x86_feature_detected!("sse4.1") && std::is_x86_feature_detected!("ssse3");
        let v4 = v2
            && std::is_x86_feature_detected!("avx512f")
            && std::is_x86_feature_detected!("avx512dq")
            && std::is_x86_feature_detected!("avx512vl");
        let l = v2 as u8 + v4 as u8;
        LEVEL.store(l, Ordering::Relaxed);
        l
    }

    /// Whether this CPU runs the SSE4.1 + SSSE3 kernel.
    #[inline(always)]
    fn v2() -> bool {
        BUILT_V2 || level() >= 1
    }

    /// Whether the AVX-512F, DQ and VL kernel runs (`vpmullq`, the 64-bit
    /// multiply of four lanes, `vpmovqd` and `vcvtudq2pd`, with the
    /// SSE4.1 and SSSE3 hash): inline in a build that targets them, and
    /// picked at run time only by a build that calls the SSE4.1 kernel
    /// too. A build
    /// that inlines the SSE4.1 kernel keeps it, because there a call to
    /// this one costs more than it saves (x86-64-v3 build, keyed: 1.6 ns
    /// a coordinate against 1.0-1.2 inline; BENCHMARKS.md).
    #[inline(always)]
    fn v4() -> bool {
        BUILT_V4 || (!BUILT_V2 && level() >= 2)
    }

    /// The four lanes of `x` hashed with keys `k`, as `u32` values.
    #[inline(always)]
    pub(super) fn u32x4(k: &[u64; 4], x: [u32; 4]) -> [u32; 4] {
        to_u32(hashed(k, x))
    }

    /// The four lanes of `x` hashed with keys `k`, as `f32` values (see
    /// [`to_f32`]).
    #[inline(always)]
    pub(super) fn f32x4(k: &[u64; 4], x: [u32; 4]) -> [f32; 4] {
        if v4() {
            let (a, b, x) = operands(k, x);
            // SAFETY: the CPU has the kernel's features (checked just above).
            f32_bits(unsafe { hash_v4_f32(a, b, x) })
        } else {
            to_f32(hashed(k, x))
        }
    }

    /// [`u32x4`] with the keys drawn from salts (see
    /// [`Scrambler::apply32_x4_salted`]).
    #[inline(always)]
    pub(super) fn u32x4_salted(seed: u64, s: &[u64; 4], x: [u32; 4]) -> [u32; 4] {
        to_u32(hashed_salted(seed, s, x))
    }

    /// [`f32x4`] with the keys drawn from salts.
    #[inline(always)]
    pub(super) fn f32x4_salted(seed: u64, s: &[u64; 4], x: [u32; 4]) -> [f32; 4] {
        if v4() {
            // SAFETY: the CPU has the kernel's features (checked just above).
            f32_bits(unsafe { salted_v4::<true>(seed, s, lanes(x)) })
        } else {
            to_f32(hashed_salted(seed, s, x))
        }
    }

    /// The hash of keys drawn from salts, by the kernel this CPU runs:
    /// with SSE4.1 the keys are drawn inside the kernel's call, so the
    /// four hashes enter it as the seed and the salts, in general
    /// registers.
    #[inline(always)]
    fn hashed_salted(seed: u64, s: &[u64; 4], x: [u32; 4]) -> __m128i {
        let xv = lanes(x);
        if v4() {
            // SAFETY: the CPU has AVX-512F, DQ and VL, SSE4.1 and SSSE3
            // (checked just above).
            unsafe { salted_v4::<false>(seed, s, xv) }
        } else if v2() {
            // SAFETY: the CPU has SSE4.1 and SSSE3 (checked just above).
            unsafe { salted_v2(seed, s[0], s[1], s[2], s[3], xv) }
        } else {
            let (a, b) = key_halves(&super::salted_hashes(seed, s));
            // SAFETY: the SSE2 kernel needs nothing beyond the baseline.
            unsafe { hash::<false>(a, b, xv) }
        }
    }

    /// [`salted_v2`] with the four [`mix64`](super::mix64) hashes in one
    /// 256-bit register: two `vpmullq` for the four keys, where the
    /// general registers take eight 64-bit multiplies. With `F32` the
    /// lanes come back as the bits of their `f32` values ([`to_f32_v4`]).
    #[target_feature(enable = "avx512f,avx512dq,avx512vl,sse4.1,ssse3")]
    #[inline]
    extern "C" fn salted_v4<const F32: bool>(seed: u64, s: &[u64; 4], x: __m128i) -> __m128i {
        // SAFETY: this function runs only where its features are; `s` is
        // 32 readable bytes and the load is unaligned.
        unsafe {
            let c = |v: u64| _mm256_set1_epi64x(v as i64);
            let salts = _mm256_loadu_si256(s.as_ptr().cast());
            // mix64 of the four lanes, step by step.
            let mut z = _mm256_add_epi64(salts, c(seed.wrapping_add(super::MIX_GAMMA)));
            z = _mm256_xor_si256(z, _mm256_srli_epi64::<30>(z));
            z = _mm256_mullo_epi64(z, c(super::MIX_M1));
            z = _mm256_xor_si256(z, _mm256_srli_epi64::<27>(z));
            z = _mm256_mullo_epi64(z, c(super::MIX_M2));
            z = _mm256_xor_si256(z, _mm256_srli_epi64::<31>(z));
            let a = _mm256_cvtepi64_epi32(z);
            let b = _mm256_cvtepi64_epi32(_mm256_srli_epi64::<32>(z));
            let v = hash::<true>(a, b, x);
            if F32 { to_f32_v4(v) } else { v }
        }
    }

    /// The SSE4.1 kernel with the lanes converted to `f32` inside the
    /// call ([`to_f32_v4`]), where the caller would convert them with
    /// SSE2 after it.
    #[target_feature(enable = "avx512f,avx512vl,sse4.1,ssse3")]
    #[inline]
    extern "C" fn hash_v4_f32(a: __m128i, b: __m128i, x: __m128i) -> __m128i {
        // SAFETY: this function runs only where its features are.
        unsafe { to_f32_v4(hash::<true>(a, b, x)) }
    }

    /// The four lanes as the bits of the `f32` values [`to_f32`] makes:
    /// each exactly as an `f64` (`vcvtudq2pd`), times 2^-32 (exact), the
    /// mantissa cut to its top 24 bits, then to `f32` (exact, so no
    /// rounding).
    ///
    /// # Safety
    /// The CPU must have AVX-512F and VL.
    #[inline(always)]
    unsafe fn to_f32_v4(v: __m128i) -> __m128i {
        // SAFETY: the caller guarantees the features.
        unsafe {
            let scale = _mm256_set1_pd(f64::from_bits(0x3df0_0000_0000_0000)); // 2^-32
            let keep = _mm256_castsi256_pd(_mm256_set1_epi64x(KEEP_24_BITS));
            let exact = _mm256_and_pd(_mm256_mul_pd(_mm256_cvtepu32_pd(v), scale), keep);
            _mm_castps_si128(_mm256_cvtpd_ps(exact))
        }
    }

    /// The four `f32` values whose bits the lanes hold.
    #[inline(always)]
    fn f32_bits(v: __m128i) -> [f32; 4] {
        to_u32(v).map(f32::from_bits)
    }

    #[target_feature(enable = "sse4.1,ssse3")]
    #[inline]
    extern "C" fn salted_v2(seed: u64, s0: u64, s1: u64, s2: u64, s3: u64, x: __m128i) -> __m128i {
        let (a, b) = key_halves(&super::salted_hashes(seed, &[s0, s1, s2, s3]));
        // SAFETY: this function runs only where SSE4.1 and SSSE3 are.
        unsafe { hash::<true>(a, b, x) }
    }

    /// The kernels' operands: the low and the high halves of the four
    /// keys, and the four lanes, each in a register. They enter the
    /// kernels as registers, not arrays: four 4-byte stores read back by
    /// one 16-byte load would stall the call on store forwarding
    /// (measured: 2x slower).
    #[inline(always)]
    fn operands(k: &[u64; 4], x: [u32; 4]) -> (__m128i, __m128i, __m128i) {
        let (a, b) = key_halves(k);
        (a, b, lanes(x))
    }

    /// The low and the high halves of the four keys, each in a register.
    #[inline(always)]
    fn key_halves(k: &[u64; 4]) -> (__m128i, __m128i) {
        // SAFETY: SSE2 is the x86-64 baseline.
        unsafe {
            let lo = _mm_castsi128_ps(_mm_set_epi64x(k[1] as i64, k[0] as i64));
            let hi = _mm_castsi128_ps(_mm_set_epi64x(k[3] as i64, k[2] as i64));
            (
                _mm_castps_si128(_mm_shuffle_ps::<0b10_00_10_00>(lo, hi)),
                _mm_castps_si128(_mm_shuffle_ps::<0b11_01_11_01>(lo, hi)),
            )
        }
    }

    /// The four lanes in a register.
    #[inline(always)]
    fn lanes(x: [u32; 4]) -> __m128i {
        // SAFETY: SSE2 is the x86-64 baseline.
        unsafe { _mm_set_epi32(x[3] as i32, x[2] as i32, x[1] as i32, x[0] as i32) }
    }

    /// The hash in a register, by the kernel this CPU runs.
    #[inline(always)]
    fn hashed(k: &[u64; 4], x: [u32; 4]) -> __m128i {
        let (a, b, x) = operands(k, x);
        if v2() {
            // SAFETY: the CPU has SSE4.1 and SSSE3 (checked just above).
            unsafe { hash_v2(a, b, x) }
        } else {
            // SAFETY: the SSE2 kernel needs nothing beyond the baseline.
            unsafe { hash::<false>(a, b, x) }
        }
    }

    #[target_feature(enable = "sse4.1,ssse3")]
    #[inline]
    extern "C" fn hash_v2(a: __m128i, b: __m128i, x: __m128i) -> __m128i {
        // SAFETY: this function runs only where SSE4.1 and SSSE3 are.
        unsafe { hash::<true>(a, b, x) }
    }

    /// The hash of four lanes, bits reversed back; `V2` selects the
    /// SSE4.1 + SSSE3 instructions.
    ///
    /// # Safety
    /// With `V2`, the CPU must have SSE4.1 and SSSE3 (with `V2` it is
    /// called from `hash_v2` only, which is compiled with them, so the
    /// intrinsics inline there).
    #[inline(always)]
    unsafe fn hash<const V2: bool>(a: __m128i, b: __m128i, x: __m128i) -> __m128i {
        // SAFETY: SSE2 is the x86-64 baseline; `pmulld` and `pshufb` run
        // only with `V2`, which the caller guarantees.
        unsafe {
            let c = |v: u32| _mm_set1_epi32(v as i32);
            let mul = |u: __m128i, w: __m128i| {
                if V2 {
                    _mm_mullo_epi32(u, w)
                } else {
                    let even = _mm_mul_epu32(u, w);
                    let odd = _mm_mul_epu32(_mm_srli_epi64::<32>(u), _mm_srli_epi64::<32>(w));
                    _mm_unpacklo_epi32(
                        _mm_shuffle_epi32::<0b00_00_10_00>(even),
                        _mm_shuffle_epi32::<0b00_00_10_00>(odd),
                    )
                }
            };
            let rotl = |v: __m128i, k: i32| match k {
                13 => _mm_or_si128(_mm_slli_epi32::<13>(v), _mm_srli_epi32::<19>(v)),
                _ => _mm_or_si128(_mm_slli_epi32::<7>(v), _mm_srli_epi32::<25>(v)),
            };
            let even = c(!1);
            let mut v = _mm_add_epi32(x, a);
            v = _mm_xor_si128(v, mul(v, _mm_and_si128(b, even)));
            v = mul(v, c(super::OWEN_ODD));
            v = _mm_add_epi32(v, rotl(b, 13));
            v = _mm_xor_si128(v, mul(v, _mm_and_si128(rotl(a, 7), even)));
            v = _mm_xor_si128(v, mul(v, c(super::OWEN_EVEN)));
            if V2 {
                reverse_ssse3(v)
            } else {
                reverse_sse2(v)
            }
        }
    }

    /// The bits of each lane reversed: bytes by a shuffle, bits within a
    /// byte by two nibble lookups.
    ///
    /// # Safety
    /// The CPU must have SSSE3.
    #[inline(always)]
    unsafe fn reverse_ssse3(v: __m128i) -> __m128i {
        // SAFETY: the caller guarantees SSSE3.
        unsafe {
            let bytes = _mm_set_epi8(12, 13, 14, 15, 8, 9, 10, 11, 4, 5, 6, 7, 0, 1, 2, 3);
            let v = _mm_shuffle_epi8(v, bytes);
            let rev = _mm_set_epi8(15, 7, 11, 3, 13, 5, 9, 1, 14, 6, 10, 2, 12, 4, 8, 0);
            let low = _mm_set1_epi32(0x0f0f_0f0f);
            let lo = _mm_shuffle_epi8(rev, _mm_and_si128(v, low));
            let hi = _mm_shuffle_epi8(rev, _mm_and_si128(_mm_srli_epi32::<4>(v), low));
            _mm_or_si128(_mm_slli_epi32::<4>(lo), hi)
        }
    }

    /// The bits of each lane reversed: halves, bytes, nibbles, pairs,
    /// single bits.
    #[inline(always)]
    fn reverse_sse2(v: __m128i) -> __m128i {
        // SAFETY: SSE2 is the x86-64 baseline.
        unsafe {
            let swap = |v: __m128i, mask: u32, k: i32| {
                let m = _mm_set1_epi32(mask as i32);
                let (hi, lo) = match k {
                    8 => (
                        _mm_srli_epi32::<8>(v),
                        _mm_slli_epi32::<8>(_mm_and_si128(v, m)),
                    ),
                    4 => (
                        _mm_srli_epi32::<4>(v),
                        _mm_slli_epi32::<4>(_mm_and_si128(v, m)),
                    ),
                    2 => (
                        _mm_srli_epi32::<2>(v),
                        _mm_slli_epi32::<2>(_mm_and_si128(v, m)),
                    ),
                    _ => (
                        _mm_srli_epi32::<1>(v),
                        _mm_slli_epi32::<1>(_mm_and_si128(v, m)),
                    ),
                };
                _mm_or_si128(_mm_and_si128(hi, m), lo)
            };
            let v = _mm_or_si128(_mm_srli_epi32::<16>(v), _mm_slli_epi32::<16>(v));
            let v = swap(v, 0x00ff_00ff, 8);
            let v = swap(v, 0x0f0f_0f0f, 4);
            let v = swap(v, 0x3333_3333, 2);
            swap(v, 0x5555_5555, 1)
        }
    }

    /// The four lanes.
    #[inline(always)]
    fn to_u32(v: __m128i) -> [u32; 4] {
        let mut out = [0u32; 4];
        // SAFETY: `out` is 16 writable bytes; the store is unaligned.
        unsafe { _mm_storeu_si128(out.as_mut_ptr().cast(), v) };
        out
    }

    /// [`KEEP_F32_BITS`](super::super::convert::KEEP_F32_BITS) as the
    /// vector intrinsics take it.
    const KEEP_24_BITS: i64 = super::super::convert::KEEP_F32_BITS as i64;

    /// The four lanes as [`u32_to_f32`](crate::points::u32_to_f32) makes
    /// them: each lane exactly as an `f64` scaled by 2^-32 (`2^20 + x ·
    /// 2^-32` by its bits, x the low half of the mantissa, less `2^20`:
    /// both steps exact), the mantissa bits below the top 24 cleared (so
    /// the `f32` conversion cannot round).
    #[inline(always)]
    fn to_f32(v: __m128i) -> [f32; 4] {
        // SAFETY: SSE2 is the x86-64 baseline; `out` is 16 writable bytes
        // and the store is unaligned.
        unsafe {
            let magic = _mm_set1_epi32(0x4130_0000);
            let two20 = _mm_set1_pd(1_048_576.0);
            let keep = _mm_castsi128_pd(_mm_set1_epi64x(KEEP_24_BITS));
            let exact = |w: __m128i| _mm_and_pd(_mm_sub_pd(_mm_castsi128_pd(w), two20), keep);
            let lo = _mm_cvtpd_ps(exact(_mm_unpacklo_epi32(v, magic)));
            let hi = _mm_cvtpd_ps(exact(_mm_unpackhi_epi32(v, magic)));
            let mut out = [0f32; 4];
            _mm_storeu_ps(out.as_mut_ptr(), _mm_movelh_ps(lo, hi));
            out
        }
    }

    #[cfg(test)]
    mod tests {
        use super::*;
        use crate::points::randomize::{mix64, owen_hash32};
        use crate::points::u32_to_f32;

        /// Every kernel against the portable lanes, and whichever one the
        /// dispatch picks on this CPU: the SSE2 one always, the SSE4.1 +
        /// SSSE3 one where the CPU has it (every x86-64-v2 machine, CI's
        /// included), the AVX-512 ones where the CPU has AVX-512F, DQ and
        /// VL, whatever the build targets.
        #[test]
        fn every_kernel_equals_the_portable_hash() {
            let level = detect();
            let (has_v2, has_v4) = (level >= 1, level == 2);
            let mut z = 7u64;
            for _ in 0..20_000 {
                let k: [u64; 4] = std::array::from_fn(|_| {
                    z = mix64(z);
                    z
                });
                let x: [u32; 4] = std::array::from_fn(|l| (mix64(z ^ l as u64) >> 17) as u32);
                let want: [u32; 4] = std::array::from_fn(|l| {
                    owen_hash32(x[l], k[l] as u32, (k[l] >> 32) as u32).reverse_bits()
                });
                let (a, b, xv) = operands(&k, x);
                // SAFETY: the SSE2 kernel needs nothing beyond the baseline.
                assert_eq!(
                    to_u32(unsafe { hash::<false>(a, b, xv) }),
                    want,
                    "SSE2 kernel"
                );
                if has_v2 {
                    // SAFETY: checked just above.
                    assert_eq!(to_u32(unsafe { hash_v2(a, b, xv) }), want, "SSE4.1 kernel");
                }
                assert_eq!(u32x4(&k, x), want, "dispatch");
                assert_eq!(f32x4(&k, x), want.map(u32_to_f32), "f32 conversion");
                // Keys drawn inside the call, from a seed and four salts.
                let seed = z.rotate_left(17);
                let salts = k.map(|k| k ^ 0x5555);
                let keys = salts.map(|s| mix64(seed.wrapping_add(s)));
                let want = u32x4(&keys, x);
                assert_eq!(u32x4_salted(seed, &salts, x), want, "salted dispatch");
                assert_eq!(f32x4_salted(seed, &salts, x), want.map(u32_to_f32));
                if has_v2 {
                    let (s0, s1, s2, s3) = (salts[0], salts[1], salts[2], salts[3]);
                    // SAFETY: checked above.
                    let v = unsafe { salted_v2(seed, s0, s1, s2, s3, lanes(x)) };
                    assert_eq!(to_u32(v), want, "salted SSE4.1 kernel");
                }
                if has_v4 {
                    // SAFETY: checked above.
                    let v = unsafe { salted_v4::<false>(seed, &salts, lanes(x)) };
                    assert_eq!(to_u32(v), want, "salted AVX-512 kernel");
                    // SAFETY: checked above.
                    let v = unsafe { salted_v4::<true>(seed, &salts, lanes(x)) };
                    assert_eq!(f32_bits(v), want.map(u32_to_f32), "salted AVX-512, f32");
                    let (a, b, xv) = operands(&k, x);
                    // SAFETY: checked above.
                    let v = unsafe { hash_v4_f32(a, b, xv) };
                    let want = u32x4(&k, x).map(u32_to_f32);
                    assert_eq!(f32_bits(v), want, "keyed AVX-512 kernel, f32");
                }
            }
        }
    }
}

/// Four lanes of one step (the portable path, off x86-64).
#[cfg(not(target_arch = "x86_64"))]
#[inline(always)]
fn lanes(f: impl Fn(usize) -> u32) -> [u32; 4] {
    [f(0), f(1), f(2), f(3)]
}

/// [`Owen`]'s keys for a fill, the parts of each key precomputed per
/// dimension (structure of arrays, for vector code).
#[derive(Debug)]
pub struct OwenBlock {
    add: Vec<u32>,
    mul: Vec<u32>,
    add2: Vec<u32>,
    mul2: Vec<u32>,
}

/// Owen scrambling: in base 2 a nested hash (fast; its quality is stated in
/// the module documentation), in other bases the exact nested uniform
/// scramble of [`OwenExact`]. The key is one 64-bit hash of
/// `(seed, dim)`.
#[derive(Clone, Copy, Debug, Default)]
pub struct Owen;

impl Owen {
    /// The key of the digits 32..64 below the 32 digits `hi` (in their
    /// original order).
    #[inline(always)]
    fn low_key(key: u64, hi: u32) -> u64 {
        mix64(key ^ ((hi as u64) << 1 | 1).wrapping_mul(0xa076_1d64_78bd_642f))
    }
}

/// [`Owen::apply64`] of whole points of a base-2 net with at most 32
/// rows (so digits 32..63 of every input are 0): `plain` holds the
/// unscrambled 32-digit values, points of `keys.len()` coordinates, and
/// `out` receives [`PointValue::from_halves`](super::PointValue::from_halves)
/// of each scrambled 64-digit fraction — exactly `from_fraction(apply64(key,
/// x << 32))`, in a loop the compiler vectorizes (compiled for AVX2 where
/// the processor has it).
pub(crate) fn owen_wide<T: super::PointValue>(keys: &[u64], plain: &[u32], out: &mut [T]) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::is_x86_feature_detected!("avx2") {
            // f64 values by the hand-written kernels: whole groups of
            // sixteen points by the AVX-512 one where the processor has
            // it, then groups of eight by the AVX2 one; the rest by the
            // compiler's vectors.
            let mut done = 0;
            if let Some(o) = T::as_f64(out) {
                if owen_wide_x86::has_avx512() {
                    // SAFETY: the processor has the kernel's features,
                    // checked by `has_avx512`.
                    done = unsafe { owen_wide_x86::f64_points_512(keys, plain, o) };
                }
                // SAFETY: the processor has AVX2, checked above.
                done += unsafe { owen_wide_x86::f64_points(keys, &plain[done..], &mut o[done..]) };
            }
            // SAFETY: the processor has AVX2, checked above.
            unsafe { owen_wide_avx2(keys, &plain[done..], &mut out[done..]) };
            return;
        }
    }
    owen_wide_body(keys, plain, out)
}

/// [`owen_wide`]'s AVX2 kernel for `f64` values, eight coordinates at a
/// time in vector registers: the steps of `owen_hash32`, [`mix64`] (its
/// 64-bit multiplies as three 32 x 32 -> 64 ones) and the exact conversion
/// of [`PointValue::from_halves`](super::PointValue::from_halves), lane by
/// lane, so the same values (tested in `tests/scramble.rs` against the
/// stream).
#[cfg(target_arch = "x86_64")]
mod owen_wide_x86 {
    use super::{MIX_GAMMA, MIX_M1, MIX_M2, OWEN_EVEN, OWEN_ODD};
    use std::arch::x86_64::*;

    /// Fill whole groups of eight points of `out` (points of `keys.len()`
    /// coordinates); returns how many values it wrote (the rest is left to
    /// the caller).
    ///
    /// # Safety
    /// The processor must have AVX2.
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn f64_points(keys: &[u64], plain: &[u32], out: &mut [f64]) -> usize {
        let s = keys.len();
        let group = 8 * s;
        let groups = out.len().min(plain.len()) / group;
        if groups == 0 {
            return 0;
        }
        let KeyParts { a, m, a2, m2, k } = KeyParts::new(keys, 8);
        // SAFETY: every load and store below is within `plain`, `out` and
        // the key arrays (groups * group values, in steps of 8 inside a
        // group of 8 * s).
        unsafe {
            for g in 0..groups {
                let base = g * group;
                let mut i = 0;
                while i < group {
                    let x = _mm256_loadu_si256(plain.as_ptr().add(base + i).cast());
                    let keys = Keys {
                        a: _mm256_loadu_si256(a.as_ptr().add(i).cast()),
                        m: _mm256_loadu_si256(m.as_ptr().add(i).cast()),
                        a2: _mm256_loadu_si256(a2.as_ptr().add(i).cast()),
                        m2: _mm256_loadu_si256(m2.as_ptr().add(i).cast()),
                        k0: _mm256_loadu_si256(k.as_ptr().add(i).cast()),
                        k1: _mm256_loadu_si256(k.as_ptr().add(i + 4).cast()),
                    };
                    let (v0, v1) = eight(x, &keys);
                    _mm256_storeu_pd(out.as_mut_ptr().add(base + i), v0);
                    _mm256_storeu_pd(out.as_mut_ptr().add(base + i + 4), v1);
                    i += 8;
                }
            }
        }
        groups * group
    }

    /// Each coordinate's key parts (those of `owen_hash32`, and the whole
    /// key) for `points` points, in the order of the values.
    struct KeyParts {
        a: Vec<u32>,
        m: Vec<u32>,
        a2: Vec<u32>,
        m2: Vec<u32>,
        k: Vec<u64>,
    }

    impl KeyParts {
        fn new(keys: &[u64], points: usize) -> Self {
            let len = points * keys.len();
            let mut p = KeyParts {
                a: Vec::with_capacity(len),
                m: Vec::with_capacity(len),
                a2: Vec::with_capacity(len),
                m2: Vec::with_capacity(len),
                k: Vec::with_capacity(len),
            };
            for _ in 0..points {
                for &key in keys {
                    let (ka, kb) = (key as u32, (key >> 32) as u32);
                    p.a.push(ka);
                    p.m.push(kb & !1);
                    p.a2.push(kb.rotate_left(13));
                    p.m2.push(ka.rotate_left(7) & !1);
                    p.k.push(key);
                }
            }
            p
        }
    }

    /// Whether the processor runs [`f64_points_512`].
    pub(super) fn has_avx512() -> bool {
        std::is_x86_feature_detected!("avx512f")
            && std::is_x86_feature_detected!("avx512bw")
            && std::is_x86_feature_detected!("avx512cd")
            && std::is_x86_feature_detected!("avx512dq")
            && std::is_x86_feature_detected!("gfni")
    }

    /// [`f64_points`] sixteen coordinates at a time in 512-bit registers,
    /// whole groups of sixteen points: the bit reversal by one GF(2)
    /// affine map of each byte (`vgf2p8affineqb`) and a byte shuffle, the
    /// 64-bit multiplies of [`mix64`](super::mix64) as they are
    /// (`vpmullq`), and the exact conversion with the digit count of `hi`
    /// from `vplzcntd`. The same values (tested against the stream in
    /// `tests/scramble.rs` on a processor that has these features).
    ///
    /// # Safety
    /// The processor must have AVX-512F, BW, CD, DQ and GFNI
    /// ([`has_avx512`]).
    #[target_feature(enable = "avx512f,avx512bw,avx512cd,avx512dq,gfni")]
    pub(super) unsafe fn f64_points_512(keys: &[u64], plain: &[u32], out: &mut [f64]) -> usize {
        let s = keys.len();
        let group = 16 * s;
        let groups = out.len().min(plain.len()) / group;
        if groups == 0 {
            return 0;
        }
        let p = KeyParts::new(keys, 16);
        // SAFETY: every load and store below is within `plain`, `out` and
        // the key arrays (groups * group values, in steps of 16 inside a
        // group of 16 * s).
        unsafe {
            for g in 0..groups {
                let base = g * group;
                let mut i = 0;
                while i < group {
                    let x = _mm512_loadu_si512(plain.as_ptr().add(base + i).cast());
                    let load = |v: &[u32]| _mm512_loadu_si512(v.as_ptr().add(i).cast());
                    let hi = reverse_512(hash_512(
                        reverse_512(x),
                        load(&p.a),
                        load(&p.m),
                        load(&p.a2),
                        load(&p.m2),
                    ));
                    let x0 = _mm512_cvtepu32_epi64(_mm512_castsi512_si256(x));
                    let x1 = _mm512_cvtepu32_epi64(_mm512_extracti64x4_epi64::<1>(x));
                    let l0 = low_key_512(_mm512_loadu_si512(p.k.as_ptr().add(i).cast()), x0);
                    let l1 = low_key_512(_mm512_loadu_si512(p.k.as_ptr().add(i + 8).cast()), x1);
                    // The low and high halves of the sixteen low keys, in
                    // order.
                    let even = _mm512_setr_epi32(
                        0, 2, 4, 6, 8, 10, 12, 14, 16, 18, 20, 22, 24, 26, 28, 30,
                    );
                    let la = _mm512_permutex2var_epi32(l0, even, l1);
                    let lb = _mm512_permutex2var_epi32(
                        l0,
                        _mm512_add_epi32(even, _mm512_set1_epi32(1)),
                        l1,
                    );
                    let not1 = _mm512_set1_epi32(!1);
                    let lo = reverse_512(hash_512(
                        _mm512_setzero_si512(),
                        la,
                        _mm512_and_si512(lb, not1),
                        _mm512_rol_epi32::<13>(lb),
                        _mm512_and_si512(_mm512_rol_epi32::<7>(la), not1),
                    ));
                    // PointValue::from_halves: of `lo`, the bits that fit
                    // below the b significant bits of `hi` (b - 21 dropped).
                    let drop = _mm512_max_epi32(
                        _mm512_sub_epi32(_mm512_set1_epi32(11), _mm512_lzcnt_epi32(hi)),
                        _mm512_setzero_si512(),
                    );
                    let kept = _mm512_and_si512(lo, _mm512_sllv_epi32(_mm512_set1_epi32(-1), drop));
                    let value = |h: __m256i, k: __m256i| {
                        _mm512_add_pd(
                            _mm512_mul_pd(
                                _mm512_cvtepu32_pd(h),
                                _mm512_set1_pd(f64::from_bits(0x3df0_0000_0000_0000)),
                            ),
                            _mm512_mul_pd(
                                _mm512_cvtepu32_pd(k),
                                _mm512_set1_pd(f64::from_bits(0x3bf0_0000_0000_0000)),
                            ),
                        )
                    };
                    let o = out.as_mut_ptr().add(base + i);
                    _mm512_storeu_pd(
                        o,
                        value(_mm512_castsi512_si256(hi), _mm512_castsi512_si256(kept)),
                    );
                    _mm512_storeu_pd(
                        o.add(8),
                        value(
                            _mm512_extracti64x4_epi64::<1>(hi),
                            _mm512_extracti64x4_epi64::<1>(kept),
                        ),
                    );
                    i += 16;
                }
            }
        }
        groups * group
    }

    /// Bits reversed in each 32-bit lane: each byte's by the GF(2) matrix
    /// that maps bit i to bit 7 - i, then the bytes of each lane reversed.
    #[inline]
    #[target_feature(enable = "avx512f,avx512bw,gfni")]
    fn reverse_512(v: __m512i) -> __m512i {
        let bits = _mm512_gf2p8affine_epi64_epi8::<0>(
            v,
            _mm512_set1_epi64(0x8040_2010_0804_0201u64 as i64),
        );
        let bytes = _mm512_broadcast_i32x4(_mm_set_epi32(
            0x0c0d_0e0f,
            0x0809_0a0b,
            0x0405_0607,
            0x0001_0203,
        ));
        _mm512_shuffle_epi8(bits, bytes)
    }

    /// [`hash`] in sixteen lanes.
    #[inline]
    #[target_feature(enable = "avx512f")]
    fn hash_512(v: __m512i, a: __m512i, m: __m512i, a2: __m512i, m2: __m512i) -> __m512i {
        let mut x = _mm512_add_epi32(v, a);
        x = _mm512_xor_si512(x, _mm512_mullo_epi32(x, m));
        x = _mm512_mullo_epi32(x, _mm512_set1_epi32(OWEN_ODD as i32));
        x = _mm512_add_epi32(x, a2);
        x = _mm512_xor_si512(x, _mm512_mullo_epi32(x, m2));
        _mm512_xor_si512(
            x,
            _mm512_mullo_epi32(x, _mm512_set1_epi32(OWEN_EVEN as i32)),
        )
    }

    /// [`low_key`] in eight 64-bit lanes, [`mix64`](super::mix64)'s
    /// multiplies as they are.
    #[inline]
    #[target_feature(enable = "avx512f,avx512dq")]
    fn low_key_512(key: __m512i, hi: __m512i) -> __m512i {
        let mul = |a: __m512i, c: u64| _mm512_mullo_epi64(a, _mm512_set1_epi64(c as i64));
        let t = _mm512_or_si512(_mm512_slli_epi64::<1>(hi), _mm512_set1_epi64(1));
        let z = _mm512_xor_si512(key, mul(t, 0xa076_1d64_78bd_642f));
        let z = _mm512_add_epi64(z, _mm512_set1_epi64(MIX_GAMMA as i64));
        let z = mul(_mm512_xor_si512(z, _mm512_srli_epi64::<30>(z)), MIX_M1);
        let z = mul(_mm512_xor_si512(z, _mm512_srli_epi64::<27>(z)), MIX_M2);
        _mm512_xor_si512(z, _mm512_srli_epi64::<31>(z))
    }

    struct Keys {
        a: __m256i,
        m: __m256i,
        a2: __m256i,
        m2: __m256i,
        k0: __m256i,
        k1: __m256i,
    }

    #[inline]
    #[target_feature(enable = "avx2")]
    fn rotl<const L: i32, const R: i32>(v: __m256i) -> __m256i {
        _mm256_or_si256(_mm256_slli_epi32::<L>(v), _mm256_srli_epi32::<R>(v))
    }

    /// Bits reversed in each 32-bit lane.
    #[inline]
    #[target_feature(enable = "avx2")]
    fn reverse(v: __m256i) -> __m256i {
        let bytes = _mm256_setr_epi8(
            3, 2, 1, 0, 7, 6, 5, 4, 11, 10, 9, 8, 15, 14, 13, 12, 3, 2, 1, 0, 7, 6, 5, 4, 11, 10,
            9, 8, 15, 14, 13, 12,
        );
        let v = _mm256_shuffle_epi8(v, bytes);
        // Each nibble's bits reversed, the two nibbles swapped.
        let rev_lo = _mm256_setr_epi8(
            0x00,
            0x80u8 as i8,
            0x40,
            0xc0u8 as i8,
            0x20,
            0xa0u8 as i8,
            0x60,
            0xe0u8 as i8,
            0x10,
            0x90u8 as i8,
            0x50,
            0xd0u8 as i8,
            0x30,
            0xb0u8 as i8,
            0x70,
            0xf0u8 as i8,
            0x00,
            0x80u8 as i8,
            0x40,
            0xc0u8 as i8,
            0x20,
            0xa0u8 as i8,
            0x60,
            0xe0u8 as i8,
            0x10,
            0x90u8 as i8,
            0x50,
            0xd0u8 as i8,
            0x30,
            0xb0u8 as i8,
            0x70,
            0xf0u8 as i8,
        );
        let rev_hi = _mm256_setr_epi8(
            0x0, 0x8, 0x4, 0xc, 0x2, 0xa, 0x6, 0xe, 0x1, 0x9, 0x5, 0xd, 0x3, 0xb, 0x7, 0xf, 0x0,
            0x8, 0x4, 0xc, 0x2, 0xa, 0x6, 0xe, 0x1, 0x9, 0x5, 0xd, 0x3, 0xb, 0x7, 0xf,
        );
        let nib = _mm256_set1_epi8(0x0f);
        let lo = _mm256_and_si256(v, nib);
        let hi = _mm256_and_si256(_mm256_srli_epi16::<4>(v), nib);
        _mm256_or_si256(
            _mm256_shuffle_epi8(rev_lo, lo),
            _mm256_shuffle_epi8(rev_hi, hi),
        )
    }

    /// `owen_hash32(v, a, b)` with the key parts a, b & !1, rotl(b, 13),
    /// rotl(a, 7) & !1 given.
    #[inline]
    #[target_feature(enable = "avx2")]
    fn hash(v: __m256i, a: __m256i, m: __m256i, a2: __m256i, m2: __m256i) -> __m256i {
        let mut x = _mm256_add_epi32(v, a);
        x = _mm256_xor_si256(x, _mm256_mullo_epi32(x, m));
        x = _mm256_mullo_epi32(x, _mm256_set1_epi32(OWEN_ODD as i32));
        x = _mm256_add_epi32(x, a2);
        x = _mm256_xor_si256(x, _mm256_mullo_epi32(x, m2));
        _mm256_xor_si256(
            x,
            _mm256_mullo_epi32(x, _mm256_set1_epi32(OWEN_EVEN as i32)),
        )
    }

    /// The low 64 bits of `a * c` in each 64-bit lane.
    #[inline]
    #[target_feature(enable = "avx2")]
    fn mul64(a: __m256i, c: u64) -> __m256i {
        let c_lo = _mm256_set1_epi64x(c as i64);
        let c_hi = _mm256_set1_epi64x((c >> 32) as i64);
        let lo = _mm256_mul_epu32(a, c_lo);
        let cross = _mm256_add_epi64(
            _mm256_mul_epu32(_mm256_srli_epi64::<32>(a), c_lo),
            _mm256_mul_epu32(a, c_hi),
        );
        _mm256_add_epi64(lo, _mm256_slli_epi64::<32>(cross))
    }

    /// `mix64` in each 64-bit lane.
    #[inline]
    #[target_feature(enable = "avx2")]
    fn mix(z: __m256i) -> __m256i {
        let z = _mm256_add_epi64(z, _mm256_set1_epi64x(MIX_GAMMA as i64));
        let z = mul64(_mm256_xor_si256(z, _mm256_srli_epi64::<30>(z)), MIX_M1);
        let z = mul64(_mm256_xor_si256(z, _mm256_srli_epi64::<27>(z)), MIX_M2);
        _mm256_xor_si256(z, _mm256_srli_epi64::<31>(z))
    }

    /// `Owen::low_key(key, hi)` for four 64-bit lanes of `hi`.
    #[inline]
    #[target_feature(enable = "avx2")]
    fn low_key(key: __m256i, hi: __m256i) -> __m256i {
        let t = _mm256_or_si256(_mm256_slli_epi64::<1>(hi), _mm256_set1_epi64x(1));
        mix(_mm256_xor_si256(key, mul64(t, 0xa076_1d64_78bd_642f)))
    }

    /// The exact f64 of values below 2^52 in 64-bit lanes.
    #[inline]
    #[target_feature(enable = "avx2")]
    fn to_f64(v: __m256i) -> __m256d {
        let magic = _mm256_set1_epi64x(0x4330_0000_0000_0000);
        _mm256_sub_pd(
            _mm256_castsi256_pd(_mm256_or_si256(v, magic)),
            _mm256_castsi256_pd(magic),
        )
    }

    /// `PointValue::from_halves` for f64 in four 64-bit lanes.
    #[inline]
    #[target_feature(enable = "avx2")]
    fn halves(hi: __m256i, lo: __m256i) -> __m256d {
        let hf = to_f64(hi);
        // floor(log2 hi) - 20 (negative for hi < 2^21 and for 0): the low
        // bits of lo that do not fit.
        let e = _mm256_sub_epi64(
            _mm256_srli_epi64::<52>(_mm256_castpd_si256(hf)),
            _mm256_set1_epi64x(1023 + 20),
        );
        let drop = _mm256_and_si256(e, _mm256_cmpgt_epi64(e, _mm256_setzero_si256()));
        let ones = _mm256_set1_epi64x(0xffff_ffff);
        let mask = _mm256_and_si256(_mm256_sllv_epi64(ones, drop), ones);
        let kept = to_f64(_mm256_and_si256(lo, mask));
        _mm256_add_pd(
            _mm256_mul_pd(hf, _mm256_set1_pd(f64::from_bits(0x3df0_0000_0000_0000))),
            _mm256_mul_pd(kept, _mm256_set1_pd(f64::from_bits(0x3bf0_0000_0000_0000))),
        )
    }

    /// Eight coordinates: their unscrambled 32 digits `x`, their keys.
    #[inline]
    #[target_feature(enable = "avx2")]
    fn eight(x: __m256i, k: &Keys) -> (__m256d, __m256d) {
        let out_hi = reverse(hash(reverse(x), k.a, k.m, k.a2, k.m2));
        let x0 = _mm256_cvtepu32_epi64(_mm256_castsi256_si128(x));
        let x1 = _mm256_cvtepu32_epi64(_mm256_extracti128_si256::<1>(x));
        let l0 = low_key(k.k0, x0);
        let l1 = low_key(k.k1, x1);
        // The low and high halves of the eight low keys, in order.
        let split = _mm256_setr_epi32(0, 2, 4, 6, 1, 3, 5, 7);
        let p0 = _mm256_permutevar8x32_epi32(l0, split);
        let p1 = _mm256_permutevar8x32_epi32(l1, split);
        let la = _mm256_permute2x128_si256::<0x20>(p0, p1);
        let lb = _mm256_permute2x128_si256::<0x31>(p0, p1);
        let ones = _mm256_set1_epi32(!1);
        let out_lo = reverse(hash(
            _mm256_setzero_si256(),
            la,
            _mm256_and_si256(lb, ones),
            rotl::<13, 19>(lb),
            _mm256_and_si256(rotl::<7, 25>(la), ones),
        ));
        let h0 = _mm256_cvtepu32_epi64(_mm256_castsi256_si128(out_hi));
        let h1 = _mm256_cvtepu32_epi64(_mm256_extracti128_si256::<1>(out_hi));
        let o0 = _mm256_cvtepu32_epi64(_mm256_castsi256_si128(out_lo));
        let o1 = _mm256_cvtepu32_epi64(_mm256_extracti128_si256::<1>(out_lo));
        (halves(h0, o0), halves(h1, o1))
    }

    #[cfg(test)]
    mod tests {
        use super::super::{mix64, owen_wide_body};
        use super::*;

        /// Each kernel against the portable loop (`owen_hash32`, `low_key`
        /// and `from_halves` coordinate by coordinate), whichever the
        /// dispatch would pick: random 32-digit inputs, and inputs below
        /// 2^21 where `from_halves` keeps every bit of the low half.
        #[test]
        fn both_f64_kernels_equal_the_portable_loop() {
            let mut z = 11u64;
            let mut next = || {
                z = mix64(z);
                z
            };
            for s in [1usize, 3, 16] {
                let keys: Vec<u64> = (0..s).map(|_| next()).collect();
                let n = 16 * 5 + 9;
                let plain: Vec<u32> = (0..n * s)
                    .map(|i| {
                        let r = next();
                        if i % 3 == 0 {
                            (r >> 43) as u32
                        } else {
                            r as u32
                        }
                    })
                    .collect();
                let mut want = vec![0f64; n * s];
                owen_wide_body(&keys, &plain, &mut want);
                if std::is_x86_feature_detected!("avx2") {
                    let mut got = vec![0f64; n * s];
                    // SAFETY: checked just above.
                    let done = unsafe { f64_points(&keys, &plain, &mut got) };
                    assert_eq!(done, n / 8 * 8 * s);
                    assert_eq!(got[..done], want[..done], "AVX2 kernel, s = {s}");
                }
                if has_avx512() {
                    let mut got = vec![0f64; n * s];
                    // SAFETY: checked just above.
                    let done = unsafe { f64_points_512(&keys, &plain, &mut got) };
                    assert_eq!(done, n / 16 * 16 * s);
                    assert_eq!(got[..done], want[..done], "AVX-512 kernel, s = {s}");
                }
            }
        }
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn owen_wide_avx2<T: super::PointValue>(keys: &[u64], plain: &[u32], out: &mut [T]) {
    owen_wide_body(keys, plain, out)
}

#[inline(always)]
fn owen_wide_body<T: super::PointValue>(keys: &[u64], plain: &[u32], out: &mut [T]) {
    let s = keys.len();
    for (values, xs) in out.chunks_exact_mut(s).zip(plain.chunks_exact(s)) {
        for ((v, &hi), &key) in values.iter_mut().zip(xs).zip(keys) {
            let out_hi =
                owen_hash32(hi.reverse_bits(), key as u32, (key >> 32) as u32).reverse_bits();
            let lo_key = Owen::low_key(key, hi);
            let out_lo = owen_hash32(0, lo_key as u32, (lo_key >> 32) as u32).reverse_bits();
            *v = T::from_halves(out_hi, out_lo);
        }
    }
}

impl Scrambler for Owen {
    type Key = u64;
    const NAME: &'static str = "owen";
    const AFFINE: bool = false;
    const REVERSED_INPUT: bool = true;
    #[inline(always)]
    fn key_of_hash(hash: u64) -> u64 {
        hash
    }
    #[inline]
    fn apply64(key: &u64, x: u64) -> u64 {
        let hi = (x >> 32) as u32;
        let out_hi = Self::apply32(key, hi.reverse_bits());
        let lo_key = Self::low_key(*key, hi);
        let out_lo = Self::apply32(&lo_key, (x as u32).reverse_bits());
        (out_hi as u64) << 32 | out_lo as u64
    }
    #[inline(always)]
    fn apply32(key: &u64, reversed: u32) -> u32 {
        owen_hash32(reversed, *key as u32, (key >> 32) as u32).reverse_bits()
    }
    type Block = OwenBlock;
    fn block(keys: &[u64]) -> OwenBlock {
        let a = keys.iter().map(|&k| k as u32);
        let b = keys.iter().map(|&k| (k >> 32) as u32);
        OwenBlock {
            add: a.clone().collect(),
            mul: b.clone().map(|b| b & !1).collect(),
            add2: b.map(|b| b.rotate_left(13)).collect(),
            mul2: a.map(|a| a.rotate_left(7) & !1).collect(),
        }
    }
    #[inline(always)]
    fn apply32_points(k: &OwenBlock, xs: &mut [u32]) {
        let s = k.add.len();
        for p in xs.chunks_exact_mut(s) {
            // The steps of owen_hash32 with the key's parts precomputed.
            for ((((x, &a), &m), &a2), &m2) in p
                .iter_mut()
                .zip(&k.add)
                .zip(&k.mul)
                .zip(&k.add2)
                .zip(&k.mul2)
            {
                let mut v = x.wrapping_add(a);
                v ^= v.wrapping_mul(m);
                v = v.wrapping_mul(OWEN_ODD);
                v = v.wrapping_add(a2);
                v ^= v.wrapping_mul(m2);
                v ^= v.wrapping_mul(OWEN_EVEN);
                *x = v.reverse_bits();
            }
        }
    }
    /// [`apply32`](Scrambler::apply32) of four lanes, on x86-64 in one
    /// vector register (see `owen_sse`).
    #[inline(always)]
    fn apply32_x4(k: &[u64; 4], x: [u32; 4]) -> [u32; 4] {
        #[cfg(target_arch = "x86_64")]
        {
            owen_sse::u32x4(k, x)
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            lanes(|l| owen_hash32(x[l], k[l] as u32, (k[l] >> 32) as u32)).map(u32::reverse_bits)
        }
    }
    /// On x86-64 the keys are drawn inside the kernel's call (see
    /// `owen_sse`); elsewhere the trait's default.
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    fn apply32_x4_salted(seed: u64, salts: &[u64; 4], x: [u32; 4]) -> [u32; 4] {
        owen_sse::u32x4_salted(seed, salts, x)
    }
    /// As [`apply32_x4_salted`](Scrambler::apply32_x4_salted).
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    fn apply32_x4_f32_salted(seed: u64, salts: &[u64; 4], x: [u32; 4]) -> [f32; 4] {
        owen_sse::f32x4_salted(seed, salts, x)
    }
    /// On x86-64 the hash and the exact conversion stay in one vector
    /// register (SSE2 everywhere, SSE4.1 and SSSE3 where the CPU has
    /// them), which saves moving the lanes out and back.
    #[inline(always)]
    fn apply32_x4_f32(k: &[u64; 4], x: [u32; 4]) -> [f32; 4] {
        #[cfg(target_arch = "x86_64")]
        {
            owen_sse::f32x4(k, x)
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            lanes(|l| owen_hash32(x[l], k[l] as u32, (k[l] >> 32) as u32))
                .map(u32::reverse_bits)
                .map(super::u32_to_f32)
        }
    }
    fn apply_digits(key: &u64, field: Field, y: &mut [Digit]) {
        OwenExact::apply_digits(key, field, y)
    }
}

/// Owen's nested uniform scrambling, exactly: digit k is permuted by a
/// uniform random permutation of the b digits drawn (from the key) for the
/// prefix of digits before it. Any base, base 2 included (where it is the
/// reference [`Owen`]'s hash is compared with); one hash per digit, so
/// slower than [`Owen`] in base 2.
#[derive(Clone, Copy, Debug, Default)]
pub struct OwenExact;

impl OwenExact {
    /// The hash of the prefix extended by digit `d`.
    #[inline]
    fn extend(prefix: u64, d: Digit) -> u64 {
        mix64(prefix ^ (d as u64 + 1).wrapping_mul(0x9e37_79b9))
    }

    /// Scramble the top `n` bits of `x` (base 2), digit by digit.
    fn bits(key: u64, x: u64, n: u32) -> u64 {
        let mut prefix = key;
        let mut out = 0u64;
        for k in 0..n {
            let bit = (x >> (63 - k)) & 1;
            let flip = mix64(prefix) & 1;
            out |= (bit ^ flip) << (63 - k);
            prefix = Self::extend(prefix, bit as Digit);
        }
        out
    }
}

impl Scrambler for OwenExact {
    type Key = u64;
    const NAME: &'static str = "owen-exact";
    const AFFINE: bool = false;
    #[inline(always)]
    fn key_of_hash(hash: u64) -> u64 {
        hash
    }
    fn apply64(key: &u64, x: u64) -> u64 {
        Self::bits(*key, x, 64)
    }
    fn apply32(key: &u64, x: u32) -> u32 {
        (Self::bits(*key, (x as u64) << 32, 32) >> 32) as u32
    }
    type Block = Vec<u64>;
    fn block(keys: &[u64]) -> Vec<u64> {
        keys.to_vec()
    }
    fn apply32_points(keys: &Vec<u64>, xs: &mut [u32]) {
        per_coordinate::<Self>(keys, xs)
    }
    fn apply_digits(key: &u64, field: Field, y: &mut [Digit]) {
        let b = field.base();
        let mut prefix = *key;
        let mut perm: Vec<Digit> = Vec::with_capacity(b as usize);
        for d in y.iter_mut() {
            let mut h = mix64(prefix);
            if b == 2 {
                let orig = *d;
                *d ^= (h & 1) as Digit;
                prefix = Self::extend(prefix, orig);
                continue;
            }
            // A uniform permutation for this prefix (Fisher–Yates).
            perm.clear();
            perm.extend(0..b);
            for i in (1..b as usize).rev() {
                h = mix64(h);
                perm.swap(i, (h % (i as u64 + 1)) as usize);
            }
            let orig = *d;
            *d = perm[orig as usize];
            prefix = Self::extend(prefix, orig);
        }
    }
}

/// Linear matrix scrambling (Matoušek 1998) with a digital shift: the
/// digits become `L·y + e` with L a random lower triangular matrix with
/// nonzero diagonal (in base 2, ones) and e a random shift; as a change of
/// the generator matrices `C' = L·C`, so the scrambled points are a digital
/// net (shifted) with every projection's t. A base-2 key holds L's 64
/// columns (64 hashes to draw: fills draw keys once per dimension; random
/// access with a fixed seed should reuse [`Scrambler::key`]).
#[derive(Clone, Copy, Debug, Default)]
pub struct Lms;

/// The state of [`Lms`] for one dimension.
#[derive(Clone, Debug)]
pub struct LmsKey {
    /// Base 2: column i of L (digit i in bit 63 - i set, digits below it
    /// random).
    cols: Box<[u64; 64]>,
    /// Base 2: the shift.
    shift: u64,
    /// Base b: the hash L and e are drawn from, entry by entry.
    hash: u64,
}

impl Lms {
    /// Entry (k, i), i < k, of L in base b.
    #[inline]
    fn entry(hash: u64, field: Field, k: usize, i: usize) -> Digit {
        field.reduce(mix64(
            hash ^ ((k as u64) << 32 | i as u64).wrapping_mul(0x2545_f491_4f6c_dd1d),
        ))
    }
    /// The diagonal entry k of L in base b: nonzero.
    #[inline]
    fn diagonal(hash: u64, field: Field, k: usize) -> Digit {
        1 + (mix64(hash ^ !(k as u64)) % (field.base() as u64 - 1)) as Digit
    }
}

impl Scrambler for Lms {
    type Key = LmsKey;
    const NAME: &'static str = "lms";
    const AFFINE: bool = true;
    fn key_of_hash(hash: u64) -> LmsKey {
        let mut cols = Box::new([0u64; 64]);
        for (i, c) in cols.iter_mut().enumerate() {
            let own = 1u64 << (63 - i);
            *c = own
                | (mix64(hash ^ (i as u64 + 1).wrapping_mul(0x5851_f42d_4c95_7f2d)) & (own - 1));
        }
        LmsKey {
            cols,
            shift: mix64(hash ^ 0x5ca1_ab1e),
            hash,
        }
    }
    #[inline]
    fn apply64(key: &LmsKey, x: u64) -> u64 {
        let mut acc = key.shift;
        let mut rest = x;
        while rest != 0 {
            let i = rest.leading_zeros() as usize;
            acc ^= key.cols[i];
            rest &= !(1u64 << (63 - i));
        }
        acc
    }
    type Block = Vec<LmsKey>;
    fn block(keys: &[LmsKey]) -> Vec<LmsKey> {
        keys.to_vec()
    }
    fn apply32_points(keys: &Vec<LmsKey>, xs: &mut [u32]) {
        per_coordinate::<Self>(keys, xs)
    }
    #[inline]
    fn apply32(key: &LmsKey, x: u32) -> u32 {
        let mut acc = (key.shift >> 32) as u32;
        let mut rest = x;
        while rest != 0 {
            let i = rest.leading_zeros() as usize;
            acc ^= (key.cols[i] >> 32) as u32;
            rest &= !(1u32 << (31 - i));
        }
        acc
    }
    fn apply_digits(key: &LmsKey, field: Field, y: &mut [Digit]) {
        // From the last digit up, so every y_i read is still the original.
        for k in (0..y.len()).rev() {
            let mut v = field.mul(Self::diagonal(key.hash, field, k), y[k]);
            for (i, &yi) in y[..k].iter().enumerate() {
                v = field.mul_add(Self::entry(key.hash, field, k, i), yi, v);
            }
            y[k] = field.add(v, shift_digit(key.hash, field, k));
        }
    }
}

/// Cranley–Patterson rotation: `x + u mod 1` with u uniform (the key, as a
/// 64-bit fraction), in any base. It does not keep the t-value in general.
/// The 32-digit path rotates the 32-digit value (equal to the top 32
/// digits of the 64-digit rotation when the net has at most 32 rows).
#[derive(Clone, Copy, Debug, Default)]
pub struct Rotation;

impl Scrambler for Rotation {
    type Key = u64;
    const NAME: &'static str = "rotation";
    const AFFINE: bool = false;
    #[inline(always)]
    fn key_of_hash(hash: u64) -> u64 {
        hash
    }
    #[inline]
    fn apply64(key: &u64, x: u64) -> u64 {
        x.wrapping_add(*key)
    }
    #[inline]
    fn apply32(key: &u64, x: u32) -> u32 {
        x.wrapping_add((key >> 32) as u32)
    }
    type Block = Vec<u32>;
    fn block(keys: &[u64]) -> Vec<u32> {
        keys.iter().map(|k| (k >> 32) as u32).collect()
    }
    #[inline(always)]
    fn apply32_points(block: &Vec<u32>, xs: &mut [u32]) {
        for p in xs.chunks_exact_mut(block.len()) {
            for (x, &u) in p.iter_mut().zip(block) {
                *x = x.wrapping_add(u);
            }
        }
    }
    fn apply_digits(_: &u64, _: Field, _: &mut [Digit]) {}
    fn fraction_base_b(
        key: &u64,
        _: Field,
        y: &mut [Digit],
        to_fraction: impl Fn(&[Digit]) -> u64,
    ) -> u64 {
        to_fraction(y).wrapping_add(*key)
    }
}

/// The linear part of an [`AFFINE`](Scrambler::AFFINE) scrambler applied to
/// the generator matrices: dimension j of the result is `A_j · C_j`, with
/// the key of dimension number `key_dims[j]`, and the offset
/// `apply(0)` of each dimension is returned beside it (base 2: a 64-bit
/// fraction, and the result has 64 rows, since A spreads digits downwards;
/// base b: digits, r rows). Points of the result plus the offsets (XOR, or
/// digit-wise addition) are the scrambled points.
///
/// # Errors
/// When `S` is not affine or `key_dims` is not one number per dimension.
pub fn fold_affine<S: Scrambler>(
    net: &DigitalNet,
    key_dims: &[usize],
    seed: u64,
) -> Result<(DigitalNet, Vec<Vec<Digit>>, Vec<u64>)> {
    if !S::AFFINE {
        return Err(Error::invalid(format!(
            "{} is not an affine scrambling",
            S::NAME
        )));
    }
    if key_dims.len() != net.n_dims() {
        return Err(Error::invalid(format!(
            "{} key dimensions for {} dimensions",
            key_dims.len(),
            net.n_dims()
        )));
    }
    let f = net.field();
    let r = net.n_rows();
    let mut mats = Vec::with_capacity(key_dims.len());
    let mut digit_offsets = Vec::new();
    let mut offsets = Vec::new();
    for (c, &d) in net.matrices().iter().zip(key_dims) {
        let key = S::key(seed, d);
        if f.is_binary() {
            let zero = S::apply64(&key, 0);
            let cols = c
                .columns_msb()
                .expect("base 2")
                .iter()
                .map(|&v| S::apply64(&key, v) ^ zero)
                .collect();
            mats.push(GenMatrix::from_columns_msb(64, cols)?);
            offsets.push(zero);
        } else {
            let mut zero = vec![0; r];
            S::apply_digits(&key, f, &mut zero);
            let mut m = GenMatrix::zeros(f, r, c.n_cols())?;
            for col in 0..c.n_cols() {
                let mut y = c.column_digits(col);
                S::apply_digits(&key, f, &mut y);
                for (k, (&v, &z)) in y.iter().zip(&zero).enumerate() {
                    m.set(k, col, f.sub(v, z));
                }
            }
            mats.push(m);
            digit_offsets.push(zero);
        }
    }
    Ok((DigitalNet::new(mats)?, digit_offsets, offsets))
}
