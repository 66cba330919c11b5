//! Writes an RGL `.bsdf` file with brdfkit's writer, for the Mitsuba
//! cross-check (`scripts/test_python.sh`): a tabulated RGB Cook–Torrance
//! material whose VNDF is then reshaped by a smooth positive factor, so that
//! evaluating it exercises Mitsuba's inverse VNDF warp, the θi interpolation
//! and the `ndf / (4 σ)` Jacobian.
//!
//! `cargo run --release --example rgl_write -- OUT.bsdf`

use brdfkit::measured::rgl::RglTable;
use brdfkit::Material;
use std::path::PathBuf;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args()
        .nth(1)
        .map(PathBuf::from)
        .ok_or("usage: rgl_write OUT.bsdf")?;
    let m = Material::from_args(
        "cook-torrance",
        "rho_d=0.1:0.2:0.3,rho_s=0.5,m=0.25,f0=0.04",
    )?;
    let mut t = RglTable::from_brdf(m.as_brdf(), 9, 32)?;
    t.scale_vndf(|j, y, x| {
        let (x, y) = (x as f64 / 31.0, y as f64 / 31.0);
        1.0 + 0.6 * (3.0 * x + 0.4 * j as f64).sin().powi(2) + 0.3 * (6.0 * y).cos().abs()
    })?;
    t.write(&out, true)?;
    println!("{}", out.display());
    Ok(())
}
