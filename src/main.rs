//! The `brdfkit` command line: a thin layer over the library.
//!
//! Exit codes: 0 success, 1 runtime error (bad file, failed fit), 2 usage error
//! (a bad flag or a bad value given on the command line), 130 after SIGINT and
//! 143 after SIGTERM (128 + the signal; temporary files are removed first).

use std::process::ExitCode;

mod cli;

/// The binary's allocator (feature `mimalloc`, on with `cli`): one arena,
/// reused after a free, where the system allocator gives large blocks back
/// to the kernel and faults in fresh pages. The 1M-row Phong fit in a fresh
/// process: 0.0748 → 0.0607 s (median of 15 alternated runs). Built without
/// transparent huge pages (`no_thp`, see Cargo.toml): fit after a SciPy run
/// 35.5 → 22.0 ms (medians of 6 alternated runs, README "Measured numbers").
#[cfg(feature = "mimalloc")]
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

/// On SIGINT or SIGTERM: remove the temporary files and directories in
/// progress ([`brdfkit::io::remove_temporaries`]), then exit with 128 + the
/// signal number, so an interrupted run leaves no partial output behind.
fn install_signal_handler() {
    use signal_hook::consts::{SIGINT, SIGTERM};
    let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM]) else {
        // Without a handler the default action (terminate) stays: no worse than before.
        return;
    };
    std::thread::spawn(move || {
        if let Some(sig) = signals.forever().next() {
            brdfkit::io::remove_temporaries();
            std::process::exit(128 + sig);
        }
    });
}

fn main() -> ExitCode {
    install_signal_handler();
    let args = match cli::parse() {
        Ok(args) => args,
        Err(e) => {
            // clap prints help/version to stdout (exit 0) and usage errors to stderr (exit 2).
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return ExitCode::from(code);
        }
    };
    match cli::run(args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            if is_broken_pipe(&e) {
                return ExitCode::SUCCESS;
            }
            if let Some(u) = e.downcast_ref::<cli::UsageError>() {
                eprintln!("error: {u}");
                return ExitCode::from(2);
            }
            eprintln!("error: {e:#}");
            ExitCode::from(1)
        }
    }
}

fn is_broken_pipe(e: &anyhow::Error) -> bool {
    e.chain().any(|c| {
        c.downcast_ref::<std::io::Error>()
            .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
    })
}
