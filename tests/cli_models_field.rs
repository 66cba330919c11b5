//! The field's model set through the binary: `synth`, `fit --model … --json`
//! (one noiseless fit per model, parameters back to 1e-6), `eval --model`
//! (the library's values), the report as a material file, and
//! `compare --models` over all seven.

use brdfkit::{Brdf, Material};
use std::path::Path;
use std::process::{Command, Output};

fn brdfkit(args: &[&str], cwd: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_brdfkit"))
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("the binary runs")
}

fn ok(o: &Output, what: &str) -> String {
    assert_eq!(
        o.status.code(),
        Some(0),
        "{what}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// (model, truth, parameters to recover)
type Case = (&'static str, &'static str, &'static [(&'static str, f64)]);

const CASES: [Case; 7] = [
    (
        "blinn-phong",
        "rho_d=0.3,rho_s=0.4,n=60",
        &[("rho_d", 0.3), ("rho_s", 0.4), ("n", 60.0)],
    ),
    (
        "ward",
        "rho_d=0.3,rho_s=0.4,alpha=0.15",
        &[("rho_d", 0.3), ("rho_s", 0.4), ("alpha", 0.15)],
    ),
    (
        "ward-duer",
        "rho_d=0.3,rho_s=0.4,alpha=0.15",
        &[("rho_d", 0.3), ("rho_s", 0.4), ("alpha", 0.15)],
    ),
    (
        "ashikhmin-shirley",
        "rho_d=0.3,rho_s=0.4,n=60,f0=0.2",
        &[("rho_d", 0.3), ("rho_s", 0.4), ("n", 60.0), ("f0", 0.2)],
    ),
    (
        "lafortune",
        "rho_d=0.3,rho_s=0.4,cxy=-1,cz=0.9,n=60",
        &[
            ("rho_d", 0.3),
            ("rho_s", 0.4),
            ("cxy", -1.0),
            ("cz", 0.9),
            ("n", 60.0),
        ],
    ),
    (
        "low-abc",
        "rho_d=0.3,rho_s=0.4,b=300,c=1.1,f0=0.2",
        &[
            ("rho_d", 0.3),
            ("rho_s", 0.4),
            ("b", 300.0),
            ("c", 1.1),
            ("f0", 0.2),
        ],
    ),
    (
        "oren-nayar",
        "rho_d=0.6,sigma=0.5",
        &[("rho_d", 0.6), ("sigma", 0.5)],
    ),
];

#[test]
fn synth_fit_eval_for_every_model() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(
        d.join("q.csv"),
        "theta_i,phi_i,theta_v,phi_v\n0,0,0,0\n0.5,0,0.5,3.14159\n0.3,1,1.2,2.5\n1.5,0,1.5,3.1\n",
    )
    .unwrap();
    for (model, params, expect) in CASES {
        let csv = format!("{model}.csv");
        ok(
            &brdfkit(
                &[
                    "synth",
                    "--model",
                    model,
                    "--params",
                    params,
                    "--samples",
                    "20000",
                    "--seed",
                    "3",
                    "-o",
                    &csv,
                ],
                d,
            ),
            "synth",
        );
        let out = ok(
            &brdfkit(&["fit", &csv, "--model", model, "--json"], d),
            "fit",
        );
        let j: serde_json::Value = serde_json::from_str(&out).unwrap();
        assert_eq!(j["model"], model);
        for &(k, want) in expect {
            let v = &j["params"][k];
            let got = v
                .as_f64()
                .or_else(|| v[0].as_f64())
                .unwrap_or_else(|| panic!("{model} {k}: {j}"));
            assert!(
                (got - want).abs() <= 1e-6 * want.abs().max(1.0),
                "{model} {k}: {got} vs {want}"
            );
        }
        // eval --model: the library's values
        let ev = ok(
            &brdfkit(&["eval", "--model", model, "--params", params, "q.csv"], d),
            "eval",
        );
        let truth = Material::from_args(model, params).unwrap();
        let rows: Vec<&str> = ev.lines().skip(1).collect();
        assert_eq!(rows.len(), 4, "{ev}");
        for row in rows {
            let c: Vec<f64> = row.split(',').map(|x| x.trim().parse().unwrap()).collect();
            let want = truth.eval(550.0, c[1], c[0], c[3], c[2]);
            assert!(
                (c[4] - want).abs() <= 1e-12 * want.max(1e-300),
                "{model}: {row} vs {want}"
            );
        }
        // the report's model and params are a material file: the fitted
        // material, equal to the truth to the fit's precision
        let fitted: Material =
            serde_json::from_value(serde_json::json!({"model": j["model"], "params": j["params"]}))
                .unwrap();
        for (ti, tv, pv) in [(0.0, 0.0, 0.0), (0.5, 0.5, 3.1), (0.3, 1.2, 2.5)] {
            let (a, b) = (
                fitted.eval(550.0, 0.0, ti, pv, tv),
                truth.eval(550.0, 0.0, ti, pv, tv),
            );
            assert!((a - b).abs() <= 1e-5 * b, "{model}: {a} vs {b}");
        }
    }
    // a bad value on the command line is a usage error
    let o = brdfkit(
        &[
            "eval",
            "--model",
            "ward",
            "--params",
            "rho_d=0.1,rho_s=0.1,alpha=0",
            "q.csv",
        ],
        d,
    );
    assert_eq!(
        o.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let o = brdfkit(
        &[
            "fit",
            "blinn-phong.csv",
            "--model",
            "ashikhmin-shirley",
            "--fix",
            "diffuse=coupled",
        ],
        d,
    );
    assert_eq!(
        o.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

#[test]
fn compare_ranks_all_seven() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    ok(
        &brdfkit(
            &[
                "synth",
                "--model",
                "ward-duer",
                "--params",
                "rho_d=0.2,rho_s=0.5,alpha=0.1",
                "--samples",
                "5000",
                "-o",
                "t.csv",
            ],
            d,
        ),
        "synth",
    );
    let models = "blinn-phong,ward,ward-duer,ashikhmin-shirley,lafortune,low-abc,oren-nayar";
    let out = ok(
        &brdfkit(
            &[
                "compare",
                "t.csv",
                "--models",
                models,
                "--solvers",
                "brent",
                "-o",
                "rep",
                "--size",
                "16",
                "--quiet",
                "--json",
            ],
            d,
        ),
        "compare",
    );
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let fits = v["fits"].as_array().unwrap();
    assert_eq!(fits.len(), 7);
    assert_eq!(fits[0]["model"], "ward-duer");
    assert!(fits[0]["error"]["metric_rmse"].as_f64().unwrap() < 1e-9);
}
