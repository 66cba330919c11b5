//! `brdfkit compare` (not implemented yet).

/// Arguments of `brdfkit compare`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Runs `brdfkit compare`.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`compare` is not implemented yet")
}
