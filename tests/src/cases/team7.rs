//! `em-team7`: TEAM problem 7, the asymmetrical conductor with a hole (Fujiwara & Nakata,
//! COMPEL 9(3):137, 1990; the Compumag problem statement, problem7.pdf).
//!
//! An aluminium plate 294 × 294 × 19 mm (σ = 3.526e7 S/m) with a 108 × 108 mm hole 18 mm
//! from two of its edges lies 30 mm below a racetrack coil of 2742 ampere-turns (peak),
//! 100 mm tall, bars 25 mm wide, the opening 150 × 150 mm with corners of radius 25 mm
//! (outer 50 mm; straight parts 100 mm long), its outer edge at x = 94…294 mm,
//! y = 0…200 mm, z = 49…149 mm (centre (194, 100) mm as in the MFEM-based Hephaestus
//! and other published inputs of the problem). The
//! field `B_z` was *measured* 15 mm above the plate (z = 34 mm) along the lines A1–B1
//! (y = 72 mm) and A2–B2 (y = 144 mm) at 50 and 200 Hz, at the phases ωt = 0° and 90°
//! of the coil current.
//!
//! Our model: the full (asymmetric) problem in an air box, lowest-order Nédélec
//! tetrahedra on a graded tensor grid whose planes hold the plate's and the hole's faces
//! and the measurement points, the coil as an *unmeshed* winding
//! ([`em_fem::Coil::unmeshed`]: its exact racetrack is integrated on the cells it
//! crosses), `n × A = 0` on the box, the iterative solver. `B_z` at a measurement point
//! (a grid node) is the volume-weighted mean of the piecewise-constant `∇×A` of the
//! cells around it (a lumped `L²` projection onto P1, second-order accurate at the nodes
//! of a uniform grid where the single-cell value is first-order).
//!
//! Phasors are peak values with `e^{jωt}` and the current `I(t) = I₀ cos ωt` running
//! counter-clockwise seen from +z, so `b_z(t) = Re(B_z e^{jωt})`: the reading at
//! ωt = 0° is `Re B_z` and at 90° it is `−Im B_z`. (Inside the coil's opening the
//! in-phase field is positive, and the plate's eddy currents make it lag, which puts
//! the 90° reading of the same sign at 50 Hz: both as measured.) The error is
//! `‖B_h − B_meas‖ / ‖B_meas‖` over the measured points of a line, both phases
//! (the complex values), the measure of the problem's published comparisons.

use crate::case::{Case, CaseError, Context, Kind};
use crate::record::Row;
use em_fem::{Coil, CoilPath, Drive, EddyProblemBuilder, EmSolver, Formulation, Material, c64};
use fem_core::{Mesh, generate};
use nalgebra::Point3;
use std::sync::Arc;

/// The case.
pub fn cases() -> Vec<Case> {
    vec![Case {
        name: "em-team7",
        krate: "em-fem",
        kind: Kind::Verify,
        summary: "TEAM problem 7 (aluminium plate with a hole under a racetrack coil, 2742 AT, 50 and 200 Hz): B_z along A1-B1 and A2-B2 against the measurements of Fujiwara & Nakata (1990), relative L2 error <= 6 % at 50 Hz and <= 10 % at 200 Hz; unmeshed winding, lowest-order Nedelec, COCG + Hiptmair-Xu.",
        run: team7,
    }]
}

/// One measured line: its `y` (m), the frequency (Hz), and `(x mm, B_z at 0°, B_z at
/// 90°)` in mT.
pub type Line = (f64, f64, [(f64, f64, f64); 8]);

/// The measured `B_z` of Fujiwara & Nakata (1990), as tabulated in the research note on
/// FEM anchors (`fem-anchors.md`, §1d).
pub const MEASURED: [Line; 3] = [
    (
        0.072,
        50.0,
        [
            (0.0, -0.490, -0.116),
            (36.0, -2.213, 0.415),
            (72.0, -1.567, 0.307),
            (108.0, 4.364, 0.189),
            (126.0, 7.811, 0.497),
            (144.0, 7.155, 1.261),
            (216.0, 5.381, 1.205),
            (288.0, 2.761, 0.236),
        ],
    ),
    (
        0.072,
        200.0,
        [
            (0.0, -0.363, -0.138),
            (36.0, -2.362, 0.215),
            (72.0, -1.609, 0.110),
            (108.0, 4.435, -0.228),
            (126.0, 7.553, -0.140),
            (144.0, 6.342, 0.417),
            (216.0, 4.831, 0.369),
            (288.0, 2.496, 0.098),
        ],
    ),
    (
        0.144,
        50.0,
        [
            (0.0, -0.183, -0.163),
            (36.0, -1.360, -0.043),
            (72.0, -1.448, 0.126),
            (108.0, 2.877, 0.653),
            (126.0, 6.034, 1.025),
            (144.0, 6.184, 1.183),
            (216.0, 5.393, 1.028),
            (288.0, 2.656, 0.179),
        ],
    ),
];

/// The plate's conductivity, S/m.
const SIGMA: f64 = 3.526e7;
/// The coil's ampere-turns (peak).
const AMPERE_TURNS: f64 = 2742.0;
/// The height of the measurement lines, m.
const Z_MEASURE: f64 = 0.034;
const AIR: u32 = 1;
const PLATE: u32 = 2;
/// The faces of the air box (all six get `n × A = 0`).
const BOX_FACES: [u32; 6] = [
    generate::XMIN,
    generate::XMAX,
    generate::YMIN,
    generate::YMAX,
    generate::ZMIN,
    generate::ZMAX,
];

/// The coil's winding (the problem statement's dimensions).
pub fn team7_coil() -> CoilPath {
    CoilPath::Racetrack {
        center: Point3::new(0.194, 0.100, 0.0),
        half_x: 0.075,
        half_y: 0.075,
        radius: 0.025,
        width: 0.025,
        z1: 0.049,
        z2: 0.149,
    }
}

/// Grid lines from `from` (excluded) over `length` (m) away from it in the direction
/// `sign`, the first element `h0` long and each next one `growth` times longer, up to
/// `h_max`.
fn graded(from: f64, sign: f64, length: f64, h0: f64, h_max: f64) -> Result<Vec<f64>, CaseError> {
    let s = generate::axis_segments(&[0.0, length], &[(h0, h_max)], GROWTH)
        .map_err(|e| CaseError::from_err("graded axis", e))?;
    Ok(s[1..].iter().map(|d| from + sign * d).collect())
}

/// Growth of the elements toward the far box.
pub const GROWTH: f64 = 1.4;
/// The air box reaches this far beyond the plate and the coil, m (twice the coil's
/// outer size: the far field of the coil's dipole has dropped to 1/27 of its value at
/// the plate there).
pub const FAR: f64 = 0.3;
/// The largest element, near the box, m.
pub const H_FAR: f64 = 0.1;

/// Grid lines over `[a, b]` of spacing up to `h`, refined to `h_edge` at both ends
/// (each half grows from its end by [`GROWTH`]).
fn refined_at_ends(a: f64, b: f64, h_edge: f64, h: f64) -> Result<Vec<f64>, CaseError> {
    let m = 0.5 * (a + b);
    let mut out = vec![a];
    out.extend(graded(a, 1.0, m - a, h_edge, h)?);
    let upper: Vec<f64> = graded(b, -1.0, b - m, h_edge, h)?;
    // the two halves meet at m: drop the upper half's copy of it
    out.extend(upper.into_iter().rev().skip(1));
    out.push(b);
    Ok(out)
}

/// The mesh: a graded tensor grid of spacing `h` over the plate, refined to `h_edge` at
/// the plate's and the hole's edges (x, y = 0, 18, 126, 294 mm), `h_z` through the
/// plate's thickness, `h_gap` from the plate to the coil's bottom, growing by
/// [`GROWTH`] to the box [`FAR`] beyond the plate and the coil. The measurement plane
/// z = 34 mm is a grid plane.
pub fn team7_mesh(h: f64, h_edge: f64, h_z: f64, h_gap: f64) -> Result<Mesh, CaseError> {
    let ferr = |doing: &'static str| move |e: fem_core::FemError| CaseError::from_err(doing, e);
    let mut xy: Vec<f64> = graded(0.0, -1.0, FAR, h_edge, H_FAR)?
        .into_iter()
        .rev()
        .collect();
    for w in [0.0, 0.018, 0.126, 0.294].windows(2) {
        let part = refined_at_ends(w[0], w[1], h_edge, h)?;
        // each stretch starts where the previous one ended
        let skip = usize::from(!xy.is_empty() && xy.last() == part.first());
        xy.extend(part.into_iter().skip(skip));
    }
    xy.extend(graded(0.294, 1.0, FAR, h_edge, H_FAR)?);
    let mut zs: Vec<f64> = graded(0.0, -1.0, FAR, h_z, H_FAR)?
        .into_iter()
        .rev()
        .collect();
    zs.extend(
        generate::axis_segments(
            &[0.0, 0.019, Z_MEASURE, 0.049, 0.149],
            &[(h_z, h_z), (h_gap, h_gap), (h_gap, h_gap), (h_gap, 2.0 * h)],
            GROWTH,
        )
        .map_err(ferr("z axis"))?,
    );
    zs.extend(graded(0.149, 1.0, FAR, 2.0 * h, H_FAR)?);
    let mut mesh = generate::cuboid_from_axes(&xy, &xy, &zs).map_err(ferr("mesh"))?;
    mesh.retag_regions(|c, _| {
        let in_plate = (0.0..0.294).contains(&c.x)
            && (0.0..0.294).contains(&c.y)
            && (0.0..0.019).contains(&c.z);
        let in_hole = (0.018..0.126).contains(&c.x) && (0.018..0.126).contains(&c.y);
        if in_plate && !in_hole { PLATE } else { AIR }
    });
    Ok(mesh)
}

/// The solved problem at frequency `f` on `mesh`.
fn solve(mesh: &Arc<Mesh>, f: f64) -> Result<em_fem::EddySolution, CaseError> {
    let eerr = |doing: &'static str| move |e: em_fem::EmError| CaseError::from_err(doing, e);
    let coil = Coil::unmeshed(
        "team7",
        team7_coil(),
        AMPERE_TURNS,
        Drive::Current(c64::new(1.0, 0.0)),
    )
    .map_err(eerr("coil"))?;
    let mut b = EddyProblemBuilder::new(Formulation::ThreeD)
        .frequency(f)
        .material(AIR, Material::air())
        .material(PLATE, Material::new(SIGMA, 1.0).map_err(eerr("plate"))?)
        .coil(coil);
    for tag in BOX_FACES {
        b = b.dirichlet(tag, c64::new(0.0, 0.0));
    }
    b.build(mesh.clone())
        .map_err(eerr("problem"))?
        .solve_with(EmSolver::iterative())
        .map_err(eerr("solve"))
}

/// The recovered flux density at the nodes, T: at each node the volume-weighted mean
/// of the piecewise-constant `∇×A` of the cells around it (a lumped `L²` projection onto
/// P1, second-order accurate at the nodes of a smooth grid where the cell value is
/// first-order).
fn nodal_bz(mesh: &Mesh, cell_b: &[[c64; 3]]) -> Vec<c64> {
    let mut sum = vec![c64::new(0.0, 0.0); mesh.n_nodes()];
    let mut vol = vec![0.0; mesh.n_nodes()];
    for (c, b) in cell_b.iter().enumerate() {
        let v = mesh.cell_measure(c);
        for &n in mesh.cell(c) {
            sum[n] += b[2] * v;
            vol[n] += v;
        }
    }
    sum.iter().zip(&vol).map(|(s, v)| s / *v).collect()
}

/// The P1 interpolant of the nodal values `nodal` at `p`.
fn interpolate(
    mesh: &Mesh,
    locator: &fem_core::Locator,
    nodal: &[c64],
    p: &Point3<f64>,
) -> Result<c64, CaseError> {
    let loc = locator
        .locate(p)
        .ok_or_else(|| CaseError(format!("the measurement point {p} is outside the mesh")))?;
    let [a, b, c] = loc.xi;
    let lambda = [1.0 - a - b - c, a, b, c];
    Ok(mesh
        .cell(loc.cell)
        .iter()
        .zip(lambda)
        .map(|(&n, l)| nodal[n] * l)
        .sum())
}

/// What [`team7_errors`] computes.
pub struct Team7 {
    /// The relative L2 error of each line of [`MEASURED`], in its order.
    pub errors: Vec<f64>,
    /// The computed `B_z` (mT, phasor) at each line's points.
    pub values: Vec<Vec<c64>>,
    /// The number of edges (unknowns).
    pub edges: usize,
}

/// The comparison with the measurements at the frequencies `freqs` (of 50 and 200 Hz)
/// on the mesh of spacings `h`, `h_edge`, `h_z`, `h_gap` ([`team7_mesh`]), the lines of
/// [`MEASURED`] at those frequencies in its order.
pub fn team7_errors(
    h: f64,
    h_edge: f64,
    h_z: f64,
    h_gap: f64,
    freqs: &[f64],
) -> Result<Team7, CaseError> {
    let mesh = Arc::new(team7_mesh(h, h_edge, h_z, h_gap)?);
    let locator = fem_core::Locator::new(mesh.clone());
    let mut edges = 0;
    let mut fields = Vec::new();
    for &f in freqs {
        let sol = solve(&mesh, f)?;
        edges = sol.potential().len();
        fields.push((f, nodal_bz(&mesh, &sol.b_vectors())));
    }
    let mut errors = Vec::new();
    let mut values = Vec::new();
    for (y, f, points) in MEASURED.iter() {
        let Some((_, nodal)) = fields.iter().find(|(g, _)| g == f) else {
            continue;
        };
        let (mut num, mut den) = (0.0, 0.0);
        let mut line = Vec::new();
        for &(x_mm, m0, m90) in points {
            let p = Point3::new(x_mm * 1e-3, *y, Z_MEASURE);
            let b = interpolate(&mesh, &locator, nodal, &p)? * 1e3;
            line.push(b);
            // the readings at 0° and 90°: Re B and −Im B (see the module docs)
            let measured = c64::new(m0, -m90);
            num += (b - measured).norm_sqr();
            den += measured.norm_sqr();
        }
        errors.push((num / den).sqrt());
        values.push(line);
    }
    Ok(Team7 {
        errors,
        values,
        edges,
    })
}

fn team7(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    Ok(team7_rows(ctx)?.0)
}

/// The case's rows and the comparison they come from.
fn team7_rows(ctx: &Context) -> Result<(Vec<Row>, Team7), CaseError> {
    // Full: 472k edges, both frequencies, 476 s in the record of this case; the mesh is
    // refined at the plate's and the hole's edges, where B_z varies fastest. Quick: 81k
    // edges at 50 Hz only (its errors are printed by `cargo test -p tests team7 --
    // --nocapture`). Its bound of 20 % fails a reading of the wrong phase convention
    // (tested below).
    let (h, h_edge, h_z, h_gap, freqs): (f64, f64, f64, f64, &[f64]) = if ctx.full() {
        (0.018, 0.006, 0.0024, 0.005, &[50.0, 200.0])
    } else {
        (0.036, 0.018, 0.0095, 0.015, &[50.0])
    };
    let result = team7_errors(h, h_edge, h_z, h_gap, freqs)?;
    let mut rows = Vec::new();
    let lines = MEASURED.iter().filter(|(_, f, _)| freqs.contains(f));
    for ((y, f, _), e) in lines.zip(&result.errors) {
        let line = if *y < 0.1 { "a1b1" } else { "a2b2" };
        // the targets of the problem's published comparisons: 6 % at 50 Hz, 10 % at
        // 200 Hz, where the quadrature readings are smaller against the same
        // measurement error
        let bound = match (ctx.full(), *f < 100.0) {
            (true, true) => 0.06,
            (true, false) => 0.10,
            (false, _) => QUICK_BOUND,
        };
        rows.push(Row::range(
            &format!("bz_relative_l2_error_{line}_{f:.0}hz"),
            *e,
            Some(0.0),
            Some(bound),
            "1",
        ));
    }
    rows.push(Row::measured("edges", result.edges as f64, "1"));
    Ok((rows, result))
}

/// The bound of the quick run (see [`team7_rows`]).
const QUICK_BOUND: f64 = 0.2;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn team7_passes_at_quick_fidelity_and_its_bound_fails_the_wrong_phase() {
        let (rows, result) = team7_rows(&Context::quick()).unwrap();
        eprintln!("em-team7 at quick fidelity: {rows:?}");
        assert_eq!(rows.len(), 3, "{rows:?}");
        assert!(rows.iter().all(|r| r.ok()), "{rows:?}");
        // the same solution read with the other phase convention (the 90° reading as
        // +Im B_z) must fail the bound on the A1-B1 line
        let (_, _, points) = MEASURED[0];
        let (mut num, mut den) = (0.0, 0.0);
        for (b, &(_, m0, m90)) in result.values[0].iter().zip(&points) {
            let wrong = c64::new(m0, m90);
            num += (b - wrong).norm_sqr();
            den += wrong.norm_sqr();
        }
        let e = (num / den).sqrt();
        eprintln!("em-team7 at quick fidelity, read with the wrong phase: {e}");
        assert!(e > QUICK_BOUND, "the wrong phase gives {e}");
    }
}
