//! The last step of a fit: the fitted [`Material`] from the solution, and
//! the report's parameters, standard errors and undetermined parameters —
//! all read from the material and the model's parameter table.

use super::objective::Axis;
use super::polish::{Free, Index};
use super::problem::Solution;
use crate::bases::{mix_spec, FitModel, ModelValue, ParamValue};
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
                "{name} undetermined: the fitted specular coefficient is 0 (no lobe in the data); reported at the lower end of its search range, {lo}"
            ));
            undetermined.push(name);
        }
        if f.free.mix && lobes == 1 {
            if let Some(spec) = mix_spec(M::PARAMS) {
                undetermined.push(spec.name.to_string());
                notes.push(format!(
                    "{} undetermined: the fitted specular coefficient is 0",
                    spec.name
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
    let rho_d = ch.coefficient(&x.rho_d);
    let part = |l: usize, rho_d: Spectrum| {
        let rho_s = x
            .rho_s
            .get(l)
            .map_or(Spectrum::Constant(0.0), |r| ch.coefficient(r));
        let s = shape.get(l).cloned().unwrap_or_default();
        M::assemble(f.opts, rho_d, rho_s, &s, mix.clone()).map(Into::into)
    };
    let material = if lobes <= 1 {
        part(0, rho_d)?
    } else {
        let mut parts = vec![part(0, rho_d)?];
        for l in 1..lobes {
            parts.push(part(l, ch.coefficient(&vec![0.0; nc]))?);
        }
        Material::Sum(Sum::new(parts)?)
    };
    let params = material
        .param_values()
        .iter()
        .map(|(k, v)| (k.clone(), report_value(v, ch)))
        .collect();
    let std_errors = std_errors::<M>(f, &shape);
    Ok((material, params, std_errors, undetermined, notes))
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
        channel(lobe_name("rho_s", l), &|c| idx.rho_s(l, c));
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
