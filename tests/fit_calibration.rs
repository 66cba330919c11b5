//! The reported standard errors are calibrated: over many seeded tables of
//! one design, the spread of the estimates around the truth matches the
//! reported `std_errors` (z-RMS of every free parameter within [0.7, 1.4]),
//! for every model and metric, with 3 % multiplicative noise — the case in
//! which White's sandwich under-reported Cook–Torrance's spread 2–8×.

use brdfkit::fit::{fit, synth, FitConfig, FitReport, Metric, ParamValue};
use brdfkit::models::ModelKind;
use brdfkit::Material;

const SEEDS: u64 = 40;
const NOISE: f64 = 0.03;

fn first(v: &ParamValue) -> f64 {
    match v {
        ParamValue::Number(x) => *x,
        ParamValue::Channels(c) => c[0],
        ParamValue::Word(w) => panic!("{w}"),
    }
}

fn z_rms(model: &str, params: &str, metric: Metric, names: &[&str]) -> Vec<(String, f64)> {
    let truth = Material::from_args(model, params).unwrap();
    let kind = ModelKind::parse(model).unwrap();
    let want: Vec<f64> = names
        .iter()
        .map(|n| {
            let (_, v) = truth
                .param_values()
                .into_iter()
                .find(|(k, _)| k == n)
                .unwrap();
            match v {
                brdfkit::bases::ModelValue::Number(x) => x,
                brdfkit::bases::ModelValue::Spectrum(s) => s.at(550.0),
                brdfkit::bases::ModelValue::Word(w) => panic!("{w}"),
            }
        })
        .collect();
    let mut z2 = vec![0.0; names.len()];
    for seed in 0..SEEDS {
        let s = synth::synthesize(
            &truth,
            &synth::SynthConfig {
                samples: 3000,
                seed: 1000 + seed,
                noise: synth::Noise {
                    multiplicative: NOISE,
                    ..Default::default()
                },
                ..Default::default()
            },
        )
        .unwrap();
        let r: FitReport = fit(
            &s,
            kind,
            &FitConfig {
                metric,
                ..FitConfig::default()
            },
        )
        .unwrap();
        for (i, n) in names.iter().enumerate() {
            let se = r
                .std_errors
                .get(*n)
                .map(first)
                .unwrap_or_else(|| panic!("{model} {metric} seed {seed}: no std error of {n}"));
            // the relative metric's minimiser of Σ ((R − y)/y)² is biased
            // by −2σ² (relative) in the coefficients under multiplicative
            // noise σ: E[1/y]/E[1/y²] = (1 + σ²)/(1 + 3σ²) to second order
            let expected = if metric == Metric::Relative && n.starts_with("rho") {
                want[i] * (1.0 - 2.0 * NOISE * NOISE)
            } else {
                want[i]
            };
            let z = (first(&r.params[*n]) - expected) / se;
            z2[i] += z * z;
        }
    }
    names
        .iter()
        .zip(z2)
        .map(|(n, s)| (n.to_string(), (s / SEEDS as f64).sqrt()))
        .collect()
}

fn check(model: &str, params: &str, names: &[&str]) {
    let mut bad = Vec::new();
    for metric in Metric::ALL {
        for (n, z) in z_rms(model, params, metric, names) {
            eprintln!("{model} {metric} {n}: z-RMS {z:.3}");
            if !(0.7..=1.4).contains(&z) {
                bad.push(format!("{metric} {n}: {z:.3}"));
            }
        }
    }
    assert!(bad.is_empty(), "{model}: uncalibrated {bad:?}");
}

#[test]
fn lambert_errors_are_calibrated() {
    check("lambert", "rho_d=0.4", &["rho_d"]);
}

#[test]
fn phong_errors_are_calibrated() {
    check(
        "phong",
        "rho_d=0.3,rho_s=0.5,f=50,lobe=mirror",
        &["rho_d", "rho_s", "f"],
    );
}

#[test]
fn cook_torrance_errors_are_calibrated() {
    check(
        "cook-torrance",
        "rho_d=0.25,rho_s=0.5,m=0.15,f0=0.1",
        &["rho_d", "rho_s", "m", "f0"],
    );
}

#[test]
fn oren_nayar_errors_are_calibrated() {
    // no separate diffuse term: ρd is the lobe's coefficient
    check("oren-nayar", "rho_d=0.5,sigma=0.5", &["rho_d", "sigma"]);
}
