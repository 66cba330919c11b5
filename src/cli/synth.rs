//! `brdfkit synth` (not implemented yet).

/// Arguments of `brdfkit synth`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Runs `brdfkit synth`.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`synth` is not implemented yet")
}
