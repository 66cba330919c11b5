//! Fuzzes the RGL `.bsdf` (Mitsuba 3 tensor file) reader: any bytes give a
//! table or a typed error; a table read back writes and re-reads identically.
#![no_main]

use brdfkit::measured::rgl::RglTable;
use brdfkit::Brdf;
use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let p = Path::new("fuzz.bsdf");
    if let Ok(t) = RglTable::from_bytes(data, p) {
        let bytes = t.to_tensor().to_bytes();
        let back = RglTable::from_bytes(&bytes, p).expect("written table reads back");
        assert_eq!(back.to_tensor().to_bytes(), bytes);
        let _ = t.eval(550.0, 0.0, 0.5, 3.0, 0.5);
        let _ = t.to_samples();
    }
});
