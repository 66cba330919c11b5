//! Writes the small generated seeds of the `rgl` and `utia` fuzz targets
//! (fuzz/seeds/rgl, fuzz/seeds/utia; see fuzz/README.md).
//!
//! `cargo run --release --example fuzz_seeds -- fuzz/seeds`
//!
//! - `rgl/lambert-1x2.bsdf`, `rgl/phong-2x4.bsdf`: [`RglTable::from_brdf`]
//!   tables with 1 and 2 θi nodes on 2×2 and 4×4 grids (about 1 KB each);
//! - `utia/*.bin`: fragments the `utia` target tiles to a full table: one
//!   f64 (a Lambertian ρ = 0.5 stored as 0.5/π·140), the 48 φv values of a
//!   Phong row, and a row with a negative value and −0.0 (clamped to 0).

use brdfkit::measured::rgl::RglTable;
use brdfkit::measured::utia::{phi_node, theta_node, N_PHI, SCALE};
use brdfkit::{Brdf, Material};
use std::path::PathBuf;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = std::env::args()
        .nth(1)
        .map(PathBuf::from)
        .ok_or("usage: fuzz_seeds DIR")?;
    let lambert = Material::from_args("lambert", "rho_d=0.5")?;
    let phong = Material::from_args("phong", "rho_d=0.2,rho_s=0.4,f=20")?;
    std::fs::create_dir_all(dir.join("rgl"))?;
    std::fs::create_dir_all(dir.join("utia"))?;
    RglTable::from_brdf(lambert.as_brdf(), 1, 2)?.write(&dir.join("rgl/lambert-1x2.bsdf"), true)?;
    RglTable::from_brdf(phong.as_brdf(), 2, 4)?.write(&dir.join("rgl/phong-2x4.bsdf"), true)?;
    let f64s = |v: &[f64]| -> Vec<u8> { v.iter().flat_map(|x| x.to_le_bytes()).collect() };
    std::fs::write(
        dir.join("utia/lambert.bin"),
        f64s(&[0.5 / std::f64::consts::PI / SCALE]),
    )?;
    let row: Vec<f64> = (0..N_PHI)
        .map(|l| {
            let (ti, tv) = (theta_node(2), theta_node(2));
            phong.eval(550.0, 0.0, ti, phi_node(l), tv) / SCALE
        })
        .collect();
    std::fs::write(dir.join("utia/phong-row.bin"), f64s(&row))?;
    std::fs::write(
        dir.join("utia/negative.bin"),
        f64s(&[1.5, -0.25, -0.0, 3.0]),
    )?;
    for f in [
        "rgl/lambert-1x2.bsdf",
        "rgl/phong-2x4.bsdf",
        "utia/lambert.bin",
    ] {
        println!("{}", dir.join(f).display());
    }
    Ok(())
}
