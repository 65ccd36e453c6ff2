//! The 2D eddy-current benchmark `em-solve-2d`: the paper's single-turn coil over an
//! 80 mm inductive lift, in cross-section (planar `A_z`, the go and return conductors of
//! a coil long across the lane) and as a circular turn (axisymmetric `A_φ`), at growing
//! mesh sizes, P1 and P2, on 1 and 2 threads, side by side with GetDP (Debian `getdp`)
//! on the same P1 mesh when it is installed.
//!
//! The scene (the paper's coil is 0.01 m high and 0.2 m wide; its σ and μ_r of the mix
//! are not given, so the lift takes the 3D bench's σ = 1e4 S/m, μ_r = 1): conductor
//! sections of 10 mm × 10 mm, lower face 15 mm above the lift, at `x = ±0.1 m` (planar)
//! or mean radius 0.1 m (axisymmetric); 70 kHz, so the skin depth in the lift is
//! √(2/ωμ₀σ) = 19 mm; `A = 0` on the far boundary, 1 m away. Every mesh is a graded
//! grid of right triangles: spacing `h` over the coil and the lift under it, growing by
//! 1.15 per cell outwards to at most 4h.
//!
//! The peer: GetDP 3.2 (Geuzaine, Dular et al.) reads the same mesh, written here in
//! Gmsh's MSH 2.2 format, and a `.pro` written here with the same weak form
//! (`BF_PerpendicularEdge` nodal basis, `Jacobian Vol` planar or `VolAxiSqu`
//! axisymmetric, the time-harmonic `DtDof` mass term, the source `-js`), and solves it
//! with its default PETSc direct solver (real arithmetic: the complex system as a real
//! system of twice the size). Its time is the wall time of the whole process (mesh read,
//! assembly, solve, the power integral), as ours is from the mesh to the power. In the
//! planar case both codes integrate the same P1 forms exactly (3-point Gauss for the
//! mass), so their powers agree to the solvers' precision: a checked row. GetDP's
//! axisymmetric Jacobian integrates with `r` (not `2πr`) and changes variables to `r²`,
//! so its power is multiplied by 2π here and differs from ours by a quadrature error
//! that vanishes with `h` (a measured row).

use crate::case::{Case, CaseError, Context, Kind, err};
use crate::record::Row;
use em_fem::{Coil, Drive, EddyProblem, EddyProblemBuilder, EmSolver, Formulation, Material, c64};
use fem_core::{Mesh, Order, generate};
use std::f64::consts::PI;
use std::fmt::Write as _;
use std::sync::Arc;
use std::time::Instant;

/// The benchmark of the 2D eddy-current solvers.
pub fn cases() -> Vec<Case> {
    vec![Case {
        name: "em-solve-2d",
        krate: "em-fem",
        kind: Kind::Bench,
        summary: "The paper's single-turn coil (10 x 10 mm sections, 15 mm over an 80 mm lift, σ = 1e4 S/m, 70 kHz) in cross-section (planar, go and return 0.2 m apart) and as a circular turn (axisymmetric, R = 0.1 m), graded triangle meshes of growing size: build + LU solve time on 1 and 2 threads, peak memory, P1 and P2 power error against the finest P2 run; GetDP on the same P1 mesh side by side (time, power; planar power to 1e-6 of ours); the 10^5-unknown target (under 2 s).",
        run: bench_solve_2d,
    }]
}

/// Side of a conductor section, m (the paper's coil height).
const B: f64 = 0.010;
/// Half the coil's width: the go and return sections' centres (planar) or the turn's
/// mean radius (axisymmetric), m.
const HALF_WIDTH: f64 = 0.100;
/// Lift surface to the coil's lower face, m.
const GAP: f64 = 0.015;
/// Lift thickness, m.
const DEPTH: f64 = 0.080;
/// The far boundary (`A = 0`), m.
const FAR: f64 = 1.0;
/// The lift's conductivity, S/m.
const SIGMA: f64 = 1.0e4;
/// Frequency, Hz.
const FREQ: f64 = 70.0e3;
/// The largest cell far from the coil, as a multiple of the fine spacing `h`: the whole
/// mesh refines with `h`. With 12.5 the P1 power stalled 3.5e-4 under the P2 limit from
/// h = 2 to 0.7 mm (0.0246027 W/m at both; the lift's graded cells beyond the coil
/// dominate its error); with 4, P1 at 0.7 mm comes within 5e-6 of P2.
const FAR_CELLS: f64 = 4.0;
/// Cell growth away from the fine zone.
const GROWTH: f64 = 1.15;

// region tags (the MSH file's physical tags too)
const AIR: u32 = 1;
const LIFT: u32 = 2;
const GO: u32 = 3;
const RETURN: u32 = 4;

/// The coil scene's mesh at spacing `h` (m) over the coil and the lift under it.
fn scene_mesh(form: Formulation, h: f64) -> Result<Mesh, CaseError> {
    // grid lines on the coil's faces and the lift's; graded outward from the fine zone
    // (built from 0 outward, then mirrored where the domain is two-sided)
    let fine = HALF_WIDTH + B / 2.0 + 0.04; // the fine zone reaches 40 mm past the coil
    let h_far = FAR_CELLS * h;
    let right = generate::axis_segments(
        &[0.0, HALF_WIDTH - B / 2.0, HALF_WIDTH + B / 2.0, fine, FAR],
        &[(h, h), (h, h), (h, h), (h, h_far)],
        GROWTH,
    )
    .map_err(err("x axis"))?;
    let xs = match form {
        Formulation::Axisymmetric => right,
        _ => mirrored(&right),
    };
    let down = generate::axis_segments(&[0.0, DEPTH, FAR], &[(h, h), (h, h_far)], GROWTH)
        .map_err(err("y axis below"))?;
    let up = generate::axis_segments(
        &[0.0, GAP, GAP + B, FAR],
        &[(h, h), (h, h), (h, h_far)],
        GROWTH,
    )
    .map_err(err("y axis above"))?;
    let mut ys: Vec<f64> = down.iter().rev().map(|y| -y).collect();
    ys.extend_from_slice(&up[1..]);
    let mut mesh = generate::rectangle_from_axes(&xs, &ys).map_err(err("mesh"))?;
    let planar = form == Formulation::Planar;
    mesh.retag_regions(|c, _| {
        let in_band = c.y > GAP && c.y < GAP + B;
        if c.y < 0.0 && c.y > -DEPTH {
            LIFT
        } else if in_band && (c.x - HALF_WIDTH).abs() < B / 2.0 {
            GO
        } else if planar && in_band && (c.x + HALF_WIDTH).abs() < B / 2.0 {
            RETURN
        } else {
            AIR
        }
    });
    Ok(mesh)
}

/// `half` (increasing from 0) and its mirror image: `−half[n] … 0 … half[n]`.
fn mirrored(half: &[f64]) -> Vec<f64> {
    let mut out: Vec<f64> = half.iter().rev().map(|x| -x).collect();
    out.extend_from_slice(&half[1..]);
    out
}

/// The boundary tags on which `A = 0` (the axis of an axisymmetric mesh is fixed by the
/// solver itself).
fn far_tags(form: Formulation) -> Vec<u32> {
    match form {
        Formulation::Axisymmetric => vec![generate::XMAX, generate::YMIN, generate::YMAX],
        _ => vec![
            generate::XMIN,
            generate::XMAX,
            generate::YMIN,
            generate::YMAX,
        ],
    }
}

/// The problem on `mesh` at `order`, the coil at 1 A.
fn scene_problem(
    form: Formulation,
    mesh: Arc<Mesh>,
    order: Order,
) -> Result<EddyProblem, CaseError> {
    let sections: &[(u32, f64)] = match form {
        Formulation::Axisymmetric => &[(GO, 1.0)],
        _ => &[(GO, 1.0), (RETURN, -1.0)],
    };
    let coil = Coil::new("turn", sections, 1.0, Drive::Current(c64::new(1.0, 0.0)))
        .map_err(err("coil"))?;
    let mut b = EddyProblemBuilder::new(form)
        .order(order)
        .frequency(FREQ)
        .material(AIR, Material::air())
        .material(LIFT, Material::new(SIGMA, 1.0).map_err(err("lift"))?)
        .coil(coil);
    for tag in far_tags(form) {
        b = b.dirichlet(tag, c64::new(0.0, 0.0));
    }
    b.build(mesh).map_err(err("build"))
}

/// Builds and solves the scene on `mesh` with `solver`; returns (unknowns, power W or
/// W/m, seconds from the mesh to the power).
fn solve_scene(
    form: Formulation,
    mesh: &Arc<Mesh>,
    order: Order,
    solver: EmSolver,
) -> Result<(usize, f64, f64), CaseError> {
    let t0 = Instant::now();
    let p = scene_problem(form, mesh.clone(), order)?;
    let s = p.solve_with(solver).map_err(err("solve"))?;
    let power = s.total_power();
    Ok((p.n_dofs(), power, t0.elapsed().as_secs_f64()))
}

/// `mesh` in Gmsh's MSH 2.2 ASCII format: the triangles with their region as physical
/// tag, and the boundary lines of `tags` with their tag plus 100.
fn msh22(mesh: &Mesh, tags: &[u32]) -> String {
    let mut s = String::with_capacity(64 * (mesh.n_nodes() + mesh.n_cells()));
    s.push_str("$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n");
    let _ = writeln!(s, "{}", mesh.n_nodes());
    for (i, p) in mesh.nodes().iter().enumerate() {
        let _ = writeln!(s, "{} {:.17e} {:.17e} 0", i + 1, p.x, p.y);
    }
    s.push_str("$EndNodes\n$Elements\n");
    let lines: Vec<usize> = (0..mesh.n_facets())
        .filter(|&f| tags.contains(&mesh.facet_tags()[f]))
        .collect();
    let _ = writeln!(s, "{}", lines.len() + mesh.n_cells());
    let mut id = 0;
    for &f in &lines {
        id += 1;
        let t = mesh.facet_tags()[f] + 100;
        let n = mesh.facet(f);
        let _ = writeln!(s, "{id} 1 2 {t} {t} {} {}", n[0] + 1, n[1] + 1);
    }
    for c in 0..mesh.n_cells() {
        id += 1;
        let t = mesh.regions()[c];
        let n = mesh.cell(c);
        let _ = writeln!(s, "{id} 2 2 {t} {t} {} {} {}", n[0] + 1, n[1] + 1, n[2] + 1);
    }
    s.push_str("$EndElements\n");
    s
}

/// The area of region `tag` of `mesh`, m² (in the r–z plane when axisymmetric).
fn region_area(mesh: &Mesh, tag: u32) -> f64 {
    (0..mesh.n_cells())
        .filter(|&c| mesh.regions()[c] == tag)
        .map(|c| mesh.cell_measure(c))
        .sum()
}

/// The GetDP problem of the scene on `mesh`: the weak form of the module docs, P1, the
/// coil's 1 A spread over its sections' meshed areas (as em-fem spreads it).
fn getdp_pro(form: Formulation, mesh: &Mesh, tags: &[u32]) -> String {
    let axi = form == Formulation::Axisymmetric;
    let jac = if axi { "VolAxiSqu" } else { "Vol" };
    let dir: Vec<String> = tags.iter().map(|t| (t + 100).to_string()).collect();
    let js_return = if axi {
        String::new()
    } else {
        format!(
            "  js[CoilRet] = Vector[0, 0, {:e}];\n",
            -1.0 / region_area(mesh, RETURN)
        )
    };
    let coils = if axi { "CoilGo" } else { "CoilGo, CoilRet" };
    format!(
        r#"// em-solve-2d: {name}, written by the benchmark
Group {{
  Air = Region[{AIR}]; Lift = Region[{LIFT}]; CoilGo = Region[{GO}]; CoilRet = Region[{RETURN}];
  Coils = Region[{{{coils}}}];
  Vol = Region[{{Air, Lift, Coils}}];
  Far = Region[{{{dir}}}];
}}
Function {{
  nu[] = 1 / (4e-7 * Pi);
  sigma[Lift] = {SIGMA:e};
  js[CoilGo] = Vector[0, 0, {js_go:e}];
{js_return}  Freq = {FREQ:e};
}}
Constraint {{
  {{ Name A0; Case {{ {{ Region Far; Value 0; }} }} }}
}}
Jacobian {{
  {{ Name J; Case {{ {{ Region All; Jacobian {jac}; }} }} }}
}}
Integration {{
  {{ Name G; Case {{ {{ Type Gauss; Case {{
    {{ GeoElement Triangle; NumberOfPoints 3; }}
    {{ GeoElement Line; NumberOfPoints 2; }} }} }} }} }}
}}
FunctionSpace {{
  {{ Name Ha; Type Form1P;
    BasisFunction {{
      {{ Name se; NameOfCoef ae; Function BF_PerpendicularEdge; Support Vol; Entity NodesOf[All]; }}
    }}
    Constraint {{ {{ NameOfCoef ae; EntityType NodesOf; NameOfConstraint A0; }} }}
  }}
}}
Formulation {{
  {{ Name Eddy; Type FemEquation;
    Quantity {{ {{ Name a; Type Local; NameOfSpace Ha; }} }}
    Equation {{
      Galerkin {{ [ nu[] * Dof{{d a}}, {{d a}} ]; In Vol; Jacobian J; Integration G; }}
      Galerkin {{ DtDof [ sigma[] * Dof{{a}}, {{a}} ]; In Lift; Jacobian J; Integration G; }}
      Galerkin {{ [ -js[], {{a}} ]; In Coils; Jacobian J; Integration G; }}
    }}
  }}
}}
Resolution {{
  {{ Name Eddy;
    System {{ {{ Name S; NameOfFormulation Eddy; Type ComplexValue; Frequency Freq; }} }}
    Operation {{ Generate[S]; Solve[S]; PostOperation[Power]; }}
  }}
}}
PostProcessing {{
  {{ Name Eddy; NameOfFormulation Eddy;
    Quantity {{
      {{ Name P; Value {{ Integral {{ [ 0.5 * sigma[] * SquNorm[Dt[{{a}}]] ];
        In Lift; Jacobian J; Integration G; }} }} }}
    }}
  }}
}}
PostOperation {{
  {{ Name Power; NameOfPostProcessing Eddy;
    Operation {{ Print[ P[Lift], OnGlobal, Format Table, File "power.txt" ]; }} }}
}}
"#,
        name = form.name(),
        dir = dir.join(", "),
        js_go = 1.0 / region_area(mesh, GO),
    )
}

/// What one GetDP run gave.
struct GetdpRun {
    /// Wall time of the whole process, s.
    process: f64,
    /// Wall time between GetDP's own `Started` and `Stopped` reports, s: the mesh read,
    /// assembly, solve and power, without the start-up of MPI and PETSc.
    work: f64,
    /// Joule power, W/m planar or W axisymmetric.
    power: f64,
}

/// The `Wall = …s` figure of GetDP's report line starting with `tag`.
fn getdp_wall(log: &str, tag: &str) -> Option<f64> {
    let line = log.lines().find(|l| l.contains(tag))?;
    let rest = &line[line.find("Wall = ")? + 7..];
    rest[..rest.find('s')?].parse().ok()
}

/// Runs GetDP on `mesh` in `dir` (one process, one thread), or says why it could not.
fn run_getdp(form: Formulation, mesh: &Mesh, dir: &std::path::Path) -> Result<GetdpRun, String> {
    // GetDP needs the axis in its Dirichlet set (em-fem fixes it itself): left free, its
    // axisymmetric coil in air has twice the thin-loop inductance
    let mut tags = far_tags(form);
    if form == Formulation::Axisymmetric {
        tags.push(generate::XMIN);
    }
    std::fs::create_dir_all(dir).map_err(|e| format!("scratch {}: {e}", dir.display()))?;
    std::fs::write(dir.join("scene.msh"), msh22(mesh, &tags)).map_err(|e| e.to_string())?;
    std::fs::write(dir.join("scene.pro"), getdp_pro(form, mesh, &tags))
        .map_err(|e| e.to_string())?;
    let _ = std::fs::remove_file(dir.join("power.txt"));
    let t0 = Instant::now();
    let out = std::process::Command::new("getdp")
        .current_dir(dir)
        .args([
            "scene.pro",
            "-msh",
            "scene.msh",
            "-solve",
            "Eddy",
            "-v",
            "3",
        ])
        .env("OMP_NUM_THREADS", "1")
        .output()
        .map_err(|e| format!("getdp: {e}"))?;
    let process = t0.elapsed().as_secs_f64();
    let log = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    if !out.status.success() {
        return Err(format!(
            "getdp failed: {}",
            log.lines().take(20).collect::<Vec<_>>().join(" | ")
        ));
    }
    let work = match (getdp_wall(&log, "Started"), getdp_wall(&log, "Stopped")) {
        (Some(a), Some(b)) => b - a,
        _ => return Err("getdp printed no Started/Stopped wall times".into()),
    };
    let table = std::fs::read_to_string(dir.join("power.txt")).map_err(|e| e.to_string())?;
    // "OnGlobal" table of a complex value: a time column, the real part, the imaginary
    let value: f64 = table
        .split_whitespace()
        .nth(1)
        .and_then(|v| v.parse().ok())
        .ok_or_else(|| format!("power.txt: no value in {table:?}"))?;
    let scale = if form == Formulation::Axisymmetric {
        2.0 * PI
    } else {
        1.0
    };
    Ok(GetdpRun {
        process,
        work,
        power: value * scale,
    })
}

/// What [`timed_solves`] measured.
struct Timed {
    unknowns: usize,
    power: f64,
    /// The fastest time over the thread counts, s.
    best: f64,
    /// The time on one thread (NaN when 1 is not among the thread counts), s.
    one_thread: f64,
}

/// Builds and solves the scene with `solver` on each of `threads`; pushes a time row per
/// thread count.
fn timed_solves(
    rows: &mut Vec<Row>,
    name: &str,
    form: Formulation,
    mesh: &Arc<Mesh>,
    order: Order,
    solver: EmSolver,
    threads: &[usize],
) -> Result<Timed, CaseError> {
    let mut out = Timed {
        unknowns: 0,
        power: f64::NAN,
        best: f64::INFINITY,
        one_thread: f64::NAN,
    };
    for &t in threads {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(t)
            .build()
            .map_err(|e| CaseError::from_err("thread pool", e))?;
        let (n, power, secs) = pool.install(|| solve_scene(form, mesh, order, solver))?;
        rows.push(Row::measured(&format!("time_{name}"), secs, "s").with_threads(t));
        out.best = out.best.min(secs);
        if t == 1 {
            out.one_thread = secs;
        }
        (out.unknowns, out.power) = (n, power);
    }
    Ok(out)
}

/// The largest P1 size whose P2 run (4× the unknowns) is still made; above it the finest
/// P2 run is the reference.
const P2_MAX_P1_UNKNOWNS: usize = 120_000;

/// The largest size the LU runs at beside the `LDLᵀ` (its COLAMD fill grows faster).
const LU_MAX_UNKNOWNS: usize = 150_000;

fn bench_solve_2d(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    // spacing over the coil and the lift under it (and, ×4, far from it): about twice
    // the unknowns per step
    let sizes: &[f64] = if ctx.full() {
        &[6e-3, 4e-3, 2.8e-3, 2e-3, 1.4e-3]
    } else {
        &[12e-3]
    };
    let mut rows = Vec::new();
    let mut peers = ctx.peers;
    for form in [Formulation::Planar, Formulation::Axisymmetric] {
        let (tag, unit) = match form {
            Formulation::Axisymmetric => ("axi", "W"),
            _ => ("planar", "W/m"),
        };
        let mut p1 = Vec::new();
        let mut p2 = Vec::new();
        let mut target: Option<f64> = None;
        for (i, &h) in sizes.iter().enumerate() {
            let mesh = Arc::new(scene_mesh(form, h)?);
            let r1 = timed_solves(
                &mut rows,
                &format!("{tag}_p1_{i}"),
                form,
                &mesh,
                Order::P1,
                EmSolver::direct(),
                &ctx.threads,
            )?;
            let (n1, power1) = (r1.unknowns, r1.power);
            rows.push(Row::measured(
                &format!("unknowns_{tag}_p1_{i}"),
                n1 as f64,
                "1",
            ));
            rows.push(Row::measured(&format!("power_{tag}_p1_{i}"), power1, unit));
            if n1 >= 100_000 {
                target = Some(target.map_or(r1.best, |x: f64| x.min(r1.best)));
            }
            p1.push((i, power1));
            if n1 <= LU_MAX_UNKNOWNS {
                // the LU on the same system, one thread: the LDLᵀ's reference in speed
                // and in value (both direct: the powers agree to their residuals, 1e-10)
                let power_lu = timed_solves(
                    &mut rows,
                    &format!("{tag}_p1_lu_{i}"),
                    form,
                    &mesh,
                    Order::P1,
                    EmSolver::lu(),
                    &[1],
                )?
                .power;
                rows.push(Row::relative(
                    &format!("power_{tag}_p1_ldlt_vs_lu_{i}"),
                    power1,
                    power_lu,
                    1e-9,
                    unit,
                ));
            }
            if n1 <= P2_MAX_P1_UNKNOWNS {
                let r2 = timed_solves(
                    &mut rows,
                    &format!("{tag}_p2_{i}"),
                    form,
                    &mesh,
                    Order::P2,
                    EmSolver::direct(),
                    &ctx.threads,
                )?;
                rows.push(Row::measured(
                    &format!("unknowns_{tag}_p2_{i}"),
                    r2.unknowns as f64,
                    "1",
                ));
                rows.push(Row::measured(
                    &format!("power_{tag}_p2_{i}"),
                    r2.power,
                    unit,
                ));
                p2.push((i, r2.power));
                if r2.unknowns <= LU_MAX_UNKNOWNS {
                    let power_lu = timed_solves(
                        &mut rows,
                        &format!("{tag}_p2_lu_{i}"),
                        form,
                        &mesh,
                        Order::P2,
                        EmSolver::lu(),
                        &[1],
                    )?
                    .power;
                    rows.push(Row::relative(
                        &format!("power_{tag}_p2_ldlt_vs_lu_{i}"),
                        r2.power,
                        power_lu,
                        1e-9,
                        unit,
                    ));
                }
            }
            rows.push(Row::measured(
                &format!("peak_rss_after_{tag}_{i}"),
                crate::driver::peak_rss_bytes(),
                "B",
            ));
            if !peers {
                continue;
            }
            let dir = ctx.scratch.join(format!("em-solve-2d-getdp-{tag}"));
            match run_getdp(form, &mesh, &dir) {
                Ok(run) => {
                    rows.push(Row::measured(
                        &format!("peer_getdp_time_{tag}_p1_{i}"),
                        run.work,
                        "s",
                    ));
                    rows.push(Row::measured(
                        &format!("peer_getdp_process_time_{tag}_p1_{i}"),
                        run.process,
                        "s",
                    ));
                    rows.push(Row::measured(
                        &format!("peer_getdp_power_{tag}_p1_{i}"),
                        run.power,
                        unit,
                    ));
                    if r1.one_thread.is_finite() {
                        // GetDP's time without its start-up against ours on one thread
                        rows.push(Row::measured(
                            &format!("speedup_over_getdp_{tag}_p1_{i}"),
                            run.work / r1.one_thread,
                            "1",
                        ));
                    }
                    if form == Formulation::Planar {
                        // the same discrete problem, both integrated exactly: only the
                        // two direct solvers' rounding separates the powers
                        rows.push(Row::relative(
                            &format!("power_planar_p1_vs_getdp_{i}"),
                            power1,
                            run.power,
                            1e-9,
                            unit,
                        ));
                    } else {
                        // GetDP's r² change of variable integrates differently: a
                        // quadrature difference that falls with h
                        rows.push(Row::measured(
                            &format!("power_axi_p1_vs_getdp_{i}"),
                            (power1 - run.power) / run.power,
                            "1",
                        ));
                    }
                }
                Err(why) => {
                    eprintln!("em-solve-2d: GetDP not run: {why}");
                    rows.push(Row::measured("peer_getdp_unavailable", 1.0, "1"));
                    peers = false;
                }
            }
        }
        // the error of every run against the finest P2 run
        if let Some(&(last, reference)) = p2.last() {
            for (name, runs) in [("p1", &p1), ("p2", &p2)] {
                for &(i, power) in runs {
                    if name == "p2" && i == last {
                        continue;
                    }
                    rows.push(Row::measured(
                        &format!("power_error_{tag}_{name}_{i}"),
                        ((power - reference) / reference).abs(),
                        "1",
                    ));
                }
            }
        }
        if let Some(t) = target {
            // the brief's target: a 2D solve at 10⁵ unknowns under 2 s on this machine
            rows.push(Row::range(
                &format!("time_{tag}_p1_at_1e5_unknowns"),
                t,
                None,
                Some(2.0),
                "s",
            ));
        }
    }
    Ok(rows)
}
