//! RGL `.bsdf` (Mitsuba 3 tensor file): round trip, evaluation at the nodes,
//! the sample set, format detection, and bad input (every reader error names
//! the field and the byte offset; no panic on arbitrary bytes).

use brdfkit::measured::rgl::{Dtype, RglTable, TensorFile};
use brdfkit::measured::{detect_format, load_brdf, load_samples, Format, LoadOptions};
use brdfkit::{Brdf, Material};
use glam::DVec3;
use std::path::Path;

fn material() -> Material {
    Material::from_args(
        "cook-torrance",
        "rho_d=0.1:0.2:0.3,rho_s=0.5,m=0.25,f0=0.04",
    )
    .unwrap()
}

fn small() -> RglTable {
    RglTable::from_brdf(material().as_brdf(), 4, 8).unwrap()
}

fn p() -> &'static Path {
    Path::new("t.bsdf")
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / a.abs().max(b.abs()).max(1e-300)
}

#[test]
fn write_read_is_bit_exact() {
    let t = small();
    let bytes = t.to_tensor().to_bytes();
    assert_eq!(&bytes[..12], b"tensor_file\0");
    let back = RglTable::from_bytes(&bytes, p()).unwrap();
    assert_eq!(back.to_tensor().to_bytes(), bytes);
    assert_eq!(detect_format(Path::new("x"), &bytes), Some(Format::Rgl));
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("m.bsdf");
    t.write(&path, false).unwrap();
    assert!(t.write(&path, false).is_err(), "kept unless forced");
    let b = load_brdf(&path).unwrap();
    let s = load_samples(&path, &LoadOptions::default()).unwrap();
    assert!(!s.is_empty());
    let (wi, wv) = (
        DVec3::new(0.3, 0.1, 0.9).normalize(),
        DVec3::new(-0.4, 0.2, 0.8).normalize(),
    );
    assert_eq!(b.eval_dir(550.0, wi, wv), back.eval_dir(550.0, wi, wv));
}

#[test]
fn table_reproduces_the_brdf_at_its_nodes() {
    let m = material();
    let t = small();
    let s = t.to_samples().unwrap();
    let pr = s.pairs();
    let mut checked = 0;
    for k in 0..s.len() {
        let (wi, wv) = (pr.wi(k), pr.wv(k));
        if wv.z < 0.1 {
            continue;
        }
        for c in 0..3 {
            let want = m
                .as_brdf()
                .eval_dir(brdfkit::spectrum::RGB_WAVELENGTHS_NM[c], wi, wv);
            // f32 storage.
            assert!(
                rel(s.values(c)[k], want) < 1e-5,
                "{} vs {want}",
                s.values(c)[k]
            );
            checked += 1;
        }
    }
    assert!(checked > 100, "{checked}");
    assert!(s.weight().iter().all(|&w| w >= 0.0));
    // Below the horizon: 0.
    assert_eq!(t.eval(550.0, 0.0, 1.7, 0.0, 0.3), 0.0);
}

#[test]
fn the_table_is_not_assumed_reciprocal() {
    let mut t = small();
    t.scale_vndf(|j, y, x| 1.0 + 0.5 * ((x + 2 * y + j) % 3) as f64)
        .unwrap();
    let (wi, wv) = (
        DVec3::new(0.5, 0.0, 0.8).normalize(),
        DVec3::new(-0.2, 0.3, 0.9).normalize(),
    );
    let a = t.eval_dir(550.0, wi, wv);
    let b = t.eval_dir(550.0, wv, wi);
    assert!(a > 0.0 && b > 0.0 && rel(a, b) > 1e-6, "{a} {b}");
}

fn bytes() -> Vec<u8> {
    small().to_tensor().to_bytes()
}

fn msg(b: &[u8]) -> String {
    RglTable::from_bytes(b, p()).unwrap_err().to_string()
}

#[test]
fn wrong_magic_and_version() {
    let mut b = bytes();
    b[0] = b'T';
    assert!(msg(&b).contains("byte offset 0"), "{}", msg(&b));
    let mut b = bytes();
    b[12] = 2;
    let m = msg(&b);
    assert!(
        m.contains("byte offset 12") && m.contains("version 2.0"),
        "{m}"
    );
    assert!(msg(b"tensor").contains("byte offset 0"));
}

#[test]
fn truncated_files() {
    let b = bytes();
    for n in [13, 17, 20, 40, b.len() / 2, b.len() - 1] {
        let m = msg(&b[..n]);
        assert!(
            m.contains("byte offset") && m.contains("t.bsdf"),
            "{n}: {m}"
        );
    }
    let m = msg(&b[..b.len() - 1]);
    assert!(
        m.contains("description"),
        "the last field's data is cut: {m}"
    );
}

/// Byte position of field `name`'s header entry (its name length).
fn header_of(b: &[u8], name: &str) -> usize {
    let t = TensorFile::from_bytes(b, p()).unwrap();
    let mut at = 18;
    for f in &t.fields {
        if f.name == name {
            return at;
        }
        at += 2 + f.name.len() + 2 + 1 + 8 + 8 * f.shape.len();
    }
    panic!("no field {name}")
}

#[test]
fn unknown_dtype_shapes_and_counts() {
    let b = bytes();
    // dtype byte of `vndf`
    let at = header_of(&b, "vndf") + 2 + 4 + 2;
    let mut c = b.clone();
    c[at] = 42;
    let m = msg(&c);
    assert!(
        m.contains("unknown dtype code 42") && m.contains(&format!("byte offset {at}")),
        "{m}"
    );
    // f64 instead of f32 for `vndf`: its data no longer fits or disagrees.
    let mut c = b.clone();
    c[at] = Dtype::F64.code();
    assert!(msg(&c).contains("vndf"), "{}", msg(&c));
    // A huge shape entry: no allocation, an error naming the field.
    let mut c = b.clone();
    let shape0 = at + 1 + 8;
    c[shape0..shape0 + 8].copy_from_slice(&u64::MAX.to_le_bytes());
    let m = msg(&c);
    assert!(m.contains("vndf") && m.contains("overflows"), "{m}");
    let mut c = b.clone();
    c[shape0..shape0 + 8].copy_from_slice(&(1u64 << 40).to_le_bytes());
    assert!(msg(&c).contains("vndf"), "{}", msg(&c));
    // A field count far beyond the file.
    let mut c = b.clone();
    c[14..18].copy_from_slice(&u32::MAX.to_le_bytes());
    let m = msg(&c);
    assert!(
        m.contains("byte offset 14") && m.contains("field count"),
        "{m}"
    );
    // Shapes that disagree: vndf's θi axis (shape entry 1) set to 3.
    let mut c = b.clone();
    let shape1 = shape0 + 8;
    c[shape1..shape1 + 8].copy_from_slice(&3u64.to_le_bytes());
    let m = msg(&c);
    assert!(m.contains("vndf") && m.contains("expected"), "{m}");
}

#[test]
fn nan_and_inf_name_field_and_offset() {
    let b = bytes();
    let t = TensorFile::from_bytes(&b, p()).unwrap();
    let rgb = t.field("rgb").unwrap().offset as usize;
    for bad in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY] {
        let mut c = b.clone();
        c[rgb + 8..rgb + 12].copy_from_slice(&bad.to_le_bytes());
        let m = msg(&c);
        assert!(
            m.contains("`rgb` value 2") && m.contains(&format!("byte offset {}", rgb + 8)),
            "{m}"
        );
    }
    let theta = t.field("theta_i").unwrap().offset as usize;
    let mut c = b.clone();
    c[theta..theta + 4].copy_from_slice(&f32::NAN.to_le_bytes());
    assert!(msg(&c).contains("theta_i"));
}

#[test]
fn missing_fields_and_anisotropic_tables() {
    let t = small().to_tensor();
    for name in ["theta_i", "vndf", "rgb", "jacobian", "sigma"] {
        let mut u = t.clone();
        u.fields.retain(|f| f.name != name);
        let e = RglTable::from_tensor(&u, p()).unwrap_err().to_string();
        assert!(e.contains(name), "{name}: {e}");
    }
    let mut u = t.clone();
    let f = u.fields.iter_mut().find(|f| f.name == "phi_i").unwrap();
    f.shape = vec![3];
    f.data = [0f32, 1.0, 2.0]
        .iter()
        .flat_map(|v| v.to_le_bytes())
        .collect();
    let e = RglTable::from_tensor(&u, p()).unwrap_err().to_string();
    assert!(e.contains("anisotropic"), "{e}");
}

#[test]
fn random_and_mutated_bytes_never_panic() {
    // ≥ 10⁵ inputs: random bytes, and the valid file with 1–4 bytes changed,
    // truncated or extended (the cargo-fuzz target is fuzz/fuzz_targets/rgl.rs).
    let b = bytes();
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    let mut ok = 0;
    for n in 0..100_000 {
        let input: Vec<u8> = match n % 4 {
            0 => (0..(next() % 300) as usize).map(|_| next() as u8).collect(),
            1 => {
                let mut c = b.clone();
                for _ in 0..1 + next() % 4 {
                    let i = (next() as usize) % c.len().min(400);
                    c[i] = next() as u8;
                }
                c
            }
            2 => b[..(next() as usize) % b.len()].to_vec(),
            _ => {
                let mut c = b.clone();
                let i = (next() as usize) % c.len();
                c[i] ^= 1 << (next() % 8);
                c
            }
        };
        if let Ok(t) = RglTable::from_bytes(&input, p()) {
            ok += 1;
            let _ = t.eval(550.0, 0.0, 0.5, 3.0, 0.5);
        }
    }
    assert!(ok > 0);
}
