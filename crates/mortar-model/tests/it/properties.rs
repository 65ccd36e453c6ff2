//! Properties over the whole validity range: monotonicity and finiteness.

use mortar_model::{CoordinationFactor, MortarLaw, PaperLaw};
use proptest::prelude::*;

/// The default validity range of the paper's law, °C (eq. 7; friction module docs).
const T_MIN: f64 = -10.0;
const T_MAX: f64 = 200.0;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn state_is_finite_and_positive_everywhere_valid(t in T_MIN..=T_MAX, nc in 0.0f64..40.0) {
        let s = PaperLaw::paper().state(t, nc).unwrap();
        for (name, v) in [
            ("modulus", s.modulus),
            ("tensile_strength", s.tensile_strength),
            ("critical_strain", s.critical_strain),
            ("effective_strength", s.effective_strength),
            ("friction_angle_t", s.friction_angle_t),
            ("friction_angle", s.friction_angle),
            ("cohesion", s.cohesion),
            ("radius_ratio", s.radius_ratio),
        ] {
            prop_assert!(v.is_finite() && v >= 0.0, "{name} = {v} at T = {t}, n_c = {nc}");
        }
        prop_assert!(s.modulus > 0.0 && s.effective_strength > 0.0);
        prop_assert!(s.friction_angle < std::f64::consts::FRAC_PI_2);
    }

    #[test]
    fn stiffness_and_strengths_fall_with_temperature(
        t1 in T_MIN..T_MAX, dt in 0.01f64..50.0, nc in 0.0f64..12.0
    ) {
        let t2 = (t1 + dt).min(T_MAX);
        prop_assume!(t2 > t1);
        let law = PaperLaw::paper();
        let (a, b) = (law.state(t1, nc).unwrap(), law.state(t2, nc).unwrap());
        prop_assert!(b.modulus < a.modulus);
        prop_assert!(b.tensile_strength < a.tensile_strength);
        prop_assert!(b.critical_strain < a.critical_strain);
        prop_assert!(b.effective_strength < a.effective_strength);
        // eq. (7) with positive coefficients decreases for T_F > 0
        prop_assert!(b.friction_angle_t < a.friction_angle_t);
    }

    #[test]
    fn coordination_factor_never_falls_with_coordination(n1 in 0.0f64..15.0, dn in 0.0f64..5.0) {
        let g = CoordinationFactor::default();
        prop_assert!(g.factor(n1 + dn).unwrap() >= g.factor(n1).unwrap());
    }

    #[test]
    fn friction_and_radius_grow_with_coordination(t in T_MIN..=T_MAX, n1 in 0.0f64..12.0, dn in 0.01f64..3.0) {
        let law = PaperLaw::paper();
        let (a, b) = (law.state(t, n1).unwrap(), law.state(t, n1 + dn).unwrap());
        prop_assert!(b.friction_angle >= a.friction_angle);
        prop_assert!(b.radius_ratio > a.radius_ratio);
    }
}
