//! The machine-readable records of `cargo xtask verify` and `cargo xtask bench`.
//!
//! One [`Record`] per case, written as `target/verify/<case>.json` or
//! `target/bench/<case>.json`. The schema is the one of `DESIGN.md`:
//!
//! ```json
//! { "case": "mortar-table3", "crate": "mortar-model",
//!   "rows": [ { "quantity": "modulus_60c", "value": 4.147e6, "reference": 4.147e6,
//!               "tolerance": 1e-9, "unit": "Pa", "pass": true } ] }
//! ```
//!
//! A verification row carries a [`Check`]; a benchmark row carries none, but may name the
//! number of threads it ran on, and a figure of a peer program measured in the same run is
//! a row of its own whose quantity starts with `peer_`.

use serde::{Deserialize, Serialize};

/// How a verification row's value is judged against its reference.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "check", rename_all = "snake_case")]
pub enum Check {
    /// Pass when `|value − reference| ≤ tolerance·|reference|`.
    Relative {
        /// The independent value (closed form, manufactured solution, peer).
        reference: f64,
        /// Allowed relative deviation (dimensionless).
        tolerance: f64,
    },
    /// Pass when `|value − reference| ≤ tolerance` (in the row's unit).
    Absolute {
        /// The independent value.
        reference: f64,
        /// Allowed absolute deviation, in the row's unit.
        tolerance: f64,
    },
    /// Pass when `low ≤ value ≤ high`; a missing bound is unbounded.
    Range {
        /// Lowest accepted value, in the row's unit.
        low: Option<f64>,
        /// Highest accepted value, in the row's unit.
        high: Option<f64>,
    },
}

impl Check {
    /// Whether `value` satisfies the check. A non-finite value never passes.
    pub fn passes(&self, value: f64) -> bool {
        if !value.is_finite() {
            return false;
        }
        match *self {
            Check::Relative {
                reference,
                tolerance,
            } => (value - reference).abs() <= tolerance * reference.abs(),
            Check::Absolute {
                reference,
                tolerance,
            } => (value - reference).abs() <= tolerance,
            Check::Range { low, high } => {
                low.is_none_or(|l| value >= l) && high.is_none_or(|h| value <= h)
            }
        }
    }
}

/// One measured quantity of a case.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Row {
    /// Stable name of the quantity (`max_overlap`, `particle_steps_per_s_threads_1`, …).
    pub quantity: String,
    /// The measured value, in `unit`.
    pub value: f64,
    /// Unit of `value` (SI, or `1` for dimensionless).
    pub unit: String,
    /// The check of a verification row; `None` on benchmark rows.
    #[serde(flatten, skip_serializing_if = "Option::is_none")]
    pub check: Option<Check>,
    /// Whether the check passed; `None` on benchmark rows.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pass: Option<bool>,
    /// Number of threads the measurement ran on (benchmark rows).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub threads: Option<usize>,
}

impl Row {
    /// A verification row judged relative to `reference`.
    pub fn relative(quantity: &str, value: f64, reference: f64, tolerance: f64, unit: &str) -> Row {
        Row::checked(
            quantity,
            value,
            unit,
            Check::Relative {
                reference,
                tolerance,
            },
        )
    }

    /// A verification row judged by an absolute deviation from `reference`.
    pub fn absolute(quantity: &str, value: f64, reference: f64, tolerance: f64, unit: &str) -> Row {
        Row::checked(
            quantity,
            value,
            unit,
            Check::Absolute {
                reference,
                tolerance,
            },
        )
    }

    /// A verification row that must lie in `[low, high]` (a `None` bound is open).
    pub fn range(
        quantity: &str,
        value: f64,
        low: Option<f64>,
        high: Option<f64>,
        unit: &str,
    ) -> Row {
        Row::checked(quantity, value, unit, Check::Range { low, high })
    }

    /// A verification row with any check.
    pub fn checked(quantity: &str, value: f64, unit: &str, check: Check) -> Row {
        Row {
            quantity: quantity.to_owned(),
            value,
            unit: unit.to_owned(),
            pass: Some(check.passes(value)),
            check: Some(check),
            threads: None,
        }
    }

    /// A benchmark row: a measured figure with no reference.
    pub fn measured(quantity: &str, value: f64, unit: &str) -> Row {
        Row {
            quantity: quantity.to_owned(),
            value,
            unit: unit.to_owned(),
            check: None,
            pass: None,
            threads: None,
        }
    }

    /// The same row, tagged with the number of threads it ran on.
    pub fn with_threads(mut self, threads: usize) -> Row {
        self.threads = Some(threads);
        self
    }

    /// True unless the row carries a check that failed.
    pub fn ok(&self) -> bool {
        self.pass != Some(false)
    }
}

/// The record of one case: what `target/verify/<case>.json` holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Record {
    /// Stable case name (the docs refer to it).
    pub case: String,
    /// The crate whose behaviour the case verifies or measures.
    #[serde(rename = "crate")]
    pub krate: String,
    /// One line saying what the case does.
    pub summary: String,
    /// The measured rows.
    pub rows: Vec<Row>,
    /// Wall-clock time the case took, in s.
    pub elapsed_s: f64,
    /// UTC date and time the case ran, `YYYY-MM-DDTHH:MM:SSZ`.
    pub date: String,
    /// Whether every checked row passed (always true for benchmarks).
    pub pass: bool,
}
