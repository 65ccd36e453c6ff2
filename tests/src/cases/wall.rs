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

use crate::case::{Case, CaseError, Context, Kind};
use crate::record::Row;
use dem_core::na::{Point3, Vector3};
use dem_core::wall::{CylinderWall, MeshWall};
use dem_core::{PlaneWall, Wall};
use std::f64::consts::PI;
use std::time::Instant;

fn err(doing: &str) -> impl Fn(dem_core::DemError) -> CaseError + '_ {
    move |e| CaseError::from_err(doing, e)
}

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
        Case {
            name: "drum-mesh-vs-analytic",
            krate: "dem-core",
            kind: Kind::Bench,
            summary: "Probes per second of a sphere on the analytic drum and on the faceted drum with 256, 1024, 4096 and 16384 facets around (8 across), with each mesh's worst Hertz force error against the analytic drum.",
            run: bench_drum,
        },
    ]
}
