//! Case functions, one module per crate under test.

pub mod heat;
pub mod dem;
pub mod mortar;
