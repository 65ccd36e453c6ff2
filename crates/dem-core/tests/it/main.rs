//! Integration tests of dem-core: determinism, checkpoints, conservation, extremes.

mod bond;
mod bond_engine;
mod clump;
mod conservation;
mod determinism;
mod extremes;
mod mesh;
mod periodic;
mod scenes;
mod walls_io;
