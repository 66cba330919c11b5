//! UTIA `.bin` tables: write → read round trip, the table at and between its
//! nodes against the model it tabulates and an interpolation written here,
//! fits that recover known parameters, the sample set's weights, format
//! detection, and the command line (`fit`, `eval --data`, `render --data`,
//! `compare`).

use brdfkit::fit::{fit, FitConfig, FitReport, ParamValue};
use brdfkit::measured::utia::{UtiaTable, FILE_LEN};
use brdfkit::measured::{
    detect_format, format_of, load_brdf, load_samples, load_samples_from_bytes, Format, LoadOptions,
};
use brdfkit::models::ModelKind;
use brdfkit::{Brdf, Material};
use std::f64::consts::PI;
use std::path::Path;
use std::process::Command;

const LAMBDAS: [f64; 3] = [610.0, 550.0, 465.0];

fn phong() -> Material {
    Material::from_args("phong", "rho_d=0.1:0.2:0.3,rho_s=0.5:0.4:0.3,f=30").unwrap()
}

fn lambert() -> Material {
    Material::from_args("lambert", "rho_d=0.2:0.4:0.6").unwrap()
}

fn p() -> &'static Path {
    Path::new("t.bin")
}

/// A small xorshift generator, so the test needs no seeding conventions.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

// ------------------------------------------------------------ an independent reader

/// The stored value of channel c at θi index a, φi index b, θv index d,
/// φv index e, from the file bytes (layout [3][6][48][6][48], f64 LE).
fn stored_at(bytes: &[u8], c: usize, a: usize, b: usize, d: usize, e: usize) -> f64 {
    let n = (((c * 6 + a) * 48 + b) * 6 + d) * 48 + e;
    f64::from_le_bytes(bytes[8 * n..8 * n + 8].try_into().unwrap())
}

/// The reference reader's lookup, written in degrees as it is: θ weights
/// from ⌊θ/15⌋ with the lower index capped at 4 (so extrapolating beyond
/// 75°), φ periodic in 7.5° steps, negatives clamped before, the result
/// clamped after, everything times 1/140.
fn reference(bytes: &[u8], c: usize, ti: f64, pi: f64, tv: f64, pv: f64) -> f64 {
    let (ti, tv) = (ti.to_degrees(), tv.to_degrees());
    if ti >= 90.0 || tv >= 90.0 {
        return 0.0;
    }
    let wrap = |p: f64| {
        let d = p.to_degrees() % 360.0;
        if d < 0.0 {
            d + 360.0
        } else {
            d
        }
    };
    let theta = |t: f64| {
        let lo = ((t / 15.0).floor() as usize).min(4);
        let w1 = (t - 15.0 * lo as f64) / 15.0;
        [(lo, 1.0 - w1), (lo + 1, w1)]
    };
    let phi = |d: f64| {
        let lo = ((d / 7.5).floor() as usize).min(47);
        let w1 = (d - 7.5 * lo as f64) / 7.5;
        [(lo, 1.0 - w1), ((lo + 1) % 48, w1)]
    };
    let mut sum = 0.0;
    for (a, wa) in theta(ti) {
        for (b, wb) in phi(wrap(pi)) {
            for (d, wd) in theta(tv) {
                for (e, we) in phi(wrap(pv)) {
                    sum += wa * wb * wd * we * stored_at(bytes, c, a, b, d, e).max(0.0);
                }
            }
        }
    }
    (sum / 140.0).max(0.0)
}

// ------------------------------------------------------------ tests

#[test]
fn write_read_round_trip_is_exact() {
    let t = UtiaTable::tabulate(phong().as_brdf()).unwrap();
    let mut stored = t.stored().to_vec();
    // Negative values and −0.0 are kept as they are in the file.
    stored[5] = -3.25;
    stored[777] = -0.0;
    stored[200_000] = 1e-300;
    let t = UtiaTable::from_stored(stored).unwrap();
    let bytes = t.to_bytes();
    assert_eq!(bytes.len(), FILE_LEN);
    let back = UtiaTable::from_bytes(&bytes, p()).unwrap();
    assert_eq!(back, t);
    assert_eq!(back.to_bytes(), bytes);
    assert_eq!(back.stored()[777].to_bits(), (-0.0f64).to_bits());
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("m.bin");
    t.write(&f, false).unwrap();
    assert_eq!(std::fs::read(&f).unwrap(), bytes);
    assert_eq!(UtiaTable::read(&f).unwrap(), t);
    assert!(t.write(&f, false).is_err(), "an existing file is kept");
    // A negative stored value is 0 in the BRDF.
    assert_eq!(back.value(0, 0, 0, 0, 5), 0.0);
}

#[test]
fn nodes_equal_the_model() {
    let m = phong();
    let bytes = UtiaTable::tabulate(m.as_brdf()).unwrap().to_bytes();
    let t = UtiaTable::from_bytes(&bytes, p()).unwrap();
    let mut worst: f64 = 0.0;
    for a in 0..6 {
        for b in 0..48 {
            for d in 0..6 {
                for e in (0..48).step_by(5) {
                    let (ti, pi) = (
                        (15.0 * a as f64).to_radians(),
                        (7.5 * b as f64).to_radians(),
                    );
                    let (tv, pv) = (
                        (15.0 * d as f64).to_radians(),
                        (7.5 * e as f64).to_radians(),
                    );
                    for l in LAMBDAS {
                        let want = m.eval(l, pi, ti, pv, tv);
                        let got = t.eval(l, pi, ti, pv, tv);
                        worst = worst.max((got - want).abs() / want.abs().max(1.0));
                    }
                }
            }
        }
    }
    assert!(worst <= 1e-12, "worst difference at the nodes {worst:e}");
}

#[test]
fn between_nodes_follows_the_documented_interpolation() {
    let bytes = UtiaTable::tabulate(phong().as_brdf()).unwrap().to_bytes();
    let t = UtiaTable::from_bytes(&bytes, p()).unwrap();
    let mut rng = Rng(0x2545_f491_4f6c_dd1d);
    let mut beyond = 0;
    for n in 0..20_000 {
        // θ over [0°, 90°) — a quarter of them beyond the last node, 75° —
        // and φ over [−4π, 4π).
        let th = |r: &mut Rng| {
            if n % 4 == 0 {
                (75.0 + 15.0 * r.next()).to_radians().min(PI / 2.0 - 1e-9)
            } else {
                r.next() * PI / 2.0 * 0.999
            }
        };
        let (ti, tv) = (th(&mut rng), th(&mut rng));
        let (pi, pv) = ((rng.next() - 0.5) * 8.0 * PI, (rng.next() - 0.5) * 8.0 * PI);
        beyond += usize::from(ti > 75f64.to_radians() || tv > 75f64.to_radians());
        for (c, l) in LAMBDAS.into_iter().enumerate() {
            let want = reference(&bytes, c, ti, pi, tv, pv);
            let got = t.eval(l, pi, ti, pv, tv);
            assert!(
                (got - want).abs() <= 1e-12 * want.abs().max(1e-3),
                "({ti}, {pi}, {tv}, {pv}) channel {c}: {got} vs {want}"
            );
        }
    }
    assert!(beyond > 4000, "{beyond}");
    // On or below the horizon: 0; the vector form agrees with the angle form
    // away from the pole.
    assert_eq!(t.eval(550.0, 0.0, PI / 2.0, 1.0, 0.3), 0.0);
    assert_eq!(t.eval(550.0, 0.0, 0.3, 1.0, 2.0), 0.0);
    let (ti, pi, tv, pv) = (0.7, 1.1, 0.4, 4.0);
    let wi = brdfkit::geometry::spherical_to_dir(ti, pi);
    let wv = brdfkit::geometry::spherical_to_dir(tv, pv);
    let (a, b) = (t.eval(550.0, pi, ti, pv, tv), t.eval_dir(550.0, wi, wv));
    assert!((a - b).abs() <= 1e-12 * a, "{a} {b}");
    assert!(!t.is_reciprocal());
}

fn chans(r: &FitReport, k: &str) -> Vec<f64> {
    match &r.params[k] {
        ParamValue::Number(x) => vec![*x],
        ParamValue::Channels(v) => v.clone(),
        ParamValue::Word(w) => panic!("{k} is {w}"),
    }
}

fn through_file(m: &Material) -> brdfkit::SampleSet {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("table.bin");
    UtiaTable::tabulate(m.as_brdf())
        .unwrap()
        .write(&f, false)
        .unwrap();
    load_samples(&f, &LoadOptions::default()).unwrap()
}

#[test]
fn fit_recovers_lambert_exactly() {
    let s = through_file(&lambert());
    let r = fit(&s, ModelKind::Lambert, &FitConfig::default()).unwrap();
    let rd = chans(&r, "rho_d");
    for (c, want) in [0.2, 0.4, 0.6].into_iter().enumerate() {
        // A linear least-squares problem on exact data: the rounding of
        // value·140/140 only.
        assert!((rd[c] - want).abs() < 1e-12, "channel {c}: {}", rd[c]);
    }
}

#[test]
fn fit_recovers_phong() {
    // Noiseless values at the 82 944 nodes, so the true parameters are an
    // exact minimum: the project's noiseless contract (tests/fit_roundtrip.rs:
    // ρ to 1e-8 absolute, f to 1e-6 relative) applies. The lobe (half-width
    // ≈ 1/√30 rad ≈ 10°) spans several 7.5° φ and 15° θ nodes.
    let s = through_file(&phong());
    let r = fit(&s, ModelKind::Phong, &FitConfig::default()).unwrap();
    let (rd, rs) = (chans(&r, "rho_d"), chans(&r, "rho_s"));
    for c in 0..3 {
        assert!((rd[c] - [0.1, 0.2, 0.3][c]).abs() < 1e-8, "rho_d {rd:?}");
        assert!((rs[c] - [0.5, 0.4, 0.3][c]).abs() < 1e-8, "rho_s {rs:?}");
    }
    let f = chans(&r, "f")[0];
    assert!((f - 30.0).abs() / 30.0 < 1e-6, "f = {f}");
}

#[test]
fn sample_weights_are_the_node_measures() {
    let s = UtiaTable::tabulate(lambert().as_brdf())
        .unwrap()
        .to_samples()
        .unwrap();
    assert_eq!(s.len(), 6 * 48 * 6 * 48);
    // The θ band of each node: between the midpoints to its neighbours, from
    // 0 for the first node, to the horizon for the last; Δφ = 7.5°.
    let band = |deg: f64| {
        // θ nodes are whole multiples of 15°.
        let deg = deg.round();
        let a = (deg - 7.5).max(0.0).to_radians();
        let b = if deg >= 75.0 { 90.0 } else { deg + 7.5 };
        a.cos() - b.to_radians().cos()
    };
    let dphi = 7.5f64.to_radians();
    let mut total = 0.0;
    for k in 0..s.len() {
        let (ti, tv) = (s.theta_i()[k].to_degrees(), s.theta_v()[k].to_degrees());
        let want = band(ti) * dphi * band(tv) * dphi;
        let w = s.weight()[k];
        assert!((w - want).abs() <= 1e-14, "row {k}: {w} vs {want}");
        total += w;
    }
    // Every pair of upper-hemisphere directions, once: (2π)².
    assert!((total - 4.0 * PI * PI).abs() < 1e-10, "{total}");
    // Values are the node values: ρ/π per channel.
    for (c, want) in [0.2, 0.4, 0.6].into_iter().enumerate() {
        let v = &s.all_values()[c];
        assert!(v.iter().all(|x| (x - want / PI).abs() < 1e-15));
    }
}

#[test]
fn detected_by_name_and_by_size() {
    let bytes = UtiaTable::tabulate(lambert().as_brdf()).unwrap().to_bytes();
    let head = &bytes[..4096];
    assert_eq!(detect_format(Path::new("a.bin"), head), Some(Format::Utia));
    assert_eq!(detect_format(Path::new("a.BIN"), head), Some(Format::Utia));
    // Without the name, by its exact length (through bytes or a file).
    let opts = LoadOptions::default();
    let s = load_samples_from_bytes(&bytes, Path::new("-"), &opts).unwrap();
    assert_eq!(s.len(), 82_944);
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("table.dat");
    std::fs::write(&f, &bytes).unwrap();
    assert_eq!(format_of(&f).unwrap(), Format::Utia);
    let b = load_brdf(&f).unwrap();
    let want = 0.4 / PI;
    assert!((b.eval(550.0, 0.3, 0.5, 2.0, 0.6) - want).abs() < 1e-14);
    // A MERL file named .bin is still MERL (its header decides first).
    let mut merl: Vec<u8> = [90i32, 90, 180]
        .iter()
        .flat_map(|d| d.to_le_bytes())
        .collect();
    merl.extend_from_slice(&[0; 64]);
    assert_eq!(detect_format(Path::new("m.bin"), &merl), Some(Format::Merl));
    // A text file of exactly the UTIA length is not taken for UTIA.
    let mut text = b"theta_i,phi_i,theta_v,phi_v,value\n".to_vec();
    text.resize(FILE_LEN, b'\n');
    let e = load_samples_from_bytes(&text, Path::new("-"), &opts).unwrap_err();
    assert!(!e.to_string().contains("UTIA"), "{e}");
}

// ------------------------------------------------------------ command line

fn brdfkit(args: &[&str], dir: &Path) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_brdfkit"))
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap()
}

fn ok(o: &std::process::Output) -> String {
    assert!(
        o.status.success(),
        "exit {:?}: {}",
        o.status.code(),
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8(o.stdout.clone()).unwrap()
}

#[test]
fn command_line_takes_utia_files() {
    let dir = tempfile::tempdir().unwrap();
    let m = phong();
    UtiaTable::tabulate(m.as_brdf())
        .unwrap()
        .write(&dir.path().join("t.bin"), false)
        .unwrap();
    // eval --data: the library's lookup, at a node and between nodes.
    std::fs::write(
        dir.path().join("q.csv"),
        "theta_i_deg,phi_i_deg,theta_v_deg,phi_v_deg\n30,0,30,180\n37,11,52,200\n",
    )
    .unwrap();
    let out = ok(&brdfkit(&["eval", "--data", "t.bin", "q.csv"], dir.path()));
    let lines: Vec<&str> = out.lines().collect();
    assert!(lines[0].ends_with(",r,g,b"), "{}", lines[0]);
    let table = load_brdf(&dir.path().join("t.bin")).unwrap();
    for (line, [ti, pi, tv, pv]) in lines[1..]
        .iter()
        .zip([[30.0, 0.0, 30.0, 180.0], [37.0, 11.0, 52.0, 200.0]])
    {
        let r: f64 = line.split(',').nth(4).unwrap().parse().unwrap();
        let [ti, pi, tv, pv] = [ti, pi, tv, pv].map(|d: f64| d.to_radians());
        let want = table.eval(610.0, pi, ti, pv, tv);
        assert!((r - want).abs() <= 1e-12 * want, "{line}: {want}");
    }
    let at_node = m.eval(610.0, 0.0, 30f64.to_radians(), PI, 30f64.to_radians());
    let r: f64 = lines[1].split(',').nth(4).unwrap().parse().unwrap();
    assert!(
        (r - at_node).abs() <= 1e-12 * at_node,
        "{r} vs the model's {at_node}"
    );
    // fit
    let out = ok(&brdfkit(
        &["fit", "t.bin", "--model", "phong", "--json"],
        dir.path(),
    ));
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let f = v["params"]["f"].as_f64().unwrap();
    assert!((f - 30.0).abs() < 1e-4, "{f}");
    // render --data
    let out = ok(&brdfkit(
        &["render", "--data", "t.bin", "-o", "s.png", "--size", "24"],
        dir.path(),
    ));
    assert!(out.contains("s.png") && out.contains("s.exr"), "{out}");
    assert!(dir.path().join("s.png").is_file());
    // compare, one model
    let out = ok(&brdfkit(
        &["compare", "t.bin", "--models", "lambert", "-o", "rep"],
        dir.path(),
    ));
    assert!(out.contains("lambert"), "{out}");
    // A .bin of the wrong length: the UTIA reader's error, exit 1.
    std::fs::write(dir.path().join("short.bin"), [0u8; 100]).unwrap();
    let o = brdfkit(&["fit", "short.bin", "--model", "lambert"], dir.path());
    assert_eq!(o.status.code(), Some(1));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        e.contains("short.bin") && e.contains("UTIA") && e.contains("byte offset 100"),
        "{e}"
    );
}
