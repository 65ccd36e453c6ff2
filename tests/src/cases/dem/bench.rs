//! Benchmarks of `dem-core`: `settle-30k` (LIGGGHTS side by side) and
//! `settle-pa016-spheres`.

use crate::case::{CaseError, Context, err};
use crate::driver::peak_rss_bytes;
use crate::record::Row;
use dem_core::na::{Point3, Vector3};
use dem_core::{
    BodyBuilder, ContactModel, LinearSpringDashpot, Material, MaterialTable, Params, PlaneWall,
    WallKind, World, step,
};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::time::Instant;

/// The LIGGGHTS input of `settle-30k` (the scene this file rebuilds).
pub const LIGGGHTS_SETTLE: &str = include_str!("../../../peers/liggghts-settle.in");

/// Material and law of the settle scenes: E = 5 MPa, ν = 0.3, e = 0.5, μ = 0.5,
/// ρ = 2500 kg/m³, Hooke stiffness at V_c = 1 m/s (LIGGGHTS `model hooke`).
fn settle_material() -> Result<MaterialTable, CaseError> {
    let m = Material::new(5.0e6, 0.3, 2500.0)
        .and_then(|m| m.with_restitution(0.5))
        .and_then(|m| m.with_friction(0.5))
        .map_err(err("material"))?;
    MaterialTable::new(vec![m]).map_err(err("table"))
}

fn settle_params(skin: f64) -> Result<Params, CaseError> {
    let law = LinearSpringDashpot::hooke(1.0).map_err(err("law"))?;
    Params::new(1.0e-5, ContactModel::Linear(law))
        .and_then(|p| p.with_gravity(Vector3::new(0.0, 0.0, -9.81)))
        .and_then(|p| p.with_skin(skin))
        .map_err(err("params"))
}

/// A floor `z = 0` and four side planes of an open-topped square box of side `side`
/// (m) from the origin, material 0.
pub(crate) fn add_walls(world: &mut World, side: f64) -> Result<(), CaseError> {
    let planes = [
        (Point3::new(0.0, 0.0, 0.0), Vector3::z()),
        (Point3::new(0.0, 0.0, 0.0), Vector3::x()),
        (Point3::new(side, 0.0, 0.0), -Vector3::x()),
        (Point3::new(0.0, 0.0, 0.0), Vector3::y()),
        (Point3::new(0.0, side, 0.0), -Vector3::y()),
    ];
    for (p, n) in planes {
        world
            .add_wall(WallKind::Plane(
                PlaneWall::new(p, n, 0).map_err(err("plane"))?,
            ))
            .map_err(err("wall"))?;
    }
    Ok(())
}

/// The settle-30k scene: `nx × nx × nz` spheres (d = 2 mm) on a 2.5 mm simple cubic
/// lattice from 1.25 mm, jittered by up to 0.2 mm per axis, in a box of side
/// `nx·2.5 mm` with a floor and four side walls. Full size: 24 × 24 × 52 = 29,952.
pub fn settle_scene(nx: usize, nz: usize, seed: u64) -> Result<World, CaseError> {
    let mut world = World::new(settle_material()?);
    add_walls(&mut world, nx as f64 * 0.0025)?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    for iz in 0..nz {
        for iy in 0..nx {
            for ix in 0..nx {
                let mut j = || rng.random_range(-0.0002..0.0002);
                let c = Point3::new(
                    0.00125 + ix as f64 * 0.0025 + j(),
                    0.00125 + iy as f64 * 0.0025 + j(),
                    0.00125 + iz as f64 * 0.0025 + j(),
                );
                world
                    .add_body(BodyBuilder::sphere(0.001).position(c))
                    .map_err(err("sphere"))?;
            }
        }
    }
    Ok(world)
}

/// Top of the bed: the highest sphere surface among spheres touching at least one
/// other body or wall (a stray bouncing sphere does not count), m.
pub fn bed_height(world: &World) -> f64 {
    let b = world.bodies();
    let counts = world.contact_counts();
    (0..b.len())
        .filter(|&i| counts[i] > 0)
        .map(|i| b.position(i).z + b.radius(i))
        .fold(0.0, f64::max)
}

/// Runs `f` on a pool of `threads` rayon threads.
pub(crate) fn on_threads<T: Send>(
    threads: usize,
    f: impl FnOnce() -> T + Send,
) -> Result<T, CaseError> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| CaseError::from_err("thread pool", e))?;
    Ok(pool.install(f))
}

fn bits(world: &World) -> Vec<u64> {
    let b = world.bodies();
    (0..b.len())
        .flat_map(|i| {
            let (p, v) = (b.position(i).coords, b.velocity(i));
            [p.x, p.y, p.z, v.x, v.y, v.z].map(f64::to_bits)
        })
        .collect()
}

/// Times `timed` steps of `params` from a copy of `bed` on every thread count of `ctx`:
/// rows `{what}_steps_per_s_threads_{t}` (`count` bodies × steps / s) and the time split
/// (search, contacts, bonds, integration), and the final worlds in thread-count order.
pub(crate) fn time_on_threads(
    ctx: &Context,
    bed: &World,
    params: &Params,
    timed: u64,
    what: &str,
    count: f64,
) -> Result<(Vec<Row>, Vec<World>), CaseError> {
    let mut rows = Vec::new();
    let mut finals = Vec::new();
    for &t in &ctx.threads {
        let mut w = bed.clone();
        let before = w.timings();
        let start = Instant::now();
        on_threads(t, || -> Result<(), CaseError> {
            for _ in 0..timed {
                step(params, &mut w).map_err(err("timed phase"))?;
            }
            Ok(())
        })??;
        let secs = start.elapsed().as_secs_f64();
        let after = w.timings();
        rows.push(
            Row::measured(
                &format!("{what}_steps_per_s_threads_{t}"),
                count * timed as f64 / secs,
                "1/s",
            )
            .with_threads(t),
        );
        rows.extend(time_split_rows(t, &before, &after));
        finals.push(w);
    }
    Ok((rows, finals))
}

/// Rows `time_{search,contacts,bonds,integration}_threads_{t}`: the time of each stage
/// between two readings of [`World::timings`], s.
pub(crate) fn time_split_rows(
    t: usize,
    before: &dem_core::Timings,
    after: &dem_core::Timings,
) -> Vec<Row> {
    [
        ("time_search", after.search, before.search),
        ("time_contacts", after.contacts, before.contacts),
        ("time_bonds", after.bonds, before.bonds),
        ("time_integration", after.integration, before.integration),
    ]
    .into_iter()
    .map(|(name, a, b)| {
        Row::measured(&format!("{name}_threads_{t}"), (a - b).as_secs_f64(), "s").with_threads(t)
    })
    .collect()
}

/// Settles `world` for `settle` steps on the largest thread count, then times `timed`
/// steps from that state on every thread count of `ctx`; rows for each.
fn settle_and_time(
    ctx: &Context,
    world: World,
    params: &Params,
    settle: u64,
    timed: u64,
) -> Result<(Vec<Row>, World), CaseError> {
    let max_threads = ctx.threads.iter().copied().max().unwrap_or(1);
    let n = world.bodies().len() as f64;
    let bed = on_threads(max_threads, || -> Result<World, CaseError> {
        let mut w = world;
        for _ in 0..settle {
            step(params, &mut w).map_err(err("settling"))?;
        }
        Ok(w)
    })??;
    let mut rows = vec![Row::measured("bodies", n, "1")];
    let (timed_rows, mut finals) = time_on_threads(ctx, &bed, params, timed, "particle", n)?;
    rows.extend(timed_rows);
    let last = finals
        .pop()
        .ok_or_else(|| CaseError("no thread counts".into()))?;
    let same = finals.iter().all(|w| bits(w) == bits(&last));
    rows.push(Row::measured(
        "mean_coordination",
        last.mean_coordination(),
        "1",
    ));
    rows.push(Row::measured("bed_height", bed_height(&last), "m"));
    rows.push(Row::measured("list_builds", last.list_builds() as f64, "1"));
    rows.push(Row::measured(
        "identical_across_threads",
        if same { 1.0 } else { 0.0 },
        "1",
    ));
    rows.push(Row::measured("peak_rss", peak_rss_bytes(), "B"));
    Ok((rows, last))
}

/// Runs LIGGGHTS on `input` in `dir` with `procs` processes; returns the
/// particle-steps per second of the second run (the timed phase).
fn run_liggghts(dir: &std::path::Path, input: &str, procs: usize) -> Result<f64, CaseError> {
    let name = "liggghts-settle.in";
    let (secs, steps, atoms) = run_peer("liggghts", dir, &[(name, input)], name, procs)?;
    Ok(atoms * steps / secs)
}

/// Runs the peer `program` (LIGGGHTS or LAMMPS, which print the same loop line) on
/// `input` after writing `files` (name, text) into `dir`, on `procs` MPI processes;
/// returns `(seconds, steps, atoms)` of its second run (the timed phase), from the line
/// "Loop time of T on P procs for S steps with N atoms" (refused unless `P = procs`).
pub(crate) fn run_peer(
    program: &str,
    dir: &std::path::Path,
    files: &[(&str, &str)],
    input: &str,
    procs: usize,
) -> Result<(f64, f64, f64), CaseError> {
    std::fs::create_dir_all(dir).map_err(|e| CaseError::from_err("scratch dir", e))?;
    for (name, text) in files {
        std::fs::write(dir.join(name), text).map_err(|e| CaseError::from_err("peer input", e))?;
    }
    let out = if procs == 1 {
        std::process::Command::new(program)
            .args(["-in", input, "-log", "none"])
            .current_dir(dir)
            .output()
    } else {
        std::process::Command::new("mpirun")
            .args(["--allow-run-as-root", "--oversubscribe", "-np"])
            .arg(procs.to_string())
            .args([program, "-in", input, "-log", "none"])
            .current_dir(dir)
            .output()
    }
    .map_err(|e| CaseError::from_err("running the peer program", e))?;
    let text = String::from_utf8_lossy(&out.stdout);
    let loops: Vec<&str> = text
        .lines()
        .filter(|l| l.starts_with("Loop time of"))
        .collect();
    let line = loops
        .get(1)
        .ok_or_else(|| CaseError(format!("{program} printed no second loop line: {text}")))?;
    let w: Vec<&str> = line.split_whitespace().collect();
    let num = |k: usize| -> Result<f64, CaseError> {
        w.get(k)
            .and_then(|s| s.parse::<f64>().ok())
            .ok_or_else(|| CaseError(format!("cannot parse '{line}'")))
    };
    if num(5)? != procs as f64 {
        return Err(CaseError(format!(
            "{program} ran on {} processes, not {procs}: '{line}'",
            num(5)?
        )));
    }
    Ok((num(3)?, num(8)?, num(11)?))
}

/// Whether the peer `program` can be started here (`-h` prints its help; LIGGGHTS
/// then exits with 1, so only the start is checked).
pub(crate) fn peer_installed(program: &str) -> bool {
    std::process::Command::new(program)
        .args(["-h", "-log", "none"])
        .current_dir(std::env::temp_dir())
        .stdin(std::process::Stdio::null())
        .output()
        .is_ok()
}

fn liggghts_installed() -> bool {
    peer_installed("liggghts")
}

/// `settle-30k`: 29,952 spheres settle for 20,000 steps, then 10,000 timed steps
/// (quick: 8 × 8 × 10 spheres, 1,500 + 300 steps), with LIGGGHTS beside when
/// installed and allowed.
pub fn settle_30k(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    let (nx, nz, settle, timed) = if ctx.full() {
        (24, 52, 20_000, 10_000)
    } else {
        (8, 10, 1_500, 300)
    };
    let world = settle_scene(nx, nz, 15_485_863)?;
    let params = settle_params(0.0004)?;
    let (mut rows, _) = settle_and_time(ctx, world, &params, settle, timed)?;
    if ctx.peers && ctx.full() && liggghts_installed() {
        let dir = ctx.scratch.join("settle-30k");
        rows.push(
            Row::measured(
                "peer_particle_steps_per_s",
                run_liggghts(&dir, LIGGGHTS_SETTLE, 1)?,
                "1/s",
            )
            .with_threads(1),
        );
        // Two MPI processes: reported when mpirun works here; its absence is no error.
        if let Ok(rate) = run_liggghts(&dir, LIGGGHTS_SETTLE, 2) {
            rows.push(
                Row::measured("peer_particle_steps_per_s_procs_2", rate, "1/s").with_threads(2),
            );
        }
    }
    Ok(rows)
}

/// Diameter classes of PA 0/16 above 2 mm (Zhou et al. 2018, Table 1): (d_min, d_max)
/// in m and mass fraction (% retained by weight).
pub const PA016: [(f64, f64, f64); 5] = [
    (0.0160, 0.0224, 4.0),
    (0.0112, 0.0160, 21.0),
    (0.0080, 0.0112, 32.0),
    (0.0056, 0.0080, 23.0),
    (0.0020, 0.0056, 5.0),
];

/// `n` spheres with the PA 0/16 coarse gradation (diameters uniform within each class,
/// class counts in proportion to mass fraction over mean sphere volume), placed by
/// random sequential addition without overlap in a `side × side` column, largest first.
pub fn pa016_scene(n: usize, side: f64, seed: u64) -> Result<World, CaseError> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mean_d3 = |a: f64, b: f64| (b.powi(4) - a.powi(4)) / (4.0 * (b - a));
    let weights: Vec<f64> = PA016.iter().map(|&(a, b, f)| f / mean_d3(a, b)).collect();
    let total: f64 = weights.iter().sum();
    let mut diameters = Vec::with_capacity(n);
    for (k, &(a, b, _)) in PA016.iter().enumerate() {
        let count = if k + 1 == PA016.len() {
            n - diameters.len()
        } else {
            (n as f64 * weights[k] / total).round() as usize
        };
        for _ in 0..count {
            diameters.push(rng.random_range(a..b));
        }
    }
    diameters.sort_by(|a, b| b.total_cmp(a));
    let volume: f64 = diameters.iter().map(|d| d * d * d).sum::<f64>() * std::f64::consts::PI / 6.0;
    // Loose insertion at a solid fraction of 0.25.
    let height = volume / (0.25 * side * side);
    let mut world = World::new(settle_material()?);
    add_walls(&mut world, side)?;
    let cell = PA016[0].1;
    let dims = [
        (side / cell).ceil() as usize,
        (side / cell).ceil() as usize,
        (height / cell).ceil() as usize + 1,
    ];
    let mut grid: Vec<Vec<(Vector3<f64>, f64)>> = vec![Vec::new(); dims[0] * dims[1] * dims[2]];
    let index = |p: &Vector3<f64>| -> [usize; 3] {
        [0, 1, 2].map(|k| ((p[k] / cell).floor().max(0.0) as usize).min(dims[k] - 1))
    };
    for &d in &diameters {
        let r = 0.5 * d;
        let mut placed = false;
        for _ in 0..10_000 {
            let p = Vector3::new(
                rng.random_range(r..side - r),
                rng.random_range(r..side - r),
                rng.random_range(r..height.max(2.0 * r) + r),
            );
            let c = index(&p);
            let mut free = true;
            'scan: for z in c[2].saturating_sub(1)..=(c[2] + 1).min(dims[2] - 1) {
                for y in c[1].saturating_sub(1)..=(c[1] + 1).min(dims[1] - 1) {
                    for x in c[0].saturating_sub(1)..=(c[0] + 1).min(dims[0] - 1) {
                        for (q, rq) in &grid[(z * dims[1] + y) * dims[0] + x] {
                            if (q - p).norm_squared() < (r + rq).powi(2) {
                                free = false;
                                break 'scan;
                            }
                        }
                    }
                }
            }
            if free {
                grid[(c[2] * dims[1] + c[1]) * dims[0] + c[0]].push((p, r));
                world
                    .add_body(BodyBuilder::sphere(r).position(Point3::from(p)))
                    .map_err(err("sphere"))?;
                placed = true;
                break;
            }
        }
        if !placed {
            return Err(CaseError(format!("could not place a sphere of d = {d} m")));
        }
    }
    Ok(world)
}

/// `settle-pa016-spheres`: about 20,000 spheres of the PA 0/16 gradation (2 to
/// 22.4 mm, size ratio 11.2) fall into a 0.25 m box and settle, then timed steps
/// (quick: 600 spheres in 0.08 m, 1,000 + 200 steps).
pub fn settle_pa016(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    let (n, side, settle, timed) = if ctx.full() {
        (20_000, 0.25, 30_000, 5_000)
    } else {
        (600, 0.08, 1_000, 200)
    };
    let world = pa016_scene(n, side, 2018)?;
    let params = settle_params(0.0004)?;
    let (mut rows, w) = settle_and_time(ctx, world, &params, settle, timed)?;
    let r = w.bodies().radii();
    let (lo, hi) = r
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), &x| (a.min(x), b.max(x)));
    rows.push(Row::measured("size_ratio", hi / lo, "1"));
    Ok(rows)
}

/// Median of `runs` timings of `f`, s, and its last result.
fn median_time<T>(
    runs: usize,
    mut f: impl FnMut() -> Result<T, CaseError>,
) -> Result<(f64, T), CaseError> {
    let mut times = Vec::with_capacity(runs);
    let mut last = None;
    for _ in 0..runs.max(1) {
        let start = Instant::now();
        last = Some(f()?);
        times.push(start.elapsed().as_secs_f64());
    }
    times.sort_by(f64::total_cmp);
    let value = last.ok_or_else(|| CaseError("no timing run".into()))?;
    Ok((times[times.len() / 2], value))
}

/// Bits of every body's position, velocity and angular velocity and every contact's
/// tangential spring: what a restart must restore.
fn restart_bits(world: &World) -> Vec<u64> {
    let mut out = bits(world);
    let b = world.bodies();
    for i in 0..b.len() {
        out.extend(b.angular_velocity(i).iter().map(|x| x.to_bits()));
    }
    for list in [world.contacts(), world.wall_contacts()] {
        for k in 0..list.len() {
            out.extend(list.state(k).shear.iter().map(|x| x.to_bits()));
        }
    }
    out
}

/// Writes `world` to `dir` in the binary and the JSON form (`runs` times each, durably),
/// reads each back, and checks that both restore the same bits; rows
/// `{scene}_{binary,json}_{bytes,write_s,read_s}`, the size ratio and the composition.
fn checkpoint_rows(
    scene: &str,
    world: &World,
    dir: &std::path::Path,
    runs: usize,
) -> Result<Vec<Row>, CaseError> {
    use dem_core::io::checkpoint;
    let mut rows = vec![
        Row::measured(&format!("{scene}_bodies"), world.bodies().len() as f64, "1"),
        Row::measured(&format!("{scene}_clumps"), world.clumps().len() as f64, "1"),
        Row::measured(
            &format!("{scene}_contacts"),
            (world.contacts().len() + world.wall_contacts().len()) as f64,
            "1",
        ),
        Row::measured(
            &format!("{scene}_touching"),
            (world.contacts().touching() + world.wall_contacts().touching()) as f64,
            "1",
        ),
        Row::measured(&format!("{scene}_bonds"), world.bonds().len() as f64, "1"),
    ];
    let expected = restart_bits(world);
    let mut sizes = Vec::new();
    for (form, name) in [(true, "binary"), (false, "json")] {
        let path = dir.join(format!("{scene}.{name}"));
        let (write_s, ()) = median_time(runs, || {
            if form {
                checkpoint::save(&path, world)
            } else {
                checkpoint::save_json(&path, world)
            }
            .map_err(err("writing the checkpoint"))
        })?;
        let bytes = std::fs::metadata(&path)
            .map_err(|e| CaseError::from_err("checkpoint size", e))?
            .len() as f64;
        let (read_s, back) = median_time(runs, || {
            checkpoint::load(&path).map_err(err("reading the checkpoint"))
        })?;
        if restart_bits(&back) != expected {
            return Err(CaseError(format!(
                "{scene}: the {name} checkpoint does not restore the state bitwise"
            )));
        }
        drop(back);
        // The codec alone, without the file system: into a sink, and from memory.
        let (encode_s, _) = median_time(runs, || {
            if form {
                checkpoint::write(std::io::sink(), world, "sink")
            } else {
                checkpoint::write_json(std::io::sink(), world, "sink")
            }
            .map_err(err("encoding the checkpoint"))
        })?;
        let image = std::fs::read(&path).map_err(|e| CaseError::from_err("reading back", e))?;
        let (decode_s, _) = median_time(runs, || {
            checkpoint::from_bytes(&image, "memory").map_err(err("decoding the checkpoint"))
        })?;
        drop(image);
        rows.push(Row::measured(&format!("{scene}_{name}_bytes"), bytes, "B"));
        rows.push(Row::measured(
            &format!("{scene}_{name}_bytes_per_body"),
            bytes / world.bodies().len() as f64,
            "B",
        ));
        rows.push(Row::measured(
            &format!("{scene}_{name}_write_s"),
            write_s,
            "s",
        ));
        rows.push(Row::measured(
            &format!("{scene}_{name}_read_s"),
            read_s,
            "s",
        ));
        rows.push(Row::measured(
            &format!("{scene}_{name}_write_mb_per_s"),
            bytes / write_s / 1.0e6,
            "MB/s",
        ));
        rows.push(Row::measured(
            &format!("{scene}_{name}_encode_s"),
            encode_s,
            "s",
        ));
        rows.push(Row::measured(
            &format!("{scene}_{name}_decode_s"),
            decode_s,
            "s",
        ));
        let _ = std::fs::remove_file(&path);
        sizes.push(bytes);
    }
    rows.push(Row::measured(
        &format!("{scene}_json_to_binary_size"),
        sizes[1] / sizes[0],
        "1",
    ));
    Ok(rows)
}

/// `checkpoint-size-time`: file size, durable write and read time, and in-memory encode
/// and decode time of the binary and the JSON checkpoint (medians of 3) of (a) the
/// settle-30k bed after its 20,000 settling steps and (b) 62,500 four-pebble clumps
/// (250,000 pebbles) on a 50 × 50 × 25 lattice of pitch 1.6 bounding radii + 0.2 mm,
/// bonded at every pebble pair of two clumps within 0.4 mm (overlapping pairs
/// included), after 500 steps under gravity, during which more pairs bond (quick:
/// 8 × 8 × 10 spheres, 1,500 steps; 4 × 4 × 4 clumps, 100 steps). Both forms must
/// restore every position, velocity, spin and tangential spring bitwise.
pub fn checkpoint_size_time(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    let (nx, nz, settle, cx, cz, fall, runs) = if ctx.full() {
        (24, 52, 20_000, 50, 25, 500, 3)
    } else {
        (8, 10, 1_500, 4, 4, 100, 1)
    };
    let dir = ctx.scratch.join("checkpoint-size-time");
    std::fs::create_dir_all(&dir).map_err(|e| CaseError::from_err("scratch dir", e))?;
    let threads = ctx.threads.iter().copied().max().unwrap_or(1);
    // (a) The settle-30k bed.
    let params = settle_params(0.0004)?;
    let bed = on_threads(threads, || -> Result<World, CaseError> {
        let mut w = settle_scene(nx, nz, 15_485_863)?;
        for _ in 0..settle {
            step(&params, &mut w).map_err(err("settling"))?;
        }
        Ok(w)
    })??;
    let mut rows = checkpoint_rows("settle30k", &bed, &dir, runs)?;
    drop(bed);
    // (b) The clump slab of clump-slab-250k: the clumps-4k shape and material,
    // bonded mortar-like, settled `fall` steps.
    use crate::cases::clump::slab::{Lattice, MORTAR, bonded_clump_slab};
    let lattice = Lattice::Interpenetrating { n: cx, nz: cz };
    let (slab, ..) = bonded_clump_slab(lattice, MORTAR, fall, threads)?;
    rows.extend(checkpoint_rows("clumps250k", &slab, &dir, runs)?);
    rows.push(Row::measured("peak_rss", peak_rss_bytes(), "B"));
    Ok(rows)
}
