//! Unit tests of validation, limits and identities (the verification against closed forms
//! is in the workspace's `tests` crate, cases `em-…`).

use crate::*;
use fem_core::{Mesh, Order, generate};
use nalgebra::Point3;
use std::sync::Arc;

const AIR: u32 = 1;
const PLATE: u32 = 2;
const GO: u32 = 3;
const RET: u32 = 4;

fn one() -> Drive {
    Drive::Current(c64::new(1.0, 0.0))
}

/// A go/return pair of 20 × 10 mm conductors 5 mm above a 40 mm plate, in a 0.4 × 0.3 m
/// box of air; grid lines on every interface.
fn pair_mesh(h: f64) -> Arc<Mesh> {
    let xs = generate::axis_segments(
        &[-0.2, -0.06, -0.04, 0.04, 0.06, 0.2],
        &[(h, 4.0 * h), (h, h), (h, 2.0 * h), (h, h), (h, 4.0 * h)],
        1.3,
    )
    .unwrap();
    let ys = generate::axis_segments(
        &[-0.15, -0.04, 0.0, 0.005, 0.015, 0.15],
        &[(h, 4.0 * h), (h, h), (h, h), (h, h), (h, 4.0 * h)],
        1.3,
    )
    .unwrap();
    let mut m = generate::rectangle_from_axes(&xs, &ys).unwrap();
    m.retag_regions(|c, _| {
        if (-0.04..0.0).contains(&c.y) {
            PLATE
        } else if (0.005..0.015).contains(&c.y) && (-0.06..-0.04).contains(&c.x) {
            GO
        } else if (0.005..0.015).contains(&c.y) && (0.04..0.06).contains(&c.x) {
            RET
        } else {
            AIR
        }
    });
    Arc::new(m)
}

fn pair_builder(sigma: f64, f: f64) -> EddyProblemBuilder {
    pair_driven(sigma, f, one())
}

fn pair_driven(sigma: f64, f: f64, drive: Drive) -> EddyProblemBuilder {
    let mut b = EddyProblemBuilder::new(Formulation::Planar)
        .frequency(f)
        .material(AIR, Material::air())
        .material(PLATE, Material::new(sigma, 1.0).unwrap())
        .coil(Coil::new("pair", &[(GO, 1.0), (RET, -1.0)], 1.0, drive).unwrap());
    for tag in [
        generate::XMIN,
        generate::XMAX,
        generate::YMIN,
        generate::YMAX,
    ] {
        b = b.dirichlet(tag, c64::new(0.0, 0.0));
    }
    b
}

#[test]
fn bad_input_gets_named_errors() {
    let mesh = pair_mesh(0.01);
    let e = Material::new(-1.0, 1.0).unwrap_err();
    assert!(
        matches!(e, EmError::InvalidMaterial { field: "sigma", .. }),
        "{e}"
    );
    let e = pair_builder(1.0, 0.0).build(mesh.clone()).unwrap_err();
    assert!(
        matches!(
            e,
            EmError::InvalidParameter {
                field: "frequency",
                ..
            }
        ),
        "{e}"
    );
    let e = EddyProblemBuilder::new(Formulation::Planar)
        .material(AIR, Material::air())
        .build(mesh.clone())
        .unwrap_err();
    assert!(e.to_string().contains("frequency"), "{e}");
    let e = pair_builder(1.0, 50.0)
        .coil(Coil::new("ghost", &[(9, 1.0)], 1.0, one()).unwrap())
        .build(mesh.clone())
        .unwrap_err();
    assert_eq!(
        e,
        EmError::MissingCoilRegion {
            coil: "ghost".into(),
            region: 9
        }
    );
    let e = pair_builder(1.0, 50.0)
        .material(77, Material::air())
        .build(mesh.clone())
        .unwrap_err();
    assert_eq!(e, EmError::UnknownRegion { region: 77 });
    let e = EddyProblemBuilder::new(Formulation::Planar)
        .frequency(50.0)
        .material(AIR, Material::air())
        .dirichlet(generate::XMIN, c64::new(0.0, 0.0))
        .build(mesh.clone())
        .unwrap_err();
    assert_eq!(e, EmError::MissingMaterial { region: PLATE });
    let e = pair_builder(1.0, 50.0)
        .dirichlet(42, c64::new(0.0, 0.0))
        .build(mesh.clone())
        .unwrap_err();
    assert_eq!(e, EmError::UnknownBoundary { tag: 42 });
    let e = EddyProblemBuilder::new(Formulation::Planar)
        .frequency(50.0)
        .material(AIR, Material::air())
        .material(PLATE, Material::air())
        .material(GO, Material::air())
        .material(RET, Material::air())
        .build(mesh.clone())
        .unwrap_err();
    assert!(matches!(e, EmError::NoDirichlet { .. }), "{e}");
    // the same region in two coils
    let e = pair_builder(1.0, 50.0)
        .coil(Coil::new("twin", &[(GO, 1.0)], 1.0, one()).unwrap())
        .build(mesh.clone())
        .unwrap_err();
    assert!(
        e.to_string().contains("also a section of coil `pair`"),
        "{e}"
    );
    // a 3D mesh, and an axisymmetric mesh reaching x < 0
    let cube = Arc::new(generate::cuboid([0.0; 3], [1.0; 3], [1, 1, 1], None).unwrap());
    let e = pair_builder(1.0, 50.0).build(cube).unwrap_err();
    assert!(matches!(e, EmError::Formulation { .. }), "{e}");
    let e = EddyProblemBuilder::new(Formulation::Axisymmetric)
        .frequency(50.0)
        .material(AIR, Material::air())
        .material(PLATE, Material::new(1.0, 1.0).unwrap())
        .coil(Coil::new("pair", &[(GO, 1.0), (RET, -1.0)], 1.0, one()).unwrap())
        .build(mesh)
        .unwrap_err();
    assert!(matches!(e, EmError::NegativeRadius { .. }), "{e}");
}

#[test]
fn a_mesh_without_conductor_gives_zero_heat_not_nan() {
    let mesh = pair_mesh(0.01);
    let sol = pair_builder(0.0, 70e3)
        .build(mesh)
        .unwrap()
        .solve()
        .unwrap();
    assert!(sol.joule_density().iter().all(|&q| q == 0.0));
    assert_eq!(sol.total_power(), 0.0);
    let z = sol.impedance(0);
    assert_eq!(z.resistance, 0.0);
    assert!(z.inductance > 0.0 && z.inductance.is_finite());
    let q = sol.joule_heat(fem_core::Embedding::Identity).unwrap();
    use fem_core::ScalarField;
    assert_eq!(q.value(&Point3::new(0.0, -0.01, 0.0), 0.0), 0.0);
}

#[test]
fn small_conductivity_tends_to_the_magnetostatic_limit() {
    // q/σ → ½ω²|A₀|² with A₀ the σ = 0 (magnetostatic) potential; the relative deviation
    // is O(ωμ₀σL²) = 2π·50·4πe-7·1e-3·0.1² ≈ 4e-9
    let mesh = pair_mesh(0.01);
    let f = 50.0;
    let w = 2.0 * std::f64::consts::PI * f;
    let s0 = pair_builder(0.0, f)
        .build(mesh.clone())
        .unwrap()
        .solve()
        .unwrap();
    let sigma = 1e-3;
    let s1 = pair_builder(sigma, f)
        .build(mesh.clone())
        .unwrap()
        .solve()
        .unwrap();
    let a0 = s0.potential();
    let a1 = s1.potential();
    let amax = a0.iter().map(|v| v.norm()).fold(0.0, f64::max);
    let dmax = a0
        .iter()
        .zip(a1)
        .map(|(x, y)| (x - y).norm())
        .fold(0.0, f64::max);
    assert!(dmax < 1e-7 * amax, "{dmax} vs {amax}");
    // P/σ against ½ω²∫_plate |A₀|², integrated here with the element's own rule
    let p0 = fem_core::assembly::integrate(s0.space(), 4, |cv, q| {
        if cv.region != PLATE {
            return 0.0;
        }
        let n = cv.n;
        let mut v = c64::new(0.0, 0.0);
        for i in 0..n {
            v += a0[cv.dofs[i]] * cv.phi[q * n + i];
        }
        0.5 * w * w * v.norm_sqr()
    })
    .unwrap();
    let ratio = s1.total_power() / sigma / p0;
    assert!((ratio - 1.0).abs() < 1e-6, "ratio {ratio}");
}

#[test]
fn poynting_reciprocity_and_voltage_drive_agree() {
    let mesh = pair_mesh(0.005);
    // two coils: the pair split into its go and return conductors
    let go = Coil::new("go", &[(GO, 1.0)], 1.0, Drive::Current(c64::new(3.0, 0.0))).unwrap();
    let ret = Coil::new(
        "ret",
        &[(RET, 1.0)],
        1.0,
        Drive::Current(c64::new(-3.0, 0.0)),
    )
    .unwrap();
    let mut split = EddyProblemBuilder::new(Formulation::Planar)
        .frequency(1e3)
        .material(AIR, Material::air())
        .material(PLATE, Material::new(1e6, 1.0).unwrap())
        .coil(go)
        .coil(ret);
    for tag in [
        generate::XMIN,
        generate::XMAX,
        generate::YMIN,
        generate::YMAX,
    ] {
        split = split.dirichlet(tag, c64::new(0.0, 0.0));
    }
    let s = split.build(mesh.clone()).unwrap().solve().unwrap();
    // reciprocity of the complex-symmetric system: Z_12 = Z_21
    let (z12, z21) = (s.impedance_matrix(0, 1), s.impedance_matrix(1, 0));
    assert!((z12 - z21).norm() < 1e-10 * z12.norm(), "{z12} {z21}");
    // Poynting: ½ Re(Σ V_k I_k*) = Joule power
    let i = s.currents();
    let mut sp = c64::new(0.0, 0.0);
    for k in 0..2 {
        for l in 0..2 {
            sp += s.impedance_matrix(k, l) * i[l] * i[k].conj();
        }
    }
    let p = s.total_power();
    assert!(p > 0.0);
    assert!((0.5 * sp.re - p).abs() < 1e-9 * p, "{} vs {p}", 0.5 * sp.re);
    // the series pair at 3 A is the same field: its impedance is Z11 − Z12 − Z21 + Z22
    let pair = pair_driven(1e6, 1e3, Drive::Current(c64::new(3.0, 0.0)))
        .build(mesh.clone())
        .unwrap()
        .solve()
        .unwrap();
    let zs = s.impedance_matrix(0, 0) - z12 - z21 + s.impedance_matrix(1, 1);
    assert!((pair.impedance(0).z - zs).norm() < 1e-9 * zs.norm());
    assert!((pair.total_power() - p).abs() < 1e-9 * p);
    // voltage drive at V = Z·3 A gives back 3 A
    let v = pair.impedance(0).z * 3.0;
    let sv = pair_driven(1e6, 1e3, Drive::Voltage(v))
        .build(mesh)
        .unwrap()
        .solve()
        .unwrap();
    assert!((sv.currents()[0] - c64::new(3.0, 0.0)).norm() < 1e-9);
    assert!((sv.total_power() - p).abs() < 1e-8 * p);
}

#[test]
fn a_skin_depth_far_below_the_elements_warns_by_name_and_stays_finite() {
    // δ = 0.1 mm (steel-like σ = 5e6, μ_r = 100, 50 kHz) under 10 mm elements: 100×
    let mesh = pair_mesh(0.01);
    let mut b = EddyProblemBuilder::new(Formulation::Planar)
        .frequency(50e3)
        .material(AIR, Material::air())
        .material(PLATE, Material::new(5e6, 100.0).unwrap())
        .coil(Coil::new("pair", &[(GO, 1.0), (RET, -1.0)], 1.0, one()).unwrap());
    for tag in [
        generate::XMIN,
        generate::XMAX,
        generate::YMIN,
        generate::YMAX,
    ] {
        b = b.dirichlet(tag, c64::new(0.0, 0.0));
    }
    let p = b.build(mesh).unwrap();
    let w = p.warnings();
    assert_eq!(w.len(), 1);
    match &w[0] {
        EmWarning::SkinDepthUnresolved {
            region,
            skin_depth,
            element_size,
        } => {
            assert_eq!(*region, PLATE);
            assert!((skin_depth - 1.007e-4).abs() < 1e-6, "{skin_depth}");
            assert!(element_size / skin_depth > 90.0);
        }
        #[allow(unreachable_patterns)]
        other => panic!("unexpected warning {other}"),
    }
    assert!(
        w[0].to_string()
            .contains("skin depth unresolved in region 2")
    );
    let s = p.solve().unwrap();
    assert!(s.total_power().is_finite() && s.total_power() > 0.0);
    assert_eq!(s.warnings().len(), 1);
}

#[test]
fn p1_extrapolated_and_p2_converge_to_the_same_pair_inductance() {
    let l = |h: f64, o: Order| {
        pair_builder(0.0, 50.0)
            .order(o)
            .build(pair_mesh(h))
            .unwrap()
            .solve()
            .unwrap()
            .impedance(0)
            .inductance
    };
    let p1: Vec<f64> = [0.005, 0.0025, 0.00125]
        .iter()
        .map(|&h| l(h, Order::P1))
        .collect();
    let p2 = l(0.0025, Order::P2);
    // For a current drive the Galerkin solution minimises ½∫ν|∇A|² − ∫JA, whose minimum
    // is −½LI²: the discrete L is a lower bound, growing with refinement, at an observed
    // rate r per halving (corner singularities of the conductors lower it from 4);
    // Richardson's extrapolation with that rate meets P2 within 0.1 % (measured 0.01 %)
    assert!(p1[0] < p1[1] && p1[1] < p1[2] && p1[2] < p2);
    let r = (p1[1] - p1[0]) / (p1[2] - p1[1]);
    assert!(r > 2.5, "observed P1 rate {r}");
    let extrapolated = p1[2] + (p1[2] - p1[1]) / (r - 1.0);
    assert!((extrapolated - p2).abs() < 1e-3 * p2, "{extrapolated} {p2}");
}
