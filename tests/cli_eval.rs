//! `brdfkit eval` end to end: the binary run on temporary query files.
//!
//! Values are compared with the library's `Brdf::eval` to 1e-12 relative: the
//! binary prints f64 with Rust's shortest round-trip formatting, so parsing the
//! output recovers the value it computed, and it computes with the same
//! library call (degrees are converted as x·(π/180) on both sides).

// The binary exists only with the `cli` feature (on by default).
#![cfg(feature = "cli")]

use brdfkit::spectrum::{MONO_WAVELENGTH_NM, RGB_WAVELENGTHS_NM};
use brdfkit::{Brdf, Material};
use std::f64::consts::{FRAC_PI_2, PI};
use std::path::Path;
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_brdfkit");

fn run(args: &[&str]) -> Output {
    let out = Command::new(BIN)
        .args(args)
        .output()
        .expect("spawn brdfkit");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "brdfkit panicked: {stderr}");
    out
}

fn stdout(o: &Output) -> String {
    String::from_utf8(o.stdout.clone()).expect("UTF-8 output")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.to_str().unwrap().to_string()
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    a == b || (a - b).abs() <= tol * a.abs().max(b.abs())
}

/// About 20 direction pairs (θi, φi, θv, φv) in radians: normal incidence,
/// exact and near mirror, off-plane, retro-reflection, grazing to 89.9° and
/// π/2 − 1e-9, on the horizon (π/2) and back-facing (θ > π/2).
fn pairs() -> Vec<(f64, f64, f64, f64)> {
    let d = f64::to_radians;
    vec![
        (0.0, 0.0, 0.0, 0.0),
        (0.0, 0.0, d(60.0), 2.2),
        (d(30.0), 0.0, d(30.0), PI),
        (d(60.0), 0.4, d(60.0), 0.4 + PI),
        (d(45.0), 1.0, d(46.0), 1.0 + PI + 0.01),
        (d(45.0), 1.0, d(44.5), 1.0 + PI - 0.02),
        (d(60.0), 2.5, d(60.0), 2.5 + FRAC_PI_2),
        (d(60.0), 1.9, d(30.0), 1.9 + 2.0 * PI / 3.0),
        (d(20.0), 0.3, d(70.0), 4.0),
        (d(60.0), 1.7, d(60.0), 1.7),
        (d(10.0), 5.0, d(10.0), 5.0),
        (d(89.9), 0.0, d(89.9), PI),
        (d(89.9), 0.0, d(30.0), PI),
        (d(80.0), 0.5, d(89.9), 0.5),
        (FRAC_PI_2 - 1e-9, 0.0, FRAC_PI_2 - 1e-9, PI),
        (FRAC_PI_2, 0.0, d(30.0), PI),
        (d(30.0), 0.0, FRAC_PI_2, PI),
        (2.0, 0.0, d(30.0), PI),
        (d(30.0), 0.0, PI, 1.0),
        (PI, 0.0, PI, 0.0),
    ]
}

fn radians_csv() -> String {
    let mut s = String::from("theta_i,phi_i,theta_v,phi_v,id\n");
    for (k, (ti, pi, tv, pv)) in pairs().into_iter().enumerate() {
        s += &format!("{ti},{pi},{tv},{pv},q{k}\n");
    }
    s
}

/// The models checked: Lambert, the four Phong variants, Cook–Torrance with
/// Beckmann/GGX × V-cavity/Smith × conductor, Schlick and dielectric.
const MODELS: &[(&str, &str)] = &[
    ("lambert", "rho_d=0.4"),
    ("phong", "rho_d=0.3,rho_s=0.5,f=50"),
    ("phong", "rho_d=0.3,rho_s=0.5,f=50,lobe=halfway"),
    ("phong", "rho_d=0.3,rho_s=0.5,f=50,norm=none"),
    ("phong", "rho_d=0.3,rho_s=0.5,f=1000,lobe=halfway,norm=none"),
    (
        "cook-torrance",
        "rho_d=0,rho_s=1,m=0.2,d=beckmann,g=smith,fresnel=conductor,eta=0.2,k=3",
    ),
    (
        "cook-torrance",
        "rho_d=0,rho_s=1,m=0.05,d=ggx,g=smith,fresnel=conductor,eta=0.47,k=2.83",
    ),
    (
        "cook-torrance",
        "rho_d=0,rho_s=1,m=0.5,d=ggx,g=vcavity,fresnel=conductor,eta=1,k=2.6",
    ),
    ("cook-torrance", "rho_d=0.1,rho_s=0.8,m=0.3,f0=0.04"),
    (
        "cook-torrance",
        "rho_d=0.1,rho_s=0.8,m=0.3,d=ggx,g=smith-correlated,fresnel=dielectric,eta=1.5",
    ),
];

/// Splits an output line into the echoed input line and its `n` trailing values.
fn split_values(line: &str, n: usize) -> (String, Vec<f64>) {
    let cells: Vec<&str> = line.split(',').collect();
    let cut = cells.len() - n;
    let values = cells[cut..]
        .iter()
        .map(|c| {
            c.parse::<f64>()
                .unwrap_or_else(|_| panic!("`{c}` is not a number in `{line}`"))
        })
        .collect();
    (cells[..cut].join(","), values)
}

#[test]
fn values_match_the_library_for_every_model() {
    let dir = tempfile::tempdir().unwrap();
    let input = radians_csv();
    let q = write(dir.path(), "queries.csv", &input);
    for (model, params) in MODELS {
        let o = run(&["eval", "--model", model, "--params", params, &q]);
        assert!(o.status.success(), "{model} {params}: {}", stderr(&o));
        let text = stdout(&o);
        let mut lines = text.lines();
        assert_eq!(
            lines.next(),
            Some("theta_i,phi_i,theta_v,phi_v,id,value"),
            "header"
        );
        let mat = Material::from_args(model, params).unwrap();
        let input_lines: Vec<&str> = input.lines().skip(1).collect();
        let out_lines: Vec<&str> = lines.collect();
        assert_eq!(
            out_lines.len(),
            pairs().len(),
            "{model}: one output line per query"
        );
        for (k, ((ti, pi, tv, pv), line)) in pairs().into_iter().zip(&out_lines).enumerate() {
            let (echo, v) = split_values(line, 1);
            assert_eq!(echo, input_lines[k], "{model}: line {k} is echoed");
            let want = mat.eval(MONO_WAVELENGTH_NM, pi, ti, pv, tv);
            assert!(
                v[0].is_finite() && v[0] >= 0.0,
                "{model} line {k}: {}",
                v[0]
            );
            assert!(
                close(v[0], want, 1e-12),
                "{model} {params} line {k}: cli {} vs library {want}",
                v[0]
            );
            if ti >= FRAC_PI_2 || tv >= FRAC_PI_2 {
                assert_eq!(v[0], 0.0, "{model} line {k}: on or below the horizon");
            }
        }
        // Not all zero: the queries reach the lobes.
        assert!(out_lines.iter().any(|l| split_values(l, 1).1[0] > 0.0));
    }
}

#[test]
fn degree_columns_and_wavelengths() {
    // `_deg` columns are degrees; `lambda_nm` selects the band of an RGB
    // coefficient (610 → r, 550 → g, 465 → b); extra columns pass through.
    let dir = tempfile::tempdir().unwrap();
    let rows = [
        (0.0, 0.0, 0.0, 0.0, 610.0),
        (30.0, 10.0, 30.0, 190.0, 550.0),
        (60.0, 45.0, 50.0, 200.0, 465.0),
        (89.9, 0.0, 89.9, 180.0, 700.0),
        (100.0, 0.0, 30.0, 180.0, 550.0),
    ];
    let mut input = String::from("theta_i_deg,phi_i_deg,theta_v_deg,phi_v_deg,lambda_nm,note\n");
    for (ti, pi, tv, pv, l) in rows {
        input += &format!("{ti},{pi},{tv},{pv},{l},x\n");
    }
    let q = write(dir.path(), "deg.csv", &input);
    let params = "rho_d=0.1:0.2:0.3,rho_s=0.9:0.5:0.1,m=0.25,d=ggx,g=smith,f0=0.5:0.6:0.7";
    let o = run(&["eval", "--model", "cook-torrance", "--params", params, &q]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("theta_i_deg,phi_i_deg,theta_v_deg,phi_v_deg,lambda_nm,note,value"),
        "with lambda_nm an RGB material gives one value per row"
    );
    let mat = Material::from_args("cook-torrance", params).unwrap();
    let r = |x: f64| x * (PI / 180.0);
    for ((ti, pi, tv, pv, l), line) in rows.into_iter().zip(lines) {
        let (_, v) = split_values(line, 1);
        let want = mat.eval(l, r(pi), r(ti), r(pv), r(tv));
        assert!(close(v[0], want, 1e-12), "{line}: {want}");
        assert!(v[0].is_finite());
    }
    // The same row at 610 and 465 nm differs (the bands are really used).
    let at = |l: f64| mat.eval(l, r(10.0), r(30.0), r(190.0), r(30.0));
    assert!(at(610.0) != at(465.0));
}

#[test]
fn rgb_coefficients_give_r_g_b_columns() {
    let dir = tempfile::tempdir().unwrap();
    let input = radians_csv();
    let q = write(dir.path(), "q.csv", &input);
    for (model, params) in [
        ("lambert", "rho_d=0.1:0.5:0.9"),
        ("phong", "rho_d=0.1:0.2:0.3,rho_s=0.5,f=30,lobe=halfway"),
        (
            "cook-torrance",
            "rho_d=0,rho_s=1,m=0.2,g=smith,fresnel=conductor,eta=0.2:0.5:1.2,k=3.5:2.5:1.9",
        ),
    ] {
        let o = run(&["eval", "--model", model, "--params", params, &q]);
        assert!(o.status.success(), "{model}: {}", stderr(&o));
        let text = stdout(&o);
        let mut lines = text.lines();
        assert_eq!(
            lines.next(),
            Some("theta_i,phi_i,theta_v,phi_v,id,r,g,b"),
            "{model}"
        );
        let mat = Material::from_args(model, params).unwrap();
        let mut n = 0;
        for ((ti, pi, tv, pv), line) in pairs().into_iter().zip(lines) {
            let (_, v) = split_values(line, 3);
            for (c, lambda) in RGB_WAVELENGTHS_NM.into_iter().enumerate() {
                let want = mat.eval(lambda, pi, ti, pv, tv);
                assert!(
                    v[c].is_finite() && close(v[c], want, 1e-12),
                    "{model} {line}: channel {c} {want}"
                );
            }
            n += 1;
        }
        assert_eq!(n, pairs().len());
    }
}

#[test]
fn errors_name_what_failed_and_never_panic() {
    let dir = tempfile::tempdir().unwrap();
    let good = write(dir.path(), "good.csv", &radians_csv());
    let phong = "rho_d=0.3,rho_s=0.5,f=50";

    // Unknown model: a bad value on the command line, a usage error (exit 2)
    // naming the model.
    let o = run(&["eval", "--model", "blinn-phong", "--params", phong, &good]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("blinn-phong"), "{}", stderr(&o));

    // Unknown parameter, unknown option word, missing value, missing parameter,
    // value out of range: usage errors (exit 2).
    for (params, name) in [
        ("rho_d=0.3,rho_s=0.5,f=50,zeta=1", "zeta"),
        ("rho_d=0.3,rho_s=0.5,f=50,lobe=sideways", "lobe"),
        ("rho_d=0.3,rho_s=0.5,f=", "f"),
        ("rho_d=0.3,rho_s=0.5", "f"),
        ("rho_d=0.3,rho_s=1.5,f=50", "rho_s"),
    ] {
        let o = run(&["eval", "--model", "phong", "--params", params, &good]);
        assert_eq!(o.status.code(), Some(2), "{params}: {}", stderr(&o));
        assert!(
            stderr(&o).contains(&format!("`{name}`")),
            "{params}: {}",
            stderr(&o)
        );
        assert!(o.stdout.is_empty(), "{params}: no partial output");
    }

    // Malformed CSV lines: the message names the file and the line.
    for (text, line, what) in [
        (
            "theta_i,phi_i,theta_v,phi_v\n0.1,0,0.2,0\n0.1,0,0.2,x\n",
            "line 3",
            "phi_v",
        ),
        (
            "theta_i,phi_i,theta_v,phi_v\n0.1,0,0.2,0\n0.1,0,0.2\n",
            "line 3",
            "",
        ),
        (
            "theta_i,phi_i,theta_v,phi_v\n0.1,NaN,0.2,0\n",
            "line 2",
            "phi_i",
        ),
        (
            "theta_i,phi_i,theta_v,phi_v\n0.1,0,4.0,0\n",
            "line 2",
            "theta_v",
        ),
        ("theta_i,phi_i,theta_v\n0.1,0,0.2\n", "", "phi_v"),
    ] {
        let p = write(dir.path(), "bad_input.csv", text);
        let o = run(&["eval", "--model", "phong", "--params", phong, &p]);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{text:?}: {e}");
        assert!(
            e.contains("bad_input.csv") && e.contains(line) && e.contains(what),
            "{text:?}: {e}"
        );
    }

    // Missing file: exit 1, naming it.
    let missing = dir.path().join("no_such_file.csv");
    let o = run(&[
        "eval",
        "--model",
        "phong",
        "--params",
        phong,
        missing.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("no_such_file.csv"), "{}", stderr(&o));

    // Usage error: --model missing → exit 2.
    let o = run(&["eval", "--params", phong, &good]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--model"), "{}", stderr(&o));
    // No file argument → exit 2.
    let o = run(&["eval", "--model", "phong", "--params", phong]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
}

#[test]
fn help_exits_zero_with_an_example() {
    let o = run(&["eval", "--help"]);
    assert_eq!(o.status.code(), Some(0));
    let text = stdout(&o);
    assert!(text.contains("brdfkit eval --model"), "{text}");
    assert!(text.contains("--params"), "{text}");
}

#[test]
fn empty_query_table_prints_the_header() {
    let dir = tempfile::tempdir().unwrap();
    let p = write(dir.path(), "empty.csv", "theta_i,phi_i,theta_v,phi_v\n");
    let o = run(&["eval", "--model", "lambert", "--params", "rho_d=0.5", &p]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(stdout(&o), "theta_i,phi_i,theta_v,phi_v,value\n");
}

/// src/error.rs: `Error::Io` displays "{path}: {source}" and also marks the
/// source `#[source]`, so main's `{:#}` prints the OS message twice:
/// "error: /tmp/x.csv: No such file or directory (os error 2): No such file or
/// directory (os error 2)".
#[test]
fn missing_file_message_is_not_repeated() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("no_such_file.csv");
    let o = run(&[
        "eval",
        "--model",
        "lambert",
        "--params",
        "rho_d=0.5",
        missing.to_str().unwrap(),
    ]);
    let e = stderr(&o);
    assert_eq!(e.matches("os error").count(), 1, "{e}");
}
