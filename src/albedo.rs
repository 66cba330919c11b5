//! Directional albedo a(θi) = ∫_{H+} R(ωi, ωv) cos θv dωv of any [`Brdf`], by
//! deterministic quadrature with an error estimate — the energy check of a
//! fitted material (a(θi) > 1 creates energy).
//!
//! # The quadrature
//! The integrand is concentrated around a peak that may be extremely sharp
//! (Phong f = 10⁶ has a lobe of angular width 10⁻³; f = 10⁸ of 10⁻⁴), so the
//! rule is built around the peak of the integrand rather than on a fixed
//! (θv, φv) grid:
//!
//! 1. **Peak.** g(ωv) = Σλ R(λ, ωi, ωv)·cos θv is evaluated at the mirror
//!    direction, the normal, the incident direction (retro-reflection) and a
//!    16 × 32 grid over the hemisphere; from the best three a pattern search
//!    on the sphere (steps 0.1 rad halved down to 10⁻⁹ rad) finds the peak c.
//! 2. **Scale.** Along four directions from c, the smallest angle σ₀ at which
//!    g changes by 25 % of g(c) (geometric probes from 10⁻⁷ rad); the lobe
//!    scale is σ = clamp(σ₀/2, 10⁻⁷, 0.05).
//! 3. **Rings around c.** ωv = cos α·c + sin α (cos β·t₁ + sin β·t₂),
//!    dω = sin α dα dβ, with t₁ in the plane of c and n and t₂ horizontal. A
//!    ring's part above the horizon is cos α·c_z − sin α·sin θc·cos β > 0: the
//!    whole ring (periodic trapezoid rule in β, spectrally accurate) or an arc
//!    with exact end points (Gauss–Legendre in β through a polynomial map that
//!    is flat at both ends). In α the range [0, π/2 + θc] is split at the
//!    kinks π/2 − θc (the ring touches the horizon), π/2 (where a lobe
//!    max(0, cos α)ⁿ ends) and π/2 + θc; on each piece α = σ·sinh(u) puts the
//!    nodes densely within σ of the peak and geometrically spaced beyond
//!    (so a lobe of any width ≥ σ is resolved), then composite 16-point
//!    Gauss–Legendre panels in u, the ones at a kink through the same map.
//!
//! # The error bound
//! Every albedo is computed at two resolutions — coarse (u-panels of width ½,
//! 64 trapezoid / 48 Gauss nodes in β) and fine (width ¼, 128 / 96 nodes) —
//! from the same peak and scale. The fine value is reported; its stated error
//! bound is |fine − coarse| + 10⁻⁹·|fine| (rounding: in the sum of ≤ 10⁵
//! terms, and in the integrand itself — a lobe of width 10⁻³ evaluated from ĥ
//! loses six digits in 1 − cos²θh). Both rules converge quickly on the smooth
//! integrand, so the fine error is far smaller than the difference; the bound
//! is an *estimate* (a lobe narrower than σ away from the found peak — a
//! second near-delta lobe elsewhere — is not seen by either). The tests hold
//! it against closed forms: Lambert (ρd exactly), the energy-normalised mirror
//! Phong at normal incidence (ρd + ρs exactly, f from 1 to 10⁸), the sharp
//! Phong at oblique incidence (ρd + ρs cos θi), Ward–Dür at α = 10⁻³ against a
//! 1-D reference, GGX's weak white furnace (exactly 1), and the library's
//! Cook–Torrance against an independent half-vector quadrature.
//!
//! The incident direction is ωi = (sin θi, 0, cos θi) (φi = 0; every model of
//! brdfkit is isotropic). θi ≥ π/2 gives 0 with bound 0.

use crate::brdf::{Brdf, DirectionPairs};
use crate::spectrum::Channels;
use crate::{Material, Spectrum};
use glam::DVec3;
use serde::{Deserialize, Serialize};
use std::f64::consts::{FRAC_PI_2, PI, TAU};

/// The incidence angles (degrees) a fit report states the albedo at.
pub const REPORT_ANGLES_DEG: [f64; 4] = [0.0, 30.0, 60.0, 80.0];

/// A directional albedo with its error bound (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Albedo {
    /// a(θi), dimensionless.
    pub value: f64,
    /// The stated error bound of `value`: |fine − coarse| + 10⁻⁹·|fine|.
    pub error: f64,
}

/// a(θi) of `brdf` at wavelength `lambda_nm`; θi in radians.
///
/// ```
/// use brdfkit::albedo::directional_albedo;
/// let m = brdfkit::Material::from_args("phong", "rho_d=0.2,rho_s=0.7,f=1e6").unwrap();
/// let a = directional_albedo(&m, 550.0, 0.0);
/// assert!((a.value - 0.9).abs() <= a.error.max(1e-9));
/// assert!(a.error < 1e-8);
/// ```
#[must_use]
pub fn directional_albedo(brdf: &dyn Brdf, lambda_nm: f64, theta_i: f64) -> Albedo {
    directional_albedos(brdf, &[lambda_nm], theta_i)[0]
}

/// a(θi) at each wavelength of `lambdas` (one peak search and one node set
/// shared by all of them); θi in radians.
#[must_use]
pub fn directional_albedos(brdf: &dyn Brdf, lambdas: &[f64], theta_i: f64) -> Vec<Albedo> {
    let zero = Albedo {
        value: 0.0,
        error: 0.0,
    };
    if !(theta_i.is_finite() && (0.0..FRAC_PI_2).contains(&theta_i)) || lambdas.is_empty() {
        return vec![zero; lambdas.len()];
    }
    let wi = DVec3::new(theta_i.sin(), 0.0, theta_i.cos());
    let g = |wv: DVec3| -> f64 {
        if wv.z <= 0.0 {
            return 0.0;
        }
        lambdas
            .iter()
            .map(|&l| brdf.eval_dir(l, wi, wv))
            .sum::<f64>()
            * wv.z
    };
    let c = find_peak(&g, wi);
    let sigma = lobe_scale(&g, c);
    let coarse = nodes(wi, c, sigma, COARSE);
    let fine = nodes(wi, c, sigma, FINE);
    let mut r = Vec::new();
    let mut integrate = |n: &Nodes, l: f64| -> f64 {
        r.clear();
        r.resize(n.weights.len(), 0.0);
        brdf.eval_batch(l, n.pairs.as_ref(), &mut r);
        r.iter().zip(&n.weights).map(|(r, w)| r * w).sum()
    };
    lambdas
        .iter()
        .map(|&l| {
            let (a, b) = (integrate(&coarse, l), integrate(&fine, l));
            Albedo {
                value: b,
                error: (b - a).abs() + ROUNDING * b.abs(),
            }
        })
        .collect()
}

/// Relative allowance for rounding, in the sum and in the integrand itself
/// (a lobe of width 10⁻³ evaluated from ĥ loses six digits in 1 − cos²θh).
const ROUNDING: f64 = 1e-9;

#[derive(Debug, Clone, Copy)]
struct Resolution {
    /// Width of a Gauss–Legendre panel in u = asinh(α/σ).
    u_panel: f64,
    /// Trapezoid nodes on a full ring.
    ring: usize,
    /// 16-point Gauss–Legendre panels on an arc.
    arc_panels: usize,
}

const COARSE: Resolution = Resolution {
    u_panel: 0.5,
    ring: 64,
    arc_panels: 3,
};
const FINE: Resolution = Resolution {
    u_panel: 0.25,
    ring: 128,
    arc_panels: 6,
};

/// Quadrature nodes over the upper hemisphere: the pairs (ωi, ωv) of the
/// directions with the incident one, ready for [`Brdf::eval_batch`], and
/// the weights (which include the measure and cos θv).
struct Nodes {
    pairs: DirectionPairs,
    weights: Vec<f64>,
}

/// The 16-point Gauss–Legendre rule on [−1, 1] (Newton on P₁₆).
fn gauss16() -> [(f64, f64); 16] {
    const N: usize = 16;
    let mut out = [(0.0, 0.0); N];
    for (i, o) in out.iter_mut().enumerate() {
        let mut x = (PI * (i as f64 + 0.75) / (N as f64 + 0.5)).cos();
        let mut dp = 1.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, x);
            for k in 2..=N {
                let p2 = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
                p0 = p1;
                p1 = p2;
            }
            dp = N as f64 * (x * p1 - p0) / (x * x - 1.0);
            let dx = p1 / dp;
            x -= dx;
            if dx.abs() < 1e-16 {
                break;
            }
        }
        *o = (x, 2.0 / ((1.0 - x * x) * dp * dp));
    }
    out
}

/// Nodes and weights of ∫_a^b by `panels` equal composite 16-point
/// Gauss–Legendre panels; the first (last) panel, where `flat_lo`
/// (`flat_hi`), through x = x0 + h·ψ(t) with the quintic ψ(t) = t³(10 −
/// 15t + 6t²), ψ' = 30t²(1 − t)², flat at both of its ends, so that a kink
/// (x − x0)^{3/2} or a square root at that end of the range becomes smooth
/// (O(t^6.5), O(t^3.5)) — a polynomial map, so the rule stays exact on
/// polynomials of degree ≤ 31/5 in x.
fn composite(
    rule: &[(f64, f64); 16],
    (a, b): (f64, f64),
    panels: usize,
    (flat_lo, flat_hi): (bool, bool),
    out: &mut Vec<(f64, f64)>,
) {
    if b <= a {
        return;
    }
    let h = (b - a) / panels as f64;
    for p in 0..panels {
        let x0 = a + p as f64 * h;
        let graded = (p == 0 && flat_lo) || (p + 1 == panels && flat_hi);
        for &(x, w) in rule {
            let t = 0.5 + 0.5 * x;
            if graded {
                let psi = t * t * t * (10.0 - 15.0 * t + 6.0 * t * t);
                let dpsi = 30.0 * t * t * (1.0 - t) * (1.0 - t);
                out.push((x0 + h * psi, 0.5 * w * h * dpsi));
            } else {
                out.push((x0 + h * t, 0.5 * w * h));
            }
        }
    }
}

/// The tangent frame at c: t₁ in the plane of c and n (pointing up the
/// sphere), t₂ = c × t₁ horizontal.
fn frame(c: DVec3) -> (DVec3, DVec3) {
    let sin_c = (c.x * c.x + c.y * c.y).sqrt();
    if sin_c > 1e-12 {
        let t1 = (DVec3::Z - c.z * c).normalize();
        (t1, c.cross(t1))
    } else {
        (DVec3::X, DVec3::Y)
    }
}

/// The direction at angle α from c, β around it.
#[inline]
fn at(c: DVec3, t1: DVec3, t2: DVec3, alpha: f64, beta: f64) -> DVec3 {
    at_sin_cos(c, t1, t2, alpha.sin_cos(), beta.sin_cos())
}

/// [`at`] from (sin α, cos α) and (sin β, cos β).
fn at_sin_cos(c: DVec3, t1: DVec3, t2: DVec3, (sa, ca): (f64, f64), (sb, cb): (f64, f64)) -> DVec3 {
    ca * c + sa * (cb * t1 + sb * t2)
}

/// The rule of the module docs around the peak `c` with scale `sigma`, its
/// directions paired with the incident direction `wi`.
fn nodes(wi: DVec3, c: DVec3, sigma: f64, res: Resolution) -> Nodes {
    let rule = gauss16();
    let (t1, t2) = frame(c);
    let theta_c = (c.x * c.x + c.y * c.y).sqrt().atan2(c.z);
    let mut breaks = vec![0.0, FRAC_PI_2 - theta_c, FRAC_PI_2, FRAC_PI_2 + theta_c];
    breaks.sort_by(f64::total_cmp);
    breaks.dedup_by(|a, b| (*a - *b).abs() < 1e-15);
    // radial nodes (α, weight in α)
    let mut radial = Vec::new();
    for w in breaks.windows(2) {
        let (u0, u1) = ((w[0] / sigma).asinh(), (w[1] / sigma).asinh());
        let panels = (((u1 - u0) / res.u_panel).ceil() as usize).max(1);
        let mut us = Vec::new();
        // α = 0 is the smooth centre; every other break is a kink
        composite(&rule, (u0, u1), panels, (w[0] > 0.0, true), &mut us);
        for (u, wu) in us {
            radial.push((sigma * u.sinh(), wu * sigma * u.cosh()));
        }
    }
    // (an arc has fewer nodes than a full ring: 16 per panel against
    // `ring`, see COARSE and FINE)
    let most = radial.len() * res.ring.max(16 * res.arc_panels);
    let mut out = Nodes {
        pairs: DirectionPairs::with_capacity(most),
        weights: Vec::with_capacity(most),
    };
    let mut arc = Vec::new();
    // the full rings' angles β, the same on every ring
    let h = TAU / res.ring as f64;
    let ring: Vec<(f64, f64)> = (0..res.ring).map(|k| (k as f64 * h).sin_cos()).collect();
    for (alpha, wa) in radial {
        let (sa, ca) = alpha.sin_cos();
        // above the horizon: ca·c_z + sa·t1_z·cos β > 0 (t1_z = sin θc ≥ 0)
        let (a, b) = (ca * c.z, sa * t1.z);
        let mut push = |beta: (f64, f64), wb: f64| {
            let d = at_sin_cos(c, t1, t2, (sa, ca), beta);
            if d.z > 0.0 {
                let p = &mut out.pairs;
                p.wv_x.push(d.x);
                p.wv_y.push(d.y);
                p.wv_z.push(d.z);
                out.weights.push(wa * wb * sa * d.z);
            }
        };
        if a - b.abs() >= 0.0 {
            // the whole ring is above the horizon: periodic trapezoid rule
            for &beta in &ring {
                push(beta, h);
            }
        } else if a + b.abs() > 0.0 {
            // the arc |β| < β0 with cos β0 = −a/b
            let beta0 = (-a / b).clamp(-1.0, 1.0).acos();
            arc.clear();
            composite(
                &rule,
                (-beta0, beta0),
                res.arc_panels,
                (true, true),
                &mut arc,
            );
            for &(beta, wb) in &arc {
                push(beta.sin_cos(), wb);
            }
        }
    }
    // ωi is the same in every pair: its columns are filled at the end
    let (n, p) = (out.weights.len(), &mut out.pairs);
    p.wi_x.resize(n, wi.x);
    p.wi_y.resize(n, wi.y);
    p.wi_z.resize(n, wi.z);
    out
}

/// The peak of `g` over the upper hemisphere (module docs, step 1).
fn find_peak(g: &dyn Fn(DVec3) -> f64, wi: DVec3) -> DVec3 {
    let mirror = DVec3::new(-wi.x, -wi.y, wi.z);
    let mut cands: Vec<(f64, DVec3)> = [mirror, DVec3::Z, wi]
        .into_iter()
        .map(|d| (g(d), d))
        .collect();
    for i in 0..16 {
        let theta = (i as f64 + 0.5) / 16.0 * FRAC_PI_2;
        for j in 0..32 {
            let phi = j as f64 / 32.0 * TAU;
            let d = crate::geometry::spherical_to_dir(theta, phi);
            cands.push((g(d), d));
        }
    }
    // the first three are kept ahead of grid points of equal value
    let mut order: Vec<usize> = (0..cands.len()).collect();
    order.sort_by(|&a, &b| cands[b].0.total_cmp(&cands[a].0).then(a.cmp(&b)));
    let mut best = cands[order[0]];
    for &k in order.iter().take(3) {
        let p = refine(g, cands[k].1, cands[k].0);
        if p.0 > best.0 {
            best = p;
        }
    }
    best.1
}

/// Pattern search on the sphere from `c` (value `v`): steps 0.1 rad halved
/// down to 10⁻⁹ rad, moving while a step improves.
fn refine(g: &dyn Fn(DVec3) -> f64, mut c: DVec3, mut v: f64) -> (f64, DVec3) {
    let mut step = 0.1;
    while step > 1e-9 {
        let mut moved = true;
        let mut moves = 0;
        while moved && moves < 200 {
            moved = false;
            let (t1, t2) = frame(c);
            for beta in [0.0, FRAC_PI_2, PI, 3.0 * FRAC_PI_2] {
                let d = at(c, t1, t2, step, beta);
                if d.z <= 0.0 {
                    continue;
                }
                let gd = g(d);
                if gd > v {
                    (c, v, moved) = (d, gd, true);
                    moves += 1;
                    break;
                }
            }
        }
        step *= 0.5;
    }
    (v, c)
}

/// The lobe scale at the peak `c` (module docs, step 2).
fn lobe_scale(g: &dyn Fn(DVec3) -> f64, c: DVec3) -> f64 {
    let g0 = g(c);
    let (t1, t2) = frame(c);
    let mut sigma0 = f64::INFINITY;
    if g0 > 0.0 {
        for beta in [0.0, FRAC_PI_2, PI, 3.0 * FRAC_PI_2] {
            let mut alpha = 1e-7;
            while alpha < 0.2 && alpha < sigma0 {
                if (g(at(c, t1, t2, alpha, beta)) - g0).abs() > 0.25 * g0 {
                    sigma0 = sigma0.min(alpha);
                    break;
                }
                alpha *= 1.25;
            }
        }
    }
    (0.5 * sigma0).clamp(1e-7, 0.05)
}

/// The channel layout of a material's coefficients: RGB if any is RGB,
/// spectral over the union of the sampled wavelengths if any is sampled
/// (RGB wins over sampled), mono otherwise.
#[must_use]
pub fn material_channels(material: &Material) -> Channels {
    use crate::bases::ModelValue;
    let mut lambdas: Vec<f64> = Vec::new();
    let mut rgb = false;
    for (_, v) in material.param_values() {
        match v {
            ModelValue::Spectrum(Spectrum::Rgb(_)) => rgb = true,
            ModelValue::Spectrum(Spectrum::Sampled { lambda_nm, .. }) => {
                lambdas.extend(lambda_nm);
            }
            _ => {}
        }
    }
    if rgb {
        return Channels::Rgb;
    }
    if lambdas.is_empty() {
        return Channels::Mono;
    }
    lambdas.sort_by(f64::total_cmp);
    lambdas.dedup();
    Channels::Spectral(lambdas)
}

/// One incidence angle of an [`AlbedoTable`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AlbedoRow {
    /// θi in degrees.
    pub theta_deg: f64,
    /// a(θi) per channel, in the table's channel order.
    pub albedo: Vec<f64>,
    /// The error bound of each value.
    pub error: Vec<f64>,
}

/// The directional albedo of a material per channel at several incidence
/// angles, with notes where it exceeds 1 (the material creates energy).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AlbedoTable {
    /// Channel names (`r, g, b`, `value`, or `400nm, …`).
    pub channels: Vec<String>,
    /// The wavelength (nm) each channel is evaluated at.
    pub lambda_nm: Vec<f64>,
    /// One row per incidence angle.
    pub rows: Vec<AlbedoRow>,
    /// How the values were computed (quadrature and error bound), in words.
    pub method: String,
    /// `albedo 1.0213 > 1 at θi = 80°, channel g (± 2e-9)`, one per value
    /// above 1 by more than its bound.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub notes: Vec<String>,
}

impl AlbedoTable {
    /// The albedo of `brdf` for `channels` at the angles `theta_deg`
    /// (degrees in [0, 90]; others give 0 rows).
    #[must_use]
    pub fn new(brdf: &dyn Brdf, channels: &Channels, theta_deg: &[f64]) -> Self {
        let lambda_nm: Vec<f64> = (0..channels.len())
            .map(|c| channels.wavelength(c))
            .collect();
        let names = channels.names();
        let mut rows = Vec::new();
        let mut notes = Vec::new();
        let per_angle = crate::par::map_each(theta_deg.len(), |i| {
            directional_albedos(brdf, &lambda_nm, theta_deg[i].to_radians())
        });
        for (&t, a) in theta_deg.iter().zip(per_angle) {
            for (c, x) in a.iter().enumerate() {
                if x.value - x.error > 1.0 {
                    notes.push(format!(
                        "albedo {:.6} > 1 at θi = {t}°, channel {} (± {:.1e}): the material \
                         reflects more energy than it receives",
                        x.value, names[c], x.error
                    ));
                }
            }
            rows.push(AlbedoRow {
                theta_deg: t,
                albedo: a.iter().map(|x| x.value).collect(),
                error: a.iter().map(|x| x.error).collect(),
            });
        }
        AlbedoTable {
            channels: names,
            lambda_nm,
            rows,
            method: METHOD.to_string(),
            notes,
        }
    }

    /// The table of a material over its own channels
    /// ([`material_channels`]).
    #[must_use]
    pub fn of_material(material: &Material, theta_deg: &[f64]) -> Self {
        Self::new(material, &material_channels(material), theta_deg)
    }

    /// The largest albedo in the table.
    #[must_use]
    pub fn max(&self) -> f64 {
        self.rows
            .iter()
            .flat_map(|r| r.albedo.iter().copied())
            .fold(0.0, f64::max)
    }
}

const METHOD: &str = "a(θi) = ∫ R cos θv dωv by Gauss–Legendre rings around the integrand's \
                      peak (α = σ·sinh u, exact horizon clipping); error bound = |fine − coarse| \
                      + 1e-9·|a|";

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gauss_rule_integrates_polynomials() {
        let r = gauss16();
        // ∫_{-1}^{1} x^30 dx = 2/31: exact for degree ≤ 31
        let s: f64 = r.iter().map(|(x, w)| w * x.powi(30)).sum();
        assert!((s - 2.0 / 31.0).abs() < 1e-15, "{s}");
    }

    #[test]
    fn nodes_integrate_cosine_to_pi() {
        // Σ w = ∫ cos θv dω = π for any centre and scale
        for c in [
            DVec3::Z,
            crate::geometry::spherical_to_dir(1.2, 0.3),
            crate::geometry::spherical_to_dir(1.5, 3.0),
        ] {
            for sigma in [1e-6, 1e-3, 0.05] {
                let n = nodes(DVec3::Z, c, sigma, FINE);
                let s: f64 = n.weights.iter().sum();
                assert!((s - PI).abs() < 1e-9, "{c} {sigma}: {s}");
            }
        }
    }

    #[test]
    fn below_horizon_is_zero() {
        let m = crate::Material::from_args("lambert", "rho_d=0.5").unwrap();
        for t in [FRAC_PI_2, 2.0, f64::NAN] {
            let a = directional_albedo(&m, 550.0, t);
            assert_eq!((a.value, a.error), (0.0, 0.0));
        }
    }
}
