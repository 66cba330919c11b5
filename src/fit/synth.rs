//! Synthetic measurements: samples of any BRDF at reproducible directions,
//! with optional noise.
//!
//! The random numbers come from ChaCha8 seeded with [`SynthConfig::seed`], so a
//! table is the same on every run and platform.
//!
//! Schemes:
//! - `uniform`: ωi and ωv independently uniform in solid angle over the
//!   upper hemisphere (cos θ uniform in (0, 1], φ uniform in [0, 2π));
//! - `gonio`: like a gonioreflectometer — θi in nine steps 0°, 10°, …, 80° at
//!   φi = 0, and for each a regular grid of θv ∈ [0°, 89°] × φv ∈ [0, 2π)
//!   whose φv steps include the incidence plane (φv = 0 and π);
//! - `merl`: the cells of a regular sub-grid of the MERL half/difference
//!   parametrisation (θh on the square-root scale, θd, φd; φh = 0), each at
//!   its **lower edge** by default, as DESIGN §6 places MERL cells
//!   ([`MerlCell::LowerEdge`]: θh = (i/nh)²·π/2, θd = j/nd·π/2,
//!   φd = k/nφ·π), or at its centre with [`SynthConfig::merl_cell`] =
//!   [`MerlCell::Centre`] (θh = ((i + ½)/nh)²·π/2, …); pairs on or below the
//!   horizon (cos θ ≤ [`crate::measured::merl::HORIZON_Z`]) dropped.
//!
//! Noise, applied in this order: multiplicative Gaussian v·(1 + σm·N(0,1)),
//! additive Gaussian + σa·N(0,1), then a fraction of outliers multiplied by a
//! factor uniform in [2, 10); negative results are clamped to 0.

use crate::geometry::{dir_to_spherical, HalfDiff};
use crate::measured::merl::{MerlCell, HORIZON_Z};
use crate::spectrum::Channels;
use crate::{Brdf, Error, Material, Result, SampleSet};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};
use std::f64::consts::{FRAC_PI_2, PI, TAU};

/// Where the direction pairs are placed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Scheme {
    /// Uniform in solid angle.
    #[default]
    Uniform,
    /// Gonioreflectometer grid.
    Gonio,
    /// MERL half/difference grid.
    Merl,
}

impl Scheme {
    /// The scheme called `s`.
    pub fn parse(s: &str) -> Result<Self> {
        match s {
            "uniform" => Ok(Scheme::Uniform),
            "gonio" => Ok(Scheme::Gonio),
            "merl" => Ok(Scheme::Merl),
            _ => Err(Error::param(
                "scheme",
                format!("`{s}` is not one of uniform|gonio|merl"),
            )),
        }
    }
}

/// Noise added to synthetic values.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Noise {
    /// σ of the multiplicative Gaussian (0.01 = 1 %).
    pub multiplicative: f64,
    /// σ of the additive Gaussian, in 1/sr.
    pub additive: f64,
    /// Fraction of samples made outliers.
    pub outliers: f64,
}

/// How to synthesise a table.
#[derive(Debug, Clone, PartialEq)]
pub struct SynthConfig {
    /// Approximate number of direction pairs (exact for `uniform`).
    pub samples: usize,
    /// Placement of the pairs.
    pub scheme: Scheme,
    /// Noise.
    pub noise: Noise,
    /// RNG seed.
    pub seed: u64,
    /// Channel layout; `None` takes RGB for a material with an RGB
    /// coefficient and mono otherwise.
    pub channels: Option<Channels>,
    /// Where the `merl` scheme places a cell's pair: its lower edge (the
    /// default, DESIGN §6) or its centre.
    pub merl_cell: MerlCell,
}

impl Default for SynthConfig {
    fn default() -> Self {
        SynthConfig {
            samples: 10_000,
            scheme: Scheme::Uniform,
            noise: Noise::default(),
            seed: 1,
            channels: None,
            merl_cell: MerlCell::LowerEdge,
        }
    }
}

/// Direction pairs (θi, φi, θv, φv) of a scheme (the `merl` cells at their
/// lower edges).
#[must_use]
pub fn directions(scheme: Scheme, n: usize, rng: &mut ChaCha8Rng) -> [Vec<f64>; 4] {
    directions_with(scheme, n, rng, MerlCell::LowerEdge)
}

/// Direction pairs (θi, φi, θv, φv) of a scheme, the `merl` cells at `cell`.
#[must_use]
pub fn directions_with(
    scheme: Scheme,
    n: usize,
    rng: &mut ChaCha8Rng,
    cell: MerlCell,
) -> [Vec<f64>; 4] {
    match scheme {
        Scheme::Uniform => uniform_directions(n, rng),
        Scheme::Gonio => gonio_directions(n),
        Scheme::Merl => merl_directions(n, cell),
    }
}

/// The `uniform` scheme: ωi and ωv independently uniform in solid angle.
fn uniform_directions(n: usize, rng: &mut ChaCha8Rng) -> [Vec<f64>; 4] {
    let (mut ti, mut pi, mut tv, mut pv) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for _ in 0..n {
        // 1 − u ∈ (0, 1]: θ < π/2 strictly
        let ci: f64 = 1.0 - rng.random::<f64>();
        let cv: f64 = 1.0 - rng.random::<f64>();
        ti.push(ci.acos());
        pi.push(TAU * rng.random::<f64>());
        tv.push(cv.acos());
        pv.push(TAU * rng.random::<f64>());
    }
    [ti, pi, tv, pv]
}

/// The `gonio` scheme: θi in 10° steps at φi = 0, a θv × φv grid for each.
fn gonio_directions(n: usize) -> [Vec<f64>; 4] {
    let (mut ti, mut pi, mut tv, mut pv) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let per = (n / 9).max(2);
    let a = ((per as f64 / 2.0).sqrt().ceil() as usize).max(1);
    let nphi = 2 * a;
    for s in 0..9 {
        let t_i = (10.0 * s as f64).to_radians();
        for j in 0..a {
            let t_v = (89.0 * j as f64 / (a.max(2) - 1) as f64).to_radians();
            for p in 0..nphi {
                ti.push(t_i);
                pi.push(0.0);
                tv.push(t_v);
                pv.push(TAU * p as f64 / nphi as f64);
            }
        }
    }
    [ti, pi, tv, pv]
}

/// The `merl` scheme: an nh × nh × 2nh sub-grid (nh = ⌈∛(n/2)⌉) of the
/// half/difference cells, each pair at `cell`'s position in its cell.
fn merl_directions(n: usize, cell: MerlCell) -> [Vec<f64>; 4] {
    let (mut ti, mut pi, mut tv, mut pv) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let nh = ((n as f64 / 2.0).cbrt().ceil() as usize).max(1);
    let (nd, np) = (nh, 2 * nh);
    let o = cell.offset();
    for i in 0..nh {
        let th = ((i as f64 + o) / nh as f64).powi(2) * FRAC_PI_2;
        for j in 0..nd {
            let td = (j as f64 + o) / nd as f64 * FRAC_PI_2;
            for k in 0..np {
                let pd = (k as f64 + o) / np as f64 * PI;
                let hd = HalfDiff {
                    theta_h: th,
                    phi_h: 0.0,
                    theta_d: td,
                    phi_d: pd,
                };
                let (wi, wv) = hd.to_dirs();
                if wi.z <= HORIZON_Z || wv.z <= HORIZON_Z {
                    continue;
                }
                let (a, b) = dir_to_spherical(wi);
                let (c, d) = dir_to_spherical(wv);
                ti.push(a);
                pi.push(b);
                tv.push(c);
                pv.push(d);
            }
        }
    }
    [ti, pi, tv, pv]
}

/// A synthetic table of `material` (see the module docs).
pub fn synthesize(material: &Material, config: &SynthConfig) -> Result<SampleSet> {
    synthesize_brdf(material, material.is_rgb(), config)
}

/// A synthetic table of any BRDF; `rgb` picks RGB channels when
/// `config.channels` is `None`.
pub fn synthesize_brdf(brdf: &dyn Brdf, rgb: bool, config: &SynthConfig) -> Result<SampleSet> {
    let n = config.noise;
    for (name, v) in [
        ("noise", n.multiplicative),
        ("additive noise", n.additive),
        ("outliers", n.outliers),
    ] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(Error::param(
                name,
                format!("{v} is not a finite number ≥ 0"),
            ));
        }
    }
    if n.outliers > 1.0 {
        return Err(Error::param("outliers", "a fraction must be ≤ 1"));
    }
    if config.samples == 0 {
        return Err(Error::param("samples", "must be at least 1"));
    }
    let mut rng = ChaCha8Rng::seed_from_u64(config.seed);
    let [ti, pi, tv, pv] =
        directions_with(config.scheme, config.samples, &mut rng, config.merl_cell);
    let channels =
        config
            .channels
            .clone()
            .unwrap_or(if rgb { Channels::Rgb } else { Channels::Mono });
    let clean = SampleSet::from_brdf(brdf, ti, pi, tv, pv, channels, None)?;
    if n == Noise::default() {
        return Ok(clean);
    }
    let values = clean
        .all_values()
        .iter()
        .map(|col| {
            col.iter()
                .map(|&v| {
                    let mut x = v;
                    if n.multiplicative > 0.0 {
                        x *= 1.0 + n.multiplicative * rng.sample::<f64, _>(StandardNormal);
                    }
                    if n.additive > 0.0 {
                        x += n.additive * rng.sample::<f64, _>(StandardNormal);
                    }
                    if n.outliers > 0.0 && rng.random::<f64>() < n.outliers {
                        x *= rng.random_range(2.0..10.0);
                    }
                    x.max(0.0)
                })
                .collect()
        })
        .collect();
    clean.with_values(values)
}
