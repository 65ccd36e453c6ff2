//! The linear parallel bond of one pair: properties, state, incremental update,
//! peripheral stresses and strength checks (equations in [`crate::bond`]).

use super::BondBreak;
use crate::error::{DemError, Result, finite_vec, in_range, non_negative, positive};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use std::f64::consts::{FRAC_PI_2, PI};

/// A normal force, **tension positive** inside; read it through [`NormalForce::tension`]
/// or [`NormalForce::compression`], which say which sign they return.
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd, Default, Serialize, Deserialize)]
pub struct NormalForce(f64);

impl NormalForce {
    /// No force.
    pub const ZERO: NormalForce = NormalForce(0.0);

    /// A force of `tension` N, positive in tension (pulling the bodies together).
    pub fn from_tension(tension: f64) -> NormalForce {
        NormalForce(tension)
    }

    /// A force of `compression` N, positive in compression (pushing the bodies apart).
    pub fn from_compression(compression: f64) -> NormalForce {
        NormalForce(-compression)
    }

    /// The force in N, positive in tension.
    pub fn tension(self) -> f64 {
        self.0
    }

    /// The force in N, positive in compression (Itasca's `F̄_n`).
    pub fn compression(self) -> f64 {
        -self.0
    }
}

/// Cross-section of a bond of radius `R̄` (3D): `Ā = πR̄²`, `Ī = πR̄⁴/4`, `J̄ = 2Ī`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BondGeometry {
    /// Bond radius `R̄`, m.
    pub radius: f64,
    /// Area `Ā = πR̄²`, m².
    pub area: f64,
    /// Moment of inertia about a diameter `Ī = πR̄⁴/4`, m⁴.
    pub inertia: f64,
    /// Polar moment of inertia `J̄ = πR̄⁴/2`, m⁴.
    pub polar: f64,
}

impl BondGeometry {
    /// The cross-section of a bond of radius `radius` (m, > 0).
    pub fn new(radius: f64) -> Result<BondGeometry> {
        let r = positive("bond.radius", radius)?;
        let inertia = 0.25 * PI * r.powi(4);
        Ok(BondGeometry {
            radius: r,
            area: PI * r * r,
            inertia,
            polar: 2.0 * inertia,
        })
    }
}

/// The properties of a bond for one cycle, as a [`super::BondModel`] returns them.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BondProperties {
    /// Normal stiffness per area `k̄_n`, Pa/m (> 0). Mortar law: `E*/L`.
    pub normal_stiffness: f64,
    /// Shear stiffness per area `k̄_s`, Pa/m (> 0).
    pub shear_stiffness: f64,
    /// Bond radius `R̄`, m (> 0).
    pub radius: f64,
    /// Tensile strength `σ̄_c`, Pa (> 0).
    pub tensile_strength: f64,
    /// Cohesion `c̄`, Pa (> 0).
    pub cohesion: f64,
    /// Friction angle `φ̄`, rad, in `[0, π/2)`.
    pub friction_angle: f64,
    /// Moment contribution factor `β̄`, dimensionless, in `[0, 1]` (PFC default 1).
    pub moment_factor: f64,
    /// Normal viscosity per area `η̄_n` of the Kelvin–Voigt dashpot, Pa·s/m (≥ 0).
    pub normal_viscosity: f64,
}

impl BondProperties {
    /// Checks every field; the error names the field and its value.
    pub fn check(&self) -> Result<()> {
        positive("bond.normal_stiffness", self.normal_stiffness)?;
        positive("bond.shear_stiffness", self.shear_stiffness)?;
        positive("bond.radius", self.radius)?;
        positive("bond.tensile_strength", self.tensile_strength)?;
        positive("bond.cohesion", self.cohesion)?;
        if !(self.friction_angle.is_finite()
            && self.friction_angle >= 0.0
            && self.friction_angle < FRAC_PI_2)
        {
            return Err(DemError::InvalidParameter {
                field: "bond.friction_angle",
                value: self.friction_angle,
                reason: "must be finite, in radians, in [0, pi/2)",
            });
        }
        in_range(
            "bond.moment_factor",
            self.moment_factor,
            0.0,
            1.0,
            "must be finite and in [0, 1]",
        )?;
        non_negative("bond.normal_viscosity", self.normal_viscosity)?;
        Ok(())
    }

    /// The cross-section of radius [`BondProperties::radius`].
    pub fn geometry(&self) -> Result<BondGeometry> {
        BondGeometry::new(self.radius)
    }
}

/// The relative motion of one step, in the current contact frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BondIncrement {
    /// Current unit normal `n`, from body `i` to body `j` (dimensionless, |n| = 1).
    pub normal: Vector3<f64>,
    /// Normal opening `Δδ_n`, m, positive when the bodies move apart.
    pub opening: f64,
    /// Tangential displacement of `j` relative to `i` at the contact point, m (its part
    /// along `n`, if any, is removed).
    pub shear: Vector3<f64>,
    /// Relative rotation `(ω_j − ω_i)·Δt`, rad.
    pub rotation: Vector3<f64>,
    /// Rigid spin of the pair about `n` over the step, `½(ω_i + ω_j)·n Δt`, rad: turns
    /// the vector state with the pair (PFC's frame update); 0 ignores it.
    pub frame_spin: f64,
    /// The time step `Δt`, s (> 0), for the dashpot rate.
    pub dt: f64,
}

/// The accumulated (elastic) state of an intact bond, in its current frame; forces and
/// moments are those on body `i`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BondState {
    normal: Vector3<f64>,
    normal_force: NormalForce,
    shear_force: Vector3<f64>,
    twist_moment: f64,
    bending_moment: Vector3<f64>,
}

impl BondState {
    fn zero(normal: Vector3<f64>) -> BondState {
        BondState {
            normal,
            normal_force: NormalForce::ZERO,
            shear_force: Vector3::zeros(),
            twist_moment: 0.0,
            bending_moment: Vector3::zeros(),
        }
    }

    /// The normal of the frame the state is held in (unit, from `i` to `j`).
    pub fn frame_normal(&self) -> Vector3<f64> {
        self.normal
    }

    /// Elastic normal force `F̄_n` (spring part, without the dashpot), N.
    pub fn normal_force(&self) -> NormalForce {
        self.normal_force
    }

    /// Shear force `F̄_s` on body `i`, N (in the tangent plane).
    pub fn shear_force(&self) -> Vector3<f64> {
        self.shear_force
    }

    /// Twist moment `M̄_t` on body `i` about `n`, N·m.
    pub fn twist_moment(&self) -> f64 {
        self.twist_moment
    }

    /// Bending moment `M̄_b` on body `i`, N·m (in the tangent plane).
    pub fn bending_moment(&self) -> Vector3<f64> {
        self.bending_moment
    }
}

/// Peripheral and mean stresses of a bond at its strength check.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct PeripheralStresses {
    /// Mean normal stress `σ = F̄_n/Ā`, Pa, **tension positive**.
    pub mean_normal: f64,
    /// Peripheral normal stress `σ̄ = F̄_n/Ā + β̄|M̄_b|R̄/Ī`, Pa, tension positive.
    pub tensile: f64,
    /// Peripheral shear stress `τ̄ = |F̄_s|/Ā + β̄|M̄_t|R̄/J̄`, Pa.
    pub shear: f64,
    /// Mohr–Coulomb shear strength `τ̄_c = c̄ − σ·tan φ̄`, Pa.
    pub shear_strength: f64,
}

/// The force and moment a bond exerts on body `i` (body `j` gets the opposite force).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct BondLoad {
    /// Force on body `i`, N: `F̄_n n + F̄_s` with `F̄_n` tension positive.
    pub force_on_i: Vector3<f64>,
    /// Shear part `F̄_s` of that force, N.
    pub shear_on_i: Vector3<f64>,
    /// Bond moment on body `i`, N·m: `M̄_t n + M̄_b` (body `j` gets its opposite).
    pub moment_on_i: Vector3<f64>,
}

impl BondLoad {
    /// Torques on `i` and `j` (N·m) for contact-point distances `a_i`, `a_j` (m) from
    /// the centres along `n` and `−n`: `a_i n × F̄_s + M̄` and `a_j n × F̄_s − M̄`.
    pub fn torques(&self, normal: &Vector3<f64>, a_i: f64, a_j: f64) -> [Vector3<f64>; 2] {
        let arm = normal.cross(&self.shear_on_i);
        [arm * a_i + self.moment_on_i, arm * a_j - self.moment_on_i]
    }
}

/// What one update did.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BondOutcome {
    /// Whether the bond is intact after the update.
    pub intact: bool,
    /// Set when the bond broke in this update.
    pub broke: Option<BondBreak>,
    /// Total normal force checked (spring plus dashpot), N.
    pub normal_force: NormalForce,
    /// Magnitude of the shear force checked, N.
    pub shear_force: f64,
    /// The stresses checked against the strengths.
    pub stresses: PeripheralStresses,
    /// What the bond exerts after the update (zero when broken).
    pub load: BondLoad,
}

impl BondOutcome {
    fn idle() -> BondOutcome {
        BondOutcome {
            intact: false,
            broke: None,
            normal_force: NormalForce::ZERO,
            shear_force: 0.0,
            stresses: PeripheralStresses::default(),
            load: BondLoad::default(),
        }
    }
}

/// Stiffnesses a bond adds to its two bodies.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BondStiffness {
    /// Normal `k̄_nĀ`, N/m.
    pub normal: f64,
    /// Shear `k̄_sĀ`, N/m.
    pub shear: f64,
    /// Twist `k̄_sJ̄`, N·m/rad.
    pub twist: f64,
    /// Bending `k̄_nĪ`, N·m/rad.
    pub bending: f64,
}

/// A linear parallel bond between bodies `i` and `j`: its elastic state, or why it broke.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ParallelBond {
    state: BondState,
    broken: Option<BondBreak>,
}

fn unit_normal(normal: &Vector3<f64>) -> Result<Vector3<f64>> {
    finite_vec("bond.normal", normal)?;
    let len = normal.norm();
    // A unit normal to round-off; anything else is a caller's bug, not a direction.
    if (len - 1.0).abs() > 1e-6 {
        return Err(DemError::InvalidParameter {
            field: "bond.normal",
            value: len,
            reason: "the normal must be a unit vector (|n| = 1 within 1e-6)",
        });
    }
    Ok(normal / len)
}

/// `v` carried from the frame of normal `from` to that of `to` by the smallest rotation
/// taking `from` onto `to` (Rodrigues, `w = from × to`, `c = from·to`:
/// `v' = c v + w × v + w (w·v)/(1 + c)`), then projected on the plane `⟂ to`.
fn carry(v: &Vector3<f64>, from: &Vector3<f64>, to: &Vector3<f64>) -> Vector3<f64> {
    let c = from.dot(to);
    let rotated = if c > -1.0 + 1e-12 {
        let w = from.cross(to);
        v * c + w.cross(v) + w * (w.dot(v) / (1.0 + c))
    } else {
        // A normal reversed within one step has no defined rotation; keep the vector.
        *v
    };
    rotated - to * rotated.dot(to)
}

impl ParallelBond {
    /// A new intact bond with zero force and moment, in the frame of unit `normal`.
    pub fn new(normal: &Vector3<f64>) -> Result<ParallelBond> {
        Ok(ParallelBond {
            state: BondState::zero(unit_normal(normal)?),
            broken: None,
        })
    }

    /// A broken bond, as one that broke by `broke` with its frame at unit `normal` (its
    /// state: zero in that frame); the engine restores a retired bond with it.
    pub(crate) fn broken_in(normal: Vector3<f64>, broke: BondBreak) -> ParallelBond {
        ParallelBond {
            state: BondState::zero(normal),
            broken: Some(broke),
        }
    }

    /// Whether the bond is intact.
    pub fn is_intact(&self) -> bool {
        self.broken.is_none()
    }

    /// How the bond broke, if it did.
    pub fn broken(&self) -> Option<BondBreak> {
        self.broken
    }

    /// The elastic state (zero once broken).
    pub fn state(&self) -> &BondState {
        &self.state
    }

    /// Forms the bond again with zero force and moment (re-gluing), in the frame of unit
    /// `normal`.
    pub fn reform(&mut self, normal: &Vector3<f64>) -> Result<()> {
        *self = ParallelBond::new(normal)?;
        Ok(())
    }

    /// Translational and rotational stiffnesses of an intact bond with `properties`.
    pub fn stiffnesses(properties: &BondProperties) -> Result<BondStiffness> {
        properties.check()?;
        let g = properties.geometry()?;
        Ok(BondStiffness {
            normal: properties.normal_stiffness * g.area,
            shear: properties.shear_stiffness * g.area,
            twist: properties.shear_stiffness * g.polar,
            bending: properties.normal_stiffness * g.inertia,
        })
    }

    /// One cycle: carry the state into the frame of `inc.normal`, add the increments,
    /// compute the peripheral stresses and check tension, then shear. A broken bond
    /// stays broken and exerts nothing (only the contact law acts).
    pub fn update(
        &mut self,
        properties: &BondProperties,
        inc: &BondIncrement,
    ) -> Result<BondOutcome> {
        if self.broken.is_some() {
            return Ok(BondOutcome::idle());
        }
        properties.check()?;
        let n = unit_normal(&inc.normal)?;
        if !inc.opening.is_finite() {
            return Err(DemError::InvalidParameter {
                field: "bond_increment.opening",
                value: inc.opening,
                reason: "must be finite",
            });
        }
        finite_vec("bond_increment.shear", &inc.shear)?;
        finite_vec("bond_increment.rotation", &inc.rotation)?;
        let dt = positive("bond_increment.dt", inc.dt)?;
        let g = properties.geometry()?;
        let (kn, ks) = (properties.normal_stiffness, properties.shear_stiffness);

        let s = &mut self.state;
        if !inc.frame_spin.is_finite() {
            return Err(DemError::InvalidParameter {
                field: "bond_increment.frame_spin",
                value: inc.frame_spin,
                reason: "must be finite",
            });
        }
        let (sin, cos) = inc.frame_spin.sin_cos();
        let spin = |v: Vector3<f64>| v * cos + n.cross(&v) * sin;
        let shear_prev = spin(carry(&s.shear_force, &s.normal, &n));
        let bending_prev = spin(carry(&s.bending_moment, &s.normal, &n));
        let d_shear = inc.shear - n * inc.shear.dot(&n);
        let twist = inc.rotation.dot(&n);
        let d_bend = inc.rotation - n * twist;

        s.normal = n;
        s.normal_force = NormalForce(s.normal_force.0 + kn * g.area * inc.opening);
        s.shear_force = shear_prev + d_shear * (ks * g.area);
        s.twist_moment += ks * g.polar * twist;
        s.bending_moment = bending_prev + d_bend * (kn * g.inertia);

        let dashpot = properties.normal_viscosity * g.area * inc.opening / dt;
        let total_normal = s.normal_force.0 + dashpot;
        let beta = properties.moment_factor;
        let mean_normal = total_normal / g.area;
        let shear_mag = s.shear_force.norm();
        let stresses = PeripheralStresses {
            mean_normal,
            tensile: mean_normal + beta * s.bending_moment.norm() * g.radius / g.inertia,
            shear: shear_mag / g.area + beta * s.twist_moment.abs() * g.radius / g.polar,
            shear_strength: properties.cohesion - mean_normal * properties.friction_angle.tan(),
        };
        let broke = if stresses.tensile >= properties.tensile_strength {
            Some(BondBreak::Tension)
        } else if stresses.shear >= stresses.shear_strength {
            Some(BondBreak::Shear)
        } else {
            None
        };
        let load = if broke.is_some() {
            BondLoad::default()
        } else {
            BondLoad {
                force_on_i: n * total_normal + s.shear_force,
                shear_on_i: s.shear_force,
                moment_on_i: n * s.twist_moment + s.bending_moment,
            }
        };
        let outcome = BondOutcome {
            intact: broke.is_none(),
            broke,
            normal_force: NormalForce(total_normal),
            shear_force: shear_mag,
            stresses,
            load,
        };
        if broke.is_some() {
            *s = BondState::zero(n);
            self.broken = broke;
        }
        Ok(outcome)
    }
}
