//! Reflection models, one per file, and [`Material`]: any model by name.

pub mod cook_torrance;
pub mod lambert;
pub mod params;
pub mod phong;

pub use cook_torrance::CookTorrance;
pub use lambert::Lambert;
pub use params::{Params, Value};
pub use phong::{Lobe, Norm, Phong};

pub use crate::fresnel::FresnelKind;
pub use crate::microfacet::{Distribution, Masking};

use crate::brdf::{Brdf, DirectionPairsRef};
use crate::{Error, Result};
use glam::DVec3;
use serde::{Deserialize, Serialize};

/// The model families brdfkit fits and compares.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ModelKind {
    /// [`Lambert`].
    Lambert,
    /// [`Phong`].
    Phong,
    /// [`CookTorrance`].
    CookTorrance,
}

impl ModelKind {
    /// Every family, in the order reports list them.
    pub const ALL: [ModelKind; 3] = [
        ModelKind::Lambert,
        ModelKind::Phong,
        ModelKind::CookTorrance,
    ];

    /// The command-line name: `lambert`, `phong`, `cook-torrance`.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            ModelKind::Lambert => "lambert",
            ModelKind::Phong => "phong",
            ModelKind::CookTorrance => "cook-torrance",
        }
    }

    /// The family named `s` (also accepts `cook_torrance`, `ct`).
    pub fn parse(s: &str) -> Result<Self> {
        match s.trim().to_ascii_lowercase().as_str() {
            "lambert" | "lambertian" => Ok(ModelKind::Lambert),
            "phong" => Ok(ModelKind::Phong),
            "cook-torrance" | "cook_torrance" | "cooktorrance" | "ct" => {
                Ok(ModelKind::CookTorrance)
            }
            _ => Err(Error::UnknownModel(s.to_string())),
        }
    }

    /// Parameter names this family accepts (coefficients, shapes and options).
    #[must_use]
    pub fn parameter_names(self) -> &'static [&'static str] {
        match self {
            ModelKind::Lambert => &["rho_d"],
            ModelKind::Phong => &["rho_d", "rho_s", "f", "lobe", "norm"],
            ModelKind::CookTorrance => {
                &["rho_d", "rho_s", "m", "d", "g", "fresnel", "f0", "eta", "k"]
            }
        }
    }
}

impl std::fmt::Display for ModelKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Parses a Phong lobe option word.
#[must_use]
pub fn parse_lobe(w: &str) -> Option<Lobe> {
    match w {
        "mirror" => Some(Lobe::Mirror),
        "halfway" => Some(Lobe::Halfway),
        _ => None,
    }
}

/// Parses a Phong normalisation option word.
#[must_use]
pub fn parse_norm(w: &str) -> Option<Norm> {
    match w {
        "energy" => Some(Norm::Energy),
        "none" => Some(Norm::None),
        _ => None,
    }
}

/// Parses a distribution option word.
#[must_use]
pub fn parse_distribution(w: &str) -> Option<Distribution> {
    match w {
        "beckmann" => Some(Distribution::Beckmann),
        "ggx" => Some(Distribution::Ggx),
        _ => None,
    }
}

/// Parses a masking option word.
#[must_use]
pub fn parse_masking(w: &str) -> Option<Masking> {
    match w {
        "vcavity" | "v-cavity" => Some(Masking::Vcavity),
        "smith" => Some(Masking::Smith),
        "smith-correlated" => Some(Masking::SmithCorrelated),
        _ => None,
    }
}

/// Parses a Fresnel option word.
#[must_use]
pub fn parse_fresnel(w: &str) -> Option<FresnelKind> {
    match w {
        "schlick" => Some(FresnelKind::Schlick),
        "dielectric" => Some(FresnelKind::Dielectric),
        "conductor" => Some(FresnelKind::Conductor),
        _ => None,
    }
}

/// The option words of each option parameter, for messages and help.
pub const OPTION_CHOICES: &[(&str, &[&str])] = &[
    ("lobe", &["mirror", "halfway"]),
    ("norm", &["energy", "none"]),
    ("d", &["beckmann", "ggx"]),
    ("g", &["vcavity", "smith", "smith-correlated"]),
    ("fresnel", &["schlick", "dielectric", "conductor"]),
];

fn choices(key: &str) -> &'static [&'static str] {
    OPTION_CHOICES
        .iter()
        .find(|(k, _)| *k == key)
        .map_or(&[], |(_, c)| c)
}

/// Any reflection model, by family. Its JSON form is
/// `{"model": "phong", "params": {"rho_d": 0.3, "rho_s": 0.5, "f": 50.0, "lobe": "mirror", "norm": "energy"}}`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "model", content = "params", rename_all = "kebab-case")]
pub enum Material {
    /// A Lambertian BRDF.
    Lambert(Lambert),
    /// A Phong BRDF.
    Phong(Phong),
    /// A Cook–Torrance BRDF.
    CookTorrance(CookTorrance),
}

impl Material {
    /// The family.
    #[must_use]
    pub fn kind(&self) -> ModelKind {
        match self {
            Material::Lambert(_) => ModelKind::Lambert,
            Material::Phong(_) => ModelKind::Phong,
            Material::CookTorrance(_) => ModelKind::CookTorrance,
        }
    }

    /// A model from its family name and a `k=v,…` parameter list, as
    /// `brdfkit eval --model M --params …` takes them.
    ///
    /// ```
    /// # use brdfkit::Material;
    /// let m = Material::from_args("phong", "rho_d=0.3,rho_s=0.5,f=50,lobe=halfway").unwrap();
    /// assert_eq!(m.kind().name(), "phong");
    /// assert!(Material::from_args("phong", "rho_d=0.3,rho_s=0.5").is_err()); // f missing
    /// ```
    pub fn from_args(model: &str, params: &str) -> Result<Self> {
        Self::from_params(ModelKind::parse(model)?, &Params::parse(params)?)
    }

    /// A model of family `kind` from parsed parameters.
    pub fn from_params(kind: ModelKind, p: &Params) -> Result<Self> {
        p.check_known(kind.name(), kind.parameter_names())?;
        Ok(match kind {
            ModelKind::Lambert => Material::Lambert(Lambert::new(p.spectrum("rho_d")?)?),
            ModelKind::Phong => Material::Phong(Phong::new(
                p.spectrum("rho_d")?,
                p.spectrum("rho_s")?,
                p.number("f")?,
                p.option("lobe", Lobe::Mirror, choices("lobe"), parse_lobe)?,
                p.option("norm", Norm::Energy, choices("norm"), parse_norm)?,
            )?),
            ModelKind::CookTorrance => {
                let fresnel = p.option(
                    "fresnel",
                    FresnelKind::Schlick,
                    choices("fresnel"),
                    parse_fresnel,
                )?;
                Material::CookTorrance(
                    CookTorrance::builder(
                        p.spectrum("rho_d")?,
                        p.spectrum("rho_s")?,
                        p.number("m")?,
                    )
                    .distribution(p.option(
                        "d",
                        Distribution::Beckmann,
                        choices("d"),
                        parse_distribution,
                    )?)
                    .masking(p.option("g", Masking::Vcavity, choices("g"), parse_masking)?)
                    .fresnel(
                        fresnel,
                        p.spectrum_opt("f0")?,
                        p.spectrum_opt("eta")?,
                        p.spectrum_opt("k")?,
                    )?,
                )
            }
        })
    }

    /// The model as a trait object.
    #[must_use]
    pub fn as_brdf(&self) -> &dyn Brdf {
        match self {
            Material::Lambert(m) => m,
            Material::Phong(m) => m,
            Material::CookTorrance(m) => m,
        }
    }

    /// True when any coefficient is RGB.
    #[must_use]
    pub fn is_rgb(&self) -> bool {
        use crate::Spectrum::Rgb;
        let rgb = |s: &crate::Spectrum| matches!(s, Rgb(_));
        match self {
            Material::Lambert(l) => rgb(l.rho_d()),
            Material::Phong(p) => rgb(p.rho_d()) || rgb(p.rho_s()),
            Material::CookTorrance(c) => {
                rgb(c.rho_d())
                    || rgb(c.rho_s())
                    || c.f0().is_some_and(rgb)
                    || c.eta().is_some_and(rgb)
                    || c.k().is_some_and(rgb)
            }
        }
    }
}

impl Brdf for Material {
    #[inline]
    fn eval(&self, lambda_nm: f64, phi_i: f64, theta_i: f64, phi_v: f64, theta_v: f64) -> f64 {
        self.as_brdf()
            .eval(lambda_nm, phi_i, theta_i, phi_v, theta_v)
    }
    #[inline]
    fn eval_dir(&self, lambda_nm: f64, wi: DVec3, wv: DVec3) -> f64 {
        self.as_brdf().eval_dir(lambda_nm, wi, wv)
    }
    fn eval_batch(&self, lambda_nm: f64, pairs: DirectionPairsRef<'_>, out: &mut [f64]) {
        self.as_brdf().eval_batch(lambda_nm, pairs, out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parameter_errors_name_the_parameter() {
        for (model, params, key) in [
            ("phong", "rho_d=0.3,rho_s=0.5", "f"),
            ("phong", "rho_d=0.3,rho_s=0.5,f=10,lobe=sideways", "lobe"),
            ("phong", "rho_d=0.3,rho_s=0.5,f=10,m=3", "m"),
            ("cook-torrance", "rho_d=0.3,rho_s=0.5,m=0.1", "f0"),
            (
                "cook-torrance",
                "rho_d=0.3,rho_s=0.5,m=0.1,fresnel=conductor,eta=0.2",
                "k",
            ),
            (
                "cook-torrance",
                "rho_d=0.3,rho_s=0.5,m=0.1:0.2:0.3,f0=0.1",
                "m",
            ),
            ("lambert", "rho_d=2", "rho_d"),
        ] {
            let e = Material::from_args(model, params).unwrap_err();
            assert!(
                e.to_string().contains(&format!("`{key}`")),
                "{model} {params}: {e}"
            );
        }
        assert!(matches!(
            Material::from_args("blinn", "").unwrap_err(),
            Error::UnknownModel(_)
        ));
    }

    #[test]
    fn json_round_trip() {
        for (model, params) in [
            ("lambert", "rho_d=0.1:0.2:0.3"),
            ("phong", "rho_d=0.3,rho_s=0.5,f=50,lobe=halfway,norm=none"),
            (
                "cook-torrance",
                "rho_d=0.1,rho_s=1,m=0.2,d=ggx,g=smith,fresnel=conductor,eta=0.2,k=3",
            ),
            ("cook-torrance", "rho_d=0.1,rho_s=0.5,m=0.2,f0=0.04"),
        ] {
            let m = Material::from_args(model, params).unwrap();
            let j = serde_json::to_string(&m).unwrap();
            let back: Material = serde_json::from_str(&j).unwrap();
            assert_eq!(m, back, "{j}");
        }
        let bad = r#"{"model":"phong","params":{"rho_d":0.3,"rho_s":0.5,"f":0.1}}"#;
        assert!(serde_json::from_str::<Material>(bad).is_err());
    }
}
