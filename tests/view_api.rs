//! `brdfkit::view::api::handle` without sockets: the data sphere of a
//! gridded (MERL-layout) table against the sphere of the material it
//! tabulates, and a session without fits.

use brdfkit::fit::{fit, synth, FitConfig, Metric};
use brdfkit::measured::merl::{Interpolation, MerlBrdf, MerlTable};
use brdfkit::measured::Format;
use brdfkit::models::ModelKind;
use brdfkit::view::api::handle;
use brdfkit::view::{Dataset, Session};
use brdfkit::Material;

fn decode(bytes: &[u8]) -> Vec<u8> {
    let mut r = png::Decoder::new(bytes).read_info().expect("a PNG");
    let mut buf = vec![0; r.output_buffer_size()];
    let info = r.next_frame(&mut buf).expect("a frame");
    buf.truncate(info.buffer_size());
    buf
}

fn mean_abs_diff(a: &[u8], b: &[u8]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(x, y)| f64::from(x.abs_diff(*y)))
        .sum::<f64>()
        / a.len() as f64
}

fn enc(s: &str) -> String {
    s.bytes()
        .map(|b| {
            if b.is_ascii_alphanumeric() {
                (b as char).to_string()
            } else {
                format!("%{b:02X}")
            }
        })
        .collect()
}

#[test]
fn data_sphere_of_a_gridded_table_matches_its_material() {
    let truth =
        Material::from_args("cook-torrance", "rho_d=0.1:0.2:0.3,rho_s=0.6,m=0.35,f0=0.1").unwrap();
    let table = MerlBrdf::new(
        MerlTable::tabulate(&truth).unwrap(),
        Interpolation::Trilinear,
    );
    let samples = synth::synthesize(
        &truth,
        &synth::SynthConfig {
            samples: 2000,
            ..Default::default()
        },
    )
    .unwrap();
    let fits = vec![fit(&samples, ModelKind::CookTorrance, &FitConfig::default()).unwrap()];
    let session = Session {
        datasets: vec![Dataset {
            id: "t".into(),
            name: "tabulated".into(),
            format: Format::Merl,
            samples,
            table: Some(Box::new(table)),
            metric: Metric::L2,
            fits,
            failed: vec![],
        }],
    };
    let light = "light=-0.3,0.5,0.8&size=96";
    let data = handle(
        &session,
        "GET",
        &format!("/api/sphere.png?dataset=t&{light}"),
        b"",
    );
    assert_eq!(data.status, 200, "{}", String::from_utf8_lossy(&data.body));
    let data = decode(&data.body);
    let sphere = |m: &Material| {
        let j = serde_json::to_string(m).unwrap();
        let r = handle(
            &session,
            "GET",
            &format!("/api/sphere.png?material={}&{light}", enc(&j)),
            b"",
        );
        assert_eq!(r.status, 200);
        decode(&r.body)
    };
    // Trilinear lookup of a rough lobe tabulated on MERL's grid: within
    // half an 8-bit level on average; a visibly different material is not.
    let same = mean_abs_diff(&data, &sphere(&truth));
    assert!(same < 0.5, "mean |Δ| = {same} levels");
    let other =
        Material::from_args("cook-torrance", "rho_d=0.1:0.2:0.3,rho_s=0.6,m=0.12,f0=0.1").unwrap();
    let diff = mean_abs_diff(&data, &sphere(&other));
    eprintln!("mean abs difference of the data sphere: {same:.3} levels to its material, {diff:.3} to another");
    assert!(diff > 2.0 * same.max(0.5), "{diff} vs {same}");

    // The table's curve is drawn in the slice as `data`.
    let s = handle(&session, "GET", "/api/slice.svg?theta_i=30", b"");
    assert_eq!(s.status, 200);
    assert!(String::from_utf8_lossy(&s.body).contains("data"));
}

#[test]
fn a_session_without_fits_or_datasets_answers() {
    let empty = Session::default();
    let r = handle(&empty, "GET", "/api/datasets", b"");
    assert_eq!((r.status, r.body.as_slice()), (200, b"[]".as_slice()));
    let r = handle(&empty, "GET", "/api/fits", b"");
    assert_eq!(r.status, 400);
    let v: serde_json::Value = serde_json::from_slice(&r.body).unwrap();
    assert_eq!(v["field"], "dataset");
}
