//! Closed-form values of the core models at hand-picked configurations.
//!
//! Every expected value is worked out from the model's formula (DESIGN §4) with
//! the configuration's cosines written analytically (√3/2, √(2/5), …), then
//! evaluated in plain f64 arithmetic here. The library is always called through
//! `Brdf::eval(λ, φi, θi, φv, θv)` — in that argument order — so a swapped
//! argument order fails too (the azimuths used are > π/2, so read as polar
//! angles they would lie below the horizon and give 0).
//!
//! Tolerance: 1e-12 relative where the formula is the same. The inputs carry
//! rounding of a few ulp (≈ 4e-16) from sin/cos of the angles; the largest
//! amplification is the power f/cos α ≤ 200/0.25 = 800 of the Phong lobe
//! (≈ 3e-13), and, at the grazing mirror configuration, sin(π) = 1.22e-16 in the
//! azimuth π tilts h by 6e-8 rad: n·h = 1 − 1.9e-15, a relative effect of at most
//! f·1.9e-15 = 3.7e-13 (f ≤ 200) on Phong and tan²θh/m² ≤ 1.7e-13 (m ≥ 0.15)
//! on Beckmann/GGX. Both stay below 1e-12.

use brdfkit::fresnel::FresnelKind;
use brdfkit::models::{CookTorrance, Distribution, Lambert, Lobe, Masking, Norm, Phong};
use brdfkit::{Brdf, Material, Spectrum};
use glam::DVec3;
use std::f64::consts::{FRAC_PI_2, PI};

const LAMBDA: f64 = 550.0;
const TOL: f64 = 1e-12;

fn deg(d: f64) -> f64 {
    d.to_radians()
}

fn rel_err(got: f64, want: f64) -> f64 {
    if got == want {
        0.0
    } else {
        (got - want).abs() / want.abs().max(f64::MIN_POSITIVE)
    }
}

#[track_caller]
fn assert_rel(got: f64, want: f64, tol: f64, what: &str) {
    assert!(
        got.is_finite() && rel_err(got, want) <= tol,
        "{what}: got {got:e}, expected {want:e} (relative error {:e} > {tol:e})",
        rel_err(got, want)
    );
}

/// A configuration and its cosines, worked out by hand.
#[derive(Debug, Clone, Copy)]
struct Geo {
    name: &'static str,
    phi_i: f64,
    theta_i: f64,
    phi_v: f64,
    theta_v: f64,
    /// cos θi, cos θv.
    ci: f64,
    cv: f64,
    /// r̂·v̂ before clamping (r the mirror direction of ωi).
    r_dot_v: f64,
    /// cos θh = n̂·ĥ and cos θd = ωi·ĥ.
    ch: f64,
    cd: f64,
}

/// θ = π/2 − 1e-9 (its cosine ≈ 1e-9, computed the way the library does).
fn grazing() -> f64 {
    FRAC_PI_2 - 1e-9
}

fn geometries() -> Vec<Geo> {
    let s3 = 3f64.sqrt();
    let eps = grazing().cos();
    vec![
        // ωi = ωv = n: r = n, h = n; every cosine is 1.
        Geo {
            name: "normal incidence, ωi = ωv = n",
            phi_i: 0.0,
            theta_i: 0.0,
            phi_v: 0.0,
            theta_v: 0.0,
            ci: 1.0,
            cv: 1.0,
            r_dot_v: 1.0,
            ch: 1.0,
            cd: 1.0,
        },
        // Light at the normal, viewer at 60°: r = n, r·v = cos 60° = 1/2;
        // h bisects n and v: θh = 30°, cos θh = √3/2; θd = 30°.
        Geo {
            name: "light at normal, viewer at 60°",
            phi_i: 0.0,
            theta_i: 0.0,
            phi_v: 2.2,
            theta_v: deg(60.0),
            ci: 1.0,
            cv: 0.5,
            r_dot_v: 0.5,
            ch: s3 / 2.0,
            cd: s3 / 2.0,
        },
        // Exact mirror at 60°/60° (φv = φi + π): r = v, h = n, θd = 60°.
        Geo {
            name: "exact mirror 60°/60°",
            phi_i: 2.4,
            theta_i: deg(60.0),
            phi_v: 2.4 + PI,
            theta_v: deg(60.0),
            ci: 0.5,
            cv: 0.5,
            r_dot_v: 1.0,
            ch: 1.0,
            cd: 0.5,
        },
        // In-plane off-specular 60°/30° (φv = φi + π): r at 60° on the viewer's
        // side, 30° from v: r·v = cos 30° = √3/2; h at (60° − 30°)/2 = 15°,
        // cos 15° = (√6 + √2)/4; θd = 60° − 15° = 45°, cos = √2/2.
        Geo {
            name: "in-plane off-specular 60°/30°",
            phi_i: 0.0,
            theta_i: deg(60.0),
            phi_v: PI,
            theta_v: deg(30.0),
            ci: 0.5,
            cv: s3 / 2.0,
            r_dot_v: s3 / 2.0,
            ch: (6f64.sqrt() + 2f64.sqrt()) / 4.0,
            cd: 2f64.sqrt() / 2.0,
        },
        // Off-plane 60°/60°, Δφ = 90°: r·v = cos²60° − sin²60°·cos 90° = 1/4;
        // ωi·ωv = 1/4, |ωi + ωv|² = 2 + 2/4 = 5/2: cos θh = (1/2 + 1/2)/√(5/2) = √(2/5),
        // cos θd = |ωi + ωv|/2 = √(5/8).
        Geo {
            name: "off-plane 60°/60°, Δφ = 90°",
            phi_i: 2.5,
            theta_i: deg(60.0),
            phi_v: 2.5 + FRAC_PI_2,
            theta_v: deg(60.0),
            ci: 0.5,
            cv: 0.5,
            r_dot_v: 0.25,
            ch: (2.0f64 / 5.0).sqrt(),
            cd: (5.0f64 / 8.0).sqrt(),
        },
        // Off-plane 60°/60°, Δφ = 120°: r·v = 1/4 + 3/4·1/2 = 5/8; ωi·ωv = 1/4 − 3/8 = −1/8,
        // |ωi + ωv|² = 7/4: cos θh = 1/√(7/4) = 2/√7, cos θd = √7/4.
        Geo {
            name: "off-plane 60°/60°, Δφ = 120°",
            phi_i: 1.9,
            theta_i: deg(60.0),
            phi_v: 1.9 + 2.0 * PI / 3.0,
            theta_v: deg(60.0),
            ci: 0.5,
            cv: 0.5,
            r_dot_v: 5.0 / 8.0,
            ch: 2.0 / 7f64.sqrt(),
            cd: 7f64.sqrt() / 4.0,
        },
        // Retro-reflection 60°/60° (ωv = ωi): r·v = 1/4 − 3/4 = −1/2 (no mirror lobe);
        // h = ωi: cos θh = 1/2, θd = 0.
        Geo {
            name: "retro-reflection 60°/60°",
            phi_i: 1.7,
            theta_i: deg(60.0),
            phi_v: 1.7,
            theta_v: deg(60.0),
            ci: 0.5,
            cv: 0.5,
            r_dot_v: -0.5,
            ch: 0.5,
            cd: 1.0,
        },
        // Grazing mirror, θ = π/2 − 1e-9 both: cos θ = ε ≈ 1e-9, r = v, h = n,
        // cos θd = ε.
        Geo {
            name: "grazing mirror θ = π/2 − 1e-9",
            phi_i: 0.0,
            theta_i: grazing(),
            phi_v: PI,
            theta_v: grazing(),
            ci: eps,
            cv: eps,
            r_dot_v: 1.0,
            ch: 1.0,
            cd: eps,
        },
        // Grazing light, viewer at the normal: r at the horizon, r·v = ε;
        // h bisects: θh = θd = θi/2.
        Geo {
            name: "grazing light θi = π/2 − 1e-9, viewer at normal",
            phi_i: 2.0,
            theta_i: grazing(),
            phi_v: 0.0,
            theta_v: 0.0,
            ci: eps,
            cv: 1.0,
            r_dot_v: eps,
            ch: (grazing() / 2.0).cos(),
            cd: (grazing() / 2.0).cos(),
        },
    ]
}

fn eval_at(b: &dyn Brdf, g: &Geo) -> f64 {
    b.eval(LAMBDA, g.phi_i, g.theta_i, g.phi_v, g.theta_v)
}

/// Directions that must give exactly 0: θ = π/2 exactly, θ > π/2, either side.
fn horizon_and_below() -> Vec<(f64, f64, f64, f64)> {
    let mut v = Vec::new();
    for t in [FRAC_PI_2, FRAC_PI_2 + 1e-9, 2.0, PI] {
        for other in [0.0, deg(60.0), grazing()] {
            v.push((0.3, t, 0.3 + PI, other));
            v.push((0.3, other, 0.3 + PI, t));
            v.push((0.3, t, 0.3, other));
        }
    }
    v
}

/// Back-facing unit vectors (z < 0), with an upper-hemisphere partner.
fn back_facing_pairs() -> Vec<(DVec3, DVec3)> {
    let up = DVec3::new(0.3, -0.2, 0.9).normalize();
    let down = DVec3::new(-0.3, 0.2, -0.9).normalize();
    let below_mirror = DVec3::new(-0.3, 0.2, -0.9).normalize();
    vec![
        (up, down),
        (down, up),
        (down, below_mirror),
        (up, -up),
        (DVec3::Z, -DVec3::Z),
        (-DVec3::Z, -DVec3::Z),
    ]
}

#[track_caller]
fn assert_zero_below_horizon(b: &dyn Brdf, what: &str) {
    for (pi, ti, pv, tv) in horizon_and_below() {
        let r = b.eval(LAMBDA, pi, ti, pv, tv);
        assert_eq!(r, 0.0, "{what}: θi = {ti}, θv = {tv} must give 0, got {r}");
    }
    for (wi, wv) in back_facing_pairs() {
        let r = b.eval_dir(LAMBDA, wi, wv);
        assert_eq!(
            r, 0.0,
            "{what}: back-facing {wi} / {wv} must give 0, got {r}"
        );
    }
}

// ---------------------------------------------------------------- Lambert

#[test]
fn lambert_is_rho_d_over_pi_everywhere_above_the_horizon() {
    // R = ρd/π, whatever the directions (ρd = 0.37: 0.117775…).
    for rho in [0.37, 0.0, 1.0] {
        let l = Lambert::new(rho.into()).unwrap();
        for g in geometries() {
            assert_rel(
                eval_at(&l, &g),
                rho / PI,
                TOL,
                &format!("lambert ρd={rho}, {}", g.name),
            );
        }
        assert_zero_below_horizon(&l, &format!("lambert ρd={rho}"));
    }
}

#[test]
fn lambert_rgb_follows_the_band_mapping() {
    // RGB ρd = (0.1, 0.5, 0.9): red for λ ≥ 580, green for 490 ≤ λ < 580, blue below.
    let l = Lambert::new(Spectrum::Rgb([0.1, 0.5, 0.9])).unwrap();
    for (lambda, want) in [
        (610.0, 0.1),
        (580.0, 0.1),
        (550.0, 0.5),
        (490.0, 0.5),
        (465.0, 0.9),
    ] {
        let r = l.eval(lambda, 0.0, 0.4, 1.0, 0.7);
        assert_rel(r, want / PI, TOL, &format!("RGB lambert at {lambda} nm"));
    }
}

// ---------------------------------------------------------------- Phong

fn phong_norm(lobe: Lobe, norm: Norm, f: f64) -> f64 {
    match (lobe, norm) {
        (_, Norm::None) => 1.0,
        (Lobe::Mirror, Norm::Energy) => (f + 2.0) / (2.0 * PI),
        (Lobe::Halfway, Norm::Energy) => (f + 8.0) / (8.0 * PI),
    }
}

/// R = ρd/π + ρs·N(f)·max(0, cos α)^f, cos α = r̂·v̂ (mirror) or n̂·ĥ (halfway).
fn phong_expected(rd: f64, rs: f64, f: f64, lobe: Lobe, norm: Norm, g: &Geo) -> f64 {
    let c = match lobe {
        Lobe::Mirror => g.r_dot_v,
        Lobe::Halfway => g.ch,
    };
    rd / PI + rs * phong_norm(lobe, norm, f) * c.max(0.0).powf(f)
}

#[test]
fn phong_all_four_variants_match_the_closed_form() {
    let (rd, rs) = (0.2, 0.6);
    for lobe in [Lobe::Mirror, Lobe::Halfway] {
        for norm in [Norm::Energy, Norm::None] {
            for f in [1.0, 7.5, 200.0] {
                let p = Phong::new(rd.into(), rs.into(), f, lobe, norm).unwrap();
                for g in geometries() {
                    let want = phong_expected(rd, rs, f, lobe, norm, &g);
                    let what = format!("phong {lobe:?}/{norm:?} f={f}, {}", g.name);
                    assert_rel(eval_at(&p, &g), want, TOL, &what);
                }
                assert_zero_below_horizon(&p, &format!("phong {lobe:?}/{norm:?} f={f}"));
            }
        }
    }
}

#[test]
fn phong_spot_values_worked_by_hand() {
    // A few values written out completely, as a check on the table above.
    // Mirror, energy, f = 10 at the exact mirror: 0.2/π + 0.6·12/(2π) = 3.8/π = 1.2095775…
    let p = Phong::new(0.2.into(), 0.6.into(), 10.0, Lobe::Mirror, Norm::Energy).unwrap();
    let t = deg(60.0);
    assert_rel(
        p.eval(LAMBDA, 0.4, t, 0.4 + PI, t),
        0.2 / PI + 0.6 * 12.0 / (2.0 * PI),
        TOL,
        "mirror peak",
    );
    // Off-plane Δφ = 120°: (5/8)^10 = 9765625/1073741824.
    let want = 0.2 / PI + 0.6 * 12.0 / (2.0 * PI) * (9_765_625.0 / 1_073_741_824.0);
    assert_rel(
        p.eval(LAMBDA, 1.9, t, 1.9 + 2.0 * PI / 3.0, t),
        want,
        TOL,
        "mirror Δφ=120°",
    );
    // Halfway, none, f = 4, light at normal, viewer at 60°: (√3/2)^4 = 9/16.
    let q = Phong::new(0.0.into(), 1.0.into(), 4.0, Lobe::Halfway, Norm::None).unwrap();
    assert_rel(
        q.eval(LAMBDA, 0.0, 0.0, 2.2, t),
        9.0 / 16.0,
        TOL,
        "halfway (√3/2)^4",
    );
    // Halfway, energy, f = 2, off-plane Δφ = 90°: (10/(8π))·(2/5) = 1/(2π).
    let q = Phong::new(0.0.into(), 1.0.into(), 2.0, Lobe::Halfway, Norm::Energy).unwrap();
    assert_rel(
        q.eval(LAMBDA, 2.5, t, 2.5 + FRAC_PI_2, t),
        1.0 / (2.0 * PI),
        TOL,
        "halfway Δφ=90°",
    );
    // The same model built from the command-line parameters.
    let m = Material::from_args("phong", "rho_d=0,rho_s=1,f=2,lobe=halfway,norm=energy").unwrap();
    assert_rel(
        m.eval(LAMBDA, 2.5, t, 2.5 + FRAC_PI_2, t),
        1.0 / (2.0 * PI),
        TOL,
        "from_args",
    );
    let m =
        Material::from_args("phong", "rho_d=0.3,rho_s=0.5,f=50,lobe=halfway,norm=none").unwrap();
    assert_rel(
        m.eval(LAMBDA, 0.0, 0.0, 0.0, 0.0),
        0.3 / PI + 0.5,
        TOL,
        "from_args none",
    );
}

#[test]
fn phong_sharp_lobe_at_the_exact_mirror() {
    // f = 1e6 (measured chrome) and 1e8 (the maximum): the peak is ρs (f+2)/(2π),
    // finite; the exact mirror cosine is 1 up to 1 ulp, so (1 − 1.1e-16)^f differs
    // from 1 by at most f·1.1e-16 (1.1e-10 at f = 1e6, 1.1e-8 at 1e8): tolerance
    // 2·f·1.1e-16.
    for f in [1e4, 1e6, 1e8] {
        let p = Phong::new(0.0.into(), 1.0.into(), f, Lobe::Mirror, Norm::Energy).unwrap();
        let wi = DVec3::new(0.6, 0.0, 0.8);
        let wv = DVec3::new(-0.6, 0.0, 0.8);
        let r = p.eval_dir(LAMBDA, wi, wv);
        assert_rel(
            r,
            (f + 2.0) / (2.0 * PI),
            2.0 * f * 1.1e-16,
            &format!("peak f={f}"),
        );
        // 1° off the mirror, cos^f = exp(f ln cos 1°) = exp(−1.52) at f = 1e4, exp(−152.3)
        // at 1e6, exactly 0 (underflow) at 1e8. The cosine carries ≈ 2e-16 of rounding,
        // amplified by f: ≤ 2e-10 relative at f = 1e6; tolerance 1e-6.
        let want = (f + 2.0) / (2.0 * PI) * (f * deg(1.0).cos().ln()).exp();
        let t = 0.6f64.atan2(0.8);
        let r = p.eval(LAMBDA, 0.0, t, PI, t + deg(1.0));
        assert!(r.is_finite() && r >= 0.0);
        assert!(
            (r - want).abs() <= 1e-6 * want + 1e-300,
            "1° off, f={f}: {r:e} vs {want:e}"
        );
    }
}

// ---------------------------------------------------------------- Cook–Torrance

#[derive(Debug, Clone, Copy)]
enum Fr {
    Schlick(f64),
    Dielectric(f64),
    Conductor(f64, f64),
}

/// Schlick: F0 + (1 − F0)(1 − c)^5.
fn schlick(f0: f64, c: f64) -> f64 {
    f0 + (1.0 - f0) * (1.0 - c).powi(5)
}

/// Exact unpolarised dielectric (Snell + Fresnel): sin θt = sin θ/η,
/// rs = (c − η ct)/(c + η ct), rp = (η c − ct)/(η c + ct), F = (rs² + rp²)/2.
fn dielectric(eta: f64, c: f64) -> f64 {
    let s2t = (1.0 - c * c) / (eta * eta);
    if s2t >= 1.0 {
        return 1.0;
    }
    let ct = (1.0 - s2t).sqrt();
    let rs = (c - eta * ct) / (c + eta * ct);
    let rp = (eta * c - ct) / (eta * c + ct);
    0.5 * (rs * rs + rp * rp)
}

/// Exact unpolarised conductor in the textbook a, b form (Born & Wolf; Cook &
/// Torrance 1982 appendix): a² + b² = √((η² − k² − sin²)² + 4η²k²),
/// a² = (a² + b² + η² − k² − sin²)/2,
/// Rs = (a² + b² − 2a cos + cos²)/(a² + b² + 2a cos + cos²),
/// Rp = Rs·(a² + b² − 2a sin tan + sin² tan²)/(a² + b² + 2a sin tan + sin² tan²).
fn conductor(eta: f64, k: f64, c: f64) -> f64 {
    let s2 = 1.0 - c * c;
    let t0 = eta * eta - k * k - s2;
    let ab = (t0 * t0 + 4.0 * eta * eta * k * k).sqrt();
    let a = (0.5 * (ab + t0)).sqrt();
    let rs = (ab - 2.0 * a * c + c * c) / (ab + 2.0 * a * c + c * c);
    let st = s2 / c; // sin θ · tan θ
    let rp = rs * (ab - 2.0 * a * st + st * st) / (ab + 2.0 * a * st + st * st);
    0.5 * (rs + rp)
}

impl Fr {
    fn eval(self, c: f64) -> f64 {
        match self {
            Fr::Schlick(f0) => schlick(f0, c),
            Fr::Dielectric(eta) => dielectric(eta, c),
            Fr::Conductor(eta, k) => conductor(eta, k, c),
        }
    }
}

fn tan2(c: f64) -> f64 {
    (1.0 - c * c) / (c * c)
}

/// Smith Λ: Beckmann (erf(a) − 1)/2 + exp(−a²)/(2a√π), a = 1/(m tan θ);
/// GGX (√(1 + m² tan²θ) − 1)/2. Λ = 0 at normal incidence.
fn lambda(d: Distribution, m: f64, c: f64) -> f64 {
    if c >= 1.0 {
        return 0.0;
    }
    let t2 = tan2(c);
    match d {
        Distribution::Beckmann => {
            let a = 1.0 / (m * t2.sqrt());
            0.5 * (libm::erf(a) - 1.0) + (-a * a).exp() / (2.0 * a * PI.sqrt())
        }
        Distribution::Ggx => 0.5 * ((1.0 + m * m * t2).sqrt() - 1.0),
    }
}

#[derive(Debug, Clone, Copy)]
struct Ct {
    rd: f64,
    rs: f64,
    m: f64,
    d: Distribution,
    g: Masking,
    fr: Fr,
}

impl Ct {
    fn build(&self) -> CookTorrance {
        let b = CookTorrance::builder(self.rd.into(), self.rs.into(), self.m)
            .distribution(self.d)
            .masking(self.g);
        match self.fr {
            Fr::Schlick(f0) => b.schlick(f0.into()),
            Fr::Dielectric(eta) => b.dielectric(eta.into()),
            Fr::Conductor(eta, k) => b.conductor(eta.into(), k.into()),
        }
        .unwrap()
    }

    /// R = ρd/π + ρs·F(cos θd)·D(θh)·G/(4 cos θi cos θv).
    fn expected(&self, g: &Geo) -> f64 {
        let m2 = self.m * self.m;
        let c4 = g.ch.powi(4);
        let d = match self.d {
            Distribution::Beckmann => (-tan2(g.ch) / m2).exp() / (PI * m2 * c4),
            Distribution::Ggx => m2 / (PI * c4 * (m2 + tan2(g.ch)).powi(2)),
        };
        let gg = match self.g {
            Masking::Vcavity => 1f64
                .min(2.0 * g.ch * g.cv / g.cd)
                .min(2.0 * g.ch * g.ci / g.cd),
            Masking::Smith => {
                1.0 / (1.0 + lambda(self.d, self.m, g.ci)) / (1.0 + lambda(self.d, self.m, g.cv))
            }
            Masking::SmithCorrelated => {
                1.0 / (1.0 + lambda(self.d, self.m, g.ci) + lambda(self.d, self.m, g.cv))
            }
        };
        self.rd / PI + self.rs * self.fr.eval(g.cd) * d * gg / (4.0 * g.ci * g.cv)
    }
}

fn ct_specs() -> Vec<Ct> {
    let mut v = Vec::new();
    for d in [Distribution::Beckmann, Distribution::Ggx] {
        for g in [Masking::Vcavity, Masking::Smith, Masking::SmithCorrelated] {
            for fr in [
                Fr::Schlick(0.04),
                Fr::Schlick(1.0),
                Fr::Dielectric(1.5),
                Fr::Conductor(0.47, 2.83),
            ] {
                for m in [0.15, 0.5] {
                    v.push(Ct {
                        rd: 0.1,
                        rs: 0.8,
                        m,
                        d,
                        g,
                        fr,
                    });
                }
            }
        }
    }
    v
}

#[test]
fn cook_torrance_every_option_matches_the_closed_form() {
    for spec in ct_specs() {
        let ct = spec.build();
        for g in geometries() {
            let what = format!("{spec:?}, {}", g.name);
            assert_rel(eval_at(&ct, &g), spec.expected(&g), TOL, &what);
        }
        assert_zero_below_horizon(&ct, &format!("{spec:?}"));
    }
}

#[test]
fn cook_torrance_spot_values_worked_by_hand() {
    let t = deg(60.0);
    // Normal incidence: h = n, D = 1/(π m²) (both distributions), G = 1,
    // F = F0 (Schlick), ((η−1)/(η+1))² = 0.04 (η = 1.5), ((η−1)² + k²)/((η+1)² + k²)
    // (conductor): R = ρd/π + ρs F/(4π m²).
    let m = 0.5;
    for d in [Distribution::Beckmann, Distribution::Ggx] {
        for g in [Masking::Vcavity, Masking::Smith, Masking::SmithCorrelated] {
            let b = || {
                CookTorrance::builder(0.1.into(), 0.8.into(), m)
                    .distribution(d)
                    .masking(g)
            };
            let base = 0.1 / PI;
            let lobe = 0.8 / (4.0 * PI * m * m);
            let r = b()
                .schlick(0.25.into())
                .unwrap()
                .eval(LAMBDA, 0.0, 0.0, 0.0, 0.0);
            assert_rel(r, base + lobe * 0.25, TOL, "normal, schlick");
            let r = b()
                .dielectric(1.5.into())
                .unwrap()
                .eval(LAMBDA, 0.0, 0.0, 0.0, 0.0);
            assert_rel(r, base + lobe * 0.04, TOL, "normal, dielectric");
            let (eta, k) = (0.2, 3.0);
            let f0 = ((eta - 1.0) * (eta - 1.0) + k * k) / ((eta + 1.0) * (eta + 1.0) + k * k);
            let r = b()
                .conductor(eta.into(), k.into())
                .unwrap()
                .eval(LAMBDA, 0.0, 0.0, 0.0, 0.0);
            assert_rel(r, base + lobe * f0, TOL, "normal, conductor");
        }
    }
    // Off-plane Δφ = 90°, 60°/60°, Beckmann m = 0.5, V-cavity, Schlick F0 = 1:
    // tan²θh = 3/2, cos⁴θh = 4/25: D = exp(−6)·25/(4π·0.25) = 25 e⁻⁶/π;
    // G = min(1, 2·√(2/5)·(1/2)/√(5/8)) = min(1, 4/5) = 4/5; 4 cos θi cos θv = 1;
    // R = 25 e⁻⁶/π · 4/5 = 20 e⁻⁶/π.
    let ct = CookTorrance::builder(0.0.into(), 1.0.into(), 0.5)
        .schlick(1.0.into())
        .unwrap();
    let r = ct.eval(LAMBDA, 2.5, t, 2.5 + FRAC_PI_2, t);
    assert_rel(r, 20.0 * (-6f64).exp() / PI, TOL, "Δφ=90° V-cavity");
    // Retro-reflection 60°/60°, GGX m = 0.5, V-cavity, Schlick F0 = 0.04 (θd = 0 → F = F0):
    // tan²θh = 3, cos⁴ = 1/16: D = 0.25·16/(π·3.25²) = 4/(π·10.5625);
    // G = min(1, 2·(1/2)·(1/2)/1) = 1/2; R = 0.04·D·(1/2)/1.
    let ct = CookTorrance::builder(0.0.into(), 1.0.into(), 0.5)
        .distribution(Distribution::Ggx)
        .schlick(0.04.into())
        .unwrap();
    let r = ct.eval(LAMBDA, 1.7, t, 1.7, t);
    assert_rel(r, 0.04 * 4.0 / (PI * 10.5625) * 0.5, TOL, "retro GGX");
    // Grazing light, viewer at the normal, V-cavity: G = min(1, 2 cos θh·1/cos θd, 2 cos θh·ε/cos θd)
    // = 2ε (θh = θd), so R = F·D·2ε/(4ε) = F·D/2: finite and independent of ε.
    let ct = CookTorrance::builder(0.0.into(), 1.0.into(), 0.5)
        .schlick(1.0.into())
        .unwrap();
    let ch = (grazing() / 2.0).cos();
    let d = (-tan2(ch) / 0.25).exp() / (PI * 0.25 * ch.powi(4));
    let r = ct.eval(LAMBDA, 2.0, grazing(), 0.0, 0.0);
    assert_rel(r, d / 2.0, TOL, "grazing light V-cavity");
    // The material parser builds the same model.
    let mat = Material::from_args("cook-torrance", "rho_d=0,rho_s=1,m=0.5,f0=1").unwrap();
    assert_rel(
        mat.eval(LAMBDA, 2.0, grazing(), 0.0, 0.0),
        d / 2.0,
        TOL,
        "from_args",
    );
}

#[test]
fn cook_torrance_builder_and_parser_agree_on_options() {
    // The options of the command line select the same D, G, F as the builder.
    let cases = [
        (
            "d=ggx,g=smith,fresnel=conductor,eta=0.2,k=3",
            Distribution::Ggx,
            Masking::Smith,
            Fr::Conductor(0.2, 3.0),
        ),
        (
            "d=beckmann,g=vcavity,fresnel=schlick,f0=0.3",
            Distribution::Beckmann,
            Masking::Vcavity,
            Fr::Schlick(0.3),
        ),
        (
            "d=ggx,g=smith-correlated,fresnel=dielectric,eta=1.7",
            Distribution::Ggx,
            Masking::SmithCorrelated,
            Fr::Dielectric(1.7),
        ),
        (
            "f0=0.3",
            Distribution::Beckmann,
            Masking::Vcavity,
            Fr::Schlick(0.3),
        ),
    ];
    for (opts, d, g, fr) in cases {
        let mat = Material::from_args(
            "cook-torrance",
            &format!("rho_d=0.1,rho_s=0.8,m=0.3,{opts}"),
        )
        .unwrap();
        let spec = Ct {
            rd: 0.1,
            rs: 0.8,
            m: 0.3,
            d,
            g,
            fr,
        };
        if let Material::CookTorrance(c) = &mat {
            assert_eq!(c.distribution(), d);
            assert_eq!(c.masking(), g);
            let kind = match fr {
                Fr::Schlick(_) => FresnelKind::Schlick,
                Fr::Dielectric(_) => FresnelKind::Dielectric,
                Fr::Conductor(..) => FresnelKind::Conductor,
            };
            assert_eq!(c.fresnel_kind(), kind);
        } else {
            panic!("{opts}: not a Cook–Torrance material");
        }
        for g in geometries() {
            assert_rel(
                eval_at(&mat, &g),
                spec.expected(&g),
                TOL,
                &format!("{opts}, {}", g.name),
            );
        }
    }
}

/// Grazing retro-reflection, θi = θv = π/2 − 1e-9, ωv = ωi: h = ωi, cos θh = ε,
/// θd = 0. For GGX, D = m²/(π (m² cos²θh + sin²θh)²) → m²/π (the GGX tail does
/// not vanish at θh → 90°). V-cavity G = min(1, 2ε·ε/1) = 2ε², so
/// R = F0·(m²/π)·2ε²/(4ε²) = F0 m²/(2π); separable Smith G1 ≈ 2/(m tan θ) = 2ε/m,
/// G = 4ε²/m², R = F0·(m²/π)·(4ε²/m²)/(4ε²) = F0/π. At θ = 89.99° the library
/// gives these values; at π/2 − 1e-9 the pbrt-style guard "D = 0 where
/// cos⁴θh < 1e-16" (src/microfacet.rs, `Distribution::d`) returns 0 — a jump of
/// F0/π inside the accepted domain. (For Beckmann the exact value is 0: the
/// exp(−tan²θh/m²) factor underflows, so only GGX is affected.)
#[test]
fn ggx_grazing_retro_reflection_keeps_its_tail() {
    let (m, f0) = (0.5, 1.0);
    for (g, want) in [
        (Masking::Smith, f0 / PI),
        (Masking::Vcavity, f0 * m * m / (2.0 * PI)),
    ] {
        let ct = CookTorrance::builder(0.0.into(), 1.0.into(), m)
            .distribution(Distribution::Ggx)
            .masking(g)
            .schlick(f0.into())
            .unwrap();
        // Continuity check: at 89.99° the library already gives the limit to ~1e-3.
        let t = deg(89.99);
        let r = ct.eval(LAMBDA, 0.4, t, 0.4, t);
        assert!(
            (r - want).abs() < 2e-3 * want,
            "{g:?} at 89.99°: {r} vs {want}"
        );
        // At π/2 − 1e-9 the exact value is the limit to ~1e-9 relative.
        let r = ct.eval(LAMBDA, 0.4, grazing(), 0.4, grazing());
        assert_rel(r, want, 1e-6, &format!("{g:?} grazing retro"));
    }
}

/// Cook–Torrance's batched evaluation runs in chunks of 256 pairs: over
/// many chunks (3001 pairs, the last chunk partial) mixing pairs above,
/// at and below the horizon, it equals the per-pair evaluation for every
/// distribution, masking and Fresnel term, and with ρs = 0.
#[test]
fn cook_torrance_batch_over_many_chunks_equals_per_pair() {
    use brdfkit::brdf::DirectionPairs;
    let n = 3001;
    // θ over [0, 1.7] rad (beyond π/2: below the horizon), golden-ratio φ
    let golden = 0.618_033_988_749_895;
    let angle = |k: usize, a: f64| ((k as f64 * a) % 1.0) * 1.7;
    let phase = |k: usize, a: f64| ((k as f64 * golden + a) % 1.0) * 2.0 * PI;
    let ti: Vec<f64> = (0..n).map(|k| angle(k, 0.377)).collect();
    let tv: Vec<f64> = (0..n).map(|k| angle(k, 0.713)).collect();
    let pi: Vec<f64> = (0..n).map(|k| phase(k, 0.1)).collect();
    let pv: Vec<f64> = (0..n).map(|k| phase(k, 0.6)).collect();
    let pairs = DirectionPairs::from_angles(&ti, &pi, &tv, &pv);
    let builder = |rho_s: f64, d, g| {
        CookTorrance::builder(Spectrum::Constant(0.2), Spectrum::Constant(rho_s), 0.15)
            .distribution(d)
            .masking(g)
    };
    let mut materials = Vec::new();
    for d in [Distribution::Beckmann, Distribution::Ggx] {
        for g in [Masking::Vcavity, Masking::Smith, Masking::SmithCorrelated] {
            materials.push(
                builder(0.7, d, g)
                    .schlick(Spectrum::Constant(0.04))
                    .unwrap(),
            );
            materials.push(
                builder(0.7, d, g)
                    .dielectric(Spectrum::Constant(1.5))
                    .unwrap(),
            );
            materials.push(
                builder(0.7, d, g)
                    .conductor(Spectrum::Constant(0.2), Spectrum::Constant(3.0))
                    .unwrap(),
            );
        }
    }
    let no_lobe = builder(0.0, Distribution::Beckmann, Masking::Vcavity);
    materials.push(no_lobe.schlick(Spectrum::Constant(0.04)).unwrap());
    let (mut below, mut lobe) = (0, 0);
    for m in &materials {
        let mut out = vec![f64::NAN; n];
        m.eval_batch(550.0, pairs.as_ref(), &mut out);
        for (k, &o) in out.iter().enumerate() {
            let s = m.eval_dir(550.0, pairs.wi(k), pairs.wv(k));
            assert!(
                (o - s).abs() <= 1e-13 * s.abs() || o == s,
                "{m:?} pair {k}: batch {o:e}, per pair {s:e}"
            );
            below += usize::from(s == 0.0);
            lobe += usize::from(s > 0.2 / PI * 1.01);
        }
    }
    // the pairs cover both sides of the horizon and the lobe
    assert!(
        below > 1000 && lobe > 1000,
        "{below} zero, {lobe} in the lobe"
    );
}
