//! Speed of the force loop on a dense lattice: `n³` spheres on a simple cubic lattice,
//! each pressed into its six neighbours by 0.1 % of the radius, no gravity; prints
//! particle-steps per second and the time per stage.
//!
//! The third argument shuffles the insertion order (1) so memory order no longer
//! follows space, the fourth sorts bodies in space at every `k`-th list build.
//!
//! Run: `cargo run --release -p dem-core --example lattice_speed -- 30 1000 1 1`.

use dem_core::na::{Point3, Vector3};
use dem_core::{
    BodyBuilder, ContactModel, LinearSpringDashpot, Material, MaterialTable, Params, PlaneWall,
    WallKind, World, step,
};

fn main() -> Result<(), dem_core::DemError> {
    let args: Vec<usize> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let n = args.first().copied().unwrap_or(30);
    let steps = args.get(1).copied().unwrap_or(1000);
    let shuffle = args.get(2).copied().unwrap_or(0) == 1;
    let sort = args.get(3).copied().unwrap_or(0) as u32;
    let mat = Material::new(5.0e6, 0.3, 2500.0)?
        .with_restitution(0.5)?
        .with_friction(0.5)?;
    let mut world = World::new(MaterialTable::new(vec![mat])?);
    let r = 0.001;
    let pitch = 2.0 * r * 0.999;
    let mut cells: Vec<(usize, usize, usize)> = (0..n * n * n)
        .map(|k| (k % n, (k / n) % n, k / (n * n)))
        .collect();
    if shuffle {
        // A fixed multiplicative permutation: reproducible, and far from spatial order.
        let len = cells.len();
        let mut out = Vec::with_capacity(len);
        let step = (0..)
            .map(|k| 7919 + k)
            .find(|s| gcd(*s, len) == 1)
            .unwrap_or(1);
        for k in 0..len {
            out.push(cells[(k * step) % len]);
        }
        cells = out;
    }
    {
        {
            for &(ix, iy, iz) in &cells {
                let p = Point3::new(ix as f64, iy as f64, iz as f64) * pitch;
                world.add_body(
                    BodyBuilder::sphere(r)
                        .position(p)
                        .velocity(Vector3::new(1e-3, 0.0, 0.0) * ((ix + iy) % 3) as f64),
                )?;
            }
        }
    }
    // Six walls pressing on the outer layers keep the lattice compressed.
    let lo = -r * 0.999;
    let hi = (n - 1) as f64 * pitch + r * 0.999;
    for k in 0..3 {
        let mut e = Vector3::zeros();
        e[k] = 1.0;
        world.add_wall(WallKind::Plane(PlaneWall::new(Point3::from(e * lo), e, 0)?))?;
        world.add_wall(WallKind::Plane(PlaneWall::new(
            Point3::from(e * hi),
            -e,
            0,
        )?))?;
    }
    let params = Params::new(
        1.0e-5,
        ContactModel::Linear(LinearSpringDashpot::hooke(1.0)?),
    )?
    .with_skin(0.0004)?
    .with_spatial_sort(sort);
    step(&params, &mut world)?;
    let t0 = world.timings();
    let start = std::time::Instant::now();
    for _ in 0..steps {
        step(&params, &mut world)?;
    }
    let secs = start.elapsed().as_secs_f64();
    let t1 = world.timings();
    let bodies = world.bodies().len() as f64;
    println!(
        "{} bodies, {} listed pairs, {} touching: {:.3e} particle-steps/s; search {:.3} s, contacts {:.3} s, integration {:.3} s",
        bodies,
        world.contacts().len(),
        world.contacts().touching(),
        bodies * steps as f64 / secs,
        (t1.search - t0.search).as_secs_f64(),
        (t1.contacts - t0.contacts).as_secs_f64(),
        (t1.integration - t0.integration).as_secs_f64(),
    );
    Ok(())
}

fn gcd(a: usize, b: usize) -> usize {
    if b == 0 { a } else { gcd(b, a % b) }
}
