//! The lecture's shading equation (DESIGN §5) as its own renderer, and the
//! lecture's rows of spheres.
//!
//! Per channel c ∈ {r, g, b}, at a surface point with normal n seen from v:
//!
//! I_c = I_a,c ρ_a,c + Σ_j ( I_d,j,c ρ_d,c lambert_j + I_sp,j,c ρ_s,c phong_j^f )
//!
//! - lambert_j = max(0, s_j·n / (|s_j||n|)), s_j the direction towards light j;
//! - phong_j = max(0, r·v / (|r||v|)) with the mirror direction
//!   r = −s + 2 (s·n)/|n|² n ([`Lobe::Mirror`], [`crate::geometry::mirror`]),
//!   or max(0, h·n / (|h||n|)) with the halfway vector h = (ŝ + v̂)/|ŝ + v̂|
//!   ([`Lobe::Halfway`], [`crate::geometry::halfway`]);
//! - one exponent f shared by all channels ("curiously, f is a constant
//!   (not in (r, g, b))");
//! - I_c clamped to [0, 1], as `glColor3f` clamps.
//!
//! This is a shading equation, not a BRDF: the specular term is not
//! multiplied by lambert, so it is not reciprocal (see [`crate::models::Phong`]
//! for the BRDF). One convention the lecture leaves open follows OpenGL's
//! fixed-function lighting: a light behind the surface (s·n ≤ 0) contributes
//! no specular term either, so no highlight appears on the unlit side.
//!
//! The camera, sphere and pixel grid are those of [`crate::render::sphere`]
//! (orthographic, v = +z). I is treated as linear intensity: the PNG figures
//! sRGB-encode it, the EXR figures keep it.

use crate::geometry::{cos_between, halfway, mirror};
use crate::models::Lobe;
use crate::render::image::{grid, GridOptions, Image};
use crate::render::sphere::{render_sphere, SphereOptions};
use crate::{Error, Result};
use glam::DVec3;
use std::path::{Path, PathBuf};

/// A material of the lecture's shading equation; every coefficient in [0, 1]
/// per channel, f > 0 ("big highlight 1 ≤ f ≤ 200 small highlight").
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SeedMaterial {
    /// Ambient reflection coefficient ρa (r, g, b).
    pub rho_a: [f64; 3],
    /// Diffuse reflection coefficient ρd (r, g, b).
    pub rho_d: [f64; 3],
    /// Specular reflection coefficient ρs (r, g, b).
    pub rho_s: [f64; 3],
    /// Specular reflection exponent f, shared by all channels.
    pub f: f64,
    /// Which cosine `phong` is.
    pub lobe: Lobe,
}

impl SeedMaterial {
    /// A grey material (the same coefficient in r, g, b) with a mirror lobe.
    #[must_use]
    pub fn grey(rho_a: f64, rho_d: f64, rho_s: f64, f: f64) -> Self {
        SeedMaterial {
            rho_a: [rho_a; 3],
            rho_d: [rho_d; 3],
            rho_s: [rho_s; 3],
            f,
            lobe: Lobe::Mirror,
        }
    }

    /// Checks the lecture's ranges: 0 ≤ ρ ≤ 1, f finite and > 0.
    ///
    /// # Errors
    /// [`Error::Param`] naming the first offending parameter.
    pub fn validate(&self) -> Result<()> {
        for (name, v) in [
            ("rho_a", self.rho_a),
            ("rho_d", self.rho_d),
            ("rho_s", self.rho_s),
        ] {
            if let Some(x) = v.iter().find(|x| !(0.0..=1.0).contains(*x)) {
                return Err(Error::param(name, format!("value {x} is outside [0, 1]")));
            }
        }
        if !(self.f.is_finite() && self.f > 0.0) {
            return Err(Error::param(
                "f",
                format!("exponent {} must be finite and > 0", self.f),
            ));
        }
        Ok(())
    }
}

/// A light of the lecture's shading equation: a direction towards it (world
/// space, need not be unit length) and its diffuse and specular intensities.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SeedLight {
    /// Direction towards the light, s.
    pub dir: DVec3,
    /// Diffuse intensity I_d (r, g, b).
    pub diffuse: [f64; 3],
    /// Specular intensity I_sp (r, g, b).
    pub specular: [f64; 3],
}

impl SeedLight {
    /// A white light with the same diffuse and specular intensity.
    #[must_use]
    pub fn white(dir: DVec3, intensity: f64) -> Self {
        SeedLight {
            dir,
            diffuse: [intensity; 3],
            specular: [intensity; 3],
        }
    }
}

/// The ambient intensity and the lights of a seed rendering.
#[derive(Debug, Clone, PartialEq)]
pub struct SeedScene {
    /// Ambient intensity I_a (r, g, b).
    pub ambient: [f64; 3],
    /// The lights; their terms add up.
    pub lights: Vec<SeedLight>,
}

impl SeedScene {
    /// Checks intensities are finite and ≥ 0 and directions finite and non-zero.
    ///
    /// # Errors
    /// [`Error::Param`] naming the offending light.
    pub fn validate(&self) -> Result<()> {
        let ok = |v: &[f64; 3]| v.iter().all(|x| x.is_finite() && *x >= 0.0);
        if !ok(&self.ambient) {
            return Err(Error::param(
                "ambient",
                "intensities must be finite and ≥ 0",
            ));
        }
        for (j, l) in self.lights.iter().enumerate() {
            if !ok(&l.diffuse) || !ok(&l.specular) {
                return Err(Error::param(
                    format!("light {j}"),
                    "intensities must be finite and ≥ 0",
                ));
            }
            if !l.dir.is_finite() || l.dir.length_squared() == 0.0 {
                return Err(Error::param(
                    format!("light {j}"),
                    "direction must be finite and non-zero",
                ));
            }
        }
        Ok(())
    }
}

/// The unclamped I (r, g, b) of the shading equation at normal `n`, viewer
/// direction `v` (neither need be unit length).
#[must_use]
pub fn seed_intensity(m: &SeedMaterial, scene: &SeedScene, n: DVec3, v: DVec3) -> [f64; 3] {
    let mut out: [f64; 3] = std::array::from_fn(|c| scene.ambient[c] * m.rho_a[c]);
    for l in &scene.lights {
        let s = l.dir;
        let lambert = cos_between(s, n).max(0.0);
        let phong = if s.dot(n) > 0.0 {
            match m.lobe {
                Lobe::Mirror => cos_between(mirror(s, n), v).max(0.0),
                Lobe::Halfway => {
                    let h = halfway(s.normalize_or_zero(), v.normalize_or_zero());
                    h.map_or(0.0, |h| cos_between(h, n).max(0.0))
                }
            }
        } else {
            0.0
        };
        let spec = if phong > 0.0 { phong.powf(m.f) } else { 0.0 };
        for (c, o) in out.iter_mut().enumerate() {
            *o += l.diffuse[c] * m.rho_d[c] * lambert + l.specular[c] * m.rho_s[c] * spec;
        }
    }
    out
}

/// I of [`seed_intensity`] clamped to [0, 1] per channel, as `glColor3f` does.
#[must_use]
pub fn seed_shade(m: &SeedMaterial, scene: &SeedScene, n: DVec3, v: DVec3) -> [f64; 3] {
    seed_intensity(m, scene, n, v).map(|x| if x.is_nan() { 0.0 } else { x.clamp(0.0, 1.0) })
}

/// A `size` × `size` sphere shaded by the lecture's equation (clamped),
/// viewer v = +z, on black.
///
/// # Errors
/// [`Error::Param`] when the material or scene is out of range.
pub fn render_seed_sphere(m: &SeedMaterial, scene: &SeedScene, size: usize) -> Result<Image> {
    m.validate()?;
    scene.validate()?;
    let opts = SphereOptions {
        size,
        lights: Vec::new(),
        background: [0.0; 3],
        supersample: 1,
    };
    Ok(render_sphere(&opts, |n| seed_shade(m, scene, n, DVec3::Z)))
}

/// One row of the lecture's spheres.
#[derive(Debug, Clone, PartialEq)]
pub struct SeedFigure {
    /// File stem, e.g. `seed_1_ambient`.
    pub name: &'static str,
    /// What the row shows.
    pub title: &'static str,
    /// Lighting shared by the row.
    pub scene: SeedScene,
    /// The spheres, left to right, with their labels.
    pub spheres: Vec<(SeedMaterial, String)>,
}

/// The key light of the figures: from the upper left front.
fn key_dir() -> DVec3 {
    DVec3::new(-1.0, 1.0, 1.2)
}

/// The lecture's rows: ambient coefficient rising (ambient light only: flat
/// discs), diffuse coefficient rising (diffuse only), specular coefficient
/// rising, specular exponent falling, the full Phong model in colour under
/// two lights, and (an addition) mirror against halfway lobes.
///
/// The specular rows keep a dim ambient and diffuse base (ρa = 0.2,
/// ρd = 0.35 under I_a = 0.5) so the sphere's outline stays visible.
#[must_use]
pub fn seed_figure_set() -> Vec<SeedFigure> {
    let base = specular_scene();
    vec![
        ambient_row(),
        diffuse_row(),
        specular_coefficient_row(&base),
        specular_exponent_row(&base),
        phong_row(),
        lobe_row(base),
    ]
}

/// The coefficients of the rising rows, left to right.
const STEPS: [f64; 5] = [0.1, 0.3, 0.5, 0.7, 0.9];

/// The lighting of the specular rows: a dim ambient and the white key light.
fn specular_scene() -> SeedScene {
    let key = SeedLight::white(key_dir(), 1.0);
    SeedScene {
        ambient: [0.5; 3],
        lights: vec![key],
    }
}

/// Row 1: ambient light only, ρa rising.
fn ambient_row() -> SeedFigure {
    SeedFigure {
        name: "seed_1_ambient",
        title: "Ambient light only: ambient coefficient ρa rising left to right",
        scene: SeedScene {
            ambient: [1.0; 3],
            lights: Vec::new(),
        },
        spheres: STEPS
            .iter()
            .map(|&a| (SeedMaterial::grey(a, 0.0, 0.0, 1.0), format!("ρa = {a}")))
            .collect(),
    }
}

/// Row 2: diffuse light only, ρd rising.
fn diffuse_row() -> SeedFigure {
    SeedFigure {
        name: "seed_2_diffuse",
        title: "Diffuse light only: diffuse coefficient ρd rising left to right",
        scene: SeedScene {
            ambient: [0.0; 3],
            lights: vec![SeedLight {
                dir: key_dir(),
                diffuse: [1.0; 3],
                specular: [0.0; 3],
            }],
        },
        spheres: STEPS
            .iter()
            .map(|&d| (SeedMaterial::grey(0.0, d, 0.0, 1.0), format!("ρd = {d}")))
            .collect(),
    }
}

/// Row 3: ρs rising under `base`.
fn specular_coefficient_row(base: &SeedScene) -> SeedFigure {
    SeedFigure {
        name: "seed_3_specular_coefficient",
        title: "Specular coefficient ρs rising left to right (f = 20)",
        scene: base.clone(),
        spheres: STEPS
            .iter()
            .map(|&s| (SeedMaterial::grey(0.2, 0.35, s, 20.0), format!("ρs = {s}")))
            .collect(),
    }
}

/// Row 4: the exponent f falling under `base`.
fn specular_exponent_row(base: &SeedScene) -> SeedFigure {
    SeedFigure {
        name: "seed_4_specular_exponent",
        title: "Specular exponent f falling left to right (ρs = 0.7)",
        scene: base.clone(),
        spheres: [200.0, 80.0, 30.0, 10.0, 3.0]
            .iter()
            .map(|&f| (SeedMaterial::grey(0.2, 0.35, 0.7, f), format!("f = {f}")))
            .collect(),
    }
}

/// A coloured mirror-lobe material named `name`: diffuse `d` (ambient half
/// of it), specular `s`, exponent `f`.
fn coloured(name: &str, d: [f64; 3], s: [f64; 3], f: f64) -> (SeedMaterial, String) {
    (
        SeedMaterial {
            rho_a: d.map(|x| 0.5 * x),
            rho_d: d,
            rho_s: s,
            f,
            lobe: Lobe::Mirror,
        },
        name.to_string(),
    )
}

/// Row 5: the full Phong model in colour under two lights.
fn phong_row() -> SeedFigure {
    SeedFigure {
        name: "seed_5_phong",
        title: "The full Phong model in colour: ambient + diffuse + specular, two lights",
        scene: SeedScene {
            ambient: [0.25; 3],
            lights: vec![
                SeedLight::white(key_dir(), 0.9),
                SeedLight {
                    dir: DVec3::new(1.2, -0.2, 0.6),
                    diffuse: [0.15, 0.2, 0.35],
                    specular: [0.15, 0.2, 0.35],
                },
            ],
        },
        spheres: vec![
            coloured("red plastic", [0.8, 0.1, 0.1], [0.7; 3], 40.0),
            coloured("green plastic", [0.1, 0.6, 0.15], [0.7; 3], 40.0),
            coloured("blue plastic", [0.1, 0.2, 0.8], [0.7; 3], 40.0),
            coloured("gold", [0.6, 0.45, 0.1], [0.9, 0.75, 0.3], 25.0),
            coloured("chalk", [0.85, 0.85, 0.8], [0.05; 3], 5.0),
        ],
    }
}

/// The grey specular material of row 6 with `lobe` and exponent `f`,
/// labelled.
fn lobe_sphere(lobe: Lobe, f: f64) -> (SeedMaterial, String) {
    (
        SeedMaterial {
            lobe,
            ..SeedMaterial::grey(0.2, 0.35, 0.7, f)
        },
        format!("{} f = {f}", lobe.name()),
    )
}

/// Row 6: mirror against halfway lobes under `base`.
fn lobe_row(base: SeedScene) -> SeedFigure {
    SeedFigure {
        name: "seed_6_mirror_vs_halfway",
        title: "Mirror against halfway lobe: halfway with 4f is close to mirror with f",
        scene: base,
        spheres: vec![
            lobe_sphere(Lobe::Mirror, 10.0),
            lobe_sphere(Lobe::Halfway, 10.0),
            lobe_sphere(Lobe::Halfway, 40.0),
            lobe_sphere(Lobe::Mirror, 50.0),
            lobe_sphere(Lobe::Halfway, 200.0),
        ],
    }
}

/// One row of spheres (`sphere_size` pixels each) with their labels.
///
/// # Errors
/// [`Error::Param`] for an out-of-range material or scene.
pub fn render_seed_figure(fig: &SeedFigure, sphere_size: usize) -> Result<Image> {
    let imgs = fig
        .spheres
        .iter()
        .map(|(m, _)| render_seed_sphere(m, &fig.scene, sphere_size))
        .collect::<Result<Vec<_>>>()?;
    let labels: Vec<String> = fig.spheres.iter().map(|(_, l)| l.clone()).collect();
    let refs: Vec<&Image> = imgs.iter().collect();
    grid(
        &refs,
        Some(&labels),
        &GridOptions {
            gap: (sphere_size / 16).max(2),
            label_height: (sphere_size / 6).clamp(12, 32),
            ..GridOptions::default()
        },
    )
}

/// The files [`seed_figures`] writes into `dir`: PNG (and EXR with feature
/// `exr`) of every row of [`seed_figure_set`].
#[must_use]
pub fn seed_figure_paths(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for f in seed_figure_set() {
        out.push(dir.join(format!("{}.png", f.name)));
        #[cfg(feature = "exr")]
        out.push(dir.join(format!("{}.exr", f.name)));
    }
    out
}

/// Draws the lecture's rows of spheres into `dir` (created if missing), one
/// PNG and one EXR per row, 128-pixel spheres; see [`seed_figures_sized`].
///
/// # Errors
/// As [`seed_figures_sized`].
pub fn seed_figures(dir: &Path, force: bool) -> Result<Vec<PathBuf>> {
    seed_figures_sized(dir, 128, force)
}

/// Draws the rows of [`seed_figure_set`] into `dir` with `sphere_size`-pixel
/// spheres and returns the files written. Without `force`, nothing is written
/// when any of the files exists.
///
/// # Errors
/// [`Error::Exists`] (checked for every file before writing any),
/// [`Error::Io`], [`Error::Data`] for a zero size.
pub fn seed_figures_sized(dir: &Path, sphere_size: usize, force: bool) -> Result<Vec<PathBuf>> {
    if sphere_size == 0 {
        return Err(Error::Data("sphere size must be at least 1 pixel".into()));
    }
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    if !force {
        if let Some(p) = seed_figure_paths(dir).into_iter().find(|p| p.exists()) {
            return Err(Error::Exists(p));
        }
    }
    let mut written = Vec::new();
    for fig in seed_figure_set() {
        let img = render_seed_figure(&fig, sphere_size)?;
        let png = dir.join(format!("{}.png", fig.name));
        img.write_png(&png, force)?;
        written.push(png);
        #[cfg(feature = "exr")]
        {
            let exr = dir.join(format!("{}.exr", fig.name));
            img.write_exr(&exr, force)?;
            written.push(exr);
        }
    }
    Ok(written)
}
