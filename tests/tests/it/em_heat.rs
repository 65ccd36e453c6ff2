//! em-fem and heat-fem together: the Joule heat of a moving planar coil heats an asphalt
//! lift, and the coil current is calibrated to a target surface temperature rise.

use em_fem::{Coil, Drive, EddyProblemBuilder, Formulation, Material, c64, calibrate_current};
use fem_core::{Constant, Embedding, FunctionSpace, Order, ScalarField, StartStop, generate};
use heat_fem::{Boundary, HeatProblem, HeatSolver, Scheme};
use nalgebra::{Point3, Vector3};
use std::collections::BTreeMap;
use std::sync::Arc;

const AIR: u32 = 1;
const LIFT: u32 = 2;
const GO: u32 = 3;
const RET: u32 = 4;

/// The unit-current Joule heat of a go/return pair 5 mm above an 80 mm lift of
/// conductivity `sigma`, 70 kHz, in the coil frame.
fn unit_heat(sigma: f64) -> Arc<dyn ScalarField> {
    let h = 0.005;
    let xs = generate::axis_segments(
        &[-0.4, -0.06, -0.04, 0.04, 0.06, 0.4],
        &[(h, 0.04), (h, h), (h, 0.01), (h, h), (h, 0.04)],
        1.3,
    )
    .unwrap();
    let ys = generate::axis_segments(
        &[-0.4, -0.08, 0.0, 0.005, 0.015, 0.4],
        &[(h, 0.04), (h, 0.01), (h, h), (h, h), (h, 0.04)],
        1.3,
    )
    .unwrap();
    let mut mesh = generate::rectangle_from_axes(&xs, &ys).unwrap();
    mesh.retag_regions(|c, _| {
        if (-0.08..0.0).contains(&c.y) {
            LIFT
        } else if (0.005..0.015).contains(&c.y) && (-0.06..-0.04).contains(&c.x) {
            GO
        } else if (0.005..0.015).contains(&c.y) && (0.04..0.06).contains(&c.x) {
            RET
        } else {
            AIR
        }
    });
    let mut b = EddyProblemBuilder::new(Formulation::Planar)
        .frequency(70e3)
        .material(AIR, Material::air())
        .material(LIFT, Material::new(sigma, 1.0).unwrap())
        .coil(
            Coil::new(
                "coil",
                &[(GO, 1.0), (RET, -1.0)],
                1.0,
                Drive::Current(c64::new(1.0, 0.0)),
            )
            .unwrap(),
        );
    for tag in [
        generate::XMIN,
        generate::XMAX,
        generate::YMIN,
        generate::YMAX,
    ] {
        b = b.dirichlet(tag, c64::new(0.0, 0.0));
    }
    let s = b.build(Arc::new(mesh)).unwrap().solve().unwrap();
    Arc::new(s.joule_heat(Embedding::Identity).unwrap())
}

/// The lift heated for 2 s by `q` (coil frame) moving from x = −0.05 m at 0.05 m/s, from
/// 60 °C, with convection and radiation on the surface: the final temperature field and
/// its maximum rise.
fn heat(q: Arc<dyn ScalarField>) -> Result<(Vec<f64>, f64), heat_fem::HeatError> {
    let mesh = generate::rectangle(
        [-0.2, -0.08],
        [0.2, 0.0],
        [80, 16],
        Some(generate::Grading {
            axis: 1,
            toward_max: true,
            ratio: 4.0,
        }),
    )
    .unwrap();
    let space = Arc::new(FunctionSpace::new(Arc::new(mesh), Order::P1));
    let path = StartStop::new(
        Point3::new(-0.05, 0.0, 0.0),
        Vector3::new(0.05, 0.0, 0.0),
        0.0,
        2.0,
    )
    .unwrap();
    let source = Arc::new(fem_core::Moving::along(q, path));
    let surface = Boundary::Surface {
        tag: generate::YMAX,
        h: 10.0,
        air: 20.0,
        emissivity: 0.95,
        sky: 10.0,
    };
    let problem = HeatProblem::new(
        space,
        BTreeMap::from([(1, heat_fem::Material::pavecool_dense_graded())]),
        vec![surface],
    )?
    .with_source(source, 0.05)?;
    let mut s = HeatSolver::new(problem, Scheme::BackwardEuler, &Constant(60.0), 0.0)?;
    for _ in 0..20 {
        s.step(0.1)?;
    }
    let t = s.temperature().to_vec();
    let rise = t.iter().fold(f64::NEG_INFINITY, |m, &v| m.max(v)) - 60.0;
    Ok((t, rise))
}

#[test]
fn calibrated_current_reaches_the_target_rise_and_the_temperatures_do_not_depend_on_sigma() {
    let target = 30.0;
    let cal = |sigma: f64| {
        calibrate_current(unit_heat(sigma), 1.0, target, 1e-6, 12, |q| {
            heat(q).map(|r| r.1)
        })
        .unwrap()
    };
    let c1 = cal(1.0);
    let c01 = cal(0.1);
    // radiation makes the problem nonlinear: the secant needs more than the linear guess
    assert!((c1.rise - target).abs() <= 1e-6 * target, "{c1:?}");
    assert!(c1.evaluations > 2, "{c1:?}");
    // thin regime (δ ≈ 1.9 m at σ = 1 S/m, 70 kHz, against an 80 mm lift): the heat is
    // proportional to σ, so the calibrated current scales as 1/√σ …
    let ratio = c01.current / c1.current;
    assert!(
        (ratio - 10f64.sqrt()).abs() < 1e-3 * 10f64.sqrt(),
        "ratio {ratio}"
    );
    // … and the calibrated temperature fields agree (to the calibration tolerance and the
    // O((L/δ)²) = 2e-3 change of the field's shape between σ = 1 and 0.1 S/m)
    let (t1, _) = heat(em_fem::scaled_heat(unit_heat(1.0), c1.scale)).unwrap();
    let (t01, _) = heat(em_fem::scaled_heat(unit_heat(0.1), c01.scale)).unwrap();
    let dmax = t1
        .iter()
        .zip(&t01)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(dmax < 0.01 * target, "max temperature difference {dmax} K");
}
