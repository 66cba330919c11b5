//! `render::spectral` and `render::chromaticity`: spectral materials through
//! the CIE 1931 matching functions, the chromaticity diagram, and both in
//! the compare report of spectral data.
#![cfg(feature = "render")]

use brdfkit::colour::{spectrum_summary, Illuminant};
use brdfkit::models::Lambert;
use brdfkit::render::spectral::STANDARD_WAVELENGTHS_NM;
use brdfkit::render::{
    chromaticity_diagram, material_is_spectral, material_wavelengths, render_brdf_sphere,
    render_material_sphere, render_spectral_sphere, spectral_rgb, Image, SpectralRgb,
    SphereOptions, CHROMATICITY_SIZE,
};
use brdfkit::{Error, Material, Spectrum};
use glam::DVec3;
use std::f64::consts::PI;
use std::path::Path;

fn opts(size: usize) -> SphereOptions {
    SphereOptions {
        size,
        ..SphereOptions::default()
    }
}

/// 400, 410, …, 700 nm.
fn bands() -> Vec<f64> {
    (0..=30).map(|k| 400.0 + 10.0 * f64::from(k)).collect()
}

fn sampled(f: impl Fn(f64) -> f64) -> Spectrum {
    let l = bands();
    let v = l.iter().map(|&x| f(x)).collect();
    Spectrum::sampled(l, v).unwrap()
}

fn lambert(rho_d: Spectrum) -> Material {
    Material::Lambert(Lambert::new(rho_d).unwrap())
}

fn png_info(p: &Path) -> (u32, u32) {
    let r = png::Decoder::new(std::fs::File::open(p).unwrap())
        .read_info()
        .unwrap();
    (r.info().width, r.info().height)
}

/// Every channel of every pixel of `a` within `rel` (relative, with an
/// absolute floor) of `b`.
fn assert_close(a: &Image, b: &Image, rel: f32) {
    assert_eq!((a.width(), a.height()), (b.width(), b.height()));
    let mut lit = 0;
    for (p, q) in a.pixels().iter().zip(b.pixels()) {
        for c in 0..3 {
            assert!(
                (p[c] - q[c]).abs() <= rel * q[c].abs().max(1e-3),
                "{p:?} vs {q:?}"
            );
        }
        lit += usize::from(q[1] > 0.01);
    }
    assert!(lit > a.pixels().len() / 3, "only {lit} lit pixels");
}

#[test]
fn white_lambert_renders_like_the_rgb_path() {
    // A constant ρd = 1: the RGB renderer gives (1, 1, 1) cos θ I / π.
    let white = Material::from_args("lambert", "rho_d=1").unwrap();
    assert!(!material_is_spectral(&white));
    let rgb = render_brdf_sphere(white.as_brdf(), &opts(40));
    let spec = render_brdf_sphere_with_standard(&white);
    assert_close(&spec, &rgb, 0.01);

    // The same white as a sampled spectrum, rendered as a spectral material.
    let sampled_white = lambert(sampled(|_| 1.0));
    assert!(material_is_spectral(&sampled_white));
    assert_close(
        &render_material_sphere(&sampled_white, &opts(40)),
        &rgb,
        0.01,
    );

    // Per direction pair: R = 1/π maps to (1, 1, 1)/π, and a flat grey to
    // the same grey (both to well within 1 %).
    let (wi, wv) = (
        DVec3::new(0.3, 0.2, 0.93).normalize(),
        DVec3::new(-0.1, 0.4, 0.9).normalize(),
    );
    for (m, rho) in [(&white, 1.0), (&lambert(sampled(|_| 0.35)), 0.35)] {
        let r = SpectralRgb::for_material(m).rgb(m.as_brdf(), wi, wv);
        for c in r {
            assert!((c * PI / rho - 1.0).abs() < 1e-3, "{r:?}");
        }
        let r = spectral_rgb(m.as_brdf(), wi, wv);
        for c in r {
            assert!((c * PI / rho - 1.0).abs() < 1e-3, "{r:?}");
        }
    }
}

fn render_brdf_sphere_with_standard(m: &Material) -> Image {
    brdfkit::render::render_brdf_sphere_with(m.as_brdf(), &opts(40), spectral_rgb)
}

#[test]
fn a_reflectance_below_500_nm_renders_blue() {
    let blue = lambert(sampled(|l| if l < 500.0 { 1.0 } else { 0.0 }));
    assert!(material_is_spectral(&blue));
    let img = render_material_sphere(&blue, &opts(32));
    assert!(img.all_finite());
    let mut sum = [0.0f64; 3];
    for p in img.pixels() {
        for c in 0..3 {
            sum[c] += f64::from(p[c]);
        }
    }
    assert!(sum[2] > sum[0] && sum[2] > sum[1], "{sum:?}");
    // The centre pixel too.
    let p = img.get(16, 16).unwrap();
    assert!(p[2] > p[0] && p[2] > p[1], "{p:?}");
    // The RGB path would make it blue too, but not of the same colour: the
    // spectral one has the colorimetric colour of ρd.
    let want = spectrum_summary(
        match &blue {
            Material::Lambert(l) => l.rho_d(),
            _ => unreachable!(),
        },
        Illuminant::D65,
    )
    .linear_srgb;
    let got = SpectralRgb::for_material(&blue).rgb(blue.as_brdf(), DVec3::Z, DVec3::Z);
    for c in 0..3 {
        assert!((got[c] * PI - want[c]).abs() < 1e-9, "{got:?} {want:?}");
    }
}

#[test]
fn spectral_materials_and_their_wavelengths() {
    let rgb = Material::from_args("phong", "rho_d=0.1:0.2:0.3,rho_s=0.4,f=20").unwrap();
    assert!(!material_is_spectral(&rgb));
    assert!(material_wavelengths(&rgb).is_empty());
    assert_eq!(
        SpectralRgb::for_material(&rgb).wavelengths(),
        &STANDARD_WAVELENGTHS_NM[..]
    );
    // A sampled F0 alone makes a Cook–Torrance spectral.
    let ct = Material::from_args("cook-torrance", "rho_d=0.2,rho_s=0.5,m=0.2,f0=0.04").unwrap();
    assert!(!material_is_spectral(&ct));
    let Material::CookTorrance(c) = &ct else {
        unreachable!()
    };
    let f0 = Spectrum::sampled(vec![405.0, 555.0, 705.0], vec![0.9, 0.5, 0.2]).unwrap();
    let ct = Material::CookTorrance(
        brdfkit::models::CookTorrance::builder(c.rho_d().clone(), c.rho_s().clone(), 0.2)
            .fresnel(brdfkit::models::FresnelKind::Schlick, Some(f0), None, None)
            .unwrap(),
    );
    assert!(material_is_spectral(&ct));
    assert_eq!(material_wavelengths(&ct), vec![405.0, 555.0, 705.0]);
    // The standard grid and the material's own wavelengths.
    let m = SpectralRgb::for_material(&ct);
    assert_eq!(m.wavelengths().len(), 44);
    assert!(m.wavelengths().windows(2).all(|w| w[0] < w[1]));
    assert!(m.wavelengths().contains(&405.0) && m.wavelengths().contains(&380.0));
    // Denser than 10 nm: every own wavelength is used.
    let dense = lambert(
        Spectrum::sampled(
            (0..=80).map(|k| 380.0 + 5.0 * f64::from(k)).collect(),
            vec![0.5; 81],
        )
        .unwrap(),
    );
    assert_eq!(SpectralRgb::for_material(&dense).wavelengths().len(), 81);
    let img = render_spectral_sphere(
        dense.as_brdf(),
        &opts(16),
        &SpectralRgb::for_material(&dense),
    );
    assert!(img.all_finite());
}

#[test]
fn chromaticity_diagram_files() {
    let dir = tempfile::tempdir().unwrap();
    let stem = dir.path().join("chroma");
    let points = vec![
        ("reddish rho_d".to_string(), [0.55, 0.33]),
        ("greenish rho_s".to_string(), [0.3, 0.55]),
        ("a & b <c>".to_string(), [0.2, 0.2]),
    ];
    let written = chromaticity_diagram(&points, &stem, false).unwrap();
    let (svg, png) = (dir.path().join("chroma.svg"), dir.path().join("chroma.png"));
    assert_eq!(written, vec![svg.clone(), png.clone()]);
    assert_eq!(png_info(&png), CHROMATICITY_SIZE);
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.contains("<svg"));
    for name in ["reddish rho_d", "greenish rho_s", "a &amp; b &lt;c&gt;"] {
        assert!(text.contains(name), "{name}");
    }
    // The PNG is not blank: the fill, the locus and the points.
    let mut dec = png::Decoder::new(std::fs::File::open(&png).unwrap())
        .read_info()
        .unwrap();
    let mut buf = vec![0; dec.output_buffer_size()];
    let info = dec.next_frame(&mut buf).unwrap();
    let px = &buf[..info.buffer_size()];
    let distinct: std::collections::HashSet<&[u8]> = px.chunks(3).collect();
    assert!(distinct.len() > 50, "{} colours", distinct.len());
    assert!(px.chunks(3).any(|p| p == [0, 0, 0]), "black lines");

    // Existing files are kept unless forced.
    let e = chromaticity_diagram(&points, &stem, false).unwrap_err();
    assert!(matches!(e, Error::Exists(_)), "{e}");
    chromaticity_diagram(&[], &stem, true).unwrap();
    assert!(!std::fs::read_to_string(&svg).unwrap().contains("reddish"));
    let e = chromaticity_diagram(&[("bad".into(), [f64::NAN, 0.3])], &stem, true).unwrap_err();
    assert!(e.to_string().contains("bad"), "{e}");
}

#[cfg(feature = "fit")]
mod report {
    use super::*;
    use brdfkit::fit::synth::{synthesize, SynthConfig};
    use brdfkit::fit::{compare, FitConfig, SolverKind};
    use brdfkit::measured::nearest::NearestSampleBrdf;
    use brdfkit::models::{ModelKind, Phong};
    use brdfkit::render::report::{report_files, ReportOptions};
    use brdfkit::render::{write_compare_report, write_compare_report_with};
    use brdfkit::{Channels, SampleSet};

    /// A spectral Phong: reddish diffuse, a bluish-white specular lobe.
    fn truth() -> Material {
        Material::Phong(
            Phong::new(
                sampled(|l| 0.1 + 0.6 * (l - 400.0) / 300.0),
                sampled(|l| 0.5 - 0.2 * (l - 400.0) / 300.0),
                30.0,
                brdfkit::models::Lobe::Mirror,
                brdfkit::models::Norm::Energy,
            )
            .unwrap(),
        )
    }

    fn table(samples: usize) -> SampleSet {
        synthesize(
            &truth(),
            &SynthConfig {
                samples,
                channels: Some(Channels::Spectral(bands())),
                ..SynthConfig::default()
            },
        )
        .unwrap()
    }

    fn fits(data: &SampleSet) -> Vec<brdfkit::fit::FitReport> {
        compare(
            data,
            &[ModelKind::Lambert, ModelKind::Phong],
            &[SolverKind::Brent],
            &FitConfig::default(),
        )
        .unwrap()
    }

    #[test]
    fn spectral_report_lists_and_writes_the_chromaticity_diagram() {
        let data = table(400);
        let reports = fits(&data);
        assert!(reports.iter().all(|r| material_is_spectral(&r.material)));
        let dir = tempfile::tempdir().unwrap();
        let md = write_compare_report(dir.path(), &data, None, &reports, false).unwrap();
        let files = report_files(dir.path(), &reports, false, true, &ReportOptions::default());
        let png = dir.path().join("chromaticity.png");
        let svg = dir.path().join("chromaticity.svg");
        assert!(files.contains(&png) && files.contains(&svg));
        for f in &files {
            assert!(f.exists(), "{} missing", f.display());
        }
        assert_eq!(png_info(&png), CHROMATICITY_SIZE);
        let text = std::fs::read_to_string(&md).unwrap();
        assert!(text.contains("](chromaticity.png)"), "{text}");
        assert!(text.contains("(chromaticity.svg)"));
        let html = std::fs::read_to_string(dir.path().join("report.html")).unwrap();
        assert!(html.contains("src=\"chromaticity.svg\""));
        // Each fit's ρd, and the Phong's ρs, are points of the diagram.
        let s = std::fs::read_to_string(&svg).unwrap();
        for r in &reports {
            assert!(s.contains(&format!("{} / {}", r.model.name(), r.solver)));
        }
        assert!(s.contains("phong / brent ρs"));
        assert!(!s.contains("lambert / brent ρs"));
        // The fit's ρd is reddish: its point lies right of the white point.
        let truth_rho_d = match truth() {
            Material::Phong(p) => p.rho_d().clone(),
            _ => unreachable!(),
        };
        assert!(spectrum_summary(&truth_rho_d, Illuminant::D65).xy[0] > 0.3127);

        // An RGB table: no diagram, and nothing about one.
        let rgb = brdfkit::fit::synth::synthesize(
            &Material::from_args("lambert", "rho_d=0.2:0.3:0.4").unwrap(),
            &SynthConfig {
                samples: 200,
                ..SynthConfig::default()
            },
        )
        .unwrap();
        let rr = compare(
            &rgb,
            &[ModelKind::Lambert],
            &[SolverKind::Brent],
            &FitConfig::default(),
        )
        .unwrap();
        let d2 = tempfile::tempdir().unwrap();
        let opts = ReportOptions {
            sphere_size: 16,
            supersample: 1,
            html: false,
            ..ReportOptions::default()
        };
        write_compare_report_with(d2.path(), &rgb, None, &rr, &opts, &mut |_, _, _| {}).unwrap();
        assert!(!d2.path().join("chromaticity.png").exists());
        assert!(!report_files(d2.path(), &rr, false, false, &opts)
            .iter()
            .any(|p| p.to_string_lossy().contains("chromaticity")));
        // A spectral report refuses to overwrite an existing diagram.
        let d3 = tempfile::tempdir().unwrap();
        std::fs::write(d3.path().join("chromaticity.svg"), "x").unwrap();
        let e =
            write_compare_report_with(d3.path(), &data, None, &reports, &opts, &mut |_, _, _| {})
                .unwrap_err();
        assert!(matches!(e, Error::Exists(_)), "{e}");
        assert!(!d3.path().join("report.md").exists());
    }

    #[cfg(feature = "exr")]
    #[test]
    fn spectral_spheres_go_through_the_matching_functions() {
        let data = table(300);
        let reports = fits(&data);
        let nearest = NearestSampleBrdf::new(data.clone()).unwrap();
        let dir = tempfile::tempdir().unwrap();
        let opts = ReportOptions {
            sphere_size: 24,
            supersample: 1,
            html: false,
            ..ReportOptions::default()
        };
        write_compare_report_with(
            dir.path(),
            &data,
            Some(&nearest),
            &reports,
            &opts,
            &mut |_, _, _| {},
        )
        .unwrap();
        let sopts = SphereOptions {
            size: 24,
            supersample: 1,
            ..SphereOptions::default()
        };
        // The data sphere: the table at its own 31 bands.
        let got = Image::read_exr(&dir.path().join("sphere_data.exr")).unwrap();
        let want = render_spectral_sphere(
            &nearest,
            &sopts,
            &SpectralRgb::for_channels(data.channels()),
        );
        assert_eq!(got.pixels(), want.pixels());
        assert_ne!(
            got.pixels(),
            render_brdf_sphere(&nearest, &sopts).pixels(),
            "not the 3-wavelength path"
        );
        // Each fit's sphere through its own mapping.
        let best = &reports[0];
        let stem = format!("sphere_{}_brent.exr", best.model.name());
        let got = Image::read_exr(&dir.path().join(stem)).unwrap();
        assert_eq!(
            got.pixels(),
            render_material_sphere(&best.material, &sopts).pixels()
        );
        // The report says so.
        let md = std::fs::read_to_string(dir.path().join("report.md")).unwrap();
        assert!(md.contains("CIE 1931 colour-matching functions under D65"));
    }
}

#[cfg(feature = "cli")]
mod cli {
    use super::*;
    use std::process::Command;

    const SPECTRAL: &str = r#"{"model": "lambert", "params": {"rho_d":
        {"lambda_nm": [400, 490, 510, 700], "values": [0.9, 0.9, 0.05, 0.05]}}}"#;

    fn run(args: &[&str], cwd: &Path) -> std::process::Output {
        Command::new(env!("CARGO_BIN_EXE_brdfkit"))
            .args(args)
            .current_dir(cwd)
            .output()
            .expect("run brdfkit")
    }

    #[cfg(feature = "exr")]
    #[test]
    fn render_uses_the_spectral_path_unless_rgb_approx() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("m.json"), SPECTRAL).unwrap();
        let m: Material = serde_json::from_str(SPECTRAL).unwrap();
        assert!(material_is_spectral(&m));
        let sopts = SphereOptions {
            size: 20,
            supersample: 1,
            ..SphereOptions::default()
        };
        for (out, approx, want) in [
            ("a", false, render_material_sphere(&m, &sopts)),
            ("b", true, render_brdf_sphere(m.as_brdf(), &sopts)),
        ] {
            let mut args = vec![
                "render",
                "--material",
                "m.json",
                "-o",
                out,
                "--size",
                "20",
                "--supersample",
                "1",
            ];
            if approx {
                args.push("--rgb-approx");
            }
            let o = run(&args, dir.path());
            assert_eq!(
                o.status.code(),
                Some(0),
                "{}",
                String::from_utf8_lossy(&o.stderr)
            );
            let got = Image::read_exr(&dir.path().join(format!("{out}.exr"))).unwrap();
            assert_eq!(got.pixels(), want.pixels(), "--rgb-approx {approx}");
            assert_eq!(png_info(&dir.path().join(format!("{out}.png"))), (20, 20));
        }
        let o = run(&["render", "--help"], dir.path());
        assert!(String::from_utf8_lossy(&o.stdout).contains("--rgb-approx"));
    }
}
