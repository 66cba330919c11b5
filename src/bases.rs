//! How a model describes itself, once, in its own file: its parameter table
//! and — for the fitter — its per-pair geometry and linear bases.
//!
//! Every model in brdfkit has the form
//!
//! R = ρd · 1/π + ρs · lobe(ωi, ωv; θ, t)
//!
//! with per-channel coefficients ρd, ρs entering linearly, shape parameters
//! θ shared by all channels (Phong's f; Cook–Torrance's m), and at most one
//! *mix* parameter t (Schlick's F0) on which the lobe depends affinely:
//! lobe = A(θ) + t·B(θ). A model implements [`FitModel`]: it splits the lobe
//! into a per-pair [`FitModel::Geom`] computed once per table from the
//! directions, a per-shape [`FitModel::Prepared`] computed once per shape
//! value, and [`FitModel::lobe`], which combines the two. The model's own
//! `eval` goes through the same three functions, so the fitter and the model
//! share one formula.
//!
//! The parameter table ([`ParamSpec`], Mitsuba's `traverse()` idea) is the
//! single place where a parameter's name, role, bounds, search range and
//! meaning are written: materials built from `k=v` lists, `--fix`, help
//! texts, reports and bounds checks all read it.
//!
//! This module sits below both `models/` and `fit/`: models implement the
//! trait, the fitter is generic over it.

use crate::brdf::{Brdf, DirectionPairs};
use crate::models::params::{Params, Value};
use crate::{Error, Result, Spectrum};
use glam::DVec3;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// What a parameter is to the fitter.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// A coefficient per channel that enters R linearly (ρd, ρs).
    Coefficient,
    /// A shape parameter: one number shared by all channels (f, m).
    Shape,
    /// A coefficient on which the lobe depends affinely (Schlick's F0): fitted
    /// as one value shared by the channels, solved inside the shape search.
    Mix,
    /// A coefficient of the model that the fitter does not search (η, k of
    /// the exact Fresnel terms): fix it to fit a model that uses it.
    Constant,
    /// An option word, one of the listed choices (the first is the default).
    Choice(&'static [&'static str]),
}

/// One row of a model's parameter table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParamSpec {
    /// The name in `k=v` lists, JSON and reports.
    pub name: &'static str,
    /// What it is.
    pub role: Role,
    /// Accepted values (closed, unless `open_below`).
    pub range: (f64, f64),
    /// Whether the lower end of `range` is excluded.
    pub open_below: bool,
    /// The fitter's default search range (shape parameters).
    pub search: (f64, f64),
    /// Whether the fitter searches it in log space.
    pub log: bool,
    /// A one-line meaning, for help texts.
    pub meaning: &'static str,
    /// Values (in the parameter's units) that the fitter's scan grid always
    /// includes besides its even points: configurations where the loss has a
    /// kink or a basin narrower than a grid cell (Lafortune's ψ = ±π/4, its
    /// mirror and retro lobes, where a lobe with n at its bound may fit a
    /// table's exact-peak samples alone).
    pub marks: &'static [f64],
}

impl ParamSpec {
    /// A per-channel coefficient in [0, 1].
    #[must_use]
    pub const fn coefficient(name: &'static str, meaning: &'static str) -> Self {
        ParamSpec {
            name,
            role: Role::Coefficient,
            range: (0.0, 1.0),
            open_below: false,
            search: (0.0, 1.0),
            log: false,
            meaning,
            marks: &[],
        }
    }

    /// A shape parameter accepted in `range` and searched in `search`, in log
    /// space.
    #[must_use]
    pub const fn log_shape(
        name: &'static str,
        range: (f64, f64),
        open_below: bool,
        search: (f64, f64),
        meaning: &'static str,
    ) -> Self {
        ParamSpec {
            name,
            role: Role::Shape,
            range,
            open_below,
            search,
            log: true,
            meaning,
            marks: &[],
        }
    }

    /// An option with its choices (the first is the default).
    #[must_use]
    pub const fn choice(
        name: &'static str,
        choices: &'static [&'static str],
        meaning: &'static str,
    ) -> Self {
        ParamSpec {
            name,
            role: Role::Choice(choices),
            range: (0.0, 0.0),
            open_below: false,
            search: (0.0, 0.0),
            log: false,
            meaning,
            marks: &[],
        }
    }

    /// A value of `role` with its own range and search range.
    #[must_use]
    pub const fn with(
        name: &'static str,
        role: Role,
        range: (f64, f64),
        open_below: bool,
        meaning: &'static str,
    ) -> Self {
        ParamSpec {
            name,
            role,
            range,
            open_below,
            search: range,
            log: false,
            meaning,
            marks: &[],
        }
    }

    /// The range as text: `[1, 1e8]`, `(0, 10]`.
    #[must_use]
    pub fn range_text(&self) -> String {
        format!(
            "{}{}, {}]",
            if self.open_below { "(" } else { "[" },
            fmt_bound(self.range.0),
            fmt_bound(self.range.1)
        )
    }

    /// Whether `v` is an accepted value.
    #[must_use]
    pub fn accepts(&self, v: f64) -> bool {
        let above = if self.open_below {
            v > self.range.0
        } else {
            v >= self.range.0
        };
        v.is_finite() && above && v <= self.range.1
    }

    /// Checks a scalar against the range; the error names the parameter.
    pub fn check(&self, v: f64) -> Result<f64> {
        if self.accepts(v) {
            Ok(v)
        } else {
            Err(Error::param(
                self.name,
                format!("{v} is outside {}", self.range_text()),
            ))
        }
    }

    /// Checks every value of a coefficient against the range.
    pub fn check_spectrum(&self, s: &Spectrum) -> Result<()> {
        for v in s.values() {
            self.check(v)?;
        }
        Ok(())
    }

    /// The choices of an option (empty for other roles).
    #[must_use]
    pub fn choices(&self) -> &'static [&'static str] {
        match self.role {
            Role::Choice(c) => c,
            _ => &[],
        }
    }

    /// The search coordinate of a value (ln v for log parameters).
    #[inline]
    #[must_use]
    pub fn to_coord(&self, v: f64) -> f64 {
        if self.log {
            v.ln()
        } else {
            v
        }
    }

    /// The value of a search coordinate.
    #[inline]
    #[must_use]
    pub fn from_coord(&self, u: f64) -> f64 {
        if self.log {
            u.exp()
        } else {
            u
        }
    }
}

fn fmt_bound(v: f64) -> String {
    if v != 0.0 && (v.abs() >= 1e4 || v.abs() < 1e-3) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// The spec called `name` in `table`.
#[must_use]
pub fn find(table: &'static [ParamSpec], name: &str) -> Option<&'static ParamSpec> {
    table.iter().find(|p| p.name == name)
}

/// A parameter value in a report: a shape parameter is a number, a
/// per-channel coefficient an array in channel order, an option a word.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum ParamValue {
    /// A scalar (f, m, or a coefficient of a single-channel table).
    Number(f64),
    /// One value per channel.
    Channels(Vec<f64>),
    /// An option (`lobe`, `d`, …).
    Word(String),
}

/// A fixed (not fitted) value, typed by the parameter's role.
#[derive(Debug, Clone, PartialEq)]
pub enum FixedValue {
    /// A coefficient, mix or constant: a number, RGB or sampled spectrum.
    Spectrum(Spectrum),
    /// A shape parameter.
    Number(f64),
    /// An option: one of the spec's choices.
    Choice(&'static str),
}

/// Fixed parameters and options, checked against parameter tables: every
/// name is a parameter of at least one of the tables, every value has the
/// type of its role and lies in its range.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Fixed {
    values: BTreeMap<&'static str, FixedValue>,
}

impl Fixed {
    /// No fixed parameters.
    #[must_use]
    pub fn none() -> Self {
        Fixed::default()
    }

    /// Parses a `k=v,…` list against the parameter tables `tables` (the
    /// union of their names is accepted; a name two tables share must have
    /// the same role in both).
    ///
    /// ```
    /// # use brdfkit::bases::Fixed;
    /// # use brdfkit::models::ModelKind;
    /// let f = Fixed::parse("f=50,lobe=halfway", &[ModelKind::Phong.params()]).unwrap();
    /// assert_eq!(f.number("f"), Some(50.0));
    /// assert!(Fixed::parse("rho_D=0.3", &[ModelKind::Phong.params()]).is_err());
    /// assert!(Fixed::parse("f=0", &[ModelKind::Phong.params()]).is_err());
    /// ```
    pub fn parse(text: &str, tables: &[&'static [ParamSpec]]) -> Result<Self> {
        Self::from_params(&Params::parse(text)?, tables)
    }

    /// [`Fixed::parse`] on an already parsed list.
    pub fn from_params(p: &Params, tables: &[&'static [ParamSpec]]) -> Result<Self> {
        let mut values = BTreeMap::new();
        for key in p.keys() {
            let spec = tables
                .iter()
                .find_map(|t| find(t, key))
                .ok_or_else(|| unknown(key, tables))?;
            // unwrap-free: `key` came from `p.keys()`
            let Some(v) = p.get(key) else { continue };
            values.insert(spec.name, typed(spec, v)?);
        }
        Ok(Fixed { values })
    }

    /// Sets a value (checked against `spec`).
    pub fn set(&mut self, spec: &'static ParamSpec, v: FixedValue) -> Result<()> {
        match (&spec.role, &v) {
            (Role::Shape, FixedValue::Number(x)) => {
                spec.check(*x)?;
            }
            (Role::Coefficient | Role::Mix | Role::Constant, FixedValue::Spectrum(s)) => {
                spec.check_spectrum(s)?;
            }
            (Role::Choice(c), FixedValue::Choice(w)) if c.contains(w) => {}
            _ => return Err(Error::param(spec.name, "a value of the wrong kind")),
        }
        self.values.insert(spec.name, v);
        Ok(())
    }

    /// The value of `name`, if fixed.
    #[must_use]
    pub fn get(&self, name: &str) -> Option<&FixedValue> {
        self.values.get(name)
    }

    /// A fixed coefficient.
    #[must_use]
    pub fn spectrum(&self, name: &str) -> Option<&Spectrum> {
        match self.values.get(name) {
            Some(FixedValue::Spectrum(s)) => Some(s),
            _ => None,
        }
    }

    /// A fixed shape parameter.
    #[must_use]
    pub fn number(&self, name: &str) -> Option<f64> {
        match self.values.get(name) {
            Some(FixedValue::Number(v)) => Some(*v),
            _ => None,
        }
    }

    /// A fixed option word.
    #[must_use]
    pub fn choice(&self, name: &str) -> Option<&'static str> {
        match self.values.get(name) {
            Some(FixedValue::Choice(w)) => Some(w),
            _ => None,
        }
    }

    /// The fixed names.
    pub fn names(&self) -> impl Iterator<Item = &'static str> + '_ {
        self.values.keys().copied()
    }

    /// True when nothing is fixed.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }

    /// The entries whose names are in `table`.
    #[must_use]
    pub fn restricted(&self, table: &'static [ParamSpec]) -> Fixed {
        Fixed {
            values: self
                .values
                .iter()
                .filter(|(k, _)| find(table, k).is_some())
                .map(|(k, v)| (*k, v.clone()))
                .collect(),
        }
    }

    /// Errors on the first entry not in `table` (`model` names the table).
    pub fn check_known(&self, model: &str, table: &'static [ParamSpec]) -> Result<()> {
        for k in self.values.keys() {
            if find(table, k).is_none() {
                return Err(unknown_for(k, model, table));
            }
        }
        Ok(())
    }

    /// The option `name` of `table` parsed with `parse`, or its default (the
    /// first choice) when not fixed.
    pub fn option<T>(
        &self,
        table: &'static [ParamSpec],
        name: &str,
        parse: impl Fn(&str) -> Option<T>,
    ) -> Result<T> {
        let spec = find(table, name).ok_or_else(|| Error::param(name, "not an option"))?;
        let word = self
            .choice(name)
            .or_else(|| spec.choices().first().copied())
            .ok_or_else(|| Error::param(name, "an option without choices"))?;
        parse(word).ok_or_else(|| {
            Error::param(
                name,
                format!("`{word}` is not one of {}", spec.choices().join("|")),
            )
        })
    }
}

fn unknown(key: &str, tables: &[&'static [ParamSpec]]) -> Error {
    let mut known: Vec<&str> = tables
        .iter()
        .flat_map(|t| t.iter().map(|p| p.name))
        .collect();
    known.sort_unstable();
    known.dedup();
    Error::param(
        key,
        format!("unknown parameter (known: {})", known.join(", ")),
    )
}

fn unknown_for(key: &str, model: &str, table: &'static [ParamSpec]) -> Error {
    let known: Vec<&str> = table.iter().map(|p| p.name).collect();
    Error::param(
        key,
        format!(
            "unknown parameter for {model} (known: {})",
            known.join(", ")
        ),
    )
}

/// A text value typed by its spec's role and checked against its range.
fn typed(spec: &'static ParamSpec, v: &Value) -> Result<FixedValue> {
    let out = match spec.role {
        Role::Coefficient | Role::Mix | Role::Constant => {
            FixedValue::Spectrum(v.spectrum(spec.name)?)
        }
        Role::Shape => FixedValue::Number(v.number(spec.name)?),
        Role::Choice(choices) => {
            let w = v.word(spec.name).map_err(|_| {
                Error::param(spec.name, format!("expected one of {}", choices.join("|")))
            })?;
            let c = choices.iter().find(|c| **c == w).ok_or_else(|| {
                Error::param(
                    spec.name,
                    format!("`{w}` is not one of {}", choices.join("|")),
                )
            })?;
            FixedValue::Choice(c)
        }
    };
    let mut f = Fixed::default();
    f.set(spec, out.clone())?;
    Ok(out)
}

/// `out[i] = geom(ωi, ωv)` of pair `start + i` of `p`, in a loop over
/// slices of exactly `out.len()` (no bounds check inside it, so that a
/// branch-free `geom` vectorises).
///
/// # Panics
/// When `p` has fewer than `start + out.len()` pairs.
#[inline(always)]
pub fn geoms_with<G>(
    p: &DirectionPairs,
    start: usize,
    out: &mut [G],
    geom: impl Fn(DVec3, DVec3) -> G,
) {
    let r = start..start + out.len();
    let (ix, iy, iz) = (&p.wi_x[r.clone()], &p.wi_y[r.clone()], &p.wi_z[r.clone()]);
    let (vx, vy, vz) = (&p.wv_x[r.clone()], &p.wv_y[r.clone()], &p.wv_z[r]);
    for (i, g) in out.iter_mut().enumerate() {
        *g = geom(
            DVec3::new(ix[i], iy[i], iz[i]),
            DVec3::new(vx[i], vy[i], vz[i]),
        );
    }
}

/// A model as the fitter sees it: the parameter table, the per-pair
/// geometry, the per-shape preparation and the lobe that combines them.
///
/// The model's [`Brdf`] implementation must be
/// `ρd/π + ρs·(A + t·B)` with `[A, B] = lobe(opts, geom(opts, ωi, ωv),
/// prepare(opts, θ))` — the same functions — so that the fitter's prediction
/// equals the fitted material's `eval` (tested for every model and option).
pub trait FitModel: Brdf + Clone + Sized + 'static {
    /// Typed options and constants fixed for a fit (lobe, norm; d, g and the
    /// Fresnel term with its η, k).
    type Options: Clone + std::fmt::Debug + PartialEq + Send + Sync;
    /// Per-pair geometry, computed once per table. Its `Default` fills the
    /// pairs below the horizon, where the fitter never calls the lobe.
    type Geom: Copy + Default + Send + Sync;
    /// Per-shape constants, computed once per shape value.
    type Prepared: Copy + Send + Sync;

    /// The model's name (`phong`).
    const NAME: &'static str;
    /// The parameter table: every parameter and option of the model.
    const PARAMS: &'static [ParamSpec];
    /// Whether the model has a specular lobe (false: ρd alone).
    const HAS_LOBE: bool = true;
    /// Whether the model has the separate diffuse term ρd/π. When false the
    /// model is R = ρ·(A + t·B): its single per-channel coefficient ρ is the
    /// table's first [`Role::Coefficient`] row, the fitter fits it as the
    /// lobe's coefficient with the diffuse coefficient held at 0, reports it
    /// under that row's name, and [`FitModel::assemble`] and [`eval_pair`]
    /// receive it as `rho_d` (their `rho_s` is then unused).
    const DIFFUSE: bool = true;

    /// The options and constants from fixed values; errors name the
    /// parameter (a constant the options do not use, one they need but lack).
    fn options(fixed: &Fixed) -> Result<Self::Options>;

    /// The options the fitter may choose between when `fixed` leaves one
    /// open (Phong's lobe); by default just [`FitModel::options`].
    fn candidates(fixed: &Fixed) -> Result<Vec<Self::Options>> {
        Ok(vec![Self::options(fixed)?])
    }

    /// The options as `k=v` text, for notes (`lobe=mirror`).
    fn options_text(opts: &Self::Options) -> String {
        format!("{opts:?}")
    }

    /// Whether the lobe has the mix parameter (B is used) under `opts`.
    fn mixes(_opts: &Self::Options) -> bool {
        false
    }

    /// The geometry of a pair with both directions strictly above the
    /// horizon.
    fn geom(opts: &Self::Options, wi: DVec3, wv: DVec3) -> Self::Geom;

    /// [`FitModel::geom`] of the pairs `start..start + out.len()` of `p`
    /// into `out`, for the fitter's set-up: every pair, those below the
    /// horizon included (their values are replaced; `geom` must not panic
    /// there). The default is the loop of [`geoms_with`] over `geom`. A model
    /// whose options choose between formulas overrides it to make that
    /// choice once, outside the loop: read inside it, the choice is a branch
    /// the compiler does not move out, and the loop stays scalar (Phong's
    /// lobe on a 1M-row table: 15.6 ms scalar, 4.7 ms with it chosen
    /// outside).
    #[inline(always)]
    fn geoms(opts: &Self::Options, p: &DirectionPairs, start: usize, out: &mut [Self::Geom]) {
        geoms_with(
            p,
            start,
            out,
            #[inline(always)]
            |wi, wv| Self::geom(opts, wi, wv),
        );
    }

    /// The per-shape constants for shape values `shape` (in the order of the
    /// table's [`Role::Shape`] rows).
    fn prepare(opts: &Self::Options, shape: &[f64]) -> Self::Prepared;

    /// The lobe's parts [A, B] at one pair: lobe = A + t·B.
    fn lobe(opts: &Self::Options, g: &Self::Geom, p: &Self::Prepared) -> [f64; 2];

    /// The lobe's parts and their derivatives with respect to each shape
    /// parameter's search coordinate (ln θ for log parameters), into
    /// `grad[j]`. The default is a central difference of [`FitModel::lobe`]
    /// in each coordinate (step 10⁻⁵); models override it with their
    /// analytic forms.
    fn lobe_grad(
        opts: &Self::Options,
        g: &Self::Geom,
        shape: &[f64],
        grad: &mut [[f64; 2]],
    ) -> [f64; 2] {
        let v = Self::lobe(opts, g, &Self::prepare(opts, shape));
        let specs = shape_specs(Self::PARAMS);
        let h = 1e-5;
        let mut s = [0.0; 3];
        for (j, gj) in grad.iter_mut().enumerate().take(shape.len()) {
            s[..shape.len()].copy_from_slice(shape);
            let u = specs[j].to_coord(shape[j]);
            s[j] = specs[j].from_coord(u + h);
            let a = Self::lobe(opts, g, &Self::prepare(opts, &s[..shape.len()]));
            s[j] = specs[j].from_coord(u - h);
            let b = Self::lobe(opts, g, &Self::prepare(opts, &s[..shape.len()]));
            *gj = [(a[0] - b[0]) / (2.0 * h), (a[1] - b[1]) / (2.0 * h)];
        }
        v
    }

    /// How far a pair lies from the lobe's peak: the lobe is below e^−50 of
    /// its peak scale wherever `reach · sharpness(θ) > 50`. 0 (the default)
    /// for a lobe that may matter everywhere; +∞ where the lobe is exactly 0.
    fn reach(_opts: &Self::Options, _g: &Self::Geom) -> f64 {
        0.0
    }

    /// The sharpness of the lobe at shape `shape` (see [`FitModel::reach`]);
    /// 0 by default.
    fn sharpness(_opts: &Self::Options, _shape: &[f64]) -> f64 {
        0.0
    }

    /// The material with these values (`rho_s`, `shape`, `mix` are ignored
    /// by a model without a lobe; `rho_s` by a model without the diffuse
    /// term, whose coefficient is `rho_d`: see [`FitModel::DIFFUSE`]).
    /// Checks every range.
    fn assemble(
        opts: &Self::Options,
        rho_d: Spectrum,
        rho_s: Spectrum,
        shape: &[f64],
        mix: Option<Spectrum>,
    ) -> Result<Self>;

    /// The material whose every parameter is in `fixed`: the options from
    /// the fixed values, then every coefficient, shape and mix value the
    /// options need. Models with spectral constants override it.
    fn from_fixed(fixed: &Fixed) -> Result<Self> {
        let opts = Self::options(fixed)?;
        let need = |name: &str| -> Result<Spectrum> {
            fixed
                .spectrum(name)
                .cloned()
                .ok_or_else(|| Error::param(name, "missing"))
        };
        let rho_d = need(first_coefficient(Self::PARAMS))?;
        let rho_s = if Self::HAS_LOBE && Self::DIFFUSE {
            need("rho_s")?
        } else {
            Spectrum::Constant(0.0)
        };
        let shape = shape_specs(Self::PARAMS)
            .iter()
            .map(|s| {
                fixed
                    .number(s.name)
                    .ok_or_else(|| Error::param(s.name, "missing"))
            })
            .collect::<Result<Vec<f64>>>()?;
        let mix = match mix_spec(Self::PARAMS) {
            Some(s) if Self::mixes(&opts) => Some(need(s.name)?),
            _ => None,
        };
        Self::assemble(&opts, rho_d, rho_s, &shape, mix)
    }

    /// Every parameter and option of this material, in table order, for
    /// reports.
    fn param_values(&self) -> Vec<(&'static str, ModelValue)>;
}

/// A parameter's value in a material.
#[derive(Debug, Clone, PartialEq)]
pub enum ModelValue {
    /// A coefficient.
    Spectrum(Spectrum),
    /// A shape parameter.
    Number(f64),
    /// An option.
    Word(&'static str),
}

/// The shape rows of a table, in order.
#[must_use]
pub fn shape_specs(table: &'static [ParamSpec]) -> Vec<&'static ParamSpec> {
    table.iter().filter(|p| p.role == Role::Shape).collect()
}

/// The name of a table's first coefficient row: `rho_d` in every table
/// that has one (the name a model without the diffuse term reports its
/// single coefficient under; see [`FitModel::DIFFUSE`]).
#[must_use]
pub fn first_coefficient(table: &'static [ParamSpec]) -> &'static str {
    table
        .iter()
        .find(|p| p.role == Role::Coefficient)
        .map_or("rho_d", |p| p.name)
}

/// The mix row of a table, if any.
#[must_use]
pub fn mix_spec(table: &'static [ParamSpec]) -> Option<&'static ParamSpec> {
    table.iter().find(|p| p.role == Role::Mix)
}

/// R of a model at one pair through its own bases: ρd/π + ρs·(A + t·B), 0
/// unless both directions are above the horizon — for a model without the
/// diffuse term ([`FitModel::DIFFUSE`] false) ρd·(A + t·B), its single
/// coefficient passed as `rho_d` (`rho_s` unused). Models call this from
/// their `eval_dir`.
#[inline(always)]
#[must_use]
pub fn eval_pair<M: FitModel>(
    opts: &M::Options,
    prepared: &M::Prepared,
    rho_d: f64,
    rho_s: f64,
    mix: f64,
    wi: DVec3,
    wv: DVec3,
) -> f64 {
    if wi.z <= 0.0 || wv.z <= 0.0 {
        return 0.0;
    }
    if !M::DIFFUSE {
        if rho_d == 0.0 {
            return 0.0;
        }
        let [a, b] = M::lobe(opts, &M::geom(opts, wi, wv), prepared);
        return rho_d * (a + mix * b);
    }
    let diffuse = rho_d * crate::geometry::INV_PI;
    if rho_s == 0.0 || !M::HAS_LOBE {
        return diffuse;
    }
    let [a, b] = M::lobe(opts, &M::geom(opts, wi, wv), prepared);
    diffuse + rho_s * (a + mix * b)
}
