//! Workspace automation, run as `cargo xtask <task>` (alias in `.cargo/config.toml`).
//!
//! - `cargo xtask ci`: the exact list of checks `.ci/run` runs: rustfmt, clippy with
//!   `-D warnings`, the README's test command (`cargo test --workspace`), and the docs
//!   with `-D warnings`. One list, so local and CI checks cannot drift.
//! - `cargo xtask verify [CASE|PREFIX…] [--quick]`: every verification case (or the named
//!   ones) in release mode; one JSON record per case in `target/verify/`, and
//!   `docs/verification.md` refreshed.
//! - `cargo xtask bench [CASE|PREFIX…] [--threads 1,2] [--no-peers]`: the same for the
//!   benchmarks, `target/bench/` and `docs/benchmarks.md`.
//! - `--render-only` with either: run nothing, re-render the table from the records
//!   already present.
//!
//! The cases themselves live in the `tests` crate (`tests/src/registry.rs`); this
//! binary only orders cargo about, so it builds with no dependencies.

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
    ("tests", &["test", "--workspace"], &[]),
    (
        "docs",
        &["doc", "--workspace", "--no-deps"],
        &[("RUSTDOCFLAGS", "-D warnings")],
    ),
];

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

const USAGE: &str = "usage: cargo xtask <ci | verify [CASE…] [--quick] [--render-only] | bench [CASE…] [--threads 1,2] [--no-peers] [--render-only]>";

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
    for (label, args, env) in CI_STEPS {
        eprintln!("==> {label}: cargo {}", args.join(" "));
        let mut cmd = cargo();
        cmd.current_dir(root).args(*args);
        for (k, v) in *env {
            cmd.env(k, v);
        }
        run(cmd, label)?;
    }
    eprintln!("==> all checks passed");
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
