//! Every representation of one colour at once: what `brdfkit color` prints
//! and what a spectral fit report shows for ρd(λ) and ρs(λ).

use serde::{Deserialize, Serialize};

use super::cie::Illuminant;
use super::cmyk::{rgb_to_cmy, rgb_to_cmyk};
use super::hsv::rgb_to_hsv;
use super::srgb::{
    decode_srgb, encode_srgb, gamut_clip, linear_srgb_to_xyz, srgb8_to_hex, to_srgb8,
    xyz_to_linear_srgb,
};
use super::xyz::{emission_to_xyz, reflectance_to_xyz, spectrum_reflectance_to_xyz, xyz_to_xy};
use crate::spectrum::Spectrum;
use crate::Result;

/// One colour in every representation. The field names are the keys of
/// `brdfkit color --json`.
///
/// `xyz`, `xy` and `linear_srgb` describe the colour itself (not clipped);
/// `rgb`, `hsv`, `cmy`, `cmyk`, `srgb8` and `hex` describe what a display can
/// show: linear sRGB clamped to [0, 1] (as `glColor3f` clamps), then encoded.
/// `in_gamut` says whether that clamping changed the colour (beyond
/// [`super::srgb::GAMUT_TOLERANCE`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ColourSummary {
    /// Encoded (display) sRGB in [0, 1], clipped.
    pub rgb: [f64; 3],
    /// [hue in degrees in [0, 360), saturation, value] of `rgb` (hexcone).
    pub hsv: [f64; 3],
    /// (1, 1, 1) − `rgb`.
    pub cmy: [f64; 3],
    /// The lecture's CMYK of `cmy`: k = min(c, m, y), (c − k, m − k, y − k, k).
    pub cmyk: [f64; 4],
    /// CIE 1931 XYZ, white at Y = 1 (not clipped).
    pub xyz: [f64; 3],
    /// CIE 1931 chromaticity (x, y) of `xyz` (black: the D65 white point).
    pub xy: [f64; 2],
    /// Linear sRGB of `xyz` (IEC 61966-2-1 matrix; not clipped).
    pub linear_srgb: [f64; 3],
    /// `rgb` as 8-bit values (rounded).
    pub srgb8: [u8; 3],
    /// `rgb` as `#rrggbb`.
    pub hex: String,
    /// False when `linear_srgb` was outside [0, 1] and had to be clipped.
    pub in_gamut: bool,
}

impl ColourSummary {
    /// Everything, given the unclipped linear sRGB and the XYZ it came from.
    fn build(linear: [f64; 3], xyz: [f64; 3], rgb_exact: Option<[f64; 3]>) -> Self {
        let gamut = gamut_clip(linear);
        // When the caller gave encoded values, keep them exactly (clamped)
        // rather than re-encoding the decoded values.
        let rgb = match rgb_exact {
            Some(e) => gamut_clip(e).clipped,
            None => encode_srgb(gamut.clipped),
        };
        let srgb8 = to_srgb8(rgb);
        ColourSummary {
            rgb,
            hsv: rgb_to_hsv(rgb),
            cmy: rgb_to_cmy(rgb),
            cmyk: rgb_to_cmyk(rgb),
            xyz,
            xy: xyz_to_xy(xyz),
            linear_srgb: linear,
            srgb8,
            hex: srgb8_to_hex(srgb8),
            in_gamut: gamut.in_gamut,
        }
    }

    /// The colour with encoded (display) sRGB `rgb`, nominally in [0, 1]
    /// (the lecture's table of named colours is such values):
    /// linear = decode(rgb), XYZ = `LINEAR_SRGB_TO_XYZ` · linear.
    #[must_use]
    pub fn from_srgb(rgb: [f64; 3]) -> Self {
        let linear = decode_srgb(rgb);
        Self::build(linear, linear_srgb_to_xyz(linear), Some(rgb))
    }

    /// The colour with linear sRGB `linear` (any values; out of [0, 1] is
    /// out of gamut).
    #[must_use]
    pub fn from_linear_srgb(linear: [f64; 3]) -> Self {
        Self::build(linear, linear_srgb_to_xyz(linear), None)
    }

    /// The colour with CIE XYZ `xyz` (white Y = 1, D65-relative as sRGB is).
    #[must_use]
    pub fn from_xyz(xyz: [f64; 3]) -> Self {
        Self::build(xyz_to_linear_srgb(xyz), xyz, None)
    }
}

/// The colour of a surface with reflectance samples (λ nm, value) under
/// `illuminant` (D65 for sRGB): XYZ by [`reflectance_to_xyz`] (white Y = 1),
/// then every other representation. No chromatic adaptation: under A or E
/// the sRGB values are those of the light reaching a D65-adapted viewer.
///
/// Errors on bad samples (empty, not finite, λ not increasing).
pub fn reflectance_summary(
    samples: &[(f64, f64)],
    illuminant: Illuminant,
) -> Result<ColourSummary> {
    Ok(ColourSummary::from_xyz(reflectance_to_xyz(
        samples, illuminant,
    )?))
}

/// The colour of a surface whose reflectance is a [`Spectrum`] (a fitted ρd
/// or ρs, say) under `illuminant`: XYZ by [`spectrum_reflectance_to_xyz`]
/// (white Y = 1). Pass [`Illuminant::D65`] for the sRGB appearance.
#[must_use]
pub fn spectrum_summary(spectrum: &Spectrum, illuminant: Illuminant) -> ColourSummary {
    ColourSummary::from_xyz(spectrum_reflectance_to_xyz(spectrum, illuminant))
}

/// The colour of emitted light with spectral power samples (λ nm, value):
/// XYZ by [`emission_to_xyz`], normalised so that **Y = 1**, so `rgb` is the
/// light at the luminance of the display's white (saturated lights are out of
/// gamut, and are clipped).
///
/// Errors on bad samples and for a light with no luminance.
pub fn emission_summary(samples: &[(f64, f64)]) -> Result<ColourSummary> {
    Ok(ColourSummary::from_xyz(emission_to_xyz(samples)?))
}
