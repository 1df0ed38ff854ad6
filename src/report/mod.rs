//! Outputs people use: tables (CSV, Parquet, Markdown, JSON) and the report page.

pub mod page;
pub mod table;
pub mod table_two;
