//! sRGB (IEC 61966-2-1:1999): XYZ ↔ linear sRGB, the transfer function,
//! 8-bit values and hex, and gamut clipping as `glColor3f` clamps.
//!
//! # Which matrix
//! XYZ → linear sRGB uses the standard's 4-decimal matrix
//! [`XYZ_TO_LINEAR_SRGB`] (D65 white, no chromatic adaptation); linear sRGB →
//! XYZ uses its **exact inverse** [`LINEAR_SRGB_TO_XYZ`] (computed in rational
//! arithmetic and rounded to f64), so the two directions round-trip to
//! machine precision. (The standard also prints a 4-decimal forward matrix,
//! 0.4124 0.3576 0.1805 / 0.2126 0.7152 0.0722 / 0.0193 0.1192 0.9505; it is
//! not the exact inverse of the first and is not used. The two agree to
//! 3 × 10⁻⁵.)
//!
//! # Encoded and linear
//! "sRGB" or "rgb" without qualification means *encoded* (display,
//! gamma-corrected) values in [0, 1], such as the lecture's table of named
//! colours. [`srgb_decode`] turns them into linear light, [`srgb_encode`]
//! back.

use serde::Serialize;

use super::cie::SRGB_PRIMARIES_XY;

/// XYZ (white Y = 1) → linear sRGB, IEC 61966-2-1:1999, 4 decimals.
#[rustfmt::skip]
pub const XYZ_TO_LINEAR_SRGB: [[f64; 3]; 3] = [
    [ 3.2406, -1.5372, -0.4986],
    [-0.9689,  1.8758,  0.0415],
    [ 0.0557, -0.2040,  1.0570],
];

/// Linear sRGB → XYZ: the exact inverse of [`XYZ_TO_LINEAR_SRGB`], rounded to
/// f64. Linear white (1, 1, 1) maps to XYZ ≈ (0.950472, 0.999957, 1.088978).
#[rustfmt::skip]
#[allow(clippy::excessive_precision)]
pub const LINEAR_SRGB_TO_XYZ: [[f64; 3]; 3] = [
    [0.41239558896741424, 0.3575834307637148, 0.18049264738170157],
    [0.21258623078559555, 0.7151703037034108, 0.07220049864333623],
    [0.019297215491746945, 0.11918386458084854, 0.9504971251315798],
];

/// `m · v` for a 3 × 3 matrix.
#[must_use]
fn mul(m: &[[f64; 3]; 3], v: [f64; 3]) -> [f64; 3] {
    [
        m[0][0] * v[0] + m[0][1] * v[1] + m[0][2] * v[2],
        m[1][0] * v[0] + m[1][1] * v[1] + m[1][2] * v[2],
        m[2][0] * v[0] + m[2][1] * v[1] + m[2][2] * v[2],
    ]
}

/// Linear sRGB of XYZ: `XYZ_TO_LINEAR_SRGB · [X, Y, Z]` (IEC 61966-2-1).
/// Not clipped: out-of-gamut colours have components below 0 or above 1
/// (see [`gamut_clip`]).
#[must_use]
pub fn xyz_to_linear_srgb(xyz: [f64; 3]) -> [f64; 3] {
    mul(&XYZ_TO_LINEAR_SRGB, xyz)
}

/// XYZ of linear sRGB: `LINEAR_SRGB_TO_XYZ · [R, G, B]`.
#[must_use]
pub fn linear_srgb_to_xyz(rgb: [f64; 3]) -> [f64; 3] {
    mul(&LINEAR_SRGB_TO_XYZ, rgb)
}

/// The linear-segment limit of the sRGB encoding (linear side).
pub const SRGB_LINEAR_LIMIT: f64 = 0.0031308;

/// sRGB encoding (the inverse EOTF) of one linear component c:
///
/// 12.92 c for c ≤ 0.0031308, otherwise 1.055 c^(1/2.4) − 0.055
/// (IEC 61966-2-1). Values below 0 continue the linear segment, so the
/// function is monotonic on all of ℝ; values above 1 follow the power law.
#[must_use]
pub fn srgb_encode(c: f64) -> f64 {
    if c <= SRGB_LINEAR_LIMIT {
        12.92 * c
    } else {
        // = 1.055 c^(1/2.4) − 0.055, written so that c = 1 gives exactly 1.
        1.0 + 1.055 * (c.powf(1.0 / 2.4) - 1.0)
    }
}

/// sRGB decoding (the EOTF) of one encoded component v, the exact inverse of
/// [`srgb_encode`]:
///
/// v / 12.92 for v ≤ 12.92 × 0.0031308 (= 0.04044994), otherwise
/// ((v + 0.055) / 1.055)^2.4.
///
/// (The standard rounds the threshold to 0.04045; between the two the
/// pieces differ by less than 10⁻⁸, and using the exact image of 0.0031308
/// keeps decode ∘ encode the identity.)
#[must_use]
pub fn srgb_decode(v: f64) -> f64 {
    if v <= 12.92 * SRGB_LINEAR_LIMIT {
        v / 12.92
    } else {
        ((v + 0.055) / 1.055).powf(2.4)
    }
}

/// [`srgb_encode`] of each component: linear → encoded sRGB.
#[must_use]
pub fn encode_srgb(linear: [f64; 3]) -> [f64; 3] {
    linear.map(srgb_encode)
}

/// [`srgb_decode`] of each component: encoded sRGB → linear.
#[must_use]
pub fn decode_srgb(encoded: [f64; 3]) -> [f64; 3] {
    encoded.map(srgb_decode)
}

/// Clamps to [0, 1] as OpenGL's `glColor3f` does with its arguments
/// (NaN becomes 0).
#[must_use]
pub fn clamp01(v: f64) -> f64 {
    if v >= 1.0 {
        1.0
    } else if v > 0.0 {
        v
    } else {
        // v ≤ 0 or NaN
        0.0
    }
}

/// [`clamp01`] of each component.
#[must_use]
pub fn clamp_rgb(rgb: [f64; 3]) -> [f64; 3] {
    rgb.map(clamp01)
}

/// How far outside [0, 1] a component may be and still count as in gamut:
/// 10⁻³ of linear light (about a ninth of an 8-bit step near white). It absorbs
/// rounding and the small difference between the computed D65 white
/// (0.312728, 0.329024) and the sRGB white (0.3127, 0.3290): the perfect white
/// reflector under D65 is linear sRGB (1.000006, 1.000076, 0.999823).
pub const GAMUT_TOLERANCE: f64 = 1e-3;

/// An RGB colour clamped into [0, 1]³ with a record of whether that changed
/// it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Gamut {
    /// True when every component was within [0, 1] (to [`GAMUT_TOLERANCE`]):
    /// the clipped colour is the colour asked for.
    pub in_gamut: bool,
    /// The components clamped to [0, 1] ([`clamp_rgb`]).
    pub clipped: [f64; 3],
}

/// Clips RGB (linear or encoded; the test is the same since the encoding maps
/// [0, 1] onto itself) to [0, 1] as `glColor3f` does, and reports whether the
/// colour was out of gamut (any component below −[`GAMUT_TOLERANCE`], above
/// 1 + [`GAMUT_TOLERANCE`], or NaN).
#[must_use]
pub fn gamut_clip(rgb: [f64; 3]) -> Gamut {
    let in_gamut = rgb
        .iter()
        .all(|c| *c >= -GAMUT_TOLERANCE && *c <= 1.0 + GAMUT_TOLERANCE);
    Gamut {
        in_gamut,
        clipped: clamp_rgb(rgb),
    }
}

/// 8-bit sRGB: each encoded component clamped to [0, 1], times 255, rounded
/// to the nearest integer (halves away from zero).
#[must_use]
pub fn to_srgb8(encoded: [f64; 3]) -> [u8; 3] {
    // clamp01 gives [0, 1], so the rounded value is in 0..=255 and the cast
    // is exact.
    encoded.map(|c| (clamp01(c) * 255.0).round() as u8)
}

/// Encoded sRGB in [0, 1] of 8-bit values: v / 255.
#[must_use]
pub fn from_srgb8(bytes: [u8; 3]) -> [f64; 3] {
    bytes.map(|b| f64::from(b) / 255.0)
}

/// `#rrggbb` (lower-case hex) of 8-bit sRGB.
#[must_use]
pub fn srgb8_to_hex(bytes: [u8; 3]) -> String {
    format!("#{:02x}{:02x}{:02x}", bytes[0], bytes[1], bytes[2])
}

/// `#rrggbb` of encoded sRGB in [0, 1] (clamped, see [`to_srgb8`]).
#[must_use]
pub fn srgb_to_hex(encoded: [f64; 3]) -> String {
    srgb8_to_hex(to_srgb8(encoded))
}

/// Parses `#rrggbb` or `rrggbb` (either case) into 8-bit sRGB; `None` if
/// malformed.
#[must_use]
pub fn parse_hex(s: &str) -> Option<[u8; 3]> {
    let h = s.trim();
    let h = h.strip_prefix('#').unwrap_or(h);
    if h.len() != 6 || !h.bytes().all(|b| b.is_ascii_hexdigit()) {
        return None;
    }
    let byte = |i: usize| u8::from_str_radix(&h[i..i + 2], 16).ok();
    Some([byte(0)?, byte(2)?, byte(4)?])
}

/// True when the chromaticity (x, y) lies inside (or on) the triangle of the
/// sRGB primaries [`SRGB_PRIMARIES_XY`]: a colour of that chromaticity is
/// displayable at *some* brightness.
#[must_use]
pub fn xy_in_srgb_gamut(xy: [f64; 2]) -> bool {
    let [r, g, b] = SRGB_PRIMARIES_XY;
    // Signed area of (a, b, p); the triangle r → g → b is counter-clockwise.
    let side =
        |a: [f64; 2], c: [f64; 2]| (c[0] - a[0]) * (xy[1] - a[1]) - (c[1] - a[1]) * (xy[0] - a[0]);
    let eps = -1e-12;
    side(r, g) >= eps && side(g, b) >= eps && side(b, r) >= eps
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matrices_are_inverse() {
        for i in 0..3 {
            let mut e = [0.0; 3];
            e[i] = 1.0;
            let back = xyz_to_linear_srgb(linear_srgb_to_xyz(e));
            for (j, b) in back.iter().enumerate() {
                let want = if i == j { 1.0 } else { 0.0 };
                assert!((b - want).abs() < 1e-15, "{i}{j}: {b}");
            }
        }
    }

    #[test]
    fn transfer_points() {
        assert_eq!(srgb_encode(0.0), 0.0);
        assert_eq!(srgb_encode(1.0), 1.0);
        assert_eq!(srgb_decode(1.0), 1.0);
        assert!((srgb_decode(0.5) - 0.214_041_140_482_232_55).abs() < 1e-15);
        assert!((srgb_decode(srgb_encode(0.0031308)) - 0.0031308).abs() < 1e-18);
        assert!((srgb_decode(0.04045) - 0.04045 / 12.92).abs() < 1e-8);
        assert!((srgb_encode(-0.1) + 1.292).abs() < 1e-15);
    }

    #[test]
    fn hex_and_bytes() {
        assert_eq!(to_srgb8([1.0, 0.65, 0.0]), [255, 166, 0]);
        assert_eq!(srgb_to_hex([1.0, 0.65, 0.0]), "#ffa600");
        assert_eq!(to_srgb8([-0.2, 1.7, f64::NAN]), [0, 255, 0]);
        assert_eq!(parse_hex("#FFa600"), Some([255, 166, 0]));
        assert_eq!(parse_hex("ffa600"), Some([255, 166, 0]));
        assert_eq!(parse_hex("#ffa60"), None);
        assert_eq!(parse_hex("#ffa60g"), None);
        assert_eq!(from_srgb8([255, 0, 51]), [1.0, 0.0, 0.2]);
    }

    #[test]
    fn gamut() {
        let g = gamut_clip([1.2, 0.5, -0.1]);
        assert!(!g.in_gamut);
        assert_eq!(g.clipped, [1.0, 0.5, 0.0]);
        assert!(gamut_clip([1.0005, 0.0, -0.0005]).in_gamut);
        assert!(!gamut_clip([f64::NAN, 0.0, 0.0]).in_gamut);
        assert!(xy_in_srgb_gamut([0.3127, 0.329]));
        assert!(xy_in_srgb_gamut([0.64, 0.33]));
        assert!(!xy_in_srgb_gamut([0.0743, 0.8338])); // 520 nm
        assert!(!xy_in_srgb_gamut([0.7347, 0.2653])); // 700 nm
    }
}
