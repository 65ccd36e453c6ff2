//! Small scenes shared by the tests.

use dem_core::clump::ClumpTemplate;
use dem_core::na::{Point3, Vector3};
use dem_core::{
    BodyBuilder, ContactModel, HertzMindlin, LinearSpringDashpot, Material, MaterialTable, Params,
    PlaneWall, WallKind, World,
};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A box of side `side` (m) with a floor and four side walls.
pub fn add_box(world: &mut World, side: f64) {
    let walls = [
        (Point3::new(0.0, 0.0, 0.0), Vector3::z()),
        (Point3::new(0.0, 0.0, 0.0), Vector3::x()),
        (Point3::new(side, 0.0, 0.0), -Vector3::x()),
        (Point3::new(0.0, 0.0, 0.0), Vector3::y()),
        (Point3::new(0.0, side, 0.0), -Vector3::y()),
    ];
    for (p, n) in walls {
        world
            .add_wall(WallKind::Plane(PlaneWall::new(p, n, 0).unwrap()))
            .unwrap();
    }
}

/// `n` polydisperse spheres (radius 1 to 3 mm) from a jittered lattice with random
/// velocities, in a 30 mm box, frictional, restitution 0.6; seeded.
pub fn jittered_box(n: usize, seed: u64, hertz: bool) -> (World, Params) {
    let mat = Material::new(1.0e7, 0.3, 2500.0)
        .unwrap()
        .with_restitution(0.6)
        .unwrap()
        .with_friction(0.5)
        .unwrap()
        .with_rolling_friction(0.05)
        .unwrap();
    let mut world = World::new(MaterialTable::new(vec![mat]).unwrap());
    let side = 0.030;
    add_box(&mut world, side);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let pitch = 0.0062;
    let per = 4usize;
    for k in 0..n {
        let (ix, iy, iz) = (k % per, (k / per) % per, k / (per * per));
        let c = Point3::new(
            0.004 + ix as f64 * pitch + rng.random_range(-0.0004..0.0004),
            0.004 + iy as f64 * pitch + rng.random_range(-0.0004..0.0004),
            0.004 + iz as f64 * pitch + rng.random_range(-0.0004..0.0004),
        );
        let r = rng.random_range(0.0010..0.0030);
        let v = Vector3::new(
            rng.random_range(-2.0..2.0),
            rng.random_range(-2.0..2.0),
            rng.random_range(-2.0..2.0),
        );
        world
            .add_body(BodyBuilder::sphere(r).position(c).velocity(v))
            .unwrap();
    }
    let model = if hertz {
        ContactModel::HertzMindlin(HertzMindlin::new())
    } else {
        ContactModel::Linear(LinearSpringDashpot::hooke(1.0).unwrap())
    };
    let params = Params::new(2.0e-6, model)
        .unwrap()
        .with_gravity(Vector3::new(0.0, 0.0, -9.81))
        .unwrap()
        .with_skin(0.0003)
        .unwrap();
    (world, params)
}

/// Bit patterns of every position, velocity and angular velocity.
pub fn bits(world: &World) -> Vec<u64> {
    let b = world.bodies();
    let mut out = Vec::new();
    for i in 0..b.len() {
        for v in [
            b.position(i).coords,
            b.velocity(i),
            b.angular_velocity(i),
            b.force(i),
        ] {
            out.extend(v.iter().map(|x| x.to_bits()));
        }
    }
    out
}

/// The divisor of the split sizes for small determinism scenes: 4096 bodies per work
/// item become 64, 2048 contacts 32, 1024 bonds 16, 256 clumps or mesh candidates 4.
pub const SMALL_SCENE_SPLIT: usize = 64;

/// Runs `f` on a rayon pool of `threads` threads, with the engine's split sizes
/// divided by [`SMALL_SCENE_SPLIT`] so that the small scenes of the determinism tests
/// really split over the threads ([`dem_core::split`]; results do not depend on it,
/// which is what these tests check).
pub fn on_threads<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    dem_core::split::set_divisor(SMALL_SCENE_SPLIT);
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(f)
}

/// Four pebbles on the corners of a square in the body `xy` plane, neighbours
/// overlapping: a flat clump that meets another face to face with four contacts.
pub fn square() -> ClumpTemplate {
    let a = 0.008;
    ClumpTemplate::from_spheres(
        &[
            Point3::new(-a, -a, 0.0),
            Point3::new(a, -a, 0.0),
            Point3::new(a, a, 0.0),
            Point3::new(-a, a, 0.0),
        ],
        &[0.010; 4],
    )
    .unwrap()
}
