//! `brdfkit synth`: synthetic measurements of a model, written as CSV.

use anyhow::Context;
use brdfkit::fit::synth::{synthesize, Noise, Scheme, SynthConfig};
use brdfkit::Material;
use std::path::PathBuf;

/// Arguments of `brdfkit synth`.
#[derive(Debug, clap::Args)]
#[command(after_help = "\
Examples:
  brdfkit synth --model phong --params rho_d=0.3,rho_s=0.5,f=50 --samples 100000 -o phong.csv
  brdfkit synth --model cook-torrance --params rho_d=0.1:0.2:0.3,rho_s=0.5,m=0.2,f0=0.04 \\
      --scheme gonio --noise 0.02 --seed 7 -o ct.csv

Schemes: uniform (pairs uniform in solid angle), gonio (θi in 10° steps, a θv × φv
grid), merl (the half/difference grid). --noise is the σ of multiplicative
Gaussian noise (0.02 = 2 %). The same seed gives the same file on every run.
An existing output file is kept unless --force.")]
pub struct Args {
    /// Model: lambert, phong or cook-torrance.
    #[arg(long)]
    model: String,
    /// Parameters and options, `k=v,k=v`.
    #[arg(long, default_value = "")]
    params: String,
    /// Number of direction pairs (approximate for gonio and merl).
    #[arg(long, default_value_t = 10_000)]
    samples: usize,
    /// Placement: uniform, gonio or merl.
    #[arg(long, default_value = "uniform")]
    scheme: String,
    /// σ of multiplicative Gaussian noise.
    #[arg(long, default_value_t = 0.0)]
    noise: f64,
    /// σ of additive Gaussian noise (1/sr).
    #[arg(long, default_value_t = 0.0)]
    additive_noise: f64,
    /// Fraction of samples made outliers (×2 to ×10).
    #[arg(long, default_value_t = 0.0)]
    outliers: f64,
    /// RNG seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Output CSV file.
    #[arg(short, long)]
    output: PathBuf,
    /// Overwrite an existing output file.
    #[arg(long)]
    force: bool,
}

/// Runs `brdfkit synth`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let material = Material::from_args(&args.model, &args.params)
        .with_context(|| format!("model {}", args.model))?;
    let config = SynthConfig {
        samples: args.samples,
        scheme: Scheme::parse(&args.scheme)?,
        noise: Noise {
            multiplicative: args.noise,
            additive: args.additive_noise,
            outliers: args.outliers,
        },
        seed: args.seed,
        channels: None,
    };
    if !args.force && args.output.exists() {
        return Err(brdfkit::Error::Exists(args.output.clone()).into());
    }
    let samples = synthesize(&material, &config)?;
    brdfkit::measured::csv::write(&args.output, &samples, args.force)?;
    eprintln!(
        "wrote {} direction pairs × {} channel(s) to {}",
        samples.len(),
        samples.channels().len(),
        args.output.display()
    );
    Ok(())
}
