//! Same bits on 1 and 2 threads where the work really splits: scenes of 21,600 bodies,
//! above every split size of [`dem_core::split`] (bodies, force sums, contacts, bonds,
//! mesh candidates, clumps, search), so that both threads take part in every loop with
//! the sizes the engine uses in production. (The small determinism tests elsewhere
//! split through the test hook in `scenes::on_threads`.) A nondeterministic reduction
//! anywhere — a float sum in thread order, a race on a shared slot — shows up here as
//! a bit difference.

use crate::scenes::{bits, on_threads};
use dem_core::bond::{ConstantBondModel, GapRule};
use dem_core::clump::ClumpBuilder;
use dem_core::na::{Point3, UnitQuaternion, Vector3};
use dem_core::split;
use dem_core::wall::MeshWall;
use dem_core::{
    BodyBuilder, ContactModel, LinearSpringDashpot, Material, MaterialTable, Params, PlaneWall,
    WallKind, World, step,
};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

const SIDE: usize = 30;
const LAYERS: usize = 24;

fn table() -> MaterialTable {
    let m = Material::new(1.0e7, 0.3, 2500.0)
        .unwrap()
        .with_restitution(0.5)
        .unwrap()
        .with_friction(0.5)
        .unwrap();
    MaterialTable::new(vec![m]).unwrap()
}

/// A mesh floor (two triangles) and four plane sides around a `SIDE × SIDE` lattice of
/// pitch `pitch` (m).
fn walls(w: &mut World, pitch: f64) {
    let l = SIDE as f64 * pitch;
    let v = vec![
        Point3::new(0.0, 0.0, 0.0),
        Point3::new(l, 0.0, 0.0),
        Point3::new(l, l, 0.0),
        Point3::new(0.0, l, 0.0),
    ];
    w.add_wall(WallKind::Mesh(
        MeshWall::new(v, vec![[0, 1, 2], [0, 2, 3]], 0).unwrap(),
    ))
    .unwrap();
    for (p, n) in [
        (Point3::new(0.0, 0.0, 0.0), Vector3::x()),
        (Point3::new(l, 0.0, 0.0), -Vector3::x()),
        (Point3::new(0.0, 0.0, 0.0), Vector3::y()),
        (Point3::new(0.0, l, 0.0), -Vector3::y()),
    ] {
        w.add_wall(WallKind::Plane(PlaneWall::new(p, n, 0).unwrap()))
            .unwrap();
    }
}

/// Lattice sites with a seeded jitter of `jitter` (m) and random velocities of up to
/// `speed` (m/s) per axis.
fn sites(pitch: f64, jitter: f64, speed: f64, seed: u64) -> Vec<(Point3<f64>, Vector3<f64>)> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut out = Vec::with_capacity(SIDE * SIDE * LAYERS);
    for k in 0..SIDE * SIDE * LAYERS {
        let (ix, iy, iz) = (k % SIDE, (k / SIDE) % SIDE, k / (SIDE * SIDE));
        let mut j = || rng.random_range(-jitter..=jitter);
        let x = Point3::new(
            (ix as f64 + 0.5) * pitch + j(),
            (iy as f64 + 0.5) * pitch + j(),
            (iz as f64 + 0.5) * pitch + j(),
        );
        let v = Vector3::new(
            rng.random_range(-speed..=speed),
            rng.random_range(-speed..=speed),
            rng.random_range(-speed..=speed),
        );
        out.push((x, v));
    }
    out
}

fn params() -> Params {
    Params::new(
        2.0e-6,
        ContactModel::Linear(LinearSpringDashpot::hooke(1.0).unwrap()),
    )
    .unwrap()
    .with_gravity(Vector3::new(0.0, 0.0, -9.81))
    .unwrap()
    .with_skin(2.0e-4)
    .unwrap()
}

/// 21,600 spheres of 1 mm, 0.1 mm apart, flying at up to 1 m/s: thousands of contacts
/// form and break within the run.
fn spheres(seed: u64) -> (World, Params) {
    let pitch = 2.1e-3;
    let mut w = World::new(table());
    walls(&mut w, pitch);
    for (x, v) in sites(pitch, 2.0e-5, 1.0, seed) {
        w.add_body(BodyBuilder::sphere(1.0e-3).position(x).velocity(v))
            .unwrap();
    }
    (w, params())
}

/// Checks that every loop splits: more than two work items of each size.
fn assert_splits(w: &World, bonds: usize, clumps: usize) {
    let n = w.bodies().len();
    assert!(n > 2 * split::BODIES, "{n} bodies");
    let c = w.contacts().len();
    assert!(c > 2 * split::CONTACTS, "{c} listed pairs");
    let m = w.mesh_contacts().len();
    assert!(m > 2 * split::MESH, "{m} mesh candidates");
    assert!(bonds == 0 || bonds > 2 * split::BONDS, "{bonds} bonds");
    assert!(clumps == 0 || clumps > 2 * split::CLUMPS, "{clumps} clumps");
}

#[test]
fn twenty_thousand_spheres_on_a_mesh_floor_give_the_same_bits_on_one_and_two_threads() {
    let run = |threads| {
        on_threads(threads, || {
            let (mut w, p) = spheres(21);
            let mut touching = 0;
            for _ in 0..300 {
                step(&p, &mut w).unwrap();
                touching = touching.max(w.contacts().touching());
            }
            assert_splits(&w, 0, 0);
            assert!(touching > 2 * split::CONTACTS, "{touching} touching");
            (bits(&w), w.energy(&p))
        })
    };
    assert_eq!(run(1), run(2));
}

#[test]
fn twenty_thousand_bonded_spheres_give_the_same_bits_on_one_and_two_threads() {
    let run = |threads| {
        on_threads(threads, || {
            let pitch = 2.0e-3;
            let mut w = World::new(table());
            walls(&mut w, pitch);
            for (x, v) in sites(pitch, 2.0e-5, 0.5, 22) {
                w.add_body(BodyBuilder::sphere(1.0e-3).position(x).velocity(v))
                    .unwrap();
            }
            let bond = crate::bond_engine::weak_bond();
            let p = params().with_bonds(
                std::sync::Arc::new(ConstantBondModel::new(bond).unwrap()),
                std::sync::Arc::new(GapRule::new(1.0e-4).unwrap()),
            );
            w.bond_touching(&p).unwrap();
            for _ in 0..200 {
                step(&p, &mut w).unwrap();
            }
            let totals = w.bonds().totals();
            assert_splits(&w, w.bonds().len(), 0);
            // Bonds must break for the test to cover the break path.
            assert!(
                totals.broken_tension + totals.broken_shear > 0,
                "{totals:?}"
            );
            (crate::bond_engine::bond_bits(&w), totals)
        })
    };
    assert_eq!(run(1), run(2));
}

#[test]
fn five_thousand_clumps_of_four_pebbles_give_the_same_bits_on_one_and_two_threads() {
    let run = |threads| {
        on_threads(threads, || {
            // Square clumps of four 1 mm pebbles, 0.8 mm between centres, one per
            // 2 × 2 lattice sites in every layer: 5,400 clumps, 21,600 pebbles.
            let pitch = 4.2e-3;
            let mut w = World::new(table());
            walls(&mut w, pitch / 2.0);
            let a = 0.4e-3;
            let template = dem_core::clump::ClumpTemplate::from_spheres(
                &[
                    Point3::new(-a, -a, 0.0),
                    Point3::new(a, -a, 0.0),
                    Point3::new(a, a, 0.0),
                    Point3::new(-a, a, 0.0),
                ],
                &[1.0e-3; 4],
            )
            .unwrap();
            let shape = w.add_clump_template(&template).unwrap();
            let mut rng = ChaCha8Rng::seed_from_u64(23);
            let mut count = 0;
            for (x, v) in sites(pitch / 2.0, 0.0, 1.0, 23) {
                let (ix, iy) = (
                    (x.x / (pitch / 2.0)) as usize,
                    (x.y / (pitch / 2.0)) as usize,
                );
                if ix % 2 == 1 || iy % 2 == 1 {
                    continue;
                }
                // Turned about z only: flat clumps 2 mm thick in layers 2.1 mm apart.
                let q = UnitQuaternion::from_euler_angles(
                    0.0,
                    0.0,
                    rng.random_range(0.0..std::f64::consts::TAU),
                );
                let c = Point3::new(x.x + 0.5 * pitch / 2.0, x.y + 0.5 * pitch / 2.0, x.z);
                w.add_clump(
                    ClumpBuilder::new(shape)
                        .position(c)
                        .orientation(q)
                        .velocity(v),
                )
                .unwrap();
                count += 1;
            }
            let p = params();
            for _ in 0..300 {
                step(&p, &mut w).unwrap();
            }
            assert!(w.clumps().len() == count && count > 2 * split::CLUMPS);
            assert_splits(&w, 0, count);
            crate::clump_engine::clump_bits(&w)
        })
    };
    assert_eq!(run(1), run(2));
}
