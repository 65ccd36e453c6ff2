//! `ihc run`: the four cases of Zhou et al. (2018), §4, end to end, and their outputs.
//!
//! Layout of the output directory:
//!
//! ```text
//! OUT/scene.toml            the scene run (for --resume)
//! OUT/specimen.bin          the packed specimen; specimen.vtu its stones
//! OUT/<case>/records.csv    one row per record (air voids, bonds, roller, temperature)
//! OUT/<case>/passes.csv     one row per pass
//! OUT/<case>/heights.csv    per pass (0: before rolling): h_s, column-top quantiles, roughness,
//!                           the air voids of all bands, each to its own surface
//! OUT/<case>/surface.csv    per pass and row of columns along x: mean, lowest, highest top
//! OUT/<case>/layers.csv     per pass and fixed-height layer: air voids
//! OUT/<case>/bands.csv      per pass and band along x: stones' volume share, mean height,
//!                           the band's own h_s and its air voids to it
//! OUT/<case>/surface.png, layers.png, bands.png   the surface, the layers and the
//!                           bands before rolling and after the first, middle and last pass
//! OUT/<case>/summary.json   the case's calibration, passes and timing
//! OUT/<case>/state/         checkpoint: world.bin (dem-core binary) and run.json
//! OUT/<case>/vtk/           stones, bonds (with temperature) and drum per pass, + .pvd
//! OUT/fig11a.png … fig11d.png, findings.json, findings.md, summary.json
//! ```

use crate::compaction_plot as plot;
use crate::findings;
use coupling::run::{CaseRun, pack_specimen};
use coupling::{PassProfile, PassSummary, Record, RunState, Scene};
use indicatif::{ProgressBar, ProgressStyle};
use pavement_gen::{Specimen, StoneGeometry};
use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// What `ihc run` was asked.
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// A scene file, or the embedded default.
    pub scene: Option<PathBuf>,
    /// Output directory.
    pub out: PathBuf,
    /// One case (name or 1-based index), or all.
    pub case: Option<String>,
    /// Continue the run in this directory.
    pub resume: Option<PathBuf>,
    /// Stop after this many cycles in this invocation (the run can then be resumed).
    pub max_cycles: Option<u64>,
    /// No progress bars.
    pub quiet: bool,
}

type AnyResult<T> = Result<T, String>;

fn io<E: std::fmt::Display>(path: &Path) -> impl Fn(E) -> String + '_ {
    move |e| format!("{}: {e}", path.display())
}

/// Writes `bytes` to `path` atomically: a temporary file in the same directory,
/// flushed to disk, renamed over `path`, and the directory flushed.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> AnyResult<()> {
    let dir = path.parent().unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir).map_err(io(dir))?;
    let tmp = path.with_extension("tmp");
    {
        let mut f = std::fs::File::create(&tmp).map_err(io(&tmp))?;
        f.write_all(bytes).map_err(io(&tmp))?;
        f.sync_all().map_err(io(&tmp))?;
    }
    std::fs::rename(&tmp, path).map_err(io(path))?;
    if let Ok(d) = std::fs::File::open(dir) {
        let _ = d.sync_all();
    }
    Ok(())
}

fn json<T: serde::Serialize>(v: &T) -> AnyResult<Vec<u8>> {
    serde_json::to_vec_pretty(v).map_err(|e| format!("serialising: {e}"))
}

fn records_csv(records: &[Record]) -> String {
    let mut s = String::from(
        "time_s,cycle,pass,drum_x_m,drum_z_m,sinkage_m,reaction_n,air_voids_mid,air_voids,air_voids_top,air_voids_bottom,height_m,coordination,bonds_intact,bonds_broken,bonds_reglued,bond_temperature_c,kinetic_energy_j\n",
    );
    for r in records {
        s.push_str(&format!(
            "{:.6e},{},{},{:.6e},{:.6e},{:.6e},{:.6e},{:.6},{:.6},{:.6},{:.6},{:.6e},{:.4},{},{},{},{:.3},{:.6e}\n",
            r.time,
            r.cycle,
            r.pass,
            r.drum_x,
            r.drum_z,
            r.sinkage,
            r.reaction,
            r.air_voids_mid,
            r.air_voids,
            r.air_voids_top,
            r.air_voids_bottom,
            r.height,
            r.coordination,
            r.bonds_intact,
            r.bonds_broken,
            r.bonds_reglued,
            r.bond_temperature,
            r.kinetic_energy
        ));
    }
    s
}

fn passes_csv(passes: &[PassSummary]) -> String {
    let mut s = String::from(
        "pass,air_voids,air_voids_mid,air_voids_top,air_voids_bottom,coordination,bonds_intact,broken_in_pass,reglued_in_pass,sinkage_m,reaction_n\n",
    );
    for p in passes {
        let e = &p.end;
        s.push_str(&format!(
            "{},{:.6},{:.6},{:.6},{:.6},{:.4},{},{},{},{:.6e},{:.6e}\n",
            p.pass,
            e.air_voids,
            e.air_voids_mid,
            e.air_voids_top,
            e.air_voids_bottom,
            e.coordination,
            e.bonds_intact,
            p.broken,
            p.reglued,
            e.sinkage,
            e.reaction
        ));
    }
    s
}

/// The four tables of the pass profiles (`heights.csv`, `surface.csv`, `layers.csv`,
/// `bands.csv`;
/// [`coupling::PassProfile`]).
fn profile_csvs(profiles: &[PassProfile]) -> [(&'static str, String); 4] {
    let mut h =
        String::from("pass,h_s_m,top_p10_m,top_p50_m,top_p90_m,roughness_m,air_voids_bands\n");
    let mut s = String::from("pass,x_m,top_mean_m,top_min_m,top_max_m\n");
    let mut l = String::from("pass,z0_m,z1_m,air_voids\n");
    let mut b = String::from("pass,x0_m,x1_m,volume_share,mean_height_m,h_s_m,air_voids\n");
    for p in profiles {
        let [q10, q50, q90] = p.quantiles;
        h.push_str(&format!(
            "{},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{:.6}\n",
            p.pass,
            p.height,
            q10,
            q50,
            q90,
            p.roughness,
            p.banded_air_voids(f64::NEG_INFINITY, f64::INFINITY)
        ));
        for c in &p.surface {
            s.push_str(&format!(
                "{},{:.6e},{:.6e},{:.6e},{:.6e}\n",
                p.pass, c.x, c.mean, c.min, c.max
            ));
        }
        for y in &p.bands {
            b.push_str(&format!(
                "{},{:.6e},{:.6e},{:.6},{:.6e},{:.6e},{:.6}\n",
                p.pass, y.x0, y.x1, y.volume_share, y.mean_height, y.height, y.air_voids
            ));
        }
        for y in &p.layers {
            l.push_str(&format!(
                "{},{:.6e},{:.6e},{:.6}\n",
                p.pass, y.z0, y.z1, y.air_voids
            ));
        }
    }
    [
        ("heights.csv", h),
        ("surface.csv", s),
        ("layers.csv", l),
        ("bands.csv", b),
    ]
}

/// Saves the checkpoint of `run` into `dir/state/` (world first, then the run state:
/// the run state names the step the world is at, so a crash between the two leaves the
/// previous pair or a newer world with an older state, which is refused on resume).
fn checkpoint(dir: &Path, run: &CaseRun) -> AnyResult<()> {
    let state = dir.join("state");
    std::fs::create_dir_all(&state).map_err(io(&state))?;
    let world = state.join("world.bin");
    dem_core::io::checkpoint::save(&world, run.world()).map_err(io(&world))?;
    let saved = SavedState {
        step: run.world().steps(),
        state: run.state().clone(),
    };
    write_atomic(&state.join("run.json"), &json(&saved)?)
}

#[derive(serde::Serialize, serde::Deserialize)]
struct SavedState {
    step: u64,
    state: RunState,
}

fn load_checkpoint(dir: &Path) -> AnyResult<Option<(RunState, dem_core::World)>> {
    let state = dir.join("state");
    let (wp, rp) = (state.join("world.bin"), state.join("run.json"));
    if !wp.exists() || !rp.exists() {
        return Ok(None);
    }
    let world = dem_core::io::checkpoint::load(&wp).map_err(io(&wp))?;
    let text = std::fs::read(&rp).map_err(io(&rp))?;
    let saved: SavedState = serde_json::from_slice(&text).map_err(io(&rp))?;
    if saved.step != world.steps() {
        return Err(format!(
            "{}: the run state is at cycle {} but the world at {}: refusing to resume a torn checkpoint",
            state.display(),
            saved.step,
            world.steps()
        ));
    }
    Ok(Some((saved.state, world)))
}

/// The VTK series of a case: each frame booked in the run's state (its index and time,
/// [`CaseRun::book_frame`]), so that a resumed run's collections list every frame at its
/// own time.
struct VtkFrames {
    dir: PathBuf,
}

impl VtkFrames {
    fn write(&self, run: &mut CaseRun) -> AnyResult<()> {
        std::fs::create_dir_all(&self.dir).map_err(io(&self.dir))?;
        let (k, _) = run.book_frame();
        let w = run.world();
        for (stem, text) in [
            ("stones", dem_core::io::vtk::bodies_vtu(w)),
            ("bonds", coupling::vtk::bonds_vtu(run)),
            ("drum", coupling::vtk::drum_vtu(run)),
        ] {
            let p = self.dir.join(format!("{stem}_{k:04}.vtu"));
            std::fs::write(&p, text).map_err(io(&p))?;
        }
        for stem in ["stones", "bonds", "drum"] {
            let p = self.dir.join(format!("{stem}.pvd"));
            std::fs::write(&p, coupling::vtk::pvd(stem, &run.state().frames)).map_err(io(&p))?;
        }
        Ok(())
    }
}

/// What one case produced.
struct CaseOutcome {
    name: String,
    initial_air_voids: f64,
    passes: Vec<PassSummary>,
    records: Vec<Record>,
    finished: bool,
}

/// A progress bar of `total` steps drawn with the indicatif `template` (hidden when
/// `quiet`), shared by `ihc run` and `ihc pack`.
pub(crate) fn progress_bar(total: u64, quiet: bool, template: &str) -> ProgressBar {
    if quiet {
        return ProgressBar::hidden();
    }
    let b = ProgressBar::new(total);
    b.set_style(
        ProgressStyle::with_template(template)
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    b
}

fn bar(total: u64, quiet: bool, name: &str) -> ProgressBar {
    let b = progress_bar(
        total,
        quiet,
        "{prefix:>6} [{bar:32}] {percent:>3}% {pos}/{len} cycles, {elapsed} elapsed, ETA {eta}  {msg}",
    );
    b.set_prefix(name.to_string());
    b
}

#[allow(clippy::too_many_arguments)]
fn run_case(
    scene: &Scene,
    case: &coupling::CaseScene,
    specimen: &Specimen,
    geometry: &StoneGeometry,
    out: &Path,
    resume: bool,
    budget: &mut Option<u64>,
    quiet: bool,
) -> AnyResult<CaseOutcome> {
    let dir = out.join(&case.name);
    std::fs::create_dir_all(&dir).map_err(io(&dir))?;
    let t0 = Instant::now();
    let mut run = match if resume { load_checkpoint(&dir)? } else { None } {
        Some((state, world)) => {
            if state.case != *case {
                return Err(format!(
                    "{}: the checkpoint is of a different case than the scene's `{}`",
                    dir.display(),
                    case.name
                ));
            }
            CaseRun::resume(scene, specimen, geometry, state, world).map_err(|e| e.to_string())?
        }
        None => CaseRun::new(scene, case, specimen, geometry).map_err(|e| e.to_string())?,
    };
    let frames = VtkFrames {
        dir: dir.join("vtk"),
    };
    if run.world().steps() == 0 {
        frames.write(&mut run)?;
    }
    let pb = bar(run.total_cycles(), quiet, &case.name);
    pb.set_position(run.world().steps());
    let chunk = 200u64;
    while !run.finished() {
        // Never step past a checkpoint cycle (every `checkpoint_every` cycles from the
        // run's start, and each pass end): the checkpoints fall on the same cycles
        // however the run is cut into invocations.
        let n = match budget {
            Some(0) => break,
            Some(b) => chunk.min(*b),
            None => chunk,
        }
        .min(run.cycles_to_checkpoint());
        let passes_before = run.state().passes.len();
        let records_before = run.state().records.len();
        let done = run.advance(n).map_err(|e| format!("{}: {e}", case.name))?;
        if let Some(b) = budget {
            *b -= done;
        }
        pb.set_position(run.world().steps());
        if let Some(r) = run.state().records.last() {
            pb.set_message(format!(
                "pass {}, air voids {:.2} %, bonds {}",
                r.pass,
                100.0 * r.air_voids,
                r.bonds_intact
            ));
        }
        let new_pass = run.state().passes.len() > passes_before;
        let new_record = run.state().records.len() > records_before;
        if new_pass || (scene.measure.vtk_every_record && new_record) {
            frames.write(&mut run)?;
        }
        if run.checkpoint_due() {
            checkpoint(&dir, &run)?;
        }
    }
    pb.finish_and_clear();
    let finished = run.finished();
    if !finished {
        checkpoint(&dir, &run)?;
    }
    let st = run.state();
    write_atomic(
        &dir.join("records.csv"),
        records_csv(&st.records).as_bytes(),
    )?;
    write_atomic(&dir.join("passes.csv"), passes_csv(&st.passes).as_bytes())?;
    for (name, text) in profile_csvs(&st.profiles) {
        write_atomic(&dir.join(name), text.as_bytes())?;
    }
    plot::profiles(&dir, &case.name, &st.profiles)?;
    let summary = serde_json::json!({
        "case": st.case,
        "finished": finished,
        "cycles": run.world().steps(),
        "dt_s": st.dt,
        "bodies": run.world().bodies().len(),
        "stones": specimen.stones.len(),
        "initial_bonds": st.initial_bonds,
        "initial_air_voids": st.initial_air_voids,
        "induction": st.induction,
        "passes": st.passes,
        "wall_time_s_this_invocation": t0.elapsed().as_secs_f64(),
        "timings": format!("{:?}", run.world().timings()),
    });
    write_atomic(&dir.join("summary.json"), &json(&summary)?)?;
    if !quiet {
        let last = st.passes.last();
        eprintln!(
            "{}: {} passes, air voids {:.2} % -> {} ({:.1} s)",
            case.name,
            st.passes.len(),
            100.0 * st.initial_air_voids,
            last.map_or("-".into(), |p| format!("{:.2} %", 100.0 * p.end.air_voids)),
            t0.elapsed().as_secs_f64()
        );
    }
    Ok(CaseOutcome {
        name: case.name.clone(),
        initial_air_voids: st.initial_air_voids,
        passes: st.passes.clone(),
        records: st.records.clone(),
        finished,
    })
}

/// Runs `ihc run` (module docs). Returns the process exit code's reason on failure.
pub fn run(opts: &RunOptions) -> AnyResult<()> {
    let t0 = Instant::now();
    let (scene, out, resume) = match &opts.resume {
        Some(dir) => {
            let p = dir.join("scene.toml");
            let text = std::fs::read_to_string(&p).map_err(io(&p))?;
            let scene = Scene::from_toml(&text).map_err(|e| format!("{}: {e}", p.display()))?;
            (scene, dir.clone(), true)
        }
        None => {
            let scene = match &opts.scene {
                Some(p) => {
                    let text = std::fs::read_to_string(p).map_err(io(p))?;
                    Scene::from_toml(&text).map_err(|e| format!("{}: {e}", p.display()))?
                }
                None => Scene::default(),
            };
            (scene, opts.out.clone(), false)
        }
    };
    std::fs::create_dir_all(&out).map_err(io(&out))?;
    let cases: Vec<coupling::CaseScene> = match &opts.case {
        Some(c) => vec![scene.case(c).map_err(|e| e.to_string())?.clone()],
        None => scene.cases.clone(),
    };
    let spec_path = out.join("specimen.bin");
    let specimen = if resume && spec_path.exists() {
        pavement_gen::io::load(&spec_path).map_err(io(&spec_path))?
    } else {
        write_atomic(&out.join("scene.toml"), scene.to_toml().as_bytes())?;
        let pb = if opts.quiet {
            ProgressBar::hidden()
        } else {
            ProgressBar::new_spinner()
        };
        pb.set_prefix("pack");
        let packed = pack_specimen(&scene, &mut |p| {
            pb.set_message(format!(
                "packing: stage {} step {} scale {:.3} overlaps {} KE {:.2e} J",
                p.stage, p.step, p.scale, p.overlaps, p.kinetic_energy
            ));
            pb.tick();
        })
        .map_err(|e| e.to_string())?;
        pb.finish_and_clear();
        if !opts.quiet {
            eprintln!(
                "packed {} stones ({} bodies) in {:.1} s",
                packed.specimen.stones.len(),
                packed.world.bodies().len(),
                t0.elapsed().as_secs_f64()
            );
        }
        pavement_gen::io::save(&spec_path, &packed.specimen).map_err(io(&spec_path))?;
        let v = out.join("specimen.vtu");
        std::fs::write(&v, dem_core::io::vtk::bodies_vtu(&packed.world)).map_err(io(&v))?;
        packed.specimen
    };
    let geometry = StoneGeometry::new(specimen.model).map_err(|e| e.to_string())?;
    let mut budget = opts.max_cycles;
    let mut outcomes = Vec::new();
    for case in &cases {
        let o = run_case(
            &scene,
            case,
            &specimen,
            &geometry,
            &out,
            resume,
            &mut budget,
            opts.quiet,
        )?;
        let stop = !o.finished;
        outcomes.push(o);
        if stop {
            eprintln!(
                "stopped after --max-cycles; continue with `ihc run --resume {}`",
                out.display()
            );
            return Ok(());
        }
    }
    // Figures and findings over the cases run.
    let by_name: BTreeMap<String, Vec<PassSummary>> = outcomes
        .iter()
        .map(|o| (o.name.clone(), o.passes.clone()))
        .collect();
    let first_mid: BTreeMap<String, Vec<f64>> = outcomes
        .iter()
        .map(|o| {
            (
                o.name.clone(),
                o.records
                    .iter()
                    .filter(|r| r.pass == 1)
                    .map(|r| r.air_voids_mid)
                    .collect(),
            )
        })
        .collect();
    let fig_a = outcomes
        .iter()
        .find(|o| o.name == "case2")
        .unwrap_or(&outcomes[0]);
    plot::fig11a(&out.join("fig11a.png"), &fig_a.name, &fig_a.records)?;
    let b: Vec<(String, f64, Vec<PassSummary>)> = outcomes
        .iter()
        .map(|o| (o.name.clone(), o.initial_air_voids, o.passes.clone()))
        .collect();
    plot::fig11b(&out.join("fig11b.png"), &b)?;
    for (label, name) in [("c", "case2"), ("d", "case4")] {
        if let Some(o) = outcomes.iter().find(|o| o.name == name) {
            plot::fig11cd(
                &out.join(format!("fig11{label}.png")),
                label,
                name,
                &o.passes,
            )?;
        }
    }
    let f = findings::check(&by_name, &first_mid, 2);
    write_atomic(&out.join("findings.json"), &json(&f)?)?;
    write_atomic(
        &out.join("findings.md"),
        findings::markdown(&f, &scene.title).as_bytes(),
    )?;
    let summary = serde_json::json!({
        "title": scene.title,
        "cases": outcomes.iter().map(|o| serde_json::json!({
            "case": o.name,
            "initial_air_voids": o.initial_air_voids,
            "air_voids_per_pass": o.passes.iter().map(|p| p.end.air_voids).collect::<Vec<_>>(),
        })).collect::<Vec<_>>(),
        "findings": f,
        "wall_time_s": t0.elapsed().as_secs_f64(),
    });
    write_atomic(&out.join("summary.json"), &json(&summary)?)?;
    if !opts.quiet {
        print!("{}", findings::markdown(&f, &scene.title));
        println!(
            "wrote {} ({:.1} s)",
            out.display(),
            t0.elapsed().as_secs_f64()
        );
    }
    Ok(())
}
