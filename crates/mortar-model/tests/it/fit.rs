//! Eq. (1): the least-squares fit against data with known answers.

use mortar_model::{AirVoidLaw, MortarError};

#[test]
fn exact_line_is_recovered_with_unit_r_squared() {
    let law = AirVoidLaw::PAPER_CORRECTED;
    let pairs: Vec<(f64, f64)> = [2.0, 2.5, 3.0, 3.5, 4.0]
        .iter()
        .map(|&nc| (nc, law.air_voids(nc).unwrap()))
        .collect();
    let fit = AirVoidLaw::fit(&pairs).unwrap();
    // exact data: recovered to round-off of sums of five O(1) terms
    assert!((fit.law.n0 - 0.28765).abs() < 1e-14);
    assert!((fit.law.a + 0.028706).abs() < 1e-14);
    assert!((fit.r_squared - 1.0).abs() < 1e-12);
    assert_eq!(fit.points, 5);
}

#[test]
fn noisy_data_match_a_hand_computed_regression() {
    // x = 1, 2, 3, 4; y = 0.30, 0.26, 0.25, 0.20. By hand: x̄ = 2.5, ȳ = 0.2525,
    // Sxx = 5, Sxy = (−1.5)(0.0475) + (−0.5)(0.0075) + (0.5)(−0.0025) + (1.5)(−0.0525)
    //     = −0.155, so A = −0.031, n0 = 0.2525 + 0.031·2.5 = 0.33;
    // Syy = 0.0475² + 0.0075² + 0.0025² + 0.0525² = 0.005075,
    // SSres = Syy − A·Sxy = 0.005075 − 0.004805 = 0.00027,
    // R² = 1 − 0.00027/0.005075 = 0.9467980295566502.
    let fit = AirVoidLaw::fit(&[(1.0, 0.30), (2.0, 0.26), (3.0, 0.25), (4.0, 0.20)]).unwrap();
    assert!((fit.law.a + 0.031).abs() < 1e-15);
    assert!((fit.law.n0 - 0.33).abs() < 1e-15);
    assert!((fit.r_squared - 0.946_798_029_556_650_2).abs() < 1e-12);
}

#[test]
fn degenerate_data_are_refused() {
    assert!(matches!(
        AirVoidLaw::fit(&[(3.0, 0.2)]),
        Err(MortarError::Fit { .. })
    ));
    assert!(matches!(
        AirVoidLaw::fit(&[(3.0, 0.2), (3.0, 0.21)]),
        Err(MortarError::Fit { .. })
    ));
    assert!(matches!(
        AirVoidLaw::fit(&[(3.0, 0.2), (f64::NAN, 0.21)]),
        Err(MortarError::Fit { .. })
    ));
}

#[test]
fn printed_and_corrected_readings_differ_as_documented() {
    // 20 % voids: printed Table 3 needs n̄_c = (20 + 2.8706)/28.765 = 0.79508;
    // the corrected reading needs (28.765 − 20)/2.8706 = 3.05337.
    let p = AirVoidLaw::TABLE3_AS_PRINTED
        .coordination_for(0.20)
        .unwrap();
    let c = AirVoidLaw::PAPER_CORRECTED.coordination_for(0.20).unwrap();
    assert!((p - 0.795_084_303_841_474).abs() < 1e-12, "{p}");
    assert!((c - 3.053_368_633_735_108).abs() < 1e-12, "{c}");
}
