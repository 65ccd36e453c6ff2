//! The error type of the crate.

use fem_core::FemError;

/// Everything that can go wrong in `heat-fem`. Each variant names the field, region,
/// boundary or step and the offending value.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum HeatError {
    /// A parameter is out of its admissible range (found at construction).
    #[error("invalid parameter `{field}` = {value}: {reason}")]
    InvalidParameter {
        /// Name of the parameter, e.g. `material.density`.
        field: &'static str,
        /// The rejected value.
        value: f64,
        /// What the value must satisfy.
        reason: &'static str,
    },
    /// A cell region of the mesh has no material.
    #[error("region {region} of the mesh has no material")]
    MissingMaterial {
        /// The region tag.
        region: u32,
    },
    /// A boundary condition names a tag that no facet of the mesh carries.
    #[error("boundary condition on tag {tag}: no facet of the mesh has this tag")]
    UnknownBoundary {
        /// The tag.
        tag: u32,
    },
    /// The nonlinear (radiation, temperature-dependent conductivity) iteration of a step
    /// did not converge.
    #[error(
        "step {step} (t = {time} s): Picard iteration did not converge, change {change:.3e} K after {iterations} iterations"
    )]
    NotConverged {
        /// Step number (1-based).
        step: usize,
        /// Time at the end of the step, s.
        time: f64,
        /// Last maximum temperature change, K.
        change: f64,
        /// Iterations done.
        iterations: usize,
    },
    /// The volumetric heat source gave a NaN or infinite value in a cell.
    #[error(
        "step {step} (t = {time} s): the heat source is {value} in cell {cell} (region {region})"
    )]
    NonFiniteSource {
        /// Step number (1-based) of the transient solve; 0 outside one (a steady solve,
        /// a source-power query).
        step: usize,
        /// Time at which the source was evaluated, s.
        time: f64,
        /// The first cell (mesh order) with a non-finite source value.
        cell: usize,
        /// That cell's region tag.
        region: u32,
        /// The value, W/m³.
        value: f64,
    },
    /// A non-finite temperature appeared, or a step's equation for it (its right-hand
    /// side overflowed): the first such DOF (in DOF order), where it lies, and the first
    /// cell (mesh order) holding it.
    #[error(
        "step {step} (t = {time} s): the temperature at DOF {dof}, ({}, {}, {}) m{}, is not finite",
        point[0], point[1], point[2],
        match (cell, region) {
            (Some(c), Some(r)) => format!(", in cell {c} (region {r})"),
            _ => String::new(),
        }
    )]
    NonFinite {
        /// Step number (1-based; 0 for the initial state).
        step: usize,
        /// Time, s.
        time: f64,
        /// The DOF (a node of the mesh, or a P2 edge DOF; a node of a [`crate::Column`]).
        dof: usize,
        /// The DOF's position, m (for a column: `(0, 0, depth)`).
        point: [f64; 3],
        /// The first cell in mesh order holding the DOF (`None` for a column).
        cell: Option<usize>,
        /// That cell's region tag.
        region: Option<u32>,
    },
    /// An error of the finite-element core (mesh, assembly, solver).
    #[error(transparent)]
    Fem(#[from] FemError),
}

/// `Result` with [`HeatError`].
pub type Result<T> = std::result::Result<T, HeatError>;

/// Checks that `value` is finite and strictly positive; names `field` otherwise.
pub(crate) fn positive(field: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(HeatError::InvalidParameter {
            field,
            value,
            reason: "must be finite and > 0",
        })
    }
}

/// Checks that `value` is finite; names `field` otherwise.
pub(crate) fn finite(field: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(HeatError::InvalidParameter {
            field,
            value,
            reason: "must be finite",
        })
    }
}

impl HeatError {
    /// The error with the step of the transient solve it arose in (errors that carry
    /// no step are returned as they are).
    pub(crate) fn at_step(self, at: usize) -> HeatError {
        match self {
            HeatError::NonFiniteSource {
                time,
                cell,
                region,
                value,
                ..
            } => HeatError::NonFiniteSource {
                step: at,
                time,
                cell,
                region,
                value,
            },
            HeatError::NonFinite {
                time,
                dof,
                point,
                cell,
                region,
                ..
            } => HeatError::NonFinite {
                step: at,
                time,
                dof,
                point,
                cell,
                region,
            },
            e => e,
        }
    }
}
