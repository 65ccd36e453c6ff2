//! Integration tests of dem-core: determinism, checkpoints, conservation, extremes.

mod bond;
mod bond_engine;
mod burgers;
mod checkpoint;
mod clock;
mod clump;
mod clump_engine;
mod combined;
mod conservation;
mod determinism;
mod extremes;
mod guards;
mod mesh;
mod mesh_engine;
mod periodic;
mod prime;
mod scenes;
mod split;
mod wall_script;
mod walls_io;
