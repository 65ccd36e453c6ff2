//! Fuzz targets: every reader a user can hand input to, as a plain function of bytes.
//!
//! A target is data ([`Target`]: name, function, seed directory). Its function feeds the
//! bytes to the reader and returns a [`Verdict`]: accepted, or refused with the reader's
//! own error message. [`check`] runs a target on one input and turns every broken
//! promise into a [`Finding`]: a panic, work beyond the [`Budget`]'s time for the input's
//! size, a refusal with an empty message, or a property of an accepted input that fails
//! (a scene that does not survive its own TOML, a checkpoint that does not re-encode to
//! the same bytes). Allocation is bounded by the harness: it installs [`BudgetAlloc`]
//! as the global allocator, and [`check`] runs the target on a one-thread rayon pool
//! whose worker may allocate at most the budget's bytes for the input, net (an
//! allocation beyond it fails: a fallible one is refused, an infallible one aborts the
//! run). No other thread is ever refused memory.
//!
//! Two harnesses drive the same functions: `tests/tests/fuzz.rs` (`cargo test`) runs each
//! target over its committed seeds and regressions and a fixed number of seeded
//! mutations ([`mutate`]); `fuzz/` (cargo-fuzz with libFuzzer, outside the workspace)
//! runs them for as long as one asks. Seeds live in `fuzz/seeds/<target>/`, inputs that
//! once failed in `fuzz/regressions/<target>/`; `docs/reliability.md` says what each
//! reader accepts and refuses and what fuzzing found.

mod alloc;
mod checksum;
mod mutate;
mod targets;

pub use alloc::BudgetAlloc;
pub use checksum::{repair_checkpoint, repair_specimen};
pub use mutate::mutate;
pub use targets::{
    ResumeFixture, checkpoint, cli, gmsh_ascii, gmsh_binary, gmsh_binary_input, mortar_params,
    resume_fixture, resume_seeds, run_state, scene, specimen,
};

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// What a reader did with an input.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Verdict {
    /// The input was read (and its properties held).
    Accepted,
    /// The input was refused with this message (the reader's own error, displayed).
    Refused(String),
}

/// A broken promise.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Finding {
    /// The reader panicked, with this message.
    Panic(String),
    /// The reader took longer than the budget allows for an input of this size.
    Slow {
        /// Time taken.
        took: Duration,
        /// Time allowed.
        allowed: Duration,
    },
    /// A refusal whose message is empty: the user is not told what is wrong.
    Unnamed,
    /// An accepted input whose property failed (the target says which).
    Property(String),
}

/// The reader of one target: bytes in, a verdict or a failed property out.
pub type TargetFn = fn(&[u8]) -> Result<Verdict, Finding>;

/// One fuzz target.
#[derive(Debug, Clone, Copy)]
pub struct Target {
    /// Name: also the seed directory and the cargo-fuzz binary.
    pub name: &'static str,
    /// The reader under test.
    pub run: TargetFn,
    /// What it reads, for reports.
    pub reads: &'static str,
}

/// Every target, in the order of `docs/reliability.md`.
pub fn targets() -> Vec<Target> {
    vec![
        Target {
            name: "gmsh_ascii",
            run: gmsh_ascii,
            reads: "fem_core::gmsh::parse on any bytes (MSH 4.1 ASCII, or anything else)",
        },
        Target {
            name: "gmsh_binary",
            run: gmsh_binary,
            reads: "fem_core::gmsh::parse after a binary MSH 4.1 header (little-endian, 8-byte size_t)",
        },
        Target {
            name: "mortar_params",
            run: mortar_params,
            reads: "a mortar-law parameter TOML (PaperLawParams, `ihc mortar --params`), built and evaluated",
        },
        Target {
            name: "scene",
            run: scene,
            reads: "coupling::Scene::from_toml (the `ihc run` scene, with its specimen, pack and mortar tables)",
        },
        Target {
            name: "specimen",
            run: specimen,
            reads: "pavement_gen::io::from_bytes (binary specimen with its JSON header), checksum repaired",
        },
        Target {
            name: "checkpoint",
            run: checkpoint,
            reads: "dem_core::io::checkpoint::from_bytes (binary v2 and JSON v1), checksums and lengths repaired",
        },
        Target {
            name: "run_state",
            run: run_state,
            reads: "coupling::RunState JSON (`ihc run`'s run.json) resumed with a fixed world, three cycles and a record",
        },
        Target {
            name: "cli",
            run: cli,
            reads: "ihc::cli::Cli::try_parse_from on NUL- or newline-separated arguments",
        },
    ]
}

/// The target named `name`.
pub fn target(name: &str) -> Option<Target> {
    targets().into_iter().find(|t| t.name == name)
}

/// Work and memory an input may cost, as an affine function of its length.
#[derive(Debug, Clone, Copy)]
pub struct Budget {
    /// Live heap bytes allowed whatever the input.
    pub fixed_bytes: usize,
    /// Further live heap bytes allowed per input byte.
    pub bytes_per_byte: usize,
    /// Time allowed whatever the input.
    pub fixed_time: Duration,
    /// Further time allowed per input byte.
    pub time_per_byte: Duration,
}

/// The budget of every target. Memory: 32 MiB plus 256 bytes per input byte (a
/// checkpoint's world and a mesh's hash maps hold up to some tens of bytes per byte
/// read, measured in `docs/reliability.md`; 256 leaves room without letting a count
/// read from the file size an allocation). Time: 2 s plus 1 ms per input byte, loose
/// enough for a shared machine and an unoptimised build, tight enough that a loop that
/// does not consume its input, or work quadratic in it, fails on inputs of a few kB.
pub const BUDGET: Budget = Budget {
    fixed_bytes: 32 << 20,
    bytes_per_byte: 256,
    fixed_time: Duration::from_secs(2),
    time_per_byte: Duration::from_millis(1),
};

impl Budget {
    /// Bytes allowed for an input of `len` bytes.
    pub fn bytes(&self, len: usize) -> usize {
        self.fixed_bytes
            .saturating_add(self.bytes_per_byte.saturating_mul(len))
    }
    /// Time allowed for an input of `len` bytes.
    pub fn time(&self, len: usize) -> Duration {
        self.fixed_time + self.time_per_byte * u32::try_from(len).unwrap_or(u32::MAX)
    }
}

/// Runs `target` on `input`: no panic, the time budget, a named refusal. With `alloc`
/// (the harness's global allocator), the target runs on this thread's one-thread rayon
/// pool, its worker limited to the budget's bytes for the input's length, so that the
/// target's parallel work is counted too; without it, on the calling thread, uncounted.
pub fn check(
    target: &Target,
    input: &[u8],
    alloc: Option<&'static BudgetAlloc>,
) -> Result<Verdict, Finding> {
    let allowed = BUDGET.time(input.len());
    let run = || std::panic::catch_unwind(|| (target.run)(input));
    let start = Instant::now();
    let result = match alloc {
        Some(a) => {
            lift_budget_on_panic(a);
            let limited = || a.limited(BUDGET.bytes(input.len()), run);
            TARGET_POOL.with(|pool| match pool {
                Some(p) => p.install(limited),
                // no pool (the system refused a thread): the target runs here,
                // limited, and its rayon work runs on the global pool, uncounted
                None => limited(),
            })
        }
        None => run(),
    };
    let took = start.elapsed();
    let verdict = match result {
        Ok(v) => v?,
        Err(payload) => {
            let msg = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "a panic without a message".to_owned());
            return Err(Finding::Panic(msg));
        }
    };
    if took > allowed {
        return Err(Finding::Slow { took, allowed });
    }
    if let Verdict::Refused(m) = &verdict
        && m.trim().is_empty()
    {
        return Err(Finding::Unnamed);
    }
    Ok(verdict)
}

thread_local! {
    /// The pool [`check`] runs a limited target on: one per calling thread, so that a
    /// target that hangs holds up only the harness thread that runs it.
    static TARGET_POOL: Option<rayon::ThreadPool> = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .thread_name(|_| "fuzz-target".to_owned())
        .build()
        .ok();
}

/// Installs, once, a panic hook that lifts the panicking thread's allocation limit
/// before the previous hook runs: reporting a panic (a backtrace's symbols,
/// libFuzzer's crash report) may take more memory than the input's budget, and must
/// not fail for it. [`BudgetAlloc::limited`] restores the limit state when its scope
/// ends.
fn lift_budget_on_panic(alloc: &'static BudgetAlloc) {
    static HOOKED: std::sync::OnceLock<&'static BudgetAlloc> = std::sync::OnceLock::new();
    if HOOKED.set(alloc).is_ok() {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if let Some(a) = HOOKED.get() {
                a.lift_on_this_thread();
            }
            previous(info);
        }));
    }
}

/// The repository's `fuzz/` directory (seeds and regressions).
pub fn fuzz_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join("fuzz")
}

/// The committed inputs of `target`: its seeds, then its regressions (sorted by name
/// within each, so that the mutation schedule is the same on every machine).
pub fn corpus(target: &str) -> std::io::Result<Vec<(PathBuf, Vec<u8>)>> {
    let mut out = Vec::new();
    for kind in ["seeds", "regressions"] {
        let dir = fuzz_dir().join(kind).join(target);
        if !dir.is_dir() {
            continue;
        }
        let mut paths: Vec<PathBuf> = std::fs::read_dir(&dir)?
            .map(|e| e.map(|e| e.path()))
            .collect::<std::io::Result<_>>()?;
        paths.retain(|p| p.is_file());
        paths.sort();
        for p in paths {
            let bytes = std::fs::read(&p)?;
            out.push((p, bytes));
        }
    }
    Ok(out)
}

/// The body of a libFuzzer target (`fuzz/fuzz_targets/`): [`check`] on `data`, and a
/// panic naming the finding, which libFuzzer records as a crash with the input.
pub fn fuzz_one(name: &str, data: &[u8], alloc: &'static BudgetAlloc) {
    let Some(t) = target(name) else {
        panic!("no fuzz target named {name}");
    };
    if let Err(f) = check(&t, data, Some(alloc)) {
        panic!("{name}: {f:?}");
    }
}
