//! Whole-run checks of the coupling on small hand-built specimens: a resumed run repeats
//! the bits of an uninterrupted one, the induction field with zero current gives the
//! uniform field's bits, 1 and 2 threads give the same bits, and the drum carries its
//! weight and rolls at the set speed.

use coupling::run::CaseRun;
use coupling::{CaseScene, Scene, TemperatureField};
use pavement_gen::{Specimen, StoneGeometry};

fn case(t0: f64) -> CaseScene {
    CaseScene {
        name: "test".into(),
        t0,
        induction_rise: None,
    }
}

fn world_bits(run: &CaseRun) -> Vec<u8> {
    dem_core::io::checkpoint::to_bytes(run.world()).unwrap()
}

fn setup() -> (Scene, Specimen, StoneGeometry) {
    coupling::lattice::lattice_scene(8, 3, 3, 0.01).unwrap()
}

#[test]
fn a_resumed_run_repeats_the_bits_of_an_uninterrupted_one() {
    let (sc, sp, g) = setup();
    let mut whole = CaseRun::new(&sc, &case(60.0), &sp, &g).unwrap();
    let total = whole.total_cycles();
    // Stop in the middle of the second pass: the drum has been moved back once.
    let cut = total / 2 + total / 5;
    whole.advance(total).unwrap();
    assert!(whole.finished());
    let mut first = CaseRun::new(&sc, &case(60.0), &sp, &g).unwrap();
    first.advance(cut).unwrap();
    // Through the same bytes a checkpoint holds.
    let bytes = world_bits(&first);
    let state = serde_json::to_string(first.state()).unwrap();
    drop(first);
    let world = dem_core::io::checkpoint::from_bytes(&bytes, "test").unwrap();
    let state = serde_json::from_str(&state).unwrap();
    let mut resumed = CaseRun::resume(&sc, &sp, &g, state, world).unwrap();
    resumed.advance(total).unwrap();
    assert!(resumed.finished());
    assert_eq!(world_bits(&resumed), world_bits(&whole));
    assert_eq!(resumed.state().records, whole.state().records);
    assert_eq!(resumed.state().passes.len(), 2);
    // Compared through their JSON, which writes the NaN of an empty row of columns as
    // `null` (NaN is unequal to itself).
    let json = |r: &CaseRun| serde_json::to_string(&r.state().profiles).unwrap();
    assert_eq!(json(&resumed), json(&whole));
    // One profile before rolling and one per pass, each at its pass's end: the mean
    // column top is the pass-end record's `h_s`, the same columns to the bit.
    let p = &whole.state().profiles;
    assert_eq!(p.iter().map(|p| p.pass).collect::<Vec<_>>(), vec![0, 1, 2]);
    for (prof, pass) in p[1..].iter().zip(&whole.state().passes) {
        assert_eq!(prof.height, pass.end.height);
        // The bands hold every stone, however the drum moved them (round-off of a sum
        // of 72 equal shares).
        let total: f64 = prof.bands.iter().map(|b| b.volume_share).sum();
        assert!((total - 1.0).abs() < 1e-14, "{total}");
    }
}

#[test]
fn the_profile_before_rolling_is_the_lattices_closed_form() {
    use coupling::lattice::SQUEEZE;
    use std::f64::consts::PI;
    let (mut sc, sp, g) = setup();
    // Layers that do not fall on the lattice's planes, so that spheres are cut.
    let t = 0.004;
    sc.measure.profile_layer = t;
    let run = CaseRun::new(&sc, &case(60.0), &sp, &g).unwrap();
    let p = &run.state().profiles[0];
    assert_eq!(p.pass, 0);
    let (nx, ny, nz, d) = (8usize, 3usize, 3usize, 0.01);
    let (r, s) = (0.5 * d, (1.0 - SQUEEZE) * d);
    // Every column holding a centre holds a whole stack: its top is the top layer's.
    let top = r + (nz - 1) as f64 * s + r;
    // Relative round-off of sums of a few dozen lengths of order 1 cm.
    let tol = 1e-14;
    assert!((p.height - top).abs() < tol, "{} vs {top}", p.height);
    for q in p.quantiles {
        assert!((q - top).abs() < tol);
    }
    assert!(p.roughness < tol);
    // The columns are D_max/2 = r wide and the stacks s ≈ d apart: one filled row of
    // columns per stack along x, each holding its centre, all at the top.
    let filled: Vec<_> = p.surface.iter().filter(|c| c.mean.is_finite()).collect();
    assert_eq!(filled.len(), nx);
    for (i, c) in filled.iter().enumerate() {
        let xc = r + i as f64 * s;
        assert!(
            (c.x - xc).abs() <= 0.5 * r,
            "stack {i} at {xc}, row at {}",
            c.x
        );
        for z in [c.mean, c.min, c.max] {
            assert!((z - top).abs() < tol);
        }
    }
    // Bands of the midpoint region's width (half the slab here): stacks 0–3 have their
    // centres in the first, 4–7 in the second; equal spheres, so half the volume each,
    // at the mean of the three layers' heights, r + s.
    let half = 2.0 * sc.measure.midpoint_half_width;
    assert_eq!(p.bands.len(), 2);
    for (k, b) in p.bands.iter().enumerate() {
        assert!((b.x0 - k as f64 * half).abs() < 1e-18);
        assert!((b.volume_share - 0.5).abs() < tol, "{b:?}");
        assert!((b.mean_height - (r + s)).abs() < tol, "{b:?}");
    }
    // Layers [k t, (k+1) t] up to the top: the sphere slices π[R²u − u³/3] over u
    // clipped to [−R, R], less the lens of each touching face pair whose contact point
    // (midway between the centres) lies in the layer.
    assert_eq!(p.layers.len(), (top / t).ceil() as usize);
    let delta = d - s;
    let lens = PI * delta * delta * (s * s + 2.0 * s * d) / (12.0 * s);
    let vol = sp.mix.volumetrics().unwrap();
    let (l, w) = (sp.box_size[0], sp.box_size[1]);
    for (k, layer) in p.layers.iter().enumerate() {
        let (z0, z1) = (k as f64 * t, (k + 1) as f64 * t);
        assert!((layer.z0 - z0).abs() < 1e-18 && (layer.z1 - z1).abs() < 1e-18);
        let inside = |z: f64| z >= z0 && z < z1;
        let mut v = 0.0;
        for m in 0..nz {
            let zc = r + m as f64 * s;
            let f = |u: f64| r * r * u - u * u * u / 3.0;
            let slice = PI * (f((z1 - zc).clamp(-r, r)) - f((z0 - zc).clamp(-r, r)));
            v += (nx * ny) as f64 * slice;
            // Pairs along x and y meet at the centres' height.
            if inside(zc) {
                v -= ((nx - 1) * ny + nx * (ny - 1)) as f64 * lens;
            }
            // Pairs along z meet halfway up to the next layer.
            if m + 1 < nz && inside(zc + 0.5 * s) {
                v -= (nx * ny) as f64 * lens;
            }
        }
        let expected = vol.air_voids(v, l * w * t);
        // The lens is 1.5·10⁻⁶ of a sphere: leaving it out moves a layer's air voids by
        // about 10⁻⁶, far above this round-off bound.
        assert!(
            (layer.air_voids - expected).abs() < 1e-12,
            "layer {k}: {} vs {expected}",
            layer.air_voids
        );
    }
}

#[test]
fn the_induction_field_at_zero_current_gives_the_uniform_fields_bits() {
    let (sc, sp, g) = setup();
    let mut uniform = CaseRun::new(&sc, &case(60.0), &sp, &g).unwrap();
    let start = CaseRun::new(&sc, &case(60.0), &sp, &g).unwrap();
    let mut state = start.state().clone();
    // A coil heating nothing: every rise 0 (zero current, q ∝ I²).
    let rise = coupling::RiseTable {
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
    let world = dem_core::io::checkpoint::from_bytes(&world_bits(&start), "t").unwrap();
    let mut zero = CaseRun::resume(&sc, &sp, &g, state, world).unwrap();
    let n = uniform.total_cycles() / 3;
    uniform.advance(n).unwrap();
    zero.advance(n).unwrap();
    assert_eq!(world_bits(&zero), world_bits(&uniform));
}

#[test]
fn one_and_two_threads_give_the_same_bits() {
    let (sc, sp, g) = setup();
    // Every parallel loop of more than one item splits.
    dem_core::split::set_divisor(1 << 20);
    let go = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut r = CaseRun::new(&sc, &case(120.0), &sp, &g).unwrap();
            r.advance(r.total_cycles() / 2).unwrap();
            (world_bits(&r), r.state().records.clone())
        })
    };
    let one = go(1);
    let two = go(2);
    dem_core::split::set_divisor(1);
    assert_eq!(one.0, two.0);
    assert_eq!(one.1, two.1);
}

#[test]
fn the_drum_carries_its_weight_and_rolls_at_the_set_speed() {
    check_drum(0);
}

/// The faceted drum of `roller.drum_facets` (48 flat facets around) passes the same
/// checks: it carries its weight and its centre advances as prescribed, and its VTK
/// is its own 192 triangles (two per facet, and the two end caps of 48 each).
#[test]
fn the_faceted_drum_carries_its_weight_and_rolls_at_the_set_speed() {
    let run = check_drum(48);
    let vtu = coupling::vtk::drum_vtu(&run);
    assert!(
        vtu.contains("NumberOfCells=\"192\""),
        "{}",
        &vtu[..300.min(vtu.len())]
    );
    assert!(matches!(
        run.world().walls().get(run.state().drum),
        dem_core::WallKind::Mesh(_)
    ));
}

/// A lattice periodic across its width bonds through the side in closed form, and the
/// drum spanning the period carries its weight and rolls as over walls.
#[test]
fn a_periodic_lattice_bonds_through_its_sides_and_carries_the_drum() {
    let (nx, ny, nz) = (8, 5, 3);
    let (sc, sp, g) = coupling::lattice::lattice_scene_with_sides(
        nx,
        ny,
        nz,
        0.01,
        pavement_gen::Sides::Periodic,
    )
    .unwrap();
    let w = sp.box_size[1];
    let run = CaseRun::new(&sc, &case(60.0), &sp, &g).unwrap();
    let world = run.world();
    // Floor, the two ends and the drum: no side walls.
    assert_eq!(world.walls().len(), 4);
    // Face neighbours along x, along y through the side too, and along z.
    let want = (nx - 1) * ny * nz + nx * ny * nz + nx * ny * (nz - 1);
    assert_eq!(world.bonds().intact(), want);
    let b = world.bodies();
    let across = world
        .bonds()
        .iter()
        .filter(|(ids, _)| {
            let (i, j) = (b.index_of(ids[0]).unwrap(), b.index_of(ids[1]).unwrap());
            (b.position(j).y - b.position(i).y).abs() > 0.5 * w
        })
        .count();
    assert_eq!(across, nx * nz);
    check_drum_on(sc, sp, g, 0);
}

fn check_drum(facets: u32) -> CaseRun {
    let (sc, sp, g) = setup();
    check_drum_on(sc, sp, g, facets)
}

fn check_drum_on(mut sc: Scene, sp: Specimen, g: StoneGeometry, facets: u32) -> CaseRun {
    use dem_core::wall::WallMotion;
    sc.roller.drum_facets = facets;
    // A long rest: the drum's vertical mode is damped only by the contact dashpots of
    // light stones, so it rings for a while; the mean over 0.5 s averages it out.
    sc.roller.settle_time = 1.0;
    sc.roller.passes = 1;
    let mut run = CaseRun::new(&sc, &case(60.0), &sp, &g).unwrap();
    let s = run.state().schedule;
    let (m, k) = (run.state().drum_mass, run.state().drum);
    let weight = m * sc.specimen.pack.gravity;
    let drum = |run: &CaseRun| match run.world().walls().motion(k) {
        WallMotion::Driven(d) => (d.reaction().z, d.velocity().z),
        WallMotion::Kinematic => panic!("the drum is driven"),
    };
    // The first half of the rest: the drum falls its clearance and rings.
    run.advance(s.settle_steps / 2).unwrap();
    // The second half: trapezoid mean of the reaction and the drum's velocity change.
    let (mut r_prev, v0) = drum(&run);
    let (mut sum, mut vmax) = (0.0, v0.abs());
    let n = s.settle_steps - s.settle_steps / 2;
    for _ in 0..n {
        run.advance(1).unwrap();
        let (r, v) = drum(&run);
        sum += 0.5 * (r_prev + r);
        r_prev = r;
        vmax = vmax.max(v.abs());
    }
    let (_, v1) = drum(&run);
    let t = n as f64 * s.dt;
    let mean = sum / n as f64;
    // Momentum of the drum over the window (velocity Verlet is exact in it):
    // mean R = M g + M (v1 − v0)/T, to round-off.
    let balance = weight + m * (v1 - v0) / t;
    assert!(
        (mean - balance).abs() < 1e-9 * weight,
        "mean reaction {mean} N vs M g + M dv/T = {balance} N"
    );
    // The ringing bound: |mean R − M g| ≤ 2 M max|v| / T, and the window is long enough
    // for it to be tight (under 10 % of the weight).
    let ring = 2.0 * m * vmax / t;
    assert!(ring < 0.1 * weight, "ringing bound {ring} N of {weight} N");
    assert!(
        (mean - weight).abs() <= ring,
        "mean reaction {mean} N vs weight {weight} N, ringing bound {ring} N"
    );
    // Rolling: the centre advances by v·Δt per cycle, exactly as prescribed.
    let x0 = run.world().walls().get(k).position().x;
    let steps = (s.steps_per_pass - s.settle_steps) / 2;
    run.advance(steps).unwrap();
    let x1 = run.world().walls().get(k).position().x;
    let want = steps as f64 * s.speed * s.dt;
    assert!(
        ((x1 - x0) - want).abs() < 1e-12 * (1.0 + want),
        "{} vs {want}",
        x1 - x0
    );
    run
}

#[test]
fn checkpoints_fall_every_n_cycles_and_a_mid_pass_one_resumes_bit_for_bit() {
    let (mut sc, sp, g) = setup();
    let every = 7;
    sc.measure.checkpoint_every = every;
    let mut whole = CaseRun::new(&sc, &case(60.0), &sp, &g).unwrap();
    let total = whole.total_cycles();
    let per_pass = whole.state().schedule.steps_per_pass;
    // The loop of a driver: chunks of 5 cycles, cut at every checkpoint cycle.
    let mut saved = Vec::new();
    while !whole.finished() {
        let n = 5.min(whole.cycles_to_checkpoint());
        assert!(n >= 1);
        whole.advance(n).unwrap();
        if whole.checkpoint_due() {
            let state = serde_json::to_string(whole.state()).unwrap();
            saved.push((whole.world().steps(), world_bits(&whole), state));
        }
    }
    // Exactly the multiples of N and the ends of the passes, each once.
    let want: Vec<u64> = (1..=total)
        .filter(|c| c % every == 0 || c % per_pass == 0)
        .collect();
    let got: Vec<u64> = saved.iter().map(|s| s.0).collect();
    assert_eq!(got, want);
    // A checkpoint in the middle of the second pass (not at a pass end) resumes to the
    // uninterrupted run's bits and records.
    let (cycle, bytes, state) = saved
        .iter()
        .find(|s| s.0 > per_pass + per_pass / 3 && s.0 % per_pass != 0)
        .unwrap();
    let world = dem_core::io::checkpoint::from_bytes(bytes, "test").unwrap();
    let mut resumed =
        CaseRun::resume(&sc, &sp, &g, serde_json::from_str(state).unwrap(), world).unwrap();
    assert_eq!(resumed.world().steps(), *cycle);
    // Resumed with a different chunking: the bits do not depend on it.
    while !resumed.finished() {
        let n = 3.min(resumed.cycles_to_checkpoint());
        resumed.advance(n).unwrap();
    }
    assert_eq!(world_bits(&resumed), world_bits(&whole));
    assert_eq!(resumed.state().records, whole.state().records);
    assert_eq!(resumed.state().passes, whole.state().passes);
}

#[test]
fn the_frames_of_a_resumed_run_keep_their_times_in_the_collection() {
    let (sc, sp, g) = setup();
    // A driver's frames: the start and the end of every pass.
    let frames = |run: &mut CaseRun, until: u64| {
        if run.world().steps() == 0 {
            run.book_frame();
        }
        while !run.finished() && run.world().steps() < until {
            let n = run.cycles_to_checkpoint().min(until - run.world().steps());
            let passes = run.state().passes.len();
            run.advance(n).unwrap();
            if run.state().passes.len() > passes {
                run.book_frame();
            }
        }
    };
    let mut whole = CaseRun::new(&sc, &case(60.0), &sp, &g).unwrap();
    let total = whole.total_cycles();
    frames(&mut whole, total);
    let mut first = CaseRun::new(&sc, &case(60.0), &sp, &g).unwrap();
    frames(&mut first, total / 2 + total / 5);
    let bytes = world_bits(&first);
    let state = serde_json::to_string(first.state()).unwrap();
    let world = dem_core::io::checkpoint::from_bytes(&bytes, "test").unwrap();
    let mut resumed =
        CaseRun::resume(&sc, &sp, &g, serde_json::from_str(&state).unwrap(), world).unwrap();
    frames(&mut resumed, total);
    // Frame k ≥ 1 is at the end of pass k: k·N_p·Δt, with the frame written before the
    // stop (pass 1) among them.
    let s = resumed.state().schedule;
    let times = &resumed.state().frames;
    assert_eq!(times.len(), 3);
    for (k, t) in times.iter().enumerate() {
        let want = k as f64 * s.pass_duration();
        assert!(
            (t - want).abs() < 1e-9 * (1.0 + want),
            "frame {k}: {t} vs {want}"
        );
    }
    let doc = coupling::vtk::pvd("stones", times);
    assert_eq!(doc, coupling::vtk::pvd("stones", &whole.state().frames));
    assert!(
        doc.contains("file=\"stones_0001.vtu\"")
            && !doc.contains(&format!("timestep=\"{:.6e}\" file=\"stones_0001", 0.0))
    );
}

#[test]
fn a_column_scene_cools_the_bonds_of_a_case_with_no_coil_between_passes() {
    let (mut sc, sp, g) = setup();
    sc.induction.heat_model = coupling::HeatModel::Column;
    // A roller return of 60 s between the passes: the lift's top cools by a few K
    // over √(αt) ≈ 5 mm, about the lattice's top layer of 1 cm stones.
    sc.cooling.return_time = 60.0;
    let mut run = CaseRun::new(&sc, &case(120.0), &sp, &g).unwrap();
    assert!(matches!(
        run.state().field,
        TemperatureField::Column {
            heated_passes: 0,
            ..
        }
    ));
    run.advance(run.total_cycles()).unwrap();
    // The first record (inside pass 1, milliseconds in): the bonds are still at T0 to
    // well under 0.1 K. A pass's end record is taken at the instant the next pass
    // starts, after the roller's return: the mean over the bonds falls with each
    // return, but stays far above the air.
    let first = run.state().records[0];
    assert!(first.time < run.state().schedule.pass_duration());
    let p = &run.state().passes;
    let (t0, t1, t2) = (
        first.bond_temperature,
        p[0].end.bond_temperature,
        p[1].end.bond_temperature,
    );
    assert!(t0 <= 120.0 && t0 > 119.9, "{t0}");
    assert!(t1 < t0 - 0.1, "{t1} after {t0}");
    assert!(t2 < t1 - 0.1 && t2 > 100.0, "{t2} after {t1}");
    // The same scene with the adiabatic model builds no heat model: uniform T0.
    sc.induction.heat_model = coupling::HeatModel::Adiabatic;
    let run = CaseRun::new(&sc, &case(120.0), &sp, &g).unwrap();
    assert!(matches!(
        run.state().field,
        TemperatureField::Uniform { .. }
    ));
}

/// A hand-edited or corrupted `run.json` is refused by `CaseRun::resume` with the
/// value named; before these checks each of these states panicked (an index out of
/// range, a division by zero, an integer underflow) or ran a loop of `heated_passes`
/// iterations per sample.
#[test]
fn resume_refuses_a_corrupted_state_naming_the_value() {
    use coupling::CouplingError;
    let (sc, sp, g) = setup();
    let mut run = CaseRun::new(&sc, &case(60.0), &sp, &g).unwrap();
    run.advance(run.total_cycles() / 4).unwrap();
    let good = run.state().clone();
    let bytes = world_bits(&run);
    // An induction field with a rise table of `nxi` × 2 nodes holding `values` values.
    let induction = |s: &mut coupling::RunState, nxi: usize, values: usize, heated: u32| {
        s.field = TemperatureField::Induction {
            t0: 60.0,
            rise: coupling::RiseTable {
                xi0: -0.1,
                dxi: 0.01,
                nxi,
                dd: 0.01,
                nd: 2,
                values: vec![1.0; values],
            },
            schedule: s.schedule,
            lead: 0.1,
            heated_passes: heated,
            surface: 0.03,
        }
    };
    type Edit = Box<dyn Fn(&mut coupling::RunState)>;
    let cases: Vec<(&str, Edit)> = vec![
        (
            "schedule.steps_per_pass",
            Box::new(|s| s.schedule.steps_per_pass = 0),
        ),
        (
            "schedule.settle_steps",
            Box::new(|s| s.schedule.settle_steps = s.schedule.steps_per_pass),
        ),
        ("dt", Box::new(|s| s.dt = f64::NAN)),
        ("schedule.dt", Box::new(|s| s.schedule.dt *= 2.0)),
        ("drum", Box::new(|s| s.drum = 99)),
        ("drum_mass", Box::new(|s| s.drum_mass = -1.0)),
        ("rest_z", Box::new(|s| s.rest_z = Some(f64::INFINITY))),
        ("initial_air_voids", Box::new(|s| s.initial_air_voids = 1.5)),
        ("frames", Box::new(|s| s.frames.push(f64::NAN))),
        (
            "passes",
            Box::new(|s| {
                // a summary of a pass the world has not closed yet
                let first = s.records.first().copied();
                s.passes.extend(first.map(|end| coupling::PassSummary {
                    pass: 1,
                    end,
                    broken: 0,
                    reglued: 0,
                }));
            }),
        ),
        ("rise.nxi", Box::new(move |s| induction(s, 1, 2, 1))),
        ("rise.values", Box::new(move |s| induction(s, 10, 19, 1))),
        (
            "field.heated_passes",
            Box::new(move |s| induction(s, 10, 20, u32::MAX)),
        ),
        (
            "table.base.axis.n",
            Box::new(|s| {
                use coupling::cooling::{Axis, DepthTimeTable};
                let axis = Axis {
                    a0: 0.0,
                    h1: 1.0,
                    n1: 1,
                    h2: 1.0,
                    n: 1,
                };
                s.field = TemperatureField::Column {
                    t0: 60.0,
                    table: coupling::CoolingTable {
                        base: DepthTimeTable {
                            axis,
                            depth: Axis { n: 2, ..axis },
                            values: vec![60.0; 2],
                            before: 60.0,
                        },
                        deposit: None,
                    },
                    schedule: s.schedule,
                    lead: 0.1,
                    heated_passes: 0,
                    surface: 0.03,
                    return_time: 1.0,
                }
            }),
        ),
    ];
    for (field, edit) in &cases {
        let mut state = good.clone();
        edit(&mut state);
        let world = dem_core::io::checkpoint::from_bytes(&bytes, "t").unwrap();
        match CaseRun::resume(&sc, &sp, &g, state, world) {
            Err(CouplingError::InvalidState { field: f, .. }) => {
                assert_eq!(f, *field, "the error names the value edited")
            }
            Err(e) => panic!("{field}: refused with another error: {e}"),
            Ok(_) => panic!("{field}: a corrupted state was accepted"),
        }
    }
    // A step a thousand times the one set up is beyond the critical step: the engine
    // refuses it by name as the resumed run continues, as it would in any run.
    let mut fast = good.clone();
    fast.dt *= 1.0e3;
    fast.schedule.dt = fast.dt;
    let world = dem_core::io::checkpoint::from_bytes(&bytes, "t").unwrap();
    let mut run = CaseRun::resume(&sc, &sp, &g, fast, world).unwrap();
    match run.advance(1) {
        Err(CouplingError::Dem(dem_core::DemError::TimeStepAboveCritical { .. })) => {}
        other => panic!("a step above the critical one: {other:?}"),
    }
    // and the unedited state resumes
    let world = dem_core::io::checkpoint::from_bytes(&bytes, "t").unwrap();
    CaseRun::resume(&sc, &sp, &g, good, world).unwrap();
}

/// A record taken when no bond is intact has a NaN mean bond temperature; JSON writes
/// it as `null`, and the state must read back (else the checkpoint of a run whose
/// bonds have all broken could not be resumed).
#[test]
fn a_record_without_intact_bonds_survives_the_json_of_a_checkpoint() {
    let (sc, sp, g) = setup();
    let mut run = CaseRun::new(&sc, &case(60.0), &sp, &g).unwrap();
    let first = run.measure().unwrap();
    let mut state = run.state().clone();
    state.records.push(first);
    state.records.push(coupling::Record {
        bond_temperature: f64::NAN,
        ..first
    });
    let text = serde_json::to_string(&state).unwrap();
    assert!(text.contains("\"bond_temperature\":null"));
    let back: coupling::RunState = serde_json::from_str(&text).unwrap();
    assert!(back.records.last().unwrap().bond_temperature.is_nan());
    assert_eq!(back.records[0], state.records[0]);
}

#[test]
fn each_band_of_a_stepped_lattice_is_measured_to_its_own_surface() {
    use coupling::lattice::SQUEEZE;
    use pavement_gen::measure::{Region, air_voids_voxel};
    use std::f64::consts::PI;
    let (mut sc, mut sp, g) = setup();
    let (nx, ny, nz, d) = (8usize, 3usize, 3usize, 0.01);
    // A step: the top layer of stacks 4–7 taken away, so the second band stands one
    // layer lower than the first and the slab's mean column top lies between the two.
    let keep: Vec<bool> = (0..nx * ny * nz)
        .map(|n| !(n / (nx * ny) == nz - 1 && n % nx >= nx / 2))
        .collect();
    let mut k = keep.iter();
    sp.stones.retain(|_| *k.next().unwrap());
    let mut k = keep.iter();
    sp.origin.retain(|_| *k.next().unwrap());
    let mut k = keep.iter();
    sp.orientation.retain(|_| *k.next().unwrap());
    // Voxels of R/20, so that the count of each sphere is close to its volume.
    let voxel = 2.5e-4;
    sc.measure.voxel = voxel;
    let run = CaseRun::new(&sc, &case(60.0), &sp, &g).unwrap();
    let p = &run.state().profiles[0];
    let (r, s) = (0.5 * d, (1.0 - SQUEEZE) * d);
    let (l, w) = (sp.box_size[0], sp.box_size[1]);
    // Bands of the midpoint region's width, half the slab: stacks 0–3 and 4–7.
    assert_eq!(p.bands.len(), 2);
    let tops = [r + 2.0 * s + r, r + s + r];
    // Relative round-off of sums of a few lengths of order 1 cm.
    let tol = 1e-14;
    // Stack 4's spheres reach across x = L/2 by the cap of height 4·10⁻³ d (its centre
    // sits at d/2 + 4s), which the voxel count gives to the first band.
    let cap_h = 0.5 * l - (0.5 * d + 4.0 * s - r);
    let cap = PI * cap_h * cap_h * (3.0 * r - cap_h) / 3.0;
    let sphere = PI * d * d * d / 6.0;
    let solid = [
        (4 * ny * nz) as f64 * sphere + (ny * (nz - 1)) as f64 * cap,
        (4 * ny * (nz - 1)) as f64 * sphere - (ny * (nz - 1)) as f64 * cap,
    ];
    let vol = sp.mix.volumetrics().unwrap();
    for (k, b) in p.bands.iter().enumerate() {
        assert!((b.height - tops[k]).abs() < tol, "band {k}: {b:?}");
        // The band's count is the voxel count of its own window up to its own top.
        let region = Region {
            lo: dem_core::na::Point3::new(b.x0, 0.0, 0.0),
            hi: dem_core::na::Point3::new(b.x1, w, tops[k]),
        };
        let direct = air_voids_voxel(&sp, &g, &region, voxel).unwrap().air_voids;
        assert!(
            (b.air_voids - direct).abs() < 1e-12,
            "band {k}: {b:?} vs {direct}"
        );
        // And the closed form: each stone counts its own cells (the voxel method), so
        // the squeezed lattice's lenses count twice. Cell centres of side R/20 count a
        // sphere within 0.04–0.08 % of its volume here (2.8·10⁻⁴ and 5.6·10⁻⁴ of air
        // voids in the two bands, measured), so 10⁻³ bounds it; measured to the slab's
        // mean surface instead, the bands would be 0.14 off.
        let exact = vol.air_voids(solid[k], 0.5 * l * w * tops[k]);
        assert!(
            (b.air_voids - exact).abs() < 1e-3,
            "band {k}: {} vs closed form {exact}",
            b.air_voids
        );
    }
    // Both bands together: their solids over their boxes, within the voxel bound
    // above; a window holding the first band alone gives the first band's figure.
    let together = vol.air_voids(solid[0] + solid[1], 0.5 * l * w * (tops[0] + tops[1]));
    let banded = p.banded_air_voids(0.0, l);
    assert!((banded - together).abs() < 1e-3, "{banded} vs {together}");
    // (One band's solid over its box, `1 − (1 − n)V/V`: n to a few ulps.)
    let first = p.banded_air_voids(0.0, 0.5 * l);
    assert!((first - p.bands[0].air_voids).abs() < 1e-15, "{first}");
    assert!(p.banded_air_voids(0.1 * l, 0.9 * l).is_nan());
    // The slab's mean column top lies between the two bands' (half the columns at
    // each), a quarter above the lower one.
    let h_mean = 0.5 * (tops[0] + tops[1]);
    assert!((p.height - h_mean).abs() < tol, "{} vs {h_mean}", p.height);
}
