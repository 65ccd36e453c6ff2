#![doc = include_str!("../README.md")]
#![cfg_attr(docsrs, feature(doc_cfg))]
// Element kernels index several parallel arrays by local basis number.
#![allow(clippy::needless_range_loop)]

pub mod calibrate;
pub mod coil;
mod error;
pub mod material;
pub mod problem;
pub mod solution;
pub mod three_d;

#[cfg(test)]
mod tests;

pub use calibrate::{Calibration, calibrate_current, scaled_heat};
pub use coil::{Coil, CoilPath, Drive};
pub use error::{EmError, EmWarning, Result};
pub use fem_core::c64;
pub use material::{MU0, Material};
pub use problem::{EddyProblem, EddyProblemBuilder, Formulation};
pub use solution::{CoilImpedance, EddySolution};
