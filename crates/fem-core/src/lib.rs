#![doc = include_str!("../README.md")]
// The KaTeX loader that typesets the guide's maths (assets/katex/README.md).
#![doc = include_str!("../katex-header.html")]
#![cfg_attr(docsrs, feature(doc_cfg))]
// Element kernels index several parallel arrays by local basis number; index loops read
// like the formulas they implement.
#![allow(clippy::needless_range_loop)]

pub mod assembly;
pub mod cell_field;
pub mod cocg;
pub mod complex;
pub mod dofmap;
pub mod edge_space;
pub mod element;
mod error;
pub mod field;
pub mod generate;
pub mod gmsh;
pub mod hiptmair_xu;
pub mod locate;
pub mod mesh;
pub mod moving_points;
pub mod nedelec;
pub mod quadrature;
pub mod solver;
pub mod space;
pub mod sparse;
pub mod topology;
pub mod vtk;

pub use cell_field::{CellField, Embedding};
pub use cocg::{ComplexJacobi, ComplexPreconditioner, cocg};
pub use complex::{ComplexCscMatrix, ComplexLdltAnalysis, ComplexLu, ComplexSymmetricLdlt, c64};
pub use dofmap::DofMap;
pub use edge_space::{EdgeCellValues, EdgeSpace};
pub use element::{Lagrange, Order, ReferenceElement, VectorElement};
pub use error::{FemError, Result};
pub use field::{
    Constant, ConstantVelocity, FnField, FnPath, Moving, ScalarField, Scaled, StartStop, Trajectory,
};
pub use generate::{
    Grading, axis_segments, cuboid, cuboid_from_axes, cuboid_graded, rectangle, rectangle_from_axes,
};
pub use hiptmair_xu::HiptmairXu;
pub use locate::{FeFunction, Location, Locator, PointCache, Walk};
pub use mesh::{Dim, Mesh};
pub use moving_points::{LocatedField, MovingPoints, WalkStats};
pub use nedelec::Nedelec1;
pub use solver::{
    LinearSolver, Preconditioner, SolveInfo, SolverKind, SolverOptions, cholesky_factor_nonzeros,
};
pub use space::FunctionSpace;
pub use sparse::CscMatrix;
pub use topology::EdgeMap;
