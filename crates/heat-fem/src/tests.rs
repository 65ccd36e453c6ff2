//! Tests at the extremes: consistent-mass undershoot, Crank–Nicolson ringing, Péclet
//! numbers of 10⁵, conductivity varying tenfold; and the 1D column against the FE model.

use crate::*;
use fem_core::{Constant, FnField, FunctionSpace, Order, generate};
use nalgebra::Point3;
use std::collections::BTreeMap;
use std::sync::Arc;

fn strip(n: usize, len: f64, order: Order) -> Arc<FunctionSpace> {
    let mesh =
        Arc::new(generate::rectangle([0.0, 0.0], [len, len / n as f64], [n, 1], None).unwrap());
    Arc::new(FunctionSpace::new(mesh, order))
}

fn mats(k: f64, rho: f64, c: f64) -> BTreeMap<u32, Material> {
    BTreeMap::from([(1, Material::new(k, rho, c).unwrap())])
}

fn column(mass: MassKind, scheme: Scheme) -> Column {
    // 20 elements of h = 5 mm, α = 1e-6: the monotonicity bound is h²/(6α) = 4.17 s
    let layer = Layer {
        thickness: 0.1,
        material: Material::new(2.0, 2000.0, 1000.0).unwrap(),
        elements: 20,
    };
    let top = Boundary::Dirichlet {
        tag: 0,
        temperature: 100.0,
    };
    Column::new(&[layer], Some(top), None, mass, scheme, 0.0).unwrap()
}

#[test]
fn consistent_mass_undershoots_below_the_bound_and_lumped_never() {
    let min_after = |mass, dt| {
        let mut c = column(mass, Scheme::BackwardEuler);
        c.step(dt).unwrap();
        c.temperature()
            .iter()
            .cloned()
            .fold(f64::INFINITY, f64::min)
    };
    let bound = 0.005f64.powi(2) / (6.0 * 1e-6);
    // below the bound: negative temperatures (undershoot) from a 0 °C start
    assert!(min_after(MassKind::Consistent, 0.25 * bound) < -1e-3);
    // at and above it: an M-matrix, no undershoot
    assert!(min_after(MassKind::Consistent, bound * 1.0001) >= -1e-12);
    assert!(min_after(MassKind::Consistent, 4.0 * bound) >= -1e-12);
    // lumped: monotone for any step
    assert!(min_after(MassKind::Lumped, 1e-3 * bound) >= -1e-12);
    // the FE solver shows the same undershoot with consistent mass on a 2D strip
    let space = strip(20, 0.1, Order::P1);
    let bc = vec![Boundary::Dirichlet {
        tag: generate::XMIN,
        temperature: 100.0,
    }];
    let p = HeatProblem::new(space, mats(2.0, 2000.0, 1000.0), bc).unwrap();
    for (mass, negative) in [(MassKind::Consistent, true), (MassKind::Lumped, false)] {
        let mut s = HeatSolver::new(
            p.clone().with_mass(mass).unwrap(),
            Scheme::BackwardEuler,
            &Constant(0.0),
            0.0,
        )
        .unwrap();
        s.step(0.25 * bound).unwrap();
        let min = s
            .temperature()
            .iter()
            .cloned()
            .fold(f64::INFINITY, f64::min);
        assert_eq!(min < -1e-3, negative, "{mass:?}: min {min}");
    }
}

#[test]
fn crank_nicolson_rings_far_above_the_diffusive_time_and_the_damped_start_removes_it() {
    // surface jumps to 100 °C; Δt = 400 h²/α: plain CN oscillates (values outside
    // [0, 100], the maximum principle of the exact solution), 4 BE start steps do not
    let overshoot = |scheme| {
        let mut c = column(MassKind::Lumped, scheme);
        let dt = 400.0 * 0.005f64.powi(2) / 1e-6;
        let mut worst: f64 = 0.0;
        for _ in 0..10 {
            c.step(dt).unwrap();
            for &t in c.temperature() {
                worst = worst.max(-t).max(t - 100.0);
            }
        }
        worst
    };
    let plain = overshoot(Scheme::CrankNicolson { damped_steps: 0 });
    let damped = overshoot(Scheme::CrankNicolson { damped_steps: 4 });
    let bdf2 = overshoot(Scheme::Bdf2);
    // measured: plain 88 K, damped 0.09 K, BDF2 3.3 K. Plain CN's stiff modes are
    // multiplied by ≈ −1 each step; after 4 BE steps only mid-frequency modes remain
    // (z = λΔt ≈ 2–10, factor (1 − z/2)/(1 + z/2) of modulus < 1): a residue below 0.5 %
    // of the 100 K jump. BDF2 is L-stable but not monotone: a small, decaying ring.
    assert!(plain > 10.0, "plain CN overshoot {plain} K");
    assert!(damped < 0.5, "damped CN overshoot {damped} K");
    assert!(bdf2 < plain / 10.0, "BDF2 overshoot {bdf2} K");
}

#[test]
fn source_at_peclet_1e5_warns_when_a_step_jumps_an_element_and_stays_finite() {
    // asphalt α = 1e-6 m²/s, v = 1 m/s, L = 0.1 m: Pe = vL/α = 1e5; h = 2.5 mm
    let mesh = Arc::new(generate::rectangle([0.0, 0.0], [0.1, 0.02], [40, 8], None).unwrap());
    let space = Arc::new(FunctionSpace::new(mesh, Order::P1));
    let src = Arc::new(fem_core::Moving::new(
        FnField(|p: &Point3<f64>, _t: f64| {
            1e8 * (-(p.x * p.x + (p.y - 0.02).powi(2)) / 1e-5).exp()
        }),
        nalgebra::Vector3::new(1.0, 0.0, 0.0),
        Point3::new(0.0, 0.0, 0.0),
    ));
    let bc = vec![Boundary::convection(generate::YMAX, 19.0, 20.0)];
    let p = HeatProblem::new(space, mats(2.0, 2000.0, 1000.0), bc)
        .unwrap()
        .with_source(src, 1.0)
        .unwrap();
    let mut s = HeatSolver::new(p.clone(), Scheme::BackwardEuler, &Constant(20.0), 0.0).unwrap();
    let info = s.step(0.01).unwrap(); // 10 mm per step > 2.5 mm
    assert_eq!(info.warnings.len(), 1, "{:?}", info.warnings);
    assert!(info.warnings[0].contains("more than the smallest element"));
    let mut s = HeatSolver::new(p, Scheme::BackwardEuler, &Constant(20.0), 0.0).unwrap();
    for _ in 0..50 {
        let info = s.step(1e-3).unwrap(); // 1 mm per step: resolved
        assert!(info.warnings.is_empty());
    }
    // lumped backward Euler is monotone: heating only, no value below the start
    let t = s.temperature();
    assert!(t.iter().all(|v| v.is_finite() && *v >= 20.0 - 1e-9));
    assert!(t.iter().cloned().fold(0.0, f64::max) > 20.1);
}

#[test]
fn conductivity_varying_tenfold_matches_the_kirchhoff_solution() {
    // k(T) = 0.5 + 0.045·T on [0, 100] °C (0.5 → 5 W/(m·K)); steady, T(0) = 0, T(1) = 100.
    // Kirchhoff: Φ(T) = ∫₀ᵀ k = 0.5T + 0.0225T² is linear in x: Φ(T(x)) = Φ(100)·x.
    let exact = |x: f64| (-0.5 + (0.25 + 4.0 * 0.0225 * 275.0 * x).sqrt()) / (2.0 * 0.0225);
    let bc = || {
        vec![
            Boundary::Dirichlet {
                tag: generate::XMIN,
                temperature: 0.0,
            },
            Boundary::Dirichlet {
                tag: generate::XMAX,
                temperature: 100.0,
            },
        ]
    };
    let m = Material {
        density: 1.0,
        heat_capacity: 1.0,
        conductivity: Conductivity::Table(vec![(0.0, 0.5), (100.0, 5.0)]),
        capacity: None,
    };
    let solve = |n| {
        let space = strip(n, 1.0, Order::P2);
        let p = HeatProblem::new(space.clone(), BTreeMap::from([(1, m.clone())]), bc())
            .unwrap()
            .with_picard(1e-10, 100)
            .unwrap();
        assert!(!p.is_linear());
        let t = p.solve_steady(0.0, 50.0).unwrap();
        let e = space
            .dof_points()
            .iter()
            .zip(&t)
            .fold(0.0f64, |a, (pt, v)| a.max((v - exact(pt.x)).abs()));
        (p, t, e)
    };
    let (_, _, e40) = solve(40);
    let (p, t, e80) = solve(80);
    // measured 0.056 K and 0.014 K: the profile ~ √(x + 0.0101) is steep near x = 0, so P2
    // is still pre-asymptotic there; require < 0.02 K and at least the rate of order 1.8
    assert!(e80 < 0.02, "max error {e80} K");
    assert!(e40 / e80 > 2f64.powf(1.8), "errors {e40}, {e80}");
    // the transient nonlinear solve reaches the same steady state
    let mut s = HeatSolver::new(p, Scheme::Bdf2, &Constant(0.0), 0.0).unwrap();
    for _ in 0..200 {
        s.step(0.05).unwrap();
    }
    for (a, b) in s.temperature().iter().zip(&t) {
        assert!((a - b).abs() < 1e-3, "{a} vs {b}");
    }
}

#[test]
fn column_agrees_with_the_fe_strip_under_convection_and_radiation() {
    let mat = Material::pavecool_dense_graded();
    let top = Boundary::Surface {
        tag: generate::XMAX,
        h: convection_alford(2.22),
        air: 10.0,
        emissivity: 0.95,
        sky: 10.0,
    };
    let layer = Layer {
        thickness: 0.05,
        material: mat.clone(),
        elements: 25,
    };
    let mut col = Column::new(
        &[layer],
        Some(top.clone()),
        None,
        MassKind::Lumped,
        Scheme::Bdf2,
        135.0,
    )
    .unwrap();
    let space = strip(25, 0.05, Order::P1);
    let p = HeatProblem::new(space.clone(), BTreeMap::from([(1, mat)]), vec![top]).unwrap();
    let mut s = HeatSolver::new(p, Scheme::Bdf2, &Constant(135.0), 0.0).unwrap();
    for _ in 0..60 {
        col.step(10.0).unwrap();
        s.step(10.0).unwrap();
    }
    let loc = Arc::new(fem_core::Locator::new(space.mesh().clone()));
    let u = fem_core::FeFunction::new(space, loc, s.temperature().to_vec()).unwrap();
    use fem_core::ScalarField;
    for depth in [0.0, 0.025, 0.05] {
        let fe = u.value(&Point3::new(0.05 - depth, 0.001, 0.0), 0.0);
        // the same P1 discretisation, except that the strip's lumped mass is split 1/3–2/3
        // between the two nodes of its end stations (the diagonals of its triangles):
        // a difference of about 1e-4 K
        assert!(
            (fe - col.temperature_at(depth)).abs() < 1e-3,
            "depth {depth}: {fe} vs {}",
            col.temperature_at(depth)
        );
    }
    assert!(col.temperature_at(0.025) < 135.0 && col.temperature_at(0.025) > 10.0);
}

#[test]
fn adaptive_steps_grow_as_the_cooling_slab_smooths_and_meet_the_series() {
    // slab of Bi = 10 (k = ρc = L = 1, h = 10, insulated at x = 0), θ0 = 1, to Fo = 0.5
    let space = strip(20, 1.0, Order::P2);
    let p = HeatProblem::new(
        space.clone(),
        mats(1.0, 1.0, 1.0),
        vec![Boundary::convection(generate::XMAX, 10.0, 0.0)],
    )
    .unwrap();
    let mut s = HeatSolver::new(p, Scheme::Bdf2, &Constant(1.0), 0.0).unwrap();
    let ctl = Adaptive {
        tol: 1e-5,
        dt_min: 1e-7,
        dt_max: 0.1,
    };
    let rep = s.advance_adaptive(0.5, 1e-5, ctl, None).unwrap();
    assert!((s.time() - 0.5).abs() < 1e-12);
    let (first, last) = (rep.steps[0], rep.steps[rep.steps.len() - 2]);
    assert!(last > 50.0 * first, "steps from {first} to {last}");
    // Carslaw & Jaeger §3.11 at Fo = 0.5, x = 0: two-term series value (ζ₁ = 1.4289,
    // ζ₂ = 4.3058) 0.45464; the third term is below 1e-8
    let z = [1.428_870, 4.305_801, 7.228_109];
    let theta: f64 = z
        .iter()
        .map(|&z: &f64| 4.0 * z.sin() / (2.0 * z + (2.0 * z).sin()) * (-z * z * 0.5).exp())
        .sum();
    let loc = Arc::new(fem_core::Locator::new(space.mesh().clone()));
    let u = fem_core::FeFunction::new(space, loc, s.temperature().to_vec()).unwrap();
    use fem_core::ScalarField;
    let v = u.value(&Point3::new(0.0, 0.02, 0.0), 0.5);
    // local tolerance 1e-5 K per step over ~100 steps, plus the P2 space error ~1e-5
    assert!((v - theta).abs() < 1e-3, "{v} vs {theta}");
    assert!(rep.accepted < 200, "{} accepted steps", rep.accepted);
}

#[test]
fn history_interpolates_linearly_in_time_and_writes_a_series() {
    let space = strip(4, 1.0, Order::P1);
    let mut h = TemperatureHistory::new(space.clone());
    h.push(0.0, vec![10.0; space.n_dofs()]).unwrap();
    h.push(2.0, space.interpolate(|p| 10.0 + 4.0 * p.x))
        .unwrap();
    assert!(
        h.push(1.0, vec![0.0; space.n_dofs()]).is_err(),
        "times must increase"
    );
    use fem_core::ScalarField;
    let x = Point3::new(0.5, 0.1, 0.0);
    // halfway in time between 10 and 10 + 4·0.5 = 12
    assert!((h.value(&x, 1.0) - 11.0).abs() < 1e-12);
    assert!(
        (h.value(&x, 5.0) - 12.0).abs() < 1e-12,
        "constant after the last state"
    );
    let cache = h.locator().cache(&[x, Point3::new(9.0, 0.0, 0.0)]);
    let mut out = [0.0; 2];
    h.values_cached(&cache, 1.0, &mut out);
    assert!((out[0] - 11.0).abs() < 1e-12 && out[1].is_nan());
    let dir = std::env::temp_dir().join(format!("heat-fem-history-{}", std::process::id()));
    h.write_vtk(&dir, "strip").unwrap();
    let pvd = std::fs::read_to_string(dir.join("strip.pvd")).unwrap();
    assert!(pvd.contains("strip_00001.vtu") && pvd.contains("timestep=\"2e0\""));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn history_sampled_at_moving_points_matches_pointwise_and_moves_with_a_coil_path() {
    use fem_core::{Moving, MovingPoints, ScalarField};
    use nalgebra::Vector3;
    let mesh = Arc::new(generate::cuboid([0.0; 3], [0.5, 0.5, 0.08], [5, 5, 2], None).unwrap());
    let space = Arc::new(FunctionSpace::new(mesh, Order::P2));
    let mut h = TemperatureHistory::new(space.clone()).with_outside(15.0);
    h.push(0.0, space.interpolate(|p| 20.0 + 10.0 * p.x))
        .unwrap();
    h.push(
        4.0,
        space.interpolate(|p| 20.0 + 30.0 * p.x * p.y - 50.0 * p.z * p.z),
    )
    .unwrap();
    // points on a line through the slab, moving 1 mm per sample along y
    let mut pts: Vec<Point3<f64>> = (0..200)
        .map(|i| {
            let s = i as f64 / 199.0;
            Point3::new(0.02 + 0.46 * s, 0.1 + 0.3 * s * s, 0.079 * (1.0 - s))
        })
        .collect();
    let mut cache = MovingPoints::new();
    let mut out = vec![0.0; pts.len()];
    for k in 0..6 {
        let t = 0.9 * k as f64;
        h.values_tracked(&mut cache, &pts, &Vector3::zeros(), t, &mut out);
        for (x, o) in pts.iter().zip(&out) {
            // same cell, same coordinates, same time weights: the same bits
            assert_eq!(o.to_bits(), h.value(x, t).to_bits(), "{x:?} at {t}");
        }
        // between the states the value is the linear blend of the two interpolants (P2
        // holds both exactly, so to rounding)
        let w = (t / 4.0).min(1.0);
        let p = pts[50];
        let want =
            (1.0 - w) * (20.0 + 10.0 * p.x) + w * (20.0 + 30.0 * p.x * p.y - 50.0 * p.z * p.z);
        assert!((out[50] - want).abs() < 1e-11, "{} vs {want}", out[50]);
        for p in &mut pts {
            p.y += 1e-3;
        }
    }
    // carried by a coil path at 0.1 m/s along x: sampled in the frame x − 0.1 t
    let m = Moving::new(h, Vector3::new(0.1, 0.0, 0.0), Point3::origin());
    let mut mc = MovingPoints::new();
    m.values_tracked(&mut mc, &pts, &Vector3::zeros(), 3.0, &mut out);
    for (x, o) in pts.iter().zip(&out) {
        assert_eq!(o.to_bits(), m.value(x, 3.0).to_bits(), "{x:?}");
    }
    // the first points (x < 0.3) are outside the moved slab
    assert_eq!(out[0], 15.0);
}

#[test]
fn radiation_from_250_c_to_a_minus_30_c_sky_converges_and_cools_monotonically() {
    // the extremes of the project's temperature range: a lift at 250 °C, air and sky at
    // −30 °C, wind 10 m/s, k rising tenfold over the range
    let mat = Material {
        density: 2000.0,
        heat_capacity: 1000.0,
        conductivity: Conductivity::Table(vec![(-30.0, 0.3), (250.0, 3.0)]),
        capacity: None,
    };
    let top = Boundary::Surface {
        tag: 0,
        h: convection_alford(10.0),
        air: -30.0,
        emissivity: 0.95,
        sky: -30.0,
    };
    let layer = Layer {
        thickness: 0.05,
        material: mat,
        elements: 20,
    };
    let mut c = Column::new(
        &[layer],
        Some(top),
        None,
        MassKind::Lumped,
        Scheme::Bdf2,
        250.0,
    )
    .unwrap();
    let mut prev = c.temperature().to_vec();
    for _ in 0..200 {
        c.step(30.0).unwrap();
        let t = c.temperature();
        assert!(
            t.iter()
                .all(|v| v.is_finite() && *v > -30.0 - 1e-9 && *v <= 250.0 + 1e-9)
        );
        // no heat source: every node cools (a monotone scheme would guarantee it; BDF2's
        // small ring after the start is below 1e-6 K here)
        assert!(t.iter().zip(&prev).all(|(a, b)| *a <= *b + 1e-6));
        prev = t.to_vec();
    }
    // after 100 min the surface is far below its start and above the air
    assert!(c.temperature_at(0.0) < 50.0 && c.temperature_at(0.0) > -30.0);
}

#[test]
fn layer_temperatures_carry_the_exact_heat_of_the_stepped_state() {
    let lift = Layer {
        thickness: 0.05,
        material: Material::pavecool_dense_graded(),
        elements: 25,
    };
    let base = Layer {
        thickness: 0.3,
        material: Material::pavecool_asphalt_base(),
        elements: 12,
    };
    let c = Column::new(
        &[lift, base],
        None,
        None,
        MassKind::Lumped,
        Scheme::BackwardEuler,
        0.0,
    )
    .unwrap()
    .with_layer_temperatures(&[140.0, 15.0])
    .unwrap();
    // lumped heat Σ m_i T_i against ∫ρcT = 2e6·0.05·140 + 2.05e6·0.3·15
    let z = c.depths();
    let t = c.temperature();
    let mut heat = 0.0;
    for e in 0..z.len() - 1 {
        let rc = if z[e + 1] <= 0.05 + 1e-12 {
            2.0e6
        } else {
            2.05e6
        };
        heat += rc * (z[e + 1] - z[e]) / 2.0 * (t[e] + t[e + 1]);
    }
    let exact = 2.0e6 * 0.05 * 140.0 + 2.05e6 * 0.3 * 15.0;
    assert!((heat - exact).abs() < 1e-9 * exact, "{heat} vs {exact}");
    assert!(c.clone().with_layer_temperatures(&[1.0]).is_err());
}

#[test]
fn a_transient_solve_with_a_moving_source_and_radiation_is_bitwise_identical_on_one_and_two_threads()
 {
    let run = |threads: usize, mat: &Material| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mesh =
                Arc::new(generate::cuboid([0.0; 3], [0.2, 0.1, 0.05], [8, 4, 4], None).unwrap());
            let space = Arc::new(FunctionSpace::new(mesh, Order::P2));
            let src = Arc::new(fem_core::Moving::new(
                FnField(|p: &Point3<f64>, _t: f64| {
                    1e7 * (-(p.x * p.x + p.y * p.y) / 4e-4).exp() * (p.z / 0.01).exp()
                }),
                nalgebra::Vector3::new(0.01, 0.0, 0.0),
                Point3::new(0.05, 0.05, 0.05),
            ));
            let top = Boundary::Surface {
                tag: generate::ZMAX,
                h: 19.0,
                air: 10.0,
                emissivity: 0.95,
                sky: 10.0,
            };
            let p = HeatProblem::new(space, BTreeMap::from([(1, mat.clone())]), vec![top])
                .unwrap()
                .with_source(src, 0.01)
                .unwrap();
            let mut s = HeatSolver::new(p, Scheme::Bdf2, &Constant(60.0), 0.0).unwrap();
            for _ in 0..5 {
                s.step(0.5).unwrap();
            }
            s.temperature().to_vec()
        })
    };
    // constant properties, and ρc(T) doubling over the range (the enthalpy form)
    let plain = Material::new(2.0, 2000.0, 1000.0).unwrap();
    let variable = with_capacity(plain.clone(), vec![(50.0, 1.5e6), (70.0, 3.0e6)]);
    for mat in [plain, variable] {
        let (a, b) = (run(1, &mat), run(2, &mat));
        assert!(a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits()));
        assert!(a.iter().cloned().fold(0.0, f64::max) > 60.0);
    }
}

fn with_capacity(m: Material, points: Vec<(f64, f64)>) -> Material {
    m.with_capacity(Capacity::table(points).unwrap()).unwrap()
}

#[test]
fn a_constant_capacity_table_is_bitwise_the_constant_material_path() {
    // ρc = 2000·1000 = 2e6 exactly, given as a table of equal values
    let plain = Material::new(2.0, 2000.0, 1000.0).unwrap();
    let table = with_capacity(plain.clone(), vec![(0.0, 2.0e6), (200.0, 2.0e6)]);
    let top = Boundary::Surface {
        tag: generate::XMAX,
        h: 19.0,
        air: 10.0,
        emissivity: 0.95,
        sky: 10.0,
    };
    let src = Arc::new(FnField(|p: &Point3<f64>, t: f64| {
        1e6 * (1.0 + p.x) * (1.0 + t)
    }));
    for order in [Order::P1, Order::P2] {
        for scheme in [
            Scheme::BackwardEuler,
            Scheme::CrankNicolson { damped_steps: 1 },
            Scheme::Bdf2,
        ] {
            let run = |m: &Material| {
                let space = strip(10, 0.1, order);
                let p =
                    HeatProblem::new(space, BTreeMap::from([(1, m.clone())]), vec![top.clone()])
                        .unwrap()
                        .with_source(src.clone(), 0.0)
                        .unwrap();
                let mut s = HeatSolver::new(p, scheme, &Constant(20.0), 0.0).unwrap();
                for _ in 0..4 {
                    s.step(2.0).unwrap();
                }
                (
                    s.temperature().to_vec(),
                    s.problem().stored_heat(s.temperature()),
                )
            };
            let (a, ea) = run(&plain);
            let (b, eb) = run(&table);
            assert!(
                a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits()),
                "{order:?} {scheme:?}"
            );
            assert_eq!(ea.to_bits(), eb.to_bits());
            assert!(a.iter().cloned().fold(0.0, f64::max) > 20.0);
        }
    }
    for mass in [MassKind::Lumped, MassKind::Consistent] {
        let run = |m: &Material| {
            let layer = Layer {
                thickness: 0.05,
                material: m.clone(),
                elements: 10,
            };
            let mut c = Column::new(
                &[layer.clone(), layer],
                Some(top.clone()),
                None,
                mass,
                Scheme::Bdf2,
                20.0,
            )
            .unwrap()
            .with_layer_temperatures(&[130.0, 20.0])
            .unwrap();
            for _ in 0..4 {
                c.step(30.0).unwrap();
            }
            (c.temperature().to_vec(), c.stored_heat())
        };
        let (a, ea) = run(&plain);
        let (b, eb) = run(&table);
        assert!(
            a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits()),
            "{mass:?}"
        );
        assert_eq!(ea.to_bits(), eb.to_bits());
    }
}

/// `T(t)` of an insulated body of `ρc = c0(1 + aT)` heated uniformly by `q` from `t0` °C:
/// `H(T) = c0(T + aT²/2)` rises by `q·t`, so `(c0 a/2)T² + c0 T − (H(t0) + q t) = 0`.
fn lumped_cell_temperature(c0: f64, a: f64, q: f64, t0: f64, time: f64) -> f64 {
    let h = c0 * (t0 + 0.5 * a * t0 * t0) + q * time;
    (-1.0 + (1.0 + 2.0 * a * h / c0).sqrt()) / a
}

#[test]
fn an_insulated_cell_with_linear_capacity_follows_the_enthalpy_quadratic() {
    // c0 = 1e6, a = 0.01/K: ρc from 1e6 at 0 °C to 3e6 at 200 °C (exactly linear in the
    // table's range); q = 2e6 W/m³ for 100 s from 20 °C: H = 2.22e8 J/m³, T = 133.24 °C
    let (c0, a, q, t0) = (1.0e6, 0.01, 2.0e6, 20.0);
    let mat = with_capacity(
        Material::new(1.0, 1000.0, 1000.0).unwrap(),
        vec![(0.0, c0), (200.0, c0 * (1.0 + 200.0 * a))],
    );
    let exact = lumped_cell_temperature(c0, a, q, t0, 100.0);
    assert!((exact - 133.2380).abs() < 1e-3, "closed form {exact}");
    let src = Arc::new(Constant(q));
    for order in [Order::P1, Order::P2] {
        for scheme in [
            Scheme::BackwardEuler,
            Scheme::CrankNicolson { damped_steps: 0 },
            Scheme::Bdf2,
        ] {
            let space = strip(4, 1.0, order);
            let p = HeatProblem::new(space, BTreeMap::from([(1, mat.clone())]), vec![])
                .unwrap()
                .with_source(src.clone(), 0.0)
                .unwrap()
                .with_picard(1e-11, 50)
                .unwrap();
            assert!(!p.is_linear());
            let mut s = HeatSolver::new(p, scheme, &Constant(t0), 0.0).unwrap();
            for _ in 0..10 {
                s.step(10.0).unwrap();
            }
            // the uniform field is exact in space, and a constant q makes every scheme's
            // enthalpy rise exactly q·Δt per step: only the iteration tolerance remains
            for v in s.temperature() {
                assert!(
                    (v - exact).abs() < 1e-8,
                    "{order:?} {scheme:?}: {v} vs {exact}"
                );
            }
        }
    }
    for mass in [MassKind::Lumped, MassKind::Consistent] {
        let layer = Layer {
            thickness: 0.1,
            material: mat.clone(),
            elements: 8,
        };
        let mut c = Column::new(&[layer], None, None, mass, Scheme::Bdf2, t0)
            .unwrap()
            .with_source(src.clone());
        for _ in 0..10 {
            c.step(10.0).unwrap();
        }
        // the column iterates to a change of 1e-6 K
        for v in c.temperature() {
            assert!((v - exact).abs() < 1e-5, "{mass:?}: {v} vs {exact}");
        }
    }
}

#[test]
fn enthalpy_rises_by_exactly_the_heat_put_in_when_capacity_varies_threefold() {
    // insulated unit square, q = q0(1 + 0.3x)(1 + 0.2y): ∫q dA = q0·1.15·1.1 exactly (the
    // rule integrates the bilinear q exactly); ρc from 1e6 at 20 °C to 3e6 at 120 °C, k(T)
    // too
    let q0 = 6.2e5;
    let mat = Material {
        density: 1000.0,
        heat_capacity: 1000.0,
        conductivity: Conductivity::Table(vec![(20.0, 0.5), (120.0, 1.5)]),
        capacity: Some(Capacity::table(vec![(20.0, 1.0e6), (120.0, 3.0e6)]).unwrap()),
    };
    let src = Arc::new(FnField(move |p: &Point3<f64>, _t: f64| {
        q0 * (1.0 + 0.3 * p.x) * (1.0 + 0.2 * p.y)
    }));
    let (dt, steps) = (20.0, 10);
    let input = q0 * 1.15 * 1.1 * dt * steps as f64;
    for (order, mass) in [
        (Order::P1, MassKind::Lumped),
        (Order::P1, MassKind::Consistent),
        (Order::P2, MassKind::Consistent),
    ] {
        for scheme in [
            Scheme::BackwardEuler,
            Scheme::CrankNicolson { damped_steps: 2 },
            Scheme::Bdf2,
        ] {
            let mesh = Arc::new(generate::rectangle([0.0, 0.0], [1.0, 1.0], [6, 6], None).unwrap());
            let space = Arc::new(FunctionSpace::new(mesh, order));
            let p = HeatProblem::new(space, BTreeMap::from([(1, mat.clone())]), vec![])
                .unwrap()
                .with_source(src.clone(), 0.0)
                .unwrap()
                .with_mass(mass)
                .unwrap()
                .with_picard(1e-10, 50)
                .unwrap();
            let mut s = HeatSolver::new(p, scheme, &Constant(20.0), 0.0).unwrap();
            let e0 = s.problem().stored_heat(s.temperature());
            for _ in 0..steps {
                s.step(dt).unwrap();
            }
            let t = s.temperature();
            let (lo, hi) = t.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |a, v| {
                (a.0.min(*v), a.1.max(*v))
            });
            // from 20 °C to about 94–116 °C: ρc rises from 1e6 to about 2.9e6 over the run,
            // and varies by ~0.4e6 across the body at the end
            assert!(lo > 90.0 && hi < 120.0 && hi - lo > 10.0, "{lo}..{hi}");
            let gained = s.problem().stored_heat(t) - e0;
            // exact up to the iteration: 10 steps of a last change below 1e-10 K on a capacity
            // of at most 3e6 J/(m³K) over 1 m² leave at most ~3e-3 J, 2e-11 of the 1.6e8 J
            // input (measured: 1e-15, rounding)
            assert!(
                (gained - input).abs() < 2e-11 * input,
                "{order:?} {mass:?} {scheme:?}: {gained} vs {input}"
            );
        }
    }
}

#[test]
fn the_column_agrees_with_the_fe_strip_when_capacity_varies_threefold() {
    // as column_agrees_with_the_fe_strip_under_convection_and_radiation, with ρc(T)
    // rising threefold from the air to the initial temperature
    let mat = with_capacity(
        Material::pavecool_dense_graded(),
        vec![(10.0, 1.0e6), (135.0, 3.0e6)],
    );
    let top = Boundary::Surface {
        tag: generate::XMAX,
        h: convection_alford(2.22),
        air: 10.0,
        emissivity: 0.95,
        sky: 10.0,
    };
    let layer = Layer {
        thickness: 0.05,
        material: mat.clone(),
        elements: 25,
    };
    let mut col = Column::new(
        &[layer],
        Some(top.clone()),
        None,
        MassKind::Lumped,
        Scheme::Bdf2,
        135.0,
    )
    .unwrap();
    let space = strip(25, 0.05, Order::P1);
    let p = HeatProblem::new(space.clone(), BTreeMap::from([(1, mat)]), vec![top]).unwrap();
    let mut s = HeatSolver::new(p, Scheme::Bdf2, &Constant(135.0), 0.0).unwrap();
    let (h0c, h0s) = (col.stored_heat(), s.problem().stored_heat(s.temperature()));
    for _ in 0..60 {
        col.step(10.0).unwrap();
        s.step(10.0).unwrap();
    }
    let loc = Arc::new(fem_core::Locator::new(space.mesh().clone()));
    let u = fem_core::FeFunction::new(space, loc, s.temperature().to_vec()).unwrap();
    use fem_core::ScalarField;
    for depth in [0.0, 0.025, 0.05] {
        let fe = u.value(&Point3::new(0.05 - depth, 0.001, 0.0), 0.0);
        // the same discretisation up to the strip's 1/3–2/3 lumped split at its end
        // stations, as in the constant-capacity comparison
        assert!(
            (fe - col.temperature_at(depth)).abs() < 1e-3,
            "depth {depth}: {fe} vs {}",
            col.temperature_at(depth)
        );
    }
    // both lose the same heat per area (the strip is 2 mm wide); measured 2e-6 relative,
    // the end-station split again
    let lost_col = h0c - col.stored_heat();
    let lost_strip = (h0s - s.problem().stored_heat(s.temperature())) / 0.002;
    assert!(
        (lost_col - lost_strip).abs() < 1e-5 * lost_col,
        "{lost_col} vs {lost_strip}"
    );
    // the lift has cooled, and the capacity matters: the constant reference capacity
    // (2e6, a 3e6 top end) leaves the surface at a different temperature
    assert!(col.temperature_at(0.025) < 134.0);
    let layer = Layer {
        thickness: 0.05,
        material: Material::pavecool_dense_graded(),
        elements: 25,
    };
    let top = Boundary::Surface {
        tag: 0,
        h: convection_alford(2.22),
        air: 10.0,
        emissivity: 0.95,
        sky: 10.0,
    };
    let mut plain = Column::new(
        &[layer],
        Some(top),
        None,
        MassKind::Lumped,
        Scheme::Bdf2,
        135.0,
    )
    .unwrap();
    for _ in 0..60 {
        plain.step(10.0).unwrap();
    }
    assert!((plain.temperature_at(0.0) - col.temperature_at(0.0)).abs() > 1.0);
}

#[test]
fn column_layer_temperatures_carry_the_exact_enthalpy_of_the_stepped_state() {
    let cap = |m: Material| with_capacity(m, vec![(0.0, 1.0e6), (150.0, 3.0e6)]);
    let lift = Layer {
        thickness: 0.05,
        material: cap(Material::pavecool_dense_graded()),
        elements: 5,
    };
    let base = Layer {
        thickness: 0.3,
        material: cap(Material::pavecool_asphalt_base()),
        elements: 6,
    };
    let c = Column::new(
        &[lift, base],
        None,
        None,
        MassKind::Lumped,
        Scheme::BackwardEuler,
        0.0,
    )
    .unwrap()
    .with_layer_temperatures(&[140.0, 15.0])
    .unwrap();
    // H(T) = 1e6 (T + T²/150) on [0, 150]
    let h = |t: f64| 1.0e6 * (t + t * t / 150.0);
    let exact = 0.05 * h(140.0) + 0.3 * h(15.0);
    let got = c.stored_heat();
    assert!((got - exact).abs() < 1e-9 * exact, "{got} vs {exact}");
}

#[test]
fn a_sharp_capacity_peak_with_steps_far_too_long_is_reported_not_converged() {
    // a latent-heat-like peak (ρc ×20 over 60–64 °C) crossed with Δt = 1000 s, 16–300× the
    // diffusive time h²/α ≈ 3–60 s of a 2.5 mm element: the modified Picard iteration
    // cycles and the step says so (a limitation: no damping); Δt = 100 s converges
    let mat = with_capacity(
        Material::pavecool_dense_graded(),
        vec![(60.0, 1.0e6), (62.0, 2.0e7), (64.0, 1.0e6)],
    );
    let top = Boundary::Surface {
        tag: 0,
        h: 20.0,
        air: 10.0,
        emissivity: 0.95,
        sky: 10.0,
    };
    let run = |dt: f64| {
        let layer = Layer {
            thickness: 0.05,
            material: mat.clone(),
            elements: 20,
        };
        let mut c = Column::new(
            &[layer],
            Some(top.clone()),
            None,
            MassKind::Lumped,
            Scheme::Bdf2,
            140.0,
        )
        .unwrap();
        for _ in 0..(3600.0 / dt) as usize {
            c.step(dt)?;
        }
        Ok::<f64, HeatError>(c.temperature()[0])
    };
    let e = run(1000.0).unwrap_err();
    assert!(matches!(e, HeatError::NotConverged { .. }), "{e}");
    // after an hour the surface has passed through the peak and is below it
    let t = run(100.0).unwrap();
    assert!(t > 10.0 && t < 60.0, "surface {t}");
}

/// The section of the guard tests: 10 x 2 squares of 10 mm split into triangles
/// (100 x 20 mm), P1, convection on top.
fn guard_section() -> (Arc<fem_core::Mesh>, Arc<FunctionSpace>, Vec<Boundary>) {
    let mesh = Arc::new(generate::rectangle([0.0, 0.0], [0.1, 0.02], [10, 2], None).unwrap());
    let space = Arc::new(FunctionSpace::new(mesh.clone(), Order::P1));
    (
        mesh,
        space,
        vec![Boundary::convection(generate::YMAX, 19.0, 20.0)],
    )
}

/// Whether two fields hold the same bits.
fn same_bits(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
}

#[test]
fn a_source_turning_nan_stops_the_step_naming_the_cell_and_leaves_the_state() {
    // 10 x 2 squares of 10 mm split into triangles; from t = 3.5 ms the source is NaN
    // right of x = 80 mm (a grid line, so every quadrature point of a cell is on one
    // side): step 4 (t = 4 ms at dt = 1 ms) is the first to see it.
    let (mesh, space, bc) = guard_section();
    let src = Arc::new(FnField(|p: &Point3<f64>, t: f64| {
        if t > 0.0035 && p.x > 0.08 {
            f64::NAN
        } else {
            1.0e5
        }
    }));
    let p = HeatProblem::new(space, mats(2.0, 2000.0, 1000.0), bc)
        .unwrap()
        .with_source(src, 0.0)
        .unwrap();
    // the expected cell: the first in mesh order whose centroid lies right of x = 80 mm
    let expected = (0..mesh.n_cells())
        .find(|&c| {
            let nodes = mesh.cell(c);
            let x: f64 = nodes.iter().map(|&n| mesh.nodes()[n].x).sum::<f64>() / nodes.len() as f64;
            x > 0.08
        })
        .unwrap();
    for scheme in [
        Scheme::BackwardEuler,
        Scheme::CrankNicolson { damped_steps: 0 },
    ] {
        let mut s = HeatSolver::new(p.clone(), scheme, &Constant(20.0), 0.0).unwrap();
        for _ in 0..3 {
            s.step(1e-3).unwrap();
        }
        let (before, time) = (s.temperature().to_vec(), s.time());
        match s.step(1e-3) {
            Err(HeatError::NonFiniteSource {
                step,
                cell,
                region,
                value,
                ..
            }) => {
                assert_eq!((step, cell, region), (4, expected, 1), "{scheme:?}");
                assert!(value.is_nan());
            }
            other => panic!("{scheme:?}: expected NonFiniteSource, got {other:?}"),
        }
        // the refused step changed nothing: the run can be saved or resumed from step 3
        assert_eq!(s.steps(), 3);
        assert_eq!(s.time().to_bits(), time.to_bits());
        assert!(same_bits(s.temperature(), &before));
    }
}

#[test]
fn a_temperature_overflowing_in_a_step_names_the_dof_its_point_and_cell() {
    // The mesh of the source test; right of x = 80 mm the initial state is 1e308 °C:
    // finite (so accepted), but its mass term `M T / Δt` overflows in the first step,
    // and the solve returns non-finite temperatures there. The error names the first
    // such DOF, its position (right of 80 mm: the overflow cannot reach further in one
    // solve without first making a DOF there non-finite) and the first cell holding it.
    let (mesh, space, bc) = guard_section();
    let p = HeatProblem::new(space.clone(), mats(2.0, 2000.0, 1000.0), bc).unwrap();
    let hot = FnField(|x: &Point3<f64>, _t: f64| if x.x > 0.08 { 1.0e308 } else { 20.0 });
    let mut s = HeatSolver::new(p, Scheme::BackwardEuler, &hot, 0.0).unwrap();
    let before = s.temperature().to_vec();
    match s.step(1e-3) {
        Err(HeatError::NonFinite {
            step,
            dof,
            point,
            cell,
            region,
            ..
        }) => {
            assert_eq!(step, 1);
            let x = space.dof_points()[dof];
            assert_eq!(point, [x.x, x.y, x.z]);
            let first = (0..mesh.n_cells()).find(|&c| space.cell_dofs(c).contains(&dof));
            assert_eq!(cell, first);
            assert_eq!(region, Some(1));
            // a DOF of the hot region, where the overflow arises
            assert!(point[0] > 0.08, "{point:?}");
            assert_eq!(before[dof], 1.0e308);
        }
        other => panic!("expected NonFinite, got {other:?}"),
    }
    // the refused step left the state as it was
    assert_eq!(s.steps(), 0);
    assert!(same_bits(s.temperature(), &before));
}

#[test]
fn reassembling_only_the_radiation_matrix_gives_the_full_reassemblys_temperatures() {
    // A 100 x 20 mm section heated from inside under a radiating, convecting top
    // (ε = 0.9, h = 10): the split operator (fixed K + R_conv, R_rad(T) per iteration,
    // the factor's symbolic analysis reused) against the whole operator reassembled and
    // factorised afresh at every iteration. Both iterate to the same Picard fixed point
    // (tolerance 1e-11 K), so they agree to 1e-8 K; a split that dropped the radiation
    // (a heat loss of ~ 4 εσT³ ΔT ≈ 8 W/(m² K) at 150 °C, as large as h) would differ
    // by kelvins.
    let mesh = Arc::new(generate::rectangle([0.0, 0.0], [0.1, 0.02], [20, 8], None).unwrap());
    let space = Arc::new(FunctionSpace::new(mesh, Order::P2));
    let bc = vec![Boundary::Surface {
        tag: generate::YMAX,
        h: 10.0,
        air: 20.0,
        emissivity: 0.9,
        sky: 0.0,
    }];
    let src = Arc::new(FnField(
        |p: &Point3<f64>, _t: f64| {
            if p.x < 0.05 { 2.0e6 } else { 0.0 }
        },
    ));
    let build = |bc: Vec<Boundary>| {
        HeatProblem::new(space.clone(), mats(1.5, 2200.0, 900.0), bc)
            .unwrap()
            .with_source(src.clone(), 0.0)
            .unwrap()
            .with_picard(1e-11, 100)
            .unwrap()
    };
    let problem = build(bc);
    let run = |problem: &HeatProblem, full: bool| {
        let p = problem.clone().with_full_reassembly(full);
        let mut s = HeatSolver::new(p, Scheme::BackwardEuler, &Constant(100.0), 0.0).unwrap();
        for _ in 0..10 {
            s.step(5.0).unwrap();
        }
        s.temperature().to_vec()
    };
    let (split, full) = (run(&problem, false), run(&problem, true));
    let worst = split
        .iter()
        .zip(&full)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-8, "largest difference {worst} K");
    // the radiation matters here: the same run without it is over a kelvin away
    let convection = vec![Boundary::convection(generate::YMAX, 10.0, 20.0)];
    let no_rad = run(&build(convection), false);
    let gap = split
        .iter()
        .zip(&no_rad)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(gap > 1.0, "radiation changes the field by {gap} K");
}
