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
                Kind::Float(i) => match fast_float2::parse_partial::<f64, _>(&b[p..]) {
                    Ok((v, k)) if p + k == len || is_end(b[p + k]) => {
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
