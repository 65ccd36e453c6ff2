//! Inputs and coefficients outside the documented ranges are refused with named errors,
//! never answered with inf or NaN.

use mortar_model::friction::HOPKINS_POLE_C;
use mortar_model::{
    HopkinsFriction, MortarError, MortarLaw, PaperLaw, PaperLawParams, TemperatureRange,
};

#[test]
fn temperatures_outside_the_range_are_refused() {
    let law = PaperLaw::paper();
    // the pole of eq. (7), beyond both ends, and the stability extremes −30 / 250 °C
    for t in [
        HOPKINS_POLE_C,
        -17.0,
        -10.001,
        200.001,
        -30.0,
        250.0,
        -273.15,
    ] {
        match law.state(t, 6.0) {
            Err(MortarError::TemperatureOutOfRange {
                temperature_c,
                min_c,
                max_c,
                ..
            }) => {
                assert_eq!(temperature_c, t);
                assert_eq!((min_c, max_c), (-10.0, 200.0));
            }
            other => panic!("T = {t}: expected a refusal, got {other:?}"),
        }
    }
    // both ends are inside (closed interval)
    assert!(law.state(-10.0, 6.0).is_ok());
    assert!(law.state(200.0, 6.0).is_ok());
}

#[test]
fn non_finite_inputs_are_refused() {
    let law = PaperLaw::paper();
    for t in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        assert!(law.state(t, 6.0).is_err(), "T = {t}");
    }
    for nc in [f64::NAN, f64::INFINITY, -1.0, -1e-300] {
        let err = law.state(20.0, nc).unwrap_err();
        assert!(
            matches!(
                err,
                MortarError::InvalidInput {
                    name: "coordination",
                    ..
                }
            ),
            "n_c = {nc}: {err}"
        );
    }
    let s = law.state(20.0, 6.0).unwrap();
    for l in [0.0, -0.01, f64::NAN] {
        assert!(s.stiffness_per_area(l).is_err(), "L = {l}");
    }
}

#[test]
fn a_range_reaching_the_pole_is_refused_at_construction() {
    let params = PaperLawParams {
        friction: HopkinsFriction {
            valid: TemperatureRange {
                min_c: -20.0,
                max_c: 100.0,
            },
            ..Default::default()
        },
        ..Default::default()
    };
    let err = PaperLaw::new(params).unwrap_err();
    assert!(
        matches!(err, MortarError::InvalidParameter { field: "friction.valid.min_c", value, .. } if value == -20.0),
        "{err}"
    );
    // the message names field and value
    assert!(err.to_string().contains("friction.valid.min_c"));
    assert!(err.to_string().contains("-20"));
}

#[test]
fn bad_coefficients_are_named() {
    let mut p = PaperLawParams::default();
    p.modulus.e0 = 0.0;
    assert!(matches!(
        PaperLaw::new(p),
        Err(MortarError::InvalidParameter {
            field: "modulus.e0",
            ..
        })
    ));
    let mut p = PaperLawParams::default();
    p.coordination_factor.table[4] = 1.5;
    assert!(matches!(
        PaperLaw::new(p),
        Err(MortarError::InvalidParameter {
            field: "coordination_factor.table[4]",
            ..
        })
    ));
    let mut p = PaperLawParams::default();
    p.radius.s = -0.1;
    assert!(matches!(
        PaperLaw::new(p),
        Err(MortarError::InvalidParameter {
            field: "radius.s",
            ..
        })
    ));
    let mut p = PaperLawParams::default();
    p.critical_strain.decay_per_c = f64::NAN;
    assert!(matches!(
        PaperLaw::new(p),
        Err(MortarError::InvalidParameter {
            field: "critical_strain.decay_per_c",
            ..
        })
    ));
}
