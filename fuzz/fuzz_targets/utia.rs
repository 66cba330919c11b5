//! Fuzzes the UTIA `.bin` reader and lookup: any bytes give a table or a
//! typed error, and a table's lookup is finite and ≥ 0 at any angles.
//!
//! A UTIA file has a fixed length (1 990 656 bytes) and reading one costs
//! 248 832 conversions, so each input is used three ways:
//! - read as it is (the length checks);
//! - its first four 8-byte words (zero-padded) are raw f64 angles — NaN, ±Inf,
//!   huge and negative values included — and four of its bytes angles mapped
//!   into [−1, 3) rad, looked up in a table built once whose stored values
//!   cycle through 1, 0, −0, −1, f64::MAX, −f64::MAX, 5e-324 and 1e300;
//! - when it starts with `U`, has at least one more 8-byte word and its FNV-1a
//!   hash is 0 mod 16 (one such input in 16, so that the ~3 ms full read
//!   does not set the pace), those words tiled to the full length are read
//!   as a file (the value checks) and looked up at the same angles.
#![no_main]

use brdfkit::measured::utia::{UtiaTable, FILE_LEN, VALUES};
use brdfkit::Brdf;
use libfuzzer_sys::fuzz_target;
use std::path::Path;
use std::sync::OnceLock;

fn hostile() -> &'static UtiaTable {
    static T: OnceLock<UtiaTable> = OnceLock::new();
    T.get_or_init(|| {
        let cycle = [1.0, 0.0, -0.0, -1.0, f64::MAX, -f64::MAX, 5e-324, 1e300];
        let stored = (0..VALUES).map(|n| cycle[n % cycle.len()]).collect();
        UtiaTable::from_stored(stored).expect("finite values")
    })
}

/// The 64-bit FNV-1a hash of `data`.
fn fnv1a(data: &[u8]) -> u64 {
    data.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

fn check(t: &UtiaTable, angles: [f64; 4]) {
    let [ti, pi, tv, pv] = angles;
    for lambda in [465.0, 550.0, 610.0] {
        let v = t.eval(lambda, pi, ti, pv, tv);
        assert!(v.is_finite() && v >= 0.0, "lookup gave {v} at {angles:?}");
    }
}

fuzz_target!(|data: &[u8]| {
    let p = Path::new("fuzz.bin");
    let _ = UtiaTable::from_bytes(data, p);
    let raw = |k: usize| {
        let mut w = [0u8; 8];
        for (i, b) in w.iter_mut().enumerate() {
            *b = data.get(8 * k + i).copied().unwrap_or(0);
        }
        f64::from_le_bytes(w)
    };
    let mapped = |k: usize| f64::from(data.get(k).copied().unwrap_or(0)) / 64.0 - 1.0;
    let angles = [
        [raw(0), raw(1), raw(2), raw(3)],
        [mapped(0), mapped(1), mapped(2), mapped(3)],
    ];
    for a in angles {
        check(hostile(), a);
    }
    if data.first() != Some(&b'U') || fnv1a(data) % 16 != 0 {
        return;
    }
    let words = &data[1..1 + (data.len() - 1) / 8 * 8];
    if words.is_empty() {
        return;
    }
    let mut full = Vec::with_capacity(FILE_LEN + words.len());
    while full.len() < FILE_LEN {
        full.extend_from_slice(words);
    }
    full.truncate(FILE_LEN);
    if let Ok(t) = UtiaTable::from_bytes(&full, p) {
        for a in angles {
            check(&t, a);
        }
    }
});
