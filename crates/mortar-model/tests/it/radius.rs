//! Eqs. (9)–(12): mortar volume, radius ratio and bond radius.

use mortar_model::radius::{
    equivalent_radius, mortar_volume, radius_ratio_from_volume, reference_radius,
};
use mortar_model::{BondGeometry, BondLengthLaw, Enlargement};
use std::f64::consts::PI;

#[test]
fn volume_and_ratio_are_inverse() {
    // two bonds: R̄ = 5 mm, L = 12 mm and R̄ = 3 mm, L = 8 mm.
    // Σ R̄²L = 25e-6·0.012 + 9e-6·0.008 = 3.72e-7 m³; at ζ = 0.06:
    // V_m = 0.0036·π·3.72e-7 = 4.2071147e-9 m³.
    let bonds = [
        BondGeometry {
            reference_radius: 0.005,
            length: 0.012,
        },
        BondGeometry {
            reference_radius: 0.003,
            length: 0.008,
        },
    ];
    let v = mortar_volume(0.06, &bonds).unwrap();
    assert!((v - 0.0036 * PI * 3.72e-7).abs() < 1e-22);
    let z = radius_ratio_from_volume(v, &bonds).unwrap();
    assert!((z - 0.06).abs() < 1e-15);
    assert!(radius_ratio_from_volume(v, &[]).is_err());
}

#[test]
fn reference_radius_is_the_smaller_equivalent_sphere() {
    // a sphere of radius 4 mm has V = 4/3·π·64e-9 m³
    let v4 = 4.0 / 3.0 * PI * 64e-9;
    let v7 = 4.0 / 3.0 * PI * 343e-9;
    assert!((equivalent_radius(v4).unwrap() - 0.004).abs() < 1e-17);
    assert!((reference_radius(v7, v4).unwrap() - 0.004).abs() < 1e-17);
}

#[test]
fn enlargement_follows_table3() {
    let e = Enlargement::default();
    // eq. (12): ε(n_c = 5) = √1.3 = 1.140175425099138; r_c = ε·0.06·R̄ at R̄ = 5 mm
    assert!((e.multiplier(5.0).unwrap() - 1.140_175_425_099_138).abs() < 1e-15);
    let rc = e.bond_radius(5.0, 0.005).unwrap();
    assert!((rc - 1.140_175_425_099_138 * 0.06 * 0.005).abs() < 1e-18);
    assert!(e.bond_radius(5.0, 0.0).is_err());
}

#[test]
fn eq12_is_the_first_order_form_of_eqs_10_and_11() {
    // L = L0 + b n_c with L0 = 12 mm, b = −0.72 mm per contact gives s = −b/L0 = 0.06,
    // the Table 3 value. At fixed mortar volume ζ²/ζ0² = L0/L exactly; eq. (12)
    // linearises it, so they agree to O((b n_c/L0)²): at n_c = 0.5 the exact ratio is
    // 1/(1 − 0.03) = 1.0309278, eq. (12) gives 1.03; the gap 9.3e-4 ≈ (0.03)² + … .
    let l = BondLengthLaw::new(0.012, -0.00072).unwrap();
    assert!((l.enlargement_slope() - 0.06).abs() < 1e-15);
    let exact = 0.012 / l.length(0.5).unwrap();
    let linear = 1.0 + l.enlargement_slope() * 0.5;
    assert!((exact - 1.030_927_835_051_546).abs() < 1e-12);
    assert!((exact - linear - 9.278_350_515_46e-4).abs() < 1e-12);
    // a length that would turn non-positive is refused
    assert!(l.length(20.0).is_err());
}
