//! A circular coil over an asphalt lift, axisymmetric.
//!
//! One turn of square section `b × b` (b = 10 mm) at mean radius R = 100 mm, its lower
//! face 15 mm above an 80 mm lift of an inductive mix (σ = 100 S/m, a mix with steel
//! fibres; μ_r = 1), driven by 1 A. The program
//!
//! 1. solves the coil in air and compares its inductance with the closed form for a
//!    thin circular loop, `L = μ0·R·(ln(8R/g) − 2)`, `g = 0.44705·b` the geometric mean
//!    distance of a square section from itself (Rosa & Grover 1916, eqs. 7 and 152;
//!    valid to O((b/R)²), here about 1 %);
//! 2. solves it over the lift at 10–80 kHz and prints the Joule power in the lift, `P/f²`
//!    and `½·ΔR·I²`, the change of the coil's resistance made by the lift, which equals
//!    `P` by Poynting's theorem. While the skin depth (0.50 m at 10 kHz, 0.18 m at
//!    80 kHz) is large against the 80 mm lift, the lift is thin: `q = ½σω²|A|²` with `A`
//!    set by the coil, and `P/f²` stays constant; it falls by some per cent at 80 kHz,
//!    where the eddy currents begin to screen the lift from the coil.
//!
//! `cargo run --release -p em-fem --example coil_over_lift` (a few seconds).

use em_fem::{Coil, Drive, EddyProblemBuilder, EddySolution, Formulation, MU0, Material, c64};
use fem_core::generate;
use std::sync::Arc;

const R: f64 = 0.100; // m, mean radius of the turn
const B: f64 = 0.010; // m, side of its square section
const GAP: f64 = 0.015; // m, lift surface to the coil's lower face
const DEPTH: f64 = 0.080; // m, lift thickness
const FAR: f64 = 1.0; // m, A = 0 on r = FAR and z = ±FAR (10 R: the dipole field is ~1e-3)
// region tags
const AIR: u32 = 1;
const LIFT: u32 = 2;
const COIL: u32 = 3;

fn solve(f: f64, lift: Material) -> Result<EddySolution, Box<dyn std::error::Error>> {
    let h = 1.0e-3; // m, elements in and next to the coil and at the surface
    let xs = generate::axis_segments(
        &[0.0, R - B / 2.0, R + B / 2.0, FAR],
        &[(4.0 * h, 4.0 * h), (h, h), (h, 0.05)],
        1.15,
    )?;
    // below the surface: fine at z = 0, coarser downward (built upward, then mirrored)
    let down = generate::axis_segments(&[0.0, DEPTH, FAR], &[(h, 0.01), (h, 0.05)], 1.15)?;
    let up = generate::axis_segments(
        &[0.0, GAP, GAP + B, FAR],
        &[(h, h), (h, h), (h, 0.05)],
        1.15,
    )?;
    let mut zs: Vec<f64> = down.iter().rev().map(|z| -z).collect();
    zs.extend_from_slice(&up[1..]);
    let mut mesh = generate::rectangle_from_axes(&xs, &zs)?;
    mesh.retag_regions(|c, _| {
        if c.y < 0.0 && c.y > -DEPTH {
            LIFT
        } else if (c.x - R).abs() < B / 2.0 && c.y > GAP && c.y < GAP + B {
            COIL
        } else {
            AIR
        }
    });
    let mut builder = EddyProblemBuilder::new(Formulation::Axisymmetric)
        .frequency(f)
        .material(AIR, Material::air())
        .material(LIFT, lift)
        .coil(Coil::new(
            "turn",
            &[(COIL, 1.0)],
            1.0,
            Drive::Current(c64::new(1.0, 0.0)),
        )?);
    for tag in [generate::XMAX, generate::YMIN, generate::YMAX] {
        builder = builder.dirichlet(tag, c64::new(0.0, 0.0));
    }
    Ok(builder.build(Arc::new(mesh))?.solve()?)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let in_air = solve(20e3, Material::air())?;
    let l_fe = in_air.impedance(0).inductance;
    let l_ref = MU0 * R * ((8.0 * R / (0.44705 * B)).ln() - 2.0);
    println!(
        "inductance in air: FE {:.4} µH, thin loop {:.4} µH, difference {:+.2} %  ({} unknowns)",
        l_fe * 1e6,
        l_ref * 1e6,
        100.0 * (l_fe - l_ref) / l_ref,
        in_air.potential().len(),
    );

    let mix = Material::new(100.0, 1.0)?;
    println!(
        "lift σ = 100 S/m: skin depth at 80 kHz {:.2} m",
        mix.skin_depth(80e3)
    );
    println!("   f (kHz)   P lift (W)     P/f² (W/Hz²)   ΔR·I²/2 (W)");
    for f in [10e3, 20e3, 40e3, 80e3] {
        let sol = solve(f, mix)?;
        let p = sol.region_power(LIFT);
        let dr = sol.impedance(0).resistance - in_air.impedance(0).resistance;
        println!(
            "   {:7.0} {p:12.4e} {:14.4e} {:13.4e}",
            f / 1e3,
            p / (f * f),
            0.5 * dr
        );
    }
    Ok(())
}
