//! Verification and benchmark cases of `mortar-model`.
use crate::case::Case;

/// The cases of `mortar-model`.
pub fn cases() -> Vec<Case> {
    Vec::new()
}
