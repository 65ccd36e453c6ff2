//! Polyhedra against closed forms, the five shapes of Fig. 3, and the fitted clumps.

use nalgebra::{Point3, Vector3};
use pavement_gen::shape::FIT_ERROR_BOUNDS;
use pavement_gen::{AggregateShape, Polyhedron, fit_clump};

#[test]
fn hull_of_a_cube_with_inner_points_is_the_cube() {
    let mut pts = Vec::new();
    for i in 0..8 {
        pts.push(Point3::new(
            (i & 1) as f64,
            ((i >> 1) & 1) as f64,
            ((i >> 2) & 1) as f64,
        ));
    }
    for k in 0..20 {
        let t = k as f64 / 20.0;
        pts.push(Point3::new(
            0.1 + 0.8 * t,
            0.5 + 0.3 * (7.0 * t).sin(),
            0.5 + 0.3 * (3.0 * t).cos(),
        ));
    }
    // A point on a face must not add a sliver.
    pts.push(Point3::new(0.5, 0.5, 1.0));
    let p = Polyhedron::hull(&pts).unwrap();
    let props = p.properties();
    // Unit cube: V = 1, centroid (½, ½, ½), I = (a² + a²)/12 = 1/6 per unit density.
    assert!((props.volume - 1.0).abs() < 1e-12);
    assert!((props.centroid - Point3::new(0.5, 0.5, 0.5)).norm() < 1e-12);
    for m in props.principal_moments().iter() {
        assert!((m - 1.0 / 6.0).abs() < 1e-12, "{m}");
    }
    assert!(p.vertices().len() <= 9);
    let planes = p.planes();
    for q in &pts {
        assert!(planes.iter().all(|(n, h)| n.dot(&q.coords) <= h + 1e-9));
    }
}

#[test]
fn hull_of_a_box_rotated_has_the_box_moments() {
    // A 2 × 1 × 0.5 box, rotated: I = V (b² + c²)/12 etc., whatever the orientation.
    let rot = nalgebra::Rotation3::from_euler_angles(0.3, -0.7, 1.1);
    let mut pts = Vec::new();
    for i in 0..8 {
        let c = Vector3::new(
            if i & 1 == 0 { -1.0 } else { 1.0 },
            if i & 2 == 0 { -0.5 } else { 0.5 },
            if i & 4 == 0 { -0.25 } else { 0.25 },
        );
        pts.push(Point3::from(rot * c + Vector3::new(3.0, -2.0, 1.0)));
    }
    let props = Polyhedron::hull(&pts).unwrap().properties();
    let v = 2.0 * 1.0 * 0.5;
    let expect = [
        v * (1.0 + 0.25) / 12.0,
        v * (4.0 + 0.25) / 12.0,
        v * (4.0 + 1.0) / 12.0,
    ];
    assert!((props.volume - v).abs() < 1e-12);
    let m = props.principal_moments();
    for k in 0..3 {
        assert!(
            (m[k] - expect[k]).abs() < 1e-12,
            "{} vs {}",
            m[k],
            expect[k]
        );
    }
}

#[test]
fn degenerate_hulls_are_refused() {
    let flat: Vec<_> = (0..6)
        .map(|i| Point3::new(i as f64, (i * i) as f64, 0.0))
        .collect();
    assert!(Polyhedron::hull(&flat).is_err());
    assert!(Polyhedron::hull(&flat[..3]).is_err());
}

#[test]
fn the_five_shapes_have_their_ratios() {
    let shapes = AggregateShape::paper_five().unwrap();
    assert_eq!(shapes.len(), 5);
    for s in &shapes {
        let (lo, hi) = s.polyhedron.bounding_box();
        let ext = hi - lo;
        let [l, w, h] = s.ratio;
        // W = 1 m: extents L/W, 1, H/W exactly (up to rounding).
        assert!(
            (ext - Vector3::new(l / w, 1.0, h / w)).norm() < 1e-12,
            "{}: {ext:?}",
            s.name
        );
        assert!(s.properties.centroid.coords.norm() < 1e-12);
        // Convex and inside its box, with a volume a hull of 14 points of the
        // inscribed ellipsoid can have: above the tetrahedron's share, below the box's.
        let boxv = ext.x * ext.y * ext.z;
        assert!(
            s.volume < boxv && s.volume > boxv / 6.0,
            "{}: {} of {boxv}",
            s.name,
            s.volume
        );
    }
    // (a) and (b) differ.
    assert_ne!(shapes[0].polyhedron, shapes[1].polyhedron);
}

#[test]
fn fitted_clumps_are_within_the_stated_figures() {
    let shapes = AggregateShape::paper_five().unwrap();
    for s in &shapes {
        for (n, dv, di) in FIT_ERROR_BOUNDS {
            let f = fit_clump(s, n).unwrap();
            println!(
                "{:16} n={n:2} volume {:+.4} moments {:+.4} {:+.4} {:+.4}",
                s.name, f.volume_error, f.moment_errors[0], f.moment_errors[1], f.moment_errors[2]
            );
            assert_eq!(f.template.len(), n);
            assert!(
                f.volume_error.abs() <= dv,
                "{} n={n}: volume {}",
                s.name,
                f.volume_error
            );
            assert!(
                f.inertia_error() <= di,
                "{} n={n}: inertia {}",
                s.name,
                f.inertia_error()
            );
        }
    }
}

/// Independent check of the reported volume error: the pebble union counted on a voxel
/// grid (cell centres) against `(1 + e)·V_p`.
#[test]
fn reported_volume_error_matches_a_voxel_count() {
    let s = &AggregateShape::paper_five().unwrap()[4];
    let f = fit_clump(s, 8).unwrap();
    let (lo, hi) = f.template.bounding_box();
    let g = 200;
    let h = (hi - lo) / g as f64;
    let mut count = 0usize;
    for i in 0..g {
        for j in 0..g {
            for k in 0..g {
                let x = lo
                    + Vector3::new(
                        (i as f64 + 0.5) * h.x,
                        (j as f64 + 0.5) * h.y,
                        (k as f64 + 0.5) * h.z,
                    );
                if f.template
                    .pebbles()
                    .iter()
                    .any(|p| (x - p.centre).norm() <= p.radius)
                {
                    count += 1;
                }
            }
        }
    }
    let voxel = count as f64 * h.x * h.y * h.z;
    // Midpoint voxel counting of smooth spheres at 200 cells along the clump: error of
    // order (surface · cell)/volume averaged out, ≈ 10⁻³ here; the bound 3·10⁻³.
    assert!((voxel / ((1.0 + f.volume_error) * s.volume) - 1.0).abs() < 3e-3);
}

/// dem-core's ellipsoid template underfills the flat shape; the fit to the polyhedron
/// does not.
#[test]
fn fit_beats_the_ellipsoid_template_on_the_flat_shape() {
    let s = &AggregateShape::paper_five().unwrap()[4];
    let (lo, hi) = s.polyhedron.bounding_box();
    let e = hi - lo;
    for n in [4, 8] {
        let ell = dem_core::clump::ClumpTemplate::ellipsoid(e.x, e.y, e.z, n).unwrap();
        let v_ell = ell.mass_properties(1.0, 200).unwrap().volume;
        let f = fit_clump(s, n).unwrap();
        println!(
            "n={n}: ellipsoid template {:+.3}, fit {:+.4}",
            v_ell / s.volume - 1.0,
            f.volume_error
        );
        assert!(f.volume_error.abs() < (v_ell / s.volume - 1.0).abs());
    }
}
