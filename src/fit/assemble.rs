//! The last step of a fit: the fitted [`Material`] from the solution, and
//! the report's parameters, standard errors and undetermined parameters —
//! all read from the material and the model's parameter table.

use super::objective::Axis;
use super::polish::{Free, Index};
use super::problem::Solution;
use crate::bases::{first_coefficient, mix_spec, FitModel, ModelValue, ParamValue};
use crate::models::{Material, Sum};
use crate::spectrum::Channels;
use crate::{Result, Spectrum};
use std::collections::BTreeMap;

/// What the fit found, for assembling.
pub(crate) struct Fitted<'a, M: FitModel> {
    pub opts: &'a M::Options,
    pub channels: &'a Channels,
    pub x: &'a Solution,
    pub std_err: &'a [Option<f64>],
    pub free: &'a Free,
    /// The fixed mix per channel, when it was fixed.
    pub mix_fixed: Option<&'a [f64]>,
    /// JᵀWJ of the final point (the polish's layout).
    pub jtj: &'a nalgebra::DMatrix<f64>,
    /// Per lobe, the samples where the lobe is above 10⁻³ of its peak
    /// (counted up to `SUPPORT_CAP`).
    pub support: Vec<usize>,
}

/// The assembled parts of a report.
pub(crate) type Assembled = (
    Material,
    BTreeMap<String, ParamValue>,
    BTreeMap<String, ParamValue>,
    Vec<String>,
    Vec<String>,
);

/// The name of parameter `name` of lobe `l` (`m`, `m_2`).
fn lobe_name(name: &str, l: usize) -> String {
    if l == 0 {
        name.to_string()
    } else {
        format!("{name}_{}", l + 1)
    }
}

/// The report name of the lobes' coefficient: `rho_s`, or the table's
/// first coefficient for a model without the diffuse term.
fn lobe_coefficient<M: FitModel>() -> &'static str {
    if M::DIFFUSE {
        "rho_s"
    } else {
        first_coefficient(M::PARAMS)
    }
}

/// A report value of a material's parameter: a constant is a number, a
/// per-channel coefficient its values in channel order.
fn report_value(v: &ModelValue, ch: &Channels) -> ParamValue {
    match v {
        ModelValue::Number(x) => ParamValue::Number(*x),
        ModelValue::Word(w) => ParamValue::Word((*w).to_string()),
        ModelValue::Spectrum(Spectrum::Constant(x)) => ParamValue::Number(*x),
        ModelValue::Spectrum(s) => {
            ParamValue::Channels((0..ch.len()).map(|c| s.at(ch.wavelength(c))).collect())
        }
    }
}

/// Builds the material, the report's parameters and standard errors, and
/// flags the parameters the data leave undetermined.
pub(crate) fn assemble<M: FitModel + Into<Material>>(f: &Fitted<'_, M>) -> Result<Assembled> {
    let ch = f.channels;
    let nc = ch.len();
    let x = f.x;
    let lobes = x.rho_s.len();
    let mut notes = Vec::new();
    let mut undetermined = Vec::new();
    let mut shape = x.shape.clone();
    // A lobe with ρs = 0 in every channel: its shape (and the mix) cannot be
    // determined; report the lower end of the search range.
    for l in 0..lobes {
        if x.rho_s[l].iter().any(|&r| r > 1e-12) {
            continue;
        }
        for a in f.free.space.axes.iter().filter(|a| a.lobe == l) {
            let name = lobe_name(a.spec.name, l);
            let lo = a.spec.from_coord(a.range.0);
            shape[l][a.j] = lo;
            notes.push(format!(
                "{name} undetermined: the fitted {} is 0 (no lobe in the data); reported at the lower end of its search range, {lo}",
                lobe_name(lobe_coefficient::<M>(), l)
            ));
            undetermined.push(name);
        }
        if f.free.mix && lobes == 1 {
            if let Some(spec) = mix_spec(M::PARAMS) {
                undetermined.push(spec.name.to_string());
                notes.push(format!(
                    "{} undetermined: the fitted {} is 0",
                    spec.name,
                    lobe_coefficient::<M>()
                ));
            }
        }
    }
    let mix = mix_spec(M::PARAMS).filter(|_| M::mixes(f.opts)).map(|_| {
        match f.mix_fixed {
            Some(t) => ch.coefficient(t),
            // fitted: one value shared by the channels
            None => Spectrum::Constant(x.mix.first().copied().unwrap_or(0.0)),
        }
    });
    // part l: the diffuse coefficient on the first part only; a model
    // without the diffuse term takes its lobe's coefficient as `rho_d`
    let part = |l: usize| {
        let lobe = x
            .rho_s
            .get(l)
            .map_or(Spectrum::Constant(0.0), |r| ch.coefficient(r));
        let (rho_d, rho_s) = match (M::DIFFUSE, l) {
            (false, _) => (lobe, Spectrum::Constant(0.0)),
            (true, 0) => (ch.coefficient(&x.rho_d), lobe),
            (true, _) => (ch.coefficient(&vec![0.0; nc]), lobe),
        };
        let s = shape.get(l).cloned().unwrap_or_default();
        M::assemble(f.opts, rho_d, rho_s, &s, mix.clone()).map(Into::into)
    };
    let material = if lobes <= 1 {
        part(0)?
    } else {
        let parts = (0..lobes).map(part).collect::<Result<Vec<Material>>>()?;
        Material::Sum(Sum::new(parts)?)
    };
    let params = material
        .param_values()
        .iter()
        .map(|(k, v)| (k.clone(), report_value(v, ch)))
        .collect();
    let mut std_errors = std_errors::<M>(f, &shape);
    for (name, why) in unidentified::<M>(f) {
        std_errors.remove(&name);
        if !undetermined.contains(&name) {
            notes.push(format!("{name} undetermined: {why}"));
            undetermined.push(name);
        }
    }
    // an undetermined parameter has no standard error
    for name in &undetermined {
        std_errors.remove(name);
    }
    Ok((material, params, std_errors, undetermined, notes))
}

/// The layout's names: ρd, each lobe's ρs, the shape axes, the mix (as
/// [`Index`] orders them), with the channel of per-channel entries.
fn layout_names<M: FitModel>(f: &Fitted<'_, M>) -> Vec<String> {
    let nc = f.channels.len();
    let lobes = f.x.rho_s.len();
    let mut v: Vec<String> = (0..nc).map(|_| "rho_d".to_string()).collect();
    for l in 0..lobes {
        v.extend((0..nc).map(|_| lobe_name(lobe_coefficient::<M>(), l)));
    }
    for a in &f.free.space.axes {
        v.push(lobe_name(a.spec.name, a.lobe));
    }
    v.push(mix_spec(M::PARAMS).map_or("mix", |s| s.name).to_string());
    v
}

/// The free parameters the data cannot fix, with the reason: no sample
/// depends on it (a zero column of J), it is confounded with others (a
/// near-zero eigenvalue, below 10⁻¹⁰ of the largest, of JᵀWJ scaled to unit
/// diagonal), or its lobe is above 10⁻³ of its peak at fewer samples than
/// the lobe has parameters.
fn unidentified<M: FitModel>(f: &Fitted<'_, M>) -> Vec<(String, String)> {
    let names = layout_names(f);
    let nc = f.channels.len();
    let lobes = f.x.rho_s.len();
    let idx = Index {
        nc,
        lobes,
        axes: f.free.space.axes.len(),
    };
    let free: Vec<usize> = (0..names.len())
        .filter(|&i| {
            if i < nc {
                f.free.rho_d[i]
            } else if i < idx.axis(0) {
                f.free.rho_s[(i - nc) / nc][(i - nc) % nc]
            } else if i < idx.mix() {
                true
            } else {
                f.free.mix
            }
        })
        .collect();
    let mut out: Vec<(String, String)> = Vec::new();
    let mut add = |i: usize, why: String| {
        if !out.iter().any(|(n, _)| *n == names[i]) {
            out.push((names[i].clone(), why));
        }
    };
    let jtj = f.jtj;
    let live: Vec<usize> = free
        .iter()
        .copied()
        .filter(|&i| jtj[(i, i)] > 0.0)
        .collect();
    for &i in free
        .iter()
        .filter(|&&i| jtj[(i, i)].is_nan() || jtj[(i, i)] <= 0.0)
    {
        add(i, "no sample depends on it".into());
    }
    if !live.is_empty() {
        let k = live.len();
        let c = nalgebra::DMatrix::<f64>::from_fn(k, k, |a, b| {
            let (i, j) = (live[a], live[b]);
            jtj[(i, j)] / (jtj[(i, i)] * jtj[(j, j)]).sqrt()
        });
        let eig = c.symmetric_eigen();
        let top = eig.eigenvalues.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for (e, lam) in eig.eigenvalues.iter().enumerate() {
            if *lam < 1e-10 * top {
                for a in 0..k {
                    if eig.eigenvectors[(a, e)].abs() > 0.3 {
                        add(
                            live[a],
                            "confounded with other parameters (JᵀWJ is singular along it)".into(),
                        );
                    }
                }
            }
        }
    }
    for (l, &n) in f.support.iter().enumerate() {
        let lobe_params =
            1 + f.free.space.axes.iter().filter(|a| a.lobe == l).count() + usize::from(f.free.mix);
        let has_lobe = f.x.rho_s[l].iter().any(|&r| r > 1e-12);
        if has_lobe && n < lobe_params + 1 {
            let why = format!(
                "its lobe is above 10⁻³ of its peak at only {n} sample(s), fewer than its {lobe_params} parameters + 1"
            );
            for (a, ax) in f.free.space.axes.iter().enumerate() {
                if ax.lobe == l {
                    add(idx.axis(a), why.clone());
                }
            }
            if f.free.mix {
                add(idx.mix(), why.clone());
            }
            for c in 0..nc {
                if f.free.rho_s[l][c] {
                    add(idx.rho_s(l, c), why.clone());
                }
            }
        }
    }
    out
}

/// The standard errors by report name; shape parameters searched in log
/// space by the delta method, σ_θ = θ·σ_ln θ.
fn std_errors<M: FitModel>(f: &Fitted<'_, M>, shape: &[Vec<f64>]) -> BTreeMap<String, ParamValue> {
    let nc = f.channels.len();
    let lobes = f.x.rho_s.len();
    let idx = Index {
        nc,
        lobes,
        axes: f.free.space.axes.len(),
    };
    let se = f.std_err;
    let mut out = BTreeMap::new();
    let mut channel = |name: String, at: &dyn Fn(usize) -> usize| {
        if (0..nc).all(|c| se[at(c)].is_none()) {
            return;
        }
        let v: Vec<f64> = (0..nc).map(|c| se[at(c)].unwrap_or(0.0)).collect();
        out.insert(
            name,
            if nc == 1 {
                ParamValue::Number(v[0])
            } else {
                ParamValue::Channels(v)
            },
        );
    };
    channel("rho_d".into(), &|c| idx.rho_d(c));
    for l in 0..lobes {
        channel(lobe_name(lobe_coefficient::<M>(), l), &|c| idx.rho_s(l, c));
    }
    for (a, axis) in f.free.space.axes.iter().enumerate() {
        let Axis { lobe, j, spec, .. } = *axis;
        if let Some(su) = se[idx.axis(a)] {
            let v = if spec.log { shape[lobe][j] * su } else { su };
            out.insert(lobe_name(spec.name, lobe), ParamValue::Number(v));
        }
    }
    if let (true, Some(spec)) = (f.free.mix, mix_spec(M::PARAMS)) {
        if let Some(s) = se[idx.mix()] {
            out.insert(spec.name.to_string(), ParamValue::Number(s));
        }
    }
    out
}
