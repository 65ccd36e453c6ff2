//! Spheres settling into a bed: the `settle-30k` scene of the benchmarks.
//!
//! Physics: spheres of diameter 2 mm (ρ = 2500 kg/m³) start on a 2.5 mm lattice,
//! jittered by up to 0.2 mm, and fall under gravity into a box with a floor and four
//! walls. Contacts are linear spring–dashpots whose stiffness LIGGGHTS's `model hooke`
//! would derive from E = 5 MPa, ν = 0.3 (`k_n = (16/15)√R* E* (15m*V_c²/(16√R*E*))^{1/5}`,
//! V_c = 1 m/s), restitution 0.5 and friction 0.5, with tangential history;
//! Δt = 10⁻⁵ s, skin 0.4 mm.
//!
//! The program settles the bed, writes a checkpoint (so later runs start from the
//! bed), times a second phase, and writes ParaView files of the first and last states.
//!
//! Run: `cargo run --release -p dem-core --example settle -- 24 52 20000 10000 out/`
//! (lattice `nx × nx × nz`, settling steps, timed steps, output directory).

use dem_core::io::{checkpoint, vtk::VtkSeries};
use dem_core::na::{Point3, Vector3};
use dem_core::{
    BodyBuilder, ContactModel, LinearSpringDashpot, Material, MaterialTable, Params, PlaneWall,
    WallKind, World, step,
};
use std::path::PathBuf;

fn scene(nx: usize, nz: usize) -> Result<World, dem_core::DemError> {
    let mat = Material::new(5.0e6, 0.3, 2500.0)?
        .with_restitution(0.5)?
        .with_friction(0.5)?;
    let mut world = World::new(MaterialTable::new(vec![mat])?);
    let side = nx as f64 * 0.0025;
    for (p, n) in [
        (Point3::origin(), Vector3::z()),
        (Point3::origin(), Vector3::x()),
        (Point3::new(side, 0.0, 0.0), -Vector3::x()),
        (Point3::origin(), Vector3::y()),
        (Point3::new(0.0, side, 0.0), -Vector3::y()),
    ] {
        world.add_wall(WallKind::Plane(PlaneWall::new(p, n, 0)?))?;
    }
    // A small deterministic generator for the jitter (xorshift64*), seeded.
    let mut s: u64 = 15_485_863;
    let mut jitter = || {
        s ^= s >> 12;
        s ^= s << 25;
        s ^= s >> 27;
        let u = (s.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64;
        (2.0 * u - 1.0) * 0.0002
    };
    for iz in 0..nz {
        for iy in 0..nx {
            for ix in 0..nx {
                let c = Point3::new(
                    0.00125 + ix as f64 * 0.0025 + jitter(),
                    0.00125 + iy as f64 * 0.0025 + jitter(),
                    0.00125 + iz as f64 * 0.0025 + jitter(),
                );
                world.add_body(BodyBuilder::sphere(0.001).position(c))?;
            }
        }
    }
    Ok(world)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let num = |k: usize, d: usize| args.get(k).and_then(|a| a.parse().ok()).unwrap_or(d);
    let (nx, nz, settle, timed) = (num(0, 12), num(1, 26), num(2, 20_000), num(3, 2_000));
    let out = PathBuf::from(args.get(4).cloned().unwrap_or_else(|| "settle-out".into()));
    let params = Params::new(
        1.0e-5,
        ContactModel::Linear(LinearSpringDashpot::hooke(1.0)?),
    )?
    .with_gravity(Vector3::new(0.0, 0.0, -9.81))?
    .with_skin(0.0004)?;
    let ckpt = out.join(format!("bed-{nx}x{nz}-{settle}.ckpt"));
    let mut series = VtkSeries::new(&out, "settle");
    let mut world = if ckpt.exists() {
        checkpoint::load(&ckpt)?
    } else {
        let mut w = scene(nx, nz)?;
        series.write(&w)?; // frame 0: the initial lattice
        for _ in 0..settle {
            step(&params, &mut w)?;
        }
        checkpoint::save(&ckpt, &w)?;
        w
    };
    let t0 = world.timings();
    let start = std::time::Instant::now();
    for _ in 0..timed {
        step(&params, &mut world)?;
    }
    let secs = start.elapsed().as_secs_f64();
    let t1 = world.timings();
    series.write(&world)?;
    let n = world.bodies().len() as f64;
    let e = world.energy(&params);
    println!("{}", world.summary(&params));
    println!(
        "timed: {:.3e} particle-steps/s (search {:.2} s, contacts {:.2} s, integration {:.2} s)",
        n * timed as f64 / secs,
        (t1.search - t0.search).as_secs_f64(),
        (t1.contacts - t0.contacts).as_secs_f64(),
        (t1.integration - t0.integration).as_secs_f64()
    );
    println!(
        "mean coordination {:.3}, kinetic energy {:.3e} J, dissipated {:.3e} J",
        world.mean_coordination(),
        e.kinetic_translational + e.kinetic_rotational,
        e.dissipated_contacts + e.dissipated_damping
    );
    Ok(())
}
