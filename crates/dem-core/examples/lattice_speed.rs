//! Speed of the force loop on a dense lattice: `n³` spheres on a simple cubic lattice,
//! each pressed into its six neighbours by 0.1 % of the radius, no gravity; prints
//! particle-steps per second and the time per stage.
//!
//! Run: `cargo run --release -p dem-core --example lattice_speed -- 30 1000`.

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
    let mat = Material::new(5.0e6, 0.3, 2500.0)?
        .with_restitution(0.5)?
        .with_friction(0.5)?;
    let mut world = World::new(MaterialTable::new(vec![mat])?);
    let r = 0.001;
    let pitch = 2.0 * r * 0.999;
    for iz in 0..n {
        for iy in 0..n {
            for ix in 0..n {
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
    .with_skin(0.0004)?;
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
