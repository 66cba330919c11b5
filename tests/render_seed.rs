//! `render::seed`: the lecture's shading equation and its figures.
#![cfg(feature = "render")]

use brdfkit::models::Lobe;
use brdfkit::render::seed::{
    render_seed_figure, seed_figure_paths, seed_figure_set, seed_figures_sized, seed_intensity,
};
use brdfkit::render::{
    render_seed_sphere, sphere_normal, Image, SeedLight, SeedMaterial, SeedScene,
};
use brdfkit::Error;
use glam::DVec3;

fn sphere_pixels(img: &Image) -> Vec<[f32; 3]> {
    let mut out = Vec::new();
    for y in 0..img.height() {
        for x in 0..img.width() {
            if sphere_normal(img.width(), x, y).is_some() {
                out.push(img.get(x, y).unwrap());
            }
        }
    }
    out
}

fn scene(lights: Vec<SeedLight>, ambient: f64) -> SeedScene {
    SeedScene {
        ambient: [ambient; 3],
        lights,
    }
}

#[test]
fn ambient_only_spheres_are_flat_discs() {
    let m = SeedMaterial {
        rho_a: [0.3, 0.6, 0.9],
        ..SeedMaterial::grey(0.0, 0.0, 0.0, 10.0)
    };
    let img = render_seed_sphere(&m, &scene(vec![], 0.8), 64).unwrap();
    let px = sphere_pixels(&img);
    assert!(px.len() > 2000);
    let want = [0.3f32 * 0.8, 0.6 * 0.8, 0.9 * 0.8];
    for p in &px {
        assert_eq!(*p, px[0], "all sphere pixels equal");
    }
    for c in 0..3 {
        assert!((px[0][c] - want[c]).abs() < 1e-6);
    }
    assert_eq!(img.get(0, 0).unwrap(), [0.0; 3], "black background");
    // Lights with zero diffuse and specular intensity do not change that.
    let dark = SeedLight {
        dir: DVec3::new(1.0, 1.0, 1.0),
        diffuse: [0.0; 3],
        specular: [0.0; 3],
    };
    let img2 = render_seed_sphere(&m, &scene(vec![dark], 0.8), 64).unwrap();
    assert_eq!(img, img2);
}

#[test]
fn clamping_holds_at_one() {
    let m = SeedMaterial::grey(0.5, 1.0, 1.0, 10.0);
    let l = SeedLight::white(DVec3::Z, 3.0);
    let sc = scene(vec![l], 1.0);
    let img = render_seed_sphere(&m, &sc, 48).unwrap();
    let px = sphere_pixels(&img);
    assert!(px.iter().all(|p| p.iter().all(|c| (0.0..=1.0).contains(c))));
    // Most of the sphere saturates: the unclamped intensity there exceeds 1.
    let n = sphere_normal(48, 24, 24).unwrap();
    assert!(seed_intensity(&m, &sc, n, DVec3::Z)[0] > 3.0);
    assert_eq!(img.get(24, 24).unwrap(), [1.0; 3]);
    let saturated = px.iter().filter(|p| p[0] == 1.0).count();
    assert!(saturated > px.len() / 2, "{saturated} of {}", px.len());
}

#[test]
fn diffuse_term_is_lambert_per_channel() {
    let m = SeedMaterial {
        rho_d: [1.0, 0.5, 0.0],
        ..SeedMaterial::grey(0.0, 0.0, 0.0, 1.0)
    };
    let s = DVec3::new(-2.0, 1.0, 2.0); // not unit length: the equation normalises
    let l = SeedLight {
        dir: s,
        diffuse: [0.9; 3],
        specular: [1.0; 3],
    };
    let img = render_seed_sphere(&m, &scene(vec![l], 0.0), 40).unwrap();
    for y in 0..40 {
        for x in 0..40 {
            if let Some(n) = sphere_normal(40, x, y) {
                let lambert = n.dot(s.normalize()).max(0.0);
                let p = img.get(x, y).unwrap();
                assert!((f64::from(p[0]) - 0.9 * lambert).abs() < 1e-6);
                assert!((f64::from(p[1]) - 0.45 * lambert).abs() < 1e-6);
                assert_eq!(p[2], 0.0);
            }
        }
    }
}

#[test]
fn larger_rho_d_gives_a_brighter_sphere() {
    let l = SeedLight::white(DVec3::new(-1.0, 1.0, 1.0), 1.0);
    let sum = |d: f64| {
        let img = render_seed_sphere(
            &SeedMaterial::grey(0.0, d, 0.0, 1.0),
            &scene(vec![l], 0.0),
            32,
        )
        .unwrap();
        sphere_pixels(&img)
            .iter()
            .map(|p| f64::from(p[0]))
            .sum::<f64>()
    };
    assert!(sum(0.8) > 3.9 * sum(0.2));
}

#[test]
fn specular_highlight_is_at_the_mirror_configuration() {
    for lobe in [Lobe::Mirror, Lobe::Halfway] {
        let m = SeedMaterial {
            lobe,
            ..SeedMaterial::grey(0.0, 0.0, 1.0, 800.0)
        };
        let s = DVec3::new(0.6, 0.3, 1.0);
        let img = render_seed_sphere(&m, &scene(vec![SeedLight::white(s, 1.0)], 0.0), 96).unwrap();
        let mut best = (0, 0, -1.0f32);
        for y in 0..96 {
            for x in 0..96 {
                let v = img.get(x, y).unwrap()[0];
                if v > best.2 {
                    best = (x, y, v);
                }
            }
        }
        let n = sphere_normal(96, best.0, best.1).unwrap();
        let h = (s.normalize() + DVec3::Z).normalize();
        assert!(n.dot(h).acos() < 0.03, "{lobe:?}: {n} vs {h}");
        assert!(best.2 > 0.5, "peak {}", best.2);
    }
}

#[test]
fn halfway_lobe_is_wider_than_mirror_at_the_same_f() {
    let s = DVec3::new(-0.4, 0.5, 1.0);
    let count = |lobe| {
        let m = SeedMaterial {
            lobe,
            ..SeedMaterial::grey(0.0, 0.0, 1.0, 30.0)
        };
        let img = render_seed_sphere(&m, &scene(vec![SeedLight::white(s, 1.0)], 0.0), 64).unwrap();
        sphere_pixels(&img).iter().filter(|p| p[0] > 0.5).count()
    };
    assert!(count(Lobe::Halfway) > 2 * count(Lobe::Mirror));
}

#[test]
fn no_specular_from_a_light_behind_the_surface() {
    // A light from behind (−z): no pixel the viewer sees is lit by it.
    let m = SeedMaterial::grey(0.0, 1.0, 1.0, 1.0);
    let img =
        render_seed_sphere(&m, &scene(vec![SeedLight::white(-DVec3::Z, 1.0)], 0.0), 32).unwrap();
    assert!(img.pixels().iter().all(|p| *p == [0.0; 3]));
}

#[test]
fn several_lights_add_up() {
    let m = SeedMaterial::grey(0.1, 0.3, 0.3, 20.0);
    let a = SeedLight::white(DVec3::new(-1.0, 1.0, 1.0), 0.5);
    let b = SeedLight {
        dir: DVec3::new(1.0, -0.5, 0.7),
        diffuse: [0.2, 0.3, 0.4],
        specular: [0.4, 0.3, 0.2],
    };
    let ia = render_seed_sphere(&m, &scene(vec![a], 0.0), 32).unwrap();
    let ib = render_seed_sphere(&m, &scene(vec![b], 0.0), 32).unwrap();
    let iab = render_seed_sphere(&m, &scene(vec![a, b], 0.0), 32).unwrap();
    for ((pa, pb), pab) in ia.pixels().iter().zip(ib.pixels()).zip(iab.pixels()) {
        for c in 0..3 {
            assert!(pab[c] < 1.0, "stays below the clamp");
            assert!((pa[c] + pb[c] - pab[c]).abs() < 1e-6);
        }
    }
}

#[test]
fn out_of_range_inputs_are_errors_not_panics() {
    let sc = scene(vec![SeedLight::white(DVec3::Z, 1.0)], 0.0);
    let e = render_seed_sphere(&SeedMaterial::grey(0.0, 1.2, 0.0, 1.0), &sc, 8).unwrap_err();
    assert!(e.to_string().contains("`rho_d`"), "{e}");
    let e = render_seed_sphere(&SeedMaterial::grey(0.0, 0.5, 0.0, 0.0), &sc, 8).unwrap_err();
    assert!(e.to_string().contains("`f`"), "{e}");
    let e = render_seed_sphere(&SeedMaterial::grey(0.0, 0.5, 0.0, f64::NAN), &sc, 8).unwrap_err();
    assert!(e.to_string().contains("`f`"), "{e}");
    let bad = scene(vec![SeedLight::white(DVec3::ZERO, 1.0)], 0.0);
    assert!(render_seed_sphere(&SeedMaterial::grey(0.0, 0.5, 0.0, 1.0), &bad, 8).is_err());
    let bad = scene(vec![SeedLight::white(DVec3::Z, f64::INFINITY)], 0.0);
    assert!(render_seed_sphere(&SeedMaterial::grey(0.0, 0.5, 0.0, 1.0), &bad, 8).is_err());
}

/// The mean red value of each sphere's pixels in a rendered row.
fn panel_stats(fig: &brdfkit::render::SeedFigure, size: usize) -> Vec<(f64, usize)> {
    let row = render_seed_figure(fig, size).unwrap();
    let gap = (size / 16).max(2);
    (0..fig.spheres.len())
        .map(|k| {
            let x0 = gap + k * (size + gap);
            let (mut sum, mut n, mut bright) = (0.0, 0, 0);
            for y in 0..size {
                for x in 0..size {
                    if sphere_normal(size, x, y).is_some() {
                        let p = row.get(x0 + x, gap + y).unwrap();
                        sum += f64::from(p[0]);
                        n += 1;
                        if p[0] > 0.6 {
                            bright += 1;
                        }
                    }
                }
            }
            (sum / f64::from(n), bright)
        })
        .collect()
}

#[test]
fn figure_rows_show_what_the_lecture_says() {
    let figs = seed_figure_set();
    assert!(figs.len() >= 5);
    let size = 32;
    // Rows 1–3: ambient, diffuse, specular coefficient rising → brighter to the right.
    for fig in &figs[0..3] {
        let s = panel_stats(fig, size);
        assert!(s.windows(2).all(|w| w[1].0 > w[0].0), "{}: {s:?}", fig.name);
    }
    // Row 1 is ambient only.
    assert!(figs[0].scene.lights.is_empty());
    // Row 4: exponent falling → the highlight grows to the right.
    assert!(figs[3].spheres.windows(2).all(|w| w[1].0.f < w[0].0.f));
    let s = panel_stats(&figs[3], 64);
    assert!(s.windows(2).all(|w| w[1].1 >= w[0].1), "{s:?}");
    assert!(s[4].1 > s[0].1);
    // Row 5: the full model in colour, several lights.
    let full = &figs[4];
    assert!(full.scene.lights.len() >= 2);
    assert!(full.scene.ambient.iter().all(|a| *a > 0.0));
    assert!(full
        .spheres
        .iter()
        .all(|(m, _)| m.rho_a[0] > 0.0 && m.rho_d.iter().any(|d| *d > 0.0) && m.rho_s[0] > 0.0));
    assert!(
        full.spheres.iter().any(|(m, _)| m.rho_d[0] != m.rho_d[2]),
        "coloured"
    );
}

#[test]
fn seed_figures_write_png_and_exr_and_keep_existing_files() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("figs");
    let written = seed_figures_sized(&out, 24, false).unwrap();
    let pngs: Vec<_> = written
        .iter()
        .filter(|p| p.extension().unwrap() == "png")
        .collect();
    assert!(pngs.len() >= 5);
    assert_eq!(written, seed_figure_paths(&out));
    for p in &pngs {
        let dec = png::Decoder::new(std::fs::File::open(p).unwrap());
        let r = dec.read_info().unwrap();
        assert!(r.info().width > 5 * 24 && r.info().height >= 24);
    }
    #[cfg(feature = "exr")]
    {
        let exrs: Vec<_> = written
            .iter()
            .filter(|p| p.extension().unwrap() == "exr")
            .collect();
        assert_eq!(exrs.len(), pngs.len());
        let img = Image::read_exr(exrs[0]).unwrap();
        assert!(
            img.all_finite()
                && img
                    .pixels()
                    .iter()
                    .all(|p| p.iter().all(|c| (0.0..=1.0).contains(c)))
        );
    }
    // Again without force: refused before anything is written.
    let before = std::fs::read(&written[0]).unwrap();
    std::fs::write(&written[1], b"keep").unwrap();
    assert!(matches!(
        seed_figures_sized(&out, 16, false),
        Err(Error::Exists(_))
    ));
    assert_eq!(std::fs::read(&written[0]).unwrap(), before);
    assert_eq!(std::fs::read(&written[1]).unwrap(), b"keep");
    seed_figures_sized(&out, 16, true).unwrap();
    assert_ne!(std::fs::read(&written[1]).unwrap(), b"keep");
}
