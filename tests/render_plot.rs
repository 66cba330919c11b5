//! `render::plot`: error-against-time plots and incidence-plane slices.
#![cfg(all(feature = "render", feature = "fit"))]

use brdfkit::fit::{FitErrors, FitReport, ParamValue};
use brdfkit::render::plot::{
    error_vs_time, final_error_vs_time, incidence_plane_slices, polar_slices, signed_view_angle,
    slice_angles, PolarScale,
};
use brdfkit::spectrum::Channels;
use brdfkit::{Brdf, Material, SampleSet};
use std::collections::BTreeMap;
use std::f64::consts::PI;
use std::path::Path;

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

fn report(model: &str, params: &str, solver: &str, err: f64, seconds: f64) -> FitReport {
    let material = Material::from_args(model, params).unwrap();
    let trace: Vec<[f64; 2]> = (0..8)
        .map(|k| {
            let t = seconds * f64::from(k + 1) / 8.0;
            [t, err * (1.0 + 10.0 / f64::from(k + 1))]
        })
        .collect();
    let kind = material.kind();
    FitReport {
        model: kind,
        material,
        params: BTreeMap::from([("rho_d".to_string(), ParamValue::Number(0.3))]),
        channels: None,
        metric: brdfkit::fit::Metric::L2,
        solver: solver.parse().unwrap(),
        error: FitErrors {
            metric_rmse: err,
            rmse: err,
            relative_rmse: err / 2.0,
            max_abs: 3.0 * err,
        },
        converged: true,
        iterations: 8,
        evaluations: 30,
        seconds,
        trace,
        notes: vec![],
        samples: 100,
        ..base(kind)
    }
}

fn reports() -> Vec<FitReport> {
    vec![
        report("lambert", "rho_d=0.3", "brent", 0.2, 0.001),
        report("phong", "rho_d=0.3,rho_s=0.5,f=50", "brent", 0.01, 0.05),
        report(
            "phong",
            "rho_d=0.3,rho_s=0.5,f=48",
            "nelder-mead",
            0.011,
            0.2,
        ),
        report(
            "cook-torrance",
            "rho_d=0.3,rho_s=0.5,m=0.2,f0=0.04",
            "brent",
            0.05,
            1.5,
        ),
    ]
}

fn png_size(p: &Path) -> (u32, u32) {
    let r = png::Decoder::new(std::fs::File::open(p).unwrap())
        .read_info()
        .unwrap();
    (r.info().width, r.info().height)
}

#[test]
fn error_plots_are_svg_and_png_with_a_legend() {
    let dir = tempfile::tempdir().unwrap();
    let rs = reports();
    let files = error_vs_time(&rs, &dir.path().join("ev"), false).unwrap();
    assert_eq!(files.len(), 2);
    let svg = std::fs::read_to_string(dir.path().join("ev.svg")).unwrap();
    assert!(
        svg.trim_start().starts_with("<svg"),
        "{}",
        &svg[..svg.len().min(80)]
    );
    assert!(
        svg.contains("<polyline") || svg.contains("<path"),
        "lines drawn"
    );
    // The bundled font is always there: the legend and axis labels are text.
    assert!(
        brdfkit::render::font::ensure_font(),
        "the bundled font loads"
    );
    for r in &rs {
        assert!(
            svg.contains(&format!("{} / {}", r.model.name(), r.solver)),
            "legend has {}",
            r.solver
        );
    }
    assert!(svg.contains("run time (s)"));
    assert_eq!(png_size(&dir.path().join("ev.png")), (900, 560));
    // Not overwritten without force.
    assert!(error_vs_time(&rs, &dir.path().join("ev"), false).is_err());
    error_vs_time(&rs, &dir.path().join("ev"), true).unwrap();
    final_error_vs_time(&rs, &dir.path().join("fe"), false).unwrap();
    assert_eq!(png_size(&dir.path().join("fe.png")), (900, 560));
}

#[test]
fn error_plots_survive_degenerate_traces() {
    let dir = tempfile::tempdir().unwrap();
    let mut rs = reports();
    rs[0].trace.clear();
    rs[1].trace = vec![[0.0, 0.0], [f64::NAN, 1.0]];
    rs[2].error.metric_rmse = 0.0;
    rs[3].seconds = 0.0;
    error_vs_time(&rs, &dir.path().join("a"), false).unwrap();
    final_error_vs_time(&rs[..1], &dir.path().join("b"), false).unwrap();
    error_vs_time(&[], &dir.path().join("c"), false).unwrap();
}

/// A table with samples in the incidence plane at θi = 30° (both sides) and
/// others out of it.
fn table() -> SampleSet {
    let (mut ti, mut pi, mut tv, mut pv) = (vec![], vec![], vec![], vec![]);
    for k in 0..=16 {
        let t = f64::from(k) * 5f64.to_radians();
        // forward side (φv = φi + π) and the light's side (φv = φi), φi = 1
        for (dphi, _) in [(PI, 1), (0.0, -1)] {
            ti.push(30f64.to_radians());
            pi.push(1.0);
            tv.push(t);
            pv.push(1.0 + dphi);
        }
        // out of plane
        ti.push(30f64.to_radians());
        pi.push(1.0);
        tv.push(t);
        pv.push(1.0 + PI / 2.0);
        // another θi
        ti.push(60f64.to_radians());
        pi.push(0.0);
        tv.push(t);
        pv.push(PI);
    }
    let m = Material::from_args("phong", "rho_d=0.3,rho_s=0.5,f=20").unwrap();
    SampleSet::from_brdf(m.as_brdf(), ti, pi, tv, pv, Channels::Rgb, None).unwrap()
}

#[test]
fn slices_pick_samples_in_the_incidence_plane() {
    let data = table();
    let m = Material::from_args("phong", "rho_d=0.3,rho_s=0.5,f=20").unwrap();
    let fits: Vec<(String, &dyn Brdf)> = vec![("phong".into(), m.as_brdf())];
    let s = incidence_plane_slices(&data, Some(m.as_brdf()), &fits, &[30f64.to_radians()]);
    assert_eq!(s.len(), 1);
    let s = &s[0];
    // 17 forward and 17 on the light's side (θv = 0 appears twice).
    assert_eq!(s.data.len(), 34);
    for &(th, r) in &s.data {
        assert!(th.abs() <= FRAC_PI_2_PLUS);
        // The data are the model: the same value as the curve at that angle.
        let (tv, pv) = if th >= 0.0 { (th, PI) } else { (-th, 0.0) };
        let want = (0..3)
            .map(|c| m.eval(Channels::Rgb.wavelength(c), 0.0, 30f64.to_radians(), pv, tv))
            .sum::<f64>()
            / 3.0;
        assert!(
            (r - want).abs() < 1e-9 * (1.0 + want),
            "{th}: {r} vs {want}"
        );
    }
    // The peak of the forward side is the mirror direction θs = +30°.
    let (best, _) = s
        .data
        .iter()
        .copied()
        .fold((0.0, -1.0), |acc, p| if p.1 > acc.1 { p } else { acc });
    assert!((best - 30f64.to_radians()).abs() < 1e-9);
    assert_eq!(s.curves.len(), 2);
    assert_eq!(s.curves[0].0, "data");
    let curve = &s.curves[1].1;
    assert!(curve.first().unwrap().0 < -1.5 && curve.last().unwrap().0 > 1.5);
    assert!(curve.iter().all(|p| p.1.is_finite() && p.1 >= 0.0));
    assert_eq!(signed_view_angle(1.0, 0.3, 1.0 + PI), 0.3);
    assert_eq!(signed_view_angle(1.0, 0.3, 1.0), -0.3);
}

const FRAC_PI_2_PLUS: f64 = std::f64::consts::FRAC_PI_2 + 1e-12;

#[test]
fn slice_angles_follow_a_goniometric_table() {
    let a = slice_angles(&table(), 4);
    assert_eq!(a.len(), 2);
    assert!((a[0] - 30f64.to_radians()).abs() < 1e-12 && (a[1] - 60f64.to_radians()).abs() < 1e-12);
}

#[test]
fn polar_plots_are_written() {
    let dir = tempfile::tempdir().unwrap();
    let data = table();
    let m = Material::from_args("cook-torrance", "rho_d=0.3,rho_s=0.5,m=0.3,f0=0.04").unwrap();
    let fits: Vec<(String, &dyn Brdf)> = vec![("ct".into(), m.as_brdf())];
    let slices = incidence_plane_slices(&data, None, &fits, &slice_angles(&data, 4));
    for (scale, stem) in [(PolarScale::Linear, "lin"), (PolarScale::Log, "log")] {
        polar_slices(&slices, scale, &dir.path().join(stem), false).unwrap();
        let (w, h) = png_size(&dir.path().join(format!("{stem}.png")));
        assert_eq!(w, 960, "two panels per row");
        assert!(
            (300 + 36..300 + 36 + 60).contains(&h),
            "one row of panels and a legend: {h}"
        );
        assert!(
            std::fs::read_to_string(dir.path().join(format!("{stem}.svg")))
                .unwrap()
                .contains("<svg")
        );
    }
    // An empty table gives empty slices, still drawable.
    let empty = SampleSet::new(
        vec![],
        vec![],
        vec![],
        vec![],
        Channels::Mono,
        vec![vec![]],
        None,
    )
    .unwrap();
    let slices = incidence_plane_slices(&empty, None, &fits, &[0.5]);
    assert!(slices[0].data.is_empty());
    polar_slices(&slices, PolarScale::Log, &dir.path().join("empty"), false).unwrap();
}
