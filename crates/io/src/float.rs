//! f64 to text exactly as `format!("{}", v)` writes it (Rust's `Display`: the shortest digits
//! that round-trip, in plain decimal notation, never an exponent; `NaN`, `inf`, `-inf`, `-0`),
//! several times cheaper: the digits come from Żmij (the `zmij` crate, which serde_json uses:
//! shortest, and closest to the value, like `Display`'s Grisu/Dragon), laid out here. `trajectory.csv` is written with it
//! ([`crate::RowWriter`]); the tests check it against `Display` bit pattern by bit pattern.
//!
//! Where the two may differ is a tie: when two shortest candidates are equally close, `Display`
//! takes the larger one, Ryū (and possibly Żmij) the even one. A tie needs the value's
//! exact decimal expansion to be one digit longer than the shortest, so at most 18 significant
//! digits; `m 2^-k` with `m` odd has `digits(m 5^k) >= digits(5^k)` of them, 19 or more for
//! `k >= 26`. Values with `1 <= k <= 25` (dyadic fractions such as 0.75, and integers beyond
//! 2^53) are rare in a trajectory and go to `Display` itself.

/// Append `v` to `out` as `Display` writes it.
#[inline]
pub fn push_display_f64(out: &mut Vec<u8>, v: f64) {
    if !v.is_finite() {
        out.extend_from_slice(if v.is_nan() {
            b"NaN"
        } else if v > 0.0 {
            b"inf"
        } else {
            b"-inf"
        });
        return;
    }
    if tie_possible(v) {
        return display(out, v);
    }
    let mut buf = zmij::Buffer::new();
    let s = buf.format_finite(v).as_bytes();
    // Żmij writes `[-]I.F` (no exponent; `F` is "0" for an integer) or `[-]D[.DDD]e[+-]X`.
    match s.iter().position(|&b| b == b'e') {
        None => {
            let s = s.strip_suffix(b".0").unwrap_or(s);
            out.extend_from_slice(s);
        }
        Some(e) => expand_exponent(out, s, e),
    }
}

/// Whether `v` (finite) may be a tie of two shortest representations (module doc): `v = m 2^e`
/// with `m` odd and `-25 <= e < 0`, or an integer of 2^53 or more.
#[inline]
fn tie_possible(v: f64) -> bool {
    let bits = v.to_bits();
    let biased = ((bits >> 52) & 0x7ff) as i32;
    let frac = bits & ((1u64 << 52) - 1);
    if biased == 0 {
        return false; // zero or subnormal: e = -1074 + tz <= -1022
    }
    let m = frac | (1u64 << 52);
    let e = biased - 1075 + m.trailing_zeros() as i32;
    if e >= 0 {
        biased >= 1075 + 53 - 52 // |v| >= 2^53
    } else {
        e >= -25
    }
}

#[cold]
fn display(out: &mut Vec<u8>, v: f64) {
    use std::io::Write as _;
    let _ = write!(out, "{v}");
}

/// `[-]D[.DDD]e[+-]X` (Żmij's exponent form, `s[e] == b'e'`) in plain decimal notation.
#[cold]
fn expand_exponent(out: &mut Vec<u8>, s: &[u8], e: usize) {
    let (mantissa, exp) = (&s[..e], &s[e + 1..]);
    let (neg, mantissa) = match mantissa.split_first() {
        Some((b'-', m)) => (true, m),
        _ => (false, mantissa),
    };
    let (exp_neg, exp_digits) = match exp.split_first() {
        Some((b'-', d)) => (true, d),
        Some((b'+', d)) => (false, d),
        _ => (false, exp),
    };
    let x = exp_digits.iter().fold(0i64, |a, &d| 10 * a + i64::from(d - b'0'));
    let x = if exp_neg { -x } else { x };
    // the significant digits (no point) and the position of the point after the first digit
    let mut digits = [0u8; 24];
    let mut n = 0;
    for &d in mantissa.iter().filter(|&&d| d != b'.') {
        digits[n] = d;
        n += 1;
    }
    let point = 1 + x; // digits[..point] is the integer part
    if neg {
        out.push(b'-');
    }
    if point <= 0 {
        out.extend_from_slice(b"0.");
        out.resize(out.len() + (-point) as usize, b'0');
        out.extend_from_slice(&digits[..n]);
    } else if (point as usize) < n {
        let p = point as usize;
        out.extend_from_slice(&digits[..p]);
        out.push(b'.');
        out.extend_from_slice(&digits[p..n]);
    } else {
        out.extend_from_slice(&digits[..n]);
        out.resize(out.len() + (point as usize - n), b'0');
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(v: f64) {
        let mut out = Vec::new();
        push_display_f64(&mut out, v);
        assert_eq!(std::str::from_utf8(&out).unwrap(), format!("{v}"), "bits {:#018x}", v.to_bits());
    }

    #[test]
    fn special_values_and_edges_format_as_display() {
        for v in [
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.1,
            0.3,
            18.639000000000003,
            1e15,
            1e16,
            1e17,
            1.5e16,
            123456789012345680.0,
            1e21,
            1e22,
            1e-4,
            1e-5,
            1e-6,
            1.942599067427308e-6,
            5e-324,
            -5e-324,
            f64::MIN_POSITIVE,
            f64::MAX,
            f64::MIN,
            f64::EPSILON,
            f64::NAN,
            -f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            9007199254740993.0,
            0.000123,
            12340000000.0,
        ] {
            check(v);
        }
        for k in -330..=310 {
            let p = 10f64.powi(k);
            for v in [p, -p, 1.5 * p, p * (1.0 + f64::EPSILON), p * (1.0 - f64::EPSILON / 2.0), 7.0 / 3.0 * p] {
                check(v);
            }
        }
    }

    #[test]
    fn random_bit_patterns_and_magnitudes_format_as_display() {
        // xorshift64*: every exponent, every mantissa pattern; and values of physical size
        let mut s = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = || {
            s ^= s >> 12;
            s ^= s << 25;
            s ^= s >> 27;
            s.wrapping_mul(0x2545_f491_4f6c_dd1d)
        };
        for _ in 0..300_000 {
            check(f64::from_bits(next()));
            let u = (next() >> 11) as f64 / (1u64 << 53) as f64;
            let e = (next() % 40) as i32 - 20;
            check((u - 0.5) * 10f64.powi(e));
        }
    }
}
