//! Outputs people use: tables (CSV, Parquet, Markdown, JSON) and figures.

pub mod table;
pub mod table_two;
