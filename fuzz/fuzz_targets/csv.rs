//! Fuzzes the CSV reader: any bytes give a table or a typed error, and a table
//! written back reads as the same samples.
#![no_main]

use brdfkit::measured::csv;
use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    if let Ok(s) = csv::parse(data, Path::new("fuzz.csv")) {
        let mut out = Vec::new();
        csv::write_to(&mut out, &s).expect("a parsed table can be written");
        let back = csv::parse(&out, Path::new("fuzz-out.csv")).expect("written CSV reads back");
        assert_eq!(back, s);
    }
});
