//! Shrink-and-grow packing, the procedure of Zhou et al. (2018), §3.3 and Fig. 8.
//!
//! 1. The stone budget of the slab ([`crate::slab`]) and the stones per class
//!    ([`crate::stones`]) are drawn; the box is `L × W × H_i`, `H_i` the loose
//!    thickness at the initial air voids `n_i` of the stones drawn,
//!    `H_i = V_drawn/(φ_s L W (1 − n_i))` (the slab's `H (1 − n_t)/(1 − n_i)` up to the
//!    rounding of the counts to whole stones), closed by a lid (the mould).
//! 2. Every stone is placed at a uniformly random point of the box with a uniformly
//!    random orientation (Shoemake 1992), overlaps allowed, shrunk by the factor
//!    `S` (50 in the paper). Across a periodic width ([`crate::Sides::Periodic`]) the
//!    box has no side walls: `y` is uniform over the whole period.
//! 3. `N` times (10 in the paper) all stones grow by `S^(1/N)` about their centres and
//!    the DEM relaxes the overlaps: elastic contacts without friction or bonds,
//!    local damping and a light global viscous damping (below), no gravity, for at
//!    most `relax_steps` steps (the last stage up to
//!    ten times longer while its overlaps still fall by 5 % per 500 steps), stopping once the
//!    mean overlap of the touching contacts is below `overlap_tolerance` of the
//!    smaller radius and the kinetic energy has fallen below `10⁻³` of its peak in the
//!    stage (or at once when nothing touches). A world cannot change a body's size,
//!    so each growth rebuilds the world from the poses at the new size, at rest.
//! 4. At full size, with friction and gravity on, the specimen settles in the closed
//!    box for `settle_steps` steps.
//!
//! **Why the growth is damped globally, and the skin.** A growth by `50^(1/10) ≈ 1.48`
//! leaves every touching pair overlapping by up to half a radius. Local damping acts
//! only while a force does (Cundall & Strack 1979; the `|F|`-proportional damping of
//! PFC), so a stone thrown out of an overlap keeps its speed in free flight, and with
//! a skin of a fifth of the smallest pebble every body-list build was followed by
//! another at the next step (measured on an 8 × 8 × 8 cm slab of 4-pebble clumps:
//! 1,501 builds in each of stages 7–9, 1,500 steps each, the search 80 % of the packing's
//! time; timed by a probe of `pack` outside the repository).
//! During the growth stages but the last, a global viscous damping `c = κ/Δt`
//! (`growth_damping` = κ; free motion decays by `e` in `1/κ` steps, 100 by default,
//! against a contact period of about `2π/(0.3·2) ≈ 10` steps, so contacts stay
//! underdamped: damping ratio `κ/(2·0.6) ≈ 0.01`) stops the flights, and the skin is
//! `skin` times the smallest pebble radius (0.5 by default). Those stages leave an
//! intermediate packing that the next growth overlaps again, so only their end state
//! matters. The last growth, to full size, relaxes with local damping alone: with the
//! viscous term there the kinetic-energy test of a 6 × 6 × 5 cm sphere slab fired
//! before a few stones had left the walls (one 11 % of its radius into the floor after
//! settling, against 0.6 % without, printed by a temporary line in its test), because viscous damping takes the energy that
//! would carry them out. Settling under gravity is undamped but for local damping too.
//! Measured with `ihc pack` on an 8 × 8 × 8 cm slab of 4-pebble clumps (2 threads,
//! packing, voxel measurement and output): 171 s with `growth_damping = 0` and
//! `skin = 0.2`, 49 s with the defaults (10,700 and 7,500 steps; air voids of the box
//! 25.28 % and 25.29 %). The step is
//! `dt_fraction` of the critical step of one contact, lowered during a stage to 0.9 of
//! the listed contacts' bound (`dem_core::World::critical_timestep`) wherever a body
//! gathers so many listed neighbours that the bound falls below it.
//!
//! **Spatial order.** With `spatial_order` (the default) the stones are stored in
//! Morton order of their positions ([`Specimen::sort_spatially`]) before each stage's
//! world is built, so the pebbles of a clump, and the two bodies of most listed pairs,
//! sit close in memory; the order of the drawing is random in space, and at the full
//! slab's 573,000 pebbles the bodies no longer fit the last-level cache. A packed
//! specimen's stones are in that order. Measured on a 20 × 20 × 8 cm slab of 4-pebble
//! clumps (92,512 pebbles, 8,200 steps, 2 threads): 96 s sorted, 150 s in the
//! drawing's order; the full 50 × 50 × 8 cm slab packs in 891 s
//! (`cargo xtask bench pack-pa016-full`; 3,168 s before this order and dem-core's
//! dense grids for sparse size classes).
//!
//! The box holds exactly the solids of the initial air voids `n_i`, so a packing
//! whose overlaps are relaxed stands at `n_i` in the box. If the last growth cannot
//! relax its overlaps (the target is denser than the stones can pack), packing stops
//! with [`PavementError::TargetTooDense`] naming the densest air voids reached: those
//! of the last stage that relaxed, `1 − (1 − n_i)·s³`, `s` its scale.

use crate::error::{PavementError, Result, positive};
use crate::mix::MixDesign;
use crate::shape::StoneModel;
use crate::slab::{Slab, StoneBudget};
use crate::specimen::{DemSettings, Specimen, StoneGeometry, Walls};
use crate::stones::draw_stones;
use dem_core::na::{Point3, Quaternion, UnitQuaternion, Vector3};
use dem_core::{
    ContactModel, Damping, LinearSpringDashpot, Params, TimeStepPolicy, World, evaluate, step,
};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// Options of the packing procedure (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PackOptions {
    /// Shrink factor `S` of the placement (> 1; 50 in the paper).
    pub shrink: f64,
    /// Growth stages `N` (≥ 1; 10 in the paper).
    pub stages: usize,
    /// Most DEM steps per growth stage.
    pub relax_steps: usize,
    /// Steps of the settling under gravity.
    pub settle_steps: usize,
    /// Mean overlap of touching contacts, as a fraction of the smaller radius, below
    /// which a stage counts as relaxed.
    pub overlap_tolerance: f64,
    /// Friction coefficient while settling (growth is frictionless).
    pub friction: f64,
    /// Gravity while settling, m/s² (downwards).
    pub gravity: f64,
    /// Global viscous damping of the growth stages, as `κ` of the rate `c = κ/Δt`
    /// (free motion decays by `e` in `1/κ` steps; module docs); 0 turns it off.
    pub growth_damping: f64,
    /// Verlet skin as a multiple of the smallest pebble (or sphere) radius at the
    /// stage's scale: larger means fewer body-list builds and longer lists.
    pub skin: f64,
    /// Store the stones in Morton order of their positions
    /// ([`Specimen::sort_spatially`]) before each stage's world is built, so that
    /// neighbours sit close in memory; `false` keeps the order of the drawing.
    pub spatial_order: bool,
    /// Contact settings.
    pub dem: DemSettings,
}

impl Default for PackOptions {
    /// The paper's `S = 50` in 10 stages, at most 1500 relaxation steps per stage, 4000
    /// settling steps, tolerance 1 %, friction 0.5, g = 9.81 m/s², growth damping
    /// `κ = 0.01`, skin half the smallest pebble radius, stones in spatial order.
    fn default() -> Self {
        PackOptions {
            shrink: 50.0,
            stages: 10,
            relax_steps: 1500,
            settle_steps: 4000,
            overlap_tolerance: 0.01,
            friction: 0.5,
            gravity: 9.81,
            growth_damping: 0.01,
            skin: 0.5,
            spatial_order: true,
            dem: DemSettings::default(),
        }
    }
}

impl PackOptions {
    /// Checks every field.
    pub fn validate(&self) -> Result<()> {
        if self.shrink.is_nan() || self.shrink <= 1.0 || self.shrink > 1e3 {
            return Err(PavementError::InvalidParameter {
                field: "pack.shrink",
                value: self.shrink,
                reason: "must be in (1, 1000]",
            });
        }
        if self.stages == 0 || self.stages > 100 {
            return Err(PavementError::InvalidParameter {
                field: "pack.stages",
                value: self.stages as f64,
                reason: "must be 1 to 100",
            });
        }
        crate::error::fraction("pack.overlap_tolerance", self.overlap_tolerance, 1e-6, 0.5)?;
        crate::error::fraction("pack.friction", self.friction, 0.0, 10.0)?;
        if !(self.gravity.is_finite() && self.gravity >= 0.0) {
            return Err(PavementError::InvalidParameter {
                field: "pack.gravity",
                value: self.gravity,
                reason: "must be finite and ≥ 0",
            });
        }
        // κ ≥ 0.5 would damp free motion by more than half its speed per step.
        crate::error::fraction("pack.growth_damping", self.growth_damping, 0.0, 0.5)?;
        // A skin of several radii makes every list a near-O(N²) neighbourhood.
        crate::error::fraction("pack.skin", self.skin, 1e-3, 4.0)?;
        self.dem.validate()
    }
}

/// A line of progress: one report per check of the relaxation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PackProgress {
    /// Growth stage (1..=N), or `N + 1` while settling.
    pub stage: usize,
    /// Steps taken in this stage.
    pub step: usize,
    /// Scale of the stones (1 = full size).
    pub scale: f64,
    /// Touching body–body contacts.
    pub overlaps: usize,
    /// Mean overlap of the touching contacts over the smaller radius.
    pub mean_overlap: f64,
    /// Kinetic energy, J.
    pub kinetic_energy: f64,
    /// Neighbour-list builds in this stage so far
    /// ([`dem_core::World::list_builds`]): the cost that `skin` trades against the
    /// length of the lists.
    pub list_builds: u64,
    /// The time step, s (lowered by the step guard where the listed contacts crowd).
    pub dt: f64,
}

/// What the packing made.
#[derive(Debug, Clone)]
pub struct Packed {
    /// The specimen (poses at full size, after settling).
    pub specimen: Specimen,
    /// The settled world (lid in place, friction and gravity on).
    pub world: World,
    /// Its parameters.
    pub params: Params,
    /// The geometry of the stones.
    pub geometry: StoneGeometry,
    /// Mean relative overlap at the end of each growth stage.
    pub stage_overlap: Vec<f64>,
    /// DEM steps taken in all.
    pub steps: u64,
}

/// Parameters of a run on `world`: linear `hooke` contacts, local damping, a Verlet
/// skin of `skin` times the smallest radius, time step the fraction `dem.dt_fraction`
/// of the critical one of a single contact
/// ([`dem_core::World::estimate_critical_timestep`]).
pub fn run_params(world: &World, dem: &DemSettings, gravity: f64, skin: f64) -> Result<Params> {
    let law = LinearSpringDashpot::hooke(dem.characteristic_velocity)?;
    let p = Params::new(1.0, ContactModel::Linear(law))?
        .with_gravity(Vector3::new(0.0, 0.0, -gravity))?
        .with_damping(Damping::new(dem.local_damping, 0.0)?);
    let radii = world.bodies().radii();
    let r_min = radii.iter().cloned().fold(f64::INFINITY, f64::min);
    let p = p.with_skin(if r_min.is_finite() { skin * r_min } else { 0.0 })?;
    let dt = dem.dt_fraction * world.estimate_critical_timestep(&p);
    Ok(p.with_dt(positive("pack.dt", dt)?)?)
}

/// Share of the listed contacts' critical step ([`World::critical_timestep`]) that a
/// packing step may take: the bound is Gershgorin's over every listed pair (touching or
/// within the skin), an upper bound of the highest frequency, so 0.9 of it is stable.
const LISTED_STEP_SHARE: f64 = 0.9;

/// `params` with its step lowered to [`LISTED_STEP_SHARE`] of the listed contacts'
/// bound when it exceeds the bound, after forcing the lists of `world` current. A step
/// at or below the bound is kept, so a packing that never crowds that far runs with the
/// steps (and gives the bits) of a fixed `dt_fraction`.
///
/// The packing's worlds run with [`TimeStepPolicy::Warn`]: a build between two of
/// these checks may list a neighbourhood whose bound falls below the step; the warning
/// is recorded and the next check lowers the step.
fn guard_step(params: Params, world: &mut World) -> Result<Params> {
    evaluate(&params, world)?;
    match world.critical_timestep(&params) {
        Some((critical, _)) if params.dt() > critical => {
            let dt = positive("pack.dt", LISTED_STEP_SHARE * critical)?;
            Ok(params.with_dt(dt)?)
        }
        _ => Ok(params),
    }
}

/// Touching contacts and their mean overlap over the smaller radius.
pub fn overlap_state(world: &World) -> (usize, f64) {
    let c = world.contacts();
    let b = world.bodies();
    let (mut n, mut sum) = (0usize, 0.0);
    for k in 0..c.len() {
        let s = c.state(k);
        if s.overlap > 0.0 {
            let (i, j) = c.pair(k);
            n += 1;
            sum += s.overlap / b.radius(i).min(b.radius(j));
        }
    }
    (n, if n > 0 { sum / n as f64 } else { 0.0 })
}

fn kinetic(world: &World, params: &Params) -> f64 {
    let e = world.energy(params);
    e.kinetic_translational + e.kinetic_rotational
}

/// Packs a specimen of `slab` from `mix` with stones of `model` (module docs), reporting
/// progress to `progress`.
pub fn pack(
    mix: &MixDesign,
    slab: &Slab,
    model: StoneModel,
    seed: u64,
    options: &PackOptions,
    progress: &mut dyn FnMut(&PackProgress),
) -> Result<Packed> {
    options.validate()?;
    let budget = StoneBudget::new(mix, slab)?;
    let geometry = StoneGeometry::new(model)?;
    let stones = draw_stones(&budget, &geometry.volume_factors(), seed)?;
    // The box height holds the drawn stones (within half a stone per class of the budget)
    // at exactly the initial air voids: H_i = V_drawn/(φ_s L W (1 − n_i)).
    let drawn: f64 = stones.iter().map(|s| s.volume).sum();
    let height =
        drawn / (budget.volumetrics.stone_share * slab.area() * (1.0 - slab.initial_air_voids));
    let box_size = [
        slab.length,
        slab.width,
        positive("pack.box_height", height)?,
    ];
    // Placement: its own stream (stream index past the classes).
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(1 << 32);
    let s0 = 1.0 / options.shrink;
    let mut origin = Vec::with_capacity(stones.len());
    let mut orientation = Vec::with_capacity(stones.len());
    for st in &stones {
        // Keep the shrunken stone inside: a margin of its bounding radius at scale s0,
        // but across a periodic width, where any y of the period is inside.
        let reach = s0 * st.size * bounding_factor(&geometry, st.shape as usize);
        let mut p = [0.0; 3];
        for k in 0..3 {
            let margin = if k == 1 && slab.is_periodic() {
                0.0
            } else {
                reach
            };
            let span = (box_size[k] - 2.0 * margin).max(0.0);
            p[k] = margin + rng.random::<f64>() * span;
        }
        origin.push(Point3::new(p[0], p[1], p[2]));
        orientation.push(random_rotation(&mut rng));
    }
    let mut specimen = Specimen {
        mix: mix.clone(),
        slab: *slab,
        model,
        seed,
        box_size,
        stones,
        origin,
        orientation,
    };
    let lid = Walls {
        lid: Some(box_size[2]),
        lid_speed: 0.0,
    };
    let n = options.stages;
    let mut stage_overlap = Vec::with_capacity(n);
    let mut steps = 0u64;
    let mut last_relaxed: Option<f64> = None;
    for stage in 1..=n {
        let scale = options.shrink.powf(-((n - stage) as f64) / n as f64);
        if options.spatial_order {
            specimen.sort_spatially();
        }
        let mut world = specimen.world(&geometry, &options.dem, 0.0, scale, lid)?;
        let params = run_params(&world, &options.dem, 0.0, options.skin)?;
        // The last growth reaches full size and relaxes undamped but for local damping.
        let kappa = if stage < n {
            options.growth_damping
        } else {
            0.0
        };
        let damping = Damping::new(options.dem.local_damping, kappa / params.dt())?;
        let mut params = guard_step(
            params
                .with_damping(damping)
                .with_policy(TimeStepPolicy::Warn),
            &mut world,
        )?;
        let mut mean = 0.0;
        let mut k = 0;
        let check = 100;
        let mut ke_peak = 0.0f64;
        // The last stage may run on past `relax_steps` (to 10×) while its overlaps keep
        // falling (by ≥ 5 % per 500 steps): only a packing that stops relaxing is jammed.
        let limit = if stage == n {
            10 * options.relax_steps
        } else {
            options.relax_steps
        };
        let mut mark = f64::INFINITY;
        while k < limit {
            for _ in 0..check {
                step(&params, &mut world)?;
            }
            k += check;
            params = guard_step(params, &mut world)?;
            let (touching, m) = overlap_state(&world);
            mean = m;
            let ke = kinetic(&world, &params);
            ke_peak = ke_peak.max(ke);
            progress(&PackProgress {
                stage,
                step: k,
                scale,
                overlaps: touching,
                mean_overlap: m,
                kinetic_energy: ke,
                list_builds: world.list_builds(),
                dt: params.dt(),
            });
            // Relaxed: nothing touches, or the overlaps are small and the motion died
            // down (free stones keep their velocity: no force, no local damping).
            if touching == 0 || (m < options.overlap_tolerance && ke <= 1e-3 * ke_peak) {
                break;
            }
            if k >= options.relax_steps && k % 500 == 0 {
                if m < options.overlap_tolerance || m > 0.95 * mark {
                    break;
                }
                mark = m;
            }
        }
        steps += k as u64;
        stage_overlap.push(mean);
        if mean >= options.overlap_tolerance {
            if stage == n {
                let densest = last_relaxed
                    .map(|s| 1.0 - (1.0 - slab.initial_air_voids) * s * s * s)
                    .unwrap_or(1.0);
                return Err(PavementError::TargetTooDense {
                    target: slab.initial_air_voids,
                    densest,
                    stage,
                });
            }
        } else {
            last_relaxed = Some(scale);
        }
        specimen.read_poses(&world, scale);
    }
    // Settle at full size under gravity, with friction, in the closed box.
    if options.spatial_order {
        specimen.sort_spatially();
    }
    let mut world = specimen.world(&geometry, &options.dem, options.friction, 1.0, lid)?;
    let params = run_params(&world, &options.dem, options.gravity, options.skin)?;
    let mut params = guard_step(params.with_policy(TimeStepPolicy::Warn), &mut world)?;
    let mut k = 0;
    while k < options.settle_steps {
        let m = 100.min(options.settle_steps - k);
        for _ in 0..m {
            step(&params, &mut world)?;
        }
        k += m;
        params = guard_step(params, &mut world)?;
        let (touching, mo) = overlap_state(&world);
        progress(&PackProgress {
            stage: n + 1,
            step: k,
            scale: 1.0,
            overlaps: touching,
            mean_overlap: mo,
            kinetic_energy: kinetic(&world, &params),
            list_builds: world.list_builds(),
            dt: params.dt(),
        });
    }
    steps += k as u64;
    specimen.read_poses(&world, 1.0);
    Ok(Packed {
        specimen,
        world,
        // A run continued from the settled world refuses a step above the critical one.
        params: params.with_policy(TimeStepPolicy::Refuse),
        geometry,
        stage_overlap,
        steps,
    })
}

/// Largest distance from the pose origin to the stone's surface per unit sieve size.
fn bounding_factor(geometry: &StoneGeometry, shape: usize) -> f64 {
    match geometry.model {
        StoneModel::Spheres => 0.5,
        StoneModel::Clumps { .. } => {
            let poly = geometry.shapes[shape]
                .polyhedron
                .vertices()
                .iter()
                .map(|v| v.coords.norm())
                .fold(0.0, f64::max);
            let pebbles = geometry.clumps[shape]
                .template
                .pebbles()
                .iter()
                .map(|p| p.centre.coords.norm() + p.radius)
                .fold(0.0, f64::max);
            poly.max(pebbles)
        }
    }
}

/// A uniformly random rotation (Shoemake, *Uniform random rotations*, Graphics Gems III,
/// 1992).
fn random_rotation(rng: &mut ChaCha8Rng) -> UnitQuaternion<f64> {
    let (u1, u2, u3): (f64, f64, f64) = (rng.random(), rng.random(), rng.random());
    let tau = std::f64::consts::TAU;
    let (a, b) = ((1.0 - u1).sqrt(), u1.sqrt());
    UnitQuaternion::from_quaternion(Quaternion::new(
        b * (tau * u3).cos(),
        a * (tau * u2).sin(),
        a * (tau * u2).cos(),
        b * (tau * u3).sin(),
    ))
}
