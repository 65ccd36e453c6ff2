//! Tidy checks of the workspace's own conventions (docs/architecture.md, "Workspace
//! rules"), run as ordinary tests so that a new crate cannot drift from them.

use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_path_buf()
}

fn crate_dirs() -> Vec<PathBuf> {
    let mut dirs: Vec<PathBuf> = std::fs::read_dir(root().join("crates"))
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.join("Cargo.toml").exists())
        .collect();
    dirs.sort();
    dirs
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).into_iter().flatten().flatten() {
        let p = e.path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

#[test]
fn every_crate_has_a_readme_workspace_lints_and_inherited_package_fields() {
    for dir in crate_dirs() {
        let name = dir.file_name().unwrap().to_string_lossy().to_string();
        let manifest = std::fs::read_to_string(dir.join("Cargo.toml")).unwrap();
        assert!(
            manifest.contains(&format!("name = \"{name}\"")),
            "{name}: directory name = crate name"
        );
        assert!(
            manifest.contains("[lints]\nworkspace = true"),
            "{name}: needs [lints] workspace = true"
        );
        for field in [
            "edition.workspace = true",
            "license.workspace = true",
            "rust-version.workspace = true",
        ] {
            assert!(manifest.contains(field), "{name}: needs {field}");
        }
        assert!(dir.join("README.md").exists(), "{name}: needs a README.md");
    }
}

#[test]
fn every_library_takes_its_crate_docs_from_its_readme() {
    for dir in crate_dirs() {
        let lib = dir.join("src/lib.rs");
        if !lib.exists() {
            continue; // binaries document themselves in main.rs
        }
        let text = std::fs::read_to_string(&lib).unwrap();
        assert!(
            text.contains("#![doc = include_str!(\"../README.md\")]"),
            "{}: lib.rs must include its README as crate docs",
            dir.display()
        );
    }
}

#[test]
fn no_unseeded_or_unportable_randomness_and_no_unfinished_markers() {
    // Forbidden in library and binary sources: generators that are not reproducible
    // across platforms or runs, and markers of unfinished work.
    let forbidden = [
        "thread_rng",
        "StdRng",
        "rand::rng()",
        "todo!(",
        "unimplemented!(",
    ];
    let mut files = Vec::new();
    for dir in crate_dirs() {
        rust_files(&dir.join("src"), &mut files);
    }
    for f in files {
        let text = std::fs::read_to_string(&f).unwrap();
        for bad in forbidden {
            assert!(!text.contains(bad), "{} uses `{bad}`", f.display());
        }
    }
}
