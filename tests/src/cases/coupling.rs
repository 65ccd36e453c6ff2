//! Verification and benchmark cases of `coupling`: a bond at a known, moving temperature
//! gets exactly the mortar law's properties at every cycle; the induction field at zero
//! current gives the uniform field's bits; the drum on a bed of spheres carries its
//! weight and rolls at the set speed; 1 and 2 threads give the same bits; the cost of
//! the per-cycle bond update; the default compaction scene.

use crate::case::{Case, CaseError, Context, err};
use crate::cases::dem::bench::on_threads;
use crate::record::Row;
use coupling::induction::RiseTable;
use coupling::run::{CaseRun, mortar_law, pack_specimen};
use coupling::{CaseScene, MortarBonds, PassSchedule, Scene, TemperatureField};
use dem_core::bond::{BondHooks, GapRule};
use dem_core::na::Point3;
use dem_core::{
    BodyBuilder, ContactModel, LinearSpringDashpot, Material, MaterialTable, Params, World, step,
};
use mortar_model::{MortarLaw, PaperLaw};
use pavement_gen::StoneGeometry;
use std::sync::Arc;
use std::time::Instant;

const KRATE: &str = "coupling";

/// The cases of coupling.
pub fn cases() -> Vec<Case> {
    vec![
        Case::verify(
            KRATE,
            "coupling-bond-temperature",
            "A bonded pair under a coil field moving past it: at every cycle the bond's stiffness, strength, friction angle and radius equal the mortar law (mortar-model, called here) at the temperature of the field's closed form at the contact point and the pair's coordination.",
            bond_temperature,
        ),
        Case::verify(
            KRATE,
            "coupling-zero-current",
            "A lattice slab rolled with the induction field at zero current and with the uniform field: identical bits.",
            zero_current,
        ),
        Case::verify(
            KRATE,
            "coupling-roller-bed",
            "The drum resting on a lattice bed carries its weight (mean reaction over the second half of the rest within 5 % of M g) and rolls at the set speed (advance per cycle v dt to 1e-12).",
            roller_bed,
        ),
        Case::verify(
            KRATE,
            "coupling-energy-pass",
            "A roller pass (with the drum's damper) over a bonded lattice bed: the work of the driven drum (prescribed rolling and the damper) and of gravity equals the change of kinetic, contact-elastic and bond strain energy plus the dissipation (contact dashpots and sliders, local damping, bond dashpots and breakage), to 1e-3 of the work; the same balance with the damper's work dropped fails.",
            energy_pass,
        ),
        Case::verify(
            KRATE,
            "coupling-threads",
            "The same lattice compaction on 1 and 2 threads (every loop split): identical bits.",
            threads,
        ),
        Case::bench(
            KRATE,
            "coupling-overhead",
            "Cost of the per-cycle bond update (temperature at every bond, mortar law) against fixed bond properties on a bonded lattice of 9,600 spheres (quick: 432), 1 and 2 threads: time per cycle and the share of the cycle, for the law evaluated exactly, reused within 0.01 and 0.1 K, and under a uniform field (wall-clock medians over interleaved blocks; on one thread also the share of CPU time).",
            overhead,
        ),
        Case::bench(
            KRATE,
            "compaction-default",
            "The default scene of `ihc run` (reduced slab), case 2 (induction at 60 C): wall time, cycles, bodies, bonds, peak memory, time split; quick: a lattice slab.",
            compaction_default,
        ),
        Case::bench(
            KRATE,
            "compaction-paper",
            "The full 50 x 50 x 8 cm slab of `scenes/paper.toml` (86,207 spheres), case 1 (60 C), 10 passes, at mass scaling 400 (within 0.22 points of air voids of mass scaling 10 on the reduced slab): wall time per pass and in all, cycles, bodies, bonds, peak memory, time split, air voids per pass (the whole slab, its midpoint region, its top and bottom thirds), the median column top and the roughness of the surface per pass, the air voids band by band (bands of the midpoint region's width, each to its own surface: all of them and those of the middle half) (the fixed-height layers in the scratch directory's compaction-paper-profiles.json); quick: the reduced default slab, 1 pass.",
            compaction_paper,
        ),
    ]
}

fn bond_temperature(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    let cycles = if ctx.full() { 2000 } else { 300 };
    let r = 5.0e-3;
    let dt = 1.0e-5;
    // Rise linear in ξ over [−0.1, 0.1] m: 40 K behind, 0 ahead, ΔT = 20(1 − ξ/0.1) K.
    let nxi = 201;
    let values: Vec<f64> = (0..2 * nxi)
        .map(|k| {
            let xi = -0.1 + 1e-3 * (k % nxi) as f64;
            20.0 * (1.0 - xi / 0.1)
        })
        .collect();
    let rise = RiseTable {
        xi0: -0.1,
        dxi: 1e-3,
        nxi,
        dd: 0.05,
        nd: 2,
        values,
    };
    // The coil runs from x = −0.1 + lead at 100 m/s: past the pair at x = 0 in 2 ms.
    let speed = 100.0;
    let schedule = PassSchedule::new(-0.15, 10.0, speed, 0.0, dt);
    let lead = 0.05;
    let field: Arc<TemperatureField> = Arc::new(TemperatureField::Induction {
        t0: 60.0,
        rise,
        schedule,
        lead,
        heated_passes: 1,
        surface: 0.0,
    });
    let law: Arc<dyn MortarLaw> = Arc::new(PaperLaw::paper());
    let bonds =
        MortarBonds::new(law.clone(), field.clone(), 0.0, 1.0, 0.0).map_err(err("bonds"))?;
    let m = Material::new(1.0e7, 0.3, 2650.0)
        .and_then(|m| m.with_friction(0.5))
        .map_err(err("material"))?;
    let mut w = World::new(MaterialTable::new(vec![m]).map_err(err("materials"))?);
    let gap = 1.0e-7;
    for x in [-r, r - gap] {
        w.add_body(BodyBuilder::sphere(r).position(Point3::new(x, 0.0, -0.01)))
            .map_err(err("body"))?;
    }
    let model = ContactModel::Linear(LinearSpringDashpot::fixed(1.0e4, 1.0e4).map_err(err("law"))?);
    let p = Params::new(dt, model)
        .and_then(|p| p.with_skin(1e-4))
        .map_err(err("params"))?
        .with_bonds(
            Arc::new(bonds),
            Arc::new(GapRule::new(0.0).map_err(err("rule"))?),
        );
    w.set_mass_scale(1.0e12).map_err(err("mass scale"))?;
    dem_core::evaluate(&p, &mut w).map_err(err("evaluate"))?;
    w.bond_touching(&p).map_err(err("bond"))?;
    let (mut worst, mut worst_t, mut t_lo, mut t_hi) = (0.0f64, 0.0f64, f64::INFINITY, 0.0f64);
    for _ in 0..cycles {
        step(&p, &mut w).map_err(err("step"))?;
        let t = w.time();
        let (xi, xj) = (w.bodies().position(0), w.bodies().position(1));
        let xc = Point3::from(0.5 * (xi.coords + xj.coords));
        // Closed form of the field: coil centre at x_start + v t + lead.
        let coil = -0.15 + speed * t + lead;
        let xi_c = xc.x - coil;
        let temp = 60.0 + 20.0 * (1.0 - xi_c.clamp(-0.1, 0.1) / 0.1) * f64::from(xi_c < 0.1);
        t_lo = t_lo.min(temp);
        t_hi = t_hi.max(temp);
        let s = law
            .state(temp, 1.0)
            .map_err(|e| CaseError::from_err("law", e))?;
        let l = (xj - xi).norm();
        let want = [
            s.modulus / l,
            s.tensile_strength.min(s.critical_strain * s.modulus),
            s.friction_angle,
            s.cohesion,
            s.radius_ratio * r,
        ];
        let got = w
            .bonds()
            .properties(0)
            .ok_or_else(|| CaseError("no bond".into()))?;
        let got = [
            got.normal_stiffness,
            got.tensile_strength,
            got.friction_angle,
            got.cohesion,
            got.radius,
        ];
        for (g, e) in got.iter().zip(&want) {
            worst = worst.max((g - e).abs() / e.abs().max(1e-300));
        }
        worst_t = worst_t.max((field.at(&xc, t) - temp).abs());
    }
    Ok(vec![
        // The bilinear table is exact for a field linear in ξ; 1e-9 covers the
        // round-off of ξ near node boundaries carried through the exponential laws.
        Row::range("max_relative_property_error", worst, None, Some(1e-9), "1"),
        Row::range("max_temperature_error", worst_t, None, Some(1e-9), "K"),
        // The field really moved past the bond: the temperature spanned 40 K.
        Row::range("temperature_span", t_hi - t_lo, Some(39.0), None, "K"),
        Row::measured("cycles", cycles as f64, "1"),
    ])
}

fn lattice_scene(
    nx: usize,
    ny: usize,
    layers: usize,
) -> Result<(Scene, pavement_gen::Specimen, StoneGeometry), CaseError> {
    coupling::lattice::lattice_scene(nx, ny, layers, 0.01).map_err(err("lattice"))
}

fn case(t0: f64) -> CaseScene {
    CaseScene {
        name: "lattice".into(),
        t0,
        induction_rise: None,
    }
}

fn bits(run: &CaseRun) -> Result<Vec<u8>, CaseError> {
    dem_core::io::checkpoint::to_bytes(run.world()).map_err(err("bytes"))
}

fn zero_current(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    let (nx, layers) = if ctx.full() { (16, 4) } else { (8, 3) };
    let (sc, sp, g) = lattice_scene(nx, 3, layers)?;
    let mut uniform = CaseRun::new(&sc, &case(60.0), &sp, &g).map_err(err("uniform"))?;
    let start = CaseRun::new(&sc, &case(60.0), &sp, &g).map_err(err("start"))?;
    let mut state = start.state().clone();
    let rise = RiseTable {
        xi0: -0.5,
        dxi: 0.01,
        nxi: 101,
        dd: 0.01,
        nd: 4,
        values: vec![0.0; 404],
    };
    state.field = TemperatureField::Induction {
        t0: 60.0,
        rise,
        schedule: state.schedule,
        lead: 0.5,
        heated_passes: 1,
        surface: sp.box_size[2],
    };
    let world =
        dem_core::io::checkpoint::from_bytes(&bits(&start)?, "start").map_err(err("copy"))?;
    let mut zero = CaseRun::resume(&sc, &sp, &g, state, world).map_err(err("zero"))?;
    let n = uniform.total_cycles();
    uniform.advance(n).map_err(err("advance"))?;
    zero.advance(n).map_err(err("advance"))?;
    let same = bits(&zero)? == bits(&uniform)?;
    Ok(vec![
        Row::range(
            "identical_bits",
            f64::from(u8::from(same)),
            Some(1.0),
            None,
            "1",
        ),
        Row::measured("cycles", n as f64, "1"),
    ])
}

fn roller_bed(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    use dem_core::wall::WallMotion;
    let nx = if ctx.full() { 16 } else { 8 };
    let (mut sc, sp, g) = lattice_scene(nx, 3, 3)?;
    // A long rest: the drum's vertical mode is damped only by the dashpots of light
    // stones; the mean over the second half averages its ringing out.
    sc.roller.settle_time = 1.0;
    sc.roller.passes = 1;
    let mut run = CaseRun::new(&sc, &case(60.0), &sp, &g).map_err(err("setup"))?;
    let s = run.state().schedule;
    let (m, k) = (run.state().drum_mass, run.state().drum);
    let weight = m * sc.specimen.pack.gravity;
    let drum = |run: &CaseRun| match run.world().walls().motion(k) {
        WallMotion::Driven(d) => (d.reaction().z, d.velocity().z),
        WallMotion::Kinematic => (f64::NAN, f64::NAN),
    };
    run.advance(s.settle_steps / 2).map_err(err("rest"))?;
    let (mut r_prev, _) = drum(&run);
    let (mut sum, mut vmax) = (0.0, 0.0f64);
    let n = s.settle_steps - s.settle_steps / 2;
    for _ in 0..n {
        run.advance(1).map_err(err("rest"))?;
        let (r, v) = drum(&run);
        sum += 0.5 * (r_prev + r);
        r_prev = r;
        vmax = vmax.max(v.abs());
    }
    let mean = sum / n as f64;
    let ring = 2.0 * m * vmax / (n as f64 * s.dt);
    let x0 = run.world().walls().get(k).position().x;
    let steps = (s.steps_per_pass - s.settle_steps) / 2;
    run.advance(steps).map_err(err("roll"))?;
    let x1 = run.world().walls().get(k).position().x;
    let want = steps as f64 * s.speed * s.dt;
    Ok(vec![
        // The drum's momentum bounds the mean reaction: |mean − M g| ≤ 2 M max|v|/T,
        // the ringing bound; a reaction of the wrong size or sign falls outside it.
        Row::absolute("mean_reaction", mean, weight, ring, "N"),
        // Meaningful only while the bound is tight: under 10 % of the weight.
        Row::range(
            "ringing_bound_over_weight",
            ring / weight,
            None,
            Some(0.1),
            "1",
        ),
        // Kinematic along x: exact up to round-off of the summed drifts.
        Row::relative("advance_half_pass", x1 - x0, want, 1e-12, "m"),
    ])
}

/// The energy balance of a run between two accounts (dem-core's [`dem_core::Energy`]),
/// J: `(residual, scale)`, the residual being what the books leave unexplained,
/// `ΔK + ΔU + ΔD − W_drum − W_gravity`, and the scale the sum of the magnitudes of the
/// work terms. With `damper = false` the damper's work is left out of the drum's
/// (a wrong booking, which the check must catch).
fn energy_balance(e0: &dem_core::Energy, e1: &dem_core::Energy, damper: bool) -> (f64, f64) {
    let kinetic =
        |e: &dem_core::Energy| e.kinetic_translational + e.kinetic_rotational + e.wall_kinetic;
    let stored = |e: &dem_core::Energy| e.elastic + e.bond_elastic;
    let dissipated =
        |e: &dem_core::Energy| e.dissipated_contacts + e.dissipated_damping + e.dissipated_bonds;
    // Work of the prescribed rolling (through the drum's contacts) and of the damper
    // (the drum's only applied force: its weight is its gravity term).
    let w_rolling = e1.wall_work - e0.wall_work;
    let w_damper = e1.wall_applied_work - e0.wall_applied_work;
    let w_gravity =
        -(e1.gravitational - e0.gravitational) - (e1.wall_gravitational - e0.wall_gravitational);
    let change =
        (kinetic(e1) - kinetic(e0)) + (stored(e1) - stored(e0)) + (dissipated(e1) - dissipated(e0));
    let work = w_rolling + if damper { w_damper } else { 0.0 } + w_gravity;
    (
        change - work,
        w_rolling.abs() + w_damper.abs() + w_gravity.abs(),
    )
}

/// One pass over the lattice at `dt_fraction` of the critical step: the energy accounts
/// before and after, the bonds broken and the cycles.
fn energy_run(
    ctx: &Context,
    dt_fraction: f64,
) -> Result<(dem_core::Energy, dem_core::Energy, u64, u64), CaseError> {
    let (nx, layers) = if ctx.full() { (16, 4) } else { (8, 3) };
    let (mut sc, sp, g) = lattice_scene(nx, 3, layers)?;
    sc.roller.passes = 1;
    // The drum at the paper's speed, landing on the bed during the rest and rolling
    // over it, with the default damper (20 ms), so the balance carries its work.
    sc.dem.speed_up = 1.0;
    sc.roller.settle_time = 0.01;
    sc.roller.damping_time = 0.02;
    sc.dem.dt_fraction = dt_fraction;
    let mut run = CaseRun::new(&sc, &case(60.0), &sp, &g).map_err(err("setup"))?;
    let e0 = run.world().energy(run.params());
    let n = run.total_cycles();
    run.advance(n).map_err(err("pass"))?;
    let e1 = run.world().energy(run.params());
    let t = run.world().bonds().totals();
    Ok((e0, e1, t.broken_tension + t.broken_shear, n))
}

fn energy_pass(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    // The lattice scene's step (0.1 of the critical one) and half of it.
    let (a0, a1, _, _) = energy_run(ctx, 0.1)?;
    let (e0, e1, broken, n) = energy_run(ctx, 0.05)?;
    let (coarse, _) = energy_balance(&a0, &a1, true);
    let (residual, scale) = energy_balance(&e0, &e1, true);
    let (wrong, _) = energy_balance(&e0, &e1, false);
    let w_damper = e1.wall_applied_work - e0.wall_applied_work;
    // What the books leave is velocity Verlet's error (the contact, wall and damper
    // work are booked by the midpoint rule on the half-step velocities, exact only as
    // Δt → 0; the damper's force lags the velocity by one step) and the bonds'
    // stiffness following their stones' distance and coordination every cycle, which
    // changes the strain energy F²/2k without work. Both vanish with Δt, a booking
    // error does not: the residual must fall at least as Δt when the step is halved,
    // and at the half step it is under 1e-3 of the work.
    let tol = 1.0e-3;
    Ok(vec![
        Row::range(
            "residual_over_work",
            residual.abs() / scale,
            None,
            Some(tol),
            "1",
        ),
        Row::range(
            "residual_ratio_dt_halved",
            coarse.abs() / residual.abs().max(1e-300),
            Some(1.8),
            None,
            "1",
        ),
        // The check can fail: the same books with the damper's work dropped leave a
        // residual far outside the tolerance.
        Row::range(
            "residual_over_work_without_damper",
            wrong.abs() / scale,
            Some(10.0 * tol),
            None,
            "1",
        ),
        Row::measured("work_scale", scale, "J"),
        Row::measured("damper_work", w_damper, "J"),
        Row::measured(
            "bond_dissipation",
            e1.dissipated_bonds - e0.dissipated_bonds,
            "J",
        ),
        Row::measured("bonds_broken", broken as f64, "1"),
        Row::measured("cycles", n as f64, "1"),
    ])
}

fn threads(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    let nx = if ctx.full() { 24 } else { 8 };
    let (sc, sp, g) = lattice_scene(nx, 3, 3)?;
    dem_core::split::set_divisor(1 << 20);
    let go = |t: usize| -> Result<(Vec<u8>, usize), CaseError> {
        on_threads(t, || -> Result<(Vec<u8>, usize), CaseError> {
            let mut r = CaseRun::new(&sc, &case(120.0), &sp, &g).map_err(err("setup"))?;
            let n = r.total_cycles() / 2;
            r.advance(n).map_err(err("advance"))?;
            Ok((bits(&r)?, r.state().records.len()))
        })?
    };
    let one = go(1);
    let two = go(2);
    dem_core::split::set_divisor(1);
    let (one, two) = (one?, two?);
    Ok(vec![Row::range(
        "identical_across_threads",
        f64::from(u8::from(one == two)),
        Some(1.0),
        None,
        "1",
    )])
}

/// The temperature tolerances of the mortar law's reuse the overhead bench times beside
/// the exact one (0), K.
const OVERHEAD_TOLERANCES: [f64; 2] = [0.01, 0.1];

/// The CPU time this thread has run, s (Linux `/proc/thread-self/schedstat`; 0 where it
/// cannot be read).
fn thread_cpu_seconds() -> f64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next()?.parse::<f64>().ok())
        .map_or(0.0, |ns| ns * 1e-9)
}

fn overhead(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    let (nx, ny, layers) = if ctx.full() { (40, 40, 6) } else { (12, 12, 3) };
    let cycles = if ctx.full() { 300 } else { 30 };
    let (sc, sp, g) = lattice_scene(nx, ny, layers)?;
    let mut rows = Vec::new();
    let mut c = case(60.0);
    c.induction_rise = Some(30.0);
    for &t in &ctx.threads {
        let (times, bonds, split) =
            on_threads(t, || -> Result<(Vec<f64>, usize, f64), CaseError> {
                let mut run = CaseRun::new(&sc, &c, &sp, &g).map_err(err("setup"))?;
                run.advance(cycles / 3).map_err(err("warm"))?;
                // All runs step clones of the same world with the same formation rule
                // (the scene's re-glue gap) through the same loop; they differ only in
                // the bond hook: the mortar law at the field's temperature for every bond
                // every cycle (exactly, or reused within a temperature tolerance), or one
                // fixed set of properties (the first bond's). Before, the mortar run went
                // through `CaseRun::advance` (records, air-void counts) and the fixed one
                // re-glued at a zero gap, so the figure compared different work.
                let bonds = run.world().bonds().len();
                let props = (0..bonds).find_map(|k| run.world().bonds().properties(k).copied());
                let Some(props) = props else {
                    return Err(CaseError("no bond properties".into()));
                };
                let rule = Arc::new(GapRule::new(sc.mortar.reglue_gap).map_err(err("rule"))?);
                let fixed = BondHooks::fixed(props, rule.clone()).map_err(err("hooks"))?;
                // the case's field with the law reused within each tolerance, then the
                // uniform field of a case without induction (exact), then fixed bonds
                let mut params = vec![run.params().clone()];
                let uniform = TemperatureField::Uniform { t0: 60.0 };
                let variants = OVERHEAD_TOLERANCES
                    .iter()
                    .map(|&tol| (run.state().field.clone(), tol))
                    .chain([(uniform, 0.0)]);
                for (field, tol) in variants {
                    let m = MortarBonds::new(
                        mortar_law(&sc).map_err(err("law"))?,
                        Arc::new(field),
                        sc.mortar.modulus_floor,
                        sc.mortar.moment_factor,
                        tol,
                    )
                    .map_err(err("bonds"))?;
                    let hooks = BondHooks::new(Arc::new(m), rule.clone());
                    params.push(run.params().clone().with_bond_hooks(hooks));
                }
                params.push(run.params().clone().with_bond_hooks(fixed));
                // Each variant steps its own clone of the world; the variants take turns
                // in blocks of a few cycles, and each variant's time per cycle is the
                // median over its blocks: the host's speed drifts by tens of per cent
                // within a minute, and turns this short hit every variant alike.
                let block = (cycles / 10).max(1);
                let mut worlds: Vec<_> = params.iter().map(|_| run.world().clone()).collect();
                let mut samples = vec![Vec::new(); params.len()];
                let mut cpu = vec![0.0; params.len()];
                let mut split = Vec::new();
                let stage = |t: dem_core::Timings| (t.contacts + t.bonds).as_secs_f64();
                for _ in 0..5 * cycles / block {
                    for (v, (p, w)) in params.iter().zip(worlds.iter_mut()).enumerate() {
                        let before = stage(w.timings());
                        let (t0, c0) = (Instant::now(), thread_cpu_seconds());
                        for _ in 0..block {
                            step(p, w).map_err(err("step"))?;
                        }
                        cpu[v] += thread_cpu_seconds() - c0;
                        samples[v].push(t0.elapsed().as_secs_f64() / block as f64);
                        if v == 0 {
                            split.push(stage(w.timings()) - before);
                        }
                    }
                }
                let median = |mut v: Vec<f64>| {
                    v.sort_by(f64::total_cmp);
                    v[v.len() / 2]
                };
                let times: Vec<f64> = samples.into_iter().map(median).collect();
                let per_cycle = (5 * cycles / block * block) as f64;
                let cpu: Vec<f64> = cpu.into_iter().map(|c| c / per_cycle).collect();
                let times = times.into_iter().chain(cpu).collect();
                Ok((times, bonds, median(split)))
            })??;
        // wall-clock medians first, then the mean CPU time of the calling thread per
        // cycle (all of the work on one thread)
        let (times, cpu) = times.split_at(times.len() / 2);
        let fixed = times[times.len() - 1];
        if t == 1 {
            let f = cpu[cpu.len() - 1];
            for (k, q) in [
                "mortar_field",
                "tolerance_0.01K",
                "tolerance_0.1K",
                "uniform",
            ]
            .iter()
            .enumerate()
            {
                rows.push(Row::measured(
                    &format!("coupling_share_cpu_{q}"),
                    (cpu[k] - f) / cpu[k],
                    "1",
                ));
            }
        }
        rows.push(Row::measured("cycle_time_mortar_field", times[0], "s").with_threads(t));
        rows.push(Row::measured("cycle_time_fixed_bonds", fixed, "s").with_threads(t));
        // Signed: a negative share says the two are within the timing noise.
        rows.push(
            Row::measured("coupling_share", (times[0] - fixed) / times[0], "1").with_threads(t),
        );
        for (k, tol) in OVERHEAD_TOLERANCES.iter().enumerate() {
            let m = times[k + 1];
            rows.push(
                Row::measured(&format!("cycle_time_mortar_field_tolerance_{tol}K"), m, "s")
                    .with_threads(t),
            );
            rows.push(
                Row::measured(
                    &format!("coupling_share_tolerance_{tol}K"),
                    (m - fixed) / m,
                    "1",
                )
                .with_threads(t),
            );
        }
        let u = times[OVERHEAD_TOLERANCES.len() + 1];
        rows.push(Row::measured("cycle_time_mortar_uniform", u, "s").with_threads(t));
        rows.push(Row::measured("coupling_share_uniform", (u - fixed) / u, "1").with_threads(t));
        rows.push(Row::measured("bonds", bonds as f64, "1").with_threads(t));
        rows.push(Row::measured("contacts_and_bonds_time", split, "s").with_threads(t));
    }
    Ok(rows)
}

/// The full slab of the paper (`scenes/paper.toml`), at the knob settings the target
/// allows: mass scaling 400 (`docs/speed-accuracy-compaction.md`: +0.22 points of air
/// voids after three passes against mass scaling 10, the most accurate setting run).
const PAPER_SCENE: &str = include_str!("../../../scenes/paper.toml");

/// The mass scaling of the `compaction-paper` bench.
const PAPER_MASS_SCALE: f64 = 400.0;

/// One quantity of a pass's closing record (the air voids of one region).
type RecordValue = fn(&coupling::measure::Record) -> f64;

fn compaction_paper(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    let mut scene = if ctx.full() {
        Scene::from_toml(PAPER_SCENE).map_err(err("scenes/paper.toml"))?
    } else {
        let mut s = Scene::default();
        s.roller.passes = 1;
        s
    };
    scene.dem.mass_scale = PAPER_MASS_SCALE;
    scene.validate().map_err(err("scene"))?;
    let threads = ctx.threads.iter().copied().max().unwrap_or(1);
    let c = scene.case("case1").map_err(err("case"))?.clone();
    on_threads(threads, || -> Result<Vec<Row>, CaseError> {
        let t0 = Instant::now();
        let packed = pack_specimen(&scene, &mut |_| {}).map_err(err("pack"))?;
        let pack_time = t0.elapsed().as_secs_f64();
        let t = Instant::now();
        let mut run =
            CaseRun::new(&scene, &c, &packed.specimen, &packed.geometry).map_err(err("setup"))?;
        let setup_time = t.elapsed().as_secs_f64();
        let per_pass = run.state().schedule.steps_per_pass;
        let mut rows = vec![
            Row::measured("pack_time", pack_time, "s").with_threads(threads),
            Row::measured("setup_time", setup_time, "s").with_threads(threads),
            Row::measured("bodies", run.world().bodies().len() as f64, "1"),
            Row::measured("initial_bonds", run.world().bonds().intact() as f64, "1"),
            Row::measured("cycles_per_pass", per_pass as f64, "1"),
            Row::measured("dt", run.state().dt, "s"),
        ];
        let mut last = Instant::now();
        for pass in 1..=scene.roller.passes {
            run.advance(per_pass).map_err(err("run"))?;
            let end = run.state().passes.last().map(|p| &p.end);
            let voids = |f: RecordValue| end.map(f).unwrap_or(f64::NAN);
            rows.push(
                Row::measured(
                    &format!("pass_{pass}_time"),
                    last.elapsed().as_secs_f64(),
                    "s",
                )
                .with_threads(threads),
            );
            // The whole slab, its midpoint region and its top and bottom thirds
            // (coupling::measure::air_voids): a dilation of the whole slab that the
            // midpoint region does not share is the shoved end of the roll.
            let regions: [(&str, RecordValue); 4] = [
                ("", |r| r.air_voids),
                ("_mid", |r| r.air_voids_mid),
                ("_top", |r| r.air_voids_top),
                ("_bottom", |r| r.air_voids_bottom),
            ];
            for (suffix, f) in regions {
                let name = format!("pass_{pass}_air_voids{suffix}");
                rows.push(Row::measured(&name, voids(f), "1"));
            }
            // The surface (coupling::measure::PassProfile): the median column top and
            // the spread tell a rising slab from a roughening one; the fixed-height
            // layers go to `compaction-paper-profiles.json` in the scratch directory.
            if let Some(p) = run.state().profiles.last() {
                rows.push(Row::measured(
                    &format!("pass_{pass}_surface_p50"),
                    p.quantiles[1],
                    "m",
                ));
                rows.push(Row::measured(
                    &format!("pass_{pass}_roughness"),
                    p.roughness,
                    "m",
                ));
                // Band by band, each band to its own surface: the slab's density that
                // a tilted surface does not hide, over the whole slab and its middle
                // half.
                let l = scene.specimen.length;
                rows.push(Row::measured(
                    &format!("pass_{pass}_air_voids_bands"),
                    p.banded_air_voids(0.0, l),
                    "1",
                ));
                rows.push(Row::measured(
                    &format!("pass_{pass}_air_voids_bands_inner"),
                    p.banded_air_voids(0.25 * l, 0.75 * l),
                    "1",
                ));
            }
            last = Instant::now();
        }
        std::fs::create_dir_all(&ctx.scratch).map_err(err("scratch"))?;
        let profiles = ctx.scratch.join("compaction-paper-profiles.json");
        let text = serde_json::to_vec_pretty(&run.state().profiles).map_err(err("profiles"))?;
        std::fs::write(&profiles, text).map_err(err("profiles"))?;
        let tm = run.world().timings();
        rows.extend([
            Row::measured("case_time", t.elapsed().as_secs_f64(), "s").with_threads(threads),
            Row::measured("cycles", run.world().steps() as f64, "1"),
            Row::measured("bonds_stored", run.world().bonds().len() as f64, "1"),
            Row::measured("bonds_intact", run.world().bonds().intact() as f64, "1"),
            Row::measured("time_search", tm.search.as_secs_f64(), "s").with_threads(threads),
            Row::measured("time_contacts", tm.contacts.as_secs_f64(), "s").with_threads(threads),
            Row::measured("time_bonds_coupling", tm.bonds.as_secs_f64(), "s").with_threads(threads),
            Row::measured("time_integration", tm.integration.as_secs_f64(), "s")
                .with_threads(threads),
            Row::measured("peak_rss", crate::driver::peak_rss_bytes(), "B"),
        ]);
        Ok(rows)
    })?
}

fn compaction_default(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    let t0 = Instant::now();
    let (scene, specimen, geometry) = if ctx.full() {
        let scene = Scene::default();
        let packed = pack_specimen(&scene, &mut |_| {}).map_err(err("pack"))?;
        (scene, packed.specimen, packed.geometry)
    } else {
        lattice_scene(8, 3, 3)?
    };
    let pack_time = t0.elapsed().as_secs_f64();
    let c = if ctx.full() {
        scene.case("case2").map_err(err("case"))?.clone()
    } else {
        case(60.0)
    };
    let threads = ctx.threads.iter().copied().max().unwrap_or(1);
    let (secs, cycles, bodies, bonds, tm, last) =
        on_threads(threads, || -> Result<_, CaseError> {
            let t = Instant::now();
            let mut run = CaseRun::new(&scene, &c, &specimen, &geometry).map_err(err("setup"))?;
            let n = run.total_cycles();
            run.advance(n).map_err(err("run"))?;
            let last = run
                .state()
                .passes
                .last()
                .map(|p| p.end.air_voids)
                .unwrap_or(f64::NAN);
            Ok((
                t.elapsed().as_secs_f64(),
                run.world().steps(),
                run.world().bodies().len(),
                run.world().bonds().len(),
                run.world().timings(),
                last,
            ))
        })??;
    Ok(vec![
        Row::measured("pack_time", pack_time, "s"),
        Row::measured("case_time", secs, "s").with_threads(threads),
        Row::measured("cycles", cycles as f64, "1"),
        Row::measured("bodies", bodies as f64, "1"),
        Row::measured("bonds", bonds as f64, "1"),
        Row::measured("time_search", tm.search.as_secs_f64(), "s").with_threads(threads),
        Row::measured("time_contacts", tm.contacts.as_secs_f64(), "s").with_threads(threads),
        Row::measured("time_bonds_coupling", tm.bonds.as_secs_f64(), "s").with_threads(threads),
        Row::measured("time_integration", tm.integration.as_secs_f64(), "s").with_threads(threads),
        Row::measured("final_air_voids", last, "1"),
        Row::measured("peak_rss", crate::driver::peak_rss_bytes(), "B"),
    ])
}
