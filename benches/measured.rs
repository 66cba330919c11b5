//! Benchmarks of the measured-data readers: a full MERL file (read, and
//! MERL → SampleSet) and a 1M-row CSV.
//!
//! `cargo bench --bench measured`

use brdfkit::measured::csv;
use brdfkit::measured::merl::MerlTable;
use brdfkit::{Channels, Material, SampleSet};
use criterion::{criterion_group, criterion_main, Criterion};
use std::time::Duration;

fn material() -> Material {
    Material::from_args("cook-torrance", "rho_d=0.1:0.2:0.3,rho_s=0.5,m=0.2,f0=0.04").unwrap()
}

/// A 1M-row mono CSV of the material at pseudo-random directions.
fn csv_million(dir: &std::path::Path) -> std::path::PathBuf {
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
    let s = SampleSet::from_brdf(&material(), ti, pi, tv, pv, Channels::Mono, None).unwrap();
    let path = dir.join("million.csv");
    csv::write(&path, &s, true).unwrap();
    path
}

fn benches(c: &mut Criterion) {
    let dir = tempfile::tempdir().unwrap();
    let merl_path = dir.path().join("ct.binary");
    let table = MerlTable::tabulate(&material()).unwrap();
    table.write(&merl_path, true).unwrap();
    let csv_path = csv_million(dir.path());

    let mut g = c.benchmark_group("measured");
    g.sample_size(10).measurement_time(Duration::from_secs(8));
    g.bench_function("merl_read_full_file", |b| {
        b.iter(|| MerlTable::read(&merl_path).unwrap())
    });
    g.bench_function("merl_to_samples", |b| {
        b.iter(|| table.to_samples(None).unwrap())
    });
    g.bench_function("merl_read_and_to_samples", |b| {
        b.iter(|| {
            MerlTable::read(&merl_path)
                .unwrap()
                .to_samples(None)
                .unwrap()
        })
    });
    g.bench_function("csv_1m_rows_read", |b| {
        b.iter(|| csv::read(&csv_path).unwrap())
    });
    g.bench_function("merl_tabulate_cook_torrance", |b| {
        b.iter(|| MerlTable::tabulate(&material()).unwrap())
    });
    g.finish();
}

criterion_group!(measured, benches);
criterion_main!(measured);
