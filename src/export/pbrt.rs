//! pbrt-v4 scene text: `MakeNamedMaterial` statements for a `diffuse`
//! material, a `conductor` and their `mix`, ending with the named material
//! `"brdfkit"` (use it with `NamedMaterial "brdfkit"`).
//!
//! Mapping (pbrt-v4 file format, "Materials"; `src/pbrt/materials.h`,
//! `src/pbrt/util/scattering.h`):
//! - `diffuse` with `rgb reflectance` ρ: f = ρ/π.
//! - `conductor`: f = F(η, k)·D·G/(4 cos θi cos θo) with the Trowbridge–Reitz
//!   (GGX) D and pbrt-v4's height-correlated G = 1/(1 + Λ(ωo) + Λ(ωi))
//!   (brdfkit `d=ggx`, `g=smith-correlated`), `rgb eta` and `rgb k`
//!   (unbounded RGB spectra). **Roughness**: pbrt-v4 remaps `roughness` by
//!   `TrowbridgeReitzDistribution::RoughnessToAlpha`, α = √roughness, unless
//!   `"bool remaproughness" false` — the export writes `false` and α itself.
//!   pbrt-v4 has no conductor scale and no F ≡ 1: F ≡ 1 is written as η = 1,
//!   k = 1000 (F ≥ 0.999996 at every angle; approximate).
//! - `mix` with `float amount` w: pbrt-v4's `MixMaterial` picks the second
//!   material with probability w, so f = (1 − w)·f_diffuse + w·f_conductor.
//!   ρd/π + ρs·lobe is exact with w = ρs when ρs is the same in every
//!   channel and ρd/(1 − w) ≤ 1; a coloured ρs takes w = its mean
//!   (approximate), a ρd/(1 − w) above 1 is clipped (approximate).
//! - Beckmann (pbrt-v4's conductor has only Trowbridge–Reitz) is written as
//!   GGX with the same α; V-cavity and separable masking as pbrt's G. All
//!   approximate, with the error reported.
//! - `coateddiffuse` (a dielectric coat over a diffuse base, evaluated by a
//!   stochastic random walk) is not written: it has no closed form brdfkit
//!   could measure the export's error with. Models without a mapping
//!   (Phong, sums, glTF) are exported as the fit of the pbrt-form
//!   Cook–Torrance model to a synthetic table of them. So is `oren-nayar`:
//!   pbrt-v3's `matte` took an Oren–Nayar `sigma` (in degrees), but
//!   pbrt-v4's `diffuse` has no roughness, so the fitted approximation is
//!   written, its error reported.

use super::{num3, via_fit, Export, FresnelRgb, Microfacet, Target};
use crate::microfacet::{Distribution, Masking};
use crate::models::Material;
use crate::{Result, SampleSet};
use std::fmt::Write;

/// The k written for F ≡ 1.
pub const K_FOR_ONE: f64 = 1000.0;

/// The materials of a pbrt-v4 export.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PbrtMaterial {
    /// `mix` amount: the probability of the conductor.
    pub amount: f64,
    /// The diffuse reflectance.
    pub reflectance: [f64; 3],
    /// The conductor's η.
    pub eta: [f64; 3],
    /// The conductor's k.
    pub k: [f64; 3],
    /// α (written with remaproughness false).
    pub alpha: f64,
}

impl PbrtMaterial {
    /// The materials for parts `p`, whether exact, with notes.
    #[must_use]
    pub fn from_parts(p: &Microfacet, notes: &mut Vec<String>) -> (Self, bool) {
        let mut exact = true;
        let spec = p.rho_s.iter().any(|&v| v > 0.0);
        if spec && p.d == Distribution::Beckmann {
            notes.push(
                "Beckmann written as pbrt-v4's Trowbridge–Reitz (GGX) with the same α (approximate)"
                    .into(),
            );
            exact = false;
        }
        let amount = if !spec {
            0.0
        } else if p.rho_s[0] == p.rho_s[1] && p.rho_s[1] == p.rho_s[2] {
            p.rho_s[0]
        } else {
            let mean = p.rho_s.iter().sum::<f64>() / 3.0;
            notes.push(format!(
                "ρs {:?} differs by channel: pbrt-v4's mix amount is one number, written as the mean {mean} (approximate)",
                p.rho_s
            ));
            exact = false;
            mean
        };
        let reflectance = if amount >= 1.0 {
            if p.rho_d.iter().any(|&v| v > 0.0) {
                notes.push(
                    "ρs = 1 leaves no weight for the diffuse term: dropped (approximate)".into(),
                );
                exact = false;
            }
            [0.0; 3]
        } else {
            let r = p.rho_d.map(|v| v / (1.0 - amount));
            if r.iter().any(|&v| v > 1.0) {
                notes.push(format!("ρd/(1 − w) = {r:?} above 1: clipped (approximate)"));
                exact = false;
            }
            r.map(|v| v.min(1.0))
        };
        let (eta, k) = match p.fresnel {
            FresnelRgb::One => {
                if spec {
                    notes.push(format!(
                        "F ≡ 1 written as the conductor η = 1, k = {K_FOR_ONE} (approximate)"
                    ));
                    exact = false;
                }
                ([1.0; 3], [K_FOR_ONE; 3])
            }
            FresnelRgb::Conductor { eta, k } => (eta, k),
        };
        (
            PbrtMaterial {
                amount,
                reflectance,
                eta,
                k,
                alpha: p.alpha,
            },
            exact,
        )
    }

    /// What pbrt-v4 renders, as brdfkit parts.
    #[must_use]
    pub fn parts(&self) -> Microfacet {
        Microfacet {
            rho_d: self.reflectance.map(|v| v * (1.0 - self.amount)),
            rho_s: [self.amount; 3],
            alpha: self.alpha,
            d: Distribution::Ggx,
            g: Masking::SmithCorrelated,
            fresnel: FresnelRgb::Conductor {
                eta: self.eta,
                k: self.k,
            },
        }
    }

    /// The scene text.
    #[must_use]
    pub fn to_text(&self) -> String {
        let mut s = String::new();
        let sp = |v: [f64; 3]| num3(v, " ");
        s.push_str("# brdfkit export (pbrt-v4): f = (1 - amount) * diffuse + amount * conductor\n");
        s.push_str("# pbrt-v4 remaps roughness to alpha = sqrt(roughness) unless remaproughness is false:\n");
        s.push_str("# \"float roughness\" below is the GGX alpha itself.\n");
        // unwrap-free: writing to a String cannot fail
        let _ = writeln!(
            s,
            "MakeNamedMaterial \"brdfkit-diffuse\"\n    \"string type\" [ \"diffuse\" ]\n    \"rgb reflectance\" [ {} ]",
            sp(self.reflectance)
        );
        let _ = writeln!(
            s,
            "MakeNamedMaterial \"brdfkit-conductor\"\n    \"string type\" [ \"conductor\" ]\n    \"rgb eta\" [ {} ]\n    \"rgb k\" [ {} ]\n    \"float roughness\" [ {} ]\n    \"bool remaproughness\" [ false ]",
            sp(self.eta),
            sp(self.k),
            super::num(self.alpha)
        );
        let _ = writeln!(
            s,
            "MakeNamedMaterial \"brdfkit\"\n    \"string type\" [ \"mix\" ]\n    \"string materials\" [ \"brdfkit-diffuse\" \"brdfkit-conductor\" ]\n    \"float amount\" [ {} ]",
            super::num(self.amount)
        );
        s
    }
}

/// Exports `m` to pbrt-v4 (see the module docs).
pub fn export(m: &Material, pairs: Option<&SampleSet>) -> Result<Export> {
    let mut notes = Vec::new();
    let (parts, mut exact) =
        match Microfacet::from_material(m, Masking::SmithCorrelated, &mut notes) {
            Some(p) => (p, notes.is_empty()),
            None => {
                let (fitted, note) = via_fit(m, Target::Pbrt, pairs)?;
                let mut inner = export(&fitted, None)?;
                inner.notes.insert(0, note);
                inner.exact = false;
                return Ok(inner);
            }
        };
    let (mat, e) = PbrtMaterial::from_parts(&parts, &mut notes);
    exact &= e;
    Ok(Export {
        target: Target::Pbrt,
        text: mat.to_text(),
        dict: None,
        equivalent: mat.parts().material()?,
        exact,
        notes,
    })
}
