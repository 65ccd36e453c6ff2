//! The error and warning types of the crate.

use fem_core::FemError;

/// Everything that can go wrong in `em-fem`. Each variant names the field, region, coil
/// or boundary and the offending value.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum EmError {
    /// A parameter is out of its admissible range (found at construction).
    #[error("invalid parameter `{field}` = {value}: {reason}")]
    InvalidParameter {
        /// Name of the parameter, e.g. `frequency`.
        field: &'static str,
        /// The rejected value.
        value: f64,
        /// What the value must satisfy.
        reason: &'static str,
    },
    /// A material property is out of range.
    #[error("material of region {region}: `{field}` = {value}: {reason}")]
    InvalidMaterial {
        /// The region tag (0 when the material is not yet assigned).
        region: u32,
        /// `sigma` or `mu_r`.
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
    /// A material was given for a region tag that no cell of the mesh carries.
    #[error("a material is given for region {region}, which no cell of the mesh has")]
    UnknownRegion {
        /// The region tag.
        region: u32,
    },
    /// A coil names a region that no cell of the mesh carries.
    #[error("coil `{coil}`: its section region {region} is missing from the mesh")]
    MissingCoilRegion {
        /// The coil's name.
        coil: String,
        /// The region tag.
        region: u32,
    },
    /// A coil is ill-formed (no sections, a region used twice, turns not positive).
    #[error("coil `{coil}`: {reason}")]
    InvalidCoil {
        /// The coil's name.
        coil: String,
        /// What is wrong.
        reason: String,
    },
    /// A boundary condition names a tag that no facet of the mesh carries.
    #[error("boundary condition on tag {tag}: no facet of the mesh has this tag")]
    UnknownBoundary {
        /// The tag.
        tag: u32,
    },
    /// Nothing fixes the potential: the system would be singular.
    #[error("no Dirichlet condition: {reason}")]
    NoDirichlet {
        /// Why one is needed here.
        reason: &'static str,
    },
    /// An axisymmetric mesh has a node at negative radius.
    #[error("axisymmetric mesh: node {node} has radius x = {r} < 0 (the r–z half-plane is x ≥ 0)")]
    NegativeRadius {
        /// Node index.
        node: usize,
        /// Its x coordinate, m.
        r: f64,
    },
    /// The formulation does not fit the mesh (e.g. a 2D formulation on tetrahedra).
    #[error("formulation {formulation} cannot be used on this mesh: {reason}")]
    Formulation {
        /// The formulation's name.
        formulation: &'static str,
        /// Why.
        reason: &'static str,
    },
    /// A voltage drive cannot be converted to currents: the impedance matrix of the
    /// voltage-driven coils is singular.
    #[error(
        "voltage drive: the impedance of the voltage-driven coils is singular (pivot {pivot:.3e} Ω)"
    )]
    SingularImpedance {
        /// The pivot found, Ω (Ω/m in 2D planar).
        pivot: f64,
    },
    /// The calibration of the coil current failed.
    #[error("calibration: {reason}")]
    Calibration {
        /// Why.
        reason: String,
    },
    /// A non-finite number appeared.
    #[error("non-finite value in {what} at index {index}")]
    NonFinite {
        /// Where: `solution`, `joule heat of cell`, …
        what: &'static str,
        /// The index (DOF, cell).
        index: usize,
    },
    /// A direct solve was refused before factorising: the estimated sparse LU factor
    /// ([`crate::solver::estimated_factor_bytes`]) exceeds the memory budget.
    #[error(
        "the sparse LU factor of {unknowns} unknowns would take about {estimated_bytes:.3e} bytes, over the budget of {budget_bytes:.3e}: use EmSolver::iterative() (3D) or raise the budget"
    )]
    FactorTooLarge {
        /// Unknowns of the system.
        unknowns: usize,
        /// Estimated factor size, bytes.
        estimated_bytes: f64,
        /// The budget, bytes.
        budget_bytes: f64,
    },
    /// An error of the finite-element core (mesh, assembly, solver, i/o).
    #[error(transparent)]
    Fem(#[from] FemError),
}

/// `Result` with [`EmError`].
pub type Result<T> = std::result::Result<T, EmError>;

/// Something a solve did that the caller should know but that does not make the result
/// invalid by itself.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum EmWarning {
    /// Even the finest cell of a conducting region is larger than the skin depth: the
    /// exponential decay of the field into the conductor is not resolved, and the Joule
    /// heat of the region is not accurate (resolve δ by ≥ 4 elements for 1 %).
    SkinDepthUnresolved {
        /// The region tag.
        region: u32,
        /// The skin depth δ = √(2/(ωμσ)), m.
        skin_depth: f64,
        /// The smallest cell size (longest edge) in the region, m.
        element_size: f64,
    },
    /// The mesh holds less than 99 % of an unmeshed winding's volume
    /// ([`crate::Coil::unmeshed`]): part of its current is missing from the source.
    WindingOutsideMesh {
        /// The coil's name.
        coil: String,
        /// The fraction of the winding's volume inside the mesh.
        fraction: f64,
    },
}

impl std::fmt::Display for EmWarning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            EmWarning::SkinDepthUnresolved {
                region,
                skin_depth,
                element_size,
            } => write!(
                f,
                "skin depth unresolved in region {region}: δ = {skin_depth:.3e} m, smallest element {element_size:.3e} m ({:.0}× δ)",
                element_size / skin_depth
            ),
            EmWarning::WindingOutsideMesh { coil, fraction } => write!(
                f,
                "coil `{coil}`: the mesh holds only {:.2} % of the unmeshed winding's volume",
                100.0 * fraction
            ),
        }
    }
}

pub(crate) fn positive(field: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(EmError::InvalidParameter {
            field,
            value,
            reason: "must be finite and > 0",
        })
    }
}
