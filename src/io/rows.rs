//! The fast path: parses a block of whitespace-separated numeric rows straight from bytes into
//! column vectors, with no allocation per line or per field. Floats go through `fast-float2`,
//! integer ids through `atoi_simd`.
//!
//! Rule for non-finite values: any `nan`, `inf` or `infinity` field is refused with an error
//! naming the line and column. LAMMPS prints them only when a run has blown up, and silently
//! carrying them into averages would give wrong answers far from their cause.

use std::path::Path;

use super::error::{ReadError, excerpt};
use super::input::Block;

/// Exact powers of ten up to 1e22, the largest exactly representable in an f64.
const POW10: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

/// Clinger's fast path for the plain decimals LAMMPS prints (`-1.23456e-05`, `0.5`, `42`):
/// with at most 19 digits, a mantissa below 2^53 and a decimal exponent within +-22, the value
/// is one correctly rounded multiplication or division of two exact f64s, hence exact to the
/// last bit. Anything else (more digits, larger exponents, nan, inf) returns `None` and goes to
/// `fast-float2`. The fast path skips that crate's generic set-up, which dominates for the
/// short numbers of a dump.
#[inline]
fn parse_plain(b: &[u8]) -> Option<(f64, usize)> {
    let len = b.len();
    let mut i = 0;
    let neg = match b.first() {
        Some(b'-') => {
            i = 1;
            true
        }
        Some(b'+') => {
            i = 1;
            false
        }
        _ => false,
    };
    let mut m: u64 = 0;
    let mut digits = 0u32;
    while i < len && b[i].is_ascii_digit() {
        m = m.wrapping_mul(10).wrapping_add(u64::from(b[i] - b'0'));
        digits += 1;
        i += 1;
    }
    let mut e: i32 = 0;
    if i < len && b[i] == b'.' {
        i += 1;
        let frac = i;
        while i < len && b[i].is_ascii_digit() {
            m = m.wrapping_mul(10).wrapping_add(u64::from(b[i] - b'0'));
            i += 1;
        }
        digits += (i - frac) as u32;
        e = -((i - frac) as i32);
    }
    if digits == 0 || digits > 19 {
        return None;
    }
    if i < len && (b[i] | 0x20) == b'e' {
        i += 1;
        let eneg = match b.get(i) {
            Some(b'-') => {
                i += 1;
                true
            }
            Some(b'+') => {
                i += 1;
                false
            }
            _ => false,
        };
        let start = i;
        let mut x: i32 = 0;
        while i < len && b[i].is_ascii_digit() && i - start < 4 {
            x = x * 10 + i32::from(b[i] - b'0');
            i += 1;
        }
        if i == start || (i < len && b[i].is_ascii_digit()) {
            return None;
        }
        e += if eneg { -x } else { x };
    }
    if m > 1 << 53 {
        return None;
    }
    let v = m as f64;
    let v = match e {
        0 => v,
        1..=22 => v * POW10[e as usize],
        -22..=-1 => v / POW10[(-e) as usize],
        _ => return None,
    };
    Some((if neg { -v } else { v }, i))
}

/// Parses the float at the start of `b`: the fast path, else `fast-float2`.
#[inline]
fn parse_float(b: &[u8]) -> Option<(f64, usize)> {
    parse_plain(b).or_else(|| fast_float2::parse_partial::<f64, _>(b).ok())
}

/// How a column is parsed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Kind {
    /// A non-negative integer (atom ids, types), into the `ints` vector with this index.
    Int(usize),
    /// A finite float, into the `floats` vector with this index.
    Float(usize),
}

/// Parsed columns of a block.
#[derive(Debug, Default)]
pub(crate) struct Parsed {
    pub ints: Vec<Vec<u64>>,
    pub floats: Vec<Vec<f64>>,
}

#[inline]
fn is_blank(b: u8) -> bool {
    b == b' ' || b == b'\t'
}

#[inline]
fn is_end(b: u8) -> bool {
    b == b' ' || b == b'\t' || b == b'\n' || b == b'\r'
}

fn token_at(bytes: &[u8], p: usize) -> &[u8] {
    let end = bytes[p..]
        .iter()
        .position(|&b| is_end(b))
        .map_or(bytes.len(), |k| p + k);
    &bytes[p..end]
}

/// Parses `block` (its `lines` rows) with one `Kind` per column; `names` are the column names
/// for messages.
pub(crate) fn parse_rows(
    file: &Path,
    block: &Block,
    kinds: &[Kind],
    names: &[String],
) -> Result<Parsed, ReadError> {
    let nint = kinds.iter().filter(|k| matches!(k, Kind::Int(_))).count();
    let nfloat = kinds.len() - nint;
    let rows = block.lines as usize;
    let mut out = Parsed {
        ints: (0..nint).map(|_| Vec::with_capacity(rows)).collect(),
        floats: (0..nfloat).map(|_| Vec::with_capacity(rows)).collect(),
    };
    let b = block.bytes.as_slice();
    let len = b.len();
    let ncol = kinds.len();
    let mut p = 0usize;
    for row in 0..rows {
        let line = block.first_line + row as u64;
        for (c, kind) in kinds.iter().enumerate() {
            while p < len && is_blank(b[p]) {
                p += 1;
            }
            if p >= len || b[p] == b'\n' || b[p] == b'\r' {
                return Err(ReadError::format(
                    file,
                    line,
                    format!("expected {ncol} columns, found {c}"),
                ));
            }
            let ok = match *kind {
                Kind::Float(i) => match parse_float(&b[p..]) {
                    Some((v, k)) if p + k == len || is_end(b[p + k]) => {
                        if !v.is_finite() {
                            return Err(ReadError::format(
                                file,
                                line,
                                format!(
                                    "column `{}`: expected a finite number, found `{}` \
                                     (nan and inf are refused: they mean the run had blown up)",
                                    names[c],
                                    excerpt(token_at(b, p))
                                ),
                            ));
                        }
                        out.floats[i].push(v);
                        p += k;
                        true
                    }
                    _ => false,
                },
                Kind::Int(i) => match atoi_simd::parse_prefix_pos::<u64, false>(&b[p..]) {
                    Ok((v, k)) if p + k == len || is_end(b[p + k]) => {
                        out.ints[i].push(v);
                        p += k;
                        true
                    }
                    _ => false,
                },
            };
            if !ok {
                let what = match kind {
                    Kind::Float(_) => "a number",
                    Kind::Int(_) => "a non-negative integer",
                };
                return Err(ReadError::format(
                    file,
                    line,
                    format!(
                        "column `{}`: expected {what}, found `{}`",
                        names[c],
                        excerpt(token_at(b, p))
                    ),
                ));
            }
        }
        while p < len && (is_blank(b[p]) || b[p] == b'\r') {
            p += 1;
        }
        if p < len {
            if b[p] != b'\n' {
                let rest_end = memchr::memchr(b'\n', &b[p..]).map_or(len, |k| p + k);
                let extra = b[p..rest_end]
                    .split(|&x| is_end(x))
                    .filter(|t| !t.is_empty())
                    .count();
                return Err(ReadError::format(
                    file,
                    line,
                    format!("expected {ncol} columns, found {}", ncol + extra),
                ));
            }
            p += 1;
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn block(text: &str, lines: u64) -> Block {
        Block {
            bytes: text.as_bytes().to_vec(),
            lines,
            first_line: 10,
            ..Block::default()
        }
    }

    fn names(n: usize) -> Vec<String> {
        (0..n).map(|i| format!("c{i}")).collect()
    }

    #[test]
    fn fast_path_agrees_with_fast_float2() {
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        let mut checked = 0;
        for _ in 0..20_000 {
            let bits = next();
            let v = f64::from_bits(bits >> 2) * if bits & 1 == 1 { -1.0 } else { 1.0 };
            let mag = 10f64.powi((next() % 40) as i32 - 20);
            let x = v.fract() * mag;
            for s in [
                format!("{x}"),
                format!("{x:e}"),
                format!("{x:.5e}"),
                format!("{x:.3}"),
                format!("{:.0}", x * 1e3),
            ] {
                let want = fast_float2::parse_partial::<f64, _>(s.as_bytes()).unwrap();
                let got = parse_float(s.as_bytes()).unwrap();
                assert_eq!(got.1, want.1, "{s}");
                assert_eq!(got.0.to_bits(), want.0.to_bits(), "{s}");
                checked += usize::from(parse_plain(s.as_bytes()).is_some());
            }
        }
        assert!(checked > 30_000, "fast path taken {checked} times");
        for s in [
            "1e",
            "1.5e+",
            "-",
            ".",
            "nan",
            "1e400",
            "12345678901234567890",
        ] {
            assert_eq!(
                parse_float(s.as_bytes()).map(|p| p.1),
                fast_float2::parse_partial::<f64, _>(s.as_bytes())
                    .ok()
                    .map(|p| p.1),
                "{s}"
            );
        }
    }

    #[test]
    fn parses_ints_and_floats_with_crlf_and_tabs() {
        let kinds = [Kind::Int(0), Kind::Float(0), Kind::Float(1)];
        let p = parse_rows(
            Path::new("f"),
            &block("1 0.5 -2e-3\r\n 22\t1e5  7\n", 2),
            &kinds,
            &names(3),
        )
        .unwrap();
        assert_eq!(p.ints[0], vec![1, 22]);
        assert_eq!(p.floats[0], vec![0.5, 1e5]);
        assert_eq!(p.floats[1], vec![-2e-3, 7.0]);
    }

    #[test]
    fn reports_column_counts_and_bad_fields() {
        let kinds = [Kind::Int(0), Kind::Float(0), Kind::Float(1)];
        let f = Path::new("f.dump");
        let e = parse_rows(f, &block("1 2 3\n4 5\n", 2), &kinds, &names(3)).unwrap_err();
        assert_eq!(e.to_string(), "f.dump:11: expected 3 columns, found 2");
        let e = parse_rows(f, &block("1 2 3 4 5\n", 1), &kinds, &names(3)).unwrap_err();
        assert_eq!(e.to_string(), "f.dump:10: expected 3 columns, found 5");
        let e = parse_rows(f, &block("1 2 3x\n", 1), &kinds, &names(3)).unwrap_err();
        assert_eq!(
            e.to_string(),
            "f.dump:10: column `c2`: expected a number, found `3x`"
        );
        let e = parse_rows(f, &block("1.5 2 3\n", 1), &kinds, &names(3)).unwrap_err();
        assert!(
            e.to_string()
                .contains("expected a non-negative integer, found `1.5`")
        );
        let e = parse_rows(f, &block("1 nan 3\n", 1), &kinds, &names(3)).unwrap_err();
        assert!(
            e.to_string()
                .contains("f.dump:10: column `c1`: expected a finite number")
        );
        let e = parse_rows(f, &block("1 2 -inf\n", 1), &kinds, &names(3)).unwrap_err();
        assert!(e.to_string().contains("found `-inf`"));
    }
}
