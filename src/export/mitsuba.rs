//! Mitsuba 3: XML whose root is `<bsdf version="3.0.0">` (so
//! `mi.load_file` returns the BSDF), and the same BSDF as a dict
//! (`mi.load_dict`), written as JSON.
//!
//! Mapping (Mitsuba 3 plugin reference: `diffuse`, `roughconductor`,
//! `blendbsdf`; `include/mitsuba/render/microfacet.h`):
//! - `diffuse` with `reflectance` ρd: f = ρd/π (Mitsuba's `eval` returns
//!   f·cos θo; brdfkit's R has no cosine).
//! - `roughconductor`: f = specular_reflectance · F(η, k) · D · G/(4 cos θi cos θo)
//!   with `distribution` `beckmann` | `ggx`, `alpha` the NDF's α — for
//!   Beckmann the RMS slope, which is brdfkit's m; D is the same formula as
//!   brdfkit's for both distributions. G is separable Smith G1(ωi)·G1(ωo)
//!   (brdfkit `g=smith`); Mitsuba evaluates the Beckmann G1 with Walter et
//!   al. (2007)'s rational approximation (within 0.35 % of the exact G1
//!   brdfkit uses), GGX's exactly. F is the exact conductor Fresnel term of
//!   `eta`, `k` (k = 0 is the dielectric term), or 1 with
//!   `material="none"`. Mitsuba clamps α to ≥ 10⁻⁴.
//! - `blendbsdf`: f = (1 − w)·f₀ + w·f₁ (f₀ the first nested BSDF). Mitsuba
//!   refuses reflectances outside [0, 1], so ρd/π + ρs·lobe is written as
//!   diffuse reflectance ρd/(1 − w) and specular reflectance ρs/w with
//!   w ∈ [max ρs, 1 − max ρd] (the middle of that interval) — exact when
//!   max ρd + max ρs ≤ 1 over the channels. Otherwise w = max ρs/(max ρd +
//!   max ρs) and the reflectances are clipped to 1: approximate.
//! - A Schlick F0 (no Mitsuba plugin) becomes the conductor term with the
//!   same normal reflectance, η = (1 + √F0)/(1 − √F0), k = 0; F0 = 1 becomes
//!   `material="none"`. V-cavity and height-correlated masking become
//!   separable Smith. Both approximate, with the error reported.
//! - Models without a mapping (Phong, sums, glTF) are exported as the fit of
//!   a Mitsuba-form Cook–Torrance model to a synthetic table of them. So is
//!   `oren-nayar`: Mitsuba 3 has no Oren–Nayar plugin (Mitsuba 0.6's
//!   `roughdiffuse` was not carried over), so it arrives as the fitted
//!   diffuse + microfacet approximation, its error reported.

use super::{num, num3, via_fit, Export, FresnelRgb, Microfacet, Target};
use crate::microfacet::{Distribution, Masking};
use crate::models::Material;
use crate::{Result, SampleSet};
use std::fmt::Write;

/// Mitsuba's smallest α.
pub const ALPHA_MIN: f64 = 1e-4;

/// The blend of a diffuse and a rough conductor BSDF (either may be absent).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MitsubaBsdf {
    /// `blendbsdf` weight of the conductor (1: conductor alone; 0: diffuse alone).
    pub weight: f64,
    /// The diffuse BSDF's reflectance.
    pub diffuse: [f64; 3],
    /// The conductor's `specular_reflectance`.
    pub specular: [f64; 3],
    /// α.
    pub alpha: f64,
    /// Distribution.
    pub d: Distribution,
    /// Fresnel.
    pub fresnel: FresnelRgb,
}

impl MitsubaBsdf {
    /// The blend of `p` (masking ignored: Mitsuba's is separable Smith) and
    /// whether it reproduces `p` exactly; notes say what was clipped.
    #[must_use]
    pub fn from_parts(p: &Microfacet, notes: &mut Vec<String>) -> (Self, bool) {
        let max = |v: [f64; 3]| v.iter().fold(0.0f64, |a, &b| a.max(b));
        let (md, ms) = (max(p.rho_d), max(p.rho_s));
        let mut exact = true;
        let weight = if ms == 0.0 {
            0.0
        } else if md == 0.0 {
            1.0
        } else if md + ms <= 1.0 {
            0.5 * (ms + 1.0 - md)
        } else {
            exact = false;
            notes.push(format!(
                "max ρd + max ρs = {} > 1: Mitsuba refuses reflectances above 1, so the blend (w = {}) clips them (approximate)",
                md + ms,
                ms / (md + ms)
            ));
            ms / (md + ms)
        };
        let scale = |v: [f64; 3], by: f64| {
            if by <= 0.0 {
                [0.0; 3]
            } else {
                v.map(|x| (x / by).min(1.0))
            }
        };
        let alpha = if p.alpha < ALPHA_MIN {
            notes.push(format!(
                "α = {} below Mitsuba's floor, written as {ALPHA_MIN}",
                p.alpha
            ));
            exact = false;
            ALPHA_MIN
        } else {
            p.alpha
        };
        (
            MitsubaBsdf {
                weight,
                diffuse: scale(p.rho_d, 1.0 - weight),
                specular: scale(p.rho_s, weight),
                alpha,
                d: p.d,
                fresnel: p.fresnel,
            },
            exact,
        )
    }

    /// What Mitsuba renders, as brdfkit parts (separable Smith).
    #[must_use]
    pub fn parts(&self) -> Microfacet {
        Microfacet {
            rho_d: self.diffuse.map(|v| v * (1.0 - self.weight)),
            rho_s: self.specular.map(|v| v * self.weight),
            alpha: self.alpha,
            d: self.d,
            g: Masking::Smith,
            fresnel: self.fresnel,
        }
    }

    fn has_diffuse(&self) -> bool {
        self.weight < 1.0
    }

    fn has_conductor(&self) -> bool {
        self.weight > 0.0
    }

    /// The XML document (root `<bsdf version="3.0.0">`).
    #[must_use]
    pub fn to_xml(&self) -> String {
        let mut s = String::new();
        let rgb = |s: &mut String, ind: &str, name: &str, v: [f64; 3]| {
            // unwrap-free: writing to a String cannot fail
            let _ = writeln!(s, "{ind}<rgb name=\"{name}\" value=\"{}\"/>", num3(v, ", "));
        };
        let diffuse = |s: &mut String, ind: &str, root: bool| {
            let version = if root { " version=\"3.0.0\"" } else { "" };
            let _ = writeln!(s, "{ind}<bsdf type=\"diffuse\"{version}>");
            rgb(s, &format!("{ind}    "), "reflectance", self.diffuse);
            let _ = writeln!(s, "{ind}</bsdf>");
        };
        let conductor = |s: &mut String, ind: &str, root: bool| {
            let version = if root { " version=\"3.0.0\"" } else { "" };
            let i2 = format!("{ind}    ");
            let _ = writeln!(s, "{ind}<bsdf type=\"roughconductor\"{version}>");
            let _ = writeln!(
                s,
                "{i2}<string name=\"distribution\" value=\"{}\"/>",
                self.d.name()
            );
            let _ = writeln!(
                s,
                "{i2}<float name=\"alpha\" value=\"{}\"/>",
                num(self.alpha)
            );
            match self.fresnel {
                FresnelRgb::One => {
                    let _ = writeln!(s, "{i2}<string name=\"material\" value=\"none\"/>");
                }
                FresnelRgb::Conductor { eta, k } => {
                    rgb(s, &i2, "eta", eta);
                    rgb(s, &i2, "k", k);
                }
            }
            rgb(s, &i2, "specular_reflectance", self.specular);
            let _ = writeln!(s, "{ind}</bsdf>");
        };
        s.push_str("<?xml version=\"1.0\" encoding=\"utf-8\"?>\n");
        s.push_str(
            "<!-- brdfkit export: f = (1 - weight) * diffuse + weight * roughconductor -->\n",
        );
        match (self.has_diffuse(), self.has_conductor()) {
            (true, true) => {
                s.push_str("<bsdf type=\"blendbsdf\" version=\"3.0.0\">\n");
                let _ = writeln!(
                    s,
                    "    <float name=\"weight\" value=\"{}\"/>",
                    num(self.weight)
                );
                diffuse(&mut s, "    ", false);
                conductor(&mut s, "    ", false);
                s.push_str("</bsdf>\n");
            }
            (false, _) => conductor(&mut s, "", true),
            (true, false) => diffuse(&mut s, "", true),
        }
        s
    }

    /// The dict form as JSON (`mi.load_dict(json.load(f))`).
    #[must_use]
    pub fn to_dict_json(&self) -> String {
        use serde_json::{json, Value};
        let rgb = |v: [f64; 3]| json!({"type": "rgb", "value": v});
        let diffuse = json!({"type": "diffuse", "reflectance": rgb(self.diffuse)});
        let mut cond = serde_json::Map::new();
        cond.insert("type".into(), json!("roughconductor"));
        cond.insert("distribution".into(), json!(self.d.name()));
        cond.insert("alpha".into(), json!(self.alpha));
        match self.fresnel {
            FresnelRgb::One => {
                cond.insert("material".into(), json!("none"));
            }
            FresnelRgb::Conductor { eta, k } => {
                cond.insert("eta".into(), rgb(eta));
                cond.insert("k".into(), rgb(k));
            }
        }
        cond.insert("specular_reflectance".into(), rgb(self.specular));
        let cond = Value::Object(cond);
        let v = match (self.has_diffuse(), self.has_conductor()) {
            (true, true) => json!({
                "type": "blendbsdf",
                "weight": self.weight,
                "diffuse": diffuse,
                "specular": cond,
            }),
            (false, _) => cond,
            (true, false) => diffuse,
        };
        // unwrap-free: a json! value always serialises
        serde_json::to_string_pretty(&v).unwrap_or_default()
    }
}

/// Exports `m` to Mitsuba 3 (see the module docs).
pub fn export(m: &Material, pairs: Option<&SampleSet>) -> Result<Export> {
    let mut notes = Vec::new();
    let (parts, mut exact) = match Microfacet::from_material(m, Masking::Smith, &mut notes) {
        Some(p) => (p, notes.is_empty()),
        None => {
            let (fitted, note) = via_fit(m, Target::Mitsuba, pairs)?;
            let mut inner = export(&fitted, None)?;
            inner.notes.insert(0, note);
            inner.exact = false;
            return Ok(inner);
        }
    };
    let (bsdf, blend_exact) = MitsubaBsdf::from_parts(&parts, &mut notes);
    exact &= blend_exact;
    if parts.d == Distribution::Beckmann && parts.rho_s.iter().any(|&v| v > 0.0) {
        notes.push(
            "Beckmann: Mitsuba evaluates G1 with Walter et al.'s rational approximation (≤ 0.35 % from the exact G1 of the equivalent)".into(),
        );
    }
    Ok(Export {
        target: Target::Mitsuba,
        text: bsdf.to_xml(),
        dict: Some(bsdf.to_dict_json()),
        equivalent: bsdf.parts().material()?,
        exact,
        notes,
    })
}
