//! `bonded-bed`: a bonded bed of spheres pulled up and sheared by its top layer, in
//! `dem-core` and in Yade (Debian package `yade`, 2023.02: `CohFrictMat`,
//! `Ip2_CohFrictMat_CohFrictMat_CohFrictPhys`, `Law2_ScGeom6D_CohFrictPhys_CohesionMoment`)
//! side by side in one call.
//!
//! **The bed.** `n_x × n_y × n_z` spheres on a simple cubic lattice of pitch
//! `p = 2.3 mm`, each centre moved by up to ±0.02 mm per axis and each radius drawn
//! uniformly in `[0.9, 1.1] mm` (seeded), ρ = 2500 kg/m³. No two spheres overlap: the
//! gaps between lattice neighbours lie in [0.06, 0.55] mm, those of diagonal neighbours
//! above 0.99 mm. One bond joins every pair of lattice neighbours: ours are made by
//! [`dem_core::World::bond_touching`] with a gap rule of 0.75 mm, then the very same
//! pairs (by body id) are written for Yade, which makes them with
//! `utils.createInteraction`; both codes read the same positions and radii (a text file
//! written with Rust's shortest round-trip formatting, which Python's `float` reads
//! back to the same bits). The bottom layer is held still, the top layer moves at
//! `v = (0.01, 0, 0.02)` m/s; no gravity, no damping (Yade's `NewtonIntegrator`
//! damping 0, ours [`dem_core::Damping::none`]), `Δt = 1 µs` in both, a fixed number
//! of steps.
//!
//! **Yade's bond** (2023.02 sources, `pkg/dem/CohesiveFrictionalContactLaw.cpp`), for
//! spheres of radii `R₁`, `R₂` of one `CohFrictMat` (`young` E, `poisson` ν_Y, which
//! Yade uses as the ratio `k_s/k_n`, not as Poisson's ratio; `normalCohesion` σ_Y,
//! `shearCohesion` τ_Y, `frictionAngle` φ, `alphaKr` α_r, `alphaKtw` α_tw):
//!
//! - `k_n = 2E R₁R₂/(R₁ + R₂)`, `k_s = ν_Y k_n` (N/m); `k_r = R₁R₂ k_s α_r`,
//!   `k_tw = R₁R₂ k_s α_tw` (N·m/rad);
//! - `F_n = k_n (u_n − u_p)`, compression positive, `u_n` the penetration depth (minus
//!   the gap); `u_p` (`unp`) is set to each pair's initial `u_n`, so that every bond
//!   starts free of stress at its gap, as ours do;
//! - tension (`fragile`): the bond breaks (the interaction is erased) when
//!   `−F_n > σ_Y·min(R₁, R₂)²`;
//! - shear: `F_s ← F_s − k_s Δu_s`; the bond breaks when
//!   `|F_s| > τ_Y·min(R₁, R₂)² + F_n tan φ`;
//! - moments (`momentRotationLaw`, `useIncrementalForm`): `M_b ← M_b − k_r Δθ_b`,
//!   `M_t ← M_t − k_tw Δθ_t`, elastic without limit (`etaRoll = etaTwist = −1`); they
//!   never break a bond.
//!
//! **Ours** (the parallel bond of [`dem_core::bond`]), from the two radii by
//! [`YadeBond`] with `R̄ = √(R₁R₂)`, `Ā = πR̄²`, `Ī = πR̄⁴/4`, `J̄ = πR̄⁴/2`:
//!
//! - `k̄_n = k_n/Ā` ⇒ `k̄_nĀ = k_n`; `k̄_s = ν_Y k̄_n` ⇒ `k̄_sĀ = k_s`;
//! - bending `k̄_nĪ = k_n R̄²/4 = k_s R₁R₂/(4ν_Y)` ⇒ `α_r = 1/(4ν_Y)`; twist
//!   `k̄_sJ̄ = k_s R̄²/2` ⇒ `α_tw = 1/2` (the geometric-mean radius is what makes both
//!   hold for every pair with one `α` per material, as Yade's rule needs);
//! - `σ̄_c = σ_Y min(R₁, R₂)²/Ā` ⇒ break at `F̄_n = σ_Y min(R₁, R₂)²`, with the moment
//!   factor `β̄ = 0` (the moments add nothing to the rim stress: Yade's moments never
//!   break a bond);
//! - `c̄ = τ_Y min(R₁, R₂)²/Ā`, `φ̄ = φ` ⇒ break at
//!   `|F̄_s| = τ_Y min(R₁, R₂)² + F_comp tan φ` (tension lowers it in both).
//!
//! Kinematics agree: Yade's `ScGeom` with `avoidGranularRatcheting = False` takes the
//! relative velocity at the contact point with the lever arms `R_i − u_n/2` (ours:
//! `R_i + g/2`, the same), both turn the shear force with the pair's mean spin about
//! the normal, both integrate with leapfrog (velocity Verlet): from rest with no force
//! at the start, the two give the same sequence of positions in exact arithmetic. The
//! drivers: Yade blocks all six degrees of freedom of the bottom and top layers and
//! gives the top its velocity; ours fixes the bottom layer and makes the top layer of a
//! material 10⁹ times denser started at `v` (bond forces of ~0.1 N change its speed by
//! ~10⁻⁶ of `v` over the run: the `top_layer_displacement` row checks it).
//!
//! **What differs, and why the break counts agree closely but not exactly.**
//! (1) Yade's one spring is both contact and bond; ours adds a contact law in parallel
//! (linear, `k_n = E R₀`, `k_s = ν_Y k_n`, Coulomb `μ = tan φ`), which acts only
//! where spheres overlap: none do before a bond breaks. After a break, a tension-broken
//! pair is erased in Yade and carries nothing in ours until it overlaps; a shear-broken
//! pair in Yade keeps `F_n = k_n(u_n − u_p)` in compression relative to its initial
//! gap until it opens, where ours has no force unless the spheres touch. Neither code
//! forms new bonds during the run. (2) Yade turns the shear force and the moments into
//! the new frame to first order (`ScGeom::rotate`), ours by the exact smallest rotation;
//! Yade's normal force is total (`k_n(d₀ − d)`), ours incremental (`Σ k_n v_c·n Δt`):
//! they differ at second order in the rotation of the bond axis. (3) Forces are summed
//! in different orders. Before the first break the two runs agree up to these
//! second-order terms and round-off; each break then sends a wave through its
//! neighbours that amplifies any difference, so the counts agree in the large, not bond
//! for bond: within a few per cent is the expectation (a smoke run of 8 × 8 × 12
//! spheres, 1,000 steps: 112 broken in ours, 110 in Yade, 1.8 %).
//!
//! **Step count.** Yade's loop computes the forces of the current positions and then
//! moves the bodies; ours moves them and then computes the forces. After `N` of our
//! steps the bonds have been checked at positions 1 … `N`; Yade needs `N + 1` steps for
//! the same, so it runs one step more (its rates are per step it ran).
//!
//! **Rows.** Ours on each thread count of `ctx.threads` (median wall time of 3 runs at
//! full size): `bond_updates_per_s_threads_{t}` (intact bonds summed over the steps per
//! second), `steps_per_s_threads_{t}`, `bonds_broken` (tension and shear), and
//! `identical_across_threads`. Yade with `-j1` (and `-j2` when it runs):
//! `peer_bond_updates_per_s` (its real interactions summed over the steps, sampled every
//! 10 steps, per second: the bonds plus the few broken pairs its law still updates),
//! `peer_steps_per_s`, `peer_bonds_broken` (bonds made minus interactions still
//! cohesive), the ratios `bond_updates_ratio_to_peer_threads_{t}` (ours over Yade's
//! `-j1`) and `bonds_broken_relative_difference`. `peer_yade_available` is 0 when a
//! full run with peers finds no `yade` on the `PATH`.
//!
//! Quick (`cargo test`): 4 × 4 × 6 spheres, 100 steps, no Yade; checked rows: the bond
//! count of the lattice, the first-step force of one top bond against Yade's
//! `k_n(v·n)Δt`, our kernel's break forces and bending and twist stiffnesses against
//! Yade's `σ_Y min(R)²`, `τ_Y min(R)²`, `k_r`, `k_tw`, and the top layer's travel.

use crate::case::{Case, CaseError, Context, err};
use crate::cases::dem::bench::on_threads;
use crate::record::Row;
use dem_core::bond::{
    BondBreak, BondIncrement, BondModel, BondProperties, BondQuery, GapRule, ParallelBond,
};
use dem_core::na::{Point3, Vector3};
use dem_core::{
    BodyBuilder, ContactModel, Damping, LinearSpringDashpot, Material, MaterialTable, Params,
    World, step,
};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;
use std::fmt::Write as _;
use std::path::Path;
use std::sync::Arc;
use std::time::Instant;

/// Mean sphere radius `R₀`, m, and the relative spread of the radii (uniform in
/// `R₀(1 ± SPREAD)`).
const R0: f64 = 1.0e-3;
const SPREAD: f64 = 0.1;
/// Lattice pitch, m: above the largest diameter, 2.2 mm, so that no two spheres overlap.
const PITCH: f64 = 2.3e-3;
/// Largest displacement of a centre per axis, m.
const JITTER: f64 = 2.0e-5;
/// Gap (m) under which the set-up bonds a pair: above the largest gap of lattice
/// neighbours (0.5 mm + twice the jitter per axis), below the smallest gap of diagonal
/// neighbours (√2·2.3 − 2.2 − jitter terms ≈ 0.99 mm).
const BOND_GAP: f64 = 0.75e-3;
/// The formation rule of the run: a bond would form only at an overlap of 0.5 mm,
/// which bonded spheres of ~1 mm never reach: no new bonds, as in Yade.
const NO_NEW_BONDS: f64 = -0.5e-3;
/// Density, kg/m³, and the factor that makes the top layer a kinematic driver.
const RHO: f64 = 2500.0;
const DRIVER_DENSITY_FACTOR: f64 = 1.0e9;
/// Yade's `young` E (Pa), `poisson` ν_Y (its ratio `k_s/k_n`), `normalCohesion` σ_Y and
/// `shearCohesion` τ_Y (Pa), `frictionAngle` φ (rad).
const YOUNG: f64 = 1.0e8;
const KS_OVER_KN: f64 = 0.4;
const NORMAL_COHESION: f64 = 1.0e5;
const SHEAR_COHESION: f64 = 1.0e5;
const FRICTION_ANGLE: f64 = 0.5235987755982988; // 30°
/// Yade's `alphaKr = 1/(4ν_Y)` and `alphaKtw = 1/2` (module docs).
const ALPHA_KR: f64 = 1.0 / (4.0 * KS_OVER_KN);
const ALPHA_KTW: f64 = 0.5;
/// Time step, s: a fifth of Yade's `PWaveTimeStep` `R_min √(ρ/E)` = 4.5 µs, and below
/// our critical step (about 5 µs with six bonds per sphere).
const DT: f64 = 1.0e-6;
/// Velocity of the top layer, m/s: up and along x.
const PULL: [f64; 3] = [0.01, 0.0, 0.02];
/// Verlet skin, m.
const SKIN: f64 = 2.0e-4;

/// What a sphere of the bed is: free, held still (bottom layer) or driven (top layer).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Role {
    Free = 0,
    Held = 1,
    Driven = 2,
}

/// One sphere of the bed: centre (m), radius (m), role.
#[derive(Debug, Clone, Copy)]
struct Sphere {
    centre: [f64; 3],
    radius: f64,
    role: Role,
}

/// The jittered polydisperse lattice of the module docs (`n = [n_x, n_y, n_z]`),
/// spheres in x-fastest order (their index is their body id in both codes).
fn bed(n: [usize; 3], seed: u64) -> Vec<Sphere> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut out = Vec::with_capacity(n[0] * n[1] * n[2]);
    for iz in 0..n[2] {
        for iy in 0..n[1] {
            for ix in 0..n[0] {
                let mut at =
                    |k: usize| (k as f64 + 0.5) * PITCH + rng.random_range(-JITTER..JITTER);
                let centre = [at(ix), at(iy), at(iz)];
                let radius = R0 * (1.0 + rng.random_range(-SPREAD..SPREAD));
                let role = match iz {
                    0 => Role::Held,
                    z if z + 1 == n[2] => Role::Driven,
                    _ => Role::Free,
                };
                out.push(Sphere {
                    centre,
                    radius,
                    role,
                });
            }
        }
    }
    out
}

/// Bonds between lattice neighbours of an `n_x × n_y × n_z` lattice.
fn lattice_bonds(n: [usize; 3]) -> usize {
    let [x, y, z] = n;
    (x - 1) * y * z + x * (y - 1) * z + x * y * (z - 1)
}

/// Yade's `k_n = 2E R₁R₂/(R₁ + R₂)` of one `CohFrictMat`, N/m.
fn yade_kn(r1: f64, r2: f64) -> f64 {
    2.0 * YOUNG * r1 * r2 / (r1 + r2)
}

/// Yade's `CohFrictPhys` for spheres of one `CohFrictMat`, as our parallel bond (module
/// docs for the equations).
#[derive(Debug, Clone, Copy)]
pub struct YadeBond;

impl YadeBond {
    /// The bond between spheres of radii `r1`, `r2` (m).
    pub fn between(r1: f64, r2: f64) -> BondProperties {
        let radius = (r1 * r2).sqrt();
        let area = PI * radius * radius;
        let min2 = r1.min(r2).powi(2);
        let kn = yade_kn(r1, r2) / area;
        BondProperties {
            normal_stiffness: kn,
            shear_stiffness: KS_OVER_KN * kn,
            radius,
            tensile_strength: NORMAL_COHESION * min2 / area,
            cohesion: SHEAR_COHESION * min2 / area,
            friction_angle: FRICTION_ANGLE,
            moment_factor: 0.0,
            normal_viscosity: 0.0,
        }
    }
}

impl BondModel for YadeBond {
    fn properties(&self, q: &BondQuery) -> dem_core::Result<BondProperties> {
        let [r1, r2] = q.equivalent_radius;
        Ok(YadeBond::between(r1, r2))
    }
}

/// Our world of `spheres` (body id = index) and the parameters of its run, bonded at
/// every lattice neighbour; returns the world, the run parameters and the bonds made.
fn our_bed(spheres: &[Sphere]) -> Result<(World, Params, usize), CaseError> {
    let mu = FRICTION_ANGLE.tan();
    let mat = |rho: f64| {
        Material::new(YOUNG, 0.3, rho)
            .and_then(|m| m.with_friction(mu))
            .map_err(err("material"))
    };
    let table = MaterialTable::new(vec![mat(RHO)?, mat(RHO * DRIVER_DENSITY_FACTOR)?])
        .map_err(err("materials"))?;
    let mut w = World::new(table);
    let v = Vector3::from(PULL);
    for (k, s) in spheres.iter().enumerate() {
        let b = BodyBuilder::sphere(s.radius)
            .position(Point3::from(s.centre))
            .id(k as u64)
            .fixed(s.role == Role::Held);
        let b = match s.role {
            Role::Driven => b.material(1).velocity(v),
            _ => b,
        };
        w.add_body(b).map_err(err("sphere"))?;
    }
    let kn = yade_kn(R0, R0);
    let law = LinearSpringDashpot::fixed(kn, KS_OVER_KN * kn).map_err(err("contact law"))?;
    let params = |gap: f64| -> Result<Params, CaseError> {
        Ok(Params::new(DT, ContactModel::Linear(law))
            .and_then(|p| p.with_skin(SKIN))
            .map_err(err("params"))?
            .with_damping(Damping::none())
            .with_bonds(
                Arc::new(YadeBond),
                Arc::new(GapRule::new(gap).map_err(err("gap rule"))?),
            ))
    };
    let made = w
        .bond_touching(&params(BOND_GAP)?)
        .map_err(err("bond set-up"))?;
    Ok((w, params(NO_NEW_BONDS)?, made))
}

/// What one of our runs gave.
struct OurRun {
    seconds: f64,
    updates: f64,
    broken_tension: u64,
    broken_shear: u64,
    world: World,
}

/// `steps` steps of `p` from a copy of `bed` on `threads` threads: wall time, bond
/// updates (intact bonds at the start of each step, summed) and breaks.
fn run_ours(bed: &World, p: &Params, steps: u64, threads: usize) -> Result<OurRun, CaseError> {
    let mut w = bed.clone();
    let mut intact = w.bonds().intact() as u64;
    let mut updates = 0u64;
    let start = Instant::now();
    on_threads(threads, || -> Result<(), CaseError> {
        for _ in 0..steps {
            updates += intact;
            step(p, &mut w).map_err(err("step"))?;
            intact = w.bonds().counters().intact;
        }
        Ok(())
    })??;
    let seconds = start.elapsed().as_secs_f64();
    let t = w.bonds().totals();
    Ok(OurRun {
        seconds,
        updates: updates as f64,
        broken_tension: t.broken_tension,
        broken_shear: t.broken_shear,
        world: w,
    })
}

/// Bits of every body's position and velocity.
fn bits(w: &World) -> Vec<u64> {
    let b = w.bodies();
    (0..b.len())
        .flat_map(|i| {
            let (x, v) = (b.position(i).coords, b.velocity(i));
            [x.x, x.y, x.z, v.x, v.y, v.z].map(f64::to_bits)
        })
        .collect()
}

/// The position of the body with global id `id`.
fn position_of(w: &World, id: u64) -> Result<Vector3<f64>, CaseError> {
    let i = w
        .bodies()
        .index_of(id)
        .ok_or_else(|| CaseError(format!("no body {id}")))?;
    Ok(w.bodies().position(i).coords)
}

/// After one step from rest, the bond between the first top sphere and the sphere below
/// it against Yade's `F_n = k_n·(v·n)·Δt`: the top moved by `vΔt`, the one below not
/// (no force acted at the start), `n` the bond axis after the step.
fn first_step_force(
    bed: &World,
    p: &Params,
    spheres: &[Sphere],
    n: [usize; 3],
) -> Result<Row, CaseError> {
    let layer = n[0] * n[1];
    let top = (n[2] - 1) * layer;
    let below = top - layer;
    let mut w = bed.clone();
    step(p, &mut w).map_err(err("first step"))?;
    let d = position_of(&w, top as u64)? - position_of(&w, below as u64)?;
    let axis = d / d.norm();
    let expected =
        yade_kn(spheres[top].radius, spheres[below].radius) * Vector3::from(PULL).dot(&axis) * DT;
    let got = w
        .bonds()
        .get(below as u64, top as u64)
        .map(|b| b.state().normal_force().tension())
        .ok_or_else(|| CaseError("the top sphere is not bonded to the one below".into()))?;
    // 1e-12: one increment, k̄_nĀ·(v·n)Δt against k_n(v·n)Δt: round-off of a few
    // products only; a wrong mapping (area, radius, mean) is off by O(1).
    Ok(Row::relative(
        "first_step_bond_tension",
        got,
        expected,
        1e-12,
        "N",
    ))
}

/// Our kernel with [`YadeBond`] for radii 0.9 and 1.1 mm against Yade's break forces
/// and rotational stiffnesses.
fn kernel_rows() -> Result<Vec<Row>, CaseError> {
    let (r1, r2) = (0.9e-3, 1.1e-3);
    let p = YadeBond::between(r1, r2);
    let kn = yade_kn(r1, r2);
    let ks = KS_OVER_KN * kn;
    let s = ParallelBond::stiffnesses(&p).map_err(err("stiffnesses"))?;
    let f_t = NORMAL_COHESION * r1.min(r2).powi(2);
    let f_s = SHEAR_COHESION * r1.min(r2).powi(2);
    // 2000 increments to the break: one increment overshoots by ≤ 1/2000.
    let steps = 2000.0;
    let pull = |opening: f64, shear: f64| -> Result<dem_core::bond::BondOutcome, CaseError> {
        let mut b = ParallelBond::new(&Vector3::z()).map_err(err("bond"))?;
        let inc = BondIncrement {
            normal: Vector3::z(),
            opening,
            shear: Vector3::x() * shear,
            rotation: Vector3::zeros(),
            frame_spin: 0.0,
            dt: DT,
        };
        for _ in 0..4000 {
            let o = b.update(&p, &inc).map_err(err("bond update"))?;
            if o.broke.is_some() {
                return Ok(o);
            }
        }
        Err(CaseError("the kernel's bond did not break".into()))
    };
    let t = pull(f_t / kn / steps, 0.0)?;
    let sh = pull(0.0, f_s / ks / steps)?;
    let mode = |o: &dem_core::bond::BondOutcome, m: BondBreak| {
        if o.broke == Some(m) { 1.0 } else { 0.0 }
    };
    Ok(vec![
        // 1e-12: the same closed forms evaluated two ways; any wrong factor is O(1).
        Row::relative("kernel_normal_stiffness", s.normal, kn, 1e-12, "N/m"),
        Row::relative("kernel_shear_stiffness", s.shear, ks, 1e-12, "N/m"),
        Row::relative(
            "kernel_bending_stiffness",
            s.bending,
            r1 * r2 * ks * ALPHA_KR,
            1e-12,
            "N*m/rad",
        ),
        Row::relative(
            "kernel_twist_stiffness",
            s.twist,
            r1 * r2 * ks * ALPHA_KTW,
            1e-12,
            "N*m/rad",
        ),
        // 1e-3: the break overshoots by at most one increment, 1/2000 of the force.
        Row::relative(
            "kernel_tension_break_force",
            t.normal_force.tension(),
            f_t,
            1e-3,
            "N",
        ),
        Row::absolute(
            "kernel_broke_in_tension",
            mode(&t, BondBreak::Tension),
            1.0,
            0.0,
            "1",
        ),
        Row::relative("kernel_shear_break_force", sh.shear_force, f_s, 1e-3, "N"),
        Row::absolute(
            "kernel_broke_in_shear",
            mode(&sh, BondBreak::Shear),
            1.0,
            0.0,
            "1",
        ),
    ])
}

/// The bed file both codes read: `x y z r role` per sphere (role 0 free, 1 held, 2
/// driven), Rust's shortest round-trip decimal forms.
fn bed_file(spheres: &[Sphere]) -> String {
    let mut s = String::with_capacity(spheres.len() * 90);
    for b in spheres {
        let [x, y, z] = b.centre;
        let _ = writeln!(s, "{x} {y} {z} {} {}", b.radius, b.role as u8);
    }
    s
}

/// The bonded pairs of `w` by body id, one `a b` line each.
fn pairs_file(w: &World) -> String {
    let mut s = String::new();
    for ([a, b], _) in w.bonds().iter() {
        let _ = writeln!(s, "{a} {b}");
    }
    s
}

/// The Yade script of the run: reads `bed.txt` and `pairs.txt` from its directory, runs
/// `steps` steps and prints one `BONDED-BED key=value …` line.
fn yade_script(steps: u64) -> String {
    let [vx, vy, vz] = PULL;
    format!(
        r#"# bonded-bed peer: the bed and bonds of dem-core's bonded-bed case in Yade.
import time
from yade import *
from yade import utils

mat = O.materials.append(CohFrictMat(
    young={YOUNG:e}, poisson={KS_OVER_KN:e}, density={RHO:e},
    frictionAngle={FRICTION_ANGLE:e},
    normalCohesion={NORMAL_COHESION:e}, shearCohesion={SHEAR_COHESION:e},
    isCohesive=True, fragile=True, momentRotationLaw=True,
    alphaKr={ALPHA_KR:e}, alphaKtw={ALPHA_KTW:e}, etaRoll=-1.0, etaTwist=-1.0))
roles = []
for line in open('bed.txt'):
    x, y, z, r, role = line.split()
    O.bodies.append(utils.sphere((float(x), float(y), float(z)), float(r), material=mat))
    roles.append(int(role))
O.engines = [
    ForceResetter(),
    InsertionSortCollider([Bo1_Sphere_Aabb()]),
    InteractionLoop(
        [Ig2_Sphere_Sphere_ScGeom6D(avoidGranularRatcheting=False)],
        [Ip2_CohFrictMat_CohFrictMat_CohFrictPhys(setCohesionNow=True)],
        [Law2_ScGeom6D_CohFrictPhys_CohesionMoment(useIncrementalForm=True)]),
    NewtonIntegrator(damping=0.0),
]
O.dt = {DT:e}
bonds = 0
for line in open('pairs.txt'):
    a, b = line.split()
    i = utils.createInteraction(int(a), int(b))
    i.phys.unp = i.geom.penetrationDepth
    bonds += 1
for b, role in zip(O.bodies, roles):
    if role != 0:
        b.state.blockedDOFs = 'xyzXYZ'
    if role == 2:
        b.state.vel = Vector3({vx:e}, {vy:e}, {vz:e})
updates = [0]
def tally():
    updates[0] += 10 * O.interactions.countReal()
O.engines = O.engines + [PyRunner(command='tally()', iterPeriod=10, initRun=True)]
t0 = time.time()
O.run({steps} + 1, True)
seconds = time.time() - t0
intact = sum(1 for i in O.interactions if i.isReal and not i.phys.cohesionBroken)
print('BONDED-BED seconds=%r steps=%d updates=%d bonds=%d intact=%d threads=%d'
      % (seconds, O.iter, updates[0], bonds, intact, O.numThreads), flush=True)
"#
    )
}

/// What Yade's run gave.
struct YadeRun {
    seconds: f64,
    steps: f64,
    updates: f64,
    bonds: f64,
    intact: f64,
}

/// Whether `yade` is an executable file on the `PATH`.
fn yade_on_path() -> bool {
    std::env::var_os("PATH")
        .is_some_and(|paths| std::env::split_paths(&paths).any(|d| d.join("yade").is_file()))
}

/// Runs Yade with `-j{threads}` on the script in `dir`; the figures of its report line.
fn run_yade(dir: &Path, threads: usize) -> Result<YadeRun, CaseError> {
    let out = std::process::Command::new("yade")
        .args(["-n", "-x", &format!("-j{threads}"), "bonded-bed.py"])
        .current_dir(dir)
        .stdin(std::process::Stdio::null())
        .output()
        .map_err(|e| CaseError::from_err("running yade", e))?;
    let text = String::from_utf8_lossy(&out.stdout);
    let Some(line) = text.lines().find(|l| l.starts_with("BONDED-BED ")) else {
        let stderr = String::from_utf8_lossy(&out.stderr);
        let tail: String = stderr
            .lines()
            .rev()
            .take(12)
            .collect::<Vec<_>>()
            .into_iter()
            .rev()
            .collect::<Vec<_>>()
            .join("\n");
        return Err(CaseError(format!(
            "yade -j{threads} printed no report line ({}); stderr ends:\n{tail}",
            out.status
        )));
    };
    let value = |key: &str| -> Result<f64, CaseError> {
        line.split_whitespace()
            .find_map(|kv| kv.strip_prefix(key).and_then(|v| v.strip_prefix('=')))
            .and_then(|v| v.parse::<f64>().ok())
            .ok_or_else(|| CaseError(format!("no '{key}' in yade's line '{line}'")))
    };
    if value("threads")? != threads as f64 {
        return Err(CaseError(format!(
            "yade ran on {} threads, not {threads}: '{line}'",
            value("threads")?
        )));
    }
    Ok(YadeRun {
        seconds: value("seconds")?,
        steps: value("steps")?,
        updates: value("updates")?,
        bonds: value("bonds")?,
        intact: value("intact")?,
    })
}

/// Median of `xs` (non-empty).
fn median(mut xs: Vec<f64>) -> f64 {
    xs.sort_by(f64::total_cmp);
    xs[xs.len() / 2]
}

/// `bonded-bed` (module docs). Full: 20 × 20 × 40 = 16,000 spheres, 46,000 bonds, 2,000
/// steps; quick: 4 × 4 × 6 spheres, 100 steps, no peer.
pub fn bonded_bed(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    let (n, steps, repeats) = if ctx.full() {
        ([20, 20, 40], 2_000u64, 3)
    } else {
        ([4, 4, 6], 100u64, 1)
    };
    let spheres = bed(n, 2018);
    let (world, params, made) = our_bed(&spheres)?;
    let mut rows = vec![
        Row::measured("spheres", spheres.len() as f64, "1"),
        Row::measured("steps", steps as f64, "1"),
        Row::measured("dt", DT, "s"),
        // Every lattice neighbour and nothing else (module docs: the gaps).
        Row::absolute("bonds_made", made as f64, lattice_bonds(n) as f64, 0.0, "1"),
        first_step_force(&world, &params, &spheres, n)?,
    ];
    rows.extend(kernel_rows()?);
    let mut ours: Vec<(usize, OurRun)> = Vec::new();
    for &t in &ctx.threads {
        let mut runs = Vec::with_capacity(repeats);
        for _ in 0..repeats {
            runs.push(run_ours(&world, &params, steps, t)?);
        }
        let secs = median(runs.iter().map(|r| r.seconds).collect());
        let last = runs.pop().ok_or_else(|| CaseError("no run".into()))?;
        rows.push(
            Row::measured(
                &format!("bond_updates_per_s_threads_{t}"),
                last.updates / secs,
                "1/s",
            )
            .with_threads(t),
        );
        rows.push(
            Row::measured(
                &format!("steps_per_s_threads_{t}"),
                steps as f64 / secs,
                "1/s",
            )
            .with_threads(t),
        );
        ours.push((t, last));
    }
    let (_, first) = ours
        .first()
        .ok_or_else(|| CaseError("no thread counts".into()))?;
    let same = ours
        .iter()
        .all(|(_, r)| bits(&r.world) == bits(&first.world));
    let broken = (first.broken_tension + first.broken_shear) as f64;
    rows.push(Row::measured("bonds_broken", broken, "1"));
    rows.push(Row::measured(
        "bonds_broken_tension",
        first.broken_tension as f64,
        "1",
    ));
    rows.push(Row::measured(
        "bonds_broken_shear",
        first.broken_shear as f64,
        "1",
    ));
    rows.push(Row::measured(
        "identical_across_threads",
        if same { 1.0 } else { 0.0 },
        "1",
    ));
    // The heavy top layer travels vΔt per step: 1e-6 bounds the relative change of its
    // speed under bond forces of ~0.1 N on 10⁴ kg over the run (module docs).
    let top = (n[2] - 1) * n[0] * n[1];
    let travel =
        (position_of(&first.world, top as u64)? - Vector3::from(spheres[top].centre)).norm();
    let expected = Vector3::from(PULL).norm() * DT * steps as f64;
    rows.push(Row::relative(
        "top_layer_displacement",
        travel,
        expected,
        1e-6,
        "m",
    ));
    if ctx.peers && ctx.full() {
        rows.extend(yade_rows(ctx, &spheres, &world, steps, &ours, broken)?);
    }
    Ok(rows)
}

/// Yade on the same bed and bonds, `-j1` and (when it runs) `-j2`; rows of the module
/// docs, or `peer_yade_available = 0` when no `yade` is on the `PATH`.
fn yade_rows(
    ctx: &Context,
    spheres: &[Sphere],
    setup: &World,
    steps: u64,
    ours: &[(usize, OurRun)],
    broken: f64,
) -> Result<Vec<Row>, CaseError> {
    if !yade_on_path() {
        return Ok(vec![Row::measured("peer_yade_available", 0.0, "1")]);
    }
    let dir = ctx.scratch.join("bonded-bed");
    std::fs::create_dir_all(&dir).map_err(|e| CaseError::from_err("scratch dir", e))?;
    for (name, text) in [
        ("bed.txt", bed_file(spheres)),
        ("pairs.txt", pairs_file(setup)),
        ("bonded-bed.py", yade_script(steps)),
    ] {
        std::fs::write(dir.join(name), text).map_err(|e| CaseError::from_err("peer input", e))?;
    }
    let mut rows = vec![Row::measured("peer_yade_available", 1.0, "1")];
    let one = run_yade(&dir, 1)?;
    if one.steps != (steps + 1) as f64 || one.bonds != setup.bonds().len() as f64 {
        return Err(CaseError(format!(
            "yade ran {} steps on {} bonds, not {} on {}",
            one.steps,
            one.bonds,
            steps + 1,
            setup.bonds().len()
        )));
    }
    let peer_rate = one.updates / one.seconds;
    let peer_broken = one.bonds - one.intact;
    rows.push(Row::measured("peer_bond_updates_per_s", peer_rate, "1/s").with_threads(1));
    rows.push(Row::measured("peer_steps_per_s", one.steps / one.seconds, "1/s").with_threads(1));
    rows.push(Row::measured("peer_bonds_broken", peer_broken, "1"));
    rows.push(Row::measured(
        "bonds_broken_relative_difference",
        (broken - peer_broken) / peer_broken.max(1.0),
        "1",
    ));
    for (t, r) in ours {
        let rate = r.updates / r.seconds;
        rows.push(
            Row::measured(
                &format!("bond_updates_ratio_to_peer_threads_{t}"),
                rate / peer_rate,
                "1",
            )
            .with_threads(*t),
        );
    }
    // Two OpenMP threads: reported when that run works here; its failure is no error.
    if let Ok(two) = run_yade(&dir, 2) {
        rows.push(
            Row::measured(
                "peer_bond_updates_per_s_j2",
                two.updates / two.seconds,
                "1/s",
            )
            .with_threads(2),
        );
        rows.push(
            Row::measured("peer_steps_per_s_j2", two.steps / two.seconds, "1/s").with_threads(2),
        );
        rows.push(Row::measured(
            "peer_bonds_broken_j2",
            two.bonds - two.intact,
            "1",
        ));
    }
    Ok(rows)
}

/// The bonded-bed benchmark.
pub fn cases() -> Vec<Case> {
    vec![Case::bench(
        "dem-core",
        "bonded-bed",
        "16,000 spheres (radii 0.9-1.1 mm) on a jittered 2.3 mm lattice, one bond at each of the 46,000 lattice-neighbour pairs with Yade's CohFrictPhys stiffness and strength mapped onto the parallel bond, bottom layer held, top layer pulled up and sideways at (0.01, 0, 0.02) m/s for 2,000 steps of 1 us: bond updates/s and steps/s on 1 and 2 threads and bonds broken, beside Yade 2023.02 (CohFrictMat, Law2_ScGeom6D_CohFrictPhys_CohesionMoment) on the same bed in the same call (-j1, -j2).",
        bonded_bed,
    )]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quick_bonded_bed_passes_its_checks() {
        let rows = bonded_bed(&Context::quick()).unwrap_or_else(|e| panic!("{e}"));
        for r in &rows {
            assert!(r.ok(), "{} = {} fails {:?}", r.quantity, r.value, r.check);
        }
    }

    #[test]
    fn a_wrong_bond_radius_fails_the_stiffness_rows() {
        // With R̄ = min(R₁, R₂) instead of √(R₁R₂) the bending stiffness misses Yade's k_r.
        let (r1, r2) = (0.9e-3, 1.1e-3);
        let mut p = YadeBond::between(r1, r2);
        p.normal_stiffness *= p.radius.powi(2) / r1.powi(2);
        p.radius = r1;
        let s = ParallelBond::stiffnesses(&p).unwrap_or_else(|e| panic!("{e}"));
        let ks = KS_OVER_KN * yade_kn(r1, r2);
        let row = Row::relative("b", s.bending, r1 * r2 * ks * ALPHA_KR, 1e-12, "N*m/rad");
        assert!(!row.ok());
    }

    #[test]
    fn lattice_neighbours_are_bonded_and_nothing_else() {
        // The gaps of the module docs: every neighbour pair within BOND_GAP, every
        // diagonal pair beyond it.
        let n = [5, 4, 3];
        let s = bed(n, 7);
        let gap = |a: &Sphere, b: &Sphere| {
            let d: f64 = (0..3).map(|k| (a.centre[k] - b.centre[k]).powi(2)).sum();
            d.sqrt() - a.radius - b.radius
        };
        let mut near = 0;
        for (i, a) in s.iter().enumerate() {
            for b in &s[i + 1..] {
                let g = gap(a, b);
                assert!(g > 0.0, "overlap {g}");
                if g <= BOND_GAP {
                    near += 1;
                }
            }
        }
        assert_eq!(near, lattice_bonds(n));
    }
}
