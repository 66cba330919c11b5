//! MaterialX (`.mtlx`, document version 1.39): a `standard_surface`
//! (Autodesk Standard Surface) or an `open_pbr_surface` (OpenPBR Surface)
//! node connected to a `surfacematerial`.
//!
//! Mapping, from the glTF factors of the material ([`super::gltf`]), as
//! MaterialX's own glTF ↔ Standard Surface translation and the OpenPBR
//! specification's parameter list give it (isotropic, no coat, sheen,
//! transmission, subsurface or emission):
//!
//! | glTF | `standard_surface` | `open_pbr_surface` |
//! |---|---|---|
//! | baseColorFactor | `base_color` (`base` = 1) | `base_color` (`base_weight` = 1) |
//! | metallicFactor | `metalness` | `base_metalness` |
//! | roughnessFactor r (α = r²) | `specular_roughness` = r (α = r²) | `specular_roughness` = r (α = r²) |
//! | KHR_materials_ior | `specular_IOR` | `specular_ior` |
//! | KHR_materials_specular specularFactor | `specular` | `specular_weight` |
//! | (white specularColorFactor) | `specular_color` = 1 | `specular_color` = 1 |
//!
//! Both nodes share glTF's GGX NDF with α = roughness² and its dielectric
//! F0 from the ior, but shade with their own layering (an exact dielectric
//! Fresnel term, the base weighted by the specular layer's albedo rather
//! than by 1 − F, a metal Fresnel with an edge tint), which brdfkit does not
//! evaluate. The reported error is therefore that of the glTF BRDF with
//! these factors — the export is marked approximate, always.
//!
//! An `oren-nayar` material goes to `standard_surface` by a mapping of its
//! own ([`oren_nayar_document`]): `base` = 1, `base_color` = ρd,
//! `diffuse_roughness` = σ, `metalness` = 0, `specular` = 0. The node's
//! diffuse lobe is MaterialX's `oren_nayar_diffuse_bsdf` with `roughness`
//! = σ, whose reference implementation is the qualitative model
//! (A + B·max(0, cos Δφ)·sin α·tan β with σ² = roughness²), so the
//! equivalent is the material itself; the export is still marked
//! approximate (brdfkit does not run MaterialX's shader to confirm it).
//! `open_pbr_surface` does not specify its `base_diffuse_roughness` as this
//! form: an Oren–Nayar material reaches OpenPBR through the glTF factors
//! fitted to it, like every model without a mapping.

use super::gltf::GltfValues;
use super::{num, num3, Export, Target};
use crate::models::{Material, OrenNayar};
use crate::{Result, SampleSet};
use std::fmt::Write;

/// The `.mtlx` document of `v` as `standard_surface` (`target` Materialx) or
/// `open_pbr_surface` (Openpbr).
#[must_use]
pub fn document(v: &GltfValues, target: Target) -> String {
    let (node, inputs): (&str, Vec<(&str, &str, String)>) = match target {
        Target::Openpbr => (
            "open_pbr_surface",
            vec![
                ("base_weight", "float", num(1.0)),
                ("base_color", "color3", num3(v.base_color, ", ")),
                ("base_metalness", "float", num(v.metallic)),
                ("specular_weight", "float", num(v.specular)),
                ("specular_color", "color3", num3([1.0; 3], ", ")),
                ("specular_roughness", "float", num(v.roughness)),
                ("specular_ior", "float", num(v.ior)),
            ],
        ),
        _ => (
            "standard_surface",
            vec![
                ("base", "float", num(1.0)),
                ("base_color", "color3", num3(v.base_color, ", ")),
                ("diffuse_roughness", "float", num(0.0)),
                ("metalness", "float", num(v.metallic)),
                ("specular", "float", num(v.specular)),
                ("specular_color", "color3", num3([1.0; 3], ", ")),
                ("specular_roughness", "float", num(v.roughness)),
                ("specular_IOR", "float", num(v.ior)),
            ],
        ),
    };
    let mut s = String::new();
    s.push_str("<?xml version=\"1.0\"?>\n");
    s.push_str("<materialx version=\"1.39\">\n");
    // unwrap-free: writing to a String cannot fail
    let _ = writeln!(
        s,
        "  <!-- brdfkit export: {node}; specular_roughness r gives the GGX alpha = r^2 -->"
    );
    let _ = writeln!(s, "  <{node} name=\"SR_brdfkit\" type=\"surfaceshader\">");
    for (name, ty, value) in inputs {
        let _ = writeln!(
            s,
            "    <input name=\"{name}\" type=\"{ty}\" value=\"{value}\" />"
        );
    }
    let _ = writeln!(s, "  </{node}>");
    s.push_str("  <surfacematerial name=\"M_brdfkit\" type=\"material\">\n");
    s.push_str(
        "    <input name=\"surfaceshader\" type=\"surfaceshader\" nodename=\"SR_brdfkit\" />\n",
    );
    s.push_str("  </surfacematerial>\n");
    s.push_str("</materialx>\n");
    s
}

/// The `.mtlx` document of an Oren–Nayar material as `standard_surface`:
/// the base alone (no specular layer), with `diffuse_roughness` = σ.
#[must_use]
pub fn oren_nayar_document(base_color: [f64; 3], sigma: f64) -> String {
    let inputs = [
        ("base", "float", num(1.0)),
        ("base_color", "color3", num3(base_color, ", ")),
        ("diffuse_roughness", "float", num(sigma)),
        ("metalness", "float", num(0.0)),
        ("specular", "float", num(0.0)),
    ];
    let mut s = String::new();
    s.push_str("<?xml version=\"1.0\"?>\n");
    s.push_str("<materialx version=\"1.39\">\n");
    s.push_str("  <!-- brdfkit export: standard_surface; diffuse_roughness is the Oren-Nayar sigma (radians) -->\n");
    s.push_str("  <standard_surface name=\"SR_brdfkit\" type=\"surfaceshader\">\n");
    for (name, ty, value) in inputs {
        // unwrap-free: writing to a String cannot fail
        let _ = writeln!(
            s,
            "    <input name=\"{name}\" type=\"{ty}\" value=\"{value}\" />"
        );
    }
    s.push_str("  </standard_surface>\n");
    s.push_str("  <surfacematerial name=\"M_brdfkit\" type=\"material\">\n");
    s.push_str(
        "    <input name=\"surfaceshader\" type=\"surfaceshader\" nodename=\"SR_brdfkit\" />\n",
    );
    s.push_str("  </surfacematerial>\n");
    s.push_str("</materialx>\n");
    s
}

/// The `standard_surface` export of an Oren–Nayar material (see the module
/// docs).
fn export_oren_nayar(m: &OrenNayar) -> Result<Export> {
    let mut notes = Vec::new();
    let (rho, exact_colour) = super::reflectance_rgb(m.rho_d());
    if !exact_colour {
        notes.push(format!(
            "rho_d: a spectrum, converted to linear sRGB (CIE 1931, D65) {rho:?}"
        ));
    }
    notes.push(
        "materialx: standard_surface's diffuse is oren_nayar_diffuse_bsdf with roughness = diffuse_roughness = sigma, the qualitative Oren-Nayar form; not confirmed by a MaterialX render here (approximate)"
            .into(),
    );
    let equivalent = OrenNayar::new(super::spectrum_of(rho), m.sigma())?.into();
    Ok(Export {
        target: Target::Materialx,
        text: oren_nayar_document(rho, m.sigma()),
        dict: None,
        equivalent,
        exact: false,
        notes,
    })
}

/// Exports `m` to MaterialX (`target`: Materialx or Openpbr).
pub fn export(m: &Material, target: Target, pairs: Option<&SampleSet>) -> Result<Export> {
    if let (Material::OrenNayar(on), Target::Materialx) = (m, target) {
        return export_oren_nayar(on);
    }
    let (v, _, mut notes) = GltfValues::of(m, target, pairs)?;
    notes.push(format!(
        "{}: the error is measured with the glTF BRDF of the same factors; MaterialX shades {} with its own layering (approximate)",
        target.name(),
        if target == Target::Openpbr {
            "open_pbr_surface"
        } else {
            "standard_surface"
        }
    ));
    Ok(Export {
        target,
        text: document(&v, target),
        dict: None,
        equivalent: v.material()?,
        exact: false,
        notes,
    })
}
