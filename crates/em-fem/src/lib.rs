#![doc = include_str!("../README.md")]
// The KaTeX loader that typesets the guide's maths (assets/katex/README.md).
#![doc = include_str!("../katex-header.html")]
#![cfg_attr(docsrs, feature(doc_cfg))]
// Element kernels index several parallel arrays by local basis number.
#![allow(clippy::needless_range_loop)]

pub mod calibrate;
pub mod coil;
mod error;
pub mod material;
pub mod problem;
pub mod solution;
pub mod solver;
pub mod three_d;

#[cfg(test)]
mod tests;

pub use calibrate::{Calibration, calibrate_current, scaled_heat};
pub use coil::{Coil, CoilPath, Drive};
pub use error::{EmError, EmWarning, Result};
pub use fem_core::c64;
pub use fem_core::vtk::VtuEncoding;
pub use material::{MU0, Material};
pub use problem::{EddyProblem, EddyProblemBuilder, Formulation};
pub use solution::{CoilImpedance, EddySolution};
pub use solver::EmSolver;
