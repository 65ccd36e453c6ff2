//! Benchmark of `fem-core`'s sampling of a field at moving points: `field-sampling-moving`.
//!
//! The DEM coupling samples the temperature at every bond contact point every DEM cycle;
//! the points follow the stones, a few micrometres per cycle. The case moves 10⁶ random
//! points in a 50 × 50 × 8 cm slab of P1 tetrahedra (and in a 50 × 50 cm square of P1
//! triangles) by a random displacement per cycle and times, per point and cycle, the
//! [`MovingPoints`] walk against the tree search of [`ScalarField::value`] per point.

use crate::case::{Case, CaseError, Context, Kind, err};
use crate::record::Row;
use fem_core::generate;
use fem_core::{FeFunction, FunctionSpace, Locator, Mesh, MovingPoints, Order, ScalarField};
use nalgebra::{Point3, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use std::sync::Arc;
use std::time::Instant;

/// The cases of this file.
pub fn cases() -> Vec<Case> {
    vec![Case {
        name: "field-sampling-moving",
        krate: "fem-core",
        kind: Kind::Bench,
        summary: "A P1 temperature field sampled at 1e6 points moving ±5 µm per axis per cycle for 20 cycles, in a 50 × 50 × 8 cm slab of 1 cm tetrahedra and a 50 × 50 cm square of triangles: ns per point per cycle for the moving-point cache (walk from the previous cell, tree-search fallback) and for per-point tree search, on 1 and 2 threads; fallback fraction.",
        run: bench_field_sampling_moving,
    }]
}

fn pool(threads: usize) -> Result<rayon::ThreadPool, CaseError> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| CaseError::from_err("thread pool", e))
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n == 0 {
        return f64::NAN;
    }
    if !n.is_multiple_of(2) {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// One geometry of the benchmark.
struct Scene {
    tag: &'static str,
    mesh: Arc<Mesh>,
    hi: [f64; 3],
}

/// What one timed run measured.
struct Measured {
    moving_ns: f64,
    tree_ns: f64,
    initial_ns: f64,
    stats: fem_core::WalkStats,
    mismatched: usize,
    out: Vec<f64>,
}

/// Morton (Z-order) key of a point on a grid of 1 cm cells: sorting by it gives the
/// spatially coherent order a coupling can give its contact list once.
fn morton(p: &Point3<f64>) -> u64 {
    let spread = |v: f64| {
        let mut x = (v / 0.01).clamp(0.0, 1023.0) as u64;
        let mut out = 0u64;
        for b in 0..10 {
            out |= (x & 1) << (3 * b);
            x >>= 1;
        }
        out
    };
    spread(p.x) | (spread(p.y) << 1) | (spread(p.z) << 2)
}

/// Moves `n_points` random points (seeded; Morton-sorted if `sorted`) for `cycles`
/// cycles, timing the tracked sampling each cycle and the per-point tree search in the
/// first `tree_cycles`.
fn measure(
    field: &FeFunction,
    scene: &Scene,
    n_points: usize,
    cycles: usize,
    tree_cycles: usize,
    sorted: bool,
) -> Measured {
    let is3 = scene.hi[2] > 0.0;
    let zero = Vector3::zeros();
    let mut rng = ChaCha8Rng::seed_from_u64(2018);
    let mut pts: Vec<Point3<f64>> = (0..n_points)
        .map(|_| {
            let mut c = || rng.random_range(0.0..1.0);
            Point3::new(scene.hi[0] * c(), scene.hi[1] * c(), scene.hi[2] * c())
        })
        .collect();
    if sorted {
        pts.sort_by_key(morton);
    }
    let mut cache = MovingPoints::new();
    let mut out = vec![0.0; n_points];
    let t0 = Instant::now();
    field.values_tracked(&mut cache, &pts, &zero, 0.0, &mut out);
    let initial_ns = t0.elapsed().as_secs_f64() * 1e9 / n_points as f64;
    let mut moving = Vec::with_capacity(cycles);
    let mut tree = Vec::with_capacity(tree_cycles);
    let mut stats = fem_core::WalkStats::default();
    let mut ref_out = vec![0.0; n_points];
    let mut mismatched = 0usize;
    for k in 0..cycles {
        // a few micrometres per cycle (not timed: the DEM moves the points)
        for x in &mut pts {
            let mut d = || rng.random_range(-5e-6..5e-6);
            x.coords += Vector3::new(d(), d(), if is3 { d() } else { 0.0 });
        }
        let t = Instant::now();
        field.values_tracked(&mut cache, &pts, &zero, 0.0, &mut out);
        moving.push(t.elapsed().as_secs_f64() * 1e9 / n_points as f64);
        let s = cache.last_stats();
        stats.points += s.points;
        stats.fallbacks += s.fallbacks;
        stats.steps += s.steps;
        stats.outside += s.outside;
        if k < tree_cycles {
            let t = Instant::now();
            ref_out
                .par_chunks_mut(4096)
                .zip(pts.par_chunks(4096))
                .for_each(|(o, x)| {
                    for (o, x) in o.iter_mut().zip(x) {
                        *o = field.value(x, 0.0);
                    }
                });
            tree.push(t.elapsed().as_secs_f64() * 1e9 / n_points as f64);
            mismatched += out
                .iter()
                .zip(&ref_out)
                .filter(|(a, b)| a.to_bits() != b.to_bits())
                .count();
        }
    }
    Measured {
        moving_ns: median(moving),
        tree_ns: median(tree),
        initial_ns,
        stats,
        mismatched,
        out,
    }
}

/// Times one scene on every thread count of `ctx`; rows tagged with the scene.
fn run_scene(
    ctx: &Context,
    scene: &Scene,
    n_points: usize,
    cycles: usize,
    tree_cycles: usize,
) -> Result<(Vec<Row>, bool), CaseError> {
    let tag = scene.tag;
    let space = Arc::new(FunctionSpace::new(scene.mesh.clone(), Order::P1));
    let loc = Arc::new(Locator::new(scene.mesh.clone()));
    // a temperature field, °C: hot under a coil near the middle, cooling with depth
    let values = space.interpolate(|p| {
        20.0 + 120.0 * (-((p.x - 0.25).powi(2) + (p.y - 0.25).powi(2)) / 0.01).exp() - 300.0 * p.z
    });
    let field = FeFunction::new(space.clone(), loc, values)
        .map_err(err("field"))?
        .with_outside(20.0);
    let mut rows = vec![
        Row::measured(&format!("{tag}_points"), n_points as f64, "1"),
        Row::measured(&format!("{tag}_cells"), scene.mesh.n_cells() as f64, "1"),
        Row::measured(&format!("{tag}_cycles"), cycles as f64, "1"),
    ];
    let mut finals: Vec<Vec<u64>> = Vec::new();
    for &th in &ctx.threads {
        let p = pool(th)?;
        let m = p.install(|| measure(&field, scene, n_points, cycles, tree_cycles, false));
        let sorted = p.install(|| measure(&field, scene, n_points, cycles, 0, true));
        let (moving_ns, tree_ns, initial_ns, stats_sum, mismatched, out) = (
            m.moving_ns,
            m.tree_ns,
            m.initial_ns,
            m.stats,
            m.mismatched,
            m.out,
        );
        rows.push(
            Row::measured(
                &format!("{tag}_moving_cache_sorted_points_ns_per_point_cycle"),
                sorted.moving_ns,
                "ns",
            )
            .with_threads(th),
        );
        rows.push(
            Row::measured(
                &format!("{tag}_moving_cache_ns_per_point_cycle"),
                moving_ns,
                "ns",
            )
            .with_threads(th),
        );
        rows.push(
            Row::measured(
                &format!("{tag}_tree_locate_ns_per_point_cycle"),
                tree_ns,
                "ns",
            )
            .with_threads(th),
        );
        rows.push(
            Row::measured(
                &format!("{tag}_initial_search_ns_per_point"),
                initial_ns,
                "ns",
            )
            .with_threads(th),
        );
        let pts_total = stats_sum.points.max(1) as f64;
        rows.push(
            Row::measured(
                &format!("{tag}_fallback_fraction"),
                stats_sum.fallbacks as f64 / pts_total,
                "1",
            )
            .with_threads(th),
        );
        rows.push(
            Row::measured(
                &format!("{tag}_walk_steps_per_point_cycle"),
                stats_sum.steps as f64 / pts_total,
                "1",
            )
            .with_threads(th),
        );
        rows.push(
            Row::measured(
                &format!("{tag}_outside_fraction"),
                stats_sum.outside as f64 / pts_total,
                "1",
            )
            .with_threads(th),
        );
        // the walk and the tree search must give the same value bits (points on a
        // shared face may differ to rounding; random points almost never are)
        rows.push(
            Row::measured(
                &format!("{tag}_values_differing_from_tree_search"),
                mismatched as f64,
                "1",
            )
            .with_threads(th),
        );
        finals.push(out.iter().map(|v| v.to_bits()).collect());
    }
    Ok((rows, finals.windows(2).all(|w| w[0] == w[1])))
}

/// `field-sampling-moving` (module docs). Quick: 10⁴ points, 3 cycles, coarse meshes.
fn bench_field_sampling_moving(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    let full = ctx.full();
    let (n3, n2) = if full {
        ([50, 50, 8], [100, 100])
    } else {
        ([10, 10, 2], [10, 10])
    };
    let (n_points, cycles, tree_cycles) = if full {
        (1_000_000, 20, 5)
    } else {
        (10_000, 3, 2)
    };
    let slab = Scene {
        tag: "tet3d",
        mesh: Arc::new(
            generate::cuboid([0.0; 3], [0.5, 0.5, 0.08], n3, None).map_err(err("slab"))?,
        ),
        hi: [0.5, 0.5, 0.08],
    };
    let square = Scene {
        tag: "tri2d",
        mesh: Arc::new(generate::rectangle([0.0; 2], [0.5, 0.5], n2, None).map_err(err("square"))?),
        hi: [0.5, 0.5, 0.0],
    };
    let (mut rows, same3) = run_scene(ctx, &slab, n_points, cycles, tree_cycles)?;
    let (r2, same2) = run_scene(ctx, &square, n_points, cycles, tree_cycles)?;
    rows.extend(r2);
    // final values of every point, bitwise, compared between the thread counts
    let same = same3 && same2;
    rows.push(Row::measured(
        "identical_across_threads",
        if same { 1.0 } else { 0.0 },
        "1",
    ));
    Ok(rows)
}
