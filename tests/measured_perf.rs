//! Timing breakdown of the measured-data readers (ignored by default; run
//! with `cargo test --release --test measured_perf -- --ignored --nocapture`).

use brdfkit::measured::csv;
use brdfkit::{Channels, Material, SampleSet};
use std::time::Instant;

#[test]
#[ignore = "timing only"]
fn csv_million_breakdown() {
    let m =
        Material::from_args("cook-torrance", "rho_d=0.1:0.2:0.3,rho_s=0.5,m=0.2,f0=0.04").unwrap();
    let n = 1_000_000;
    let mut state = 0x2545_F491_4F6C_DD1Du64;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let (mut ti, mut pi, mut tv, mut pv) = (vec![], vec![], vec![], vec![]);
    for _ in 0..n {
        ti.push(next() * std::f64::consts::FRAC_PI_2);
        pi.push(0.0);
        tv.push(next() * std::f64::consts::FRAC_PI_2);
        pv.push(next() * std::f64::consts::TAU);
    }
    let s = SampleSet::from_brdf(
        &m,
        ti.clone(),
        pi.clone(),
        tv.clone(),
        pv.clone(),
        Channels::Mono,
        None,
    )
    .unwrap();
    let mut bytes = Vec::new();
    csv::write_to(&mut bytes, &s).unwrap();
    println!("file {} MB", bytes.len() / 1_000_000);
    for _ in 0..3 {
        let t = Instant::now();
        let _ = std::str::from_utf8(&bytes).unwrap();
        let utf8 = t.elapsed();
        let t = Instant::now();
        let mut c = 0usize;
        for l in std::str::from_utf8(&bytes).unwrap().split('\n') {
            for f in l.split(',') {
                c += f.len();
            }
        }
        let split = t.elapsed();
        let t = Instant::now();
        let v = s.values(0).to_vec();
        let _ = SampleSet::new(
            ti.clone(),
            pi.clone(),
            tv.clone(),
            pv.clone(),
            Channels::Mono,
            vec![v],
            None,
        )
        .unwrap();
        let ss = t.elapsed();
        let t = Instant::now();
        let back = csv::parse(&bytes, std::path::Path::new("m.csv")).unwrap();
        let parse = t.elapsed();
        assert_eq!(back.len(), n);
        println!("utf8 {utf8:?} split {split:?} ({c}) SampleSet::new {ss:?} parse total {parse:?}");
    }
}

#[test]
#[ignore = "timing only"]
fn merl_read_and_to_samples_breakdown() {
    use brdfkit::measured::merl::MerlTable;
    let m =
        Material::from_args("cook-torrance", "rho_d=0.1:0.2:0.3,rho_s=0.5,m=0.2,f0=0.04").unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("ct.binary");
    let t = Instant::now();
    let table = MerlTable::tabulate(&m).unwrap();
    println!("tabulate {:?}", t.elapsed());
    table.write(&path, true).unwrap();
    for _ in 0..3 {
        let t = Instant::now();
        let back = MerlTable::read(&path).unwrap();
        let read = t.elapsed();
        let t = Instant::now();
        let s = back.to_samples(None).unwrap();
        let conv = t.elapsed();
        println!("read {read:?} to_samples {conv:?} ({} samples)", s.len());
    }
}
