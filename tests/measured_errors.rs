//! Broken input: every case is a typed `Error::Parse` naming the file, the
//! position (line/column or byte offset) and the reason — never a panic, never
//! an allocation sized by an unchecked header. Plus "arbitrary bytes never
//! panic" property tests per parser.

use brdfkit::error::Position;
use brdfkit::measured::merl::{MerlTable, CELLS, FILE_LEN, HEADER_LEN};
use brdfkit::measured::rgl::RglTable;
use brdfkit::measured::utia::{self, UtiaTable};
use brdfkit::measured::{astm, csv, load_samples, LoadOptions};
use brdfkit::{Error, Result, SampleSet};
use proptest::prelude::*;
use std::path::{Path, PathBuf};

/// Unpacks a parse error, checking that its message names the file.
fn parse_err<T: std::fmt::Debug>(r: Result<T>, file: &str) -> (Position, String) {
    match r {
        Err(e @ Error::Parse { .. }) => {
            let msg = e.to_string();
            assert!(msg.contains(file), "message `{msg}` does not name {file}");
            let Error::Parse {
                position, reason, ..
            } = e
            else {
                unreachable!()
            };
            (position, reason)
        }
        other => panic!("expected a parse error, got {other:?}"),
    }
}

fn line_col(p: &Position) -> (usize, Option<&str>) {
    match p {
        Position::Line { line, column } => (*line, column.as_deref()),
        other => panic!("expected a line position, got {other:?}"),
    }
}

fn byte(p: &Position) -> u64 {
    match p {
        Position::Byte(b) => *b,
        other => panic!("expected a byte offset, got {other:?}"),
    }
}

// ---------------------------------------------------------------- MERL

fn merl_header(dims: [i32; 3]) -> Vec<u8> {
    dims.iter().flat_map(|d| d.to_le_bytes()).collect()
}

/// A valid MERL file (all cells 1.0, a few negative = missing).
fn merl_bytes() -> Vec<u8> {
    let mut b = merl_header([90, 90, 180]);
    b.resize(FILE_LEN, 0);
    for (n, c) in b[HEADER_LEN..].chunks_exact_mut(8).enumerate() {
        let v: f64 = if n % 1000 == 7 { -1.0 } else { 1.0 };
        c.copy_from_slice(&v.to_le_bytes());
    }
    b
}

fn merl_parse(bytes: &[u8]) -> Result<MerlTable> {
    MerlTable::from_bytes(bytes, Path::new("bad.binary"))
}

#[test]
fn merl_truncated_table() {
    let mut b = merl_bytes();
    b.truncate(FILE_LEN - 5);
    let (p, r) = parse_err(merl_parse(&b), "bad.binary");
    assert_eq!(byte(&p), (FILE_LEN - 5) as u64);
    assert!(r.contains("truncated"), "{r}");
}

#[test]
fn merl_truncated_header() {
    let (p, r) = parse_err(merl_parse(&[90, 0, 0, 0, 90]), "bad.binary");
    assert_eq!(byte(&p), 5);
    assert!(r.contains("header"), "{r}");
}

#[test]
fn merl_empty_file() {
    let (p, r) = parse_err(merl_parse(&[]), "bad.binary");
    assert_eq!(byte(&p), 0);
    assert!(r.contains("truncated"), "{r}");
}

#[test]
fn merl_wrong_dims() {
    // Dims that fit the file's length but are not 90×90×180.
    let mut b = merl_header([180, 90, 90]);
    b.extend_from_slice(&merl_bytes()[HEADER_LEN..]);
    let (p, r) = parse_err(merl_parse(&b), "bad.binary");
    assert_eq!(byte(&p), 0);
    assert!(r.contains("180×90×90") && r.contains("90×90×180"), "{r}");
    // Small dims with a matching small file.
    let mut b = merl_header([2, 2, 2]);
    b.resize(HEADER_LEN + 3 * 8 * 8, 0);
    let (_, r) = parse_err(merl_parse(&b), "bad.binary");
    assert!(r.contains("2×2×2"), "{r}");
}

#[test]
fn merl_negative_dims() {
    let mut b = merl_header([90, -90, 180]);
    b.extend_from_slice(&[0; 64]);
    let (p, r) = parse_err(merl_parse(&b), "bad.binary");
    assert_eq!(byte(&p), 4);
    assert!(r.contains("negative"), "{r}");
}

#[test]
fn merl_dims_product_overflows() {
    let b = merl_header([i32::MAX, i32::MAX, i32::MAX]);
    let (p, r) = parse_err(merl_parse(&b), "bad.binary");
    assert_eq!(byte(&p), 0);
    assert!(r.contains("overflow"), "{r}");
}

#[test]
fn merl_dims_exceed_the_file() {
    let mut b = merl_header([1000, 1000, 1000]);
    b.extend_from_slice(&[0; 100]);
    let (p, r) = parse_err(merl_parse(&b), "bad.binary");
    assert_eq!(byte(&p), 0);
    assert!(r.contains("24000000012") && r.contains("112"), "{r}");
}

#[test]
fn merl_trailing_bytes() {
    let mut b = merl_bytes();
    b.extend_from_slice(b"xyz");
    let (p, r) = parse_err(merl_parse(&b), "bad.binary");
    assert_eq!(byte(&p), FILE_LEN as u64);
    assert!(r.contains("3 bytes after"), "{r}");
}

#[test]
fn merl_nan_and_inf() {
    for (bad, name) in [
        (f64::NAN, "NaN"),
        (f64::INFINITY, "inf"),
        (f64::NEG_INFINITY, "-inf"),
    ] {
        let mut b = merl_bytes();
        // Green channel (block 1), cell 1234.
        let n = CELLS + 1234;
        let at = HEADER_LEN + 8 * n;
        b[at..at + 8].copy_from_slice(&bad.to_le_bytes());
        let (p, r) = parse_err(merl_parse(&b), "bad.binary");
        assert_eq!(byte(&p), at as u64);
        assert!(
            r.contains("green") && r.contains(name) && r.contains("finite"),
            "{r}"
        );
    }
}

#[test]
fn merl_negative_values_are_missing_not_errors() {
    let b = merl_bytes();
    let t = merl_parse(&b).unwrap();
    // Every negative value is the missing marker: those cells are skipped.
    let missing = (0..CELLS).filter(|n| n % 1000 == 7).count();
    assert!(t.valid_cells() <= CELLS - missing);
    assert_eq!(t.to_bytes(), b, "bit-exact, markers included");
    let s = t.to_samples(None).unwrap();
    assert!(s.values(0).iter().all(|&v| v >= 0.0));
}

#[test]
fn merl_random_bytes() {
    let mut state = 12345u64;
    let b: Vec<u8> = (0..4096)
        .map(|_| {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 33) as u8
        })
        .collect();
    let (p, _) = parse_err(merl_parse(&b), "bad.binary");
    assert!(matches!(p, Position::Byte(_)));
}

#[test]
fn merl_file_header_is_checked_before_allocating() {
    let dir = tempfile::tempdir().unwrap();
    // A header claiming a ~24 GB table on a 100-byte file.
    let small = dir.path().join("huge-dims.binary");
    let mut b = merl_header([1000, 1000, 1000]);
    b.extend_from_slice(&[0; 88]);
    std::fs::write(&small, &b).unwrap();
    let (p, r) = parse_err(MerlTable::read(&small), "huge-dims.binary");
    assert_eq!(byte(&p), 0);
    assert!(r.contains("file holds 100"), "{r}");
    // A truncated standard file through `read` and through load_samples.
    let t = dir.path().join("truncated.binary");
    let mut b = merl_header([90, 90, 180]);
    b.extend_from_slice(&[0; 1000]);
    std::fs::write(&t, &b).unwrap();
    let (p, r) = parse_err(MerlTable::read(&t), "truncated.binary");
    assert_eq!(byte(&p), 1012);
    assert!(r.contains("truncated"), "{r}");
    let (p, _) = parse_err(
        load_samples(&t, &LoadOptions::default()),
        "truncated.binary",
    );
    assert_eq!(byte(&p), 1012);
    // A large sparse file with non-MERL dims: rejected from its 12-byte header.
    let sparse = dir.path().join("sparse.binary");
    let mut f = std::fs::File::create(&sparse).unwrap();
    std::io::Write::write_all(&mut f, &merl_header([1000, 1000, 100])).unwrap();
    if f.set_len(12 + 3 * 8 * 100_000_000).is_ok() {
        let (p, r) = parse_err(MerlTable::read(&sparse), "sparse.binary");
        assert_eq!(byte(&p), 0);
        assert!(r.contains("90×90×180"), "{r}");
    } else {
        eprintln!("note: sparse files unsupported here; skipped the large-file case");
    }
}

#[test]
fn merl_header_claiming_2_pow_40_cells_fails_before_allocating() {
    // 16384 × 8192 × 8192 = 2⁴⁰ cells (a 26 TB table) on a 112-byte file:
    // refused from the header and the file's length, at the dims' offset.
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("huge.binary");
    let mut b = merl_header([1 << 14, 1 << 13, 1 << 13]);
    b.extend_from_slice(&[0; 100]);
    std::fs::write(&f, &b).unwrap();
    for (r, name) in [
        (MerlTable::read(&f), "huge.binary"),
        (merl_parse(&b), "bad.binary"),
    ] {
        let (p, r) = parse_err(r, name);
        assert_eq!(byte(&p), 0);
        assert!(
            r.contains("dims 16384×8192×8192") && r.contains("holds 112"),
            "{r}"
        );
    }
}

// ---------------------------------------------------------------- UTIA

/// A valid UTIA file: value n is n mod 97 (a few negative: clamped, not errors).
fn utia_bytes() -> Vec<u8> {
    (0..utia::VALUES)
        .flat_map(|n| {
            let v = if n % 1009 == 3 { -0.5 } else { (n % 97) as f64 };
            v.to_le_bytes()
        })
        .collect()
}

fn utia_parse(bytes: &[u8]) -> Result<UtiaTable> {
    UtiaTable::from_bytes(bytes, Path::new("bad.bin"))
}

#[test]
fn utia_valid_file_with_negative_values_reads() {
    let t = utia_parse(&utia_bytes()).unwrap();
    // n = 3 is negative: 0 in the BRDF; n = 4 is 4/140.
    assert_eq!(t.value(0, 0, 0, 0, 3), 0.0);
    assert_eq!(t.value(0, 0, 0, 0, 4), 4.0 / 140.0);
}

#[test]
fn utia_truncated_and_empty() {
    let b = utia_bytes();
    for n in [0, 7, 8, utia::FILE_LEN / 2, utia::FILE_LEN - 5] {
        let (p, r) = parse_err(utia_parse(&b[..n]), "bad.bin");
        assert_eq!(byte(&p), n as u64);
        assert!(r.contains("truncated") && r.contains("1990656"), "{n}: {r}");
    }
}

#[test]
fn utia_trailing_bytes() {
    let mut b = utia_bytes();
    b.extend_from_slice(b"xyz");
    let (p, r) = parse_err(utia_parse(&b), "bad.bin");
    assert_eq!(byte(&p), utia::FILE_LEN as u64);
    assert!(r.contains("3 bytes after"), "{r}");
}

#[test]
fn utia_nan_and_inf_name_the_value_and_offset() {
    // Green channel, θi node 1 (15°), φi node 2 (15°), θv node 3 (45°), φv node 4 (30°).
    let n = utia::utia_index(1, 1, 2, 3, 4);
    for (bad, name) in [
        (f64::NAN, "NaN"),
        (f64::INFINITY, "inf"),
        (f64::NEG_INFINITY, "-inf"),
    ] {
        let mut b = utia_bytes();
        b[8 * n..8 * n + 8].copy_from_slice(&bad.to_le_bytes());
        let (p, r) = parse_err(utia_parse(&b), "bad.bin");
        assert_eq!(byte(&p), 8 * n as u64);
        assert!(
            r.contains("green value at θi 15°, φi 15°, θv 45°, φv 30°")
                && r.contains(name)
                && r.contains("finite"),
            "{r}"
        );
    }
}

#[test]
fn utia_file_length_is_checked_before_reading() {
    let dir = tempfile::tempdir().unwrap();
    // A sparse 2⁴⁰-byte file: refused from its length, nothing read.
    let f = dir.path().join("huge.bin");
    let file = std::fs::File::create(&f).unwrap();
    if file.set_len(1 << 40).is_ok() {
        let (p, r) = parse_err(UtiaTable::read(&f), "huge.bin");
        assert_eq!(byte(&p), utia::FILE_LEN as u64);
        assert!(r.contains("bytes after"), "{r}");
    } else {
        eprintln!("note: sparse files unsupported here; skipped the large-file case");
    }
    // A short .bin through load_samples: the UTIA reader's error.
    let short = dir.path().join("short.bin");
    std::fs::write(&short, [1u8; 24]).unwrap();
    let (p, r) = parse_err(load_samples(&short, &LoadOptions::default()), "short.bin");
    assert_eq!(byte(&p), 24);
    assert!(r.contains("UTIA"), "{r}");
}

// ---------------------------------------------------------------- RGL

/// A small valid `.bsdf` (one θi node, a 2×2 grid).
fn rgl_bytes() -> Vec<u8> {
    let m = brdfkit::Material::from_args("lambert", "rho_d=0.5").unwrap();
    RglTable::from_brdf(m.as_brdf(), 1, 2)
        .unwrap()
        .to_tensor()
        .to_bytes()
}

fn rgl_parse(bytes: &[u8]) -> Result<RglTable> {
    RglTable::from_bytes(bytes, Path::new("bad.bsdf"))
}

/// Byte offset of the first field's dtype code and of its first shape entry.
/// The first field (`theta_i`) is at 18: name length, name, rank, dtype,
/// data offset, shape.
fn rgl_first_field(b: &[u8]) -> (usize, usize) {
    let name_len = usize::from(u16::from_le_bytes([b[18], b[19]]));
    let dtype = 18 + 2 + name_len + 2;
    (dtype, dtype + 1 + 8)
}

#[test]
fn rgl_wrong_magic_and_version() {
    let mut b = rgl_bytes();
    b[3] = b'X';
    let (p, r) = parse_err(rgl_parse(&b), "bad.bsdf");
    assert_eq!(byte(&p), 0);
    assert!(r.contains("tensor_file"), "{r}");
    let mut b = rgl_bytes();
    b[12] = 2;
    let (p, r) = parse_err(rgl_parse(&b), "bad.bsdf");
    assert_eq!(byte(&p), 12);
    assert!(r.contains("version 2.0"), "{r}");
    let mut b = rgl_bytes();
    b[13] = 7;
    let (p, r) = parse_err(rgl_parse(&b), "bad.bsdf");
    assert_eq!(byte(&p), 12);
    assert!(r.contains("version 1.7"), "{r}");
}

#[test]
fn rgl_truncated_header_and_data() {
    let b = rgl_bytes();
    for n in [0, 5, 12, 13, 17, 19, 25, 40] {
        let (p, r) = parse_err(rgl_parse(&b[..n]), "bad.bsdf");
        // Before the magic ends: offset 0; a field count that cannot fit
        // the rest: at the count (14); else truncated where the file ends.
        let at = byte(&p);
        match at {
            0 => assert!(n < 12 && r.contains("tensor_file"), "{n}: {r}"),
            14 => assert!(
                r.contains("field count") && r.contains("does not fit"),
                "{n}: {r}"
            ),
            _ => assert!(at == n as u64 && r.contains("truncated"), "{n}: {at} {r}"),
        }
    }
    // Cut inside the last field's data: the error names that field.
    let (p, r) = parse_err(rgl_parse(&b[..b.len() - 1]), "bad.bsdf");
    assert!(r.contains("description") && byte(&p) > 18, "{r}");
}

#[test]
fn rgl_unknown_dtype_names_field_and_offset() {
    let b = rgl_bytes();
    let (dtype, _) = rgl_first_field(&b);
    for code in [0u8, 12, 255] {
        let mut c = b.clone();
        c[dtype] = code;
        let (p, r) = parse_err(rgl_parse(&c), "bad.bsdf");
        assert_eq!(byte(&p), dtype as u64);
        assert!(
            r.contains("theta_i") && r.contains(&format!("unknown dtype code {code}")),
            "{r}"
        );
    }
    // A known dtype the table cannot use (u16 for θi, with data that fits).
    let mut c = b.clone();
    c[dtype] = brdfkit::measured::rgl::Dtype::U16.code();
    let (_, r) = parse_err(rgl_parse(&c), "bad.bsdf");
    assert!(r.contains("theta_i"), "{r}");
}

#[test]
fn rgl_header_claiming_2_pow_40_elements_fails_before_allocating() {
    let b = rgl_bytes();
    let (_, shape0) = rgl_first_field(&b);
    let data_at = u64::from_le_bytes(b[shape0 - 8..shape0].try_into().unwrap());
    let mut c = b.clone();
    c[shape0..shape0 + 8].copy_from_slice(&(1u64 << 40).to_le_bytes());
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("huge.bsdf");
    std::fs::write(&f, &c).unwrap();
    for (r, name) in [
        (rgl_parse(&c), "bad.bsdf"),
        (RglTable::read(&f), "huge.bsdf"),
    ] {
        let (p, r) = parse_err(r, name);
        assert_eq!(byte(&p), data_at);
        assert!(r.contains("theta_i") && r.contains("1099511627776"), "{r}");
    }
    // A shape whose byte size overflows u64: at the shape's offset.
    c[shape0..shape0 + 8].copy_from_slice(&u64::MAX.to_le_bytes());
    let (p, r) = parse_err(rgl_parse(&c), "bad.bsdf");
    assert_eq!(byte(&p), shape0 as u64);
    assert!(r.contains("theta_i") && r.contains("overflows"), "{r}");
    // A field count of 2³² − 1 on a small file.
    let mut c = b.clone();
    c[14..18].copy_from_slice(&u32::MAX.to_le_bytes());
    let (p, r) = parse_err(rgl_parse(&c), "bad.bsdf");
    assert_eq!(byte(&p), 14);
    assert!(r.contains("field count 4294967295"), "{r}");
}

#[test]
fn rgl_nan_and_inf_name_field_and_offset() {
    let b = rgl_bytes();
    let (_, shape0) = rgl_first_field(&b);
    let data_at = u64::from_le_bytes(b[shape0 - 8..shape0].try_into().unwrap()) as usize;
    for bad in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY] {
        let mut c = b.clone();
        c[data_at..data_at + 4].copy_from_slice(&bad.to_le_bytes());
        let (p, r) = parse_err(rgl_parse(&c), "bad.bsdf");
        assert_eq!(byte(&p), data_at as u64);
        assert!(r.contains("`theta_i` value 0"), "{r}");
    }
}

// ---------------------------------------------------------------- CSV

fn csv_parse(text: &[u8]) -> Result<SampleSet> {
    csv::parse(text, Path::new("bad.csv"))
}

const CSV_HEAD: &str = "theta_i,phi_i,theta_v,phi_v,value\n";

fn csv_with_row(row: &str) -> String {
    format!("{CSV_HEAD}0.1,0,0.2,3.1,0.5\n{row}\n0.1,0,0.2,3.1,0.5\n")
}

#[test]
fn csv_missing_column() {
    let (p, r) = parse_err(
        csv_parse(b"theta_i,phi_i,theta_v,value\n0.1,0,0.2,0.5\n"),
        "bad.csv",
    );
    assert_eq!(line_col(&p), (1, Some("phi_v")));
    assert!(r.contains("missing column `phi_v`"), "{r}");
    let (p, r) = parse_err(
        csv_parse(b"theta_i,phi_i,theta_v,phi_v\n0.1,0,0.2,0.5\n"),
        "bad.csv",
    );
    assert_eq!(line_col(&p), (1, Some("value")));
    assert!(r.contains("missing"), "{r}");
    let (p, _) = parse_err(csv_parse(b"theta_i,phi_i,theta_v,phi_v,r,b\n"), "bad.csv");
    assert_eq!(line_col(&p), (1, Some("g")));
}

#[test]
fn csv_unknown_column() {
    let (p, r) = parse_err(
        csv_parse(b"theta_i,phi_i,theta_v,phi_v,value,Theta\n"),
        "bad.csv",
    );
    assert_eq!(line_col(&p), (1, Some("Theta")));
    assert!(r.contains("unknown column"), "{r}");
}

#[test]
fn csv_duplicate_columns() {
    let (p, r) = parse_err(
        csv_parse(b"theta_i,phi_i,theta_v,phi_v,value,value\n"),
        "bad.csv",
    );
    assert_eq!(line_col(&p), (1, Some("value")));
    assert!(r.contains("duplicate"), "{r}");
    let (p, r) = parse_err(
        csv_parse(b"theta_i,theta_i_deg,phi_i,theta_v,phi_v,value\n"),
        "bad.csv",
    );
    assert_eq!(line_col(&p), (1, Some("theta_i_deg")));
    assert!(r.contains("same angle"), "{r}");
}

#[test]
fn csv_text_in_a_number() {
    let (p, r) = parse_err(
        csv_parse(csv_with_row("0.1,0,zero,3.1,0.5").as_bytes()),
        "bad.csv",
    );
    assert_eq!(line_col(&p), (3, Some("theta_v")));
    assert!(r.contains("`zero` is not a number"), "{r}");
}

#[test]
fn csv_nan_and_inf() {
    for cell in ["NaN", "inf", "-inf", "infinity"] {
        let t = csv_with_row(&format!("0.1,0,0.2,3.1,{cell}"));
        let (p, r) = parse_err(csv_parse(t.as_bytes()), "bad.csv");
        assert_eq!(line_col(&p), (3, Some("value")));
        assert!(r.contains("not a finite number"), "{r}");
    }
    let (p, _) = parse_err(
        csv_parse(csv_with_row("0.1,NaN,0.2,3.1,1").as_bytes()),
        "bad.csv",
    );
    assert_eq!(line_col(&p), (3, Some("phi_i")));
}

#[test]
fn csv_negative_value_and_weight() {
    let (p, r) = parse_err(
        csv_parse(csv_with_row("0.1,0,0.2,3.1,-0.5").as_bytes()),
        "bad.csv",
    );
    assert_eq!(line_col(&p), (3, Some("value")));
    assert!(r.contains("negative"), "{r}");
    let t = "theta_i,phi_i,theta_v,phi_v,r,g,b,weight\n0.1,0,0.2,3,1,2,3,-1\n";
    let (p, r) = parse_err(csv_parse(t.as_bytes()), "bad.csv");
    assert_eq!(line_col(&p), (2, Some("weight")));
    assert!(r.contains("negative weight"), "{r}");
    let t = "theta_i,phi_i,theta_v,phi_v,r,g,b\n0.1,0,0.2,3,1,-2,3\n";
    let (p, _) = parse_err(csv_parse(t.as_bytes()), "bad.csv");
    assert_eq!(line_col(&p), (2, Some("g")));
}

#[test]
fn csv_angles_out_of_range() {
    let (p, r) = parse_err(
        csv_parse(csv_with_row("1.6,0,0.2,3.1,0.5").as_bytes()),
        "bad.csv",
    );
    assert_eq!(line_col(&p), (3, Some("theta_i")));
    assert!(r.contains("outside [0, π/2]"), "{r}");
    let (p, _) = parse_err(
        csv_parse(csv_with_row("0.1,0,-0.01,3.1,0.5").as_bytes()),
        "bad.csv",
    );
    assert_eq!(line_col(&p), (3, Some("theta_v")));
    let t = "theta_i_deg,phi_i_deg,theta_v_deg,phi_v_deg,value\n10,0,91,180,1\n";
    let (p, r) = parse_err(csv_parse(t.as_bytes()), "bad.csv");
    assert_eq!(line_col(&p), (2, Some("theta_v_deg")));
    assert!(r.contains("91°"), "{r}");
}

#[test]
fn csv_wrong_field_counts() {
    let (p, r) = parse_err(
        csv_parse(csv_with_row("0.1,0,0.2,3.1").as_bytes()),
        "bad.csv",
    );
    assert_eq!(line_col(&p), (3, Some("value")));
    assert!(r.contains("4 fields, the header has 5"), "{r}");
    let (p, r) = parse_err(
        csv_parse(csv_with_row("0.1,0,0.2,3.1,1,2").as_bytes()),
        "bad.csv",
    );
    assert_eq!(line_col(&p), (3, None));
    assert!(r.contains("6 fields, the header has 5"), "{r}");
}

#[test]
fn csv_empty_file() {
    for t in [&b""[..], b"\n\n", b"   "] {
        let (p, r) = parse_err(csv_parse(t), "bad.csv");
        assert_eq!(line_col(&p).0, 1);
        assert!(r.contains("empty"), "{r}");
    }
}

/// Every header error names the header's own line, also where comments
/// and blank lines come before it (line 3 here).
#[test]
fn csv_header_errors_name_the_header_line() {
    for (header, column, says) in [
        (
            "theta_i,phi_i,theta_v,value",
            "phi_v",
            "missing column `phi_v`",
        ),
        (
            "theta_i,phi_i,theta_v,phi_v",
            "value",
            "missing column `value`",
        ),
        (
            "theta_i,phi_i,theta_v,phi_v,value,r",
            "value",
            "both `value` and r/g/b",
        ),
        ("theta_i,phi_i,theta_v,phi_v,r,b", "g", "missing column `g`"),
        (
            "theta_i,phi_i,theta_v,phi_v,r,g,b,lambda_nm",
            "lambda_nm",
            "`lambda_nm` goes with",
        ),
    ] {
        let text = format!("# measured 2026-12-24\n\n{header}\n0.1,0,0.2,0.5,0.5,0.5,0.5,0.5\n");
        let (p, r) = parse_err(csv_parse(text.as_bytes()), "bad.csv");
        assert_eq!(line_col(&p), (3, Some(column)), "{header}: {r}");
        assert!(r.contains(says), "{header}: {r}");
    }
}

#[test]
fn csv_header_only() {
    let (p, r) = parse_err(csv_parse(CSV_HEAD.as_bytes()), "bad.csv");
    assert_eq!(line_col(&p), (2, None));
    assert!(r.contains("no data rows"), "{r}");
}

#[test]
fn csv_non_utf8() {
    let mut t = csv_with_row("0.1,0,0.2,3.1,0.5").into_bytes();
    t.extend_from_slice(b"0.1,0,0.2,3.\xe9,0.5\n");
    let (p, r) = parse_err(csv_parse(&t), "bad.csv");
    assert_eq!(line_col(&p).0, 5);
    assert!(r.contains("UTF-8"), "{r}");
}

#[test]
fn csv_random_bytes() {
    let b: Vec<u8> = (0..2000u32)
        .map(|i| (i.wrapping_mul(2654435761) >> 13) as u8)
        .collect();
    let (p, _) = parse_err(csv_parse(&b), "bad.csv");
    assert!(matches!(p, Position::Line { .. }));
}

#[test]
fn csv_errors_through_load_samples() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("broken.csv");
    std::fs::write(&f, csv_with_row("0.1,0,0.2,abc,0.5")).unwrap();
    let e = load_samples(&f, &LoadOptions::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("broken.csv, line 3, column phi_v: `abc` is not a number"),
        "{e}"
    );
}

#[test]
fn csv_large_parallel_error_line_is_exact() {
    // Big enough for the parallel chunked parser; the error is deep inside.
    let mut t = String::from(CSV_HEAD);
    for k in 0..200_000 {
        if k == 123_456 {
            t.push_str("0.1,0,0.2,3.1,oops\n");
        } else {
            t.push_str("0.1,0,0.2,3.1,0.5\n");
        }
    }
    let (p, _) = parse_err(csv_parse(t.as_bytes()), "bad.csv");
    assert_eq!(line_col(&p), (123_456 + 2, Some("value")));
}

#[test]
fn csv_large_parallel_spectral_grouping_error_line_is_exact() {
    // Two wavelengths per direction pair; row 150 001 breaks the grouping.
    let mut t = String::from("theta_i,phi_i,theta_v,phi_v,lambda_nm,value\n");
    for k in 0..200_000 {
        let lambda = if k % 2 == 0 { 450 } else { 650 };
        let lambda = if k == 150_001 { 700 } else { lambda };
        t.push_str(&format!("0.{},0,0.2,3.1,{lambda},0.5\n", k / 2 % 9 + 1));
    }
    let (p, r) = parse_err(csv_parse(t.as_bytes()), "bad.csv");
    assert_eq!(line_col(&p), (150_001 + 2, Some("lambda_nm")));
    assert!(r.contains("expects 650 nm"), "{r}");
    // Without the break it reads as 100 000 spectral pairs.
    let ok = t.replace("3.1,700,", "3.1,650,");
    let s = csv_parse(ok.as_bytes()).unwrap();
    assert_eq!(s.len(), 100_000);
    assert_eq!(
        s.channels(),
        &brdfkit::Channels::Spectral(vec![450.0, 650.0])
    );
}

// ---------------------------------------------------------------- ASTM

fn astm_parse(text: &[u8]) -> Result<astm::AstmFile> {
    astm::parse(text, Path::new("bad.astm"))
}

fn astm_text(num_points: usize, rows: &[&str]) -> String {
    let mut t = format!(
        "LAB_NAME test lab\n\nSAMPLE_NAME x\nNUM_POINTS {num_points}\n\
         VARS theta_i,phi_i,theta_s,phi_s,400nm,500nm\n\n"
    );
    for r in rows {
        t.push_str(r);
        t.push('\n');
    }
    t
}

const ROW: &str = "0.5,0,0.5,3.141593,0.1,0.2";

#[test]
fn astm_shorter_than_num_points() {
    let t = astm_text(3, &[ROW, ROW]);
    let (p, r) = parse_err(astm_parse(t.as_bytes()), "bad.astm");
    assert_eq!(line_col(&p).0, 9);
    assert!(
        r.contains("ends after 2 data rows") && r.contains("NUM_POINTS (line 4) says 3"),
        "{r}"
    );
}

#[test]
fn astm_longer_than_num_points() {
    let t = astm_text(1, &[ROW, ROW]);
    let (p, r) = parse_err(astm_parse(t.as_bytes()), "bad.astm");
    assert_eq!(line_col(&p), (8, None));
    assert!(r.contains("more data rows than NUM_POINTS 1"), "{r}");
}

#[test]
fn astm_wrong_field_count() {
    let t = astm_text(2, &[ROW, "0.5,0,0.5,3.141593,0.1"]);
    let (p, r) = parse_err(astm_parse(t.as_bytes()), "bad.astm");
    assert_eq!(line_col(&p), (8, Some("500nm")));
    assert!(r.contains("5 fields, VARS names 6"), "{r}");
    let t = astm_text(2, &[ROW, "0.5,0,0.5,3.141593,0.1,0.2,0.3"]);
    let (p, _) = parse_err(astm_parse(t.as_bytes()), "bad.astm");
    assert_eq!(line_col(&p), (8, None));
}

#[test]
fn astm_text_in_a_number() {
    let t = astm_text(2, &[ROW, "0.5,0,0.5,pi,0.1,0.2"]);
    let (p, r) = parse_err(astm_parse(t.as_bytes()), "bad.astm");
    assert_eq!(line_col(&p), (8, Some("phi_s")));
    assert!(r.contains("`pi` is not a number"), "{r}");
}

#[test]
fn astm_nan_inf_and_negative() {
    for (cell, why) in [("nan", "finite"), ("inf", "finite"), ("-0.2", "negative")] {
        let row = format!("0.5,0,0.5,3.141593,0.1,{cell}");
        let t = astm_text(2, &[ROW, &row]);
        let (p, r) = parse_err(astm_parse(t.as_bytes()), "bad.astm");
        assert_eq!(line_col(&p), (8, Some("500nm")));
        assert!(r.contains(why), "{r}");
    }
}

#[test]
fn astm_angles_out_of_range() {
    let t = astm_text(2, &[ROW, "1.6,0,0.5,3.141593,0.1,0.2"]);
    let (p, r) = parse_err(astm_parse(t.as_bytes()), "bad.astm");
    assert_eq!(line_col(&p), (8, Some("theta_i")));
    assert!(r.contains("outside [0, π/2]"), "{r}");
}

#[test]
fn astm_non_utf8() {
    let mut t = astm_text(1, &[ROW]).into_bytes();
    t[2] = 0xff;
    let (p, r) = parse_err(astm_parse(&t), "bad.astm");
    assert_eq!(line_col(&p).0, 1);
    assert!(r.contains("UTF-8"), "{r}");
}

#[test]
fn astm_missing_and_unknown_vars() {
    let t = "NUM_POINTS 1\n0.5,0,0.5,3.1,0.1\n";
    let (p, r) = parse_err(astm_parse(t.as_bytes()), "bad.astm");
    assert_eq!(line_col(&p).0, 2);
    assert!(r.contains("before the VARS line"), "{r}");
    let t = "NUM_POINTS 1\nVARS theta_i,phi_i,theta_s,400nm\n0.5,0,0.5,0.1\n";
    let (p, r) = parse_err(astm_parse(t.as_bytes()), "bad.astm");
    assert_eq!(line_col(&p), (2, Some("phi_s")));
    assert!(r.contains("lacks"), "{r}");
    let t = "VARS theta_i,phi_i,theta_s,phi_s,sigma\n";
    let (p, r) = parse_err(astm_parse(t.as_bytes()), "bad.astm");
    assert_eq!(line_col(&p), (1, Some("sigma")));
    assert!(r.contains("unknown VARS name"), "{r}");
    let t = "LAB_NAME x\nSAMPLE y\n";
    let (_, r) = parse_err(astm_parse(t.as_bytes()), "bad.astm");
    assert!(r.contains("no VARS line"), "{r}");
}

#[test]
fn astm_bad_num_points() {
    let t = astm_text(1, &[ROW]).replace("NUM_POINTS 1", "NUM_POINTS -4");
    let (p, r) = parse_err(astm_parse(t.as_bytes()), "bad.astm");
    assert_eq!(line_col(&p), (4, Some("NUM_POINTS")));
    assert!(r.contains("not a whole number"), "{r}");
}

#[test]
fn astm_empty_file() {
    let (p, r) = parse_err(astm_parse(b""), "bad.astm");
    assert_eq!(line_col(&p).0, 1);
    assert!(r.contains("empty"), "{r}");
    let (_, r) = parse_err(astm_parse(astm_text(0, &[]).as_bytes()), "bad.astm");
    assert!(r.contains("no data rows"), "{r}");
}

#[test]
fn astm_random_bytes() {
    let b: Vec<u8> = (0..2000u32)
        .map(|i| (i.wrapping_mul(2246822519) >> 11) as u8)
        .collect();
    let (p, _) = parse_err(astm_parse(&b), "bad.astm");
    assert!(matches!(p, Position::Line { .. }));
}

#[test]
fn astm_errors_through_load_samples() {
    let dir = tempfile::tempdir().unwrap();
    let f: PathBuf = dir.path().join("short.astm");
    std::fs::write(&f, astm_text(5, &[ROW])).unwrap();
    let e = load_samples(&f, &LoadOptions::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("short.astm, line 8") && e.contains("NUM_POINTS"),
        "{e}"
    );
}

#[test]
fn unrecognised_format() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("mystery");
    std::fs::write(&f, [0u8, 1, 2, 3, 200, 100]).unwrap();
    let (p, r) = parse_err(load_samples(&f, &LoadOptions::default()), "mystery");
    assert_eq!(byte(&p), 0);
    assert!(r.contains("unrecognised format"), "{r}");
    // A missing file is an I/O error naming it.
    let e = load_samples(&dir.path().join("absent.csv"), &LoadOptions::default()).unwrap_err();
    assert!(matches!(e, Error::Io { .. }) && e.to_string().contains("absent.csv"));
}

#[cfg(feature = "exr")]
#[test]
fn exr_broken_files() {
    use brdfkit::measured::exr::read_merl_exr;
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("broken.exr");
    std::fs::write(&f, [0x76, 0x2f, 0x31, 0x01, 2, 0, 0, 0, 1, 2, 3]).unwrap();
    let e = read_merl_exr(&f).unwrap_err();
    assert!(matches!(e, Error::Parse { .. } | Error::Io { .. }), "{e:?}");
    assert!(e.to_string().contains("broken.exr"), "{e}");
    let e = load_samples(&f, &LoadOptions::default()).unwrap_err();
    assert!(e.to_string().contains("broken.exr"), "{e}");
    // A valid EXR with the wrong size.
    let small = dir.path().join("small.exr");
    exr::prelude::write_rgb_file(&small, 4, 4, |_, _| (0.5f32, 0.5f32, 0.5f32)).unwrap();
    let e = read_merl_exr(&small).unwrap_err().to_string();
    assert!(
        e.contains("small.exr") && e.contains("4×4") && e.contains("180×8100"),
        "{e}"
    );
}

// ---------------------------------------------------------------- properties

fn merl_like() -> impl Strategy<Value = Vec<u8>> {
    prop_oneof![
        proptest::collection::vec(any::<u8>(), 0..64),
        // A header from a few interesting dims, then a little data.
        (
            prop_oneof![
                Just(90i32),
                Just(180),
                Just(-1),
                Just(0),
                Just(i32::MAX),
                any::<i32>()
            ],
            prop_oneof![Just(90i32), Just(0), any::<i32>()],
            prop_oneof![Just(180i32), Just(1), any::<i32>()],
            proptest::collection::vec(any::<u8>(), 0..128),
        )
            .prop_map(|(a, b, c, rest)| {
                let mut v = merl_header([a, b, c]);
                v.extend(rest);
                v
            }),
    ]
}

fn text_like(header: &'static str) -> impl Strategy<Value = Vec<u8>> {
    let cells = prop_oneof![
        Just("0.5".to_string()),
        Just("-1".to_string()),
        Just("nan".to_string()),
        Just("1e400".to_string()),
        Just("".to_string()),
        Just("\u{feff}".to_string()),
        Just("\r".to_string()),
        Just("3.14159".to_string()),
        Just("x".to_string()),
        "[0-9.eE+-]{0,6}",
    ];
    prop_oneof![
        proptest::collection::vec(any::<u8>(), 0..256),
        (
            proptest::collection::vec(proptest::collection::vec(cells, 0..8), 0..6),
            proptest::collection::vec(any::<u8>(), 0..8),
        )
            .prop_map(move |(rows, junk)| {
                let mut t = header.as_bytes().to_vec();
                for r in rows {
                    t.extend_from_slice(r.join(",").as_bytes());
                    t.push(b'\n');
                }
                t.extend(junk);
                t
            }),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn merl_arbitrary_bytes_never_panic(b in merl_like()) {
        let _ = MerlTable::from_bytes(&b, Path::new("p.binary"));
    }

    #[test]
    fn utia_arbitrary_bytes_never_panic(
        b in proptest::collection::vec(any::<u8>(), 0..64),
        at in 0..utia::FILE_LEN,
    ) {
        let _ = UtiaTable::from_bytes(&b, Path::new("p.bin"));
        // The bytes written over a full-length file, anywhere.
        let mut full = vec![0u8; utia::FILE_LEN];
        let n = b.len().min(utia::FILE_LEN - at);
        full[at..at + n].copy_from_slice(&b[..n]);
        if let Ok(t) = UtiaTable::from_bytes(&full, Path::new("p.bin")) {
            prop_assert_eq!(t.to_bytes(), full);
        }
    }

    #[test]
    fn csv_arbitrary_bytes_never_panic(b in text_like("theta_i,phi_i,theta_v,phi_v,lambda_nm,value,weight\n")) {
        let _ = csv::parse(&b, Path::new("p.csv"));
    }

    #[test]
    fn csv_rgb_arbitrary_rows_never_panic(b in text_like("theta_i_deg,phi_i,theta_v,phi_v_deg,r,g,b\n")) {
        let _ = csv::parse(&b, Path::new("p.csv"));
    }

    #[test]
    fn astm_arbitrary_bytes_never_panic(b in text_like("NUM_POINTS 3\nVARS theta_i,phi_i,theta_s,phi_s,400nm,500nm\n")) {
        let _ = astm::parse(&b, Path::new("p.astm"));
    }
}
