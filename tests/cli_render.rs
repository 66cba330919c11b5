//! `brdfkit render` end to end.
#![cfg(feature = "cli")]

use brdfkit::render::Image;
use std::path::Path;
use std::process::{Command, Output};

fn brdfkit(args: &[&str], cwd: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_brdfkit"))
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("run brdfkit")
}

fn png_size(p: &Path) -> (u32, u32) {
    let r = png::Decoder::new(std::fs::File::open(p).unwrap())
        .read_info()
        .unwrap();
    (r.info().width, r.info().height)
}

const PHONG: &str =
    r#"{"model": "phong", "params": {"rho_d": [0.5, 0.1, 0.1], "rho_s": 0.4, "f": 60}}"#;

#[test]
fn help_has_an_example() {
    let dir = tempfile::tempdir().unwrap();
    let o = brdfkit(&["render", "--help"], dir.path());
    assert_eq!(o.status.code(), Some(0));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("Examples:") && out.contains("brdfkit render --seed-figures -o"));
    assert!(out.contains("--material") && out.contains("--size") && out.contains("--force"));
}

#[test]
fn seed_figures_writes_at_least_five_png_and_exr() {
    let dir = tempfile::tempdir().unwrap();
    let o = brdfkit(
        &["render", "--seed-figures", "-o", "figs", "--size", "24"],
        dir.path(),
    );
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let figs = dir.path().join("figs");
    let mut pngs = 0;
    let mut exrs = 0;
    for e in std::fs::read_dir(&figs).unwrap() {
        let p = e.unwrap().path();
        match p.extension().and_then(|e| e.to_str()) {
            Some("png") => {
                let (w, h) = png_size(&p);
                assert!(w >= 5 * 24 && h >= 24, "{}: {w}×{h}", p.display());
                pngs += 1;
                let exr = p.with_extension("exr");
                let img = Image::read_exr(&exr).unwrap();
                assert_eq!((img.width() as u32, img.height() as u32), (w, h));
                assert!(img.all_finite());
                exrs += 1;
            }
            Some("exr") => {}
            _ => panic!("unexpected file {}", p.display()),
        }
    }
    assert!(pngs >= 5 && exrs == pngs, "{pngs} PNG, {exrs} EXR");
    // The ambient row is flat discs on black: its EXR has few distinct values.
    let amb = Image::read_exr(&figs.join("seed_1_ambient.exr")).unwrap();
    let mut distinct: Vec<[u32; 3]> = Vec::new();
    for y in 2..26 {
        for x in 0..amb.width() {
            let p = amb.get(x, y).unwrap().map(f32::to_bits);
            if !distinct.contains(&p) {
                distinct.push(p);
            }
        }
    }
    assert_eq!(distinct.len(), 6, "black and five ambient levels");
    // Again: refused (exit 1), then forced.
    let o = brdfkit(
        &["render", "--seed-figures", "-o", "figs", "--size", "24"],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(1));
    let o = brdfkit(
        &[
            "render",
            "--seed-figures",
            "-o",
            "figs",
            "--size",
            "16",
            "--force",
        ],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(0));
}

#[test]
fn material_renders_png_and_exr() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("m.json"), PHONG).unwrap();
    let o = brdfkit(
        &[
            "render",
            "--material",
            "m.json",
            "-o",
            "out.png",
            "--size",
            "40",
        ],
        dir.path(),
    );
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert_eq!(png_size(&dir.path().join("out.png")), (40, 40));
    let img = Image::read_exr(&dir.path().join("out.exr")).unwrap();
    assert_eq!((img.width(), img.height()), (40, 40));
    assert!(img.all_finite());
    let c = img.get(20, 20).unwrap();
    assert!(c[0] > c[1] && c[1] > 0.0, "reddish: {c:?}");
    assert_eq!(img.get(0, 0).unwrap(), [0.0; 3]);
    // `-o name` without extension, and the output of `fit --json` as input.
    let report = format!(r#"{{"model": "phong", "solver": "brent", "material": {PHONG}}}"#);
    std::fs::write(dir.path().join("fit.json"), report).unwrap();
    let o = brdfkit(
        &[
            "render",
            "--material",
            "fit.json",
            "-o",
            "fitted",
            "--size",
            "16",
        ],
        dir.path(),
    );
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert_eq!(png_size(&dir.path().join("fitted.png")), (16, 16));
    assert!(dir.path().join("fitted.exr").exists());
}

#[test]
fn existing_output_is_kept_without_force() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("m.json"), PHONG).unwrap();
    std::fs::write(dir.path().join("out.png"), b"precious").unwrap();
    let o = brdfkit(
        &[
            "render",
            "--material",
            "m.json",
            "-o",
            "out.png",
            "--size",
            "8",
        ],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("exists"));
    assert_eq!(
        std::fs::read(dir.path().join("out.png")).unwrap(),
        b"precious"
    );
    assert!(!dir.path().join("out.exr").exists(), "nothing written");
    let o = brdfkit(
        &[
            "render",
            "--material",
            "m.json",
            "-o",
            "out.png",
            "--size",
            "8",
            "--force",
        ],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(0));
    assert_eq!(png_size(&dir.path().join("out.png")), (8, 8));
}

#[test]
fn usage_errors_exit_2_and_runtime_errors_exit_1() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("m.json"), PHONG).unwrap();
    std::fs::write(
        dir.path().join("bad.json"),
        r#"{"model": "phong", "params": {"f": 0.1}}"#,
    )
    .unwrap();
    for args in [
        &["render"][..],
        &["render", "-o", "x.png"],
        &["render", "--material", "m.json"],
        &[
            "render",
            "--material",
            "m.json",
            "--seed-figures",
            "-o",
            "x",
        ],
        &["render", "--material", "m.json", "-o", "x.jpg"],
        &[
            "render",
            "--material",
            "m.json",
            "-o",
            "x.png",
            "--size",
            "0",
        ],
        &[
            "render",
            "--material",
            "m.json",
            "-o",
            "x.png",
            "--size",
            "many",
        ],
        &["render", "--bogus"],
    ] {
        let o = brdfkit(args, dir.path());
        assert_eq!(
            o.status.code(),
            Some(2),
            "{args:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
    for args in [
        &["render", "--material", "missing.json", "-o", "x.png"][..],
        &["render", "--material", "bad.json", "-o", "x.png"],
    ] {
        let o = brdfkit(args, dir.path());
        assert_eq!(o.status.code(), Some(1), "{args:?}");
        assert!(!dir.path().join("x.png").exists());
    }
}
