//! Steady-state steps allocate nothing: between two neighbour-list builds, a step of a
//! bonded bed (spheres with a bond model that asks for coordination numbers, and
//! two-pebble clumps with the stone-level query) makes no heap allocation at all. The
//! allocations are counted by the budgeting allocator of `tests::fuzz` on a one-thread
//! rayon pool, so that every part of the step runs on the counted thread.

use dem_core::bond::{BondProperties, ConstantBondModel, GapRule};
use dem_core::clump::{ClumpBuilder, ClumpTemplate};
use dem_core::na::{Point3, Vector3};
use dem_core::{
    BodyBuilder, ContactModel, LinearSpringDashpot, Material, MaterialTable, Params, PlaneWall,
    WallKind, World, step,
};
use std::sync::Arc;
use tests::fuzz::BudgetAlloc;

#[global_allocator]
static ALLOC: BudgetAlloc = BudgetAlloc::new();

/// Sphere (and pebble) radius, m.
const R: f64 = 1.0e-3;

fn material() -> MaterialTable {
    let m = Material::new(1.0e8, 0.3, 2500.0)
        .and_then(|m| m.with_restitution(0.5))
        .and_then(|m| m.with_friction(0.5))
        .unwrap();
    MaterialTable::new(vec![m]).unwrap()
}

/// Bonds strong enough that none breaks in the test, with a dashpot (its path runs).
fn params() -> Params {
    let bond = BondProperties {
        normal_stiffness: 1.0e11,
        shear_stiffness: 4.0e10,
        radius: 0.5 * R,
        tensile_strength: 1.0e9,
        cohesion: 1.0e9,
        friction_angle: 0.5,
        moment_factor: 1.0,
        normal_viscosity: 1.0,
    };
    Params::new(
        2.0e-7,
        ContactModel::Linear(LinearSpringDashpot::hooke(1.0).unwrap()),
    )
    .unwrap()
    .with_skin(0.1 * R)
    .unwrap()
    .with_bonds(
        Arc::new(ConstantBondModel::new(bond).unwrap()),
        Arc::new(GapRule::new(1.0e-3 * R).unwrap()),
    )
}

/// A seeded velocity of about 1 mm/s per component.
fn velocity(k: usize) -> Vector3<f64> {
    let h = |s: u64| {
        let x = (k as u64 + 1)
            .wrapping_mul(0x9e37_79b9_7f4a_7c15)
            .wrapping_add(s);
        ((x >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 2.0e-3
    };
    Vector3::new(h(1), h(2), h(3))
}

/// A floor under a bed whose lowest bodies touch it.
fn floor(w: &mut World) {
    let plane = PlaneWall::new(Point3::new(0.0, 0.0, -R), Vector3::z(), 0).unwrap();
    w.add_wall(WallKind::Plane(plane)).unwrap();
}

/// `m³` touching spheres on a simple cubic lattice, every touching pair bonded.
fn sphere_bed(m: usize) -> World {
    let mut w = World::new(material());
    floor(&mut w);
    for k in 0..m * m * m {
        let (x, y, z) = (k % m, (k / m) % m, k / (m * m));
        w.add_body(
            BodyBuilder::sphere(R)
                .position(Point3::new(x as f64, y as f64, z as f64) * (2.0 * R))
                .velocity(velocity(k)),
        )
        .unwrap();
    }
    w
}

/// `m³` two-pebble clumps (pebbles at ±0.6 R along x), end to end along x and side by
/// side along y and z, every touching pair of pebbles of different clumps bonded.
fn clump_bed(m: usize) -> World {
    let mut w = World::new(material());
    floor(&mut w);
    let template = ClumpTemplate::from_spheres(
        &[
            Point3::new(-0.6 * R, 0.0, 0.0),
            Point3::new(0.6 * R, 0.0, 0.0),
        ],
        &[R, R],
    )
    .unwrap();
    let shape = w.add_clump_template(&template).unwrap();
    for k in 0..m * m * m {
        let (x, y, z) = (k % m, (k / m) % m, k / (m * m));
        let c = Point3::new(x as f64 * 3.2 * R, y as f64 * 2.0 * R, z as f64 * 2.0 * R);
        w.add_clump(ClumpBuilder::new(shape).position(c).velocity(velocity(k)))
            .unwrap();
    }
    w
}

/// Bonds the touching pairs, warms up (buffers reach their sizes), then counts the
/// allocations of `steps` steps that start and end on the same list build. Returns
/// (bonds, allocations).
fn steady_allocations(mut w: World, steps: usize) -> (usize, u64) {
    let p = params();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    pool.install(|| {
        let bonds = w.bond_touching(&p).unwrap();
        assert!(bonds > 0, "the bed has no bonds");
        for _ in 0..20 {
            step(&p, &mut w).unwrap();
        }
        let builds = w.list_builds();
        let counted = ALLOC.limited(usize::MAX, || {
            for _ in 0..steps {
                step(&p, &mut w).unwrap();
            }
            ALLOC.allocations()
        });
        // the window must be steady: no list build inside it
        assert_eq!(w.list_builds(), builds, "a list build inside the window");
        assert_eq!(
            w.bonds().counters().intact as usize,
            bonds,
            "a bond broke: the window is not steady"
        );
        (bonds, counted)
    })
}

#[test]
fn a_bonded_sphere_bed_steps_without_allocating() {
    // 10^3 spheres: 2,700 bonds between them
    let (bonds, allocations) = steady_allocations(sphere_bed(10), 30);
    assert_eq!(bonds, 2700);
    assert_eq!(allocations, 0, "allocations in 30 steady steps");
}

#[test]
fn a_bonded_clump_bed_steps_without_allocating() {
    // 6^3 two-pebble clumps: along x 5·36 end-to-end bonds; along y and z 2·(5·36)
    // pairs of clumps side by side, two pebble pairs each
    let (bonds, allocations) = steady_allocations(clump_bed(6), 30);
    assert_eq!(bonds, 180 + 2 * 2 * 180);
    assert_eq!(allocations, 0, "allocations in 30 steady steps");
}

/// The count can fail: a step that does allocate is counted.
#[test]
fn the_count_sees_an_allocation_on_the_pool() {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let n = pool.install(|| {
        ALLOC.limited(usize::MAX, || {
            let v: Vec<u64> = rayon::iter::ParallelIterator::collect(
                rayon::iter::IntoParallelIterator::into_par_iter(0..1000u64),
            );
            assert_eq!(v.len(), 1000);
            ALLOC.allocations()
        })
    });
    assert!(n >= 1, "{n}");
}
