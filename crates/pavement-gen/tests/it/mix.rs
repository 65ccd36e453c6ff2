//! Gradations, mix design, stone budget and the drawn stones, against hand calculations.

use pavement_gen::{Gradation, MixDesign, PavementError, Slab, StoneBudget, draw_stones};

const PA_SIEVES: [f64; 8] = [22.4, 16.0, 11.2, 8.0, 5.6, 2.0, 0.063, 0.0];

#[test]
fn pa_0_16_is_table_1() {
    let g = Gradation::pa_0_16();
    let by_weight = [0.0, 4.0, 21.0, 32.0, 23.0, 5.0, 10.5, 4.5];
    for (a, b) in g.retained_by_weight().iter().zip(by_weight) {
        assert!((a - b).abs() < 1e-12, "{a} vs {b}");
    }
    // The by-weight row of Table 1 gives the same gradation as its cumulative row.
    let w = Gradation::from_retained_by_weight(&PA_SIEVES, &by_weight).unwrap();
    assert_eq!(w, g);
    assert!((g.stone_fraction(2.0).unwrap() - 0.85).abs() < 1e-12);
    let stones = g.stone_classes(2.0).unwrap();
    assert_eq!(stones.len(), 5);
    assert_eq!((stones[0].upper_mm, stones[0].lower_mm), (22.4, 16.0));
    assert_eq!((stones[4].upper_mm, stones[4].lower_mm), (5.6, 2.0));
}

#[test]
fn bad_gradations_are_named() {
    let e =
        Gradation::from_cumulative_retained(&[22.4, 11.2, 16.0, 0.0], &[0.0, 10.0, 50.0, 100.0]);
    assert!(
        matches!(e, Err(PavementError::SievesNotDescending { index: 2, .. })),
        "{e:?}"
    );
    let e = Gradation::from_cumulative_retained(&[22.4, 16.0, 8.0, 0.0], &[0.0, 40.0, 30.0, 100.0]);
    assert!(
        matches!(e, Err(PavementError::NotMonotone { index: 2, .. })),
        "{e:?}"
    );
    let e = Gradation::from_cumulative_retained(&[22.4, 16.0, 8.0, 0.0], &[0.0, 10.0, 30.0, 90.0]);
    assert!(matches!(e, Err(PavementError::NotHundred { .. })), "{e:?}");
    let e = Gradation::from_retained_by_weight(&[22.4, 16.0, 8.0, 0.0], &[0.0, 10.0, 30.0, 50.0]);
    assert!(
        matches!(e, Err(PavementError::NotHundred { sum, .. }) if (sum - 90.0).abs() < 1e-12),
        "{e:?}"
    );
    let e = Gradation::from_retained_by_weight(&[22.4, 16.0, 8.0, 0.0], &[0.0, -10.0, 60.0, 50.0]);
    assert!(
        matches!(e, Err(PavementError::PercentOutOfRange { index: 1, .. })),
        "{e:?}"
    );
    let e = Gradation::from_cumulative_retained(&[22.4, 16.0, 0.0], &[0.0, 100.0]);
    assert!(matches!(e, Err(PavementError::Shape { .. })), "{e:?}");
    let e = Gradation::from_cumulative_retained(&[22.4, 16.0, 0.0], &[5.0, 50.0, 100.0]);
    assert!(
        matches!(
            e,
            Err(PavementError::InvalidParameter {
                field: "gradation.cumulative_retained[0]",
                ..
            })
        ),
        "{e:?}"
    );
    let e = Gradation::pa_0_16().stone_fraction(3.0);
    assert!(
        matches!(
            e,
            Err(PavementError::InvalidParameter {
                field: "cut_size_mm",
                ..
            })
        ),
        "{e:?}"
    );
}

#[test]
fn pa_0_16_volumetrics_by_hand() {
    let v = MixDesign::pa_0_16().volumetrics().unwrap();
    // Per kg of mix: 0.052 kg binder, 0.948 kg aggregate: 85 % stone, 10.5 % sand, 4.5 % filler.
    let vs = 0.948 * 0.85 / 2650.0;
    let vm = 0.052 / 1030.0 + 0.948 * 0.105 / 2650.0 + 0.948 * 0.045 / 2700.0;
    assert!((v.max_density - 1.0 / (vs + vm)).abs() < 1e-9);
    assert!((v.stone_share - vs / (vs + vm)).abs() < 1e-12);
    // The research notes' rounded figures: ρ_max ≈ 2450, bulk at 20 % ≈ 1960, stone ≈ 60 %.
    assert!((v.max_density - 2450.0).abs() < 5.0);
    assert!((v.bulk_density(0.2) - 1960.0).abs() < 5.0);
    assert!((v.stone_volume_fraction(0.2) - 0.596).abs() < 1e-3);
    assert!((v.air_voids(v.stone_volume_fraction(0.2), 1.0) - 0.2).abs() < 1e-12);
    let mut bad = MixDesign::pa_0_16();
    bad.binder_content = 0.5;
    assert!(matches!(
        bad.volumetrics(),
        Err(PavementError::InvalidParameter {
            field: "mix.binder_content",
            ..
        })
    ));
    bad = MixDesign::pa_0_16();
    bad.binder_density = f64::NAN;
    assert!(matches!(
        bad.validate(),
        Err(PavementError::InvalidParameter {
            field: "mix.binder_density",
            ..
        })
    ));
}

#[test]
fn budget_of_the_paper_slab() {
    let mix = MixDesign::pa_0_16();
    let slab = Slab::paper();
    let b = StoneBudget::new(&mix, &slab).unwrap();
    let phi = mix.volumetrics().unwrap().stone_share;
    let expect = 0.5 * 0.5 * 0.08 * 0.8 * phi;
    assert!((b.stone_volume - expect).abs() < 1e-15);
    assert!((b.mortar_volume - 0.5 * 0.5 * 0.08 * 0.8 * (1.0 - phi)).abs() < 1e-15);
    let sum: f64 = b.class_volume.iter().sum();
    assert!((sum - expect).abs() < 1e-15);
    // 21 % of the aggregate in 11.2–16 mm over 85 % stone.
    assert!((b.class_volume[1] - expect * 21.0 / 85.0).abs() < 1e-15);
    assert!((slab.loose_thickness() - 0.08 * 0.8 / 0.75).abs() < 1e-15);
    let e = Slab::new(0.5, 0.5, 0.08, 0.3, 0.2);
    assert!(matches!(
        e,
        Err(PavementError::InvalidParameter {
            field: "slab.initial_air_voids",
            ..
        })
    ));
}

#[test]
fn drawn_stones_fill_each_class_and_repeat_bit_for_bit() {
    let mix = MixDesign::pa_0_16();
    let slab = Slab::new(0.2, 0.2, 0.08, 0.2, 0.25).unwrap();
    let b = StoneBudget::new(&mix, &slab).unwrap();
    let kappa = [0.40, 0.45, 0.30, 0.35, 0.25];
    let s = draw_stones(&b, &kappa, 7).unwrap();
    let again = draw_stones(&b, &kappa, 7).unwrap();
    assert_eq!(s, again);
    assert_ne!(s, draw_stones(&b, &kappa, 8).unwrap());
    let vols = pavement_gen::stones::class_volumes(&s, b.classes.len());
    for (k, c) in b.classes.iter().enumerate() {
        // Each class ends within half of its largest possible stone of the budget.
        let biggest = 0.45 * (c.upper_mm * 1e-3).powi(3);
        assert!(
            (vols[k] - b.class_volume[k]).abs() <= 0.5 * biggest,
            "class {k}"
        );
        for st in s.iter().filter(|st| st.class as usize == k) {
            assert!(st.size >= c.lower_mm * 1e-3 && st.size <= c.upper_mm * 1e-3);
            assert!((st.volume - kappa[st.shape as usize] * st.size.powi(3)).abs() < 1e-18);
        }
    }
    // Sizes: d⁻³ is uniform on [d_hi⁻³, d_lo⁻³], so its mean is the midpoint; the
    // 2–5.6 mm class holds thousands of stones, the standard error of the mean of a
    // uniform variable is (a − b)/√(12 N).
    let small: Vec<f64> = s
        .iter()
        .filter(|st| st.class == 4)
        .map(|st| st.size.powi(-3))
        .collect();
    let (a, bb) = (0.002f64.powi(-3), 0.0056f64.powi(-3));
    let mean = small.iter().sum::<f64>() / small.len() as f64;
    let se = (a - bb) / (12.0 * small.len() as f64).sqrt();
    assert!(small.len() > 2000);
    assert!(
        (mean - 0.5 * (a + bb)).abs() < 4.0 * se,
        "{mean} vs {}",
        0.5 * (a + bb)
    );
    // Shapes are drawn evenly: each of the five within 4 standard errors of N/5.
    let n = s.len() as f64;
    for j in 0..5 {
        let c = s.iter().filter(|st| st.shape == j).count() as f64;
        assert!(
            (c - n / 5.0).abs() < 4.0 * (n * 0.2 * 0.8).sqrt(),
            "shape {j}: {c} of {n}"
        );
    }
}

/// A slab large enough that the largest class (16–22.4 mm) holds ≥ 30 stones: the drawn
/// stones give Table 1 within 1 percentage point per sieve, by mass.
#[test]
fn drawn_gradation_within_one_point_per_sieve() {
    let mix = MixDesign::pa_0_16();
    let slab = Slab::new(0.5, 0.5, 0.08, 0.2, 0.25).unwrap();
    let b = StoneBudget::new(&mix, &slab).unwrap();
    let geom =
        pavement_gen::StoneGeometry::new(pavement_gen::StoneModel::Clumps { pebbles: 1 }).unwrap();
    let s = draw_stones(&b, &geom.volume_factors(), 5).unwrap();
    let counts = pavement_gen::stones::class_counts(&s, b.classes.len());
    assert!(counts[0] >= 30, "{counts:?}");
    let g = pavement_gen::measure::gradation_of(&mix, &s).unwrap();
    let target = &mix.gradation.cumulative_retained()[..g.len()];
    println!("stones {} per class {counts:?}\n{g:?}", s.len());
    for (a, t) in g.iter().zip(target) {
        assert!((a - t).abs() < 1.0, "{g:?} vs {target:?}");
    }
}
