//! The `gltf` model against a plain float64 transcription of the glTF 2.0
//! specification's appendix B (written here, independently of the model's
//! A + c·B split), and a fit that recovers known glTF parameters.

use brdfkit::bases::Fixed;
use brdfkit::fit::{fit, synth, FitConfig, ParamValue};
use brdfkit::geometry::spherical_to_dir;
use brdfkit::models::{Gltf, ModelKind};
use brdfkit::{Brdf, Material};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;

/// Appendix B, B.3.2–B.3.5 as the specification writes it, with the
/// KHR_materials_ior f0 and KHR_materials_specular weight (white colour).
#[allow(clippy::too_many_arguments)]
fn appendix_b(
    base: f64,
    metallic: f64,
    roughness: f64,
    ior: f64,
    specular: f64,
    correlated: bool,
    l: [f64; 3],
    v: [f64; 3],
) -> f64 {
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let n = [0.0, 0.0, 1.0];
    let hs = [l[0] + v[0], l[1] + v[1], l[2] + v[2]];
    let len = dot(hs, hs).sqrt();
    let h = [hs[0] / len, hs[1] / len, hs[2] / len];
    let (nl, nv, nh, vh) = (dot(n, l), dot(n, v), dot(n, h), dot(v, h));
    if nl <= 0.0 || nv <= 0.0 {
        return 0.0;
    }
    let alpha = roughness * roughness;
    let a2 = alpha * alpha;
    // D: Trowbridge-Reitz with the Heaviside χ⁺(N·H)
    let d = if nh > 0.0 {
        a2 / (PI * (nh * nh * (a2 - 1.0) + 1.0).powi(2))
    } else {
        0.0
    };
    // V = G / (4 |N·L| |N·V|)
    let vis = if correlated {
        0.5 / (nl * (nv * nv * (1.0 - a2) + a2).sqrt() + nv * (nl * nl * (1.0 - a2) + a2).sqrt())
    } else {
        1.0 / ((nl.abs() + (a2 + (1.0 - a2) * nl * nl).sqrt())
            * (nv.abs() + (a2 + (1.0 - a2) * nv * nv).sqrt()))
    };
    let specular_brdf = vis * d;
    let diffuse_brdf = base / PI;
    let x = (1.0 - vh.abs()).powi(5);
    let metal_brdf = specular_brdf * (base + (1.0 - base) * x);
    let f0 = ((ior - 1.0) / (ior + 1.0)).powi(2);
    let fr = f0 + (1.0 - f0) * x;
    // fresnel_mix of KHR_materials_specular (max_value(fr) = fr for white)
    let dielectric_brdf = (1.0 - specular * fr) * diffuse_brdf + specular * fr * specular_brdf;
    (1.0 - metallic) * dielectric_brdf + metallic * metal_brdf
}

#[test]
fn eval_equals_appendix_b() {
    let mut rng = ChaCha8Rng::seed_from_u64(13);
    let mut worst = 0.0f64;
    for case in 0..400 {
        let base: f64 = rng.random_range(0.0..1.0);
        let metallic = if case % 3 == 0 {
            rng.random_range(0.0..1.0)
        } else {
            (case % 2) as f64
        };
        let roughness: f64 = rng.random_range(0.05..1.0);
        let ior: f64 = if case % 4 == 0 {
            rng.random_range(1.0..3.0)
        } else {
            1.5
        };
        let specular: f64 = if case % 5 == 0 {
            rng.random_range(0.0..1.0)
        } else {
            1.0
        };
        let correlated = case % 7 == 0;
        let g = if correlated {
            "smith-correlated"
        } else {
            "smith"
        };
        let m = Material::from_args(
            "gltf",
            &format!(
                "base_color={base},metallic={metallic},roughness={roughness},ior={ior},specular={specular},g={g}"
            ),
        )
        .unwrap();
        for _ in 0..25 {
            let (ti, pi) = (rng.random_range(0.0..1.55), rng.random_range(0.0..2.0 * PI));
            let (tv, pv) = (rng.random_range(0.0..1.55), rng.random_range(0.0..2.0 * PI));
            let (l, v) = (spherical_to_dir(ti, pi), spherical_to_dir(tv, pv));
            let want = appendix_b(
                base,
                metallic,
                roughness,
                ior,
                specular,
                correlated,
                l.to_array(),
                v.to_array(),
            );
            let got = m.eval(550.0, pi, ti, pv, tv);
            let rel = (got - want).abs() / want.abs().max(1e-300);
            worst = worst.max(rel);
            assert!(rel < 1e-9, "case {case}: {got} vs {want}");
        }
    }
    eprintln!("worst relative difference to appendix B: {worst:e}");
    // below the horizon: 0, never NaN
    let m = Gltf::new(0.5.into(), 0.3, 0.5).unwrap();
    assert_eq!(m.eval(550.0, 0.0, 1.6, 0.0, 0.3), 0.0);
    assert!(m
        .eval(550.0, 0.0, PI / 2.0 - 1e-9, PI, PI / 2.0 - 1e-9)
        .is_finite());
}

#[test]
fn rgb_material_and_json() {
    let m = Material::from_args("gltf", "base_color=0.9:0.5:0.1,metallic=1,roughness=0.3").unwrap();
    assert!(m.is_rgb());
    let j = serde_json::to_string(&m).unwrap();
    let back: Material = serde_json::from_str(&j).unwrap();
    assert_eq!(m, back);
    // a glTF material JSON without the optional fields
    let m2: Material = serde_json::from_str(
        r#"{"model":"gltf","params":{"base_color":[0.9,0.5,0.1],"metallic":1,"roughness":0.3}}"#,
    )
    .unwrap();
    assert_eq!(m, m2);
    // metal: red channel reflects more than blue at the peak
    let t = 0.5;
    let (r, b) = (m.eval(610.0, 0.0, t, PI, t), m.eval(465.0, 0.0, t, PI, t));
    assert!(r > 5.0 * b, "{r} {b}");
}

/// A fit with ρd = 0, ρs = 1 fixed is a glTF fit: it recovers roughness,
/// metallic and a grey base colour from noise-free synthetic data.
#[test]
fn fit_recovers_gltf_parameters() {
    let truth = Material::from_args("gltf", "base_color=0.6,metallic=0.3,roughness=0.35").unwrap();
    let samples = synth::synthesize(
        &truth,
        &synth::SynthConfig {
            samples: 20_000,
            seed: 5,
            ..Default::default()
        },
    )
    .unwrap();
    let config = FitConfig {
        fixed: Fixed::parse("rho_d=0,rho_s=1", &[ModelKind::Gltf.params()]).unwrap(),
        ..FitConfig::default()
    };
    let r = fit(&samples, ModelKind::Gltf, &config).unwrap();
    let num = |k: &str| match &r.params[k] {
        ParamValue::Number(x) => *x,
        other => panic!("{k}: {other:?}"),
    };
    assert!((num("roughness") - 0.35).abs() < 1e-4, "{:?}", r.params);
    assert!((num("metallic") - 0.3).abs() < 1e-4, "{:?}", r.params);
    assert!((num("base_color") - 0.6).abs() < 1e-4, "{:?}", r.params);
    assert!(r.error.relative_rmse < 1e-5, "{:?}", r.error);
}
