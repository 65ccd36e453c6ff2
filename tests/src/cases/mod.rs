//! Case functions, one module per crate under test.

pub mod clump;
pub mod dem;
pub mod mortar;
