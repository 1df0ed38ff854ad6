//! Tables through polars: one function writes a frame in the format its file name asks for,
//! one reads it back, and two take a named column out of it with an error naming the file.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

use anyhow::{Context, Result, bail};
use polars::prelude::{
    Column, CsvReadOptions, CsvWriter, DataFrame, DataType, ParquetCompression, ParquetReader,
    ParquetWriter, SerReader, SerWriter,
};

/// A named column of numbers or text, the building block of the tables this crate writes.
pub enum TableColumn {
    /// Floating-point values.
    F64(&'static str, Vec<f64>),
    /// Text values.
    Str(&'static str, Vec<String>),
}

/// Builds a polars frame from columns of equal length.
pub fn frame(columns: Vec<TableColumn>) -> Result<DataFrame> {
    let height = match columns.first() {
        Some(TableColumn::F64(_, v)) => v.len(),
        Some(TableColumn::Str(_, v)) => v.len(),
        None => 0,
    };
    let cols: Vec<Column> = columns
        .into_iter()
        .map(|c| match c {
            TableColumn::F64(name, v) => Column::new(name.into(), v),
            TableColumn::Str(name, v) => Column::new(name.into(), v),
        })
        .collect();
    DataFrame::new(height, cols).context("building table")
}

/// A Markdown table (GitHub pipe syntax) from headers and rows of already formatted cells.
pub fn markdown(headers: &[&str], rows: &[Vec<String>]) -> String {
    let mut s = format!("| {} |\n|", headers.join(" | "));
    for _ in headers {
        s.push_str("---|");
    }
    s.push('\n');
    for r in rows {
        s.push_str(&format!("| {} |\n", r.join(" | ")));
    }
    s
}

/// Writes `df` as CSV (`.csv`) or Parquet (`.parquet`), chosen by the extension of `path`.
pub fn write_table(df: &mut DataFrame, path: &Path) -> Result<()> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or_default()
        .to_ascii_lowercase();
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    if !matches!(ext.as_str(), "csv" | "parquet") {
        bail!(
            "{}: unknown table format `.{ext}`; expected .csv or .parquet",
            path.display()
        );
    }
    let file = File::create(path).with_context(|| format!("creating {}", path.display()))?;
    // Both writers hand over a few bytes at a time (a Parquet page header, a CSV batch):
    // unbuffered, one run's tables took about 23 000 write calls.
    let mut out = BufWriter::with_capacity(1 << 20, file);
    let written = if ext == "csv" {
        CsvWriter::new(&mut out).finish(df)
    } else {
        // Snappy, the codec every Parquet reader has: on the float columns of these tables
        // zstd's smaller files took most of the time of writing them.
        ParquetWriter::new(&mut out)
            .with_compression(ParquetCompression::Snappy)
            .finish(df)
            .map(|_| ())
    };
    written.with_context(|| format!("writing {}", path.display()))?;
    out.flush()
        .with_context(|| format!("writing {}", path.display()))
}

/// Reads a CSV (`.csv`, with a header) or Parquet (`.parquet`) table, chosen by the extension
/// of `path`, as [`write_table`] writes them.
pub fn read_table(path: &Path) -> Result<DataFrame> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or_default()
        .to_ascii_lowercase();
    match ext.as_str() {
        "csv" => CsvReadOptions::default()
            .with_has_header(true)
            .try_into_reader_with_file_path(Some(path.to_path_buf()))
            .and_then(|r| r.finish())
            .with_context(|| format!("reading {}", path.display())),
        "parquet" => {
            let file = File::open(path).with_context(|| format!("opening {}", path.display()))?;
            ParquetReader::new(file)
                .finish()
                .with_context(|| format!("reading {}", path.display()))
        }
        other => bail!(
            "{}: unknown table format `.{other}`; expected .csv or .parquet",
            path.display()
        ),
    }
}

/// Column `name` of `df` (read from `path`) cast to `to`; the error names the file, the
/// column and, for a missing one, what the table was expected to be.
fn cast_column(
    df: &DataFrame,
    name: &str,
    path: &Path,
    expected: &str,
    to: &DataType,
) -> Result<Column> {
    df.column(name)
        .map_err(|_| {
            anyhow::anyhow!(
                "{}: no column `{name}` (expected {expected})",
                path.display()
            )
        })?
        .cast(to)
        .with_context(|| format!("{}: column `{name}` is not {to}", path.display()))
}

/// Column `name` of `df` (read from `path`) as numbers; an empty cell is NaN.
pub fn f64_column(df: &DataFrame, name: &str, path: &Path, expected: &str) -> Result<Vec<f64>> {
    let c = cast_column(df, name, path, expected, &DataType::Float64)?;
    let ca = c.f64()?;
    Ok(ca.iter().map(|v| v.unwrap_or(f64::NAN)).collect())
}

/// Column `name` of `df` (read from `path`) as text; an empty cell is `""`.
pub fn str_column(df: &DataFrame, name: &str, path: &Path, expected: &str) -> Result<Vec<String>> {
    let c = cast_column(df, name, path, expected, &DataType::String)?;
    let ca = c.str()?;
    Ok(ca.iter().map(|v| v.unwrap_or("").to_string()).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_and_parquet_round_trip_shape() {
        let dir = tempfile::tempdir().unwrap();
        let mut df = frame(vec![
            TableColumn::F64("r_cm", vec![1.0, 2.0]),
            TableColumn::Str("system", vec!["S1".into(), "S2".into()]),
        ])
        .unwrap();
        write_table(&mut df, &dir.path().join("t.csv")).unwrap();
        write_table(&mut df, &dir.path().join("t.parquet")).unwrap();
        let text = std::fs::read_to_string(dir.path().join("t.csv")).unwrap();
        assert_eq!(text.lines().next().unwrap(), "r_cm,system");
        assert!(write_table(&mut df, &dir.path().join("t.xlsx")).is_err());
        assert!(
            !dir.path().join("t.xlsx").exists(),
            "a refused format leaves no file behind"
        );
    }

    #[test]
    fn tables_read_back_with_their_values() {
        let dir = tempfile::tempdir().unwrap();
        let values = vec![0.1, f64::NAN, -2.5e-7, 1.0 / 3.0];
        let mut df = frame(vec![
            TableColumn::F64("r_cm", values.clone()),
            TableColumn::Str(
                "system",
                vec!["S1".into(), "".into(), "x".into(), "S2".into()],
            ),
        ])
        .unwrap();
        for name in ["t.csv", "t.parquet"] {
            let path = dir.path().join(name);
            write_table(&mut df, &path).unwrap();
            let back = read_table(&path).unwrap();
            let r = f64_column(&back, "r_cm", &path, "a test table").unwrap();
            assert_eq!(r.len(), 4);
            for (a, b) in r.iter().zip(&values) {
                assert!(a == b || (a.is_nan() && b.is_nan()), "{name}: {a} vs {b}");
            }
            assert_eq!(str_column(&back, "system", &path, "").unwrap()[3], "S2");
            let e = format!(
                "{:#}",
                f64_column(&back, "phi", &path, "a profile").unwrap_err()
            );
            assert!(
                e.contains("t.") && e.contains("`phi`") && e.contains("a profile"),
                "{e}"
            );
        }
        let e = format!(
            "{:#}",
            read_table(&dir.path().join("none.csv")).unwrap_err()
        );
        assert!(e.contains("none.csv"), "{e}");
    }
}
