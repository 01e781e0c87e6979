//! The text of an `f64` that mclab writes to an external sampler: exactly the bytes of
//! Rust's `{:?}` (the shortest digits that round-trip: `0.25`, `1e-7`, `-0.0`), produced from
//! the shortest digits of `zmij` (a Schubfach formatter[^schubfach]) and laid out as `{:?}`
//! lays them out, without going through `core::fmt`.
//!
//! # Layout of `{:?}` (`core::fmt::float`, `float_to_general_debug`)
//! With the shortest digits `d₁…dₙ` and the value `0.d₁…dₙ·10ᵉ`: for `10⁻⁴ ≤ |v| < 10¹⁶` and
//! for zero, decimal with at least one fractional digit (`0.00d…`, `d.d…`, `dd0.0`);
//! otherwise `d₁.d₂…dₙe(e − 1)` (`d₁e(e − 1)` for one digit), the exponent with a `-` and no
//! `+`. A `-` leads a negative value, `-0.0` included. NaN and the infinities are written by
//! `{:?}` itself.
//!
//! The shortest digits are unique where one candidate is closest to the value, which both
//! algorithms choose. Where two are equally close (a tie) the two algorithms break it
//! differently, so the values that can be ties are written by `{:?}` itself (see
//! [`push_debug`]; for the uniform inputs `k·2⁻⁵³` of `sample` requests, one in `2²⁷`).
//! `debug_bytes_are_those_of_fmt` compares the bytes on random bit patterns of every
//! exponent, on the uniform inputs, on short binary fractions, and on the decade and layout
//! boundaries.
//!
//! [^schubfach]: Giulietti 2020, "The Schubfach way to render doubles".

use std::io::Write as _;

/// Appends `v` to `out` as `write!(out, "{v:?}")` would write its bytes.
pub fn push_debug(out: &mut Vec<u8>, v: f64) {
    // NaN, ±∞, and the values whose exact expansion is short enough to be a tie between two
    // shortest candidates: `core::fmt` breaks such a tie upward, Schubfach to the even digit
    // (`1000000000000000.25` is `…0.3` to one, `…0.2` to the other). A tie at `n ≤ 17`
    // digits is a value of exactly `n + 1 ≤ 18` significant digits; a value `M·2^E` with `M`
    // odd and `E = −k < 0` is `M·5^k/10^k`, whose `M·5^k` (odd, so no trailing zero) has
    // more than `0.69·k` digits, so none with `k ≥ 26`: every finite value with `E < −26`
    // is written here, the others (zero, and `E ≥ −26`) by `{:?}`.
    if !v.is_finite() || binary_exponent(v) >= -26 {
        let _ = write!(out, "{v:?}");
        return;
    }
    let mut buffer = zmij::Buffer::new();
    let text = buffer.format_finite(v).as_bytes();
    // zmij's text: an optional '-', digits with at most one '.', an optional exponent.
    let (negative, text) = match text.split_first() {
        Some((b'-', rest)) => (true, rest),
        _ => (false, text),
    };
    let (mantissa, exponent) = match text.iter().position(|&c| c == b'e' || c == b'E') {
        Some(at) => (&text[..at], parse_exponent(&text[at + 1..])),
        None => (text, 0),
    };
    // Significant digits and the count of them before the point.
    let mut digits = [0u8; 32];
    let (mut n, mut before_point, mut seen_point) = (0usize, 0i32, false);
    for &c in mantissa {
        if c == b'.' {
            seen_point = true;
        } else if n == 0 && c == b'0' {
            // A leading zero: not a significant digit; after the point, one place less.
            before_point -= i32::from(seen_point);
        } else {
            if n < digits.len() {
                digits[n] = c;
                n += 1;
            }
            before_point += i32::from(!seen_point);
        }
    }
    while n > 0 && digits[n - 1] == b'0' {
        n -= 1;
    }
    let digits = &digits[..n];
    // The value is 0.d₁…dₙ·10ᵉ (n ≥ 1: zero is written by `{:?}` above).
    let e = before_point + exponent;
    if negative {
        out.push(b'-');
    }
    if (1e-4..1e16).contains(&v.abs()) {
        if e <= 0 {
            out.extend_from_slice(b"0.");
            out.extend(std::iter::repeat_n(b'0', (-e) as usize));
            out.extend_from_slice(digits);
        } else if (e as usize) < n {
            out.extend_from_slice(&digits[..e as usize]);
            out.push(b'.');
            out.extend_from_slice(&digits[e as usize..]);
        } else {
            out.extend_from_slice(digits);
            out.extend(std::iter::repeat_n(b'0', e as usize - n));
            out.extend_from_slice(b".0");
        }
    } else {
        out.push(digits[0]);
        if n > 1 {
            out.push(b'.');
            out.extend_from_slice(&digits[1..]);
        }
        let _ = write!(out, "e{}", e - 1);
    }
}

/// `E` of a finite `v = M·2^E` with `M` odd (`i32::MAX` for zero).
fn binary_exponent(v: f64) -> i32 {
    let bits = v.to_bits();
    let biased = ((bits >> 52) & 0x7ff) as i32;
    let fraction = bits & ((1u64 << 52) - 1);
    let m = if biased == 0 {
        fraction
    } else {
        fraction | (1u64 << 52)
    };
    if m == 0 {
        return i32::MAX;
    }
    biased.max(1) - 1075 + m.trailing_zeros() as i32
}

/// The exponent after zmij's `e`: an optional sign, then decimal digits.
fn parse_exponent(text: &[u8]) -> i32 {
    let (sign, digits) = match text.split_first() {
        Some((b'-', rest)) => (-1, rest),
        Some((b'+', rest)) => (1, rest),
        _ => (1, text),
    };
    sign * digits
        .iter()
        .fold(0i32, |acc, &c| acc * 10 + i32::from(c - b'0'))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::points::stream::{batch_rng, uniform};
    use rand::Rng;

    fn text(v: f64) -> String {
        let mut s = Vec::new();
        push_debug(&mut s, v);
        String::from_utf8(s).expect("ASCII")
    }

    /// The bytes of `{:?}` on random bit patterns (every exponent, both signs, subnormals),
    /// on the uniform inputs `k·2⁻⁵³` of the protocol's `sample` requests, on short
    /// decimals, and on the layout's boundaries (`10⁻⁴`, `10¹⁶` and their neighbours, zero,
    /// the extremes, NaN, ±∞). A layout that put the switch to exponents at `10⁻⁵` is told
    /// apart (`1e-5` is written `1e-5`, not `0.00001`).
    #[test]
    fn debug_bytes_are_those_of_fmt() {
        let mut rng = batch_rng(0x5eed_f107, 0);
        let mut values = vec![
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.5,
            0.1,
            1e-4,
            1e16,
            1e15,
            1e-5,
            123456789.0,
            1e22,
            1e23,
            f64::MIN_POSITIVE,
            f64::MIN_POSITIVE / 3.0,
            5e-324,
            f64::MAX,
            f64::MIN,
            f64::EPSILON,
            1.0 - f64::EPSILON / 2.0,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ];
        for v in [1e-4, 1e16, 1e-5, 1e15, 0.1, 1.0, 10.0] {
            let (mut up, mut down) = (v, v);
            for _ in 0..8 {
                (up, down) = (f64::next_up(up), f64::next_down(down));
                values.extend([up, down, -up, -down]);
            }
        }
        // Ties between two shortest candidates: `j·2⁻ᵐ` of few decimals, and the integers'
        // neighbours above 10¹⁵.
        for m in 0..=30 {
            for _ in 0..2000 {
                let j = rng.next_u64() >> (64 - 53 + (m % 20));
                values.push(j as f64 / (1u64 << m) as f64);
            }
        }
        for _ in 0..400_000 {
            values.push(f64::from_bits(rng.next_u64()));
            values.push(uniform(&mut rng));
            let short =
                (rng.next_u64() % 1_000_000) as f64 / 10f64.powi((rng.next_u64() % 12) as i32);
            values.push(short);
        }
        for v in values {
            assert_eq!(text(v), format!("{v:?}"), "bits {:#x}", v.to_bits());
        }
        assert_ne!(text(1e-5), "0.00001");
        // Schubfach's own digits at a tie are not `{:?}`'s: the fallback is needed.
        let tie = f64::from_bits(0x430c_6bf5_2634_0002);
        assert_eq!(zmij::Buffer::new().format_finite(tie), "1000000000000000.2");
        assert_eq!(text(tie), "1000000000000000.3");
    }
}
