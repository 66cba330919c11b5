//! `render::report`: the compare report, checked by content.
#![cfg(all(feature = "render", feature = "fit"))]

use brdfkit::fit::{FitErrors, FitReport, ParamValue};
use brdfkit::render::report::{fmt_num, rank_order, report_files, ReportOptions};
use brdfkit::render::{write_compare_report, write_compare_report_with, Image};
use brdfkit::spectrum::Channels;
use brdfkit::{Error, Material, SampleSet};
use std::collections::BTreeMap;

/// A real fit (so the struct's other fields are whatever the fitter fills
/// in), whose fields the tests then override.
fn base(kind: brdfkit::models::ModelKind) -> FitReport {
    let m = Material::from_args("lambert", "rho_d=0.5").unwrap();
    let s = SampleSet::from_brdf(
        m.as_brdf(),
        vec![0.3; 4],
        vec![0.0; 4],
        vec![0.1, 0.2, 0.3, 0.4],
        vec![std::f64::consts::PI; 4],
        Channels::Mono,
        None,
    )
    .unwrap();
    brdfkit::fit::fit(&s, kind, &brdfkit::fit::FitConfig::default()).unwrap()
}

fn report(model: &str, params: &str, solver: &str, err: f64) -> FitReport {
    let material = Material::from_args(model, params).unwrap();
    let mut p = BTreeMap::new();
    p.insert(
        "rho_d".to_string(),
        ParamValue::Channels(vec![0.1, 0.2, 0.3]),
    );
    p.insert("f".to_string(), ParamValue::Number(50.0));
    p.insert("lobe".to_string(), ParamValue::Word("mirror".into()));
    let kind = material.kind();
    FitReport {
        model: kind,
        material,
        params: p,
        channels: None,
        metric: brdfkit::fit::Metric::L2,
        solver: solver.parse().unwrap(),
        error: FitErrors {
            metric_rmse: err,
            rmse: err,
            relative_rmse: err * 0.1,
            max_abs: err * 4.0,
        },
        converged: err < 0.1,
        iterations: 12,
        evaluations: 40,
        seconds: 0.0123,
        trace: vec![[0.001, err * 3.0], [0.01, err]],
        notes: vec!["a note".into()],
        samples: 64,
        ..base(kind)
    }
}

fn data(truth: &Material) -> SampleSet {
    let (mut ti, mut pi, mut tv, mut pv) = (vec![], vec![], vec![], vec![]);
    for a in [20.0f64, 45.0] {
        for k in 0..=17 {
            for phi in [0.0, std::f64::consts::PI] {
                ti.push(a.to_radians());
                pi.push(0.0);
                tv.push((f64::from(k) * 5.0).to_radians());
                pv.push(phi);
            }
        }
    }
    SampleSet::from_brdf(truth.as_brdf(), ti, pi, tv, pv, Channels::Rgb, None).unwrap()
}

fn small() -> ReportOptions {
    ReportOptions {
        sphere_size: 48,
        supersample: 1,
        ..ReportOptions::default()
    }
}

#[test]
fn report_has_table_plots_slices_and_spheres() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("rep");
    let truth = Material::from_args("phong", "rho_d=0.2:0.3:0.4,rho_s=0.5,f=40").unwrap();
    let samples = data(&truth);
    // Out of rank order on purpose.
    let reports = vec![
        report("lambert", "rho_d=0.3", "brent", 0.3),
        report("phong", "rho_d=0.2:0.3:0.4,rho_s=0.5,f=40", "brent", 1e-9),
        report(
            "cook-torrance",
            "rho_d=0.3,rho_s=0.5,m=0.2,f0=0.04",
            "nelder-mead",
            0.02,
        ),
    ];
    assert_eq!(rank_order(&reports), vec![1, 2, 0]);
    let mut calls = Vec::new();
    let md = write_compare_report_with(
        &out,
        &samples,
        Some(truth.as_brdf()),
        &reports,
        &small(),
        &mut |done, total, what| calls.push((done, total, what.to_string())),
    )
    .unwrap();
    assert_eq!(md, out.join("report.md"));
    let text = std::fs::read_to_string(&md).unwrap();
    // The table, best first.
    assert!(text.contains(
        "| rank | model | solver | parameters | metric RMSE | RMSE (1/sr) | relative RMSE |"
    ));
    let row = |m: &str| {
        text.lines()
            .position(|l| l.starts_with('|') && l.contains(&format!(" {m} |")))
            .unwrap()
    };
    assert!(row("phong") < row("cook-torrance") && row("cook-torrance") < row("lambert"));
    assert!(
        text.contains("| 1 | phong | brent | f=50, lobe=mirror, rho_d=0.1:0.2:0.3 | 1.000e-9 |"),
        "{text}"
    );
    assert!(text.contains("| no |") && text.contains("| yes |"));
    for pic in [
        "error_vs_time.png",
        "final_error_vs_time.png",
        "polar_slices.png",
        "polar_slices_log.png",
        "spheres.png",
    ] {
        assert!(text.contains(&format!("({pic})")), "{pic} linked");
    }
    assert!(text.contains("a note"));
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(html.contains("<table>") && html.contains("<td>cook-torrance</td>"));
    // Every promised file exists; PNGs decode, EXRs read back.
    let files = report_files(&out, &reports, true, false, &small());
    for f in &files {
        assert!(f.exists(), "{} missing", f.display());
    }
    for f in files.iter().filter(|f| f.extension().unwrap() == "png") {
        let r = png::Decoder::new(std::fs::File::open(f).unwrap())
            .read_info()
            .unwrap();
        assert!(r.info().width > 0);
    }
    #[cfg(feature = "exr")]
    {
        let data_sphere = Image::read_exr(&out.join("sphere_data.exr")).unwrap();
        let best = Image::read_exr(&out.join("sphere_phong_brent.exr")).unwrap();
        assert_eq!((data_sphere.width(), data_sphere.height()), (48, 48));
        assert!(data_sphere.all_finite());
        // The best fit is the truth: its sphere equals the data's.
        assert_eq!(data_sphere, best);
        let lambert = Image::read_exr(&out.join("sphere_lambert_brent.exr")).unwrap();
        assert_ne!(lambert, best);
        let all = Image::read_exr(&out.join("spheres.exr")).unwrap();
        assert!(all.width() > 4 * 48);
    }
    assert_eq!(
        calls.last().unwrap().0,
        calls.last().unwrap().1,
        "progress reaches the total"
    );
    assert!(calls.len() >= 4 + 4);
    // The fit reports as JSON.
    #[cfg(feature = "json")]
    {
        let j: Vec<FitReport> =
            serde_json::from_str(&std::fs::read_to_string(out.join("fits.json")).unwrap()).unwrap();
        assert_eq!(j[0].model.name(), "phong");
    }

    // Again without force: refused, nothing changed.
    let before = std::fs::read(&md).unwrap();
    std::fs::write(out.join("polar_slices.svg"), b"mine").unwrap();
    let e = write_compare_report(&out, &samples, None, &reports, false).unwrap_err();
    assert!(matches!(e, Error::Exists(_)), "{e}");
    assert_eq!(std::fs::read(&md).unwrap(), before);
    assert_eq!(
        std::fs::read(out.join("polar_slices.svg")).unwrap(),
        b"mine"
    );
    // With force: rewritten.
    write_compare_report_with(
        &out,
        &samples,
        None,
        &reports,
        &ReportOptions {
            force: true,
            ..small()
        },
        &mut |_, _, _| {},
    )
    .unwrap();
    assert_ne!(
        std::fs::read(out.join("polar_slices.svg")).unwrap(),
        b"mine"
    );
}

#[test]
fn no_reports_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let truth = Material::from_args("lambert", "rho_d=0.5").unwrap();
    assert!(matches!(
        write_compare_report(dir.path(), &data(&truth), None, &[], false),
        Err(Error::Data(_))
    ));
}

#[test]
fn numbers_are_formatted_compactly() {
    assert_eq!(fmt_num(0.0), "0");
    assert_eq!(fmt_num(0.25), "0.25");
    assert_eq!(fmt_num(50.0), "50");
    assert_eq!(fmt_num(1234.5678), "1235");
    assert_eq!(fmt_num(0.012345), "0.01235");
    assert_eq!(fmt_num(1e-9), "1.000e-9");
    assert_eq!(fmt_num(123456.0), "1.235e5");
}

#[test]
fn report_of_real_fits() {
    use brdfkit::fit::{compare, FitConfig, SolverKind};
    use brdfkit::models::ModelKind;
    let dir = tempfile::tempdir().unwrap();
    let truth = Material::from_args("phong", "rho_d=0.3,rho_s=0.4,f=30").unwrap();
    let samples = data(&truth);
    let reports = compare(
        &samples,
        &ModelKind::ALL,
        &SolverKind::ALL,
        &FitConfig::default(),
    )
    .unwrap();
    let md = write_compare_report_with(
        dir.path(),
        &samples,
        None,
        &reports,
        &small(),
        &mut |_, _, _| {},
    )
    .unwrap();
    let text = std::fs::read_to_string(md).unwrap();
    assert!(text.contains("| 1 | phong |"), "{text}");
    assert!(text.contains("scattered sample table"));
}

#[test]
fn report_shows_the_fits_albedo_and_flags_energy_creation() {
    use brdfkit::albedo::{AlbedoTable, REPORT_ANGLES_DEG};
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("rep");
    let truth = Material::from_args("phong", "rho_d=0.2:0.3:0.4,rho_s=0.5,f=40").unwrap();
    let samples = data(&truth);
    let with_albedo = |model: &str, params: &str, err: f64| {
        let mut r = report(model, params, "brent", err);
        r.albedo = Some(AlbedoTable::of_material(&r.material, &REPORT_ANGLES_DEG));
        r
    };
    let reports = vec![
        with_albedo("lambert", "rho_d=0.25", 0.3),
        with_albedo(
            "phong",
            "rho_d=0.5:0.3:0.2,rho_s=1,f=1,lobe=halfway,norm=none",
            0.01,
        ),
    ];
    let md = write_compare_report_with(
        &out,
        &samples,
        Some(truth.as_brdf()),
        &reports,
        &small(),
        &mut |_, _, _| {},
    )
    .unwrap();
    let text = std::fs::read_to_string(&md).unwrap();
    assert!(text.contains("## Energy"), "{text}");
    assert!(
        text.contains("| fit | a(0°) | a(30°) | a(60°) | a(80°) | ± bound |"),
        "{text}"
    );
    // Lambert: exactly ρd at every angle
    assert!(
        text.contains("| lambert / brent | 0.2500 | 0.2500 | 0.2500 | 0.2500 |"),
        "{text}"
    );
    // the raw Phong creates energy at normal incidence, in every channel
    let row = text
        .lines()
        .find(|l| l.starts_with("| phong / brent | "))
        .unwrap();
    assert!(row.contains("(> 1)"), "{row}");
    assert!(
        text.contains("Above 1 — the fit creates energy — for: phong / brent."),
        "{text}"
    );
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(
        html.contains("<h2>Energy</h2>") && html.contains("(&gt; 1)"),
        "{html}"
    );
}
