//! Packs a porous-asphalt specimen by the shrink-and-grow procedure of Zhou et al.
//! (2018), Fig. 8, and writes what a person looks at.
//!
//! The stones of a PA 0/16 slab (Table 1; all stones ≥ 2 mm) are drawn class by class,
//! placed at random shrunk 50×, grown back in 10 steps of 50^(1/10) with the DEM relaxing
//! the overlaps between steps, and settled under gravity in the closed box at the loose
//! air voids (25 %). The program prints the progress (stage, overlaps, kinetic energy),
//! the air voids of the specimen and of its thirds, the mean coordination, and writes the
//! specimen (`specimen.bin`), the pebbles (`pebbles.vtu`) and the polyhedra
//! (`polyhedra.vtu`) into `OUT`.
//!
//! `cargo run --release -p pavement-gen --example pack_slab -- [SIDE_M] [PEBBLES] [OUT]`
//! (defaults 0.06 m, 0 = spheres, `out`).

use pavement_gen::measure::{
    Region, air_void_profile, air_voids_exact, air_voids_voxel, coordination,
};
use pavement_gen::{MixDesign, PackOptions, Slab, StoneModel, io, pack};
use std::path::PathBuf;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let side: f64 = args.get(1).map(|s| s.parse()).transpose()?.unwrap_or(0.06);
    let pebbles: usize = args.get(2).map(|s| s.parse()).transpose()?.unwrap_or(0);
    let out = PathBuf::from(args.get(3).map(String::as_str).unwrap_or("out"));
    let model = if pebbles == 0 {
        StoneModel::Spheres
    } else {
        StoneModel::Clumps { pebbles }
    };
    let slab = Slab::new(side, side, 0.05, 0.20, 0.25)?;
    let t = std::time::Instant::now();
    let mut stage = 0;
    let packed = pack(
        &MixDesign::pa_0_16(),
        &slab,
        model,
        1,
        &PackOptions::default(),
        &mut |p| {
            if p.stage != stage || p.step % 1000 == 0 {
                println!(
                    "stage {:2} step {:5} scale {:.3} overlaps {:6} mean overlap {:.4} KE {:.3e} J",
                    p.stage, p.step, p.scale, p.overlaps, p.mean_overlap, p.kinetic_energy
                );
                stage = p.stage;
            }
        },
    )?;
    let s = &packed.specimen;
    println!(
        "{} stones, {} bodies, {} DEM steps in {:.1?}",
        s.stones.len(),
        packed.world.bodies().len(),
        packed.steps,
        t.elapsed()
    );
    let whole = match model {
        StoneModel::Spheres => air_voids_exact(s, &packed.world, &Region::whole(s))?,
        StoneModel::Clumps { .. } => {
            air_voids_voxel(s, &packed.geometry, &Region::whole(s), 2.5e-4)?
        }
    };
    let thirds = air_void_profile(s, &packed.world, &packed.geometry, 2.5e-4)?;
    println!(
        "air voids {:.2} % (bottom {:.2}, middle {:.2}, top {:.2} %), coordination {:.2}",
        100.0 * whole.air_voids,
        100.0 * thirds[0].air_voids,
        100.0 * thirds[1].air_voids,
        100.0 * thirds[2].air_voids,
        coordination(&packed.world, s.stones.len()).mean
    );
    std::fs::create_dir_all(&out)?;
    io::save(&out.join("specimen.bin"), s)?;
    std::fs::write(
        out.join("pebbles.vtu"),
        dem_core::io::vtk::bodies_vtu(&packed.world),
    )?;
    std::fs::write(
        out.join("polyhedra.vtu"),
        io::polyhedra_vtu(s, &packed.geometry),
    )?;
    println!("wrote {}", out.display());
    Ok(())
}
