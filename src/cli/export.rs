//! `brdfkit export`: a fitted material as a renderer's material file, with
//! the error the export adds.

use anyhow::Context;
use brdfkit::export::{export_measured, read_source, ExportReport, Target};
use brdfkit::fit::Metric;
use brdfkit::measured::{load_samples, LoadOptions};
use std::io::Write;
use std::path::PathBuf;

/// Arguments of `brdfkit export`.
#[derive(Debug, clap::Args)]
#[command(after_help = "\
Examples:
  brdfkit fit krylon_blue.astm --model cook-torrance --json > fit.json
  brdfkit export fit.json --to mitsuba -o krylon.xml --data krylon_blue.astm
  brdfkit export fit.json --to mitsuba -o krylon.json        (Mitsuba dict form)
  brdfkit export fit.json --to gltf -o krylon.gltf --refit --data krylon_blue.astm
  brdfkit export material.json --to pbrt

FIT.json is the output of `brdfkit fit --json` or a material JSON
({\"model\": …, \"params\": {…}}). Targets: mitsuba (XML whose root is
<bsdf version=\"3.0.0\">; the dict form as JSON when -o ends in .json), gltf
(.gltf), materialx (standard_surface .mtlx), openpbr (open_pbr_surface .mtlx),
pbrt (pbrt-v4 MakeNamedMaterial text).

The export's error is always reported (stderr; with -o also in FILE.export.json;
--json prints it to stdout): the metric's RMSE of the fitted material and of the
exported one, and their ratio — on --data FILE when given, else on a synthetic
table of the fitted material (where the exported RMSE is the difference the
export adds). --refit fits the target's own model to --data and exports that.
The metric is the fit report's, else --metric (default l2).")]
pub struct Args {
    /// The fit report or material JSON.
    fit: PathBuf,
    /// Target: mitsuba, gltf, materialx, openpbr or pbrt.
    #[arg(long, value_parser = parse_target)]
    to: Target,
    /// Output file (default: standard output).
    #[arg(short, long)]
    output: Option<PathBuf>,
    /// Overwrite an existing output file.
    #[arg(long)]
    force: bool,
    /// The measured data: the export's error is measured on it.
    #[arg(long, value_name = "FILE")]
    data: Option<PathBuf>,
    /// Fit the target's own model to --data and export that.
    #[arg(long, requires = "data")]
    refit: bool,
    /// Metric when FIT.json is not a fit report: l2, cosine, log or relative.
    #[arg(long, value_parser = parse_metric)]
    metric: Option<Metric>,
    /// Drop samples of --data with θi or θv beyond this many degrees.
    #[arg(long)]
    max_theta: Option<f64>,
    /// Print the export report as JSON on standard output (needs -o).
    #[arg(long, requires = "output")]
    json: bool,
}

fn parse_target(s: &str) -> Result<Target, String> {
    Target::parse(s).map_err(|e| e.to_string())
}

fn parse_metric(s: &str) -> Result<Metric, String> {
    Metric::parse(s).map_err(|e| e.to_string())
}

/// Runs `brdfkit export`.
pub fn run(args: Args) -> anyhow::Result<()> {
    if let Some(t) = args.max_theta {
        if !(t.is_finite() && t > 0.0 && t <= 90.0) {
            return Err(super::usage(format!(
                "--max-theta {t}: expected degrees in (0, 90]"
            )));
        }
    }
    let text = std::fs::read_to_string(&args.fit)
        .with_context(|| format!("{}: cannot read", args.fit.display()))?;
    let source =
        read_source(&text).with_context(|| format!("{}: not a material", args.fit.display()))?;
    let metric = source.metric.or(args.metric).unwrap_or(Metric::L2);
    let data = match &args.data {
        Some(p) => Some(load_samples(
            p,
            &LoadOptions {
                max_theta: args.max_theta.map(f64::to_radians),
                ..Default::default()
            },
        )?),
        None => None,
    };
    let data_ref = data
        .as_ref()
        .zip(args.data.as_ref())
        .map(|(s, p)| (s, p.display().to_string()));
    let (ex, report) = export_measured(&source.material, args.to, data_ref, metric, args.refit)?;
    let body = match (&args.output, &ex.dict) {
        (Some(p), Some(dict)) if p.extension().is_some_and(|e| e == "json") => dict.clone(),
        _ => ex.text.clone(),
    };
    print_summary(&report);
    let report_json = serde_json::to_string_pretty(&report)? + "\n";
    match &args.output {
        Some(p) => {
            brdfkit::io::write_new_bytes(p, args.force, body.as_bytes())?;
            let mut side = p.clone().into_os_string();
            side.push(".export.json");
            brdfkit::io::write_new_bytes(&PathBuf::from(side), args.force, report_json.as_bytes())?;
            if args.json {
                std::io::stdout().write_all(report_json.as_bytes())?;
            }
        }
        None => std::io::stdout().write_all(body.as_bytes())?,
    }
    Ok(())
}

fn print_summary(r: &ExportReport) {
    let e = &r.error;
    eprintln!(
        "export to {}: {} ({}{})",
        r.target.name(),
        if r.exact { "exact" } else { "approximate" },
        r.source_model.name(),
        if r.refit { ", refit" } else { "" }
    );
    for n in &r.notes {
        eprintln!("  note: {n}");
    }
    eprintln!(
        "  {} RMSE on {}: fitted {:.6e}, exported {:.6e}, ratio {}",
        e.metric.name(),
        e.measured_on,
        e.fitted_metric_rmse,
        e.exported_metric_rmse,
        e.ratio.map_or("n/a".to_string(), |x| format!("{x:.4}"))
    );
    if let Some(r) = e.refit_metric_rmse {
        eprintln!("  the refit itself (data's channels, before conversion): {r:.6e}");
    }
}
