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
grid), merl (a half/difference grid, each cell's pair at its lower edge as MERL
cells are read, or at its centre with --merl-cell centre). --noise is the σ of multiplicative
Gaussian noise (0.02 = 2 %). The same seed gives the same file on every run.
`-o -` writes the CSV to standard output. An existing output file is kept
unless --force; an output that is not a regular file (a FIFO, a device, a
directory, a dangling symlink) is refused even with --force; with --force a
symlink to a regular file is written through (the link stays a link).
A request that cannot fit in memory is refused before any work.
Bad values (--samples 0, --noise -0.1, --outliers 2, --scheme grid, bad
--params) are usage errors: exit 2.")]
pub struct Args {
    /// Model (the list: `--help`).
    #[arg(long, help = super::model_help())]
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
    /// Where the merl scheme places a cell's pair: lower (its lower edge,
    /// the default, as MERL tables are read) or centre.
    #[arg(long, value_name = "lower|centre", default_value = "lower", value_parser = super::parse_merl_cell)]
    merl_cell: brdfkit::measured::merl::MerlCell,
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
    /// Output CSV file (`-`: standard output).
    #[arg(short, long)]
    output: PathBuf,
    /// Overwrite an existing output file.
    #[arg(long)]
    force: bool,
}

/// Runs `brdfkit synth`.
pub fn run(args: Args) -> anyhow::Result<()> {
    use super::usage;
    let material = Material::from_args(&args.model, &args.params)
        .map_err(|e| usage(format!("model {}: {e}", args.model)))?;
    for (flag, v) in [
        ("--noise", args.noise),
        ("--additive-noise", args.additive_noise),
        ("--outliers", args.outliers),
    ] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(usage(format!(
                "{flag} {} is not a finite number ≥ 0",
                brdfkit::measured::format_number(v)
            )));
        }
    }
    if args.outliers > 1.0 {
        return Err(usage(format!(
            "--outliers {} is not a fraction in [0, 1]",
            brdfkit::measured::format_number(args.outliers)
        )));
    }
    if args.samples == 0 {
        return Err(usage("--samples 0: at least 1 direction pair is needed"));
    }
    // Per pair: 4 angles, up to 3 channels and a weight (f64), with the
    // generator's working copies: about twice that.
    let per_pair = 2 * 8 * (4 + 3 + 1);
    super::check_memory(
        &format!("--samples {}", args.samples),
        args.samples as u128 * per_pair,
    )?;
    let config = SynthConfig {
        samples: args.samples,
        scheme: Scheme::parse(&args.scheme).map_err(usage)?,
        noise: Noise {
            multiplicative: args.noise,
            additive: args.additive_noise,
            outliers: args.outliers,
        },
        seed: args.seed,
        channels: None,
        merl_cell: args.merl_cell,
    };
    let to_stdout = args.output.as_os_str() == "-";
    if !to_stdout {
        // Refuse before the work what the write would refuse.
        brdfkit::io::output_target(&args.output, args.force)?;
    }
    let samples = synthesize(&material, &config)?;
    if to_stdout {
        let stdout = std::io::stdout();
        let mut w = std::io::BufWriter::new(stdout.lock());
        brdfkit::measured::csv::write_to(&mut w, &samples)?;
        std::io::Write::flush(&mut w).context("writing to standard output")?;
    } else {
        brdfkit::measured::csv::write(&args.output, &samples, args.force)?;
    }
    eprintln!(
        "wrote {} direction pairs × {} channel(s) to {}",
        samples.len(),
        samples.channels().len(),
        if to_stdout {
            "standard output".into()
        } else {
            args.output.display().to_string()
        }
    );
    Ok(())
}
