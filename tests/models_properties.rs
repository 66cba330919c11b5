//! Properties of every model and option combination: reciprocity,
//! non-negativity and finiteness (random directions and DESIGN §9's extremes),
//! and batched evaluation equal to per-call evaluation.
//!
//! The proptest runner is seeded (deterministic across runs unless
//! PROPTEST_RNG_SEED is set), writes no regression files, and runs 256 cases
//! per property.

use brdfkit::brdf::DirectionPairs;
use brdfkit::geometry::spherical_to_dir_horizon;
use brdfkit::{Brdf, Material};
use glam::DVec3;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};
use std::f64::consts::{FRAC_PI_2, PI, TAU};

/// 256 cases, no regression files, and a fixed seed unless PROPTEST_RNG_SEED
/// is set (to explore other cases: `PROPTEST_RNG_SEED=7 cargo test …`).
fn config() -> Config {
    let base = Config::default();
    let rng_seed = match base.rng_seed {
        RngSeed::Random => RngSeed::Fixed(20_240_613),
        seed => seed,
    };
    Config {
        cases: 256,
        failure_persistence: None,
        rng_seed,
        ..base
    }
}

/// |a − b| ≤ tol·max(|a|, |b|); equal values (including 0 = 0) pass.
fn close(a: f64, b: f64, tol: f64) -> bool {
    a == b || (a - b).abs() <= tol * a.abs().max(b.abs())
}

/// Batched equals per-call: 1e-12 relative, or both below 1e-290 in absolute
/// difference. The batched Phong loop raises c^f with the vectorisable
/// `fastmath::pow01`, whose exp flushes results below e^−708 ≈ 3e-308 to 0 where
/// `f64::exp` returns a subnormal (src/fastmath.rs documents this); times
/// ρs·N(f) ≤ (1e8 + 8)/(8π) ≈ 4e6 that is an absolute difference ≤ 1.2e-301.
/// Above that the two exp/ln differ by ≤ 2e-16 relative, amplified by the
/// exponent |f ln c| ≤ 708 to ≤ 1.5e-13.
fn batch_close(batch: f64, per_call: f64) -> bool {
    close(batch, per_call, 1e-12) || (batch - per_call).abs() <= 1e-290
}

// ------------------------------------------------------------------ models

/// A model as its command-line name and parameter list, so every case also
/// goes through `Material::from_args`.
#[derive(Debug, Clone)]
struct Spec {
    model: &'static str,
    params: String,
}

impl Spec {
    fn build(&self) -> Material {
        Material::from_args(self.model, &self.params)
            .unwrap_or_else(|e| panic!("{} {}: {e}", self.model, self.params))
    }
}

/// A value in [lo, hi], uniform in log.
fn log_uniform(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    (lo.ln()..=hi.ln()).prop_map(move |x| x.exp().clamp(lo, hi))
}

/// A coefficient in [0, 1]: mostly uniform, sometimes exactly 0 or 1.
fn unit() -> impl Strategy<Value = f64> {
    prop_oneof![8 => 0.0..=1.0f64, 1 => Just(0.0), 1 => Just(1.0)]
}

/// A spectral coefficient in [0, 1], constant or RGB, as a parameter value.
fn coefficient() -> impl Strategy<Value = String> {
    prop_oneof![
        3 => unit().prop_map(|v| format!("{v}")),
        1 => (unit(), unit(), unit()).prop_map(|(r, g, b)| format!("{r}:{g}:{b}")),
    ]
}

fn lambert() -> impl Strategy<Value = Spec> {
    coefficient().prop_map(|rd| Spec {
        model: "lambert",
        params: format!("rho_d={rd}"),
    })
}

fn phong() -> impl Strategy<Value = Spec> {
    (
        coefficient(),
        coefficient(),
        prop_oneof![3 => log_uniform(1.0, 1e8), 1 => Just(1.0), 1 => Just(1e8)],
        prop_oneof![Just("mirror"), Just("halfway")],
        prop_oneof![Just("energy"), Just("none")],
    )
        .prop_map(|(rd, rs, f, lobe, norm)| Spec {
            model: "phong",
            params: format!("rho_d={rd},rho_s={rs},f={f},lobe={lobe},norm={norm}"),
        })
}

fn fresnel() -> impl Strategy<Value = String> {
    prop_oneof![
        unit().prop_map(|f0| format!("fresnel=schlick,f0={f0}")),
        log_uniform(1e-6, 1e3).prop_map(|eta| format!("fresnel=dielectric,eta={eta}")),
        // η ≥ 1e-2 for conductors: below, the library's closed form loses
        // ≈ 2e-16/η relative to cancellation (models_reference.rs,
        // `conductor_fresnel_is_accurate_for_tiny_eta`, ignored as a bug), which
        // breaks 1e-12 reciprocity through the ulp-level cos θd difference.
        (
            log_uniform(1e-2, 1e3),
            prop_oneof![Just(0.0), log_uniform(1e-3, 1e3)]
        )
            .prop_map(|(eta, k)| format!("fresnel=conductor,eta={eta},k={k}")),
    ]
}

fn cook_torrance() -> impl Strategy<Value = Spec> {
    (
        coefficient(),
        coefficient(),
        prop_oneof![3 => log_uniform(1e-4, 10.0), 1 => Just(1e-4), 1 => Just(10.0)],
        prop_oneof![Just("beckmann"), Just("ggx")],
        prop_oneof![Just("vcavity"), Just("smith"), Just("smith-correlated")],
        fresnel(),
    )
        .prop_map(|(rd, rs, m, d, g, fr)| Spec {
            model: "cook-torrance",
            params: format!("rho_d={rd},rho_s={rs},m={m},d={d},g={g},{fr}"),
        })
}

fn any_model() -> impl Strategy<Value = Spec> {
    prop_oneof![1 => lambert(), 2 => phong(), 4 => cook_torrance()]
}

/// λ in each RGB band and between (RGB coefficients follow the band mapping).
fn wavelength() -> impl Strategy<Value = f64> {
    prop_oneof![Just(465.0), Just(550.0), Just(610.0), 380.0..780.0f64]
}

/// (θ, φ) strictly above the horizon.
fn upper() -> impl Strategy<Value = (f64, f64)> {
    (0.0..FRAC_PI_2, 0.0..TAU)
}

/// (θ, φ) anywhere in θ ∈ [0, π], with the horizon and grazing angles often.
fn anywhere() -> impl Strategy<Value = (f64, f64)> {
    let theta = prop_oneof![
        6 => 0.0..=PI,
        1 => Just(0.0),
        1 => Just(FRAC_PI_2 - 1e-9),
        1 => Just(FRAC_PI_2),
        1 => Just(PI),
    ];
    (theta, 0.0..TAU)
}

// ------------------------------------------------------------------ properties

/// ((θi, φi), (θv, φv)).
type AnglePair = ((f64, f64), (f64, f64));

proptest! {
    #![proptest_config(config())]

    /// R(ωi, ωv) = R(ωv, ωi) to 1e-12 relative. The half vector and every
    /// symmetric product are bit-identical under the swap; only ωv·h versus
    /// ωi·h (cos θd) differ, by a few ulp, which moves F and the V-cavity G by
    /// ≤ 1e-14 relative (Schlick's relative slope is ≤ 5/(1 − cos θd), large
    /// only where F0 = 0 and θd → 0 — a set random parameters do not hit).
    #[test]
    fn reciprocity(spec in any_model(), (ti, pi) in upper(), (tv, pv) in upper(), lambda in wavelength()) {
        let m = spec.build();
        let a = m.eval(lambda, pi, ti, pv, tv);
        let b = m.eval(lambda, pv, tv, pi, ti);
        prop_assert!(close(a, b, 1e-12), "{spec:?}: R(i,v) = {a:e}, R(v,i) = {b:e}");
        let (wi, wv) = (spherical_to_dir_horizon(ti, pi), spherical_to_dir_horizon(tv, pv));
        let c = m.eval_dir(lambda, wv, wi);
        prop_assert!(close(a, c, 1e-12), "{spec:?}: eval {a:e}, eval_dir swapped {c:e}");
    }

    /// R is finite and ≥ 0 everywhere, and exactly 0 when either direction is
    /// on or below the horizon (θ ≥ π/2).
    #[test]
    fn finite_non_negative_and_zero_below_the_horizon(
        spec in any_model(), (ti, pi) in anywhere(), (tv, pv) in anywhere(), lambda in wavelength()
    ) {
        let m = spec.build();
        let r = m.eval(lambda, pi, ti, pv, tv);
        prop_assert!(r.is_finite() && r >= 0.0, "{spec:?} θi={ti} θv={tv}: {r}");
        if ti >= FRAC_PI_2 || tv >= FRAC_PI_2 {
            prop_assert_eq!(r, 0.0, "{:?} θi={} θv={}", spec, ti, tv);
        }
    }

    /// `eval_batch` equals `eval_dir` pair by pair (1e-12 relative, see
    /// `batch_close`), on batches mixing random, grazing and below-horizon
    /// pairs, and on a sub-slice.
    #[test]
    fn batch_equals_per_call(
        spec in any_model(),
        dirs in prop::collection::vec((anywhere(), anywhere()), 1..64),
        lambda in wavelength(),
    ) {
        let m = spec.build();
        let mut pairs = DirectionPairs::default();
        for ((ti, pi), (tv, pv)) in &dirs {
            pairs.push(spherical_to_dir_horizon(*ti, *pi), spherical_to_dir_horizon(*tv, *pv));
        }
        let mut out = vec![f64::NAN; pairs.len()];
        m.eval_batch(lambda, pairs.as_ref(), &mut out);
        for (k, o) in out.iter().enumerate() {
            let s = m.eval_dir(lambda, pairs.wi(k), pairs.wv(k));
            prop_assert!(batch_close(*o, s), "{spec:?} pair {k}: batch {o:e}, per call {s:e}");
        }
        // A sub-slice evaluates the same pairs.
        let lo = pairs.len() / 2;
        let mut part = vec![f64::NAN; pairs.len() - lo];
        m.eval_batch(lambda, pairs.slice(lo..pairs.len()), &mut part);
        for (k, o) in part.iter().enumerate() {
            prop_assert!(close(*o, out[lo + k], 1e-12), "{spec:?} slice pair {k}");
        }
        // The angle-column constructor builds the same directions.
        let cols = |f: fn(&AnglePair) -> f64| dirs.iter().map(f).collect::<Vec<_>>();
        let from = DirectionPairs::from_angles(
            &cols(|d| d.0 .0), &cols(|d| d.0 .1), &cols(|d| d.1 .0), &cols(|d| d.1 .1),
        );
        prop_assert_eq!(&from, &pairs);
    }
}

// ------------------------------------------------------------------ extremes

/// DESIGN §9's parameter extremes for every model and option.
fn extreme_specs() -> Vec<Spec> {
    let mut v = Vec::new();
    for rd in [0.0, 1.0] {
        v.push(Spec {
            model: "lambert",
            params: format!("rho_d={rd}"),
        });
        for rs in [0.0, 1.0] {
            for f in [1.0, 1e4, 1e6, 1e8] {
                for lobe in ["mirror", "halfway"] {
                    for norm in ["energy", "none"] {
                        v.push(Spec {
                            model: "phong",
                            params: format!("rho_d={rd},rho_s={rs},f={f},lobe={lobe},norm={norm}"),
                        });
                    }
                }
            }
            let fresnels = [
                "fresnel=schlick,f0=0".to_string(),
                "fresnel=schlick,f0=1".to_string(),
                "fresnel=dielectric,eta=0.000001".to_string(),
                "fresnel=dielectric,eta=1".to_string(),
                "fresnel=dielectric,eta=1.5".to_string(),
                "fresnel=dielectric,eta=1000".to_string(),
                "fresnel=conductor,eta=0.000001,k=0".to_string(),
                "fresnel=conductor,eta=0.000001,k=1000".to_string(),
                "fresnel=conductor,eta=1000,k=1000".to_string(),
                "fresnel=conductor,eta=0.2,k=3".to_string(),
            ];
            for m in [1e-4, 1e-3, 0.01, 0.1, 1.0, 10.0] {
                for d in ["beckmann", "ggx"] {
                    for g in ["vcavity", "smith", "smith-correlated"] {
                        for fr in &fresnels {
                            v.push(Spec {
                                model: "cook-torrance",
                                params: format!("rho_d={rd},rho_s={rs},m={m},d={d},g={g},{fr}"),
                            });
                        }
                    }
                }
            }
        }
    }
    v
}

/// Extreme direction pairs (θi, φi, θv, φv): θ from 0 through grazing
/// (π/2 − 1e-6, π/2 − 1e-9) to exactly π/2 and beyond, for either direction,
/// in the mirror plane (Δφ = π), retro (Δφ = 0) and off-plane (Δφ = π/2).
fn extreme_angles() -> Vec<(f64, f64, f64, f64)> {
    let thetas = [
        0.0,
        1e-9,
        0.3,
        PI / 4.0,
        1.2,
        FRAC_PI_2 - 1e-6,
        FRAC_PI_2 - 1e-9,
        FRAC_PI_2,
        FRAC_PI_2 + 1e-9,
        2.0,
        PI,
    ];
    let mut v = Vec::new();
    for &ti in &thetas {
        for &tv in &thetas {
            for dphi in [0.0, FRAC_PI_2, PI] {
                v.push((ti, 0.7, tv, 0.7 + dphi));
            }
        }
    }
    v
}

/// Exact configurations as vectors: ωi = ωv = n, and exact mirror pairs
/// ωv = (−x, −y, z) down to grazing.
fn exact_pairs() -> Vec<(DVec3, DVec3)> {
    let mut v = vec![(DVec3::Z, DVec3::Z)];
    for t in [1e-9, 0.5, 1.0, 1.5, FRAC_PI_2 - 1e-6, FRAC_PI_2 - 1e-9] {
        let (s, c) = f64::sin_cos(t);
        let wi = DVec3::new(s * 0.6, s * 0.8, c);
        v.push((wi, DVec3::new(-wi.x, -wi.y, wi.z)));
        v.push((wi, wi));
    }
    v
}

#[test]
fn extremes_are_finite_non_negative_and_batched_alike() {
    let angles = extreme_angles();
    let mut pairs = DirectionPairs::default();
    for &(ti, pi, tv, pv) in &angles {
        pairs.push(
            spherical_to_dir_horizon(ti, pi),
            spherical_to_dir_horizon(tv, pv),
        );
    }
    for (wi, wv) in exact_pairs() {
        pairs.push(wi, wv);
    }
    let specs = extreme_specs();
    assert!(specs.len() > 1000);
    let mut out = vec![0.0; pairs.len()];
    for spec in &specs {
        let m = spec.build();
        for &(ti, pi, tv, pv) in &angles {
            let r = m.eval(550.0, pi, ti, pv, tv);
            assert!(
                r.is_finite() && r >= 0.0,
                "{spec:?} θi={ti} φi={pi} θv={tv} φv={pv}: {r}"
            );
            if ti >= FRAC_PI_2 || tv >= FRAC_PI_2 {
                assert_eq!(r, 0.0, "{spec:?} θi={ti} θv={tv}");
            }
        }
        m.eval_batch(550.0, pairs.as_ref(), &mut out);
        for (k, o) in out.iter().enumerate() {
            let s = m.eval_dir(550.0, pairs.wi(k), pairs.wv(k));
            assert!(
                s.is_finite() && s >= 0.0,
                "{spec:?} {} {}: {s}",
                pairs.wi(k),
                pairs.wv(k)
            );
            assert!(
                batch_close(*o, s),
                "{spec:?} pair {k}: batch {o:e}, per call {s:e}"
            );
        }
    }
}

#[test]
fn extremes_at_normal_incidence_have_their_closed_form() {
    // ωi = ωv = n, where every model has a closed form (h = r = n, θd = 0):
    // Phong ρd/π + ρs N(f) (N = (f+2)/(2π), (f+8)/(8π) or 1), Cook–Torrance
    // ρd/π + ρs F(1)/(4π m²) with G = 1 — including f = 1e8 and m = 1e-4
    // (D = 1/(π·1e-8)). Tolerance 1e-12 relative: the same formulas.
    for f in [1.0, 1e4, 1e6, 1e8] {
        for (lobe, norm, n) in [
            ("mirror", "energy", (f + 2.0) / (2.0 * PI)),
            ("halfway", "energy", (f + 8.0) / (8.0 * PI)),
            ("mirror", "none", 1.0),
            ("halfway", "none", 1.0),
        ] {
            let m = Material::from_args(
                "phong",
                &format!("rho_d=0.3,rho_s=0.7,f={f},lobe={lobe},norm={norm}"),
            )
            .unwrap();
            let r = m.eval_dir(550.0, DVec3::Z, DVec3::Z);
            assert!(
                close(r, 0.3 / PI + 0.7 * n, 1e-12),
                "phong {f} {lobe} {norm}: {r}"
            );
        }
    }
    for m in [1e-4, 1e-3, 0.01, 0.1, 1.0, 10.0] {
        for d in ["beckmann", "ggx"] {
            for g in ["vcavity", "smith", "smith-correlated"] {
                for (fr, f) in [
                    ("fresnel=schlick,f0=0", 0.0),
                    ("fresnel=schlick,f0=1", 1.0),
                    ("fresnel=dielectric,eta=1.5", 0.04),
                ] {
                    let mat = Material::from_args(
                        "cook-torrance",
                        &format!("rho_d=0.3,rho_s=0.7,m={m},d={d},g={g},{fr}"),
                    )
                    .unwrap();
                    let r = mat.eval(550.0, 0.0, 0.0, 0.0, 0.0);
                    let want = 0.3 / PI + 0.7 * f / (4.0 * PI * m * m);
                    assert!(
                        close(r, want, 1e-12),
                        "m={m} {d} {g} {fr}: {r:e} vs {want:e}"
                    );
                }
            }
        }
    }
}

/// In vector form a direction may be barely above the horizon, with z far
/// below what an angle can express (θ just below π/2 in f64 gives z ≥ 6e-17).
/// Exact mirror pair at grazing, ωi = (√(1 − z²), 0, z), ωv = (−√(1 − z²), 0, z),
/// Cook–Torrance ρs = 1, F0 = 1, m = 0.2, separable Smith: h = n,
/// D = 1/(π m²), G1(z) ≈ 2√π z/m (Beckmann) or 2z/m (GGX), so
/// R = D·G1²/(4z²) → 1/m⁴ = 625 (Beckmann) and 1/(π m⁴) = 198.94 (GGX), a
/// finite limit the library reaches at z = 1e-9 … 1e-150. For z ≲ 1e-154 it
/// returns 0: tan²θ = (1 − c²)/c² overflows to +inf (src/microfacet.rs,
/// `Distribution::lambda`), so Λ = +inf and G1 = 0; below z ≈ 1e-162 also
/// |ωi + ωv|² underflows in `CookTorrance::lobe` (h = hs/|hs| is NaN/inf, D = 0).
#[test]
fn smith_vector_form_keeps_its_grazing_limit() {
    for d in ["beckmann", "ggx"] {
        let m = Material::from_args(
            "cook-torrance",
            &format!("rho_d=0,rho_s=1,m=0.2,d={d},g=smith,f0=1"),
        )
        .unwrap();
        let at = |z: f64| {
            let x = (1.0 - z * z).sqrt();
            m.eval_dir(550.0, DVec3::new(x, 0.0, z), DVec3::new(-x, 0.0, z))
        };
        // The limit is reached to O(z): 1e-9 relative between z = 1e-100 and below.
        let limit = at(1e-100);
        assert!(limit > 100.0, "{d}: {limit}");
        for z in [1e-140f64, 1e-155, 1e-160, 1e-170, 1e-300] {
            let r = at(z);
            assert!(close(r, limit, 1e-9), "{d} z={z:e}: {r:e}, limit {limit:e}");
        }
    }
}

/// The same pairs with the V-cavity G (= 1 at the mirror): R = F·D/(4z²)
/// really diverges, and exceeds f64 for z ≲ 1e-154; the library returns +inf
/// there (src/models/cook_torrance.rs, `CookTorrance::lobe`,
/// `fr.eval(v_h) * d * g / (4.0 * wi.z * wv.z)`), then 0 below z ≈ 1e-162
/// (|ωi + ωv|² underflows). The trait promises "finite for every input"; only a
/// floor on the cosines or a clamp of the result can keep that promise.
#[test]
fn vcavity_vector_form_is_finite_for_tiny_positive_z() {
    let m = Material::from_args("cook-torrance", "rho_d=0,rho_s=1,m=0.2,g=vcavity,f0=1").unwrap();
    for z in [1e-140f64, 1e-155, 1e-160] {
        let x = (1.0 - z * z).sqrt();
        let (wi, wv) = (DVec3::new(x, 0.0, z), DVec3::new(-x, 0.0, z));
        let r = m.eval_dir(550.0, wi, wv);
        assert!(r.is_finite() && r >= 0.0, "z={z:e}: {r}");
        let mut out = [0.0];
        let mut p = DirectionPairs::default();
        p.push(wi, wv);
        m.eval_batch(550.0, p.as_ref(), &mut out);
        assert!(out[0].is_finite(), "batch z={z:e}: {}", out[0]);
    }
}
