//! Verification cases of the 3D (Nédélec, `H(curl)`) eddy-current path:
//!
//! - `em-mms-nedelec`: a manufactured solution of `∇×(ν∇×E) + κE = f` on the unit cube
//!   with the lowest-order Nédélec element of `fem-core`: observed orders of the L2 and
//!   curl errors, fitted by least squares over at least three meshes (first order
//!   expected: Monk 2003, Thm. 5.41; Roache 2002 for the method of manufactured
//!   solutions).
//! - `em-axi-vs-3d`: a circular coil over a conducting plate, solved axisymmetric
//!   (`A_φ`, P1) and 3D (`A*`, Nédélec, on a quarter of the cylinder extruded from a polar
//!   mesh), on the same r–z grid lines: Joule power and impedance compared.

use crate::case::{Case, CaseError, Context, Kind, err};
use crate::record::Row;
use em_fem::{Coil, CoilPath, Drive, EddyProblemBuilder, Formulation, Material, c64};
use fem_core::edge_space::{add_curl_curl, add_edge_mass, edge_load, integrate_edge};
use fem_core::{Dim, EdgeSpace, LinearSolver, Mesh, SolverOptions, assembly, generate};
use nalgebra::{Point3, Vector3};
use std::f64::consts::PI;
use std::sync::Arc;

/// The cases of the 3D eddy-current path.
pub fn cases() -> Vec<Case> {
    let v = |krate, name, summary, run| Case {
        name,
        krate,
        kind: Kind::Verify,
        summary,
        run,
    };
    vec![
        v(
            "fem-core",
            "em-mms-nedelec",
            "Manufactured solution E = (sin πy, sin πz, sin πx) of curl ν curl E + κE = f on the unit cube, lowest-order Nédélec tetrahedra, n×E prescribed: observed orders of ‖E − E_h‖ and ‖curl(E − E_h)‖ fitted over ≥ 3 meshes, first order expected.",
            mms_nedelec,
        ),
        v(
            "em-fem",
            "em-axi-vs-3d",
            "Circular coil (r 40–60 mm, 20 mm tall) 10 mm over a 10 mm plate (σ = 1e4 S/m, 70 kHz): axisymmetric A_phi (P1) against 3D A* on Nédélec tetrahedra (quarter model extruded from a polar mesh, same r–z grid lines): Joule power, R and L within 3 % (L within 5 % at the quick size).",
            axi_vs_3d,
        ),
        Case {
            name: "em-solve-3d",
            krate: "em-fem",
            kind: Kind::Bench,
            summary: "A rectangular frame coil over an 80 mm lift (σ = 1e4 S/m, 70 kHz; skin depth 19 mm), quarter model on graded tetrahedra, at growing sizes: build time, COCG + Hiptmair-Xu solve time on 1 and 2 threads, iterations, and the sparse LU's time and power where its factor fits (the iterative power to 1e-6 of it); the relative-residual knob against LU; peak memory; the 10^5-edge target (under 30 s); FEniCSx (DOLFINx 0.5, N1curl, MUMPS) on the same mesh and cell data as the peer, 1 and 2 processes, its power checked against ours (1e-5).",
            run: bench_solve_3d,
        },
    ]
}

/// Least-squares slope of `y` against `x`.
fn slope(x: &[f64], y: &[f64]) -> f64 {
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = x.iter().map(|a| (a - mx) * (a - mx)).sum();
    sxy / sxx
}

// ---- em-mms-nedelec ----------------------------------------------------------------

/// The manufactured field: `∇×E = −π(cos πz, cos πx, cos πy)` and `∇×∇×E = π²E`, so
/// `f = (νπ² + κ)E` for constant ν, κ (ν = 1, κ = 10: the mass term is as large as the
/// curl–curl term, so an error in either shows).
fn mms_e(x: &Point3<f64>) -> Vector3<f64> {
    Vector3::new((PI * x.y).sin(), (PI * x.z).sin(), (PI * x.x).sin())
}

fn mms_curl(x: &Point3<f64>) -> Vector3<f64> {
    -PI * Vector3::new((PI * x.z).cos(), (PI * x.x).cos(), (PI * x.y).cos())
}

/// The errors `(h, ‖E − E_h‖, ‖∇×(E − E_h)‖)` on the `n³`-cube Kuhn mesh of the unit
/// cube, with the discrete operator `curl_scale·∇×ν∇× + mass_scale·κ` against the
/// right-hand side of the true operator (scales ≠ 1 make a wrong operator, which the
/// case must reject).
pub fn mms_errors(
    n: usize,
    curl_scale: f64,
    mass_scale: f64,
) -> Result<(f64, f64, f64), CaseError> {
    let (nu, kappa) = (1.0, 10.0);
    let mesh = Arc::new(generate::cuboid([0.0; 3], [1.0; 3], [n; 3], None).map_err(err("mesh"))?);
    let space = EdgeSpace::new(mesh);
    let mut a = assembly::pattern(&space);
    add_curl_curl(&space, &mut a, curl_scale, |_, _| nu).map_err(err("curl-curl"))?;
    add_edge_mass(&space, &mut a, mass_scale, |_, _| kappa).map_err(err("mass"))?;
    // f is smooth: a degree-4 rule makes its quadrature error (h⁴) invisible at h¹
    let mut b =
        edge_load(&space, 4, |_, x| mms_e(x) * (nu * PI * PI + kappa)).map_err(err("load"))?;
    // n×E = n×E_exact on the boundary: the interpolated edge moments, eliminated
    let exact = space.interpolate(mms_e);
    let nd = space.n_dofs();
    let mut fixed = vec![false; nd];
    let mut g = vec![0.0; nd];
    for tag in 1..=6 {
        for d in space.boundary_dofs(tag) {
            fixed[d] = true;
            g[d] = exact[d];
        }
    }
    let coupling = a.eliminate(&fixed);
    let mut cg = vec![0.0; nd];
    coupling.mul_vec(&g, &mut cg);
    for i in 0..nd {
        b[i] = if fixed[i] { g[i] } else { b[i] - cg[i] };
    }
    let e = LinearSolver::new(&a, SolverOptions::default())
        .map_err(err("factorisation"))?
        .solve(&b)
        .map_err(err("solve"))?;
    // the errors by a degree-4 rule per cell (the integrands are smooth on each cell)
    let l2 = integrate_edge(&space, 4, |cv, q| {
        (cv.value_at(&e, q) - mms_e(&cv.points[q])).norm_squared()
    })
    .map_err(err("L2 error"))?
    .sqrt();
    let curl = integrate_edge(&space, 4, |cv, q| {
        (cv.curl_at(&e, q) - mms_curl(&cv.points[q])).norm_squared()
    })
    .map_err(err("curl error"))?
    .sqrt();
    Ok((1.0 / n as f64, l2, curl))
}

/// The rows of the MMS case for the meshes `ns` and the operator scales.
pub fn mms_rows(ns: &[usize], curl_scale: f64, mass_scale: f64) -> Result<Vec<Row>, CaseError> {
    let (mut lh, mut le, mut lc) = (Vec::new(), Vec::new(), Vec::new());
    let mut rows = Vec::new();
    for &n in ns {
        let (h, l2, curl) = mms_errors(n, curl_scale, mass_scale)?;
        rows.push(Row::measured(&format!("l2_error_n{n}"), l2, "1"));
        rows.push(Row::measured(&format!("curl_error_n{n}"), curl, "1/m"));
        lh.push(h.ln());
        le.push(l2.ln());
        lc.push(curl.ln());
    }
    // first order for the lowest-order Nédélec element of the first kind, in both the L2
    // norm and the curl seminorm (Monk 2003, Thm. 5.41). The band 0.9–1.2 admits the
    // pre-asymptotic curvature of a fit over a few coarse meshes and rejects both a
    // stalled error (order ≈ 0, a wrong operator) and a spurious higher order.
    rows.push(Row::range(
        "l2_order",
        slope(&lh, &le),
        Some(0.9),
        Some(1.2),
        "1",
    ));
    rows.push(Row::range(
        "curl_order",
        slope(&lh, &lc),
        Some(0.9),
        Some(1.2),
        "1",
    ));
    Ok(rows)
}

fn mms_nedelec(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    let ns: &[usize] = if ctx.full() {
        &[4, 8, 12, 16, 24]
    } else {
        &[2, 4, 8]
    };
    mms_rows(ns, 1.0, 1.0)
}

// ---- em-axi-vs-3d -------------------------------------------------------------------

/// A quarter cylinder `0 ≤ θ ≤ π/2`, `ρ ≤ radii.last()`, `zs[0] ≤ z ≤ zs.last()`: a
/// polar triangle mesh (a fan at the axis, then `m` segments per ring on the rings
/// `radii[1..]`) extruded through the layers `zs`, each prism split into three
/// tetrahedra by the global node order (the diagonal of every side quad runs from the
/// lower-numbered bottom node to the higher-numbered top node, the same from both
/// prisms sharing it, so the split is conforming). All boundary faces tagged 1.
fn quarter_cylinder(radii: &[f64], m: usize, zs: &[f64]) -> Result<Mesh, CaseError> {
    let nr = radii.len();
    let ring = |i: usize, j: usize| if i == 0 { 0 } else { 1 + (i - 1) * (m + 1) + j };
    let n2 = 1 + (nr - 1) * (m + 1);
    let mut p2 = vec![[0.0, 0.0]; n2];
    for i in 1..nr {
        for j in 0..=m {
            let t = 0.5 * PI * j as f64 / m as f64;
            p2[ring(i, j)] = [radii[i] * t.cos(), radii[i] * t.sin()];
        }
    }
    let mut tris = Vec::new();
    for j in 0..m {
        tris.push([0, ring(1, j), ring(1, j + 1)]);
    }
    for i in 1..nr - 1 {
        for j in 0..m {
            let (a, b, c, d) = (
                ring(i, j),
                ring(i + 1, j),
                ring(i + 1, j + 1),
                ring(i, j + 1),
            );
            tris.push([a, b, c]);
            tris.push([a, c, d]);
        }
    }
    let nz = zs.len();
    let id = |k: usize, n: usize| k * n2 + n;
    let mut nodes = Vec::with_capacity(n2 * nz);
    for &z in zs {
        for p in &p2 {
            nodes.push(Point3::new(p[0], p[1], z));
        }
    }
    let mut cells = Vec::new();
    for k in 0..nz - 1 {
        for t in &tris {
            let mut v = *t;
            v.sort_unstable();
            let (b, u) = (|n: usize| id(k, n), |n: usize| id(k + 1, n));
            for mut tet in [
                [b(v[0]), b(v[1]), b(v[2]), u(v[2])],
                [b(v[0]), b(v[1]), u(v[1]), u(v[2])],
                [b(v[0]), u(v[0]), u(v[1]), u(v[2])],
            ] {
                let (p0, p1, p2, p3) = (nodes[tet[0]], nodes[tet[1]], nodes[tet[2]], nodes[tet[3]]);
                if (p1 - p0).cross(&(p2 - p0)).dot(&(p3 - p0)) < 0.0 {
                    tet.swap(2, 3);
                }
                cells.extend_from_slice(&tet);
            }
        }
    }
    // boundary: bottom and top layers, the outer ring, the planes θ = 0 and θ = π/2
    let mut facets = Vec::new();
    for t in &tris {
        facets.extend_from_slice(&[id(0, t[0]), id(0, t[1]), id(0, t[2])]);
        facets.extend_from_slice(&[id(nz - 1, t[0]), id(nz - 1, t[1]), id(nz - 1, t[2])]);
    }
    let mut side = |x: usize, y: usize| {
        let (x, y) = (x.min(y), x.max(y));
        for k in 0..nz - 1 {
            facets.extend_from_slice(&[id(k, x), id(k, y), id(k + 1, y)]);
            facets.extend_from_slice(&[id(k, x), id(k + 1, y), id(k + 1, x)]);
        }
    };
    for j in 0..m {
        side(ring(nr - 1, j), ring(nr - 1, j + 1));
    }
    for i in 0..nr - 1 {
        side(ring(i, 0), ring(i + 1, 0));
        side(ring(i, m), ring(i + 1, m));
    }
    let nf = facets.len() / 3;
    let ncell = cells.len() / 4;
    Mesh::new(
        Dim::Three,
        nodes,
        cells,
        vec![1; ncell],
        facets,
        vec![1; nf],
    )
    .map_err(err("quarter cylinder"))
}

/// The coil and plate of `em-axi-vs-3d`.
struct AxiCase {
    r1: f64,
    r2: f64,
    z1: f64,
    z2: f64,
    plate: f64,
    sigma: f64,
    f: f64,
}

const AIR: u32 = 1;
const PLATE: u32 = 2;
const COIL: u32 = 3;

impl AxiCase {
    fn region(&self, rho: f64, z: f64) -> u32 {
        if z < 0.0 && z > -self.plate {
            PLATE
        } else if rho > self.r1 && rho < self.r2 && z > self.z1 && z < self.z2 {
            COIL
        } else {
            AIR
        }
    }
    fn builder(&self, form: Formulation) -> Result<EddyProblemBuilder, CaseError> {
        let mut coil = Coil::new(
            "loop",
            &[(COIL, 1.0)],
            1.0,
            Drive::Current(c64::new(1.0, 0.0)),
        )
        .map_err(err("coil"))?;
        if form == Formulation::ThreeD {
            coil = coil
                .with_path(CoilPath::Circular {
                    center: Point3::origin(),
                    r1: self.r1,
                    r2: self.r2,
                    z1: self.z1,
                    z2: self.z2,
                })
                .map_err(err("coil path"))?;
        }
        Ok(EddyProblemBuilder::new(form)
            .frequency(self.f)
            .material(AIR, Material::air())
            .material(PLATE, Material::new(self.sigma, 1.0).map_err(err("plate"))?)
            .coil(coil))
    }
}

/// `(P, Z)` axisymmetric and 3D (the quarter model's power and impedance times 4).
/// A Joule power (W) and an impedance (Ω).
type PowerZ = (f64, c64);

/// The radial and vertical grid lines of the coil-over-plate scene at spacing `h`.
fn axi_axes(c: &AxiCase, h: f64) -> Result<(Vec<f64>, Vec<f64>), CaseError> {
    let big = 0.25;
    let rs = generate::axis_segments(
        &[0.0, c.r1, c.r2, big],
        &[(h, h), (h, h), (h, 6.0 * h)],
        1.3,
    )
    .map_err(err("r axis"))?;
    let hz = h / 2.0;
    let zs = generate::axis_segments(
        &[-0.2, -c.plate, 0.0, c.z1, c.z2, big],
        &[(6.0 * h, hz), (hz, hz), (hz, hz), (hz, h), (h, 6.0 * h)],
        1.3,
    )
    .map_err(err("z axis"))?;
    Ok((rs, zs))
}

/// The 3D problem of the scene on the quarter cylinder of `m` sectors per quarter turn.
fn problem_3d(c: &AxiCase, h: f64, m: usize) -> Result<em_fem::EddyProblem, CaseError> {
    let (rs, zs) = axi_axes(c, h)?;
    let mut mesh = quarter_cylinder(&rs, m, &zs)?;
    mesh.retag_regions(|p, _| c.region(p.x.hypot(p.y), p.z));
    c.builder(Formulation::ThreeD)?
        .dirichlet(1, c64::new(0.0, 0.0))
        .build(Arc::new(mesh))
        .map_err(err("3D build"))
}

fn axi_and_3d(c: &AxiCase, h: f64, m: usize) -> Result<(PowerZ, PowerZ, usize), CaseError> {
    let (rs, zs) = axi_axes(c, h)?;
    // axisymmetric on the r–z grid
    let mut axi_mesh = generate::rectangle_from_axes(&rs, &zs).map_err(err("r-z mesh"))?;
    axi_mesh.retag_regions(|p, _| c.region(p.x, p.y));
    let mut b = c.builder(Formulation::Axisymmetric)?;
    for tag in [generate::XMAX, generate::YMIN, generate::YMAX] {
        b = b.dirichlet(tag, c64::new(0.0, 0.0));
    }
    let axi = b
        .build(Arc::new(axi_mesh))
        .and_then(|p| p.solve())
        .map_err(err("axisymmetric solve"))?;
    // 3D on the quarter cylinder with the same radial and vertical grid lines
    let p3 = problem_3d(c, h, m)?;
    let n3 = p3.n_dofs();
    let s3 = p3.solve().map_err(err("3D solve"))?;
    Ok((
        (axi.total_power(), axi.impedance(0).z),
        (4.0 * s3.total_power(), s3.impedance(0).z * 4.0),
        n3,
    ))
}

fn axi_vs_3d(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    let c = AxiCase {
        r1: 0.04,
        r2: 0.06,
        z1: 0.01,
        z2: 0.03,
        plate: 0.01,
        sigma: 1.0e4,
        f: 70e3,
    };
    // the 3D solve is iterative (COCG + Hiptmair–Xu): 62k edges at full size in about
    // 15 s; by LU, 45k edges needed over 11 GB on this machine
    let (h, m) = if ctx.full() { (0.01, 16) } else { (0.02, 8) };
    let ((pa, za), (p3, z3), n3) = axi_and_3d(&c, h, m)?;
    let w = 2.0 * PI * c.f;
    // the brief's bound for the power, and the same for R = 2P/I²: two discretisations
    // of one problem (P1 nodal r–z against lowest-order edge elements on chords of the
    // circle). The self-inductance is dominated by the coil's own field, resolved across
    // the winding by two elements at h = 10 mm (full: +1.9 %, held to the brief's 3 %)
    // and by one at the quick size's 20 mm, where the axisymmetric L alone moves by 3.5 %
    // from h = 20 to 15 mm: the quick run holds L to 5 %.
    let l_tol = if ctx.full() { 0.03 } else { 0.05 };
    Ok(vec![
        Row::relative("joule_power", p3, pa, 0.03, "W"),
        Row::relative("resistance", z3.re, za.re, 0.03, "Ohm"),
        Row::relative("inductance", z3.im / w, za.im / w, l_tol, "H"),
        Row::measured("reference_power_axisymmetric", pa, "W"),
        Row::measured("edges_3d", n3 as f64, "1"),
    ])
}

// ---- em-solve-3d -------------------------------------------------------------------

/// The largest system the bench solves by LU too (32,680 edges: 42 s on one thread, the
/// process peak 2.03 GB in the record of this bench).
const DIRECT_MAX_EDGES: usize = 40_000;

/// The bench's frame coil: opening 80 × 120 mm, bars 20 mm wide and 10 mm tall, 10 mm
/// above the surface.
const FRAME: CoilPath = CoilPath::Rectangular {
    center: Point3::new(0.0, 0.0, 0.0),
    half_x: 0.04,
    half_y: 0.06,
    width: 0.02,
    z1: 0.01,
    z2: 0.02,
};
/// The lift's conductivity in the bench's scene, S/m.
const FRAME_LIFT_SIGMA: f64 = 1.0e4;
/// The lift's region tag in the bench's scene.
const FRAME_LIFT: u32 = 2;

/// The bench's mesh: a quarter model (x, y ≥ 0) of [`FRAME`] over an 80 mm lift, in a
/// 0.3 × 0.3 × 0.4 m box; graded Cartesian tetrahedra with spacing `h` near the coil
/// and the lift's top (the bars' grid lines are the mitred corners' too, so every corner
/// cell lies on one side of the mitre).
fn frame_mesh(h: f64) -> Result<Mesh, CaseError> {
    let g = 1.5;
    let axis = |bars: [f64; 2]| {
        generate::axis_segments(
            &[0.0, bars[0], bars[1], 0.15, 0.3],
            &[(h, h), (h, h), (h, 2.0 * h), (2.0 * h, 8.0 * h)],
            g,
        )
        .map_err(err("axis"))
    };
    let (xs, ys) = (axis([0.04, 0.06])?, axis([0.06, 0.08])?);
    let zs = generate::axis_segments(
        &[-0.2, -0.08, -0.02, 0.0, 0.01, 0.02, 0.2],
        &[
            (8.0 * h, 2.0 * h),
            (2.0 * h, h),
            (h, h),
            (h, h),
            (h, h),
            (h, 8.0 * h),
        ],
        g,
    )
    .map_err(err("z axis"))?;
    let mut mesh = generate::cuboid_from_axes(&xs, &ys, &zs).map_err(err("mesh"))?;
    mesh.retag_regions(|c, _| {
        let in_frame = c.x < 0.06 && c.y < 0.08 && (c.x > 0.04 || c.y > 0.06);
        if (-0.08..0.0).contains(&c.z) && c.x < 0.15 && c.y < 0.15 {
            FRAME_LIFT
        } else if (0.01..0.02).contains(&c.z) && in_frame {
            COIL
        } else {
            AIR
        }
    });
    Ok(mesh)
}

/// The bench's scene: [`FRAME`] at 1 A over the lift of σ = 1e4 S/m at 70 kHz (skin
/// depth 19 mm: the curl–curl and eddy terms both matter, the hardest regime for the
/// preconditioner) on [`frame_mesh`]; every face, the symmetry planes included, has
/// n × A = 0.
fn frame_over_lift(mesh: Arc<Mesh>) -> Result<em_fem::EddyProblem, CaseError> {
    let coil = Coil::new(
        "frame",
        &[(COIL, 1.0)],
        1.0,
        Drive::Current(c64::new(1.0, 0.0)),
    )
    .and_then(|c| c.with_path(FRAME))
    .map_err(err("coil"))?;
    let mut b = EddyProblemBuilder::new(Formulation::ThreeD)
        .frequency(70e3)
        .material(AIR, Material::air())
        .material(
            FRAME_LIFT,
            Material::new(FRAME_LIFT_SIGMA, 1.0).map_err(err("lift"))?,
        )
        .coil(coil);
    for tag in 1..=6 {
        b = b.dirichlet(tag, c64::new(0.0, 0.0));
    }
    b.build(mesh).map_err(err("3D build"))
}

/// What the FEniCSx peer reports for one mesh.
struct DolfinxRun {
    edges: f64,
    power: f64,
    /// Mesh built to power, s.
    total: f64,
    assemble: f64,
    solve: f64,
    /// Peak resident memory summed over the peer's processes, B.
    peak_rss: f64,
}

/// The complex build of PETSc that Debian's `python3-dolfinx-complex` runs on.
const PETSC_COMPLEX: &str = "/usr/lib/petscdir/petsc3.18/x86_64-linux-gnu-complex";

/// Writes the input of `tests/peers/dolfinx_eddy3d.py` to `dir`: the bench's `mesh`,
/// with the cell data of [`frame_over_lift`]: ν₀
/// everywhere (μ_r = 1), σ, the gauge coefficient `ε ν₀/ℓ²` in the non-conducting
/// cells (em-fem's default ε and its `ℓ`, the bounding box's diagonal), and the unit
/// current's density `J⁰ = t(x)/S` in the coil's cells (`t` the path's direction at the
/// cell's centroid, constant on each cell of this mesh). Or says why it could not.
fn write_dolfinx_input(mesh: &Mesh, dir: &std::path::Path) -> Result<(), String> {
    if !std::path::Path::new(PETSC_COMPLEX).exists() {
        return Err(format!(
            "no complex PETSc at {PETSC_COMPLEX} (apt-get install python3-dolfinx-complex)"
        ));
    }
    std::fs::create_dir_all(dir).map_err(|e| format!("scratch {}: {e}", dir.display()))?;
    let write = |name: &str, values: &mut dyn Iterator<Item = [u8; 8]>| {
        let bytes: Vec<u8> = values.flatten().collect();
        std::fs::write(dir.join(name), bytes).map_err(|e| format!("{name}: {e}"))
    };
    write(
        "nodes.f64",
        &mut mesh
            .nodes()
            .iter()
            .flat_map(|p| [p.x, p.y, p.z])
            .map(f64::to_le_bytes),
    )?;
    write(
        "cells.i64",
        &mut (0..mesh.n_cells())
            .flat_map(|c| mesh.cell(c).iter().map(|&n| (n as i64).to_le_bytes())),
    )?;
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for p in mesh.nodes() {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let diag2: f64 = (0..3).map(|k| (hi[k] - lo[k]).powi(2)).sum();
    let nu0 = 1.0 / em_fem::MU0;
    let gauge = em_fem::three_d::DEFAULT_REGULARISATION * nu0 / diag2;
    let sigma = |r: u32| {
        if r == FRAME_LIFT {
            FRAME_LIFT_SIGMA
        } else {
            0.0
        }
    };
    let regions = mesh.regions();
    write("nu.f64", &mut regions.iter().map(|_| nu0.to_le_bytes()))?;
    write(
        "sigma.f64",
        &mut regions.iter().map(|&r| sigma(r).to_le_bytes()),
    )?;
    write(
        "gauge.f64",
        &mut regions
            .iter()
            .map(|&r| if sigma(r) == 0.0 { gauge } else { 0.0 }.to_le_bytes()),
    )?;
    let density = 1.0 / FRAME.cross_section();
    write(
        "j0.f64",
        &mut (0..mesh.n_cells()).flat_map(|c| {
            let j = if regions[c] == COIL {
                let centroid = mesh
                    .cell(c)
                    .iter()
                    .fold(Vector3::zeros(), |s, &n| s + mesh.nodes()[n].coords)
                    / 4.0;
                FRAME.direction(&Point3::from(centroid)) * density
            } else {
                Vector3::zeros()
            };
            [j.x, j.y, j.z].map(f64::to_le_bytes)
        }),
    )?;
    std::fs::write(dir.join("params.json"), "{\"frequency\": 70000.0}").map_err(|e| e.to_string())
}

/// Runs the FEniCSx peer (DOLFINx 0.5 with the complex PETSc, MUMPS LU) on the input in
/// `dir` with `processes` MPI processes of one thread each. Or says why it could not.
fn run_dolfinx(dir: &std::path::Path, processes: usize) -> Result<DolfinxRun, String> {
    let script = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("peers/dolfinx_eddy3d.py");
    let mut cmd = if processes > 1 {
        let mut c = std::process::Command::new("mpirun");
        c.args([
            "--allow-run-as-root",
            "-np",
            &processes.to_string(),
            "/usr/bin/python3",
        ]);
        c
    } else {
        std::process::Command::new("/usr/bin/python3")
    };
    let out = cmd
        .arg(&script)
        .arg(dir)
        .env("PETSC_DIR", PETSC_COMPLEX)
        .env("OMP_NUM_THREADS", "1")
        .output()
        .map_err(|e| format!("the peer's interpreter: {e}"))?;
    let stdout = String::from_utf8_lossy(&out.stdout);
    if !out.status.success() {
        let err = String::from_utf8_lossy(&out.stderr);
        return Err(format!(
            "the peer failed: {}",
            err.lines().rev().take(6).collect::<Vec<_>>().join(" | ")
        ));
    }
    let line = stdout.lines().last().unwrap_or_default();
    let v: serde_json::Value =
        serde_json::from_str(line).map_err(|e| format!("peer output {line:?}: {e}"))?;
    let get = |k: &str| {
        v.get(k)
            .and_then(serde_json::Value::as_f64)
            .ok_or_else(|| format!("peer output has no {k}: {line}"))
    };
    if get("reason")? <= 0.0 {
        return Err(format!("the peer's solver did not converge: {line}"));
    }
    Ok(DolfinxRun {
        edges: get("edges")?,
        power: get("power")?,
        total: get("time_total")?,
        assemble: get("time_assemble")?,
        solve: get("time_solve")?,
        peak_rss: get("peak_rss")?,
    })
}

fn bench_solve_3d(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    use em_fem::EmSolver;
    use fem_core::hiptmair_xu::Cycle;
    use std::time::Instant;
    // spacings near the coil: about 2.7× more edges per step
    let sizes: &[f64] = if ctx.full() {
        &[0.02, 0.014, 0.01, 0.0065]
    } else {
        &[0.03]
    };
    let mut rows = Vec::new();
    let mut target = None;
    let mut knob = None;
    let mut direct = Vec::new();
    let mut peers = ctx.peers;
    for (i, &h) in sizes.iter().enumerate() {
        let t0 = Instant::now();
        let mesh = Arc::new(frame_mesh(h)?);
        let p = frame_over_lift(mesh.clone())?;
        let build = t0.elapsed().as_secs_f64();
        let n = p.n_dofs();
        rows.push(Row::measured(&format!("edges_{i}"), n as f64, "1"));
        rows.push(Row::measured(&format!("time_build_{i}"), build, "s"));
        let mut power_it = f64::NAN;
        let mut one_thread = f64::NAN;
        for &t in &ctx.threads {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(t)
                .build()
                .map_err(|e| CaseError::from_err("thread pool", e))?;
            let t0 = Instant::now();
            let s = pool
                .install(|| p.solve_with(EmSolver::iterative()))
                .map_err(err("iterative solve"))?;
            let dt = t0.elapsed().as_secs_f64();
            rows.push(Row::measured(&format!("time_iterative_{i}"), dt, "s").with_threads(t));
            if t == 1 {
                one_thread = dt;
            }
            if t == ctx.threads[0] {
                rows.push(Row::measured(
                    &format!("iterations_{i}"),
                    s.iterations()[0] as f64,
                    "1",
                ));
                power_it = s.total_power();
                rows.push(Row::measured(
                    &format!("power_iterative_{i}"),
                    power_it,
                    "W",
                ));
            }
            if n >= 100_000 {
                target = Some(target.map_or(dt, |x: f64| x.min(dt)));
            }
        }
        if peers {
            let dir = ctx.scratch.join("em-solve-3d-dolfinx");
            let runs = write_dolfinx_input(&mesh, &dir).and_then(|()| {
                ctx.threads
                    .iter()
                    .map(|&t| run_dolfinx(&dir, t).map(|r| (t, r)))
                    .collect::<Result<Vec<_>, String>>()
            });
            match runs {
                Ok(runs) => {
                    for (t, run) in runs {
                        let row = |q: &str, v: f64, unit: &str| {
                            Row::measured(&format!("{q}_{i}"), v, unit).with_threads(t)
                        };
                        rows.push(row("peer_dolfinx_time", run.total, "s"));
                        rows.push(row("peer_dolfinx_assemble_time", run.assemble, "s"));
                        rows.push(row("peer_dolfinx_solve_time", run.solve, "s"));
                        rows.push(row("peer_dolfinx_peak_rss", run.peak_rss, "B"));
                        if t != ctx.threads[0] {
                            continue;
                        }
                        rows.push(Row::measured(
                            &format!("peer_dolfinx_edges_{i}"),
                            run.edges,
                            "1",
                        ));
                        rows.push(Row::measured(
                            &format!("peer_dolfinx_power_{i}"),
                            run.power,
                            "W",
                        ));
                        // the same discrete problem (mesh, forms, source, gauge, boundary):
                        // only our iterative residual (1e-8, the power to 1e-6 of LU's)
                        // and the peer's direct solve separate the powers
                        rows.push(Row::relative(
                            &format!("power_vs_dolfinx_{i}"),
                            power_it,
                            run.power,
                            1e-5,
                            "W",
                        ));
                        if t == 1 {
                            // the peer's mesh-to-power time against ours (build and
                            // solve), one process against one thread
                            rows.push(Row::measured(
                                &format!("speedup_over_dolfinx_{i}"),
                                run.total / (build + one_thread),
                                "1",
                            ));
                        }
                    }
                }
                Err(why) => {
                    eprintln!("em-solve-3d: FEniCSx not run: {why}");
                    rows.push(Row::measured("peer_dolfinx_unavailable", 1.0, "1"));
                    peers = false;
                }
            }
        }
        let estimate = p.estimated_factor_bytes().map_err(err("LU estimate"))?;
        rows.push(Row::measured(&format!("lu_estimate_{i}"), estimate, "B"));
        rows.push(Row::measured(
            &format!("peak_rss_after_iterative_{i}"),
            crate::driver::peak_rss_bytes(),
            "B",
        ));
        if n <= DIRECT_MAX_EDGES {
            direct.push((i, p, power_it));
        }
    }
    // LU after every iterative solve, so that the peak memory above is the iterative
    // solver's own
    for (i, p, power_it) in direct {
        let t0 = Instant::now();
        let d = p
            .solve_with(EmSolver::direct())
            .map_err(err("direct solve"))?;
        rows.push(Row::measured(
            &format!("time_direct_{i}"),
            t0.elapsed().as_secs_f64(),
            "s",
        ));
        rows.push(Row::measured(
            &format!("peak_rss_after_direct_{i}"),
            crate::driver::peak_rss_bytes(),
            "B",
        ));
        let pd = d.total_power();
        // the default relative residual 1e-8 holds the quadratic power to 1e-6
        rows.push(Row::relative(
            &format!("power_iterative_vs_direct_{i}"),
            power_it,
            pd,
            1e-6,
            "W",
        ));
        knob = Some((p, pd));
    }
    // the knobs at the largest size LU solved: the relative residual against time and
    // the power's error, and the additive cycle
    if let Some((p, pd)) = knob {
        for rtol in [1e-4, 1e-6, 1e-8, 1e-10] {
            let t0 = Instant::now();
            let s = p
                .solve_with(EmSolver::Iterative {
                    rtol,
                    max_iter: 2000,
                    cycle: Cycle::Multiplicative,
                })
                .map_err(err("knob solve"))?;
            let dt = t0.elapsed().as_secs_f64();
            let tag = format!("{rtol:.0e}");
            rows.push(Row::measured(&format!("knob_time_rtol_{tag}"), dt, "s"));
            rows.push(Row::measured(
                &format!("knob_power_error_rtol_{tag}"),
                ((s.total_power() - pd) / pd).abs(),
                "1",
            ));
        }
        let t0 = Instant::now();
        let s = p
            .solve_with(EmSolver::Iterative {
                rtol: em_fem::solver::DEFAULT_RTOL,
                max_iter: 2000,
                cycle: Cycle::Additive,
            })
            .map_err(err("additive solve"))?;
        rows.push(Row::measured(
            "knob_time_additive_cycle",
            t0.elapsed().as_secs_f64(),
            "s",
        ));
        rows.push(Row::measured(
            "knob_iterations_additive_cycle",
            s.iterations()[0] as f64,
            "1",
        ));
    }
    if let Some(t) = target {
        // the brief's target for a 3D solve at 10⁵ edges on this 2-core machine
        rows.push(Row::range(
            "time_iterative_at_1e5_edges",
            t,
            None,
            Some(30.0),
            "s",
        ));
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_wrong_operator_fails_the_order_rows() {
        // the mass term mostly dropped (κ = 10 → 1): the discrete field converges to
        // (π²+10)/(π²+1)·E, the error stalls near 80 % and both fitted orders drop
        // towards zero; likewise a doubled curl–curl term
        let good = mms_rows(&[2, 4, 8], 1.0, 1.0).unwrap();
        assert!(good.iter().all(|r| r.ok()), "{good:?}");
        for (c, m) in [(1.0, 0.1), (2.0, 1.0)] {
            let rows = mms_rows(&[2, 4, 8], c, m).unwrap();
            for q in ["l2_order", "curl_order"] {
                let r = rows.iter().find(|r| r.quantity == q).unwrap();
                assert!(!r.ok(), "scales ({c}, {m}): {q} = {} passed", r.value);
            }
        }
    }

    #[test]
    fn the_3d_cases_pass_at_quick_fidelity() {
        let ctx = Context::quick();
        for case in cases() {
            let rows = (case.run)(&ctx).unwrap();
            assert!(rows.iter().all(|r| r.ok()), "{}: {rows:?}", case.name);
        }
    }
}
