//! Spectral materials on spheres: R(λ, ωi, ωv) integrated against the CIE 1931
//! colour-matching functions under D65 light, instead of being sampled at
//! three representative wavelengths.
//!
//! # What a pixel gets
//! For a light of (grey) irradiance I at normal incidence whose spectrum is
//! D65, the radiance leaving the surface towards the viewer is
//! L(λ) = R(λ, ωi, ωv) · I · Ŝ(λ) · cos θi, where Ŝ is D65 scaled to white
//! Y = 1. Its colour is
//!
//! (X, Y, Z) = I cos θi · ∫ R(λ, ωi, ωv) S(λ) (x̄, ȳ, z̄)(λ) dλ / ∫ S(λ) ȳ(λ) dλ,
//!
//! then linear sRGB = `XYZ_TO_LINEAR_SRGB` · (X, Y, Z) (IEC 61966-2-1, no
//! chromatic adaptation). The mapping [`SpectralRgb::rgb`] returns the BRDF
//! part, `M · ∫ R S x̄ȳz̄ dλ / ∫ S ȳ dλ` (1/sr), and the sphere renderer
//! ([`render_brdf_sphere_with`]) multiplies it by I cos θi per light, exactly
//! as it multiplies the three-wavelength RGB.
//!
//! # Normalisation
//! k = 1/∫ S ȳ dλ (CIE 015:2018, white at Y = 1 — the same convention as
//! [`crate::colour::reflectance_to_xyz`] and the report's coefficient
//! colours). So a reflectance that is the same at every wavelength, R = c,
//! maps to c · XYZ(D65) and to linear sRGB c · (1.00001, 1.00008, 0.99982):
//! sRGB's white *is* D65, and only the standard's rounding of the white
//! point to (0.3127, 0.3290) and of its matrix to four decimals leave the
//! 2 × 10⁻⁴. A white Lambertian sphere (R = 1/π) under irradiance I thus
//! renders as (1, 1, 1) · I cos θi / π, the same as the RGB path
//! ([`rgb_at_representative_wavelengths`]) to 0.02 %; a grey one is the
//! same grey; a coloured one has its colorimetric colour (the swatch colour
//! of [`crate::colour::spectrum_summary`]), not the colour of three samples.
//!
//! [`rgb_at_representative_wavelengths`]: crate::render::sphere::rgb_at_representative_wavelengths
//!
//! # Which wavelengths, and the weights
//! R is evaluated at a list of wavelengths λ₀ < λ₁ < … < λₙ — by default
//! 380, 390, …, 780 nm ([`STANDARD_WAVELENGTHS_NM`]), for a material those
//! together with its coefficients' own sample wavelengths
//! ([`SpectralRgb::for_material`], so a denser or irregular measurement is
//! followed exactly), for a measured table its own bands
//! ([`SpectralRgb::for_channels`]). Between them R is read piecewise
//! linearly, and beyond the ends as its end values — the reading
//! [`Spectrum::Sampled`] coefficients and spectral tables already have. The
//! integral is then the sum Σₖ R(λₖ) wₖ with weights
//!
//! wₖ = M · ∫ φₖ(λ) S(λ) (x̄, ȳ, z̄)(λ) dλ / ∫ S ȳ dλ,
//!
//! φₖ the piecewise-linear "hat" that is 1 at λₖ and 0 at the other
//! wavelengths (the first and last extended as constants). That is the
//! summation Σ R(λ) x̄ȳz̄(λ) S(λ) Δλ with its Δλ weights made exact: the
//! weights are integrated with [`crate::colour::reflectance_to_xyz`] (the CIE
//! observer Sprague-interpolated to 1 nm detail, Gauss–Legendre on every
//! 5 nm interval), so for any R that is piecewise linear between the λₖ —
//! every Lambert and Phong with sampled coefficients on those wavelengths —
//! the sum *is* the integral, and the white reflector gives exactly the
//! colour module's D65 white. [`SpectralRgb`] holds the λₖ and the wₖ (as
//! linear-sRGB triples), so one evaluation is a single pass over λ.
//!
//! # When it is used
//! [`material_is_spectral`]: a material with any [`Spectrum::Sampled`]
//! coefficient (a spectral fit, of ASTM data say). Materials with only
//! constant or RGB coefficients keep the RGB path, where an RGB coefficient
//! gives its r, g, b back exactly. (An RGB coefficient of a spectral
//! material is read as its band step function: blue below 490 nm, green to
//! 580 nm, red above.)
//!
//! Coloured lights (different r, g, b intensities) scale the channels after
//! the integration, like a colour filter over D65 light.

use crate::brdf::Brdf;
use crate::colour::{reflectance_to_xyz, xyz_to_linear_srgb, Illuminant};
use crate::render::image::Image;
use crate::render::sphere::{render_brdf_sphere, render_brdf_sphere_with, SphereOptions};
use crate::spectrum::{Channels, Spectrum};
use crate::{Error, Material, Result};
use glam::DVec3;
use std::sync::OnceLock;

/// First wavelength (nm) of the default list.
pub const SPECTRAL_START_NM: f64 = 380.0;
/// Last wavelength (nm) of the default list.
pub const SPECTRAL_END_NM: f64 = 780.0;
/// Step (nm) of the default list.
pub const SPECTRAL_STEP_NM: f64 = 10.0;

/// The default wavelengths: 380, 390, …, 780 nm (41).
pub const STANDARD_WAVELENGTHS_NM: [f64; 41] = {
    let mut out = [0.0; 41];
    let mut i = 0;
    while i < 41 {
        out[i] = SPECTRAL_START_NM + SPECTRAL_STEP_NM * i as f64;
        i += 1;
    }
    out
};

/// Wavelengths closer than this (nm) are taken as the same.
const SAME_NM: f64 = 1e-9;

/// A precomputed spectral → linear sRGB mapping: the wavelengths R is
/// evaluated at and each one's weight (see the module docs).
///
/// ```
/// use brdfkit::render::spectral::SpectralRgb;
/// use brdfkit::colour::Illuminant;
///
/// let m = SpectralRgb::standard();
/// assert_eq!(m.wavelengths().len(), 41);
/// assert_eq!(m.illuminant(), Illuminant::D65);
/// // The perfect white reflector is sRGB's white.
/// let w = m.rgb_of(|_| 1.0);
/// assert!(w.iter().all(|c| (c - 1.0).abs() < 1e-3));
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct SpectralRgb {
    illuminant: Illuminant,
    wavelengths: Vec<f64>,
    /// Linear sRGB weight of each wavelength.
    weights: Vec<[f64; 3]>,
    /// XYZ weight of each wavelength.
    xyz_weights: Vec<[f64; 3]>,
}

impl SpectralRgb {
    /// The mapping for R sampled at `wavelengths` (nm; any order, duplicates
    /// merged) under `illuminant`. Wavelengths whose weight is zero (outside
    /// 360–830 nm, where the observer is zero, and not next to a wavelength
    /// inside) are dropped.
    ///
    /// # Errors
    /// [`Error::Data`] when no wavelength is given or one is not finite.
    pub fn new(wavelengths: &[f64], illuminant: Illuminant) -> Result<Self> {
        if wavelengths.is_empty() {
            return Err(Error::Data(
                "a spectral mapping needs at least one wavelength".into(),
            ));
        }
        if let Some(l) = wavelengths.iter().find(|l| !l.is_finite()) {
            return Err(Error::Data(format!(
                "spectral mapping: wavelength {l} nm is not a finite number"
            )));
        }
        let mut l = wavelengths.to_vec();
        l.sort_by(f64::total_cmp);
        l.dedup_by(|a, b| (*a - *b).abs() < SAME_NM);
        let n = l.len();
        let mut out = SpectralRgb {
            illuminant,
            wavelengths: Vec::with_capacity(n),
            weights: Vec::with_capacity(n),
            xyz_weights: Vec::with_capacity(n),
        };
        for k in 0..n {
            // The hat function of wavelength k, as a sample table that the
            // colour module reads piecewise linearly, constant beyond its
            // ends (so the first and last hats extend as constants).
            let mut hat = Vec::with_capacity(3);
            if k > 0 {
                hat.push((l[k - 1], 0.0));
            }
            hat.push((l[k], 1.0));
            if k + 1 < n {
                hat.push((l[k + 1], 0.0));
            }
            let xyz = reflectance_to_xyz(&hat, illuminant)?;
            if xyz.iter().all(|v| *v == 0.0) {
                continue;
            }
            out.wavelengths.push(l[k]);
            out.weights.push(xyz_to_linear_srgb(xyz));
            out.xyz_weights.push(xyz);
        }
        if out.wavelengths.is_empty() {
            // Not reached (the first and last hats extend over the visible
            // range), but keep the mapping well defined: black.
            out.wavelengths.push(l[0]);
            out.weights.push([0.0; 3]);
            out.xyz_weights.push([0.0; 3]);
        }
        Ok(out)
    }

    /// The default mapping: 380, 390, …, 780 nm under D65, shared.
    #[must_use]
    pub fn standard() -> &'static SpectralRgb {
        static STANDARD: OnceLock<SpectralRgb> = OnceLock::new();
        STANDARD.get_or_init(|| {
            SpectralRgb::new(&STANDARD_WAVELENGTHS_NM, Illuminant::D65)
                .expect("the standard wavelengths are finite")
        })
    }

    /// The mapping for a material under D65: the default wavelengths
    /// together with every sample wavelength of its [`Spectrum::Sampled`]
    /// coefficients ([`material_wavelengths`]).
    #[must_use]
    pub fn for_material(material: &Material) -> SpectralRgb {
        let own = material_wavelengths(material);
        if own.is_empty() {
            return Self::standard().clone();
        }
        let all: Vec<f64> = STANDARD_WAVELENGTHS_NM.iter().copied().chain(own).collect();
        // Every value is finite (material_wavelengths filters), so this
        // cannot fail; fall back to the default all the same.
        SpectralRgb::new(&all, Illuminant::D65).unwrap_or_else(|_| Self::standard().clone())
    }

    /// The mapping for a sample table's channels under D65: a spectral
    /// table's own wavelengths (its values are read linearly in λ between
    /// them, so the integral is exact with one evaluation per band), the
    /// default wavelengths otherwise.
    #[must_use]
    pub fn for_channels(channels: &Channels) -> SpectralRgb {
        match channels {
            Channels::Spectral(l) if !l.is_empty() => {
                SpectralRgb::new(l, Illuminant::D65).unwrap_or_else(|_| Self::standard().clone())
            }
            _ => Self::standard().clone(),
        }
    }

    /// The illuminant.
    #[must_use]
    pub fn illuminant(&self) -> Illuminant {
        self.illuminant
    }

    /// The wavelengths (nm, increasing) R is evaluated at.
    #[must_use]
    pub fn wavelengths(&self) -> &[f64] {
        &self.wavelengths
    }

    /// The linear-sRGB weight of each wavelength (their sum is the white
    /// reflector's colour, ≈ (1, 1, 1) under D65).
    #[must_use]
    pub fn weights(&self) -> &[[f64; 3]] {
        &self.weights
    }

    /// The XYZ weight of each wavelength (their sum is the illuminant's
    /// white, Y = 1).
    #[must_use]
    pub fn xyz_weights(&self) -> &[[f64; 3]] {
        &self.xyz_weights
    }

    /// Σₖ f(λₖ) wₖ over the wavelengths, with weights `w`.
    #[inline]
    fn sum(w: &[[f64; 3]], l: &[f64], mut f: impl FnMut(f64) -> f64) -> [f64; 3] {
        let mut acc = [0.0; 3];
        for (wk, &lk) in w.iter().zip(l) {
            let r = f(lk);
            acc[0] += r * wk[0];
            acc[1] += r * wk[1];
            acc[2] += r * wk[2];
        }
        acc
    }

    /// Linear sRGB of the reflectance (or BRDF slice) `f(λ)`, evaluated once
    /// at each wavelength. Not clipped.
    #[must_use]
    pub fn rgb_of(&self, f: impl FnMut(f64) -> f64) -> [f64; 3] {
        Self::sum(&self.weights, &self.wavelengths, f)
    }

    /// XYZ (white Y = 1) of the reflectance `f(λ)`.
    #[must_use]
    pub fn xyz_of(&self, f: impl FnMut(f64) -> f64) -> [f64; 3] {
        Self::sum(&self.xyz_weights, &self.wavelengths, f)
    }

    /// Linear sRGB of R(·, ωi, ωv) under the illuminant, in 1/sr (the sphere
    /// renderer multiplies by the light's irradiance and cos θi). Not
    /// clipped: out-of-gamut colours have negative channels, which the
    /// renderer counts as 0.
    #[must_use]
    pub fn rgb(&self, brdf: &dyn Brdf, wi: DVec3, wv: DVec3) -> [f64; 3] {
        self.rgb_of(|l| brdf.eval_dir(l, wi, wv))
    }
}

/// Linear sRGB of `brdf` for the direction pair (ωi, ωv) integrated over
/// 380–780 nm (10 nm) under D65, by [`SpectralRgb::standard`]; a drop-in
/// replacement for
/// [`rgb_at_representative_wavelengths`](crate::render::sphere::rgb_at_representative_wavelengths)
/// as the hook of [`render_brdf_sphere_with`].
#[must_use]
pub fn spectral_rgb(brdf: &dyn Brdf, wi: DVec3, wv: DVec3) -> [f64; 3] {
    SpectralRgb::standard().rgb(brdf, wi, wv)
}

/// The material's coefficients, each once: ρd, ρs and the Fresnel
/// parameters F0, η, k present.
fn coefficients(material: &Material) -> Vec<Spectrum> {
    material
        .param_values()
        .into_iter()
        .filter_map(|(_, v)| match v {
            crate::bases::ModelValue::Spectrum(s) => Some(s),
            _ => None,
        })
        .collect()
}

/// True when any coefficient of the material is [`Spectrum::Sampled`] (a
/// spectral fit): such materials are rendered through the matching
/// functions ([`render_material_sphere`]).
#[must_use]
pub fn material_is_spectral(material: &Material) -> bool {
    coefficients(material)
        .into_iter()
        .any(|s| matches!(s, Spectrum::Sampled { .. }))
}

/// Every finite sample wavelength (nm) of the material's
/// [`Spectrum::Sampled`] coefficients, increasing, without duplicates; empty
/// when there are none.
#[must_use]
pub fn material_wavelengths(material: &Material) -> Vec<f64> {
    let mut out: Vec<f64> = coefficients(material)
        .into_iter()
        .filter_map(|s| match s {
            Spectrum::Sampled { lambda_nm, .. } => Some(lambda_nm.into_iter()),
            _ => None,
        })
        .flatten()
        .filter(|l| l.is_finite())
        .collect();
    out.sort_by(f64::total_cmp);
    out.dedup_by(|a, b| (*a - *b).abs() < SAME_NM);
    out
}

/// Renders `brdf` on the sphere through `mapping` (see the module docs).
#[must_use]
pub fn render_spectral_sphere(
    brdf: &dyn Brdf,
    opts: &SphereOptions,
    mapping: &SpectralRgb,
) -> Image {
    render_brdf_sphere_with(brdf, opts, |b, wi, wv| mapping.rgb(b, wi, wv))
}

/// Renders a material's sphere: through the matching functions under D65
/// ([`SpectralRgb::for_material`]) when it is spectral
/// ([`material_is_spectral`]), at the representative wavelengths
/// otherwise.
#[must_use]
pub fn render_material_sphere(material: &Material, opts: &SphereOptions) -> Image {
    if material_is_spectral(material) {
        render_spectral_sphere(
            material.as_brdf(),
            opts,
            &SpectralRgb::for_material(material),
        )
    } else {
        render_brdf_sphere(material.as_brdf(), opts)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::colour::spectrum_reflectance_to_xyz;

    #[test]
    fn standard_grid() {
        assert_eq!(STANDARD_WAVELENGTHS_NM[0], 380.0);
        assert_eq!(STANDARD_WAVELENGTHS_NM[40], 780.0);
        let m = SpectralRgb::standard();
        assert_eq!(m.wavelengths(), &STANDARD_WAVELENGTHS_NM[..]);
        let y: f64 = m.xyz_weights().iter().map(|w| w[1]).sum();
        assert!((y - 1.0).abs() < 1e-12, "{y}");
        let w = m.rgb_of(|_| 1.0);
        for c in w {
            assert!((c - 1.0).abs() < 5e-4, "{w:?}");
        }
    }

    #[test]
    fn exact_for_piecewise_linear_spectra() {
        let s = Spectrum::sampled(
            vec![400.0, 455.0, 500.0, 620.0, 700.0],
            vec![0.1, 0.7, 0.3, 0.9, 0.2],
        )
        .unwrap();
        let m = SpectralRgb::new(&[700.0, 400.0, 455.0, 500.0, 620.0], Illuminant::D65).unwrap();
        assert_eq!(m.wavelengths(), &[400.0, 455.0, 500.0, 620.0, 700.0]);
        let a = m.xyz_of(|l| s.at(l));
        let b = spectrum_reflectance_to_xyz(&s, Illuminant::D65);
        for c in 0..3 {
            assert!((a[c] - b[c]).abs() < 1e-12, "{a:?} {b:?}");
        }
    }

    #[test]
    fn bad_lists_and_invisible_wavelengths() {
        assert!(SpectralRgb::new(&[], Illuminant::D65).is_err());
        assert!(SpectralRgb::new(&[f64::NAN], Illuminant::D65).is_err());
        let m = SpectralRgb::new(&[100.0, 200.0, 550.0, 1000.0, 1100.0], Illuminant::D65).unwrap();
        assert_eq!(m.wavelengths(), &[200.0, 550.0, 1000.0]);
        // Beyond the last wavelength R is its end value, so 200 nm stands
        // for the whole visible range.
        let ends = SpectralRgb::new(&[100.0, 200.0], Illuminant::D65).unwrap();
        assert_eq!(ends.wavelengths(), &[200.0]);
        let w = ends.rgb_of(|_| 1.0);
        let s = SpectralRgb::standard().rgb_of(|_| 1.0);
        for c in 0..3 {
            assert!((w[c] - s[c]).abs() < 1e-12, "{w:?} {s:?}");
        }
    }
}
