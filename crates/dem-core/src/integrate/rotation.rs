//! Rotation of asymmetric rigid bodies: quaternion orientation, body-frame angular
//! momentum, and a symplectic splitting of the free rotor.
//!
//! # State
//!
//! The orientation `q` maps body (principal) axes to space axes, `x_space = q·x_body`;
//! the state carries the body-frame angular momentum `L_b` (kg·m²/s), so that
//! `L = q·L_b` in space and `ω_b = I⁻¹ L_b` with the principal moments
//! `I = diag(I₁, I₂, I₃)`. Kinetic energy `T = Σ_k L_{b,k}²/(2 I_k)`.
//!
//! # Free rotation: exact sub-rotations (Dullweber, Leimkuhler & McLachlan 1997)
//!
//! `T` splits into `T_k = L_{b,k}²/(2I_k)`. The flow of `T_k` alone is exact and
//! cheap: `ω_b = (L_{b,k}/I_k) e_k` is constant, so over `τ` the body turns about its
//! own axis `e_k` by `θ = τ L_{b,k}/I_k`:
//!
//! - `q ← q ⊗ exp(θ e_k/2)` (from `q̇ = ½ q ⊗ ω_b`),
//! - `L_b ← R_k(−θ) L_b` (Euler's equation `L̇_b = L_b × ω_b`, a rotation about `e_k`),
//!
//! which leaves the space-frame `L = q·L_b` unchanged and `T_k` too. One step of
//! length `Δt` is the symmetric (Strang) composition
//! `R₁(Δt/2) R₂(Δt/2) R₃(Δt) R₂(Δt/2) R₁(Δt/2)`: second order, time-reversible,
//! symplectic on the rotation group, `L` conserved to rounding, and `T` with a bounded
//! `O(Δt²)` error that does not drift (Dullweber, Leimkuhler & McLachlan, *J. Chem.
//! Phys.* 107:5840, 1997; the same splitting in quaternion–momentum variables is
//! NO_SQUISH, Miller et al., *J. Chem. Phys.* 116:8649, 2002). The quaternion is
//! renormalised after each step so `|q| = 1` to rounding.
//!
//! # With velocity Verlet
//!
//! Torques enter as kicks of the space-frame momentum, as forces do for translation
//! (kick–drift–kick of [`crate::integrate`]): `L ← L + (Δt/2)·T_space`
//! ([`RigidRotor::kick`]), then [`RigidRotor::drift`] over `Δt`, then new torques and
//! the second half kick. A torque-free body keeps `L` and `T` (tested: 10⁵ steps of an
//! asymmetric body, `I₁ < I₂ < I₃`, spinning near its unstable intermediate axis).

use crate::error::{DemError, Result, finite_vec, positive};
use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

/// Principal moments of inertia `(I₁, I₂, I₃)`, each finite and > 0, kg·m².
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PrincipalMoments(Vector3<f64>);

impl PrincipalMoments {
    /// Validated moments (kg·m², any order; each finite and > 0).
    pub fn new(moments: Vector3<f64>) -> Result<PrincipalMoments> {
        positive("rotor.moment_1", moments.x)?;
        positive("rotor.moment_2", moments.y)?;
        positive("rotor.moment_3", moments.z)?;
        Ok(PrincipalMoments(moments))
    }
    /// The moments, kg·m².
    pub fn get(&self) -> Vector3<f64> {
        self.0
    }
}

/// Orientation and angular momentum of a rigid body with principal moments.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RigidRotor {
    /// Body (principal) frame to space frame (dimensionless).
    pub orientation: UnitQuaternion<f64>,
    /// Angular momentum in the body frame, kg·m²/s.
    pub body_momentum: Vector3<f64>,
    /// Principal moments of inertia, kg·m².
    pub moments: PrincipalMoments,
}

impl RigidRotor {
    /// A body at orientation `orientation` spinning with space-frame angular velocity
    /// `omega` (rad/s).
    pub fn from_angular_velocity(
        moments: PrincipalMoments,
        orientation: UnitQuaternion<f64>,
        omega: Vector3<f64>,
    ) -> Result<RigidRotor> {
        finite_vec("rotor.angular_velocity", &omega)?;
        finite_quat(&orientation)?;
        let wb = orientation.inverse() * omega;
        Ok(RigidRotor {
            orientation,
            body_momentum: moments.0.component_mul(&wb),
            moments,
        })
    }

    /// Space-frame angular momentum `L = q·L_b`, kg·m²/s.
    pub fn space_momentum(&self) -> Vector3<f64> {
        self.orientation * self.body_momentum
    }

    /// Body-frame angular velocity `ω_b = I⁻¹ L_b`, rad/s.
    pub fn body_angular_velocity(&self) -> Vector3<f64> {
        self.body_momentum.component_div(&self.moments.0)
    }

    /// Space-frame angular velocity `ω = q·ω_b`, rad/s.
    pub fn angular_velocity(&self) -> Vector3<f64> {
        self.orientation * self.body_angular_velocity()
    }

    /// Rotational kinetic energy `Σ L_{b,k}²/(2 I_k)`, J.
    pub fn kinetic_energy(&self) -> f64 {
        0.5 * self.body_momentum.dot(&self.body_angular_velocity())
    }

    /// Kick by a space-frame torque `torque` (N·m) over `dt` (s): `L ← L + dt·T`.
    pub fn kick(&mut self, torque: &Vector3<f64>, dt: f64) {
        self.body_momentum += self.orientation.inverse() * (dt * torque);
    }

    /// Free rotation over `dt` (s) by the symmetric splitting of the module docs.
    pub fn drift(&mut self, dt: f64) {
        let h = 0.5 * dt;
        let m = self.moments.0;
        let (r0, r1, r2) = (h / m.x, h / m.y, dt / m.z);
        self.sub_rotation::<0>(r0);
        self.sub_rotation::<1>(r1);
        self.sub_rotation::<2>(r2);
        self.sub_rotation::<1>(r1);
        self.sub_rotation::<0>(r0);
        self.orientation.renormalize();
    }

    /// Exact flow of `T_k = L_{b,k}²/(2 I_k)` over `τ` (`rate = τ/I_k`, 1/(kg·m²)·s):
    /// the turn `θ = τ L_{b,k}/I_k` about the
    /// body axis `e_k`, `q ← q ⊗ (cos(θ/2) + sin(θ/2) e_k)` and `L_b ← R_k(−θ) L_b`
    /// (a plane rotation of the two other components), written out so that one
    /// `sin_cos` and a few products do it.
    #[inline(always)]
    fn sub_rotation<const K: usize>(&mut self, rate: f64) {
        let l = &mut self.body_momentum;
        let theta = rate * l[K];
        let (s, c) = sin_cos(0.5 * theta);
        let q = self.orientation.quaternion();
        let (w, x, y, z) = (q.w, q.i, q.j, q.k);
        // q ⊗ (c + s e_K), its zero terms left out: with `v = (x, y, z)`,
        // `w' = w c − v_K s` and `v' = v c + w s e_K + v × (s e_K)`.
        let (ww, xx, yy, zz) = match K {
            0 => (w * c - x * s, x * c + w * s, y * c + z * s, z * c - y * s),
            1 => (w * c - y * s, x * c - z * s, y * c + w * s, z * c + x * s),
            _ => (w * c - z * s, x * c + y * s, y * c - x * s, z * c + w * s),
        };
        self.orientation = UnitQuaternion::new_unchecked(Quaternion::new(ww, xx, yy, zz));
        // cos θ, sin θ from the half angle.
        let (ct, st) = (c * c - s * s, 2.0 * s * c);
        let (a, b) = ((K + 1) % 3, (K + 2) % 3);
        let (la, lb) = (l[a], l[b]);
        l[a] = ct * la + st * lb;
        l[b] = ct * lb - st * la;
    }
}

/// `(sin x, cos x)`; below `|x| = 0.01` by their Taylor series to `x⁷` and `x⁸`, whose
/// remainders (`x⁹/9!`, `x¹⁰/10!` < 3·10⁻²⁴) are far below the rounding of the result,
/// so that the small turns of a time step cost no library call.
#[inline(always)]
fn sin_cos(x: f64) -> (f64, f64) {
    if x.abs() < 0.01 {
        let x2 = x * x;
        // Horner form with the coefficients 1/k! as constants (products, no divisions).
        const S3: f64 = -1.0 / 6.0;
        const S5: f64 = 1.0 / 120.0;
        const S7: f64 = -1.0 / 5040.0;
        const C4: f64 = 1.0 / 24.0;
        const C6: f64 = -1.0 / 720.0;
        const C8: f64 = 1.0 / 40320.0;
        let s = x + x * x2 * (S3 + x2 * (S5 + x2 * S7));
        let c = 1.0 - 0.5 * x2 + x2 * x2 * (C4 + x2 * (C6 + x2 * C8));
        (s, c)
    } else {
        x.sin_cos()
    }
}

fn finite_quat(q: &UnitQuaternion<f64>) -> Result<()> {
    match q.coords.iter().find(|x| !x.is_finite()) {
        None => Ok(()),
        Some(&bad) => Err(DemError::InvalidParameter {
            field: "rotor.orientation",
            value: bad,
            reason: "every component must be finite",
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::sin_cos;

    #[test]
    fn series_sin_cos_matches_the_library_to_rounding() {
        // Below 0.01 the series must agree with libm to two ulps.
        for k in 0..=1000 {
            let x = 0.01 * k as f64 / 1000.0 * (1.0 - 1e-12);
            let (s, c) = sin_cos(x);
            assert!((s - x.sin()).abs() <= 2.0 * f64::EPSILON * x.abs(), "{x}");
            assert!((c - x.cos()).abs() <= 2.0 * f64::EPSILON, "{x}");
            assert_eq!(sin_cos(-x).0, -s);
        }
    }
}
