//! Verification cases of `dem-core` clumps, the free-rotor integrator and the
//! analytic cylinder wall, against closed forms written here:
//!
//! - two equal spheres of radius `R`, centres `d = 2a` apart, as one body of
//!   revolution: union volume `V = 2·(4/3)πR³ − π(4R + d)(2R − d)²/12` (the lens),
//!   axial inertia `I_ax = ρπ(8R⁵/15 + R⁴a − 2R²a³/3 + a⁵/5)` and transverse inertia
//!   about the centre `I_tr = I_ax/2 + ρπ∫ρ(x)² x² dx` (integrated by hand over both
//!   halves, each a sphere cut by the plane `a` behind its centre);
//! - separate spheres: the parallel-axis theorem `I = Σ (2/5 m R² E + m(|r|²E − r rᵀ))`;
//! - torque-free rotor: `T` and the space-frame `L` constant (Euler's equations);
//!   symmetric top (`I₁ = I₂ = A`, `I₃ = C`): body-frame precession at
//!   `Ω = L₃(1/C − 1/A)` (Goldstein, *Classical Mechanics*, §5.6);
//! - drum: distance from a point to a solid finite cylinder in closed form for each
//!   region (mantle, flat end cap, rim circle), rolling contact `v + ω × r = 0`.

pub mod bench;
pub mod engine;
pub mod peer;
pub mod slab;

use crate::case::{Case, CaseError, Context, err};
use crate::record::Row;
use dem_core::clump::{ClumpTemplate, Pebble, principal_axes};
use dem_core::integrate::rotation::{PrincipalMoments, RigidRotor};
use dem_core::na::{Matrix3, Point3, UnitQuaternion, Vector3};
use dem_core::wall::cylinder::CylinderWall;
use std::f64::consts::PI;

const RHO: f64 = 2650.0;

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

fn sphere(c: Vector3<f64>, radius: f64) -> Pebble {
    Pebble {
        centre: Point3::from(c),
        radius,
    }
}

/// Volume, axial and transverse inertia per unit density of the union of two equal
/// spheres of radius `r` with centres `2a` apart.
fn two_sphere_union(r: f64, a: f64) -> (f64, f64, f64) {
    let d = 2.0 * a;
    let lens = PI * (4.0 * r + d) * (2.0 * r - d).powi(2) / 12.0;
    let v = 2.0 * 4.0 / 3.0 * PI * r.powi(3) - lens;
    let ix = PI
        * (8.0 * r.powi(5) / 15.0 + r.powi(4) * a - 2.0 * r * r * a.powi(3) / 3.0
            + a.powi(5) / 5.0);
    let j = 2.0
        * (r * r * (r.powi(3) + a.powi(3)) / 3.0
            + a * r * r * (r * r - a * a)
            + a * a * r * r * (r + a)
            - (r.powi(5) + a.powi(5)) / 5.0
            - a * (r.powi(4) - a.powi(4)) / 2.0
            - a * a * (r.powi(3) + a.powi(3)) / 3.0);
    (v, ix, 0.5 * ix + PI * j)
}

/// Stated relative error bound of the overlap integration at a resolution (module
/// docs of `dem_core::clump::mass`).
fn stated_bound(resolution: usize) -> f64 {
    match resolution {
        r if r >= 400 => 2e-5,
        r if r >= 200 => 5e-5,
        _ => 3e-4,
    }
}

fn mass_two_overlapping(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    let r = 0.01;
    let a = 0.375 * r;
    let res = if ctx.full() { 400 } else { 100 };
    let t = ClumpTemplate::new(vec![
        sphere(Vector3::new(-a, 0.0, 0.0), r),
        sphere(Vector3::new(a, 0.0, 0.0), r),
    ])
    .map_err(err("template"))?;
    let mp = t
        .mass_properties(RHO, res)
        .map_err(err("mass properties"))?;
    let (v, ix, iy) = two_sphere_union(r, a);
    let tol = stated_bound(res);
    Ok(vec![
        Row::measured("resolution", res as f64, "1"),
        Row::relative("union_volume", mp.volume, v, tol, "m^3"),
        Row::relative("mass", mp.mass, RHO * v, tol, "kg"),
        Row::relative("inertia_axial", mp.inertia[(0, 0)], RHO * ix, tol, "kg m^2"),
        Row::relative(
            "inertia_transverse_y",
            mp.inertia[(1, 1)],
            RHO * iy,
            tol,
            "kg m^2",
        ),
        Row::relative(
            "inertia_transverse_z",
            mp.inertia[(2, 2)],
            RHO * iy,
            tol,
            "kg m^2",
        ),
        Row::absolute("centre_offset", mp.centre.coords.norm(), 0.0, 1e-12, "m"),
    ])
}

fn mass_two_separate(_ctx: &Context) -> Result<Vec<Row>, CaseError> {
    let (r1, r2) = (0.01, 0.006);
    let (p1, p2) = (Vector3::zeros(), Vector3::new(0.012, 0.009, -0.008));
    let t = ClumpTemplate::new(vec![sphere(p1, r1), sphere(p2, r2)]).map_err(err("template"))?;
    let mp = t.mass_properties(RHO, 50).map_err(err("mass properties"))?;
    let m1 = RHO * 4.0 / 3.0 * PI * r1.powi(3);
    let m2 = RHO * 4.0 / 3.0 * PI * r2.powi(3);
    let c = (m1 * p1 + m2 * p2) / (m1 + m2);
    let shift =
        |m: f64, d: Vector3<f64>| m * (Matrix3::identity() * d.norm_squared() - d * d.transpose());
    let i = Matrix3::identity() * (0.4 * m1 * r1 * r1 + 0.4 * m2 * r2 * r2)
        + shift(m1, p1 - c)
        + shift(m2, p2 - c);
    Ok(vec![
        Row::relative("mass", mp.mass, m1 + m2, 1e-13, "kg"),
        Row::absolute(
            "centre_error",
            (mp.centre.coords - c).norm(),
            0.0,
            1e-15,
            "m",
        ),
        Row::relative("inertia_xx", mp.inertia[(0, 0)], i[(0, 0)], 1e-12, "kg m^2"),
        Row::relative("inertia_yy", mp.inertia[(1, 1)], i[(1, 1)], 1e-12, "kg m^2"),
        Row::relative("inertia_zz", mp.inertia[(2, 2)], i[(2, 2)], 1e-12, "kg m^2"),
        Row::relative("inertia_xy", mp.inertia[(0, 1)], i[(0, 1)], 1e-12, "kg m^2"),
        Row::relative("inertia_yz", mp.inertia[(1, 2)], i[(1, 2)], 1e-12, "kg m^2"),
    ])
}

fn inertia_convergence(_ctx: &Context) -> Result<Vec<Row>, CaseError> {
    // The overlapping pair along the diagonal, off the grid's axes.
    let r = 0.01;
    let a = 0.35 * r;
    let u = Vector3::new(1.0, 1.0, 1.0).normalize();
    let c0 = Vector3::new(0.002, -0.001, 0.003);
    let t = ClumpTemplate::new(vec![sphere(c0 - a * u, r), sphere(c0 + a * u, r)])
        .map_err(err("template"))?;
    let (v, ix, iy) = two_sphere_union(r, a);
    let mut rows = Vec::new();
    let mut errors = Vec::new();
    let levels = [25usize, 100, 400];
    for res in levels {
        let mp = t
            .mass_properties(RHO, res)
            .map_err(err("mass properties"))?;
        let f = principal_axes(&mp.inertia).map_err(err("principal axes"))?;
        let e = rel(mp.volume, v)
            .max(rel(f.moments.x, RHO * ix))
            .max(rel(f.moments.y, RHO * iy))
            .max(rel(f.moments.z, RHO * iy));
        let bound = if res < 100 { 5e-3 } else { stated_bound(res) };
        rows.push(Row::range(
            &format!("max_rel_error_res_{res}"),
            e,
            None,
            Some(bound),
            "1",
        ));
        if res == 100 {
            let axis = f.orientation * Vector3::x();
            rows.push(Row::range(
                "axis_1_cos_to_line_of_centres",
                axis.dot(&u).abs(),
                Some(1.0 - 5e-7),
                None,
                "1",
            ));
        }
        errors.push(e);
    }
    // Observed order over the two fourfold refinements.
    let order = (errors[0] / errors[2]).ln() / (16.0f64).ln();
    rows.push(Row::range("observed_order", order, Some(1.0), None, "1"));
    Ok(rows)
}

fn ellipsoid_shapes(_ctx: &Context) -> Result<Vec<Row>, CaseError> {
    // The flat shape of the paper, L:W:H = 1:0.5:0.25, L = 20 mm, with 17 pebbles (an
    // odd count puts one at the centre, so the height is H exactly).
    let (l, w, h) = (0.02, 0.01, 0.005);
    let t = ClumpTemplate::ellipsoid(l, w, h, 17).map_err(err("ellipsoid"))?;
    let (lo, hi) = t.bounding_box();
    let ext = hi - lo;
    let v = t
        .mass_properties(RHO, 100)
        .map_err(err("mass properties"))?
        .volume;
    let ellipsoid = PI / 6.0 * l * w * h;
    Ok(vec![
        Row::measured("pebbles", t.len() as f64, "1"),
        Row::relative("length", ext.x, l, 1e-12, "m"),
        Row::relative("width", ext.y, w, 1e-12, "m"),
        Row::relative("height", ext.z, h, 1e-12, "m"),
        Row::range(
            "volume_fraction_of_ellipsoid",
            v / ellipsoid,
            Some(0.0),
            Some(1.0),
            "1",
        ),
    ])
}

fn free_rotor(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    let steps = if ctx.full() { 100_000 } else { 40_000 };
    let dt = 1.0e-3;
    let moments = PrincipalMoments::new(Vector3::new(1.0, 2.0, 3.0)).map_err(err("moments"))?;
    let q0 = UnitQuaternion::from_euler_angles(0.3, -0.7, 1.1);
    let wb = Vector3::new(0.01, 1.0, 0.01);
    let mut rot = RigidRotor::from_angular_velocity(moments, q0, q0 * wb).map_err(err("rotor"))?;
    let (t0, l0) = (rot.kinetic_energy(), rot.space_momentum());
    let (mut worst_t, mut worst_l, mut worst_q) = (0.0f64, 0.0f64, 0.0f64);
    let mut min_ly = f64::INFINITY;
    for _ in 0..steps {
        rot.kick(&Vector3::zeros(), 0.5 * dt);
        rot.drift(dt);
        rot.kick(&Vector3::zeros(), 0.5 * dt);
        worst_t = worst_t.max(rel(rot.kinetic_energy(), t0));
        worst_l = worst_l.max(rel(rot.space_momentum().norm(), l0.norm()));
        worst_q = worst_q.max((rot.orientation.quaternion().norm() - 1.0).abs());
        min_ly = min_ly.min(rot.body_momentum.y / l0.norm());
    }
    let l_vec = (rot.space_momentum() - l0).norm() / l0.norm();
    // Ten times the step: the energy error is larger, O(Δt²), but bounded — no drift
    // (largest error over the second half of the run against the first half).
    let dt_big = 10.0 * dt;
    let mut rot = RigidRotor::from_angular_velocity(moments, q0, q0 * wb).map_err(err("rotor"))?;
    let (mut first_half, mut second_half) = (0.0f64, 0.0f64);
    for k in 0..steps {
        rot.drift(dt_big);
        let e = rel(rot.kinetic_energy(), t0);
        if k < steps / 2 {
            first_half = first_half.max(e);
        } else {
            second_half = second_half.max(e);
        }
    }
    Ok(vec![
        Row::measured("steps", steps as f64, "1"),
        Row::range("max_rel_energy_error", worst_t, None, Some(1e-4), "1"),
        Row::range(
            "max_rel_momentum_norm_error",
            worst_l,
            None,
            Some(1e-4),
            "1",
        ),
        Row::range("rel_momentum_vector_error", l_vec, None, Some(1e-4), "1"),
        Row::range("max_quaternion_norm_error", worst_q, None, Some(1e-12), "1"),
        // Spin near the intermediate axis turns over (L_b,y from +|L| to near −|L|).
        Row::range("min_body_ly_over_l", min_ly, None, Some(-0.9), "1"),
        Row::measured(
            "max_rel_energy_error_dt_10ms",
            first_half.max(second_half),
            "1",
        ),
        Row::range(
            "energy_error_growth_dt_10ms",
            second_half / first_half,
            None,
            Some(1.5),
            "1",
        ),
    ])
}

fn symmetric_top(_ctx: &Context) -> Result<Vec<Row>, CaseError> {
    let (a, c) = (2.0, 1.0);
    let moments = PrincipalMoments::new(Vector3::new(a, a, c)).map_err(err("moments"))?;
    let wb = Vector3::new(0.3, 0.0, 2.0);
    let omega = wb.z * c * (1.0 / c - 1.0 / a);
    let t = 2.0;
    let phase = |dt: f64| -> Result<f64, CaseError> {
        let mut rot = RigidRotor::from_angular_velocity(moments, UnitQuaternion::identity(), wb)
            .map_err(err("rotor"))?;
        for _ in 0..(t / dt).round() as usize {
            rot.drift(dt);
        }
        Ok(rot.body_momentum.y.atan2(rot.body_momentum.x))
    };
    let p1 = phase(2.0e-3)?;
    let p2 = phase(1.0e-3)?;
    let e1 = p1 + omega * t;
    let e2 = p2 + omega * t;
    Ok(vec![
        Row::relative("precession_angle_dt_1ms", p2, -omega * t, 1e-6, "rad"),
        Row::range(
            "phase_error_ratio_dt_halved",
            e1 / e2,
            Some(3.9),
            Some(4.1),
            "1",
        ),
    ])
}

fn cylinder_geometry(_ctx: &Context) -> Result<Vec<Row>, CaseError> {
    // Drum R = 0.6 m, width 1 m, axis y through (0, 0, 1), rolling at 2 m/s in x.
    let (big_r, v) = (0.6, 2.0);
    let drum = CylinderWall::new(Point3::new(0.0, 0.0, 1.0), Vector3::y(), big_r, 1.0, 0)
        .and_then(|w| w.with_velocity(Vector3::new(v, 0.0, 0.0)))
        .and_then(|w| w.with_spin(v / big_r))
        .map_err(err("drum"))?;
    let mut rows = Vec::new();
    let overlap = |x: Point3<f64>, r: f64| drum.contact(&x, r).map_or(0.0, |c| c.overlap);
    // Under the drum: 2 mm overlap, normal −z, contact point at rest (no slip).
    let r = 0.01;
    let under = Point3::new(0.0, 0.1, 1.0 - big_r - r + 0.002);
    let c = drum
        .contact(&under, r)
        .ok_or_else(|| CaseError("no contact under the drum".into()))?;
    rows.push(Row::absolute("under_overlap", c.overlap, 0.002, 1e-12, "m"));
    rows.push(Row::absolute(
        "under_normal_error",
        (c.normal + Vector3::z()).norm(),
        0.0,
        1e-12,
        "1",
    ));
    rows.push(Row::absolute(
        "under_contact_speed",
        c.velocity.norm(),
        0.0,
        1e-12,
        "m/s",
    ));
    // At 40° from the top, 1 mm overlap, normal radial.
    let (r, phi) = (0.02, 40.0f64.to_radians());
    let dist = big_r + r - 0.001;
    let x = Point3::new(dist * phi.sin(), -0.3, 1.0 + dist * phi.cos());
    let c = drum
        .contact(&x, r)
        .ok_or_else(|| CaseError("no contact at 40 degrees".into()))?;
    rows.push(Row::absolute("angle_overlap", c.overlap, 0.001, 1e-12, "m"));
    rows.push(Row::absolute(
        "angle_normal_error",
        (c.normal - Vector3::new(phi.sin(), 0.0, phi.cos())).norm(),
        0.0,
        1e-12,
        "1",
    ));
    // Beyond the rim: 30 mm from the rim circle along (0, 1, 1)/√2, r = 50 mm.
    let e = Vector3::new(0.0, 1.0, 1.0).normalize();
    let x = Point3::new(0.0, 0.5, 1.0 + big_r) + 0.03 * e;
    rows.push(Row::absolute(
        "rim_overlap",
        overlap(x, 0.05),
        0.02,
        1e-12,
        "m",
    ));
    // Facing the flat end cap, 40 mm from it, r = 50 mm.
    let x = Point3::new(0.2, -0.54, 1.1);
    rows.push(Row::absolute(
        "cap_overlap",
        overlap(x, 0.05),
        0.01,
        1e-12,
        "m",
    ));
    // Far away: no contact.
    rows.push(Row::absolute(
        "far_overlap",
        overlap(Point3::new(0.0, 0.0, -5.0), 0.1),
        0.0,
        0.0,
        "m",
    ));
    Ok(rows)
}

fn verify(name: &'static str, summary: &'static str, run: crate::case::CaseFn) -> Case {
    Case::verify("dem-core", name, summary, run)
}

/// The clump and drum cases of `dem-core`, then the engine cases and benchmarks of
/// clumps ([`engine`], [`mod@bench`]).
pub fn cases() -> Vec<Case> {
    let mut all = base_cases();
    all.extend(engine::cases());
    all.extend(bench::cases());
    all
}

fn base_cases() -> Vec<Case> {
    vec![
        verify(
            "clump-mass-two-overlapping",
            "Two equal spheres R = 10 mm overlapping (centres 0.75 R apart): union volume, mass and inertia against the lens / body-of-revolution closed forms, at the stated bound of the resolution (100 quick, 400 full).",
            mass_two_overlapping,
        ),
        verify(
            "clump-mass-two-separate",
            "Two separate spheres of different radii: mass, centre and full inertia tensor against the parallel-axis theorem, to rounding.",
            mass_two_separate,
        ),
        verify(
            "clump-inertia-convergence",
            "Overlapping pair along a diagonal off the grid: error of volume and principal moments at resolutions 25, 100, 400 under the stated bounds, principal axis along the line of centres, observed order >= 1.",
            inertia_convergence,
        ),
        verify(
            "clump-ellipsoid-shape",
            "Flat aggregate L:W:H = 1:0.5:0.25 (L = 20 mm) with 17 pebbles: the union spans L x W x H exactly and fills part of the ellipsoid.",
            ellipsoid_shapes,
        ),
        verify(
            "clump-free-rotor",
            "Torque-free asymmetric body I = (1, 2, 3) kg m^2 spinning near the intermediate axis, dt = 1 ms, 1e5 steps (4e4 quick, enough for one turn-over): energy and |L| within 1e-4, unit quaternion, the spin turns over.",
            free_rotor,
        ),
        verify(
            "clump-symmetric-top",
            "Symmetric top A = 2, C = 1 kg m^2: body-frame precession angle against Omega = L3 (1/C - 1/A), and second-order phase error (ratio 4 when dt halves).",
            symmetric_top,
        ),
        verify(
            "wall-cylinder-geometry",
            "Analytic drum R = 0.6 m, width 1 m, rolling at 2 m/s: overlap and normal under it, at 40 degrees, at the rim edge, at the flat end cap, far away; zero slip at the contact point.",
            cylinder_geometry,
        ),
    ]
}
