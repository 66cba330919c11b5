//! `brdfkit fit` (not implemented yet).

/// Arguments of `brdfkit fit`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Runs `brdfkit fit`.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`fit` is not implemented yet")
}
