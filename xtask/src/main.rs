//! Workspace automation, run as `cargo xtask <task>` (alias in `.cargo/config.toml`).
//!
//! - `cargo xtask ci`: the exact list of checks `.ci/run` runs: rustfmt, clippy with
//!   `-D warnings`, the docs with `-D warnings`, the public-API snapshot, the README's
//!   test command (`cargo test --workspace`), `cargo package` and `cargo publish
//!   --dry-run` of every publishable crate. One list, so local and CI checks cannot drift.
//! - `cargo xtask verify [CASE|PREFIX…] [--quick]`: every verification case (or the named
//!   ones) in release mode; one JSON record per case in `target/verify/`, and
//!   `docs/verification.md` refreshed.
//! - `cargo xtask bench [CASE|PREFIX…] [--threads 1,2] [--no-peers]`: the same for the
//!   benchmarks, `target/bench/` and `docs/benchmarks.md`.
//! - `cargo xtask doc [CARGO DOC ARGS…]`: `cargo doc` with the given arguments, then
//!   the KaTeX bundle (`assets/katex`) copied to `<target>/doc/katex/`, where the pages'
//!   loader finds it with no network whatever the target directory; `--open` opens the
//!   docs after the copy.
//! - `cargo xtask api [--bless]`: the docs built, then the public items of every library
//!   crate compared with the snapshot `docs/api/<crate>.txt` (`--bless` rewrites it);
//!   see `api.rs`.
//! - `--render-only` with either: run nothing, re-render the table from the records
//!   already present.
//!
//! The cases themselves live in the `tests` crate (`tests/src/registry.rs`); this
//! binary only orders cargo about, so it builds with no dependencies.

mod api;

use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

/// One check: a label, the cargo arguments, extra environment variables.
type Step = (
    &'static str,
    &'static [&'static str],
    &'static [(&'static str, &'static str)],
);

/// The checks of `cargo xtask ci` and `.ci/run`, in order.
const CI_STEPS: &[Step] = &[
    ("format", &["fmt", "--all", "--check"], &[]),
    (
        "clippy",
        &[
            "clippy",
            "--workspace",
            "--all-targets",
            "--",
            "-D",
            "warnings",
        ],
        &[],
    ),
    // The docs right after clippy, before any pruning: rustdoc reads the dependencies'
    // metadata that clippy's check build has just made (in a fresh target directory:
    // 132 s after clippy; the docs step of a CI run that had pruned clippy's outputs
    // first took 292 s).
    (
        "docs",
        &["doc", "--workspace", "--no-deps"],
        &[("RUSTDOCFLAGS", DOC_FLAGS)],
    ),
    ("tests", &["test", "--workspace"], &[]),
    // Every publishable crate packaged and built from its .crate alone, siblings resolved
    // from the packages made in the same run (cargo's local overlay of the workspace),
    // then the publish itself rehearsed in dependency order, without building the same
    // .crate files a second time (`--no-verify`: the package step just built each one
    // from its archive; building them again was about half of the two steps' nine minutes in CI). `--allow-dirty`:
    // the checks run on work in progress too; the published state is what is committed.
    (
        "package",
        &[
            "package",
            "--workspace",
            "--exclude",
            "tests",
            "--exclude",
            "xtask",
            "--allow-dirty",
        ],
        PACKAGE_ENV,
    ),
    (
        "publish dry run",
        &[
            "publish",
            "--dry-run",
            "--no-verify",
            "--workspace",
            "--exclude",
            "tests",
            "--exclude",
            "xtask",
            "--allow-dirty",
        ],
        PACKAGE_ENV,
    ),
];

/// The verification builds of `cargo package` use the default dev profile (a package
/// carries no workspace profiles), so they rebuild every dependency once; without debug
/// info that costs less time and disk, and checks the same thing.
const PACKAGE_ENV: &[(&str, &str)] = &[("CARGO_PROFILE_DEV_DEBUG", "0")];

/// The rustdoc flags of the `docs` step (and of `cargo xtask api`, which reuses its pages).
const DOC_FLAGS: &str = "-D warnings";

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some((task, rest)) = args.split_first() else {
        eprintln!("{USAGE}");
        return ExitCode::from(2);
    };
    let root = workspace_root();
    let status = match task.as_str() {
        "ci" => ci(&root),
        "verify" => cases(&root, "verify", rest),
        "bench" => cases(&root, "bench", rest),
        "doc" => doc(&root, rest),
        "api" => api(&root, rest),
        "-h" | "--help" | "help" => {
            println!("{USAGE}");
            Ok(())
        }
        other => {
            eprintln!("error: unknown task '{other}'\n{USAGE}");
            return ExitCode::from(2);
        }
    };
    match status {
        Ok(()) => ExitCode::SUCCESS,
        Err(code) => ExitCode::from(code),
    }
}

const USAGE: &str = "usage: cargo xtask <ci | api [--bless] | doc [CARGO DOC ARGS…] | verify [CASE…] [--quick] [--render-only] | bench [CASE…] [--threads 1,2] [--no-peers] [--render-only]>";

fn workspace_root() -> PathBuf {
    // xtask/ sits directly under the workspace root.
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_else(|| PathBuf::from("."))
}

fn cargo() -> Command {
    Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".to_owned()))
}

fn ci(root: &Path) -> Result<(), u8> {
    let target = target_dir(root);
    let prune = on_ci_machine();
    for (label, args, env) in CI_STEPS {
        eprintln!("==> {label}: cargo {}", args.join(" "));
        eprintln!("    {}", disk_report(&target));
        let mut cmd = cargo();
        cmd.current_dir(root).args(*args);
        for (k, v) in *env {
            cmd.env(k, v);
        }
        if *label == "package" {
            clear_stale_overlay_sources(root);
        }
        run(cmd, label)?;
        if *label == "docs" {
            // reads the pages the docs step has just built
            eprintln!(
                "==> api: public items against docs/api/ (refresh: {})",
                api::BLESS
            );
            api(root, &[])?;
        }
        if prune && PRUNED_AFTER.contains(label) {
            prune_build_outputs(&target, label);
        }
    }
    eprintln!("    {}", disk_report(&target));
    eprintln!("==> all checks passed");
    Ok(())
}

/// The steps after which `.ci/run` deletes the build outputs in `<target>/debug`: no
/// later step reuses them. Clippy's check build is kept for the docs step, which reuses
/// its dependencies' metadata; the test build (the test profile) and the docs' and
/// clippy's outputs are each needed by no later step, and `cargo package` verifies every
/// crate from its archive with a fresh dependency build of its own. Kept, they add up: a
/// full CI run grew the target directory to 3.3 GB (1.7 GB after the tests, 3.3 GB after
/// the package step), more than the CI machine had free once (`No space left on device`
/// in the package step). Pruned, the largest step sets the peak: 1.95 GB, the test
/// build. `<target>/doc` (read by the API check) and `<target>/package` (read by the
/// publish rehearsal) stay.
const PRUNED_AFTER: &[&str] = &["docs", "tests"];

/// True on the CI machine (`CI` set to anything but `false` or empty, as `.ci/run` is
/// invoked): only there are build outputs pruned between steps. A developer's local
/// `cargo xtask ci` keeps them, so that a second run is fast.
fn on_ci_machine() -> bool {
    std::env::var("CI").is_ok_and(|v| !v.is_empty() && v != "false" && v != "0")
}

/// Deletes `<target>/debug` after the step `label` (see [`PRUNED_AFTER`]) and says how
/// much it freed. The running xtask binary lives there too: Linux keeps a running
/// file's inode until it exits, and no later step starts it again.
fn prune_build_outputs(target: &Path, label: &str) {
    let debug = target.join("debug");
    let bytes = tree_bytes(&debug);
    match std::fs::remove_dir_all(&debug) {
        Ok(()) => eprintln!(
            "    pruned {} after {label}: {:.2} GB",
            debug.display(),
            bytes as f64 / 1e9
        ),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
        Err(e) => eprintln!("    warning: could not prune {}: {e}", debug.display()),
    }
}

/// Bytes of the regular files under `dir` (symbolic links not followed), 0 when absent.
fn tree_bytes(dir: &Path) -> u64 {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return 0;
    };
    entries
        .filter_map(Result::ok)
        .map(|e| match e.path().symlink_metadata() {
            Ok(m) if m.is_dir() => tree_bytes(&e.path()),
            Ok(m) if m.is_file() => m.len(),
            _ => 0,
        })
        .sum()
}

/// One line for the log: the target directory's size and the free space of its file
/// system (from `df -Pk`, when there is a `df`), so that a full disk shows in the log
/// of the step it stops.
fn disk_report(target: &Path) -> String {
    let used = tree_bytes(target) as f64 / 1e9;
    let probe = if target.exists() {
        target
    } else {
        target.parent().unwrap_or(target)
    };
    let free = Command::new("df")
        .arg("-Pk")
        .arg(probe)
        .output()
        .ok()
        .and_then(|o| String::from_utf8(o.stdout).ok())
        .and_then(|text| df_available_kib(&text))
        .map_or_else(
            || "free space unknown".to_owned(),
            |kib| format!("{:.2} GB free", kib as f64 * 1024.0 / 1e9),
        );
    format!("disk: target {used:.2} GB, {free}")
}

/// The `Available` column (KiB) of the last line of `df -Pk` output.
fn df_available_kib(text: &str) -> Option<u64> {
    text.lines().nth(1)?.split_whitespace().nth(3)?.parse().ok()
}

/// Removes cargo's unpacked copies of the workspace's own crates from earlier package runs.
///
/// `cargo package --workspace` verifies each crate against its siblings through a local
/// registry (`<target>/package/tmp-registry`) overlaid on crates.io. Cargo unpacks that
/// registry's `.crate` files into `$CARGO_HOME/registry/src/-<hash of its path>/` and
/// reuses an unpacked directory that already exists, without comparing it with the new
/// archive. A second checkout at the same path (a CI machine that keeps its cargo home)
/// therefore verifies a crate against the siblings of an *earlier* commit and fails on
/// any API added since (it did: `ClumpShape::scaled`, missing from a stale dem-core).
/// Local registries are the `registry/src` directories whose host part is empty (their
/// names start with `-`); inside them only `<member>-<version>` directories named after
/// a workspace crate are removed, and cargo unpacks them afresh from the new archives.
fn clear_stale_overlay_sources(root: &Path) {
    let cargo_home = std::env::var_os("CARGO_HOME")
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".cargo")));
    let members: Vec<String> = match std::fs::read_dir(root.join("crates")) {
        Ok(entries) => entries
            .filter_map(Result::ok)
            .filter_map(|e| e.file_name().into_string().ok())
            .collect(),
        Err(_) => return,
    };
    if let Some(home) = cargo_home {
        for removed in remove_unpacked_members(&home, &members) {
            eprintln!("    removed stale {}", removed.display());
        }
    }
}

/// The work of [`clear_stale_overlay_sources`] under one cargo home: removes
/// `registry/src/-*/<member>-<version>` for every name in `members` and returns the
/// directories removed. Registries with a host (`index.crates.io-…`) and other crates
/// are left alone.
fn remove_unpacked_members(cargo_home: &Path, members: &[String]) -> Vec<PathBuf> {
    let mut removed = Vec::new();
    let Ok(sources) = std::fs::read_dir(cargo_home.join("registry").join("src")) else {
        return removed;
    };
    for source in sources.filter_map(Result::ok) {
        if !source.file_name().to_string_lossy().starts_with('-') {
            continue;
        }
        let Ok(unpacked) = std::fs::read_dir(source.path()) else {
            continue;
        };
        for dir in unpacked.filter_map(Result::ok) {
            let name = dir.file_name().to_string_lossy().into_owned();
            let ours = members.iter().any(|m| {
                name.strip_prefix(m.as_str())
                    .and_then(|rest| rest.strip_prefix('-'))
                    .is_some_and(|v| v.starts_with(|c: char| c.is_ascii_digit()))
            });
            if ours && std::fs::remove_dir_all(dir.path()).is_ok() {
                removed.push(dir.path());
            }
        }
    }
    removed
}

/// `cargo doc ARGS`, then the KaTeX bundle copied next to the pages (see
/// `assets/katex/README.md`), then `--open` if asked.
fn doc(root: &Path, rest: &[String]) -> Result<(), u8> {
    let open = rest.iter().any(|a| a == "--open");
    let args: Vec<&String> = rest.iter().filter(|a| *a != "--open").collect();
    let mut cmd = cargo();
    cmd.current_dir(root).arg("doc").args(&args);
    run(cmd, "doc")?;
    let dest = target_dir(root).join("doc").join("katex");
    if let Err(e) = copy_dir(&root.join("assets").join("katex"), &dest) {
        eprintln!("error: cannot copy KaTeX to {}: {e}", dest.display());
        return Err(1);
    }
    eprintln!("==> KaTeX copied to {}", dest.display());
    if open {
        let mut cmd = cargo();
        cmd.current_dir(root).arg("doc").args(&args).arg("--open");
        run(cmd, "doc --open")?;
    }
    Ok(())
}

/// The target directory cargo uses: `CARGO_TARGET_DIR` or `<root>/target`.
fn target_dir(root: &Path) -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .map(|t| if t.is_absolute() { t } else { root.join(t) })
        .unwrap_or_else(|| root.join("target"))
}

/// Builds the docs as the `docs` step of CI does (a no-op right after it), then checks
/// or, with `--bless`, rewrites every library crate's API snapshot.
fn api(root: &Path, rest: &[String]) -> Result<(), u8> {
    let bless = rest.iter().any(|a| a == "--bless");
    let mut cmd = cargo();
    cmd.current_dir(root)
        .args(["doc", "--workspace", "--no-deps"])
        .env("RUSTDOCFLAGS", DOC_FLAGS);
    run(cmd, "api docs")?;
    let doc_root = target_dir(root).join("doc");
    let crates = api::library_crates(root).map_err(|e| {
        eprintln!("error: {e}");
        1u8
    })?;
    let dir = root.join("docs").join("api");
    let mut failed = Vec::new();
    for krate in &crates {
        let now = api::snapshot(&doc_root, krate).map_err(|e| {
            eprintln!("error: {e}");
            1u8
        })?;
        let file = dir.join(format!("{krate}.txt"));
        if bless {
            if let Err(e) = std::fs::create_dir_all(&dir).and_then(|()| std::fs::write(&file, &now))
            {
                eprintln!("error: cannot write {}: {e}", file.display());
                return Err(1);
            }
            eprintln!("==> wrote {}", file.display());
            continue;
        }
        match std::fs::read_to_string(&file) {
            Ok(old) if old == now => eprintln!("==> public API of {krate}: unchanged"),
            Ok(old) => {
                eprintln!(
                    "error: the public API of {krate} differs from docs/api/{krate}.txt at {}",
                    api::first_difference(&old, &now)
                );
                failed.push(krate.clone());
            }
            Err(_) => {
                eprintln!("error: no API snapshot docs/api/{krate}.txt for {krate}");
                failed.push(krate.clone());
            }
        }
    }
    if failed.is_empty() {
        return Ok(());
    }
    eprintln!(
        "error: public API changed in {}. If the change is intended, run `{}` and commit \
         docs/api/ (the diff is the API change to review).",
        failed.join(", "),
        api::BLESS
    );
    Err(1)
}

/// Copies the files under `from` to `to`, creating directories as needed.
fn copy_dir(from: &Path, to: &Path) -> std::io::Result<()> {
    std::fs::create_dir_all(to)?;
    for entry in std::fs::read_dir(from)? {
        let entry = entry?;
        let dest = to.join(entry.file_name());
        if entry.file_type()?.is_dir() {
            copy_dir(&entry.path(), &dest)?;
        } else {
            std::fs::copy(entry.path(), dest)?;
        }
    }
    Ok(())
}

fn cases(root: &Path, kind: &str, rest: &[String]) -> Result<(), u8> {
    let (out, table) = match kind {
        "verify" => ("target/verify", "docs/verification.md"),
        _ => ("target/bench", "docs/benchmarks.md"),
    };
    let shown = if rest.is_empty() {
        format!("cargo xtask {kind}")
    } else {
        format!("cargo xtask {kind} {}", rest.join(" "))
    };
    let mut cmd = cargo();
    cmd.current_dir(root)
        .args([
            "run",
            "--quiet",
            "--release",
            "-p",
            "tests",
            "--bin",
            kind,
            "--",
        ])
        .arg("--out")
        .arg(root.join(out))
        .arg("--table")
        .arg(root.join(table))
        .arg("--command")
        .arg(shown)
        .args(rest);
    run(cmd, kind)
}

fn run(mut cmd: Command, label: &str) -> Result<(), u8> {
    match cmd.status() {
        Ok(s) if s.success() => Ok(()),
        Ok(s) => {
            eprintln!("error: {label} failed ({s})");
            Err(s.code().and_then(|c| u8::try_from(c).ok()).unwrap_or(1))
        }
        Err(e) => {
            eprintln!("error: cannot start cargo for {label}: {e}");
            Err(1)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{CI_STEPS, PRUNED_AFTER, df_available_kib, remove_unpacked_members, tree_bytes};
    use std::path::PathBuf;

    /// Every pruned step is a step, and nothing is pruned between clippy and the docs,
    /// which reuse clippy's dependency metadata.
    #[test]
    fn pruning_names_steps_and_keeps_clippy_for_the_docs() {
        let labels: Vec<&str> = CI_STEPS.iter().map(|s| s.0).collect();
        for p in PRUNED_AFTER {
            assert!(labels.contains(p), "{p} is not a CI step");
        }
        let clippy = labels.iter().position(|l| *l == "clippy").unwrap();
        let docs = labels.iter().position(|l| *l == "docs").unwrap();
        assert!(clippy < docs);
        for l in &labels[clippy..docs] {
            assert!(!PRUNED_AFTER.contains(l), "{l} is pruned before the docs");
        }
    }

    /// POSIX `df -Pk` output: the fourth field of the second line, in KiB.
    #[test]
    fn df_output_gives_the_available_kib() {
        let text = "Filesystem     1024-blocks     Used Available Capacity Mounted on\n\
                    /dev/vda         263174212 38000000 57671680      40% /\n";
        assert_eq!(df_available_kib(text), Some(57_671_680));
        assert_eq!(df_available_kib("Filesystem only\n"), None);
        assert_eq!(df_available_kib(""), None);
    }

    /// The bytes of the files of a small tree, nested, counted once each.
    #[test]
    fn tree_bytes_sums_nested_files() {
        let dir = std::env::temp_dir().join(format!("xtask-tree-{}", std::process::id()));
        std::fs::create_dir_all(dir.join("a").join("b")).unwrap();
        std::fs::write(dir.join("x"), [0u8; 100]).unwrap();
        std::fs::write(dir.join("a").join("y"), [0u8; 20]).unwrap();
        std::fs::write(dir.join("a").join("b").join("z"), [0u8; 3]).unwrap();
        assert_eq!(tree_bytes(&dir), 123);
        assert_eq!(tree_bytes(&dir.join("absent")), 0);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// Only the workspace's own crates in local (host-less) registries go; crates.io's
    /// copies, other crates, and a member name that is merely a prefix stay.
    #[test]
    fn stale_overlay_copies_of_members_are_removed_and_nothing_else() {
        let home = std::env::temp_dir().join(format!("xtask-overlay-{}", std::process::id()));
        let src = home.join("registry").join("src");
        let dirs = [
            "-0123abcd/dem-core-0.1.0",
            "-0123abcd/fem-core-0.1.0",
            "-0123abcd/serde-1.0.0",
            "-0123abcd/dem-core-extra-0.1.0",
            "index.crates.io-1949cf8c6b5b557f/dem-core-0.1.0",
        ];
        for d in dirs {
            std::fs::create_dir_all(src.join(d).join("src")).unwrap();
        }
        let members = vec!["dem-core".to_owned(), "fem-core".to_owned()];
        let mut removed = remove_unpacked_members(&home, &members);
        removed.sort();
        let expected: Vec<PathBuf> = ["-0123abcd/dem-core-0.1.0", "-0123abcd/fem-core-0.1.0"]
            .iter()
            .map(|d| src.join(d))
            .collect();
        assert_eq!(removed, expected);
        for kept in &dirs[2..] {
            assert!(src.join(kept).is_dir(), "{kept} must stay");
        }
        std::fs::remove_dir_all(&home).unwrap();
    }
}
