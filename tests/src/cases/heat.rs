//! Verification and benchmark cases of `fem-core` and `heat-fem`.
//!
//! Each case compares against a closed form written here, independent of the solver:
//! manufactured solutions (Roache 2002), the constant-flux half-space and the convective
//! slab series (Carslaw & Jaeger 1959, §2.9 and §3.11), and energy conservation.

use crate::case::{Case, CaseError, Context, Kind, err};
use crate::record::Row;
use fem_core::assembly;
use fem_core::generate::{self, Grading};
use fem_core::{Constant, FnField, FunctionSpace, Mesh, Order, ScalarField};
use heat_fem::{Boundary, HeatProblem, HeatSolver, MassKind, Material, Scheme};
use nalgebra::Point3;
use std::collections::BTreeMap;
use std::f64::consts::PI;
use std::sync::Arc;

/// The cases of the heat solver.
pub fn cases() -> Vec<Case> {
    let v = |name, summary, run| Case {
        name,
        krate: "heat-fem",
        kind: Kind::Verify,
        summary,
        run,
    };
    let b = |name, krate, summary, run| Case {
        name,
        krate,
        kind: Kind::Bench,
        summary,
        run,
    };
    vec![
        b(
            "heat-assembly",
            "heat-fem",
            "Assembly of the 3D conduction operator (stiffness + mass, P1 and P2 tetrahedra on a unit cube): DOFs per second on 1 and 2 threads.",
            bench_assembly,
        ),
        b(
            "heat-solve-3d",
            "heat-fem",
            "One backward-Euler step (Δt = 1e-3, unit k, ρc and source) on a unit cube of P1 tetrahedra at 1e4, 1e5, 1e6 DOFs: sparse Cholesky vs IC(0)-CG, time and peak memory; scikit-fem + SuperLU/pyamg side by side.",
            bench_solve_3d,
        ),
        b(
            "heat-speed-accuracy",
            "heat-fem",
            "Cooling of a 50 mm lift on a base (the heat-cooling-field scene): mid-depth temperature after 20 min for each heat-field choice (1D column or 3D, P1 or P2, mesh, Δt, integrator), error against a converged column and wall time.",
            bench_speed_accuracy,
        ),
        b(
            "heat-radiation-reassembly",
            "heat-fem",
            "120 s of induction heating of the lift (the paper's heating time; a coil footprint of 1 MW/m³ decaying over 2 cm depth) under a convecting and radiating surface (h = 10 W/m²K, ε = 0.9), P1 tetrahedra, backward Euler at 2 s: the radiation matrix alone reassembled per Picard iteration with the factor's symbolic analysis kept, against the whole operator reassembled and factorised afresh; 1 and 2 threads, the temperatures compared.",
            bench_radiation_reassembly,
        ),
        b(
            "field-sampling",
            "fem-core",
            "Evaluations per second of a P2 temperature field at 1e5 cached points (the DEM coupling's per-cycle sampling), against uncached point location.",
            bench_field_sampling,
        ),
        v(
            "heat-mms-p1",
            "Steady manufactured solution sin·sin(·sin) in 2D and 3D, P1: observed L2 order of convergence in h (expected 2).",
            mms_p1,
        ),
        v(
            "heat-mms-p2",
            "Steady manufactured solution in 2D and 3D, P2: observed L2 order in h (expected 3).",
            mms_p2,
        ),
        v(
            "heat-mms-be",
            "Transient manufactured solution exact in space (P2), backward Euler: observed order in Δt (expected 1).",
            mms_be,
        ),
        v(
            "heat-mms-cn",
            "Transient manufactured solution exact in space, Crank–Nicolson with a 2-step damped start: order in Δt (expected 2).",
            mms_cn,
        ),
        v(
            "heat-mms-bdf2",
            "Transient manufactured solution exact in space, BDF2 with a backward-Euler start: order in Δt (expected 2).",
            mms_bdf2,
        ),
        v(
            "heat-semi-infinite-flux",
            "Half-space under constant surface flux against ΔT = (2q√(αt)/k)·ierfc(z/2√(αt)) (Carslaw & Jaeger §2.9).",
            semi_infinite_flux,
        ),
        v(
            "heat-slab-convection",
            "Slab cooled by convection on one face against the Fourier series (Carslaw & Jaeger §3.11), Bi = 0.1 and 10.",
            slab_convection,
        ),
        v(
            "heat-moving-source",
            "3D half-space, Gaussian source moving at v (Pe = vR/2α ≈ 1 at the probes): against the exact moving-Gaussian solution, transient (quick) or quasi-steady (full, the distributed Rosenthal solution), at R ≥ 4a.",
            moving_source,
        ),
        v(
            "heat-cooling-field",
            "50 mm lift at 140 °C on an asphalt base, 10 °C air, 8 km/h wind: mid-depth slope of log10(T − T_air) over 0–50 min, 1D column and 3D, in the measured range −0.012…−0.008 /min (ter Huerne 2004).",
            cooling_field,
        ),
        v(
            "heat-energy-balance",
            "Moving Gaussian source under convection and radiation: ∫q dV dt = ∫ρcΔT dV + boundary losses.",
            energy_balance,
        ),
        v(
            "heat-energy-balance-variable-capacity",
            "The same with ρc(T) rising threefold (1e6 → 3e6 J/(m³K) over 20–40 °C) and a 4× source, enthalpy form: ∫q dV dt = ∫H dV + losses within 0.5 %; insulated, ∫H dV rises by ∫q dV dt to 1e-9; an insulated cell of ρc = c0(1 + aT) against the enthalpy quadratic.",
            energy_balance_variable_capacity,
        ),
    ]
}

fn unit_material() -> BTreeMap<u32, Material> {
    BTreeMap::from([(
        1,
        Material::new(1.0, 1.0, 1.0).expect("unit material is valid"),
    )])
}

/// `√(∫ (u_h − u)²)` with a rule exact to degree `2p + 4`.
fn l2_error(
    space: &FunctionSpace,
    uh: &[f64],
    exact: &(dyn Fn(&Point3<f64>) -> f64 + Sync),
) -> Result<f64, CaseError> {
    let deg = 2 * space.order().degree() + 4;
    let e2 = assembly::integrate(space, deg, |cv, q| {
        let d = cv.value_at(uh, q) - exact(&cv.points[q]);
        d * d
    })
    .map_err(err("L2 error"))?;
    Ok(e2.sqrt())
}

/// L2 errors of the steady problem −Δu = f, u = 0 on ∂Ω, u = Π sin(π x_k), on meshes of
/// `ns` cells per side.
fn mms_steady(three_d: bool, order: Order, ns: &[usize]) -> Result<Vec<f64>, CaseError> {
    let d = if three_d { 3.0 } else { 2.0 };
    let exact = move |p: &Point3<f64>| {
        let s = (PI * p.x).sin() * (PI * p.y).sin();
        if three_d { s * (PI * p.z).sin() } else { s }
    };
    let mut errs = Vec::new();
    for &n in ns {
        let mesh: Mesh = if three_d {
            generate::cuboid([0.0; 3], [1.0; 3], [n, n, n], None)
        } else {
            generate::rectangle([0.0; 2], [1.0; 2], [n, n], None)
        }
        .map_err(err("mesh"))?;
        let tags: Vec<u32> = if three_d {
            (1..=6).collect()
        } else {
            (1..=4).collect()
        };
        let space = Arc::new(FunctionSpace::new(Arc::new(mesh), order));
        let bcs = tags
            .iter()
            .map(|&tag| Boundary::Dirichlet {
                tag,
                temperature: 0.0,
            })
            .collect();
        let source = Arc::new(FnField(move |p: &Point3<f64>, _t: f64| {
            d * PI * PI * exact(p)
        }));
        let problem = HeatProblem::new(space.clone(), unit_material(), bcs)
            .and_then(|p| p.with_source(source, 0.0))
            .map_err(err("problem"))?;
        let u = problem
            .solve_steady(0.0, 0.0)
            .map_err(err("steady solve"))?;
        errs.push(l2_error(&space, &u, &exact)?);
    }
    Ok(errs)
}

/// Observed order of convergence over every mesh (or step) of a refinement by `ratio`:
/// the least-squares slope of `ln e` against `ln h`, `h_k = h_0/ratio^k`. Fitting all
/// points, not only the last two, keeps a sequence that is right only at its finest
/// pair (or wrong in its asymptotic constant) from passing.
fn order_of(errs: &[f64], ratio: f64) -> f64 {
    let ln_h: Vec<f64> = (0..errs.len()).map(|k| -(k as f64) * ratio.ln()).collect();
    let ln_e: Vec<f64> = errs.iter().map(|e| e.ln()).collect();
    slope(&ln_h, &ln_e)
}

/// The row of an observed order: `order_of(errs, 2)` within `expected ± tol`.
fn order_row(quantity: &str, errs: &[f64], expected: f64, tol: f64) -> Row {
    Row::range(
        quantity,
        order_of(errs, 2.0),
        Some(expected - tol),
        Some(expected + tol),
        "1",
    )
}

fn mms_space(ctx: &Context, order: Order) -> Result<Vec<Row>, CaseError> {
    let p = order.degree() as f64;
    let (n2, n3): (Vec<usize>, Vec<usize>) = match (order, ctx.full()) {
        (Order::P1, false) => (vec![8, 16, 32], vec![4, 8]),
        (Order::P1, true) => (vec![16, 32, 64, 128], vec![8, 16, 32]),
        (Order::P2, false) => (vec![4, 8, 16], vec![2, 4]),
        (Order::P2, true) => (vec![8, 16, 32, 64], vec![4, 8, 16]),
    };
    let e2 = mms_steady(false, order, &n2)?;
    let e3 = mms_steady(true, order, &n3)?;
    // The L2 error of Lagrange P_p is O(h^{p+1}) (Ciarlet 1978, Thm 3.2.7 + Aubin–Nitsche);
    // on the coarse 3D meshes of the quick run the asymptotic regime is only approached,
    // hence ±0.2 around p + 1 (the full run's finer meshes tighten the figure, not the bound).
    let tol = 0.2;
    Ok(vec![
        order_row("l2_order_2d", &e2, p + 1.0, tol),
        order_row("l2_order_3d", &e3, p + 1.0, tol),
        Row::measured("l2_error_2d_finest", e2[e2.len() - 1], "1"),
        Row::measured("l2_error_3d_finest", e3[e3.len() - 1], "1"),
    ])
}

fn mms_p1(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    mms_space(ctx, Order::P1)
}

fn mms_p2(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    mms_space(ctx, Order::P2)
}

/// `u(x, t) = g(t)·x(1 − x)`, `g = 1 + sin 2t`, is in the P2 space at every t, so the
/// semi-discrete Galerkin solution (consistent mass) is exact and the error at t = 1 is
/// that of the time integrator alone. Source `f = g'φ − gφ'' = 2cos(2t)·φ + 2g`.
fn mms_time(ctx: &Context, scheme: Scheme, expected: f64) -> Result<Vec<Row>, CaseError> {
    let g = |t: f64| 1.0 + (2.0 * t).sin();
    let phi = |p: &Point3<f64>| p.x * (1.0 - p.x);
    let mesh =
        Arc::new(generate::rectangle([0.0; 2], [1.0; 2], [2, 2], None).map_err(err("mesh"))?);
    let space = Arc::new(FunctionSpace::new(mesh, Order::P2));
    let bcs = vec![
        Boundary::Dirichlet {
            tag: generate::XMIN,
            temperature: 0.0,
        },
        Boundary::Dirichlet {
            tag: generate::XMAX,
            temperature: 0.0,
        },
    ];
    let source = Arc::new(FnField(move |p: &Point3<f64>, t: f64| {
        2.0 * (2.0 * t).cos() * phi(p) + 2.0 * g(t)
    }));
    let problem = HeatProblem::new(space.clone(), unit_material(), bcs)
        .and_then(|p| p.with_source(source, 0.0))
        .and_then(|p| p.with_mass(MassKind::Consistent))
        .map_err(err("problem"))?;
    // BDF2's backward-Euler start adds a second O(Δt²) term that settles slowly: the
    // sequence starts at 80 steps so that the observed order is within 0.05 of p
    let steps: Vec<usize> = if ctx.full() {
        vec![80, 160, 320, 640, 1280]
    } else {
        vec![80, 160, 320]
    };
    let mut errs = Vec::new();
    for &n in &steps {
        let init = FnField(move |p: &Point3<f64>, _t: f64| g(0.0) * phi(p));
        let mut s = HeatSolver::new(problem.clone(), scheme, &init, 0.0).map_err(err("solver"))?;
        let dt = 1.0 / n as f64;
        for _ in 0..n {
            s.step(dt).map_err(err("step"))?;
        }
        let e = space
            .dof_points()
            .iter()
            .zip(s.temperature())
            .fold(0.0f64, |m, (p, u)| m.max((u - g(1.0) * phi(p)).abs()));
        errs.push(e);
    }
    // the nodal error at t = 1 is C·Δt^p + O(Δt^{p+1}); at these steps the higher term
    // shifts the observed order by a few hundredths: ±0.1 around p
    Ok(vec![
        order_row("time_order", &errs, expected, 0.1),
        Row::measured("max_error_finest", errs[errs.len() - 1], "1"),
    ])
}

fn mms_be(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    mms_time(ctx, Scheme::BackwardEuler, 1.0)
}

fn mms_cn(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    mms_time(ctx, Scheme::CrankNicolson { damped_steps: 2 }, 2.0)
}

fn mms_bdf2(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    mms_time(ctx, Scheme::Bdf2, 2.0)
}

/// Complementary error function, `|ε| < 1.2e-7` relative (Press et al., Numerical
/// Recipes, 2nd ed., §6.2, `erfcc`, a Chebyshev fit).
pub fn erfc(x: f64) -> f64 {
    let z = x.abs();
    let t = 1.0 / (1.0 + 0.5 * z);
    let ans = t
        * (-z * z - 1.265_512_23
            + t * (1.000_023_68
                + t * (0.374_091_96
                    + t * (0.096_784_18
                        + t * (-0.186_288_06
                            + t * (0.278_868_07
                                + t * (-1.135_203_98
                                    + t * (1.488_515_87
                                        + t * (-0.822_152_23 + t * 0.170_872_77)))))))))
            .exp();
    if x >= 0.0 { ans } else { 2.0 - ans }
}

/// `ierfc z = e^{−z²}/√π − z·erfc z`.
fn ierfc(z: f64) -> f64 {
    (-z * z).exp() / PI.sqrt() - z * erfc(z)
}

fn semi_infinite_flux(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    // asphalt-like: k = 2 W/(m·K), ρc = 2·10⁶ J/(m³·K), α = 1e-6 m²/s; q = 1 kW/m² for 600 s
    let (k, rho, c, q, t_end) = (2.0, 2000.0, 1000.0, 1000.0, 600.0);
    let alpha = k / (rho * c);
    let depth = 0.3; // 12 √(αt): the far face sees < 1e-30 of the surface rise
    let (n, ratio, steps) = if ctx.full() {
        (120, 20.0, 1200)
    } else {
        (40, 20.0, 300)
    };
    let grading = Grading {
        axis: 0,
        toward_max: true,
        ratio,
    };
    let mesh = Arc::new(
        generate::rectangle([0.0, 0.0], [depth, 0.01], [n, 1], Some(grading))
            .map_err(err("mesh"))?,
    );
    let space = Arc::new(FunctionSpace::new(mesh, Order::P2));
    let mats = BTreeMap::from([(1, Material::new(k, rho, c).map_err(err("material"))?)]);
    let bcs = vec![Boundary::Flux {
        tag: generate::XMAX,
        flux: q,
    }];
    let problem = HeatProblem::new(space.clone(), mats, bcs).map_err(err("problem"))?;
    let mut s = HeatSolver::new(
        problem,
        Scheme::CrankNicolson { damped_steps: 4 },
        &Constant(0.0),
        0.0,
    )
    .map_err(err("solver"))?;
    let dt = t_end / steps as f64;
    for _ in 0..steps {
        s.step(dt).map_err(err("step"))?;
    }
    let u = fem_core::FeFunction::new(
        space.clone(),
        Arc::new(fem_core::Locator::new(space.mesh().clone())),
        s.temperature().to_vec(),
    )
    .map_err(err("field"))?;
    let sq = (alpha * t_end).sqrt();
    let mut rows = Vec::new();
    for z in [0.0, 0.01, 0.02] {
        let exact = 2.0 * q * sq / k * ierfc(z / (2.0 * sq));
        let v = u.value(&Point3::new(depth - z, 0.005, 0.0), t_end);
        // the required 1 % bound; the discretisation error here is ~1e-3 (quick) or less
        rows.push(Row::relative(
            &format!("temperature_rise_depth_{}mm", (z * 1000.0) as i32),
            v,
            exact,
            0.01,
            "K",
        ));
    }
    Ok(rows)
}

/// Roots `ζ_n tan ζ_n = Bi` in `((n−1)π, (n−1)π + π/2)`, by bisection.
fn slab_roots(bi: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| {
            let (mut a, mut b) = (i as f64 * PI + 1e-12, i as f64 * PI + PI / 2.0 - 1e-12);
            let f = |z: f64| z * z.sin() - bi * z.cos();
            for _ in 0..200 {
                let m = 0.5 * (a + b);
                if f(a) * f(m) <= 0.0 { b = m } else { a = m }
            }
            0.5 * (a + b)
        })
        .collect()
}

/// `θ/θ0 = Σ C_n e^{−ζ_n² Fo} cos(ζ_n x/L)`, `C_n = 4 sin ζ_n / (2ζ_n + sin 2ζ_n)`.
pub fn slab_series(bi: f64, fo: f64, x_over_l: f64) -> f64 {
    slab_roots(bi, 200)
        .iter()
        .map(|&z| {
            4.0 * z.sin() / (2.0 * z + (2.0 * z).sin()) * (-z * z * fo).exp() * (z * x_over_l).cos()
        })
        .sum()
}

/// The row of the convective slab at `x/L` and `Fo`: the drop `1 − θ/θ0` from the
/// initial value against the series' drop, within the required 1 %. Comparing the drop,
/// not `θ/θ0` itself, matters where little has changed: at Bi = 0.1, Fo = 0.2 the centre
/// is still at θ/θ0 = 0.994, which a solution that never moved would match to 0.6 %.
fn slab_row(bi: f64, fo: f64, name: &str, x_over_l: f64, theta: f64) -> Row {
    Row::relative(
        &format!("theta_drop_bi{bi}_fo{fo}_{name}"),
        1.0 - theta,
        1.0 - slab_series(bi, fo, x_over_l),
        0.01,
        "1",
    )
}

fn slab_convection(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    // L = 1, k = 1, ρc = 1: Fo = t, Bi = h; insulated at x = 0, convection at x = 1
    let (n, steps_per_unit) = if ctx.full() { (80, 4000) } else { (20, 400) };
    let mesh =
        Arc::new(generate::rectangle([0.0, 0.0], [1.0, 0.05], [n, 1], None).map_err(err("mesh"))?);
    let space = Arc::new(FunctionSpace::new(mesh, Order::P2));
    let loc = Arc::new(fem_core::Locator::new(space.mesh().clone()));
    let mut rows = Vec::new();
    for bi in [0.1, 10.0] {
        let bcs = vec![Boundary::convection(generate::XMAX, bi, 0.0)];
        let problem =
            HeatProblem::new(space.clone(), unit_material(), bcs).map_err(err("problem"))?;
        // the sudden exposure at t = 0 is discontinuous data: damped start
        let mut s = HeatSolver::new(
            problem,
            Scheme::CrankNicolson { damped_steps: 4 },
            &Constant(1.0),
            0.0,
        )
        .map_err(err("solver"))?;
        let dt = 1.0 / steps_per_unit as f64;
        let mut done = 0;
        for fo in [0.2, 0.5] {
            let target = (fo * steps_per_unit as f64).round() as usize;
            while done < target {
                s.step(dt).map_err(err("step"))?;
                done += 1;
            }
            let u = fem_core::FeFunction::new(space.clone(), loc.clone(), s.temperature().to_vec())
                .map_err(err("field"))?;
            for (name, x) in [("centre", 0.0), ("surface", 1.0)] {
                let v = u.value(&Point3::new(x, 0.025, 0.0), s.time());
                rows.push(slab_row(bi, fo, name, x, v));
            }
        }
    }
    Ok(rows)
}

/// What an energy-balance run measured.
struct EnergyRun {
    /// Heat stored, `∫H(T_end) dV − ∫H(T_0) dV`, J/m.
    stored: f64,
    /// Heat lost through the surface (trapezoid in time), J/m.
    loss: f64,
    /// Heat put in, `∫q dV dt` from the closed form, J/m.
    input: f64,
    /// Heat put in by the discrete load, `Σ_n Δt Σ_i F_i(t_n)` (what backward Euler and
    /// BDF2 add), J/m.
    input_discrete: f64,
    /// Highest DOF temperature reached at the end, °C.
    t_max: f64,
}

/// The moving-source scene of `heat-energy-balance` with the material `mat`, with the
/// surface losses or insulated.
fn energy_run(
    ctx: &Context,
    mat: Material,
    q0: f64,
    surface: bool,
    picard_tol: f64,
) -> Result<EnergyRun, CaseError> {
    // a 2D section (x along the travel, y up) of a 0.4 × 0.1 m asphalt layer, source
    // q = Q0·exp(−(x − x0 − vt)²/r²)·exp(−(0.1 − y)/δ) moving at v, convection and radiation
    // on top, insulated elsewhere
    let (r, delta, v, x0, t_end) = (0.01, 0.01, 0.002, 0.1, 100.0);
    let (nx, ny, steps) = if ctx.full() {
        (160, 40, 400)
    } else {
        (80, 20, 100)
    };
    let mesh = Arc::new(
        generate::rectangle(
            [0.0, 0.0],
            [0.4, 0.1],
            [nx, ny],
            Some(Grading {
                axis: 1,
                toward_max: true,
                ratio: 4.0,
            }),
        )
        .map_err(err("mesh"))?,
    );
    let space = Arc::new(FunctionSpace::new(mesh, Order::P1));
    let mats = BTreeMap::from([(1, mat)]);
    let bcs = if surface {
        vec![Boundary::Surface {
            tag: generate::YMAX,
            h: heat_fem::convection_alford(8.0 / 3.6),
            air: 10.0,
            emissivity: 0.95,
            sky: 10.0,
        }]
    } else {
        vec![]
    };
    let source = Arc::new(fem_core::Moving::new(
        FnField(move |p: &Point3<f64>, _t: f64| {
            q0 * (-(p.x * p.x) / (r * r)).exp() * (-(0.1 - p.y) / delta).exp()
        }),
        nalgebra::Vector3::new(v, 0.0, 0.0),
        Point3::new(x0, 0.0, 0.0),
    ));
    let problem = HeatProblem::new(space.clone(), mats, bcs)
        .and_then(|p| p.with_source(source, v))
        .and_then(|p| p.with_picard(picard_tol, 50))
        .map_err(err("problem"))?;
    let mut s =
        HeatSolver::new(problem, Scheme::Bdf2, &Constant(20.0), 0.0).map_err(err("solver"))?;
    let e0 = s.problem().stored_heat(s.temperature());
    let dt = t_end / steps as f64;
    let mut loss = 0.0;
    let mut l_prev = s.problem().boundary_loss(s.temperature());
    let mut input_discrete = 0.0;
    for _ in 0..steps {
        s.step(dt).map_err(err("step"))?;
        input_discrete += dt * s.problem().source_power(s.time()).map_err(err("power"))?;
        let l = s.problem().boundary_loss(s.temperature());
        loss += 0.5 * dt * (l_prev + l); // trapezoid in time
        l_prev = l;
    }
    let stored = s.problem().stored_heat(s.temperature()) - e0;
    // closed form: ∫∫ q dx dy = Q0·r√π·δ(1 − e^{−0.1/δ}) (the Gaussian is > 0.1 m from the
    // ends at all times, its tails there < e^{−100})
    let power = q0 * r * PI.sqrt() * delta * (1.0 - (-0.1f64 / delta).exp());
    Ok(EnergyRun {
        stored,
        loss,
        input: power * t_end,
        input_discrete,
        t_max: s.temperature().iter().cloned().fold(f64::MIN, f64::max),
    })
}

fn energy_balance(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    let mat = Material::new(2.0, 2000.0, 1000.0).map_err(err("material"))?;
    let run = energy_run(ctx, mat, 2.0e6, true, 1e-6)?;
    Ok(vec![
        // the required 0.5 % bound
        Row::relative(
            "energy_in_vs_stored_plus_lost",
            run.stored + run.loss,
            run.input,
            0.005,
            "J/m",
        ),
        Row::measured("stored", run.stored, "J/m"),
        Row::measured("lost_through_surface", run.loss, "J/m"),
    ])
}

/// ρc(T) of the variable-capacity energy balance: 1e6 J/(m³K) at 20 °C rising linearly
/// threefold to 3e6 at 40 °C (a range the moving source's track exceeds).
const VARIABLE_CAPACITY: [(f64, f64); 2] = [(20.0, 1.0e6), (40.0, 3.0e6)];

fn energy_balance_variable_capacity(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    let mat = Material::new(2.0, 2000.0, 1000.0)
        .and_then(|m| m.with_capacity(heat_fem::Capacity::table(VARIABLE_CAPACITY.to_vec())?))
        .map_err(err("material"))?;
    // a source 4× stronger than in heat-energy-balance, so that the track heats past 40 °C
    let with_losses = energy_run(ctx, mat.clone(), 8.0e6, true, 1e-6)?;
    let insulated = energy_run(ctx, mat, 8.0e6, false, 1e-10)?;
    // closed form: an insulated cell of ρc = c0(1 + aT) heated at constant q from T0 has
    // H(T) = c0(T + aT²/2) = H(T0) + q·t, T = (√(1 + 2aH/c0) − 1)/a
    let (c0, a, q, t0, t_end): (f64, f64, f64, f64, f64) = (1.0e6, 0.01, 2.0e6, 20.0, 100.0);
    let h_end = c0 * (t0 + 0.5 * a * t0 * t0) + q * t_end;
    let exact = ((1.0 + 2.0 * a * h_end / c0).sqrt() - 1.0) / a;
    let cell = Material::new(1.0, 1000.0, 1000.0)
        .and_then(|m| {
            m.with_capacity(heat_fem::Capacity::table(vec![
                (0.0, c0),
                (200.0, c0 * (1.0 + 200.0 * a)),
            ])?)
        })
        .map_err(err("cell material"))?;
    let mesh = Arc::new(
        generate::rectangle([0.0, 0.0], [1.0, 1.0], [4, 4], None).map_err(err("cell mesh"))?,
    );
    let space = Arc::new(FunctionSpace::new(mesh, Order::P2));
    let problem = HeatProblem::new(space, BTreeMap::from([(1, cell)]), vec![])
        .and_then(|p| p.with_source(Arc::new(Constant(q)), 0.0))
        .and_then(|p| p.with_picard(1e-11, 50))
        .map_err(err("cell problem"))?;
    let mut s =
        HeatSolver::new(problem, Scheme::Bdf2, &Constant(t0), 0.0).map_err(err("cell solver"))?;
    for _ in 0..10 {
        s.step(t_end / 10.0).map_err(err("cell step"))?;
    }
    // the DOF temperature farthest from the closed form
    let worst = s.temperature().iter().cloned().fold(exact, |w, v| {
        if (v - exact).abs() > (w - exact).abs() {
            v
        } else {
            w
        }
    });
    let rc = |t: f64| {
        let (a, b) = (VARIABLE_CAPACITY[0], VARIABLE_CAPACITY[1]);
        a.1 + (b.1 - a.1) * ((t - a.0) / (b.0 - a.0)).clamp(0.0, 1.0)
    };
    Ok(vec![
        // the required 0.5 % bound, as for the constant capacity (the trapezoid on the
        // surface loss is the only approximation in the balance)
        Row::relative(
            "energy_in_vs_stored_plus_lost",
            with_losses.stored + with_losses.loss,
            with_losses.input,
            0.005,
            "J/m",
        ),
        // insulated: ∫H dV rises by exactly the heat the discrete load puts in; 1e-9
        // relative bounds 100 steps of a last iteration change of 1e-10 K on ≤ 3e6
        // J/(m³K) over 0.04 m² (3e-3 J/m of 3.5e4 J/m would be 1e-7, but the residual
        // falls faster than the change: measured at rounding level)
        Row::relative(
            "insulated_enthalpy_gain_vs_discrete_heat_in",
            insulated.stored,
            insulated.input_discrete,
            1e-9,
            "J/m",
        ),
        // and against the closed-form ∫q dV dt: the quadrature of the 10 mm Gaussian on
        // 5 mm elements errs by about 2e-6 (quick) relative; 1e-4 bounds it
        Row::relative(
            "insulated_enthalpy_gain_vs_heat_in",
            insulated.stored,
            insulated.input,
            1e-4,
            "J/m",
        ),
        // the field crosses the whole table: ρc(T_max)/ρc(20 °C) = 3
        Row::range(
            "capacity_ratio_over_the_run",
            rc(insulated.t_max) / rc(20.0),
            Some(3.0 - 1e-12),
            None,
            "1",
        ),
        Row::measured("max_temperature_insulated", insulated.t_max, "°C"),
        Row::measured("stored", with_losses.stored, "J/m"),
        Row::measured("lost_through_surface", with_losses.loss, "J/m"),
        // uniform field: exact in space, and each BDF2 step adds q·Δt of enthalpy exactly;
        // the bound is the iteration tolerance 1e-11 K with margin
        Row::absolute("insulated_cell_temperature", worst, exact, 1e-8, "°C"),
    ])
}

/// Temperature rise of a Gaussian source `q0·exp(−r²/a²)` (W/m³) switched on at `t = 0`
/// and moving at `v` along `x`, in infinite space, at the point `(ξ, ρ)` of the source
/// frame (`ξ` along the motion, `ρ` off axis), after time `t` (`t = ∞`: quasi-steady):
///
/// `ΔT = (q0/ρc) ∫₀ᵗ (a²/(a² + 4ατ))^{3/2} exp(−((ξ + vτ)² + ρ²)/(a² + 4ατ)) dτ`
///
/// (superposition of the Gaussian heat kernel; Eagar & Tsai 1983 for the surface form).
/// Its symmetric half is the solution in a half-space with an insulated surface through
/// the source centre, of power `Q = q0 π^{3/2} a³/2`; as `a → 0` and `t → ∞` it is
/// Rosenthal's `Q/(2πkR)·exp(−v(ξ + R)/2α)`. Simpson's rule on 20 000 panels.
#[allow(clippy::too_many_arguments)]
pub fn moving_gaussian(
    q0: f64,
    a: f64,
    rho_c: f64,
    alpha: f64,
    v: f64,
    xi: f64,
    rho: f64,
    t: f64,
) -> f64 {
    // beyond τ = 60·4α/v² the integrand is below e^{-60} of its scale
    let tmax = t.min(240.0 * alpha / (v * v) + (xi.abs() + rho) / v);
    let n = 20_000;
    let h = tmax / n as f64;
    let f = |tau: f64| {
        let d = a * a + 4.0 * alpha * tau;
        (a * a / d).powf(1.5) * (-((xi + v * tau).powi(2) + rho * rho) / d).exp()
    };
    let mut s = f(0.0) + f(tmax);
    for i in 1..n {
        s += if i % 2 == 1 { 4.0 } else { 2.0 } * f(i as f64 * h);
    }
    q0 / rho_c * s * h / 3.0
}

fn moving_source(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    // units: k = ρc = 1 (α = 1), v = 4: the wake length 2α/v is 0.5; a = 0.25
    let (alpha, v, a, q0): (f64, f64, f64, f64) = (1.0, 4.0, 0.25, 100.0);
    // quick: travel 1 (one time constant 4α/v²), compared with the exact transient; full:
    // travel 6 (six time constants: the transient is within 1e-3 of the quasi-steady
    // state, a row measures it), compared with the quasi-steady state, the distributed
    // Rosenthal solution. P2, 0.125 along the track (half the source radius), graded 3:1
    // toward the track across it (measured at quick size: errors 0.4–0.9 %).
    let (travel, h, ns): (f64, f64, usize) = if ctx.full() {
        (6.0, 0.125, 10)
    } else {
        (1.0, 0.125, 8)
    };
    // far faces 2.5 = 5 wake lengths from the track: the lateral decay e^{−vR/2α}/R leaves
    // e^{−10} of the source scale there
    let (behind, ahead, side) = (1.0, 1.5, 2.5);
    let x0 = 0.0;
    let xend = x0 + travel;
    let nx = ((behind + travel + ahead) / h).round() as usize;
    // graded toward the symmetry plane y = 0 and the surface z = 0 (the source's track)
    let gy = Grading {
        axis: 1,
        toward_max: false,
        ratio: 3.0,
    };
    let gz = Grading {
        axis: 2,
        toward_max: true,
        ratio: 3.0,
    };
    let mesh = generate::cuboid_graded(
        [x0 - behind, 0.0, -side],
        [xend + ahead, side, 0.0],
        [nx, ns, ns],
        &[gy, gz],
    )
    .map_err(err("mesh"))?;
    let space = Arc::new(FunctionSpace::new(Arc::new(mesh), Order::P2));
    let src = Arc::new(fem_core::Moving::new(
        FnField(move |p: &Point3<f64>, _t: f64| q0 * (-(p.coords.norm_squared()) / (a * a)).exp()),
        nalgebra::Vector3::new(v, 0.0, 0.0),
        Point3::new(x0, 0.0, 0.0),
    ));
    // insulated: the surface z = 0 (Rosenthal's adiabatic surface), the symmetry plane
    // y = 0 and the face behind the start; T = 0 on the far faces (lateral, bottom, ahead)
    let far = [generate::YMAX, generate::ZMIN, generate::XMAX]
        .into_iter()
        .map(|tag| Boundary::Dirichlet {
            tag,
            temperature: 0.0,
        })
        .collect();
    let problem = HeatProblem::new(space.clone(), unit_material(), far)
        .and_then(|p| p.with_source(src, v))
        .map_err(err("problem"))?;
    let mut s =
        HeatSolver::new(problem, Scheme::Bdf2, &Constant(0.0), 0.0).map_err(err("solver"))?;
    // half an element of travel per step (the warning threshold is one)
    let dt = h / v / 2.0;
    let steps = (travel / v / dt).round() as usize;
    for _ in 0..steps {
        let info = s.step(dt).map_err(err("step"))?;
        if !info.warnings.is_empty() {
            return Err(CaseError(info.warnings.join("; ")));
        }
    }
    let u = fem_core::FeFunction::new(
        space.clone(),
        Arc::new(fem_core::Locator::new(space.mesh().clone())),
        s.temperature().to_vec(),
    )
    .map_err(err("field"))?;
    let t_ref = if ctx.full() {
        f64::INFINITY
    } else {
        travel / v
    };
    let mut rows = Vec::new();
    // probes in the source frame (ξ, y, z) at R = 1 = 4a: lateral, below, behind, diagonal
    for (name, xi, y, z) in [
        ("lateral", 0.0, 1.0, 0.0),
        ("below", 0.0, 0.0, -1.0),
        ("behind", -1.0, 0.0, 0.0),
        ("behind_diagonal", -0.6, 0.6, -0.6),
    ] {
        let val = u.value(&Point3::new(xend + xi, y, z), s.time());
        let rho = f64::sqrt(y * y + z * z);
        let exact = moving_gaussian(q0, a, 1.0, alpha, v, xi, rho, t_ref);
        // the required 2 % bound
        rows.push(Row::relative(
            &format!("temperature_rise_{name}"),
            val,
            exact,
            0.02,
            "K",
        ));
    }
    // the quasi-steady point-source Rosenthal value at the lateral probe, for reference
    // (the Gaussian's finite size makes the distributed solution differ by a few %)
    let q = q0 * PI.powf(1.5) * a.powi(3) / 2.0;
    if ctx.full() {
        let transient = moving_gaussian(q0, a, 1.0, alpha, v, 0.0, 1.0, travel / v);
        let steady = moving_gaussian(q0, a, 1.0, alpha, v, 0.0, 1.0, f64::INFINITY);
        rows.push(Row::measured(
            "quasi_steady_gap_lateral",
            1.0 - transient / steady,
            "1",
        ));
    }
    rows.push(Row::measured(
        "rosenthal_point_lateral",
        q / (2.0 * PI * 1.0) * (-v * 1.0 / (2.0 * alpha)).exp(),
        "K",
    ));
    rows.push(Row::measured("dofs", space.n_dofs() as f64, "1"));
    Ok(rows)
}

// ---- benchmarks ---------------------------------------------------------------------

fn pool(threads: usize) -> Result<rayon::ThreadPool, CaseError> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| CaseError::from_err("thread pool", e))
}

fn unit_cube(n: usize, order: Order) -> Result<Arc<FunctionSpace>, CaseError> {
    let mesh = generate::cuboid([0.0; 3], [1.0; 3], [n, n, n], None).map_err(err("mesh"))?;
    Ok(Arc::new(FunctionSpace::new(Arc::new(mesh), order)))
}

fn bench_assembly(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    let mut rows = Vec::new();
    for (order, n) in [
        (Order::P1, if ctx.full() { 60 } else { 6 }),
        (Order::P2, if ctx.full() { 30 } else { 4 }),
    ] {
        let space = unit_cube(n, order)?;
        let tag = if order == Order::P1 { "p1" } else { "p2" };
        rows.push(Row::measured(
            &format!("dofs_{tag}"),
            space.n_dofs() as f64,
            "1",
        ));
        for &th in &ctx.threads {
            let p = pool(th)?;
            let (secs, _) = p.install(|| -> Result<(f64, usize), CaseError> {
                let mut best = f64::INFINITY;
                let mut nnz = 0;
                for _ in 0..3 {
                    let t0 = std::time::Instant::now();
                    let mut a = assembly::pattern(&space);
                    assembly::add_stiffness(&space, &mut a, 1.0, |_, _| 1.0)
                        .map_err(err("stiffness"))?;
                    assembly::add_mass(&space, &mut a, 1.0, |_, _| 1.0).map_err(err("mass"))?;
                    best = best.min(t0.elapsed().as_secs_f64());
                    nnz = a.nnz();
                }
                Ok((best, nnz))
            })?;
            rows.push(Row::measured(&format!("assembly_s_{tag}"), secs, "s").with_threads(th));
            rows.push(
                Row::measured(
                    &format!("dofs_per_s_{tag}"),
                    space.n_dofs() as f64 / secs,
                    "1/s",
                )
                .with_threads(th),
            );
        }
    }
    Ok(rows)
}

/// `heat-radiation-reassembly` (the case's summary). Full: 40 × 20 × 18 cells over
/// 0.4 × 0.2 × 0.18 m (16,359 DOFs); quick: 10 × 5 × 6.
fn bench_radiation_reassembly(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    let n = if ctx.full() { [40, 20, 18] } else { [10, 5, 6] };
    let (top, depth) = (0.18, 0.02);
    let mesh =
        Arc::new(generate::cuboid([0.0, 0.0, 0.0], [0.4, 0.2, top], n, None).map_err(err("mesh"))?);
    let space = Arc::new(FunctionSpace::new(mesh, Order::P1));
    let bc = vec![Boundary::Surface {
        tag: generate::ZMAX,
        h: 10.0,
        air: 20.0,
        emissivity: 0.9,
        sky: 0.0,
    }];
    // The coil parked over the middle: 1 MW/m³ under a 0.2 × 0.1 m footprint, decaying
    // as exp(−d/2 cm) with the depth d (the skin depth's order in the mix).
    let src = Arc::new(FnField(move |p: &Point3<f64>, _t: f64| {
        let inside = (p.x - 0.2).abs() < 0.1 && (p.y - 0.1).abs() < 0.05;
        if inside {
            1.0e6 * (-(top - p.z) / depth).exp()
        } else {
            0.0
        }
    }));
    let materials = BTreeMap::from([(
        1,
        Material::new(1.5, 2200.0, 900.0).map_err(err("material"))?,
    )]);
    let problem = HeatProblem::new(space.clone(), materials, bc)
        .map_err(err("problem"))?
        .with_source(src, 0.0)
        .map_err(err("source"))?;
    let mut rows = vec![Row::measured("dofs", space.n_dofs() as f64, "1")];
    let (dt, steps) = (2.0, 60);
    let mut fields = Vec::new();
    for &th in &ctx.threads {
        let p = pool(th)?;
        for (tag, full) in [("split", false), ("full", true)] {
            let problem = problem.clone().with_full_reassembly(full);
            let (secs, iterations, t) = p.install(|| -> Result<_, CaseError> {
                let t0 = std::time::Instant::now();
                let mut s = HeatSolver::new(problem, Scheme::BackwardEuler, &Constant(60.0), 0.0)
                    .map_err(err("solver"))?;
                let mut iterations = 0;
                for _ in 0..steps {
                    iterations += s.step(dt).map_err(err("step"))?.iterations;
                }
                Ok((
                    t0.elapsed().as_secs_f64(),
                    iterations,
                    s.temperature().to_vec(),
                ))
            })?;
            rows.push(Row::measured(&format!("heating_s_{tag}"), secs, "s").with_threads(th));
            rows.push(
                Row::measured(&format!("picard_iterations_{tag}"), iterations as f64, "1")
                    .with_threads(th),
            );
            fields.push((th, tag, secs, t));
        }
        let split = fields.iter().rev().find(|f| f.0 == th && f.1 == "split");
        let full = fields.iter().rev().find(|f| f.0 == th && f.1 == "full");
        if let (Some(a), Some(b)) = (split, full) {
            rows.push(Row::measured("speedup_split_over_full", b.2 / a.2, "1").with_threads(th));
        }
    }
    let surface_max = fields
        .first()
        .map_or(f64::NAN, |f| f.3.iter().copied().fold(f64::MIN, f64::max));
    rows.push(Row::measured("max_temperature_split", surface_max, "C"));
    // The two paths reach the same Picard fixed point (tolerance 1e-6 K per iteration):
    // their fields differ by at most a few times that.
    let worst = fields
        .iter()
        .flat_map(|a| fields.iter().map(move |b| (a, b)))
        .map(|(a, b)| {
            a.3.iter()
                .zip(&b.3)
                .map(|(x, y)| (x - y).abs())
                .fold(0.0, f64::max)
        })
        .fold(0.0, f64::max);
    rows.push(Row::checked(
        "max_difference_between_paths",
        worst,
        "K",
        crate::record::Check::Absolute {
            reference: 0.0,
            tolerance: 1e-5,
        },
    ));
    Ok(rows)
}

/// The peer script, looked up beside the workspace (`../shared/peers/`).
fn peer_script(name: &str) -> Option<std::path::PathBuf> {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).parent()?;
    [
        root.join("../shared/peers").join(name),
        root.join("shared/peers").join(name),
    ]
    .into_iter()
    .find(|p| p.exists())
}

/// Runs the scikit-fem peer's `run(n, solver)` for the given sizes; returns its lines.
fn run_skfem(sizes: &[(usize, &str)]) -> Option<Vec<String>> {
    let script = peer_script("skfem_heat3d.py")?;
    let calls: String = sizes
        .iter()
        .map(|(n, s)| format!("run({n}, '{s}')\n"))
        .collect();
    let code = format!(
        "src = open({:?}).read().split('for n, s in')[0]\nexec(src)\n{calls}",
        script.display().to_string()
    );
    let out = std::process::Command::new("python3")
        .arg("-c")
        .arg(code)
        .output()
        .ok()?;
    if !out.status.success() {
        return None;
    }
    Some(
        String::from_utf8_lossy(&out.stdout)
            .lines()
            .map(str::to_owned)
            .collect(),
    )
}

fn field_of(line: &str, key: &str) -> Option<f64> {
    line.split_whitespace()
        .find_map(|w| w.strip_prefix(&format!("{key}=")))
        .and_then(|v| v.parse().ok())
}

fn bench_solve_3d(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    // n cells per side: (n + 1)³ DOFs ≈ 1.1e4, 1.0e5, 1.0e6
    let sizes: Vec<usize> = if ctx.full() {
        vec![21, 46, 99]
    } else {
        vec![8]
    };
    let mut rows = Vec::new();
    for &n in &sizes {
        let t0 = std::time::Instant::now();
        let space = unit_cube(n, Order::P1)?;
        let t_mesh = t0.elapsed().as_secs_f64();
        // M + Δt K on one pattern
        let mut a = assembly::pattern(&space);
        assembly::add_mass(&space, &mut a, 1.0, |_, _| 1.0).map_err(err("mass"))?;
        assembly::add_stiffness(&space, &mut a, 1e-3, |_, _| 1.0).map_err(err("stiffness"))?;
        let b = assembly::load(&space, &Constant(1.0), 0.0).map_err(err("load"))?;
        let t_asm = t0.elapsed().as_secs_f64();
        let nd = space.n_dofs();
        let tag = format!("n{nd}");
        rows.push(Row::measured(&format!("assemble_s_{tag}"), t_asm, "s"));
        rows.push(Row::measured(
            &format!("mesh_and_space_s_{tag}"),
            t_mesh,
            "s",
        ));
        let relres = |x: &[f64]| {
            let mut r = vec![0.0; nd];
            a.mul_vec_sym(x, &mut r);
            let num: f64 = r.iter().zip(&b).map(|(p, q)| (p - q) * (p - q)).sum();
            let den: f64 = b.iter().map(|q| q * q).sum();
            (num / den).sqrt()
        };
        let mut kinds = vec![(
            "cg_ic0",
            fem_core::SolverKind::Cg {
                preconditioner: fem_core::Preconditioner::Ic0,
                rtol: 1e-10,
                max_iter: 10_000,
            },
        )];
        // The factor's size from the symbolic analysis, at every size: it says why the
        // direct solver is not run at 1e6 DOFs (16 B per nonzero: value + row index).
        let factor_nnz = fem_core::cholesky_factor_nonzeros(&a).map_err(err("symbolic"))?;
        rows.push(Row::measured(
            &format!("cholesky_factor_nonzeros_{tag}"),
            factor_nnz as f64,
            "1",
        ));
        let factor_bytes = 16.0 * factor_nnz as f64;
        rows.push(Row::measured(
            &format!("cholesky_factor_bytes_{tag}"),
            factor_bytes,
            "B",
        ));
        // Run the direct solver only where its factor fits in a third of the machine's
        // memory beside the matrix, the mesh and the CG run (24 GiB here).
        if factor_bytes < 8.0 * 1024f64.powi(3) {
            kinds.insert(0, ("cholesky", fem_core::SolverKind::Cholesky));
        }
        // the direct solver on each thread count (faer's own threads); CG on one
        let mut runs: Vec<(&str, fem_core::SolverKind, usize)> = Vec::new();
        for (name, kind) in kinds {
            if matches!(kind, fem_core::SolverKind::Cholesky) {
                runs.extend(ctx.threads.iter().map(|&t| (name, kind, t)));
            } else {
                runs.push((name, kind, 1));
            }
        }
        for (name, kind, threads) in runs {
            let t1 = std::time::Instant::now();
            let solver = fem_core::LinearSolver::new(&a, fem_core::SolverOptions { kind, threads })
                .map_err(err("factor"))?;
            let mut x = vec![0.0; nd];
            let info = solver.solve_into(&b, &mut x).map_err(err("solve"))?;
            let secs = t1.elapsed().as_secs_f64();
            rows.push(
                Row::measured(&format!("solve_s_{name}_{tag}"), secs, "s").with_threads(threads),
            );
            rows.push(
                Row::measured(&format!("rel_residual_{name}_{tag}"), relres(&x), "1")
                    .with_threads(threads),
            );
            if info.iterations > 0 {
                rows.push(Row::measured(
                    &format!("cg_iterations_{tag}"),
                    info.iterations as f64,
                    "1",
                ));
            }
            rows.push(
                Row::measured(
                    &format!("peak_rss_after_{name}_{tag}"),
                    crate::driver::peak_rss_bytes(),
                    "B",
                )
                .with_threads(threads),
            );
        }
    }
    if ctx.peers {
        let peer_sizes: Vec<(usize, &str)> = sizes
            .iter()
            .flat_map(|&n| {
                if n < 60 {
                    vec![(n, "direct"), (n, "amg")]
                } else {
                    vec![(n, "amg")]
                }
            })
            .collect();
        match run_skfem(&peer_sizes) {
            Some(lines) => {
                for l in lines {
                    let (Some(d), Some(a), Some(s)) = (
                        field_of(&l, "dofs"),
                        field_of(&l, "assemble_s"),
                        field_of(&l, "solve_s"),
                    ) else {
                        continue;
                    };
                    let solver = if l.contains("solver=direct") {
                        "superlu"
                    } else {
                        "amg_cg"
                    };
                    rows.push(Row::measured(
                        &format!("peer_skfem_assemble_s_{solver}_n{}", d as usize),
                        a,
                        "s",
                    ));
                    rows.push(Row::measured(
                        &format!("peer_skfem_solve_s_{solver}_n{}", d as usize),
                        s,
                        "s",
                    ));
                }
            }
            None => rows.push(Row::measured("peer_skfem_unavailable", 1.0, "1")),
        }
    }
    Ok(rows)
}

/// Mid-depth temperature of the cooling scene after `minutes`, by the 1D column.
fn cooling_column(
    nl: usize,
    nb: usize,
    dt: f64,
    scheme: Scheme,
    minutes: f64,
) -> Result<f64, CaseError> {
    let sc = CoolingScene::new();
    let layers = [
        heat_fem::Layer {
            thickness: sc.lift,
            material: Material::pavecool_dense_graded(),
            elements: nl,
        },
        heat_fem::Layer {
            thickness: sc.base,
            material: Material::pavecool_asphalt_base(),
            elements: nb,
        },
    ];
    let col = heat_fem::Column::new(
        &layers,
        Some(sc.top.clone()),
        None,
        MassKind::Lumped,
        scheme,
        sc.lift_c,
    )
    .map_err(err("column"))?;
    let mut col = col
        .with_layer_temperatures(&[sc.lift_c, sc.base_c])
        .map_err(err("column initial"))?;
    let n = (minutes * 60.0 / dt).round() as usize;
    for _ in 0..n {
        col.step(dt).map_err(err("column step"))?;
    }
    Ok(col.temperature_at(sc.lift / 2.0))
}

/// The same by the 3D model on a 0.2 × 0.2 m patch, `nz` elements over the depth.
fn cooling_3d(
    order: Order,
    nz: usize,
    dt: f64,
    scheme: Scheme,
    minutes: f64,
) -> Result<f64, CaseError> {
    let sc = CoolingScene::new();
    let top_z = sc.lift + sc.base;
    let mut mesh =
        generate::cuboid([0.0; 3], [0.2, 0.2, top_z], [1, 1, nz], None).map_err(err("mesh"))?;
    let lift_bottom = sc.base;
    mesh.retag_regions(|c, _| if c.z > lift_bottom { 1 } else { 2 });
    let space = Arc::new(FunctionSpace::new(Arc::new(mesh), order));
    let mats = BTreeMap::from([
        (1, Material::pavecool_dense_graded()),
        (2, Material::pavecool_asphalt_base()),
    ]);
    let problem =
        HeatProblem::new(space.clone(), mats, vec![sc.top.clone()]).map_err(err("problem"))?;
    let (lc, bc) = (sc.lift_c, sc.base_c);
    let init = FnField(move |p: &Point3<f64>, _t: f64| step_value(-p.z, -lift_bottom, lc, bc));
    let mut s = HeatSolver::new(problem, scheme, &init, 0.0).map_err(err("solver"))?;
    let n = (minutes * 60.0 / dt).round() as usize;
    for _ in 0..n {
        s.step(dt).map_err(err("step"))?;
    }
    let u = fem_core::FeFunction::new(
        space.clone(),
        Arc::new(fem_core::Locator::new(space.mesh().clone())),
        s.temperature().to_vec(),
    )
    .map_err(err("field"))?;
    Ok(u.value(&Point3::new(0.1, 0.1, top_z - sc.lift / 2.0), 0.0))
}

/// Unknowns of the 3D cooling model with `nz` layers of elements.
fn cooling_3d_dofs(order: Order, nz: usize) -> Result<usize, CaseError> {
    let sc = CoolingScene::new();
    let mesh = generate::cuboid([0.0; 3], [0.2, 0.2, sc.lift + sc.base], [1, 1, nz], None)
        .map_err(err("mesh"))?;
    Ok(FunctionSpace::new(Arc::new(mesh), order).n_dofs())
}

fn bench_speed_accuracy(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    let minutes = if ctx.full() { 20.0 } else { 2.0 };
    let timed = |f: &dyn Fn() -> Result<f64, CaseError>| -> Result<(f64, f64), CaseError> {
        let t0 = std::time::Instant::now();
        let v = f()?;
        Ok((v, t0.elapsed().as_secs_f64()))
    };
    // converged reference: the column with 0.25 mm elements in the lift and Δt = 1 s
    let (reference, t_ref) = timed(&|| cooling_column(200, 480, 1.0, Scheme::Bdf2, minutes))?;
    let mut rows = vec![
        Row::measured("reference_mid_depth", reference, "°C"),
        Row::measured("reference_time", t_ref, "s"),
        Row::measured("reference_dofs", (200 + 480 + 1) as f64, "1"),
    ];
    let cn = Scheme::CrankNicolson { damped_steps: 4 };
    let mut choice = |name: String,
                      dofs: usize,
                      f: &dyn Fn() -> Result<f64, CaseError>|
     -> Result<(), CaseError> {
        let (v, t) = timed(f)?;
        rows.push(Row::measured(
            &format!("{name}_error"),
            (v - reference).abs(),
            "K",
        ));
        rows.push(Row::measured(&format!("{name}_time"), t, "s"));
        rows.push(Row::measured(&format!("{name}_dofs"), dofs as f64, "1"));
        Ok(())
    };
    for (nl, nb) in [(5, 12), (10, 24), (25, 60)] {
        for (sname, scheme) in [
            ("be", Scheme::BackwardEuler),
            ("cn", cn),
            ("bdf2", Scheme::Bdf2),
        ] {
            for dt in [60.0, 20.0, 5.0] {
                // a column of nl + nb elements has nl + nb + 1 nodes
                choice(
                    format!("column_{sname}_h{}mm_dt{dt}s", 50 / nl),
                    nl + nb + 1,
                    &|| cooling_column(nl, nb, dt, scheme, minutes),
                )?;
            }
        }
    }
    for (order, oname, nzs) in [
        (Order::P1, "p1", [14usize, 35, 70]),
        (Order::P2, "p2", [7, 14, 35]),
    ] {
        for nz in nzs {
            choice(
                format!("3d_{oname}_nz{nz}_bdf2_dt20s"),
                cooling_3d_dofs(order, nz)?,
                &|| cooling_3d(order, nz, 20.0, Scheme::Bdf2, minutes),
            )?;
        }
    }
    let p2_14 = cooling_3d_dofs(Order::P2, 14)?;
    choice("3d_p2_nz14_be_dt20s".into(), p2_14, &|| {
        cooling_3d(Order::P2, 14, 20.0, Scheme::BackwardEuler, minutes)
    })?;
    choice("3d_p2_nz14_bdf2_dt60s".into(), p2_14, &|| {
        cooling_3d(Order::P2, 14, 60.0, Scheme::Bdf2, minutes)
    })?;
    Ok(rows)
}

/// Halton point `i` in bases 2, 3, 5 (a deterministic, well-spread set).
fn halton(i: usize) -> [f64; 3] {
    let radical = |mut i: usize, b: usize| {
        let (mut f, mut r) = (1.0, 0.0);
        while i > 0 {
            f /= b as f64;
            r += f * (i % b) as f64;
            i /= b;
        }
        r
    };
    [radical(i + 1, 2), radical(i + 1, 3), radical(i + 1, 5)]
}

fn bench_field_sampling(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    let (n, npts) = if ctx.full() { (20, 100_000) } else { (4, 1000) };
    let space = unit_cube(n, Order::P2)?;
    let values = space.interpolate(|p| 20.0 + 100.0 * p.x * p.y * (1.0 - p.z));
    let loc = Arc::new(fem_core::Locator::new(space.mesh().clone()));
    let field =
        fem_core::FeFunction::new(space.clone(), loc.clone(), values).map_err(err("field"))?;
    let pts: Vec<Point3<f64>> = (0..npts)
        .map(|i| {
            let h = halton(i);
            Point3::new(h[0], h[1], h[2])
        })
        .collect();
    let mut rows = vec![
        Row::measured("points", npts as f64, "1"),
        Row::measured("cells", space.mesh().n_cells() as f64, "1"),
    ];
    for &th in &ctx.threads {
        let p = pool(th)?;
        p.install(|| {
            let t0 = std::time::Instant::now();
            let cache = loc.cache(&pts);
            let t_cache = t0.elapsed().as_secs_f64();
            let mut out = vec![0.0; npts];
            let reps = 20;
            let t1 = std::time::Instant::now();
            for _ in 0..reps {
                field.values_cached(&cache, &mut out);
            }
            let t_eval = t1.elapsed().as_secs_f64() / reps as f64;
            let t2 = std::time::Instant::now();
            let mut s = 0.0;
            for x in &pts {
                s += field.value(x, 0.0);
            }
            let t_unc = t2.elapsed().as_secs_f64();
            rows.push(Row::measured("cache_build_s", t_cache, "s").with_threads(th));
            rows.push(
                Row::measured("cached_evals_per_s", npts as f64 / t_eval, "1/s").with_threads(th),
            );
            rows.push(
                Row::measured(
                    "uncached_evals_per_s_sequential",
                    npts as f64 / t_unc,
                    "1/s",
                )
                .with_threads(th),
            );
            rows.push(Row::measured("checksum_mean", s / npts as f64, "°C"));
        });
    }
    Ok(rows)
}

/// A value that steps from `above` (for `s < at`) to `below` (for `s > at`), taking the
/// mean exactly at the step: the nodal interpolant of a discontinuous initial state then
/// carries the right heat to first order in h at the interface.
fn step_value(s: f64, at: f64, above: f64, below: f64) -> f64 {
    if (s - at).abs() <= 1e-12 * at.abs().max(1.0) {
        0.5 * (above + below)
    } else if s < at {
        above
    } else {
        below
    }
}

/// Least-squares slope of `y` against `x`.
fn slope(x: &[f64], y: &[f64]) -> f64 {
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = x.iter().map(|a| (a - mx) * (a - mx)).sum();
    sxy / sxx
}

/// The cooling scene of `heat-cooling-field`: lift and base, the surface condition.
struct CoolingScene {
    lift: f64,
    base: f64,
    lift_c: f64,
    base_c: f64,
    air: f64,
    top: Boundary,
}

impl CoolingScene {
    fn new() -> CoolingScene {
        let air = 10.0;
        CoolingScene {
            lift: 0.05,
            base: 0.30,
            lift_c: 140.0,
            base_c: 15.0,
            air,
            // 8 km/h wind (PaveCool's default), Alford/Barber h; ε = 0.95, sky at air
            // temperature (PaveCool's daytime sky)
            top: Boundary::Surface {
                tag: generate::ZMAX,
                h: heat_fem::convection_alford(8.0 / 3.6),
                air,
                emissivity: 0.95,
                sky: air,
            },
        }
    }
}

fn cooling_field(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    let sc = CoolingScene::new();
    let lift_mat = Material::pavecool_dense_graded();
    let base_mat = Material::pavecool_asphalt_base();
    let dt: f64 = if ctx.full() { 5.0 } else { 20.0 };
    let minutes: Vec<f64> = (0..=50).map(f64::from).collect();
    // 1D column
    let (nl, nb) = if ctx.full() { (50, 120) } else { (25, 60) };
    let layers = [
        heat_fem::Layer {
            thickness: sc.lift,
            material: lift_mat.clone(),
            elements: nl,
        },
        heat_fem::Layer {
            thickness: sc.base,
            material: base_mat.clone(),
            elements: nb,
        },
    ];
    let mut col = heat_fem::Column::new(
        &layers,
        Some(sc.top.clone()),
        None,
        MassKind::Lumped,
        Scheme::Bdf2,
        sc.lift_c,
    )
    .map_err(err("column"))?;
    // the base starts colder than the lift
    col = col
        .with_layer_temperatures(&[sc.lift_c, sc.base_c])
        .map_err(err("column initial"))?;
    let mut y1 = Vec::new();
    let per_min = (60.0 / dt).round() as usize;
    for m in 0..=50 {
        if m > 0 {
            for _ in 0..per_min {
                col.step(dt).map_err(err("column step"))?;
            }
        }
        y1.push((col.temperature_at(sc.lift / 2.0) - sc.air).log10());
    }
    let s1 = slope(&minutes, &y1);
    // 3D: a 0.2 × 0.2 m patch of the same layers; uniform in z with a node plane at the
    // lift–base interface (nz a multiple of 7 for 50 mm on 300 mm)
    let nz = if ctx.full() { 140 } else { 35 };
    let top_z = sc.lift + sc.base;
    let mut mesh =
        generate::cuboid([0.0; 3], [0.2, 0.2, top_z], [2, 2, nz], None).map_err(err("mesh"))?;
    let lift_bottom = sc.base;
    mesh.retag_regions(|c, _| if c.z > lift_bottom { 1 } else { 2 });
    let space = Arc::new(FunctionSpace::new(Arc::new(mesh), Order::P1));
    let mats = BTreeMap::from([(1, lift_mat), (2, base_mat)]);
    let problem =
        HeatProblem::new(space.clone(), mats, vec![sc.top.clone()]).map_err(err("problem"))?;
    let (lc, bc) = (sc.lift_c, sc.base_c);
    let init = FnField(move |p: &Point3<f64>, _t: f64| step_value(-p.z, -lift_bottom, lc, bc));
    let mut s = HeatSolver::new(problem, Scheme::Bdf2, &init, 0.0).map_err(err("solver"))?;
    let loc = Arc::new(fem_core::Locator::new(space.mesh().clone()));
    let probe = Point3::new(0.1, 0.1, top_z - sc.lift / 2.0);
    let mut y3 = Vec::new();
    for m in 0..=50 {
        if m > 0 {
            for _ in 0..per_min {
                s.step(dt).map_err(err("step"))?;
            }
        }
        let u = fem_core::FeFunction::new(space.clone(), loc.clone(), s.temperature().to_vec())
            .map_err(err("field"))?;
        y3.push((u.value(&probe, 0.0) - sc.air).log10());
    }
    let s3 = slope(&minutes, &y3);
    // ter Huerne (2004), App. I: fitted slopes −0.0093 … −0.0105 /min at mid-depth of
    // 50 mm layers; the research note accepts −0.012 … −0.008 /min since the weather of
    // the measurements is not known
    Ok(vec![
        Row::range(
            "log10_slope_column_per_min",
            s1,
            Some(-0.012),
            Some(-0.008),
            "1/min",
        ),
        Row::range(
            "log10_slope_3d_per_min",
            s3,
            Some(-0.012),
            Some(-0.008),
            "1/min",
        ),
        Row::measured(
            "mid_depth_after_50_min_column",
            10f64.powf(y1[50]) + sc.air,
            "°C",
        ),
        Row::measured(
            "mid_depth_after_50_min_3d",
            10f64.powf(y3[50]) + sc.air,
            "°C",
        ),
    ])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closed_forms_match_tabulated_values() {
        // erfc(1) = 0.157 299 207 05 (Abramowitz & Stegun, Table 7.1)
        assert!((erfc(1.0) - 0.157_299_207_05).abs() < 2e-8);
        assert!((erfc(-0.5) - 1.520_499_877_8).abs() < 2e-7);
        // first slab root for Bi = 10: ζ₁ = 1.4289 (Incropera, Table 5.1)
        assert!((slab_roots(10.0, 1)[0] - 1.4289).abs() < 1e-4);
        // at Fo = 0 the series is the uniform initial state (away from the surface)
        assert!((slab_series(1.0, 0.0, 0.5) - 1.0).abs() < 1e-2);
    }

    #[test]
    fn a_frozen_slab_solution_fails_the_slab_rows() {
        // a solver that returns its initial state θ/θ0 = 1 everywhere
        for (bi, fo, name, x) in [(0.1, 0.2, "centre", 0.0), (10.0, 0.5, "surface", 1.0)] {
            assert!(
                !slab_row(bi, fo, name, x, 1.0).ok(),
                "bi {bi} fo {fo} {name}"
            );
            // the series itself passes, and so does a drop 0.5 % off
            let exact = slab_series(bi, fo, x);
            assert!(slab_row(bi, fo, name, x, exact).ok());
            assert!(slab_row(bi, fo, name, x, 1.0 - 1.005 * (1.0 - exact)).ok());
        }
        // the weak point of comparing θ itself: frozen is within 1 % at Bi 0.1, Fo 0.2
        let centre = slab_series(0.1, 0.2, 0.0);
        assert!((1.0 - centre) / centre < 0.01, "{centre}");
    }

    #[test]
    fn orders_are_fitted_over_every_mesh() {
        // exact second-order errors e = h²: order 2 whatever the number of meshes
        let second: Vec<f64> = (0..4).map(|k| 0.25f64.powi(k)).collect();
        assert!((order_of(&second, 2.0) - 2.0).abs() < 1e-12);
        assert!(order_row("p1", &second, 2.0, 0.2).ok());
        // a first-order solver fails the second-order row
        let first: Vec<f64> = (0..4).map(|k| 0.5f64.powi(k)).collect();
        assert!(!order_row("p1", &first, 2.0, 0.2).ok());
        // right only at the finest pair (ratio 4 = order 2) after stalling: the last two
        // alone would pass; the fit over all three gives 1.08 and fails
        let stalled = [1.0f64, 0.9, 0.225];
        let last_pair = (stalled[1] / stalled[2]).ln() / 2f64.ln();
        assert!((last_pair - 2.0).abs() < 1e-12);
        let o = order_of(&stalled, 2.0);
        assert!(
            (o - 1.0 / 2f64.ln() * (1.0f64 / 0.225).ln() / 2.0).abs() < 1e-12,
            "{o}"
        );
        assert!(!order_row("p1", &stalled, 2.0, 0.2).ok());
    }
}
