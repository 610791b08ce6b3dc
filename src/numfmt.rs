//! Fast number formatting for the CSV outputs.
//!
//! `{:e}` (the shortest representation that reads back to the same `f64`,
//! in scientific notation) costs about as much as the simulation behind a
//! 10,001-row time series. [`push_exp`] writes the same characters from the
//! `zmij` crate's shortest digits, several times faster, so files stay
//! byte-for-byte what they were and every value reads back exactly.

/// Append `v` formatted exactly as `format!("{v:e}")` would, as bytes (the
/// characters are ASCII, so a byte buffer spares the UTF-8 check).
pub fn push_exp(out: &mut Vec<u8>, v: f64) {
    if !v.is_finite() || v == 0.0 || short_exact(v) {
        // rare: let the standard library spell inf, NaN and signed zeros,
        // and write the numbers whose exact decimal expansion is so short
        // that it may lie half-way between two shortest representations
        // (the standard library and a shortest-digits algorithm may break such
        // ties differently)
        use std::io::Write as _;
        write!(out, "{v:e}").expect("write to a Vec");
        return;
    }
    let mut buf = zmij::Buffer::new();
    let s = buf.format_finite(v.abs()).as_bytes();
    // zmij writes either "ddd.ddd" (possibly "0.000ddd") or "d[.ddd]e[+-]x",
    // with one to three exponent digits
    let n = s.len();
    let (mantissa, mut e10) = match (3..=5).find(|&k| n > k && s[n - k] == b'e') {
        Some(k) => (&s[..n - k], parse_exp(&s[n - k + 1..])),
        None => (s, 0),
    };
    let (int, frac) = match mantissa.iter().position(|&c| c == b'.') {
        Some(p) => (&mantissa[..p], &mantissa[p + 1..]),
        None => (mantissa, &mantissa[mantissa.len()..]),
    };
    // the significant digits: the first, then the rest (two runs)
    let (head, rest): (&[u8], &[u8]) = if int == b"0" {
        let z = frac
            .iter()
            .position(|&c| c != b'0')
            .expect("a non-zero value has a non-zero digit");
        e10 -= z as i32 + 1;
        (&frac[z..], &[])
    } else {
        e10 += int.len() as i32 - 1;
        (int, frac)
    };
    let mut o = [0u8; 48];
    let mut len = 0;
    if v < 0.0 {
        o[0] = b'-';
        len = 1;
    }
    let first = len;
    o[len] = head[0];
    o[len + 1] = b'.';
    len += 2;
    for run in [&head[1..], rest] {
        o[len..len + run.len()].copy_from_slice(run);
        len += run.len();
    }
    // trailing zeros go, and the point with them when no digit follows it
    while len > first + 2 && o[len - 1] == b'0' {
        len -= 1;
    }
    if o[len - 1] == b'.' {
        len -= 1;
    }
    o[len] = b'e';
    len += 1;
    if e10 < 0 {
        o[len] = b'-';
        len += 1;
        e10 = -e10;
    }
    if e10 >= 100 {
        o[len] = b'0' + (e10 / 100) as u8;
        len += 1;
    }
    if e10 >= 10 {
        o[len] = b'0' + (e10 / 10 % 10) as u8;
        len += 1;
    }
    o[len] = b'0' + (e10 % 10) as u8;
    len += 1;
    out.extend_from_slice(&o[..len]);
}

/// Whether the exact decimal expansion of a finite non-zero `v` may have as
/// few as 19 significant digits (a generous bound: a tie needs at most 18).
fn short_exact(v: f64) -> bool {
    let bits = v.to_bits();
    let biased = ((bits >> 52) & 0x7ff) as i32;
    let frac = bits & ((1u64 << 52) - 1);
    let (mantissa, ulp_exp) = if biased == 0 {
        (frac, -1074)
    } else {
        (frac | (1u64 << 52), biased - 1075)
    };
    // v = odd * 2^e: -e fractional digits when e < 0
    let e = ulp_exp + mantissa.trailing_zeros() as i32;
    let top = ulp_exp + 63 - mantissa.leading_zeros() as i32; // floor(log2 |v|)
    let int_digits = (f64::from(top) * std::f64::consts::LOG10_2).floor() as i32 + 1;
    int_digits + (-e).max(0) <= 19
}

fn parse_exp(s: &[u8]) -> i32 {
    let (neg, digits) = match s.first() {
        Some(b'-') => (true, &s[1..]),
        Some(b'+') => (false, &s[1..]),
        _ => (false, s),
    };
    let v = digits
        .iter()
        .fold(0i32, |a, &c| a * 10 + i32::from(c - b'0'));
    if neg {
        -v
    } else {
        v
    }
}

#[cfg(test)]
mod tests {
    use super::push_exp;

    fn check(v: f64) {
        let mut b = Vec::new();
        push_exp(&mut b, v);
        let s = String::from_utf8(b).expect("ASCII");
        assert_eq!(s, format!("{v:e}"), "bits {:#x}", v.to_bits());
        if v.is_finite() {
            assert_eq!(s.parse::<f64>().unwrap().to_bits(), v.to_bits());
        }
    }

    #[test]
    fn same_characters_as_the_standard_library() {
        for v in [
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.1,
            10.0,
            123.456,
            1e-300,
            5e-324,
            f64::MAX,
            f64::MIN_POSITIVE,
            1e16,
            1e21,
            1e22,
            1.5e-7,
            0.001,
            -0.02,
            0.424,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
        ] {
            check(v);
        }
        // a deterministic spread over all bit patterns and over the
        // magnitudes a time series holds
        let mut x: u64 = 0x9e37_79b9_7f4a_7c15;
        for _ in 0..2_000_000 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            check(f64::from_bits(x));
            let m = (x >> 11) as f64 / (1u64 << 53) as f64;
            check((m - 0.5) * 10f64.powi((x % 40) as i32 - 20));
        }
    }
}
