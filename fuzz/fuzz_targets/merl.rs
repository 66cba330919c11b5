//! Fuzzes the MERL `.binary` reader: any bytes give a table or a typed error.
#![no_main]

use brdfkit::measured::merl::{MerlBrdf, MerlTable};
use brdfkit::Brdf;
use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    if let Ok(t) = MerlTable::from_bytes(data, Path::new("fuzz.binary")) {
        assert_eq!(t.to_bytes(), data, "read → write must be bit-exact");
        let b = MerlBrdf::new(t, Default::default());
        let _ = b.eval(550.0, 0.0, 0.5, 3.0, 0.5);
    }
});
