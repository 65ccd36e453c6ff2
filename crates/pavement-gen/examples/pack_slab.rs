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

use pavement_gen::{PackReport, PackScene, Slab, io};
use std::path::PathBuf;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let side: f64 = args.get(1).map(|s| s.parse()).transpose()?.unwrap_or(0.06);
    let pebbles: usize = args.get(2).map(|s| s.parse()).transpose()?.unwrap_or(0);
    let out = PathBuf::from(args.get(3).map(String::as_str).unwrap_or("out"));
    let scene = PackScene {
        pebbles,
        slab: Slab::new(side, side, 0.05, 0.20, 0.25)?,
        ..PackScene::default()
    };
    let t = std::time::Instant::now();
    let mut stage = 0;
    let packed = scene.pack(&mut |p| {
        if p.stage != stage || p.step % 1000 == 0 {
            println!(
                "stage {:2} step {:5} scale {:.3} overlaps {:6} mean overlap {:.4} KE {:.3e} J",
                p.stage, p.step, p.scale, p.overlaps, p.mean_overlap, p.kinetic_energy
            );
            stage = p.stage;
        }
    })?;
    println!("packed in {:.1?}", t.elapsed());
    let report = PackReport::new(&packed, scene.measure.voxel_size)?;
    print!("{}", report.text());
    let s = &packed.specimen;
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
