#![doc = include_str!("../README.md")]
// The KaTeX loader that typesets the guide's maths (assets/katex/README.md).
#![doc = include_str!("../katex-header.html")]

pub mod calibrate;
pub mod error;
pub mod gradation;
pub mod io;
pub mod measure;
pub mod mix;
pub mod pack;
pub mod polyhedron;
pub mod report;
pub mod scene;
pub mod shape;
pub mod slab;
pub mod specimen;
pub mod stones;

pub use error::{PavementError, Result};
pub use gradation::{Gradation, SieveClass};
pub use mix::{MixDesign, Volumetrics};
pub use pack::{PackOptions, PackProgress, Packed, pack};
pub use polyhedron::Polyhedron;
pub use report::PackReport;
pub use scene::{PackMeasure, PackScene};
pub use shape::{AggregateShape, FittedClump, StoneModel, fit_clump};
pub use slab::{Sides, Slab, StoneBudget};
pub use specimen::{DemSettings, Specimen, StoneGeometry, Walls};
pub use stones::{Stone, draw_stones};
