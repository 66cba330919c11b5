//! Round trips through the measured-data formats: MERL (bit-exact), ASTM,
//! CSV and EXR; MERL lookups and the MERL → SampleSet conversion against the
//! material that was tabulated; format detection.

use brdfkit::geometry::HalfDiff;
use brdfkit::measured::merl::{
    self, cell_centre, cell_lower_edge, cell_weight, Interpolation, MerlBrdf, MerlTable, CELLS,
    FILE_LEN, PHI_D_RES, SCALE, THETA_D_RES, THETA_H_RES,
};
use brdfkit::measured::nearest::NearestSampleBrdf;
use brdfkit::measured::{astm, csv, detect_format, load_brdf, load_samples, Format, LoadOptions};
use brdfkit::models::{Lobe, Norm, Phong};
use brdfkit::spectrum::RGB_WAVELENGTHS_NM;
use brdfkit::{Brdf, Channels, Material, SampleSet, Spectrum};
use std::f64::consts::PI;
use std::path::Path;
use std::sync::OnceLock;

fn cook_torrance() -> Material {
    Material::from_args("cook-torrance", "rho_d=0.1:0.2:0.3,rho_s=0.5,m=0.2,f0=0.04").unwrap()
}

/// The tabulated Cook–Torrance table, built once for all tests of this file.
fn ct_table() -> &'static MerlTable {
    static T: OnceLock<MerlTable> = OnceLock::new();
    T.get_or_init(|| MerlTable::tabulate(&cook_torrance()).unwrap())
}

/// The BRDF of channel `c` stored in cell (i, j, k).
fn table_value(c: usize, i: usize, j: usize, k: usize) -> f64 {
    ct_table().value(c, i, j, k).unwrap()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / a.abs().max(b.abs()).max(1e-300)
}

#[test]
fn merl_write_read_is_bit_exact() {
    let table = ct_table();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("ct.binary");
    table.write(&path, false).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    assert_eq!(bytes.len(), FILE_LEN);
    assert_eq!(&bytes[..12], &[90, 0, 0, 0, 90, 0, 0, 0, 180, 0, 0, 0]);
    let back = MerlTable::read(&path).unwrap();
    assert!(back
        .stored()
        .iter()
        .zip(table.stored())
        .all(|(a, b)| a.to_bits() == b.to_bits()));
    // read → write gives identical bytes.
    assert_eq!(back.to_bytes(), bytes);
    let path2 = dir.path().join("again.binary");
    back.write(&path2, false).unwrap();
    assert_eq!(std::fs::read(&path2).unwrap(), bytes);
    // The writer keeps an existing file unless forced.
    assert!(matches!(
        back.write(&path2, false),
        Err(brdfkit::Error::Exists(_))
    ));
    // from_bytes agrees with read.
    assert_eq!(&MerlTable::from_bytes(&bytes, &path).unwrap(), table);
}

#[test]
fn merl_cells_hold_the_material_at_their_lower_edges() {
    let m = cook_torrance();
    let table = ct_table();
    let mut checked = 0;
    for i in 0..THETA_H_RES {
        for j in (0..THETA_D_RES).step_by(3) {
            for k in (0..PHI_D_RES).step_by(5) {
                let (wi, wv) = cell_lower_edge(i, j, k).to_dirs();
                let below = !(wi.z > merl::HORIZON_Z && wv.z > merl::HORIZON_Z);
                for c in 0..3 {
                    let v = table.value(c, i, j, k);
                    if below {
                        assert_eq!(v, None, "cell {i},{j},{k} is below the horizon");
                        continue;
                    }
                    let want = m.eval_dir(RGB_WAVELENGTHS_NM[c], wi, wv);
                    let got = v.unwrap();
                    assert!(rel(got, want) < 1e-12, "{got} vs {want}");
                    // stored · scale is the BRDF.
                    let stored = table.stored_channel(c)[merl::merl_index(i, j, k)];
                    assert!(rel(stored * SCALE[c], want) < 1e-12);
                    checked += 1;
                }
            }
        }
    }
    assert!(checked > 100_000, "{checked}");
}

#[test]
fn merl_brdf_lookups_match_the_material() {
    let m = cook_torrance();
    let nearest = MerlBrdf::new(ct_table().clone(), Interpolation::Nearest);
    let tri = MerlBrdf::new(ct_table().clone(), Interpolation::Trilinear);
    // At cell positions (lower edges, the tabulated ones) trilinear gives the
    // cell up to rounding of the recomputed angles, and so does the nearest
    // lookup at the centres (inside the cell, away from the edges' rounding),
    // through the Brdf trait and the RGB band mapping.
    for (i, j, k) in [
        (0, 0, 0),
        (3, 10, 20),
        (20, 45, 90),
        (50, 30, 170),
        (85, 2, 179),
        (10, 60, 1),
    ] {
        let (wi, wv) = cell_lower_edge(i, j, k).to_dirs();
        let (ci, cv) = cell_centre(i, j, k).to_dirs();
        for (lambda, c) in [(650.0, 0), (520.0, 1), (420.0, 2)] {
            let want = m.eval_dir(RGB_WAVELENGTHS_NM[c], wi, wv);
            let cell = table_value(c, i, j, k);
            assert!(rel(nearest.eval_dir(lambda, ci, cv), cell) < 1e-12);
            assert!(
                rel(tri.eval_dir(lambda, wi, wv), want) < 1e-9,
                "{i} {j} {k}"
            );
        }
    }
    // Reciprocity: swapping the directions changes φd by π and finds the same cell.
    let (wi, wv) = cell_centre(30, 40, 33).to_dirs();
    assert_eq!(
        nearest.eval_dir(550.0, wi, wv),
        nearest.eval_dir(550.0, wv, wi)
    );
    assert!(rel(tri.eval_dir(550.0, wi, wv), tri.eval_dir(550.0, wv, wi)) < 1e-9);
    // Between centres, trilinear stays close to the smooth material (a
    // moderately glossy lobe; 2% away from the peak, away from grazing angles).
    let mut worst: f64 = 0.0;
    for a in 0..40 {
        let hd = HalfDiff {
            theta_h: 0.05 + 0.02 * a as f64,
            phi_h: 0.3 * a as f64,
            theta_d: 0.1 + 0.015 * a as f64,
            phi_d: 0.37 * a as f64,
        };
        let (wi, wv) = hd.to_dirs();
        if wi.z < 0.2 || wv.z < 0.2 {
            continue;
        }
        let want = m.eval_dir(550.0, wi, wv);
        worst = worst.max(rel(tri.eval_dir(550.0, wi, wv), want));
    }
    assert!(worst < 0.02, "trilinear off by {worst}");
    // Below the horizon: 0.
    assert_eq!(tri.eval(550.0, 0.0, 1.7, 0.0, 0.3), 0.0);
}

#[test]
fn merl_to_samples_cells_weights_and_cutoff() {
    let m = cook_torrance();
    let table = ct_table();
    let s = table.to_samples(None).unwrap();
    assert_eq!(s.channels(), &Channels::Rgb);
    // Every sample is a valid cell above the horizon; the tabulated table marks
    // exactly the below-horizon cells missing, so the counts agree.
    // Two rows per cell: (ωi, ωv) and (ωv, ωi).
    assert_eq!(s.len(), 2 * table.valid_cells());
    assert!(s.len() > CELLS && s.len() < 2 * CELLS, "{}", s.len());
    // Values are the material at the sample directions.
    let p = s.pairs();
    for k in (0..s.len()).step_by(997) {
        for (c, &lambda) in RGB_WAVELENGTHS_NM.iter().enumerate() {
            let want = m.eval_dir(lambda, p.wi(k), p.wv(k));
            assert!(
                rel(s.values(c)[k], want) < 1e-9,
                "{} vs {want}",
                s.values(c)[k]
            );
        }
    }
    // Weights: positive, and the cells of one (θh, θd) row share theirs.
    assert!(s.weight().iter().all(|&w| w > 0.0));
    let w0 = cell_weight(0, 0);
    assert_eq!(s.weight()[0], w0);
    assert_eq!(s.weight()[1], w0);
    assert_eq!(s.theta_i()[1], s.theta_v()[0]);
    assert_eq!(s.phi_i()[0], s.phi_v()[1]);
    // Non-uniform θh spacing: a θh cell near 90° is much wider than one near 0°.
    assert!(cell_weight(89, 10) > 50.0 * cell_weight(1, 10));
    // With a cut-off, every θ is within it and the table shrinks.
    let cut = 80f64.to_radians();
    let c = table.to_samples(Some(cut)).unwrap();
    assert!(c.len() < s.len());
    assert!(c.theta_i().iter().chain(c.theta_v()).all(|&t| t <= cut));
    // A cell with one missing channel is skipped.
    let mut stored = table.stored().to_vec();
    let n = merl::merl_index(0, 0, 0);
    stored[CELLS + n] = -1.0;
    let t2 = MerlTable::from_stored(stored).unwrap();
    assert_eq!(t2.to_samples(None).unwrap().len(), s.len() - 2);
}

fn gonio_angles() -> (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>) {
    let (mut ti, mut pi, mut tv, mut pv) = (vec![], vec![], vec![], vec![]);
    for a in 1..=8 {
        for b in 0..=15 {
            for c in -6..=6 {
                ti.push((10.0 * a as f64).to_radians());
                pi.push(0.0);
                tv.push((5.0 * b as f64).to_radians());
                pv.push(PI + c as f64 * 0.25);
            }
        }
    }
    (ti, pi, tv, pv)
}

fn spectral_phong() -> Phong {
    let lambda: Vec<f64> = (0..31).map(|i| 400.0 + 10.0 * i as f64).collect();
    let rho_d: Vec<f64> = lambda
        .iter()
        .map(|l| 0.05 + 0.4 * ((l - 400.0) / 300.0))
        .collect();
    Phong::new(
        Spectrum::sampled(lambda, rho_d).unwrap(),
        0.3.into(),
        40.0,
        Lobe::Mirror,
        Norm::Energy,
    )
    .unwrap()
}

#[test]
fn astm_write_read_spectral_phong() {
    let phong = spectral_phong();
    let lambda: Vec<f64> = (0..31).map(|i| 400.0 + 10.0 * i as f64).collect();
    let (ti, pi, tv, pv) = gonio_angles();
    let s = SampleSet::from_brdf(&phong, ti, pi, tv, pv, Channels::Spectral(lambda), None).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("phong.astm");
    let header = vec![
        ("SAMPLE_NAME".to_string(), "synthetic Phong".to_string()),
        ("MEAS_NAME".to_string(), "BRDF".to_string()),
    ];
    astm::write(&path, &s, &header, false).unwrap();
    assert!(
        astm::write(&path, &s, &header, false).is_err(),
        "kept unless forced"
    );
    let f = astm::read(&path).unwrap();
    assert_eq!(f.samples, s, "bit-exact angles and values");
    assert_eq!(f.get("SAMPLE_NAME"), Some("synthetic Phong"));
    assert_eq!(f.get("NUM_POINTS"), Some(s.len().to_string().as_str()));
    assert_eq!(f.vars.len(), 4 + 31);
    assert_eq!(f.vars[4], "400nm");
    // The same through load_samples, and as a nearest-neighbour Brdf.
    let l = load_samples(&path, &LoadOptions::default()).unwrap();
    assert_eq!(l, s);
    let b = load_brdf(&path).unwrap();
    let p = s.pairs();
    for k in (0..s.len()).step_by(37) {
        for (c, lam) in [(0, 400.0), (15, 550.0), (30, 700.0)] {
            // A measured pair and band give the table's value exactly …
            let got = b.eval_dir(lam, p.wi(k), p.wv(k));
            assert_eq!(got, s.values(c)[k]);
            // … which is the material (batched and single evaluation may
            // differ in the last bit).
            assert!(rel(got, phong.eval_dir(lam, p.wi(k), p.wv(k))) < 1e-12);
        }
    }
    // Cut-off through LoadOptions.
    let cut = load_samples(
        &path,
        &LoadOptions {
            max_theta: Some(60f64.to_radians()),
            ..LoadOptions::default()
        },
    )
    .unwrap();
    assert!(cut.len() < s.len() && cut.theta_i().iter().all(|&t| t <= 60f64.to_radians()));
}

#[test]
fn csv_write_read_all_layouts() {
    let (ti, pi, tv, pv) = gonio_angles();
    let n = ti.len();
    let m = cook_torrance();
    let dir = tempfile::tempdir().unwrap();
    let layouts = [
        Channels::Mono,
        Channels::Rgb,
        Channels::Spectral(vec![450.0, 550.0, 650.0, 700.5]),
    ];
    for (idx, ch) in layouts.into_iter().enumerate() {
        for weight in [
            None,
            Some((0..n).map(|k| 0.5 + k as f64 / 7.0).collect::<Vec<_>>()),
        ] {
            let s = SampleSet::from_brdf(
                &m,
                ti.clone(),
                pi.clone(),
                tv.clone(),
                pv.clone(),
                ch.clone(),
                weight.clone(),
            )
            .unwrap();
            let path = dir.path().join(format!("t{idx}-{}.csv", weight.is_some()));
            csv::write(&path, &s, false).unwrap();
            let back = csv::read(&path).unwrap();
            assert_eq!(back, s, "{ch:?}");
            assert_eq!(load_samples(&path, &LoadOptions::default()).unwrap(), s);
            let text = std::fs::read_to_string(&path).unwrap();
            assert_eq!(
                text.lines().next().unwrap().contains("weight"),
                weight.is_some()
            );
        }
    }
}

#[test]
fn nearest_sample_brdf_from_csv() {
    let (ti, pi, tv, pv) = gonio_angles();
    let m = cook_torrance();
    let s = SampleSet::from_brdf(&m, ti, pi, tv, pv, Channels::Rgb, None).unwrap();
    let b = NearestSampleBrdf::new(s.clone()).unwrap();
    let p = s.pairs();
    for k in (0..s.len()).step_by(11) {
        // A measured pair is its own nearest neighbour (up to exact duplicates).
        let v = b.eval_dir(610.0, p.wi(k), p.wv(k));
        assert_eq!(v, s.values(0)[k]);
    }
}

#[cfg(feature = "exr")]
#[test]
fn exr_round_trip_is_lossless() {
    use brdfkit::measured::exr::{read_exr_samples, read_merl_exr, write_merl_exr};
    let table = ct_table();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("ct.exr");
    write_merl_exr(table, &path, false).unwrap();
    assert!(
        write_merl_exr(table, &path, false).is_err(),
        "kept unless forced"
    );
    let head = std::fs::read(&path).unwrap();
    assert_eq!(&head[..4], &[0x76, 0x2f, 0x31, 0x01]);
    assert_eq!(
        detect_format(Path::new("no-extension"), &head),
        Some(Format::Exr)
    );
    let back = read_merl_exr(&path).unwrap();
    assert_eq!(back.to_bytes(), table.to_bytes(), "bit-exact through EXR");
    let s = read_exr_samples(&path).unwrap();
    assert_eq!(s, table.to_samples(None).unwrap());
    let b = load_brdf(&path).unwrap();
    let (wi, wv) = cell_lower_edge(10, 20, 30).to_dirs();
    assert!(
        rel(
            b.eval_dir(550.0, wi, wv),
            table.value(1, 10, 20, 30).unwrap()
        ) < 1e-9
    );
}

#[cfg(feature = "exr")]
#[test]
fn exr_with_only_rgb_channels_reads_as_f32() {
    use brdfkit::measured::exr::{read_merl_exr, HEIGHT, WIDTH};
    use exr::prelude::*;
    let table = ct_table();
    let ch = |c: usize, name: &str| {
        let v: Vec<f32> = table
            .stored_channel(c)
            .iter()
            .map(|&s| (s * SCALE[c]) as f32)
            .collect();
        AnyChannel::new(name, FlatSamples::F32(v))
    };
    let list: SmallVec<[AnyChannel<FlatSamples>; 4]> =
        [ch(0, "R"), ch(1, "G"), ch(2, "B")].into_iter().collect();
    let layer = Layer::new(
        (WIDTH, HEIGHT),
        LayerAttributes::named("merl-brdf"),
        Encoding::FAST_LOSSLESS,
        AnyChannels::sort(list),
    );
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("rgb.exr");
    Image::from_layer(layer).write().to_file(&path).unwrap();
    let back = read_merl_exr(&path).unwrap();
    for n in (0..CELLS).step_by(101) {
        for c in 0..3 {
            let a = back.stored_channel(c)[n];
            let b = table.stored_channel(c)[n];
            assert!((a < 0.0) == (b < 0.0));
            if b >= 0.0 {
                assert!(rel(a, b) < 1e-6, "{a} {b}");
            }
        }
    }
}

#[test]
fn format_detection() {
    let merl_head = [90u8, 0, 0, 0, 90, 0, 0, 0, 180, 0, 0, 0, 1, 2];
    assert_eq!(
        detect_format(Path::new("x.dat"), &merl_head),
        Some(Format::Merl)
    );
    assert_eq!(
        detect_format(Path::new("x.binary"), b"junk"),
        Some(Format::Merl)
    );
    assert_eq!(detect_format(Path::new("x.ASTM"), b""), Some(Format::Astm));
    assert_eq!(
        detect_format(Path::new("x.csv"), b"LAB_NAME x"),
        Some(Format::Csv)
    );
    assert_eq!(
        detect_format(Path::new("x"), b"\nLAB_NAME Cornell\nVARS theta_i,phi_i\n"),
        Some(Format::Astm)
    );
    assert_eq!(
        detect_format(Path::new("x.txt"), b"theta_i, phi_i,theta_v,phi_v,value\n"),
        Some(Format::Csv)
    );
    assert_eq!(detect_format(Path::new("x"), b"\x00\x01\x02"), None);
    // Through files: an ASTM without extension, a CSV named .txt, a MERL named .bin.
    let dir = tempfile::tempdir().unwrap();
    let a = dir.path().join("cornell");
    std::fs::write(
        &a,
        "SAMPLE_NAME s\nVARS theta_i,phi_i,theta_s,phi_s,brdf\n0.1,0,0.1,3.14,0.5\n",
    )
    .unwrap();
    assert_eq!(load_samples(&a, &LoadOptions::default()).unwrap().len(), 1);
    let c = dir.path().join("table.txt");
    std::fs::write(
        &c,
        "theta_i,phi_i,theta_v,phi_v,value\n0.1,0,0.1,3.14,0.5\n",
    )
    .unwrap();
    assert_eq!(load_samples(&c, &LoadOptions::default()).unwrap().len(), 1);
    let mpath = dir.path().join("ct.bin");
    ct_table().write(&mpath, false).unwrap();
    let s = load_samples(&mpath, &LoadOptions::default()).unwrap();
    assert_eq!(s.len(), 2 * ct_table().valid_cells());
    let r = load_samples(
        &mpath,
        &LoadOptions {
            max_theta: Some(1.0),
            ..LoadOptions::default()
        },
    )
    .unwrap();
    assert!(r.theta_v().iter().all(|&t| t <= 1.0));
    let b = load_brdf(&mpath).unwrap();
    let t = 30f64.to_radians();
    let want = cook_torrance().eval(550.0, 0.0, t, PI, t);
    assert!(rel(b.eval(550.0, 0.0, t, PI, t), want) < 0.05);
}
