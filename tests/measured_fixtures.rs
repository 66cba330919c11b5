//! The files under `fixtures/measured/` are made by this test:
//! `BRDFKIT_REGEN_FIXTURES=1 cargo test --release --test measured_fixtures`
//! writes them; a plain run checks that the committed files still read as
//! the generators say (values to 1e-12, since libm may differ in the last
//! digit across platforms) and that the broken ones fail as documented.

use brdfkit::measured::{astm, csv, load_samples, LoadOptions};
use brdfkit::models::{Lobe, Norm, Phong};
use brdfkit::{Channels, Error, Material, SampleSet, Spectrum};
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

fn dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/measured")
}

/// A small gonioreflectometer-like grid: φi = 0, θi ∈ {20, 40, 60, 80}°,
/// θv ∈ {0, 15, …, 75}°, φv = π + {−0.6, −0.4, …, 0.6}.
fn grid() -> (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>) {
    let (mut ti, mut pi, mut tv, mut pv) = (vec![], vec![], vec![], vec![]);
    for a in 1..=4 {
        for b in 0..6 {
            for c in -3..=3 {
                ti.push((20.0 * a as f64).to_radians());
                pi.push(0.0);
                tv.push((15.0 * b as f64).to_radians());
                pv.push(PI + 0.2 * c as f64);
            }
        }
    }
    (ti, pi, tv, pv)
}

/// Spectral Phong: ρd(λ) rising from 0.1 at 400 nm to 0.5 at 700 nm, ρs = 0.3, f = 40.
fn phong_spectral() -> SampleSet {
    let lambda: Vec<f64> = (0..11).map(|i| 400.0 + 30.0 * i as f64).collect();
    let rho_d: Vec<f64> = lambda
        .iter()
        .map(|l| 0.1 + 0.4 * (l - 400.0) / 300.0)
        .collect();
    let m = Phong::new(
        Spectrum::sampled(lambda.clone(), rho_d).unwrap(),
        0.3.into(),
        40.0,
        Lobe::Mirror,
        Norm::Energy,
    )
    .unwrap();
    let (ti, pi, tv, pv) = grid();
    SampleSet::from_brdf(&m, ti, pi, tv, pv, Channels::Spectral(lambda), None).unwrap()
}

/// RGB Cook–Torrance rho_d=0.1:0.2:0.3, rho_s=0.5, m=0.2, f0=0.04.
fn cook_torrance_rgb() -> SampleSet {
    let m =
        Material::from_args("cook-torrance", "rho_d=0.1:0.2:0.3,rho_s=0.5,m=0.2,f0=0.04").unwrap();
    let (ti, pi, tv, pv) = grid();
    SampleSet::from_brdf(&m, ti, pi, tv, pv, Channels::Rgb, None).unwrap()
}

fn merl_header(dims: [i32; 3]) -> Vec<u8> {
    dims.iter().flat_map(|d| d.to_le_bytes()).collect()
}

/// Broken files: (name, bytes, what the error message must contain).
fn broken() -> Vec<(&'static str, Vec<u8>, &'static str)> {
    let head = "theta_i,phi_i,theta_v,phi_v,value\n";
    let astm_head = "SAMPLE_NAME broken\nNUM_POINTS 3\nVARS theta_i,phi_i,theta_s,phi_s,500nm\n\n";
    let mut truncated = merl_header([90, 90, 180]);
    truncated.extend_from_slice(&[0; 1000]);
    let mut wrong = merl_header([90, 90, 360]);
    wrong.extend_from_slice(&[0; 64]);
    let mut negative = merl_header([90, -90, 180]);
    negative.extend_from_slice(&[0; 64]);
    vec![
        (
            "negative.csv",
            format!("{head}0.1,0,0.2,3.1,0.5\n0.1,0,0.2,3.1,-0.5\n").into_bytes(),
            "line 3, column value",
        ),
        (
            "nan.csv",
            format!("{head}0.1,0,0.2,3.1,NaN\n").into_bytes(),
            "line 2, column value",
        ),
        (
            "text.csv",
            format!("{head}0.1,0,abc,3.1,0.5\n").into_bytes(),
            "line 2, column theta_v",
        ),
        (
            "theta_range.csv",
            format!("{head}1.7,0,0.2,3.1,0.5\n").into_bytes(),
            "line 2, column theta_i",
        ),
        (
            "unknown_column.csv",
            b"theta_i,phi_i,theta_v,phi_v,value,colour\n".to_vec(),
            "column colour",
        ),
        (
            "missing_column.csv",
            b"theta_i,phi_i,theta_v,value\n0.1,0,0.2,0.5\n".to_vec(),
            "column phi_v",
        ),
        (
            "fields.csv",
            format!("{head}0.1,0,0.2,3.1\n").into_bytes(),
            "line 2",
        ),
        ("header_only.csv", head.as_bytes().to_vec(), "no data rows"),
        ("empty.csv", Vec::new(), "empty file"),
        (
            "non_utf8.csv",
            format!("{head}0.1,0,0.2,3.1,0.#5\n").into_bytes(),
            "UTF-8",
        ),
        (
            "short.astm",
            format!("{astm_head}0.5,0,0.5,3.14,0.1\n").into_bytes(),
            "NUM_POINTS",
        ),
        (
            "negative.astm",
            format!("{astm_head}0.5,0,0.5,3.14,0.1\n0.5,0,0.5,3.14,-1\n0.5,0,0.5,3.14,0.1\n")
                .into_bytes(),
            "line 6, column 500nm",
        ),
        ("truncated.binary", truncated, "byte offset 1012"),
        ("wrong_dims.binary", wrong, "90×90×360"),
        ("negative_dims.binary", negative, "byte offset 4"),
        (
            "overflow_dims.binary",
            merl_header([i32::MAX, i32::MAX, 2]),
            "overflow",
        ),
    ]
    .into_iter()
    .map(|(n, b, m)| {
        // A `str` cannot hold the invalid byte: `#` stands for it.
        let b = if n == "non_utf8.csv" {
            b.into_iter()
                .map(|x| if x == b'#' { 0xff } else { x })
                .collect()
        } else {
            b
        };
        (n, b, m)
    })
    .collect()
}

fn close(a: &SampleSet, b: &SampleSet) -> bool {
    let rel = |x: f64, y: f64| (x - y).abs() <= 1e-12 * x.abs().max(y.abs()).max(1e-300);
    a.len() == b.len()
        && a.channels() == b.channels()
        && [
            (a.theta_i(), b.theta_i()),
            (a.phi_i(), b.phi_i()),
            (a.theta_v(), b.theta_v()),
            (a.phi_v(), b.phi_v()),
        ]
        .iter()
        .all(|(x, y)| x.iter().zip(y.iter()).all(|(p, q)| rel(*p, *q)))
        && a.all_values()
            .iter()
            .zip(b.all_values())
            .all(|(x, y)| x.iter().zip(y).all(|(p, q)| rel(*p, *q)))
}

#[test]
fn fixtures_are_current() {
    let d = dir();
    let regen = std::env::var_os("BRDFKIT_REGEN_FIXTURES").is_some();
    let astm_path = d.join("phong_spectral.astm");
    let csv_path = d.join("cook_torrance_rgb.csv");
    if regen {
        std::fs::create_dir_all(d.join("broken")).unwrap();
        let header = vec![
            (
                "SAMPLE_NAME".to_string(),
                "synthetic spectral Phong".to_string(),
            ),
            (
                "SAMPLE_TYPE".to_string(),
                "brdfkit fixture (tests/measured_fixtures.rs)".to_string(),
            ),
            ("MEAS_NAME".to_string(), "BRDF".to_string()),
        ];
        astm::write(&astm_path, &phong_spectral(), &header, true).unwrap();
        csv::write(&csv_path, &cook_torrance_rgb(), true).unwrap();
        for (name, bytes, _) in broken() {
            brdfkit::io::write_new_bytes(&d.join("broken").join(name), true, &bytes).unwrap();
        }
    }
    if !astm_path.exists() {
        panic!("fixtures missing: run BRDFKIT_REGEN_FIXTURES=1 cargo test --release --test measured_fixtures");
    }
    let a = astm::read(&astm_path).unwrap();
    assert!(
        close(&a.samples, &phong_spectral()),
        "phong_spectral.astm is stale: regenerate"
    );
    assert_eq!(a.get("SAMPLE_NAME"), Some("synthetic spectral Phong"));
    let c = csv::read(&csv_path).unwrap();
    assert!(
        close(&c, &cook_torrance_rgb()),
        "cook_torrance_rgb.csv is stale: regenerate"
    );
    for p in [&astm_path, &csv_path] {
        assert!(std::fs::metadata(p).unwrap().len() < 200_000);
    }
    for (name, bytes, msg) in broken() {
        let p = d.join("broken").join(name);
        assert_eq!(
            std::fs::read(&p).unwrap(),
            bytes,
            "{name} is stale: regenerate"
        );
        let e = load_samples(&p, &LoadOptions::default()).unwrap_err();
        assert!(matches!(e, Error::Parse { .. }), "{name}: {e:?}");
        let m = e.to_string();
        assert!(m.contains(name) && m.contains(msg), "{name}: {m}");
    }
}
