//! glTF 2.0: a `.gltf` (JSON) document with one metallic-roughness material.
//!
//! Mapping (glTF 2.0 specification §3.9 and appendix B; the
//! `KHR_materials_ior` and `KHR_materials_specular` extension texts):
//! - brdfkit's `gltf` model *is* appendix B's BRDF ([`crate::models::gltf`]):
//!   `baseColorFactor` = base colour (alpha 1), `metallicFactor`,
//!   `roughnessFactor` (the specification's α = roughness², as the model's),
//!   `KHR_materials_ior.ior` when ior ≠ 1.5, `KHR_materials_specular
//!   .specularFactor` when specular ≠ 1 (white `specularColorFactor`). Exact
//!   for a glTF material (ρd = 0, ρs = 1) with the specification's V term;
//!   the height-correlated V (`g=smith-correlated`) is written as is and
//!   noted.
//! - Lambert ρd: base colour ρd, metallic 0, specularFactor 0 (the
//!   extension's "a value of zero disables the specular reflection, resulting
//!   in a pure diffuse material"): (1 − 0·F)·ρd/π — exact.
//! - Every other model (and a `gltf` fit with ρd ≠ 0 or ρs ≠ 1): the `gltf`
//!   model fitted to a synthetic table of it ([`super::refit_gltf`]).
//!
//! A spectral base colour becomes linear sRGB (CIE 1931, D65).

use super::{reflectance_rgb, spectrum_of, via_fit, Export, Target};
use crate::microfacet::Masking;
use crate::models::gltf::DEFAULT_IOR;
use crate::models::{Gltf, Material};
use crate::{Result, SampleSet};

/// The factors of a glTF material.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GltfValues {
    /// baseColorFactor (linear RGB).
    pub base_color: [f64; 3],
    /// metallicFactor.
    pub metallic: f64,
    /// roughnessFactor.
    pub roughness: f64,
    /// KHR_materials_ior.
    pub ior: f64,
    /// KHR_materials_specular specularFactor.
    pub specular: f64,
    /// The V term of the source.
    pub g: Masking,
}

impl GltfValues {
    /// The brdfkit material of these factors.
    pub fn material(&self) -> Result<Material> {
        Ok(
            Gltf::new(spectrum_of(self.base_color), self.roughness, self.metallic)?
                .with_ior(self.ior)?
                .with_specular(self.specular)?
                .with_masking(self.g)?
                .into(),
        )
    }

    /// The factors of `m`, whether they are exact, and the notes; a model
    /// without a mapping is fitted first.
    pub fn of(
        m: &Material,
        target: Target,
        pairs: Option<&SampleSet>,
    ) -> Result<(Self, bool, Vec<String>)> {
        let mut notes = Vec::new();
        match m {
            Material::Gltf(g) if g.is_pure() => {
                let (base, exact) = reflectance_rgb(g.base_color());
                if !exact {
                    notes.push(format!(
                        "base_color: a spectrum, converted to linear sRGB (CIE 1931, D65) {base:?}"
                    ));
                }
                if g.masking() == Masking::SmithCorrelated {
                    notes.push("g=smith-correlated: glTF's specification writes the separable V; the factors are written as fitted (approximate)".into());
                }
                Ok((
                    GltfValues {
                        base_color: base,
                        metallic: g.metallic(),
                        roughness: g.roughness(),
                        ior: g.ior(),
                        specular: g.specular(),
                        g: Masking::Smith,
                    },
                    notes.is_empty(),
                    notes,
                ))
            }
            Material::Lambert(l) => {
                let (base, exact) = reflectance_rgb(l.rho_d());
                if !exact {
                    notes.push(format!(
                        "rho_d: a spectrum, converted to linear sRGB (CIE 1931, D65) {base:?}"
                    ));
                }
                Ok((
                    GltfValues {
                        base_color: base,
                        metallic: 0.0,
                        roughness: 1.0,
                        ior: DEFAULT_IOR,
                        specular: 0.0,
                        g: Masking::Smith,
                    },
                    exact,
                    notes,
                ))
            }
            _ => {
                let (fitted, note) = via_fit(m, target, pairs)?;
                let (v, _, mut more) = Self::of(&fitted, target, None)?;
                more.insert(0, note);
                Ok((v, false, more))
            }
        }
    }
}

/// The `.gltf` document of `v`.
#[must_use]
pub fn document(v: &GltfValues) -> String {
    use serde_json::json;
    let mut material = json!({
        "name": "brdfkit",
        "pbrMetallicRoughness": {
            "baseColorFactor": [v.base_color[0], v.base_color[1], v.base_color[2], 1.0],
            "metallicFactor": v.metallic,
            "roughnessFactor": v.roughness,
        },
    });
    let mut used = Vec::new();
    let mut ext = serde_json::Map::new();
    if v.ior != DEFAULT_IOR {
        used.push("KHR_materials_ior");
        ext.insert("KHR_materials_ior".into(), json!({"ior": v.ior}));
    }
    if v.specular != 1.0 {
        used.push("KHR_materials_specular");
        ext.insert(
            "KHR_materials_specular".into(),
            json!({"specularFactor": v.specular}),
        );
    }
    if !ext.is_empty() {
        material["extensions"] = serde_json::Value::Object(ext);
    }
    let mut doc = json!({
        "asset": {"version": "2.0", "generator": "brdfkit export"},
        "materials": [material],
    });
    if !used.is_empty() {
        doc["extensionsUsed"] = json!(used);
    }
    // unwrap-free: a json! value always serialises
    serde_json::to_string_pretty(&doc).unwrap_or_default() + "\n"
}

/// Exports `m` to glTF 2.0 (see the module docs).
pub fn export(m: &Material, pairs: Option<&SampleSet>) -> Result<Export> {
    let (v, exact, notes) = GltfValues::of(m, Target::Gltf, pairs)?;
    Ok(Export {
        target: Target::Gltf,
        text: document(&v),
        dict: None,
        equivalent: v.material()?,
        exact,
        notes,
    })
}
