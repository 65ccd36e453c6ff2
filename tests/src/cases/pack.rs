//! Verification and benchmark cases of `pavement-gen`: the generated gradation against
//! Table 1, air voids against the target, bitwise determinism across thread counts,
//! clump fits against their polyhedra, voxel air voids against the closed form for
//! spheres, and eq. (1) fitted to synthetic and simulated series.

use crate::case::{Case, CaseError, Context, err};
use crate::cases::dem::bench::on_threads;
use crate::record::Row;
use pavement_gen::calibrate::{CalibrationOptions, calibrate, fit_eq1};
use pavement_gen::measure::{Region, air_voids_exact, air_voids_voxel, coordination, gradation_of};
use pavement_gen::shape::FIT_ERROR_BOUNDS;
use pavement_gen::stones::class_counts;
use pavement_gen::{
    AggregateShape, MixDesign, PackOptions, PackReport, PackScene, Packed, Slab, StoneBudget,
    StoneGeometry, StoneModel, draw_stones, fit_clump, pack,
};
use std::time::Instant;

const KRATE: &str = "pavement-gen";

/// The cases of pavement-gen.
pub fn cases() -> Vec<Case> {
    vec![
        Case::verify(
            KRATE,
            "pack-gradation",
            "Stones drawn for the 50 x 50 x 8 cm PA 0/16 slab (20 % air voids, 4-pebble clumps' polyhedra): cumulative % retained per sieve within 1 point of Table 1, the 16-22.4 mm class holding >= 30 stones.",
            gradation,
        ),
        Case::verify(
            KRATE,
            "pack-air-voids",
            "Shrink-and-grow packing (Fig. 8) of a PA 0/16 slab to 25 % loose air voids: spheres (exact) and 4-pebble clumps (voxel count of each whole polyhedron, their true volume) within 0.5 points of the target; clumps' air voids inside the walls and the polyhedra's interpenetration reported.",
            air_voids,
        ),
        Case::verify(
            KRATE,
            "pack-determinism",
            "The same seed packs the same specimen bits on 1 and 2 threads (more than 8,192 spheres, so dem-core's 4,096-body work items split).",
            determinism,
        ),
        Case::verify(
            KRATE,
            "pack-clump-fit",
            "Clumps of 1, 2, 4, 8, 16 pebbles fitted to the five polyhedra of Fig. 3: volume and principal-moment errors within the stated figures (FIT_ERROR_BOUNDS).",
            clump_fit,
        ),
        Case::verify(
            KRATE,
            "pack-voxel-convergence",
            "Voxel air voids of a packed sphere specimen at 1, 0.5, 0.25 mm cells against the closed form (spherical caps less contact lenses): error falling, below 0.1 point at 0.25 mm.",
            voxel_convergence,
        ),
        Case::verify(
            KRATE,
            "pack-eq1-synthetic",
            "Eq. (1) least squares recovers (n0, A) = (0.28765, -0.028706) from an exact synthetic series (1e-12) and from one with a +-0.0005 zig-zag (within its closed-form leverage).",
            eq1_synthetic,
        ),
        Case::verify(
            KRATE,
            "pack-eq1-calibration",
            "A packed sphere specimen compressed 4 % by a lid: air voids fall at every record; the fitted slope A and intercept n0 of eq. (1) and R^2 reported (A < 0 is the exchanged reading of Table 3 that mortar-model defaults to, A > 0 Table 3 as printed).",
            eq1_calibration,
        ),
        Case::bench(
            KRATE,
            "pack-reduced",
            "Packing the `ihc pack` default, a 15 x 15 x 8 cm PA 0/16 slab (quick: 6 x 6 x 5 cm), with spheres and with clumps of 2, 4 and 8 pebbles (quick: spheres, 4): time, bodies, pebbles, contacts, DEM steps per pebble count, peak memory.",
            bench_reduced,
        ),
        Case::bench(
            KRATE,
            "pack-pa016-full",
            "Packing the paper's full 50 x 50 x 8 cm slab of PA 0/16 (all stones >= 2 mm; quick: 5 x 5 x 4 cm) with 4-pebble clumps: time (target under 20 min on 2 cores), bodies, pebbles, contacts, DEM steps, peak memory.",
            bench_full,
        ),
    ]
}

fn gradation(_ctx: &Context) -> Result<Vec<Row>, CaseError> {
    // Drawing is cheap: the full slab at both fidelities.
    let mix = MixDesign::pa_0_16();
    let slab = Slab::new(0.5, 0.5, 0.08, 0.2, 0.25).map_err(err("slab"))?;
    let budget = StoneBudget::new(&mix, &slab).map_err(err("budget"))?;
    let geom = StoneGeometry::new(StoneModel::Clumps { pebbles: 4 }).map_err(err("shapes"))?;
    let stones = draw_stones(&budget, &geom.volume_factors(), 1).map_err(err("draw"))?;
    let g = gradation_of(&mix, &stones).map_err(err("gradation"))?;
    let target = mix.gradation.cumulative_retained();
    let sieves = mix.gradation.sieves_mm();
    let mut rows: Vec<Row> = g
        .iter()
        .enumerate()
        .map(|(k, v)| {
            // Acceptance: 1 percentage point per sieve.
            Row::absolute(
                &format!("cum_retained_{}mm", sieves[k]),
                *v,
                target[k],
                1.0,
                "%",
            )
        })
        .collect();
    let counts = class_counts(&stones, budget.classes.len());
    rows.push(Row::range(
        "stones_16_22mm",
        counts[0] as f64,
        Some(30.0),
        None,
        "1",
    ));
    rows.push(Row::measured("stones", stones.len() as f64, "1"));
    Ok(rows)
}

fn packed(slab: Slab, model: StoneModel, seed: u64, o: &PackOptions) -> Result<Packed, CaseError> {
    pack(&MixDesign::pa_0_16(), &slab, model, seed, o, &mut |_| {}).map_err(err("pack"))
}

fn air_voids(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    let (side, h) = if ctx.full() {
        (0.15, 0.08)
    } else {
        (0.05, 0.04)
    };
    let slab = Slab::new(side, side, h, 0.2, 0.25).map_err(err("slab"))?;
    let o = PackOptions::default();
    let mut rows = Vec::new();
    let s = packed(slab, StoneModel::Spheres, 1, &o)?;
    let a = air_voids_exact(&s.specimen, &s.world, &Region::whole(&s.specimen))
        .map_err(err("air voids"))?;
    // Acceptance: 0.5 percentage points.
    rows.push(Row::absolute(
        "air_voids_spheres_exact",
        a.air_voids,
        0.25,
        0.005,
        "1",
    ));
    rows.push(Row::measured(
        "coordination_spheres",
        coordination(&s.world, s.specimen.stones.len()).mean,
        "1",
    ));
    // Settled under gravity, the spheres sink below the lid: the air voids of the
    // specimen as it stands, below its free surface, and the thirds of that height.
    let report = PackReport::new(&s, 2.5e-4).map_err(err("report"))?;
    rows.push(Row::measured(
        "surface_height_over_box_spheres",
        report.surface_height / s.specimen.box_size[2],
        "1",
    ));
    rows.push(Row::measured(
        "air_voids_spheres_below_free_surface",
        report.air_voids_below_surface.air_voids,
        "1",
    ));
    for (k, name) in ["bottom", "middle", "top"].iter().enumerate() {
        rows.push(Row::measured(
            &format!("air_voids_spheres_{name}_third"),
            report.thirds[k].air_voids,
            "1",
        ));
    }
    let (cs, ch) = if ctx.full() {
        (0.08, 0.06)
    } else {
        (0.04, 0.03)
    };
    let cslab = Slab::new(cs, cs, ch, 0.2, 0.25).map_err(err("slab"))?;
    let c = packed(cslab, StoneModel::Clumps { pebbles: 4 }, 1, &o)?;
    // The specimen's air voids count each stone's whole polyhedron (the stones are in
    // the mould): the voxel region reaches past the walls by the largest stone, so the
    // polyhedron corners that pass through a wall (the pebbles touch it, the corners are
    // free) are counted; the box volume is the reference volume.
    let spec = &c.specimen;
    let reach = spec.stones.iter().map(|s| s.size).fold(0.0, f64::max) * 1.2;
    let whole = Region::whole(spec);
    let wide = Region {
        lo: whole.lo - dem_core::na::Vector3::repeat(reach),
        hi: whole.hi + dem_core::na::Vector3::repeat(reach),
    };
    let all = air_voids_voxel(spec, &c.geometry, &wide, 2.5e-4).map_err(err("voxel"))?;
    let vol = spec.mix.volumetrics().map_err(err("volumetrics"))?;
    let n_all = vol.air_voids(all.stone_volume, whole.volume());
    rows.push(Row::absolute(
        "air_voids_clumps_voxel",
        n_all,
        0.25,
        0.005,
        "1",
    ));
    // Within the walls only: the corners through the walls are cut off.
    let boxed = air_voids_voxel(spec, &c.geometry, &whole, 2.5e-4).map_err(err("voxel"))?;
    rows.push(Row::measured(
        "air_voids_clumps_voxel_inside_walls",
        boxed.air_voids,
        "1",
    ));
    rows.push(Row::measured(
        "air_voids_clumps_voxel_error",
        boxed.error,
        "1",
    ));
    rows.push(Row::measured(
        "polyhedra_interpenetration_of_stone_volume",
        all.overlap_volume / all.stone_volume,
        "1",
    ));
    rows.push(Row::measured(
        "coordination_clumps",
        coordination(&c.world, c.specimen.stones.len()).mean,
        "1",
    ));
    Ok(rows)
}

fn determinism(_ctx: &Context) -> Result<Vec<Row>, CaseError> {
    // Both fidelities: the size must exceed the parallel split to test anything.
    let slab = Slab::new(0.2, 0.2, 0.055, 0.2, 0.25).map_err(err("slab"))?;
    let o = PackOptions {
        relax_steps: 200,
        settle_steps: 200,
        overlap_tolerance: 0.49, // bits, not relaxation, are compared
        ..Default::default()
    };
    let a = on_threads(1, || packed(slab, StoneModel::Spheres, 11, &o))??;
    let b = on_threads(2, || packed(slab, StoneModel::Spheres, 11, &o))??;
    let n = a.specimen.stones.len();
    let differ = (0..n)
        .filter(|&i| {
            let (p, q) = (a.specimen.origin[i].coords, b.specimen.origin[i].coords);
            !p.iter()
                .zip(q.iter())
                .all(|(x, y)| x.to_bits() == y.to_bits())
        })
        .count();
    Ok(vec![
        Row::range(
            "bodies",
            a.world.bodies().len() as f64,
            Some(8193.0),
            None,
            "1",
        ),
        Row::range(
            "contacts",
            a.world.contacts().len() as f64,
            Some(4097.0),
            None,
            "1",
        ),
        Row::absolute("stones_differing_bits", differ as f64, 0.0, 0.0, "1"),
    ])
}

fn clump_fit(_ctx: &Context) -> Result<Vec<Row>, CaseError> {
    let shapes = AggregateShape::paper_five().map_err(err("shapes"))?;
    let mut rows = Vec::new();
    for (k, s) in shapes.iter().enumerate() {
        for (n, dv, di) in FIT_ERROR_BOUNDS {
            let f = fit_clump(s, n).map_err(err("fit"))?;
            let tag = ["a", "b", "c", "d", "e"][k];
            rows.push(Row::range(
                &format!("volume_error_{tag}_n{n}"),
                f.volume_error.abs(),
                None,
                Some(dv),
                "1",
            ));
            rows.push(Row::range(
                &format!("inertia_error_{tag}_n{n}"),
                f.inertia_error(),
                None,
                Some(di),
                "1",
            ));
        }
    }
    Ok(rows)
}

fn voxel_convergence(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    let side = if ctx.full() { 0.1 } else { 0.05 };
    let slab = Slab::new(side, side, 0.05, 0.2, 0.25).map_err(err("slab"))?;
    let p = packed(slab, StoneModel::Spheres, 2, &PackOptions::default())?;
    let r = Region::whole(&p.specimen);
    let exact = air_voids_exact(&p.specimen, &p.world, &r)
        .map_err(err("exact"))?
        .air_voids;
    let mut rows = Vec::new();
    for (cell, bound) in [(1e-3, 5e-3f64), (5e-4, 2e-3), (2.5e-4, 1e-3)] {
        let v = air_voids_voxel(&p.specimen, &p.geometry, &r, cell).map_err(err("voxel"))?;
        let e = (v.air_voids - exact).abs();
        // Bounds: first-order convergence from 0.5 point at 1 mm, rounded up. Not each
        // error below the last: the count's error changes sign as surfaces cross cell
        // centres, so a halving can land beside a lucky cancellation.
        rows.push(Row::range(
            &format!("voxel_error_{}um", (cell * 1e6) as u32),
            e,
            None,
            Some(bound),
            "1",
        ));
    }
    Ok(rows)
}

fn eq1_synthetic(_ctx: &Context) -> Result<Vec<Row>, CaseError> {
    let (n0, a) = (0.28765, -0.028706);
    let exact: Vec<(f64, f64)> = (0..12)
        .map(|k| 2.0 + 0.2 * k as f64)
        .map(|x| (x, n0 + a * x))
        .collect();
    let zig: Vec<(f64, f64)> = exact
        .iter()
        .enumerate()
        .map(|(k, &(x, y))| (x, y + if k % 2 == 0 { 5e-4 } else { -5e-4 }))
        .collect();
    let f = fit_eq1(&exact).map_err(err("fit"))?;
    let g = fit_eq1(&zig).map_err(err("fit"))?;
    Ok(vec![
        Row::absolute("a_exact", f.law.a, a, 1e-12, "1"),
        Row::absolute("n0_exact", f.law.n0, n0, 1e-12, "1"),
        // Zig-zag leverage on the slope: 6·0.2·5e-4/Σ(x − x̄)² = 1.05e-4.
        Row::absolute("a_zigzag", g.law.a, a, 1.1e-4, "1"),
        Row::absolute("n0_zigzag", g.law.n0, n0, 3.5e-4, "1"),
    ])
}

fn eq1_calibration(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    let (side, h) = if ctx.full() {
        (0.1, 0.06)
    } else {
        (0.05, 0.04)
    };
    let slab = Slab::new(side, side, h, 0.2, 0.25).map_err(err("slab"))?;
    let p = packed(slab, StoneModel::Spheres, 4, &PackOptions::default())?;
    let c = calibrate(&p.specimen, &p.geometry, &CalibrationOptions::default())
        .map_err(err("calibrate"))?;
    let falling = c.points.windows(2).all(|w| w[1].1 < w[0].1);
    Ok(vec![
        Row::absolute(
            "air_voids_fall_every_record",
            falling as u8 as f64,
            1.0,
            0.0,
            "1",
        ),
        // Reported, not checked: the sign is what the simulation says (5 cm slab: A < 0,
        // R² 0.89; 10 cm slab: A > 0, R² 0.46 — this protocol does not decide it).
        Row::measured("slope_a", c.fit.law.a, "1"),
        Row::measured("intercept_n0", c.fit.law.n0, "1"),
        Row::measured("r_squared", c.fit.r_squared, "1"),
    ])
}

fn bench_reduced(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    // The default scene of `ihc pack` (15 x 15 x 8 cm); quick: 6 x 6 x 5 cm.
    let mut scene = PackScene::default();
    if !ctx.full() {
        scene.slab = Slab::new(0.06, 0.06, 0.05, 0.2, 0.25).map_err(err("slab"))?;
    }
    let counts: &[usize] = if ctx.full() { &[0, 2, 4, 8] } else { &[0, 4] };
    bench_pebble_counts(ctx, &scene, counts)
}

fn bench_full(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    // The paper's slab, 50 x 50 x 8 cm, all stones >= 2 mm; quick: 5 x 5 x 4 cm.
    let slab = if ctx.full() {
        Slab::paper()
    } else {
        Slab::new(0.05, 0.05, 0.04, 0.2, 0.25).map_err(err("slab"))?
    };
    let scene = PackScene {
        slab,
        ..PackScene::default()
    };
    let mut rows = bench_pebble_counts(ctx, &scene, &[4])?;
    if ctx.full() {
        // The target of the full slab with 4-pebble clumps: under 20 minutes on the
        // machine's 2 cores.
        let secs = rows
            .iter()
            .find(|r| r.quantity == "time_clumps4")
            .map_or(f64::NAN, |r| r.value);
        rows.push(
            Row::range("time_clumps4_target", secs, None, Some(1200.0), "s")
                .with_threads(ctx.threads.iter().copied().max().unwrap_or(1)),
        );
    }
    Ok(rows)
}

/// Packs `scene` at each pebble count (0 = spheres): time, bodies, pebbles, contacts,
/// steps and the air voids; the process's peak memory once at the end (the largest
/// count dominates it).
fn bench_pebble_counts(
    ctx: &Context,
    scene: &PackScene,
    counts: &[usize],
) -> Result<Vec<Row>, CaseError> {
    let threads = ctx.threads.iter().copied().max().unwrap_or(1);
    let mut rows = Vec::new();
    for &n in counts {
        let tag = if n == 0 {
            "spheres".to_string()
        } else {
            format!("clumps{n}")
        };
        let mut sc = scene.clone();
        sc.pebbles = n;
        let t = Instant::now();
        let p = on_threads(threads, || sc.pack(&mut |_| {}))?.map_err(err("pack"))?;
        let secs = t.elapsed().as_secs_f64();
        rows.push(Row::measured(&format!("time_{tag}"), secs, "s").with_threads(threads));
        rows.push(Row::measured(
            &format!("stones_{tag}"),
            p.specimen.stones.len() as f64,
            "1",
        ));
        rows.push(Row::measured(
            &format!("bodies_{tag}"),
            p.world.bodies().len() as f64,
            "1",
        ));
        rows.push(Row::measured(
            &format!("contacts_{tag}"),
            p.world.contacts().touching() as f64,
            "1",
        ));
        rows.push(Row::measured(&format!("steps_{tag}"), p.steps as f64, "1"));
        rows.push(Row::measured(
            &format!("us_per_body_step_{tag}"),
            1e6 * secs / (p.steps as f64 * p.world.bodies().len() as f64),
            "us",
        ));
    }
    rows.push(Row::measured(
        "peak_rss",
        crate::driver::peak_rss_bytes(),
        "B",
    ));
    Ok(rows)
}
