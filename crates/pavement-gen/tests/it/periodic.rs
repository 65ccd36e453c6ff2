//! A slab periodic across its width: packing without side walls, and air voids that
//! count the stones straddling a side whole.

use pavement_gen::measure::{Region, air_voids_exact, air_voids_voxel};
use pavement_gen::pack::run_params;
use pavement_gen::{MixDesign, PackOptions, Packed, Sides, Slab, StoneModel, Walls, pack};

fn periodic_spheres() -> Packed {
    let slab = Slab::new(0.06, 0.06, 0.05, 0.20, 0.25)
        .unwrap()
        .with_sides(Sides::Periodic);
    pack(
        &MixDesign::pa_0_16(),
        &slab,
        StoneModel::Spheres,
        3,
        &PackOptions::default(),
        &mut |_| {},
    )
    .unwrap()
}

#[test]
fn a_periodic_slab_packs_across_its_width_and_its_straddling_stones_count_whole() {
    let p = periodic_spheres();
    let s = &p.specimen;
    let [l, w, h] = s.box_size;
    let period = p.world.periodic().y().expect("periodic in y");
    assert_eq!((period.lo(), period.hi()), (0.0, w));
    assert!(p.world.periodic().x().is_none());
    // Floor, the two ends and the lid: no side walls.
    assert_eq!(p.world.walls().len(), 4);
    let mut straddling = 0;
    for (st, o) in s.stones.iter().zip(&s.origin) {
        let r = 0.5 * st.size;
        // Wrapped into the period; inside the ends and between floor and lid up to the
        // wall overlap (1 % of R, as the walled packing's test).
        assert!((0.0..w).contains(&o.y), "stone at {o:?}");
        for (x, top) in [(o.x, l), (o.z, h)] {
            assert!(x > 0.99 * r && x < top - 0.99 * r, "stone at {o:?}, r {r}");
        }
        if o.y < r || o.y > w - r {
            straddling += 1;
        }
    }
    // Stones of 2–22 mm over a 6 cm period: many cross a side (68 of 763 here, most
    // stones being small); with none the voxel check below would not test the images.
    assert!(
        straddling * 20 > s.stones.len(),
        "{straddling} of {}",
        s.stones.len()
    );
    // The box holds the solids of the initial air voids whatever the sides: 0.5 point,
    // the walled packing's acceptance.
    let r = Region::whole(s);
    let exact = air_voids_exact(s, &p.world, &r).unwrap();
    assert!(
        (exact.air_voids - 0.25).abs() < 0.005,
        "{}",
        exact.air_voids
    );
    // The voxel count takes each straddling stone's image across the period: without
    // it those stones lose the part beyond the side, several points of air voids. At
    // 0.25 mm the walled specimens' count is within 0.1 point of the closed form
    // (`voxel_air_voids_converge_to_the_exact_value_for_spheres`).
    let voxel = air_voids_voxel(s, &p.geometry, &r, 2.5e-4).unwrap();
    // The sides travel with the specimen file (a walled specimen's header has no
    // `sides` key, so its bytes are those of the files before periodic slabs).
    let back = pavement_gen::io::from_bytes(&pavement_gen::io::to_bytes(s).unwrap()).unwrap();
    assert_eq!(back.slab.sides, Sides::Periodic);
    assert_eq!(&back, s);
    assert!(
        (voxel.air_voids - exact.air_voids).abs() < 1e-3,
        "voxel {} exact {}",
        voxel.air_voids,
        exact.air_voids
    );
}

#[test]
fn the_lenses_of_a_periodic_slab_do_not_depend_on_where_the_period_is_cut() {
    // The same packing shifted by half the period along y is the same lane: its lenses
    // (pairs touching across the side included, through the nearest image) and air
    // voids must agree to rounding.
    let p = periodic_spheres();
    let s = &p.specimen;
    let w = s.box_size[1];
    let mut shifted = s.clone();
    for o in &mut shifted.origin {
        o.y = (o.y + 0.5 * w) % w;
    }
    let measure = |spec: &pavement_gen::Specimen| {
        let dem = PackOptions::default().dem;
        let walls = Walls {
            lid: Some(spec.box_size[2]),
            lid_speed: 0.0,
        };
        let mut world = spec.world(&p.geometry, &dem, 0.5, 1.0, walls).unwrap();
        let params = run_params(&world, &dem, 9.81, 0.5).unwrap();
        dem_core::evaluate(&params, &mut world).unwrap();
        let touching_across = (0..world.contacts().len())
            .filter(|&k| world.contacts().state(k).overlap > 0.0)
            .filter(|&k| {
                let (i, j) = world.contacts().pair(k);
                let b = world.bodies();
                (b.position(j).y - b.position(i).y).abs() > 0.5 * w
            })
            .count();
        (
            air_voids_exact(spec, &world, &Region::whole(spec)).unwrap(),
            touching_across,
        )
    };
    let (a, across_a) = measure(s);
    let (b, across_b) = measure(&shifted);
    // Both cuts have touching pairs across the side, and different ones.
    assert!(across_a > 0 && across_b > 0, "{across_a} {across_b}");
    assert!(a.overlap_volume > 0.0);
    // Sums over the same lenses in another order: relative rounding of 1e-12.
    let rel = (a.overlap_volume - b.overlap_volume).abs() / a.overlap_volume;
    assert!(
        rel < 1e-9,
        "lenses {} against {}",
        a.overlap_volume,
        b.overlap_volume
    );
    assert!((a.air_voids - b.air_voids).abs() < 1e-12);
}
