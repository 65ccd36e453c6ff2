//! The one integration-test binary of the workspace's cross-crate tests.
//!
//! - `cases`: every registered verification case at quick fidelity must pass every row
//!   (the same functions `cargo xtask verify` runs at full size).
//! - `em_heat`: eddy-current heat calibrated through a heat solve (em-fem + heat-fem).
//! - `records`: the record schema and the driver's selection rules.
//! - `tidy`: the workspace conventions every crate must keep.

mod cases;
mod em_heat;
mod records;
mod tidy;
