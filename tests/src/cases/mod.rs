//! Case functions, one module per crate under test.

pub mod mortar;
