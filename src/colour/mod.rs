//! Colour science from the lecture: the CIE 1931 standard observer, XYZ and
//! xy chromaticity, sRGB, HSV, CMY and CMYK, and the colour of spectra.
//!
//! The pipeline, with the function for each step:
//!
//! ```text
//! spectrum (λ, value) ──▶ XYZ ──▶ xy
//!   emission_to_xyz       │  xyz_to_xy
//!   reflectance_to_xyz    ▼
//!                    linear sRGB ──▶ encoded sRGB ──▶ srgb8, hex
//!         xyz_to_linear_srgb   srgb_encode    to_srgb8, srgb_to_hex
//!                                  │
//!                                  ├──▶ HSV   rgb_to_hsv / hsv_to_rgb
//!                                  └──▶ CMY ──▶ CMYK   rgb_to_cmy, cmy_to_cmyk
//! ```
//!
//! Data ([`cie`]): the CIE 1931 2° colour-matching functions (360–830 nm,
//! 5 nm, CIE 015:2018 / ISO/CIE 11664-1), D65 (CIE 015 / ISO/CIE 11664-2),
//! illuminant A (its defining Planck formula) and E. [`ColourSummary`] gathers
//! every representation; [`spectrum_summary`] gives it for a model's
//! [`Spectrum`](crate::Spectrum) coefficient under D65.
//!
//! Conventions: XYZ has white at Y = 1; "rgb" or "sRGB" alone means encoded
//! (display) values in [0, 1], "linear sRGB" the light-linear ones; hue is in
//! degrees. Out-of-gamut colours are clipped only where a displayable value is
//! asked for, and the clipping is reported ([`Gamut`], `in_gamut`).
//!
//! ```
//! use brdfkit::colour::{self, Illuminant};
//!
//! // The lecture's orange: hue 60° × 0.65 = 39°.
//! let c = colour::ColourSummary::from_srgb([1.0, 0.65, 0.0]);
//! assert!((c.hsv[0] - 39.0).abs() < 1e-12);
//! assert_eq!(c.cmyk, [0.0, 1.0 - 0.65, 1.0, 0.0]);
//! assert_eq!(c.hex, "#ffa600");
//!
//! // A flat 50 % grey reflectance under D65 has the D65 chromaticity.
//! let xyz = colour::reflectance_to_xyz(&[(380.0, 0.5), (780.0, 0.5)], Illuminant::D65).unwrap();
//! let xy = colour::xyz_to_xy(xyz);
//! assert!((xyz[1] - 0.5).abs() < 1e-12);
//! assert!((xy[0] - 0.3127).abs() < 1e-4 && (xy[1] - 0.3290).abs() < 1e-4);
//! ```

pub mod cie;
pub mod cmyk;
pub mod hsv;
pub mod spd_csv;
pub mod srgb;
pub mod summary;
pub mod xyz;

pub use cie::{
    cmf, illuminant_a, spectral_locus, Illuminant, CMF_1931_2DEG, D65_SPD, D65_WHITE_XY,
    SRGB_PRIMARIES_XY,
};
pub use cmyk::{cmy_to_cmyk, cmy_to_rgb, cmyk_to_cmy, cmyk_to_rgb, rgb_to_cmy, rgb_to_cmyk};
pub use hsv::{hsv_to_rgb, rgb_to_hsv};
pub use spd_csv::{parse_spectrum_csv, read_spectrum_csv};
pub use srgb::{
    clamp01, clamp_rgb, decode_srgb, encode_srgb, gamut_clip, linear_srgb_to_xyz, parse_hex,
    srgb8_to_hex, srgb_decode, srgb_encode, srgb_to_hex, to_srgb8, xy_in_srgb_gamut,
    xyz_to_linear_srgb, Gamut,
};
pub use summary::{emission_summary, reflectance_summary, spectrum_summary, ColourSummary};
pub use xyz::{
    emission_to_xyz, illuminant_xyz, monochromatic_xyz, reflectance_to_xyz,
    spectrum_reflectance_to_xyz, spectrum_tristimulus, xy_to_xyz, xyz_to_xy,
};
