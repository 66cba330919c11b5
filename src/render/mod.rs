//! Rendering: images, spheres, the lecture's shading equation, plots and the
//! compare report (feature `render`; EXR output also needs feature `exr`).
//!
//! - [`image`]: [`Image`], linear RGB f32 pixels, written as sRGB PNG or
//!   linear EXR, and composed into labelled rows and grids.
//! - [`sphere`]: a unit sphere under point or directional lights, shaded by
//!   any [`Brdf`](crate::Brdf) — the physically based renderer of fits and data.
//! - [`seed`]: the lecture's shading equation (DESIGN §5) as its own
//!   renderer, and the lecture's rows of spheres.
//! - [`plot`]: error-against-run-time plots, polar incidence-plane slices and
//!   final error against time, as SVG and PNG (plotters).
//! - [`spectral`]: spectral materials on spheres, R(λ) integrated against the
//!   CIE 1931 matching functions under D65 instead of three wavelengths.
//! - [`chromaticity`]: the CIE 1931 chromaticity diagram with named points.
//! - `report`: the `compare` report (Markdown and HTML with pictures; needs
//!   feature `fit` as well).
//! - [`font`]: finding a font for plot text at run time.
//!
//! ```
//! use brdfkit::render::{render_brdf_sphere, SphereOptions};
//! use brdfkit::Material;
//!
//! let m = Material::from_args("phong", "rho_d=0.5,rho_s=0.3,f=40").unwrap();
//! let img = render_brdf_sphere(m.as_brdf(), &SphereOptions { size: 32, ..Default::default() });
//! assert_eq!((img.width(), img.height()), (32, 32));
//! assert!(img.pixels().iter().all(|p| p.iter().all(|c| c.is_finite())));
//! ```

pub mod chromaticity;
pub mod font;
pub mod image;
pub mod plot;
#[cfg(feature = "fit")]
pub mod report;
pub mod seed;
pub mod spectral;
pub mod sphere;

pub use chromaticity::{chromaticity_diagram, chromaticity_paths, CHROMATICITY_SIZE};
pub use image::{srgb_decode, srgb_encode, Image};
#[cfg(feature = "fit")]
pub use report::{write_compare_report, write_compare_report_with, ReportOptions};
pub use seed::{render_seed_sphere, seed_figures, SeedFigure, SeedLight, SeedMaterial, SeedScene};
pub use spectral::{
    material_is_spectral, material_wavelengths, render_material_sphere, render_spectral_sphere,
    spectral_rgb, SpectralRgb,
};
pub use sphere::{
    render_brdf_sphere, render_brdf_sphere_with, render_sphere, rgb_at_representative_wavelengths,
    sphere_normal, Light, SphereOptions,
};
