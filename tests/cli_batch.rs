//! End-to-end `brdfkit batch`: the journal's keys and values (against
//! `fit --json` on the same file and an independent SHA-256), a bad input
//! recorded with exit 1, resuming a pre-seeded or interrupted journal,
//! directories and manifests, usage errors.

use std::collections::HashSet;
use std::path::Path;
use std::process::{Command, Output};

fn brdfkit(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_brdfkit"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn synth(dir: &Path, name: &str, params: &str, seed: &str) -> String {
    let out = dir.join(name).to_string_lossy().into_owned();
    let o = brdfkit(&[
        "synth",
        "--model",
        "phong",
        "--params",
        params,
        "--samples",
        "3000",
        "--seed",
        seed,
        "-o",
        &out,
    ]);
    assert!(o.status.success(), "synth: {}", stderr(&o));
    out
}

fn lines(path: &Path) -> Vec<serde_json::Value> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("{e}: {l}")))
        .collect()
}

fn is_failure(v: &serde_json::Value) -> bool {
    v["error"].is_string()
}

/// SHA-256 from coreutils' `sha256sum`, an implementation independent of
/// the crate's (None where the tool is missing).
fn sha256sum(path: &str) -> Option<String> {
    let o = Command::new("sha256sum").arg(path).output().ok()?;
    let s = String::from_utf8(o.stdout).ok()?;
    s.split_whitespace().next().map(str::to_string)
}

#[test]
fn journal_has_the_fit_report_plus_input_keys_and_a_bad_input_is_recorded() {
    let dir = tempfile::tempdir().unwrap();
    let a = synth(dir.path(), "a.csv", "rho_d=0.2,rho_s=0.4,f=30", "1");
    let bad = dir.path().join("bad.csv");
    std::fs::write(&bad, "theta_i,phi_i,theta_v,phi_v,value\n0.1,0,0.2,3,-1\n").unwrap();
    let bad = bad.to_string_lossy().into_owned();
    let out = dir.path().join("r.jsonl");
    let o = brdfkit(&[
        "batch",
        &a,
        &bad,
        "--models",
        "lambert,phong",
        "-o",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(err.contains("2 fit(s) failed"), "{err}");
    assert!(
        err.contains("bad.csv (lambert)") && err.contains("bad.csv (phong)"),
        "{err}"
    );
    assert!(err.contains("negative BRDF value -1"), "{err}");
    let js = lines(&out);
    assert_eq!(js.len(), 4, "{js:?}");
    let fits: Vec<_> = js.iter().filter(|j| !is_failure(j)).collect();
    let fails: Vec<_> = js.iter().filter(|j| is_failure(j)).collect();
    assert_eq!((fits.len(), fails.len()), (2, 2));
    for f in &fails {
        assert_eq!(f["input"], bad.as_str());
        assert_eq!(f["bytes"], 49);
        for k in ["model", "settings", "sha256", "error"] {
            assert!(f.get(k).is_some(), "failure line lacks {k}: {f}");
        }
    }
    let size = std::fs::metadata(&a).unwrap().len();
    for model in ["lambert", "phong"] {
        let j = fits
            .iter()
            .find(|j| j["model"] == model)
            .expect("a fit line per model");
        let o = brdfkit(&["fit", &a, "--model", model, "--json"]);
        assert!(o.status.success(), "{}", stderr(&o));
        let want: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        // Every key of `fit --json`, with the same fitted values.
        for (k, v) in want.as_object().unwrap() {
            assert!(j.get(k).is_some(), "journal line lacks {k}");
            if !["seconds", "trace"].contains(&k.as_str()) {
                assert_eq!(&j[k], v, "{model}: {k} differs from fit --json");
            }
        }
        assert_eq!(j["input"], a.as_str());
        assert_eq!(j["bytes"], size);
        assert!(j["settings"].as_str().unwrap().contains("metric=l2"));
        let h = j["sha256"].as_str().unwrap();
        assert_eq!(h.len(), 64);
        match sha256sum(&a) {
            Some(want) => assert_eq!(h, want),
            None => eprintln!("sha256sum not found: hash not cross-checked"),
        }
    }
}

#[test]
fn rerun_skips_recorded_fits_and_appends_only_the_rest() {
    let dir = tempfile::tempdir().unwrap();
    let a = synth(dir.path(), "a.csv", "rho_d=0.2,rho_s=0.4,f=30", "1");
    let b = synth(dir.path(), "b.csv", "rho_d=0.1,rho_s=0.6,f=80", "2");
    let out = dir.path().join("r.jsonl");
    let out_s = out.to_str().unwrap();
    // Pre-seed: the batch of `a` alone, then a line cut short as by an
    // interruption mid-write.
    let o = brdfkit(&[
        "batch",
        &a,
        "--models",
        "lambert,phong",
        "-o",
        out_s,
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let seeded = std::fs::read_to_string(&out).unwrap();
    assert_eq!(seeded.lines().count(), 2);
    std::fs::write(&out, format!("{seeded}{{\"model\":\"phong\",\"par")).unwrap();
    let o = brdfkit(&["batch", &a, &b, "--models", "lambert,phong", "-o", out_s]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("2 fitted, 2 already recorded, 0 failed"),
        "{}",
        stderr(&o)
    );
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(text.starts_with(&seeded), "recorded lines were rewritten");
    let all: Vec<&str> = text.lines().collect();
    assert_eq!(all.len(), 5, "{text}");
    let new: Vec<serde_json::Value> = all[3..]
        .iter()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert!(new.iter().all(|j| j["input"] == b.as_str()));
    // A third run has nothing to do; a changed setting is a new fit.
    let o = brdfkit(&["batch", &a, &b, "--models", "lambert,phong", "-o", out_s]);
    assert!(
        stderr(&o).contains("0 fitted, 4 already recorded"),
        "{}",
        stderr(&o)
    );
    let o = brdfkit(&[
        "batch",
        &a,
        "--models",
        "phong",
        "--fix",
        "lobe=halfway",
        "-o",
        out_s,
    ]);
    assert!(
        stderr(&o).contains("1 fitted, 0 already recorded"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn an_interrupted_batch_keeps_its_finished_lines_and_the_rerun_completes_it() {
    let dir = tempfile::tempdir().unwrap();
    let files: Vec<String> = (0..12)
        .map(|k| {
            synth(
                dir.path(),
                &format!("t{k:02}.csv"),
                &format!("rho_d=0.2,rho_s=0.5,f={}", 10 + 10 * k),
                &k.to_string(),
            )
        })
        .collect();
    let out = dir.path().join("r.jsonl");
    let mut args = vec!["batch".to_string()];
    args.extend(files.iter().cloned());
    args.extend(
        [
            "--models",
            "lambert,phong,cook-torrance",
            "-o",
            out.to_str().unwrap(),
            "--quiet",
        ]
        .map(String::from),
    );
    let mut child = Command::new(env!("CARGO_BIN_EXE_brdfkit"))
        .args(&args)
        .spawn()
        .unwrap();
    // Kill it (SIGKILL: no handler runs) once some fits are recorded.
    let t0 = std::time::Instant::now();
    while std::fs::read_to_string(&out).map_or(0, |t| t.lines().count()) < 3
        && t0.elapsed().as_secs() < 60
    {
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    let _ = child.kill();
    let _ = child.wait();
    let before = std::fs::read_to_string(&out).unwrap();
    let kept = before
        .lines()
        .filter(|l| serde_json::from_str::<serde_json::Value>(l).is_ok())
        .count();
    assert!(kept >= 3, "{before}");
    let o = brdfkit(&args.iter().map(String::as_str).collect::<Vec<_>>());
    assert!(o.status.success(), "{}", stderr(&o));
    let keys: Vec<(String, String)> = std::fs::read_to_string(&out)
        .unwrap()
        .lines()
        .filter_map(|l| serde_json::from_str::<serde_json::Value>(l).ok())
        .map(|j| {
            (
                j["sha256"].as_str().unwrap().to_string(),
                j["model"].as_str().unwrap().to_string(),
            )
        })
        .collect();
    let distinct: HashSet<_> = keys.iter().cloned().collect();
    assert_eq!(distinct.len(), 36, "every (input, model) once");
    assert_eq!(keys.len(), 36, "no fit done twice");
    eprintln!(
        "interrupted after {kept} lines; the rerun added {}",
        36 - kept
    );
}

#[test]
fn directories_are_searched_recursively_and_manifests_list_paths() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir_all(dir.path().join("d/sub")).unwrap();
    synth(dir.path(), "d/a.csv", "rho_d=0.2,rho_s=0.4,f=30", "1");
    synth(dir.path(), "d/sub/b.csv", "rho_d=0.2,rho_s=0.4,f=40", "2");
    std::fs::write(dir.path().join("d/notes.txt"), "not a table\n").unwrap();
    let c = synth(dir.path(), "c.csv", "rho_d=0.2,rho_s=0.4,f=50", "3");
    std::fs::write(dir.path().join("list.txt"), "# a manifest\n\nc.csv\n").unwrap();
    let out = dir.path().join("r.jsonl");
    let d = dir.path().join("d");
    let manifest = format!("@{}", dir.path().join("list.txt").display());
    let o = brdfkit(&[
        "batch",
        d.to_str().unwrap(),
        &manifest,
        "--models",
        "lambert",
        "-o",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let inputs: Vec<String> = lines(&out)
        .iter()
        .map(|j| j["input"].as_str().unwrap().to_string())
        .collect();
    let mut got = inputs.clone();
    got.sort();
    let mut want = vec![
        d.join("a.csv").display().to_string(),
        d.join("sub/b.csv").display().to_string(),
        c,
    ];
    want.sort();
    assert_eq!(got, want);
}

#[test]
fn bad_settings_are_usage_errors_before_any_input_is_read() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("r.jsonl");
    let o_s = out.to_str().unwrap();
    for (args, needle) in [
        (vec!["--models", "phong,blinn"], "blinn"),
        (vec!["--fix", "q=1"], "q"),
        (vec!["--models", "lambert", "--fix", "f=50"], "f"),
        (vec!["--metric", "l3"], "l3"),
        (vec!["--max-theta", "0"], "max-theta"),
    ] {
        let mut a = vec!["batch", "missing.csv", "-o", o_s];
        a.extend(args.iter());
        let o = brdfkit(&a);
        assert_eq!(o.status.code(), Some(2), "{a:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(needle), "{a:?}: {}", stderr(&o));
        assert!(!out.exists(), "no journal for a usage error");
    }
    // A missing input is a recorded failure, exit 1.
    let o = brdfkit(&[
        "batch",
        "missing.csv",
        "--models",
        "lambert",
        "-o",
        o_s,
        "--quiet",
    ]);
    assert_eq!(o.status.code(), Some(1));
    let js = lines(&out);
    assert_eq!(js.len(), 1);
    assert!(js[0]["error"].as_str().unwrap().contains("missing.csv"));
    assert!(js[0]["sha256"].is_null());
}
