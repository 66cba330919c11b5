//! `brdfkit color` end to end: the built binary, its JSON, exit codes and
//! error messages.

use std::path::Path;
use std::process::{Command, Output};

fn brdfkit(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_brdfkit"))
        .args(args)
        .output()
        .expect("run brdfkit")
}

fn json(args: &[&str]) -> serde_json::Value {
    let out = brdfkit(args);
    assert!(
        out.status.success(),
        "{args:?}: {}\n{}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("one JSON object on stdout")
}

fn arr(v: &serde_json::Value, key: &str) -> Vec<f64> {
    v[key]
        .as_array()
        .unwrap_or_else(|| panic!("`{key}` is not an array: {v}"))
        .iter()
        .map(|x| x.as_f64().expect("number"))
        .collect()
}

fn close(a: &[f64], b: &[f64], tol: f64) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() <= tol)
}

fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.to_str().unwrap().to_owned()
}

#[test]
fn rgb_json_has_every_key() {
    let v = json(&["color", "--rgb", "1,0.65,0", "--json"]);
    for key in [
        "rgb",
        "hsv",
        "cmy",
        "cmyk",
        "xyz",
        "xy",
        "linear_srgb",
        "srgb8",
        "hex",
        "in_gamut",
    ] {
        assert!(v.get(key).is_some(), "missing `{key}` in {v}");
    }
    assert!(close(&arr(&v, "rgb"), &[1.0, 0.65, 0.0], 0.0));
    // The lecture's orange: hue = 60° × 0.65 = 39°.
    assert!(close(&arr(&v, "hsv"), &[39.0, 1.0, 1.0], 1e-12));
    assert!(close(&arr(&v, "cmy"), &[0.0, 0.35, 1.0], 1e-12));
    assert!(close(&arr(&v, "cmyk"), &[0.0, 0.35, 1.0, 0.0], 1e-12));
    assert_eq!(v["hex"], "#ffa600");
    assert_eq!(arr(&v, "srgb8"), vec![255.0, 166.0, 0.0]);
    assert_eq!(v["in_gamut"], true);
    // linear = decode(0.65) = ((0.65 + 0.055)/1.055)^2.4.
    let g = ((0.65f64 + 0.055) / 1.055).powf(2.4);
    assert!(close(&arr(&v, "linear_srgb"), &[1.0, g, 0.0], 1e-12));
    let xyz = arr(&v, "xyz");
    let s: f64 = xyz.iter().sum();
    assert!(close(&arr(&v, "xy"), &[xyz[0] / s, xyz[1] / s], 1e-12));
}

#[test]
fn hsv_and_cmyk_inputs() {
    // Navy: HSV (240°, 1, 0.5), the lecture's CMYK (0.5, 0.5, 0, 0.5).
    let v = json(&["color", "--hsv", "240,1,0.5", "--json"]);
    assert!(close(&arr(&v, "rgb"), &[0.0, 0.0, 0.5], 1e-12));
    assert!(close(&arr(&v, "cmyk"), &[0.5, 0.5, 0.0, 0.5], 1e-12));
    assert_eq!(v["hex"], "#000080");
    let v = json(&["color", "--cmyk", "0.5,0.5,0,0.5", "--json"]);
    assert!(close(&arr(&v, "rgb"), &[0.0, 0.0, 0.5], 1e-12));
    assert!(close(&arr(&v, "hsv"), &[240.0, 1.0, 0.5], 1e-12));
    // Maroon (0.69, 0.19, 0.38) from its CMYK (0, 0.5, 0.31, 0.31).
    let v = json(&["color", "--cmyk", "0,0.5,0.31,0.31", "--json"]);
    assert!(close(&arr(&v, "rgb"), &[0.69, 0.19, 0.38], 1e-12));
    assert!(close(&arr(&v, "hsv"), &[337.2, 0.5 / 0.69, 0.69], 1e-9));
    // A hue past 360° wraps.
    let v = json(&["color", "--hsv", "480,1,1", "--json"]);
    assert!(close(&arr(&v, "rgb"), &[0.0, 1.0, 0.0], 1e-12));
}

#[test]
fn human_table_by_default() {
    let out = brdfkit(&["color", "--rgb", "0.53,0.81,0.98"]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    for key in [
        "rgb",
        "hsv",
        "cmyk",
        "xyz",
        "xy",
        "linear_srgb",
        "srgb8",
        "hex",
        "in_gamut",
    ] {
        assert!(
            text.lines().any(|l| l.starts_with(key)),
            "no `{key}` row in\n{text}"
        );
    }
    assert!(text.contains("#87cffa"), "{text}");
    assert!(text.contains("202.6667"), "{text}");
}

#[test]
fn help_has_an_example() {
    let out = brdfkit(&["color", "--help"]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("Examples:"), "{text}");
    assert!(text.contains("brdfkit color --rgb 1,0.65,0"), "{text}");
    assert!(text.contains("Y = 1"), "{text}");
}

#[test]
fn usage_errors_exit_2() {
    for args in [
        &["color", "--rgb", "1.5,0,0"][..],
        &["color", "--rgb", "1,0"],
        &["color", "--rgb", "a,b,c"],
        &["color", "--rgb", "-0.1,0,0"],
        &["color", "--rgb", "nan,0,0"],
        &["color", "--hsv", "10,1.2,1"],
        &["color", "--cmyk", "0.5,0,0,0.8"],
        &["color", "--cmyk", "0,0,0"],
        &["color"],
        &["color", "--rgb", "1,0,0", "--hsv", "0,1,1"],
        &["color", "--rgb", "1,0,0", "--illuminant", "A"],
    ] {
        let out = brdfkit(args);
        assert_eq!(
            out.status.code(),
            Some(2),
            "{args:?}: stderr {}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(out.stdout.is_empty(), "{args:?}");
    }
    let out = brdfkit(&["color", "--rgb", "1.5,0,0"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("r = 1.5 is outside [0, 1]"), "{err}");
}

#[test]
fn bad_csv_exits_1_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        ("header.csv", "wavelength,value\n400,1\n500,1\n", "line 1"),
        ("cell.csv", "lambda_nm,value\n400,1\n500,x\n", "line 3"),
        ("nan.csv", "lambda_nm,value\n400,NaN\n500,1\n", "line 2"),
        ("order.csv", "lambda_nm,value\n500,1\n400,1\n", "line 3"),
    ];
    for (name, text, line) in cases {
        let p = write(dir.path(), name, text);
        for opt in ["--spectrum", "--reflectance"] {
            let out = brdfkit(&["color", opt, &p]);
            let err = String::from_utf8_lossy(&out.stderr);
            assert_eq!(out.status.code(), Some(1), "{name} {opt}: {err}");
            assert!(err.contains(name), "{name}: {err}");
            assert!(err.contains(line), "{name}: expected `{line}` in {err}");
        }
    }
    let missing = dir.path().join("missing.csv");
    let out = brdfkit(&["color", "--spectrum", missing.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("missing.csv"), "{err}");
    // An unknown illuminant is a usage error.
    let p = write(dir.path(), "ok.csv", "lambda_nm,value\n400,1\n700,1\n");
    let out = brdfkit(&["color", "--reflectance", &p, "--illuminant", "F2"]);
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn reflectance_and_spectrum() {
    let dir = tempfile::tempdir().unwrap();
    // The perfect white reflector: xy of the illuminant, Y = 1.
    let white = write(dir.path(), "white.csv", "lambda_nm,value\n360,1\n830,1\n");
    let v = json(&["color", "--reflectance", &white, "--json"]);
    let xy = arr(&v, "xy");
    assert!(close(&xy, &[0.31272, 0.32903], 1e-4), "{xy:?}");
    assert!((arr(&v, "xyz")[1] - 1.0).abs() < 1e-12);
    assert_eq!(v["hex"], "#ffffff");
    assert_eq!(v["in_gamut"], true);
    assert_eq!(v["illuminant"], "D65");
    let v = json(&[
        "color",
        "--reflectance",
        &white,
        "--illuminant",
        "A",
        "--json",
    ]);
    assert!(close(&arr(&v, "xy"), &[0.44757, 0.40745], 1e-4));
    let v = json(&[
        "color",
        "--reflectance",
        &white,
        "--illuminant",
        "e",
        "--json",
    ]);
    assert!(close(&arr(&v, "xy"), &[1.0 / 3.0, 1.0 / 3.0], 1e-4));

    // A pure spectral 520 nm line: outside sRGB, clipped, reported.
    let line = write(
        dir.path(),
        "line.csv",
        "lambda_nm,value\n519,0\n520,1\n521,0\n",
    );
    let v = json(&["color", "--spectrum", &line, "--json"]);
    assert_eq!(v["in_gamut"], false);
    assert!((arr(&v, "xyz")[1] - 1.0).abs() < 1e-12);
    let lin = arr(&v, "linear_srgb");
    assert!(lin[0] < 0.0, "{lin:?}");
    let rgb = arr(&v, "rgb");
    assert!(rgb.iter().all(|c| (0.0..=1.0).contains(c)), "{rgb:?}");
    let xy = arr(&v, "xy");
    assert!(close(&xy, &[0.0743, 0.8338], 2e-3), "{xy:?}");
}
