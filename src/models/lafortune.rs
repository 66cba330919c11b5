//! One isotropic generalised-cosine lobe of Lafortune et al. 1997 with
//! Ngan et al. 2005's normalisation.
//!
//! R = ρd/π + ρs · (n + 2)/(2π·max(Cz², Cxy²)^(n/2)) · max(0, Cxy(ix vx + iy vy) + Cz iz vz)ⁿ
//!
//! (ωi = (ix, iy, iz), ωv = (vx, vy, vz)). Cxy < 0 puts the lobe on the
//! forward (mirror) side, Cxy > 0 on the retro side; Cxy = −1, Cz = 1 is
//! Phong's mirror lobe with its (n + 2)/(2π) factor.
//!
//! **Evaluated** as (n + 2)/(2π)·g̃ⁿ with g̃ = (Cxy·p + Cz·q)/max(|Cxy|, |Cz|),
//! p = ix vx + iy vy, q = iz vz — the same value, but in log form
//! g̃ⁿ = exp(n ln g̃) with g̃ ≤ 1: bsdfbenchmark/bbm's literal form
//! (·)ⁿ/max(·)^(n/2) is 0·∞ = NaN for n ≳ 1000.
//!
//! **Parameterised by the direction of (Cxy, Cz) only.** The lobe is
//! invariant when (Cxy, Cz) are scaled jointly by any positive factor, so
//! the pair has one degree of freedom: the angle ψ = atan2(Cxy, Cz). The
//! fitter searches the two shape parameters ψ (linear, default search
//! [−π/2, π/2]: every lobe with Cz ≥ 0, forward and retro, near-normal and
//! grazing) and n (log); a material stores and reports (Cxy, Cz) scaled so
//! that max(|Cxy|, |Cz|) = 1 (Cxy = sin ψ/m, Cz = cos ψ/m,
//! m = max(|sin ψ|, |cos ψ|)). In a `k=v` list or JSON give either `psi` or
//! both `cxy` and `cz` (any scale: only their direction is used). To fix the
//! direction in a fit, fix `psi`.
//!
//! | parameter | type | range | meaning |
//! |---|---|---|---|
//! | `rho_d` | spectrum | [0, 1] | diffuse albedo |
//! | `rho_s` | spectrum | [0, 1] | specular coefficient |
//! | `psi` | scalar | [−π, π] | lobe direction atan2(Cxy, Cz), shared by all channels (fitter's search [−π/2, π/2], linear) |
//! | `n` | scalar | [1, 10⁸] | exponent, shared by all channels (fitter's search [1, 10⁶], log) |
//! | `cxy` | scalar | [−10³, 10³] | Cxy (with `cz`, instead of `psi`) |
//! | `cz` | scalar | [−10³, 10³] | Cz (with `cxy`, instead of `psi`) |
//!
//! Directional albedo of the lobe (ρs = 1, ρd = 0; `tests/models_lafortune.rs`,
//! quadrature centred on the lobe's axis, error bound below 10⁻⁸):
//!
//! | (Cxy, Cz) | n | θi = 0° | 45° | 80° |
//! |---|---|---|---|---|
//! | (−1, 1) | 10 | 1.0000 | 0.7074 | 0.2281 |
//! | (−1, 1) | 100 | 1.0000 | 0.7071 | 0.1752 |
//! | (−1, 0.9) | 100 | 0.0000 | 0.0045 | 0.1194 |
//!
//! (−1, 1) is Phong's mirror lobe: albedo 1 at normal incidence, ≈ cos θi
//! for sharp lobes. With |Cxy| ≠ |Cz| the largest value of the generalised
//! cosine, √(Cxy² sin²θi + Cz² cos²θi), is below max(|Cxy|, |Cz|) at some
//! angles, and the lobe there is that ratio to the power n: the albedo is
//! far below 1.
//!
//! Reciprocal: p and q are symmetric in ωi and ωv.

use crate::bases::{eval_pair, FitModel, Fixed, ModelValue, ParamSpec, Role};
use crate::brdf::{Brdf, DirectionPairsRef};
use crate::{Error, Result, Spectrum};
use glam::DVec3;
use serde::{Deserialize, Serialize};
use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

/// The parameter table.
pub const PARAMS: &[ParamSpec] = &[
    ParamSpec::coefficient("rho_d", "diffuse albedo"),
    ParamSpec::coefficient("rho_s", "specular coefficient"),
    ParamSpec {
        name: "psi",
        role: Role::Shape,
        range: (-PI, PI),
        open_below: false,
        search: (-FRAC_PI_2, FRAC_PI_2),
        log: false,
        meaning: "lobe direction atan2(Cxy, Cz), shared by all channels",
        // the mirror and retro lobes (|Cxy| = |Cz|): the lobe's peak value
        // has a kink there, and at n → ∞ a basin narrower than any grid cell
        marks: &[-FRAC_PI_4, FRAC_PI_4],
    },
    ParamSpec::log_shape(
        "n",
        (1.0, 1e8),
        false,
        (1.0, 1e6),
        "exponent, shared by all channels",
    ),
    ParamSpec::with(
        "cxy",
        Role::Constant,
        (-1e3, 1e3),
        false,
        "Cxy (with cz, instead of psi; only the direction of (Cxy, Cz) matters)",
    ),
    ParamSpec::with(
        "cz",
        Role::Constant,
        (-1e3, 1e3),
        false,
        "Cz (with cxy, instead of psi)",
    ),
];

const PSI: &ParamSpec = &PARAMS[2];
const N: &ParamSpec = &PARAMS[3];
const CXY: &ParamSpec = &PARAMS[4];
const CZ: &ParamSpec = &PARAMS[5];

/// (Cxy, Cz) of direction ψ, scaled so that max(|Cxy|, |Cz|) = 1.
#[inline]
#[must_use]
pub fn coefficients(psi: f64) -> (f64, f64) {
    let (s, c) = psi.sin_cos();
    let m = s.abs().max(c.abs());
    (s / m, c / m)
}

/// One isotropic Lafortune lobe.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "LafortuneParams", into = "LafortuneParams")]
pub struct Lafortune {
    rho_d: Spectrum,
    rho_s: Spectrum,
    /// Cxy, Cz with max(|Cxy|, |Cz|) = 1.
    cxy: f64,
    cz: f64,
    n: f64,
}

/// The JSON form: `cxy` and `cz`, or `psi`.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct LafortuneParams {
    rho_d: Spectrum,
    rho_s: Spectrum,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    psi: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    cxy: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    cz: Option<f64>,
    n: f64,
}

impl TryFrom<LafortuneParams> for Lafortune {
    type Error = Error;
    fn try_from(p: LafortuneParams) -> Result<Self> {
        Lafortune::from_parts(p.rho_d, p.rho_s, p.psi, p.cxy, p.cz, p.n)
    }
}

impl From<Lafortune> for LafortuneParams {
    fn from(l: Lafortune) -> Self {
        LafortuneParams {
            rho_d: l.rho_d,
            rho_s: l.rho_s,
            psi: None,
            cxy: Some(l.cxy),
            cz: Some(l.cz),
            n: l.n,
        }
    }
}

impl Lafortune {
    /// A lobe from (Cxy, Cz) (any scale, not both 0) and n ∈ [1, 10⁸].
    ///
    /// ```
    /// # use brdfkit::models::Lafortune;
    /// # use brdfkit::Brdf;
    /// let l = Lafortune::new(0.0.into(), 1.0.into(), -2.0, 1.6, 30.0).unwrap();
    /// assert_eq!((l.cxy(), l.cz()), (-1.0, 0.8));
    /// // ωi = ωv = n: the generalised cosine is Cz = 0.8
    /// let r = l.eval(550.0, 0.0, 0.0, 0.0, 0.0);
    /// assert!((r - 32.0 / (2.0 * std::f64::consts::PI) * 0.8f64.powi(30)).abs() < 1e-14);
    /// assert!(Lafortune::new(0.1.into(), 0.1.into(), 0.0, 0.0, 30.0).is_err());
    /// ```
    pub fn new(rho_d: Spectrum, rho_s: Spectrum, cxy: f64, cz: f64, n: f64) -> Result<Self> {
        CXY.check(cxy)?;
        CZ.check(cz)?;
        let m = cxy.abs().max(cz.abs());
        if m == 0.0 {
            return Err(Error::param(
                "cxy",
                "cxy and cz are both 0: the lobe has no direction",
            ));
        }
        Self::checked(rho_d, rho_s, cxy / m, cz / m, n)
    }

    /// A lobe from its direction ψ = atan2(Cxy, Cz) ∈ [−π, π] and n.
    pub fn from_angle(rho_d: Spectrum, rho_s: Spectrum, psi: f64, n: f64) -> Result<Self> {
        PSI.check(psi)?;
        let (cxy, cz) = coefficients(psi);
        Self::checked(rho_d, rho_s, cxy, cz, n)
    }

    fn checked(rho_d: Spectrum, rho_s: Spectrum, cxy: f64, cz: f64, n: f64) -> Result<Self> {
        PARAMS[0].check_spectrum(&rho_d)?;
        PARAMS[1].check_spectrum(&rho_s)?;
        N.check(n)?;
        Ok(Lafortune {
            rho_d,
            rho_s,
            cxy,
            cz,
            n,
        })
    }

    /// From `psi` or both `cxy` and `cz` (the forms of `k=v` lists and JSON).
    fn from_parts(
        rho_d: Spectrum,
        rho_s: Spectrum,
        psi: Option<f64>,
        cxy: Option<f64>,
        cz: Option<f64>,
        n: f64,
    ) -> Result<Self> {
        match (psi, cxy, cz) {
            (Some(psi), None, None) => Self::from_angle(rho_d, rho_s, psi, n),
            (None, Some(cxy), Some(cz)) => Self::new(rho_d, rho_s, cxy, cz, n),
            (Some(_), _, _) => Err(Error::param(
                "psi",
                "give psi or cxy and cz, not both (psi = atan2(cxy, cz))",
            )),
            (None, None, _) => Err(Error::param("cxy", "missing (or give psi)")),
            (None, Some(_), None) => Err(Error::param("cz", "missing (or give psi)")),
        }
    }

    /// Diffuse albedo ρd.
    #[must_use]
    pub fn rho_d(&self) -> &Spectrum {
        &self.rho_d
    }
    /// Specular coefficient ρs.
    #[must_use]
    pub fn rho_s(&self) -> &Spectrum {
        &self.rho_s
    }
    /// Cxy (scaled so that max(|Cxy|, |Cz|) = 1).
    #[must_use]
    pub fn cxy(&self) -> f64 {
        self.cxy
    }
    /// Cz (scaled so that max(|Cxy|, |Cz|) = 1).
    #[must_use]
    pub fn cz(&self) -> f64 {
        self.cz
    }
    /// The direction ψ = atan2(Cxy, Cz).
    #[must_use]
    pub fn psi(&self) -> f64 {
        self.cxy.atan2(self.cz)
    }
    /// Exponent n.
    #[must_use]
    pub fn n(&self) -> f64 {
        self.n
    }
}

/// (p, q) = (ix vx + iy vy, iz vz).
pub type LafortuneGeom = (f64, f64);

/// The scaled coefficients, their derivatives in ψ, n and (n + 2)/(2π).
#[derive(Debug, Clone, Copy)]
pub struct LafortunePrepared {
    cxy: f64,
    cz: f64,
    dcxy: f64,
    dcz: f64,
    n: f64,
    norm: f64,
}

impl LafortunePrepared {
    fn new(cxy: f64, cz: f64, n: f64) -> Self {
        // d/dψ of (sin ψ, cos ψ)/max(|sin ψ|, |cos ψ|) on the branch in use:
        // |Cxy| = 1: (0, −sign(Cxy)/sin²ψ) = (0, −Cxy·(1 + Cz²));
        // |Cz| = 1: (sign(Cz)/cos²ψ, 0) = (Cz·(1 + Cxy²), 0)
        let (dcxy, dcz) = if cxy.abs() >= cz.abs() {
            (0.0, -cxy * (1.0 + cz * cz))
        } else {
            (cz * (1.0 + cxy * cxy), 0.0)
        };
        LafortunePrepared {
            cxy,
            cz,
            dcxy,
            dcz,
            n,
            norm: (n + 2.0) / (2.0 * PI),
        }
    }

    /// The scaled generalised cosine, ≤ 1.
    #[inline(always)]
    fn cosine(&self, g: &LafortuneGeom) -> f64 {
        (self.cxy * g.0 + self.cz * g.1).min(1.0)
    }
}

impl FitModel for Lafortune {
    type Options = ();
    type Geom = LafortuneGeom;
    type Prepared = LafortunePrepared;
    const NAME: &'static str = "lafortune";
    const PARAMS: &'static [ParamSpec] = PARAMS;

    /// A fixed `cxy`/`cz` is refused in a fit: fix `psi`.
    fn options(fixed: &Fixed) -> Result<()> {
        for spec in [CXY, CZ] {
            if fixed.get(spec.name).is_some() {
                return Err(Error::param(
                    spec.name,
                    "to fix the lobe's direction in a fit, fix psi = atan2(cxy, cz)",
                ));
            }
        }
        Ok(())
    }

    fn options_text(_: &()) -> String {
        String::new()
    }

    #[inline(always)]
    fn geom(_: &(), wi: DVec3, wv: DVec3) -> LafortuneGeom {
        (wi.x * wv.x + wi.y * wv.y, wi.z * wv.z)
    }

    #[inline(always)]
    fn prepare(_: &(), shape: &[f64]) -> LafortunePrepared {
        let (cxy, cz) = coefficients(shape[0]);
        LafortunePrepared::new(cxy, cz, shape[1])
    }

    /// (n + 2)/(2π)·exp(n ln g̃), exactly 0 where g̃ ≤ 0 or it underflows.
    #[inline(always)]
    fn lobe(_: &(), g: &LafortuneGeom, p: &LafortunePrepared) -> [f64; 2] {
        let c = p.cosine(g);
        if c <= 0.0 {
            return [0.0, 0.0];
        }
        [
            p.norm * crate::fastmath::exp(p.n * crate::fastmath::ln(c)),
            0.0,
        ]
    }

    /// ∂/∂ψ = lobe·n·(∂g̃/∂ψ)/g̃; ∂/∂ln n = n (1/(2π) + N ln g̃) g̃ⁿ.
    #[inline(always)]
    fn lobe_grad(o: &(), g: &LafortuneGeom, shape: &[f64], grad: &mut [[f64; 2]]) -> [f64; 2] {
        let p = Self::prepare(o, shape);
        let c = p.cosine(g);
        let e = if c > 0.0 {
            crate::fastmath::exp(p.n * crate::fastmath::ln(c))
        } else {
            0.0
        };
        if e == 0.0 {
            grad[0] = [0.0, 0.0];
            grad[1] = [0.0, 0.0];
            return [0.0, 0.0];
        }
        let v = p.norm * e;
        let dc = p.dcxy * g.0 + p.dcz * g.1;
        grad[0] = [v * p.n * dc / c, 0.0];
        grad[1] = [p.n * (1.0 / (2.0 * PI) + p.norm * c.ln()) * e, 0.0];
        [v, 0.0]
    }

    /// −ln(|p| + |q|), a bound for every direction: with
    /// max(|Cxy|, |Cz|) = 1 the generalised cosine is ≤ |p| + |q|, so the
    /// lobe is ≤ (n + 2)/(2π)·e^(−n·reach). +∞ where p = q = 0.
    fn reach(_: &(), g: &LafortuneGeom) -> f64 {
        let s = g.0.abs() + g.1.abs();
        if s == 0.0 {
            f64::INFINITY
        } else {
            -s.ln().min(0.0)
        }
    }

    fn sharpness(_: &(), shape: &[f64]) -> f64 {
        shape[1]
    }

    fn assemble(
        _: &(),
        rho_d: Spectrum,
        rho_s: Spectrum,
        shape: &[f64],
        _mix: Option<Spectrum>,
    ) -> Result<Self> {
        Lafortune::from_angle(rho_d, rho_s, shape[0], shape[1])
    }

    /// `psi` and `n`, or `cxy`, `cz` and `n`.
    fn from_fixed(fixed: &Fixed) -> Result<Self> {
        let need = |name: &str| -> Result<Spectrum> {
            fixed
                .spectrum(name)
                .cloned()
                .ok_or_else(|| Error::param(name, "missing"))
        };
        let scalar = |spec: &ParamSpec| -> Result<Option<f64>> {
            match fixed.spectrum(spec.name) {
                None => Ok(None),
                Some(Spectrum::Constant(v)) => Ok(Some(*v)),
                Some(_) => Err(Error::param(spec.name, "one number (not per channel)")),
            }
        };
        let n = fixed
            .number(N.name)
            .ok_or_else(|| Error::param(N.name, "missing"))?;
        Lafortune::from_parts(
            need("rho_d")?,
            need("rho_s")?,
            fixed.number(PSI.name),
            scalar(CXY)?,
            scalar(CZ)?,
            n,
        )
    }

    fn param_values(&self) -> Vec<(&'static str, ModelValue)> {
        vec![
            ("rho_d", ModelValue::Spectrum(self.rho_d.clone())),
            ("rho_s", ModelValue::Spectrum(self.rho_s.clone())),
            ("cxy", ModelValue::Number(self.cxy)),
            ("cz", ModelValue::Number(self.cz)),
            ("n", ModelValue::Number(self.n)),
        ]
    }
}

impl Lafortune {
    fn prepared(&self) -> LafortunePrepared {
        LafortunePrepared::new(self.cxy, self.cz, self.n)
    }
}

impl Brdf for Lafortune {
    #[inline]
    fn eval_dir(&self, lambda_nm: f64, wi: DVec3, wv: DVec3) -> f64 {
        eval_pair::<Lafortune>(
            &(),
            &self.prepared(),
            self.rho_d.at(lambda_nm),
            self.rho_s.at(lambda_nm),
            0.0,
            wi,
            wv,
        )
    }

    fn eval_batch(&self, lambda_nm: f64, pairs: DirectionPairsRef<'_>, out: &mut [f64]) {
        let n = pairs.len().min(out.len());
        let p = self.prepared();
        let (kd, ks) = (self.rho_d.at(lambda_nm), self.rho_s.at(lambda_nm));
        for (k, v) in out.iter_mut().enumerate().take(n) {
            *v = eval_pair::<Lafortune>(&(), &p, kd, ks, 0.0, pairs.wi(k), pairs.wv(k));
        }
    }
}
