//! Benchmarks of clumps in `dem-core`: `clumps-4k` (throughput of a dense bed of
//! four-pebble clumps on 1 and 2 threads) and `clump-fidelity` (what the pebble count
//! of one elongated shape does to the packing and the cost).

use super::peer::{BedSpec, lammps_clumps};
use crate::case::{Case, CaseError, Context, err};
use crate::cases::dem::bench::add_walls;
use crate::cases::dem::bench::{bed_height, on_threads, peer_installed, run_peer, time_on_threads};
use crate::driver::peak_rss_bytes;
use crate::record::Row;
use dem_core::clump::{ClumpBuilder, ClumpTemplate};
use dem_core::na::{Point3, UnitQuaternion, Vector3};
use dem_core::{
    ContactModel, Damping, LinearSpringDashpot, Material, MaterialTable, Params, World, step,
};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::time::Instant;

/// Aggregate-like density, kg/m³.
const RHO: f64 = 2650.0;

/// Time step as a fraction of the estimated critical step of one pebble against a
/// copy of itself: a dense bed lists several contacts per pebble and several pebbles
/// per clump, and the engine's per-clump bound is then about five times lower.
const DT_FRACTION: f64 = 0.15;

/// E = 5 MPa, ν = 0.3, e = 0.5, μ = 0.5, ρ = 2650 kg/m³ (the settle-30k material
/// with an aggregate density).
pub(super) fn bed_material() -> Result<MaterialTable, CaseError> {
    let m = Material::new(5.0e6, 0.3, RHO)
        .and_then(|m| m.with_restitution(0.5))
        .and_then(|m| m.with_friction(0.5))
        .map_err(err("material"))?;
    MaterialTable::new(vec![m]).map_err(err("table"))
}

/// Linear spring–dashpot (LIGGGHTS `hooke`, V_c = 1 m/s), gravity, skin 0.4 mm.
fn bed_params(damping: Damping) -> Result<Params, CaseError> {
    let law = LinearSpringDashpot::hooke(1.0).map_err(err("law"))?;
    Params::new(1.0, ContactModel::Linear(law))
        .and_then(|p| p.with_gravity(Vector3::new(0.0, 0.0, -9.81)))
        .and_then(|p| p.with_skin(0.0004))
        .map(|p| p.with_damping(damping).with_spatial_sort(8))
        .map_err(err("params"))
}

/// `nx × nx × nz` clumps of `template` on a lattice of pitch `2·reach + 0.2 mm` (no
/// overlap; `reach` the bounding radius of the clump about its centre of mass unless
/// given, so that templates of different fidelity can share one box), uniformly random
/// orientations, centres moved by up to `jitter` (m, below 0.1 mm keeps them apart)
/// along `x` and `y` (all seeded), at rest, in a box of side `nx·pitch` with a floor
/// and four side walls. Returns the world and its box side, m.
pub fn clump_bed(
    template: &ClumpTemplate,
    nx: usize,
    nz: usize,
    reach: Option<f64>,
    jitter: f64,
    seed: u64,
) -> Result<(World, f64), CaseError> {
    let mut world = World::new(bed_material()?);
    let shape = world.add_clump_template(template).map_err(err("shape"))?;
    let reach = reach.unwrap_or_else(|| {
        world.clumps().shapes()[shape]
            .principal()
            .template
            .bounding_radius()
    });
    let pitch = 2.0 * reach + 0.0002;
    let side = nx as f64 * pitch;
    add_walls(&mut world, side)?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    for iz in 0..nz {
        for iy in 0..nx {
            for ix in 0..nx {
                let q = random_rotation(&mut rng);
                let mut j = || {
                    if jitter > 0.0 {
                        rng.random_range(-jitter..jitter)
                    } else {
                        0.0
                    }
                };
                let c = Point3::new(
                    (ix as f64 + 0.5) * pitch + j(),
                    (iy as f64 + 0.5) * pitch + j(),
                    (iz as f64 + 0.5) * pitch,
                );
                world
                    .add_clump(ClumpBuilder::new(shape).position(c).orientation(q))
                    .map_err(err("clump"))?;
            }
        }
    }
    Ok((world, side))
}

/// A uniformly random rotation: a 4-vector uniform in the unit ball, normalised.
fn random_rotation(rng: &mut ChaCha8Rng) -> UnitQuaternion<f64> {
    loop {
        let u: [f64; 4] = [0; 4].map(|_| rng.random_range(-1.0..1.0));
        let n2: f64 = u.iter().map(|x| x * x).sum();
        if n2 > 1e-6 && n2 <= 1.0 {
            return UnitQuaternion::from_quaternion(dem_core::na::Quaternion::new(
                u[0], u[1], u[2], u[3],
            ));
        }
    }
}

/// Bits of every clump's centre, velocity, body momentum and orientation.
fn clump_bits(world: &World) -> Vec<u64> {
    let c = world.clumps();
    (0..c.len())
        .flat_map(|k| {
            let (x, v, r) = (c.position(k).coords, c.velocity(k), c.rotor(k));
            let q = r.orientation.coords;
            let l = r.body_momentum;
            [
                x.x, x.y, x.z, v.x, v.y, v.z, l.x, l.y, l.z, q.x, q.y, q.z, q.w,
            ]
            .map(f64::to_bits)
        })
        .collect()
}

/// Mean bed surface: the cross-section cut into `cells × cells` columns, the highest
/// surface of a pebble touching another body in each (a particle still bouncing off a
/// side wall alone does not count), averaged over the columns that hold one, m (the
/// roughness of the top is averaged, not its peak taken).
fn bed_surface(world: &World, side: f64, cells: usize) -> f64 {
    let b = world.bodies();
    let c = world.contacts();
    let mut counts = vec![0u32; b.len()];
    for k in (0..c.len()).filter(|&k| c.state(k).overlap > 0.0) {
        let (i, j) = c.pair(k);
        counts[i] += 1;
        counts[j] += 1;
    }
    let mut top = vec![0.0f64; cells * cells];
    let col = |x: f64| ((x / side * cells as f64).floor().max(0.0) as usize).min(cells - 1);
    for i in (0..b.len()).filter(|&i| counts[i] > 0) {
        let p = b.position(i);
        let k = col(p.y) * cells + col(p.x);
        top[k] = top[k].max(p.z + b.radius(i));
    }
    let filled: Vec<f64> = top.into_iter().filter(|&t| t > 0.0).collect();
    filled.iter().sum::<f64>() / filled.len().max(1) as f64
}

/// Side of the box of `clump_bed` for `nx` cells of clumps of reach `reach`, m.
fn side_of_box(nx: usize, reach: f64) -> f64 {
    nx as f64 * (2.0 * reach + 0.0002)
}

fn run(p: &Params, w: &mut World, steps: u64) -> Result<(), CaseError> {
    for _ in 0..steps {
        step(p, w).map_err(err("step"))?;
    }
    Ok(())
}

/// `clumps-4k`: 16 × 16 × 16 = 4,096 clumps of `ellipsoid(6, 3, 2.1 mm, 4)` settle
/// for 0.3 s of physical time, then 4,000 timed steps on 1 and 2 threads from the
/// settled bed (quick: 4 × 4 × 4 clumps, 0.06 s, then 200 steps).
pub fn clumps_4k(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    let (nx, timed) = if ctx.full() { (16, 4_000) } else { (4, 200) };
    let template = ClumpTemplate::ellipsoid(0.006, 0.003, 0.0021, 4).map_err(err("template"))?;
    let (world, side) = clump_bed(&template, nx, nx, None, 0.0, 42)?;
    let p = bed_params(Damping::none())?;
    let dt = DT_FRACTION * world.estimate_critical_timestep(&p);
    let p = p.with_dt(dt).map_err(err("dt"))?;
    // Long enough for the top layer to fall the height of the lattice and settle.
    let settle_time = if ctx.full() { 0.3 } else { 0.06 };
    let settle = (settle_time / dt).ceil() as u64;
    let n = world.clumps().len() as f64;
    let max_threads = ctx.threads.iter().copied().max().unwrap_or(1);
    let bed = on_threads(max_threads, || -> Result<World, CaseError> {
        let mut w = world;
        run(&p, &mut w, settle)?;
        Ok(w)
    })??;
    let mut rows = vec![
        Row::measured("clumps", n, "1"),
        Row::measured("pebbles", bed.bodies().len() as f64, "1"),
        Row::measured("dt", dt, "s"),
        Row::measured("settle_steps", settle as f64, "1"),
        Row::measured("timed_steps", timed as f64, "1"),
    ];
    let (timed_rows, mut finals) = time_on_threads(ctx, &bed, &p, timed, "clump", n)?;
    rows.extend(timed_rows);
    let last = finals
        .pop()
        .ok_or_else(|| CaseError("no thread counts".into()))?;
    let same = finals.iter().all(|w| clump_bits(w) == clump_bits(&last));
    rows.push(Row::measured(
        "mean_clump_coordination",
        last.clump_coordination(),
        "1",
    ));
    rows.push(Row::measured(
        "mean_pebble_coordination",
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
    if ctx.peers && ctx.full() && peer_installed("lmp") {
        rows.extend(lammps_rows(
            ctx,
            &bed,
            side / nx as f64,
            nx,
            dt,
            (settle, timed),
        )?);
    }
    Ok(rows)
}

/// LAMMPS `fix rigid/small` on the same bed ([`super::peer`]), 1 process and (when
/// `mpirun` works here) 2: clump-steps per second of its timed phase.
fn lammps_rows(
    ctx: &Context,
    bed: &World,
    pitch: f64,
    n: usize,
    dt: f64,
    steps: (u64, u64),
) -> Result<Vec<Row>, CaseError> {
    let kn = |list: &dem_core::ContactList| (!list.is_empty()).then(|| list.coefficients(0).kn);
    let (Some(kp), Some(kw)) = (kn(bed.contacts()), kn(bed.wall_contacts())) else {
        return Err(CaseError("the settled bed lists no contacts".into()));
    };
    let spec = BedSpec {
        pitch,
        n,
        dt,
        skin: 0.0004,
        steps,
        kn: (kp, kw),
        density: RHO,
        restitution: 0.5,
        friction: 0.5,
    };
    let peer = lammps_clumps(bed, &spec);
    let dir = ctx.scratch.join("clumps-4k");
    let files = [
        ("clump.mol", peer.molecule.as_str()),
        ("lammps-clumps.in", peer.input.as_str()),
    ];
    let clumps = bed.clumps().len() as f64;
    let mut rows = Vec::new();
    let (secs, s, _) = run_peer("lmp", &dir, &files, "lammps-clumps.in", 1)?;
    rows.push(Row::measured("peer_clump_steps_per_s", clumps * s / secs, "1/s").with_threads(1));
    // Two MPI processes: reported when mpirun works here; its absence is no error.
    if let Ok((secs, s, _)) = run_peer("lmp", &dir, &files, "lammps-clumps.in", 2) {
        rows.push(
            Row::measured("peer_clump_steps_per_s_procs_2", clumps * s / secs, "1/s")
                .with_threads(2),
        );
    }
    Ok(rows)
}

/// Pebble counts of `clump-fidelity`.
pub const FIDELITY_COUNTS: [usize; 5] = [1, 2, 4, 8, 16];

/// What one pebble count gives: packing fraction, clump coordination, s per step.
struct Fidelity {
    n: usize,
    dt: f64,
    height: f64,
    packing: f64,
    coordination: f64,
    cost: f64,
    pebble_coordination: f64,
}

/// `clump-fidelity`: 5 × 5 × 40 clumps of `ellipsoid(L, 0.5 L, 0.35 L, n)`,
/// L = 8 mm, for n = 1, 2, 4, 8, 16, in the same box from the same seed, settle
/// under gravity with local damping 0.2 for the same physical time (time step from
/// the critical step, lower for more pebbles); rows per n
/// against the 16-pebble result (quick: 3 × 3 × 3 clumps, 0.06 s). The packing
/// fraction is the union volume of the clumps over the bed volume below the mean
/// surface (`bed_surface`).
pub fn clump_fidelity(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    // A column 5 lattice cells wide and 40 high (1,000 clumps): the settled bed is many
    // clumps deep for every n, so the surface layer is a small part of it.
    let (nx, nz, time) = if ctx.full() {
        (5, 40, 0.6)
    } else {
        (3, 3, 0.06)
    };
    let l = 0.008;
    let threads = ctx.threads.iter().copied().max().unwrap_or(1);
    // One box for every n: the lattice pitch of the longest template (n = 1 is a
    // sphere of diameter 0.35 L; the chains reach the full length).
    let mut results = Vec::new();
    let mut side = 0.0f64;
    for &n in &FIDELITY_COUNTS {
        let t = ClumpTemplate::ellipsoid(l, 0.5 * l, 0.35 * l, n).map_err(err("template"))?;
        side = side.max(t.bounding_radius());
    }
    for &n in &FIDELITY_COUNTS {
        let template =
            ClumpTemplate::ellipsoid(l, 0.5 * l, 0.35 * l, n).map_err(err("template"))?;
        // Jitter 0.05 mm: a one-pebble clump is a sphere, and spheres on a perfect
        // lattice would fall into perfect vertical stacks and stay there.
        let (mut world, box_side) = clump_bed(&template, nx, nz, Some(side), 5e-5, 7)?;
        let p = bed_params(Damping::new(0.2, 0.0).map_err(err("damping"))?)?;
        // The per-clump bound sums the contacts of all pebbles: about √n times below
        // the one-pebble estimate in a dense bed, so the fraction falls as √(2/n).
        let fraction = DT_FRACTION * (2.0 / n as f64).sqrt().min(1.0);
        let dt = fraction * world.estimate_critical_timestep(&p);
        let p = p.with_dt(dt).map_err(err("dt"))?;
        let steps = (time / dt).ceil() as u64;
        let start = Instant::now();
        on_threads(threads, || run(&p, &mut world, steps))??;
        let cost = start.elapsed().as_secs_f64() / steps as f64;
        let c = world.clumps();
        let volume: f64 = (0..c.len()).map(|k| c.volume(k)).sum();
        let h = bed_surface(&world, box_side, nx);
        results.push(Fidelity {
            n,
            dt,
            packing: volume / (box_side * box_side * h),
            height: h,
            coordination: world.clump_coordination(),
            cost,
            pebble_coordination: world.mean_coordination(),
        });
    }
    let reference = results
        .last()
        .ok_or_else(|| CaseError("no pebble counts".into()))?;
    let (phi16, z16, cost16) = (reference.packing, reference.coordination, reference.cost);
    let mut rows = vec![
        Row::measured("clumps", (nx * nx * nz) as f64, "1"),
        Row::measured("box_side", side_of_box(nx, side), "m"),
        Row::measured("settle_time", time, "s"),
    ];
    for r in &results {
        let n = r.n;
        rows.push(Row::measured(
            &format!("packing_fraction_n{n}"),
            r.packing,
            "1",
        ));
        rows.push(Row::measured(
            &format!("packing_fraction_rel_error_n{n}"),
            (r.packing - phi16) / phi16,
            "1",
        ));
        rows.push(Row::measured(
            &format!("clump_coordination_n{n}"),
            r.coordination,
            "1",
        ));
        rows.push(Row::measured(
            &format!("clump_coordination_rel_error_n{n}"),
            (r.coordination - z16) / z16,
            "1",
        ));
        rows.push(Row::measured(
            &format!("pebble_coordination_n{n}"),
            r.pebble_coordination,
            "1",
        ));
        rows.push(Row::measured(&format!("bed_height_n{n}"), r.height, "m"));
        rows.push(Row::measured(&format!("dt_n{n}"), r.dt, "s"));
        rows.push(Row::measured(&format!("cost_per_step_n{n}"), r.cost, "s").with_threads(threads));
        rows.push(
            Row::measured(
                &format!("cost_per_simulated_second_n{n}"),
                r.cost / r.dt,
                "s",
            )
            .with_threads(threads),
        );
        rows.push(
            Row::measured(&format!("cost_ratio_to_n16_n{n}"), r.cost / cost16, "1")
                .with_threads(threads),
        );
    }
    Ok(rows)
}

fn bench(name: &'static str, summary: &'static str, run: crate::case::CaseFn) -> Case {
    Case::bench("dem-core", name, summary, run)
}

/// The clump benchmarks.
pub fn cases() -> Vec<Case> {
    vec![
        bench(
            "clumps-4k",
            "4,096 four-pebble elongated clumps (ellipsoid 6 x 3 x 2.1 mm, 2650 kg/m^3, linear spring-dashpot) settle into a box, then timed steps on the dense bed: clump-steps/s on 1 and 2 threads, coordination, identical bits across threads.",
            clumps_4k,
        ),
        bench(
            "clump-fidelity",
            "1,000 clumps of one elongated shape (ellipsoid L x 0.5L x 0.35L, L = 8 mm) with 1, 2, 4, 8, 16 pebbles each, settled under gravity for 0.6 s in the same 41 mm column from the same seed: packing fraction (union volume / bed volume below the mean surface), clump coordination and cost per step against the 16-pebble result.",
            clump_fidelity,
        ),
        bench(
            "clump-slab-250k",
            "62,500 bonded four-pebble stones (250,000 pebbles, the clumps-4k shape on a dense aligned lattice 0.1 mm apart, bonded at every pebble pair of two stones within 0.4 mm, settled 500 steps) under a drum rolling at 1 m/s and sinking at 2 m/s into the top layers: pebble-steps/s and bond updates/s on 1 and 2 threads, time split, bonds broken, re-glued and formed, identical bits across threads, resident memory per stone, per listed contact and per bond, and the peak.",
            super::slab::clump_slab_250k,
        ),
    ]
}
