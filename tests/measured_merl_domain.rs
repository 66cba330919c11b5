//! A MERL table covers both halves of the domain (DESIGN §6): its sample set
//! gives every metric exactly the value of an explicit table holding both
//! orientations of every cell, and the cosine metric folds into the weight
//! w·(cos²θi + cos²θv) for a reciprocal model.

use brdfkit::brdf::DirectionPairs;
use brdfkit::fit::{errors, Metric};
use brdfkit::measured::merl::{
    cell_position, cell_weight, merl_index, MerlCell, MerlTable, CELLS, HORIZON_Z, PHI_D_RES,
    SCALE, THETA_D_RES, THETA_H_RES,
};
use brdfkit::spectrum::Channels;
use brdfkit::{Material, SampleSet};
use glam::DVec3;
use std::sync::OnceLock;

fn truth() -> Material {
    Material::from_args("cook-torrance", "rho_d=0.1:0.2:0.3,rho_s=0.5,m=0.2,f0=0.04").unwrap()
}

fn other() -> Material {
    Material::from_args(
        "cook-torrance",
        "rho_d=0.15:0.1:0.2,rho_s=0.3,m=0.12,f0=0.1",
    )
    .unwrap()
}

fn table() -> &'static MerlTable {
    static T: OnceLock<MerlTable> = OnceLock::new();
    T.get_or_init(|| MerlTable::tabulate(truth().as_brdf()).unwrap())
}

/// The cells the MERL sample set keeps, written out independently: (ωi, ωv),
/// RGB, weight per kept cell at position `cell`.
fn cells(cell: MerlCell) -> Vec<(DVec3, DVec3, [f64; 3], f64)> {
    let t = table().stored();
    let mut out = Vec::new();
    for i in 0..THETA_H_RES {
        for j in 0..THETA_D_RES {
            for k in 0..PHI_D_RES {
                let n = merl_index(i, j, k);
                let s = [t[n], t[CELLS + n], t[2 * CELLS + n]];
                let (wi, wv) = cell_position(i, j, k, cell).to_dirs();
                if s.iter().any(|&v| v < 0.0) || wi.z <= HORIZON_Z || wv.z <= HORIZON_Z {
                    continue;
                }
                let rgb = [s[0] * SCALE[0], s[1] * SCALE[1], s[2] * SCALE[2]];
                out.push((wi, wv, rgb, cell_weight(i, j)));
            }
        }
    }
    out
}

fn spherical(w: DVec3) -> (f64, f64) {
    brdfkit::geometry::dir_to_spherical(w)
}

/// An explicit both-halves table: every cell as (ωi, ωv) and as (ωv, ωi).
fn explicit_both_halves(cell: MerlCell) -> SampleSet {
    let (mut ti, mut pi, mut tv, mut pv) = (vec![], vec![], vec![], vec![]);
    let (mut vals, mut w) = ([vec![], vec![], vec![]], vec![]);
    for (a, b, rgb, weight) in cells(cell) {
        for (x, y) in [(a, b), (b, a)] {
            let (t1, p1) = spherical(x);
            let (t2, p2) = spherical(y);
            ti.push(t1);
            pi.push(p1);
            tv.push(t2);
            pv.push(p2);
            for c in 0..3 {
                vals[c].push(rgb[c]);
            }
            w.push(weight);
        }
    }
    SampleSet::new(ti, pi, tv, pv, Channels::Rgb, vals.to_vec(), Some(w)).unwrap()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / a.abs().max(b.abs()).max(1e-300)
}

#[test]
fn merl_sample_set_equals_an_explicit_both_halves_table_for_every_metric() {
    for cell in [MerlCell::LowerEdge, MerlCell::Centre] {
        let merl = table().to_samples_with(None, cell).unwrap();
        let full = explicit_both_halves(cell);
        assert_eq!(merl.len(), full.len());
        for m in [truth(), other()] {
            for metric in Metric::ALL {
                let a = errors(m.as_brdf(), &merl, metric);
                let b = errors(m.as_brdf(), &full, metric);
                for (x, y) in [
                    (a.metric_rmse, b.metric_rmse),
                    (a.rmse, b.rmse),
                    (a.relative_rmse, b.relative_rmse),
                    (a.max_abs, b.max_abs),
                ] {
                    assert!(rel(x, y) < 1e-12, "{cell:?} {}: {x} vs {y}", metric.name());
                }
            }
        }
    }
}

#[test]
fn cosine_metric_over_a_merl_set_is_the_folded_weight() {
    // For a reciprocal model R(ωi, ωv) = R(ωv, ωi), so a cell's two rows give
    // w (R − y)² cos²θi + w (R − y)² cos²θv = w (R − y)² (cos²θi + cos²θv).
    let m = other();
    let merl = table().to_samples(None).unwrap();
    let got = errors(m.as_brdf(), &merl, Metric::Cosine).metric_rmse;
    // R through the batched path the metrics use (its vectorised exp differs
    // from eval_dir's in the last digits).
    let cells = cells(MerlCell::LowerEdge);
    let mut pairs = DirectionPairs::with_capacity(cells.len());
    for (wi, wv, _, _) in &cells {
        pairs.push(*wi, *wv);
    }
    let r: Vec<Vec<f64>> = (0..3)
        .map(|c| {
            let mut out = vec![0.0; cells.len()];
            m.as_brdf()
                .eval_batch(Channels::Rgb.wavelength(c), pairs.as_ref(), &mut out);
            out
        })
        .collect();
    let (mut num, mut den) = (0.0, 0.0);
    for (n, (wi, wv, rgb, w)) in cells.iter().enumerate() {
        for (c, &y) in rgb.iter().enumerate() {
            num += w * (r[c][n] - y).powi(2) * (wi.z * wi.z + wv.z * wv.z);
            den += 2.0 * w;
        }
    }
    let want = (num / den).sqrt();
    assert!(rel(got, want) < 1e-9, "{got} vs {want}");
    // And it is not the one-orientation value the half table gave.
    let (mut half, mut hden) = (0.0, 0.0);
    for (n, (wi, _, rgb, w)) in cells.iter().enumerate() {
        for (c, &y) in rgb.iter().enumerate() {
            half += w * ((r[c][n] - y) * wi.z).powi(2);
            hden += w;
        }
    }
    assert!(rel(got, (half / hden).sqrt()) > 1e-3);
}

#[test]
fn lower_edge_and_centre_differ_and_weights_are_the_exact_measure() {
    let a = table().to_samples_with(None, MerlCell::LowerEdge).unwrap();
    let b = table().to_samples_with(None, MerlCell::Centre).unwrap();
    assert_ne!(a.theta_i()[10], b.theta_i()[10]);
    // ∫∫ dωi dωv over the cells of the half domain = 4π² (both hemispheres'
    // (ωh, ωd) parameterisation); each cell's weight integrates
    // 4 cos θd sin θd sin θh over it.
    let mut s = 0.0;
    for i in 0..THETA_H_RES {
        for j in 0..THETA_D_RES {
            s += cell_weight(i, j) * PHI_D_RES as f64;
        }
    }
    let pi = std::f64::consts::PI;
    assert!(rel(s, 4.0 * pi * pi) < 1e-12, "{s}");
    // Midpoint check of one cell's measure.
    let (i, j) = (40, 30);
    let lo = cell_position(i, j, 0, MerlCell::LowerEdge);
    let hi = cell_position(i + 1, j + 1, 0, MerlCell::LowerEdge);
    let mid = cell_position(i, j, 0, MerlCell::Centre);
    let approx = 4.0
        * mid.theta_d.cos()
        * mid.theta_d.sin()
        * mid.theta_h.sin()
        * (hi.theta_h - lo.theta_h)
        * (hi.theta_d - lo.theta_d)
        * (pi / PHI_D_RES as f64)
        * (2.0 * pi);
    assert!(rel(cell_weight(i, j), approx) < 1e-3);
}
