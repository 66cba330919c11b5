//! `synth --scheme merl` places each cell's pair where MERL cells are read
//! (DESIGN §6): at its lower edge by default, at its centre with
//! `merl_cell = centre` / `--merl-cell centre`.

use brdfkit::fit::synth::{synthesize, Scheme, SynthConfig};
use brdfkit::geometry::HalfDiff;
use brdfkit::measured::merl::MerlCell;
use brdfkit::{Material, SampleSet};
use std::f64::consts::{FRAC_PI_2, PI};
use std::process::Command;

fn table(cell: MerlCell) -> SampleSet {
    let m = Material::from_args("lambert", "rho_d=0.5").unwrap();
    synthesize(
        &m,
        &SynthConfig {
            samples: 2000, // nh = ⌈∛1000⌉ = 10: a 10 × 10 × 20 grid
            scheme: Scheme::Merl,
            merl_cell: cell,
            ..SynthConfig::default()
        },
    )
    .unwrap()
}

/// The grid coordinates of each pair: sqrt(θh/(π/2))·10, θd/(π/2)·10 and
/// φd/π·20, folded into [0, π) (φd and φd + π are one cell). The scheme puts
/// h in the xz-plane (φh = 0), so θh = atan2(h.x, h.z) and d = R_y(−θh) ωi.
fn coordinates(s: &SampleSet) -> Vec<[f64; 3]> {
    (0..s.len())
        .map(|k| {
            let wi = brdfkit::geometry::spherical_to_dir(s.theta_i()[k], s.phi_i()[k]);
            let wv = brdfkit::geometry::spherical_to_dir(s.theta_v()[k], s.phi_v()[k]);
            let h = (wi + wv).normalize();
            assert!(h.y.abs() < 1e-12, "φh ≠ 0: {h}");
            let th = h.x.atan2(h.z);
            let (sn, c) = th.sin_cos();
            let d = glam::DVec3::new(c * wi.x - sn * wi.z, wi.y, sn * wi.x + c * wi.z);
            let td = (d.x.hypot(d.y)).atan2(d.z);
            let pd = d.y.atan2(d.x).rem_euclid(PI);
            [
                (th / FRAC_PI_2).max(0.0).sqrt() * 10.0,
                td / FRAC_PI_2 * 10.0,
                pd / PI * 20.0,
            ]
        })
        .collect()
}

/// Distance of x from the nearest point of the lattice `offset + ℤ`.
fn off_lattice(x: f64, offset: f64) -> f64 {
    let y = x - offset;
    (y - y.round()).abs()
}

#[test]
fn merl_scheme_puts_pairs_at_lower_edges_by_default() {
    let default = synthesize(
        &Material::from_args("lambert", "rho_d=0.5").unwrap(),
        &SynthConfig {
            samples: 2000,
            scheme: Scheme::Merl,
            ..SynthConfig::default()
        },
    )
    .unwrap();
    assert_eq!(default, table(MerlCell::LowerEdge));
    let s = table(MerlCell::LowerEdge);
    // The first cell (0, 0, 0) is θh = θd = 0: both directions on the normal.
    assert_eq!((s.theta_i()[0], s.theta_v()[0]), (0.0, 0.0));
    for (k, [h, d, p]) in coordinates(&s).into_iter().enumerate() {
        // φd is defined only when θd > 0.
        let pe = if d > 1e-6 { off_lattice(p, 0.0) } else { 0.0 };
        assert!(
            off_lattice(h, 0.0) < 1e-6 && off_lattice(d, 0.0) < 1e-6 && pe < 1e-6,
            "pair {k}: ({h}, {d}, {p}) is not at a lower edge"
        );
    }
}

#[test]
fn merl_scheme_centre_option_puts_pairs_at_centres() {
    let s = table(MerlCell::Centre);
    for (k, [h, d, p]) in coordinates(&s).into_iter().enumerate() {
        assert!(
            off_lattice(h, 0.5) < 1e-6 && off_lattice(d, 0.5) < 1e-6 && off_lattice(p, 0.5) < 1e-6,
            "pair {k}: ({h}, {d}, {p}) is not at a centre"
        );
    }
    // Every cell above the horizon at its centre is there: 10 × 10 × 20
    // minus those whose centre pair has a direction at or below the horizon.
    let mut want = 0;
    for i in 0..10 {
        for j in 0..10 {
            for k in 0..20 {
                let hd = HalfDiff {
                    theta_h: ((i as f64 + 0.5) / 10.0).powi(2) * FRAC_PI_2,
                    phi_h: 0.0,
                    theta_d: (j as f64 + 0.5) / 10.0 * FRAC_PI_2,
                    phi_d: (k as f64 + 0.5) / 20.0 * PI,
                };
                let (wi, wv) = hd.to_dirs();
                want += usize::from(wi.z > 1e-9 && wv.z > 1e-9);
            }
        }
    }
    assert_eq!(s.len(), want);
}

#[test]
fn synth_command_line_takes_merl_cell() {
    let run = |extra: &[&str]| {
        let mut args = vec![
            "synth",
            "--model",
            "lambert",
            "--params",
            "rho_d=0.5",
            "--scheme",
            "merl",
            "--samples",
            "2000",
            "-o",
            "-",
        ];
        args.extend_from_slice(extra);
        let o = Command::new(env!("CARGO_BIN_EXE_brdfkit"))
            .args(&args)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8(o.stdout).unwrap()
    };
    let lower = run(&[]);
    assert_eq!(run(&["--merl-cell", "lower"]), lower);
    let centre = run(&["--merl-cell", "centre"]);
    assert_ne!(lower, centre);
    // Row 1 is cell (0, 0, 0): at its lower edge ωi = ωv = the normal.
    let first: Vec<f64> = lower
        .lines()
        .nth(1)
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    assert_eq!(first[0], 0.0);
    assert_eq!(first[2], 0.0);
    let o = Command::new(env!("CARGO_BIN_EXE_brdfkit"))
        .args([
            "synth",
            "--model",
            "lambert",
            "--scheme",
            "merl",
            "--merl-cell",
            "middle",
            "-o",
            "-",
        ])
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(2),
        "a bad --merl-cell is a usage error"
    );
}
