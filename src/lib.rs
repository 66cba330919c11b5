//! # brdfkit
//!
//! Fit, compare and evaluate reflection models on measured BRDF data.
//!
//! ## Conventions
//! - Local shading frame with the normal n = +z; θ from the normal, φ around it;
//!   angles in **radians**, wavelengths λ in **nanometres**.
//! - ωi (towards the light, the lecture's `s`) and ωv (towards the viewer) both
//!   point away from the surface.
//! - [`Brdf::eval`] is the lecture's R(λ, φi, θi, φv, θv), in that argument
//!   order, returning the pure BRDF in 1/sr (no cosine factor). A direction on
//!   or below the horizon (θ ≥ π/2) gives 0, never NaN.
//! - Reflection coefficients (ρd, ρs, F0, η, k) are [`Spectrum`]s (constant,
//!   RGB or sampled); shape parameters (Phong f, roughness m) are one number
//!   shared by all channels.
//!
//! ## Example
//! ```
//! use brdfkit::models::{Phong, Lobe, Norm};
//! use brdfkit::Brdf;
//!
//! // ρd = 0.3, ρs = 0.5, f = 50, energy-normalised mirror lobe.
//! let phong = Phong::new(0.3.into(), 0.5.into(), 50.0, Lobe::Mirror, Norm::Energy).unwrap();
//! // Light at 30°, viewer in the mirror direction: the lobe's peak.
//! let t = 30f64.to_radians();
//! let r = phong.eval(550.0, 0.0, t, std::f64::consts::PI, t);
//! let peak = 0.3 / std::f64::consts::PI + 0.5 * 52.0 / (2.0 * std::f64::consts::PI);
//! assert!((r - peak).abs() < 1e-12);
//! // Below the horizon: exactly zero.
//! assert_eq!(phong.eval(550.0, 0.0, 2.0, 0.0, t), 0.0);
//! ```
//!
//! ## Features
//! With `default-features = false` the crate is the core (geometry, spectra,
//! models, the trait, sample tables) on glam and serde alone. `fit` adds the
//! fitter (argmin, nalgebra, rand), `parallel` rayon, `json` serde_json, `exr`
//! OpenEXR, `render` PNG images and plots, and `cli` the `brdfkit` binary.

#![warn(missing_docs)]
// One `unsafe` block in the crate, in `simd` (calling an AVX2-compiled
// function after detecting AVX2), justified by the `models` bench.
#![deny(unsafe_code)]
// Numerical kernels index several parallel columns with one loop variable;
// iterator zips of five slices would read worse.
#![allow(clippy::needless_range_loop)]

pub mod albedo;
pub mod bases;
pub mod brdf;
pub mod colour;
pub mod error;
pub mod fastmath;
/// The tests that hold models and the generic fitter to one formula.
#[cfg(all(test, feature = "fit"))]
mod fit_consistency;
pub mod fresnel;
pub mod geometry;
pub mod io;
pub mod measured;
pub mod microfacet;
pub mod models;
#[doc(hidden)]
pub mod par;
pub mod simd;
pub mod spectrum;

#[cfg(feature = "batch")]
pub mod batch;
#[cfg(all(feature = "fit", feature = "json"))]
pub mod export;
#[cfg(feature = "fit")]
pub mod fit;
#[cfg(feature = "render")]
pub mod render;
#[cfg(feature = "view")]
pub mod view;

pub use brdf::{Brdf, DirectionPairs, DirectionPairsRef};
pub use error::{Error, Result};
pub use measured::samples::SampleSet;
pub use models::Material;
pub use spectrum::{Channels, Spectrum};

/// The README's examples, compiled and run as doctests.
#[cfg(all(doctest, feature = "fit"))]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
