//! Verification and benchmark cases of `dem-core` triangle-mesh walls, against closed
//! forms written here:
//!
//! - a flat mesh is a plane: overlap `δ = r − (x − p)·n̂`, normal `n̂`;
//! - a sphere over a shared edge or vertex of a flat mesh touches once, with the
//!   plane's overlap, all the way across;
//! - the faceted drum (vertices on the circle, `N` facets around) lies inside the
//!   circle by the chord sagitta `s = R (1 − cos(π/N))` at a facet's centre line and
//!   by zero on its edges, so its overlap is `δ − s ≤ δ_mesh ≤ δ`, and the Hertz force
//!   `F ∝ δ^{3/2}` is low by at most `1 − (1 − s/δ)^{3/2} ≈ 1.5 s/δ`.
//!
//! and, through the engine's `step` (`wall-…-engine-…`, `wall-driven-…`,
//! `wall-roller-…`):
//!
//! - a sphere on a face of a flat mesh runs the plane's own arithmetic (same bits), and
//!   rests at `F = m g`; rolling across a shared edge its history passes from face to
//!   face (tangential force equal to the plane run's);
//! - a sphere at rest on either drum carries `m g`;
//! - a driven wall without contacts falls as `z = z₀ + v₀t − g t²/2` (velocity Verlet
//!   is exact for a constant force);
//! - a driven drum of mass `M` on `n` springs `k_n` rests at `δ = M g/(n k_n)`, with the
//!   reaction `M g`, once its ring (`ω = √(n k_n/M)`, damping ratio
//!   `ζ_d = ζ √(n m/M)` from the bed's dashpots) has decayed; rolling, its mean
//!   reaction is `M g + M Δv_z/T` (momentum of its free axis).

use crate::case::{Case, CaseError, Context, Kind, err};
use crate::record::Row;
use dem_core::na::{Point3, UnitQuaternion, Vector3};
use dem_core::wall::{CylinderWall, DrivenMotion, MeshFeature, MeshWall, WallMotion};
use dem_core::{
    BodyBuilder, ContactModel, LinearSpringDashpot, Material, MaterialTable, Params, PlaneWall,
    Wall, WallKind, World, step,
};
use std::f64::consts::PI;
use std::time::Instant;

/// Hertz normal force of a sphere r on a flat wall (R* = r), E* = 1 GPa, N.
fn hertz(r: f64, delta: f64) -> f64 {
    4.0 / 3.0 * 1e9 * r.sqrt() * delta.max(0.0).powf(1.5)
}

/// The square [−1, 1]² at z = 0 split along the diagonal (0)–(2).
fn square() -> Result<MeshWall, CaseError> {
    let v = vec![
        Point3::new(-1.0, -1.0, 0.0),
        Point3::new(1.0, -1.0, 0.0),
        Point3::new(1.0, 1.0, 0.0),
        Point3::new(-1.0, 1.0, 0.0),
    ];
    MeshWall::new(v, vec![[0, 1, 2], [0, 2, 3]], 0).map_err(err("square mesh"))
}

fn flat_vs_plane(_ctx: &Context) -> Result<Vec<Row>, CaseError> {
    let m = square()?;
    let plane = PlaneWall::new(Point3::origin(), Vector3::z(), 0).map_err(err("plane"))?;
    let r = 0.01;
    let (mut worst_overlap, mut worst_normal, mut worst_count) = (0.0f64, 0.0f64, 0usize);
    // A 21 × 21 grid of centres over the square at heights 1..9 mm.
    for i in 0..21 {
        for j in 0..21 {
            let c = Point3::new(
                -0.9 + 0.09 * i as f64,
                -0.9 + 0.09 * j as f64,
                0.001 + 0.0004 * ((i + j) % 21) as f64,
            );
            let cs = m.contacts(&c, r);
            let p = plane.probe(&c.coords);
            worst_count = worst_count.max(cs.len().abs_diff(1));
            if let Some(k) = cs.first() {
                worst_overlap = worst_overlap.max((k.overlap - (r - p.distance)).abs());
                worst_normal = worst_normal.max((k.normal + p.normal).norm());
            }
        }
    }
    Ok(vec![
        Row::absolute("contact_count_deviation", worst_count as f64, 0.0, 0.0, "1"),
        // Off the diagonal the face path is the plane's own arithmetic (bit-equal);
        // on it (i = j) the edge projection may round by an ulp of the 1 m square.
        Row::absolute("max_overlap_error", worst_overlap, 0.0, 1e-15, "m"),
        Row::absolute("max_normal_error", worst_normal, 0.0, 1e-12, "1"),
    ])
}

fn shared_edge(_ctx: &Context) -> Result<Vec<Row>, CaseError> {
    let m = square()?;
    let (r, h) = (0.01, 0.008);
    let smooth = hertz(r, r - h);
    let across = Vector3::new(1.0, -1.0, 0.0).normalize();
    let (mut spike, mut count_dev) = (0.0f64, 0usize);
    // 1001 centres from 3r before the diagonal edge to 3r after it.
    for k in 0..=1000 {
        let s = -3.0 * r + 6.0 * r * k as f64 / 1000.0;
        let cs = m.contacts(&(Point3::new(0.2, 0.2, h) + s * across), r);
        count_dev = count_dev.max(cs.len().abs_diff(1));
        let f: f64 = cs.iter().map(|c| hertz(r, c.overlap)).sum();
        spike = spike.max((f - smooth).abs() / smooth);
    }
    // Over the shared vertex 0 of a six-triangle fan.
    let mut v = vec![Point3::origin()];
    for k in 0..6 {
        let a = PI / 3.0 * k as f64;
        v.push(Point3::new(a.cos(), a.sin(), 0.0));
    }
    let t: Vec<[u32; 3]> = (0..6).map(|k| [0, 1 + k, 1 + (k + 1) % 6]).collect();
    let fan = MeshWall::new(v, t, 0).map_err(err("fan mesh"))?;
    let at_vertex = fan.contacts(&Point3::new(0.0, 0.0, h), r);
    let vertex_overlap = at_vertex.first().map_or(0.0, |c| c.overlap);
    Ok(vec![
        Row::absolute(
            "edge_contact_count_deviation",
            count_dev as f64,
            0.0,
            0.0,
            "1",
        ),
        // The required bound: no spike above 1 % of the smooth force.
        Row::range("edge_max_force_deviation", spike, None, Some(0.01), "1"),
        Row::absolute(
            "vertex_contact_count",
            at_vertex.len() as f64,
            1.0,
            0.0,
            "1",
        ),
        // Rounding of the vertex distance only.
        Row::absolute("vertex_overlap", vertex_overlap, r - h, 1e-15, "m"),
    ])
}

/// The analytic and faceted drums R = 0.6 m, width 1 m, about y through (0, 0, 1).
fn drums(n: usize) -> Result<(CylinderWall, MeshWall), CaseError> {
    let centre = Point3::new(0.0, 0.0, 1.0);
    let a = CylinderWall::new(centre, Vector3::y(), 0.6, 1.0, 0).map_err(err("drum"))?;
    let m = MeshWall::drum(centre, Vector3::y(), 0.6, 1.0, n, 8, 0).map_err(err("mesh drum"))?;
    Ok((a, m))
}

/// Worst relative force error of a sphere r = 10 mm pressed δ = 0.1 mm on the top of
/// the faceted drum with `n` facets, over 21 angles across one facet, and the number of
/// contacts deviating from one.
fn drum_force_error(n: usize) -> Result<(f64, usize), CaseError> {
    let (analytic, mesh) = drums(n)?;
    let (big_r, r, delta) = (0.6, 0.01, 1e-4);
    let facet = 2.0 * PI / n as f64;
    let (mut worst, mut count_dev) = (0.0f64, 0usize);
    for k in 0..=20 {
        let phi = facet * k as f64 / 20.0;
        let dir = Vector3::new(-phi.sin(), 0.0, phi.cos());
        let c = Point3::new(0.0, 0.1, 1.0) + (big_r + r - delta) * dir;
        let exact = analytic
            .contact(&c, r)
            .ok_or_else(|| CaseError("no analytic contact".into()))?;
        let cs = mesh.contacts(&c, r);
        count_dev = count_dev.max(cs.len().abs_diff(1));
        let f: f64 = cs.iter().map(|c| hertz(r, c.overlap)).sum();
        worst = worst.max((f / hertz(r, exact.overlap) - 1.0).abs());
    }
    Ok((worst, count_dev))
}

fn drum_mesh_vs_analytic(_ctx: &Context) -> Result<Vec<Row>, CaseError> {
    let n = 4096;
    let (big_r, delta) = (0.6, 1e-4);
    let sagitta = big_r * (1.0 - (PI / n as f64).cos());
    let bound = 1.0 - (1.0 - sagitta / delta).powf(1.5);
    let (worst, count_dev) = drum_force_error(n)?;
    Ok(vec![
        Row::absolute("contact_count_deviation", count_dev as f64, 0.0, 0.0, "1"),
        Row::measured("sagitta", sagitta, "m"),
        // The closed-form facet bound (0.26 % at N = 4096), itself under the 1 % asked.
        Row::range("facet_force_bound", bound, None, Some(0.01), "1"),
        Row::range("max_force_error", worst, None, Some(bound + 1e-9), "1"),
    ])
}

fn bench_drum(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    let probes = if ctx.full() { 200_000 } else { 2_000 };
    let (r, delta) = (0.01, 1e-4);
    // Centres spread over the top 60° of the drum and its width, all touching.
    let centres: Vec<Point3<f64>> = (0..probes)
        .map(|k| {
            let phi = (k as f64 * 0.618_033_988_75).fract() * PI / 3.0 - PI / 6.0;
            let y = (k as f64 * 0.754_877_666_2).fract() * 0.8 - 0.4;
            Point3::new(0.0, y, 1.0) + (0.6 + r - delta) * Vector3::new(phi.sin(), 0.0, phi.cos())
        })
        .collect();
    let mut rows = Vec::new();
    let (analytic, _) = drums(16)?;
    let start = Instant::now();
    let mut sum = 0.0;
    for c in &centres {
        sum += analytic.contact(c, r).map_or(0.0, |k| k.overlap);
    }
    let t = start.elapsed().as_secs_f64();
    rows.push(Row::measured(
        "analytic_probes_per_s",
        probes as f64 / t,
        "1/s",
    ));
    rows.push(Row::measured(
        "analytic_mean_overlap",
        sum / probes as f64,
        "m",
    ));
    let mut buf = Vec::new();
    for n in [256usize, 1024, 4096, 16384] {
        let (_, mesh) = drums(n)?;
        let start = Instant::now();
        let mut contacts = 0usize;
        for c in &centres {
            mesh.contacts_into(c, r, &mut buf);
            contacts += buf.len();
        }
        let t = start.elapsed().as_secs_f64();
        let (worst, _) = drum_force_error(n)?;
        rows.push(Row::measured(
            &format!("mesh_{n}_probes_per_s"),
            probes as f64 / t,
            "1/s",
        ));
        rows.push(Row::measured(
            &format!("mesh_{n}_contacts_per_probe"),
            contacts as f64 / probes as f64,
            "1",
        ));
        rows.push(Row::measured(
            &format!("mesh_{n}_max_force_error"),
            worst,
            "1",
        ));
    }
    rows.extend(bench_drum_engine(ctx)?);
    Ok(rows)
}

/// The engine-level price of the mesh drum: a bed of spheres (r = 5 mm, two layers on a
/// floor in a touching cubic stack, gravity) under a drum R = 0.6 m rolling at 0.2 m/s
/// (spin v/R), pressed 50 µm into the top layer; steps per second with the analytic drum and with the faceted
/// drum of 1024 x 8 facets (median of five alternating runs of each).
fn bench_drum_engine(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    let (per_side, steps) = if ctx.full() { (40, 2000) } else { (10, 200) };
    let r = 0.005;
    let pitch = 2.0 * r;
    let top = r + pitch + r;
    let centre = Point3::new(0.0, 0.0, top - 5e-5 + 0.6);
    let (v, spin) = (0.2, 0.2 / 0.6);
    let analytic = CylinderWall::new(centre, Vector3::y(), 0.6, 1.0, 0)
        .and_then(|c| c.with_velocity(Vector3::new(v, 0.0, 0.0)))
        .and_then(|c| c.with_spin(spin))
        .map_err(err("drum"))?;
    let mesh = MeshWall::drum(Point3::origin(), Vector3::y(), 0.6, 1.0, 1024, 8, 0)
        .and_then(|m| m.with_pose(centre, UnitQuaternion::identity()))
        .and_then(|m| m.with_velocity(Vector3::new(v, 0.0, 0.0)))
        .and_then(|m| m.with_spin(Vector3::new(0.0, spin, 0.0)))
        .map_err(err("mesh drum"))?;
    let threads = rayon::current_num_threads();
    let run = |drum: &WallKind| -> Result<(f64, usize), CaseError> {
        let table = MaterialTable::new(vec![sphere_material(0.0)?]).map_err(err("table"))?;
        let mut w = World::new(table);
        w.add_wall(plane_floor()?).map_err(err("floor"))?;
        w.add_wall(drum.clone()).map_err(err("drum"))?;
        for layer in 0..2 {
            for i in 0..per_side {
                for j in 0..per_side {
                    let c = Point3::new(
                        (i as f64 - 0.5 * per_side as f64) * pitch,
                        (j as f64 - 0.5 * per_side as f64) * pitch,
                        r + pitch * layer as f64,
                    );
                    w.add_body(BodyBuilder::sphere(r).position(c))
                        .map_err(err("sphere"))?;
                }
            }
        }
        let p = params_linear(1.0e5, 2.0e-5)?
            .with_skin(0.0005)
            .map_err(err("skin"))?;
        step(&p, &mut w).map_err(err("step"))?;
        let start = Instant::now();
        for _ in 0..steps {
            step(&p, &mut w).map_err(err("step"))?;
        }
        let rate = steps as f64 / start.elapsed().as_secs_f64();
        let c = w.wall_contacts();
        let on_drum = (0..c.len())
            .filter(|&k| c.pair(k).1 == 1 && c.state(k).overlap > 0.0)
            .count();
        Ok((rate, on_drum + w.mesh_contacts().touching()))
    };
    let drums = [
        ("analytic", WallKind::Cylinder(analytic)),
        ("mesh_1024", WallKind::Mesh(mesh)),
    ];
    // The first run of a process is slower (page faults, the thread pool waking): the
    // two drums alternate over five rounds and each reports its median.
    let mut samples = [Vec::new(), Vec::new()];
    let mut touching = [0usize; 2];
    for _ in 0..5 {
        for (k, (_, drum)) in drums.iter().enumerate() {
            let (rate, t) = run(drum)?;
            samples[k].push(rate);
            touching[k] = t;
        }
    }
    let mut rows = Vec::new();
    let mut rates = Vec::new();
    for (k, (label, _)) in drums.iter().enumerate() {
        samples[k].sort_by(f64::total_cmp);
        let rate = samples[k][samples[k].len() / 2];
        rates.push(rate);
        rows.push(
            Row::measured(&format!("engine_{label}_steps_per_s"), rate, "1/s")
                .with_threads(threads),
        );
        rows.push(Row::measured(
            &format!("engine_{label}_drum_contacts"),
            touching[k] as f64,
            "1",
        ));
    }
    rows.push(Row::measured(
        "engine_bodies",
        (2 * per_side * per_side) as f64,
        "1",
    ));
    rows.push(
        Row::measured("engine_mesh_slowdown", rates[0] / rates[1], "1").with_threads(threads),
    );
    Ok(rows)
}

// ---------------------------------------------------------------------------------
// Engine-level cases: mesh walls and force-driven walls through `step`.

const G: f64 = 9.81;

/// Sphere material: E = 100 MPa, ν = 0.3, ρ = 2500 kg/m³, restitution 0.5, friction 0.5,
/// rolling friction `mu_r`.
fn sphere_material(mu_r: f64) -> Result<Material, CaseError> {
    Material::new(1.0e8, 0.3, 2500.0)
        .and_then(|m| m.with_restitution(0.5))
        .and_then(|m| m.with_friction(0.5))
        .and_then(|m| m.with_rolling_friction(mu_r))
        .map_err(err("material"))
}

/// Linear springs k_n = k_t = 10⁴ N/m (a 10 mm sphere rests 10 µm deep), Δt = 0.1 ms
/// (1/17 of the critical step 1.7 ms), gravity −g ẑ.
fn params_linear(kn: f64, dt: f64) -> Result<Params, CaseError> {
    let model = ContactModel::Linear(LinearSpringDashpot::fixed(kn, kn).map_err(err("law"))?);
    Params::new(dt, model)
        .and_then(|p| p.with_gravity(Vector3::new(0.0, 0.0, -G)))
        .and_then(|p| p.with_skin(0.002))
        .map_err(err("params"))
}

/// Normal force of every wall contact of body 0 (plane/drum list and mesh features), N.
fn wall_normal_force(w: &World) -> f64 {
    let c = w.wall_contacts();
    let plane: f64 = (0..c.len()).map(|k| c.state(k).normal_force).sum();
    let mesh: f64 = w
        .mesh_contacts()
        .iter()
        .flat_map(|p| p.entries())
        .map(|e| e.state.normal_force)
        .sum();
    plane + mesh
}

/// Tangential force of every wall contact of body 0 (force minus its normal part), N.
fn wall_tangential_force(w: &World) -> Vector3<f64> {
    let c = w.wall_contacts();
    let mut f = Vector3::zeros();
    for k in 0..c.len() {
        f += c.state(k).force;
    }
    for e in w.mesh_contacts().iter().flat_map(|p| p.entries()) {
        f += e.state.force;
    }
    f - f.z * Vector3::z()
}

struct Track {
    position: Vec<Vector3<f64>>,
    normal: Vec<f64>,
    tangential: Vec<Vector3<f64>>,
    features: Vec<MeshFeature>,
}

/// One sphere (r = 10 mm) started at `x0`, `v0`, `w0` over `wall`, `steps` steps.
fn track(
    wall: WallKind,
    mu_r: f64,
    x0: Point3<f64>,
    v0: Vector3<f64>,
    w0: Vector3<f64>,
    steps: usize,
) -> Result<(Track, f64), CaseError> {
    let table = MaterialTable::new(vec![sphere_material(mu_r)?]).map_err(err("table"))?;
    let mut w = World::new(table);
    w.add_wall(wall).map_err(err("wall"))?;
    w.add_body(
        BodyBuilder::sphere(0.01)
            .position(x0)
            .velocity(v0)
            .angular_velocity(w0),
    )
    .map_err(err("sphere"))?;
    let p = params_linear(1.0e4, 1.0e-4)?;
    let mut t = Track {
        position: Vec::with_capacity(steps),
        normal: Vec::with_capacity(steps),
        tangential: Vec::with_capacity(steps),
        features: Vec::new(),
    };
    for _ in 0..steps {
        step(&p, &mut w).map_err(err("step"))?;
        t.position.push(w.bodies().position(0).coords);
        t.normal.push(wall_normal_force(&w));
        t.tangential.push(wall_tangential_force(&w));
        for e in w.mesh_contacts().iter().flat_map(|p| p.entries()) {
            if !t.features.contains(&e.feature) {
                t.features.push(e.feature);
            }
        }
    }
    Ok((t, w.bodies().mass(0)))
}

fn plane_floor() -> Result<WallKind, CaseError> {
    Ok(WallKind::Plane(
        PlaneWall::new(Point3::origin(), Vector3::z(), 0).map_err(err("plane"))?,
    ))
}

fn engine_flat_vs_plane(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    let steps = if ctx.full() { 50_000 } else { 5_000 };
    // Dropped from 2 mm, sliding at 5 cm/s, then rolling; far from the shared diagonal.
    let (x0, v0) = (Point3::new(-0.2, 0.5, 0.012), Vector3::new(0.05, 0.0, 0.0));
    let (mesh, m) = track(
        WallKind::Mesh(square()?),
        0.0,
        x0,
        v0,
        Vector3::zeros(),
        steps,
    )?;
    let (plane, _) = track(plane_floor()?, 0.0, x0, v0, Vector3::zeros(), steps)?;
    let dev = mesh
        .position
        .iter()
        .zip(&plane.position)
        .map(|(a, b)| (a - b).amax())
        .fold(0.0, f64::max);
    let weight = m * G;
    Ok(vec![
        // On a face the mesh runs the plane's own arithmetic: the same bits.
        Row::absolute("max_trajectory_difference", dev, 0.0, 0.0, "m"),
        // After 0.5 s the bounce has decayed by e^-90 (ζω t): the weight, to round-off.
        Row::relative(
            "mesh_rest_force",
            *mesh.normal.last().unwrap_or(&0.0),
            weight,
            1e-9,
            "N",
        ),
        Row::relative(
            "plane_rest_force",
            *plane.normal.last().unwrap_or(&0.0),
            weight,
            1e-9,
            "N",
        ),
        Row::absolute(
            "mesh_features_touched",
            mesh.features.len() as f64,
            1.0,
            0.0,
            "1",
        ),
    ])
}

fn engine_shared_edge(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    let (r, kn, mu_r) = (0.01, 1.0e4, 0.002);
    let speed = 0.1;
    // From 3 r before the shared diagonal of the square (face 0, y < x) to 3 r after it
    // (face 1), rolling without slip at 10 cm/s, resting at the static overlap.
    let across = Vector3::new(-1.0, 1.0, 0.0).normalize();
    let m0 = 2500.0 * 4.0 / 3.0 * PI * r * r * r;
    let centre = Point3::new(0.2, 0.2, r - m0 * G / kn) - 3.0 * r * across;
    let v0 = speed * across;
    let w0 = Vector3::z().cross(&v0) / r;
    let steps = if ctx.full() { 14_000 } else { 7_000 };
    let (mesh, m) = track(WallKind::Mesh(square()?), mu_r, centre, v0, w0, steps)?;
    let (plane, _) = track(plane_floor()?, mu_r, centre, v0, w0, steps)?;
    let mut worst_normal = 0.0f64;
    let mut worst_tangential = 0.0f64;
    for k in 0..steps {
        worst_normal = worst_normal.max((mesh.normal[k] - plane.normal[k]).abs() / plane.normal[k]);
        worst_tangential = worst_tangential.max((mesh.tangential[k] - plane.tangential[k]).norm());
    }
    // Rolling resistance M_r = μ_r R m g decelerates the sphere at (5/7) μ_r g, which
    // the floor's static friction F_t = (5/7) μ_r m g provides (its spring holds it).
    let held = 5.0 / 7.0 * mu_r * m * G;
    let crossed = [MeshFeature::Face(0), MeshFeature::Face(1)]
        .iter()
        .all(|f| mesh.features.contains(f));
    let travelled = (mesh.position[steps - 1] - centre.coords).dot(&across);
    Ok(vec![
        Row::absolute("faces_crossed", crossed as u8 as f64, 1.0, 0.0, "1"),
        Row::range("distance_rolled", travelled, Some(6.0 * r), None, "m"),
        // The required bound: no spike above 1 % of the smooth (plane) force.
        Row::range(
            "max_normal_force_deviation",
            worst_normal,
            None,
            Some(0.01),
            "1",
        ),
        Row::measured("held_tangential_force", held, "N"),
        // The history carried from face to face: the tangential force is the plane's to
        // round-off (a restarted spring would lose the held force, 100 % of it).
        Row::range(
            "max_tangential_force_deviation",
            worst_tangential / held,
            None,
            Some(1e-9),
            "1",
        ),
    ])
}

/// A sphere (r = 10 mm) resting on top of `drum` whose top is at height `top`, at
/// y = 0.1 m; normal force after 0.5 s.
fn rest_on_drum(drum: WallKind, top: f64) -> Result<(f64, f64), CaseError> {
    let r = 0.01;
    let m = 2500.0 * 4.0 / 3.0 * PI * r * r * r;
    let x0 = Point3::new(0.0, 0.1, top + r - m * G / 1.0e4);
    let (t, m) = track(drum, 0.0, x0, Vector3::zeros(), Vector3::zeros(), 5_000)?;
    Ok((*t.normal.last().unwrap_or(&0.0), m))
}

fn engine_drum(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    let n = if ctx.full() { 4096 } else { 1024 };
    let (big_r, centre) = (0.6, Point3::new(0.0, 0.0, 1.0));
    let analytic = CylinderWall::new(centre, Vector3::y(), big_r, 1.0, 0).map_err(err("drum"))?;
    let (f_analytic, m) = rest_on_drum(WallKind::Cylinder(analytic), 1.0 + big_r)?;
    let mesh = |turn: f64| -> Result<WallKind, CaseError> {
        let q = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), turn);
        Ok(WallKind::Mesh(
            MeshWall::drum(Point3::origin(), Vector3::y(), big_r, 1.0, n, 8, 0)
                .and_then(|d| d.with_pose(centre, q))
                .map_err(err("mesh drum"))?,
        ))
    };
    // The drum's vertices lie on the circle: a facet edge is on top unturned; turned by
    // half a facet, a facet's centre line is, the sagitta s below the circle.
    let sagitta = big_r * (1.0 - (PI / n as f64).cos());
    let (f_edge, _) = rest_on_drum(mesh(0.0)?, 1.0 + big_r)?;
    let (f_facet, _) = rest_on_drum(mesh(PI / n as f64)?, 1.0 + big_r - sagitta)?;
    Ok(vec![
        // Settled (e^-90 of the bounce left): the weight, to round-off.
        Row::relative("analytic_rest_force", f_analytic, m * G, 1e-9, "N"),
        // The required bound: mesh within 1 % of the analytic drum.
        Row::relative("mesh_edge_rest_force", f_edge, f_analytic, 0.01, "N"),
        Row::relative("mesh_facet_rest_force", f_facet, f_analytic, 0.01, "N"),
    ])
}

/// A world with no bodies and one wall driven vertically (M = 5 t), steps and compares
/// with the closed form; returns rows named after `label`.
fn free_fall_rows(
    label: &str,
    wall: WallKind,
    drive: DrivenMotion,
    accel: f64,
    steps: usize,
) -> Result<Vec<Row>, CaseError> {
    let table = MaterialTable::new(vec![sphere_material(0.0)?]).map_err(err("table"))?;
    let mut w = World::new(table);
    let (x0, v0) = (wall.position(), wall.velocity());
    let k = w
        .add_wall_with(wall, WallMotion::Driven(drive))
        .map_err(err("wall"))?;
    let dt = 1.0e-3;
    let p = params_linear(1.0e4, dt)?;
    step(&p, &mut w).map_err(err("step"))?;
    let e0 = w.energy(&p).total();
    let (mut worst_x, mut worst_v, mut worst_h, mut worst_e) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for _ in 1..steps {
        step(&p, &mut w).map_err(err("step"))?;
        let t = w.time();
        let x = w.walls().get(k).position();
        let WallMotion::Driven(d) = w.walls().motion(k) else {
            return Err(CaseError("the wall lost its drive".into()));
        };
        worst_x = worst_x.max((x.z - (x0.z + v0.z * t + 0.5 * accel * t * t)).abs());
        worst_v = worst_v.max((d.velocity().z - (v0.z + accel * t)).abs());
        worst_h = worst_h.max((x.x - (x0.x + v0.x * t)).abs());
        worst_e = worst_e.max((w.energy(&p).total() - e0).abs());
    }
    let scale = 0.5 * 5000.0 * (v0.z.abs() + accel.abs() * steps as f64 * dt).powi(2);
    // Velocity Verlet is exact for a constant acceleration: round-off only, ~n ε of the
    // metre-sized positions and m/s velocities after n = 1000 steps.
    Ok(vec![
        Row::absolute(&format!("{label}_height_error"), worst_x, 0.0, 1e-12, "m"),
        Row::absolute(
            &format!("{label}_velocity_error"),
            worst_v,
            0.0,
            1e-12,
            "m/s",
        ),
        Row::absolute(
            &format!("{label}_prescribed_x_error"),
            worst_h,
            0.0,
            1e-12,
            "m",
        ),
        // Wall kinetic + potential − applied work: constant, to round-off of the energy.
        Row::range(
            &format!("{label}_energy_drift"),
            worst_e / scale,
            None,
            Some(1e-10),
            "1",
        ),
    ])
}

fn driven_free_fall(_ctx: &Context) -> Result<Vec<Row>, CaseError> {
    let (mass, v) = (5000.0, Vector3::new(1.0, 0.0, 0.5));
    let steps = 1000;
    let vertical = DrivenMotion::vertical(mass).map_err(err("drive"))?;
    let plane = PlaneWall::new(Point3::new(0.0, 0.0, 1.0), -Vector3::z(), 0)
        .and_then(|p| p.with_velocity(v))
        .map_err(err("plane"))?;
    let drum = CylinderWall::new(Point3::new(0.0, 0.0, 1.0), Vector3::y(), 0.6, 1.0, 0)
        .and_then(|c| c.with_velocity(v))
        .and_then(|c| c.with_spin(v.x / 0.6))
        .map_err(err("drum"))?;
    let mesh = MeshWall::drum(Point3::origin(), Vector3::y(), 0.6, 1.0, 64, 2, 0)
        .and_then(|m| m.with_pose(Point3::new(0.0, 0.0, 1.0), UnitQuaternion::identity()))
        .and_then(|m| m.with_velocity(v))
        .and_then(|m| m.with_spin(Vector3::new(0.0, v.x / 0.6, 0.0)))
        .map_err(err("mesh"))?;
    let mut rows = free_fall_rows("plane", WallKind::Plane(plane), vertical, -G, steps)?;
    rows.extend(free_fall_rows(
        "cylinder",
        WallKind::Cylinder(drum),
        vertical,
        -G,
        steps,
    )?);
    rows.extend(free_fall_rows(
        "mesh",
        WallKind::Mesh(mesh),
        vertical,
        -G,
        steps,
    )?);
    // An explicit upward force of 2 kN without gravity: a = F/M = 0.4 m/s².
    let pushed = vertical
        .with_gravity(false)
        .with_force(Vector3::new(0.0, 0.0, 2000.0))
        .map_err(err("drive"))?;
    rows.extend(free_fall_rows(
        "pushed_plane",
        WallKind::Plane(plane),
        pushed,
        2000.0 / mass,
        steps,
    )?);
    Ok(rows)
}

/// A bed of fixed spheres (r = 20 mm, granite-like ρ = 2650 kg/m³, restitution 0.3):
/// `rows` rows along x, pitch 40 mm from x = 0, 25 spheres each along the drum's 1 m
/// width, resting on z = 0.
fn bed(w: &mut World, rows: usize) -> Result<(), CaseError> {
    for i in 0..rows {
        for j in 0..25 {
            let c = Point3::new(0.04 * i as f64, -0.48 + 0.04 * j as f64, 0.02);
            w.add_body(BodyBuilder::sphere(0.02).position(c).fixed(true))
                .map_err(err("bed sphere"))?;
        }
    }
    Ok(())
}

fn bed_world() -> Result<World, CaseError> {
    let mat = Material::new(5.0e9, 0.3, 2650.0)
        .and_then(|m| m.with_restitution(0.3))
        .and_then(|m| m.with_friction(0.5))
        .map_err(err("material"))?;
    Ok(World::new(
        MaterialTable::new(vec![mat]).map_err(err("table"))?,
    ))
}

/// Σ of the reactions on wall `k`, vertical component, N.
fn reaction_z(w: &World, k: usize) -> f64 {
    match w.walls().motion(k) {
        WallMotion::Driven(d) => d.reaction().z,
        WallMotion::Kinematic => 0.0,
    }
}

fn roller_equilibrium(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    let (mass, big_r, kn, dt) = (5000.0, 0.6, 1.0e8, 5.0e-5);
    let weight = mass * G;
    // At rest on the row at x = 0: 25 springs share the weight.
    let n = 25.0;
    let delta = weight / (n * kn);
    let p = params_linear(kn, dt)?;
    // 1. Released at rest touching the row (overlap 0): it sinks and rings about δ_eq
    // with ω = √(n k_n/M), damped by the contact dashpots γ = 2ζ√(k_n m) of the bed
    // spheres (mass m): ζ_d = n γ/(2√(n k_n M)).
    let centre = Point3::new(0.0, 0.0, 0.04 + big_r);
    let analytic = CylinderWall::new(centre, Vector3::y(), big_r, 1.0, 0).map_err(err("drum"))?;
    // The faceted drum with a vertex line at the bottom (on the circle), 1024 x 8.
    let faceted = MeshWall::drum(Point3::origin(), Vector3::y(), big_r, 1.0, 1024, 8, 0)
        .and_then(|d| d.with_pose(centre, UnitQuaternion::identity()))
        .map_err(err("mesh drum"))?;
    let e = 0.3f64;
    let zeta = -e.ln() / (PI * PI + e.ln() * e.ln()).sqrt();
    let omega = (n * kn / mass).sqrt();
    let t_rest = if ctx.full() { 2.4 } else { 1.2 };
    let mut rows = Vec::new();
    for (label, drum) in [
        ("analytic", WallKind::Cylinder(analytic)),
        ("mesh", WallKind::Mesh(faceted)),
    ] {
        let mut w = bed_world()?;
        bed(&mut w, 1)?;
        let k = w
            .add_wall_with(
                drum,
                WallMotion::Driven(DrivenMotion::vertical(mass).map_err(err("drive"))?),
            )
            .map_err(err("roller"))?;
        let m = w.bodies().mass(0);
        let zeta_d = n * 2.0 * zeta * (kn * m).sqrt() / (2.0 * (n * kn * mass).sqrt());
        while w.time() < t_rest - 0.5 * dt {
            step(&p, &mut w).map_err(err("step"))?;
        }
        // The ring's amplitude left: δ_eq e^{−ζ_d ω t}, in force M g e^{−ζ_d ω t}.
        let envelope = (-zeta_d * omega * w.time()).exp();
        let overlap = 0.04 + big_r - w.walls().get(k).position().z;
        if label == "analytic" {
            rows.push(Row::measured("damping_ratio", zeta_d, "1"));
            rows.push(Row::measured("ring_envelope", envelope, "1"));
        }
        // Within the closed-form envelope of the damped ring (plus 1e-9 for round-off).
        rows.push(Row::relative(
            &format!("{label}_rest_reaction"),
            reaction_z(&w, k),
            weight,
            envelope + 1e-9,
            "N",
        ));
        rows.push(Row::relative(
            &format!("{label}_rest_overlap"),
            overlap,
            delta,
            envelope + 1e-9,
            "m",
        ));
    }
    // 2. Rolling at 1 m/s (spin v/R) over 8 rows of fixed spheres from rest on the
    // first: the drum rides the bumps; the momentum balance of its free axis gives
    // mean(R_z) = M g + M (v_z,end − v_z,0)/T, and its height stays within the bumps.
    let v = 1.0;
    let start = Point3::new(0.0, 0.0, 0.04 + big_r - delta);
    let analytic = CylinderWall::new(start, Vector3::y(), big_r, 1.0, 0)
        .and_then(|c| c.with_velocity(Vector3::new(v, 0.0, 0.0)))
        .and_then(|c| c.with_spin(v / big_r))
        .map_err(err("drum"))?;
    let faceted = MeshWall::drum(Point3::origin(), Vector3::y(), big_r, 1.0, 1024, 8, 0)
        .and_then(|d| d.with_pose(start, UnitQuaternion::identity()))
        .and_then(|d| d.with_velocity(Vector3::new(v, 0.0, 0.0)))
        .and_then(|d| d.with_spin(Vector3::new(0.0, v / big_r, 0.0)))
        .map_err(err("mesh drum"))?;
    // The bumps: between two rows 40 mm apart the drum sinks by R − √(R² − 0.02²).
    let dip = big_r - (big_r * big_r - 0.02f64 * 0.02).sqrt();
    let t_roll = 0.24;
    for (label, drum) in [
        ("analytic", WallKind::Cylinder(analytic)),
        ("mesh", WallKind::Mesh(faceted)),
    ] {
        let mut w = bed_world()?;
        bed(&mut w, 8)?;
        let k = w
            .add_wall_with(
                drum,
                WallMotion::Driven(DrivenMotion::vertical(mass).map_err(err("drive"))?),
            )
            .map_err(err("roller"))?;
        let (mut sum, mut count) = (0.0, 0usize);
        let (mut z_lo, mut z_hi) = (f64::INFINITY, f64::NEG_INFINITY);
        step(&p, &mut w).map_err(err("step"))?;
        let v_z = |w: &World| match w.walls().motion(k) {
            WallMotion::Driven(d) => d.velocity().z,
            WallMotion::Kinematic => 0.0,
        };
        let v_start = v_z(&w);
        let (mut prev, t0) = (reaction_z(&w, k), w.time());
        while w.time() < t_roll - 0.5 * dt {
            step(&p, &mut w).map_err(err("step"))?;
            let r = reaction_z(&w, k);
            sum += 0.5 * (prev + r);
            count += 1;
            prev = r;
            let z = w.walls().get(k).position().z;
            z_lo = z_lo.min(z);
            z_hi = z_hi.max(z);
        }
        let span = w.time() - t0;
        let mean = sum / count as f64;
        rows.extend([
            Row::measured(&format!("{label}_rolling_mean_reaction"), mean, "N"),
            // Trapezoid of the reactions = the impulse the free axis received: round-off.
            Row::relative(
                &format!("{label}_rolling_momentum_balance"),
                mean,
                weight + mass * (v_z(&w) - v_start) / span,
                1e-9,
                "N",
            ),
            // On average it carries its weight: the residual M Δv_z/T stays within 5 %
            // of M g over 0.24 s (six rows crossed).
            Row::relative(
                &format!("{label}_rolling_mean_vs_weight"),
                mean,
                weight,
                0.05,
                "N",
            ),
            // It stays on the bed: its height varies by less than the bump depth plus
            // 2 mm (it bounces by a few bump depths, it does not fly off).
            Row::range(
                &format!("{label}_rolling_height_span"),
                z_hi - z_lo,
                None,
                Some(dip + 0.002),
                "m",
            ),
        ]);
    }
    Ok(rows)
}

fn verify(name: &'static str, summary: &'static str, run: crate::case::CaseFn) -> Case {
    Case::verify("dem-core", name, summary, run)
}

/// The mesh-wall cases of `dem-core`.
pub fn cases() -> Vec<Case> {
    vec![
        verify(
            "wall-mesh-flat-vs-plane",
            "Two-triangle square against the plane z = 0, sphere r = 10 mm at 441 centres and heights 1-9 mm: one contact each, overlap and normal equal to the plane's (bit-equal off the shared diagonal, to an ulp on it).",
            flat_vs_plane,
        ),
        verify(
            "wall-mesh-shared-edge",
            "Sphere r = 10 mm, 2 mm overlap, rolled across the shared diagonal of a flat two-triangle square (1001 positions over 6 r): one contact, Hertz force within 1 % of the smooth value; over the shared vertex of a six-triangle fan: one contact.",
            shared_edge,
        ),
        verify(
            "wall-drum-mesh-vs-analytic",
            "Sphere r = 10 mm pressed 0.1 mm on top of the drum R = 0.6 m, faceted with 4096 x 8 facets vs analytic, 21 angles across a facet: one contact, Hertz force error under the sagitta bound 1 - (1 - s/delta)^1.5 = 0.26 %, s = R (1 - cos(pi/N)).",
            drum_mesh_vs_analytic,
        ),
        verify(
            "wall-mesh-engine-flat-vs-plane",
            "Sphere r = 10 mm dropped from 2 mm at 5 cm/s on a two-triangle square and on the plane z = 0 through step (linear springs 1e4 N/m, e = 0.5, mu = 0.5): the same trajectory bit for bit, rest force m g to 1e-9.",
            engine_flat_vs_plane,
        ),
        verify(
            "wall-mesh-engine-shared-edge",
            "Sphere r = 10 mm rolling at 10 cm/s with rolling resistance mu_r = 0.002 across the shared diagonal of a flat two-triangle square, against the same on a plane: normal force within 1 % of the plane's at every step, tangential force (static friction holding (5/7) mu_r m g) equal to round-off: the history passes from face to face.",
            engine_shared_edge,
        ),
        verify(
            "wall-drum-engine-mesh-vs-analytic",
            "Sphere r = 10 mm resting under gravity on top of the analytic drum R = 0.6 m and of the faceted drum (1024 x 8 facets quick, 4096 full) with an edge or a facet centre on top: rest normal force of the mesh within 1 % of the analytic drum's, which is m g to 1e-9.",
            engine_drum,
        ),
        verify(
            "wall-driven-free-fall",
            "Plane, analytic drum and mesh drum of 5 t driven along z with no contacts, thrown up at 0.5 m/s while moving along x at 1 m/s: z(t) = z0 + v0 t - g t^2/2 and v(t) = v0 - g t to 1e-12 over 1000 steps (velocity Verlet is exact for a constant force), x prescribed; with an applied force of 2 kN and no gravity, a = F/M; wall kinetic + potential - applied work constant to 1e-10.",
            driven_free_fall,
        ),
        verify(
            "wall-roller-equilibrium",
            "A 5 t drum R = 0.6 m free vertically (analytic, and faceted 1024 x 8), released touching a row of 25 fixed spheres r = 20 mm (k_n = 1e8 N/m): after 1.2 s the reaction is M g and the overlap M g/(25 k_n) within the closed-form envelope of the damped ring; rolling at 1 m/s (spin v/R) over 8 rows, both drums: mean reaction = M g + M dv/T to 1e-9 (momentum of the free axis) and within 5 % of M g.",
            roller_equilibrium,
        ),
        Case {
            name: "drum-mesh-vs-analytic",
            krate: "dem-core",
            kind: Kind::Bench,
            summary: "Probes per second of a sphere on the analytic drum and on the faceted drum with 256, 1024, 4096 and 16384 facets around (8 across), with each mesh's worst Hertz force error against the analytic drum.",
            run: bench_drum,
        },
    ]
}
