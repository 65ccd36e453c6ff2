//! Clumps (mass properties of unions of spheres, principal frames, the ellipsoid
//! generator), the free-rotor integrator and the analytic cylinder wall, against
//! closed forms written here.

use dem_core::clump::{ClumpTemplate, Pebble, principal_axes};
use dem_core::integrate::rotation::{PrincipalMoments, RigidRotor};
use dem_core::na::{Matrix3, Point3, UnitQuaternion, Vector3};
use dem_core::wall::Wall;
use dem_core::wall::cylinder::CylinderWall;
use std::f64::consts::PI;

const RHO: f64 = 2650.0;

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

fn peb(x: f64, y: f64, z: f64, r: f64) -> Pebble {
    Pebble {
        centre: Point3::new(x, y, z),
        radius: r,
    }
}

/// Union of two equal spheres of radius `r`, centres `2a` apart on the `x` axis,
/// integrated by hand as a body of revolution (each half is the sphere cut by the
/// plane at distance `a` behind its centre): volume, axial inertia, transverse inertia
/// about the centre of mass, per unit density.
fn two_sphere_union(r: f64, a: f64) -> (f64, f64, f64) {
    let v = PI * (4.0 * r.powi(3) / 3.0 + 2.0 * r * r * a - 2.0 * a.powi(3) / 3.0);
    // I_x = ∫ π ρ⁴/2 dx = π ∫_{−a}^{r} (r² − u²)² du, twice halved.
    let ix = PI
        * (8.0 * r.powi(5) / 15.0 + r.powi(4) * a - 2.0 * r * r * a.powi(3) / 3.0
            + a.powi(5) / 5.0);
    // ∫ ρ² x² dx over both halves, x = u + a.
    let j = 2.0
        * (r * r * (r.powi(3) + a.powi(3)) / 3.0
            + a * r * r * (r * r - a * a)
            + a * a * r * r * (r + a)
            - (r.powi(5) + a.powi(5)) / 5.0
            - a * (r.powi(4) - a.powi(4)) / 2.0
            - a * a * (r.powi(3) + a.powi(3)) / 3.0);
    let iy = 0.5 * ix + PI * j;
    (v, ix, iy)
}

#[test]
fn one_sphere_is_exact() {
    let r = 0.01;
    let t = ClumpTemplate::new(vec![peb(0.3, -0.2, 0.1, r)]).unwrap();
    let mp = t.mass_properties(RHO, 10).unwrap();
    let m = RHO * 4.0 / 3.0 * PI * r.powi(3);
    assert!(rel(mp.mass, m) < 1e-14);
    assert!((mp.centre - Point3::new(0.3, -0.2, 0.1)).norm() < 1e-15);
    let i = 0.4 * m * r * r;
    assert!((mp.inertia - Matrix3::identity() * i).norm() < 1e-12 * i);
}

#[test]
fn two_separate_spheres_follow_the_parallel_axis_theorem() {
    let (r1, r2) = (0.01, 0.006);
    let (p1, p2) = (
        Vector3::new(0.0, 0.0, 0.0),
        Vector3::new(0.012, 0.009, -0.008),
    );
    let t = ClumpTemplate::new(vec![peb(p1.x, p1.y, p1.z, r1), peb(p2.x, p2.y, p2.z, r2)]).unwrap();
    let mp = t.mass_properties(RHO, 7).unwrap();
    let m1 = RHO * 4.0 / 3.0 * PI * r1.powi(3);
    let m2 = RHO * 4.0 / 3.0 * PI * r2.powi(3);
    let c = (m1 * p1 + m2 * p2) / (m1 + m2);
    let shift =
        |m: f64, d: Vector3<f64>| m * (Matrix3::identity() * d.norm_squared() - d * d.transpose());
    let i = Matrix3::identity() * (0.4 * m1 * r1 * r1 + 0.4 * m2 * r2 * r2)
        + shift(m1, p1 - c)
        + shift(m2, p2 - c);
    assert!(rel(mp.mass, m1 + m2) < 1e-14);
    assert!((mp.centre.coords - c).norm() < 1e-15);
    assert!((mp.inertia - i).norm() < 1e-12 * i.norm());
}

#[test]
fn two_overlapping_spheres_match_the_lens_closed_form() {
    let r = 0.01;
    let d = 1.5 * r;
    let t =
        ClumpTemplate::new(vec![peb(-d / 2.0, 0.0, 0.0, r), peb(d / 2.0, 0.0, 0.0, r)]).unwrap();
    // Lens of two spheres of radius R, centres d apart: π(4R + d)(2R − d)²/12.
    let lens = PI * (4.0 * r + d) * (2.0 * r - d).powi(2) / 12.0;
    let union = 2.0 * 4.0 / 3.0 * PI * r.powi(3) - lens;
    let (v, ix, iy) = two_sphere_union(r, d / 2.0);
    assert!(rel(v, union) < 1e-14, "two closed forms agree");
    let mp = t.mass_properties(RHO, 100).unwrap();
    let dv = rel(mp.volume, union);
    let dx = rel(mp.inertia[(0, 0)], RHO * ix);
    let dy = rel(mp.inertia[(1, 1)], RHO * iy);
    let dz = rel(mp.inertia[(2, 2)], RHO * iy);
    // The method's stated bound at resolution 100 (module docs of `clump::mass`).
    let bound = 3e-4;
    assert!(
        dv < bound && dx < bound && dy < bound && dz < bound,
        "{dv} {dx} {dy} {dz}"
    );
    assert!(mp.centre.coords.norm() < 1e-9 * r);
    assert!(mp.inertia[(0, 1)].abs() < 1e-9 * RHO * iy);
}

#[test]
fn overlap_error_falls_with_resolution_off_grid() {
    // The same pair along the diagonal (1, 1, 1)/√3, away from the origin.
    let r = 0.01;
    let a = 0.35 * r;
    let u: Vector3<f64> = Vector3::new(1.0, 1.0, 1.0).normalize();
    let c0: Vector3<f64> = Vector3::new(0.002, -0.001, 0.003);
    let (q1, q2) = (c0 - a * u, c0 + a * u);
    let t = ClumpTemplate::new(vec![peb(q1.x, q1.y, q1.z, r), peb(q2.x, q2.y, q2.z, r)]).unwrap();
    let (v, ix, iy) = two_sphere_union(r, a);
    let mut last = f64::INFINITY;
    // Fourfold refinements: the grid aliases with the rim, so single doublings need not
    // lower the error, but each fourfold step does.
    for res in [25, 100, 400] {
        let mp = t.mass_properties(RHO, res).unwrap();
        let f = principal_axes(&mp.inertia).unwrap();
        let err = rel(mp.volume, v)
            .max(rel(f.moments.x, RHO * ix))
            .max(rel(f.moments.y, RHO * iy))
            .max(rel(f.moments.z, RHO * iy));
        assert!(err < last, "resolution {res}: error {err} not below {last}");
        assert!((mp.centre.coords - c0).norm() < 1e-4 * r, "{res}");
        last = err;
    }
    assert!(last < 2e-5, "{last}");
    // The axis of the smallest moment is the line of centres.
    let f = t.principal_frame(RHO, 100).unwrap();
    let e1 = f.orientation * Vector3::x();
    // To the method's error: an error ε·I in the tensor turns the axis by about
    // ε·I₃/(I₂ − I₁) ≈ 10⁻³ rad here, cos ≥ 1 − 5·10⁻⁷.
    let cos = e1.dot(&u).abs();
    assert!(cos > 1.0 - 5e-7, "{cos}");
}

#[test]
fn principal_frame_is_right_handed_and_diagonalises() {
    let t = ClumpTemplate::new(vec![
        peb(0.0, 0.0, 0.0, 0.010),
        peb(0.012, 0.003, 0.0, 0.008),
        peb(-0.004, 0.009, 0.006, 0.007),
        peb(0.002, -0.006, -0.008, 0.006),
    ])
    .unwrap();
    let pc = t.to_principal(RHO, 60).unwrap();
    let rot = pc.orientation.to_rotation_matrix().into_inner();
    assert!((rot.determinant() - 1.0).abs() < 1e-12);
    assert!(pc.moments.x <= pc.moments.y && pc.moments.y <= pc.moments.z);
    // Recomputed in the principal frame: centre at the origin, inertia diagonal. The
    // grid differs in the rotated frame, so agreement is to the method's error.
    let again = pc.template.mass_properties(RHO, 60).unwrap();
    assert!(again.centre.coords.norm() < 1e-4 * 0.01);
    let diag = Matrix3::from_diagonal(&pc.moments);
    assert!((again.inertia - diag).norm() < 1e-3 * pc.moments.z);
    assert!(rel(again.volume, pc.volume) < 1e-3);
    // Mapping back gives the original pebbles.
    for (p, q) in t.pebbles().iter().zip(pc.template.pebbles()) {
        let back = pc.centre + pc.orientation * q.centre.coords;
        assert!((back - p.centre).norm() < 1e-15 * 1e3);
    }
}

#[test]
fn ellipsoid_generator_spans_the_box_and_stays_inside() {
    for (l, w, h) in [(1.0, 0.8, 0.6), (1.0, 0.5, 0.25), (1.0, 0.5, 0.5)] {
        for count in [1usize, 2, 3, 4, 5, 8, 15, 16, 32] {
            let t = ClumpTemplate::ellipsoid(0.02 * l, 0.02 * w, 0.02 * h, count).unwrap();
            assert_eq!(t.len(), count);
            let (a, b, c) = (0.01 * l, 0.01 * w, 0.01 * h);
            // Every pebble lies inside the ellipsoid: sample its surface.
            for p in t.pebbles() {
                for i in 0..24 {
                    for j in 0..12 {
                        let th = PI * (j as f64 + 0.5) / 12.0;
                        let ph = 2.0 * PI * i as f64 / 24.0;
                        let x = p.centre.coords
                            + p.radius
                                * Vector3::new(th.sin() * ph.cos(), th.sin() * ph.sin(), th.cos());
                        let f = (x.x / a).powi(2) + (x.y / b).powi(2) + (x.z / c).powi(2);
                        assert!(f <= 1.0 + 1e-9, "{l}:{w}:{h} n={count}: {f}");
                    }
                }
            }
            let (lo, hi) = t.bounding_box();
            let ext = hi - lo;
            // Height 2c once a pebble sits at the centre (odd counts), less otherwise.
            assert!(ext.z <= 2.0 * c + 1e-12, "height {l}:{w}:{h} n={count}");
            if count % 2 == 1 {
                assert!(
                    (ext.z - 2.0 * c).abs() < 1e-12,
                    "height {l}:{w}:{h} n={count}"
                );
            }
            // One rigid body: every pebble joined to the rest through overlaps.
            let n = t.len();
            let mut reached = vec![false; n];
            reached[0] = true;
            for _ in 0..n {
                for i in 0..n {
                    for j in 0..n {
                        let pi = &t.pebbles()[i];
                        let pj = &t.pebbles()[j];
                        if reached[i] && (pi.centre - pj.centre).norm() < pi.radius + pj.radius {
                            reached[j] = true;
                        }
                    }
                }
            }
            assert!(
                reached.iter().all(|&r| r),
                "{l}:{w}:{h} n={count} not connected"
            );
            // With 15 or more pebbles the x chain reaches the tips, with 16 the y chain.
            if count >= 15 {
                assert!(
                    (ext.x - 2.0 * a).abs() < 1e-12,
                    "length {l}:{w}:{h} n={count}"
                );
            }
            if count >= 16 && w > h {
                assert!(
                    (ext.y - 2.0 * b).abs() < 1e-12,
                    "width {l}:{w}:{h} n={count}"
                );
            }
        }
    }
    let sphere = ClumpTemplate::ellipsoid(0.02, 0.02, 0.02, 8).unwrap();
    assert_eq!(sphere.len(), 1);
    assert_eq!(sphere.pebbles()[0].radius, 0.01);
}

#[test]
fn ellipsoid_clump_volume_converges_with_pebble_count() {
    // The union fills more of the ellipsoid as pebbles are added, never more than it.
    let (a, b, c) = (0.01, 0.005, 0.0025);
    let ellipsoid = 4.0 / 3.0 * PI * a * b * c;
    let mut last = 0.0;
    for count in [1, 3, 7, 15] {
        let t = ClumpTemplate::ellipsoid(2.0 * a, 2.0 * b, 2.0 * c, count).unwrap();
        let v = t.mass_properties(RHO, 80).unwrap().volume;
        assert!(v > last && v < ellipsoid, "{count}: {v}");
        last = v;
    }
}

#[test]
fn invalid_templates_name_the_field() {
    let bad = |t: dem_core::Result<ClumpTemplate>, field: &str| {
        let msg = t.unwrap_err().to_string();
        assert!(msg.contains(field), "{msg}");
    };
    bad(ClumpTemplate::new(vec![]), "clump.pebbles");
    bad(
        ClumpTemplate::new(vec![peb(0.0, 0.0, 0.0, -1.0)]),
        "clump.pebble.radius",
    );
    bad(
        ClumpTemplate::new(vec![peb(f64::NAN, 0.0, 0.0, 1.0)]),
        "clump.pebble.centre",
    );
    bad(
        ClumpTemplate::ellipsoid(1.0, 0.0, 1.0, 3),
        "clump.ellipsoid.width",
    );
    bad(
        ClumpTemplate::ellipsoid(1.0, 1.0, 1.0, 0),
        "clump.ellipsoid.count",
    );
    let t = ClumpTemplate::new(vec![peb(0.0, 0.0, 0.0, 1.0)]).unwrap();
    assert!(t.mass_properties(RHO, 0).is_err());
    assert!(t.mass_properties(f64::INFINITY, 10).is_err());
    let huge = ClumpTemplate::new(vec![peb(0.0, 0.0, 0.0, 1e200)]).unwrap();
    assert!(huge.mass_properties(RHO, 10).is_err());
    let tiny = ClumpTemplate::new(vec![peb(0.0, 0.0, 0.0, 1e-120)]).unwrap();
    assert!(tiny.mass_properties(RHO, 10).is_err());
    let mut nan = Matrix3::identity();
    nan[(1, 2)] = f64::NAN;
    let msg = principal_axes(&nan).unwrap_err().to_string();
    assert!(msg.contains("clump.inertia"), "{msg}");
    let json = serde_json::to_string(&t).unwrap();
    let back: ClumpTemplate = serde_json::from_str(&json).unwrap();
    assert_eq!(back, t);
    // Deserialisation validates.
    let neg = r#"{"pebbles":[{"centre":[0.0,0.0,0.0],"radius":-1.0}]}"#;
    let msg = serde_json::from_str::<ClumpTemplate>(neg)
        .unwrap_err()
        .to_string();
    assert!(msg.contains("clump.pebble.radius"), "{msg}");
    let empty = r#"{"pebbles":[]}"#;
    assert!(serde_json::from_str::<ClumpTemplate>(empty).is_err());
}

#[test]
fn torque_free_asymmetric_rotor_conserves_energy_and_momentum() {
    let moments = PrincipalMoments::new(Vector3::new(1.0, 2.0, 3.0)).unwrap();
    let q0 = UnitQuaternion::from_euler_angles(0.3, -0.7, 1.1);
    // Near the unstable intermediate axis, and a generic spin.
    for wb in [Vector3::new(0.01, 1.0, 0.01), Vector3::new(0.6, 0.4, 0.8)] {
        let mut rot = RigidRotor::from_angular_velocity(moments, q0, q0 * wb).unwrap();
        let (t0, l0) = (rot.kinetic_energy(), rot.space_momentum());
        let dt = 1.0e-3;
        let mut worst_t: f64 = 0.0;
        for _ in 0..100_000 {
            rot.kick(&Vector3::zeros(), 0.5 * dt);
            rot.drift(dt);
            rot.kick(&Vector3::zeros(), 0.5 * dt);
            worst_t = worst_t.max(rel(rot.kinetic_energy(), t0));
        }
        let dl = (rot.space_momentum() - l0).norm() / l0.norm();
        let dq = (rot.orientation.quaternion().norm() - 1.0).abs();
        assert!(worst_t < 1e-4, "energy {worst_t}");
        assert!(dl < 1e-10, "momentum {dl}");
        assert!(dq < 1e-14, "norm {dq}");
    }
}

#[test]
fn near_intermediate_spin_flips() {
    let moments = PrincipalMoments::new(Vector3::new(1.0, 2.0, 3.0)).unwrap();
    let mut rot = RigidRotor::from_angular_velocity(
        moments,
        UnitQuaternion::identity(),
        Vector3::new(0.01, 1.0, 0.01),
    )
    .unwrap();
    let mut min_ly = f64::INFINITY;
    for _ in 0..40_000 {
        rot.drift(1.0e-3);
        min_ly = min_ly.min(rot.body_momentum.y);
    }
    // Starting at L_b,y = +2 the body turns over: L_b,y reaches close to −2.
    assert!(min_ly < -1.9, "{min_ly}");
}

#[test]
fn symmetric_top_precesses_at_the_closed_form_rate() {
    // I₁ = I₂ = A, I₃ = C: L_b precesses about e₃ at Ω = L₃(1/C − 1/A)
    // (Goldstein §5.6); the body-frame angle of (L₁, L₂) after t is −Ω t.
    let (a, c) = (2.0, 1.0);
    let moments = PrincipalMoments::new(Vector3::new(a, a, c)).unwrap();
    let wb = Vector3::new(0.3, 0.0, 2.0);
    let omega = wb.z * c * (1.0 / c - 1.0 / a);
    let t = 2.0;
    let phase_error = |dt: f64| {
        let mut rot =
            RigidRotor::from_angular_velocity(moments, UnitQuaternion::identity(), wb).unwrap();
        for _ in 0..(t / dt).round() as usize {
            rot.drift(dt);
        }
        let angle = rot.body_momentum.y.atan2(rot.body_momentum.x);
        (angle + omega * t, rot)
    };
    let (e1, _) = phase_error(2.0e-3);
    let (e2, rot) = phase_error(1.0e-3);
    // Second order: the phase error is O(Δt²), a quarter when Δt halves.
    assert!(e2.abs() < 1e-6, "{e2}");
    assert!((e1 / e2 - 4.0).abs() < 0.1, "{e1} {e2}");
    // And the symmetry axis keeps its angle to L in space.
    let l = rot.space_momentum().normalize();
    let e3 = rot.orientation * Vector3::z();
    let cos0 = wb.z * c / (Vector3::new(a * wb.x, 0.0, c * wb.z)).norm();
    // Within a step the sub-rotations about e₁, e₂ tilt L_b off e₃ by O(Δt²).
    assert!((l.dot(&e3) - cos0).abs() < 1e-6, "{} {cos0}", l.dot(&e3));
}

#[test]
fn constant_torque_kicks_add_momentum() {
    let moments = PrincipalMoments::new(Vector3::new(1.0, 2.0, 3.0)).unwrap();
    let mut rot = RigidRotor::from_angular_velocity(
        moments,
        UnitQuaternion::from_euler_angles(0.2, 0.1, -0.4),
        Vector3::zeros(),
    )
    .unwrap();
    let torque = Vector3::new(0.1, -0.2, 0.3);
    let dt = 1e-3;
    for _ in 0..1000 {
        rot.kick(&torque, 0.5 * dt);
        rot.drift(dt);
        rot.kick(&torque, 0.5 * dt);
    }
    // dL/dt = T in space, whatever the body does.
    assert!((rot.space_momentum() - torque).norm() < 1e-12);
    assert!(PrincipalMoments::new(Vector3::new(1.0, 0.0, 1.0)).is_err());
}

fn drum() -> CylinderWall {
    // A 0.6 m radius drum, 1 m wide, axis along y through (0, 0, 1).
    CylinderWall::new(
        Point3::new(0.0, 0.0, 1.0),
        Vector3::new(0.0, 2.0, 0.0),
        0.6,
        1.0,
        0,
    )
    .unwrap()
}

#[test]
fn cylinder_sphere_under_the_drum() {
    let w = drum().with_velocity(Vector3::new(2.0, 0.0, 0.0)).unwrap();
    let w = w.with_spin(2.0 / 0.6).unwrap();
    let r = 0.01;
    // Centre 2 mm short of touching from below: 1 − 0.6 − r + 0.002 above the origin.
    let z = 1.0 - 0.6 - r + 0.002;
    let c = w.contact(&Point3::new(0.0, 0.1, z), r).unwrap();
    assert!((c.overlap - 0.002).abs() < 1e-14);
    assert!((c.normal - Vector3::new(0.0, 0.0, -1.0)).norm() < 1e-15);
    assert!((c.point - Point3::new(0.0, 0.1, 0.4)).norm() < 1e-15);
    // Rolling without slip: v + Ω ŷ × (−R ẑ) = v − Ω R x̂ = 0 at the bottom.
    assert!(c.velocity.norm() < 1e-14, "{:?}", c.velocity);
    // The top of the drum moves at 2 v.
    let top = w.surface_velocity(&Point3::new(0.0, 0.0, 1.6));
    assert!((top - Vector3::new(4.0, 0.0, 0.0)).norm() < 1e-14);
}

#[test]
fn cylinder_sphere_at_an_angle() {
    let w = drum();
    let (r, phi) = (0.02, 0.7_f64);
    let dist = 0.6 + r - 0.001;
    let x = Point3::new(dist * phi.sin(), -0.3, 1.0 + dist * phi.cos());
    let c = w.contact(&x, r).unwrap();
    assert!((c.overlap - 0.001).abs() < 1e-13);
    let n = Vector3::new(phi.sin(), 0.0, phi.cos());
    assert!((c.normal - n).norm() < 1e-14);
    let y = Point3::new(0.6 * phi.sin(), -0.3, 1.0 + 0.6 * phi.cos());
    assert!((c.point - y).norm() < 1e-14);
    // The Wall probe agrees: distance to the surface, normal towards the wall.
    let p = w.probe(&x.coords);
    assert!((p.distance - (dist - 0.6)).abs() < 1e-14);
    assert!((p.normal + n).norm() < 1e-14);
}

#[test]
fn cylinder_rim_edge_and_end_cap() {
    let w = drum();
    let r = 0.05;
    // Beyond the rim (y > 0.5) and above the mantle: nearest point is on the rim
    // circle, at (0, 0.5, 1.6); the centre sits 0.03 out along (0, 1, 1)/√2.
    let e = Vector3::new(0.0, 1.0, 1.0).normalize();
    let x = Point3::new(0.0, 0.5, 1.6) + 0.03 * e;
    let c = w.contact(&x, r).unwrap();
    assert!((c.overlap - 0.02).abs() < 1e-14);
    assert!((c.normal - e).norm() < 1e-14);
    assert!((c.point - Point3::new(0.0, 0.5, 1.6)).norm() < 1e-14);
    // Facing the flat end cap (y = −0.5), off axis inside the rim.
    let x = Point3::new(0.2, -0.5 - 0.04, 1.1);
    let c = w.contact(&x, r).unwrap();
    assert!((c.overlap - 0.01).abs() < 1e-14);
    assert!((c.normal - Vector3::new(0.0, -1.0, 0.0)).norm() < 1e-15);
    assert!((c.point - Point3::new(0.2, -0.5, 1.1)).norm() < 1e-15);
}

#[test]
fn cylinder_far_away_and_inside() {
    let w = drum();
    assert!(w.contact(&Point3::new(0.0, 0.0, -5.0), 0.1).is_none());
    assert!(w.contact(&Point3::new(0.0, 3.0, 1.0), 0.1).is_none());
    // Just clear of the top of the mantle.
    assert!(w.contact(&Point3::new(0.0, 0.0, 1.7 + 1e-9), 0.1).is_none());
    assert!(w.contact(&Point3::new(0.0, 0.0, 1.7 - 1e-9), 0.1).is_some());
    let (_, d, _) = w.closest(&Point3::new(0.0, 7.0, 1.0));
    assert!((d - 6.5).abs() < 1e-14);
    // A centre inside, nearer the mantle than a cap: negative distance to the mantle.
    let (y, d, n) = w.closest(&Point3::new(0.0, 0.1, 0.5));
    assert!((d + 0.1).abs() < 1e-14);
    assert!((n - Vector3::new(0.0, 0.0, -1.0)).norm() < 1e-15);
    assert!((y - Point3::new(0.0, 0.1, 0.4)).norm() < 1e-15);
}

#[test]
fn cylinder_moves_and_reports_travel() {
    let mut w = drum().with_velocity(Vector3::new(1.5, 0.0, -0.2)).unwrap();
    w.advance(0.1);
    assert!((w.travel() - 0.1 * (1.5f64.powi(2) + 0.04).sqrt()).abs() < 1e-15);
    assert!((w.centre() - Point3::new(0.15, 0.0, 0.98)).norm() < 1e-15);
    w.mark_built();
    assert_eq!(w.travel(), 0.0);
    let bad = |r: dem_core::Result<CylinderWall>, f: &str| {
        assert!(r.unwrap_err().to_string().contains(f));
    };
    bad(
        CylinderWall::new(Point3::origin(), Vector3::zeros(), 1.0, 1.0, 0),
        "cylinder.axis",
    );
    bad(
        CylinderWall::new(Point3::origin(), Vector3::y(), -1.0, 1.0, 0),
        "cylinder.radius",
    );
    bad(
        CylinderWall::new(Point3::origin(), Vector3::y(), 1.0, f64::NAN, 0),
        "cylinder.width",
    );
    bad(drum().with_spin(f64::INFINITY), "cylinder.spin");
}

#[test]
fn triple_overlap_agrees_with_seeded_monte_carlo() {
    // Three spheres overlapping pairwise and all together (k = 3 near the middle),
    // against an independent Monte Carlo estimate of the union (seeded, N samples in
    // the bounding box; tolerance five standard errors, computed here).
    use rand::{RngExt, SeedableRng};
    let t = ClumpTemplate::new(vec![
        peb(0.0, 0.0, 0.0, 0.010),
        peb(0.009, 0.002, 0.001, 0.008),
        peb(0.004, 0.008, -0.003, 0.009),
    ])
    .unwrap();
    let mp = t.mass_properties(1.0, 200).unwrap();
    let (lo, hi) = t.bounding_box();
    let ext = hi - lo;
    let box_v = ext.x * ext.y * ext.z;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let n = 2_000_000usize;
    let (mut hits, mut first) = (0usize, Vector3::zeros());
    for _ in 0..n {
        let x = Vector3::new(
            lo.x + ext.x * rng.random::<f64>(),
            lo.y + ext.y * rng.random::<f64>(),
            lo.z + ext.z * rng.random::<f64>(),
        );
        if t.pebbles()
            .iter()
            .any(|p| (x - p.centre.coords).norm_squared() < p.radius * p.radius)
        {
            hits += 1;
            first += x;
        }
    }
    let p = hits as f64 / n as f64;
    let v_mc = box_v * p;
    let sigma_v = box_v * (p * (1.0 - p) / n as f64).sqrt();
    assert!(
        (mp.volume - v_mc).abs() < 5.0 * sigma_v,
        "{} vs {v_mc} ± {sigma_v}",
        mp.volume
    );
    // Centre: each coordinate's standard error is at most ext/√(12·hits).
    let c_mc = first / hits as f64;
    for k in 0..3 {
        let s = ext[k] / (12.0 * hits as f64).sqrt();
        assert!((mp.centre[k] - c_mc[k]).abs() < 5.0 * s, "centre {k}");
    }
    // The sum of the pebble volumes exceeds the union by several per cent: the
    // overlaps matter at this size.
    let sum: f64 = t
        .pebbles()
        .iter()
        .map(|p| 4.0 / 3.0 * PI * p.radius.powi(3))
        .sum();
    assert!(sum / mp.volume > 1.1);
}

#[test]
fn ellipsoid_clump_inertia_converges_with_resolution() {
    // 15 pebbles fitted to L:W:H = 1:0.8:0.6 and 1:0.5:0.25, L = 20 mm: no closed
    // form, so the reference is the same method at resolution 1600, and the coarser
    // grids must approach it within the bounds stated for many-pebble clumps.
    for (w, h) in [(0.016, 0.012), (0.01, 0.005)] {
        let t = ClumpTemplate::ellipsoid(0.02, w, h, 15).unwrap();
        let reference = t.principal_frame(RHO, 1600).unwrap().moments;
        let err = |res: usize| {
            let m = t.principal_frame(RHO, res).unwrap().moments;
            (0..3).map(|k| rel(m[k], reference[k])).fold(0.0, f64::max)
        };
        let (e25, e100, e400) = (err(25), err(100), err(400));
        assert!(e400 < e100 && e100 < e25, "{e25} {e100} {e400}");
        assert!(e100 < 3e-3, "{e100}");
        assert!(e400 < 1.5e-4, "{e400}");
    }
}

#[test]
fn tilted_drum_is_the_same_drum_turned() {
    // A drum with an arbitrary axis and centre answers as the axis-y drum in its own
    // frame: distances equal, normals turned.
    let q = UnitQuaternion::from_euler_angles(0.4, -1.1, 2.3);
    let p = Vector3::new(0.3, -0.2, 0.7);
    let base = CylinderWall::new(Point3::origin(), Vector3::y(), 0.6, 1.0, 0).unwrap();
    let tilted = CylinderWall::new(Point3::from(p), q * Vector3::y(), 0.6, 1.0, 0).unwrap();
    for x in [
        Vector3::new(0.0, 0.1, 0.65),
        Vector3::new(0.5, 0.6, 0.5),
        Vector3::new(0.1, -0.8, 0.2),
        Vector3::new(0.1, 0.2, 0.3),
    ] {
        let (y0, d0, n0) = base.closest(&Point3::from(x));
        let (y1, d1, n1) = tilted.closest(&Point3::from(q * x + p));
        assert!((d0 - d1).abs() < 1e-14);
        assert!((q * n0 - n1).norm() < 1e-13);
        assert!((q * y0.coords + p - y1.coords).norm() < 1e-13);
    }
}

#[test]
fn placed_clump_kinematics_and_wrench() {
    use dem_core::clump::{Wrench, pebbles_in_space, point_velocity};
    let t = ClumpTemplate::new(vec![
        peb(0.01, 0.0, 0.0, 0.005),
        peb(-0.01, 0.0, 0.0, 0.005),
    ])
    .unwrap();
    // A quarter turn about z maps body x to space y.
    let q = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 0.5 * PI);
    let x = Point3::new(1.0, 2.0, 3.0);
    let placed: Vec<_> = pebbles_in_space(&t, &x, &q).collect();
    assert!((placed[0].0 - Point3::new(1.0, 2.01, 3.0)).norm() < 1e-15);
    assert!((placed[1].0 - Point3::new(1.0, 1.99, 3.0)).norm() < 1e-15);
    assert_eq!(placed[0].1, 0.005);
    // Spin 10 rad/s about z: the pebble at +0.01 ŷ moves at −0.1 x̂ (ω × r).
    let v = point_velocity(
        &x,
        &Vector3::new(0.0, 0.0, 1.0),
        &Vector3::new(0.0, 0.0, 10.0),
        &placed[0].0,
    );
    // (Rounding: the offset is a difference of coordinates near 2 m.)
    assert!((v - Vector3::new(-0.1, 0.0, 1.0)).norm() < 1e-13);
    // Equal and opposite forces at the two pebbles: no net force, a couple
    // T = 2·(0.01 ŷ × F x̂) = −0.02·F ẑ.
    let mut w = Wrench::zero();
    let f = Vector3::new(3.0, 0.0, 0.0);
    w.add_force_at(&x, &placed[0].0, &f);
    w.add_force_at(&x, &placed[1].0, &(-f));
    w.add_torque(&Vector3::new(0.0, 0.5, 0.0));
    assert!(w.force.norm() < 1e-15);
    assert!((w.torque - Vector3::new(0.0, 0.5, -0.06)).norm() < 1e-13);
}
