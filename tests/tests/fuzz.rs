//! The `cargo test` budget of the fuzz targets (`tests::fuzz`): each target over its
//! committed seeds and regressions (`fuzz/seeds/`, `fuzz/regressions/`), then a fixed
//! number of seeded mutations of them. Memory is limited per input by the budgeting
//! global allocator below (on the thread that runs the target only); a hang is caught
//! by a watchdog. The long runs are cargo-fuzz's
//! (`fuzz/`, `docs/reliability.md`).

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::sync::Mutex;
use std::sync::atomic::{AtomicU8, Ordering};
use std::sync::mpsc;
use std::time::{Duration, Instant};
use tests::fuzz::{self, BUDGET, BudgetAlloc, Finding, Target, Verdict};

#[global_allocator]
static ALLOC: BudgetAlloc = BudgetAlloc::new();

/// One target at a time: the time budgets assume the machine is not shared with
/// another target (the memory limits are per thread and would not need it).
static SERIAL: Mutex<()> = Mutex::new(());

/// Mutations per target: about a second each in the test profile on the 2-core
/// reference machine (the run prints the time taken).
const MUTATIONS: usize = 1500;

/// Runs the corpus and the mutations of `name` on a worker thread; the main thread
/// fails the test on the first finding, or when one input outlasts twice its budget
/// (a hang: the worker cannot be stopped, the test fails instead of waiting).
fn run_target(name: &str) {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let target = fuzz::target(name).expect("a registered target");
    let corpus = fuzz::corpus(name).expect("the committed corpus is readable");
    assert!(!corpus.is_empty(), "{name}: no seeds in fuzz/seeds/{name}");
    let seeds: Vec<Vec<u8>> = corpus.iter().map(|(_, b)| b.clone()).collect();
    let labels: Vec<String> = corpus
        .iter()
        .map(|(p, _)| p.display().to_string())
        .collect();
    let (tx, rx) = mpsc::channel::<(usize, usize, Result<Verdict, Finding>)>();
    let worker_seeds = seeds.clone();
    let start = Instant::now();
    std::thread::spawn(move || run_inputs(target, &worker_seeds, &tx));
    let (mut accepted, mut refused, mut last_len) = (0usize, 0usize, 0usize);
    for k in 0..seeds.len() + MUTATIONS {
        let wait = BUDGET.time(last_len.max(1 << 16)) * 2;
        let (i, len, result) = match rx.recv_timeout(wait) {
            Ok(r) => r,
            Err(_) => panic!(
                "{name}: input {k} ({}) did not finish within {wait:?}: a hang",
                describe(k, &labels)
            ),
        };
        last_len = len;
        match result {
            Ok(Verdict::Accepted) => accepted += 1,
            Ok(Verdict::Refused(_)) => refused += 1,
            Err(f) => panic!("{name}: input {i} ({}): {f:?}", describe(i, &labels)),
        }
    }
    println!(
        "{name}: {} inputs ({accepted} accepted, {refused} refused) in {:.2?}",
        seeds.len() + MUTATIONS,
        start.elapsed()
    );
    // the seeds are real files: every target's seeds must include one it accepts
    assert!(accepted > 0, "{name}: no input was accepted");
}

fn describe(k: usize, labels: &[String]) -> String {
    match labels.get(k) {
        Some(l) => l.clone(),
        None => format!("mutation {} of seed 0x5eed", k - labels.len()),
    }
}

/// The worker: the committed inputs, then the mutations, each through [`fuzz::check`].
fn run_inputs(
    target: Target,
    seeds: &[Vec<u8>],
    tx: &mpsc::Sender<(usize, usize, Result<Verdict, Finding>)>,
) {
    let mut rng = ChaCha8Rng::seed_from_u64(0x5eed);
    for (i, s) in seeds.iter().enumerate() {
        let r = fuzz::check(&target, s, Some(&ALLOC));
        if tx.send((i, s.len(), r)).is_err() {
            return;
        }
    }
    for m in 0..MUTATIONS {
        let base = &seeds[m % seeds.len()];
        let input = fuzz::mutate(base, seeds, &mut rng);
        let r = fuzz::check(&target, &input, Some(&ALLOC));
        if r.is_err() {
            // print the input so that it can be committed as a regression
            eprintln!("failing input, hex: {}", hex(&input));
        }
        if tx.send((seeds.len() + m, input.len(), r)).is_err() {
            return;
        }
    }
}

fn hex(b: &[u8]) -> String {
    b.iter().map(|x| format!("{x:02x}")).collect()
}

#[test]
fn gmsh_ascii() {
    run_target("gmsh_ascii");
}

#[test]
fn gmsh_binary() {
    run_target("gmsh_binary");
}

#[test]
fn mortar_params() {
    run_target("mortar_params");
}

#[test]
fn scene() {
    run_target("scene");
}

#[test]
fn specimen() {
    run_target("specimen");
}

#[test]
fn checkpoint() {
    run_target("checkpoint");
}

#[test]
fn run_state() {
    run_target("run_state");
}

#[test]
fn cli() {
    run_target("cli");
}

/// The checks can fail: a panicking, a slow and a silent target are each reported.
#[test]
fn check_reports_panics_slowness_and_unnamed_refusals() {
    fn panics(_: &[u8]) -> Result<Verdict, Finding> {
        let v: Vec<u8> = Vec::new();
        let k = v.len() + 3;
        Ok(Verdict::Refused(format!("{}", v[k])))
    }
    fn slow(b: &[u8]) -> Result<Verdict, Finding> {
        std::thread::sleep(BUDGET.time(b.len()) + Duration::from_millis(50));
        Ok(Verdict::Accepted)
    }
    fn silent(_: &[u8]) -> Result<Verdict, Finding> {
        Ok(Verdict::Refused(" ".into()))
    }
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    assert!(matches!(
        fuzz::check(&probe(panics), b"", Some(&ALLOC)),
        Err(Finding::Panic(m)) if m.contains("index out of bounds")
    ));
    assert!(matches!(
        fuzz::check(&probe(slow), b"x", None),
        Err(Finding::Slow { .. })
    ));
    assert_eq!(
        fuzz::check(&probe(silent), b"", None),
        Err(Finding::Unnamed)
    );
}

/// A probe target.
fn probe(run: fuzz::TargetFn) -> Target {
    Target {
        name: "probe",
        run,
        reads: "a probe",
    }
}

/// A fallible reservation of `bytes` on the calling thread, as a verdict (the vector
/// is dropped before returning).
fn reserve(bytes: usize) -> Verdict {
    let mut v: Vec<u8> = Vec::new();
    match v.try_reserve_exact(bytes) {
        Ok(()) => Verdict::Accepted,
        Err(_) => Verdict::Refused("refused".into()),
    }
}

/// The budget for the input is exact: a fallible reservation of the whole budget is
/// granted, one byte more is refused, and a panicking input leaves the next one its
/// whole budget. (With a process-wide cap set as "live now plus the budget", the byte
/// over was granted whenever another thread freed memory meanwhile: a flaky test, and
/// a starved harness thread that aborted the binary.)
#[test]
fn allocation_limit_is_the_budget_for_the_input() {
    fn whole(b: &[u8]) -> Result<Verdict, Finding> {
        Ok(reserve(BUDGET.bytes(b.len())))
    }
    fn over(b: &[u8]) -> Result<Verdict, Finding> {
        Ok(reserve(BUDGET.bytes(b.len()) + 1))
    }
    fn limited_on_a_one_thread_pool(_: &[u8]) -> Result<Verdict, Finding> {
        let here = (
            ALLOC.is_limited(),
            rayon::current_thread_index(),
            rayon::current_num_threads(),
        );
        Ok(match here {
            (true, Some(0), 1) => Verdict::Accepted,
            other => Verdict::Refused(format!("limited, pool index, pool size: {other:?}")),
        })
    }
    fn panics(_: &[u8]) -> Result<Verdict, Finding> {
        let big = vec![1u8; BUDGET.bytes(0) / 2];
        panic!("after taking {} bytes", big.len())
    }
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let input = vec![7u8; 1000];
    for _ in 0..50 {
        // repeated: the old cap's error depended on another thread's timing
        assert_eq!(
            fuzz::check(&probe(whole), &input, Some(&ALLOC)),
            Ok(Verdict::Accepted)
        );
        assert_eq!(
            fuzz::check(&probe(over), &input, Some(&ALLOC)),
            Ok(Verdict::Refused("refused".into()))
        );
    }
    assert_eq!(
        fuzz::check(&probe(limited_on_a_one_thread_pool), &input, Some(&ALLOC)),
        Ok(Verdict::Accepted)
    );
    assert!(matches!(
        fuzz::check(&probe(panics), &input, Some(&ALLOC)),
        Err(Finding::Panic(m)) if m.starts_with("after taking")
    ));
    assert_eq!(
        fuzz::check(&probe(whole), &input, Some(&ALLOC)),
        Ok(Verdict::Accepted)
    );
    // the harness thread itself is never limited
    assert!(!ALLOC.is_limited());
}

/// What the other thread's allocation did: 0 not yet, 1 granted, 2 refused.
static OTHER_THREAD: AtomicU8 = AtomicU8::new(0);
/// Set by the probe: 1 once it holds its whole budget, 2 if that was refused.
static PROBE_AT_BUDGET: AtomicU8 = AtomicU8::new(0);

/// While a target holds its whole budget, another thread still allocates: a
/// harness's own threads are never refused memory for a target's sake.
#[test]
fn other_threads_allocate_while_a_target_holds_its_budget() {
    fn hold_the_budget(b: &[u8]) -> Result<Verdict, Finding> {
        let mut held: Vec<u8> = Vec::new();
        if held.try_reserve_exact(BUDGET.bytes(b.len())).is_err() {
            PROBE_AT_BUDGET.store(2, Ordering::SeqCst);
            return Ok(Verdict::Refused("the budget itself was refused".into()));
        }
        PROBE_AT_BUDGET.store(1, Ordering::SeqCst);
        let start = Instant::now();
        while OTHER_THREAD.load(Ordering::SeqCst) == 0 {
            if start.elapsed() > Duration::from_secs(20) {
                return Ok(Verdict::Refused("the other thread did not answer".into()));
            }
            std::hint::spin_loop();
        }
        drop(held);
        Ok(Verdict::Accepted)
    }
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    OTHER_THREAD.store(0, Ordering::SeqCst);
    PROBE_AT_BUDGET.store(0, Ordering::SeqCst);
    let other = std::thread::spawn(|| {
        let start = Instant::now();
        while PROBE_AT_BUDGET.load(Ordering::SeqCst) != 1 {
            if PROBE_AT_BUDGET.load(Ordering::SeqCst) == 2
                || start.elapsed() > Duration::from_secs(20)
            {
                // the probe failed: its verdict says why
                return true;
            }
            std::thread::yield_now();
        }
        // a megabyte: more than anything left of the probe's budget
        let mut v: Vec<u8> = Vec::new();
        let granted = v.try_reserve_exact(1 << 20).is_ok();
        OTHER_THREAD.store(if granted { 1 } else { 2 }, Ordering::SeqCst);
        granted
    });
    let verdict = fuzz::check(&probe(hold_the_budget), b"", Some(&ALLOC));
    let granted = other.join().expect("the other thread returns");
    assert_eq!(verdict, Ok(Verdict::Accepted));
    assert!(granted, "the other thread was refused a megabyte");
}

/// A target's rayon work runs on its limited worker: two halves of the work that each
/// take 60 % of the budget and hold it until both are done cannot both be granted.
#[test]
fn a_targets_parallel_work_counts_against_its_budget() {
    fn two_halves(b: &[u8]) -> Result<Verdict, Finding> {
        let share = BUDGET.bytes(b.len()) / 10 * 6;
        let take = || {
            let mut v: Vec<u8> = Vec::new();
            v.try_reserve_exact(share).map(|_| v)
        };
        let (x, y) = rayon::join(take, take);
        Ok(match (x, y) {
            (Ok(_), Ok(_)) => Verdict::Accepted,
            _ => Verdict::Refused("a half was refused".into()),
        })
    }
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    assert_eq!(
        fuzz::check(&probe(two_halves), b"", Some(&ALLOC)),
        Ok(Verdict::Refused("a half was refused".into()))
    );
    // unlimited, the same work is granted
    assert_eq!(
        fuzz::check(&probe(two_halves), b"", None),
        Ok(Verdict::Accepted)
    );
}

/// A small world of every kind of state a checkpoint holds: spheres in a box of planes,
/// bonds between touching spheres (weak, so that some break), a clump of four pebbles,
/// contacts with histories after 200 steps.
fn seed_world() -> dem_core::World {
    use dem_core::bond::{BondProperties, ConstantBondModel, GapRule};
    use dem_core::clump::{ClumpBuilder, ClumpTemplate};
    use dem_core::na::{Point3, Vector3};
    use dem_core::{
        BodyBuilder, ContactModel, LinearSpringDashpot, Material, MaterialTable, Params, PlaneWall,
        WallKind, World, step,
    };
    use std::sync::Arc;
    let mat = Material::new(1.0e7, 0.3, 2500.0)
        .and_then(|m| m.with_restitution(0.6))
        .and_then(|m| m.with_friction(0.5))
        .unwrap();
    let mut w = World::new(MaterialTable::new(vec![mat]).unwrap());
    let side = 0.02;
    for (p, n) in [
        (Point3::origin(), Vector3::z()),
        (Point3::origin(), Vector3::x()),
        (Point3::new(side, 0.0, 0.0), -Vector3::x()),
        (Point3::origin(), Vector3::y()),
        (Point3::new(0.0, side, 0.0), -Vector3::y()),
    ] {
        w.add_wall(WallKind::Plane(PlaneWall::new(p, n, 0).unwrap()))
            .unwrap();
    }
    for k in 0..6 {
        let c = Point3::new(
            0.004 + 0.0039 * (k % 3) as f64,
            0.005 + 0.0041 * (k / 3) as f64,
            0.002,
        );
        w.add_body(
            BodyBuilder::sphere(0.002)
                .position(c)
                .velocity(Vector3::new(0.01 * k as f64, -0.02, 0.0)),
        )
        .unwrap();
    }
    let template = ClumpTemplate::from_spheres(
        &[
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(0.003, 0.0, 0.0),
            Point3::new(0.0015, 0.0025, 0.0),
            Point3::new(0.0015, 0.001, 0.0025),
        ],
        &[0.0018, 0.0016, 0.0015, 0.0014],
    )
    .unwrap();
    let shape = w.add_clump_template(&template).unwrap();
    w.add_clump(ClumpBuilder::new(shape).position(Point3::new(0.01, 0.01, 0.008)))
        .unwrap();
    let bond = BondProperties {
        normal_stiffness: 2.0e9,
        shear_stiffness: 1.0e9,
        radius: 0.5e-3,
        tensile_strength: 2.0e4,
        cohesion: 3.0e4,
        friction_angle: 0.3,
        moment_factor: 1.0,
        normal_viscosity: 10.0,
    };
    let p = Params::new(
        1.0,
        ContactModel::Linear(LinearSpringDashpot::hooke(1.0).unwrap()),
    )
    .unwrap()
    .with_gravity(Vector3::new(0.0, 0.0, -9.81))
    .unwrap()
    .with_skin(0.0003)
    .unwrap()
    .with_bonds(
        Arc::new(ConstantBondModel::new(bond).unwrap()),
        Arc::new(GapRule::new(1.0e-3).unwrap()),
    );
    let dt = 0.1 * w.estimate_critical_timestep(&p);
    let p = p.with_dt(dt).unwrap();
    w.bond_touching(&p).unwrap();
    for _ in 0..200 {
        step(&p, &mut w).unwrap();
    }
    w
}

/// Writes the generated seeds (`cargo test -p tests --test fuzz -- --ignored`): the
/// default scene and law parameters as TOML, two packed specimens (spheres, two-pebble
/// clumps) without their checksum, [`seed_world`] in both checkpoint forms. The rest of
/// the seeds are files: Gmsh meshes made from `fuzz/geo/*.geo`, the paper's scene, the
/// README's parameter file, argument lists.
#[test]
#[ignore = "rewrites fuzz/seeds/"]
fn write_generated_seeds() {
    use pavement_gen::{MixDesign, PackOptions, Slab, StoneModel, pack};
    let dir = fuzz::fuzz_dir().join("seeds");
    let put = |target: &str, name: &str, bytes: &[u8]| {
        std::fs::write(dir.join(target).join(name), bytes).unwrap();
    };
    put(
        "mortar_params",
        "paper_full.toml",
        toml::to_string(&mortar_model::PaperLawParams::default())
            .unwrap()
            .as_bytes(),
    );
    put(
        "scene",
        "default.toml",
        coupling::Scene::default().to_toml().as_bytes(),
    );
    let slab = Slab::new(0.05, 0.05, 0.04, 0.20, 0.25).unwrap();
    let o = PackOptions {
        settle_steps: 1000,
        ..Default::default()
    };
    for (name, model) in [
        ("spheres.body", StoneModel::Spheres),
        ("clumps2.body", StoneModel::Clumps { pebbles: 2 }),
    ] {
        let mut s = pack(&MixDesign::pa_0_16(), &slab, model, 3, &o, &mut |_| {})
            .unwrap()
            .specimen;
        // eight stones: the framing, the header and the stone records all appear, in
        // a file small enough for the fuzzer to mutate quickly
        s.stones.truncate(8);
        s.origin.truncate(8);
        s.orientation.truncate(8);
        let bytes = pavement_gen::io::to_bytes(&s).unwrap();
        put("specimen", name, &bytes[..bytes.len() - 8]);
    }
    for (name, bytes) in fuzz::resume_seeds().unwrap() {
        put("run_state", name, &bytes);
    }
    let w = seed_world();
    put(
        "checkpoint",
        "world.bin",
        &dem_core::io::checkpoint::to_bytes(&w).unwrap(),
    );
    put(
        "checkpoint",
        "world.json",
        &dem_core::io::checkpoint::to_json_bytes(&w).unwrap(),
    );
}
