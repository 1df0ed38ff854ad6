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

/// Appends the decimal digits at `b[i..]` to the mantissa `m`, one byte at a time; returns it
/// and the index after the digits. Wrapping arithmetic: the caller rejects runs too long for a
/// u64 by their length.
#[inline(always)]
fn digit_run(b: &[u8], mut i: usize, mut m: u64) -> (u64, usize) {
    while let Some(&d) = b.get(i) {
        let d = d.wrapping_sub(b'0');
        if d > 9 {
            break;
        }
        m = m.wrapping_mul(10).wrapping_add(u64::from(d));
        i = i.wrapping_add(1);
    }
    (m, i)
}

/// `10^n` for the digit counts of one eight-byte word.
const POW10_U64: [u64; 9] = [
    1,
    10,
    100,
    1_000,
    10_000,
    100_000,
    1_000_000,
    10_000_000,
    100_000_000,
];

/// Number of leading ASCII digits (0 to 8) of the little-endian word `w`. A byte's high bit is
/// set by `+ 0x46` for bytes above `9` and by `- 0x30` for bytes below `0`; carries and
/// borrows only start at such a byte, so every flag up to the first non-digit is exact.
#[inline(always)]
fn leading_digits(w: u64) -> usize {
    let flags = (w.wrapping_add(0x4646_4646_4646_4646) | w.wrapping_sub(0x3030_3030_3030_3030))
        & 0x8080_8080_8080_8080;
    (flags.trailing_zeros() / 8) as usize
}

/// Value of the eight decimal digits (byte values 0 to 9) of the little-endian word `v`, the
/// first byte the most significant: combined pairwise with three multiplications, the known
/// SWAR conversion (as in `fast-float`).
#[inline(always)]
fn eight_digits(v: u64) -> u64 {
    let v = v.wrapping_mul(10).wrapping_add(v >> 8);
    let lo = (v & 0x0000_00FF_0000_00FF).wrapping_mul(100 + (1_000_000 << 32));
    let hi = ((v >> 16) & 0x0000_00FF_0000_00FF).wrapping_mul(1 + (10_000 << 32));
    lo.wrapping_add(hi) >> 32
}

/// Value of the first `n` (0 to 8) ASCII digits of the little-endian word `w`: the digits are
/// shifted to the top bytes (zeros below them are leading zero digits, which change nothing).
#[inline(always)]
fn digits_value(w: u64, n: usize) -> u64 {
    eight_digits(
        w.wrapping_sub(0x3030_3030_3030_3030)
            .checked_shl(64 - 8 * n as u32)
            .unwrap_or(0),
    )
}

/// [`digit_run`] eight bytes at a time while eight bytes remain: no branch per digit, whose
/// exit would be mispredicted on about every field (the digit counts of a dump column vary),
/// and no serial multiply-add chain per digit. The bytes after the digits (the rest of the
/// line and the lines after it) are only looked at, never used.
#[inline(always)]
fn digit_words(b: &[u8], mut i: usize, mut m: u64) -> (u64, usize) {
    while let Some(w) = b.get(i..i.wrapping_add(8)) {
        let w = u64::from_le_bytes(w.try_into().unwrap_or_default());
        let n = leading_digits(w);
        m = m
            .wrapping_mul(POW10_U64[n])
            .wrapping_add(digits_value(w, n));
        i = i.wrapping_add(n);
        if n < 8 {
            return (m, i);
        }
    }
    digit_run(b, i, m)
}

/// Clinger's fast path for the plain decimals LAMMPS prints (`-1.23456e-05`, `0.5`, `42`):
/// with at most 19 digits, a mantissa below 2^53 and a decimal exponent within +-22, the value
/// is one correctly rounded multiplication or division of two exact f64s, hence exact to the
/// last bit. Anything else (more digits, larger exponents, nan, inf) returns `None` and goes to
/// `fast-float2`. The fast path skips that crate's generic set-up, which dominates for the
/// short numbers of a dump. The sign is read without a branch: dump columns mix signs at
/// random, so a branch on it would mispredict about every other field.
#[inline]
fn parse_plain(b: &[u8]) -> Option<(f64, usize)> {
    let first = b.first().copied().unwrap_or(0);
    let neg = first == b'-';
    let start = usize::from(neg | (first == b'+'));
    let (mut m, mut i) = digit_words(b, start, 0);
    let mut digits = i.wrapping_sub(start);
    let mut e: i32 = 0;
    if b.get(i) == Some(&b'.') {
        let frac = i.wrapping_add(1);
        let (m2, j) = digit_words(b, frac, m);
        let n = j.wrapping_sub(frac);
        m = m2;
        i = j;
        digits = digits.wrapping_add(n);
        e = (n as i32).wrapping_neg();
    }
    // No digits at all, or too many for the u64 mantissa to be exact.
    if digits.wrapping_sub(1) >= 19 {
        return None;
    }
    if b.get(i).is_some_and(|&x| (x | 0x20) == b'e') {
        i += 1;
        let eneg = b.get(i) == Some(&b'-');
        i += usize::from(eneg || b.get(i) == Some(&b'+'));
        let (x, j) = digit_run(b, i, 0);
        if j == i || j - i > 4 {
            return None;
        }
        i = j;
        let x = x as i32;
        e = e.wrapping_add(if eneg { x.wrapping_neg() } else { x });
    }
    if m > 1 << 53 {
        return None;
    }
    let scale = *POW10.get(e.unsigned_abs() as usize)?;
    let v = m as f64;
    let v = if e < 0 { v / scale } else { v * scale };
    // The sign bit set by integer operations: `if neg { -v }` compiles to a branch.
    Some((f64::from_bits(v.to_bits() | u64::from(neg) << 63), i))
}

/// Eight bytes of `b` from `i` as a little-endian word, if there are eight.
#[inline(always)]
fn word_at(b: &[u8], i: usize) -> Option<u64> {
    let w = b.get(i..i.wrapping_add(8))?;
    Some(u64::from_le_bytes(w.try_into().unwrap_or_default()))
}

/// The shape `%g` gives most dump values, `[-]d.ddd` with at most 8 digits in all (at least
/// one on each side of the point) and no exponent, in two eight-byte words and no loop: both
/// digit runs are put side by side in one word and converted at once; the mantissa is below
/// 10^8 and the divisor an exact power of ten, so the one division is correctly rounded.
/// Anything else, or fewer than eight bytes left after the point, returns `None` for
/// [`parse_plain`]. Fewer operations than that general fast path, which is what counts here:
/// the row loop is bound by the number of instructions per field, not by the division.
#[inline(always)]
fn parse_point(b: &[u8]) -> Option<(f64, usize)> {
    let neg = b.first() == Some(&b'-');
    let p = usize::from(neg);
    let w = word_at(b, p)?;
    let n1 = leading_digits(w);
    if n1.wrapping_sub(1) >= 7 || (w >> (8 * n1)) & 0xFF != u64::from(b'.') {
        return None;
    }
    let q = p + n1 + 1;
    let w2 = word_at(b, q)?;
    let n2 = leading_digits(w2);
    let end = q + n2;
    if n2 == 0 || n1 + n2 > 8 || b.get(end).is_some_and(|&x| (x | 0x20) == b'e') {
        return None;
    }
    // The integer digits right above the fraction's, both at the top of one word (1 <= n1,
    // n2 <= 7 here, so every shift is below 64).
    const ZEROS: u64 = 0x3030_3030_3030_3030;
    let int = w.wrapping_sub(ZEROS) << (64 - 8 * n1) >> (8 * n2);
    let frac = w2.wrapping_sub(ZEROS) << (64 - 8 * n2);
    let m = eight_digits(int | frac);
    let v = m as f64 / POW10[n2];
    Some((f64::from_bits(v.to_bits() | u64::from(neg) << 63), end))
}

/// Parses the float at the start of `b`: the fast paths, else `fast-float2`. Returns the value
/// and the number of bytes used, 0 when `b` does not start with a number. A pair rather than
/// an `Option` of one: the pair comes back in registers from the out-of-line general case,
/// while with the `Option` the three paths met in a stack slot, stored and reloaded for every
/// field.
#[inline(always)]
fn parse_float(b: &[u8]) -> (f64, usize) {
    if let Some(p) = parse_point(b) {
        return p;
    }
    match parse_plain(b) {
        Some(p) => p,
        None => parse_general(b),
    }
}

/// The general case, out of line: rare in a dump, and kept out of the row loop's code.
#[inline(never)]
fn parse_general(b: &[u8]) -> (f64, usize) {
    fast_float2::parse_partial::<f64, _>(b).unwrap_or((0.0, 0))
}

/// How a column is parsed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Kind {
    /// A non-negative integer (atom ids, types), into the `ints` vector with this index.
    Int(usize),
    /// A finite float, into the `floats` vector with this index.
    Float(usize),
    /// A column the caller does not want: it must be present on the line (the column count is
    /// checked as for any other), but its text is not parsed.
    Skip,
}

/// Parsed columns of a block.
#[derive(Debug, Default)]
pub(crate) struct Parsed {
    pub ints: Vec<Vec<u64>>,
    pub floats: Vec<Vec<f64>>,
}

/// Field separators inside a line (the newline is the line's end).
#[inline(always)]
fn is_sep(b: u8) -> bool {
    b == b' ' || b == b'\t' || b == b'\r'
}

/// Bytes that end a field: a separator or the newline.
#[inline(always)]
fn is_end(b: u8) -> bool {
    is_sep(b) || b == b'\n'
}

/// High bit set in each byte of the little-endian word `w` below 0x21, exact up to and
/// including the first such byte (a borrow only runs past it); bytes >= 0x80 are left out by
/// `!w`.
#[inline(always)]
fn below_0x21(w: &[u8]) -> u64 {
    let w = u64::from_le_bytes(w.try_into().unwrap_or_default());
    w.wrapping_sub(0x2121_2121_2121_2121) & !w & 0x8080_8080_8080_8080
}

/// Length of the field at the start of `s` (up to the first space, tab, CR or newline, or the
/// end), sixteen bytes at a time with no branch on where in them the field ends (dump fields
/// are 1 to 12 bytes long, varying from line to line: a branch per eight bytes mispredicted
/// about every other skipped field).
#[inline]
fn field_len(s: &[u8]) -> usize {
    let mut k = 0;
    while let Some(w) = s.get(k..k + 16) {
        let low = u128::from(below_0x21(&w[..8])) | u128::from(below_0x21(&w[8..])) << 64;
        if low != 0 {
            k += (low.trailing_zeros() / 8) as usize;
            break;
        }
        k += 16;
    }
    // Byte by byte from there: the tail shorter than sixteen bytes, or a control character
    // other than a separator inside the field.
    k + s[k..]
        .iter()
        .position(|&x| is_end(x))
        .unwrap_or(s.len() - k)
}

/// Parses `block` (its `lines` rows) with one `Kind` per column; `names` are the column names
/// for messages.
///
/// The block is cut at a newline into two parts that are parsed side by side, a column of
/// each part in turn: where a field ends is known only once it is parsed, so a single walk
/// through the fields is one long chain of dependent steps, which the processor can only
/// follow one field at a time; independent parts give it two chains to run at once. The
/// side-by-side walk has no messages: at the first field or line that is not as expected it
/// gives up, and the block is parsed again one line after the other by
/// [`parse_rows_in_order`], which finds and reports the first error.
pub(crate) fn parse_rows(
    file: &Path,
    block: &Block,
    kinds: &[Kind],
    names: &[String],
) -> Result<Parsed, ReadError> {
    match parse_rows_side_by_side(block, kinds) {
        Some(parsed) => Ok(parsed),
        None => parse_rows_in_order(file, block, kinds, names),
    }
}

/// Empty column vectors for `kinds`, with room for `rows` values each.
fn empty_columns(kinds: &[Kind], rows: usize) -> Parsed {
    let nint = kinds.iter().filter(|k| matches!(k, Kind::Int(_))).count();
    let nfloat = kinds.iter().filter(|k| matches!(k, Kind::Float(_))).count();
    Parsed {
        ints: (0..nint).map(|_| Vec::with_capacity(rows)).collect(),
        floats: (0..nfloat).map(|_| Vec::with_capacity(rows)).collect(),
    }
}

/// The next field of a line as the bits of its value (the integer, or the float's bits; 0 for a
/// skipped column) and `s` moved past it; `None` when it is not a valid field of this kind, or
/// the line ends before it. The same tests as [`parse_rows_in_order`], without its messages.
#[inline(always)]
fn next_field(s: &mut &[u8], kind: Kind) -> Option<u64> {
    match *s {
        [b' ', x, ..] if *x > b' ' => *s = &s[1..],
        _ => {
            let blanks = s
                .iter()
                .position(|&x| x != b' ' && x != b'\t')
                .unwrap_or(s.len());
            *s = &s[blanks..];
            if matches!(s.first(), None | Some(b'\r' | b'\n')) {
                return None;
            }
        }
    }
    let (bits, used) = match kind {
        Kind::Float(_) => {
            let (v, k) = parse_float(s);
            if k == 0 || !v.is_finite() {
                return None;
            }
            (v.to_bits(), k)
        }
        Kind::Int(_) => atoi_simd::parse_prefix_pos::<u64, false>(s).ok()?,
        Kind::Skip => (0, field_len(s)),
    };
    if s.get(used).is_some_and(|&x| !is_end(x)) {
        return None;
    }
    *s = &s[used..];
    Some(bits)
}

/// Moves `s` past the end of a line whose fields have all been taken; `false` when more
/// fields follow on it.
#[inline(always)]
fn end_of_line(s: &mut &[u8]) -> bool {
    if let [b'\n', r @ ..] = *s {
        *s = r;
        return true;
    }
    let k = memchr::memchr(b'\n', s).unwrap_or(s.len());
    if !s[..k].iter().all(|&x| is_sep(x)) {
        return false;
    }
    *s = s.get(k + 1..).unwrap_or_default();
    true
}

/// Stores a field's value (bits as from [`next_field`]) in its column.
#[inline(always)]
fn store(out: &mut Parsed, kind: Kind, bits: u64) {
    match kind {
        Kind::Int(i) => out.ints[i].push(bits),
        Kind::Float(i) => out.floats[i].push(f64::from_bits(bits)),
        Kind::Skip => {}
    }
}

/// The fast path of [`parse_rows`]: `None` if anything is not as expected, including the
/// number of lines.
fn parse_rows_side_by_side(block: &Block, kinds: &[Kind]) -> Option<Parsed> {
    let data = block.data();
    let rows = block.lines as usize;
    // The second part starts at the line start nearest after the middle byte.
    let half = data.len() / 2;
    let cut = half + memchr::memchr(b'\n', &data[half..]).map_or(data.len() - half, |k| k + 1);
    let (mut a, mut b) = data.split_at(cut);
    // Room for all rows in the first part's columns, which the second part's are appended to.
    let mut out_a = empty_columns(kinds, rows);
    let mut out_b = empty_columns(kinds, rows / 2 + 1);
    let mut lines = 0;
    while !a.is_empty() && !b.is_empty() {
        for &kind in kinds {
            let field_a = next_field(&mut a, kind);
            let field_b = next_field(&mut b, kind);
            store(&mut out_a, kind, field_a?);
            store(&mut out_b, kind, field_b?);
        }
        if !(end_of_line(&mut a) && end_of_line(&mut b)) {
            return None;
        }
        lines += 2;
    }
    // What is left of the longer part, one line at a time.
    for (out, part) in [(&mut out_a, &mut a), (&mut out_b, &mut b)] {
        while !part.is_empty() {
            for &kind in kinds {
                store(out, kind, next_field(part, kind)?);
            }
            if !end_of_line(part) {
                return None;
            }
            lines += 1;
        }
    }
    if lines != rows {
        return None;
    }
    for (col, more) in out_a.ints.iter_mut().zip(out_b.ints) {
        col.extend_from_slice(&more);
    }
    for (col, more) in out_a.floats.iter_mut().zip(out_b.floats) {
        col.extend_from_slice(&more);
    }
    Some(out_a)
}

/// Parses `block` one line after the other, reporting the first line that is not as expected
/// with its number and what was expected.
fn parse_rows_in_order(
    file: &Path,
    block: &Block,
    kinds: &[Kind],
    names: &[String],
) -> Result<Parsed, ReadError> {
    let rows = block.lines as usize;
    let mut out = empty_columns(kinds, rows);
    let mut s = block.data();
    for row in 0..rows {
        let line_no = block.first_line + row as u64;
        for (c, &kind) in kinds.iter().enumerate() {
            let at = s;
            let Some(bits) = next_field(&mut s, kind) else {
                let what = field_error(at, kind, c, kinds.len(), &names[c]);
                return Err(ReadError::format(file, line_no, what));
            };
            store(&mut out, kind, bits);
        }
        if !end_of_line(&mut s) {
            let k = memchr::memchr(b'\n', s).unwrap_or(s.len());
            let extra = s[..k]
                .split(|&x| is_sep(x))
                .filter(|t| !t.is_empty())
                .count();
            return Err(ReadError::format(
                file,
                line_no,
                format!(
                    "expected {} columns, found {}",
                    kinds.len(),
                    kinds.len() + extra
                ),
            ));
        }
    }
    Ok(out)
}

/// What is wrong with the field of column `c` (of `ncol`, called `name`) at the start of `s`,
/// which [`next_field`] refused.
fn field_error(s: &[u8], kind: Kind, c: usize, ncol: usize, name: &str) -> String {
    let blanks = s
        .iter()
        .position(|&x| x != b' ' && x != b'\t')
        .unwrap_or(s.len());
    let s = &s[blanks..];
    if matches!(s.first(), None | Some(b'\r' | b'\n')) {
        return format!("expected {ncol} columns, found {c}");
    }
    let field = &s[..field_len(s)];
    let what = match kind {
        Kind::Float(_) if parse_float(field).1 == field.len() => {
            return format!(
                "column `{name}`: expected a finite number, found `{}` (nan and inf are \
                 refused: they mean the run had blown up)",
                excerpt(field)
            );
        }
        Kind::Int(_) => "a non-negative integer",
        _ => "a number",
    };
    format!(
        "column `{name}`: expected {what}, found `{}`",
        excerpt(field)
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, RngCore, SeedableRng};
    use rand_pcg::Pcg64;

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
        let mut rng = Pcg64::seed_from_u64(1);
        let mut next = || rng.next_u64();
        let (mut checked, mut pointed) = (0, 0);
        for _ in 0..20_000 {
            let bits = next();
            let v = f64::from_bits(bits >> 2) * if bits & 1 == 1 { -1.0 } else { 1.0 };
            let mag = 10f64.powi((next() % 40) as i32 - 20);
            let x = v.fract() * mag;
            let prec = (next() % 9) as usize;
            for s in [
                format!("{x}"),
                format!("{x:e}"),
                format!("{x:.5e}"),
                format!("{x:.3}"),
                format!("{:.0}", x * 1e3),
                format!("{:.*}", prec, x),
            ] {
                let want = fast_float2::parse_partial::<f64, _>(s.as_bytes()).unwrap();
                // Alone (the byte-by-byte digit runs) and followed by more of a dump (the
                // eight-byte words, which look past the field).
                for text in [s.clone(), format!("{s}\n12345678 9"), format!("{s} 0.25")] {
                    let got = parse_float(text.as_bytes());
                    assert_eq!(got.1, want.1, "{text}");
                    assert_eq!(got.0.to_bits(), want.0.to_bits(), "{text}");
                    checked += usize::from(parse_plain(text.as_bytes()).is_some());
                    pointed += usize::from(parse_point(text.as_bytes()).is_some());
                }
            }
        }
        assert!(checked > 90_000, "fast path taken {checked} times");
        assert!(pointed > 15_000, "point path taken {pointed} times");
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
                Some(parse_float(s.as_bytes()).1).filter(|&k| k > 0),
                fast_float2::parse_partial::<f64, _>(s.as_bytes())
                    .ok()
                    .map(|p| p.1),
                "{s}"
            );
        }
    }

    #[test]
    fn word_digits_agree_with_the_byte_loop() {
        let alphabet = b"0123456789019.e- \n/:\x00\xff";
        let mut rng = Pcg64::seed_from_u64(2);
        for len in 0..30 {
            for _ in 0..300 {
                let s: Vec<u8> = (0..len)
                    .map(|_| alphabet[rng.random_range(0..alphabet.len())])
                    .collect();
                for (i, m) in [(0, 0), (1, 7), (2, 123)] {
                    let i = i.min(s.len());
                    assert_eq!(digit_words(&s, i, m), digit_run(&s, i, m), "{s:?} {i}");
                }
            }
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
    fn field_len_matches_a_byte_scan() {
        let alphabet = b"0123456789.-e \t\r\n\x0bx\xc3\xa9\x80\x7f";
        let mut rng = Pcg64::seed_from_u64(2);
        for len in 0..40 {
            for _ in 0..200 {
                let s: Vec<u8> = (0..len)
                    .map(|_| alphabet[rng.random_range(0..alphabet.len())])
                    .collect();
                let want = s.iter().position(|&x| is_end(x)).unwrap_or(s.len());
                assert_eq!(field_len(&s), want, "{s:?}");
            }
        }
    }

    #[test]
    fn skipped_columns_must_exist_but_are_not_parsed() {
        let kinds = [Kind::Int(0), Kind::Skip, Kind::Float(0)];
        let f = Path::new("f.dump");
        let p = parse_rows(
            f,
            &block("1 whatever_long_text 2.5\r\n2 x 3\n", 2),
            &kinds,
            &names(3),
        )
        .unwrap();
        assert_eq!(p.ints[0], vec![1, 2]);
        assert_eq!(p.floats[0], vec![2.5, 3.0]);
        let e = parse_rows(f, &block("1 2 3\n4 5\n", 2), &kinds, &names(3)).unwrap_err();
        assert_eq!(e.to_string(), "f.dump:11: expected 3 columns, found 2");
        let e = parse_rows(
            f,
            &block("1 2\n", 1),
            &[Kind::Int(0), Kind::Skip, Kind::Skip],
            &names(3),
        )
        .unwrap_err();
        assert_eq!(e.to_string(), "f.dump:10: expected 3 columns, found 2");
        let e = parse_rows(f, &block("1 2 3 4\n", 1), &kinds, &names(3)).unwrap_err();
        assert_eq!(e.to_string(), "f.dump:10: expected 3 columns, found 4");
    }

    /// Both halves of a block parsed side by side give what one walk in order gives: the same
    /// columns bit for bit, or the same first error, on random blocks of valid and broken
    /// lines, with the line count right or wrong and the last newline present or not.
    #[test]
    fn side_by_side_halves_agree_with_parsing_in_order() {
        let mut rng = Pcg64::seed_from_u64(1);
        let mut next = |m: u64| rng.random_range(0..m);
        let fields = [
            "1",
            "42",
            "0.5",
            "-0.0875932",
            "0.00123169",
            "3.5e-07",
            "-12",
            "x",
            "nan",
            "",
            "1.",
            "7 ",
            "\t2",
            "1e5",
        ];
        let kinds = [Kind::Int(0), Kind::Float(0), Kind::Skip, Kind::Float(1)];
        let f = Path::new("f.dump");
        let (mut ok, mut failed, mut fast) = (0, 0, 0);
        for _ in 0..4000 {
            let lines = next(9) as usize;
            let mut text = String::new();
            for _ in 0..lines {
                let broken = next(40) == 0;
                let ncol = if broken { next(6) as usize } else { 4 };
                for c in 0..ncol {
                    let field = if broken || c == 2 {
                        fields[next(fields.len() as u64) as usize]
                    } else if c == 0 {
                        fields[next(2) as usize]
                    } else {
                        fields[2 + next(5) as usize]
                    };
                    text.push_str(if c == 0 { "" } else { " " });
                    text.push_str(field);
                }
                text.push_str(if next(10) == 0 { "\r\n" } else { "\n" });
            }
            if next(4) == 0 {
                text.pop();
            }
            let count = match next(10) {
                0 => lines as u64 + 1,
                1 => (lines as u64).saturating_sub(1),
                _ => lines as u64,
            };
            let b = Block {
                unterminated: !text.is_empty() && !text.ends_with('\n'),
                ..block(&text, count)
            };
            let want = parse_rows_in_order(f, &b, &kinds, &names(4));
            let got = parse_rows(f, &b, &kinds, &names(4));
            // The in-order walk stops after `count` rows; a real block has no more lines.
            let exact = count == lines as u64;
            fast += usize::from(exact && parse_rows_side_by_side(&b, &kinds).is_some());
            let valid = usize::from(exact && want.is_ok());
            match (want, got) {
                (Ok(w), Ok(g)) => {
                    assert_eq!(w.ints, g.ints, "{text:?}");
                    let bits = |p: &Parsed| -> Vec<Vec<u64>> {
                        p.floats
                            .iter()
                            .map(|c| c.iter().map(|v| v.to_bits()).collect())
                            .collect()
                    };
                    assert_eq!(bits(&w), bits(&g), "{text:?}");
                    ok += valid;
                }
                (Err(w), Err(g)) => {
                    assert_eq!(w.to_string(), g.to_string(), "{text:?}");
                    failed += 1;
                }
                (w, g) => panic!("{text:?}: in order {w:?}, side by side {g:?}"),
            }
        }
        assert!(ok > 1000 && failed > 500, "{ok} parsed, {failed} refused");
        assert_eq!(
            fast, ok,
            "the side-by-side path must parse every valid block"
        );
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
