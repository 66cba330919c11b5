//! Energy: directional albedo by deterministic quadrature, and the
//! normalisation of the microfacet distributions.
//!
//! # The quadrature
//! a(ωi) = ∫_{H+} R(ωi, ωv) cos θv dωv is integrated over rings around a lobe
//! centre, in one of two coordinate systems:
//! - **centred on a direction c** (the mirror direction r for Phong; n for the
//!   halfway lobe at normal incidence): ωv = cos α·c + sin α (cos β·t1 + sin β·t2),
//!   dω = sin α dα dβ, t1 in the plane of c and n (so t2 is horizontal);
//! - **over half vectors** (Cook–Torrance, where D lives around n):
//!   h = (θh, φi + β), ωv = 2(ωi·h)h − ωi, dωv = 4(ωi·h) dωh (Walter et al. 2007).
//!
//! In both, the horizon is clipped exactly: the part of a ring with ωv above the
//! horizon is A + B·cos β > 0 (A, B in closed form), an interval [−β0, β0] on
//! which the integrand is smooth (it vanishes linearly at ±β0): Gauss–Legendre
//! in β there. The ring integral has kinks where a ring first touches the
//! horizon and where it leaves it (α = π/2 ∓ θc; θh = (π/2 ∓ θi)/2), and at
//! α = π/2 where a lobe max(0, cos α)^f ends: the radial range is split there.
//! On each piece the substitution α = σ·sinh(u) puts nodes densely near the
//! centre, on the lobe's own scale σ (1/√f for the mirror lobe, 2/√f for the
//! halfway lobe, m for D), and geometrically spaced further out; then a
//! sigmoidal map u = u0 + (u1 − u0)·ψ(t), flat at both ends, absorbs the
//! (x − x0)^{3/2} behaviour at the kinks; composite Gauss–Legendre (16 nodes
//! per panel) in t.
//!
//! Each albedo is computed at two resolutions (the fine one doubles the panels
//! radially and the nodes in β); the error bound is |fine − coarse| plus 1e-11
//! for rounding (≤ 5·10⁴ terms, each with relative error ≤ 2e-16: a worst-case
//! accumulated error of 1e-11 of the total). The fine value is reported and
//! every test also requires the bound itself to be small.

use brdfkit::microfacet::Distribution;
use brdfkit::models::{CookTorrance, Lambert, Lobe, Masking, Norm, Phong};
use brdfkit::Brdf;
use glam::DVec3;
use std::f64::consts::{FRAC_PI_2, PI};

const LAMBDA: f64 = 550.0;
const ROUNDING: f64 = 1e-11;

/// Gauss–Legendre nodes and weights on [−1, 1] (Newton on Pn; |error| of the
/// nodes ≤ 1e-15).
fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        let mut x = (PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 0.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, x);
            for k in 2..=n {
                let p2 = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
                p0 = p1;
                p1 = p2;
            }
            dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
            let dx = p1 / dp;
            x -= dx;
            if dx.abs() < 1e-16 {
                break;
            }
        }
        out.push((x, 2.0 / ((1.0 - x * x) * dp * dp)));
    }
    out
}

/// ∫_a^b g by composite Gauss–Legendre: `panels` equal panels of `rule`.
fn composite(
    rule: &[(f64, f64)],
    a: f64,
    b: f64,
    panels: usize,
    mut g: impl FnMut(f64) -> f64,
) -> f64 {
    if b <= a {
        return 0.0;
    }
    let h = (b - a) / panels as f64;
    let mut sum = 0.0;
    for p in 0..panels {
        let (lo, hi) = (a + p as f64 * h, a + (p + 1) as f64 * h);
        let (mid, half) = (0.5 * (lo + hi), 0.5 * (hi - lo));
        for &(x, w) in rule {
            sum += w * half * g(mid + half * x);
        }
    }
    sum
}

/// ∫_a^b g through the sigmoidal substitution x = a + (b − a)·ψ(t),
/// ψ(t) = t³/(t³ + (1 − t)³), composite Gauss–Legendre in t ∈ [0, 1].
/// ψ is flat (ψ' = O(t²)) at both ends, so an endpoint singularity (x − a)^{3/2}
/// — the ring integral where a ring touches or leaves the horizon — becomes
/// O(t^6.5) and the rule converges quickly.
fn graded(
    rule: &[(f64, f64)],
    a: f64,
    b: f64,
    panels: usize,
    mut g: impl FnMut(f64) -> f64,
) -> f64 {
    if b <= a {
        return 0.0;
    }
    composite(rule, 0.0, 1.0, panels, |t| {
        let (p, q) = (t * t * t, (1.0 - t) * (1.0 - t) * (1.0 - t));
        let psi = p / (p + q);
        let dpsi = 3.0 * t * t * (1.0 - t) * (1.0 - t) / ((p + q) * (p + q));
        g(a + (b - a) * psi) * (b - a) * dpsi
    })
}

#[derive(Debug, Clone, Copy)]
struct Resolution {
    /// Panels per α piece.
    panels: usize,
    /// Gauss–Legendre nodes in β.
    n_beta: usize,
}

const COARSE: Resolution = Resolution {
    panels: 8,
    n_beta: 32,
};
const FINE: Resolution = Resolution {
    panels: 16,
    n_beta: 64,
};

/// ∫ dα ∫ dβ f(α, β) over rings α ∈ [breaks[0], breaks[last]], each ring
/// restricted to its arc A(α) + B(α)·cos β > 0 (the part above the horizon),
/// with the substitution α = σ·sinh(u) graded on every piece between breaks.
fn ring_integral(
    ab: &dyn Fn(f64) -> (f64, f64),
    f: &dyn Fn(f64, f64) -> f64,
    breaks: &[f64],
    sigma: f64,
    res: Resolution,
) -> f64 {
    let rule16 = gauss_legendre(16);
    let rule_b = gauss_legendre(res.n_beta);
    let ring = |alpha: f64| -> f64 {
        let (a, b) = ab(alpha);
        let beta0 = if b.abs() < 1e-300 {
            if a > 0.0 {
                PI
            } else {
                return 0.0;
            }
        } else {
            let ratio = -a / b;
            if ratio <= -1.0 {
                PI
            } else if ratio >= 1.0 {
                return 0.0;
            } else {
                ratio.acos()
            }
        };
        composite(&rule_b, -beta0, beta0, 1, |beta| f(alpha, beta))
    };
    let mut total = 0.0;
    for w in breaks.windows(2) {
        let (u0, u1) = ((w[0] / sigma).asinh(), (w[1] / sigma).asinh());
        total += graded(&rule16, u0, u1, res.panels, |u| {
            let alpha = sigma * u.sinh();
            ring(alpha) * sigma * u.cosh()
        });
    }
    total
}

/// ∫_{H+} g(ω) dω in coordinates centred on `c` (unit, c.z ≥ 0): α the angle
/// to c, β around it. The ring α is above the horizon where
/// cos α·c.z + sin α·sin θc·cos β > 0; kinks at α = π/2 ∓ θc, and at π/2
/// (where a lobe max(0, cos α)^f ends).
fn centred_integral(g: &dyn Fn(DVec3) -> f64, c: DVec3, sigma: f64, res: Resolution) -> f64 {
    let sin_c = (c.x * c.x + c.y * c.y).sqrt();
    let theta_c = sin_c.atan2(c.z);
    let (t1, t2) = if sin_c > 1e-12 {
        let t1 = (DVec3::Z - c.z * c).normalize();
        (t1, c.cross(t1))
    } else {
        (DVec3::X, DVec3::Y)
    };
    let ab = |alpha: f64| (alpha.cos() * c.z, alpha.sin() * t1.z);
    let f = |alpha: f64, beta: f64| {
        let (sa, ca) = alpha.sin_cos();
        let (sb, cb) = beta.sin_cos();
        let w = ca * c + sa * (cb * t1 + sb * t2);
        if w.z > 0.0 {
            g(w) * sa
        } else {
            0.0
        }
    };
    let mut breaks = vec![0.0, FRAC_PI_2 - theta_c, FRAC_PI_2, FRAC_PI_2 + theta_c];
    breaks.dedup();
    ring_integral(&ab, &f, &breaks, sigma, res)
}

/// ∫_{H+} g(ωv) dωv over half vectors: ωv = 2(ωi·h)h − ωi, dωv = 4(ωi·h) dωh
/// (Walter et al. 2007, eq. 14), h = (θh, φi + β) centred on n, where D lives.
/// ωv is above the horizon where 2(ωi·h) cos θh − cos θi > 0, i.e.
/// cos θi cos 2θh + sin θi sin 2θh cos β > 0; kinks at θh = (π/2 ∓ θi)/2.
fn half_vector_integral(g: &dyn Fn(DVec3) -> f64, wi: DVec3, sigma: f64, res: Resolution) -> f64 {
    let sin_i = (wi.x * wi.x + wi.y * wi.y).sqrt();
    let theta_i = sin_i.atan2(wi.z);
    let phi_i = wi.y.atan2(wi.x);
    let ab = |th: f64| (wi.z * (2.0 * th).cos(), sin_i * (2.0 * th).sin());
    let f = |th: f64, beta: f64| {
        let h = dir(th, phi_i + beta);
        let ih = wi.dot(h);
        let wv = 2.0 * ih * h - wi;
        if wv.z > 0.0 && ih > 0.0 {
            g(wv) * 4.0 * ih * th.sin()
        } else {
            0.0
        }
    };
    let mut breaks = vec![
        0.0,
        (FRAC_PI_2 - theta_i) / 2.0,
        (FRAC_PI_2 + theta_i) / 2.0,
    ];
    breaks.dedup();
    ring_integral(&ab, &f, &breaks, sigma, res)
}

/// Directional albedo with its error bound (fine value, |fine − coarse| +
/// rounding), in coordinates centred on the direction `c`.
fn albedo(b: &dyn Brdf, wi: DVec3, c: DVec3, sigma: f64) -> (f64, f64) {
    let g = |wv: DVec3| b.eval_dir(LAMBDA, wi, wv) * wv.z;
    let coarse = centred_integral(&g, c, sigma, COARSE);
    let fine = centred_integral(&g, c, sigma, FINE);
    (fine, (fine - coarse).abs() + ROUNDING * fine.abs().max(1.0))
}

/// The same over half vectors (for microfacet lobes, σ = m).
fn albedo_h(b: &dyn Brdf, wi: DVec3, sigma: f64) -> (f64, f64) {
    let g = |wv: DVec3| b.eval_dir(LAMBDA, wi, wv) * wv.z;
    let coarse = half_vector_integral(&g, wi, sigma, COARSE);
    let fine = half_vector_integral(&g, wi, sigma, FINE);
    (fine, (fine - coarse).abs() + ROUNDING * fine.abs().max(1.0))
}

fn dir(theta: f64, phi: f64) -> DVec3 {
    DVec3::new(
        theta.sin() * phi.cos(),
        theta.sin() * phi.sin(),
        theta.cos(),
    )
}

fn mirror(w: DVec3) -> DVec3 {
    DVec3::new(-w.x, -w.y, w.z)
}

#[test]
fn quadrature_integrates_lambert_exactly() {
    // A check on the quadrature itself: a Lambertian surface has albedo ρd at
    // every θi, including the horizon clipping at 85° and 89°, and a badly
    // chosen centre (the mirror direction of a grazing light).
    let l = Lambert::new(0.6.into()).unwrap();
    for t in [0.0, 30.0, 60.0, 85.0, 89.0] {
        let wi = dir(f64::to_radians(t), 0.4);
        for sigma in [1.0, 0.1, 0.01] {
            for (how, (a, err)) in [
                ("centred on r", albedo(&l, wi, mirror(wi), sigma)),
                ("half vectors", albedo_h(&l, wi, sigma)),
            ] {
                assert!(err < 1e-9, "{how} θi={t} σ={sigma}: error bound {err:e}");
                assert!(
                    (a - 0.6).abs() <= err,
                    "{how} θi={t} σ={sigma}: {a} vs 0.6 (±{err:e})"
                );
            }
        }
    }
}

fn phong(rd: f64, rs: f64, f: f64, lobe: Lobe) -> Phong {
    Phong::new(rd.into(), rs.into(), f, lobe, Norm::Energy).unwrap()
}

#[test]
fn energy_phong_mirror_albedo_is_bounded_by_rho_d_plus_rho_s() {
    // ρd = 0.3, ρs = 0.7: a(θi) ≤ ρd + ρs = 1 within the quadrature error, and
    // a ≥ ρd (the diffuse part alone is exactly ρd; the lobe adds ≥ 0).
    let (rd, rs) = (0.3, 0.7);
    for f in [1.0, 10.0, 100.0, 1000.0] {
        let p = phong(rd, rs, f, Lobe::Mirror);
        for t in [0.0, 30.0, 60.0, 85.0] {
            let wi = dir(f64::to_radians(t), 1.1);
            let (a, err) = albedo(&p, wi, mirror(wi), (1.0 / f.sqrt()).min(1.0));
            eprintln!("mirror Phong f={f:6} θi={t:2}°: a = {a:.12} ± {err:.1e}");
            assert!(err < 1e-6, "f={f} θi={t}: error bound {err:e} too large");
            assert!(
                a <= rd + rs + err,
                "f={f} θi={t}: albedo {a} > {} + {err:e}",
                rd + rs
            );
            assert!(a >= rd - err, "f={f} θi={t}: albedo {a} < ρd");
        }
    }
}

#[test]
fn energy_phong_mirror_lobe_albedo_is_rho_s_at_normal_incidence() {
    // ρd = 0, θi = 0: r = n, the lobe ρs (f+2)/(2π) cos^f θv over the hemisphere
    // weighted by cos θv integrates to ρs (f+2)/(2π) · 2π/(f+2) = ρs exactly.
    // Required error ≤ 1e-6.
    let rs = 0.7;
    for f in [1.0, 10.0, 100.0, 1000.0, 1e4, 1e6] {
        let p = phong(0.0, rs, f, Lobe::Mirror);
        let (a, err) = albedo(&p, DVec3::Z, DVec3::Z, (1.0 / f.sqrt()).min(1.0));
        eprintln!("mirror Phong lobe f={f:7}: a = {a:.14} ± {err:.1e}");
        assert!(err <= 1e-6, "f={f}: error bound {err:e}");
        assert!(
            (a - rs).abs() <= err,
            "f={f}: albedo {a} ≠ ρs = {rs} (±{err:e})"
        );
    }
}

/// The exact lobe albedo of the (f+8)/(8π) halfway lobe at normal incidence:
/// θh = θv/2; with x = cos(θv/2), cos θv = 2x² − 1, sin θv dθv = −4x dx,
/// a = (f+8)/(8π)·2π·∫_{1/√2}^{1} x^f (2x² − 1) 4x dx
///   = (f+8)·[2x^{f+4}/(f+4) − x^{f+2}/(f+2)]_{1/√2}^{1}.
fn halfway_albedo_exact(f: f64) -> f64 {
    let prim = |x: f64| 2.0 * x.powf(f + 4.0) / (f + 4.0) - x.powf(f + 2.0) / (f + 2.0);
    (f + 8.0) * (prim(1.0) - prim(0.5f64.sqrt()))
}

#[test]
fn energy_halfway_lobe_albedo_reproduces_the_published_figures() {
    // DESIGN §4: the (f+8)/(8π) normalisation is an approximation; its lobe
    // albedo at normal incidence is 1.024, 1.075, 1.018, 1.002 for f = 1, 10,
    // 100, 1000 (to ±0.0005, the rounding of the figures). The quadrature also
    // matches the exact value above within its error bound.
    for (f, figure) in [(1.0, 1.024), (10.0, 1.075), (100.0, 1.018), (1000.0, 1.002)] {
        let p = phong(0.0, 1.0, f, Lobe::Halfway);
        let (a, err) = albedo(&p, DVec3::Z, DVec3::Z, (2.0 / f.sqrt()).min(1.0));
        let exact = halfway_albedo_exact(f);
        eprintln!(
            "halfway lobe f={f:5}: a = {a:.10} ± {err:.1e} (exact {exact:.10}, figure {figure})"
        );
        assert!(err <= 1e-6, "f={f}: error bound {err:e}");
        assert!(
            (a - exact).abs() <= err,
            "f={f}: {a} vs exact {exact} (±{err:e})"
        );
        assert!(
            (a - figure).abs() <= 0.0005 + err,
            "f={f}: {a} vs figure {figure}"
        );
    }
}

/// ∫ D(h) cos θh dω = 2π ∫₀^{π/2} D(θ) cos θ sin θ dθ with θ = atan(m·sinh v):
/// dθ/dv = m cosh v/(1 + m² sinh² v). In v both integrands are scale-free —
/// 2 sinh v cosh v·exp(−sinh² v) (Beckmann) and 2 sinh v/cosh³ v (GGX) — and
/// v ∈ [0, 40] reaches θ = π/2 − 1e-17/m: the GGX mass beyond is
/// 1/cosh²(40) ≈ 7e-35. Composite Gauss–Legendre, 16 nodes × `panels`.
fn d_normalisation(d: Distribution, m: f64, panels: usize) -> f64 {
    let rule = gauss_legendre(16);
    2.0 * PI
        * composite(&rule, 0.0, 40.0, panels, |v| {
            let t = m * v.sinh();
            let cos = 1.0 / (1.0 + t * t).sqrt();
            let sin = t * cos;
            let dtheta = m * v.cosh() / (1.0 + t * t);
            d.d(cos, m) * cos * sin * dtheta
        })
}

#[test]
fn distributions_are_normalised() {
    // Tolerance: the two-resolution difference (+1e-13 rounding), plus, for
    // GGX, the mass the pbrt-style guard drops (D = 0 where cos⁴θh < 1e-16,
    // i.e. tan θh > T ≈ 1e4): m²/(m² + T²) ≤ 1e-8 for m ≤ 1. Beckmann's mass
    // there is exp(−1e8/m²) = 0.
    for d in [Distribution::Beckmann, Distribution::Ggx] {
        for m in [0.05, 0.2, 0.5, 1.0] {
            let coarse = d_normalisation(d, m, 200);
            let fine = d_normalisation(d, m, 400);
            let err = (fine - coarse).abs() + 1e-13;
            let guard = match d {
                Distribution::Beckmann => 0.0,
                Distribution::Ggx => m * m / (m * m + 1e8),
            };
            eprintln!("∫D cos {d:?} m={m}: {fine:.15} ± {err:.1e} (guard {guard:.1e})");
            assert!(err < 1e-8, "{d:?} m={m}: error bound {err:e}");
            assert!((fine - 1.0).abs() <= err + guard, "{d:?} m={m}: {fine}");
        }
    }
}

#[test]
fn distributions_are_normalised_at_extreme_roughness() {
    // The same at m = 1e-3 (sharp) and 1.5 (the fitter's upper bound): the
    // substitution scales with m, so the quadrature is as accurate.
    for d in [Distribution::Beckmann, Distribution::Ggx] {
        for m in [1e-3, 1.5] {
            let fine = d_normalisation(d, m, 400);
            let err = (fine - d_normalisation(d, m, 200)).abs() + 1e-13;
            let guard = if d == Distribution::Ggx {
                m * m / (m * m + 1e8)
            } else {
                0.0
            };
            assert!(
                (fine - 1.0).abs() <= err + guard,
                "{d:?} m={m}: {fine} ± {err:e}"
            );
        }
    }
}

/// White-furnace albedos of Cook–Torrance with ρs = 1, F ≡ 1 and separable
/// Smith G, from an independent computation: scipy.integrate.dblquad over
/// (θv, φv) ∈ [0, π/2] × [0, 2π] of a plain float64 evaluation of D·G1·G1/(4 cos θi cos θv)·cos θv
/// (own D, own Λ with scipy.special.erf), epsabs = epsrel = 1e-10; dblquad's
/// own error estimates were ≤ 5e-10.
const FURNACE: [(Distribution, f64, f64, f64); 18] = [
    (Distribution::Beckmann, 0.05, 0.0, 1.0000000000),
    (Distribution::Beckmann, 0.05, 45.0, 1.0000000000),
    (Distribution::Beckmann, 0.05, 80.0, 0.9935092368),
    (Distribution::Beckmann, 0.2, 0.0, 0.9999999801),
    (Distribution::Beckmann, 0.2, 45.0, 0.9968537449),
    (Distribution::Beckmann, 0.2, 80.0, 0.9084051385),
    (Distribution::Beckmann, 0.5, 0.0, 0.9429983746),
    (Distribution::Beckmann, 0.5, 45.0, 0.8745809477),
    (Distribution::Beckmann, 0.5, 80.0, 0.9183897767),
    (Distribution::Ggx, 0.05, 0.0, 0.9972958685),
    (Distribution::Ggx, 0.05, 45.0, 0.9958008716),
    (Distribution::Ggx, 0.05, 80.0, 0.9528815576),
    (Distribution::Ggx, 0.2, 0.0, 0.9476577790),
    (Distribution::Ggx, 0.2, 45.0, 0.9241796490),
    (Distribution::Ggx, 0.2, 80.0, 0.8480709638),
    (Distribution::Ggx, 0.5, 0.0, 0.6878485151),
    (Distribution::Ggx, 0.5, 45.0, 0.6784508733),
    (Distribution::Ggx, 0.5, 80.0, 0.7469021340),
];

#[test]
fn white_furnace_cook_torrance_smith_never_creates_energy() {
    // ρd = 0, ρs = 1, F0 = 1 (Schlick F ≡ 1), separable Smith G: the albedo is
    // ≤ 1 (masking only removes energy; GGX's tail also reflects below the
    // horizon: 20% of its microfacets at m = 0.5 have θh > 45°) within the
    // quadrature error. Integrated over half vectors (σ = m), where D lives.
    // The value itself must match the independent table above to the
    // quadrature error + 1e-8 (the rounding of the table, 5e-11, and dblquad's
    // non-rigorous error estimate, ≤ 5e-10, with margin).
    for (d, m, t, reference) in FURNACE {
        let ct = CookTorrance::builder(0.0.into(), 1.0.into(), m)
            .distribution(d)
            .masking(Masking::Smith)
            .schlick(1.0.into())
            .unwrap();
        let wi = dir(f64::to_radians(t), 0.7);
        let (a, err) = albedo_h(&ct, wi, m);
        eprintln!("furnace {d:?} m={m} θi={t:2}°: a = {a:.10} ± {err:.1e} (reference {reference})");
        assert!(err < 1e-6, "{d:?} m={m} θi={t}: error bound {err:e}");
        assert!(
            a <= 1.0 + err,
            "{d:?} m={m} θi={t}: albedo {a} > 1 (±{err:e})"
        );
        assert!(
            (a - reference).abs() <= err + 1e-8,
            "{d:?} m={m} θi={t}: albedo {a} vs independent {reference}"
        );
    }
}
