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
///
/// A `Sampled` spectrum is validated when it is built with
/// [`Spectrum::sampled`] and when it is deserialised (equally many
/// wavelengths and values, at least one, strictly increasing positive finite
/// wavelengths, finite values); the models check it again with the
/// parameter's name ([`Spectrum::check_range`]).
///
/// ```
/// let e = serde_json::from_str::<brdfkit::Spectrum>(
///     r#"{"lambda_nm": [400, 500], "values": [0.5]}"#,
/// )
/// .unwrap_err();
/// assert!(e.to_string().contains("2 wavelengths and 1 value"));
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged, try_from = "SpectrumRepr")]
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

/// The serialised forms of [`Spectrum`], before validation.
#[derive(Deserialize)]
#[serde(untagged)]
enum SpectrumRepr {
    Constant(f64),
    Rgb([f64; 3]),
    Sampled {
        lambda_nm: Vec<f64>,
        values: Vec<f64>,
    },
}

impl TryFrom<SpectrumRepr> for Spectrum {
    type Error = String;
    fn try_from(r: SpectrumRepr) -> std::result::Result<Self, String> {
        Ok(match r {
            SpectrumRepr::Constant(v) => Spectrum::Constant(v),
            SpectrumRepr::Rgb(v) => Spectrum::Rgb(v),
            SpectrumRepr::Sampled { lambda_nm, values } => {
                sampled_problem(&lambda_nm, &values).map_or(Ok(()), Err)?;
                Spectrum::Sampled { lambda_nm, values }
            }
        })
    }
}

/// What is wrong with a sampled spectrum, if anything.
fn sampled_problem(lambda_nm: &[f64], values: &[f64]) -> Option<String> {
    if lambda_nm.is_empty() || lambda_nm.len() != values.len() {
        return Some(format!(
            "a sampled spectrum needs equally many wavelengths and values, at least one \
             (got {} wavelength{} and {} value{})",
            lambda_nm.len(),
            if lambda_nm.len() == 1 { "" } else { "s" },
            values.len(),
            if values.len() == 1 { "" } else { "s" },
        ));
    }
    if let Some(l) = lambda_nm.iter().find(|l| !(l.is_finite() && **l > 0.0)) {
        return Some(format!(
            "wavelength {} nm of a sampled spectrum is not a positive finite number",
            crate::measured::format_number(*l)
        ));
    }
    if let Some(w) = lambda_nm.windows(2).find(|w| w[1] <= w[0]) {
        return Some(format!(
            "the wavelengths of a sampled spectrum must increase strictly ({} nm follows {} nm)",
            crate::measured::format_number(w[1]),
            crate::measured::format_number(w[0])
        ));
    }
    if let Some(v) = values.iter().find(|v| !v.is_finite()) {
        return Some(format!("a sampled spectrum has the non-finite value {v}"));
    }
    None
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
    /// A sampled spectrum.
    ///
    /// # Errors
    /// [`crate::Error::Data`] when the lengths differ, there are no samples,
    /// a wavelength is not positive and finite, the wavelengths do not
    /// increase strictly, or a value is not finite.
    pub fn sampled(lambda_nm: Vec<f64>, values: Vec<f64>) -> crate::Result<Self> {
        if let Some(p) = sampled_problem(&lambda_nm, &values) {
            return Err(crate::Error::Data(p));
        }
        Ok(Spectrum::Sampled { lambda_nm, values })
    }

    /// Checks the structure of a sampled spectrum (as [`Spectrum::sampled`]
    /// does); `name` is the parameter's name for the error. Constant and RGB
    /// coefficients always pass.
    ///
    /// # Errors
    /// [`crate::Error::Param`] naming `name`.
    pub fn validate(&self, name: &str) -> crate::Result<()> {
        match self {
            Spectrum::Sampled { lambda_nm, values } => match sampled_problem(lambda_nm, values) {
                Some(p) => Err(crate::Error::param(name, p)),
                None => Ok(()),
            },
            _ => Ok(()),
        }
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
    ///
    /// # Errors
    /// [`crate::Error::Param`] naming `name` for a value out of range or a
    /// malformed sampled spectrum ([`Spectrum::validate`]).
    pub fn check_range(&self, name: &str, lo: f64, hi: f64) -> crate::Result<()> {
        self.validate(name)?;
        for v in self.values() {
            if !v.is_finite() || v < lo || v > hi {
                return Err(crate::Error::param(
                    name,
                    format!(
                        "value {} is outside [{}, {}]",
                        crate::measured::format_number(v),
                        crate::measured::format_number(lo),
                        crate::measured::format_number(hi)
                    ),
                ));
            }
        }
        Ok(())
    }
}

/// Piecewise-linear interpolation, constant beyond the ends. `l` is strictly
/// increasing and non-empty (checked by [`Spectrum::sampled`] and on
/// deserialisation); a spectrum built by hand with unequal lengths is read
/// over the shorter of the two, never out of bounds.
fn interpolate(l: &[f64], v: &[f64], x: f64) -> f64 {
    let n = l.len().min(v.len());
    let (l, v) = (&l[..n], &v[..n]);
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
    fn malformed_sampled_spectra_are_errors() {
        let bad = [
            (
                r#"{"lambda_nm": [400, 500, 600], "values": [0.1, 0.2]}"#,
                "3 wavelengths and 2 values",
            ),
            (r#"{"lambda_nm": [], "values": []}"#, "at least one"),
            (
                r#"{"lambda_nm": [500, 400], "values": [0.1, 0.2]}"#,
                "increase strictly",
            ),
            (
                r#"{"lambda_nm": [-1, 400], "values": [0.1, 0.2]}"#,
                "positive",
            ),
            (
                r#"{"lambda_nm": [0, 400], "values": [0.1, 0.2]}"#,
                "positive",
            ),
        ];
        for (json, want) in bad {
            let e = serde_json::from_str::<Spectrum>(json)
                .unwrap_err()
                .to_string();
            assert!(e.contains(want), "{json}: {e}");
        }
        assert!(Spectrum::sampled(vec![400.0], vec![f64::NAN]).is_err());
        assert!(Spectrum::sampled(vec![f64::INFINITY], vec![0.0]).is_err());
        assert!(Spectrum::sampled(vec![400.0], vec![0.5]).is_ok());
        // Built by hand, it is caught with the parameter's name, and never panics.
        let s = Spectrum::Sampled {
            lambda_nm: vec![400.0, 500.0, 600.0],
            values: vec![0.1, 0.2],
        };
        let e = s.check_range("rho_d", 0.0, 1.0).unwrap_err().to_string();
        assert!(e.contains("rho_d") && e.contains("3 wavelengths"), "{e}");
        assert!(s.at(650.0).is_finite());
    }

    #[test]
    fn serde_forms() {
        let c: Spectrum = serde_json::from_str("0.5").unwrap();
        assert_eq!(c, Spectrum::Constant(0.5));
        let c: Spectrum = serde_json::from_str("[0.1,0.2,0.3]").unwrap();
        assert_eq!(c, Spectrum::Rgb([0.1, 0.2, 0.3]));
    }
}
