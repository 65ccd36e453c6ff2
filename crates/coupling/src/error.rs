//! The errors of the coupling crate: one enum, each variant naming what was refused.

use thiserror::Error;

/// Everything that can go wrong building or running a compaction scene.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum CouplingError {
    /// A scene parameter out of its admissible range.
    #[error("invalid scene parameter `{field}` = {value}: {reason}")]
    InvalidParameter {
        /// Dotted path of the field in the scene, e.g. `roller.speed`.
        field: &'static str,
        /// The rejected value.
        value: f64,
        /// What the value must satisfy.
        reason: &'static str,
    },
    /// A scene file that does not parse, or has an unknown key or a bad value; the
    /// message of the TOML reader names the key and the line.
    #[error("scene file: {0}")]
    Scene(String),
    /// A temperature the scene can reach lies outside the mortar law's validity.
    #[error(
        "case `{case}`: temperatures {min_c:.1} to {max_c:.1} °C can occur, but the mortar law is valid for {law_min_c} to {law_max_c} °C"
    )]
    TemperatureOutOfRange {
        /// The case.
        case: String,
        /// Lowest temperature the case can reach, °C.
        min_c: f64,
        /// Highest temperature the case can reach, °C.
        max_c: f64,
        /// Lowest valid temperature of the law, °C.
        law_min_c: f64,
        /// Highest valid temperature of the law, °C.
        law_max_c: f64,
    },
    /// A case index or name that the scene does not have.
    #[error("no case {0} in the scene")]
    NoSuchCase(String),
    /// A state file (checkpoint) that cannot be used to resume.
    #[error("resume: {0}")]
    Resume(String),
    /// A value of a run state (a checkpoint's `run.json`, or a table or schedule built
    /// by hand) that breaks its invariant: the state is refused before it is used.
    #[error("run state: `{field}` = {value}: {reason}")]
    InvalidState {
        /// Dotted path of the value in the state, e.g. `schedule.steps_per_pass`.
        field: &'static str,
        /// The rejected value (counts and indices as `f64`).
        value: f64,
        /// What the value must satisfy.
        reason: &'static str,
    },
    /// The DEM engine refused or failed.
    #[error(transparent)]
    Dem(#[from] dem_core::DemError),
    /// The specimen generator refused or failed.
    #[error(transparent)]
    Pavement(#[from] pavement_gen::PavementError),
    /// The mortar law refused.
    #[error(transparent)]
    Mortar(#[from] mortar_model::MortarError),
    /// The eddy-current solve failed.
    #[error(transparent)]
    Em(#[from] em_fem::EmError),
    /// The heat solve failed.
    #[error(transparent)]
    Heat(#[from] heat_fem::HeatError),
    /// The finite-element core failed (meshes).
    #[error(transparent)]
    Fem(#[from] fem_core::FemError),
    /// Reading or writing a file.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// What the system said.
        source: std::io::Error,
    },
}

/// The crate's result type.
pub type Result<T> = std::result::Result<T, CouplingError>;

/// `v` if finite and > 0, else the named error.
pub(crate) fn positive(field: &'static str, v: f64) -> Result<f64> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(CouplingError::InvalidParameter {
            field,
            value: v,
            reason: "must be finite and > 0",
        })
    }
}

/// `Ok(())` if `ok`, else [`CouplingError::InvalidState`] naming `field` and `value`.
pub(crate) fn state(field: &'static str, value: f64, ok: bool, reason: &'static str) -> Result<()> {
    if ok {
        Ok(())
    } else {
        Err(CouplingError::InvalidState {
            field,
            value,
            reason,
        })
    }
}

/// `Ok(())` if `v` is finite, else [`CouplingError::InvalidState`] naming `field`.
pub(crate) fn state_finite(field: &'static str, v: f64) -> Result<()> {
    state(field, v, v.is_finite(), "must be finite")
}

/// `v` if finite and ≥ 0, else the named error.
pub(crate) fn non_negative(field: &'static str, v: f64) -> Result<f64> {
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(CouplingError::InvalidParameter {
            field,
            value: v,
            reason: "must be finite and >= 0",
        })
    }
}

/// `v` if finite and in `[lo, hi]`, else the named error.
pub(crate) fn in_range(
    field: &'static str,
    v: f64,
    lo: f64,
    hi: f64,
    reason: &'static str,
) -> Result<f64> {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(v)
    } else {
        Err(CouplingError::InvalidParameter {
            field,
            value: v,
            reason,
        })
    }
}
