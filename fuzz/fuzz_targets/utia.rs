//! Fuzzes the UTIA `.bin` reader: any bytes give a table or a typed error.
//! A UTIA file has a fixed length (1 990 656 bytes), so the input is read
//! twice: as it is (length checks), and tiled to the full length (value
//! checks, the lookup, the write-back).
#![no_main]

use brdfkit::measured::utia::{UtiaTable, FILE_LEN};
use brdfkit::Brdf;
use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let p = Path::new("fuzz.bin");
    let _ = UtiaTable::from_bytes(data, p);
    if data.is_empty() {
        return;
    }
    let full: Vec<u8> = data.iter().copied().cycle().take(FILE_LEN).collect();
    if let Ok(t) = UtiaTable::from_bytes(&full, p) {
        assert!(t.to_bytes() == full, "read → write must be bit-exact");
        // Angles from the input's first bytes, over and beyond the domain.
        let a = |k: usize| f64::from(data[k % data.len()]) / 255.0 * 4.0 - 1.0;
        for lambda in [465.0, 550.0, 610.0] {
            let v = t.eval(lambda, a(0) * 7.0, a(1) * 2.0, a(2) * 7.0, a(3) * 2.0);
            assert!(v.is_finite() && v >= 0.0, "lookup gave {v}");
        }
    }
});
