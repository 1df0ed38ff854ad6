//! `hopper-fit table2`.

use anyhow::{Result, bail};
use clap::Args;

/// Arguments of `table2`.
#[derive(Debug, Args)]
pub struct Table2Args {}

/// Runs `table2`.
pub fn run(_a: Table2Args) -> Result<()> {
    bail!("not implemented yet (issue 2)")
}
