//! `brdfkit compare`: fit several models to one table and write a report
//! with pictures.

use anyhow::Context;
use brdfkit::bases::Fixed;
use brdfkit::fit::{compare, FitConfig, FitReport, Metric, SolverKind};
use brdfkit::measured::{
    display_path, format_of_bytes, load_brdf_from_bytes, load_samples_from_bytes, read_input,
    Format, LoadOptions,
};
use brdfkit::models::ModelKind;
use brdfkit::render::report::{fmt_num, ReportOptions};
use brdfkit::render::write_compare_report_with;
use brdfkit::{Brdf, Error, SampleSet};
use indicatif::{ProgressBar, ProgressStyle};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Duration;

/// The table `compare` uses when no FILE is given, compiled into the binary
/// (an installed binary has no source tree to read it from).
const DEFAULT_FIXTURE: &[u8] = include_bytes!("../../fixtures/default.csv");

/// How the bundled table is named in messages and the report.
const DEFAULT_FIXTURE_NAME: &str = "bundled:default.csv";

/// Measured tables without a grid (ASTM) are rendered by nearest-sample
/// lookup, a linear scan per evaluation: only up to this many samples.
const MAX_NEAREST_SAMPLES: usize = 20_000;

/// Arguments of `brdfkit compare`.
#[derive(Debug, clap::Args)]
#[command(after_help = concat!("\
Examples:
  brdfkit compare                      # the bundled fixture, report in ./brdfkit-report
  brdfkit compare blue.binary --models phong,cook-torrance --metric cosine -o blue-report
  brdfkit compare blue.binary --models all --metric log
  brdfkit compare data.csv --solvers brent --max-theta 80 --json --quiet

FILE may be CSV, MERL .binary, ASTM .astm or EXR, or `-` for standard input;
without FILE the fixture fixtures/default.csv, compiled into brdfkit, is used.
Every model is fitted with every solver (Lambert, which has no shape parameter,
once) and DIR receives report.md and report.html with a table of the fits
(ranked by the metric's RMSE), error-against-run-time plots, polar plots of
incidence-plane slices, and rendered spheres as PNG (sRGB) and EXR (linear):
the data's own sphere where FILE is a measured table (MERL, EXR, ASTM), then
each fit. Existing files in DIR are kept unless --force (exit 1, nothing written).
The report is written into a hidden temporary folder next to DIR and moved into
place at the end: an interrupted or failed run leaves no partial report.
Metrics: l2, cosine, log, relative. Solvers: brent, nelder-mead, lbfgs."))]
pub struct Args {
    /// The table to fit (default: the bundled fixture).
    file: Option<PathBuf>,
    /// Models to fit, comma-separated (the list: `--help`).
    #[arg(
        long,
        help = format!("{}; or all (every family)", super::models_help()),
        value_delimiter = ',',
        default_value = "lambert,phong,cook-torrance"
    )]
    models: Vec<String>,
    /// Outer solvers, comma-separated: brent, nelder-mead.
    #[arg(long, value_delimiter = ',', default_value = "brent,nelder-mead")]
    solvers: Vec<String>,
    /// Error metric: l2, cosine, log or relative.
    #[arg(long, default_value = "l2")]
    metric: String,
    /// Where a MERL cell stands: `lower` (its lower edge, the default) or `centre`.
    #[arg(long, value_name = "lower|centre", default_value = "lower", value_parser = super::parse_merl_cell)]
    merl_cell: brdfkit::measured::merl::MerlCell,
    /// Drop samples with θi or θv beyond this many degrees.
    #[arg(long, value_name = "DEG")]
    max_theta: Option<f64>,
    /// Fixed parameters and options, `k=v,…` (applied to the models that have them).
    #[arg(long, default_value = "")]
    fix: String,
    /// Output directory.
    #[arg(
        short = 'o',
        long = "output",
        value_name = "DIR",
        default_value = "brdfkit-report"
    )]
    output: PathBuf,
    /// Sphere size in pixels.
    #[arg(long, value_name = "N", default_value_t = 256)]
    size: usize,
    /// Overwrite existing files in DIR.
    #[arg(long)]
    force: bool,
    /// No progress bars.
    #[arg(long)]
    quiet: bool,
    /// Print the fit reports as JSON instead of a table.
    #[arg(long)]
    json: bool,
}

fn usage(e: impl std::fmt::Display) -> anyhow::Error {
    anyhow::Error::new(super::UsageError(e.to_string()))
}

struct Progress {
    quiet: bool,
}

impl Progress {
    fn style(template: &str) -> ProgressStyle {
        ProgressStyle::with_template(template).unwrap_or_else(|_| ProgressStyle::default_bar())
    }

    fn spinner(&self, msg: String) -> ProgressBar {
        if self.quiet {
            return ProgressBar::hidden();
        }
        let pb = ProgressBar::new_spinner();
        pb.set_style(Self::style("{spinner} {msg} {elapsed}"));
        pb.set_message(msg);
        pb.enable_steady_tick(Duration::from_millis(120));
        pb
    }

    fn bar(&self, len: usize, msg: String) -> ProgressBar {
        if self.quiet {
            return ProgressBar::hidden();
        }
        let pb = ProgressBar::new(len as u64);
        pb.set_style(Self::style(
            "{spinner} {prefix} [{bar:30}] {pos}/{len} {msg} {elapsed}",
        ));
        pb.set_prefix(msg);
        pb.enable_steady_tick(Duration::from_millis(120));
        pb
    }
}

/// The data as a BRDF for its own sphere and slice curves, where it is a
/// measured table, with how it is evaluated.
fn tabulated(
    bytes: &[u8],
    file: &Path,
    samples: usize,
    opts: &LoadOptions,
) -> anyhow::Result<Option<(Box<dyn Brdf>, String)>> {
    let note = match format_of_bytes(bytes, file)? {
        Format::Merl | Format::Exr => "trilinear interpolation in the measured MERL table",
        Format::Rgl => "the RGL table evaluated as Mitsuba 3's measured plugin does",
        Format::Utia => "linear interpolation in each angle of the measured UTIA table",
        Format::Astm if samples <= MAX_NEAREST_SAMPLES => {
            "the nearest measured sample (blocky where the table is sparse)"
        }
        Format::Astm | Format::Csv => return Ok(None),
    };
    // The reader's errors name the file.
    let brdf = load_brdf_from_bytes(bytes, file, opts)?;
    Ok(Some((brdf, note.to_string())))
}

/// Writes the report through `write` into a fresh temporary folder next to
/// `dir`, then moves it into place: renamed to `dir` when that does not
/// exist, else its files moved into `dir` (each refused, before any is
/// moved, if it exists without `force` or is not a regular file). The
/// temporary folder is registered for removal on SIGINT/SIGTERM, so the
/// report is complete or absent.
fn write_report_in_place(
    dir: &Path,
    force: bool,
    write: impl FnOnce(&Path) -> anyhow::Result<PathBuf>,
) -> anyhow::Result<PathBuf> {
    let tmp = brdfkit::io::temp_path(dir);
    brdfkit::io::create_temporary_dir(&tmp, dir)?;
    let remove = |tmp: &Path| {
        brdfkit::io::finish_temporary_dir(tmp, || {
            let _ = std::fs::remove_dir_all(tmp);
        });
    };
    let md = match write(&tmp) {
        Ok(md) => md,
        Err(e) => {
            remove(&tmp);
            return Err(e);
        }
    };
    let name = md.file_name().map(PathBuf::from).unwrap_or_default();
    let moved = brdfkit::io::finish_temporary_dir(&tmp, || -> anyhow::Result<()> {
        if std::fs::symlink_metadata(dir).is_err() && std::fs::rename(&tmp, dir).is_ok() {
            return Ok(());
        }
        let mut moves = Vec::new();
        for entry in std::fs::read_dir(&tmp).map_err(|e| Error::io(dir, e))? {
            let from = entry.map_err(|e| Error::io(dir, e))?.path();
            let to = dir.join(from.file_name().unwrap_or_default());
            moves.push((from, brdfkit::io::output_target(&to, force)?));
        }
        for (from, to) in moves {
            std::fs::rename(&from, &to).map_err(|e| Error::io(&to, e))?;
        }
        let _ = std::fs::remove_dir_all(&tmp);
        Ok(())
    });
    if let Err(e) = moved {
        remove(&tmp);
        return Err(e);
    }
    Ok(dir.join(name))
}

/// What the command line asks for, checked before any file is read.
struct Plan {
    /// The models to fit, without repeats, in the order given.
    models: Vec<ModelKind>,
    /// The outer solvers to fit each model with.
    solvers: Vec<SolverKind>,
    /// The metric and fixed parameters shared by every fit.
    config: FitConfig,
    /// `--max-theta` in radians.
    max_theta: Option<f64>,
}

/// The data read from FILE (or the bundled table).
struct Input {
    /// FILE as named in messages and the report.
    shown: PathBuf,
    /// The samples to fit.
    samples: SampleSet,
    /// The data as a BRDF, where it is a measured table, with how it is
    /// evaluated.
    table: Option<(Box<dyn Brdf>, String)>,
}

/// Runs `brdfkit compare`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let plan = plan(&args)?;
    let dir = &args.output;
    check_output(&args)?;
    let progress = Progress { quiet: args.quiet };
    let input = read_samples(&args, plan.max_theta, &progress)?;
    let reports = fit_all(&plan, &input, &progress)?;

    let opts = ReportOptions {
        sphere_size: args.size,
        force: args.force,
        source: Some(input.shown.display().to_string()),
        data_note: input.table.as_ref().map(|t| t.1.clone()),
        ..ReportOptions::default()
    };
    let pb = progress.bar(0, "report".into());
    let written = write_report_in_place(dir, args.force, |tmp| {
        Ok(write_compare_report_with(
            tmp,
            &input.samples,
            input.table.as_ref().map(|t| &*t.0),
            &reports,
            &opts,
            &mut |done, total, what| {
                pb.set_length(total as u64);
                pb.set_position(done as u64);
                pb.set_message(what.to_string());
            },
        )?)
    });
    pb.finish_and_clear();
    let md = written.with_context(|| format!("writing the report to {}", dir.display()))?;
    print_result(&args, &input, &reports, &md)
}

/// The models, solvers, fit configuration and `--max-theta` of `args`,
/// each checked (a usage error otherwise).
fn plan(args: &Args) -> anyhow::Result<Plan> {
    let models = parse_models(&args.models)?;
    let solvers = args
        .solvers
        .iter()
        .filter(|s| !s.trim().is_empty())
        .map(|s| SolverKind::parse(s))
        .collect::<brdfkit::Result<Vec<_>>>()
        .map_err(usage)?;
    if solvers.is_empty() {
        return Err(usage("--solvers lists no solver"));
    }
    let config = FitConfig {
        metric: Metric::parse(&args.metric).map_err(usage)?,
        fixed: Fixed::parse(
            &args.fix,
            &models.iter().map(|m| m.params()).collect::<Vec<_>>(),
        )
        .map_err(usage)?,
        ..FitConfig::default()
    };
    for &m in &models {
        let c = FitConfig {
            fixed: config.fixed.restricted(m.params()),
            ..config.clone()
        };
        brdfkit::fit::validate(m, &c).map_err(usage)?;
    }
    let max_theta = match args.max_theta {
        Some(d) if !(d > 0.0 && d <= 90.0) => {
            return Err(usage(format!("--max-theta {d} is not in (0, 90] degrees")))
        }
        d => d.map(f64::to_radians),
    };
    Ok(Plan {
        models,
        solvers,
        config,
        max_theta,
    })
}

/// The models `--models` lists, without repeats (a usage error when it
/// lists none).
fn parse_models(names: &[String]) -> anyhow::Result<Vec<ModelKind>> {
    // `all` stands for every family, in `ModelKind::ALL` order
    let models = names
        .iter()
        .filter(|m| !m.trim().is_empty())
        .map(|m| match m.trim() {
            "all" => Ok(ModelKind::ALL.to_vec()),
            m => ModelKind::parse(m).map(|k| vec![k]),
        })
        .collect::<brdfkit::Result<Vec<_>>>()
        .map_err(usage)?
        .concat();
    let mut unique = Vec::new();
    for m in models {
        if !unique.contains(&m) {
            unique.push(m);
        }
    }
    if unique.is_empty() {
        return Err(usage("--models lists no model"));
    }
    Ok(unique)
}

/// Checks `--size` and the output directory before any fit: a usage error
/// for a bad size or a file in its place, [`Error::Exists`] for a report
/// that would be refused.
fn check_output(args: &Args) -> anyhow::Result<()> {
    if args.size == 0 || args.size > 4096 {
        return Err(usage(format!("--size {} is not in 1..=4096", args.size)));
    }
    let dir = &args.output;
    if dir.is_file() {
        return Err(usage(format!("-o {}: not a directory", dir.display())));
    }
    // Fail before the fits when the report itself would be refused.
    let md = dir.join("report.md");
    if !args.force && md.exists() {
        return Err(Error::Exists(md).into());
    }
    Ok(())
}

/// Reads FILE (or the bundled table) under a spinner: its samples within
/// `max_theta` (radians) and, where it is a measured table, its BRDF.
fn read_samples(args: &Args, max_theta: Option<f64>, progress: &Progress) -> anyhow::Result<Input> {
    let (file, bytes) = match &args.file {
        Some(f) => (f.clone(), read_input(f)?),
        None => (
            PathBuf::from(DEFAULT_FIXTURE_NAME),
            DEFAULT_FIXTURE.to_vec(),
        ),
    };
    let shown = display_path(&file);

    let load = LoadOptions {
        max_theta,
        merl_cell: args.merl_cell,
    };
    let pb = progress.spinner(format!("reading {}", shown.display()));
    // The readers' errors name the file: no context that repeats it.
    let samples = load_samples_from_bytes(&bytes, &file, &load)
        .map_err(anyhow::Error::from)
        .and_then(|s| match max_theta {
            Some(_) if s.is_empty() => {
                let d = args.max_theta.unwrap_or_default();
                Err(anyhow::anyhow!(
                    "{}: --max-theta {d} drops every sample (none has both θi and θv ≤ {d}°)",
                    shown.display()
                ))
            }
            _ => Ok(s),
        });
    let samples = match samples {
        Ok(s) => s,
        Err(e) => {
            pb.finish_and_clear();
            return Err(e);
        }
    };
    let table = tabulated(&bytes, &file, samples.len(), &load);
    drop(bytes);
    pb.finish_and_clear();
    let table = table?;
    Ok(Input {
        shown,
        samples,
        table,
    })
}

/// Fits every model of `plan` with every solver under a progress bar; the
/// reports ranked by metric RMSE, best first.
fn fit_all(plan: &Plan, input: &Input, progress: &Progress) -> anyhow::Result<Vec<FitReport>> {
    let pb = progress.bar(plan.models.len(), "fitting".into());
    let mut reports: Vec<FitReport> = Vec::new();
    for m in &plan.models {
        pb.set_message(m.name().to_string());
        let r = compare(&input.samples, &[*m], &plan.solvers, &plan.config)
            .with_context(|| format!("fitting {} to {}", m, input.shown.display()));
        match r {
            Ok(r) => reports.extend(r),
            Err(e) => {
                pb.finish_and_clear();
                return Err(e);
            }
        }
        pb.inc(1);
    }
    pb.finish_and_clear();
    reports.sort_by(|a, b| a.error.metric_rmse.total_cmp(&b.error.metric_rmse));
    Ok(reports)
}

/// Prints the fits to standard output: as JSON with `--json`, else as a
/// table, with the path `md` of the report.
fn print_result(
    args: &Args,
    input: &Input,
    reports: &[FitReport],
    md: &Path,
) -> anyhow::Result<()> {
    let stdout = std::io::stdout();
    let mut w = stdout.lock();
    if args.json {
        let out = serde_json::json!({
            "file": input.shown.display().to_string(),
            "samples": input.samples.len(),
            "report": md.display().to_string(),
            "fits": reports,
        });
        writeln!(w, "{}", serde_json::to_string(&out)?)?;
    } else {
        print_table(&mut w, reports, &input.shown, input.samples.len(), md)?;
    }
    w.flush()?;
    Ok(())
}

fn print_table(
    w: &mut impl Write,
    reports: &[FitReport],
    file: &Path,
    n: usize,
    md: &Path,
) -> std::io::Result<()> {
    let metric = reports.first().map_or("l2", |r| r.metric.name());
    writeln!(w, "{} ({n} samples, metric {metric})", file.display())?;
    let head = [
        "rank",
        "model",
        "solver",
        "metric RMSE",
        "RMSE",
        "rel. RMSE",
        "time (s)",
        "iters",
        "converged",
    ];
    let rows: Vec<[String; 9]> = reports
        .iter()
        .enumerate()
        .map(|(k, r)| {
            [
                (k + 1).to_string(),
                r.model.name().to_string(),
                r.solver.to_string(),
                fmt_num(r.error.metric_rmse),
                fmt_num(r.error.rmse),
                fmt_num(r.error.relative_rmse),
                fmt_num(r.seconds),
                r.iterations.to_string(),
                if r.converged { "yes" } else { "no" }.to_string(),
            ]
        })
        .collect();
    let mut width = head.map(|h| h.chars().count());
    for row in &rows {
        for (c, cell) in row.iter().enumerate() {
            width[c] = width[c].max(cell.chars().count());
        }
    }
    let line = |cells: Vec<&str>| {
        cells
            .iter()
            .enumerate()
            .map(|(c, s)| {
                // Text left-aligned, numbers right-aligned.
                if (1..=2).contains(&c) || c == 8 {
                    format!("{s:<0$}", width[c])
                } else {
                    format!("{s:>0$}", width[c])
                }
            })
            .collect::<Vec<_>>()
            .join("  ")
    };
    writeln!(w, "{}", line(head.to_vec()).trim_end())?;
    for row in &rows {
        writeln!(
            w,
            "{}",
            line(row.iter().map(String::as_str).collect()).trim_end()
        )?;
    }
    writeln!(w, "report: {}", md.display())
}
