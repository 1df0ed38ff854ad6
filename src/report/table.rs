//! Tables out through polars: one function writes a frame in the format its file name asks for.

use std::fs::File;
use std::path::Path;

use anyhow::{Context, Result, bail};
use polars::prelude::{Column, CsvWriter, DataFrame, ParquetWriter, SerWriter};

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
    let file = File::create(path).with_context(|| format!("creating {}", path.display()))?;
    match ext.as_str() {
        "csv" => CsvWriter::new(file)
            .finish(df)
            .with_context(|| format!("writing {}", path.display())),
        "parquet" => ParquetWriter::new(file)
            .finish(df)
            .map(|_| ())
            .with_context(|| format!("writing {}", path.display())),
        other => bail!(
            "{}: unknown table format `.{other}`; expected .csv or .parquet",
            path.display()
        ),
    }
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
    }
}
