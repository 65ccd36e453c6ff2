//! Cross-crate tests, and the verification and benchmark cases of the workspace.
//!
//! - [`record`]: the JSON records of `cargo xtask verify` and `cargo xtask bench`.
//! - [`case`]: a case is data (name, crate, kind, summary, function); one function serves
//!   `cargo test` at quick fidelity and the xtask at full fidelity.
//! - [`registry`]: the one list of every case. Adding a case: a function in
//!   `src/cases/<crate>.rs` and one line in [`registry::cases`].
//! - [`fuzz`]: the fuzz targets, one function per reader of user input, and the checks
//!   both fuzz harnesses (`tests/fuzz.rs`, `fuzz/`) apply.
//! - [`driver`]: runs cases, writes records, refreshes `docs/verification.md` and
//!   `docs/benchmarks.md` (the only I/O of this crate).
//!
//! `tests/it/` is the one integration-test binary: it runs every verification case at
//! quick fidelity and fails on any failing row, plus tests that cross crates.

pub mod case;
pub mod cases;
pub mod clock;
pub mod driver;
pub mod fuzz;
pub mod record;
pub mod registry;
