//! Input and output: checkpoints ([`checkpoint`]), VTK XML files for ParaView
//! ([`vtk`]), and the atomic file replacement both use ([`write_durably`],
//! [`write_atomic`]).

mod atomic;
pub mod checkpoint;
pub mod vtk;

pub use atomic::{write_atomic, write_durably};
