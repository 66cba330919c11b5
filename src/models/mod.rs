//! Reflection models, one per file, and [`Material`]: any model by name.
//!
//! Each model file holds the model's formula and reference, its parameter
//! table ([`crate::bases::ParamSpec`]), `eval` and its bases for the fitter
//! ([`crate::bases::FitModel`]); nothing else restates them.

pub mod ashikhmin_shirley;
pub mod blinn_phong;
pub mod cook_torrance;
pub mod gltf;
pub mod lafortune;
pub mod lambert;
pub mod low_abc;
pub mod oren_nayar;
pub mod params;
pub mod phong;
pub mod sum;
pub mod ward;

pub use ashikhmin_shirley::AshikhminShirley;
pub use blinn_phong::BlinnPhong;
pub use cook_torrance::{CookTorrance, Fresnel};
pub use gltf::Gltf;
pub use lafortune::Lafortune;
pub use lambert::Lambert;
pub use low_abc::LowAbc;
pub use oren_nayar::OrenNayar;
pub use params::{Params, Value};
pub use phong::{Lobe, Norm, Phong};
pub use sum::Sum;
pub use ward::{Ward, WardDuer};

pub use crate::fresnel::FresnelKind;
pub use crate::microfacet::{Distribution, Masking};

use crate::bases::{FitModel, Fixed, ModelValue, ParamSpec, Role};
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
    /// [`BlinnPhong`].
    BlinnPhong,
    /// [`Ward`].
    Ward,
    /// [`WardDuer`].
    WardDuer,
    /// [`AshikhminShirley`].
    AshikhminShirley,
    /// [`Lafortune`].
    Lafortune,
    /// [`LowAbc`].
    LowAbc,
    /// [`Gltf`]: the glTF 2.0 metallic-roughness BRDF.
    Gltf,
    /// [`OrenNayar`]: the qualitative Oren–Nayar rough diffuse BRDF.
    OrenNayar,
}

/// Something done with a model type: the one place that maps a
/// [`ModelKind`] to its type, so generic code (the fitter) names no model.
pub trait ModelVisitor {
    /// The result.
    type Output;
    /// Runs with the model type `M`.
    fn visit<M: FitModel + Into<Material>>(self) -> Self::Output;
}

impl ModelKind {
    /// Every family, in the order reports list them.
    pub const ALL: [ModelKind; 11] = [
        ModelKind::Lambert,
        ModelKind::Phong,
        ModelKind::CookTorrance,
        ModelKind::BlinnPhong,
        ModelKind::Ward,
        ModelKind::WardDuer,
        ModelKind::AshikhminShirley,
        ModelKind::Lafortune,
        ModelKind::LowAbc,
        ModelKind::Gltf,
        ModelKind::OrenNayar,
    ];

    /// Runs `v` with this family's model type.
    pub fn visit<V: ModelVisitor>(self, v: V) -> V::Output {
        match self {
            ModelKind::Lambert => v.visit::<Lambert>(),
            ModelKind::Phong => v.visit::<Phong>(),
            ModelKind::CookTorrance => v.visit::<CookTorrance>(),
            ModelKind::BlinnPhong => v.visit::<BlinnPhong>(),
            ModelKind::Ward => v.visit::<Ward>(),
            ModelKind::WardDuer => v.visit::<WardDuer>(),
            ModelKind::AshikhminShirley => v.visit::<AshikhminShirley>(),
            ModelKind::Lafortune => v.visit::<Lafortune>(),
            ModelKind::LowAbc => v.visit::<LowAbc>(),
            ModelKind::Gltf => v.visit::<Gltf>(),
            ModelKind::OrenNayar => v.visit::<OrenNayar>(),
        }
    }

    /// The command-line name: `lambert`, `phong`, `cook-torrance`,
    /// `blinn-phong`, `ward`, `ward-duer`, `ashikhmin-shirley`, `lafortune`,
    /// `low-abc`, `gltf`, `oren-nayar`.
    #[must_use]
    pub fn name(self) -> &'static str {
        self.params_and_name().1
    }

    /// The family's parameter table.
    #[must_use]
    pub fn params(self) -> &'static [ParamSpec] {
        self.params_and_name().0
    }

    fn params_and_name(self) -> (&'static [ParamSpec], &'static str) {
        struct Table;
        impl ModelVisitor for Table {
            type Output = (&'static [ParamSpec], &'static str);
            fn visit<M: FitModel>(self) -> Self::Output {
                (M::PARAMS, M::NAME)
            }
        }
        self.visit(Table)
    }

    /// The family named `s` (also accepts `cook_torrance`, `ct`, `lambertian`).
    pub fn parse(s: &str) -> Result<Self> {
        let t = s.trim().to_ascii_lowercase();
        let alias = match t.as_str() {
            "lambertian" => "lambert",
            "cook_torrance" | "cooktorrance" | "ct" => "cook-torrance",
            other => other,
        };
        ModelKind::ALL
            .into_iter()
            .find(|k| k.name() == alias)
            .ok_or_else(|| Error::UnknownModel(s.to_string()))
    }

    /// Parameter names this family accepts (coefficients, shapes and options).
    pub fn parameter_names(self) -> impl Iterator<Item = &'static str> {
        self.params().iter().map(|p| p.name)
    }

    /// Every family's parameter table.
    #[must_use]
    pub fn all_params() -> Vec<&'static [ParamSpec]> {
        ModelKind::ALL.iter().map(|k| k.params()).collect()
    }

    /// Every family's command-line name, comma-separated, in
    /// [`ModelKind::ALL`] order: the list the help texts print.
    ///
    /// ```
    /// # use brdfkit::models::ModelKind;
    /// assert!(ModelKind::names_text().starts_with("lambert, phong, cook-torrance"));
    /// ```
    #[must_use]
    pub fn names_text() -> String {
        ModelKind::ALL.map(ModelKind::name).join(", ")
    }

    /// One line per family, `  name: p [range], …, option=a|b`, read from
    /// the parameter tables: the parameter list the help texts print.
    #[must_use]
    pub fn parameters_text() -> String {
        ModelKind::ALL
            .iter()
            .map(|k| {
                let ps: Vec<String> = k
                    .params()
                    .iter()
                    .map(|p| match p.role {
                        Role::Choice(c) => format!("{}={}", p.name, c.join("|")),
                        _ => format!("{} {}", p.name, p.range_text()),
                    })
                    .collect();
                format!("  {}: {}", k.name(), ps.join(", "))
            })
            .collect::<Vec<_>>()
            .join("\n")
    }
}

impl std::fmt::Display for ModelKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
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
    /// A Blinn–Phong BRDF (Ngan's normalisation).
    BlinnPhong(BlinnPhong),
    /// A Ward BRDF.
    Ward(Ward),
    /// A Ward BRDF with Dür's normalisation.
    WardDuer(WardDuer),
    /// An Ashikhmin–Shirley BRDF.
    AshikhminShirley(AshikhminShirley),
    /// A Lafortune lobe.
    Lafortune(Lafortune),
    /// Löw et al.'s smooth-surface ABC model.
    LowAbc(LowAbc),
    /// A sum of materials (a model with several specular lobes).
    Sum(Sum),
    /// A glTF 2.0 metallic-roughness BRDF.
    Gltf(Gltf),
    /// An Oren–Nayar (qualitative) rough diffuse BRDF.
    OrenNayar(OrenNayar),
}

impl From<Lambert> for Material {
    fn from(m: Lambert) -> Self {
        Material::Lambert(m)
    }
}
impl From<Phong> for Material {
    fn from(m: Phong) -> Self {
        Material::Phong(m)
    }
}
impl From<CookTorrance> for Material {
    fn from(m: CookTorrance) -> Self {
        Material::CookTorrance(m)
    }
}
impl From<BlinnPhong> for Material {
    fn from(m: BlinnPhong) -> Self {
        Material::BlinnPhong(m)
    }
}
impl From<Ward> for Material {
    fn from(m: Ward) -> Self {
        Material::Ward(m)
    }
}
impl From<WardDuer> for Material {
    fn from(m: WardDuer) -> Self {
        Material::WardDuer(m)
    }
}
impl From<AshikhminShirley> for Material {
    fn from(m: AshikhminShirley) -> Self {
        Material::AshikhminShirley(m)
    }
}
impl From<Lafortune> for Material {
    fn from(m: Lafortune) -> Self {
        Material::Lafortune(m)
    }
}
impl From<LowAbc> for Material {
    fn from(m: LowAbc) -> Self {
        Material::LowAbc(m)
    }
}
impl From<Gltf> for Material {
    fn from(m: Gltf) -> Self {
        Material::Gltf(m)
    }
}
impl From<OrenNayar> for Material {
    fn from(m: OrenNayar) -> Self {
        Material::OrenNayar(m)
    }
}

impl Material {
    /// The family (of the first part, for a sum).
    #[must_use]
    pub fn kind(&self) -> ModelKind {
        match self {
            Material::Lambert(_) => ModelKind::Lambert,
            Material::Phong(_) => ModelKind::Phong,
            Material::CookTorrance(_) => ModelKind::CookTorrance,
            Material::BlinnPhong(_) => ModelKind::BlinnPhong,
            Material::Ward(_) => ModelKind::Ward,
            Material::WardDuer(_) => ModelKind::WardDuer,
            Material::AshikhminShirley(_) => ModelKind::AshikhminShirley,
            Material::Lafortune(_) => ModelKind::Lafortune,
            Material::LowAbc(_) => ModelKind::LowAbc,
            Material::Gltf(_) => ModelKind::Gltf,
            Material::OrenNayar(_) => ModelKind::OrenNayar,
            Material::Sum(s) => s.parts().first().map_or(ModelKind::Lambert, Material::kind),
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

    /// A model of family `kind` from parsed parameters; every name, value
    /// and range is checked against the family's parameter table.
    pub fn from_params(kind: ModelKind, p: &Params) -> Result<Self> {
        struct Build<'a>(&'a Params);
        impl ModelVisitor for Build<'_> {
            type Output = Result<Material>;
            fn visit<M: FitModel + Into<Material>>(self) -> Result<Material> {
                let fixed = Fixed::from_params(self.0, &[M::PARAMS]).map_err(|e| match e {
                    Error::Param { name, reason } if reason.starts_with("unknown parameter") => {
                        Error::param(
                            name,
                            reason.replacen(
                                "unknown parameter",
                                &format!("unknown parameter for {}", M::NAME),
                                1,
                            ),
                        )
                    }
                    e => e,
                })?;
                M::from_fixed(&fixed).map(Into::into)
            }
        }
        kind.visit(Build(p))
    }

    /// The model as a trait object.
    #[must_use]
    pub fn as_brdf(&self) -> &dyn Brdf {
        match self {
            Material::Lambert(m) => m,
            Material::Phong(m) => m,
            Material::CookTorrance(m) => m,
            Material::BlinnPhong(m) => m,
            Material::Ward(m) => m,
            Material::WardDuer(m) => m,
            Material::AshikhminShirley(m) => m,
            Material::Lafortune(m) => m,
            Material::LowAbc(m) => m,
            Material::Gltf(m) => m,
            Material::OrenNayar(m) => m,
            Material::Sum(m) => m,
        }
    }

    /// Every parameter and option, in table order (a sum: the first part's
    /// names, then each further part's with a suffix `_2`, `_3`, … on the
    /// names it adds or changes).
    #[must_use]
    pub fn param_values(&self) -> Vec<(String, ModelValue)> {
        match self {
            Material::Lambert(m) => named(m.param_values()),
            Material::Phong(m) => named(m.param_values()),
            Material::CookTorrance(m) => named(m.param_values()),
            Material::BlinnPhong(m) => named(m.param_values()),
            Material::Ward(m) => named(m.param_values()),
            Material::WardDuer(m) => named(m.param_values()),
            Material::AshikhminShirley(m) => named(m.param_values()),
            Material::Lafortune(m) => named(m.param_values()),
            Material::LowAbc(m) => named(m.param_values()),
            Material::Gltf(m) => named(m.param_values()),
            Material::OrenNayar(m) => named(m.param_values()),
            Material::Sum(s) => s.param_values(),
        }
    }

    /// True when any coefficient is RGB.
    #[must_use]
    pub fn is_rgb(&self) -> bool {
        self.param_values()
            .iter()
            .any(|(_, v)| matches!(v, ModelValue::Spectrum(crate::Spectrum::Rgb(_))))
    }
}

fn named(v: Vec<(&'static str, ModelValue)>) -> Vec<(String, ModelValue)> {
    v.into_iter().map(|(k, v)| (k.to_string(), v)).collect()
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
