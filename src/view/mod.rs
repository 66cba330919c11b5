//! `brdfkit view`: an interactive BRDF explorer served to a browser.
//!
//! Every picture the page shows is computed here, by the same code the rest
//! of brdfkit uses: spheres by [`crate::render::sphere`] through
//! [`crate::Brdf::eval_dir`] (so through each model's one formula), slices
//! and error-against-time plots by [`crate::render::plot`], errors by
//! [`crate::fit::errors`]. The page's script only builds requests and shows
//! answers; it holds no formula.
//!
//! - [`Session`]: the datasets (each read once, identified by a hash of its
//!   bytes, fitted by every model on start);
//! - [`api::handle`]: one request to one response, without sockets (the
//!   routes are listed there);
//! - [`server::start`]: the HTTP server (127.0.0.1 only), a thread per
//!   connection, a panic caught per request, bounded request heads and
//!   bodies.

pub mod api;
mod query;
pub mod server;

use crate::fit::{fit, FitConfig, FitReport, Metric};
use crate::measured::{
    display_path, format_of_bytes, load_brdf_from_bytes, load_samples_from_bytes, Format,
    LoadOptions,
};
use crate::models::{Material, ModelKind};
use crate::render::sphere::{render_brdf_sphere, Light, SphereOptions};
use crate::{Brdf, Result, SampleSet};
use glam::DVec3;
use std::path::Path;

/// One table given to `view`, with its fits.
pub struct Dataset {
    /// The first 16 hex digits of the FNV-1a 64 hash of the file's bytes:
    /// the dataset's id in the API.
    pub id: String,
    /// The file as given (for display).
    pub name: String,
    /// The file's format.
    pub format: Format,
    /// The samples (the fits' data, and the data points of the slices).
    pub samples: SampleSet,
    /// The table as a BRDF, for gridded formats (MERL, EXR, RGL, UTIA): the data
    /// sphere and the data curve of the slices. `None` for scattered
    /// samples (CSV, ASTM), which have no grid to interpolate.
    pub table: Option<Box<dyn Brdf>>,
    /// The metric of the fits and of [`api`]'s error.
    pub metric: Metric,
    /// One fit per model family that succeeded, in [`ModelKind::ALL`] order.
    pub fits: Vec<FitReport>,
    /// Why a family's fit failed, for the ones that did.
    pub failed: Vec<(ModelKind, String)>,
}

impl std::fmt::Debug for Dataset {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Dataset")
            .field("id", &self.id)
            .field("name", &self.name)
            .field("format", &self.format)
            .field("samples", &self.samples.len())
            .field("tabulated", &self.table.is_some())
            .field("fits", &self.fits.len())
            .finish_non_exhaustive()
    }
}

/// The datasets a `view` server shows.
#[derive(Debug, Default)]
pub struct Session {
    /// In the order given; a file given twice (same bytes) appears once.
    pub datasets: Vec<Dataset>,
}

/// The FNV-1a 64 hash of `bytes` as 16 hex digits.
///
/// ```
/// // The published FNV-1a 64 test vector for "a".
/// assert_eq!(brdfkit::view::file_hash(b"a"), "af63dc4c8601ec8c");
/// ```
#[must_use]
pub fn file_hash(bytes: &[u8]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}

impl Session {
    /// Adds the table `bytes` read from `path` (its id is the hash of the
    /// bytes; a table already added is not read or fitted again) and fits
    /// every model family to it with `metric`, reporting progress lines
    /// to `progress`. Returns the dataset's id.
    ///
    /// # Errors
    /// The readers' errors (they name the file) and [`crate::Error::Data`]
    /// for a table without samples. A fit that fails is not an error: it is
    /// listed in [`Dataset::failed`].
    pub fn add(
        &mut self,
        path: &Path,
        bytes: &[u8],
        metric: Metric,
        progress: &mut dyn FnMut(&str),
    ) -> Result<String> {
        let id = file_hash(bytes);
        let shown = display_path(path).display().to_string();
        if let Some(d) = self.datasets.iter().find(|d| d.id == id) {
            progress(&format!(
                "{shown}: same bytes as {} (dataset {id}): its fits are reused",
                d.name
            ));
            return Ok(id);
        }
        let opts = LoadOptions::default();
        let samples = load_samples_from_bytes(bytes, path, &opts)?;
        if samples.is_empty() {
            return Err(crate::Error::Data(format!("{shown}: no samples")));
        }
        let format = format_of_bytes(bytes, path)?;
        let table = match format {
            Format::Merl | Format::Exr | Format::Rgl | Format::Utia => {
                Some(load_brdf_from_bytes(bytes, path, &opts)?)
            }
            Format::Csv | Format::Astm => None,
        };
        let config = FitConfig {
            metric,
            ..FitConfig::default()
        };
        let mut fits = Vec::new();
        let mut failed = Vec::new();
        for (k, kind) in ModelKind::ALL.into_iter().enumerate() {
            progress(&format!(
                "{shown}: fitting {kind} ({}/{}, {} samples)",
                k + 1,
                ModelKind::ALL.len(),
                samples.len()
            ));
            match fit(&samples, kind, &config) {
                Ok(r) => {
                    progress(&format!(
                        "{shown}: {kind} done in {:.3} s, {} RMSE {:.4e}",
                        r.seconds, r.metric, r.error.metric_rmse
                    ));
                    fits.push(r);
                }
                Err(e) => {
                    progress(&format!("{shown}: {kind} failed: {e}"));
                    failed.push((kind, e.to_string()));
                }
            }
        }
        self.datasets.push(Dataset {
            id: id.clone(),
            name: shown,
            format,
            samples,
            table,
            metric,
            fits,
            failed,
        });
        Ok(id)
    }

    /// The dataset with `id`.
    #[must_use]
    pub fn get(&self, id: &str) -> Option<&Dataset> {
        self.datasets.iter().find(|d| d.id == id)
    }
}

/// How a sphere of the explorer is lit and exposed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SphereView {
    /// World-space direction towards the one directional light (the camera
    /// looks along −z; up in the picture is +y); need not be unit length.
    pub light: DVec3,
    /// Exposure in stops: linear radiance is multiplied by 2^exposure before
    /// the sRGB encoding.
    pub exposure: f64,
    /// Width and height in pixels.
    pub size: usize,
}

impl Default for SphereView {
    /// The light from the upper left front, exposure 0, 256².
    fn default() -> Self {
        SphereView {
            light: DEFAULT_LIGHT,
            exposure: 0.0,
            size: 256,
        }
    }
}

/// The explorer's default light direction (upper left, in front).
pub const DEFAULT_LIGHT: DVec3 = DVec3::new(-0.4, 0.4, 0.8246);

/// Renders `brdf` as the explorer shows it and encodes it as PNG: one
/// directional light of irradiance π (a white Lambertian sphere has radiance
/// 1 where the light falls head-on), black background, then exposure.
///
/// # Errors
/// [`crate::Error::Data`] for a zero size or a light of zero length.
pub fn sphere_png(brdf: &dyn Brdf, view: &SphereView) -> Result<Vec<u8>> {
    if view.size == 0 || !view.light.is_finite() || view.light.length_squared() == 0.0 {
        return Err(crate::Error::Data(
            "a sphere needs a size ≥ 1 and a non-zero light direction".into(),
        ));
    }
    let opts = SphereOptions {
        size: view.size,
        lights: vec![Light::directional(view.light, std::f64::consts::PI)],
        background: [0.0; 3],
        supersample: 1,
    };
    let img = render_brdf_sphere(brdf, &opts).scaled(view.exposure.exp2());
    let mut out = Vec::new();
    img.encode_png(&mut out, Path::new("<sphere.png>"))?;
    Ok(out)
}

/// Renders a material as [`sphere_png`] does (a convenience for benches).
///
/// # Errors
/// As [`sphere_png`].
pub fn material_sphere_png(m: &Material, view: &SphereView) -> Result<Vec<u8>> {
    sphere_png(m, view)
}
