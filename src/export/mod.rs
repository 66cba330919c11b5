//! Exports of a fitted material to renderers: Mitsuba 3, glTF 2.0, MaterialX
//! (`standard_surface`, `open_pbr_surface`) and pbrt-v4 — one target per
//! file, every mapping documented there with its source.
//!
//! An export is the target's file text *and* the material that file renders,
//! written as a brdfkit [`Material`] (the *equivalent*): brdfkit evaluates it
//! to measure what the export costs. [`measure`] reports the metric's RMSE of
//! the fitted material and of the equivalent on a sample table, and their
//! ratio; every export is measured (on the data with `--data`, else on a
//! synthetic table of the fitted material).
//!
//! How a material reaches a target:
//! - **by a mapping**, where the target has the material's model or a model
//!   it converts into with stated, documented losses (Lambert and
//!   Cook–Torrance to Mitsuba and pbrt; `gltf` and Lambert to glTF,
//!   MaterialX, OpenPBR);
//! - **by a fit of the target's model** ([`refit`]) to a synthetic table of
//!   the material (Phong, sums, Cook–Torrance to glTF), or to measured data
//!   (`export --refit --data FILE`) — the better choice wherever the target's
//!   model is a brdfkit model.
//!
//! Colour: renderers take RGB. A spectral coefficient (a fit of spectral
//! data) becomes linear sRGB through the CIE 1931 observer under D65
//! (white = 1), clamped to [0, 1]; η and k are read at the RGB bands'
//! representative wavelengths (610, 550, 465 nm).

pub mod gltf;
pub mod materialx;
pub mod mitsuba;
pub mod pbrt;

use crate::bases::{FixedValue, ModelValue};
use crate::colour::cie::Illuminant;
use crate::fit::{self, synth, FitConfig, Metric};
use crate::microfacet::{Distribution, Masking};
use crate::models::{CookTorrance, Fresnel, Gltf, Material, ModelKind};
use crate::spectrum::{Channels, RGB_WAVELENGTHS_NM};
use crate::{Brdf, Error, Result, SampleSet, Spectrum};
use serde::{Deserialize, Serialize};
use std::cell::RefCell;

/// A renderer's format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Target {
    /// Mitsuba 3 XML (`<bsdf version="3.0.0">`) or its dict form (JSON).
    Mitsuba,
    /// glTF 2.0 (`.gltf`, JSON) metallic-roughness material.
    Gltf,
    /// MaterialX `standard_surface` (`.mtlx`).
    Materialx,
    /// MaterialX `open_pbr_surface` (OpenPBR 1.x, `.mtlx`).
    Openpbr,
    /// pbrt-v4 scene text (`MakeNamedMaterial`).
    Pbrt,
}

impl Target {
    /// Every target.
    pub const ALL: [Target; 5] = [
        Target::Mitsuba,
        Target::Gltf,
        Target::Materialx,
        Target::Openpbr,
        Target::Pbrt,
    ];

    /// The command-line name.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Target::Mitsuba => "mitsuba",
            Target::Gltf => "gltf",
            Target::Materialx => "materialx",
            Target::Openpbr => "openpbr",
            Target::Pbrt => "pbrt",
        }
    }

    /// The target called `s`.
    pub fn parse(s: &str) -> Result<Self> {
        Target::ALL
            .into_iter()
            .find(|t| t.name() == s.trim().to_ascii_lowercase())
            .ok_or_else(|| {
                Error::param(
                    "to",
                    format!("`{s}` is not one of mitsuba|gltf|materialx|openpbr|pbrt"),
                )
            })
    }

    /// The usual file extension.
    #[must_use]
    pub fn extension(self) -> &'static str {
        match self {
            Target::Mitsuba => "xml",
            Target::Gltf => "gltf",
            Target::Materialx | Target::Openpbr => "mtlx",
            Target::Pbrt => "pbrt",
        }
    }
}

/// What the exporter writes and what it renders.
#[derive(Debug, Clone, PartialEq)]
pub struct Export {
    /// The target.
    pub target: Target,
    /// The file's text (Mitsuba: XML).
    pub text: String,
    /// Mitsuba only: the same BSDF in the dict form, as JSON for
    /// `mi.load_dict(json.load(f))`.
    pub dict: Option<String>,
    /// What the target renders, as a brdfkit material.
    pub equivalent: Material,
    /// True when the target renders the material itself (up to float32 and,
    /// for Mitsuba's Beckmann, Walter's rational G1).
    pub exact: bool,
    /// What was approximated, and how.
    pub notes: Vec<String>,
}

/// The export's error on a sample table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ExportError {
    /// The metric.
    pub metric: Metric,
    /// What the table is (`data FILE` or a synthetic table).
    pub measured_on: String,
    /// Metric RMSE of the fitted (source) material.
    pub fitted_metric_rmse: f64,
    /// Metric RMSE of the exported material (its equivalent).
    pub exported_metric_rmse: f64,
    /// exported / fitted (`null` when the fitted RMSE is 0: a synthetic
    /// table of the fitted material itself).
    pub ratio: Option<f64>,
    /// Relative RMSE (plain) of the exported material against the table.
    pub exported_relative_rmse: f64,
    /// With `--refit`: the metric RMSE of the target's model as fitted, in
    /// the data's own channels — before the export's conversions (spectral
    /// coefficients to RGB, the target's parameter forms).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub refit_metric_rmse: Option<f64>,
}

/// The record of one export: what was written, whether it is exact, and its
/// error.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ExportReport {
    /// The target.
    pub target: Target,
    /// The source model.
    pub source_model: ModelKind,
    /// Whether the target's model was fitted to data (`--refit`).
    pub refit: bool,
    /// True when the target renders the source material itself.
    pub exact: bool,
    /// What was approximated.
    pub notes: Vec<String>,
    /// The error.
    pub error: ExportError,
    /// The material the target renders, as brdfkit evaluates it.
    pub equivalent: Material,
}

/// Exports `material` to `target`: a mapping where the target has (or
/// converts into) the material's model, else a fit of the target's model to
/// a synthetic table of the material (see the module docs).
pub fn export(material: &Material, target: Target) -> Result<Export> {
    export_with(material, target, None)
}

/// [`export`], where a fit of the target's model (no mapping) is made on
/// `pairs`' direction pairs, channels and weights (the measured data's) with
/// the values of `material` there, instead of a synthetic table.
pub fn export_with(
    material: &Material,
    target: Target,
    pairs: Option<&SampleSet>,
) -> Result<Export> {
    match target {
        Target::Mitsuba => mitsuba::export(material, pairs),
        Target::Pbrt => pbrt::export(material, pairs),
        Target::Gltf => gltf::export(material, pairs),
        Target::Materialx | Target::Openpbr => materialx::export(material, target, pairs),
    }
}

/// The error measures of `source` and of the export's equivalent on
/// `samples` under `metric`.
#[must_use]
pub fn measure(
    source: &Material,
    exported: &Material,
    samples: &SampleSet,
    metric: Metric,
    measured_on: String,
) -> ExportError {
    let a = fit::errors(source.as_brdf(), samples, metric);
    let b = fit::errors(exported.as_brdf(), samples, metric);
    ExportError {
        metric,
        measured_on,
        fitted_metric_rmse: a.metric_rmse,
        exported_metric_rmse: b.metric_rmse,
        ratio: (a.metric_rmse > 0.0).then(|| b.metric_rmse / a.metric_rmse),
        exported_relative_rmse: b.relative_rmse,
        refit_metric_rmse: None,
    }
}

/// Samples of the synthetic table an export is measured on without data:
/// uniform over both hemispheres, seed 1.
pub const SYNTHETIC_SAMPLES: usize = 20_000;

/// A synthetic table of `m` (RGB channels when `m` has a non-constant
/// coefficient, mono otherwise): the table an export without data is
/// measured on, and the table a target's model is fitted to when no mapping
/// exists.
pub fn synthetic_table(m: &Material) -> Result<SampleSet> {
    let coloured = m.param_values().iter().any(|(_, v)| {
        matches!(
            v,
            ModelValue::Spectrum(Spectrum::Rgb(_) | Spectrum::Sampled { .. })
        )
    });
    synth::synthesize(
        m,
        &synth::SynthConfig {
            samples: SYNTHETIC_SAMPLES,
            seed: 1,
            channels: Some(if coloured {
                Channels::Rgb
            } else {
                Channels::Mono
            }),
            ..Default::default()
        },
    )
}

/// The model of `target` fitted to `samples` under `metric`: for Mitsuba and
/// pbrt a Cook–Torrance material in the renderer's own terms (Mitsuba:
/// Beckmann or GGX, separable Smith; pbrt: GGX, height-correlated Smith),
/// with an exact conductor Fresnel term (k = 0, η from the Schlick F0 of a
/// first fit, then the coefficients refitted with that η) or F ≡ 1
/// (Mitsuba's `material="none"`), the best of these by the metric; for glTF,
/// MaterialX and OpenPBR the `gltf` model (see [`refit_gltf`]).
pub fn refit(samples: &SampleSet, target: Target, metric: Metric) -> Result<Material> {
    match target {
        Target::Gltf | Target::Materialx | Target::Openpbr => refit_gltf(samples, metric),
        Target::Mitsuba => refit_microfacet(
            samples,
            metric,
            &[Distribution::Ggx, Distribution::Beckmann],
            Masking::Smith,
        ),
        Target::Pbrt => refit_microfacet(
            samples,
            metric,
            &[Distribution::Ggx],
            Masking::SmithCorrelated,
        ),
    }
}

fn config(metric: Metric, fixed: &str, kind: ModelKind) -> Result<FitConfig> {
    Ok(FitConfig {
        metric,
        fixed: crate::bases::Fixed::parse(fixed, &[kind.params()])?,
        ..FitConfig::default()
    })
}

/// η = (1 + √F0)/(1 − √F0): the dielectric (k = 0) with normal reflectance
/// F0 (F0 < 1).
#[must_use]
pub fn f0_to_eta(f0: f64) -> f64 {
    let s = f0.clamp(0.0, F0_MAX).sqrt();
    (1.0 + s) / (1.0 - s)
}

/// The largest F0 mapped to an η: (998/1000)², η = 999 (brdfkit accepts
/// η ≤ 1000).
pub const F0_MAX: f64 = 0.996004;

fn refit_microfacet(
    samples: &SampleSet,
    metric: Metric,
    dists: &[Distribution],
    g: Masking,
) -> Result<Material> {
    let mut best: Option<(f64, Material)> = None;
    let mut consider = |r: fit::FitReport| {
        let e = r.error.metric_rmse;
        if best.as_ref().is_none_or(|(b, _)| e < *b) {
            best = Some((e, r.material));
        }
    };
    let kind = ModelKind::CookTorrance;
    for d in dists {
        let base = format!("d={},g={}", d.name(), g.name());
        let schlick = fit::fit(samples, kind, &config(metric, &base, kind)?)?;
        let f0 = match &schlick.material {
            Material::CookTorrance(ct) => ct.f0().map_or(0.04, |s| s.at(550.0)),
            _ => 0.04,
        };
        let eta = f0_to_eta(f0);
        consider(fit::fit(
            samples,
            kind,
            &config(
                metric,
                &format!("{base},fresnel=conductor,eta={eta},k=0"),
                kind,
            )?,
        )?);
        consider(fit::fit(
            samples,
            kind,
            &config(metric, &format!("{base},f0=1"), kind)?,
        )?);
    }
    best.map(|(_, m)| m)
        .ok_or_else(|| Error::param("to", "no candidate model"))
}

/// The `gltf` model fitted to `samples` with ρd = 0 and ρs = 1 (a glTF
/// material), with a base colour per channel (the fitter alone fits one
/// shared by the channels) and the dielectric's specular amplitude searched
/// (`KHR_materials_specular`'s factor, `KHR_materials_ior`'s ior): from base
/// colours ρd/(1 − 0.04) of a Lambert fit, the fitter fits roughness and
/// metallic with the colours fixed (the amplitude by golden section around
/// it); then, in turn, each channel's base colour is fitted
/// with the shape fixed (golden-section search on the metric, R = A + c·B
/// being affine in c) and the shape refitted with those colours, until a
/// round lowers the error by less than 10⁻⁹ of it (at most 30 rounds).
pub fn refit_gltf(samples: &SampleSet, metric: Metric) -> Result<Material> {
    let kind = ModelKind::Gltf;
    let ch = samples.channels();
    // the start: each channel's base colour from a Lambert fit, ρd/(1 − 0.04)
    let lambert = fit::fit(
        samples,
        ModelKind::Lambert,
        &FitConfig {
            metric,
            ..FitConfig::default()
        },
    )?;
    let start = match &lambert.material {
        Material::Lambert(l) => ch.coefficient(
            &(0..ch.len())
                .map(|c| (l.rho_d().at(ch.wavelength(c)) / 0.96).clamp(0.0, 1.0))
                .collect::<Vec<f64>>(),
        ),
        _ => Spectrum::Constant(0.5),
    };
    // roughness and metallic for fixed colours at one dielectric amplitude,
    // each fit made once: the golden section's best point is where the
    // alternation starts, and a round whose colours stay repeats its fit
    let made: RefCell<Vec<(f64, Spectrum, Gltf)>> = RefCell::new(Vec::new());
    let shape_fit = |amp: f64, colours: &Spectrum| -> Result<Gltf> {
        let known = made
            .borrow()
            .iter()
            .find(|(a, c, _)| *a == amp && c == colours)
            .map(|(_, _, g)| g.clone());
        if let Some(g) = known {
            return Ok(g);
        }
        let (ior, w) = amplitude(amp);
        let mut cfg = config(
            metric,
            &format!("rho_d=0,rho_s=1,ior={ior},specular={w}"),
            kind,
        )?;
        cfg.fixed.set(
            crate::bases::find(kind.params(), "base_color")
                .ok_or_else(|| Error::param("base_color", "not in the table"))?,
            FixedValue::Spectrum(colours.clone()),
        )?;
        match fit::fit(samples, kind, &cfg)?.material {
            Material::Gltf(g) => {
                made.borrow_mut().push((amp, colours.clone(), g.clone()));
                Ok(g)
            }
            _ => Err(Error::param("model", "the gltf fit returned another model")),
        }
    };
    let error = |g: &Gltf| fit::errors(g, samples, metric).metric_rmse;
    // the dielectric's specular amplitude w·F0 (KHR_materials_specular's
    // specularFactor w below F0 = 0.04, KHR_materials_ior's ior above),
    // golden section in ln(w·F0) on [10⁻⁴, 0.44] with the start colours
    let ln_amp = golden_steps(
        |u| shape_fit(u.exp(), &start).map_or(f64::INFINITY, |g| error(&g)),
        1e-4f64.ln(),
        0.44f64.ln(),
        16,
    );
    // alternate: colours per channel for the shape, the shape for the colours
    let alternate = |amp: f64| -> Result<Gltf> {
        let mut m = shape_fit(amp, &start)?;
        for _ in 0..ROUNDS {
            let colours = per_channel_base(&m, samples, metric)?;
            m = m_with_base(&m, colours.clone())?;
            let next = shape_fit(amp, &colours)?;
            let (before, after) = (error(&m), error(&next));
            if after > before {
                break;
            }
            m = next;
            if before - after <= 1e-9 * before {
                break;
            }
        }
        let colours = per_channel_base(&m, samples, metric)?;
        m_with_base(&m, colours)
    };
    // the searched amplitude, or the core glTF one (F0 = 0.04, no
    // extension) when that ends at least as well
    let searched = alternate(ln_amp.exp())?;
    let core = alternate(crate::models::gltf::ior_to_f0(
        crate::models::gltf::DEFAULT_IOR,
    ))?;
    let m = if error(&core) <= error(&searched) {
        core
    } else {
        searched
    };
    Ok(Material::Gltf(m))
}

fn m_with_base(m: &Gltf, base: Spectrum) -> Result<Gltf> {
    Gltf::new(base, m.roughness(), m.metallic())?
        .with_ior(m.ior())?
        .with_specular(m.specular())?
        .with_masking(m.masking())
}

/// Each channel's best base colour in [0, 1] for the shape of `m`.
fn per_channel_base(m: &Gltf, samples: &SampleSet, metric: Metric) -> Result<Spectrum> {
    let ch = samples.channels();
    let pairs = samples.pairs();
    let n = samples.len();
    // A and B per sample: R(c) = A + c·B; A = R(0), B = R(1) − R(0).
    let at = |c: f64| -> Result<Vec<f64>> {
        let g = m_with_base(m, Spectrum::Constant(c))?;
        let mut out = vec![0.0; n];
        g.eval_batch(550.0, pairs.as_ref(), &mut out);
        Ok(out)
    };
    let a = at(0.0)?;
    let one = at(1.0)?;
    let b: Vec<f64> = one.iter().zip(&a).map(|(x, y)| x - y).collect();
    let y_max = samples
        .all_values()
        .iter()
        .flat_map(|c| c.iter())
        .fold(0.0f64, |s, &v| s.max(v));
    let floor = Metric::relative_floor(y_max);
    let w = samples.weight();
    let cos_i = &pairs.wi_z;
    let mut values = Vec::with_capacity(ch.len());
    for c in 0..ch.len() {
        let y = samples.values(c);
        let cost = |t: f64| -> f64 {
            (0..n)
                .map(|k| {
                    let r = metric.residual(a[k] + t * b[k], y[k], cos_i[k], floor);
                    w[k] * r * r
                })
                .sum()
        };
        values.push(golden(cost, 0.0, 1.0));
    }
    Ok(ch.coefficient(&values))
}

/// At most this many colour/shape rounds of the glTF refit.
const ROUNDS: usize = 30;

/// The (ior, specularFactor) of a dielectric specular amplitude w·F0:
/// w = amp/0.04 at ior 1.5 up to 0.04, then w = 1 and the ior of F0 = amp.
fn amplitude(amp: f64) -> (f64, f64) {
    let f0 = crate::models::gltf::ior_to_f0(crate::models::gltf::DEFAULT_IOR);
    if amp <= f0 {
        (crate::models::gltf::DEFAULT_IOR, (amp / f0).clamp(0.0, 1.0))
    } else {
        (f0_to_eta(amp).min(10.0), 1.0)
    }
}

/// The minimiser of a unimodal `f` on [lo, hi] (golden section, 60 steps,
/// both ends compared at the close).
fn golden(f: impl Fn(f64) -> f64, lo: f64, hi: f64) -> f64 {
    golden_steps(f, lo, hi, 60)
}

/// [`golden`] with `steps` steps.
fn golden_steps(f: impl Fn(f64) -> f64, lo: f64, hi: f64, steps: usize) -> f64 {
    let g = (5f64.sqrt() - 1.0) / 2.0;
    let (mut a, mut b) = (lo, hi);
    let mut x1 = b - g * (b - a);
    let mut x2 = a + g * (b - a);
    let (mut f1, mut f2) = (f(x1), f(x2));
    for _ in 0..steps {
        if f1 <= f2 {
            b = x2;
            x2 = x1;
            f2 = f1;
            x1 = b - g * (b - a);
            f1 = f(x1);
        } else {
            a = x1;
            x1 = x2;
            f1 = f2;
            x2 = a + g * (b - a);
            f2 = f(x2);
        }
    }
    let mid = 0.5 * (a + b);
    [lo, hi, mid]
        .into_iter()
        .map(|x| (x, f(x)))
        .min_by(|p, q| p.1.total_cmp(&q.1))
        .map_or(mid, |p| p.0)
}

/// A reflectance-like coefficient as linear sRGB in [0, 1] (a spectrum
/// through CIE 1931 under D65, white = 1), and whether that is exact.
#[must_use]
pub fn reflectance_rgb(s: &Spectrum) -> ([f64; 3], bool) {
    match s {
        Spectrum::Constant(v) => ([*v; 3], true),
        Spectrum::Rgb(v) => (*v, true),
        Spectrum::Sampled { .. } => {
            let xyz = crate::colour::xyz::spectrum_reflectance_to_xyz(s, Illuminant::D65);
            let rgb = crate::colour::srgb::xyz_to_linear_srgb(xyz);
            (rgb.map(|v| v.clamp(0.0, 1.0)), false)
        }
    }
}

/// An optical constant (η, k) per RGB channel: read at the bands'
/// representative wavelengths; exact unless sampled.
#[must_use]
pub fn constant_rgb(s: &Spectrum) -> ([f64; 3], bool) {
    match s {
        Spectrum::Constant(v) => ([*v; 3], true),
        Spectrum::Rgb(v) => (*v, true),
        Spectrum::Sampled { .. } => (RGB_WAVELENGTHS_NM.map(|l| s.at(l)), false),
    }
}

/// An RGB triple as a coefficient (a constant when the three are equal).
#[must_use]
pub fn spectrum_of(v: [f64; 3]) -> Spectrum {
    if v[0] == v[1] && v[1] == v[2] {
        Spectrum::Constant(v[0])
    } else {
        Spectrum::Rgb(v)
    }
}

/// The Fresnel term of a microfacet export.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FresnelRgb {
    /// F ≡ 1 (Mitsuba's `material="none"`; Schlick with F0 = 1).
    One,
    /// Exact conductor Fresnel with per-channel η, k (k = 0: a dielectric).
    Conductor {
        /// Real index.
        eta: [f64; 3],
        /// Extinction.
        k: [f64; 3],
    },
}

/// A diffuse term plus a microfacet lobe, in RGB: the common form of the
/// Mitsuba and pbrt exports, R = ρd/π + ρs·F·D·G/(4 cos θi cos θv).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Microfacet {
    /// Diffuse albedo.
    pub rho_d: [f64; 3],
    /// Specular scale.
    pub rho_s: [f64; 3],
    /// The NDF's α (Beckmann: RMS slope).
    pub alpha: f64,
    /// Distribution.
    pub d: Distribution,
    /// Masking.
    pub g: Masking,
    /// Fresnel.
    pub fresnel: FresnelRgb,
}

impl Microfacet {
    /// The brdfkit material of these parts.
    pub fn material(&self) -> Result<Material> {
        if self.rho_s.iter().all(|&v| v == 0.0) {
            return Ok(crate::models::Lambert::new(spectrum_of(self.rho_d))?.into());
        }
        let b = CookTorrance::builder(spectrum_of(self.rho_d), spectrum_of(self.rho_s), self.alpha)
            .distribution(self.d)
            .masking(self.g);
        Ok(match self.fresnel {
            FresnelRgb::One => b.schlick(Spectrum::Constant(1.0))?,
            FresnelRgb::Conductor { eta, k } => b.conductor(spectrum_of(eta), spectrum_of(k))?,
        }
        .into())
    }

    /// The parts of a Lambert or Cook–Torrance material with masking `g`
    /// (the target's), the approximations it takes written into `notes`;
    /// `None` for other models.
    pub fn from_material(m: &Material, g: Masking, notes: &mut Vec<String>) -> Option<Self> {
        let mut rgb = |name: &str, s: &Spectrum| {
            let (v, exact) = reflectance_rgb(s);
            if !exact {
                notes.push(format!(
                    "{name}: a spectrum, converted to linear sRGB (CIE 1931, D65) {v:?}"
                ));
            }
            v
        };
        match m {
            Material::Lambert(l) => Some(Microfacet {
                rho_d: rgb("rho_d", l.rho_d()),
                rho_s: [0.0; 3],
                alpha: 0.1,
                d: Distribution::Ggx,
                g,
                fresnel: FresnelRgb::One,
            }),
            Material::CookTorrance(ct) => {
                let rho_d = rgb("rho_d", ct.rho_d());
                let rho_s = rgb("rho_s", ct.rho_s());
                if ct.masking() != g {
                    notes.push(format!(
                        "masking g={} written as the target's g={} (approximate)",
                        ct.masking().name(),
                        g.name()
                    ));
                }
                let fresnel = match ct.fresnel() {
                    Fresnel::Schlick(f0) => {
                        let (f, _) = reflectance_rgb(f0);
                        if f.iter().all(|&v| v >= 1.0) {
                            FresnelRgb::One
                        } else {
                            let eta = f.map(f0_to_eta);
                            notes.push(format!(
                                "Schlick F0 {f:?} written as the exact Fresnel term with the same normal reflectance: conductor η = (1+√F0)/(1−√F0) = {eta:?}, k = 0 (approximate)"
                            ));
                            FresnelRgb::Conductor { eta, k: [0.0; 3] }
                        }
                    }
                    Fresnel::Dielectric(eta) => {
                        let (e, exact) = constant_rgb(eta);
                        if !exact {
                            notes.push(format!("eta: a spectrum, read at 610/550/465 nm: {e:?}"));
                        }
                        FresnelRgb::Conductor {
                            eta: e,
                            k: [0.0; 3],
                        }
                    }
                    Fresnel::Conductor(eta, k) => {
                        let (e, ex1) = constant_rgb(eta);
                        let (kk, ex2) = constant_rgb(k);
                        if !(ex1 && ex2) {
                            notes.push(format!(
                                "eta, k: spectra, read at 610/550/465 nm: {e:?}, {kk:?}"
                            ));
                        }
                        FresnelRgb::Conductor { eta: e, k: kk }
                    }
                };
                Some(Microfacet {
                    rho_d,
                    rho_s,
                    alpha: ct.m(),
                    d: ct.distribution(),
                    g,
                    fresnel,
                })
            }
            _ => None,
        }
    }
}

/// Formats a number for a file: shortest round-trip form of the f64.
#[must_use]
pub fn num(v: f64) -> String {
    let s = format!("{v}");
    if s.contains('e') || s.contains('.') || s.contains("inf") || s.contains("NaN") {
        s
    } else {
        format!("{s}.0")
    }
}

/// Three numbers joined by `sep`.
#[must_use]
pub fn num3(v: [f64; 3], sep: &str) -> String {
    v.map(num).join(sep)
}

/// The export of `m` by fitting `target`'s model to a synthetic table of
/// `m` (no mapping exists), with a note saying so.
pub(crate) fn via_fit(
    m: &Material,
    target: Target,
    pairs: Option<&SampleSet>,
) -> Result<(Material, String)> {
    let (table, what) = match pairs {
        Some(d) => (
            resample(m, d)?,
            format!("its values at the data's {} direction pairs", d.len()),
        ),
        None => (
            synthetic_table(m)?,
            format!("a synthetic table of it ({SYNTHETIC_SAMPLES} uniform samples, seed 1)"),
        ),
    };
    let fitted = refit(&table, target, Metric::L2)?;
    Ok((
        fitted,
        format!(
            "no {} mapping for a {} material: the target's model was fitted (l2) to {what}",
            target.name(),
            m.kind().name(),
        ),
    ))
}

/// The values of `m` at the direction pairs, channels and weights of `d`.
pub fn resample(m: &Material, d: &SampleSet) -> Result<SampleSet> {
    let p = d.pairs();
    let n = d.len();
    let ang: Vec<(f64, f64, f64, f64)> = (0..n)
        .map(|k| {
            let (ti, pi) = crate::geometry::dir_to_spherical(p.wi(k));
            let (tv, pv) = crate::geometry::dir_to_spherical(p.wv(k));
            (ti, pi, tv, pv)
        })
        .collect();
    SampleSet::from_brdf(
        m.as_brdf(),
        ang.iter().map(|a| a.0).collect(),
        ang.iter().map(|a| a.1).collect(),
        ang.iter().map(|a| a.2).collect(),
        ang.iter().map(|a| a.3).collect(),
        d.channels().clone(),
        Some(d.weight().to_vec()),
    )
}

/// A source read from `FIT.json`: the material, and the metric of the fit
/// when it is a fit report.
#[derive(Debug, Clone, PartialEq)]
pub struct Source {
    /// The material (a fit report's `material` field, or the object itself).
    pub material: Material,
    /// The fit's metric, when the file is a fit report.
    pub metric: Option<Metric>,
}

/// Reads a `fit --json` report or a material JSON (`{"model", "params"}`).
pub fn read_source(text: &str) -> Result<Source> {
    let bad = |e: serde_json::Error| Error::param("material", e.to_string());
    let v: serde_json::Value = serde_json::from_str(text).map_err(bad)?;
    let (m, metric) = match v.get("material") {
        Some(m) if m.is_object() => (
            m.clone(),
            v.get("metric")
                .and_then(|x| x.as_str())
                .map(Metric::parse)
                .transpose()?,
        ),
        _ => (v, None),
    };
    Ok(Source {
        material: serde_json::from_value(m).map_err(bad)?,
        metric,
    })
}

/// Exports `source` to `target` and measures the export on `data` (the
/// data the material was fitted to, named `data_name`) or, without data, on
/// [`synthetic_table`] of the source; with `refit`, the target's own model
/// is first fitted to `data` ([`refit`]) and that is exported.
pub fn export_measured(
    source: &Material,
    target: Target,
    data: Option<(&SampleSet, String)>,
    metric: Metric,
    refit_data: bool,
) -> Result<(Export, ExportReport)> {
    let exported_from = match (&data, refit_data) {
        (Some((s, _)), true) => refit(s, target, metric)?,
        (None, true) => return Err(Error::param("refit", "needs the data (--data FILE)")),
        _ => source.clone(),
    };
    let mut ex = export_with(&exported_from, target, data.as_ref().map(|(s, _)| *s))?;
    if refit_data {
        ex.notes.insert(
            0,
            format!(
                "refit: the target's model fitted to the data ({}); the exported error is that of the refit's export",
                metric.name()
            ),
        );
    }
    let error = match data {
        Some((s, name)) => {
            let mut e = measure(source, &ex.equivalent, s, metric, format!("data {name}"));
            if refit_data {
                e.refit_metric_rmse =
                    Some(fit::errors(exported_from.as_brdf(), s, metric).metric_rmse);
            }
            e
        }
        None => {
            let t = synthetic_table(source)?;
            measure(
                source,
                &ex.equivalent,
                &t,
                metric,
                format!(
                    "a synthetic table of the fitted material ({SYNTHETIC_SAMPLES} uniform samples, seed 1): the fitted RMSE is 0 there, the exported RMSE is the difference the export adds"
                ),
            )
        }
    };
    let report = ExportReport {
        target,
        source_model: source.kind(),
        refit: refit_data,
        exact: ex.exact && !refit_data,
        notes: ex.notes.clone(),
        error,
        equivalent: ex.equivalent.clone(),
    };
    Ok((ex, report))
}
