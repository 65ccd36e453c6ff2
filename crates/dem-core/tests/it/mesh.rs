//! Triangle-mesh walls against closed forms: a flat mesh is a plane, a shared edge or
//! vertex is one contact, a valley is two, a ridge is one; the faceted drum against
//! the analytic drum within the chord sagitta `R (1 − cos(π/N))`; the drum as a
//! [`WallKind`] variant answers as its own contact.

use dem_core::na::{Point3, UnitQuaternion, Vector3};
use dem_core::wall::{CylinderWall, MeshFeature, MeshWall};
use dem_core::{PlaneWall, Wall, WallKind};
use std::f64::consts::{FRAC_PI_2, PI};

/// The square [−1, 1]² at z = 0, split along the diagonal (0)–(2).
fn square() -> MeshWall {
    let v = vec![
        Point3::new(-1.0, -1.0, 0.0),
        Point3::new(1.0, -1.0, 0.0),
        Point3::new(1.0, 1.0, 0.0),
        Point3::new(-1.0, 1.0, 0.0),
    ];
    MeshWall::new(v, vec![[0, 1, 2], [0, 2, 3]], 0).unwrap()
}

#[test]
fn cylinder_variant_probes_as_its_own_contact() {
    let drum = CylinderWall::new(Point3::new(0.0, 0.0, 1.0), Vector3::y(), 0.6, 1.0, 0)
        .and_then(|d| d.with_velocity(Vector3::new(2.0, 0.0, 0.0)))
        .and_then(|d| d.with_spin(2.0 / 0.6))
        .unwrap();
    let wall = WallKind::Cylinder(drum);
    // A sphere r = 10 mm resting on top of the drum with 1 mm overlap.
    let (r, c) = (0.01, Point3::new(0.0, 0.2, 1.0 + 0.6 + 0.01 - 0.001));
    let contact = drum.contact(&c, r).unwrap();
    let probe = wall.probe(&c.coords);
    // Same arithmetic on both paths: equal to the last bit up to one rounding of r − d.
    assert!((r - probe.distance - contact.overlap).abs() < 1e-15);
    assert_eq!(probe.normal, -contact.normal);
    assert_eq!(probe.velocity, contact.velocity);
    assert_eq!(wall.material(), 0);
    let mut moved = wall.clone();
    moved.advance(0.5);
    assert!((moved.travel() - 1.0).abs() < 1e-15, "2 m/s for 0.5 s");
    moved.mark_built();
    assert_eq!(moved.travel(), 0.0);
}

#[test]
fn invalid_meshes_name_the_field_and_index() {
    let msg = |r: dem_core::Result<MeshWall>| r.unwrap_err().to_string();
    let p = |x: f64, y: f64| Point3::new(x, y, 0.0);
    let e = msg(MeshWall::new(
        vec![p(0.0, 0.0), p(1.0, f64::NAN), p(0.0, 1.0)],
        vec![[0, 1, 2]],
        0,
    ));
    assert!(e.contains("mesh.vertices") && e.contains("= 1"), "{e}");
    let e = msg(MeshWall::new(
        vec![p(0.0, 0.0), p(1.0, 0.0), p(0.0, 1.0)],
        vec![[0, 1, 2], [0, 1, 3]],
        0,
    ));
    assert!(e.contains("mesh.triangles") && e.contains("= 1"), "{e}");
    assert!(e.contains("out of range"), "{e}");
    let e = msg(MeshWall::new(
        vec![p(0.0, 0.0), p(1.0, 0.0), p(2.0, 0.0)],
        vec![[0, 1, 2]],
        0,
    ));
    assert!(e.contains("degenerate") && e.contains("= 0"), "{e}");
    let e = msg(MeshWall::new(
        vec![p(0.0, 0.0), p(1.0, 0.0), p(0.0, 1.0)],
        vec![[0, 1, 1]],
        0,
    ));
    assert!(e.contains("repeats"), "{e}");
    let e = msg(MeshWall::new(vec![p(0.0, 0.0)], vec![], 0));
    assert!(e.contains("at least one"), "{e}");
    assert!(MeshWall::drum(Point3::origin(), Vector3::y(), 0.5, 1.0, 2, 1, 0).is_err());
    // Bad spheres give no contacts, never a panic.
    let m = square();
    assert!(
        m.contacts(&Point3::new(0.0, 0.0, 0.001), f64::NAN)
            .is_empty()
    );
    assert!(m.contacts(&Point3::new(f64::NAN, 0.0, 0.0), 0.1).is_empty());
    assert!(m.contacts(&Point3::new(0.0, 0.0, 0.001), -1.0).is_empty());
}

#[test]
fn flat_mesh_equals_the_plane_exactly() {
    let m = square();
    let plane = PlaneWall::new(Point3::origin(), Vector3::z(), 0).unwrap();
    let r = 0.01;
    for c in [
        Point3::new(0.3, -0.4, 0.008),
        Point3::new(-0.71, 0.13, 0.0099),
        Point3::new(0.9, -0.2, 0.001),
    ] {
        let cs = m.contacts(&c, r);
        assert_eq!(cs.len(), 1);
        let probe = plane.probe(&c.coords);
        // Both are r − (c − p)·n̂ with n̂ = ẑ exactly: bit-equal.
        assert_eq!(cs[0].overlap, r - probe.distance);
        assert_eq!(cs[0].normal, -probe.normal);
        assert_eq!(cs[0].point, Point3::new(c.x, c.y, 0.0));
        assert!(matches!(cs[0].feature, MeshFeature::Face(_)));
    }
    // Centre on the surface: overlap r, the face normal (the triangles' +z).
    let on = m.contacts(&Point3::new(0.3, -0.4, 0.0), r);
    assert_eq!(on.len(), 1);
    assert_eq!(on[0].overlap, r);
    assert_eq!(on[0].normal, Vector3::z());
    // Just out of reach, and below (two-sided shell).
    assert!(m.contacts(&Point3::new(0.3, 0.2, 0.0100001), r).is_empty());
    let below = m.contacts(&Point3::new(0.3, -0.4, -0.008), r);
    assert_eq!(below.len(), 1);
    assert_eq!(below[0].normal, -Vector3::z());
}

#[test]
fn shared_diagonal_edge_is_one_contact() {
    let m = square();
    let (r, h) = (0.01, 0.008);
    let cs = m.contacts(&Point3::new(0.25, 0.25, h), r);
    assert_eq!(cs.len(), 1, "{cs:?}");
    // Plane overlap r − h; the edge projection rounds at most a few ulps of 1.
    assert!((cs[0].overlap - (r - h)).abs() < 1e-15);
    assert!((cs[0].normal - Vector3::z()).norm() < 1e-12);
}

#[test]
fn shared_vertex_of_a_fan_is_one_contact() {
    // Six triangles about vertex 0 at the origin, in the plane z = 0.
    let mut v = vec![Point3::origin()];
    for k in 0..6 {
        let a = PI / 3.0 * k as f64;
        v.push(Point3::new(a.cos(), a.sin(), 0.0));
    }
    let t: Vec<[u32; 3]> = (0..6).map(|k| [0, 1 + k, 1 + (k + 1) % 6]).collect();
    let m = MeshWall::new(v, t, 0).unwrap();
    let cs = m.contacts(&Point3::new(0.0, 0.0, 0.008), 0.01);
    assert_eq!(cs.len(), 1, "{cs:?}");
    assert!((cs[0].overlap - 0.002).abs() < 1e-15);
    assert!((cs[0].normal - Vector3::z()).norm() < 1e-12);
    // Over a spoke (the edge 0–1 shared by two triangles): one contact too.
    let cs = m.contacts(&Point3::new(0.3, 0.0, 0.008), 0.01);
    assert_eq!(cs.len(), 1, "{cs:?}");
    assert!((cs[0].overlap - 0.002).abs() < 1e-15);
}

#[test]
fn rolling_over_the_shared_edge_has_no_spike() {
    let m = square();
    let (r, h): (f64, f64) = (0.01, 0.008);
    // Hertz with R* = r (the wall is flat): F = 4/3 E* √r δ^1.5, E* = 1 GPa.
    let force = |d: f64| 4.0 / 3.0 * 1e9 * r.sqrt() * d.powf(1.5);
    let smooth = force(r - h);
    let across = Vector3::new(1.0, -1.0, 0.0).normalize();
    for k in 0..=400 {
        // From 3r on one side of the diagonal to 3r on the other, through it.
        let s = -3.0 * r + 6.0 * r * k as f64 / 400.0;
        let c = Point3::new(0.2, 0.2, h) + s * across;
        let cs = m.contacts(&c, r);
        assert_eq!(cs.len(), 1, "at s = {s}: {cs:?}");
        let f: f64 = cs.iter().map(|c| force(c.overlap)).sum();
        // The spec: no spike above 1 %; the geometry gives rounding only.
        assert!(
            (f - smooth).abs() < 1e-12 * smooth,
            "at s = {s}: {f} vs {smooth}"
        );
        assert!((cs[0].normal - Vector3::z()).norm() < 1e-12);
    }
}

#[test]
fn valley_keeps_both_faces_ridge_keeps_one_edge() {
    // Valley: wings z = −x (x < 0) and z = x (x > 0) meeting along the y axis.
    let v = vec![
        Point3::new(0.0, -1.0, 0.0),
        Point3::new(0.0, 1.0, 0.0),
        Point3::new(-1.0, -1.0, 1.0),
        Point3::new(-1.0, 1.0, 1.0),
        Point3::new(1.0, -1.0, 1.0),
        Point3::new(1.0, 1.0, 1.0),
    ];
    let t = vec![[0, 2, 3], [0, 3, 1], [0, 1, 5], [0, 5, 4]];
    let valley = MeshWall::new(v.clone(), t.clone(), 0).unwrap();
    let (r, h) = (0.01, 0.012);
    let cs = valley.contacts(&Point3::new(0.0, 0.3, h), r);
    assert_eq!(cs.len(), 2, "{cs:?}");
    let s = std::f64::consts::FRAC_1_SQRT_2;
    for c in &cs {
        assert!(matches!(c.feature, MeshFeature::Face(_)));
        // Distance to each wing plane is h/√2.
        assert!((c.overlap - (r - h * s)).abs() < 1e-15);
        assert!((c.normal.z - s).abs() < 1e-15 && (c.normal.x.abs() - s).abs() < 1e-15);
    }
    // Ridge: the same wings flipped, z = −|x|.
    let v: Vec<_> = v.iter().map(|p| Point3::new(p.x, p.y, -p.z)).collect();
    let ridge = MeshWall::new(v, t, 0).unwrap();
    let cs = ridge.contacts(&Point3::new(0.0, 0.3, 0.008), r);
    assert_eq!(cs.len(), 1, "{cs:?}");
    assert_eq!(cs[0].feature, MeshFeature::Edge(0, 1));
    assert!((cs[0].overlap - 0.002).abs() < 1e-15);
    assert!((cs[0].normal - Vector3::z()).norm() < 1e-12);
}

#[test]
fn posed_spinning_mesh_reports_world_normal_and_surface_velocity() {
    // Body z = 0 square, turned 90° about x (body ẑ → world −ŷ), origin (0, 0, 1).
    let q = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), FRAC_PI_2);
    let m = square()
        .with_pose(Point3::new(0.0, 0.0, 1.0), q)
        .and_then(|m| m.with_velocity(Vector3::new(1.0, 0.0, 0.0)))
        .and_then(|m| m.with_spin(Vector3::new(0.0, 0.0, 2.0)))
        .unwrap();
    let cs = m.contacts(&Point3::new(0.3, -0.008, 1.4), 0.01);
    assert_eq!(cs.len(), 1);
    assert!((cs[0].overlap - 0.002).abs() < 1e-15);
    assert!((cs[0].normal + Vector3::y()).norm() < 1e-15);
    assert!((cs[0].point - Point3::new(0.3, 0.0, 1.4)).norm() < 1e-15);
    // v + ω × (y − o) = (1, 0, 0) + (0, 0, 2) × (0.3, 0, 0.4) = (1, 0.6, 0).
    assert!((cs[0].velocity - Vector3::new(1.0, 0.6, 0.0)).norm() < 1e-15);
    // Motion: the bound covers every vertex's true displacement.
    let mut moved = m.clone();
    moved.advance(0.1);
    let true_max = m
        .vertices()
        .iter()
        .map(|b| {
            let before = m.origin().coords + m.rotation() * b;
            let after = moved.origin().coords + moved.rotation() * b;
            (after - before).norm()
        })
        .fold(0.0, f64::max);
    assert!(
        moved.travel() >= true_max,
        "{} < {true_max}",
        moved.travel()
    );
    // The bound itself: |v| dt + 2 sin(|ω| dt / 2) max|x_body|, max|x_body| = √2.
    let bound = 0.1 + 2.0 * 0.1f64.sin() * 2.0f64.sqrt();
    assert!((moved.travel() - bound).abs() < 1e-14);
    moved.mark_built();
    // The angle of Q Q⁻¹ is zero to rounding.
    assert!(moved.travel() < 1e-15);
}

/// Top of the drum of radius `R` about y through (0, 0, 1): the analytic and the
/// faceted (N around) drums, a sphere r = 10 mm pressed by δ = 0.1 mm.
#[test]
fn resting_on_the_faceted_drum_matches_the_analytic_drum() {
    let (big_r, r, delta): (f64, f64, f64) = (0.6, 0.01, 1e-4);
    let centre = Point3::new(0.0, 0.0, 1.0);
    let analytic = CylinderWall::new(centre, Vector3::y(), big_r, 1.0, 0).unwrap();
    // Sagitta at N = 4096: 0.6 (1 − cos(π/4096)) = 1.76e-7 m = 0.18 % of δ, so the
    // Hertz force (∝ δ^1.5) is at most 0.27 % low: inside the 1 % asked.
    let n = 4096usize;
    let mesh = MeshWall::drum(centre, Vector3::y(), big_r, 1.0, n, 4, 0).unwrap();
    let sagitta = big_r * (1.0 - (PI / n as f64).cos());
    assert!(1.5 * sagitta / delta < 0.01);
    let force = |d: f64| 4.0 / 3.0 * 1e9 * r.sqrt() * d.powf(1.5);
    // The drum's vertices sit at angles 2πi/N from −ẑ (about ŷ): the top, +ẑ, is the
    // edge line i = N/2, and a facet's centre line is half a facet further.
    let facet = 2.0 * PI / n as f64;
    for k in 0..=20 {
        let phi = facet * k as f64 / 20.0; // from the edge line to the next one
        let dir = Vector3::new(-phi.sin(), 0.0, phi.cos());
        let c = centre + (big_r + r - delta) * dir + Vector3::new(0.0, 0.1, 0.0);
        let exact = analytic.contact(&c, r).unwrap();
        let cs = mesh.contacts(&c, r);
        assert_eq!(cs.len(), 1, "at k = {k}: {cs:?}");
        // Faceted overlap: δ + R(cos(φ − φ_mid)... ) − R cos(π/N) in closed form, the
        // plane of the facet at distance R cos(π/N) from the axis, its normal at φ_mid.
        let off = phi - 0.5 * facet;
        let expect = if k == 0 || k == 20 {
            delta // on the edge line the chord touches the circle
        } else {
            r - ((big_r + r - delta) * off.cos() - big_r * (PI / n as f64).cos())
        };
        assert!(
            (cs[0].overlap - expect).abs() < 1e-13,
            "k = {k}: {} vs {expect}",
            cs[0].overlap
        );
        // The chords lie inside the circle: the faceted overlap is short by at most
        // the sagitta (at the facet's centre line), never long.
        assert!(cs[0].overlap <= exact.overlap + 1e-13);
        assert!(cs[0].overlap >= exact.overlap - sagitta - 1e-13);
        let err = force(cs[0].overlap) / force(exact.overlap) - 1.0;
        assert!(err.abs() < 0.01, "force error {err} at k = {k}");
        // The normal is within half a facet of the radial one.
        assert!(cs[0].normal.dot(&exact.normal) >= (0.5 * facet).cos() - 1e-12);
    }
}

/// All round the faceted drum (N = 1024, BVH queries at every angle) and at its rim.
#[test]
fn faceted_drum_all_round_and_at_the_rim() {
    let (big_r, r, delta): (f64, f64, f64) = (0.6, 0.01, 1e-4);
    let centre = Point3::new(0.0, 0.0, 1.0);
    let analytic = CylinderWall::new(centre, Vector3::y(), big_r, 1.0, 0).unwrap();
    let n = 1024usize;
    let mesh = MeshWall::drum(centre, Vector3::y(), big_r, 1.0, n, 8, 0).unwrap();
    let sagitta = big_r * (1.0 - (PI / n as f64).cos());
    for k in 0..360 {
        // Irrational steps so no angle sits on a facet pattern.
        let phi = 2.0 * PI * (k as f64 * 0.618_033_988_75).fract();
        let y = 0.9 * (k as f64 * 0.754_877_666_2).fract() - 0.45;
        let dir = Vector3::new(phi.sin(), 0.0, phi.cos());
        let c = centre + (big_r + r - delta) * dir + Vector3::new(0.0, y, 0.0);
        let exact = analytic.contact(&c, r).unwrap();
        let cs = mesh.contacts(&c, r);
        assert_eq!(cs.len(), 1, "at phi = {phi}, y = {y}: {cs:?}");
        // δ − s ≤ δ_mesh ≤ δ: the chords lie inside the circle by at most s.
        assert!(cs[0].overlap <= exact.overlap + 1e-13, "{phi}");
        assert!(cs[0].overlap >= exact.overlap - sagitta - 1e-13, "{phi}");
    }
    // Beyond the rim over the top vertex line: the rim polygon's vertex is on the
    // circle, so the overlap is the analytic one, 20 mm (sphere 50 mm, 30 mm away).
    let e = Vector3::new(0.0, 1.0, 1.0).normalize();
    let c = Point3::new(0.0, 0.5, 1.0 + big_r) + 0.03 * e;
    let cs = mesh.contacts(&c, 0.05);
    assert_eq!(cs.len(), 1, "{cs:?}");
    assert!(matches!(cs[0].feature, MeshFeature::Vertex(_)));
    assert!((cs[0].overlap - 0.02).abs() < 1e-12);
    assert!((cs[0].normal - e).norm() < 1e-12);
    // Facing the flat end cap (a fan): one face contact, 10 mm overlap.
    let cs = mesh.contacts(&Point3::new(0.2, -0.54, 1.1), 0.05);
    assert_eq!(cs.len(), 1, "{cs:?}");
    assert!((cs[0].overlap - 0.01).abs() < 1e-12);
    assert!((cs[0].normal + Vector3::y()).norm() < 1e-12);
}
