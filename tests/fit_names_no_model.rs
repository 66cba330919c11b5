//! The fitter is written once, generic over the models' own descriptions:
//! no line of code in `src/fit/` names a model (comments may). The model
//! names are read off `src/models/`, one file per model, so a new model is
//! covered without editing this test.

use std::fs;
use std::path::Path;

/// `cook_torrance` → `CookTorrance`.
fn type_name(stem: &str) -> String {
    stem.split('_')
        .map(|w| {
            let mut c = w.chars();
            c.next()
                .map(|f| f.to_ascii_uppercase().to_string() + c.as_str())
                .unwrap_or_default()
        })
        .collect()
}

/// The type names of the models in `src/models/` (every file but the
/// module's own and its helpers), and the microfacet distributions.
fn model_names(root: &Path) -> Vec<String> {
    let mut names: Vec<String> = fs::read_dir(root.join("src/models"))
        .expect("src/models is readable")
        .map(|e| e.expect("a directory entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "rs"))
        .filter_map(|p| p.file_stem().map(|s| s.to_string_lossy().into_owned()))
        .filter(|s| !["mod", "params", "sum"].contains(&s.as_str()))
        .map(|s| type_name(&s))
        .collect();
    names.extend(["Beckmann".to_string(), "Ggx".to_string()]);
    names
}

#[test]
fn the_fitter_names_no_model_outside_comments() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let names = model_names(root);
    assert!(
        names.iter().any(|n| n == "Phong") && names.iter().any(|n| n == "CookTorrance"),
        "the model files were not found: {names:?}"
    );
    let mut files = 0;
    for entry in fs::read_dir(root.join("src/fit")).expect("src/fit is readable") {
        let path = entry.expect("a directory entry").path();
        if path.extension().is_none_or(|x| x != "rs") {
            continue;
        }
        files += 1;
        let text = fs::read_to_string(&path).expect("a source file");
        for (i, line) in text.lines().enumerate() {
            let code = line.split("//").next().unwrap_or("");
            for n in &names {
                assert!(
                    !code.contains(n.as_str()),
                    "{}:{}: names the model {n}: {line}",
                    path.display(),
                    i + 1
                );
            }
        }
    }
    assert!(files > 5, "only {files} files read in src/fit");
}

#[test]
fn type_names_follow_the_file_names() {
    assert_eq!(type_name("cook_torrance"), "CookTorrance");
    assert_eq!(type_name("phong"), "Phong");
}
