//! Kinematics and wrench of a placed clump: where its pebbles are, how fast they move,
//! and what pebble forces do to the clump.
//!
//! A clump at centre-of-mass position `x` with orientation `q` (principal frame to
//! space, as [`crate::integrate::rotation::RigidRotor`]) has its pebble `k` at
//! `x_k = x + q·p_k`, `p_k` the pebble centre of a principal-frame template
//! ([`crate::clump::PrincipalClump::template`]). Rigid-body kinematics give the velocity
//! of any material point `y`: `v(y) = v + ω × (y − x)`. Forces `F_j` acting at points
//! `y_j` (pebble–pebble or pebble–wall contact points) sum onto the clump as
//! `F = Σ F_j` and `T = Σ (y_j − x) × F_j (+ Σ T_j` for pure torques such as rolling
//! resistance) — e.g. Goldstein, *Classical Mechanics*, §5.1.

use super::template::ClumpTemplate;
use nalgebra::{Point3, UnitQuaternion, Vector3};

/// Space-frame centres (m) and radii (m) of the pebbles of `template` (body frame about
/// the centre of mass) placed at `position` (m) with orientation `orientation`.
pub fn pebbles_in_space<'a>(
    template: &'a ClumpTemplate,
    position: &'a Point3<f64>,
    orientation: &'a UnitQuaternion<f64>,
) -> impl Iterator<Item = (Point3<f64>, f64)> + 'a {
    template
        .pebbles()
        .iter()
        .map(move |p| (position + orientation * p.centre.coords, p.radius))
}

/// Velocity (m/s) of the material point `point` (m) of a rigid body whose centre of mass
/// is at `centre` (m), moving with `velocity` (m/s) and angular velocity `omega` (rad/s).
pub fn point_velocity(
    centre: &Point3<f64>,
    velocity: &Vector3<f64>,
    omega: &Vector3<f64>,
    point: &Point3<f64>,
) -> Vector3<f64> {
    velocity + omega.cross(&(point - centre))
}

/// Force (N) and torque about the centre of mass (N·m) accumulated on a clump.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Wrench {
    /// Total force, N.
    pub force: Vector3<f64>,
    /// Total torque about the centre of mass, N·m.
    pub torque: Vector3<f64>,
}

impl Wrench {
    /// Nothing yet.
    pub fn zero() -> Wrench {
        Wrench::default()
    }
    /// Adds a force `force` (N) acting at `point` (m) on a clump centred at `centre` (m).
    pub fn add_force_at(
        &mut self,
        centre: &Point3<f64>,
        point: &Point3<f64>,
        force: &Vector3<f64>,
    ) {
        self.force += force;
        self.torque += (point - centre).cross(force);
    }
    /// Adds a pure torque `torque` (N·m).
    pub fn add_torque(&mut self, torque: &Vector3<f64>) {
        self.torque += torque;
    }
}
