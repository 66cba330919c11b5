//! `brdfkit batch`: fit many inputs with many models into a resumable
//! JSON-lines journal (the work is [`brdfkit::batch::run`]).

use brdfkit::bases::Fixed;
use brdfkit::fit::{FitConfig, Metric, SolverKind};
use brdfkit::measured::LoadOptions;
use brdfkit::models::ModelKind;
use indicatif::{ProgressBar, ProgressStyle};
use std::path::PathBuf;
use std::time::Duration;

/// Arguments of `brdfkit batch`.
#[derive(Debug, clap::Args)]
#[command(after_help = "\
Examples:
  brdfkit batch ../shared/data/merl --models phong,cook-torrance -o merl.jsonl
  brdfkit batch a.csv b.binary @more.txt --metric cosine --max-theta 80 -o fits.jsonl

INPUT is a table file (CSV, MERL .binary, ASTM .astm, EXR, RGL .bsdf, UTIA
.bin), a directory (searched recursively for files named .csv, .binary, .astm,
.exr, .bsdf or .bin, in name order), or
@LIST, a manifest with one path a line (relative to the manifest's folder;
blank lines and # comments skipped). Every input is fitted with every model in
parallel; each fit appends one JSON line to RESULTS as soon as it ends: the
`fit --json` object plus `input`, `bytes`, `sha256` and `settings`. A bad input
is recorded as a line with `error` and the batch goes on; the exit code is 1 if
any fit failed, and the summary names them.

RESULTS is appended to, never replaced — the one output brdfkit does not refuse
when it exists: a rerun with the same -o skips the (sha256, model, settings)
already recorded and fits only the rest, so an interrupted batch loses nothing
it finished. Recorded failures are tried again.")]
pub struct Args {
    /// Inputs: files, directories, or @manifest.
    #[arg(required = true, value_name = "INPUT")]
    inputs: Vec<String>,
    /// Models, comma-separated (the list: `--help`).
    #[arg(
        long,
        help = super::models_help(),
        value_delimiter = ',',
        default_value = "lambert,phong,cook-torrance"
    )]
    models: Vec<String>,
    /// Error metric: l2, cosine, log or relative.
    #[arg(long, default_value = "l2")]
    metric: String,
    /// Outer solver: brent, nelder-mead or lbfgs.
    #[arg(long, default_value = "brent")]
    solver: String,
    /// Fixed parameters and options, `k=v,…` (applied to the models that have them).
    #[arg(long, default_value = "")]
    fix: String,
    /// Drop samples with θi or θv beyond this many degrees.
    #[arg(long, value_name = "DEG")]
    max_theta: Option<f64>,
    /// Where a MERL cell stands: `lower` (its lower edge, the default) or `centre`.
    #[arg(long, value_name = "lower|centre", default_value = "lower", value_parser = super::parse_merl_cell)]
    merl_cell: brdfkit::measured::merl::MerlCell,
    /// The JSON-lines journal (appended to; created if missing).
    #[arg(short = 'o', long = "output", value_name = "RESULTS.jsonl")]
    output: PathBuf,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

/// Runs `brdfkit batch`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let models = args
        .models
        .iter()
        .map(|m| ModelKind::parse(m))
        .collect::<Result<Vec<_>, _>>()
        .map_err(super::usage)?;
    let tables: Vec<_> = models.iter().map(|m| m.params()).collect();
    let config = FitConfig {
        metric: Metric::parse(&args.metric).map_err(super::usage)?,
        solver: SolverKind::parse(&args.solver).map_err(super::usage)?,
        fixed: Fixed::parse(&args.fix, &tables).map_err(super::usage)?,
        ..FitConfig::default()
    };
    brdfkit::batch::check_settings(&models, &config).map_err(super::usage)?;
    let max_theta = match args.max_theta {
        Some(d) if !(d > 0.0 && d <= 90.0) => {
            return Err(super::usage(format!(
                "--max-theta {d} is not in (0, 90] degrees"
            )))
        }
        d => d.map(f64::to_radians),
    };
    let load = LoadOptions {
        max_theta,
        merl_cell: args.merl_cell,
    };
    if std::fs::metadata(&args.output).is_ok_and(|m| !m.is_file()) {
        anyhow::bail!(
            "{}: the journal must be a regular file",
            args.output.display()
        );
    }
    let inputs = brdfkit::batch::expand_inputs(&args.inputs)?;
    if inputs.is_empty() {
        anyhow::bail!("no input tables found in {}", args.inputs.join(" "));
    }
    let pb = if args.quiet {
        ProgressBar::hidden()
    } else {
        let pb = ProgressBar::new(inputs.len() as u64);
        pb.set_style(
            ProgressStyle::with_template(
                "{spinner} inputs [{bar:30}] {pos}/{len} {elapsed} (ETA {eta})",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        pb.enable_steady_tick(Duration::from_millis(120));
        pb
    };
    let progress = |done: usize, _total: usize| pb.set_position(done as u64);
    let summary = brdfkit::batch::run(&inputs, &models, &config, &load, &args.output, &progress)?;
    pb.finish_and_clear();
    if !args.quiet {
        eprintln!(
            "{} fitted, {} already recorded, {} failed ({} inputs × {} models) → {}",
            summary.fitted,
            summary.skipped,
            summary.failed.len(),
            inputs.len(),
            models.len(),
            args.output.display()
        );
    }
    if summary.failed.is_empty() {
        return Ok(());
    }
    let mut msg = format!("{} fit(s) failed:", summary.failed.len());
    for (input, model, e) in &summary.failed {
        msg.push_str(&format!("\n  {input} ({model}): {e}"));
    }
    anyhow::bail!(msg)
}
