#![doc = include_str!("../README.md")]
// The KaTeX loader that typesets the guide's maths (assets/katex/README.md).
#![doc = include_str!("../katex-header.html")]
#![cfg_attr(docsrs, feature(doc_cfg))]
// Element kernels index several parallel arrays by local basis number.
#![allow(clippy::needless_range_loop)]

pub mod boundary;
pub mod column;
mod error;
pub mod history;
pub mod material;
pub mod problem;
pub mod transient;

#[cfg(test)]
mod tests;

pub use boundary::{Boundary, convection_alford, convection_pavecool};
pub use column::{Column, Layer};
pub use error::{HeatError, Result};
pub use history::TemperatureHistory;
pub use material::{Capacity, Conductivity, Material};
pub use problem::{HeatProblem, MassKind};
pub use transient::{Adaptive, AdaptiveReport, HeatSolver, Scheme, StepInfo};
