//! `hopper-fit theory savage|mu-i`.

use anyhow::{Result, bail};
use clap::Subcommand;

/// Theory subcommands.
#[derive(Debug, Subcommand)]
pub enum TheoryCommand {
    /// The Savage (1965) closed form, Eqs. 2-11.
    Savage,
}

/// Runs a theory subcommand.
pub fn run(_c: TheoryCommand) -> Result<()> {
    bail!("not implemented yet (issue 2)")
}
