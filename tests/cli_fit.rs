//! End-to-end: `brdfkit synth` writes a table, `brdfkit fit --json` gets the
//! parameters back; errors exit 1 (runtime) or 2 (usage) with a message.

use std::path::Path;
use std::process::{Command, Output};

fn brdfkit(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_brdfkit"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn synth(dir: &Path, name: &str, model: &str, params: &str, extra: &[&str]) -> String {
    let out = dir.join(name).to_string_lossy().into_owned();
    let mut args = vec!["synth", "--model", model, "--params", params, "-o", &out];
    args.extend_from_slice(extra);
    let o = brdfkit(&args);
    assert!(o.status.success(), "synth: {}", stderr(&o));
    out
}

fn fit_json(args: &[&str]) -> serde_json::Value {
    let o = brdfkit(args);
    assert!(o.status.success(), "fit {args:?}: {}", stderr(&o));
    serde_json::from_slice(&o.stdout).expect("one JSON object")
}

#[test]
fn synth_then_fit_recovers_parameters_with_the_documented_json() {
    let dir = tempfile::tempdir().unwrap();
    let csv = synth(
        dir.path(),
        "p.csv",
        "phong",
        "rho_d=0.1:0.2:0.3,rho_s=0.5,f=75,lobe=halfway",
        &["--samples", "20000", "--seed", "4"],
    );
    let j = fit_json(&["fit", &csv, "--model", "phong", "--json"]);
    for key in [
        "model",
        "params",
        "channels",
        "metric",
        "error",
        "converged",
        "iterations",
        "evaluations",
        "seconds",
        "trace",
    ] {
        assert!(j.get(key).is_some(), "missing {key}: {j}");
    }
    assert_eq!(j["model"], "phong");
    assert_eq!(j["channels"], serde_json::json!(["r", "g", "b"]));
    assert_eq!(j["params"]["lobe"], "halfway");
    let f = j["params"]["f"].as_f64().unwrap();
    assert!((f - 75.0).abs() / 75.0 < 1e-6, "f = {f}");
    let rd: Vec<f64> = j["params"]["rho_d"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    for (a, b) in rd.iter().zip([0.1, 0.2, 0.3]) {
        assert!((a - b).abs() < 1e-8, "{rd:?}");
    }
    for k in ["metric_rmse", "rmse", "relative_rmse", "max_abs"] {
        assert!(j["error"][k].as_f64().unwrap().is_finite());
    }
    let trace = j["trace"].as_array().unwrap();
    assert!(!trace.is_empty() && trace[0].as_array().unwrap().len() == 2);

    // a Cook–Torrance table with 2 % noise, fixed and free parameters
    let csv = synth(
        dir.path(),
        "ct.csv",
        "cook-torrance",
        "rho_d=0.3,rho_s=0.6,m=0.12,f0=0.05",
        &["--samples", "30000", "--noise", "0.02", "--scheme", "gonio"],
    );
    let j = fit_json(&[
        "fit",
        &csv,
        "--model",
        "cook-torrance",
        "--json",
        "--metric",
        "l2",
    ]);
    let m = j["params"]["m"].as_f64().unwrap();
    let sm = j["std_errors"]["m"].as_f64().unwrap();
    assert!((m - 0.12).abs() < 5.0 * sm, "m = {m} ± {sm}");
    let j = fit_json(&[
        "fit",
        &csv,
        "--model",
        "cook-torrance",
        "--json",
        "--fix",
        "f0=0.05,d=beckmann",
    ]);
    assert_eq!(j["params"]["f0"].as_f64().unwrap(), 0.05);
    // --max-theta drops rows
    let all = fit_json(&["fit", &csv, "--model", "lambert", "--json"]);
    let cut = fit_json(&[
        "fit",
        &csv,
        "--model",
        "lambert",
        "--json",
        "--max-theta",
        "60",
    ]);
    assert!(cut["samples"].as_u64().unwrap() < all["samples"].as_u64().unwrap());
    // the human table
    let o = brdfkit(&["fit", &csv, "--model", "phong"]);
    assert!(o.status.success());
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("RMSE") && text.contains("rho_s"), "{text}");
}

#[test]
fn synth_keeps_existing_files_and_is_reproducible() {
    let dir = tempfile::tempdir().unwrap();
    let a = synth(
        dir.path(),
        "a.csv",
        "lambert",
        "rho_d=0.5",
        &["--samples", "50", "--seed", "9"],
    );
    let before = std::fs::read(&a).unwrap();
    let o = brdfkit(&[
        "synth",
        "--model",
        "lambert",
        "--params",
        "rho_d=0.2",
        "-o",
        &a,
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("exists"), "{}", stderr(&o));
    assert_eq!(
        std::fs::read(&a).unwrap(),
        before,
        "the existing file is kept"
    );
    let b = synth(
        dir.path(),
        "b.csv",
        "lambert",
        "rho_d=0.5",
        &["--samples", "50", "--seed", "9"],
    );
    assert_eq!(std::fs::read(&b).unwrap(), before, "same seed, same bytes");
    let o = brdfkit(&[
        "synth",
        "--model",
        "lambert",
        "--params",
        "rho_d=0.2",
        "-o",
        &a,
        "--force",
    ]);
    assert!(o.status.success());
    assert_ne!(std::fs::read(&a).unwrap(), before);
}

#[test]
fn errors_exit_with_a_message_and_no_panic() {
    let dir = tempfile::tempdir().unwrap();
    let csv = synth(
        dir.path(),
        "p.csv",
        "lambert",
        "rho_d=0.5",
        &["--samples", "20"],
    );
    let missing = dir
        .path()
        .join("missing.csv")
        .to_string_lossy()
        .into_owned();
    let bad = dir.path().join("bad.csv");
    std::fs::write(
        &bad,
        "theta_i,phi_i,theta_v,phi_v,value\n0.1,0,0.2,1,0.3\n0.1,0,x,1,0.3\n",
    )
    .unwrap();
    let bad = bad.to_string_lossy().into_owned();
    let cases: Vec<(Vec<&str>, i32, &str)> = vec![
        (vec!["fit", &csv, "--model", "blinn"], 2, "blinn"),
        (
            vec!["fit", &csv, "--model", "phong", "--metric", "l3"],
            2,
            "l3",
        ),
        (
            vec!["fit", &csv, "--model", "phong", "--solver", "magic"],
            2,
            "magic",
        ),
        (
            // a bad value on the command line is a usage error (DESIGN §8)
            vec!["fit", &csv, "--model", "phong", "--fix", "q=1"],
            2,
            "q",
        ),
        (
            vec!["fit", &csv, "--model", "phong", "--fix", "f=0"],
            2,
            "`f`",
        ),
        (
            vec!["fit", &csv, "--model", "cook-torrance", "--fix", "eta=1.5"],
            2,
            "not used by fresnel=schlick",
        ),
        (
            vec!["compare", &csv, "--fix", "rho_D=0.3", "-o", "never"],
            2,
            "rho_D",
        ),
        (
            vec!["fit", &csv, "--model", "phong", "--max-theta", "120"],
            2,
            "max-theta",
        ),
        (vec!["fit", &missing, "--model", "phong"], 1, "missing.csv"),
        (vec!["fit", &bad, "--model", "phong"], 1, "line 3"),
        (vec!["fit"], 2, "Usage"),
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
            2,
            "`rho_s`",
        ),
        (
            vec![
                "synth",
                "--model",
                "phong",
                "--params",
                "rho_d=0.3,rho_s=0.2,f=5",
                "--scheme",
                "spiral",
                "-o",
                "x.csv",
            ],
            2,
            "spiral",
        ),
    ];
    for (args, code, needle) in cases {
        let o = brdfkit(&args);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(code), "{args:?}: {e}");
        assert!(e.contains(needle), "{args:?}: {e}");
        assert!(!e.contains("panicked"), "{args:?}: {e}");
    }
    for cmd in ["fit", "synth", "eval", "compare", "render", "color"] {
        let o = brdfkit(&[cmd, "--help"]);
        assert!(o.status.success(), "{cmd} --help");
        assert!(
            String::from_utf8_lossy(&o.stdout).contains("Example"),
            "{cmd} --help has no example"
        );
    }
}
