//! `brdfkit eval` (not implemented yet).

/// Arguments of `brdfkit eval`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Runs `brdfkit eval`.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`eval` is not implemented yet")
}
