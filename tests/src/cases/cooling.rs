//! Verification and benchmark cases of the column heat model of `coupling` (the lift
//! cooling during and between passes): the lift with no coil against Carslaw and
//! Jaeger's finite slab with a convective surface; the field with no losses against
//! the adiabatic induction field; the field against heat-fem's conduction in the
//! `x`–`z` section of the lift under the moving coil (the lateral conduction the
//! column leaves out); the cost of a sample against the adiabatic table.

use crate::case::{Case, CaseError, Context, err};
use crate::record::Row;
use coupling::induction::{RiseTable, calibrated_rise};
use coupling::{CoolingParams, CoolingTable, PassSchedule, Scene, TemperatureField};
use dem_core::na::Point3;
use fem_core::{Constant, FeFunction, FunctionSpace, Locator, Order, ScalarField, generate};
use heat_fem::{Boundary, HeatProblem, HeatSolver, Material, Scheme};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::collections::BTreeMap;
use std::sync::Arc;
use std::time::Instant;

const KRATE: &str = "coupling";

/// The cases of the column heat model.
pub fn cases() -> Vec<Case> {
    vec![
        Case::verify(
            KRATE,
            "coupling-cooling-slab",
            "The column model's lift with no coil (6 cm, T0 = 120 C, air 10 C, h = 26 W/(m2 K), k = 1 W/(m K), insulated bottom), and one coil pass's 20 K deposit cooling after it, against Carslaw & Jaeger's finite-slab series with a convective surface, depths 0-30 mm, times 1-600 s (quick: 1-60 s).",
            slab,
        ),
        Case::verify(
            KRATE,
            "coupling-cooling-adiabatic-limit",
            "The column field with no surface loss and no conduction against the adiabatic induction field over two heated passes of three (rest, rolling, passes gone by): equal to the column's discretisation error.",
            adiabatic_limit,
        ),
        Case::verify(
            KRATE,
            "coupling-cooling-lateral",
            "The column field as the bonds sample it (default scene's coil calibrated to +30 K at 60 C, its surface loss) against heat-fem's transient conduction in the x-z section of a 0.3 m lift under the moving coil (P1, the column's depth nodes, 1 mm along x, backward Euler in 0.5 ms steps; quick: 4 mm and 2 ms): at three points along the slab, nine depths, during the coil's passage and up to 60 s after it (quick: 10 s). For a coil long across the lane this section is the 3D field; the difference is the lateral conduction the column leaves out plus both discretisations.",
            lateral,
        ),
        Case::bench(
            KRATE,
            "coupling-cooling-cost",
            "Cost of one temperature sample at a bond: the column model (two table lookups for one heated pass, three after it) against the adiabatic table, 10^6 random bond points (quick: 10^4), median of 5 repetitions.",
            cost,
        ),
    ]
}

/// `θ/θ₀` of a slab `0 ≤ x ≤ l` insulated at `x = 0` and cooling into a medium at 0
/// through `x = l` with Biot number `bi = hl/k`, at `x* = x/l` and `Fo = αt/l²`
/// (Carslaw & Jaeger, Conduction of Heat in Solids, 2nd ed., §3.11, eq. (3.11.22)):
/// `Σ 4 sin β_n / (2β_n + sin 2β_n) · cos(β_n x*) · exp(−β_n² Fo)`, `β tan β = Bi`.
fn slab_series(bi: f64, fo: f64, xs: f64) -> f64 {
    let mut sum = 0.0;
    for n in 0..4000 {
        // β_n in (nπ, nπ + π/2), where β tan β rises from 0 to ∞: bisection.
        let (mut lo, mut hi) = (
            n as f64 * std::f64::consts::PI,
            n as f64 * std::f64::consts::PI + std::f64::consts::FRAC_PI_2,
        );
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if mid * mid.tan() < bi {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let b = 0.5 * (lo + hi);
        let decay = (-b * b * fo).exp();
        if decay < 1e-18 {
            break;
        }
        sum += 4.0 * b.sin() / (2.0 * b + (2.0 * b).sin()) * (b * xs).cos() * decay;
    }
    sum
}

fn slab(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    let end = if ctx.full() { 600.0 } else { 60.0 };
    let p = CoolingParams {
        thickness: 0.06,
        conductivity: 1.0,
        rho_c: 2300.0 * 920.0,
        h: 26.0,
        air: 10.0,
        depth_step: 1.0e-3,
    };
    let t0 = 120.0;
    let table = CoolingTable::build(&p, t0, None, 1.0, end, end).map_err(err("table"))?;
    let alpha = p.conductivity / p.rho_c;
    let bi = p.h * p.thickness / p.conductivity;
    let (mut worst, mut drop) = (0.0f64, 0.0f64);
    for &t in &[1.0, 3.0, 10.0, 30.0, 60.0, 200.0, 600.0] {
        if t > end {
            continue;
        }
        for &d in &[0.0, 0.5e-3, 1e-3, 2.5e-3, 5e-3, 10e-3, 30e-3] {
            let fo = alpha * t / (p.thickness * p.thickness);
            let want = p.air + (t0 - p.air) * slab_series(bi, fo, 1.0 - d / p.thickness);
            let got = table.base(d, t);
            worst = worst.max((got - want).abs());
            drop = drop.max(t0 - want);
        }
    }
    // One coil pass of a rise uniform over the depth, 20 K deposited over 1 ms (a
    // 1 mm ramp at 1 m/s) around age 0.5 ms: it then cools as the same series with the
    // air at 0 and θ₀ = 20 K, started at the ramp's middle.
    let (nxi, nd) = (3, 4);
    let rise = RiseTable {
        xi0: -1e-3,
        dxi: 1e-3,
        nxi,
        dd: 0.02,
        nd,
        values: (0..nxi * nd).map(|k| [20.0, 0.0, 0.0][k % nxi]).collect(),
    };
    let with = CoolingTable::build(&p, t0, Some(&rise), 1.0, end, end).map_err(err("deposit"))?;
    let mut worst_g = 0.0f64;
    for &t in &[1.0, 3.0, 10.0, 30.0, 60.0, 200.0, 600.0] {
        if t > end {
            continue;
        }
        for &d in &[0.0, 0.5e-3, 1e-3, 2.5e-3, 5e-3, 10e-3, 30e-3] {
            let fo = alpha * (t - 0.5e-3) / (p.thickness * p.thickness);
            let want = 20.0 * slab_series(bi, fo, 1.0 - d / p.thickness);
            worst_g = worst_g.max((with.deposit(d, t) - want).abs());
        }
    }
    Ok(vec![
        // The deposit's column: the same elements and steps (fine for the first 2,000
        // table steps after the coil), the ramp's 1 ms smearing of the start below
        // 1e-4 K at 1 s; measured 0.001 K. 0.005 K is 1 % of the fresh rise's surface
        // fall at 1 s (0.4 K) and five times the measured error.
        Row::range("deposit_max_abs_error", worst_g, None, Some(0.005), "K"),
        // The column: consistent P1 elements of 0.125 mm over the top 4 mm (0.5 mm
        // below), backward-Euler steps of 0.25 ms over the first 2 s, and the table
        // linear between those nodes. The earliest surface drop checked (2.3 K at 1 s,
        // over a layer √(αt) ≈ 0.7 mm) is the hardest to resolve: measured 0.006 K.
        // 0.02 K is 1 % of that drop and three times the measured error.
        Row::range("max_abs_error", worst, None, Some(0.02), "K"),
        // The check compares a real cooling: the surface falls by more than 10 K.
        Row::range("largest_drop", drop, Some(10.0), None, "K"),
    ])
}

/// A rise like the coil's: `30 e^{−d/0.02} · ½(1 − tanh(ξ/0.02))` K on a 2 mm grid
/// over ξ ∈ [−0.1, 0.1] m.
fn rise_table() -> RiseTable {
    let (xi0, dxi, nxi, dd, nd) = (-0.1, 2e-3, 101, 2e-3, 31);
    let mut values = vec![0.0; nxi * nd];
    for j in 0..nd {
        for i in 0..nxi {
            let (xi, d) = (xi0 + i as f64 * dxi, j as f64 * dd);
            values[j * nxi + i] = 30.0 * (-d / 0.02).exp() * 0.5 * (1.0 - (xi / 0.02).tanh());
        }
    }
    // Zero ahead of the last node, as the adiabatic rise is.
    for j in 0..nd {
        values[j * nxi + nxi - 1] = 0.0;
    }
    RiseTable {
        xi0,
        dxi,
        nxi,
        dd,
        nd,
        values,
    }
}

fn fields(
    h: f64,
    conductivity: f64,
) -> Result<(TemperatureField, TemperatureField, PassSchedule), CaseError> {
    let rise = rise_table();
    let (t0, lead, surface) = (60.0, 0.2, 0.06);
    // Slab of 0.5 m, the drum from 0.05 to 0.45 at 1 m/s after a 20 ms rest: the coil
    // starts at 0.25 (points behind it count as heated, ahead of it not yet) and ends
    // at 0.65, its heat (reach 0.1 m) past the slab's end.
    let schedule = PassSchedule::new(0.05, 0.45, 1.0, 0.02, 1e-4);
    let p = CoolingParams {
        thickness: 0.06,
        conductivity,
        rho_c: 2300.0 * 920.0,
        h,
        air: 10.0,
        depth_step: 1.0e-3,
    };
    let clock_end = 3.0 * schedule.pass_duration();
    let age_end = clock_end + schedule.pass_duration() + 1.0;
    let table = CoolingTable::build(&p, t0, Some(&rise), schedule.speed, clock_end, age_end)
        .map_err(err("table"))?;
    let column = TemperatureField::Column {
        t0,
        table,
        schedule,
        lead,
        heated_passes: 2,
        surface,
        return_time: 0.0,
    };
    let adiabatic = TemperatureField::Induction {
        t0,
        rise,
        schedule,
        lead,
        heated_passes: 2,
        surface,
    };
    Ok((column, adiabatic, schedule))
}

fn adiabatic_limit(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    // No surface loss and a conductivity 10⁹ times below the mix's: the diffusion time
    // over one 0.5 mm element, h²ρc/k ≈ 5·10⁸ s, against a run of 1.3 s.
    let (column, adiabatic, schedule) = fields(0.0, 1e-9)?;
    let n = if ctx.full() { 400 } else { 60 };
    let tp = schedule.pass_duration();
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let (mut worst, mut span) = (0.0f64, (f64::INFINITY, f64::NEG_INFINITY));
    for _ in 0..n {
        let t = rng.random_range(0.0..3.0 * tp);
        for _ in 0..20 {
            let x = Point3::new(rng.random_range(0.0..0.5), 0.0, rng.random_range(0.0..0.06));
            let (a, b) = (column.at(&x, t), adiabatic.at(&x, t));
            worst = worst.max((a - b).abs());
            span = (span.0.min(b), span.1.max(b));
        }
    }
    Ok(vec![
        // With no losses the two fields are the same interpolant: the column's ages are
        // the rise table's ξ nodes and its depths subdivide the rise table's, backward
        // Euler telescopes each step's deposit ΔT(a₁) − ΔT(a₀) exactly and the
        // consistent mass reproduces a deposit linear over each element exactly. What
        // is left is the residual conduction (k = 1e-9 W/(m K)) and round-off over
        // ~10⁴ steps (measured 3e-8 K); 1e-6 K is far below any interpolation error of
        // the tables (0.05 K for this rise over a 2 mm cell) and catches any lag of
        // the deposit in age or depth.
        Row::range("max_abs_difference", worst, None, Some(1e-6), "K"),
        // The fields compared span both heated passes: 60 °C to 120 °C.
        Row::range("temperature_span", span.1 - span.0, Some(55.0), None, "K"),
    ])
}

/// The coil's Joule heat in the lab frame, averaged over the backward-Euler step that
/// ends at `t` (the column model's source, module [`coupling::cooling`]):
/// `q̄ = ρc [ΔT(x − x_c(t), d) − ΔT(x − x_c(t − δ), d)]/δ` with `x_c(t) = x_0 + v t`
/// and the depth `d = −y` of the section's point `(x, y)`. Summed over the steps it
/// telescopes to the adiabatic rise at every quadrature point.
struct StepDeposit {
    rise: RiseTable,
    rho_c: f64,
    /// Coil centre at `t = 0`, m.
    x0: f64,
    /// Coil speed, m/s.
    speed: f64,
    /// Backward-Euler step the deposit is averaged over, s.
    step: f64,
}

impl StepDeposit {
    fn rise_at(&self, p: &Point3<f64>, t: f64) -> f64 {
        if t <= 0.0 {
            0.0
        } else {
            self.rise.rise(p.x - (self.x0 + self.speed * t), -p.y)
        }
    }
}

impl ScalarField for StepDeposit {
    fn value(&self, p: &Point3<f64>, t: f64) -> f64 {
        self.rho_c * (self.rise_at(p, t) - self.rise_at(p, t - self.step)) / self.step
    }
}

fn lateral(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    let (dx, dt, after) = if ctx.full() {
        (1.0e-3, 0.5e-3, 60.0)
    } else {
        (4.0e-3, 2.0e-3, 10.0)
    };
    let scene = Scene::default();
    let (t0, target, length) = (60.0, 30.0, 0.3);
    let thickness = scene.specimen.thickness;
    let (speed, rho_c) = (scene.roller.speed, scene.induction.heat_capacity);
    let (rise, _) =
        calibrated_rise(&scene.induction, thickness, speed, target).map_err(err("rise"))?;
    let last = rise.xi0 + rise.dxi * (rise.nxi - 1) as f64;
    // The coil (lead 0: the drum's centre is the coil's) starts with its heat ahead of
    // the slab and ends with it behind: ΔT(ξ) is 0 for ξ ≥ last and ΔT_∞ for ξ ≤ ξ0.
    let (x_start, x_end) = (-last, length - rise.xi0);
    let passage = (x_end - x_start) / speed;
    let schedule = PassSchedule::new(x_start, x_end, speed, 0.0, 1.0e-4);
    let p = scene.cooling.params(thickness, rho_c, t0 + 0.5 * target);
    let clock_end = schedule.pass_duration() + after;
    let table = CoolingTable::build(&p, t0, Some(&rise), speed, clock_end, clock_end + 1.0)
        .map_err(err("table"))?;
    let depth_axis = table.base.depth;
    let column = TemperatureField::Column {
        t0,
        table,
        schedule,
        lead: 0.0,
        heated_passes: 1,
        surface: 0.0,
        return_time: 0.0,
    };
    // The section: x along the travel, y = −depth, on the column's depth nodes with
    // two elements per interval (as the column has), the surface losing heat as the
    // column's does, every other side insulated (a mould on a rigid base).
    let mut ys: Vec<f64> = Vec::new();
    for i in (0..depth_axis.n).rev() {
        let d = depth_axis.node(i);
        if let Some(&above) = ys.last() {
            ys.push(0.5 * (above - d));
        }
        ys.push(-d);
    }
    ys.sort_by(f64::total_cmp);
    ys.dedup();
    let nx = (length / dx).round() as usize;
    let xs: Vec<f64> = (0..=nx).map(|i| length * i as f64 / nx as f64).collect();
    let mesh = Arc::new(generate::rectangle_from_axes(&xs, &ys).map_err(err("mesh"))?);
    let space = Arc::new(FunctionSpace::new(mesh, Order::P1));
    let locator = Arc::new(Locator::new(space.mesh().clone()));
    let material = Material::new(p.conductivity, 1.0, p.rho_c).map_err(err("material"))?;
    let source = Arc::new(StepDeposit {
        rise,
        rho_c,
        x0: x_start,
        speed,
        step: dt,
    });
    let problem = HeatProblem::new(
        space.clone(),
        BTreeMap::from([(1, material)]),
        vec![Boundary::convection(generate::YMAX, p.h, p.air)],
    )
    .and_then(|q| q.with_source(source, speed))
    .map_err(err("problem"))?;
    let mut solver = HeatSolver::new(problem, Scheme::BackwardEuler, &Constant(t0), 0.0)
        .map_err(err("solver"))?;
    let probes_x = [0.1, 0.15, 0.2];
    let depths = [
        0.0, 0.5e-3, 1e-3, 2e-3, 5e-3, 10e-3, 20e-3, 40e-3, thickness,
    ];
    let (mut during, mut later, mut span) = (0.0f64, 0.0f64, (f64::INFINITY, f64::NEG_INFINITY));
    let mut compare = |solver: &HeatSolver, worst: &mut f64| -> Result<(), CaseError> {
        let u = FeFunction::new(
            space.clone(),
            locator.clone(),
            solver.temperature().to_vec(),
        )
        .map_err(err("field"))?;
        let t = solver.time();
        for &x in &probes_x {
            for &d in &depths {
                let section = u.value(&Point3::new(x, -d, 0.0), t);
                let field = column.at(&Point3::new(x, 0.0, -d), t);
                *worst = worst.max((section - field).abs());
                span = (span.0.min(section), span.1.max(section));
            }
        }
        Ok(())
    };
    // The passage in backward-Euler steps of δ (the step the deposit is averaged over,
    // so that it telescopes), compared every 5 steps; then the cooling in steps growing
    // by 1.2 from δ, compared after each.
    let steps = (passage / dt).ceil() as usize;
    for k in 1..=steps {
        solver.step(dt).map_err(err("step"))?;
        if k % 5 == 0 {
            compare(&solver, &mut during)?;
        }
    }
    // The cooling in BDF2 from the state at the passage's end (its first step is
    // backward Euler): backward Euler's first-order error in the surface's cooling
    // would be larger than the lateral conduction measured.
    let state = FeFunction::new(
        space.clone(),
        locator.clone(),
        solver.temperature().to_vec(),
    )
    .map_err(err("state"))?;
    let mut solver = HeatSolver::new(
        solver.problem().clone(),
        Scheme::Bdf2,
        &state,
        solver.time(),
    )
    .map_err(err("cooling solver"))?;
    let mut h = dt;
    while solver.time() < passage + after {
        h = (1.2 * h).min(passage + after - solver.time()).max(1e-9);
        solver.step(h).map_err(err("cooling step"))?;
        compare(&solver, &mut later)?;
    }
    Ok(vec![
        // Lateral conduction under the coil is of order α/(v ℓ) ≈ 10⁻⁶/(1 · 0.01) of the
        // 30 K rise, 3·10⁻³ K; what the rows measure beyond it is the section's
        // discretisation: 0.050 K at quick (4 mm, 2 ms), 0.017 K at full (1 mm, 0.5 ms),
        // falling roughly as the first-order step does. 0.1 K holds both with a factor of two
        // over quick and fails on an error of the column's clock: the column's coil put
        // 1 mm (1 ms of age) off the section's gives 0.135 K at quick.
        Row::range(
            "max_abs_difference_during_passage",
            during,
            None,
            Some(0.1),
            "K",
        ),
        // After the passage the field is uniform along x but for the 0.1 s between the
        // probes' heating, so the section and the column differ only by their
        // discretisations: 0.0084 K over 10 s (quick), 0.019 K over 60 s (full); the
        // section's step does not enter (steps growing by 1.05 instead of 1.2 move the
        // quick row by 10⁻⁵ K). 0.05 K fails on the radiation left out of one side's
        // surface coefficient (h ≈ 26 W/(m²·K), 7–8 of it radiation): the section's h
        // cut by 30 % gives 1.43 K here (and 0.41 K during the passage) at quick.
        Row::range("max_abs_difference_after", later, None, Some(0.05), "K"),
        // The comparison covers the heating: the section spans 60 °C to above 85 °C.
        Row::range("temperature_span", span.1 - span.0, Some(25.0), None, "K"),
    ])
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn cost(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    let (column, adiabatic, schedule) = fields(26.0, 1.0)?;
    let n = if ctx.full() { 1_000_000 } else { 10_000 };
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let points: Vec<Point3<f64>> = (0..n)
        .map(|_| {
            Point3::new(
                rng.random_range(0.0..0.5),
                rng.random_range(0.0..0.5),
                rng.random_range(0.0..0.06),
            )
        })
        .collect();
    let tp = schedule.pass_duration();
    let time = |f: &TemperatureField, t: f64| {
        let start = Instant::now();
        let s: f64 = points.iter().map(|x| f.at(x, t)).sum();
        (start.elapsed().as_secs_f64() / n as f64, s)
    };
    let mut rows = Vec::new();
    // During the first (heated) pass and during the third (two passes gone by).
    for (label, t) in [("pass1", 0.5 * tp), ("pass3", 2.5 * tp)] {
        let (mut a, mut c) = (Vec::new(), Vec::new());
        for _ in 0..5 {
            let (ta, sa) = time(&adiabatic, t);
            let (tc, sc) = time(&column, t);
            if !(sa.is_finite() && sc.is_finite()) {
                return Err(CaseError("a sampled temperature is not finite".into()));
            }
            a.push(ta);
            c.push(tc);
        }
        let (a, c) = (median(a), median(c));
        rows.push(Row::measured(&format!("adiabatic_sample_{label}"), a, "s"));
        rows.push(Row::measured(&format!("column_sample_{label}"), c, "s"));
        rows.push(Row::measured(
            &format!("column_over_adiabatic_{label}"),
            c / a,
            "1",
        ));
    }
    Ok(rows)
}
