//! `render::sphere`: spheres shaded by BRDFs, checked by content.
#![cfg(feature = "render")]

use brdfkit::render::sphere::{default_lights, FRAME_HALF_EXTENT};
use brdfkit::render::{
    render_brdf_sphere, render_brdf_sphere_with, sphere_normal, Image, Light, SphereOptions,
};
use brdfkit::{Brdf, Material};
use glam::DVec3;
use std::f64::consts::PI;

fn one_light(size: usize, dir: DVec3, e: f64) -> SphereOptions {
    SphereOptions {
        size,
        lights: vec![Light::directional(dir, e)],
        ..SphereOptions::default()
    }
}

/// The pixel with the largest green value and its normal.
fn brightest(img: &Image) -> (usize, usize, DVec3) {
    let mut best = (0, 0, -1.0f32);
    for y in 0..img.height() {
        for x in 0..img.width() {
            let g = img.get(x, y).unwrap()[1];
            if g > best.2 {
                best = (x, y, g);
            }
        }
    }
    let n = sphere_normal(img.width(), best.0, best.1).expect("brightest pixel on the sphere");
    (best.0, best.1, n)
}

#[test]
fn dimensions_finite_pixels_and_black_background() {
    let m =
        Material::from_args("cook-torrance", "rho_d=0.2:0.3:0.4,rho_s=0.5,m=0.2,f0=0.04").unwrap();
    let img = render_brdf_sphere(
        m.as_brdf(),
        &SphereOptions {
            size: 64,
            ..Default::default()
        },
    );
    assert_eq!((img.width(), img.height()), (64, 64));
    assert!(img.all_finite());
    let mut on = 0;
    for y in 0..64 {
        for x in 0..64 {
            let p = img.get(x, y).unwrap();
            assert!(p.iter().all(|c| *c >= 0.0));
            if sphere_normal(64, x, y).is_none() {
                assert_eq!(p, [0.0; 3], "background at ({x}, {y})");
            } else {
                on += 1;
            }
        }
    }
    // π r² of the frame's (2·1.04)² area.
    let expected = PI / (2.0 * FRAME_HALF_EXTENT).powi(2) * 64.0 * 64.0;
    assert!(
        (f64::from(on) - expected).abs() < 0.02 * expected,
        "{on} vs {expected}"
    );
    // Default size is 256².
    assert_eq!(SphereOptions::default().size, 256);
    assert_eq!(SphereOptions::default().lights, default_lights());
}

#[test]
fn background_flag_colours_pixels_off_the_sphere() {
    let m = Material::from_args("lambert", "rho_d=0.5").unwrap();
    let img = render_brdf_sphere(
        m.as_brdf(),
        &SphereOptions {
            size: 32,
            background: [0.1, 0.2, 0.3],
            ..Default::default()
        },
    );
    assert_eq!(img.get(0, 0).unwrap(), [0.1, 0.2, 0.3]);
}

#[test]
fn highlight_sits_where_the_mirror_configuration_puts_it() {
    let v = DVec3::Z;
    for (model, params) in [
        ("phong", "rho_d=0,rho_s=1,f=2000"),
        ("phong", "rho_d=0.05,rho_s=1,f=3000,lobe=halfway"),
        ("cook-torrance", "rho_d=0,rho_s=1,m=0.03,f0=0.9"),
    ] {
        let m = Material::from_args(model, params).unwrap();
        for l in [
            DVec3::new(-0.5, 0.4, 1.0),
            DVec3::new(0.7, -0.2, 0.8),
            DVec3::new(0.0, 0.0, 1.0),
        ] {
            let img = render_brdf_sphere(m.as_brdf(), &one_light(96, l, PI));
            let (x, y, n) = brightest(&img);
            let h = (l.normalize() + v).normalize();
            let angle = n.dot(h).clamp(-1.0, 1.0).acos();
            // Within about one pixel of the mirror configuration.
            assert!(
                angle < 0.04,
                "{model} {params} L={l}: brightest ({x},{y}) n={n} vs {h}: {angle}"
            );
        }
    }
}

#[test]
fn lambert_pixels_match_the_formula() {
    let rho = [0.2, 0.5, 0.8];
    let m = Material::from_args("lambert", "rho_d=0.2:0.5:0.8").unwrap();
    let l = DVec3::new(-0.3, 0.5, 1.0);
    let e = 2.0;
    let img = render_brdf_sphere(m.as_brdf(), &one_light(48, l, e));
    for y in 0..48 {
        for x in 0..48 {
            let p = img.get(x, y).unwrap();
            let expected = sphere_normal(48, x, y).map_or(0.0, |n| n.dot(l.normalize()).max(0.0));
            for c in 0..3 {
                let want = e * rho[c] / PI * expected;
                assert!(
                    (f64::from(p[c]) - want).abs() < 1e-6 * (1.0 + want),
                    "({x},{y}) c{c}"
                );
            }
        }
    }
}

#[test]
fn larger_rho_d_gives_a_brighter_diffuse_sphere() {
    let opts = SphereOptions {
        size: 48,
        ..Default::default()
    };
    let dim = render_brdf_sphere(
        Material::from_args("lambert", "rho_d=0.2")
            .unwrap()
            .as_brdf(),
        &opts,
    );
    let bright = render_brdf_sphere(
        Material::from_args("lambert", "rho_d=0.8")
            .unwrap()
            .as_brdf(),
        &opts,
    );
    let sum = |i: &Image| i.pixels().iter().map(|p| f64::from(p[1])).sum::<f64>();
    assert!((sum(&bright) / sum(&dim) - 4.0).abs() < 1e-4);
    for (a, b) in dim.pixels().iter().zip(bright.pixels()) {
        assert!(b[1] >= a[1]);
    }
    // Also through the Phong model's diffuse part.
    let p1 = render_brdf_sphere(
        Material::from_args("phong", "rho_d=0.1,rho_s=0.2,f=30")
            .unwrap()
            .as_brdf(),
        &opts,
    );
    let p2 = render_brdf_sphere(
        Material::from_args("phong", "rho_d=0.6,rho_s=0.2,f=30")
            .unwrap()
            .as_brdf(),
        &opts,
    );
    assert!(sum(&p2) > 2.0 * sum(&p1));
}

#[test]
fn several_lights_add_up_and_point_lights_fall_off() {
    let m = Material::from_args("phong", "rho_d=0.4,rho_s=0.3,f=20").unwrap();
    let a = Light::directional(DVec3::new(-1.0, 0.2, 1.0), 1.5);
    let b = Light::Point {
        position: DVec3::new(2.0, 1.0, 3.0),
        intensity: [10.0, 5.0, 1.0],
    };
    let opts = |lights: Vec<Light>| SphereOptions {
        size: 40,
        lights,
        ..Default::default()
    };
    let ia = render_brdf_sphere(m.as_brdf(), &opts(vec![a]));
    let ib = render_brdf_sphere(m.as_brdf(), &opts(vec![b]));
    let iab = render_brdf_sphere(m.as_brdf(), &opts(vec![a, b]));
    for ((pa, pb), pab) in ia.pixels().iter().zip(ib.pixels()).zip(iab.pixels()) {
        for c in 0..3 {
            assert!((pa[c] + pb[c] - pab[c]).abs() <= 1e-5 * (1.0 + pab[c]));
        }
    }
    // The point light at the sphere's front pixel: E = I/d², wi toward it.
    let (x, y) = (20, 20);
    let n = sphere_normal(40, x, y).unwrap();
    let d = DVec3::new(2.0, 1.0, 3.0) - n;
    let wi_world = d.normalize();
    // The renderer's local frame is arbitrary; R is isotropic, so evaluate by angles.
    let cos_i = wi_world.dot(n);
    let cos_v = n.z;
    let cos_rv = (2.0 * cos_i * n - wi_world).dot(DVec3::Z);
    let r = 0.4 / PI + 0.3 * 22.0 / (2.0 * PI) * cos_rv.max(0.0).powf(20.0);
    assert!(cos_v > 0.0);
    let want = 10.0 / d.length_squared() * r * cos_i;
    assert!(
        (f64::from(ib.get(x, y).unwrap()[0]) - want).abs() < 1e-5 * want,
        "{want}"
    );
}

#[test]
fn the_rgb_hook_replaces_the_wavelength_mapping() {
    let m = Material::from_args("lambert", "rho_d=0.5").unwrap();
    let l = DVec3::new(0.0, 0.0, 1.0);
    let img = render_brdf_sphere_with(
        m.as_brdf(),
        &one_light(32, l, 1.0),
        |b: &dyn Brdf, wi, wv| [b.eval_dir(700.0, wi, wv) * PI, 0.0, 1.0],
    );
    let n = sphere_normal(32, 16, 16).unwrap();
    let p = img.get(16, 16).unwrap();
    assert!((f64::from(p[0]) - 0.5 * n.z).abs() < 1e-6);
    assert_eq!(p[1], 0.0);
    assert!((f64::from(p[2]) - n.z).abs() < 1e-6);
}

#[test]
fn supersampling_antialiases_the_outline() {
    let m = Material::from_args("lambert", "rho_d=1").unwrap();
    let l = DVec3::Z;
    let one = render_brdf_sphere(m.as_brdf(), &one_light(32, l, PI));
    let four = render_brdf_sphere(
        m.as_brdf(),
        &SphereOptions {
            supersample: 4,
            ..one_light(32, l, PI)
        },
    );
    assert!(four.all_finite());
    // Some outline pixels are partly covered: strictly between 0 and their neighbours.
    let partial = (0..32)
        .flat_map(|y| (0..32).map(move |x| (x, y)))
        .filter(|&(x, y)| sphere_normal(32, x, y).is_none() && four.get(x, y).unwrap()[0] > 0.0)
        .count();
    assert!(partial > 0);
    // Totals agree to a few percent.
    let sum = |i: &Image| i.pixels().iter().map(|p| f64::from(p[0])).sum::<f64>();
    assert!((sum(&one) / sum(&four) - 1.0).abs() < 0.05);
}
