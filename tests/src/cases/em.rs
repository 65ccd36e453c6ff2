//! Verification cases of `em-fem`: the 2D planar and axisymmetric eddy-current solvers
//! against closed forms and integrals computed here, independent of the solver:
//!
//! - the plane wave into a conducting half-space (skin depth, surface power);
//! - the field of a long straight wire (Ampère / Biot–Savart);
//! - a go/return pair over a plate in the perfect-conductor limit (the method of images);
//! - a long cylinder in a long solenoid (Bessel-function closed form, Lupi 2017 ch. 6);
//! - a circular coil over a conducting half-space and over a plate (the Dodd & Deeds
//!   1968 integrals, evaluated with a quadrature whose convergence the case reports).

use crate::case::{Case, CaseError, Context, Kind, err};
use crate::record::Row;
use em_fem::{Coil, Drive, EddyProblemBuilder, EddySolution, Formulation, Material, c64};
use fem_core::{Dim, Mesh, Order, generate};
use nalgebra::Point3;
use std::f64::consts::PI;
use std::sync::Arc;

/// μ₀ as the references here take it, H/m.
const MU0: f64 = 4.0e-7 * PI;

/// The cases of the eddy-current solver.
pub fn cases() -> Vec<Case> {
    let v = |name, summary, run| Case {
        name,
        krate: "em-fem",
        kind: Kind::Verify,
        summary,
        run,
    };
    vec![
        v(
            "em-halfspace-skin-depth",
            "Plane wave into a conducting half-space (1D column, planar A_z, A = A0 at the surface): e-folding lengths of |A| and of the phase against δ = √(2/ωμσ), surface power per area against ω²σA0²δ/4, P1 (δ/8) and P2 (δ/4).",
            halfspace_skin_depth,
        ),
        v(
            "em-wire-biot-savart",
            "Long straight wire (1 A, planar, polygonal cross-section on a polar mesh, A = 0 on a far circle): |B| at 2a…R/2 against μ0 I/(2πρ), P2, within 0.5 %.",
            wire_biot_savart,
        ),
        v(
            "em-pair-pec-limit",
            "Go/return pair of 10 x 10 mm conductors 10 mm over a copper plate at 10 MHz (skin depth 21 um, planar, P2): B in the air at 2 x 25 probes against the method of images (the pair and its opposite image, Biot-Savart integrals over the sections by Gauss-Legendre, with their convergence) within 0.5 %; the same pair over a plate of 1/1000 the conductivity (skin depth 0.66 mm) differs from the images by more than 1 %.",
            pair_pec_limit,
        ),
        v(
            "em-cylinder-in-solenoid",
            "Long conducting cylinder (a = 2δ) in a long solenoid, axisymmetric A_phi: power per length against the Bessel closed form −πa Re(k J1(ka)/(σ J0(ka))) H0², within 1 %.",
            cylinder_in_solenoid,
        ),
        v(
            "em-dodd-deeds-halfspace",
            "Circular coil over a conducting half-space (axisymmetric): self-inductance in air within 0.5 % and impedance change ΔR, ΔX within 2 % of the Dodd & Deeds (1968) integrals, with the integrals' own convergence.",
            dodd_deeds_halfspace,
        ),
        v(
            "em-dodd-deeds-plate",
            "Circular coil over a conducting plate (thickness 1.25 δ, axisymmetric): ΔR, ΔX within 2 % of the Dodd & Deeds plate integral, with its convergence.",
            dodd_deeds_plate,
        ),
    ]
}

fn zero() -> c64 {
    c64::new(0.0, 0.0)
}

// ---- Bessel functions, by the periodic trapezoid rule ------------------------------

/// `J_n(z) = (1/2π) ∫₀^{2π} cos(nτ − z sin τ) dτ` (Watson 1944, §2.2) for complex `z`,
/// by the trapezoid rule on `m` points: the integrand is periodic and entire, so the
/// error falls like `J_m(z)`, below 1e-15 once `m > |z| + 30`.
pub fn bessel_j(n: i32, z: c64, m: usize) -> c64 {
    let mut s = c64::new(0.0, 0.0);
    for k in 0..m {
        let t = 2.0 * PI * k as f64 / m as f64;
        s += (c64::new(n as f64 * t, 0.0) - z * t.sin()).cos();
    }
    s / m as f64
}

/// `J_1(x)` for real `x ≥ 0`: the trapezoid rule above for `x ≤ 25`, the Hankel
/// asymptotic expansion (Abramowitz & Stegun 9.2.5, 9.2.9–10, five terms each) beyond,
/// whose first omitted term is below 1e-12 there.
fn j1(x: f64) -> f64 {
    if x <= 25.0 {
        return bessel_j(1, c64::new(x, 0.0), 64).re;
    }
    let mu = 4.0;
    let y = 8.0 * x;
    // P = Σ (−1)^k a_{2k}/y^{2k}, Q = Σ (−1)^k a_{2k+1}/y^{2k+1}, a_k = Π_{i≤k}(μ − (2i−1)²)/k!
    let mut a = [1.0f64; 10];
    for k in 1..10 {
        let o = (2 * k - 1) as f64;
        a[k] = a[k - 1] * (mu - o * o) / k as f64;
    }
    let (mut p, mut q) = (0.0, 0.0);
    for k in 0..5 {
        let sgn = if k % 2 == 0 { 1.0 } else { -1.0 };
        p += sgn * a[2 * k] / y.powi(2 * k as i32);
        q += sgn * a[2 * k + 1] / y.powi(2 * k as i32 + 1);
    }
    let chi = x - 0.75 * PI;
    (2.0 / (PI * x)).sqrt() * (p * chi.cos() - q * chi.sin())
}

/// A Gauss–Legendre rule (fem-core's, on `[0, 1]`), mapped to any interval.
struct Gauss {
    x: Vec<f64>,
    w: Vec<f64>,
}

impl Gauss {
    fn new(n: usize) -> Gauss {
        let (x, w) = fem_core::quadrature::gauss_legendre(n);
        Gauss { x, w }
    }
    /// Nodes and weights on `[a, b]`.
    fn on(&self, a: f64, b: f64) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.x
            .iter()
            .zip(&self.w)
            .map(move |(xi, wi)| (a + (b - a) * xi, (b - a) * wi))
    }
}

// ---- em-halfspace-skin-depth ---------------------------------------------------------

/// Least-squares slope of `y` against `x`.
fn slope(x: &[f64], y: &[f64]) -> f64 {
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = x.iter().map(|a| (a - mx) * (a - mx)).sum();
    sxy / sxx
}

fn halfspace_skin_depth(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    let (sigma, f) = (1.0e6, 1.0e3);
    let w = 2.0 * PI * f;
    let delta = (2.0 / (w * MU0 * sigma)).sqrt();
    let a0 = 1.0e-3;
    let mut rows = Vec::new();
    let refine = if ctx.full() { 2 } else { 1 };
    for (order, per_delta) in [(Order::P1, 8 * refine), (Order::P2, 4 * refine)] {
        let depth = 10.0 * delta;
        let ny = 10 * per_delta;
        let width = delta / 4.0;
        let mesh = Arc::new(
            generate::rectangle([0.0, -depth], [width, 0.0], [1, ny], None)
                .map_err(err("column mesh"))?,
        );
        let sol = EddyProblemBuilder::new(Formulation::Planar)
            .order(order)
            .frequency(f)
            .material(1, Material::new(sigma, 1.0).map_err(err("material"))?)
            .dirichlet(generate::YMAX, c64::new(a0, 0.0))
            .dirichlet(generate::YMIN, zero())
            .build(mesh.clone())
            .and_then(|p| p.solve())
            .map_err(err("half-space solve"))?;
        // fit ln|A| and arg A over the nodes of the x = 0 edge within 3δ of the surface
        let (mut d, mut la, mut ph) = (Vec::new(), Vec::new(), Vec::new());
        let a = sol.potential();
        let mut nodes: Vec<(f64, c64)> = sol
            .space()
            .dof_points()
            .iter()
            .zip(a)
            .filter(|(p, _)| p.x.abs() < 1e-12 && -p.y <= 3.0 * delta)
            .map(|(p, v)| (-p.y, *v))
            .collect();
        nodes.sort_by(|x, y| x.0.total_cmp(&y.0));
        let mut last = 0.0f64;
        for (di, v) in nodes {
            // unwrap the phase continuously
            let mut arg = v.arg();
            while arg - last > PI {
                arg -= 2.0 * PI;
            }
            while arg - last < -PI {
                arg += 2.0 * PI;
            }
            last = arg;
            d.push(di);
            la.push(v.norm().ln());
            ph.push(arg);
        }
        let l_abs = -1.0 / slope(&d, &la);
        let l_phase = -1.0 / slope(&d, &ph);
        let p = sol.total_power() / width;
        let p_ref = w * w * sigma * a0 * a0 * delta / 4.0;
        let tag = if order == Order::P1 { "p1" } else { "p2" };
        // the brief's bounds: decay lengths and surface power within 1 % at ≥ 4 elements
        // per δ (P1's dispersion error (kh)²/12 is 0.26 % at δ/8)
        rows.push(Row::relative(
            &format!("abs_decay_length_{tag}"),
            l_abs,
            delta,
            0.01,
            "m",
        ));
        rows.push(Row::relative(
            &format!("phase_decay_length_{tag}"),
            l_phase,
            delta,
            0.01,
            "m",
        ));
        rows.push(Row::relative(
            &format!("surface_power_per_area_{tag}"),
            p,
            p_ref,
            0.01,
            "W/m^2",
        ));
    }
    Ok(rows)
}

// ---- em-wire-biot-savart -----------------------------------------------------------

/// A disk of radius `big_r` on a polar mesh: a centre node, rings of `m` nodes, uniform
/// ring spacing up to the wire radius `a` (region 2 inside), then spacing growing with
/// the radius (square-ish cells, ratio 1 + 2π/m) to `big_r` (region 1); the outer circle
/// is boundary tag 1. Returns the mesh and the ring radii.
fn polar_disk(a: f64, big_r: f64, m: usize) -> Result<(Mesh, Vec<f64>), CaseError> {
    let dth = 2.0 * PI / m as f64;
    let mut radii = Vec::new();
    let n_in = ((1.0 / dth).ceil() as usize).max(4);
    for k in 1..=n_in {
        radii.push(a * k as f64 / n_in as f64);
    }
    let mut r = a;
    while r < big_r {
        r = (r * (1.0 + dth)).min(big_r);
        if big_r - r < 0.3 * r * dth {
            r = big_r;
        }
        radii.push(r);
    }
    let mut nodes = vec![Point3::origin()];
    for (k, &rk) in radii.iter().enumerate() {
        // rotate alternate rings by half a sector: better triangles
        let off = if k % 2 == 1 { 0.5 * dth } else { 0.0 };
        for i in 0..m {
            let t = off + dth * i as f64;
            nodes.push(Point3::new(rk * t.cos(), rk * t.sin(), 0.0));
        }
    }
    let id = |k: usize, i: usize| 1 + k * m + (i % m);
    let mut cells = Vec::new();
    let mut regions = Vec::new();
    let mut push = |tri: [usize; 3], region: u32, cells: &mut Vec<usize>, nodes: &[Point3<f64>]| {
        let (p0, p1, p2) = (nodes[tri[0]], nodes[tri[1]], nodes[tri[2]]);
        let det = (p1.x - p0.x) * (p2.y - p0.y) - (p1.y - p0.y) * (p2.x - p0.x);
        if det > 0.0 {
            cells.extend_from_slice(&tri);
        } else {
            cells.extend_from_slice(&[tri[0], tri[2], tri[1]]);
        }
        regions.push(region);
    };
    for i in 0..m {
        push([0, id(0, i), id(0, i + 1)], 2, &mut cells, &nodes);
    }
    for k in 0..radii.len() - 1 {
        let region = if radii[k + 1] <= a * (1.0 + 1e-12) {
            2
        } else {
            1
        };
        for i in 0..m {
            // with the half-sector rotation, node i of ring k+1 sits between i and i+1 of
            // ring k (k even) or between i−1 and i (k odd)
            if k % 2 == 0 {
                push(
                    [id(k, i), id(k, i + 1), id(k + 1, i)],
                    region,
                    &mut cells,
                    &nodes,
                );
                push(
                    [id(k + 1, i), id(k, i + 1), id(k + 1, i + 1)],
                    region,
                    &mut cells,
                    &nodes,
                );
            } else {
                push(
                    [id(k, i), id(k + 1, i + 1), id(k + 1, i)],
                    region,
                    &mut cells,
                    &nodes,
                );
                push(
                    [id(k, i), id(k, i + 1), id(k + 1, i + 1)],
                    region,
                    &mut cells,
                    &nodes,
                );
            }
        }
    }
    let kl = radii.len() - 1;
    let mut facets = Vec::new();
    for i in 0..m {
        facets.extend_from_slice(&[id(kl, i), id(kl, i + 1)]);
    }
    let mesh = Mesh::new(Dim::Two, nodes, cells, regions, facets, vec![1; m])
        .map_err(err("polar mesh"))?;
    Ok((mesh, radii))
}

fn wire_biot_savart(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    let (a, big_r) = (1.0e-3, 0.1);
    let m = if ctx.full() { 192 } else { 96 };
    let (mesh, _) = polar_disk(a, big_r, m)?;
    let current = 1.0;
    let sol = EddyProblemBuilder::new(Formulation::Planar)
        .order(Order::P2)
        .frequency(50.0)
        .material(1, Material::air())
        .coil(
            Coil::new(
                "wire",
                &[(2, 1.0)],
                1.0,
                Drive::Current(c64::new(current, 0.0)),
            )
            .map_err(err("coil"))?,
        )
        .dirichlet(1, zero())
        .build(Arc::new(mesh))
        .and_then(|p| p.solve())
        .map_err(err("wire solve"))?;
    let mut rows = Vec::new();
    for (name, rho) in [
        ("2a", 2.0 * a),
        ("5a", 5.0 * a),
        ("20a", 20.0 * a),
        ("R_half", 0.5 * big_r),
    ] {
        let b_ref = MU0 * current / (2.0 * PI * rho);
        let mut worst: f64 = 0.0;
        for i in 0..16 {
            let t = 0.3 + 2.0 * PI * i as f64 / 16.0;
            let p = Point3::new(rho * t.cos(), rho * t.sin(), 0.0);
            let b = sol
                .b_at(&p)
                .ok_or_else(|| CaseError(format!("probe {p:?} outside the mesh")))?;
            let babs = (b[0].norm_sqr() + b[1].norm_sqr()).sqrt();
            let e = (babs - b_ref) / b_ref;
            if e.abs() > worst.abs() {
                worst = e;
            }
        }
        // the brief's bound: 0.5 % away from the wire
        rows.push(Row::absolute(
            &format!("b_rel_error_at_{name}"),
            worst,
            0.0,
            0.005,
            "1",
        ));
    }
    Ok(rows)
}

// ---- em-pair-pec-limit ---------------------------------------------------------------

/// The pair of `pair_pec_limit`: side of the square sections, centre spacing, gap to the
/// plate, plate thickness, m.
const PEC_B: f64 = 0.010;
const PEC_S: f64 = 0.040;
const PEC_GAP: f64 = 0.010;
const PEC_T: f64 = 0.010;

/// `B = (B_x, B_y)` (T) at `p` of a uniform current `i` (A) over the square section of
/// side `PEC_B` centred at `c`, by Biot–Savart in 2D, `B = (μ₀J/2π) ∫ ẑ×(p − q)/|p − q|² dq`,
/// with an `n × n` Gauss–Legendre rule (`p` outside the section: a smooth integrand).
fn square_b(p: [f64; 2], c: [f64; 2], i: f64, rule: &Gauss) -> [f64; 2] {
    let j = i / (PEC_B * PEC_B);
    let h = PEC_B / 2.0;
    let mut b = [0.0; 2];
    for (qx, wx) in rule.on(c[0] - h, c[0] + h) {
        for (qy, wy) in rule.on(c[1] - h, c[1] + h) {
            let (dx, dy) = (p[0] - qx, p[1] - qy);
            let r2 = dx * dx + dy * dy;
            // ẑ × (dx, dy) = (−dy, dx)
            b[0] += wx * wy * (-dy) / r2;
            b[1] += wx * wy * dx / r2;
        }
    }
    let k = MU0 * j / (2.0 * PI);
    [k * b[0], k * b[1]]
}

/// The image solution over a perfect conductor filling `y < 0`: the pair (+1 A at
/// `x = −s/2`, −1 A at `+s/2`, centres at height `gap + b/2`) and its image, the opposite
/// currents mirrored in `y = 0`, so that `B_y = 0` on the surface.
fn pec_images_b(p: [f64; 2], rule: &Gauss) -> [f64; 2] {
    let yc = PEC_GAP + PEC_B / 2.0;
    let mut b = [0.0; 2];
    for (x, y, i) in [
        (-PEC_S / 2.0, yc, 1.0),
        (PEC_S / 2.0, yc, -1.0),
        (-PEC_S / 2.0, -yc, -1.0),
        (PEC_S / 2.0, -yc, 1.0),
    ] {
        let bi = square_b(p, [x, y], i, rule);
        b[0] += bi[0];
        b[1] += bi[1];
    }
    b
}

/// The FE pair over a plate of conductivity `sigma` at `f`: `(x, y)` probes → `B`.
fn pair_over_plate(sigma: f64, f: f64, h: f64, h_surf: f64) -> Result<EddySolution, CaseError> {
    let far = 1.0;
    let half = PEC_S / 2.0;
    let right = generate::axis_segments(
        &[0.0, half - PEC_B / 2.0, half + PEC_B / 2.0, 0.1, far],
        &[(h, h), (h, h), (h, h), (h, 0.05)],
        1.15,
    )
    .map_err(err("x axis"))?;
    let mut xs: Vec<f64> = right.iter().rev().map(|x| -x).collect();
    xs.extend_from_slice(&right[1..]);
    // into the plate from its surface: h_surf, growing by 1.2 (4 cells per skin depth at
    // the surface); above it, in the air, from h/10 to h over the gap and the pair
    let down = generate::axis_segments(&[0.0, PEC_T, far], &[(h_surf, h), (h, 0.05)], 1.2)
        .map_err(err("y axis below"))?;
    let up = generate::axis_segments(
        &[0.0, PEC_GAP, PEC_GAP + PEC_B, 0.1, far],
        &[(h / 10.0, h), (h, h), (h, h), (h, 0.05)],
        1.15,
    )
    .map_err(err("y axis above"))?;
    let mut ys: Vec<f64> = down.iter().rev().map(|y| -y).collect();
    ys.extend_from_slice(&up[1..]);
    let mut mesh = generate::rectangle_from_axes(&xs, &ys).map_err(err("mesh"))?;
    let band = PEC_GAP..PEC_GAP + PEC_B;
    mesh.retag_regions(|c, _| {
        if c.y < 0.0 && c.y > -PEC_T {
            2
        } else if band.contains(&c.y) && (c.x + half).abs() < PEC_B / 2.0 {
            3
        } else if band.contains(&c.y) && (c.x - half).abs() < PEC_B / 2.0 {
            4
        } else {
            1
        }
    });
    let mut b = EddyProblemBuilder::new(Formulation::Planar)
        .order(Order::P2)
        .frequency(f)
        .material(1, Material::air())
        .material(2, Material::new(sigma, 1.0).map_err(err("plate"))?)
        .coil(
            Coil::new(
                "pair",
                &[(3, 1.0), (4, -1.0)],
                1.0,
                Drive::Current(c64::new(1.0, 0.0)),
            )
            .map_err(err("coil"))?,
        );
    for tag in [
        generate::XMIN,
        generate::XMAX,
        generate::YMIN,
        generate::YMAX,
    ] {
        b = b.dirichlet(tag, zero());
    }
    b.build(Arc::new(mesh))
        .and_then(|p| p.solve())
        .map_err(err("pair solve"))
}

/// Relative L2 distance of the FE `B` from the image solution over the probes.
fn pec_distance(sol: &EddySolution, probes: &[[f64; 2]], rule: &Gauss) -> Result<f64, CaseError> {
    let (mut num, mut den) = (0.0, 0.0);
    for p in probes {
        let b = sol
            .b_at(&Point3::new(p[0], p[1], 0.0))
            .ok_or_else(|| CaseError(format!("probe {p:?} outside the mesh")))?;
        let r = pec_images_b(*p, rule);
        num += (b[0] - r[0]).norm_sqr() + (b[1] - r[1]).norm_sqr();
        den += r[0] * r[0] + r[1] * r[1];
    }
    Ok((num / den).sqrt())
}

fn pair_pec_limit(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    let (sigma, f) = (5.8e7, 10.0e6);
    let delta = (2.0 / (2.0 * PI * f * MU0 * sigma)).sqrt();
    let h = if ctx.full() { 1.0e-3 } else { 2.0e-3 };
    // probes in the air: a line through the gap (5 mm over the plate) and one 20 mm
    // over the pair, across both conductors and beyond
    let probes: Vec<[f64; 2]> = (0..25)
        .flat_map(|k| {
            let x = -0.06 + 0.005 * k as f64;
            [[x, PEC_GAP / 2.0], [x, PEC_GAP + PEC_B + 0.02]]
        })
        .collect();
    let (fine, coarse) = (Gauss::new(32), Gauss::new(16));
    let sol = pair_over_plate(sigma, f, h, delta / 4.0)?;
    let err = pec_distance(&sol, &probes, &fine)?;
    // far from the limit (skin depth 32× larger, 0.67 mm, against the 15 mm height): the
    // images no longer hold, so the check above can tell the limit from its absence
    let weak = pair_over_plate(sigma * 1e-3, f, h, delta * 32.0 / 4.0)?;
    let err_weak = pec_distance(&weak, &probes, &fine)?;
    // the reference's own convergence: 16 against 32 Gauss points per direction
    let (mut dq, mut nq) = (0.0f64, 0.0f64);
    for p in &probes {
        let (a, b) = (pec_images_b(*p, &fine), pec_images_b(*p, &coarse));
        dq += (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2);
        nq += a[0] * a[0] + a[1] * a[1];
    }
    Ok(vec![
        // the finite skin depth moves the effective image plane by about δ/2 (11 µm) into
        // the plate: B changes by about δ/2d = 0.07 % at d = 15 mm; with the far boundary
        // at 1 m and the P2 error the total was 0.12 % at h = 1 mm and 0.36 % at the quick
        // size, 2 mm: 0.5 % bounds both
        Row::absolute("b_rel_l2_error_vs_images", err, 0.0, 0.005, "1"),
        // the plate of σ/1000 (δ/d = 4.5 %: the images miss by about δ/2d = 2 %) must
        // miss them by more than twice the bound above: the case tells the limit from
        // its absence
        Row::range("b_rel_l2_error_weak_plate", err_weak, Some(0.01), None, "1"),
        // the reference quadrature changes by under 1e-8 from 16 to 32 points: far below
        // the FE tolerance
        Row::range(
            "reference_quadrature_convergence",
            (dq / nq).sqrt(),
            None,
            Some(1e-8),
            "1",
        ),
        Row::measured("skin_depth", delta, "m"),
    ])
}

// ---- em-cylinder-in-solenoid ---------------------------------------------------------

fn cylinder_in_solenoid(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    let (sigma, f) = (1.0e6, 1.0e4);
    let w = 2.0 * PI * f;
    let delta = (2.0 / (w * MU0 * sigma)).sqrt();
    let a = 2.0 * delta;
    let (b1, b2, rout, hz) = (1.2 * a, 1.3 * a, 2.0 * a, 0.2 * a);
    let h = delta / if ctx.full() { 16.0 } else { 8.0 };
    let xs = generate::axis_segments(
        &[0.0, a, b1, b2, rout],
        &[(h, h), (h, h), (h, h), (h, 4.0 * h)],
        1.2,
    )
    .map_err(err("r axis"))?;
    let ys =
        generate::axis_segments(&[0.0, hz], &[(hz / 2.0, hz / 2.0)], 1.0).map_err(err("z axis"))?;
    let mut mesh = generate::rectangle_from_axes(&xs, &ys).map_err(err("mesh"))?;
    mesh.retag_regions(|c, _| {
        if c.x < a {
            2
        } else if c.x > b1 && c.x < b2 {
            3
        } else {
            1
        }
    });
    // one turn over the height hz: the solenoid's H0 = N I / hz inside
    let sol = EddyProblemBuilder::new(Formulation::Axisymmetric)
        .frequency(f)
        .material(1, Material::air())
        .material(2, Material::new(sigma, 1.0).map_err(err("material"))?)
        .coil(
            Coil::new(
                "solenoid",
                &[(3, 1.0)],
                1.0,
                Drive::Current(c64::new(1.0, 0.0)),
            )
            .map_err(err("coil"))?,
        )
        .build(Arc::new(mesh))
        .and_then(|p| p.solve())
        .map_err(err("solenoid solve"))?;
    let h0 = 1.0 / hz;
    let p_fe = sol.region_power(2) / hz;
    // k² = −jωμσ; P' = −πa Re(k J1(ka) / (σ J0(ka))) |H0|² (Poynting at r = a)
    let k = c64::new(1.0, -1.0) / delta;
    let ka = k * a;
    let pref = |m: usize| {
        let ratio = bessel_j(1, ka, m) / bessel_j(0, ka, m);
        -PI * a * (k * ratio / sigma).re * h0 * h0
    };
    let p_ref = pref(128);
    let conv = ((pref(64) - p_ref) / p_ref).abs();
    Ok(vec![
        // the brief's bound: 1 % of the closed form
        Row::relative("power_per_length", p_fe, p_ref, 0.01, "W/m"),
        // the trapezoid rule at 64 and 128 points agrees to round-off (|ka| ≈ 2.8)
        Row::range("bessel_trapezoid_64_vs_128", conv, None, Some(1e-12), "1"),
        Row::measured("power_per_length_reference", p_ref, "W/m"),
    ])
}

// ---- em-dodd-deeds-* -----------------------------------------------------------------

/// The coil of the Dodd & Deeds cases: radii r1, r2, lift-off l1 (bottom) and top l2, m.
#[derive(Clone, Copy)]
struct DdCoil {
    r1: f64,
    r2: f64,
    l1: f64,
    l2: f64,
    turns: f64,
}

/// `Q(y) = ∫₀^y x J1(x) dx` on a table with spacing 0.5 (8-point Gauss per panel) and a
/// partial panel by the same rule.
struct QTable {
    step: f64,
    cum: Vec<f64>,
    rule: Gauss,
}

impl QTable {
    fn new(ymax: f64) -> QTable {
        let step = 0.5;
        let rule = Gauss::new(8);
        let n = (ymax / step).ceil() as usize + 1;
        let mut cum = vec![0.0; n + 1];
        for k in 0..n {
            let s: f64 = rule
                .on(k as f64 * step, (k + 1) as f64 * step)
                .map(|(x, w)| w * x * j1(x))
                .sum();
            cum[k + 1] = cum[k] + s;
        }
        QTable { step, cum, rule }
    }
    fn q(&self, y: f64) -> f64 {
        let k = ((y / self.step).floor() as usize).min(self.cum.len() - 1);
        let y0 = k as f64 * self.step;
        self.cum[k] + self.rule.on(y0, y).map(|(x, w)| w * x * j1(x)).sum::<f64>()
    }
}

/// Dodd & Deeds (1968): `Z0 = K∫P²α⁻⁶·2(αh + e^{−αh} − 1)dα` and
/// `ΔZ = K∫P²α⁻⁶(e^{−αl1} − e^{−αl2})² φ(α) dα`, `K = jωπμ0N²/((r2−r1)²h²)`,
/// `P(α) = Q(αr2) − Q(αr1)`, `φ = (α − α1)/(α + α1)` (half-space) or
/// `φ(1 − e^{−2α1c})/(1 − φ²e^{−2α1c})` (plate of thickness `c`), `α1 = √(α² + jωμ0σ)`.
/// The α integral runs over panels of width `π/(r2·refine)` with 16 Gauss points up to
/// `alpha_max_r2 / r2`. Returns `(Z0, ΔZ)`, Ω.
fn dodd_deeds(
    coil: DdCoil,
    sigma: f64,
    f: f64,
    plate: Option<f64>,
    refine: f64,
    alpha_max_r2: f64,
) -> (c64, c64) {
    let w = 2.0 * PI * f;
    let h = coil.l2 - coil.l1;
    let k = c64::new(
        0.0,
        w * PI * MU0 * coil.turns * coil.turns / ((coil.r2 - coil.r1).powi(2) * h * h),
    );
    let amax = alpha_max_r2 / coil.r2;
    let table = QTable::new(amax * coil.r2 + 1.0);
    let rule = Gauss::new(16);
    let width = PI / (coil.r2 * refine);
    let npan = (amax / width).ceil() as usize;
    let (mut z0, mut dz) = (0.0, c64::new(0.0, 0.0));
    for p in 0..npan {
        for (al, wt) in rule.on(p as f64 * width, (p + 1) as f64 * width) {
            let pp = table.q(al * coil.r2) - table.q(al * coil.r1);
            let base = pp * pp / al.powi(6);
            z0 += wt * base * 2.0 * (al * h + (-al * h).exp() - 1.0);
            let a1 = (c64::new(al * al, w * MU0 * sigma)).sqrt();
            let mut phi = (c64::new(al, 0.0) - a1) / (c64::new(al, 0.0) + a1);
            if let Some(c) = plate {
                let e = (-a1 * (2.0 * c)).exp();
                phi = phi * (c64::new(1.0, 0.0) - e) / (c64::new(1.0, 0.0) - phi * phi * e);
            }
            let g = (-al * coil.l1).exp() - (-al * coil.l2).exp();
            dz += phi * (wt * base * g * g);
        }
    }
    (k * z0, k * dz)
}

/// The axisymmetric FE impedance of `coil` over a conductor `z < 0` of depth `depth`
/// (region 2), with and without the conductor's σ: `(Z0, Z − Z0)`.
fn dd_fe(
    coil: DdCoil,
    sigma: f64,
    f: f64,
    depth: f64,
    h_surf: f64,
) -> Result<(c64, c64), CaseError> {
    let big = 0.25;
    let hc = 0.5e-3 * (h_surf / 0.25e-3).min(1.0);
    let xs = generate::axis_segments(
        &[0.0, coil.r1, coil.r2, big],
        &[(hc, hc), (hc, hc), (hc, 0.02)],
        1.15,
    )
    .map_err(err("r axis"))?;
    // below the surface: fine at z = 0, growing downward (built upward, then mirrored)
    // (a plate's far face is meshed as finely as its top: the field leaks through it)
    let down = generate::axis_segments(
        &[0.0, depth, big.max(depth + 0.05)],
        &[(h_surf, 0.02), (h_surf, 0.02)],
        1.15,
    )
    .map_err(err("z axis below"))?;
    let up = generate::axis_segments(
        &[0.0, coil.l1, coil.l2, big],
        &[(h_surf, hc), (hc, hc), (hc, 0.02)],
        1.15,
    )
    .map_err(err("z axis above"))?;
    let mut ys: Vec<f64> = down.iter().rev().map(|z| -z).collect();
    ys.extend_from_slice(&up[1..]);
    let mesh = {
        let mut m = generate::rectangle_from_axes(&xs, &ys).map_err(err("mesh"))?;
        m.retag_regions(|c, _| {
            if c.y < 0.0 && c.y > -depth {
                2
            } else if c.x > coil.r1 && c.x < coil.r2 && c.y > coil.l1 && c.y < coil.l2 {
                3
            } else {
                1
            }
        });
        Arc::new(m)
    };
    let solve = |s: f64| -> Result<EddySolution, CaseError> {
        let mut b = EddyProblemBuilder::new(Formulation::Axisymmetric)
            .frequency(f)
            .material(1, Material::air())
            .material(2, Material::new(s, 1.0).map_err(err("material"))?)
            .coil(
                Coil::new(
                    "coil",
                    &[(3, 1.0)],
                    coil.turns,
                    Drive::Current(c64::new(1.0, 0.0)),
                )
                .map_err(err("coil"))?,
            );
        for tag in [generate::XMAX, generate::YMIN, generate::YMAX] {
            b = b.dirichlet(tag, zero());
        }
        b.build(mesh.clone())
            .and_then(|p| p.solve())
            .map_err(err("coil solve"))
    };
    let z0 = solve(0.0)?.impedance(0).z;
    let z = solve(sigma)?.impedance(0).z;
    Ok((z0, z - z0))
}

fn dodd_deeds_case(ctx: &Context, plate: Option<f64>) -> Result<Vec<Row>, CaseError> {
    let coil = DdCoil {
        r1: 6.15e-3,
        r2: 12.4e-3,
        l1: 0.88e-3,
        l2: 0.88e-3 + 6.15e-3,
        turns: 100.0,
    };
    let (sigma, f) = (3.5e7, 5.0e3);
    let delta = (2.0 / (2.0 * PI * f * MU0 * sigma)).sqrt();
    let c = plate.map(|k| k * delta);
    // the reference and its convergence: panels halved, range doubled
    let (z0r, dzr) = dodd_deeds(coil, sigma, f, c, 2.0, 2000.0);
    let (z0c, dzc) = dodd_deeds(coil, sigma, f, c, 1.0, 1000.0);
    let conv_z0 = ((z0c - z0r).norm() / z0r.norm()).max(0.0);
    let conv_dz = (dzc - dzr).norm() / dzr.norm();
    let h_surf = delta / if ctx.full() { 10.0 } else { 5.0 };
    let depth = c.unwrap_or(0.2);
    let (z0, dz) = dd_fe(coil, sigma, f, depth, h_surf)?;
    let w = 2.0 * PI * f;
    let mut rows = Vec::new();
    if plate.is_none() {
        // the brief's bound: self-inductance within 0.5 %
        rows.push(Row::relative(
            "self_inductance",
            z0.im / w,
            z0r.im / w,
            0.005,
            "H",
        ));
    }
    // the brief's bound: impedance change within 2 %
    rows.push(Row::relative("delta_r", dz.re, dzr.re, 0.02, "Ohm"));
    rows.push(Row::relative("delta_x", dz.im, dzr.im, 0.02, "Ohm"));
    // the reference integrals change by less than 1e-6 when the α range doubles and the
    // panels halve: their own error is far below the FE tolerance
    rows.push(Row::range(
        "reference_convergence_z0",
        conv_z0,
        None,
        Some(1e-6),
        "1",
    ));
    rows.push(Row::range(
        "reference_convergence_delta_z",
        conv_dz,
        None,
        Some(1e-6),
        "1",
    ));
    rows.push(Row::measured("reference_l0", z0r.im / w, "H"));
    rows.push(Row::measured("reference_delta_r", dzr.re, "Ohm"));
    rows.push(Row::measured("reference_delta_x", dzr.im, "Ohm"));
    Ok(rows)
}

fn dodd_deeds_halfspace(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    dodd_deeds_case(ctx, None)
}

fn dodd_deeds_plate(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    dodd_deeds_case(ctx, Some(1.25))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bessel_values_match_tables() {
        // A&S Table 9.1: J0(1) = 0.7651976866, J1(1) = 0.4400505857, J1(30) = −0.1187510626
        assert!((bessel_j(0, c64::new(1.0, 0.0), 64).re - 0.765_197_686_6).abs() < 1e-10);
        assert!((j1(1.0) - 0.440_050_585_7).abs() < 1e-10);
        assert!((j1(30.0) + 0.118_751_062_6).abs() < 1e-9);
        // the asymptotic and trapezoid forms agree where they meet
        assert!((j1(25.0) - bessel_j(1, c64::new(25.0, 0.0), 128).re).abs() < 1e-11);
        let j1_26 = bessel_j(1, c64::new(26.0, 0.0), 128).re;
        assert!((j1(26.0) - j1_26).abs() < 1e-11);
    }
}
