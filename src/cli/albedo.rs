//! `brdfkit albedo`: a material's directional albedo per channel.

use brdfkit::albedo::{AlbedoTable, REPORT_ANGLES_DEG};
use std::io::Write;
use std::path::PathBuf;

/// Arguments of `brdfkit albedo`.
#[derive(Debug, clap::Args)]
#[command(after_help = "\
Examples:
  brdfkit albedo phong.json
  brdfkit albedo fit.json --theta 0,45,85 --json

MAT.json is a material ({\"model\": \"phong\", \"params\": {...}}) or the output of
`brdfkit fit --json` (its \"material\" field); `-` reads standard input.

The directional albedo a(θi) = ∫ R(ωi, ωv) cos θv dωv is the fraction of the
light arriving from θi that the material reflects: above 1 it creates energy.
It is computed per channel (r, g, b; each wavelength of a spectral material;
one value otherwise) by Gauss–Legendre quadrature on rings around the
integrand's peak, at two resolutions; the error bound printed is their
difference plus 1e-9 of the value. A note is printed (stderr, and in the JSON)
for each value above 1 by more than its bound.

--theta takes degrees in [0, 90] (default 0,30,60,80). A bad --theta is a
usage error (exit 2); an unreadable or invalid MAT.json exits 1.")]
pub struct Args {
    /// The material (JSON), or a `fit --json` report.
    material: PathBuf,
    /// Incidence angles in degrees, comma-separated.
    #[arg(long, value_name = "DEG,…")]
    theta: Option<String>,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
}

/// The angles of `--theta`: numbers in [0, 90], at least one.
fn parse_theta(text: &str) -> anyhow::Result<Vec<f64>> {
    let mut out = Vec::new();
    for cell in text.split(',') {
        let t: f64 = cell
            .trim()
            .parse()
            .map_err(|_| super::usage(format!("--theta: `{}` is not a number", cell.trim())))?;
        if !(0.0..=90.0).contains(&t) {
            return Err(super::usage(format!(
                "--theta: {t} is outside [0, 90] degrees"
            )));
        }
        out.push(t);
    }
    Ok(out)
}

/// Runs `brdfkit albedo`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let theta = match &args.theta {
        Some(t) => parse_theta(t)?,
        None => REPORT_ANGLES_DEG.to_vec(),
    };
    let material = super::render::read_material(&args.material)?;
    let table = AlbedoTable::of_material(&material, &theta);
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    if args.json {
        serde_json::to_writer_pretty(&mut out, &table)?;
        writeln!(out)?;
    } else {
        write!(out, "{:>9}", "theta_deg")?;
        for c in &table.channels {
            write!(out, " {:>12} {:>9}", c, "± bound")?;
        }
        writeln!(out)?;
        for r in &table.rows {
            write!(out, "{:>9}", r.theta_deg)?;
            for (a, e) in r.albedo.iter().zip(&r.error) {
                write!(out, " {a:>12.8} {e:>9.1e}")?;
            }
            writeln!(out)?;
        }
    }
    out.flush()?;
    for n in &table.notes {
        eprintln!("note: {n}");
    }
    Ok(())
}
