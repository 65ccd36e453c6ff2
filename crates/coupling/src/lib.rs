#![doc = include_str!("../README.md")]
// The KaTeX loader that typesets the guide's maths (assets/katex/README.md).
#![doc = include_str!("../katex-header.html")]

pub mod bond_law;
pub mod cooling;
pub mod error;
pub mod induction;
pub mod lattice;
mod lookup;
pub mod measure;
pub mod run;
pub mod scene;
pub mod temperature;
pub mod vtk;

pub use bond_law::MortarBonds;
pub use cooling::{CoolingParams, CoolingTable};
pub use error::{CouplingError, Result};
pub use induction::{InductionReport, RiseTable};
pub use measure::{Band, Layer, PassProfile, Record};
pub use run::{CaseRun, PassSummary, RunState};
pub use scene::{CaseScene, CoolingScene, HeatModel, Scene};
pub use temperature::{FieldAt, PassSchedule, TemperatureField};
