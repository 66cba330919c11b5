//! Shared helpers of the tests of the field's model set (`tests/models_*.rs`):
//! the directional-albedo quadrature of `tests/models_energy.rs` (copied, so
//! each file stays independent of the others' changes), random pairs, the
//! generic property checks and the synthetic round trip.
#![allow(dead_code)]

use brdfkit::fit::{fit, synth, FitConfig, FitReport, ParamValue};
use brdfkit::models::ModelKind;
use brdfkit::{Brdf, DirectionPairs, Material};
use glam::DVec3;
use rand::{Rng, SeedableRng};
use std::f64::consts::{FRAC_PI_2, PI};

pub const LAMBDA: f64 = 550.0;
const ROUNDING: f64 = 1e-11;

/// Gauss–Legendre nodes and weights on [−1, 1] (Newton on Pn; |error| of the
/// nodes ≤ 1e-15).
pub fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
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
pub fn composite(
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
pub fn graded(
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
pub struct Resolution {
    /// Panels per α piece.
    pub panels: usize,
    /// Gauss–Legendre nodes in β.
    pub n_beta: usize,
}

pub const COARSE: Resolution = Resolution {
    panels: 8,
    n_beta: 32,
};
pub const FINE: Resolution = Resolution {
    panels: 16,
    n_beta: 64,
};

/// ∫ dα ∫ dβ f(α, β) over rings α ∈ [breaks[0], breaks[last]], each ring
/// restricted to its arc A(α) + B(α)·cos β > 0 (the part above the horizon),
/// with the substitution α = σ·sinh(u) graded on every piece between breaks.
pub fn ring_integral(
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
pub fn centred_integral(g: &dyn Fn(DVec3) -> f64, c: DVec3, sigma: f64, res: Resolution) -> f64 {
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
pub fn half_vector_integral(
    g: &dyn Fn(DVec3) -> f64,
    wi: DVec3,
    sigma: f64,
    res: Resolution,
) -> f64 {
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
pub fn albedo(b: &dyn Brdf, wi: DVec3, c: DVec3, sigma: f64) -> (f64, f64) {
    let g = |wv: DVec3| b.eval_dir(LAMBDA, wi, wv) * wv.z;
    let coarse = centred_integral(&g, c, sigma, COARSE);
    let fine = centred_integral(&g, c, sigma, FINE);
    (fine, (fine - coarse).abs() + ROUNDING * fine.abs().max(1.0))
}

/// The same over half vectors (for microfacet lobes, σ = m).
pub fn albedo_h(b: &dyn Brdf, wi: DVec3, sigma: f64) -> (f64, f64) {
    let g = |wv: DVec3| b.eval_dir(LAMBDA, wi, wv) * wv.z;
    let coarse = half_vector_integral(&g, wi, sigma, COARSE);
    let fine = half_vector_integral(&g, wi, sigma, FINE);
    (fine, (fine - coarse).abs() + ROUNDING * fine.abs().max(1.0))
}

pub fn dir(theta: f64, phi: f64) -> DVec3 {
    DVec3::new(
        theta.sin() * phi.cos(),
        theta.sin() * phi.sin(),
        theta.cos(),
    )
}

/// The mirror direction of ω about the normal.
pub fn mirror(w: DVec3) -> DVec3 {
    DVec3::new(-w.x, -w.y, w.z)
}

/// `n` seeded random pairs with θ up to 1.7 rad (some below the horizon).
pub fn random_pairs(seed: u64, n: usize) -> DirectionPairs {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut pairs = DirectionPairs::default();
    for _ in 0..n {
        let a = dir(rng.random_range(0.0..1.7), rng.random_range(0.0..6.3));
        let b = dir(rng.random_range(0.0..1.7), rng.random_range(0.0..6.3));
        pairs.push(a, b);
    }
    pairs
}

/// `eval_batch` equals `eval_dir` pair by pair.
pub fn check_batch(m: &Material) {
    let pairs = random_pairs(7, 3000);
    let mut out = vec![f64::NAN; pairs.len()];
    m.eval_batch(LAMBDA, pairs.as_ref(), &mut out);
    for (k, o) in out.iter().enumerate() {
        let s = m.eval_dir(LAMBDA, pairs.wi(k), pairs.wv(k));
        assert!(
            (o - s).abs() <= 1e-13 * s.abs().max(1e-300) || *o == s,
            "{m:?} pair {k}: batch {o} vs scalar {s}"
        );
    }
}

/// R(ωi, ωv) = R(ωv, ωi) over random pairs above the horizon.
pub fn check_reciprocal(m: &Material) {
    let pairs = random_pairs(11, 3000);
    let mut nonzero = 0;
    for k in 0..pairs.len() {
        let (a, b) = (pairs.wi(k), pairs.wv(k));
        let (x, y) = (m.eval_dir(LAMBDA, a, b), m.eval_dir(LAMBDA, b, a));
        assert!(
            (x - y).abs() <= 1e-12 * x.abs().max(y.abs()),
            "{m:?}: {x} vs {y} at {a} {b}"
        );
        if a.z > 0.0 && b.z > 0.0 && x > 0.0 {
            nonzero += 1;
        }
    }
    assert!(nonzero > 1000, "too few pairs above the horizon: {nonzero}");
    assert!(m.is_reciprocal());
}

/// DESIGN §9's extremes: finite and ≥ 0 at and near the horizon, at
/// ωi = ωv = n, in the mirror configuration; exactly 0 on and below the
/// horizon.
pub fn check_extremes(m: &Material) {
    let eps = [0.0, 1e-17, 1e-15, 1e-12, 1e-9, 1e-6, 1e-3];
    let mut thetas: Vec<f64> = eps.iter().map(|e| FRAC_PI_2 - e).collect();
    thetas.extend([0.0, 0.3, 1.0, 1.4]);
    for &ti in &thetas {
        for &tv in &thetas {
            for pv in [0.0, 0.5, PI - 1e-9, PI, 4.0] {
                let r = m.eval(LAMBDA, 0.0, ti, pv, tv);
                assert!(
                    r.is_finite() && r >= 0.0,
                    "{m:?}: R({ti}, {tv}, φv {pv}) = {r}"
                );
            }
        }
    }
    // vector form: directions with tiny z
    for z in [1e-300_f64, 1e-200, 1e-40, 1e-20] {
        let a = DVec3::new((1.0 - z * z).sqrt(), 0.0, z);
        for b in [a, mirror(a), DVec3::new(-a.x, 0.0, z), DVec3::Z] {
            let r = m.eval_dir(LAMBDA, a, b);
            assert!(r.is_finite() && r >= 0.0, "{m:?}: R({a}, {b}) = {r}");
        }
    }
    // on and below the horizon: exactly 0
    for (ti, tv) in [
        (FRAC_PI_2, 0.3),
        (0.3, FRAC_PI_2),
        (2.0, 0.3),
        (0.3, 3.0),
        (PI, PI),
    ] {
        assert_eq!(m.eval(LAMBDA, 0.0, ti, PI, tv), 0.0, "{m:?} at {ti} {tv}");
    }
    assert_eq!(m.eval_dir(LAMBDA, DVec3::new(1.0, 0.0, 0.0), DVec3::Z), 0.0);
    assert_eq!(
        m.eval_dir(LAMBDA, DVec3::Z, DVec3::new(0.0, 0.6, -0.8)),
        0.0
    );
}

/// A report's value of `k` (the first channel of a per-channel value).
pub fn num(r: &FitReport, k: &str) -> f64 {
    match &r.params[k] {
        ParamValue::Number(x) => *x,
        ParamValue::Channels(v) => v[0],
        ParamValue::Word(w) => panic!("{k} is {w}"),
    }
}

/// A noiseless uniform table of `truth` (fixed seed), fitted with `config`;
/// every `(name, value)` of `expect` must come back to 1e-6 relative
/// (values of magnitude < 1: 1e-6 absolute).
pub fn round_trip(
    truth: &Material,
    kind: ModelKind,
    samples: usize,
    config: &FitConfig,
    expect: &[(&str, f64)],
) -> FitReport {
    let s = synth::synthesize(
        truth,
        &synth::SynthConfig {
            samples,
            seed: 20_251_215,
            ..Default::default()
        },
    )
    .unwrap();
    let r = fit(&s, kind, config).unwrap();
    for &(k, want) in expect {
        let got = num(&r, k);
        assert!(
            (got - want).abs() <= 1e-6 * want.abs().max(1.0),
            "{kind} {k}: {got} vs {want}; {:?}",
            r.params
        );
    }
    // the report's prediction is the material's eval
    let e = brdfkit::fit::errors(&r.material, &s, config.metric);
    assert!(
        (r.error.metric_rmse - e.metric_rmse).abs() <= 1e-9 * e.metric_rmse.max(1e-300)
            || e.metric_rmse < 1e-14,
        "{kind}: report {} vs eval {}",
        r.error.metric_rmse,
        e.metric_rmse
    );
    r
}

/// Lobe albedo (ρs = 1, ρd = 0) over half vectors at θi (degrees), with its
/// error bound.
pub fn lobe_albedo_h(m: &Material, theta_i_deg: f64, sigma: f64) -> (f64, f64) {
    let wi = dir(theta_i_deg.to_radians(), 0.0);
    albedo_h(m.as_brdf(), wi, sigma)
}

/// Checks a stated albedo table: each value to its 4 decimals, each error
/// bound below `max_err`. Prints the values (for the doc comment).
pub fn check_albedo_table(
    label: &str,
    max_err: f64,
    rows: &[(f64, f64)],
    f: impl Fn(f64) -> (f64, f64),
) {
    let got: Vec<(f64, f64)> = rows.iter().map(|&(t, _)| f(t)).collect();
    for (&(t, _), (a, err)) in rows.iter().zip(&got) {
        println!("{label}: θi = {t}°: albedo {a:.6} ± {err:.1e}");
    }
    for (&(t, want), &(a, err)) in rows.iter().zip(&got) {
        assert!(err < max_err, "{label} at {t}°: error bound {err}");
        assert!(
            (a - want).abs() <= 5e-5 + err,
            "{label} at {t}°: {a} vs stated {want}"
        );
    }
}

/// [`albedo_h`] at two given resolutions (for lobes with a kink inside the
/// domain, such as Ashikhmin–Shirley's max(cos θi, cos θv)).
pub fn albedo_h_at(
    b: &dyn Brdf,
    wi: DVec3,
    sigma: f64,
    coarse: Resolution,
    fine: Resolution,
) -> (f64, f64) {
    let g = |wv: DVec3| b.eval_dir(LAMBDA, wi, wv) * wv.z;
    let c = half_vector_integral(&g, wi, sigma, coarse);
    let f = half_vector_integral(&g, wi, sigma, fine);
    (f, (f - c).abs() + ROUNDING * f.abs().max(1.0))
}

/// The material survives a JSON round trip and keeps its model name.
pub fn check_json(m: &Material) {
    let j = serde_json::to_string(m).unwrap();
    let back: Material = serde_json::from_str(&j).unwrap();
    assert_eq!(&back, m, "{j}");
    assert!(
        j.contains(&format!("\"model\":\"{}\"", m.kind().name())),
        "{j}"
    );
}
