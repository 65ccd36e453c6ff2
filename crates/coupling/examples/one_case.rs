//! Runs one case of the default scene (or a scene file) and prints its records: a quick
//! look at a compaction without the command line's outputs.
//!
//! `cargo run --release -p coupling --example one_case -- [CASE] [PASSES] [SCENE.toml]`
//! (defaults: case1, the scene's passes, the embedded default scene).

use coupling::Scene;
use coupling::run::{CaseRun, pack_specimen};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let case = args.get(1).cloned().unwrap_or_else(|| "case1".into());
    let mut scene = match args.get(3) {
        Some(p) => Scene::from_toml(&std::fs::read_to_string(p)?)?,
        None => Scene::default(),
    };
    if let Some(p) = args.get(2) {
        scene.roller.passes = p.parse()?;
    }
    let t = std::time::Instant::now();
    let packed = pack_specimen(&scene, &mut |_| {})?;
    println!(
        "packed {} stones in {:.1?}",
        packed.specimen.stones.len(),
        t.elapsed()
    );
    let c = scene.case(&case)?.clone();
    let t = std::time::Instant::now();
    let mut run = CaseRun::new(&scene, &c, &packed.specimen, &packed.geometry)?;
    let st = run.state();
    println!(
        "{}: dt {:.3e} s, {} cycles per pass, {} bonds, initial air voids {:.2} %, set-up {:.1?}",
        c.name,
        st.dt,
        st.schedule.steps_per_pass,
        st.initial_bonds,
        100.0 * st.initial_air_voids,
        t.elapsed()
    );
    if let Some(i) = &st.induction {
        println!("coil: {i:?}");
    }
    let t = std::time::Instant::now();
    println!(
        "pass     x(m)  sink(mm)  R(N)    n_mid%  n%     top%   bot%   h(mm)  Z     intact broken reglued T(C)"
    );
    let mut shown = 0;
    while !run.finished() {
        run.advance(1000)?;
        for r in &run.state().records[shown..] {
            println!(
                "{:4} {:8.4} {:8.3} {:8.1} {:6.2} {:6.2} {:6.2} {:6.2} {:6.2} {:5.2} {:6} {:6} {:6} {:6.1}",
                r.pass,
                r.drum_x,
                1e3 * r.sinkage,
                r.reaction,
                100.0 * r.air_voids_mid,
                100.0 * r.air_voids,
                100.0 * r.air_voids_top,
                100.0 * r.air_voids_bottom,
                1e3 * r.height,
                r.coordination,
                r.bonds_intact,
                r.bonds_broken,
                r.bonds_reglued,
                r.bond_temperature
            );
        }
        shown = run.state().records.len();
    }
    println!(
        "ran in {:.1?}; timings {:?}",
        t.elapsed(),
        run.world().timings()
    );
    Ok(())
}
