//! Rigid clumps of overlapping spheres (coarse aggregate particles).
//!
//! A clump is a rigid body whose collision geometry is a set of spheres ("pebbles")
//! that may overlap, as PFC clumps, LAMMPS `fix rigid/small` bodies or Yade clumps.
//! This module holds what a clump is before it moves:
//!
//! - [`ClumpTemplate`]: pebble centres and radii in a body frame, as data, and the
//!   [`ClumpTemplate::ellipsoid`] generator for elongated and flat shapes with any
//!   pebble count (the paper's five shapes, `L:W:H` = 1:1:1, 1:0.8:0.6, 1:0.5:0.25);
//! - [`MassProperties`]: volume, centre of mass and inertia tensor of the *union* of
//!   the pebbles (overlaps counted once), by the method stated in [`mass`];
//! - [`PrincipalFrame`] and [`PrincipalClump`]: principal moments, a right-handed
//!   principal frame, and the template re-expressed in it;
//! - [`rigid`]: pebbles of a placed clump, velocities of its material points, and the
//!   [`Wrench`] that pebble forces put on it.
//!
//! - [`set`]: clumps in the engine ([`ClumpSet`], [`ClumpBuilder`], [`ClumpShape`]),
//!   their pebbles spheres of the [`crate::BodySet`], and [`motion`]: what a step does
//!   to them.
//!
//! Its rotation is integrated by [`crate::integrate::rotation`].

pub mod mass;
pub mod motion;
pub mod rigid;
pub mod set;
pub mod template;

pub use mass::{MassProperties, PrincipalClump, PrincipalFrame, principal_axes};
pub use rigid::{Wrench, pebbles_in_space, point_velocity};
pub use set::{ClumpBuilder, ClumpSet, ClumpShape, MASS_RESOLUTION};
pub use template::{ClumpTemplate, Pebble};
