//! Issue 12's adversarial cases, run through the release binary: exit code,
//! message, and that no file was harmed.
#![cfg(unix)]

use std::os::unix::fs::FileTypeExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_brdfkit");
const ASTM: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/fixtures/measured/phong_spectral.astm"
);

fn run_in(dir: &Path, args: &[&str]) -> Output {
    Command::new(BIN)
        .args(args)
        .current_dir(dir)
        .output()
        .expect("run brdfkit")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn mkfifo(p: &Path) {
    let st = Command::new("mkfifo").arg(p).status().expect("mkfifo");
    assert!(st.success(), "mkfifo {}", p.display());
}

fn synth_args(out: &str) -> Vec<String> {
    [
        "synth",
        "--model",
        "lambert",
        "--params",
        "rho_d=0.5",
        "--samples",
        "20",
        "-o",
        out,
    ]
    .iter()
    .map(|s| s.to_string())
    .collect()
}

fn run_s(dir: &Path, args: &[String]) -> Output {
    let a: Vec<&str> = args.iter().map(String::as_str).collect();
    run_in(dir, &a)
}

fn entries(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// Item 1: a FIFO, a dangling symlink and a symlink to a regular file as `-o`.
#[test]
fn outputs_that_are_not_regular_files_are_never_replaced() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let fifo = d.join("pipe.csv");
    mkfifo(&fifo);
    for force in [false, true] {
        let mut a = synth_args("pipe.csv");
        if force {
            a.push("--force".into());
        }
        let o = run_s(d, &a);
        assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
        assert!(
            stderr(&o).contains("pipe.csv") && stderr(&o).contains("FIFO"),
            "{}",
            stderr(&o)
        );
        assert!(std::fs::symlink_metadata(&fifo)
            .unwrap()
            .file_type()
            .is_fifo());
    }
    // A dangling symlink: refused, and nothing is created where it points.
    std::os::unix::fs::symlink(d.join("target.csv"), d.join("dangling.csv")).unwrap();
    for force in [false, true] {
        let mut a = synth_args("dangling.csv");
        if force {
            a.push("--force".into());
        }
        let o = run_s(d, &a);
        assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
        assert!(stderr(&o).contains("dangling"), "{}", stderr(&o));
        assert!(!d.join("target.csv").exists());
    }
    // A symlink to a regular file: kept without --force, written through with it.
    std::fs::write(d.join("real.csv"), "old").unwrap();
    std::os::unix::fs::symlink(d.join("real.csv"), d.join("link.csv")).unwrap();
    let o = run_s(d, &synth_args("link.csv"));
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("exists"), "{}", stderr(&o));
    assert_eq!(std::fs::read(d.join("real.csv")).unwrap(), b"old");
    let mut a = synth_args("link.csv");
    a.push("--force".into());
    let o = run_s(d, &a);
    assert!(o.status.success(), "{}", stderr(&o));
    let meta = std::fs::symlink_metadata(d.join("link.csv")).unwrap();
    assert!(meta.file_type().is_symlink(), "the link stays a link");
    assert!(std::fs::read_to_string(d.join("real.csv"))
        .unwrap()
        .starts_with("theta_i"));
    // A directory, and `-o -` for standard output.
    std::fs::create_dir(d.join("sub")).unwrap();
    let mut a = synth_args("sub");
    a.push("--force".into());
    let o = run_s(d, &a);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(d.join("sub").is_dir());
    let o = run_s(d, &synth_args("-"));
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).starts_with("theta_i,phi_i,theta_v,phi_v,value\n"));
    assert!(!d.join("-").exists());
    // No temporaries left behind by any of it.
    assert!(
        entries(d).iter().all(|e| !e.contains(".tmp-")),
        "{:?}",
        entries(d)
    );
    // Item 13: a missing folder is reported by the user's path.
    let o = run_s(d, &synth_args("nodir/x.csv"));
    assert_eq!(o.status.code(), Some(1));
    let e = stderr(&o);
    assert!(e.contains("nodir/x.csv") && !e.contains(".tmp-"), "{e}");
}

/// Item 2: a spectral coefficient with unequal lengths is an error naming
/// the parameter (it panicked).
#[test]
fn malformed_spectra_are_errors_not_panics() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(
        d.join("m.json"),
        r#"{"model": "lambert", "params": {"rho_d": {"lambda_nm": [400, 500, 600], "values": [0.1, 0.2]}}}"#,
    )
    .unwrap();
    let o = run_in(
        d,
        &[
            "render",
            "--material",
            "m.json",
            "-o",
            "m.png",
            "--size",
            "16",
        ],
    );
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("rho_d") && e.contains("3 wavelengths and 2 values"),
        "{e}"
    );
    assert!(!d.join("m.png").exists());
}

/// Item 3: the `fit --json` report of a spectral fit renders.
#[test]
fn a_spectral_fit_report_renders() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let o = run_in(d, &["fit", ASTM, "--model", "phong", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    std::fs::write(d.join("fit.json"), &o.stdout).unwrap();
    let o = run_in(
        d,
        &[
            "render",
            "--material",
            "fit.json",
            "-o",
            "fit.png",
            "--size",
            "16",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(d.join("fit.png").exists() && d.join("fit.exr").exists());
}

/// Item 4: standard input, `/dev/stdin` and a pipe are read once.
#[test]
fn inputs_from_pipes_and_stdin() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let o = run_s(d, &synth_args("p.csv"));
    assert!(o.status.success());
    let csv = std::fs::read(d.join("p.csv")).unwrap();
    let want = run_in(d, &["fit", "p.csv", "--model", "lambert", "--json"]);
    assert!(want.status.success());
    let rho = |o: &Output| {
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        v["params"]["rho_d"].as_f64().unwrap()
    };
    for file in ["-", "/dev/stdin"] {
        let mut child = Command::new(BIN)
            .args(["fit", file, "--model", "lambert", "--json"])
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        {
            use std::io::Write;
            let mut sin = child.stdin.take().unwrap();
            sin.write_all(&csv).unwrap();
        }
        let o = child.wait_with_output().unwrap();
        assert!(o.status.success(), "{file}: {}", stderr(&o));
        assert_eq!(rho(&o), rho(&want), "{file}");
    }
    // A shell pipe, as `cat p.csv | brdfkit fit - --model lambert`.
    let o = Command::new("sh")
        .arg("-c")
        .arg(format!("cat p.csv | '{BIN}' fit - --model lambert --json"))
        .current_dir(d)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(rho(&o), rho(&want));
    // eval reads its queries from standard input too.
    let o = Command::new("sh")
        .arg("-c")
        .arg(format!(
            "printf 'theta_i,phi_i,theta_v,phi_v\\n0.1,0,0.2,3\\n' | '{BIN}' eval --model lambert --params rho_d=0.5 -"
        ))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).starts_with("theta_i,phi_i,theta_v,phi_v,value\n0.1,0,0.2,3,0.159"));
}

/// Polls until a hidden temporary of `name` appears in `dir`.
fn wait_for_temporary(dir: &Path, name: &str, limit: Duration) -> Option<PathBuf> {
    let t0 = Instant::now();
    while t0.elapsed() < limit {
        if let Some(e) = entries(dir)
            .into_iter()
            .find(|e| e.starts_with(&format!(".{name}.tmp-")))
        {
            return Some(dir.join(e));
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    None
}

/// Item 7: SIGINT and SIGTERM during a large synth remove its temporary file.
#[test]
fn interrupted_synth_leaves_nothing() {
    for (sig, code) in [("INT", 130), ("TERM", 143)] {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        let mut child = Command::new(BIN)
            .args([
                "synth",
                "--model",
                "phong",
                "--params",
                "rho_d=0.3,rho_s=0.5,f=50",
                "--samples",
                "3000000",
                "-o",
                "big.csv",
            ])
            .current_dir(d)
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let tmp = wait_for_temporary(d, "big.csv", Duration::from_secs(60));
        let tmp = tmp.unwrap_or_else(|| {
            let _ = child.kill();
            panic!("SIG{sig}: no temporary appeared (entries {:?})", entries(d))
        });
        let st = Command::new("kill")
            .args([&format!("-{sig}"), &child.id().to_string()])
            .status()
            .unwrap();
        assert!(st.success());
        let status = child.wait().unwrap();
        assert!(
            !status.success(),
            "SIG{sig}: synth finished before the signal: the test did not interrupt it"
        );
        assert_eq!(status.code(), Some(code), "SIG{sig}");
        assert!(!tmp.exists(), "SIG{sig}: {} remains", tmp.display());
        assert!(!d.join("big.csv").exists(), "SIG{sig}");
        assert!(entries(d).is_empty(), "SIG{sig}: {:?}", entries(d));
    }
}

/// Item 7: an interrupted compare leaves no partial report, and the rerun
/// is not refused.
#[test]
fn interrupted_compare_leaves_no_report() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let mut child = Command::new(BIN)
        .args(["compare", "--quiet", "--size", "512", "-o", "rep"])
        .current_dir(d)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let tmp = wait_for_temporary(d, "rep", Duration::from_secs(60));
    let Some(tmp) = tmp else {
        let _ = child.kill();
        panic!("no temporary report folder appeared ({:?})", entries(d));
    };
    Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    let status = child.wait().unwrap();
    if status.success() {
        assert!(
            d.join("rep/report.md").exists(),
            "complete when it finished"
        );
    } else {
        assert_eq!(status.code(), Some(130));
        assert!(!tmp.exists());
        assert!(!d.join("rep").exists(), "no partial report");
    }
    let o = run_in(
        d,
        &[
            "compare", "--quiet", "--size", "16", "--models", "lambert", "-o", "rep2",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(d.join("rep2/report.md").exists());
    assert!(
        entries(d).iter().all(|e| !e.contains(".tmp-")),
        "{:?}",
        entries(d)
    );
}

/// Item 8: a request that cannot fit in memory is refused up front.
#[test]
fn huge_requests_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let mut a = synth_args("x.csv");
    a[6] = "1000000000000".into();
    let o = run_s(dir.path(), &a);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("memory"), "{}", stderr(&o));
    assert!(entries(dir.path()).is_empty());
}

/// Item 9: bad values on the command line exit 2; bad files exit 1.
#[test]
fn bad_values_are_usage_errors() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(
        d.join("q.csv"),
        "theta_i,phi_i,theta_v,phi_v\n0.1,0,0.2,3\n",
    )
    .unwrap();
    let base = [
        "synth",
        "--model",
        "lambert",
        "--params",
        "rho_d=0.5",
        "-o",
        "x.csv",
    ];
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec![
                "eval",
                "--model",
                "lambert",
                "--params",
                "rho_d=-0.1",
                "q.csv",
            ],
            "rho_d",
        ),
        (vec!["eval", "--model", "nope", "q.csv"], "nope"),
        ([&base[..], &["--scheme", "grid"]].concat(), "grid"),
        ([&base[..], &["--samples", "0"]].concat(), "--samples"),
        ([&base[..], &["--noise=-0.1"]].concat(), "--noise"),
        ([&base[..], &["--outliers", "2"]].concat(), "--outliers"),
        ([&base[..], &["--noise", "NaN"]].concat(), "--noise"),
        (
            vec![
                "synth",
                "--model",
                "phong",
                "--params",
                "rho_d=0.3",
                "-o",
                "x.csv",
            ],
            "rho_s",
        ),
        (
            vec![
                "render",
                "--seed-figures",
                "--supersample",
                "3",
                "-o",
                "figs",
            ],
            "--supersample",
        ),
        (
            vec!["render", "--seed-figures", "--rgb-approx", "-o", "figs"],
            "--rgb-approx",
        ),
    ];
    for (args, needle) in cases {
        let o = run_in(d, &args);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
        assert!(e.contains(needle), "{args:?}: {e}");
    }
    assert_eq!(entries(d), vec!["q.csv"], "nothing written");
    // A data problem in a file stays exit 1.
    std::fs::write(
        d.join("bad.csv"),
        "theta_i,phi_i,theta_v,phi_v\n0.1,0,x,3\n",
    )
    .unwrap();
    let o = run_in(
        d,
        &[
            "eval",
            "--model",
            "lambert",
            "--params",
            "rho_d=0.5",
            "bad.csv",
        ],
    );
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
}

/// Item 11: result columns in the queries are replaced, not duplicated.
#[test]
fn eval_replaces_existing_result_columns() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(
        d.join("q.csv"),
        "theta_i,phi_i,value,theta_v,phi_v,id\n0.1,0,9,0.2,3,a\n",
    )
    .unwrap();
    let o = run_in(
        d,
        &[
            "eval",
            "--model",
            "lambert",
            "--params",
            "rho_d=0.5",
            "q.csv",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    let mut lines = out.lines();
    assert_eq!(lines.next(), Some("theta_i,phi_i,theta_v,phi_v,id,value"));
    assert!(lines.next().unwrap().starts_with("0.1,0,0.2,3,a,0.159"));
    assert!(stderr(&o).contains("replaced"), "{}", stderr(&o));
    std::fs::write(
        d.join("rgb.csv"),
        "theta_i,phi_i,theta_v,phi_v,r,g,b\n0.1,0,0.2,3,1,1,1\n",
    )
    .unwrap();
    let o = run_in(
        d,
        &[
            "eval",
            "--model",
            "lambert",
            "--params",
            "rho_d=0.1:0.2:0.3",
            "rgb.csv",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).starts_with("theta_i,phi_i,theta_v,phi_v,r,g,b\n0.1,0,0.2,3,0.03"));
}

/// Items 12, 13: out-of-range angles, negative spectra, short messages, ASTM
/// by content, the embedded fixture, --max-theta that drops everything.
#[test]
fn numbers_and_messages() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(
        d.join("phi.csv"),
        "theta_i,phi_i,theta_v,phi_v,value\n0.1,1e300,0.2,3,0.5\n",
    )
    .unwrap();
    let o = run_in(d, &["fit", "phi.csv", "--model", "lambert"]);
    assert_eq!(o.status.code(), Some(1));
    let e = stderr(&o);
    assert!(
        e.contains("line 2, column phi_i") && e.contains("1e300"),
        "{e}"
    );
    assert!(e.len() < 200, "no 300-digit numbers: {e}");
    assert_eq!(
        e.matches("phi.csv").count(),
        1,
        "the file is named once: {e}"
    );
    // A _deg query error is in degrees.
    std::fs::write(
        d.join("q.csv"),
        "theta_i_deg,phi_i,theta_v,phi_v\n200,0,0.2,3\n",
    )
    .unwrap();
    let o = run_in(
        d,
        &[
            "eval",
            "--model",
            "lambert",
            "--params",
            "rho_d=0.5",
            "q.csv",
        ],
    );
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("200°"), "{}", stderr(&o));
    // Negative spectrum values.
    std::fs::write(d.join("s.csv"), "lambda_nm,value\n400,0.5\n500,-0.1\n").unwrap();
    for flag in ["--spectrum", "--reflectance"] {
        let o = run_in(d, &["color", flag, "s.csv"]);
        assert_eq!(o.status.code(), Some(1), "{flag}");
        assert!(stderr(&o).contains("negative"), "{flag}: {}", stderr(&o));
    }
    // ASTM by content, whatever the name.
    std::fs::copy(ASTM, d.join("astm.csv")).unwrap();
    std::fs::copy(ASTM, d.join("astm")).unwrap();
    for name in ["astm.csv", "astm"] {
        let o = run_in(d, &["fit", name, "--model", "lambert"]);
        assert!(o.status.success(), "{name}: {}", stderr(&o));
    }
    // --max-theta that drops every sample says so.
    let o = run_in(d, &["fit", ASTM, "--model", "lambert", "--max-theta", "5"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("--max-theta 5 drops every sample"),
        "{}",
        stderr(&o)
    );
    // The default fixture is compiled in: compare works from any folder.
    let o = run_in(
        d,
        &[
            "compare", "--quiet", "--models", "lambert", "--size", "16", "-o", "r",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("bundled:default.csv"), "{}", stdout(&o));
}
