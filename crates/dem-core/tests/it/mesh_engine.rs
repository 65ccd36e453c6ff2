//! Mesh walls and force-driven walls in the engine: determinism, restarts, energy,
//! validation.

use crate::scenes::{bits, jittered_box, on_threads};
use dem_core::io::checkpoint;
use dem_core::na::{Point3, UnitQuaternion, Vector3};
use dem_core::wall::{DrivenMotion, MeshWall, WallMotion};
use dem_core::{
    BodyBuilder, ContactModel, LinearSpringDashpot, Material, MaterialTable, Params, PlaneWall,
    WallKind, World, step,
};

/// The jittered box with a faceted drum (R = 10 mm, 30 mm wide, 64 × 4 facets) above
/// it, free vertically (M = 50 g) and thrown down at 3 m/s while it translates along x
/// at 0.2 m/s and spins at −20 rad/s (rolling), so that it lands on the spheres.
pub fn box_with_roller(seed: u64) -> (World, Params) {
    let (mut w, p) = jittered_box(64, seed, false);
    let drum = MeshWall::drum(Point3::origin(), Vector3::y(), 0.010, 0.030, 64, 4, 0)
        .unwrap()
        .with_pose(Point3::new(0.015, 0.015, 0.040), UnitQuaternion::identity())
        .unwrap()
        .with_velocity(Vector3::new(0.2, 0.0, -3.0))
        .unwrap()
        .with_spin(Vector3::new(0.0, 20.0, 0.0))
        .unwrap();
    let motion = WallMotion::Driven(DrivenMotion::vertical(0.05).unwrap());
    w.add_wall_with(WallKind::Mesh(drum), motion).unwrap();
    (w, p)
}

fn wall_bits(w: &World) -> Vec<u64> {
    let k = w.walls().len() - 1;
    let WallMotion::Driven(d) = w.walls().motion(k) else {
        panic!("the last wall is driven");
    };
    let mut out: Vec<u64> = w
        .walls()
        .get(k)
        .position()
        .iter()
        .map(|x| x.to_bits())
        .collect();
    out.extend(
        d.velocity()
            .iter()
            .chain(d.reaction().iter())
            .map(|x| x.to_bits()),
    );
    out
}

fn run_roller(threads: usize) -> (Vec<u64>, Vec<u64>, usize) {
    on_threads(threads, || {
        let (mut w, p) = box_with_roller(5);
        let mut most = 0;
        for _ in 0..3000 {
            step(&p, &mut w).unwrap();
            most = most.max(w.mesh_contacts().touching());
        }
        (bits(&w), wall_bits(&w), most)
    })
}

#[test]
fn a_mesh_roller_gives_identical_bits_on_one_and_two_threads() {
    let (a, wa, most) = run_roller(1);
    // The drum must have landed on the spheres for the test to mean anything.
    assert!(most >= 2, "only {most} mesh contacts formed");
    let (b, wb, _) = run_roller(2);
    assert_eq!(a, b);
    assert_eq!(wa, wb);
}

#[test]
fn a_mesh_roller_restarts_from_a_checkpoint_bitwise() {
    let (mut w, p) = box_with_roller(9);
    for _ in 0..2000 {
        step(&p, &mut w).unwrap();
    }
    assert!(
        !w.mesh_contacts().is_empty(),
        "the drum must be near the spheres"
    );
    let bytes = checkpoint::to_bytes(&w).unwrap();
    for _ in 0..1000 {
        step(&p, &mut w).unwrap();
    }
    let mut r = checkpoint::from_bytes(&bytes, "memory").unwrap();
    for _ in 0..1000 {
        step(&p, &mut r).unwrap();
    }
    assert!(
        w.mesh_contacts().touching() > 0,
        "the drum must touch at the end"
    );
    assert_eq!(bits(&w), bits(&r));
    assert_eq!(wall_bits(&w), wall_bits(&r));
    assert_eq!(w.mesh_contacts(), r.mesh_contacts());
    assert_eq!(w.energy(&p), r.energy(&p));
    assert_eq!(w.walls(), r.walls());
}

#[test]
fn a_driven_lid_falling_on_a_sphere_keeps_the_energy_account_closed() {
    // Elastic, frictionless: a sphere (m) on a fixed floor and a plane lid of mass
    // M = 10 m, free vertically, released 1 mm above it under gravity. Bodies, lid
    // kinetic and potential energy, minus the wall work, must stay constant (module
    // docs of `wall::motion`) up to velocity Verlet's own second-order error.
    let mat = Material::new(1.0e8, 0.3, 2500.0).unwrap();
    let mut w = World::new(MaterialTable::new(vec![mat]).unwrap());
    let r = 0.005;
    let m = 2500.0 * 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
    w.add_wall(WallKind::Plane(
        PlaneWall::new(Point3::origin(), Vector3::z(), 0).unwrap(),
    ))
    .unwrap();
    let lid = PlaneWall::new(Point3::new(0.0, 0.0, 2.0 * r + 0.001), -Vector3::z(), 0).unwrap();
    let drive = DrivenMotion::vertical(10.0 * m).unwrap();
    w.add_wall_with(WallKind::Plane(lid), WallMotion::Driven(drive))
        .unwrap();
    w.add_body(BodyBuilder::sphere(r).position(Point3::new(0.0, 0.0, r)))
        .unwrap();
    let model = ContactModel::Linear(LinearSpringDashpot::fixed(1.0e5, 1.0e5).unwrap());
    let g = Vector3::new(0.0, 0.0, -9.81);
    // ω of the lid on the sphere spring ~ √(k/m): Δt = ω⁻¹/50.
    let dt = (m / 1.0e5f64).sqrt() / 50.0;
    let p = Params::new(dt, model)
        .unwrap()
        .with_gravity(g)
        .unwrap()
        .with_skin(0.0005)
        .unwrap();
    step(&p, &mut w).unwrap();
    let e0 = w.energy(&p).total();
    let (mut worst, mut peak_kinetic, mut max_elastic) = (0.0f64, 0.0f64, 0.0f64);
    let steps = (0.03 / dt) as usize;
    for _ in 0..steps {
        step(&p, &mut w).unwrap();
        let e = w.energy(&p);
        worst = worst.max((e.total() - e0).abs());
        peak_kinetic = peak_kinetic.max(e.wall_kinetic);
        max_elastic = max_elastic.max(e.elastic);
    }
    let end = w.energy(&p);
    assert!(max_elastic > 0.0, "the lid must hit the sphere");
    assert_eq!(end.elastic, 0.0, "the lid must have bounced off");
    // In contact, velocity Verlet's energy oscillates by O((ωΔt)²/8) = 5e-5 of the
    // energy exchanged (ωΔt = 1/50 for the sphere, less for the lid).
    assert!(
        worst < 1e-4 * peak_kinetic,
        "energy drift {worst} J vs lid kinetic energy {peak_kinetic} J"
    );
    // After the bounce the books close to round-off of the energies summed (~1e-3 J).
    let after = (end.total() - e0).abs();
    assert!(after < 1e-14, "unbooked energy after the bounce: {after} J");
}

#[test]
fn driven_motions_are_validated_naming_the_field() {
    let msg = |r: dem_core::Result<DrivenMotion>| r.unwrap_err().to_string();
    assert!(msg(DrivenMotion::new(0.0, [false, false, true])).contains("motion.mass"));
    assert!(msg(DrivenMotion::new(f64::NAN, [false, false, true])).contains("motion.mass"));
    assert!(msg(DrivenMotion::new(1.0, [false; 3])).contains("motion.free_axes"));
    let e = DrivenMotion::vertical(1.0)
        .unwrap()
        .with_force(Vector3::new(0.0, f64::INFINITY, 0.0));
    assert!(msg(e).contains("motion.force"));
}

#[test]
fn a_driven_wall_too_light_for_its_springs_is_refused_naming_it() {
    // A 0.1 g lid on a 1e5 N/m spring: 2/√(k/M) = 63 µs. The 1.3 g sphere between two
    // such springs allows 2/√(2k/m) ≈ 0.16 ms (no damping), so a 0.1 ms step is refused
    // by the lid alone.
    let mat = Material::new(1.0e8, 0.3, 2500.0).unwrap();
    let mut w = World::new(MaterialTable::new(vec![mat]).unwrap());
    let r = 0.005;
    w.add_wall(WallKind::Plane(
        PlaneWall::new(Point3::origin(), Vector3::z(), 0).unwrap(),
    ))
    .unwrap();
    let lid = PlaneWall::new(Point3::new(0.0, 0.0, 2.0 * r), -Vector3::z(), 0).unwrap();
    w.add_wall_with(
        WallKind::Plane(lid),
        WallMotion::Driven(DrivenMotion::vertical(1.0e-4).unwrap()),
    )
    .unwrap();
    w.add_body(BodyBuilder::sphere(r).position(Point3::new(0.0, 0.0, r)))
        .unwrap();
    let model = ContactModel::Linear(LinearSpringDashpot::fixed(1.0e5, 1.0e5).unwrap());
    let p = Params::new(1.0e-4, model)
        .unwrap()
        .with_skin(0.001)
        .unwrap();
    let e = step(&p, &mut w).unwrap_err().to_string();
    assert!(e.contains("driven wall 1"), "{e}");
}

#[test]
fn mesh_contacts_follow_their_bodies_through_spatial_sorts_and_are_counted() {
    // Reordering the bodies at every build must carry each (sphere, mesh) candidate to
    // the sphere's new index: every candidate's sphere lies within reach of the mesh,
    // and every touching feature's overlap is the one the mesh reports for it now.
    let (mut w, p) = box_with_roller(5);
    let p = p.with_spatial_sort(1);
    let mut seen = 0;
    for _ in 0..3000 {
        step(&p, &mut w).unwrap();
        let k = w.walls().len() - 1;
        let WallKind::Mesh(mesh) = w.walls().get(k) else {
            panic!("the last wall is the mesh drum");
        };
        for pair in w.mesh_contacts().iter() {
            let i = pair.body();
            let (x, r) = (w.bodies().position(i), w.bodies().radius(i));
            // Within the skin (3e-4 m) plus what the drum and sphere moved since the
            // build (under half the skin each).
            assert!(
                mesh.nearest(&x).1 - r < 6e-4,
                "candidate {i} is far from the mesh"
            );
            for e in pair.entries() {
                // A step ends with the forces at the current positions and pose: the
                // mesh must report the same overlap for the same feature now.
                let now = mesh.contacts(&x, r);
                let c = now.iter().find(|c| c.feature == e.feature);
                assert!(c.is_some_and(|c| c.overlap == e.state.overlap), "body {i}");
                seen += 1;
            }
        }
        let counts: u32 = w.contact_counts().iter().sum();
        let expected = 2 * w.contacts().touching()
            + w.wall_contacts().touching()
            + w.mesh_contacts().touching();
        assert_eq!(counts as usize, expected);
    }
    assert!(seen > 0, "the drum must have touched");
}

#[test]
fn a_checkpoint_written_before_mesh_contacts_and_wall_motions_still_loads() {
    // The state of a plane-only world without the fields this version added (the mesh
    // contact set, the wall motions): it loads with their defaults and continues with
    // the same bits as the world that wrote it.
    let (mut w, p) = jittered_box(27, 4, false);
    for _ in 0..100 {
        step(&p, &mut w).unwrap();
    }
    let bytes = checkpoint::to_json_bytes(&w).unwrap();
    let json_at = bytes
        .iter()
        .enumerate()
        .filter(|(_, b)| **b == b'\n')
        .nth(2)
        .unwrap()
        .0
        + 1;
    let mut state: serde_json::Value = serde_json::from_slice(&bytes[json_at..]).unwrap();
    let world = state.as_object_mut().unwrap();
    assert!(world.remove("mesh_contacts").is_some());
    let walls = world.get_mut("walls").unwrap().as_object_mut().unwrap();
    assert!(walls.remove("motions").is_some());
    let json = serde_json::to_vec(&state).unwrap();
    // FNV-1a 64, as the checkpoint header states it.
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in &json {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    let mut old = format!(
        "dem-core checkpoint 1\nlength {}\nfnv1a64 {h:016x}\n",
        json.len()
    )
    .into_bytes();
    old.extend_from_slice(&json);
    let mut r = checkpoint::from_bytes(&old, "old").unwrap();
    for _ in 0..100 {
        step(&p, &mut w).unwrap();
        step(&p, &mut r).unwrap();
    }
    assert_eq!(bits(&w), bits(&r));
    assert_eq!(w.energy(&p), r.energy(&p));
}
