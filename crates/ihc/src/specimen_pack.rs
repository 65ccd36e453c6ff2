//! `ihc pack`: one specimen packed by the shrink-and-grow procedure (Zhou et al. 2018,
//! Fig. 8) from a [`PackScene`], measured and written.
//!
//! Written to the output directory: `scene.toml` (the scene as run, every key),
//! `specimen.bin` (the compact versioned specimen of [`pavement_gen::io`]; with `--json`
//! also `specimen.json`), `pebbles.vtu` (the DEM bodies), `polyhedra.vtu` (the stones'
//! polyhedra, clumps only), `progress.csv` (one line per relaxation check: stage, step,
//! scale, overlaps, mean overlap, kinetic energy) and `summary.json` (the
//! [`PackReport`]), which is also printed.

use crate::compaction::{progress_bar, write_atomic};
use pavement_gen::{PackReport, PackScene, StoneModel};
use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Instant;

/// What `ihc pack` was asked.
#[derive(Debug, Clone)]
pub struct PackRequest {
    /// A scene file, or the embedded default.
    pub scene: Option<PathBuf>,
    /// Output directory.
    pub out: PathBuf,
    /// Also write the specimen as JSON.
    pub json: bool,
    /// No progress bar or report on the terminal.
    pub quiet: bool,
}

/// Why `ihc pack` stopped: a bad scene (exit code 2) or a failure while packing or
/// writing (exit code 1).
#[derive(Debug)]
pub enum PackFailure {
    /// The scene file cannot be read or is invalid.
    Scene(String),
    /// Packing, measuring or writing failed.
    Run(String),
}

/// Reads the scene of `request` (or the default).
pub fn scene(request: &PackRequest) -> Result<PackScene, PackFailure> {
    match &request.scene {
        None => Ok(PackScene::default()),
        Some(p) => {
            let text = std::fs::read_to_string(p)
                .map_err(|e| PackFailure::Scene(format!("{}: {e}", p.display())))?;
            PackScene::from_toml(&text)
                .map_err(|e| PackFailure::Scene(format!("{}: {e}", p.display())))
        }
    }
}

/// Packs, measures and writes (module docs).
pub fn run(request: &PackRequest) -> Result<PackReport, PackFailure> {
    let scene = scene(request)?;
    let out = &request.out;
    let fail = |e: String| PackFailure::Run(e);
    write_atomic(&out.join("scene.toml"), scene.to_toml().as_bytes()).map_err(fail)?;
    let stages = scene.pack.stages as u64 + 1;
    let pb = progress_bar(
        stages,
        request.quiet,
        "pack [{bar:24}] stage {pos}/{len}, {elapsed} elapsed  {msg}",
    );
    let mut progress =
        String::from("stage,step,scale,overlaps,mean_overlap,kinetic_energy_J,list_builds,dt_s\n");
    let t = Instant::now();
    let packed = scene
        .pack(&mut |p| {
            let _ = writeln!(
                progress,
                "{},{},{:e},{},{:e},{:e},{},{:e}",
                p.stage,
                p.step,
                p.scale,
                p.overlaps,
                p.mean_overlap,
                p.kinetic_energy,
                p.list_builds,
                p.dt
            );
            pb.set_position(p.stage as u64);
            let what = if p.stage as u64 == stages {
                "settling"
            } else {
                "growing"
            };
            pb.set_message(format!(
                "{what}: step {} scale {:.3} overlaps {} mean overlap {:.4} KE {:.2e} J",
                p.step, p.scale, p.overlaps, p.mean_overlap, p.kinetic_energy
            ));
        })
        .map_err(|e| fail(e.to_string()))?;
    let secs = t.elapsed().as_secs_f64();
    pb.finish_and_clear();
    write_atomic(&out.join("progress.csv"), progress.as_bytes()).map_err(fail)?;
    let report =
        PackReport::new(&packed, scene.measure.voxel_size).map_err(|e| fail(e.to_string()))?;
    let s = &packed.specimen;
    let bin = pavement_gen::io::to_bytes(s).map_err(|e| fail(e.to_string()))?;
    write_atomic(&out.join("specimen.bin"), &bin).map_err(fail)?;
    if request.json {
        let json = pavement_gen::io::to_json(s).map_err(|e| fail(e.to_string()))?;
        write_atomic(&out.join("specimen.json"), json.as_bytes()).map_err(fail)?;
    }
    write_atomic(
        &out.join("pebbles.vtu"),
        dem_core::io::vtk::bodies_vtu(&packed.world).as_bytes(),
    )
    .map_err(fail)?;
    if let StoneModel::Clumps { .. } = s.model {
        write_atomic(
            &out.join("polyhedra.vtu"),
            pavement_gen::io::polyhedra_vtu(s, &packed.geometry).as_bytes(),
        )
        .map_err(fail)?;
    }
    write_atomic(&out.join("summary.json"), report.to_json().as_bytes()).map_err(fail)?;
    if !request.quiet {
        print!("{}", report.text());
        println!(
            "packed in {secs:.1} s; specimen.bin {} bytes; wrote {}",
            bin.len(),
            out.display()
        );
    }
    Ok(report)
}
