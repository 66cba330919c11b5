//! Fuzzes the ASTM E1392 reader: any bytes give a table or a typed error, and
//! a table written back reads as the same samples.
#![no_main]

use brdfkit::measured::astm;
use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    if let Ok(f) = astm::parse(data, Path::new("fuzz.astm")) {
        let mut out = Vec::new();
        astm::write_to(&mut out, &f.samples, &[]).expect("a parsed table can be written");
        let back = astm::parse(&out, Path::new("fuzz-out.astm")).expect("written ASTM reads back");
        assert_eq!(back.samples, f.samples);
    }
});
