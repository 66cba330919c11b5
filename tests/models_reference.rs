//! Cook–Torrance against an independent, plainly written evaluation.
//!
//! The reference here shares no code with the library: its own spherical
//! directions and half vector, its own D (GGX in the (m² − 1)cos² + 1 form),
//! its own Smith G1 (Beckmann through `erf`, where the library uses `erfc`; GGX
//! as 2/(1 + √(1 + m² tan²θ))), and the exact conductor Fresnel evaluated with
//! complex arithmetic, rs = (cos θ − t)/(cos θ + t), rp = (η̃² cos θ − t)/(η̃² cos θ + t),
//! t = √(η̃² − sin²θ), η̃ = η + ik — a different formula from the library's
//! real closed form (pbrt-v3 `FrConductor`).
//!
//! The configuration is DESIGN §4's renderer model: ρs = 1, ρd = 0, separable
//! Smith G1·G1 (Walter et al. 2007) and conductor Fresnel.

use brdfkit::microfacet::{Distribution, Masking};
use brdfkit::models::CookTorrance;
use brdfkit::Brdf;
use std::f64::consts::PI;

const LAMBDA: f64 = 550.0;

// ------------------------------------------------------------ a tiny complex type

#[derive(Debug, Clone, Copy)]
struct C {
    re: f64,
    im: f64,
}

impl C {
    fn new(re: f64, im: f64) -> Self {
        C { re, im }
    }
    fn add(self, o: C) -> C {
        C::new(self.re + o.re, self.im + o.im)
    }
    fn sub(self, o: C) -> C {
        C::new(self.re - o.re, self.im - o.im)
    }
    fn mul(self, o: C) -> C {
        C::new(
            self.re * o.re - self.im * o.im,
            self.re * o.im + self.im * o.re,
        )
    }
    fn scale(self, s: f64) -> C {
        C::new(self.re * s, self.im * s)
    }
    fn norm2(self) -> f64 {
        self.re * self.re + self.im * self.im
    }
    fn div(self, o: C) -> C {
        let d = o.norm2();
        C::new(
            (self.re * o.re + self.im * o.im) / d,
            (self.im * o.re - self.re * o.im) / d,
        )
    }
    /// Principal square root (Re ≥ 0), in the cancellation-free form: the
    /// larger of |Re|, |Im| of the root from (|z| ± Re z)/2, the other from
    /// Im z/(2·that).
    fn sqrt(self) -> C {
        let r = self.norm2().sqrt();
        if r == 0.0 {
            return C::new(0.0, 0.0);
        }
        if self.re >= 0.0 {
            let a = ((r + self.re) / 2.0).sqrt();
            C::new(a, self.im / (2.0 * a))
        } else {
            let b = ((r - self.re) / 2.0).sqrt();
            let b = if self.im < 0.0 { -b } else { b };
            C::new(self.im / (2.0 * b), b)
        }
    }
}

/// Exact unpolarised Fresnel reflectance of a conductor η̃ = η + ik at incidence
/// cosine `c`, from the complex amplitude coefficients.
fn fresnel_complex(eta: f64, k: f64, c: f64) -> f64 {
    let n = C::new(eta, k);
    let n2 = n.mul(n);
    let s2 = 1.0 - c * c;
    let t = n2.sub(C::new(s2, 0.0)).sqrt();
    let cc = C::new(c, 0.0);
    let rs = cc.sub(t).div(cc.add(t));
    let n2c = n2.scale(c);
    let rp = n2c.sub(t).div(n2c.add(t));
    0.5 * (rs.norm2() + rp.norm2())
}

// ------------------------------------------------------------ the reference BRDF

type V3 = [f64; 3];

fn dir(theta: f64, phi: f64) -> V3 {
    [
        theta.sin() * phi.cos(),
        theta.sin() * phi.sin(),
        theta.cos(),
    ]
}

fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum D {
    Beckmann,
    Ggx,
}

/// D(h) from cos θh and tan²θh.
fn d_ref(d: D, m: f64, cos_h: f64, tan2_h: f64) -> f64 {
    let m2 = m * m;
    match d {
        D::Beckmann => (-tan2_h / m2).exp() / (PI * m2 * cos_h.powi(4)),
        // Walter et al. (2007) eq. 33 in the ((m² − 1) cos² + 1)² form.
        D::Ggx => {
            let c2 = cos_h * cos_h;
            let q = (m2 - 1.0) * c2 + 1.0;
            m2 / (PI * q * q)
        }
    }
}

/// Smith Λ of a direction at polar angle with cos θ = c (> 0).
fn lambda_ref(d: D, m: f64, c: f64) -> f64 {
    let s = (1.0 - c * c).max(0.0).sqrt();
    if s == 0.0 {
        return 0.0;
    }
    let tan = s / c;
    match d {
        D::Beckmann => {
            let a = 1.0 / (m * tan);
            (libm::erf(a) - 1.0) / 2.0 + (-a * a).exp() / (2.0 * a * PI.sqrt())
        }
        D::Ggx => ((1.0 + m * m * tan * tan).sqrt() - 1.0) / 2.0,
    }
}

/// Smith G1 of a direction.
fn g1_ref(d: D, m: f64, c: f64) -> f64 {
    match d {
        D::Beckmann => 1.0 / (1.0 + lambda_ref(d, m, c)),
        D::Ggx => {
            let s2 = 1.0 - c * c;
            let tan2 = s2 / (c * c);
            2.0 / (1.0 + (1.0 + m * m * tan2).sqrt())
        }
    }
}

/// Walter et al. (2007) eq. 27: the rational approximation renderers use for
/// the Beckmann Smith G1, a = 1/(m tan θ).
fn g1_walter(m: f64, c: f64) -> f64 {
    let s = (1.0 - c * c).sqrt();
    if s == 0.0 {
        return 1.0;
    }
    let a = c / (m * s);
    if a < 1.6 {
        (3.535 * a + 2.181 * a * a) / (1.0 + 2.276 * a + 2.577 * a * a)
    } else {
        1.0
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum G {
    Smith,
    SmithWalter,
    Correlated,
}

/// F·D·G/(4 cos θi cos θv), written out.
#[allow(clippy::too_many_arguments)]
fn reference(d: D, g: G, m: f64, eta: f64, k: f64, wi: V3, wv: V3) -> f64 {
    let (ci, cv) = (wi[2], wv[2]);
    if ci <= 0.0 || cv <= 0.0 {
        return 0.0;
    }
    let hs = [wi[0] + wv[0], wi[1] + wv[1], wi[2] + wv[2]];
    let len = dot(hs, hs).sqrt();
    let h = [hs[0] / len, hs[1] / len, hs[2] / len];
    let cos_h = h[2];
    let tan2_h = (h[0] * h[0] + h[1] * h[1]) / (h[2] * h[2]);
    let cos_d = dot(wi, h);
    let dd = d_ref(d, m, cos_h, tan2_h);
    let gg = match g {
        G::Smith => g1_ref(d, m, ci) * g1_ref(d, m, cv),
        G::SmithWalter => g1_walter(m, ci) * g1_walter(m, cv),
        G::Correlated => 1.0 / (1.0 + lambda_ref(d, m, ci) + lambda_ref(d, m, cv)),
    };
    fresnel_complex(eta, k, cos_d) * dd * gg / (4.0 * ci * cv)
}

fn library(d: D, masking: Masking, m: f64, eta: f64, k: f64) -> CookTorrance {
    let dist = match d {
        D::Beckmann => Distribution::Beckmann,
        D::Ggx => Distribution::Ggx,
    };
    CookTorrance::builder(0.0.into(), 1.0.into(), m)
        .distribution(dist)
        .masking(masking)
        .conductor(eta.into(), k.into())
        .unwrap()
}

/// Direction pairs (θi, φi, θv, φv): a grid over θ up to 89.9°, in-plane
/// (forward and retro), off-plane azimuths, and near-mirror pairs.
fn grid() -> Vec<(f64, f64, f64, f64)> {
    let thetas = [0.0, 5.0, 20.0, 35.0, 50.0, 65.0, 80.0, 87.0, 89.0, 89.9];
    let dphis = [0.0, 30.0, 90.0, 150.0, 175.0, 180.0, 235.0];
    let phi_i = 0.3;
    let mut v = Vec::new();
    for &ti in &thetas {
        for &tv in &thetas {
            for &dp in &dphis {
                v.push((
                    f64::to_radians(ti),
                    phi_i,
                    f64::to_radians(tv),
                    phi_i + f64::to_radians(dp),
                ));
            }
        }
        // Near-mirror: θv = θi ± 0.3°, Δφ = 180° ± 0.5°.
        for (dt, dp) in [(0.3, 0.0), (-0.3, 0.0), (0.0, 0.5), (0.2, -0.4)] {
            let tv = (ti + dt).clamp(0.0, 89.9);
            v.push((
                f64::to_radians(ti),
                phi_i,
                f64::to_radians(tv),
                phi_i + f64::to_radians(180.0 + dp),
            ));
        }
    }
    v
}

/// Conductors (η, k): gold- and copper-like at 550 nm, aluminium, and a
/// low-k metal.
const METALS: [(f64, f64); 4] = [(0.47, 2.83), (1.0, 2.6), (0.96, 6.69), (2.5, 0.5)];
const ROUGHNESS: [f64; 3] = [0.05, 0.2, 0.5];

/// Values below this are underflowed (the reference's exp(−tan²/m²) is
/// subnormal there and loses relative precision); both sides must then be tiny.
const UNDERFLOW: f64 = 1e-290;

#[test]
fn complex_fresnel_is_sane() {
    // The reference itself: normal incidence ((η−1)² + k²)/((η+1)² + k²), grazing 1,
    // k = 0 and η = 1.5 gives 0.04 at normal incidence.
    for (eta, k) in METALS {
        let f0 = ((eta - 1.0) * (eta - 1.0) + k * k) / ((eta + 1.0) * (eta + 1.0) + k * k);
        assert!((fresnel_complex(eta, k, 1.0) - f0).abs() < 1e-15);
        assert!((fresnel_complex(eta, k, 0.0) - 1.0).abs() < 1e-15);
    }
    assert!((fresnel_complex(1.5, 0.0, 1.0) - 0.04).abs() < 1e-15);
}

/// src/fresnel.rs `conductor`: a = √(½(a² + b² + t0)) with t0 = η² − k² − sin²θ
/// cancels when η ≪ k (t0 < 0, a² + b² ≈ −t0): the relative error of F is
/// ≈ 2e-16/η — 2.2e-10 at η = 1e-6, k = 0.3, cos θ = 0.585 (library
/// 0.999998867260026, exact 0.9999988674793803 by 50-digit mpmath and by the
/// complex form here). η down to 1e-6 is accepted by the builder. The
/// cancellation-free form is a² = 2η²k²/(a² + b² − t0) when t0 < 0. The
/// Fresnel term is well conditioned in η and θ there (F ≈ 1 − O(η)), so a
/// stable evaluation reaches ~1e-15: tolerance 1e-13 relative.
#[test]
fn conductor_fresnel_is_accurate_for_tiny_eta() {
    for eta in [1e-6, 1e-5, 1e-4, 1e-3] {
        for k in [0.3, 1.0, 3.0] {
            for i in 1..200 {
                let c = i as f64 / 200.0;
                let got = brdfkit::fresnel::conductor(eta, k, c);
                let want = fresnel_complex(eta, k, c);
                assert!(
                    (got - want).abs() <= 1e-13 * want,
                    "η={eta} k={k} cos={c}: {got} vs {want} ({:e})",
                    (got - want).abs() / want
                );
            }
        }
    }
}

#[test]
fn fresnel_conductor_matches_the_complex_form() {
    // 1e-12 relative: both are a handful of well-conditioned operations (the
    // values are ≥ 0.04 here), so they agree to ~1e-15.
    for (eta, k) in METALS
        .into_iter()
        .chain([(0.2, 3.0), (1.5, 0.0), (0.5, 0.0), (10.0, 10.0)])
    {
        for i in 0..=1000 {
            let c = i as f64 / 1000.0;
            let got = brdfkit::fresnel::conductor(eta, k, c);
            let want = fresnel_complex(eta, k, c);
            assert!(
                (got - want).abs() <= 1e-12 * want,
                "η={eta} k={k} cos={c}: {got} vs {want}"
            );
        }
    }
}

fn compare(masking: Masking, g: G, tol: f64) -> usize {
    let mut compared = 0;
    let mut worst = 0.0f64;
    for d in [D::Beckmann, D::Ggx] {
        for m in ROUGHNESS {
            for (eta, k) in METALS {
                let lib = library(d, masking, m, eta, k);
                for (ti, pi, tv, pv) in grid() {
                    let got = lib.eval(LAMBDA, pi, ti, pv, tv);
                    let want = reference(d, g, m, eta, k, dir(ti, pi), dir(tv, pv));
                    assert!(got.is_finite() && got >= 0.0, "{got}");
                    if want < UNDERFLOW && got < UNDERFLOW {
                        continue;
                    }
                    let rel = (got - want).abs() / want.max(got);
                    assert!(
                        rel <= tol,
                        "{d:?} {g:?} m={m} η={eta} k={k} θi={:.3}° φi={pi} θv={:.3}° φv={pv:.4}: \
                         library {got:e}, reference {want:e}, relative {rel:e} > {tol:e}",
                        ti.to_degrees(),
                        tv.to_degrees()
                    );
                    compared += 1;
                    worst = worst.max(rel);
                }
            }
        }
    }
    eprintln!("{g:?}: {compared} values, worst relative difference {worst:e}");
    compared
}

#[test]
fn smith_conductor_matches_the_independent_evaluation() {
    // 1e-9 relative (DESIGN §4). The formulas differ only in rounding: tan²θh
    // from (1 − cos²)/cos² versus (hx² + hy²)/hz², amplified in D by the
    // exponent tan²θh/m² ≤ 700 before underflow (≤ 700·4e-16 ≈ 3e-13), erf
    // versus erfc in Λ (absolute 1e-16), and the two Fresnel forms (1e-15).
    let n = compare(Masking::Smith, G::Smith, 1e-9);
    assert!(n > 5_000, "only {n} non-underflowed comparisons");
}

#[test]
fn smith_correlated_matches_one_over_one_plus_both_lambdas() {
    // G = 1/(1 + Λ(ωi) + Λ(ωv)) (Heitz 2014), computed from the reference Λ;
    // same 1e-9 tolerance and reasoning as the separable form.
    let n = compare(Masking::SmithCorrelated, G::Correlated, 1e-9);
    assert!(n > 5_000, "only {n} non-underflowed comparisons");
}

#[test]
fn smith_beckmann_matches_walters_rational_approximation_to_one_percent() {
    // A renderer using Walter's G1 ≈ (3.535a + 2.181a²)/(1 + 2.276a + 2.577a²)
    // (a < 1.6, else 1) differs from the exact G1 by ≤ 0.32% (its maximum over
    // a > 0, near a = 1.34), so by ≤ 0.63% for the product G1·G1: 1% relative.
    // Criterion for "not tiny": both values above 1e-290 (not underflowed);
    // the ratio of the two BRDFs is G/G_walter whatever the size of D, so every
    // non-underflowed value is compared, including θ = 89.9° (a = 0.035 at m = 0.5).
    let mut compared = 0;
    let mut worst = 0.0f64;
    for m in ROUGHNESS {
        for (eta, k) in METALS {
            let lib = library(D::Beckmann, Masking::Smith, m, eta, k);
            for (ti, pi, tv, pv) in grid() {
                let got = lib.eval(LAMBDA, pi, ti, pv, tv);
                let want = reference(
                    D::Beckmann,
                    G::SmithWalter,
                    m,
                    eta,
                    k,
                    dir(ti, pi),
                    dir(tv, pv),
                );
                if want < UNDERFLOW && got < UNDERFLOW {
                    continue;
                }
                let rel = (got - want).abs() / want;
                assert!(
                    rel <= 0.01,
                    "m={m} θi={ti} θv={tv}: {got:e} vs {want:e} ({rel:e})"
                );
                compared += 1;
                worst = worst.max(rel);
            }
        }
    }
    eprintln!("Walter: {compared} values, worst relative difference {worst:e}");
    assert!(compared > 2_000, "{compared}");
}

#[test]
fn library_g1_matches_walter_and_exact_forms() {
    // G1 alone, over θ up to 89.9° and m from 1e-3 to 1.5: the library's G1
    // equals the reference's to 1e-12 (absolute on a value in (0, 1]; the
    // formulas are the same up to erf/erfc and the algebraic form of GGX), and
    // Walter's approximation to 0.32% + margin → 0.5%.
    for m in [1e-3, 0.05, 0.2, 0.5, 1.0, 1.5] {
        for i in 0..=899 {
            let theta = f64::to_radians(i as f64 * 0.1);
            let c = theta.cos();
            for (d, dl) in [
                (D::Beckmann, Distribution::Beckmann),
                (D::Ggx, Distribution::Ggx),
            ] {
                let got = dl.g1(c, m);
                let want = g1_ref(d, m, c);
                assert!(
                    (got - want).abs() <= 1e-12,
                    "{d:?} m={m} θ={theta}: {got} vs {want}"
                );
                let l = dl.lambda(c, m);
                let lr = lambda_ref(d, m, c);
                assert!(
                    (l - lr).abs() <= 1e-12 * (1.0 + lr),
                    "Λ {d:?} m={m} θ={theta}: {l} vs {lr}"
                );
            }
            let got = Distribution::Beckmann.g1(c, m);
            let w = g1_walter(m, c);
            assert!(
                (got - w).abs() <= 5e-3 * got,
                "Walter m={m} θ={theta}: {got} vs {w}"
            );
        }
    }
}

#[test]
fn distributions_match_the_reference_forms() {
    // D alone over cos θh ∈ (0.0002, 1]: 1e-10 relative — tan²θh from the cosine
    // (1 − c²)/c² in both, exponent ≤ 700 amplifies rounding to ≤ 3e-13; GGX's two
    // algebraic forms differ by rounding of (1 − c²) near c = 1, where
    // tan² ≪ m² makes it negligible.
    for m in [1e-3, 0.05, 0.2, 0.5, 1.0] {
        for i in 1..=5000 {
            let c = i as f64 / 5000.0;
            if c.powi(4) < 1e-12 {
                continue;
            }
            let t2 = (1.0 - c * c) / (c * c);
            for (d, dl) in [
                (D::Beckmann, Distribution::Beckmann),
                (D::Ggx, Distribution::Ggx),
            ] {
                let got = dl.d(c, m);
                let want = d_ref(d, m, c, t2);
                if want < UNDERFLOW && got < UNDERFLOW {
                    continue;
                }
                assert!(
                    (got - want).abs() <= 1e-10 * want,
                    "{d:?} m={m} c={c}: {got:e} vs {want:e}"
                );
            }
        }
    }
}
