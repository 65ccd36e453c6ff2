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

/// `unsafe` appears in one file only: the fuzz harness's allocator, which forwards to
/// the system allocator (the workspace forbids `unsafe_code`; `tests` denies it and that
/// module allows it).
#[test]
fn unsafe_code_is_only_in_the_fuzz_allocator() {
    let mut files = Vec::new();
    for dir in ["crates", "tests", "xtask", "fuzz/fuzz_targets"] {
        rust_files(&root().join(dir), &mut files);
    }
    let allowed = root().join("tests/src/fuzz/alloc.rs");
    assert!(
        files.contains(&allowed),
        "the allocator moved: update this test"
    );
    let offenders: Vec<String> = files
        .iter()
        .filter(|p| **p != allowed && !p.ends_with("tidy.rs"))
        .filter(|p| {
            let text = std::fs::read_to_string(p).unwrap();
            text.lines()
                .map(|l| l.split("//").next().unwrap_or(""))
                .any(|code| {
                    code.contains("unsafe ")
                        || code.contains("unsafe{")
                        || code.contains("unsafe_code")
                })
        })
        .map(|p| p.display().to_string())
        .collect();
    assert!(
        offenders.is_empty(),
        "unsafe outside the fuzz allocator: {offenders:?}"
    );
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

#[test]
fn every_library_is_ready_to_publish_with_its_docs_rs_page() {
    for dir in crate_dirs() {
        if !dir.join("src/lib.rs").exists() {
            continue;
        }
        let name = dir.file_name().unwrap().to_string_lossy().to_string();
        let manifest = std::fs::read_to_string(dir.join("Cargo.toml")).unwrap();
        for field in [
            "description = \"",
            "readme = \"README.md\"",
            "keywords = [",
            "categories = [",
            "authors.workspace = true",
            "[package.metadata.docs.rs]",
            "\"--html-in-header\", \"katex-header.html\"",
        ] {
            assert!(manifest.contains(field), "{name}: Cargo.toml needs {field}");
        }
        assert!(
            manifest.contains(&format!("documentation = \"https://docs.rs/{name}\"")),
            "{name}: documentation = \"https://docs.rs/{name}\""
        );
        assert!(
            !manifest.contains("publish = false"),
            "{name}: a library is published"
        );
        // crates.io: at most five keywords
        let keywords = manifest
            .lines()
            .find(|l| l.starts_with("keywords = ["))
            .unwrap();
        assert!(
            keywords.matches('"').count() <= 10,
            "{name}: more than 5 keywords"
        );
        // docs.rs reads the header from the package, the local build from the same file
        let header = std::fs::read_to_string(dir.join("katex-header.html"))
            .unwrap_or_else(|_| panic!("{name}: needs katex-header.html (a link to assets/katex)"));
        let bundled =
            std::fs::read_to_string(root().join("assets/katex/katex-header.html")).unwrap();
        assert_eq!(
            header, bundled,
            "{name}: katex-header.html differs from the bundled one"
        );
        let lib = std::fs::read_to_string(dir.join("src/lib.rs")).unwrap();
        assert!(
            lib.contains("#![doc = include_str!(\"../katex-header.html\")]"),
            "{name}: lib.rs must include the KaTeX loader after its README"
        );
        for licence in ["LICENSE-MIT", "LICENSE-APACHE"] {
            assert!(
                dir.join(licence).is_file(),
                "{name}: packages need {licence}"
            );
        }
        let examples = std::fs::read_dir(dir.join("examples"))
            .map(|d| {
                d.flatten()
                    .filter(|e| e.path().extension().is_some_and(|x| x == "rs"))
                    .count()
            })
            .unwrap_or(0);
        assert!(
            examples > 0,
            "{name}: needs an example program under examples/"
        );
    }
    for tool in ["tests", "xtask"] {
        let manifest = std::fs::read_to_string(root().join(tool).join("Cargo.toml")).unwrap();
        assert!(
            manifest.contains("publish = false"),
            "{tool} must not be published"
        );
    }
}
