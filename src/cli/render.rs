//! `brdfkit render` (not implemented yet).

/// Arguments of `brdfkit render`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Runs `brdfkit render`.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`render` is not implemented yet")
}
