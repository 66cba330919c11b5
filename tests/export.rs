//! Exports (issue 13): pbrt-v4 golden text, exactness where the mapping is
//! exact (the equivalent evaluates as the source), the Schlick → η rule,
//! the error report, the glTF refit, and the CLI.

use brdfkit::export::{self, export, export_measured, f0_to_eta, Target};
use brdfkit::fit::{synth, Metric};
use brdfkit::{Brdf, Material};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;
use std::process::Command;

fn mat(model: &str, params: &str) -> Material {
    Material::from_args(model, params).unwrap()
}

/// Largest relative difference of two materials at random pairs and the
/// three RGB wavelengths.
fn max_rel(a: &Material, b: &Material) -> f64 {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut worst = 0.0f64;
    for _ in 0..3000 {
        let (ti, tv) = (rng.random_range(0.0..1.5), rng.random_range(0.0..1.5));
        let (pi, pv) = (
            rng.random_range(0.0..2.0 * PI),
            rng.random_range(0.0..2.0 * PI),
        );
        for l in [610.0, 550.0, 465.0] {
            let (x, y) = (a.eval(l, pi, ti, pv, tv), b.eval(l, pi, ti, pv, tv));
            worst = worst.max((x - y).abs() / y.abs().max(1e-12));
        }
    }
    worst
}

#[test]
fn pbrt_golden_text() {
    // ρs = 0.5 in every channel → amount 0.5, reflectance ρd/(1 − 0.5);
    // GGX, height-correlated Smith, conductor: exact.
    let m = mat(
        "cook-torrance",
        "rho_d=0.1:0.2:0.3,rho_s=0.5,m=0.25,d=ggx,g=smith-correlated,fresnel=conductor,eta=0.2:0.9:1.1,k=3.9:2.4:2.2",
    );
    let e = export(&m, Target::Pbrt).unwrap();
    let golden = "\
# brdfkit export (pbrt-v4): f = (1 - amount) * diffuse + amount * conductor
# pbrt-v4 remaps roughness to alpha = sqrt(roughness) unless remaproughness is false:
# \"float roughness\" below is the GGX alpha itself.
MakeNamedMaterial \"brdfkit-diffuse\"
    \"string type\" [ \"diffuse\" ]
    \"rgb reflectance\" [ 0.2 0.4 0.6 ]
MakeNamedMaterial \"brdfkit-conductor\"
    \"string type\" [ \"conductor\" ]
    \"rgb eta\" [ 0.2 0.9 1.1 ]
    \"rgb k\" [ 3.9 2.4 2.2 ]
    \"float roughness\" [ 0.25 ]
    \"bool remaproughness\" [ false ]
MakeNamedMaterial \"brdfkit\"
    \"string type\" [ \"mix\" ]
    \"string materials\" [ \"brdfkit-diffuse\" \"brdfkit-conductor\" ]
    \"float amount\" [ 0.5 ]
";
    assert_eq!(e.text, golden);
    assert!(e.exact, "{:?}", e.notes);
    assert!(max_rel(&m, &e.equivalent) < 1e-12);
    // Lambert: the diffuse material alone carries it (amount 0)
    let l = export(&mat("lambert", "rho_d=0.5"), Target::Pbrt).unwrap();
    assert!(l.text.contains("\"rgb reflectance\" [ 0.5 0.5 0.5 ]"));
    assert!(l.text.contains("\"float amount\" [ 0.0 ]"));
    assert!(l.exact);
}

#[test]
fn pbrt_approximations_are_flagged() {
    // a coloured ρs and Beckmann: not exact, and the notes say why
    let m = mat(
        "cook-torrance",
        "rho_d=0.1,rho_s=0.2:0.4:0.6,m=0.2,d=beckmann,g=smith,fresnel=dielectric,eta=1.5",
    );
    let e = export(&m, Target::Pbrt).unwrap();
    assert!(!e.exact);
    let notes = e.notes.join("\n");
    assert!(notes.contains("Beckmann"), "{notes}");
    assert!(notes.contains("mean"), "{notes}");
    let amount: f64 = e
        .text
        .split("\"float amount\" [ ")
        .nth(1)
        .and_then(|t| t.split(' ').next())
        .and_then(|t| t.parse().ok())
        .unwrap();
    assert!((amount - 0.4).abs() < 1e-12, "{}", e.text);
}

#[test]
fn mitsuba_blend_is_exact_when_coefficients_allow() {
    let m = mat(
        "cook-torrance",
        "rho_d=0.2:0.3:0.1,rho_s=0.5:0.4:0.6,m=0.2,d=ggx,g=smith,fresnel=conductor,eta=0.2,k=3",
    );
    let e = export(&m, Target::Mitsuba).unwrap();
    assert!(e.exact, "{:?}", e.notes);
    assert!(e
        .text
        .contains("<bsdf type=\"blendbsdf\" version=\"3.0.0\">"));
    // w in [max ρs, 1 − max ρd] = [0.6, 0.7]: the middle
    assert!(
        e.text.contains("<float name=\"weight\" value=\"0.65\"/>"),
        "{}",
        e.text
    );
    assert!(max_rel(&m, &e.equivalent) < 1e-12);
    // every reflectance written is in [0, 1]
    for part in e.text.split("value=\"").skip(1) {
        let v = part.split('"').next().unwrap();
        if let Ok(nums) = v
            .split(", ")
            .map(str::parse::<f64>)
            .collect::<Result<Vec<_>, _>>()
        {
            if nums.len() == 3 && !e.text.contains(&format!("name=\"eta\" value=\"{v}")) {
                assert!(
                    nums.iter().all(|&x| (0.0..=1.0).contains(&x) || x == 3.0),
                    "{v}"
                );
            }
        }
    }
    // over 1: clipped, not exact, and says so
    let over = mat(
        "cook-torrance",
        "rho_d=0.7,rho_s=0.6,m=0.2,d=ggx,g=smith,fresnel=conductor,eta=1.7,k=0",
    );
    let e = export(&over, Target::Mitsuba).unwrap();
    assert!(!e.exact);
    assert!(e.notes.iter().any(|n| n.contains("> 1")), "{:?}", e.notes);
}

#[test]
fn schlick_maps_to_the_same_normal_reflectance() {
    for f0 in [0.0, 0.02, 0.04, 0.25, 0.9] {
        let eta = f0_to_eta(f0);
        // the dielectric's normal reflectance ((η − 1)/(η + 1))²
        let r = ((eta - 1.0) / (eta + 1.0)).powi(2);
        assert!((r - f0).abs() < 1e-12, "{f0}: {eta} gives {r}");
    }
    let m = mat("cook-torrance", "rho_d=0.1,rho_s=0.5,m=0.3,f0=0.04");
    let e = export(&m, Target::Mitsuba).unwrap();
    assert!(!e.exact);
    assert!(
        e.text.contains("<rgb name=\"eta\" value=\"1.5") || e.text.contains("value=\"1.499999"),
        "{}",
        e.text
    );
    // at normal incidence the conductor term equals F0, so only the lobe
    // shape (V-cavity → Smith) differs there
    let r0 = |x: &Material| x.eval(550.0, 0.0, 0.0, 0.0, 0.0);
    assert!((r0(&m) - r0(&e.equivalent)).abs() < 1e-3 * r0(&m));
}

#[test]
fn gltf_and_lambert_export_exactly_to_gltf() {
    let g = mat(
        "gltf",
        "base_color=0.8:0.3:0.2,metallic=0.4,roughness=0.5,ior=1.7,specular=0.8",
    );
    let e = export(&g, Target::Gltf).unwrap();
    assert!(e.exact, "{:?}", e.notes);
    assert_eq!(max_rel(&g, &e.equivalent), 0.0);
    let doc: serde_json::Value = serde_json::from_str(&e.text).unwrap();
    let m = &doc["materials"][0];
    assert_eq!(m["pbrMetallicRoughness"]["metallicFactor"], 0.4);
    assert_eq!(m["pbrMetallicRoughness"]["roughnessFactor"], 0.5);
    assert_eq!(m["extensions"]["KHR_materials_ior"]["ior"], 1.7);
    assert_eq!(
        m["extensions"]["KHR_materials_specular"]["specularFactor"],
        0.8
    );
    assert_eq!(doc["asset"]["version"], "2.0");
    let l = mat("lambert", "rho_d=0.25");
    let e = export(&l, Target::Gltf).unwrap();
    assert!(e.exact);
    assert!(max_rel(&l, &e.equivalent) < 1e-15);
    // MaterialX: the same factors, never claimed exact
    let x = export(&g, Target::Materialx).unwrap();
    assert!(!x.exact);
    assert!(x
        .text
        .contains("<input name=\"specular_IOR\" type=\"float\" value=\"1.7\" />"));
    let o = export(&g, Target::Openpbr).unwrap();
    assert!(o.text.contains("<open_pbr_surface name=\"SR_brdfkit\""));
    assert!(o
        .text
        .contains("<input name=\"base_metalness\" type=\"float\" value=\"0.4\" />"));
}

#[test]
fn oren_nayar_maps_to_standard_surface_and_is_fitted_elsewhere() {
    let on = mat("oren-nayar", "rho_d=0.6:0.4:0.2,sigma=0.35");
    let x = export(&on, Target::Materialx).unwrap();
    // never claimed exact (no MaterialX render confirms it), but the
    // equivalent is the material itself
    assert!(!x.exact);
    assert_eq!(max_rel(&on, &x.equivalent), 0.0);
    for input in [
        "<input name=\"diffuse_roughness\" type=\"float\" value=\"0.35\" />",
        "<input name=\"base_color\" type=\"color3\" value=\"0.6, 0.4, 0.2\" />",
        "<input name=\"specular\" type=\"float\" value=\"0.0\" />",
        "<input name=\"metalness\" type=\"float\" value=\"0.0\" />",
    ] {
        assert!(x.text.contains(input), "{input}\n{}", x.text);
    }
    assert!(x
        .notes
        .iter()
        .any(|n| n.contains("oren_nayar_diffuse_bsdf")));
    // the other targets have no Oren–Nayar: the target's model fitted to it
    for t in [Target::Mitsuba, Target::Pbrt, Target::Gltf, Target::Openpbr] {
        let e = export(&on, t).unwrap();
        assert!(!e.exact, "{t:?}");
        assert!(
            e.notes.iter().any(|n| n.contains("oren-nayar")),
            "{t:?}: {:?}",
            e.notes
        );
        assert_ne!(e.equivalent.kind().name(), "oren-nayar");
    }
}

#[test]
fn error_report_on_data() {
    let truth = mat(
        "cook-torrance",
        "rho_d=0.2,rho_s=0.5,m=0.2,d=ggx,g=smith,fresnel=conductor,eta=1.5,k=0",
    );
    let data = synth::synthesize(
        &truth,
        &synth::SynthConfig {
            samples: 5000,
            seed: 2,
            noise: synth::Noise {
                additive: 0.01,
                ..Default::default()
            },
            ..Default::default()
        },
    )
    .unwrap();
    let (_, r) = export_measured(
        &truth,
        Target::Mitsuba,
        Some((&data, "synthetic".into())),
        Metric::L2,
        false,
    )
    .unwrap();
    assert!(r.exact);
    // exact: the exported material has the fitted one's error
    let ratio = r.error.ratio.unwrap();
    assert!((ratio - 1.0).abs() < 1e-9, "{ratio}");
    // Schlick → conductor costs something, and the report shows it
    let schlick = mat("cook-torrance", "rho_d=0.2,rho_s=0.5,m=0.2,f0=0.3");
    let (_, r) = export_measured(
        &schlick,
        Target::Mitsuba,
        Some((&data, "synthetic".into())),
        Metric::L2,
        false,
    )
    .unwrap();
    assert!(!r.exact);
    assert!(r.error.exported_metric_rmse != r.error.fitted_metric_rmse);
    // no data: a synthetic table of the source, where the fitted RMSE is 0
    let (_, r) = export_measured(&schlick, Target::Pbrt, None, Metric::L2, false).unwrap();
    assert_eq!(r.error.fitted_metric_rmse, 0.0);
    assert!(r.error.ratio.is_none());
    assert!(r.error.exported_metric_rmse > 0.0);
}

/// The glTF refit recovers a coloured base colour (the fitter alone fits one
/// shared by the channels).
#[test]
fn gltf_refit_recovers_a_coloured_base() {
    let truth = mat("gltf", "base_color=0.7:0.4:0.1,metallic=0.2,roughness=0.4");
    let data = synth::synthesize(
        &truth,
        &synth::SynthConfig {
            samples: 20_000,
            seed: 9,
            ..Default::default()
        },
    )
    .unwrap();
    let m = export::refit(&data, Target::Gltf, Metric::L2).unwrap();
    let Material::Gltf(g) = &m else {
        panic!("{m:?}")
    };
    assert!((g.roughness() - 0.4).abs() < 1e-3, "{g:?}");
    assert!((g.metallic() - 0.2).abs() < 1e-3, "{g:?}");
    for (c, want) in [(610.0, 0.7), (550.0, 0.4), (465.0, 0.1)] {
        assert!((g.base_color().at(c) - want).abs() < 1e-3, "{g:?}");
    }
}

#[test]
fn cli_exit_codes_and_sidecar() {
    let bin = env!("CARGO_BIN_EXE_brdfkit");
    let dir = tempfile::tempdir().unwrap();
    let src = dir.path().join("m.json");
    std::fs::write(
        &src,
        r#"{"model":"cook-torrance","params":{"rho_d":0.2,"rho_s":0.5,"m":0.2,"d":"ggx","g":"smith","fresnel":"conductor","eta":1.5,"k":0}}"#,
    )
    .unwrap();
    let run = |args: &[&str]| Command::new(bin).args(args).output().unwrap();
    let s = src.to_str().unwrap();
    assert_eq!(
        run(&["export", s, "--to", "blender"]).status.code(),
        Some(2)
    );
    assert_eq!(
        run(&["export", s, "--to", "gltf", "--refit"]).status.code(),
        Some(2)
    );
    assert_eq!(
        run(&["export", "/nonexistent.json", "--to", "gltf"])
            .status
            .code(),
        Some(1)
    );
    let out = dir.path().join("m.xml");
    let o = run(&[
        "export",
        s,
        "--to",
        "mitsuba",
        "-o",
        out.to_str().unwrap(),
        "--json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let rep: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(rep["exact"], true);
    assert!(String::from_utf8_lossy(&o.stderr).contains("ratio"));
    let side = dir.path().join("m.xml.export.json");
    assert!(side.exists());
    // an existing output is kept without --force
    let again = run(&["export", s, "--to", "mitsuba", "-o", out.to_str().unwrap()]);
    assert_eq!(again.status.code(), Some(1));
    // a fit report is a source too
    let rep = run(&["export", side.to_str().unwrap(), "--to", "pbrt"]);
    assert!(!rep.status.success(), "an export report is not a material");
}
