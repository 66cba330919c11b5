//! `brdfkit color` (not implemented yet).

/// Arguments of `brdfkit color`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Runs `brdfkit color`.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`color` is not implemented yet")
}
