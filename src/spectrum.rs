//! Spectral coefficients: constant, RGB, or sampled over wavelength.
//!
//! Reflection coefficients (ρd, ρs, F0, η, k) vary with wavelength λ; shape
//! parameters (Phong f, roughness m) do not (the seed: "curiously, f is a
//! constant (not in (r, g, b))").
//!
//! # The RGB band mapping
//! This is the one place where RGB meets wavelength. An RGB coefficient
//! evaluated at λ returns its
//! - red component for λ ≥ 580 nm,
//! - green component for 490 nm ≤ λ < 580 nm,
//! - blue component for λ < 490 nm (and for a NaN λ).
//!
//! The representative wavelengths used when an RGB channel must be named by a
//! wavelength (an RGB sample table evaluated by a spectral model) are
//! [`RGB_WAVELENGTHS_NM`] = (610, 550, 465) nm, one inside each band. So a fit
//! of RGB data with RGB coefficients returns RGB, and a spectral coefficient
//! evaluated on an RGB table is sampled at those three wavelengths.

use serde::{Deserialize, Serialize};

/// Representative wavelengths (nm) of the red, green and blue channels.
pub const RGB_WAVELENGTHS_NM: [f64; 3] = [610.0, 550.0, 465.0];

/// The wavelength (nm) used for a monochrome (single-channel) table.
pub const MONO_WAVELENGTH_NM: f64 = 550.0;

/// Index (0 = r, 1 = g, 2 = b) of the RGB band that contains λ.
#[inline]
#[must_use]
pub fn rgb_band(lambda_nm: f64) -> usize {
    if lambda_nm >= 580.0 {
        0
    } else if lambda_nm >= 490.0 {
        1
    } else {
        2
    }
}

/// A coefficient over wavelength.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Spectrum {
    /// The same value at every wavelength.
    Constant(f64),
    /// One value per RGB band (see the module docs for the band mapping).
    Rgb([f64; 3]),
    /// Samples at increasing wavelengths, piecewise linear between them and
    /// constant beyond the ends.
    Sampled {
        /// Strictly increasing wavelengths in nm.
        lambda_nm: Vec<f64>,
        /// Values at those wavelengths.
        values: Vec<f64>,
    },
}

impl Default for Spectrum {
    fn default() -> Self {
        Spectrum::Constant(0.0)
    }
}

impl From<f64> for Spectrum {
    fn from(v: f64) -> Self {
        Spectrum::Constant(v)
    }
}

impl From<[f64; 3]> for Spectrum {
    fn from(v: [f64; 3]) -> Self {
        Spectrum::Rgb(v)
    }
}

impl Spectrum {
    /// A sampled spectrum; errors when the lengths differ, there are no
    /// samples, or λ is not strictly increasing and finite.
    pub fn sampled(lambda_nm: Vec<f64>, values: Vec<f64>) -> crate::Result<Self> {
        if lambda_nm.is_empty() || lambda_nm.len() != values.len() {
            return Err(crate::Error::Data(format!(
                "sampled spectrum needs equally many wavelengths and values (got {} and {})",
                lambda_nm.len(),
                values.len()
            )));
        }
        if lambda_nm.iter().any(|l| !l.is_finite()) || lambda_nm.windows(2).any(|w| w[1] <= w[0]) {
            return Err(crate::Error::Data(
                "sampled spectrum wavelengths must be finite and strictly increasing".into(),
            ));
        }
        Ok(Spectrum::Sampled { lambda_nm, values })
    }

    /// The value at wavelength λ (nm).
    #[inline]
    #[must_use]
    pub fn at(&self, lambda_nm: f64) -> f64 {
        match self {
            Spectrum::Constant(v) => *v,
            Spectrum::Rgb(rgb) => rgb[rgb_band(lambda_nm)],
            Spectrum::Sampled {
                lambda_nm: l,
                values,
            } => interpolate(l, values, lambda_nm),
        }
    }

    /// Every value the coefficient holds (1, 3 or the sample count).
    #[must_use]
    pub fn values(&self) -> Vec<f64> {
        match self {
            Spectrum::Constant(v) => vec![*v],
            Spectrum::Rgb(rgb) => rgb.to_vec(),
            Spectrum::Sampled { values, .. } => values.clone(),
        }
    }

    /// True when the coefficient is zero at every wavelength (the lobe it scales
    /// can be skipped).
    #[must_use]
    pub fn is_zero(&self) -> bool {
        self.values().iter().all(|v| *v == 0.0)
    }

    /// Checks every value is finite and inside `[lo, hi]`; `name` is the
    /// parameter's name for the error.
    pub fn check_range(&self, name: &str, lo: f64, hi: f64) -> crate::Result<()> {
        for v in self.values() {
            if !v.is_finite() || v < lo || v > hi {
                return Err(crate::Error::param(
                    name,
                    format!("value {v} is outside [{lo}, {hi}]"),
                ));
            }
        }
        Ok(())
    }
}

/// Piecewise-linear interpolation, constant beyond the ends. `l` is strictly
/// increasing and non-empty (checked by [`Spectrum::sampled`]).
fn interpolate(l: &[f64], v: &[f64], x: f64) -> f64 {
    let n = l.len();
    if n == 0 {
        return 0.0;
    }
    if x.is_nan() || x <= l[0] {
        return v[0];
    }
    if x >= l[n - 1] {
        return v[n - 1];
    }
    // first index with l[i] > x; 1 ≤ i ≤ n-1 here
    let i = l.partition_point(|li| *li <= x);
    let (x0, x1) = (l[i - 1], l[i]);
    let t = (x - x0) / (x1 - x0);
    v[i - 1] + t * (v[i] - v[i - 1])
}

/// How the values of a sample table are split over wavelength.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Channels {
    /// One value per direction pair, wavelength-independent.
    Mono,
    /// Red, green and blue values per direction pair.
    Rgb,
    /// One value per listed wavelength (nm) per direction pair.
    Spectral(Vec<f64>),
}

impl Channels {
    /// Number of channels.
    #[must_use]
    pub fn len(&self) -> usize {
        match self {
            Channels::Mono => 1,
            Channels::Rgb => 3,
            Channels::Spectral(l) => l.len(),
        }
    }

    /// True when there are no channels (an empty spectral list).
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The wavelength (nm) at which channel `c` is evaluated.
    #[must_use]
    pub fn wavelength(&self, c: usize) -> f64 {
        match self {
            Channels::Mono => MONO_WAVELENGTH_NM,
            Channels::Rgb => RGB_WAVELENGTHS_NM[c],
            Channels::Spectral(l) => l[c],
        }
    }

    /// Builds a coefficient of this channel layout from one value per channel.
    #[must_use]
    pub fn coefficient(&self, values: &[f64]) -> Spectrum {
        match self {
            Channels::Mono => Spectrum::Constant(values.first().copied().unwrap_or(0.0)),
            Channels::Rgb => Spectrum::Rgb([
                values.first().copied().unwrap_or(0.0),
                values.get(1).copied().unwrap_or(0.0),
                values.get(2).copied().unwrap_or(0.0),
            ]),
            Channels::Spectral(l) => Spectrum::Sampled {
                lambda_nm: l.clone(),
                values: values.to_vec(),
            },
        }
    }

    /// Channel names: `["value"]`, `["r","g","b"]` or `["400nm", …]`.
    #[must_use]
    pub fn names(&self) -> Vec<String> {
        match self {
            Channels::Mono => vec!["value".into()],
            Channels::Rgb => vec!["r".into(), "g".into(), "b".into()],
            Channels::Spectral(l) => l.iter().map(|x| format!("{x}nm")).collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn band_mapping() {
        let s = Spectrum::Rgb([0.1, 0.2, 0.3]);
        assert_eq!(s.at(700.0), 0.1);
        assert_eq!(s.at(580.0), 0.1);
        assert_eq!(s.at(579.9), 0.2);
        assert_eq!(s.at(490.0), 0.2);
        assert_eq!(s.at(489.0), 0.3);
        for (c, l) in RGB_WAVELENGTHS_NM.iter().enumerate() {
            assert_eq!(rgb_band(*l), c);
        }
    }

    #[test]
    fn sampled_is_piecewise_linear() {
        let s = Spectrum::sampled(vec![400.0, 500.0, 700.0], vec![0.0, 1.0, 0.0]).unwrap();
        assert_eq!(s.at(300.0), 0.0);
        assert_eq!(s.at(450.0), 0.5);
        assert_eq!(s.at(500.0), 1.0);
        assert_eq!(s.at(600.0), 0.5);
        assert_eq!(s.at(800.0), 0.0);
        assert!(Spectrum::sampled(vec![500.0, 400.0], vec![0.0, 1.0]).is_err());
        assert!(Spectrum::sampled(vec![500.0], vec![]).is_err());
    }

    #[test]
    fn serde_forms() {
        let c: Spectrum = serde_json::from_str("0.5").unwrap();
        assert_eq!(c, Spectrum::Constant(0.5));
        let c: Spectrum = serde_json::from_str("[0.1,0.2,0.3]").unwrap();
        assert_eq!(c, Spectrum::Rgb([0.1, 0.2, 0.3]));
    }
}
