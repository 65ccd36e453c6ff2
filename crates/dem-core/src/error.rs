//! The error type of the crate.

/// Everything that can go wrong in `dem-core`. Each variant names the field, body or
/// file concerned and the offending value.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum DemError {
    /// A parameter is out of its admissible range (found at construction).
    #[error("invalid parameter `{field}` = {value}: {reason}")]
    InvalidParameter {
        /// Dotted name of the field, e.g. `material.young_modulus`.
        field: &'static str,
        /// The rejected value.
        value: f64,
        /// What the value must satisfy.
        reason: &'static str,
    },
    /// A material id that the material table does not hold.
    #[error("unknown material id {id}: the table holds {count} materials")]
    UnknownMaterial {
        /// The rejected id.
        id: usize,
        /// Number of materials in the table.
        count: usize,
    },
    /// Two bodies with the same global id.
    #[error("duplicate global body id {id}")]
    DuplicateId {
        /// The repeated id.
        id: u64,
    },
    /// A global id that cannot be stored: `u64::MAX` is reserved (the next free id is
    /// one more than the largest in use, which must exist).
    #[error("{what} id {id} is reserved: global ids must be below {max}", max = u64::MAX)]
    ReservedId {
        /// `body` or `clump`.
        what: &'static str,
        /// The rejected id.
        id: u64,
    },
    /// A storage index past the end of a set.
    #[error("{what} index {index} out of range: the set holds {len}")]
    IndexOutOfRange {
        /// `body`, `wall` or `clump`.
        what: &'static str,
        /// The rejected index.
        index: usize,
        /// Number of items in the set.
        len: usize,
    },
    /// A force, torque, velocity or position became NaN or infinite.
    #[error("non-finite {quantity} of body {body} (global id) at step {step}")]
    NonFinite {
        /// Which quantity: `force`, `torque`, `position`, …
        quantity: &'static str,
        /// Global id of the body.
        body: u64,
        /// The step at which it was found.
        step: u64,
    },
    /// The force or the viscoelastic (Burgers) history of a contact became NaN or
    /// infinite.
    #[error(
        "non-finite {quantity} of the contact of body {body} (global id) with {with} at step {step}"
    )]
    ContactNonFinite {
        /// Which quantity: `force` or `history` (a Kelvin or Maxwell element's state).
        quantity: &'static str,
        /// Global id of the body.
        body: u64,
        /// The other side: `body <global id>` or `wall <index>`.
        with: String,
        /// The step at which it was found.
        step: u64,
    },
    /// The velocity or force of a force-driven wall became NaN or infinite.
    #[error("non-finite motion of wall {wall} at step {step}")]
    WallNonFinite {
        /// Index of the wall in the world's wall set.
        wall: usize,
        /// The step at which it was found.
        step: u64,
    },
    /// A wall reaches too far along a periodic axis for the walls to act on the
    /// bodies' images ([`crate::periodic`]): from its centre it spans more than half
    /// the period, and it is not the same all along the axis.
    #[error(
        "wall {wall} reaches {reach} m from its centre along the periodic axis {axis} \
         (body reach included), more than half the period {period} m: walls act on \
         the image of a body nearest them, which is then ambiguous; make the wall span \
         the period (a plane parallel to the axis, a drum along it as wide as the \
         period) or keep it within half a period"
    )]
    WallAcrossPeriod {
        /// Index of the wall.
        wall: usize,
        /// The periodic axis, `"x"` or `"y"`.
        axis: &'static str,
        /// Half-extent of the wall along the axis plus the body reach, m.
        reach: f64,
        /// The period, m.
        period: f64,
    },
    /// A force, torque, position or orientation of a clump became NaN or infinite.
    #[error("non-finite {quantity} of clump {clump} (global clump id) at step {step}")]
    ClumpNonFinite {
        /// Which quantity: `force`, `torque`, `position or orientation`.
        quantity: &'static str,
        /// Global id of the clump.
        clump: u64,
        /// The step at which it was found.
        step: u64,
    },
    /// The time step exceeds the critical step of a contact and the policy refuses it.
    #[error("time step {dt} s exceeds the critical step {critical} s of {limit}")]
    TimeStepAboveCritical {
        /// The requested step, s.
        dt: f64,
        /// The critical step, s.
        critical: f64,
        /// Which contact sets the limit.
        limit: String,
    },
    /// A bond failed in the cycle: its model refused, its properties were invalid, or
    /// its force or moment became non-finite.
    #[error("bond between bodies {body_i} and {body_j} (global ids) at step {step}: {reason}")]
    Bond {
        /// Global id of the first body (the smaller id).
        body_i: u64,
        /// Global id of the second body.
        body_j: u64,
        /// The step at which it happened.
        step: u64,
        /// What went wrong, with the field and value concerned.
        reason: String,
    },
    /// A checkpoint that cannot be read back (truncated, corrupt, other version).
    #[error("checkpoint {path}: {reason}")]
    Checkpoint {
        /// The file.
        path: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A checkpoint that ends before its header, its state or its trailer does (a
    /// copy cut short, a write that never finished).
    #[error("checkpoint {path} is truncated: it ends at byte {len}, inside {part}")]
    CheckpointTruncated {
        /// The file.
        path: String,
        /// Its length, bytes.
        len: u64,
        /// The part that is cut: `the header`, `the state or the trailer`, …
        part: &'static str,
    },
    /// A checkpoint whose bytes are not the ones written: its checksum or its declared
    /// length disagrees with its contents.
    #[error("checkpoint {path} is corrupt: {reason}")]
    CheckpointCorrupt {
        /// The file.
        path: String,
        /// What disagrees, with the stored and the computed value.
        reason: String,
    },
    /// A file that does not start with either checkpoint signature.
    #[error("{path} is not a dem-core checkpoint: it starts with {found}")]
    CheckpointBadMagic {
        /// The file.
        path: String,
        /// Its first bytes, escaped.
        found: String,
    },
    /// A checkpoint in a format version this build does not read (a later one).
    #[error("checkpoint {path} has format version {found}; this build reads {supported}")]
    CheckpointVersion {
        /// The file.
        path: String,
        /// The version in its header.
        found: u32,
        /// The versions this build reads.
        supported: &'static str,
    },
    /// A binary checkpoint of a build whose state layout differs from this one's (its
    /// fields were added, removed or moved): the bytes are intact but cannot be decoded
    /// as this build's `World`. The JSON form carries a state across such a change.
    #[error(
        "checkpoint {path} was written with state layout {found:016x}, this build has \
         {expected:016x}: load it with the build that wrote it and export it to JSON"
    )]
    CheckpointLayout {
        /// The file.
        path: String,
        /// The layout fingerprint in its header.
        found: u64,
        /// The layout fingerprint of this build.
        expected: u64,
    },
    /// An I/O failure while writing or reading a file.
    #[error("i/o on {path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
}

/// `Result` with [`DemError`].
pub type Result<T> = std::result::Result<T, DemError>;

/// Checks that `value` is finite and strictly positive; names `field` otherwise.
pub(crate) fn positive(field: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(DemError::InvalidParameter {
            field,
            value,
            reason: "must be finite and > 0",
        })
    }
}

/// Checks that `value` is finite and not negative; names `field` otherwise.
pub(crate) fn non_negative(field: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(DemError::InvalidParameter {
            field,
            value,
            reason: "must be finite and >= 0",
        })
    }
}

/// Checks that `value` lies in `[low, high]`; names `field` otherwise.
pub(crate) fn in_range(
    field: &'static str,
    value: f64,
    low: f64,
    high: f64,
    reason: &'static str,
) -> Result<f64> {
    if value.is_finite() && value >= low && value <= high {
        Ok(value)
    } else {
        Err(DemError::InvalidParameter {
            field,
            value,
            reason,
        })
    }
}

/// Checks that every component of a vector is finite; names `field` otherwise.
pub(crate) fn finite_vec(
    field: &'static str,
    v: &nalgebra::Vector3<f64>,
) -> Result<nalgebra::Vector3<f64>> {
    match v.iter().find(|x| !x.is_finite()) {
        None => Ok(*v),
        Some(&bad) => Err(DemError::InvalidParameter {
            field,
            value: bad,
            reason: "every component must be finite",
        }),
    }
}
