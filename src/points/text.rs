//! Decimal text for points, fast: integers by `itoa`, floats by `zmij`
//! (shortest round-trip digits), written the way Rust's `{}` writes them
//! (no exponent, `0` for zero) so the text does not depend on the path.

/// Append the decimal digits of `x`.
#[inline]
pub(crate) fn push_u64(buf: &mut Vec<u8>, x: u64) {
    buf.extend_from_slice(itoa::Buffer::new().format(x).as_bytes());
}

/// Append the shortest decimal that reads back as `x` (a coordinate in
/// [0, 1)), exactly as `format!("{x}")` writes it.
#[inline]
pub(crate) fn push_f64(buf: &mut Vec<u8>, x: f64) {
    if x == 0.0 {
        buf.push(b'0');
        return;
    }
    let mut b = zmij::Buffer::new();
    let s = b.format(x);
    if s.contains('e') {
        // Small values: Rust's positional form.
        use std::io::Write as _;
        let _ = write!(buf, "{x}");
    } else {
        buf.extend_from_slice(s.as_bytes());
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_text_is_what_rust_writes() {
        let mut x = 0x9e37_79b9_7f4a_7c15u64;
        let mut values = vec![
            0.0,
            0.5,
            0.25,
            1e-7,
            2f64.powi(-32),
            0.999_999_999_999_999_9,
        ];
        for _ in 0..100_000 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            values.push((x >> 11) as f64 / (1u64 << 53) as f64);
            values.push((x >> 32) as f64 / 4294967296.0 / (1 << (x % 30)) as f64);
        }
        for v in values {
            let mut buf = Vec::new();
            super::push_f64(&mut buf, v);
            assert_eq!(String::from_utf8(buf).unwrap(), format!("{v}"));
        }
        let mut buf = Vec::new();
        super::push_u64(&mut buf, u64::MAX);
        assert_eq!(buf, u64::MAX.to_string().as_bytes());
    }
}
