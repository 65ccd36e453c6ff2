//! Induction heating of a porous-asphalt lift by a coil moving with the roller.
//!
//! The physics: `ρc ∂T/∂t = ∇·(k∇T) + q(x − v t)` in a 50 mm asphalt lift on a 100 mm
//! asphalt base, with convection (Alford/Barber, 8 km/h wind) and radiation (ε = 0.95) on
//! the surface, insulated elsewhere. The Joule heat `q` stands in for the eddy-current
//! solution: a Gaussian footprint of radius 60 mm under the coil, decaying over 15 mm with
//! depth, 30 MW/m³ at its peak, carried along x at 5 cm/s for 8 s (from x = 0.1 m to 0.5 m) ([`fem_core::Moving`]).
//!
//! The code follows the data: mesh (graded toward the surface) → regions → space →
//! problem → BDF2 steps into a [`heat_fem::TemperatureHistory`] → a ParaView series
//! (`target/moving_coil/heating.pvd`) and a table of surface temperatures under the track.
//!
//! Run with `cargo run --release -p heat-fem --example moving_coil`.

use fem_core::{Constant, FnField, FunctionSpace, Grading, Moving, Order, ScalarField, generate};
use heat_fem::{
    Boundary, HeatProblem, HeatSolver, Material, Scheme, TemperatureHistory, convection_alford,
};
use nalgebra::{Point3, Vector3};
use std::collections::BTreeMap;
use std::sync::Arc;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let (lift, base) = (0.05, 0.10);
    let depth = lift + base;
    let grading = Grading {
        axis: 2,
        toward_max: true,
        ratio: 6.0,
    };
    let mut mesh = generate::cuboid(
        [0.0, 0.0, 0.0],
        [0.6, 0.2, depth],
        [48, 16, 12],
        Some(grading),
    )?;
    // region 1: the lift (above z = base), region 2: the base
    mesh.retag_regions(|c, _| if c.z > base { 1 } else { 2 });
    let space = Arc::new(FunctionSpace::new(Arc::new(mesh), Order::P1));
    let materials = BTreeMap::from([
        (1, Material::pavecool_dense_graded()),
        (2, Material::pavecool_asphalt_base()),
    ]);
    let surface = Boundary::Surface {
        tag: generate::ZMAX,
        h: convection_alford(8.0 / 3.6),
        air: 10.0,
        emissivity: 0.95,
        sky: 10.0,
    };
    let (q0, radius, decay, speed) = (3.0e7, 0.06, 0.015, 0.05);
    let footprint = FnField(move |p: &Point3<f64>, _t: f64| {
        q0 * (-(p.x * p.x + p.y * p.y) / (radius * radius)).exp() * (p.z / decay).exp()
    });
    // the coil enters at x = 0.1 m on the centre line y = 0.1 m, at the surface z = depth
    let source = Arc::new(Moving::new(
        footprint,
        Vector3::new(speed, 0.0, 0.0),
        Point3::new(0.1, 0.1, depth),
    ));
    let problem =
        HeatProblem::new(space.clone(), materials, vec![surface])?.with_source(source, speed)?;
    let mut solver = HeatSolver::new(problem, Scheme::Bdf2, &Constant(60.0), 0.0)?;
    let mut history = TemperatureHistory::new(space.clone());
    // Δt = 0.2 s moves the coil 10 mm per step, below the smallest element (18 mm edge)
    let warnings = solver.run(0.2, 40, 2, &mut history)?; // 8 s, a state every 0.4 s
    for w in &warnings {
        eprintln!("warning: {w}");
    }
    let out = std::path::Path::new("target/moving_coil");
    history.write_vtk(out, "heating")?;
    println!("surface temperature under the track at t = 8 s (coil centre at x = 0.5 m):");
    println!("{:>8} {:>10}", "x (m)", "T (°C)");
    for i in 0..=12 {
        let x = 0.05 * i as f64;
        println!(
            "{x:>8.2} {:>10.2}",
            history.value(&Point3::new(x, 0.1, depth), 8.0)
        );
    }
    println!("series written to {}", out.join("heating.pvd").display());
    Ok(())
}
