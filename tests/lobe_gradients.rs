//! The analytic lobe gradients the polish uses (`FitModel::lobe_grad`) against
//! central differences of the lobe itself, written here: Cook–Torrance with
//! every distribution × masking pair, and glTF with both V terms, at random
//! direction pairs, grazing ones included.

use brdfkit::bases::{shape_specs, FitModel, Fixed};
use brdfkit::models::{CookTorrance, Gltf, ModelKind};
use glam::DVec3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Directions above the horizon, uniform in solid angle, a tenth of them
/// within 1° of it.
fn random_dir(rng: &mut ChaCha8Rng) -> DVec3 {
    let phi = rng.random::<f64>() * std::f64::consts::TAU;
    let z = if rng.random::<f64>() < 0.1 {
        rng.random::<f64>() * 1f64.to_radians().sin()
    } else {
        rng.random::<f64>()
    }
    .max(1e-6);
    let s = (1.0 - z * z).sqrt();
    DVec3::new(s * phi.cos(), s * phi.sin(), z)
}

/// Checks `M::lobe_grad` at `shape` against differences of `M::lobe` in each
/// shape parameter's search coordinate.
fn check<M: FitModel>(opts: &M::Options, shape: &[f64], label: &str) {
    let specs = shape_specs(M::PARAMS);
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let h = 1e-5;
    for _ in 0..2000 {
        let (wi, wv) = (random_dir(&mut rng), random_dir(&mut rng));
        let g = M::geom(opts, wi, wv);
        let mut grad = [[0.0; 2]; 3];
        let v = M::lobe_grad(opts, &g, shape, &mut grad);
        let at = |j: usize, du: f64| {
            let mut s = shape.to_vec();
            s[j] = specs[j].from_coord(specs[j].to_coord(shape[j]) + du);
            M::lobe(opts, &g, &M::prepare(opts, &s))
        };
        for (j, gj) in grad.iter().enumerate().take(shape.len()) {
            let (a, b) = (at(j, h), at(j, -h));
            let (a2, b2) = (at(j, h / 2.0), at(j, -h / 2.0));
            for part in 0..2 {
                // Richardson's extrapolation of two central differences: the
                // error is O(h⁴), small even where a sharp lobe's log slope is
                // in the hundreds
                let d1 = (a[part] - b[part]) / (2.0 * h);
                let d2 = (a2[part] - b2[part]) / h;
                let numeric = (4.0 * d2 - d1) / 3.0;
                let scale = v[part].abs().max(a[part].abs()).max(b[part].abs());
                assert!(
                    (gj[part] - numeric).abs() <= 1e-6 * scale + 1e-300,
                    "{label} shape {shape:?}, parameter {j}, part {part} at {wi:?} {wv:?}: \
                     analytic {} vs difference {numeric} (lobe {})",
                    gj[part],
                    v[part]
                );
            }
        }
    }
}

fn options<M: FitModel>(text: &str) -> M::Options {
    M::options(&Fixed::parse(text, &ModelKind::all_params()).unwrap()).unwrap()
}

#[test]
fn cook_torrance_gradients_for_every_distribution_and_masking() {
    for d in ["beckmann", "ggx"] {
        for g in ["vcavity", "smith", "smith-correlated"] {
            let opts = options::<CookTorrance>(&format!("d={d},g={g}"));
            for m in [0.02, 0.1, 0.4, 1.2] {
                check::<CookTorrance>(&opts, &[m], &format!("cook-torrance d={d} g={g}"));
            }
        }
    }
}

#[test]
fn gltf_gradients_for_both_v_terms() {
    for g in ["smith", "smith-correlated"] {
        let opts = options::<Gltf>(&format!("g={g}"));
        for shape in [[0.05, 0.0], [0.3, 0.5], [0.8, 1.0], [1.0, 0.2]] {
            check::<Gltf>(&opts, &shape, &format!("gltf g={g}"));
        }
    }
}
