//! `brdfkit compare` end to end.
#![cfg(feature = "cli")]

use brdfkit::models::ModelKind;
use brdfkit::render::Image;
use brdfkit::{Brdf, Material};
use std::fmt::Write as _;
use std::path::Path;
use std::process::{Command, Output};

fn brdfkit(args: &[&str], cwd: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_brdfkit"))
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("run brdfkit")
}

/// An RGB CSV of a Phong material on a goniometric grid.
fn write_csv(path: &Path) {
    let m = Material::from_args("phong", "rho_d=0.3:0.2:0.1,rho_s=0.4,f=40").unwrap();
    let mut s = String::from("theta_i,phi_i,theta_v,phi_v,r,g,b\n");
    for ti in [10.0f64, 30.0, 50.0, 70.0] {
        for tv in (0..=16).map(|k| f64::from(k) * 5.0) {
            for pv in (0..12).map(|k| f64::from(k) * 30.0) {
                let (ti, tv, pv) = (ti.to_radians(), tv.to_radians(), pv.to_radians());
                let rgb = brdfkit::spectrum::RGB_WAVELENGTHS_NM.map(|l| m.eval(l, 0.0, ti, pv, tv));
                let _ = writeln!(s, "{ti},0,{tv},{pv},{},{},{}", rgb[0], rgb[1], rgb[2]);
            }
        }
    }
    std::fs::write(path, s).unwrap();
}

#[test]
fn help_has_an_example() {
    let dir = tempfile::tempdir().unwrap();
    let o = brdfkit(&["compare", "--help"], dir.path());
    assert_eq!(o.status.code(), Some(0));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("Examples:") && out.contains("brdfkit compare"));
    assert!(
        out.contains("--models")
            && out.contains("--metric")
            && out.contains("--quiet")
            && out.contains("--json")
    );
    assert!(out.contains("fixtures/default.csv"));
}

#[test]
fn compare_writes_a_report_and_keeps_it_without_force() {
    let dir = tempfile::tempdir().unwrap();
    write_csv(&dir.path().join("data.csv"));
    let args = [
        "compare", "data.csv", "-o", "rep", "--size", "32", "--quiet",
    ];
    let o = brdfkit(&args, dir.path());
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let out = String::from_utf8_lossy(&o.stdout);
    // Aligned table, best first: the data are Phong.
    let first = out
        .lines()
        .find(|l| l.trim_start().starts_with("1 "))
        .unwrap();
    assert!(first.contains("phong"), "{out}");
    assert!(out.contains("report: rep/report.md") || out.contains("report: rep\\report.md"));
    assert!(
        o.stderr.is_empty(),
        "--quiet: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let rep = dir.path().join("rep");
    let md = std::fs::read_to_string(rep.join("report.md")).unwrap();
    assert!(md.contains("| rank | model | solver |"));
    for m in ["lambert", "phong", "cook-torrance"] {
        assert!(md.contains(&format!("| {m} |")), "{m} in the table");
    }
    for f in [
        "error_vs_time.png",
        "error_vs_time.svg",
        "polar_slices.png",
        "spheres.png",
        "report.html",
    ] {
        assert!(rep.join(f).exists(), "{f}");
    }
    let exrs: Vec<_> = std::fs::read_dir(&rep)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "exr"))
        .collect();
    assert!(exrs.len() >= 4);
    for p in &exrs {
        let img = Image::read_exr(p).unwrap();
        assert!(img.all_finite() && img.width() >= 32);
        let png = png::Decoder::new(std::fs::File::open(p.with_extension("png")).unwrap());
        let r = png.read_info().unwrap();
        assert_eq!(r.info().width as usize, img.width());
    }
    // Again: refused with exit 1, report kept.
    std::fs::write(rep.join("report.md"), "mine").unwrap();
    let o = brdfkit(&args, dir.path());
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(
        std::fs::read_to_string(rep.join("report.md")).unwrap(),
        "mine"
    );
    let mut forced = args.to_vec();
    forced.push("--force");
    let o = brdfkit(&forced, dir.path());
    assert_eq!(o.status.code(), Some(0));
    assert_ne!(
        std::fs::read_to_string(rep.join("report.md")).unwrap(),
        "mine"
    );
}

#[test]
fn compare_json_lists_the_fits_best_first() {
    let dir = tempfile::tempdir().unwrap();
    write_csv(&dir.path().join("data.csv"));
    let o = brdfkit(
        &[
            "compare",
            "data.csv",
            "-o",
            "rep",
            "--size",
            "16",
            "--quiet",
            "--json",
            "--models",
            "lambert,phong",
            "--solvers",
            "brent",
        ],
        dir.path(),
    );
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let fits = v["fits"].as_array().unwrap();
    assert_eq!(fits.len(), 2);
    assert_eq!(fits[0]["model"], "phong");
    let e0 = fits[0]["error"]["metric_rmse"].as_f64().unwrap();
    let e1 = fits[1]["error"]["metric_rmse"].as_f64().unwrap();
    assert!(e0 <= e1);
    assert!(v["report"].as_str().unwrap().ends_with("report.md"));
}

#[test]
fn usage_errors_exit_2_and_runtime_errors_exit_1() {
    let dir = tempfile::tempdir().unwrap();
    write_csv(&dir.path().join("data.csv"));
    for args in [
        &["compare", "data.csv", "--models", "blinn"][..],
        &["compare", "data.csv", "--models", ","],
        &["compare", "data.csv", "--metric", "l3"],
        &["compare", "data.csv", "--solvers", "newton"],
        &["compare", "data.csv", "--max-theta", "100"],
        &["compare", "data.csv", "--size", "0"],
        &["compare", "data.csv", "--fix", "f"],
        &["compare", "data.csv", "--bogus"],
    ] {
        let o = brdfkit(args, dir.path());
        assert_eq!(
            o.status.code(),
            Some(2),
            "{args:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
    assert!(
        !dir.path().join("brdfkit-report").exists(),
        "nothing written on usage errors"
    );
    let o = brdfkit(&["compare", "missing.csv", "--quiet"], dir.path());
    assert_eq!(o.status.code(), Some(1));
    std::fs::write(
        dir.path().join("bad.csv"),
        "theta_i,phi_i,theta_v,phi_v,value\n0.1,0,0.2,x,1\n",
    )
    .unwrap();
    let o = brdfkit(&["compare", "bad.csv", "--quiet"], dir.path());
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("bad.csv"));
}

#[test]
fn compare_runs_on_the_bundled_fixture() {
    let fixture = Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/default.csv");
    if !fixture.exists() {
        eprintln!("skipped: {} not present yet", fixture.display());
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let o = brdfkit(&["compare", "--quiet", "--size", "32"], dir.path());
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let rep = dir.path().join("brdfkit-report");
    assert!(rep.join("report.md").exists());
    assert!(Image::read_exr(&rep.join("spheres.exr"))
        .unwrap()
        .all_finite());
}

#[test]
fn compare_models_all_fits_every_family_once() {
    let dir = tempfile::tempdir().unwrap();
    write_csv(&dir.path().join("data.csv"));
    let o = brdfkit(
        &[
            "compare",
            "data.csv",
            "-o",
            "rep",
            "--size",
            "16",
            "--quiet",
            "--json",
            "--models",
            "all,phong",
            "--solvers",
            "brent",
        ],
        dir.path(),
    );
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let mut got: Vec<String> = v["fits"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["model"].as_str().unwrap().to_string())
        .collect();
    got.sort();
    let mut want: Vec<String> = ModelKind::ALL
        .iter()
        .map(|k| k.name().to_string())
        .collect();
    want.sort();
    // every family once: `phong` after `all` is not fitted twice
    assert_eq!(got, want);
}
