//! `brdfkit fit`: fit a model to a table and report parameters and errors.

use anyhow::Context;
use brdfkit::bases::Fixed;
use brdfkit::fit::{fit, FitConfig, FitReport, Metric, ParamValue, SolverKind};
use brdfkit::measured::{load_samples, LoadOptions};
use brdfkit::models::ModelKind;
use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;

/// Arguments of `brdfkit fit`.
#[derive(Debug, clap::Args)]
#[command(after_help = "\
Examples:
  brdfkit fit phong.csv --model phong --json
  brdfkit fit ../shared/data/cornell/krylon_blue.astm --model cook-torrance
  brdfkit fit blue.binary --model phong --fix lobe=halfway --metric cosine --max-theta 80
  brdfkit fit chrome.binary --model cook-torrance --lobes 2 --fix d=ggx,g=smith

FILE may be CSV, MERL .binary, ASTM .astm, RGL .bsdf, UTIA .bin or EXR
(detected by content, extension and, for UTIA, size); `-` reads standard input (not EXR), and pipes work too.
--fix takes options and fixed values (k=v,…), which are not optimised; a bad
name or value there is a usage error (exit 2).
Metrics (each an integral over all direction pairs, estimated with the table's
weights): l2 (on R); cosine (on R·cos θi: Ngan et al. 2005's cosine-weighted
L2); log (on ln(1 + R·cos θi): Löw et al. 2012's E2); relative (on (R − y)/y).
Solvers: brent (default; Brent per shape coordinate), nelder-mead, lbfgs.
Standard errors: the sandwich covariance with a noise model (additive or
multiplicative) fitted to the residuals; parameters the data cannot fix are
listed as undetermined and have none.")]
pub struct Args {
    /// The table to fit (`-`: standard input).
    file: PathBuf,
    /// Model (the list: `--help`).
    #[arg(long, help = super::model_help())]
    model: String,
    /// Error metric: l2, cosine, log or relative.
    #[arg(long, default_value = "l2")]
    metric: String,
    /// Where a MERL cell stands: `lower` (its lower edge, the default) or `centre`.
    #[arg(long, value_name = "lower|centre", default_value = "lower", value_parser = super::parse_merl_cell)]
    merl_cell: brdfkit::measured::merl::MerlCell,
    /// Drop samples with θi or θv beyond this many degrees.
    #[arg(long)]
    max_theta: Option<f64>,
    /// Fixed parameters and options, `k=v,…`.
    #[arg(long, default_value = "")]
    fix: String,
    /// Outer solver: brent, nelder-mead or lbfgs.
    #[arg(long, default_value = "brent")]
    solver: String,
    /// Number of specular lobes (1 or 2): ρd + ρs₁·lobe(θ₁) + ρs₂·lobe(θ₂).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u8).range(1..=2))]
    lobes: u8,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    json: bool,
}

fn usage(e: impl std::fmt::Display) -> anyhow::Error {
    anyhow::Error::new(super::UsageError(e.to_string()))
}

/// Runs `brdfkit fit`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let t0 = Instant::now();
    let model = ModelKind::parse(&args.model).map_err(usage)?;
    let config = FitConfig {
        metric: Metric::parse(&args.metric).map_err(usage)?,
        solver: SolverKind::parse(&args.solver).map_err(usage)?,
        fixed: Fixed::parse(&args.fix, &[model.params()]).map_err(usage)?,
        lobes: usize::from(args.lobes),
        ..FitConfig::default()
    };
    brdfkit::fit::validate(model, &config).map_err(usage)?;
    let max_theta = match args.max_theta {
        Some(d) if !(d > 0.0 && d <= 90.0) => {
            return Err(usage(format!("--max-theta {d} is not in (0, 90] degrees")))
        }
        d => d.map(f64::to_radians),
    };
    // The readers' errors name the file: no context that repeats it.
    let samples = load_samples(
        &args.file,
        &LoadOptions {
            max_theta,
            merl_cell: args.merl_cell,
        },
    )?;
    if let (Some(d), true) = (args.max_theta, samples.is_empty()) {
        anyhow::bail!(
            "{}: --max-theta {d} drops every sample (none has both θi and θv ≤ {d}°)",
            brdfkit::measured::display_path(&args.file).display()
        );
    }
    let t_load = t0.elapsed().as_secs_f64();
    let report = fit(&samples, model, &config).with_context(|| {
        format!(
            "fitting {} to {}",
            model,
            brdfkit::measured::display_path(&args.file).display()
        )
    })?;
    let stdout = std::io::stdout();
    let mut w = stdout.lock();
    if args.json {
        writeln!(w, "{}", serde_json::to_string(&report)?)?;
    } else {
        print_table(&mut w, &report, &args.file, t_load)?;
    }
    w.flush()?;
    Ok(())
}

fn fmt_value(v: &ParamValue) -> String {
    match v {
        ParamValue::Number(x) => format!("{x:.6}"),
        ParamValue::Word(w) => w.clone(),
        ParamValue::Channels(xs) => {
            if xs.len() <= 3 {
                xs.iter()
                    .map(|x| format!("{x:.6}"))
                    .collect::<Vec<_>>()
                    .join(" : ")
            } else {
                let (lo, hi) = xs
                    .iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                        (a.min(x), b.max(x))
                    });
                format!("{} bands, {lo:.4} … {hi:.4}", xs.len())
            }
        }
    }
}

fn print_table(
    w: &mut impl Write,
    r: &FitReport,
    file: &std::path::Path,
    t_load: f64,
) -> std::io::Result<()> {
    writeln!(
        w,
        "{} fit of {} ({} samples, metric {}, solver {})",
        r.model,
        file.display(),
        r.samples,
        r.metric,
        r.solver
    )?;
    for (k, v) in &r.params {
        writeln!(w, "  {k:<10} {}", fmt_value(v))?;
    }
    let e = &r.error;
    writeln!(w, "  {:<16} {:.6e}", "metric RMSE", e.metric_rmse)?;
    writeln!(w, "  {:<16} {:.6e}", "RMSE (1/sr)", e.rmse)?;
    writeln!(w, "  {:<16} {:.6e}", "relative RMSE", e.relative_rmse)?;
    writeln!(w, "  {:<16} {:.6e}", "max |error|", e.max_abs)?;
    writeln!(
        w,
        "  {:<16} {} ({} iterations, {} evaluations)",
        "converged", r.converged, r.iterations, r.evaluations
    )?;
    writeln!(
        w,
        "  {:<16} {:.4} s fit, {:.4} s reading",
        "time", r.seconds, t_load
    )?;
    for (k, c) in &r.colours {
        writeln!(
            w,
            "  colour of {k:<6} {} (xy {:.4}, {:.4}; under D65{})",
            c.hex,
            c.xy[0],
            c.xy[1],
            if c.in_gamut { "" } else { ", outside sRGB" }
        )?;
    }
    for (k, v) in &r.std_errors {
        writeln!(w, "  ± {k:<8} {}", fmt_value(v))?;
    }
    for n in &r.notes {
        writeln!(w, "  note: {n}")?;
    }
    Ok(())
}
