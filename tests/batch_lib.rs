//! `brdfkit::batch::fit_many`: input-major order, each result equal to a
//! single `fit`, a bad input an error in its own places only; the journal
//! key helpers.

use brdfkit::batch::{fit_many, parse_key, samples_sha256, settings_key, Input, Record};
use brdfkit::fit::{fit, synth, FitConfig, Metric};
use brdfkit::measured::LoadOptions;
use brdfkit::models::ModelKind;
use brdfkit::{Error, Material};

fn table(params: &str, seed: u64) -> brdfkit::SampleSet {
    let m = Material::from_args("phong", params).unwrap();
    synth::synthesize(
        &m,
        &synth::SynthConfig {
            samples: 3000,
            seed,
            ..Default::default()
        },
    )
    .unwrap()
}

#[test]
fn fit_many_is_input_major_and_equals_single_fits() {
    let a = table("rho_d=0.2,rho_s=0.5,f=30", 1);
    let b = table("rho_d=0.1,rho_s=0.7,f=300", 2);
    let inputs = [
        Input::samples("a", a.clone()),
        Input::Path("definitely/missing.csv".into()),
        Input::samples("b", b.clone()),
    ];
    let models = [ModelKind::Lambert, ModelKind::Phong];
    let config = FitConfig {
        metric: Metric::Cosine,
        ..FitConfig::default()
    };
    let out = fit_many(&inputs, &models, &config);
    assert_eq!(out.len(), 6);
    for (i, s) in [(0, &a), (2, &b)] {
        for (j, &m) in models.iter().enumerate() {
            let got = out[i * 2 + j].as_ref().expect("a fit");
            let want = fit(s, m, &config).unwrap();
            assert_eq!(got.model, m);
            assert_eq!(got.params, want.params);
            assert_eq!(got.error, want.error);
        }
    }
    for j in 0..2 {
        match &out[2 + j] {
            Err(Error::Io { path, .. }) => assert!(path.ends_with("missing.csv")),
            other => panic!("expected an I/O error, got {other:?}"),
        }
    }
}

#[test]
fn a_fixed_name_no_model_has_fails_every_place() {
    let config = FitConfig::with_fixed(ModelKind::Phong, "f=50").unwrap();
    let out = fit_many(
        &[Input::samples("a", table("rho_d=0.2,rho_s=0.5,f=30", 1))],
        &[ModelKind::Lambert],
        &config,
    );
    assert!(matches!(&out[0], Err(Error::Param { name, .. }) if name == "f"));
}

#[test]
fn keys_and_hashes_tell_settings_and_tables_apart() {
    let a = table("rho_d=0.2,rho_s=0.5,f=30", 1);
    let b = table("rho_d=0.2,rho_s=0.5,f=30", 2);
    assert_eq!(samples_sha256(&a), samples_sha256(&a.clone()));
    assert_ne!(samples_sha256(&a), samples_sha256(&b));
    let load = LoadOptions::default();
    let base = settings_key(ModelKind::Phong, &FitConfig::default(), &load);
    let cos = FitConfig {
        metric: Metric::Cosine,
        ..FitConfig::default()
    };
    assert_ne!(base, settings_key(ModelKind::Phong, &cos, &load));
    let cut = LoadOptions {
        max_theta: Some(1.0),
        ..load
    };
    assert_ne!(
        base,
        settings_key(ModelKind::Phong, &FitConfig::default(), &cut)
    );
    // A record's line carries its key; a failure's line has none.
    let ok = Record {
        input: "a".into(),
        bytes: None,
        sha256: Some(samples_sha256(&a)),
        model: ModelKind::Phong,
        settings: base.clone(),
        result: fit(&a, ModelKind::Phong, &FitConfig::default()),
    };
    let line = ok.to_line().unwrap();
    assert_eq!(parse_key(line.as_bytes()), ok.key());
    assert!(ok.key().is_some());
    let bad = Record {
        result: Err(Error::Data("broken".into())),
        ..ok
    };
    let line = bad.to_line().unwrap();
    let v: serde_json::Value = serde_json::from_str(&line).unwrap();
    assert_eq!(v["error"], "invalid data: broken");
    assert_eq!(parse_key(line.as_bytes()), None);
    assert_eq!(parse_key(b"{\"model\":\"phong\",\"par"), None);
}
