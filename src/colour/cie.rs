//! CIE colorimetric data: the CIE 1931 2° standard observer and the
//! illuminants D65, A and E.
//!
//! # Sources
//! - Colour-matching functions x̄(λ), ȳ(λ), z̄(λ) of the CIE 1931 standard
//!   colorimetric observer (2°), 360–830 nm at 5 nm, as published by the CIE in
//!   CIE 015:2018 *Colorimetry*, 4th ed., in its tables of the standard
//!   observers (also ISO/CIE 11664-1:2019,
//!   *Colorimetry — Part 1: CIE standard colorimetric observers*, and the CIE
//!   data set `CIE_xyz_1931_2deg`), to the CIE's 7 significant digits
//!   (for example x̄(550) = 0.4334499, ȳ(550) = 0.9949501, z̄(550) = 0.008749999).
//! - Relative spectral power distribution of CIE standard illuminant D65,
//!   300–830 nm at 5 nm, normalised to 100 at 560 nm: CIE 015:2018, in its
//!   tables of the standard illuminants (also ISO/CIE 11664-2:2022,
//!   *Part 2: CIE standard illuminants*).
//! - CIE standard illuminant A is *defined* by a formula (ISO/CIE 11664-2,
//!   CIE 015:2018): a Planckian radiator, in the form
//!   S_A(λ) = 100 · (560/λ)⁵ · (e^(c₂/(560·T)) − 1) / (e^(c₂/(λ·T)) − 1),
//!   λ in nm, with c₂ = 1.435 × 10⁷ nm·K and T = 2848 K, normalised to 100 at
//!   560 nm. (That ratio c₂/T is, to 2 × 10⁻⁴, the same as
//!   c₂ = 1.4388 × 10⁷ nm·K with T = 2856 K on the current temperature scale: "2856 K" is the nominal
//!   colour temperature of A. Using c₂ = 1.435 × 10⁷ with T = 2856 K would be a
//!   different, bluer source: xy ≈ (0.44696, 0.40726) instead of
//!   (0.44757, 0.40745).) [`illuminant_a`] evaluates this formula directly;
//!   it reproduces the CIE's tabulated values (0.930483 at 300 nm, 241.675 at
//!   780 nm).
//! - Illuminant E (equal energy) is 1 at every wavelength.
//!
//! # Between the samples
//! - The colour-matching functions are interpolated between their 5 nm
//!   samples with Sprague's fifth-order formula, as CIE 167:2005
//!   (*Recommended practice for tabulating spectral data for use in colour
//!   computations*) recommends for 5 nm data, the two points beyond each end
//!   extrapolated with that report's coefficients. This reproduces the CIE's
//!   own 1 nm table to about 10⁻⁴ (x̄(551) = 0.448794 against the CIE's
//!   0.4487953), where linear interpolation is off by more than 10⁻³ in
//!   places (z̄(472): 1.18934 against 1.1878243). They are
//!   zero outside 360–830 nm and clamped at 0 (the interpolant may dip below
//!   zero by ~10⁻⁷ where z̄ reaches 0).
//! - D65 is interpolated linearly: its 5 nm values are themselves the linear
//!   interpolations of the CIE's 10 nm values (e.g. 1.6643 at 305 nm is the
//!   mean of 0.0341 and 3.2945).

use serde::{Deserialize, Serialize};

/// First wavelength (nm) of [`CMF_1931_2DEG`].
pub const CMF_START_NM: f64 = 360.0;
/// Last wavelength (nm) of [`CMF_1931_2DEG`].
pub const CMF_END_NM: f64 = 830.0;
/// Wavelength step (nm) of [`CMF_1931_2DEG`] and [`D65_SPD`].
pub const TABLE_STEP_NM: f64 = 5.0;

/// The CIE 1931 2° standard observer [x̄, ȳ, z̄] at 360, 365, …, 830 nm
/// (95 rows, 5 nm apart).
///
/// From CIE 015:2018 / ISO/CIE 11664-1:2019 (see the module docs).
/// At this sampling Σȳ = 21.371 (and Σx̄ ≈ Σz̄ ≈ 21.37, so that the
/// equal-energy illuminant E has x = y ≈ 1/3).
#[rustfmt::skip]
pub const CMF_1931_2DEG: [[f64; 3]; 95] = [
    [0.0001299, 0.000003917, 0.0006061], // 360
    [0.0002321, 0.000006965, 0.001086], // 365
    [0.0004149, 0.00001239, 0.001946], // 370
    [0.0007416, 0.00002202, 0.003486], // 375
    [0.001368, 0.000039, 0.006450001], // 380
    [0.002236, 0.000064, 0.01054999], // 385
    [0.004243, 0.00012, 0.02005001], // 390
    [0.00765, 0.000217, 0.03621], // 395
    [0.01431, 0.000396, 0.06785001], // 400
    [0.02319, 0.00064, 0.1102], // 405
    [0.04351, 0.00121, 0.2074], // 410
    [0.07763, 0.00218, 0.3713], // 415
    [0.13438, 0.004, 0.6456], // 420
    [0.21477, 0.0073, 1.0390501], // 425
    [0.2839, 0.0116, 1.3856], // 430
    [0.3285, 0.01684, 1.62296], // 435
    [0.34828, 0.023, 1.74706], // 440
    [0.34806, 0.0298, 1.7826], // 445
    [0.3362, 0.038, 1.77211], // 450
    [0.3187, 0.048, 1.7441], // 455
    [0.2908, 0.06, 1.6692], // 460
    [0.2511, 0.0739, 1.5281], // 465
    [0.19536, 0.09098, 1.28764], // 470
    [0.1421, 0.1126, 1.0419], // 475
    [0.09564, 0.13902, 0.8129501], // 480
    [0.05795001, 0.1693, 0.6162], // 485
    [0.03201, 0.20802, 0.46518], // 490
    [0.0147, 0.2586, 0.3533], // 495
    [0.0049, 0.323, 0.272], // 500
    [0.0024, 0.4073, 0.2123], // 505
    [0.0093, 0.503, 0.1582], // 510
    [0.0291, 0.6082, 0.1117], // 515
    [0.06327, 0.71, 0.07824999], // 520
    [0.1096, 0.7932, 0.05725001], // 525
    [0.1655, 0.862, 0.04216], // 530
    [0.2257499, 0.9148501, 0.02984], // 535
    [0.2904, 0.954, 0.0203], // 540
    [0.3597, 0.9803, 0.0134], // 545
    [0.4334499, 0.9949501, 0.008749999], // 550
    [0.5120501, 1.0, 0.005749999], // 555
    [0.5945, 0.995, 0.0039], // 560
    [0.6784, 0.9786, 0.002749999], // 565
    [0.7621, 0.952, 0.0021], // 570
    [0.8425, 0.9154, 0.0018], // 575
    [0.9163, 0.87, 0.001650001], // 580
    [0.9786, 0.8163, 0.0014], // 585
    [1.0263, 0.757, 0.0011], // 590
    [1.0567, 0.6949, 0.001], // 595
    [1.0622, 0.631, 0.0008], // 600
    [1.0456, 0.5668, 0.0006], // 605
    [1.0026, 0.503, 0.00034], // 610
    [0.9384, 0.4412, 0.00024], // 615
    [0.8544499, 0.381, 0.00019], // 620
    [0.7514, 0.321, 0.0001], // 625
    [0.6424, 0.265, 0.00004999999], // 630
    [0.5419, 0.217, 0.00003], // 635
    [0.4479, 0.175, 0.00002], // 640
    [0.3608, 0.1382, 0.00001], // 645
    [0.2835, 0.107, 0.0], // 650
    [0.2187, 0.0816, 0.0], // 655
    [0.1649, 0.061, 0.0], // 660
    [0.1212, 0.04458, 0.0], // 665
    [0.0874, 0.032, 0.0], // 670
    [0.0636, 0.0232, 0.0], // 675
    [0.04677, 0.017, 0.0], // 680
    [0.0329, 0.01192, 0.0], // 685
    [0.0227, 0.00821, 0.0], // 690
    [0.01584, 0.005723, 0.0], // 695
    [0.01135916, 0.004102, 0.0], // 700
    [0.008110916, 0.002929, 0.0], // 705
    [0.005790346, 0.002091, 0.0], // 710
    [0.004109457, 0.001484, 0.0], // 715
    [0.002899327, 0.001047, 0.0], // 720
    [0.00204919, 0.00074, 0.0], // 725
    [0.001439971, 0.00052, 0.0], // 730
    [0.0009999493, 0.0003611, 0.0], // 735
    [0.0006900786, 0.0002492, 0.0], // 740
    [0.0004760213, 0.0001719, 0.0], // 745
    [0.0003323011, 0.00012, 0.0], // 750
    [0.0002348261, 0.0000848, 0.0], // 755
    [0.0001661505, 0.00006, 0.0], // 760
    [0.000117413, 0.0000424, 0.0], // 765
    [0.00008307527, 0.00003, 0.0], // 770
    [0.00005870652, 0.0000212, 0.0], // 775
    [0.00004150994, 0.00001499, 0.0], // 780
    [0.00002935326, 0.0000106, 0.0], // 785
    [0.00002067383, 0.0000074657, 0.0], // 790
    [0.00001455977, 0.0000052578, 0.0], // 795
    [0.00001025398, 0.0000037029, 0.0], // 800
    [0.000007221456, 0.0000026078, 0.0], // 805
    [0.000005085868, 0.0000018366, 0.0], // 810
    [0.000003581652, 0.0000012934, 0.0], // 815
    [0.000002522525, 0.00000091093, 0.0], // 820
    [0.000001776509, 0.00000064153, 0.0], // 825
    [0.000001251141, 0.00000045181, 0.0], // 830
];

/// First wavelength (nm) of [`D65_SPD`].
pub const D65_START_NM: f64 = 300.0;
/// Last wavelength (nm) of [`D65_SPD`].
pub const D65_END_NM: f64 = 830.0;

/// CIE standard illuminant D65, relative spectral power at 300, 305, …,
/// 830 nm (107 values, 5 nm apart), 100 at 560 nm.
///
/// From CIE 015:2018 / ISO/CIE 11664-2 (see the module docs).
#[rustfmt::skip]
pub const D65_SPD: [f64; 107] = [
    0.0341, 1.6643, 3.2945, 11.7652, 20.236, 28.6447, 37.0535, 38.5011, 39.9488, 42.4302, // 300–345
    44.9117, 45.775, 46.6383, 49.3637, 52.0891, 51.0323, 49.9755, 52.3118, 54.6482, 68.7015, // 350–395
    82.7549, 87.1204, 91.486, 92.4589, 93.4318, 90.057, 86.6823, 95.7736, 104.865, 110.936, // 400–445
    117.008, 117.41, 117.812, 116.336, 114.861, 115.392, 115.923, 112.367, 108.811, 109.082, // 450–495
    109.354, 108.578, 107.802, 106.296, 104.79, 106.239, 107.689, 106.047, 104.405, 104.225, // 500–545
    104.046, 102.023, 100.0, 98.1671, 96.3342, 96.0611, 95.788, 92.2368, 88.6856, 89.3459, // 550–595
    90.0062, 89.8026, 89.5991, 88.6489, 87.6987, 85.4936, 83.2886, 83.4939, 83.6992, 81.863, // 600–645
    80.0268, 80.1207, 80.2146, 81.2462, 82.2778, 80.281, 78.2842, 74.0027, 69.7213, 70.6652, // 650–695
    71.6091, 72.979, 74.349, 67.9765, 61.604, 65.7448, 69.8856, 72.4863, 75.087, 69.3398, // 700–745
    63.5927, 55.0054, 46.4182, 56.6118, 66.8054, 65.0941, 63.3828, 63.8434, 64.304, 61.8779, // 750–795
    59.4519, 55.7054, 51.959, 54.6998, 57.4406, 58.8765, 60.3125, // 800–830
];

/// Chromaticity (x, y) of the D65 white point as the sRGB standard
/// (IEC 61966-2-1) fixes it: (0.3127, 0.3290). The D65 spectrum integrated
/// against the observer ([`super::illuminant_xyz`]) gives (0.312728, 0.329024).
pub const D65_WHITE_XY: [f64; 2] = [0.3127, 0.3290];

/// Chromaticities (x, y) of the sRGB primaries red, green and blue
/// (IEC 61966-2-1 = ITU-R BT.709).
pub const SRGB_PRIMARIES_XY: [[f64; 2]; 3] = [[0.64, 0.33], [0.30, 0.60], [0.15, 0.06]];

/// Where λ falls in a table sampled every [`TABLE_STEP_NM`] from `start`:
/// the interval's first index i (≤ len − 2) and the fraction in [0, 1];
/// `None` outside the table or for a NaN λ.
fn table_position(start: f64, len: usize, lambda_nm: f64) -> Option<(usize, f64)> {
    let t = (lambda_nm - start) / TABLE_STEP_NM;
    let last = (len - 1) as f64;
    if t.is_nan() || t < 0.0 || t > last {
        return None;
    }
    // 0 ≤ t ≤ last, so the floor is a valid index; at the last sample the
    // interval is the last one (i = len − 2) with fraction 1.
    let i = (t.floor() as usize).min(len - 2);
    Some((i, t - i as f64))
}

/// Row `j` of [`CMF_1931_2DEG`] for j in −2 ..= 96: the two rows beyond each
/// end are extrapolated as CIE 167:2005 (for Sprague interpolation) gives:
/// P₋₂ = (884P₀ − 1960P₁ + 3033P₂ − 2648P₃ + 1080P₄ − 180P₅)/209,
/// P₋₁ = (508P₀ − 540P₁ + 488P₂ − 367P₃ + 144P₄ − 24P₅)/209, and mirrored at
/// the long-wavelength end.
fn cmf_row_extended(j: isize) -> [f64; 3] {
    const FAR: [f64; 6] = [884.0, -1960.0, 3033.0, -2648.0, 1080.0, -180.0];
    const NEAR: [f64; 6] = [508.0, -540.0, 488.0, -367.0, 144.0, -24.0];
    let n = CMF_1931_2DEG.len() as isize;
    let extrapolate = |coef: &[f64; 6], row: &dyn Fn(usize) -> [f64; 3]| {
        let mut out = [0.0; 3];
        for (k, c) in coef.iter().enumerate() {
            let r = row(k);
            for ch in 0..3 {
                out[ch] += c * r[ch] / 209.0;
            }
        }
        out
    };
    let from_start = |k: usize| CMF_1931_2DEG[k];
    let from_end = |k: usize| CMF_1931_2DEG[CMF_1931_2DEG.len() - 1 - k];
    match j {
        -2 => extrapolate(&FAR, &from_start),
        -1 => extrapolate(&NEAR, &from_start),
        // 0 ≤ j < n: a table row.
        j if j < n => CMF_1931_2DEG[j.max(0) as usize],
        j if j == n => extrapolate(&NEAR, &from_end),
        _ => extrapolate(&FAR, &from_end),
    }
}

/// The CIE 1931 2° colour-matching functions [x̄(λ), ȳ(λ), z̄(λ)] at λ (nm):
/// the 5 nm samples of [`CMF_1931_2DEG`] at 360, 365, …, 830 nm, Sprague's
/// interpolation (CIE 167:2005) between them, zero outside 360–830 nm (and
/// for a NaN λ), never negative.
///
/// Between P₀ at λ₀ and P₁ at λ₀ + 5 nm, with x = (λ − λ₀)/5 and the
/// neighbours P₋₂, P₋₁, P₂, P₃:
/// P(x) = P₀ + a₁x + a₂x² + a₃x³ + a₄x⁴ + a₅x⁵, where
/// 24a₁ = 2P₋₂ − 16P₋₁ + 16P₁ − 2P₂,
/// 24a₂ = −P₋₂ + 16P₋₁ − 30P₀ + 16P₁ − P₂,
/// 24a₃ = −9P₋₂ + 39P₋₁ − 70P₀ + 66P₁ − 33P₂ + 7P₃,
/// 24a₄ = 13P₋₂ − 64P₋₁ + 126P₀ − 124P₁ + 61P₂ − 12P₃,
/// 24a₅ = −5P₋₂ + 25P₋₁ − 50P₀ + 50P₁ − 25P₂ + 5P₃.
#[must_use]
pub fn cmf(lambda_nm: f64) -> [f64; 3] {
    let Some((i, x)) = table_position(CMF_START_NM, CMF_1931_2DEG.len(), lambda_nm) else {
        return [0.0; 3];
    };
    if x == 0.0 {
        return CMF_1931_2DEG[i];
    }
    if x == 1.0 {
        return CMF_1931_2DEG[i + 1];
    }
    let i = i as isize;
    let p: [[f64; 3]; 6] = std::array::from_fn(|k| cmf_row_extended(i - 2 + k as isize));
    let mut out = [0.0; 3];
    for (ch, o) in out.iter_mut().enumerate() {
        let [m2, m1, p0, p1, p2, p3] = p.map(|r| r[ch]);
        let a1 = (2.0 * m2 - 16.0 * m1 + 16.0 * p1 - 2.0 * p2) / 24.0;
        let a2 = (-m2 + 16.0 * m1 - 30.0 * p0 + 16.0 * p1 - p2) / 24.0;
        let a3 = (-9.0 * m2 + 39.0 * m1 - 70.0 * p0 + 66.0 * p1 - 33.0 * p2 + 7.0 * p3) / 24.0;
        let a4 = (13.0 * m2 - 64.0 * m1 + 126.0 * p0 - 124.0 * p1 + 61.0 * p2 - 12.0 * p3) / 24.0;
        let a5 = (-5.0 * m2 + 25.0 * m1 - 50.0 * p0 + 50.0 * p1 - 25.0 * p2 + 5.0 * p3) / 24.0;
        let v = p0 + x * (a1 + x * (a2 + x * (a3 + x * (a4 + x * a5))));
        *o = v.max(0.0);
    }
    out
}

/// The wavelengths (nm) of the rows of [`CMF_1931_2DEG`]: 360, 365, …, 830.
#[must_use]
pub fn cmf_wavelengths() -> Vec<f64> {
    (0..CMF_1931_2DEG.len())
        .map(|i| CMF_START_NM + TABLE_STEP_NM * i as f64)
        .collect()
}

/// D65 relative spectral power at λ (nm): linear between the 5 nm samples of
/// [`D65_SPD`], the end values beyond 300–830 nm.
#[must_use]
pub fn d65(lambda_nm: f64) -> f64 {
    match table_position(D65_START_NM, D65_SPD.len(), lambda_nm) {
        Some((i, f)) => D65_SPD[i] + f * (D65_SPD[i + 1] - D65_SPD[i]),
        None if lambda_nm > D65_END_NM => D65_SPD[D65_SPD.len() - 1],
        None => D65_SPD[0],
    }
}

/// c₂ of CIE illuminant A's definition, in nm·K (1.435 × 10⁻² m·K).
pub const ILLUMINANT_A_C2_NM_K: f64 = 1.435e7;
/// The temperature (K) in CIE illuminant A's definition, with
/// [`ILLUMINANT_A_C2_NM_K`]: 2848 K (nominally 2856 K with c₂ = 1.4388 × 10⁻² m·K).
pub const ILLUMINANT_A_T_K: f64 = 2848.0;

/// CIE standard illuminant A at λ (nm), relative to 100 at 560 nm:
///
/// S_A(λ) = 100 · (560/λ)⁵ · (exp(c₂/(560 T)) − 1) / (exp(c₂/(λ T)) − 1),
/// c₂ = 1.435 × 10⁷ nm·K, T = 2848 K (ISO/CIE 11664-2, CIE 015:2018).
///
/// Returns 0 for λ ≤ 0 or NaN.
#[must_use]
pub fn illuminant_a(lambda_nm: f64) -> f64 {
    if lambda_nm.is_nan() || lambda_nm <= 0.0 {
        return 0.0;
    }
    let k = ILLUMINANT_A_C2_NM_K / ILLUMINANT_A_T_K;
    100.0 * (560.0 / lambda_nm).powi(5) * (k / 560.0).exp_m1() / (k / lambda_nm).exp_m1()
}

/// A CIE illuminant: the light a reflectance is seen under.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
pub enum Illuminant {
    /// CIE standard illuminant D65 (average daylight, the sRGB white).
    #[default]
    D65,
    /// CIE standard illuminant A (incandescent tungsten, ≈ 2856 K).
    A,
    /// The equal-energy illuminant E.
    E,
}

impl Illuminant {
    /// Every illuminant, in the order D65, A, E.
    pub const ALL: [Illuminant; 3] = [Illuminant::D65, Illuminant::A, Illuminant::E];

    /// Relative spectral power at λ (nm): [`d65`], [`illuminant_a`] or 1.
    #[must_use]
    pub fn spd(self, lambda_nm: f64) -> f64 {
        match self {
            Illuminant::D65 => d65(lambda_nm),
            Illuminant::A => illuminant_a(lambda_nm),
            Illuminant::E => 1.0,
        }
    }

    /// The name: `D65`, `A` or `E`.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Illuminant::D65 => "D65",
            Illuminant::A => "A",
            Illuminant::E => "E",
        }
    }
}

impl std::fmt::Display for Illuminant {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Illuminant {
    type Err = crate::Error;

    /// Parses `D65`, `A` or `E` (any case).
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_uppercase().as_str() {
            "D65" => Ok(Illuminant::D65),
            "A" => Ok(Illuminant::A),
            "E" => Ok(Illuminant::E),
            _ => Err(crate::Error::param(
                "illuminant",
                format!("unknown illuminant `{s}` (expected one of: D65, A, E)"),
            )),
        }
    }
}

/// The spectral locus: (λ, x, y) of monochromatic light at every row of
/// [`CMF_1931_2DEG`], 360–830 nm in 5 nm steps, with
/// x = x̄/(x̄ + ȳ + z̄), y = ȳ/(x̄ + ȳ + z̄).
///
/// The straight "line of purples" closes the horseshoe from the last point
/// back to the first. Beyond about 700 nm the points all lie near
/// (0.7347, 0.2653).
#[must_use]
pub fn spectral_locus() -> Vec<(f64, f64, f64)> {
    CMF_1931_2DEG
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let s = c[0] + c[1] + c[2];
            // Every row of the table has x̄ + ȳ + z̄ > 0 (x̄ > 0 throughout).
            (CMF_START_NM + TABLE_STEP_NM * i as f64, c[0] / s, c[1] / s)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_lookup() {
        assert_eq!(cmf(550.0), [0.4334499, 0.9949501, 0.008749999]);
        assert_eq!(cmf(830.0), CMF_1931_2DEG[94]);
        assert_eq!(cmf(359.9), [0.0; 3]);
        assert_eq!(cmf(830.1), [0.0; 3]);
        assert_eq!(cmf(f64::NAN), [0.0; 3]);
        // Sprague interpolation against the CIE's 1 nm table (CIE 015:2018).
        for (l, ch, cie) in [
            (551.0, 0, 0.4487953),
            (551.0, 1, 0.9967108),
            (551.0, 2, 0.0080352),
            (361.0, 0, 0.000145847),
            (446.0, 2, 1.7829682),
            (472.0, 2, 1.1878243),
            (501.0, 1, 0.3384021),
            (603.0, 0, 1.0552244),
            (702.0, 0, 0.009938846),
        ] {
            let v = cmf(l)[ch];
            assert!(
                (v - cie).abs() < 2e-4 * cie.max(0.05),
                "{l} nm, {ch}: {v} vs {cie}"
            );
        }
        assert!((0..=4700).all(|k| cmf(360.0 + 0.1 * f64::from(k)).iter().all(|v| *v >= 0.0)));
        assert_eq!(cmf(829.0)[2], 0.0);
        assert_eq!(d65(560.0), 100.0);
        assert_eq!(d65(300.0), 0.0341);
        assert_eq!(d65(830.0), 60.3125);
        assert_eq!(d65(900.0), 60.3125);
        assert!((illuminant_a(560.0) - 100.0).abs() < 1e-12);
        assert!((illuminant_a(300.0) - 0.930483).abs() < 1e-6);
        assert!((illuminant_a(780.0) - 241.675).abs() < 1e-3);
        assert_eq!(cmf_wavelengths().len(), 95);
    }

    #[test]
    fn parse_illuminant() {
        assert_eq!("d65".parse::<Illuminant>().unwrap(), Illuminant::D65);
        assert_eq!(" A ".parse::<Illuminant>().unwrap(), Illuminant::A);
        assert_eq!("e".parse::<Illuminant>().unwrap(), Illuminant::E);
        assert!("F2".parse::<Illuminant>().is_err());
        for i in Illuminant::ALL {
            assert_eq!(i.to_string().parse::<Illuminant>().unwrap(), i);
        }
    }
}
