//! Argument parsing (clap derive) and dispatch to one module per command.

use clap::{Parser, Subcommand};

mod albedo;
mod batch;
mod color;
mod compare;
mod eval;
mod export;
mod fit;
mod render;
mod synth;
mod view;

/// An error in how the command was called (exit code 2).
#[derive(Debug)]
pub struct UsageError(pub String);

impl std::fmt::Display for UsageError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for UsageError {}

/// A usage error (exit 2) with the message `e`.
pub fn usage(e: impl std::fmt::Display) -> anyhow::Error {
    anyhow::Error::new(UsageError(e.to_string()))
}

/// Bytes of memory a request may use: `MemAvailable` from `/proc/meminfo`,
/// else `MemTotal`, else 4 GiB (a machine that does not say).
pub fn available_memory() -> u64 {
    const FALLBACK: u64 = 4 << 30;
    let Ok(text) = std::fs::read_to_string("/proc/meminfo") else {
        return FALLBACK;
    };
    let field = |key: &str| {
        text.lines()
            .find_map(|l| l.strip_prefix(key))
            .and_then(|rest| {
                rest.trim()
                    .trim_end_matches("kB")
                    .trim()
                    .parse::<u64>()
                    .ok()
            })
            .map(|kib| kib.saturating_mul(1024))
    };
    field("MemAvailable:")
        .or_else(|| field("MemTotal:"))
        .unwrap_or(FALLBACK)
}

/// Refuses (a usage error: the size came from the command line) a request
/// estimated at `bytes` that cannot fit in the available memory.
pub fn check_memory(what: &str, bytes: u128) -> anyhow::Result<()> {
    let avail = available_memory();
    if bytes > u128::from(avail) {
        let gib = |b: u128| b as f64 / f64::from(1u32 << 30);
        return Err(usage(format!(
            "{what} needs about {:.1} GiB of memory, more than the {:.1} GiB available: \
             ask for less",
            gib(bytes),
            gib(u128::from(avail))
        )));
    }
    Ok(())
}

/// The help of a `--model` option: every family's name, from the table of
/// families.
fn model_help() -> String {
    format!("Model: {}", brdfkit::models::ModelKind::names_text())
}

/// The help of a `--models` option.
fn models_help() -> String {
    format!(
        "Models to fit, comma-separated: {}",
        brdfkit::models::ModelKind::names_text()
    )
}

/// The closing paragraph of a help text that takes `k=v` parameters: each
/// family's parameters with their ranges, from the parameter tables.
fn parameters_help() -> String {
    format!(
        "Parameters per model (ranges from the models' tables; an RGB value is r:g:b):\n{}",
        brdfkit::models::ModelKind::parameters_text()
    )
}

/// The value of `--merl-cell` (`lower` or `centre`), for clap.
fn parse_merl_cell(s: &str) -> Result<brdfkit::measured::merl::MerlCell, String> {
    brdfkit::measured::merl::MerlCell::parse(s).map_err(|e| e.to_string())
}

/// Fit, compare and evaluate reflection models on measured BRDF data.
#[derive(Debug, Parser)]
#[command(name = "brdfkit", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Evaluate a model at the direction pairs of a CSV file.
    Eval(eval::Args),
    /// Write synthetic measurements of a model to a CSV file.
    Synth(synth::Args),
    /// Fit a model to a measured or synthetic BRDF table.
    Fit(fit::Args),
    /// Fit several models to one table and write a report with pictures.
    Compare(compare::Args),
    /// Render spheres of a material, or the lecture's figures.
    Render(render::Args),
    /// Convert a colour between RGB, HSV, CMY(K), XYZ and spectra.
    Color(color::Args),
    /// Fit many inputs with many models into a resumable JSON-lines file.
    Batch(batch::Args),
    /// Print a material's directional albedo per channel (the energy check).
    Albedo(albedo::Args),
    /// Serve an interactive explorer of tables and their fits on 127.0.0.1.
    View(view::Args),
    /// Write a fitted material for a renderer (Mitsuba 3, glTF, MaterialX, OpenPBR, pbrt-v4).
    Export(export::Args),
}

/// Parses the command line.
pub fn parse() -> Result<Cli, clap::Error> {
    Cli::try_parse()
}

/// Runs the parsed command.
pub fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Eval(a) => eval::run(a),
        Command::Synth(a) => synth::run(a),
        Command::Fit(a) => fit::run(a),
        Command::Compare(a) => compare::run(a),
        Command::Render(a) => render::run(a),
        Command::Color(a) => color::run(a),
        Command::Batch(a) => batch::run(a),
        Command::Albedo(a) => albedo::run(a),
        Command::View(a) => view::run(a),
        Command::Export(a) => export::run(a),
    }
}
