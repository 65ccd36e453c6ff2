#![doc = include_str!("../README.md")]
// The KaTeX loader that typesets the guide's maths (assets/katex/README.md).
#![doc = include_str!("../katex-header.html")]
#![cfg_attr(docsrs, feature(doc_cfg))]

pub mod body;
pub mod bond;
pub mod clump;
pub mod contact;
mod error;
mod fast_hash;
pub mod integrate;
pub mod io;
pub mod material;
pub mod periodic;
pub mod search;
pub mod split;
pub mod wall;
mod world;

pub use body::{BodyBuilder, BodyFlags, BodySet, BodyState};
pub use contact::{
    BurgersLaw, ContactLaw, ContactList, ContactModel, HertzMindlin, LinearSpringDashpot,
};
pub use error::{DemError, Result};
pub use integrate::{Damping, TimeStepPolicy};
pub use material::{Material, MaterialPair, MaterialTable, PairOverride};
pub use nalgebra as na;
pub use periodic::PeriodicDomain;
pub use wall::{PlaneWall, Wall, WallKind, WallSet};
pub use world::{ContactHistories, Energy, Params, Timings, Warning, World, evaluate, step};
