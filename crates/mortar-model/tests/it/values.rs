//! The paper's law at 20, 60, 90, 120 and 142 °C (the temperatures of the paper's four
//! cases and their induction-heated surfaces) against numbers computed independently
//! (double precision, outside this crate) and written here.

use mortar_model::{MortarLaw, PaperLaw, StrengthLimit};

/// One row of expected values at a temperature, at n_c = 6 (γ_nc = 0.967).
struct Expected {
    t: f64,
    /// E* = 13 664 MPa·e^(−0.135 T), Pa
    modulus: f64,
    /// ε̄_r = 0.017·e^(−0.018 T)
    critical_strain: f64,
    /// Table 3 as printed: 232.29 MPa·e^(−0.153 T), Pa
    table3_strength: f64,
    /// eq. (7) in degrees
    phi_t_deg: f64,
    /// 0.967·φ_t in degrees
    phi_deg: f64,
}

const EXPECTED: [Expected; 5] = [
    Expected {
        t: 20.0,
        modulus: 918_296_126.075_940_7,
        critical_strain: 0.011_860_497_543_207_53,
        table3_strength: 10_891_542.722_651_13,
        phi_t_deg: 20.906_817_041_522_49,
        phi_deg: 20.216_892_079_152_25,
    },
    Expected {
        t: 60.0,
        modulus: 4_147_558.782_709_628,
        critical_strain: 0.005_773_123_935_963_968,
        table3_strength: 23_944.577_045_344_86,
        phi_t_deg: 20.773_742_142_857_14,
        phi_deg: 20.088_208_652_142_86,
    },
    Expected {
        t: 90.0,
        modulus: 72_260.322_951_688_88,
        critical_strain: 0.003_364_277_884_421_45,
        table3_strength: 243.105_899_551_627,
        phi_t_deg: 20.748_148_421_723_88,
        phi_deg: 20.063_459_523_806_99,
    },
    Expected {
        t: 120.0,
        modulus: 1_258.946_418_035_112,
        critical_strain: 0.001_960_527_057_647_063,
        table3_strength: 2.468_219_767_878_325,
        phi_t_deg: 20.735_426_671_436_01,
        phi_deg: 20.051_157_591_278_62,
    },
    Expected {
        t: 142.0,
        modulus: 64.588_118_775_713_41,
        critical_strain: 0.001_319_447_837_362_897,
        table3_strength: 0.085_221_387_387_898_35,
        phi_t_deg: 20.729_594_171_513_9,
        phi_deg: 20.045_517_563_853_94,
    },
];

/// Relative agreement of two values computed in double precision by different
/// expression orders: a few ulps times the magnitude of the exponent (≤ 20).
const ROUNDING: f64 = 1e-13;
/// Table 3 prints 232.29 for 0.017 × 13 664 = 232.288: a relative 8.6e-6 apart.
const TABLE3_PRINT: f64 = 1e-5;

#[test]
fn paper_law_matches_independent_values() {
    let law = PaperLaw::paper();
    for e in &EXPECTED {
        let s = law.state(e.t, 6.0).unwrap();
        let rel = |a: f64, b: f64| ((a - b) / b).abs();
        assert!(
            rel(s.modulus, e.modulus) < ROUNDING,
            "E* at {} °C: {}",
            e.t,
            s.modulus
        );
        assert!(
            rel(s.critical_strain, e.critical_strain) < ROUNDING,
            "eps_r at {} °C",
            e.t
        );
        assert!(
            rel(s.effective_strength, e.table3_strength) < TABLE3_PRINT,
            "sigma_eff at {} °C: {} vs Table 3 {}",
            e.t,
            s.effective_strength,
            e.table3_strength
        );
        assert!(
            rel(s.friction_angle_t.to_degrees(), e.phi_t_deg) < ROUNDING,
            "phi_t at {} °C",
            e.t
        );
        assert!(
            rel(s.friction_angle_deg(), e.phi_deg) < ROUNDING,
            "phi at {} °C",
            e.t
        );
        // The defaults make eq. (4) coincide with eps_r·E*: the strain limit governs.
        assert_eq!(s.strength_limit, StrengthLimit::Strain);
        // eq. (12) at n_c = 6: zeta = 0.06·sqrt(1.36) = 0.069971422738...
        assert!(rel(s.radius_ratio, 0.069_971_422_738_143_6) < ROUNDING);
    }
}

#[test]
fn modulus_at_60c_is_the_issue_example() {
    // E*(60 °C) = 13664·e^(−8.1) MPa ≈ 4.15 MPa
    let e = PaperLaw::paper().state(60.0, 6.0).unwrap().modulus;
    assert!((e / 1e6 - 4.15).abs() < 0.005, "{e}");
}

#[test]
fn bond_stiffness_per_area_is_modulus_over_length() {
    // eq. (3) at 20 °C, L = 12.5 mm: K = 918.296126 MPa / 0.0125 m = 7.346369e10 Pa/m
    let s = PaperLaw::paper().state(20.0, 6.0).unwrap();
    let k = s.stiffness_per_area(0.0125).unwrap();
    assert!((k / 7.346_369_008_607_526e10 - 1.0).abs() < ROUNDING, "{k}");
}

#[test]
fn cohesion_meets_the_tension_cutoff() {
    // Default cohesion c = σ̄(1 + sin φ)/(2 cos φ); at 20 °C, n_c = 6 (φ = 20.2169°):
    // σ̄ = ε_r·E* = 10 891 448.947 Pa → c = 7 808 715.778 Pa (computed independently).
    let s = PaperLaw::paper().state(20.0, 6.0).unwrap();
    assert!(
        (s.cohesion / 7_808_715.777_854_004 - 1.0).abs() < ROUNDING,
        "{}",
        s.cohesion
    );
    // Mohr–Coulomb's own uniaxial tensile strength 2c·cos φ/(1 + sin φ) is σ̄_c again.
    let phi = s.friction_angle;
    let sigma_t = 2.0 * s.cohesion * phi.cos() / (1.0 + phi.sin());
    assert!((sigma_t / s.effective_strength - 1.0).abs() < ROUNDING);
    // τ_c = c + σ tan φ at 1 MPa compression
    let tau = s.shear_strength(1.0e6).unwrap();
    assert!((tau - (s.cohesion + 1.0e6 * phi.tan())).abs() < 1e-6);
    // Enough tension exhausts the envelope: no negative strength
    assert_eq!(s.shear_strength(-1.0e9).unwrap(), 0.0);
}

#[test]
fn coordination_factor_interpolates_table2() {
    use mortar_model::CoordinationFactor;
    let g = CoordinationFactor::default();
    // (n_c, γ): table points, midpoints (mean of neighbours), and the plateau above 10
    let cases = [
        (0.0, 0.0),
        (1.0, 0.543),
        (2.5, (0.826 + 0.913) / 2.0),
        (6.0, 0.967),
        (9.75, 0.996 + 0.75 * 0.004),
        (10.0, 1.0),
        (25.0, 1.0),
    ];
    for (nc, want) in cases {
        let got = g.factor(nc).unwrap();
        assert!((got - want).abs() < 1e-15, "γ({nc}) = {got}, want {want}");
    }
}

#[test]
fn table2_air_void_data_interpolate() {
    use mortar_model::friction::table2_friction_deg;
    assert!((table2_friction_deg(0.22).unwrap() - 47.5).abs() < 1e-12);
    assert!((table2_friction_deg(0.17).unwrap() - 53.5).abs() < 1e-12);
    // halfway between 20 % (52.7°) and 19 % (53.0°)
    assert!((table2_friction_deg(0.195).unwrap() - 52.85).abs() < 1e-12);
    assert!(table2_friction_deg(0.25).is_err());
}

#[test]
fn stress_limit_governs_when_lower() {
    use mortar_model::{PaperLawParams, TensileStrengthLaw};
    // A mortar with σ_c = 5 MPa·e^(−0.05T): at 20 °C σ_c = 5e6·e^(−1) = 1.839397 MPa,
    // below ε_r·E* = 10.89 MPa, so eq. (5) takes σ_c.
    let params = PaperLawParams {
        tensile_strength: TensileStrengthLaw {
            sigma0: 5.0e6,
            beta_per_c: 0.05,
        },
        ..Default::default()
    };
    let s = PaperLaw::new(params).unwrap().state(20.0, 4.0).unwrap();
    assert_eq!(s.strength_limit, StrengthLimit::Stress);
    assert!((s.effective_strength / 1_839_397.205_857_212 - 1.0).abs() < ROUNDING);
}
