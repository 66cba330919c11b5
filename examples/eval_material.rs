//! Evaluates a brdfkit material at direction pairs, for the export
//! cross-checks (`tests/export/`).
//!
//! Usage: `eval_material MAT.json PAIRS.csv`. MAT.json is a material JSON,
//! or any object with an `equivalent` (an export report) or `material` (a fit
//! report) field holding one. PAIRS.csv has a header `theta_i,phi_i,theta_v,phi_v`
//! (radians). Prints `r,g,b`: R in 1/sr at 610, 550 and 465 nm (the RGB
//! bands), one line per pair.

use brdfkit::spectrum::RGB_WAVELENGTHS_NM;
use brdfkit::{Brdf, Material};
use std::io::Write;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    if args.len() != 3 {
        return Err("usage: eval_material MAT.json PAIRS.csv".into());
    }
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&args[1])?)?;
    let m = v
        .get("equivalent")
        .or_else(|| v.get("material"))
        .cloned()
        .unwrap_or(v);
    let material: Material = serde_json::from_value(m)?;
    let text = std::fs::read_to_string(&args[2])?;
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    writeln!(out, "r,g,b")?;
    for line in text.lines().skip(1).filter(|l| !l.trim().is_empty()) {
        let a: Vec<f64> = line
            .split(',')
            .map(|c| c.trim().parse::<f64>())
            .collect::<Result<_, _>>()?;
        if a.len() != 4 {
            return Err(format!("expected 4 columns: {line}").into());
        }
        let r = RGB_WAVELENGTHS_NM.map(|l| material.eval(l, a[1], a[0], a[3], a[2]));
        writeln!(out, "{:e},{:e},{:e}", r[0], r[1], r[2])?;
    }
    Ok(())
}
