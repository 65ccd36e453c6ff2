//! Verification and benchmark cases of the column heat model of `coupling` (the lift
//! cooling during and between passes): the lift with no coil against Carslaw and
//! Jaeger's finite slab with a convective surface; the field with no losses against
//! the adiabatic induction field; the cost of a sample against the adiabatic table.

use crate::case::{Case, CaseError, Context};
use crate::record::Row;
use coupling::induction::RiseTable;
use coupling::{CoolingParams, CoolingTable, PassSchedule, TemperatureField};
use dem_core::na::Point3;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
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
        Case::bench(
            KRATE,
            "coupling-cooling-cost",
            "Cost of one temperature sample at a bond: the column model (two table lookups for one heated pass, three after it) against the adiabatic table, 10^6 random bond points (quick: 10^4), median of 5 repetitions.",
            cost,
        ),
    ]
}

fn err(doing: &str) -> impl Fn(coupling::CouplingError) -> CaseError + '_ {
    move |e| CaseError::from_err(doing, e)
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
