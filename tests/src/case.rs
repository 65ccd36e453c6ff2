//! Verification and benchmark cases as data, run by one driver.
//!
//! A [`Case`] is a named function from a [`Context`] to rows. The same function serves
//! `cargo test` (at [`Fidelity::Quick`]: small, seconds, debug-friendly) and
//! `cargo xtask verify` / `cargo xtask bench` (at [`Fidelity::Full`], release mode). The
//! one list of all cases is [`crate::registry::cases`]; adding a case is one function in
//! `src/cases/<crate>.rs` and one line there.

use crate::record::{Record, Row};
use std::time::Instant;

/// Whether a case verifies (rows with checks) or measures speed (rows without).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// A verification case: `cargo xtask verify`, records under `target/verify/`.
    Verify,
    /// A benchmark case: `cargo xtask bench`, records under `target/bench/`.
    Bench,
}

/// How much work a case does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fidelity {
    /// Small sizes for `cargo test`: the same code path, a fraction of the work. Checks
    /// must still be the real ones (a quick case may only pick coarser references whose
    /// tolerance it states).
    Quick,
    /// The sizes the specification names, in release mode.
    Full,
}

/// What a case is given to run.
#[derive(Debug, Clone)]
pub struct Context {
    /// Quick (tests) or full (xtask).
    pub fidelity: Fidelity,
    /// Thread counts a benchmark should measure (default `[1, 2]`).
    pub threads: Vec<usize>,
    /// Whether benchmarks may run peer programs (LIGGGHTS, scikit-fem) side by side.
    pub peers: bool,
    /// A scratch directory the case may write files to (outputs, peer inputs).
    pub scratch: std::path::PathBuf,
}

impl Context {
    /// The context of `cargo test`: quick, one and two threads, no peers, a temp dir.
    pub fn quick() -> Context {
        Context {
            fidelity: Fidelity::Quick,
            threads: vec![1, 2],
            peers: false,
            scratch: std::env::temp_dir().join("ihc-cases"),
        }
    }

    /// Whether this is a full-size run.
    pub fn full(&self) -> bool {
        self.fidelity == Fidelity::Full
    }
}

/// Why a case could not produce its rows (as opposed to a row that fails its check).
#[derive(Debug)]
pub struct CaseError(pub String);

impl std::fmt::Display for CaseError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for CaseError {}

impl CaseError {
    /// Wraps any displayable error, prefixed with what was being done.
    pub fn from_err(doing: &str, err: impl std::fmt::Display) -> CaseError {
        CaseError(format!("{doing}: {err}"))
    }
}

/// The `map_err` adapter of every case: any displayable error wrapped by
/// [`CaseError::from_err`] with what was being done (`.map_err(err("mesh"))?`).
pub fn err<E: std::fmt::Display>(doing: &str) -> impl Fn(E) -> CaseError + '_ {
    move |e| CaseError::from_err(doing, e)
}

/// The function of a case.
pub type CaseFn = fn(&Context) -> Result<Vec<Row>, CaseError>;

/// One registered case.
#[derive(Debug, Clone, Copy)]
pub struct Case {
    /// Stable name, as the docs give it.
    pub name: &'static str,
    /// The crate the case verifies or measures.
    pub krate: &'static str,
    /// Verification or benchmark.
    pub kind: Kind,
    /// One line saying what the case does and against what.
    pub summary: &'static str,
    /// The function producing the rows.
    pub run: CaseFn,
}

impl Case {
    /// A verification case of crate `krate`.
    pub const fn verify(
        krate: &'static str,
        name: &'static str,
        summary: &'static str,
        run: CaseFn,
    ) -> Case {
        Case {
            name,
            krate,
            kind: Kind::Verify,
            summary,
            run,
        }
    }

    /// A benchmark case of crate `krate`.
    pub const fn bench(
        krate: &'static str,
        name: &'static str,
        summary: &'static str,
        run: CaseFn,
    ) -> Case {
        Case {
            name,
            krate,
            kind: Kind::Bench,
            summary,
            run,
        }
    }

    /// Runs the case and wraps its rows in a [`Record`] with time and date.
    pub fn record(&self, ctx: &Context) -> Result<Record, CaseError> {
        let start = Instant::now();
        let rows = (self.run)(ctx)?;
        let elapsed_s = start.elapsed().as_secs_f64();
        let pass = rows.iter().all(Row::ok);
        Ok(Record {
            case: self.name.to_owned(),
            krate: self.krate.to_owned(),
            summary: self.summary.to_owned(),
            rows,
            elapsed_s,
            date: crate::clock::utc_now(),
            pass,
        })
    }
}
