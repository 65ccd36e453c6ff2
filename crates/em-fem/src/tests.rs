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

// ---- 3D ------------------------------------------------------------------------------

const SLAB: u32 = 2;
const COIL: u32 = 3;

/// A quarter model (x, y ≥ 0; the planes x = 0 and y = 0 are symmetry planes with
/// n × A = 0, as every other face) of a rectangular frame coil (opening 80 × 120 mm,
/// bars 20 mm wide, 10 mm tall, 10 mm above) over a 40 mm slab; `h` the finest spacing.
fn frame_mesh(h: f64) -> Arc<Mesh> {
    let g = 1.5;
    let xs = generate::axis_segments(
        &[0.0, 0.04, 0.06, 0.15, 0.3],
        &[(h, h), (h, h), (h, 2.0 * h), (2.0 * h, 8.0 * h)],
        g,
    )
    .unwrap();
    let ys = generate::axis_segments(
        &[0.0, 0.06, 0.08, 0.15, 0.3],
        &[(h, h), (h, h), (h, 2.0 * h), (2.0 * h, 8.0 * h)],
        g,
    )
    .unwrap();
    let zs = generate::axis_segments(
        &[-0.2, -0.04, 0.0, 0.01, 0.02, 0.2],
        &[(8.0 * h, h), (h, h), (h, h), (h, h), (h, 8.0 * h)],
        g,
    )
    .unwrap();
    let mut m = generate::cuboid_from_axes(&xs, &ys, &zs).unwrap();
    m.retag_regions(|c, _| {
        let in_frame = c.x < 0.06 && c.y < 0.08 && (c.x > 0.04 || c.y > 0.06);
        if (-0.04..0.0).contains(&c.z) && c.x < 0.15 && c.y < 0.15 {
            SLAB
        } else if (0.01..0.02).contains(&c.z) && in_frame {
            COIL
        } else {
            AIR
        }
    });
    Arc::new(m)
}

fn frame_path() -> CoilPath {
    CoilPath::Rectangular {
        center: Point3::origin(),
        half_x: 0.04,
        half_y: 0.06,
        width: 0.02,
        z1: 0.01,
        z2: 0.02,
    }
}

fn frame_builder(sigma: f64, f: f64) -> EddyProblemBuilder {
    path_builder(sigma, f, frame_path())
}

fn path_builder(sigma: f64, f: f64, path: CoilPath) -> EddyProblemBuilder {
    let coil = Coil::new("frame", &[(COIL, 1.0)], 1.0, one())
        .unwrap()
        .with_path(path)
        .unwrap();
    let mut b = EddyProblemBuilder::new(Formulation::ThreeD)
        .frequency(f)
        .material(AIR, Material::air())
        .material(SLAB, Material::new(sigma, 1.0).unwrap())
        .coil(coil);
    for tag in 1..=6 {
        b = b.dirichlet(tag, c64::new(0.0, 0.0));
    }
    b
}

#[test]
fn three_d_poynting_holds_and_the_source_is_divergence_free() {
    let p = frame_builder(1.0e4, 70e3).build(frame_mesh(0.02)).unwrap();
    // the projected source is divergence-free to round-off
    assert!(
        p.source_divergence()[0].1 < 1e-12,
        "{:?}",
        p.source_divergence()
    );
    let s = p.solve().unwrap();
    let z = s.impedance(0);
    let power = s.total_power();
    assert!(power > 0.0 && z.inductance > 0.0);
    // ½ Re Z |I|² = ∫ q (exact for the discrete solution, see three_d): round-off only
    assert!(
        (0.5 * z.resistance - power).abs() < 1e-9 * power,
        "{} vs {power}",
        0.5 * z.resistance
    );
    assert!((s.region_power(SLAB) - power).abs() < 1e-12 * power);
    assert!(s.joule_density().iter().all(|q| q.is_finite() && *q >= 0.0));
    // B from the VTK-ready cell vectors; the file is written
    assert_eq!(s.b_vectors().len(), p.space().mesh().n_cells());
    let dir = std::env::temp_dir();
    let (ascii, binary) = (
        dir.join("em-fem-3d-test.vtu"),
        dir.join("em-fem-3d-test-b64.vtu"),
    );
    s.write_vtk(&ascii).unwrap();
    s.write_vtk_encoded(&binary, crate::VtuEncoding::Base64)
        .unwrap();
    // the same arrays, inline binary: the header names its 8-byte counts, and the file is
    // smaller (17 significant digits per f64 in ASCII against 10.7 base64 characters)
    let (a, b) = (
        std::fs::read_to_string(&ascii).unwrap(),
        std::fs::read_to_string(&binary).unwrap(),
    );
    assert!(b.contains("header_type=\"UInt64\"") && !b.contains("format=\"ascii\""));
    assert_eq!(
        a.matches("<DataArray").count(),
        b.matches("<DataArray").count()
    );
    assert!(b.len() < a.len(), "{} vs {}", b.len(), a.len());
}

#[test]
fn three_d_curl_does_not_depend_on_the_gauge_regularisation() {
    // an azimuthal current in the rectangular frame region: it leaks through the frame's
    // walls, so the raw source is far from divergence-free and the projection matters
    let mesh = frame_mesh(0.02);
    let circ = CoilPath::Circular {
        center: Point3::origin(),
        r1: 0.04,
        r2: 0.1,
        z1: 0.01,
        z2: 0.02,
    };
    let build = |eps: f64| {
        path_builder(1.0e4, 70e3, circ)
            .regularisation(eps)
            .build(mesh.clone())
            .unwrap()
    };
    let p1 = build(1e-6);
    let (raw, projected) = p1.source_divergence()[0];
    assert!(
        raw > 1e-2 && projected < 1e-12,
        "divergence {raw:.3e} → {projected:.3e}"
    );
    let (s1, s2) = (p1.solve().unwrap(), build(1e-4).solve().unwrap());
    let (b1, b2) = (s1.b_vectors(), s2.b_vectors());
    let vol = s1.cell_volumes();
    let (mut num, mut den) = (0.0, 0.0);
    for c in 0..b1.len() {
        for r in 0..3 {
            num += vol[c] * (b1[c][r] - b2[c][r]).norm_sqr();
            den += vol[c] * b1[c][r].norm_sqr();
        }
    }
    let rel = (num / den).sqrt();
    // the regularisation perturbs the curl equation by ε(ν₀/ℓ²)∫A·v against ν/h²: a
    // relative change of order ε(h/ℓ)² ≈ 1e-4·(0.01/0.5)² = 4e-8 at ε = 1e-4; 1e-6 bounds
    // it with margin and is far below the discretisation error (percent)
    assert!(rel < 1e-6, "relative L2 change of B: {rel:.3e}");
    let (p1, p2) = (s1.total_power(), s2.total_power());
    assert!((p1 - p2).abs() < 1e-6 * p1, "power {p1} vs {p2}");
}

#[test]
fn three_d_magnetostatic_limit_and_a_mesh_with_no_conductor() {
    let mesh = frame_mesh(0.02);
    let run = |sigma: f64| {
        frame_builder(sigma, 70e3)
            .build(mesh.clone())
            .unwrap()
            .solve()
            .unwrap()
    };
    let s0 = run(0.0);
    // no conductor: zero heat everywhere, exactly, and finite impedance
    assert_eq!(s0.total_power(), 0.0);
    assert!(s0.joule_density().iter().all(|&q| q == 0.0));
    assert!(
        s0.impedance(0).inductance.is_finite()
            && s0.impedance(0).resistance.abs() < 1e-12 * s0.impedance(0).z.norm()
    );
    // σ → 0: P/σ tends to ½ω²∫|A₀|² (the thin regime) and L to the air inductance; the
    // first correction is of relative order ωμ₀σL² ≈ 4.4e5·1.26e-6·1e-2·0.04² ≈ 1e-5
    let (sa, sb) = (run(1e-2), run(1e-1));
    let (ka, kb) = (sa.total_power() / 1e-2, sb.total_power() / 1e-1);
    assert!((ka - kb).abs() < 1e-4 * ka, "P/σ: {ka} vs {kb}");
    let l0 = s0.impedance(0).inductance;
    assert!((sa.impedance(0).inductance - l0).abs() < 1e-6 * l0);
    // and the limit is the field of the coil alone: P/σ = ½ω²∫_slab|A₀|², A₀ of σ = 0
    let w = 2.0 * std::f64::consts::PI * 70e3;
    let a0 = s0.a_vectors();
    let regions = mesh.regions();
    // centroid values: a one-point rule, first order in h; the limit agrees to 5 %
    let k0: f64 = (0..a0.len())
        .filter(|&c| regions[c] == SLAB)
        .map(|c| {
            0.5 * w * w * s0.cell_volumes()[c] * a0[c].iter().map(|x| x.norm_sqr()).sum::<f64>()
        })
        .sum();
    assert!((ka - k0).abs() < 0.05 * k0, "P/σ {ka} vs ½ω²∫|A0|² {k0}");
}

#[test]
fn three_d_bad_input_gets_named_errors() {
    let tets = frame_mesh(0.02);
    let tris = pair_mesh(0.02);
    let e = frame_builder(1.0, 70e3).build(tris.clone()).unwrap_err();
    assert!(matches!(e, EmError::Formulation { .. }), "{e}");
    let e = pair_builder(1.0, 70e3).build(tets.clone()).unwrap_err();
    assert!(matches!(e, EmError::Formulation { .. }), "{e}");
    // a 3D coil without a path; a 2D coil with one
    let e = EddyProblemBuilder::new(Formulation::ThreeD)
        .frequency(70e3)
        .material(AIR, Material::air())
        .material(SLAB, Material::air())
        .coil(Coil::new("bare", &[(COIL, 1.0)], 1.0, one()).unwrap())
        .dirichlet(1, c64::new(0.0, 0.0))
        .build(tets.clone())
        .unwrap_err();
    assert!(
        e.to_string()
            .contains("coil `bare`: a 3D coil needs a winding path"),
        "{e}"
    );
    let e = pair_builder(1.0, 70e3)
        .coil(
            Coil::new("x", &[(AIR, 1.0)], 1.0, one())
                .unwrap()
                .with_path(frame_path())
                .unwrap(),
        )
        .build(tris)
        .unwrap_err();
    assert!(e.to_string().contains("coil `x`"), "{e}");
    let e = frame_builder(1.0, 70e3)
        .dirichlet(2, c64::new(1.0, 0.0))
        .build(tets.clone())
        .unwrap_err();
    assert!(
        matches!(
            e,
            EmError::InvalidParameter {
                field: "dirichlet value",
                ..
            }
        ),
        "{e}"
    );
    let e = frame_builder(1.0, 70e3)
        .regularisation(-1.0)
        .build(tets.clone())
        .unwrap_err();
    assert!(
        matches!(
            e,
            EmError::InvalidParameter {
                field: "regularisation",
                ..
            }
        ),
        "{e}"
    );
    let e = frame_builder(1.0, 70e3)
        .dirichlet(99, c64::new(0.0, 0.0))
        .build(tets.clone())
        .unwrap_err();
    assert!(matches!(e, EmError::UnknownBoundary { tag: 99 }), "{e}");
    let e = frame_builder(1.0, 0.0).build(tets.clone()).unwrap_err();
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
    let e = frame_builder(1.0, 70e3)
        .material(77, Material::air())
        .build(tets)
        .unwrap_err();
    assert!(matches!(e, EmError::UnknownRegion { region: 77 }), "{e}");
}

#[test]
fn three_d_iterative_and_direct_solves_agree() {
    // the slab's skin depth at 70 kHz and σ = 1e4 S/m is 19 mm, about the slab's
    // thickness: both the curl–curl and the eddy-current terms matter
    let mesh = frame_mesh(0.015);
    let p = frame_builder(1.0e4, 70e3).build(mesh).unwrap();
    let direct = p.solve_with(EmSolver::direct()).unwrap();
    assert!(direct.iterations().is_empty());
    for cycle in [
        fem_core::hiptmair_xu::Cycle::Multiplicative,
        fem_core::hiptmair_xu::Cycle::Additive,
    ] {
        let it = p
            .solve_with(EmSolver::Iterative {
                rtol: 1e-10,
                max_iter: 500,
                cycle,
            })
            .unwrap();
        let n = it.iterations()[0];
        // measured 80 (multiplicative) and 348 (additive) on this graded mesh with a
        // conductivity contrast of 10⁹ between slab and air gauge; 1.5× margin
        let limit = match cycle {
            fem_core::hiptmair_xu::Cycle::Multiplicative => 120,
            _ => 520,
        };
        assert!(n > 0 && n < limit, "{cycle:?}: {n} iterations");
        // a relative residual of 1e-10 against a condition number below 10⁶ on the
        // divergence-free part: the potential to 1e-4, the quadratic power and
        // impedance to 1e-6
        let (a, b) = (it.potential(), direct.potential());
        let num: f64 = a.iter().zip(b).map(|(x, y)| (x - y).norm_sqr()).sum();
        let den: f64 = b.iter().map(|y| y.norm_sqr()).sum();
        assert!(
            (num / den).sqrt() < 1e-4,
            "{cycle:?}: potential {:e}",
            (num / den).sqrt()
        );
        let (pi, pd) = (it.total_power(), direct.total_power());
        assert!((pi - pd).abs() < 1e-6 * pd, "{cycle:?}: power {pi} vs {pd}");
        let (zi, zd) = (it.impedance(0).z, direct.impedance(0).z);
        assert!(
            (zi - zd).norm() < 1e-6 * zd.norm(),
            "{cycle:?}: Z {zi} vs {zd}"
        );
    }
}

#[test]
fn solver_choices_are_validated_and_an_oversized_factor_is_refused_by_name() {
    let p = frame_builder(1.0e4, 70e3).build(frame_mesh(0.02)).unwrap();
    let estimated = solver::estimated_factor_bytes(&p.k).unwrap();
    // the factor holds at least the matrix's lower triangle twice (L and U): a lower
    // bound that any correct estimate exceeds
    assert!(estimated >= p.k.nnz() as f64 * 24.0, "{estimated}");
    match p.solve_with(EmSolver::Direct {
        memory_budget: 0.5 * estimated,
    }) {
        Err(EmError::FactorTooLarge {
            unknowns,
            estimated_bytes,
            budget_bytes,
        }) => {
            assert_eq!(unknowns, p.n_dofs());
            assert_eq!(estimated_bytes, estimated);
            assert_eq!(budget_bytes, 0.5 * estimated);
        }
        other => panic!("expected FactorTooLarge, got {other:?}"),
    }
    // at the estimate itself the solve proceeds
    assert!(
        p.solve_with(EmSolver::Direct {
            memory_budget: estimated
        })
        .is_ok()
    );
    let e = p
        .solve_with(EmSolver::Direct {
            memory_budget: f64::NAN,
        })
        .unwrap_err();
    assert!(
        matches!(
            e,
            EmError::InvalidParameter {
                field: "memory_budget",
                ..
            }
        ),
        "{e}"
    );
    // iterative: 2D refused, zero regularisation refused, a bad tolerance named
    let e = pair_builder(1.0, 70e3)
        .build(pair_mesh(0.02))
        .unwrap()
        .solve_with(EmSolver::iterative())
        .unwrap_err();
    assert!(
        matches!(
            e,
            EmError::InvalidParameter {
                field: "solver",
                ..
            }
        ),
        "{e}"
    );
    let e = frame_builder(1.0e4, 70e3)
        .regularisation(0.0)
        .build(frame_mesh(0.02))
        .unwrap()
        .solve_with(EmSolver::iterative())
        .unwrap_err();
    assert!(
        matches!(
            e,
            EmError::InvalidParameter {
                field: "regularisation",
                ..
            }
        ),
        "{e}"
    );
    let e = p
        .solve_with(EmSolver::Iterative {
            rtol: 2.0,
            max_iter: 10,
            cycle: Default::default(),
        })
        .unwrap_err();
    assert!(
        matches!(
            e,
            EmError::Fem(fem_core::FemError::InvalidParameter { field: "rtol", .. })
        ),
        "{e}"
    );
    // too few iterations: the limit is reported with the residual reached
    let e = p
        .solve_with(EmSolver::Iterative {
            rtol: 1e-12,
            max_iter: 2,
            cycle: Default::default(),
        })
        .unwrap_err();
    assert!(
        matches!(
            e,
            EmError::Fem(fem_core::FemError::NotConverged { iterations: 2, .. })
        ),
        "{e}"
    );
}

#[test]
fn three_d_iterative_solve_has_the_same_bits_on_one_and_two_threads() {
    // 0.012 m spacing: over 16,384 edges, four of the 4,096-entry chunks of the
    // reductions, so the parallel sums and products really split
    let p = frame_builder(1.0e4, 70e3).build(frame_mesh(0.012)).unwrap();
    assert!(p.n_dofs() > 4 * 4096, "{}", p.n_dofs());
    let run = |t: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(t)
            .build()
            .unwrap()
            .install(|| p.solve_with(EmSolver::iterative()).unwrap())
    };
    let (a, b) = (run(1), run(2));
    assert_eq!(a.iterations(), b.iterations());
    assert!(
        a.potential()
            .iter()
            .zip(b.potential())
            .all(|(x, y)| x.re.to_bits() == y.re.to_bits() && x.im.to_bits() == y.im.to_bits())
    );
}

#[test]
fn two_d_ldlt_agrees_with_the_lu_and_budgets_by_its_own_size() {
    // the pair over its plate: the LDLᵀ of the real-equivalent form against the LU
    let p = pair_builder(3.5e7, 5e3).build(pair_mesh(2e-3)).unwrap();
    let ldlt = p.solve_with(EmSolver::direct()).unwrap();
    let lu = p.solve_with(EmSolver::lu()).unwrap();
    let (zl, zu) = (ldlt.impedance(0).z, lu.impedance(0).z);
    // two direct solves of the same system, each with a relative residual under 1e-10:
    // the power and impedance (quadratic and linear in the potential) agree to 1e-9
    assert!((zl - zu).norm() < 1e-9 * zu.norm(), "{zl} vs {zu}");
    let (pl, pu) = (ldlt.total_power(), lu.total_power());
    assert!((pl - pu).abs() < 1e-9 * pu, "{pl} vs {pu}");
    // the budget check uses the LDLᵀ's own size in 2D, and the LU's estimate for the LU
    let est = p.estimated_factor_bytes().unwrap();
    let lu_est = solver::estimated_factor_bytes(&p.k).unwrap();
    for (solver, bytes) in [
        (
            EmSolver::Direct {
                memory_budget: 0.5 * est,
            },
            est,
        ),
        (
            EmSolver::Lu {
                memory_budget: 0.5 * lu_est,
            },
            lu_est,
        ),
    ] {
        match p.solve_with(solver) {
            Err(EmError::FactorTooLarge {
                estimated_bytes, ..
            }) => assert_eq!(estimated_bytes, bytes),
            other => panic!("expected FactorTooLarge, got {other:?}"),
        }
    }
}

// ---- unmeshed windings ---------------------------------------------------------------

/// A box of uniform cubes of side `h` around the origin, air everywhere, with a slab of
/// σ = 1e4 S/m below z = −0.04 (region `SLAB`); every face gets n × A = 0.
fn winding_box(h: f64) -> Arc<Mesh> {
    let n = |a: f64, b: f64| ((b - a) / h).round() as usize;
    let mut m = generate::cuboid(
        [-0.15, -0.15, -0.1],
        [0.15, 0.15, 0.125],
        [n(-0.15, 0.15), n(-0.15, 0.15), n(-0.1, 0.125)],
        None,
    )
    .unwrap();
    m.retag_regions(|c, _| if c.z < -0.04 { SLAB } else { AIR });
    Arc::new(m)
}

fn winding_builder(path: CoilPath) -> Result<EddyProblemBuilder> {
    let coil = Coil::unmeshed("w", path, 1.0, one())?;
    let mut b = EddyProblemBuilder::new(Formulation::ThreeD)
        .frequency(1e3)
        .material(AIR, Material::air())
        .material(SLAB, Material::new(1.0e4, 1.0).unwrap())
        .coil(coil);
    for tag in 1..=6 {
        b = b.dirichlet(tag, c64::new(0.0, 0.0));
    }
    Ok(b)
}

fn racetrack() -> CoilPath {
    // walls and ends off the grid planes of `winding_box`, so the subdivided rule works
    CoilPath::Racetrack {
        center: Point3::new(0.01, -0.005, 0.0),
        half_x: 0.05,
        half_y: 0.03,
        radius: 0.02,
        width: 0.015,
        z1: 0.003,
        z2: 0.021,
    }
}

/// `½ ∫ (x × J)_z dV` per ampere-turn (m²: the winding's magnetic moment per A, the
/// enclosed area of a thin loop), in closed form: with `t` the path's direction,
/// `S = w·(z2 − z1)` and the plan integral `P = ∫ (x × t)_z dA`, `M = P/(2w)`.
/// Racetrack (straight half-lengths `a = half_x − r`, `b = half_y − r`): the bars give
/// `2a((h_y + w)² − h_y²) + 2b((h_x + w)² − h_x²)`, each quarter-annulus corner
/// `(a + b)((r + w)² − r²)/2 + (π/2)((r + w)³ − r³)/3`; a circle `2π(r₂³ − r₁³)/3`.
fn moment(path: &CoilPath) -> f64 {
    use std::f64::consts::PI;
    match *path {
        CoilPath::Racetrack {
            half_x,
            half_y,
            radius: r,
            width: w,
            ..
        } => {
            let (a, b) = (half_x - r, half_y - r);
            let bars = 2.0 * a * ((half_y + w).powi(2) - half_y.powi(2))
                + 2.0 * b * ((half_x + w).powi(2) - half_x.powi(2));
            let corner = (a + b) * ((r + w).powi(2) - r * r) / 2.0
                + PI / 2.0 * ((r + w).powi(3) - r.powi(3)) / 3.0;
            (bars + 4.0 * corner) / (2.0 * w)
        }
        CoilPath::Rectangular {
            half_x: a,
            half_y: b,
            width: w,
            ..
        } => {
            // the bars span the opening's sides; each corner square is split by the
            // mitre into a horizontal (t = ∓x̂, (x × t)_z = |y|) and a vertical half
            let bars = 2.0 * a * ((b + w).powi(2) - b * b) + 2.0 * b * ((a + w).powi(2) - a * a);
            let corner = w * w / 2.0 * (a + b) + 2.0 * w.powi(3) / 3.0;
            (bars + 4.0 * corner) / (2.0 * w)
        }
        CoilPath::Circular { r1, r2, .. } => {
            2.0 * PI * (r2.powi(3) - r1.powi(3)) / 3.0 / (2.0 * (r2 - r1))
        }
    }
}

#[test]
fn an_unmeshed_winding_has_the_moment_and_volume_of_its_path() {
    // The lowest-order edge element reproduces v = ½ ẑ × (x − c) exactly, so the
    // interpolant's DOFs against the load give ∫ J·v = ½ ∫ (x × J)_z, the moment: the
    // closed form above, up to the subdivided rule's error on the cells the walls cut.
    // The projection keeps it (v is divergence-free and φ vanishes on the box), and
    // leaves a discretely divergence-free load.
    let mesh = winding_box(0.0125);
    let circle = CoilPath::Circular {
        center: Point3::new(-0.012, 0.007, 0.0),
        r1: 0.031,
        r2: 0.052,
        z1: 0.004,
        z2: 0.017,
    };
    let frame = CoilPath::Rectangular {
        center: Point3::new(0.004, -0.009, 0.0),
        half_x: 0.043,
        half_y: 0.027,
        width: 0.016,
        z1: 0.002,
        z2: 0.019,
    };
    for path in [racetrack(), circle, frame] {
        let p = winding_builder(path).unwrap().build(mesh.clone()).unwrap();
        assert!(p.warnings().is_empty(), "{:?}", p.warnings());
        let edge = p.edge_space().unwrap();
        let c = match path {
            CoilPath::Racetrack { center, .. }
            | CoilPath::Circular { center, .. }
            | CoilPath::Rectangular { center, .. } => center,
        };
        let v = edge.interpolate(|x| nalgebra::Vector3::new(-(x.y - c.y), x.x - c.x, 0.0) * 0.5);
        let m: f64 = v.iter().zip(&p.rhs[0]).map(|(a, b)| a * b).sum();
        let exact = moment(&path);
        // the adaptive rule resolves plane walls exactly and the rims (where two walls
        // meet) and curved walls to second order in the leaves' size h/32; 1e-3 still
        // fails a winding with one wall moved by 1 % of its width (about 5e-3 of the
        // volume) or a frame with rounded outer corners (4 % of its volume)
        let tol = 1e-3;
        assert!(
            (m - exact).abs() < tol * exact,
            "{path:?}: moment {m} vs {exact}"
        );
        assert!(
            p.source_divergence()[0].1 < 1e-12,
            "{:?}",
            p.source_divergence()
        );
    }
}

#[test]
fn an_unmeshed_winding_is_refused_in_a_conductor_and_outside_the_mesh() {
    let mesh = winding_box(0.0125);
    let at = |z1: f64, cx: f64| CoilPath::Circular {
        center: Point3::new(cx, 0.0, 0.0),
        r1: 0.02,
        r2: 0.04,
        z1,
        z2: z1 + 0.01,
    };
    // reaching into the slab (z < −0.04)
    let e = winding_builder(at(-0.045, 0.0))
        .unwrap()
        .build(mesh.clone())
        .unwrap_err();
    assert!(e.to_string().contains("conducts"), "{e}");
    // wholly outside the box
    let e = winding_builder(at(0.0, 0.5))
        .unwrap()
        .build(mesh.clone())
        .unwrap_err();
    assert!(e.to_string().contains("outside the mesh"), "{e}");
    // centred on the face x = 0.15: half of it is in the mesh, and the warning says so
    let p = winding_builder(at(0.0, 0.15))
        .unwrap()
        .build(mesh.clone())
        .unwrap();
    match p.warnings() {
        [EmWarning::WindingOutsideMesh { coil, fraction }] => {
            assert_eq!(coil, "w");
            // the same rule, held to the same 1e-3 as a whole winding (see above)
            assert!((fraction - 0.5).abs() < 1e-3, "{fraction}");
        }
        w => panic!("expected one WindingOutsideMesh warning, got {w:?}"),
    }
    // 2D has no winding paths
    let e = EddyProblemBuilder::new(Formulation::Planar)
        .frequency(1e3)
        .material(AIR, Material::air())
        .coil(Coil::unmeshed("w", at(0.0, 0.0), 1.0, one()).unwrap())
        .dirichlet(1, c64::new(0.0, 0.0))
        .build(pair_mesh(0.02))
        .unwrap_err();
    assert!(e.to_string().contains("3D"), "{e}");
}

#[test]
fn the_racetrack_current_is_continuous_tangential_and_inside_its_walls() {
    let p = racetrack();
    let (cx, cy) = (0.01, -0.005);
    let (hx, hy, r, w) = (0.05, 0.03, 0.02, 0.015);
    let (a, b) = (hx - r, hy - r);
    // mid-height of the winding (0.003–0.021): the arcs are nearer than its ends
    let z = 0.012;
    // across the joins of bars and corners the direction is continuous
    for (u, v) in [(a, hy + w / 2.0), (hx + w / 2.0, b), (-a, -hy - w / 2.0)] {
        let (u, v): (f64, f64) = (u, v);
        let e = 1e-9;
        let before = p.direction(&Point3::new(cx + u - e * u.signum(), cy + v, z));
        let after = p.direction(&Point3::new(cx + u + e * u.signum(), cy + v, z));
        assert!((before - after).norm() < 1e-6, "join at ({u}, {v})");
    }
    // in a corner it is azimuthal about the corner's centre: tangential to both arcs
    for k in 0..=8 {
        let th = std::f64::consts::FRAC_PI_2 * k as f64 / 8.0;
        let e = 1e-9;
        for (rho, inside) in [
            (r - e, false),
            (r + e, true),
            (r + w / 2.0, true),
            (r + w - e, true),
            (r + w + e, false),
        ] {
            let x = Point3::new(cx + a + rho * th.cos(), cy + b + rho * th.sin(), z);
            let n = nalgebra::Vector3::new(th.cos(), th.sin(), 0.0);
            let t = p.direction(&x);
            assert!(t.dot(&n).abs() < 1e-12 && (t.norm() - 1.0).abs() < 1e-12);
            assert_eq!(p.contains(&x), inside, "rho = {rho} at {th} rad");
            // the distance to the nearer arc
            let d = (r - rho).max(rho - r - w);
            assert!((p.signed_distance(&x) - d).abs() < 1e-12, "rho = {rho}");
        }
    }
    // counter-clockwise from +z: +x along the bottom bar, +y along the right bar
    assert_eq!(p.direction(&Point3::new(cx, cy - hy - w / 2.0, z)).x, 1.0);
    assert_eq!(p.direction(&Point3::new(cx + hx + w / 2.0, cy, z)).y, 1.0);
    // the signed distance: −w/2 mid-bar, the height above the top, the gap to the
    // opening's wall, and 1-Lipschitz along a line through the winding
    let mid = Point3::new(cx, cy + hy + w / 2.0, z);
    assert!((p.signed_distance(&mid) + w / 2.0).abs() < 1e-12);
    assert!((p.signed_distance(&Point3::new(cx, cy + hy + w / 2.0, 0.031)) - 0.01).abs() < 1e-12);
    assert!((p.signed_distance(&Point3::new(cx, cy, z)) - hy).abs() < 1e-12);
    let line = |s: f64| Point3::new(cx - 0.1 + 0.2 * s, cy - 0.07 + 0.13 * s, 0.0 + 0.03 * s);
    let ds = 1e-3;
    for k in 0..1000 {
        let (x, y) = (line(k as f64 * ds), line((k + 1) as f64 * ds));
        let (fx, fy) = (p.signed_distance(&x), p.signed_distance(&y));
        assert!(
            (fx - fy).abs() <= (x - y).norm() * (1.0 + 1e-12),
            "at step {k}"
        );
        assert_eq!(fx <= 0.0, p.contains(&x), "at step {k}");
    }
}
