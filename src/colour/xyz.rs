//! Spectra to CIE XYZ tristimulus values, and XYZ to xy chromaticity.
//!
//! # Integration
//! A spectrum is given as samples (λ nm, value) at any increasing
//! wavelengths, and is read piecewise linearly between them and as its end
//! values beyond them (the usual practice, e.g. ASTM E308, of extending a
//! measurement by its end values). The colour-matching functions ([`cmf`])
//! are Sprague-interpolated between their 5 nm samples (piecewise quintic,
//! CIE 167:2005), D65 is linear between its 5 nm samples, and A is its
//! formula. The integrals
//!
//! X = ∫ S(λ) x̄(λ) dλ,  Y = ∫ S(λ) ȳ(λ) dλ,  Z = ∫ S(λ) z̄(λ) dλ  (360–830 nm)
//!
//! are taken over the intervals between *all* the knots (the 5 nm grid and the
//! spectrum's own wavelengths) with 4-point Gauss–Legendre quadrature. On each
//! interval the integrand (spectrum × illuminant × x̄) is a polynomial of
//! degree ≤ 7, for which that rule is exact, so the result is the exact
//! integral of the interpolated data: a narrow line sampled at 1 nm is not
//! lost between 5 nm samples, and a 31-band (10 nm) measurement needs no
//! resampling. This is the CIE's recommended 1 nm summation (CIE 015:2018)
//! with the 1 nm observer approximated by Sprague interpolation. (For
//! illuminant A the integrand is smooth rather than polynomial; the error is
//! far below 10⁻⁸.)
//!
//! # Normalisation
//! - Emitted light ([`emission_to_xyz`]): relative colorimetry, scaled so
//!   that Y = 1. (Absolute luminance, if S is a spectral radiance in
//!   W·sr⁻¹·m⁻²·nm⁻¹, is 683 lm/W × the unnormalised Y of
//!   [`spectrum_tristimulus`].)
//! - A reflectance R under an illuminant S ([`reflectance_to_xyz`]):
//!   X = ∫ R S x̄ dλ / ∫ S ȳ dλ, etc., so the perfect white reflector (R = 1)
//!   has Y = 1 (CIE 015 with k = 1/∫ S ȳ dλ, on a 0–1 rather than 0–100 scale).

use super::cie::D65_WHITE_XY;
use super::cie::{cmf, Illuminant, CMF_1931_2DEG, CMF_END_NM, CMF_START_NM, TABLE_STEP_NM};
use crate::spectrum::Spectrum;
use crate::{Error, Result};

/// Checks a sample table: non-empty, every λ and value finite, λ strictly
/// increasing. The error names the offending sample (0-based index).
pub fn check_samples(samples: &[(f64, f64)]) -> Result<()> {
    if samples.is_empty() {
        return Err(Error::Data("a spectrum needs at least one sample".into()));
    }
    for (i, &(l, v)) in samples.iter().enumerate() {
        if !l.is_finite() {
            return Err(Error::Data(format!(
                "spectrum sample {i}: wavelength {l} is not a finite number"
            )));
        }
        if !v.is_finite() {
            return Err(Error::Data(format!(
                "spectrum sample {i} (λ = {l} nm): value {v} is not a finite number"
            )));
        }
        if i > 0 && l <= samples[i - 1].0 {
            return Err(Error::Data(format!(
                "spectrum sample {i}: wavelength {l} nm is not greater than the previous {} nm",
                samples[i - 1].0
            )));
        }
    }
    Ok(())
}

/// The value of a sample table at λ: piecewise linear, the end values beyond
/// the ends. `samples` must be non-empty with increasing λ
/// (see [`check_samples`]); an empty table gives 0.
#[must_use]
pub fn interpolate_samples(samples: &[(f64, f64)], lambda_nm: f64) -> f64 {
    let (Some(first), Some(last)) = (samples.first(), samples.last()) else {
        return 0.0;
    };
    if lambda_nm.is_nan() || lambda_nm <= first.0 {
        return first.1;
    }
    if lambda_nm >= last.0 {
        return last.1;
    }
    // first.0 < λ < last.0, so 1 ≤ i ≤ len − 1.
    let i = samples.partition_point(|s| s.0 <= lambda_nm);
    let ((l0, v0), (l1, v1)) = (samples[i - 1], samples[i]);
    v0 + (lambda_nm - l0) / (l1 - l0) * (v1 - v0)
}

/// Knots of the integration: the 5 nm grid of the observer (which is also
/// D65's grid) plus the given extra break points inside 360–830 nm, sorted,
/// without duplicates.
fn knots(extra: impl Iterator<Item = f64>) -> Vec<f64> {
    let mut k: Vec<f64> = (0..CMF_1931_2DEG.len())
        .map(|i| CMF_START_NM + TABLE_STEP_NM * i as f64)
        .chain(extra.filter(|l| *l > CMF_START_NM && *l < CMF_END_NM))
        .collect();
    k.sort_by(f64::total_cmp);
    k.dedup();
    k
}

/// ∫ f(λ) · (x̄, ȳ, z̄)(λ) dλ over 360–830 nm, exact for an `f` that is a
/// polynomial of degree ≤ 2 between consecutive knots (see the module docs).
fn integrate_cmf(f: impl Fn(f64) -> f64, knots: &[f64]) -> [f64; 3] {
    // 4-point Gauss–Legendre on [−1, 1] (exact to degree 7).
    const NODES: [f64; 4] = [
        -0.861_136_311_594_052_6,
        -0.339_981_043_584_856_3,
        0.339_981_043_584_856_3,
        0.861_136_311_594_052_6,
    ];
    const WEIGHTS: [f64; 4] = [
        0.347_854_845_137_453_9,
        0.652_145_154_862_546_1,
        0.652_145_154_862_546_1,
        0.347_854_845_137_453_9,
    ];
    let mut acc = [0.0; 3];
    for w in knots.windows(2) {
        let (m, h) = (0.5 * (w[0] + w[1]), 0.5 * (w[1] - w[0]));
        for (t, wt) in NODES.iter().zip(WEIGHTS) {
            let l = m + h * t;
            let s = f(l) * h * wt;
            let c = cmf(l);
            acc[0] += s * c[0];
            acc[1] += s * c[1];
            acc[2] += s * c[2];
        }
    }
    acc
}

/// Unnormalised tristimulus values ∫ S(λ) (x̄, ȳ, z̄)(λ) dλ (λ in nm, so in
/// units of S × nm) of a spectrum given as samples (λ nm, value).
///
/// Errors when the samples are empty, not finite, or λ is not strictly
/// increasing.
pub fn spectrum_tristimulus(samples: &[(f64, f64)]) -> Result<[f64; 3]> {
    check_samples(samples)?;
    Ok(integrate_cmf(
        |l| interpolate_samples(samples, l),
        &knots(samples.iter().map(|s| s.0)),
    ))
}

/// XYZ of emitted light with spectral power S given as samples (λ nm, value),
/// normalised so that **Y = 1** (relative colorimetry: only the colour, not
/// the brightness, is kept):
///
/// (X, Y, Z) = ∫ S [x̄, ȳ, z̄] dλ / ∫ S ȳ dλ  (CIE 015:2018).
///
/// Errors on bad samples (see [`check_samples`]) and when ∫ S ȳ dλ ≤ 0 (no
/// visible light).
pub fn emission_to_xyz(samples: &[(f64, f64)]) -> Result<[f64; 3]> {
    let t = spectrum_tristimulus(samples)?;
    if t[1].is_nan() || t[1] <= 0.0 || !t[1].is_finite() {
        return Err(Error::Data(format!(
            "the light has no luminance (∫ S ȳ dλ = {}), so its colour is undefined",
            t[1]
        )));
    }
    Ok([t[0] / t[1], 1.0, t[2] / t[1]])
}

/// ∫ S ȳ dλ for the illuminant: the normaliser that gives the perfect white
/// reflector Y = 1.
fn white_y(illuminant: Illuminant) -> f64 {
    integrate_cmf(|l| illuminant.spd(l), &knots(std::iter::empty()))[1]
}

/// XYZ of a reflectance R(λ) (given through `r` and its break points) under an
/// illuminant, white at Y = 1.
fn reflectance_xyz_with(
    r: impl Fn(f64) -> f64,
    breaks: impl Iterator<Item = f64>,
    illuminant: Illuminant,
) -> [f64; 3] {
    let t = integrate_cmf(|l| r(l) * illuminant.spd(l), &knots(breaks));
    // The built-in illuminants are positive over 360–830 nm, so the
    // normaliser is > 0. (Dividing, not multiplying by 1/w, keeps white at
    // exactly Y = 1.)
    let w = white_y(illuminant);
    [t[0] / w, t[1] / w, t[2] / w]
}

/// XYZ of a surface with reflectance R given as samples (λ nm, value) under
/// `illuminant`, normalised so that the perfect white reflector has Y = 1:
///
/// X = ∫ R S x̄ dλ / ∫ S ȳ dλ, Y = ∫ R S ȳ dλ / ∫ S ȳ dλ,
/// Z = ∫ R S z̄ dλ / ∫ S ȳ dλ  (CIE 015:2018, k = 1/∫ S ȳ dλ).
///
/// No chromatic adaptation is applied: under A a white surface has A's
/// chromaticity. Errors on bad samples (see [`check_samples`]).
pub fn reflectance_to_xyz(samples: &[(f64, f64)], illuminant: Illuminant) -> Result<[f64; 3]> {
    check_samples(samples)?;
    Ok(reflectance_xyz_with(
        |l| interpolate_samples(samples, l),
        samples.iter().map(|s| s.0),
        illuminant,
    ))
}

/// XYZ of a surface whose reflectance is a [`Spectrum`] (as the models'
/// coefficients ρd, ρs are) under `illuminant`, white at Y = 1, as
/// [`reflectance_to_xyz`]. The spectrum is read through
/// [`Spectrum::at`]: a `Constant` is flat, an `Rgb` is the crate's band step
/// function (blue below 490 nm, green to 580 nm, red above), and a `Sampled`
/// one is piecewise linear and constant beyond its ends.
#[must_use]
pub fn spectrum_reflectance_to_xyz(spectrum: &Spectrum, illuminant: Illuminant) -> [f64; 3] {
    let breaks: Vec<f64> = match spectrum {
        Spectrum::Constant(_) => Vec::new(),
        // The band edges of `crate::spectrum::rgb_band`.
        Spectrum::Rgb(_) => vec![490.0, 580.0],
        Spectrum::Sampled { lambda_nm, .. } => lambda_nm
            .iter()
            .copied()
            .filter(|l| l.is_finite())
            .collect(),
    };
    reflectance_xyz_with(|l| spectrum.at(l), breaks.into_iter(), illuminant)
}

/// XYZ of the illuminant's own light (its white point), Y = 1.
#[must_use]
pub fn illuminant_xyz(illuminant: Illuminant) -> [f64; 3] {
    reflectance_xyz_with(|_| 1.0, std::iter::empty(), illuminant)
}

/// XYZ of monochromatic light of wavelength λ (nm), normalised so that
/// Y = 1. `None` where ȳ(λ) = 0 (outside 360–830 nm), where no normalisation
/// is possible.
#[must_use]
pub fn monochromatic_xyz(lambda_nm: f64) -> Option<[f64; 3]> {
    let c = cmf(lambda_nm);
    (c[1] > 0.0).then(|| [c[0] / c[1], 1.0, c[2] / c[1]])
}

/// Chromaticity coordinates (x, y) of XYZ:
///
/// x = X / (X + Y + Z),  y = Y / (X + Y + Z)  (CIE 015:2018).
///
/// Black (X + Y + Z = 0) has no chromaticity; it is given the D65 white point
/// [`D65_WHITE_XY`] (the chromaticity of the achromatic axis of sRGB), as is
/// any XYZ whose sum is not a finite non-zero number.
#[must_use]
pub fn xyz_to_xy(xyz: [f64; 3]) -> [f64; 2] {
    let s = xyz[0] + xyz[1] + xyz[2];
    if s == 0.0 || !s.is_finite() {
        return D65_WHITE_XY;
    }
    [xyz[0] / s, xyz[1] / s]
}

/// XYZ from chromaticity (x, y) and luminance Y:
///
/// X = x Y / y,  Z = (1 − x − y) Y / y.
///
/// For y = 0 (no luminance possible) it returns [0, 0, 0].
#[must_use]
pub fn xy_to_xyz(xy: [f64; 2], luminance_y: f64) -> [f64; 3] {
    if xy[1] == 0.0 {
        return [0.0; 3];
    }
    let k = luminance_y / xy[1];
    [xy[0] * k, luminance_y, (1.0 - xy[0] - xy[1]) * k]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolation() {
        let s = [(400.0, 0.0), (500.0, 1.0), (600.0, 0.5)];
        assert_eq!(interpolate_samples(&s, 300.0), 0.0);
        assert_eq!(interpolate_samples(&s, 450.0), 0.5);
        assert_eq!(interpolate_samples(&s, 500.0), 1.0);
        assert_eq!(interpolate_samples(&s, 550.0), 0.75);
        assert_eq!(interpolate_samples(&s, 700.0), 0.5);
        assert_eq!(interpolate_samples(&[], 700.0), 0.0);
    }

    #[test]
    fn bad_samples() {
        assert!(check_samples(&[]).is_err());
        assert!(check_samples(&[(400.0, f64::NAN)]).is_err());
        assert!(check_samples(&[(f64::INFINITY, 1.0)]).is_err());
        assert!(check_samples(&[(400.0, 1.0), (400.0, 1.0)]).is_err());
        assert!(check_samples(&[(400.0, 1.0), (500.0, 1.0)]).is_ok());
        assert!(emission_to_xyz(&[(900.0, 0.0), (1000.0, 0.0)]).is_err());
    }

    #[test]
    fn quadrature_is_exact_per_interval() {
        // Splitting the grid further must not change the integral (the rule is
        // exact on each interval), and a linear ramp integrates the same
        // whether given by 2 samples or by 95.
        let ramp = |l: f64| 0.2 + 0.001 * (l - 360.0);
        let coarse = spectrum_tristimulus(&[(360.0, ramp(360.0)), (830.0, ramp(830.0))]).unwrap();
        let fine: Vec<(f64, f64)> = (0..=470)
            .map(|k| {
                let l = 360.0 + f64::from(k);
                (l, ramp(l))
            })
            .collect();
        let fine = spectrum_tristimulus(&fine).unwrap();
        for c in 0..3 {
            assert!((coarse[c] - fine[c]).abs() < 1e-12 * coarse[c], "{c}");
        }
        // ∫ ȳ dλ is close to the 5 nm sum × 5 nm.
        let t = spectrum_tristimulus(&[(360.0, 1.0), (830.0, 1.0)]).unwrap();
        let sum: f64 = CMF_1931_2DEG.iter().map(|r| r[1]).sum();
        assert!(
            (t[1] - 5.0 * sum).abs() < 1e-3 * t[1],
            "{} vs {}",
            t[1],
            5.0 * sum
        );
    }

    #[test]
    fn narrow_line_between_grid_points() {
        // A triangle 1 nm wide at 522 nm: its chromaticity is the locus near 522.
        let xyz = emission_to_xyz(&[(521.0, 0.0), (522.0, 1.0), (523.0, 0.0)]).unwrap();
        let xy = xyz_to_xy(xyz);
        let m = monochromatic_xyz(522.0).unwrap();
        let xy0 = xyz_to_xy(m);
        assert!((xy[0] - xy0[0]).abs() < 1e-3 && (xy[1] - xy0[1]).abs() < 1e-3);
    }

    #[test]
    fn xy_round_trip() {
        let xyz = [0.3, 0.4, 0.5];
        let xy = xyz_to_xy(xyz);
        let back = xy_to_xyz(xy, 0.4);
        for c in 0..3 {
            assert!((back[c] - xyz[c]).abs() < 1e-15);
        }
        assert_eq!(xyz_to_xy([0.0; 3]), D65_WHITE_XY);
        assert_eq!(xy_to_xyz([0.3, 0.0], 1.0), [0.0; 3]);
    }
}
