//! `brdfkit eval`: a model, or a tabulated table, evaluated at the direction
//! pairs of a CSV file.

use anyhow::Context;
use brdfkit::measured::merl::MerlCell;
use brdfkit::measured::{
    format_number, format_of, load_brdf_with, queries, rgl, Format, LoadOptions,
};
use brdfkit::spectrum::RGB_WAVELENGTHS_NM;
use brdfkit::{Brdf, Material};
use std::io::Write;
use std::path::PathBuf;

/// The help text after the options: examples, then every family's
/// parameters from the tables.
fn after_help() -> String {
    format!("{AFTER_HELP}\n\n{}", super::parameters_help())
}

const AFTER_HELP: &str = "\
Examples:
  brdfkit eval --model phong --params rho_d=0.3,rho_s=0.5,f=50 queries.csv
  brdfkit eval --model cook-torrance \\
      --params rho_d=0,rho_s=1,m=0.2,d=ggx,g=smith,fresnel=conductor,eta=0.2,k=3 queries.csv
  brdfkit eval --material fit.json queries.csv
  brdfkit eval --data blue-metallic-paint.binary queries.csv
  brdfkit eval --data acrylic.bsdf queries.csv
  brdfkit eval --data m003_carpet01.bin queries.csv

--material evaluates the material in a JSON file: a material
({\"model\": \"phong\", \"params\": {...}}) or the output of `brdfkit fit --json`
(its \"material\" field), with the same output as --model.

--data evaluates a tabulated table (MERL .binary, RGL .bsdf, UTIA .bin, EXR) as
the library's tabulated Brdf does (MERL: trilinear; RGL: Mitsuba 3's measured
plugin divided by cos θv; UTIA: linear in each of θi, φi, θv, φv, φ periodic,
the 60°–75° interval extended linearly to 90°, clamped at 0), with the same
output columns: r, g, b for an RGB table, value for a spectral one (at
lambda_nm).

QUERIES.csv has a header with theta_i, phi_i, theta_v, phi_v in radians (or the
same names with _deg), optionally lambda_nm; other columns are copied through.
θ ∈ [0, π] is accepted: a direction on or below the horizon gives 0.
The output is the input CSV with a `value` column (1/sr) appended — or `r, g, b`
when a coefficient is RGB and there is no lambda_nm column. Columns of QUERIES
named value, r, g or b (an earlier evaluation, or a measured table) are
replaced: they are dropped from the copy (a note on stderr says so) and the new
results appended, so the output never has two columns of one name.
QUERIES may be `-` for standard input. Comment lines (#) and blank lines are
skipped. A bad --model or --params value is a usage error (exit 2); a bad
QUERIES file exits 1.";

/// Arguments of `brdfkit eval`.
#[derive(Debug, clap::Args)]
#[command(after_help = after_help())]
pub struct Args {
    /// Model (the list: `--help`).
    #[arg(long, help = super::model_help(), required_unless_present_any = ["data", "material"], conflicts_with_all = ["data", "material"])]
    model: Option<String>,
    /// A material JSON file (or a `fit --json` report) to evaluate.
    #[arg(long, value_name = "MAT.json", conflicts_with_all = ["data", "params"])]
    material: Option<PathBuf>,
    /// A tabulated table to evaluate instead of a model.
    #[arg(long, value_name = "TABLE")]
    data: Option<PathBuf>,
    /// Where a MERL cell stands (with --data): lower (default) or centre.
    #[arg(long, value_name = "lower|centre", default_value = "lower", value_parser = super::parse_merl_cell)]
    merl_cell: MerlCell,
    /// Parameters and options, `k=v,k=v`.
    #[arg(long, default_value = "")]
    params: String,
    /// CSV of direction pairs (`-`: standard input).
    queries: PathBuf,
}

/// The BRDF to evaluate and whether it is RGB.
fn target(args: &Args) -> anyhow::Result<(Box<dyn Brdf>, bool)> {
    if let Some(path) = &args.data {
        let rgb = match format_of(path)? {
            Format::Rgl => matches!(rgl::RglTable::read(path)?.colour(), rgl::RglColour::Rgb),
            Format::Astm | Format::Csv => anyhow::bail!(
                "{}: --data takes a tabulated table (MERL .binary, RGL .bsdf, UTIA .bin, EXR), \
                 not a sample list",
                path.display()
            ),
            _ => true,
        };
        let opts = LoadOptions {
            merl_cell: args.merl_cell,
            ..LoadOptions::default()
        };
        let b =
            load_brdf_with(path, &opts).with_context(|| format!("reading {}", path.display()))?;
        return Ok((b, rgb));
    }
    if let Some(path) = &args.material {
        let material = super::render::read_material(path)?;
        let rgb = material.is_rgb();
        return Ok((Box::new(material), rgb));
    }
    let model = args.model.as_deref().unwrap_or_default();
    let material = Material::from_args(model, &args.params)
        .map_err(|e| super::usage(format!("model {model}: {e}")))?;
    let rgb = material.is_rgb();
    Ok((Box::new(material), rgb))
}

/// Runs `brdfkit eval`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let (material, is_rgb) = target(&args)?;
    let mut q = queries::read(&args.queries)?;
    let dropped = q.drop_columns(&["value", "r", "g", "b"]);
    if !dropped.is_empty() {
        eprintln!(
            "note: {}: the column(s) {} are replaced by the new results",
            queries_name(&args.queries),
            dropped.join(", ")
        );
    }
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    let rgb = is_rgb && q.lambda_nm.is_none();
    writeln!(out, "{},{}", q.header, if rgb { "r,g,b" } else { "value" })?;
    for k in 0..q.lines.len() {
        let at = |l: f64| material.eval(l, q.phi_i[k], q.theta_i[k], q.phi_v[k], q.theta_v[k]);
        if rgb {
            let [r, g, b] = RGB_WAVELENGTHS_NM.map(|l| format_number(at(l)));
            writeln!(out, "{},{r},{g},{b}", q.lines[k])?;
        } else {
            let l = q
                .lambda_nm
                .as_ref()
                .map_or(brdfkit::spectrum::MONO_WAVELENGTH_NM, |l| l[k]);
            writeln!(out, "{},{}", q.lines[k], format_number(at(l)))?;
        }
    }
    out.flush()?;
    Ok(())
}

fn queries_name(p: &std::path::Path) -> String {
    brdfkit::measured::display_path(p).display().to_string()
}
