//! Packs a small PA 0/16 specimen and prints the progress of each stage.
use pavement_gen::{MixDesign, PackOptions, Slab, StoneModel, pack};
fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let side: f64 = args.get(1).map(|s| s.parse()).transpose()?.unwrap_or(0.06);
    let pebbles: usize = args.get(2).map(|s| s.parse()).transpose()?.unwrap_or(0);
    let model = if pebbles == 0 {
        StoneModel::Spheres
    } else {
        StoneModel::Clumps { pebbles }
    };
    let slab = Slab::new(side, side, 0.05, 0.20, 0.25)?;
    let t = std::time::Instant::now();
    let mut last = 0;
    let packed = pack(
        &MixDesign::pa_0_16(),
        &slab,
        model,
        1,
        &PackOptions::default(),
        &mut |p| {
            if p.stage != last || p.step % 500 == 0 {
                println!(
                    "stage {:2} step {:5} scale {:.3} overlaps {:6} mean {:.4} KE {:.3e}",
                    p.stage, p.step, p.scale, p.overlaps, p.mean_overlap, p.kinetic_energy
                );
                last = p.stage;
            }
        },
    )?;
    println!(
        "stones {} bodies {} steps {} time {:.1?}",
        packed.specimen.stones.len(),
        packed.world.bodies().len(),
        packed.steps,
        t.elapsed()
    );
    println!("stage overlaps {:?}", packed.stage_overlap);
    Ok(())
}
