//! Löw et al.'s smooth-surface ABC model (Löw, Kronander, Ynnerman & Unger
//! 2012, "BRDF models for accurate and efficient rendering of glossy
//! surfaces", ACM TOG 31(1), §4, eqs. 10–12), with its specular scale
//! normalised.
//!
//! R = ρd/π + ρs · N(B, C) · S(f) · F(ωi·ĥ),  S(f) = (1 + B f²)^−C
//!
//! **Which form.** f is the paper's smooth-surface argument, the length of
//! the tangent-plane projection of ωi + ωv: f² = (ix + vx)² + (iy + vy)²
//! (eq. 10, the spatial frequency times λ, with λ absorbed in B; the form of
//! bsdfbenchmark/bbm's `lowsmooth.h`). f is 0 in the mirror direction and
//! f = 2 cos θd sin θh in general. (The paper's *microfacet* variant, whose
//! argument is √(1 − n̂·ĥ), and forms in ‖ĥ − n̂‖, are other models.) The
//! paper's G is 1.
//!
//! **Which Fresnel.** Schlick's F0 + (1 − F0)(1 − c)⁵ at c = ωi·ĥ = |ωi + ωv|/2,
//! with F0 the model's mix parameter (the lobe is A + F0·B as Cook–Torrance's
//! Schlick term), instead of the paper's exact unpolarised Fresnel in η at its
//! projected estimate of θd: an F0 in [0, 1] is what the fitter solves
//! linearly.
//!
//! **Which scale.** The paper's A is ρs·N(B, C) here, with
//! N = 1/(π E(B, C)), E = ∫₀¹ (1 + B u)^−C du = (1 − (1 + B)^(1−C))/(B (C − 1))
//! (ln(1 + B)/B at C = 1): the lobe with F = 1 then has albedo exactly 1 at
//! normal incidence (where f = sin θv), so ρs ∈ [0, 1] spans the materials
//! whose A would be 10⁶ for sharp lobes.
//!
//! | parameter | type | range | meaning |
//! |---|---|---|---|
//! | `rho_d` | spectrum | [0, 1] | diffuse albedo |
//! | `rho_s` | spectrum | [0, 1] | specular scale (Löw's A = ρs·N(B, C)) |
//! | `b` | scalar | (0, 10¹²] | B: the lobe's sharpness, shared by all channels (fitter's search [0.1, 10⁷], log) |
//! | `c` | scalar | (0, 100] | C: the tail's fall-off exponent, shared (fitter's search [0.05, 10], log) |
//! | `f0` | spectrum | [0, 1] | Schlick's normal-incidence reflectance |
//!
//! Directional albedo of the lobe (ρs = 1, ρd = 0, F0 = 1 so F = 1;
//! `tests/models_low_abc.rs`, quadrature over half vectors, error bound below
//! 10⁻⁸):
//!
//! | B, C | θi = 0° | 45° | 80° |
//! |---|---|---|---|
//! | 10, 1 | 1.0000 | 0.7958 | 0.5603 |
//! | 1000, 0.8 | 1.0000 | 0.8662 | 0.5761 |
//! | 10⁵, 1.5 | 1.0000 | 0.9977 | 0.9345 |
//!
//! (1 at normal incidence by the choice of N; never above 1 here.)
//!
//! Reciprocal: f and ωi·ĥ are symmetric in ωi and ωv.
//!
//! Numerics: S = exp(−C ln(1 + B f²)) with [`crate::fastmath`]'s
//! vectorisable exp and ln (an absolute error of 10⁻¹⁶ in the logarithm is a
//! relative error of C·10⁻¹⁶ in S), finite and ≥ 0 for every accepted B, C;
//! E(B, C) through `ln_1p` and `expm1` (no cancellation near C = 1). The
//! lobe's tail is polynomial, so no pair is ever skipped as out of reach
//! ([`FitModel::reach`] = 0): every evaluation visits the whole table.

use crate::bases::{eval_pair, FitModel, Fixed, ModelValue, ParamSpec, Role};
use crate::brdf::{Brdf, DirectionPairsRef};
use crate::{Error, Result, Spectrum};
use glam::DVec3;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// The parameter table.
pub const PARAMS: &[ParamSpec] = &[
    ParamSpec::coefficient("rho_d", "diffuse albedo"),
    ParamSpec::coefficient("rho_s", "specular scale (Löw's A = ρs·N(B, C))"),
    ParamSpec::log_shape(
        "b",
        (0.0, 1e12),
        true,
        (0.1, 1e7),
        "B: the lobe's sharpness, shared by all channels",
    ),
    ParamSpec::log_shape(
        "c",
        (0.0, 100.0),
        true,
        (0.05, 10.0),
        "C: the tail's fall-off exponent, shared by all channels",
    ),
    ParamSpec::with(
        "f0",
        Role::Mix,
        (0.0, 1.0),
        false,
        "Schlick's normal-incidence reflectance",
    ),
];

const B: &ParamSpec = &PARAMS[2];
const C: &ParamSpec = &PARAMS[3];
const F0: &ParamSpec = &PARAMS[4];

/// E(B, C) = ∫₀¹ (1 + B u)^−C du, so that π·E is the albedo at normal
/// incidence of S(f) (f = sin θv there).
///
/// ```
/// # use brdfkit::models::low_abc::normal_albedo_integral;
/// assert!((normal_albedo_integral(1.0, 1.0) - 2f64.ln()).abs() < 1e-15);
/// assert!((normal_albedo_integral(3.0, 2.0) - 0.25).abs() < 1e-15); // (1 − 1/4)/3
/// ```
#[must_use]
pub fn normal_albedo_integral(b: f64, c: f64) -> f64 {
    let l = b.ln_1p();
    let x = (1.0 - c) * l;
    let r = if x.abs() < 1e-8 {
        1.0 + 0.5 * x
    } else {
        x.exp_m1() / x
    };
    l * r / b
}

/// The smooth-surface ABC model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "LowAbcParams")]
pub struct LowAbc {
    rho_d: Spectrum,
    rho_s: Spectrum,
    b: f64,
    c: f64,
    f0: Spectrum,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct LowAbcParams {
    rho_d: Spectrum,
    rho_s: Spectrum,
    b: f64,
    c: f64,
    f0: Spectrum,
}

impl TryFrom<LowAbcParams> for LowAbc {
    type Error = Error;
    fn try_from(p: LowAbcParams) -> Result<Self> {
        LowAbc::new(p.rho_d, p.rho_s, p.b, p.c, p.f0)
    }
}

impl LowAbc {
    /// A smooth-surface ABC model; ρd, ρs, F0 ∈ [0, 1], B ∈ (0, 10¹²],
    /// C ∈ (0, 100].
    ///
    /// ```
    /// # use brdfkit::models::{LowAbc, low_abc::normal_albedo_integral};
    /// # use brdfkit::Brdf;
    /// let m = LowAbc::new(0.0.into(), 1.0.into(), 100.0, 1.0, 1.0.into()).unwrap();
    /// // mirror pair: f = 0, S = 1, F = 1: R = N = 1/(π E)
    /// let t = 0.5f64;
    /// let r = m.eval(550.0, 0.0, t, std::f64::consts::PI, t);
    /// let n = 1.0 / (std::f64::consts::PI * normal_albedo_integral(100.0, 1.0));
    /// assert!((r - n).abs() < 1e-12 * n);
    /// ```
    pub fn new(rho_d: Spectrum, rho_s: Spectrum, b: f64, c: f64, f0: Spectrum) -> Result<Self> {
        PARAMS[0].check_spectrum(&rho_d)?;
        PARAMS[1].check_spectrum(&rho_s)?;
        B.check(b)?;
        C.check(c)?;
        F0.check_spectrum(&f0)?;
        Ok(LowAbc {
            rho_d,
            rho_s,
            b,
            c,
            f0,
        })
    }

    /// Diffuse albedo ρd.
    #[must_use]
    pub fn rho_d(&self) -> &Spectrum {
        &self.rho_d
    }
    /// Specular scale ρs.
    #[must_use]
    pub fn rho_s(&self) -> &Spectrum {
        &self.rho_s
    }
    /// B.
    #[must_use]
    pub fn b(&self) -> f64 {
        self.b
    }
    /// C.
    #[must_use]
    pub fn c(&self) -> f64 {
        self.c
    }
    /// Schlick's F0.
    #[must_use]
    pub fn f0(&self) -> &Spectrum {
        &self.f0
    }
}

/// Per-pair geometry: f² and Schlick's (1 − ωi·ĥ)⁵.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct LowAbcGeom {
    f2: f64,
    fr: f64,
    /// 1 above the horizon, 0 for the default (unreachable) pair.
    on: f64,
}

/// B, C, N(B, C) and the derivatives of ln N in ln B and ln C.
#[derive(Debug, Clone, Copy)]
pub struct LowAbcPrepared {
    b: f64,
    c: f64,
    norm: f64,
    dln_norm: [f64; 2],
}

/// ∂ln E/∂ln B and ∂ln E/∂ln C, from ln E = ln L + ln r(x) − ln B with
/// L = ln(1 + B), x = (1 − C)L, r(x) = (eˣ − 1)/x and
/// r'/r = 1/(1 − e^−x) − 1/x (1/2 + x/12 near 0).
fn dln_e(b: f64, c: f64) -> [f64; 2] {
    let l = b.ln_1p();
    let x = (1.0 - c) * l;
    let rr = if x.abs() < 1e-4 {
        0.5 + x / 12.0
    } else {
        1.0 / (-(-x).exp_m1()) - 1.0 / x
    };
    let db = b / (1.0 + b);
    [db / l + rr * (1.0 - c) * db - 1.0, -rr * c * l]
}

impl FitModel for LowAbc {
    type Options = ();
    type Geom = LowAbcGeom;
    type Prepared = LowAbcPrepared;
    const NAME: &'static str = "low-abc";
    const PARAMS: &'static [ParamSpec] = PARAMS;

    fn options(_: &Fixed) -> Result<()> {
        Ok(())
    }

    fn options_text(_: &()) -> String {
        String::new()
    }

    fn mixes(_: &()) -> bool {
        true
    }

    #[inline(always)]
    fn geom(_: &(), wi: DVec3, wv: DVec3) -> LowAbcGeom {
        let s = wi + wv;
        let i_h = (0.5 * s.length()).clamp(0.0, 1.0);
        LowAbcGeom {
            f2: s.x * s.x + s.y * s.y,
            fr: (1.0 - i_h).powi(5),
            on: 1.0,
        }
    }

    #[inline(always)]
    fn prepare(_: &(), shape: &[f64]) -> LowAbcPrepared {
        let (b, c) = (shape[0], shape[1]);
        let [eb, ec] = dln_e(b, c);
        LowAbcPrepared {
            b,
            c,
            norm: 1.0 / (PI * normal_albedo_integral(b, c)),
            dln_norm: [-eb, -ec],
        }
    }

    /// N·S(f)·[(1 − c)⁵, 1 − (1 − c)⁵].
    #[inline(always)]
    fn lobe(_: &(), g: &LowAbcGeom, p: &LowAbcPrepared) -> [f64; 2] {
        let s = g.on * p.norm * crate::fastmath::exp(-p.c * crate::fastmath::ln(1.0 + p.b * g.f2));
        [s * g.fr, s * (1.0 - g.fr)]
    }

    /// Both parts scale alike: ∂/∂ln B = lobe·(∂ln N/∂ln B − C·Bf²/(1 + Bf²)),
    /// ∂/∂ln C = lobe·(∂ln N/∂ln C − C·ln(1 + Bf²)).
    fn lobe_grad(o: &(), g: &LowAbcGeom, shape: &[f64], grad: &mut [[f64; 2]]) -> [f64; 2] {
        let p = Self::prepare(o, shape);
        let v = Self::lobe(o, g, &p);
        let x = p.b * g.f2;
        let db = p.dln_norm[0] - p.c * x / (1.0 + x);
        let dc = p.dln_norm[1] - p.c * x.ln_1p();
        grad[0] = [v[0] * db, v[1] * db];
        grad[1] = [v[0] * dc, v[1] * dc];
        v
    }

    fn assemble(
        _: &(),
        rho_d: Spectrum,
        rho_s: Spectrum,
        shape: &[f64],
        mix: Option<Spectrum>,
    ) -> Result<Self> {
        LowAbc::new(
            rho_d,
            rho_s,
            shape[0],
            shape[1],
            mix.unwrap_or(Spectrum::Constant(0.0)),
        )
    }

    fn param_values(&self) -> Vec<(&'static str, ModelValue)> {
        vec![
            ("rho_d", ModelValue::Spectrum(self.rho_d.clone())),
            ("rho_s", ModelValue::Spectrum(self.rho_s.clone())),
            ("b", ModelValue::Number(self.b)),
            ("c", ModelValue::Number(self.c)),
            ("f0", ModelValue::Spectrum(self.f0.clone())),
        ]
    }
}

impl Brdf for LowAbc {
    #[inline]
    fn eval_dir(&self, lambda_nm: f64, wi: DVec3, wv: DVec3) -> f64 {
        let p = <LowAbc as FitModel>::prepare(&(), &[self.b, self.c]);
        eval_pair::<LowAbc>(
            &(),
            &p,
            self.rho_d.at(lambda_nm),
            self.rho_s.at(lambda_nm),
            self.f0.at(lambda_nm),
            wi,
            wv,
        )
    }

    fn eval_batch(&self, lambda_nm: f64, pairs: DirectionPairsRef<'_>, out: &mut [f64]) {
        let n = pairs.len().min(out.len());
        let p = <LowAbc as FitModel>::prepare(&(), &[self.b, self.c]);
        let (kd, ks, f0) = (
            self.rho_d.at(lambda_nm),
            self.rho_s.at(lambda_nm),
            self.f0.at(lambda_nm),
        );
        for (k, v) in out.iter_mut().enumerate().take(n) {
            *v = eval_pair::<LowAbc>(&(), &p, kd, ks, f0, pairs.wi(k), pairs.wv(k));
        }
    }
}
