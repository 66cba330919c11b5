//! Plots, labels and the report without any font: drawn without text.
#![cfg(all(feature = "render", feature = "fit"))]

use brdfkit::render::image::{grid, GridOptions};
use brdfkit::render::{font, write_compare_report_with, Image, ReportOptions};
use brdfkit::spectrum::Channels;
use brdfkit::{Material, SampleSet};

#[test]
fn everything_is_drawn_without_text_when_no_font_exists() {
    // The only test in this binary, so no other thread has looked for a font yet.
    std::env::set_var("BRDFKIT_NO_FONT", "1");
    assert!(!font::ensure_font());
    assert!(font::font_name().is_none());

    let a = Image::new(10, 10, [1.0; 3]);
    let g = grid(
        &[&a, &a],
        Some(&["a".into(), "b".into()]),
        &GridOptions {
            gap: 1,
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!((g.width(), g.height()), (23, 12), "no label strips");

    let truth = Material::from_args("phong", "rho_d=0.3,rho_s=0.4,f=30").unwrap();
    let n = 60;
    let ti = vec![0.5; n];
    let tv: Vec<f64> = (0..n).map(|k| k as f64 * 1.5 / n as f64).collect();
    let pv: Vec<f64> = (0..n)
        .map(|k| {
            if k % 2 == 0 {
                0.0
            } else {
                std::f64::consts::PI
            }
        })
        .collect();
    let data = SampleSet::from_brdf(
        truth.as_brdf(),
        ti,
        vec![0.0; n],
        tv,
        pv,
        Channels::Mono,
        None,
    )
    .unwrap();
    let reports = brdfkit::fit::compare(
        &data,
        &brdfkit::models::ModelKind::ALL,
        &[brdfkit::fit::SolverKind::Brent],
        &brdfkit::fit::FitConfig::default(),
    )
    .unwrap();
    let dir = tempfile::tempdir().unwrap();
    let opts = ReportOptions {
        sphere_size: 24,
        ..Default::default()
    };
    let md = write_compare_report_with(
        dir.path(),
        &data,
        Some(truth.as_brdf()),
        &reports,
        &opts,
        &mut |_, _, _| {},
    )
    .unwrap();
    let text = std::fs::read_to_string(md).unwrap();
    assert!(text.contains("BRDFKIT_NO_FONT is set"), "{text}");
    for svg in [
        "error_vs_time.svg",
        "final_error_vs_time.svg",
        "polar_slices.svg",
        "polar_slices_log.svg",
    ] {
        let s = std::fs::read_to_string(dir.path().join(svg)).unwrap();
        assert!(
            s.contains("<svg") && !s.contains("<text"),
            "{svg} has no text"
        );
        let png = png::Decoder::new(
            std::fs::File::open(dir.path().join(svg).with_extension("png")).unwrap(),
        );
        assert!(png.read_info().is_ok());
    }
}
