//! A unit sphere shaded by any [`Brdf`], seen by an orthographic camera.
//!
//! World space: the camera looks along −z, so the viewer direction is
//! v = +z at every point; image x runs along world +x and image y along
//! world −y (up in the picture is +y). The frame spans
//! [−[`FRAME_HALF_EXTENT`], +[`FRAME_HALF_EXTENT`]]² so the sphere's outline
//! keeps a small margin. At a sphere point p the normal is n = p; the local
//! shading frame has n = +z and an arbitrary tangent (isotropic models do not
//! depend on it), and ωi, ωv are the light and view directions expressed in
//! it. The pixel's linear radiance per channel c is
//!
//! L_c = Σ_lights E_c · R(λ_c, ωi, ωv) · max(0, cos θi),
//!
//! with E the light's irradiance at normal incidence (a point light's falls
//! off as 1/d²) and λ_c the representative wavelengths
//! [`RGB_WAVELENGTHS_NM`] = (610, 550, 465) nm. A light of irradiance π on a
//! white Lambertian sphere (R = 1/π) gives radiance 1 where it falls
//! head-on, which is why the default lights carry intensities near π.
//!
//! Spectral materials: [`render_brdf_sphere_with`] takes the mapping from a
//! BRDF and a direction pair to linear RGB as a closure, so a colour module
//! can integrate a spectrum against colour-matching functions instead of
//! sampling three wavelengths.

use crate::brdf::Brdf;
use crate::render::image::Image;
use crate::spectrum::RGB_WAVELENGTHS_NM;
use glam::DVec3;

/// Half the width of the square the image spans in world units (the sphere
/// has radius 1).
pub const FRAME_HALF_EXTENT: f64 = 1.04;

/// A light source in world space.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Light {
    /// A light at infinity: every point sees it in direction `dir` (towards
    /// the light; need not be unit length) with irradiance `intensity` at
    /// normal incidence.
    Directional {
        /// Direction towards the light.
        dir: DVec3,
        /// Linear RGB irradiance at normal incidence.
        intensity: [f64; 3],
    },
    /// A point light at `position`; its irradiance at normal incidence is
    /// `intensity / d²` at distance d.
    Point {
        /// Position in world space (outside the unit sphere).
        position: DVec3,
        /// Linear RGB intensity (irradiance at distance 1).
        intensity: [f64; 3],
    },
}

impl Light {
    /// A directional light towards `dir` with the same `intensity` in r, g, b.
    #[must_use]
    pub fn directional(dir: DVec3, intensity: f64) -> Self {
        Light::Directional {
            dir,
            intensity: [intensity; 3],
        }
    }

    /// The unit direction towards the light from surface point `p` and the
    /// irradiance at normal incidence there; `None` for a degenerate light
    /// (zero direction, or `p` at the light's position).
    #[must_use]
    pub fn at(&self, p: DVec3) -> Option<(DVec3, [f64; 3])> {
        match *self {
            Light::Directional { dir, intensity } => Some((dir.try_normalize()?, intensity)),
            Light::Point {
                position,
                intensity,
            } => {
                let d = position - p;
                let d2 = d.length_squared();
                let wi = d.try_normalize()?;
                Some((wi, intensity.map(|c| c / d2)))
            }
        }
    }
}

/// The default lighting of spheres: a key light from the upper left front
/// (irradiance 0.85π) and a dim fill light from the right (0.25π).
#[must_use]
pub fn default_lights() -> Vec<Light> {
    use std::f64::consts::PI;
    vec![
        Light::directional(DVec3::new(-1.0, 1.0, 1.4), 0.85 * PI),
        Light::directional(DVec3::new(1.2, -0.2, 0.6), 0.25 * PI),
    ]
}

/// How to render a sphere.
#[derive(Debug, Clone, PartialEq)]
pub struct SphereOptions {
    /// Width and height in pixels.
    pub size: usize,
    /// The lights (world space).
    pub lights: Vec<Light>,
    /// Linear RGB of pixels off the sphere.
    pub background: [f32; 3],
    /// Samples per pixel along each axis (1: one sample at the pixel centre;
    /// n: n² samples averaged, antialiasing the outline).
    pub supersample: usize,
}

impl Default for SphereOptions {
    /// 256², [`default_lights`], black background, one sample per pixel.
    fn default() -> Self {
        SphereOptions {
            size: 256,
            lights: default_lights(),
            background: [0.0; 3],
            supersample: 1,
        }
    }
}

/// The world-space point of the frame at image coordinates (u, v) measured in
/// pixels from the top-left corner.
#[inline]
fn frame_point(size: usize, px: f64, py: f64) -> (f64, f64) {
    let s = size as f64;
    (
        (2.0 * px / s - 1.0) * FRAME_HALF_EXTENT,
        (1.0 - 2.0 * py / s) * FRAME_HALF_EXTENT,
    )
}

/// The unit normal of the sphere at the centre of pixel (x, y) of a
/// `size` × `size` rendering, `None` when the centre is off the sphere.
#[must_use]
pub fn sphere_normal(size: usize, x: usize, y: usize) -> Option<DVec3> {
    let (a, b) = frame_point(size, x as f64 + 0.5, y as f64 + 0.5);
    normal_at(a, b)
}

#[inline]
fn normal_at(a: f64, b: f64) -> Option<DVec3> {
    let r2 = a * a + b * b;
    (r2 < 1.0).then(|| DVec3::new(a, b, (1.0 - r2).sqrt()))
}

/// Renders the sphere with `radiance(n)` giving the linear RGB radiance
/// towards the viewer (+z) at the sphere point with unit normal n (which is
/// also the point itself).
///
/// Rows are rendered in parallel with feature `parallel`.
pub fn render_sphere<F>(opts: &SphereOptions, radiance: F) -> Image
where
    F: Fn(DVec3) -> [f64; 3] + Sync,
{
    let size = opts.size;
    let ss = opts.supersample.max(1);
    let inv = 1.0 / (ss * ss) as f64;
    let bg = opts.background.map(f64::from);
    let mut img = Image::new(size, size, opts.background);
    let row = |y: usize, out: &mut [[f32; 3]]| {
        for (x, px) in out.iter_mut().enumerate() {
            let mut acc = [0.0f64; 3];
            for j in 0..ss {
                for i in 0..ss {
                    let (a, b) = frame_point(
                        size,
                        x as f64 + (i as f64 + 0.5) / ss as f64,
                        y as f64 + (j as f64 + 0.5) / ss as f64,
                    );
                    let l = normal_at(a, b).map_or(bg, &radiance);
                    for c in 0..3 {
                        acc[c] += l[c];
                    }
                }
            }
            *px = acc.map(|v| (v * inv) as f32);
        }
    };
    if size == 0 {
        return img;
    }
    #[cfg(feature = "parallel")]
    {
        use rayon::prelude::*;
        img.pixels_mut()
            .par_chunks_mut(size)
            .enumerate()
            .for_each(|(y, out)| row(y, out));
    }
    #[cfg(not(feature = "parallel"))]
    {
        for (y, out) in img.pixels_mut().chunks_mut(size).enumerate() {
            row(y, out);
        }
    }
    img
}

/// A right-handed orthonormal basis (t, b) around unit n (Duff et al. 2017).
#[inline]
fn tangent_frame(n: DVec3) -> (DVec3, DVec3) {
    let sign = 1f64.copysign(n.z);
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    (
        DVec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x),
        DVec3::new(b, sign + n.y * n.y * a, -n.y),
    )
}

/// The BRDF's r, g, b values: R at the representative wavelengths
/// [`RGB_WAVELENGTHS_NM`] (the default RGB mapping of [`render_brdf_sphere`]).
#[must_use]
pub fn rgb_at_representative_wavelengths(brdf: &dyn Brdf, wi: DVec3, wv: DVec3) -> [f64; 3] {
    RGB_WAVELENGTHS_NM.map(|l| brdf.eval_dir(l, wi, wv))
}

/// Renders `brdf` on the sphere, with its r, g, b values taken at the
/// representative wavelengths (see the module docs for the formula).
#[must_use]
pub fn render_brdf_sphere(brdf: &dyn Brdf, opts: &SphereOptions) -> Image {
    render_brdf_sphere_with(brdf, opts, rgb_at_representative_wavelengths)
}

/// Renders `brdf` on the sphere with `to_rgb(brdf, ωi, ωv)` giving the
/// BRDF's linear RGB for a local direction pair — the hook for spectral
/// materials. Non-finite or negative values count as 0.
pub fn render_brdf_sphere_with<F>(brdf: &dyn Brdf, opts: &SphereOptions, to_rgb: F) -> Image
where
    F: Fn(&dyn Brdf, DVec3, DVec3) -> [f64; 3] + Sync,
{
    let lights = &opts.lights;
    render_sphere(opts, |n| {
        let (t, b) = tangent_frame(n);
        let local = |w: DVec3| DVec3::new(w.dot(t), w.dot(b), w.dot(n));
        let wv = local(DVec3::Z);
        let mut l = [0.0f64; 3];
        for light in lights {
            let Some((dir, e)) = light.at(n) else {
                continue;
            };
            let wi = local(dir);
            if wi.z <= 0.0 || wv.z <= 0.0 {
                continue;
            }
            let r = to_rgb(brdf, wi, wv);
            for c in 0..3 {
                let v = e[c] * r[c] * wi.z;
                if v.is_finite() && v > 0.0 {
                    l[c] += v;
                }
            }
        }
        l
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tangent_frame_is_orthonormal() {
        for n in [
            DVec3::Z,
            -DVec3::Z,
            DVec3::new(0.3, -0.4, 0.866).normalize(),
            DVec3::new(-0.9, 0.1, 0.01).normalize(),
        ] {
            let (t, b) = tangent_frame(n);
            assert!((t.length() - 1.0).abs() < 1e-12);
            assert!((b.length() - 1.0).abs() < 1e-12);
            assert!(t.dot(n).abs() < 1e-12 && b.dot(n).abs() < 1e-12 && t.dot(b).abs() < 1e-12);
            assert!((t.cross(b) - n).length() < 1e-12);
        }
    }

    #[test]
    fn centre_pixel_faces_the_viewer() {
        let n = sphere_normal(65, 32, 32).unwrap();
        assert!((n - DVec3::Z).length() < 1e-12);
        assert!(sphere_normal(64, 0, 0).is_none());
    }
}
