//! Moving walls and VTK output.

use dem_core::io::vtk::VtkSeries;
use dem_core::na::{Point3, Vector3};
use dem_core::{
    BodyBuilder, ContactModel, LinearSpringDashpot, Material, MaterialTable, Params, PlaneWall,
    WallKind, World, step,
};

pub fn piston() -> (World, Params) {
    let mat = Material::new(1.0e8, 0.3, 2500.0).unwrap();
    let mut w = World::new(MaterialTable::new(vec![mat]).unwrap());
    let r = 0.005;
    w.add_wall(WallKind::Plane(
        PlaneWall::new(Point3::origin(), Vector3::z(), 0).unwrap(),
    ))
    .unwrap();
    // A lid 1 mm above the sphere, coming down at 0.5 m/s.
    w.add_wall(WallKind::Plane(
        PlaneWall::new(Point3::new(0.0, 0.0, 2.0 * r + 0.001), -Vector3::z(), 0)
            .unwrap()
            .with_velocity(Vector3::new(0.0, 0.0, -0.5))
            .unwrap(),
    ))
    .unwrap();
    w.add_body(BodyBuilder::sphere(r).position(Point3::new(0.0, 0.0, r)))
        .unwrap();
    let model = ContactModel::Linear(LinearSpringDashpot::hooke(1.0).unwrap());
    let probe = Params::new(1.0, model).unwrap();
    let dt = 0.02 * w.estimate_critical_timestep(&probe);
    let p = Params::new(dt, model).unwrap().with_skin(0.0002).unwrap();
    (w, p)
}

#[test]
fn a_moving_plane_does_work_that_the_books_account_for() {
    // Elastic, frictionless, one degree of freedom: the work given by the moving lid
    // is the kinetic and elastic energy of the sphere, up to velocity Verlet's own
    // remainder. For kick–drift–kick, KE_{n+1} − KE_n equals the booked trapezoid work
    // plus (Δt²/8m)(F_{n+1}² − F_n²), which telescopes: after N steps from F_0 = 0 the
    // books differ from the energies by exactly Δt²F_N²/(8m), and by round-off beyond.
    let (mut w, p) = piston();
    let lid_travel = 0.0015;
    let steps = (lid_travel / 0.5 / p.dt()) as usize;
    for _ in 0..steps {
        step(&p, &mut w).unwrap();
    }
    let e = w.energy(&p);
    assert!(e.wall_work > 0.0, "the lid must have pushed");
    assert!(e.elastic > 0.0, "the sphere must be squeezed");
    let f = w.bodies().force(0).norm();
    let remainder = p.dt() * p.dt() * f * f / (8.0 * w.bodies().mass(0));
    assert!(
        (e.total() - remainder).abs() < 1e-9 * e.wall_work,
        "unbooked energy {} of {}, Verlet remainder {remainder}",
        e.total(),
        e.wall_work
    );
    // The lid moved exactly v·t.
    let WallKind::Plane(pl) = w.walls().get(1) else {
        panic!("wall 1 is the plane lid");
    };
    let lid = pl.point().z;
    let expect = 0.011 - 0.5 * w.time();
    assert!((lid - expect).abs() < 1e-15, "{lid} vs {expect}");
}

#[test]
fn vtk_series_starts_at_step_zero_and_lists_every_frame() {
    let (mut w, p) = piston();
    let dir = std::env::temp_dir().join(format!("dem-core-vtk-{}", std::process::id()));
    let mut series = VtkSeries::new(&dir, "run");
    series.write(&w).unwrap();
    for _ in 0..200 {
        step(&p, &mut w).unwrap();
    }
    series.write(&w).unwrap();
    assert_eq!(series.len(), 2);
    let pvd = std::fs::read_to_string(dir.join("run_bodies.pvd")).unwrap();
    assert!(pvd.contains("run_bodies_000000.vtu") && pvd.contains("run_bodies_000001.vtu"));
    assert!(pvd.contains("timestep=\"0e0\""), "{pvd}");
    let vtu = std::fs::read_to_string(dir.join("run_bodies_000001.vtu")).unwrap();
    assert!(vtu.contains("NumberOfPoints=\"1\""));
    for name in ["radius", "velocity", "force", "contacts"] {
        assert!(vtu.contains(&format!("Name=\"{name}\"")), "{name} missing");
    }
    let c = std::fs::read_to_string(dir.join("run_contacts_000000.vtu")).unwrap();
    assert!(c.contains("NumberOfCells=\"0\""));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn rolling_resistance_decelerates_a_rolling_sphere_at_five_sevenths_mu_r_g() {
    // A sphere rolling without slip on a floor under gravity, with constant-torque
    // rolling resistance M_r = μ_r R m g (R* = R on a plane): m a = F, I ω̇ = −RF − M_r,
    // a = Rω̇ give a = −R M_r/(I + mR²) = −(5/7) μ_r g, whatever the friction force.
    // The tangential spring rings at contact onset; after 0.05 s the speed matches the
    // closed form to 1 % of the lost speed.
    let (mu_r, g, r, v0) = (0.1, 9.81, 0.005, 0.1);
    let mat = Material::new(1.0e8, 0.3, 2500.0)
        .unwrap()
        .with_restitution(0.5)
        .unwrap()
        .with_friction(0.5)
        .unwrap()
        .with_rolling_friction(mu_r)
        .unwrap();
    let mut w = World::new(MaterialTable::new(vec![mat]).unwrap());
    w.add_wall(WallKind::Plane(
        PlaneWall::new(Point3::origin(), Vector3::z(), 0).unwrap(),
    ))
    .unwrap();
    let k_n = 1.0e5;
    let m = 2500.0 * 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
    // Resting at the static overlap; rolling: v = ω × (R ẑ) → ω_y = v/R for +x motion.
    w.add_body(
        BodyBuilder::sphere(r)
            .position(Point3::new(0.0, 0.0, r - m * g / k_n))
            .velocity(Vector3::new(v0, 0.0, 0.0))
            .angular_velocity(Vector3::new(0.0, v0 / r, 0.0)),
    )
    .unwrap();
    let model = ContactModel::Linear(LinearSpringDashpot::fixed(k_n, k_n).unwrap());
    let p = Params::new(1e-5, model)
        .unwrap()
        .with_gravity(Vector3::new(0.0, 0.0, -g))
        .unwrap()
        .with_skin(0.001)
        .unwrap();
    let t_end = 0.05;
    while w.time() < t_end - 0.5e-5 {
        step(&p, &mut w).unwrap();
    }
    let v = w.bodies().velocity(0).x;
    let expect = v0 - 5.0 / 7.0 * mu_r * g * w.time();
    let lost = v0 - expect;
    assert!(
        (v - expect).abs() < 0.01 * lost,
        "v = {v}, expected {expect}"
    );
}
