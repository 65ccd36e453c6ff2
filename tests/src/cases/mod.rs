//! Case functions, one module per crate under test.

pub mod bond;
pub mod bonded_bed;
pub mod burgers;
pub mod clump;
pub mod cooling;
pub mod coupling;
pub mod dem;
pub mod em;
pub mod em2d;
pub mod em3d;
pub mod heat;
pub mod mortar;
pub mod pack;
pub mod periodic;
pub mod sampling;
pub mod team7;
pub mod wall;
