//! The real Cornell/Kodak gonioreflectometer measurements (ASTM E1392) in
//! `../shared/data/cornell/`. Skipped, with a notice, where that folder is
//! absent (a user's fresh clone).

use brdfkit::measured::{astm, load_brdf, load_samples, LoadOptions};
use brdfkit::Channels;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/data/cornell");

fn data_file(name: &str) -> Option<PathBuf> {
    let p = Path::new(DATA).join(name);
    if p.exists() {
        Some(p)
    } else {
        eprintln!(
            "note: {} is absent; skipping the Cornell data test",
            p.display()
        );
        None
    }
}

/// (file, expected peak at 550 nm in 1/sr, per the data README).
const FILES: [(&str, f64); 2] = [("acryl_blue.astm", 24.0), ("krylon_blue.astm", 35.0)];

#[test]
fn cornell_files_load() {
    for (name, peak) in FILES {
        let Some(path) = data_file(name) else { return };
        let f = astm::read(&path).unwrap();
        let s = &f.samples;
        assert_eq!(s.len(), 1439, "{name}");
        assert_eq!(f.get("NUM_POINTS"), Some("1439"));
        assert_eq!(
            f.get("SYSTEM_NAME"),
            Some("Cornell/Kodak gonioreflectometer")
        );
        assert_eq!(f.header.len(), 18, "every header key is kept");
        let Channels::Spectral(l) = s.channels() else {
            panic!("spectral expected")
        };
        assert_eq!(l.len(), 31);
        assert_eq!(l[0], 400.0);
        assert_eq!(l[30], 700.0);
        assert!(s
            .all_values()
            .iter()
            .flatten()
            .all(|v| v.is_finite() && *v >= 0.0));
        assert!(s.phi_i().iter().all(|&p| p == 0.0));

        // The maximum at 550 nm: near the 80°/80° mirror configuration.
        let c550 = l.iter().position(|&x| x == 550.0).unwrap();
        let v = s.values(c550);
        let k = (0..s.len()).max_by(|&a, &b| v[a].total_cmp(&v[b])).unwrap();
        assert!((v[k] - peak).abs() < 0.1 * peak, "{name}: peak {}", v[k]);
        assert!((s.theta_i()[k].to_degrees() - 80.0).abs() < 1.0);
        assert!((s.theta_v()[k].to_degrees() - 80.0).abs() < 2.0);
        assert!((s.phi_v()[k] - PI).abs() < 1e-3, "mirror azimuth is φs = π");

        // Per incidence angle the brightest sample is at the mirror direction
        // (φs = π, θs ≈ θi): the Cornell convention is DESIGN's directly.
        for a in 1..=8 {
            let ti = (10.0 * a as f64).to_radians();
            let rows: Vec<usize> = (0..s.len())
                .filter(|&k| (s.theta_i()[k] - ti).abs() < 1e-3)
                .collect();
            assert!(rows.len() > 150, "{name} θi {a}0°: {} rows", rows.len());
            let k = *rows
                .iter()
                .max_by(|&&a, &&b| v[a].total_cmp(&v[b]))
                .unwrap();
            assert!(
                s.phi_v()[k].abs() > PI - 1e-3,
                "{name} θi {a}0°: φs {}",
                s.phi_v()[k]
            );
            assert!(
                (s.theta_v()[k] - ti).abs() < 4f64.to_radians(),
                "{name} θi {a}0°"
            );
        }

        // load_samples detects the format; the cut-off applies.
        let all = load_samples(&path, &LoadOptions::default()).unwrap();
        assert_eq!(&all, s);
        let cut = load_samples(
            &path,
            &LoadOptions {
                max_theta: Some(70f64.to_radians()),
                ..LoadOptions::default()
            },
        )
        .unwrap();
        assert!(cut.len() < s.len() && !cut.is_empty());
        // And as a nearest-neighbour Brdf, a measured pair returns its value.
        let b = load_brdf(&path).unwrap();
        let p = s.pairs();
        assert_eq!(b.eval_dir(550.0, p.wi(k), p.wv(k)), v[k]);
    }
}
