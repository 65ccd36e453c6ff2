//! The bonded clump slab at the compaction scene's scale: `clump-slab-250k`, the
//! throughput, time split and memory of 62,500 four-pebble stones (250,000 pebbles)
//! bonded at their contacts, under a moving drum. The same specimen is the second scene
//! of `checkpoint-size-time`.

use super::bench::clump_bed;
use crate::case::{CaseError, Context, err};
use crate::cases::dem::bench::{on_threads, time_split_rows};
use crate::driver::{peak_rss_bytes, rss_bytes};
use crate::record::Row;
use dem_core::bond::{BondProperties, ConstantBondModel, GapRule};
use dem_core::clump::ClumpTemplate;
use dem_core::na::{Point3, Vector3};
use dem_core::wall::cylinder::CylinderWall;
use dem_core::{
    ContactModel, Damping, LinearSpringDashpot, Params, WallKind, World, evaluate, step,
};
use std::sync::Arc;
use std::time::Instant;

/// Bond formation gap and Verlet skin of the slab, m.
const GAP: f64 = 0.0004;

/// Mortar-like bonds: `k̄·Ā ≈ 790 N/m`, of the order of the pebble contacts' stiffness
/// (E = 5 MPa), strengths 1 MPa (an opening of 1 mm breaks one in tension).
pub const MORTAR: BondProperties = BondProperties {
    normal_stiffness: 1.0e9,
    shear_stiffness: 5.0e8,
    radius: 0.5e-3,
    tensile_strength: 1.0e6,
    cohesion: 1.0e6,
    friction_angle: 0.5,
    moment_factor: 1.0,
    normal_viscosity: 0.0,
};

/// [`MORTAR`] with strengths of 0.1 MPa: an opening of 0.1 mm breaks a bond in tension,
/// so that the drum breaks bonds within the timed steps.
const WEAK_MORTAR: BondProperties = BondProperties {
    tensile_strength: 1.0e5,
    cohesion: 1.0e5,
    ..MORTAR
};

/// The slab's parameters: linear spring–dashpot (`hooke`, V_c = 1 m/s), gravity, skin
/// [`GAP`], local damping 0.3, spatial sort every 8 builds, and `bond` through the
/// per-bond hook (so the stage computes the stones' coordination, as the coupling's
/// mortar law needs) with the gap rule `g_s = GAP`. Time step 1 s: the caller sets it
/// from the critical step.
fn slab_params(bond: BondProperties) -> Result<Params, CaseError> {
    let law = LinearSpringDashpot::hooke(1.0).map_err(err("law"))?;
    let damping = Damping::new(0.3, 0.0).map_err(err("damping"))?;
    let p = Params::new(1.0, ContactModel::Linear(law))
        .and_then(|p| p.with_gravity(Vector3::new(0.0, 0.0, -9.81)))
        .and_then(|p| p.with_skin(GAP))
        .map(|p| p.with_damping(damping).with_spatial_sort(8))
        .map_err(err("params"))?;
    Ok(p.with_bonds(
        Arc::new(ConstantBondModel::new(bond).map_err(err("bond model"))?),
        Arc::new(GapRule::new(GAP).map_err(err("bond rule"))?),
    ))
}

/// Resident memory at each stage of building the slab, B.
#[derive(Debug, Clone, Copy, Default)]
pub struct SlabMemory {
    /// Before the world exists.
    pub empty: f64,
    /// With the stones placed (bodies, clumps, walls).
    pub stones: f64,
    /// With the contact lists built (one force evaluation without bonds).
    pub contacts: f64,
    /// With the bonds made.
    pub bonds: f64,
}

/// How the stones of a slab are laid out before they settle.
#[derive(Debug, Clone, Copy)]
pub enum Lattice {
    /// `n × n × nz` stones on a cubic lattice of pitch 1.6 bounding radii + 0.2 mm,
    /// uniformly random orientations, so that neighbours interpenetrate where their
    /// orientations point at each other: a loose slab (a fifth of its volume is stone)
    /// with few contacts.
    Interpenetrating {
        /// Stones along `x` and `y`.
        n: usize,
        /// Layers.
        nz: usize,
    },
    /// `nx × ny × nz` unrotated stones (their principal frame on the world's axes), on
    /// a lattice whose pitch along each axis is the pebbles' extent plus 0.1 mm: a
    /// dense slab in which every stone is within the bond gap of its six neighbours
    /// (the four pebbles lie on the long axis, radii 0.65, 1.01, 1.01, 0.65 mm: one
    /// bonded pebble pair end to end, two side by side and two above).
    Aligned {
        /// Stones along `x`.
        nx: usize,
        /// Stones along `y`.
        ny: usize,
        /// Layers.
        nz: usize,
    },
}

/// Stone length, width and height, m: the clumps-4k shape, `ellipsoid(6, 3, 2.1 mm, 4)`.
const STONE: [f64; 3] = [0.006, 0.003, 0.0021];

/// The aligned lattice of [`Lattice::Aligned`] in a box with a floor and four sides
/// touching its outer stones' extents (plus 0.1 mm); returns the world and the box's
/// `x` and `y` sides, m.
fn aligned_slab(nx: usize, ny: usize, nz: usize) -> Result<(World, [f64; 2]), CaseError> {
    let [l, wd, h] = STONE;
    let template = ClumpTemplate::ellipsoid(l, wd, h, 4).map_err(err("template"))?;
    let mut world = World::new(super::bench::bed_material()?);
    let shape = world.add_clump_template(&template).map_err(err("shape"))?;
    // The pebbles' extents in the principal frame, in which an unrotated clump is
    // placed (four pebbles on the long axis: the union is narrower than `W`).
    let (lo, hi) = world.clumps().shapes()[shape]
        .principal()
        .template
        .bounding_box();
    let gap = 1.0e-4;
    let pitch = [0, 1, 2].map(|k| hi[k] - lo[k] + gap);
    let sides = [nx as f64 * pitch[0], ny as f64 * pitch[1]];
    let planes = [
        (Point3::origin(), Vector3::z()),
        (Point3::origin(), Vector3::x()),
        (Point3::new(sides[0], 0.0, 0.0), -Vector3::x()),
        (Point3::origin(), Vector3::y()),
        (Point3::new(0.0, sides[1], 0.0), -Vector3::y()),
    ];
    for (p, n) in planes {
        let plane = dem_core::PlaneWall::new(p, n, 0).map_err(err("plane"))?;
        world
            .add_wall(WallKind::Plane(plane))
            .map_err(err("wall"))?;
    }
    for iz in 0..nz {
        for iy in 0..ny {
            for ix in 0..nx {
                let c = Point3::new(
                    (ix as f64 + 0.5) * pitch[0],
                    (iy as f64 + 0.5) * pitch[1],
                    (iz as f64 + 0.5) * pitch[2],
                );
                world
                    .add_clump(dem_core::clump::ClumpBuilder::new(shape).position(c))
                    .map_err(err("clump"))?;
            }
        }
    }
    Ok((world, sides))
}

/// A slab of four-pebble stones (`ellipsoid(6, 3, 2.1 mm, 4)`, the clumps-4k shape)
/// laid out as `lattice`, bonded by `bond` at every pebble pair of two stones within 0.4 mm
/// (overlapping pairs included), then `fall` steps under gravity (more pairs bond as
/// the slab settles together), at 0.15 of the critical step after bonding; on
/// `threads` threads. Returns the slab, its parameters (with the step), the box's `x`
/// and `y` sides (m), the memory at each stage and the bonds made by the set-up.
pub fn bonded_clump_slab(
    lattice: Lattice,
    bond: BondProperties,
    fall: u64,
    threads: usize,
) -> Result<(World, Params, [f64; 2], SlabMemory, usize), CaseError> {
    let mut memory = SlabMemory {
        empty: rss_bytes(),
        ..SlabMemory::default()
    };
    let (slab, sides) = match lattice {
        Lattice::Interpenetrating { n, nz } => {
            let [l, wd, h] = STONE;
            let template = ClumpTemplate::ellipsoid(l, wd, h, 4).map_err(err("template"))?;
            let reach = 0.8 * template.bounding_radius();
            let (w, side) = clump_bed(&template, n, nz, Some(reach), 0.0, 42)?;
            (w, [side; 2])
        }
        Lattice::Aligned { nx, ny, nz } => aligned_slab(nx, ny, nz)?,
    };
    memory.stones = rss_bytes();
    let p = slab_params(bond)?;
    on_threads(threads, || -> Result<_, CaseError> {
        let mut w = slab;
        // The contact lists first (no bonds in this evaluation), for the memory split.
        // (An evaluation does not advance time; the step only has to pass the check.)
        let unbonded = Params::new(1.0e-9, *p.model())
            .and_then(|q| q.with_skin(GAP))
            .map_err(err("params"))?;
        evaluate(&unbonded, &mut w).map_err(err("listing contacts"))?;
        memory.contacts = rss_bytes();
        // Bond the lattice first so that the step bound includes the bonds.
        let made = w.bond_touching(&p).map_err(err("bonding"))?;
        memory.bonds = rss_bytes();
        let dt = 0.15 * w.estimate_critical_timestep(&p);
        let p = p.with_dt(dt).map_err(err("dt"))?;
        for _ in 0..fall {
            step(&p, &mut w).map_err(err("falling"))?;
        }
        Ok((w, p, sides, memory, made))
    })?
}

/// Drum radius, m: a small pavement roller's (the paper's 5 t tandem roller drums are
/// 0.6 m across; the slab is 0.25 m wide, so the mantle over it is nearly flat either
/// way).
const DRUM_RADIUS: f64 = 0.3;

/// Drum travel speed along `x`, m/s, and its sinking speed, m/s: it rolls without slip
/// (`ω = v/R` about `+y`) while pressing into the top layers (1.6 mm over the timed
/// steps, three quarters of a stone), so that bonds under it break and pairs meet.
const DRUM_SPEED: (f64, f64) = (1.0, 2.0);

/// Adds the drum over the slab: axis `y`, the full width, its lowest line at the top
/// of the stones at a quarter of the length, moving as [`DRUM_SPEED`]. Returns its
/// wall number.
fn add_drum(world: &mut World, [length, width]: [f64; 2]) -> Result<usize, CaseError> {
    let b = world.bodies();
    let top = (0..b.len())
        .map(|i| b.position(i).z + b.radius(i))
        .fold(0.0, f64::max);
    let centre = Point3::new(0.25 * length, 0.5 * width, top + DRUM_RADIUS);
    let (v, sink) = DRUM_SPEED;
    let drum = CylinderWall::new(centre, Vector3::y(), DRUM_RADIUS, width, 0)
        .and_then(|d| d.with_velocity(Vector3::new(v, 0.0, -sink)))
        .and_then(|d| d.with_spin(v / DRUM_RADIUS))
        .map_err(err("drum"))?;
    world
        .add_wall(WallKind::Cylinder(drum))
        .map_err(err("adding the drum"))
}

/// The state the determinism check compares: every body's position and velocity bits.
fn body_bits(world: &World) -> Vec<u64> {
    let b = world.bodies();
    (0..b.len())
        .flat_map(|i| {
            let (x, v) = (b.position(i).coords, b.velocity(i));
            [x.x, x.y, x.z, v.x, v.y, v.z].map(f64::to_bits)
        })
        .collect()
}

/// `clump-slab-250k`: the [`bonded_clump_slab`] of 50 × 50 × 25 stones on the dense
/// [`Lattice::Aligned`] (62,500 stones, 250,000 pebbles), bonded by mortar of 0.1 MPa
/// strength, after 500 steps of settling, under a drum (radius 0.3 m, rolling at
/// 1 m/s and sinking at 2 m/s from the top of the stones), then `timed` steps at a
/// step two thirds of the settling one from that state on each thread count (quick: 4 × 4 × 4 stones, 20
/// steps of settling, 10 timed). Rows: pebble-steps/s, bond updates/s (intact bonds
/// at the start × steps / s), the time split, the bonds broken, re-glued and formed in
/// the timed steps, identical bits across thread counts, the resident memory per stone
/// (bodies and clumps), per listed contact and per bond (the growth of the resident set
/// at each stage of the set-up over its count), and the peak.
pub fn clump_slab_250k(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    let ((nx, ny, nz), fall, timed) = if ctx.full() {
        ((50, 50, 25), 500, 100)
    } else {
        ((4, 4, 4), 20, 10)
    };
    let threads = ctx.threads.iter().copied().max().unwrap_or(1);
    let lattice = Lattice::Aligned { nx, ny, nz };
    let (mut slab, p, sides, memory, made) =
        bonded_clump_slab(lattice, WEAK_MORTAR, fall, threads)?;
    // Under the drum a stone's pebbles list more contacts than in the settled slab
    // (up to 44 per clump, measured), and the per-clump bound falls below 0.15 of the
    // one-pebble estimate: 0.1 keeps the step under it.
    let dt = p.dt() * (0.1 / 0.15);
    let p = p.with_dt(dt).map_err(err("dt"))?;
    let drum = add_drum(&mut slab, sides)?;
    let stones = slab.clumps().len() as f64;
    let pebbles = slab.bodies().len() as f64;
    let listed = (slab.contacts().len() + slab.wall_contacts().len()) as f64;
    let bonds = slab.bonds().len() as f64;
    let mut rows = vec![
        Row::measured("stones", stones, "1"),
        Row::measured("pebbles", pebbles, "1"),
        Row::measured("bonds_made_at_setup", made as f64, "1"),
        Row::measured("bonds", bonds, "1"),
        Row::measured("intact_bonds", slab.bonds().intact() as f64, "1"),
        Row::measured("listed_contacts", listed, "1"),
        Row::measured("dt", p.dt(), "s"),
        Row::measured("settle_steps", fall as f64, "1"),
        Row::measured("timed_steps", timed as f64, "1"),
        Row::measured(
            "memory_per_stone",
            (memory.stones - memory.empty) / stones,
            "B",
        ),
        Row::measured(
            "memory_per_listed_contact",
            (memory.contacts - memory.stones) / listed.max(1.0),
            "B",
        ),
        Row::measured(
            "memory_per_bond",
            (memory.bonds - memory.contacts) / (made as f64).max(1.0),
            "B",
        ),
    ];
    let mut finals = Vec::new();
    for &t in &ctx.threads {
        let mut w = slab.clone();
        let (before, totals) = (w.timings(), w.bonds().totals());
        let intact = w.bonds().intact() as f64;
        let start = Instant::now();
        on_threads(t, || -> Result<(), CaseError> {
            for _ in 0..timed {
                step(&p, &mut w).map_err(err("timed phase"))?;
            }
            Ok(())
        })??;
        let secs = start.elapsed().as_secs_f64();
        let (after, now) = (w.timings(), w.bonds().totals());
        let rate = |count: f64| count * timed as f64 / secs;
        rows.push(
            Row::measured(
                &format!("pebble_steps_per_s_threads_{t}"),
                rate(pebbles),
                "1/s",
            )
            .with_threads(t),
        );
        rows.push(
            Row::measured(
                &format!("bond_updates_per_s_threads_{t}"),
                rate(intact),
                "1/s",
            )
            .with_threads(t),
        );
        rows.push(
            Row::measured(
                &format!("time_per_step_threads_{t}"),
                secs / timed as f64,
                "s",
            )
            .with_threads(t),
        );
        rows.extend(time_split_rows(t, &before, &after));
        for (name, a, b) in [
            (
                "bonds_broken",
                now.broken_tension + now.broken_shear,
                totals.broken_tension + totals.broken_shear,
            ),
            ("bonds_reglued", now.reglued, totals.reglued),
            ("bonds_formed", now.formed, totals.formed),
        ] {
            rows.push(
                Row::measured(&format!("{name}_threads_{t}"), (a - b) as f64, "1").with_threads(t),
            );
        }
        finals.push(w);
    }
    let last = finals
        .pop()
        .ok_or_else(|| CaseError("no thread counts".into()))?;
    let same = finals.iter().all(|w| body_bits(w) == body_bits(&last));
    let c = last.walls().get(drum).position();
    rows.push(Row::measured("drum_travel", c.x - 0.25 * sides[0], "m"));
    rows.push(Row::measured("list_builds", last.list_builds() as f64, "1"));
    rows.push(Row::measured(
        "identical_across_threads",
        if same { 1.0 } else { 0.0 },
        "1",
    ));
    rows.push(Row::measured("peak_rss", peak_rss_bytes(), "B"));
    Ok(rows)
}
