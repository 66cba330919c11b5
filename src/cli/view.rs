//! `brdfkit view`: fit every model to the given tables and serve an
//! interactive explorer of them on 127.0.0.1.

use brdfkit::fit::Metric;
use brdfkit::measured::read_input;
use brdfkit::view::{server, Session};
use std::io::Write;
use std::path::PathBuf;

/// The table `view` shows when no FILE is given, compiled into the binary.
const DEFAULT_FIXTURE: &[u8] = include_bytes!("../../fixtures/default.csv");

/// Arguments of `brdfkit view`.
#[derive(Debug, clap::Args)]
#[command(after_help = "\
Examples:
  brdfkit view                                  # the bundled fixture
  brdfkit view blue.binary chrome.binary --port 8642 --open
  brdfkit view fixtures/default.csv --port 0    # a free port; the URL is printed

Every model is fitted to every FILE on start (progress on stderr); then the
page's URL, http://127.0.0.1:PORT/, is printed alone on a line of stdout and
the server runs until SIGINT (Ctrl-C) or SIGTERM (exit 130 or 143). It listens
on 127.0.0.1 only. Every picture is computed by brdfkit: spheres of the data
(gridded tables: MERL, EXR, RGL, UTIA) and of each fit, polar incidence-plane
slices, error against run time. The JSON API is in the README.")]
pub struct Args {
    /// Tables to show: CSV, MERL .binary, ASTM .astm, EXR, RGL .bsdf or UTIA .bin
    /// (default: the bundled fixture).
    files: Vec<PathBuf>,
    /// Port on 127.0.0.1 (0: any free port).
    #[arg(long, default_value_t = 8642)]
    port: u16,
    /// Open the page in the desktop's browser (xdg-open / open).
    #[arg(long)]
    open: bool,
    /// Error metric of the fits and of the shown error: l2, cosine, log or relative.
    #[arg(long, default_value = "l2")]
    metric: String,
}

/// Runs `brdfkit view`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let metric = Metric::parse(&args.metric).map_err(super::usage)?;
    let mut session = Session::default();
    let mut progress = |line: &str| eprintln!("view: {line}");
    if args.files.is_empty() {
        session.add(
            std::path::Path::new("bundled:default.csv"),
            DEFAULT_FIXTURE,
            metric,
            &mut progress,
        )?;
    }
    for f in &args.files {
        // The readers' errors name the file.
        let bytes = read_input(f)?;
        session.add(f, &bytes, metric, &mut progress)?;
    }
    let n = session.datasets.len();
    let running = server::start(session, args.port)?;
    let url = running.url();
    eprintln!("view: serving {n} dataset(s); stop with Ctrl-C");
    {
        let mut out = std::io::stdout().lock();
        writeln!(out, "{url}")?;
        out.flush()?;
    }
    if args.open {
        open_browser(&url);
    }
    running.wait();
    Ok(())
}

/// Asks the desktop to open `url`; says so on stderr when it cannot.
fn open_browser(url: &str) {
    let opener = if cfg!(target_os = "macos") {
        "open"
    } else {
        "xdg-open"
    };
    match std::process::Command::new(opener)
        .arg(url)
        .stdin(std::process::Stdio::null())
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
    {
        Ok(_) => {}
        Err(e) => eprintln!("view: could not run {opener} ({e}): open {url} yourself"),
    }
}
