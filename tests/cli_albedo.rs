//! `brdfkit albedo` and `brdfkit eval --material` end to end, and the albedo
//! a fit report carries.

#![cfg(feature = "cli")]

use brdfkit::fit::synth::{synthesize, SynthConfig};
use brdfkit::{Brdf, Material};
use std::path::Path;
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_brdfkit");

fn run(args: &[&str]) -> Output {
    let out = Command::new(BIN)
        .args(args)
        .output()
        .expect("spawn brdfkit");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "brdfkit panicked: {stderr}");
    out
}

fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.to_str().unwrap().to_string()
}

const RAW: &str = r#"{"model":"phong","params":{"rho_d":[0.5,0.2,0.1],"rho_s":0.6,"f":5,"lobe":"mirror","norm":"none"}}"#;

#[test]
fn albedo_json_and_table() {
    let dir = tempfile::tempdir().unwrap();
    let mat = write(dir.path(), "m.json", RAW);
    let o = run(&["albedo", &mat, "--theta", "0,45", "--json"]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["channels"], serde_json::json!(["r", "g", "b"]));
    let rows = v["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 2);
    // raw mirror Phong at normal incidence: ρd + ρs·2π/(f+2), in closed form
    let lobe = 0.6 * 2.0 * std::f64::consts::PI / 7.0;
    for (c, rho_d) in [0.5, 0.2, 0.1].into_iter().enumerate() {
        let a = rows[0]["albedo"][c].as_f64().unwrap();
        let e = rows[0]["error"][c].as_f64().unwrap();
        assert!((a - (rho_d + lobe)).abs() <= e.max(1e-12), "{a} ± {e}");
    }
    // ρd + 0.539 > 1 for r: a note, on stderr and in the JSON
    assert!(v["notes"]
        .as_array()
        .unwrap()
        .iter()
        .any(|n| n.as_str().unwrap().contains("channel r")));
    assert!(String::from_utf8_lossy(&o.stderr).contains("> 1"));
    let t = run(&["albedo", &mat]);
    assert_eq!(t.status.code(), Some(0));
    let text = String::from_utf8(t.stdout).unwrap();
    assert_eq!(text.lines().count(), 5, "{text}");
    assert!(text.lines().nth(4).unwrap().trim_start().starts_with("80"));
}

#[test]
fn albedo_errors() {
    let dir = tempfile::tempdir().unwrap();
    let mat = write(dir.path(), "m.json", RAW);
    for bad in ["95", "-1", "x", "0,,3"] {
        let o = run(&["albedo", &mat, "--theta", bad]);
        assert_eq!(o.status.code(), Some(2), "--theta {bad}");
    }
    let missing = dir.path().join("missing.json");
    let o = run(&["albedo", missing.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("missing.json"));
    let junk = write(
        dir.path(),
        "junk.json",
        r#"{"model":"phong","params":{"f":3}}"#,
    );
    let o = run(&["albedo", &junk]);
    assert_eq!(o.status.code(), Some(1));
}

#[test]
fn fit_report_carries_albedo_and_eval_material_reads_it() {
    let dir = tempfile::tempdir().unwrap();
    let truth = Material::from_args("phong", "rho_d=0.3:0.2:0.1,rho_s=0.4,f=40").unwrap();
    let s = synthesize(
        &truth,
        &SynthConfig {
            samples: 3000,
            ..SynthConfig::default()
        },
    )
    .unwrap();
    let mut csv = String::from("theta_i,phi_i,theta_v,phi_v,r,g,b\n");
    for k in 0..s.len() {
        csv += &format!(
            "{},{},{},{},{},{},{}\n",
            s.theta_i()[k],
            s.phi_i()[k],
            s.theta_v()[k],
            s.phi_v()[k],
            s.values(0)[k],
            s.values(1)[k],
            s.values(2)[k]
        );
    }
    let data = write(dir.path(), "d.csv", &csv);
    let o = run(&["fit", &data, "--model", "phong", "--json"]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let report = write(
        dir.path(),
        "fit.json",
        &String::from_utf8(o.stdout).unwrap(),
    );
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    let rows = v["albedo"]["rows"].as_array().unwrap();
    let angles: Vec<f64> = rows
        .iter()
        .map(|r| r["theta_deg"].as_f64().unwrap())
        .collect();
    assert_eq!(angles, [0.0, 30.0, 60.0, 80.0]);
    // the fit recovers the truth, whose albedo at 0° is ρd + ρs
    for (c, rho_d) in [0.3, 0.2, 0.1].into_iter().enumerate() {
        let a = rows[0]["albedo"][c].as_f64().unwrap();
        assert!((a - (rho_d + 0.4)).abs() < 1e-6, "{a}");
    }
    // eval --material on the report = eval --model with the fitted values
    let q = write(
        dir.path(),
        "q.csv",
        "theta_i,phi_i,theta_v,phi_v\n0.3,0,0.3,3.1\n1.0,0.5,0.2,2\n",
    );
    let a = run(&["eval", "--material", &report, &q]);
    assert_eq!(
        a.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&a.stderr)
    );
    let fitted: Material = serde_json::from_value(v["material"].clone()).unwrap();
    let text = String::from_utf8(a.stdout).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("theta_i,phi_i,theta_v,phi_v,r,g,b"));
    for (line, (ti, pi, tv, pv)) in lines.zip([(0.3, 0.0, 0.3, 3.1), (1.0, 0.5, 0.2, 2.0)]) {
        let cells: Vec<f64> = line.split(',').map(|c| c.parse().unwrap()).collect();
        for (c, l) in brdfkit::spectrum::RGB_WAVELENGTHS_NM
            .into_iter()
            .enumerate()
        {
            assert_eq!(cells[4 + c], fitted.eval(l, pi, ti, pv, tv));
        }
    }
    // the same as --model with the material's own parameters
    let m = write(dir.path(), "m.json", RAW);
    let b = run(&["eval", "--material", &m, &q]);
    let c = run(&[
        "eval",
        "--model",
        "phong",
        "--params",
        "rho_d=0.5:0.2:0.1,rho_s=0.6,f=5,norm=none",
        &q,
    ]);
    assert_eq!(b.status.code(), Some(0));
    assert_eq!(b.stdout, c.stdout);
    // --material with --params or --model is a usage error
    assert_eq!(
        run(&["eval", "--material", &m, "--params", "f=3", &q])
            .status
            .code(),
        Some(2)
    );
    assert_eq!(
        run(&["eval", "--material", &m, "--model", "phong", &q])
            .status
            .code(),
        Some(2)
    );
    let missing = dir.path().join("nope.json");
    assert_eq!(
        run(&["eval", "--material", missing.to_str().unwrap(), &q])
            .status
            .code(),
        Some(1)
    );
}
