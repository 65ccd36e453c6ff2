//! The one integration-test binary of the workspace's cross-crate tests.
//!
//! - `cases`: every registered verification case at quick fidelity must pass every row
//!   (the same functions `cargo xtask verify` runs at full size).
//! - `em_heat`: eddy-current heat calibrated through a heat solve (em-fem + heat-fem).
//! - `katex_render`: a crate guide's equations render in headless Chromium (skipped
//!   without one).
//! - `records`: the record schema and the driver's selection rules.
//! - `tidy`: the workspace conventions every crate must keep.

mod cases;
mod em_heat;
mod katex_render;
mod records;
mod tidy;
