//! Shrink-and-grow packing and the measurements of the packed specimen.

use dem_core::na::{Point3, UnitQuaternion};
use pavement_gen::measure::{
    Region, air_void_profile, air_voids_exact, air_voids_voxel, coordination, specimen_gradation,
};
use pavement_gen::{
    MixDesign, PackOptions, Packed, PavementError, Slab, Specimen, StoneGeometry, StoneModel,
    Walls, pack,
};

fn small_spheres(seed: u64) -> Packed {
    let slab = Slab::new(0.06, 0.06, 0.05, 0.20, 0.25).unwrap();
    pack(
        &MixDesign::pa_0_16(),
        &slab,
        StoneModel::Spheres,
        seed,
        &PackOptions::default(),
        &mut |_| {},
    )
    .unwrap()
}

#[test]
fn spheres_pack_to_the_initial_air_voids_inside_the_box() {
    let p = small_spheres(1);
    let s = &p.specimen;
    let whole = air_voids_exact(s, &p.world, &Region::whole(s)).unwrap();
    println!(
        "air voids {:.5}, lenses {:.3e} of {:.3e} m³",
        whole.air_voids, whole.overlap_volume, whole.stone_volume
    );
    // Acceptance: 0.5 percentage points of the target.
    assert!(
        (whole.air_voids - 0.25).abs() < 0.005,
        "{}",
        whole.air_voids
    );
    // Every stone inside the box, up to its contact overlap with the walls (1 % of R).
    let [l, w, h] = s.box_size;
    for (st, o) in s.stones.iter().zip(&s.origin) {
        let r = 0.5 * st.size;
        for (x, top) in [(o.x, l), (o.y, w), (o.z, h)] {
            assert!(
                x > 0.99 * r && x < top - 0.99 * r,
                "stone at {o:?}, r {r}, box {:?}",
                s.box_size
            );
        }
    }
    // Every stone sieved back into the class it was drawn for.
    let g = specimen_gradation(s).unwrap();
    let again = pavement_gen::measure::gradation_of(&s.mix, &s.stones).unwrap();
    assert_eq!(g, again);
    // Thirds: the mean of the three equals the whole (equal volumes, additive).
    let prof = air_void_profile(s, &p.world, &p.geometry, 5e-4).unwrap();
    let mean = prof.iter().map(|a| a.air_voids).sum::<f64>() / 3.0;
    assert!((mean - whole.air_voids).abs() < 1e-12);
    let c = coordination(&p.world, s.stones.len());
    println!(
        "coordination {:.3}, profile {:.4} {:.4} {:.4}",
        c.mean, prof[0].air_voids, prof[1].air_voids, prof[2].air_voids
    );
    assert!(c.mean > 1.0);
    assert_eq!(
        c.per_stone.iter().map(|&n| n as usize).sum::<usize>() as f64,
        c.mean * s.stones.len() as f64
    );
}

#[test]
fn voxel_air_voids_converge_to_the_exact_value_for_spheres() {
    let p = small_spheres(2);
    let s = &p.specimen;
    let r = Region::whole(s);
    let exact = air_voids_exact(s, &p.world, &r).unwrap().air_voids;
    let mut last = f64::INFINITY;
    for cell in [1e-3, 5e-4, 2.5e-4] {
        let v = air_voids_voxel(s, &p.geometry, &r, cell).unwrap();
        let err = (v.air_voids - exact).abs();
        println!(
            "cell {cell:.1e}: voxel {:.5} exact {exact:.5} error {err:.2e} estimate {:.2e}",
            v.air_voids, v.error
        );
        // First order: within 0.5 point at 1 mm, scaled with the cell (`5 h`; the
        // `pack-voxel-convergence` case rounds the same line). Not each halving below the last: the
        // count's error changes sign as surfaces cross cell centres, and one packing
        // gave 5.6e-5 at 0.5 mm (a cancellation), then 1.1e-4 at 0.25 mm.
        assert!(err <= 5.0 * cell, "{err} at {cell}");
        // The stated estimate bounds the error (it is the change from the cell 2h).
        assert!(err <= 2.0 * v.error + 1e-4);
        last = err;
    }
    // At 0.25 mm (an eighth of the smallest stone's diameter) within 0.1 points.
    assert!(last < 1e-3);
}

#[test]
fn too_dense_a_target_is_refused_with_the_densest_reached() {
    let slab = Slab::new(0.04, 0.04, 0.03, 0.0, 0.02).unwrap();
    let o = PackOptions {
        relax_steps: 600,
        ..Default::default()
    };
    let e = pack(
        &MixDesign::pa_0_16(),
        &slab,
        StoneModel::Spheres,
        3,
        &o,
        &mut |_| {},
    );
    match e {
        Err(PavementError::TargetTooDense {
            target,
            densest,
            stage,
        }) => {
            println!("target {target}, densest {densest}, stage {stage}");
            assert_eq!(target, 0.02);
            assert_eq!(stage, 10);
            // The last relaxed stage is looser than the target.
            assert!(densest > target && densest < 1.0);
        }
        other => panic!("expected TargetTooDense, got {other:?}"),
    }
}

#[test]
fn a_clump_counts_stones_not_pebbles() {
    let geom = StoneGeometry::new(StoneModel::Clumps { pebbles: 4 }).unwrap();
    let mix = MixDesign::pa_0_16();
    let d = 0.01;
    let t = geom.template(4, d, 1.0).unwrap();
    // The upper stone is the lower one lifted by dz: the pebble pair (p, q) overlaps
    // while dz < −Δz + √((r_p + r_q)² − |Δxy|²); lift to just below the second-largest
    // bound, so at least two pebble pairs touch.
    let mut bounds: Vec<f64> = Vec::new();
    for p in t.pebbles() {
        for q in t.pebbles() {
            let dxy = (q.centre.x - p.centre.x).hypot(q.centre.y - p.centre.y);
            let rr = p.radius + q.radius;
            if dxy < rr {
                bounds.push(p.centre.z - q.centre.z + (rr * rr - dxy * dxy).sqrt());
            }
        }
    }
    bounds.sort_by(|a, b| b.total_cmp(a));
    let dz = bounds[1] - 1e-4;
    let vol = geom.shapes[4].volume * d * d * d;
    let stone = pavement_gen::Stone {
        class: 2,
        shape: 4,
        size: d,
        volume: vol,
    };
    let spec = Specimen {
        mix,
        slab: Slab::paper(),
        model: geom.model,
        seed: 0,
        box_size: [0.05, 0.05, 0.05],
        stones: vec![stone, stone],
        origin: vec![
            Point3::new(0.025, 0.025, 0.01),
            Point3::new(0.025, 0.025, 0.01 + dz),
        ],
        orientation: vec![UnitQuaternion::identity(); 2],
    };
    let mut world = spec
        .world(
            &geom,
            &Default::default(),
            0.0,
            1.0,
            Walls {
                lid: None,
                lid_speed: 0.0,
            },
        )
        .unwrap();
    let params = pavement_gen::pack::run_params(&world, &Default::default(), 0.0, 0.2).unwrap();
    dem_core::step(&params, &mut world).unwrap();
    let pebble_contacts = (0..world.contacts().len())
        .filter(|&k| world.contacts().state(k).overlap > 0.0)
        .count();
    let c = coordination(&world, 2);
    println!("pebble contacts {pebble_contacts}");
    assert!(pebble_contacts >= 2);
    assert_eq!(c.per_stone, vec![1, 1]);
    assert_eq!(c.mean, 1.0);
}

#[test]
fn same_specimen_bits_on_one_and_two_threads() {
    // 9,000+ spheres: above dem-core's parallel split (4,096 bodies per work item,
    // 2,048 contacts per chunk), so two threads really share the work.
    let slab = Slab::new(0.2, 0.2, 0.055, 0.20, 0.25).unwrap();
    // Determinism does not need relaxed overlaps: accept any stage as relaxed.
    let o = PackOptions {
        relax_steps: 200,
        settle_steps: 200,
        overlap_tolerance: 0.49,
        ..Default::default()
    };
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            pack(
                &MixDesign::pa_0_16(),
                &slab,
                StoneModel::Spheres,
                11,
                &o,
                &mut |_| {},
            )
            .unwrap()
        })
    };
    let a = run(1);
    let b = run(2);
    let n = a.specimen.stones.len();
    println!("stones {n}, contacts {}", a.world.contacts().len());
    assert!(n > 8192 && a.world.contacts().len() > 4096);
    for i in 0..n {
        let (p, q) = (a.specimen.origin[i], b.specimen.origin[i]);
        assert!(
            p.coords
                .iter()
                .zip(q.coords.iter())
                .all(|(x, y)| x.to_bits() == y.to_bits()),
            "stone {i}"
        );
    }
    assert_eq!(a.specimen, b.specimen);
}

#[test]
fn spatial_sort_puts_the_stones_in_morton_order_with_their_poses() {
    // Eight stones at the centres of the eight octants of the box, stored in reverse
    // Morton order, each with its own size and rotation: the sort must give the
    // octants in Morton order (x the lowest bit, then y, then z) and carry every
    // stone's size and pose with it.
    let mix = MixDesign::pa_0_16();
    let b = [0.2, 0.1, 0.08];
    let octant = |k: usize| {
        Point3::new(
            b[0] * (0.25 + 0.5 * (k & 1) as f64),
            b[1] * (0.25 + 0.5 * ((k >> 1) & 1) as f64),
            b[2] * (0.25 + 0.5 * ((k >> 2) & 1) as f64),
        )
    };
    let order: Vec<usize> = (0..8).rev().collect();
    let stone = |k: usize| pavement_gen::Stone {
        class: 1,
        shape: (k % 5) as u32,
        size: 0.005 + 1e-4 * k as f64,
        volume: 1e-7 * (1 + k) as f64,
    };
    let rotation = |k: usize| UnitQuaternion::from_euler_angles(0.1 * k as f64, 0.2, 0.0);
    let mut spec = Specimen {
        mix,
        slab: Slab::paper(),
        model: StoneModel::Spheres,
        seed: 0,
        box_size: b,
        stones: order.iter().map(|&k| stone(k)).collect(),
        origin: order.iter().map(|&k| octant(k)).collect(),
        orientation: order.iter().map(|&k| rotation(k)).collect(),
    };
    spec.sort_spatially();
    for k in 0..8 {
        assert_eq!(spec.origin[k], octant(k), "octant {k}");
        assert_eq!(spec.stones[k], stone(k), "stone {k}");
        assert_eq!(spec.orientation[k], rotation(k), "rotation {k}");
    }
    // Sorted once, sorting again changes nothing.
    let again = spec.clone();
    spec.sort_spatially();
    assert_eq!(spec, again);
}
