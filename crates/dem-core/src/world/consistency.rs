//! The consistency of a decoded [`World`]: a checkpoint whose bytes are intact (its
//! checksum holds) may still hold a state no run could have made, from a hand edit or
//! another tool. Every length and index the engine relies on is checked here before
//! the world is rebuilt ([`World::restore`]) or stepped, so that such a file is refused
//! by name ([`crate::DemError::Checkpoint`]) instead of panicking at the first step.
//!
//! Checked: the material table's size; every per-body array's length, unique ids,
//! materials in the table, positive radius, mass and inertia; both contact lists'
//! lengths, indices, coefficient ids and order; the mesh-wall contact set's bodies,
//! walls (mesh walls only), order and features; the bonds' lengths and bodies; the
//! clumps' arrays, shapes, materials, pebble slots (as many as the shape's pebbles)
//! and owners; the neighbour-list reference. Not checked: values the engine can step
//! without an index going wrong (positions, velocities, histories), which the
//! non-finite guards of a step watch instead.

use super::World;
use crate::body::FREE;
use std::collections::HashSet;

/// `Err(reason)` for the first inconsistency found.
type Check = std::result::Result<(), String>;

fn same_len(what: &str, len: usize, n: usize, of: &str) -> Check {
    if len == n {
        Ok(())
    } else {
        Err(format!("{what} has {len} entries for {n} {of}"))
    }
}

impl World {
    /// Every length and index of the state (module docs).
    pub(crate) fn check_decoded(&self) -> Check {
        let nm = self.materials.len();
        if nm == 0 || self.materials.pairs_len() != nm * nm {
            return Err(format!(
                "the material table holds {nm} materials and {} pairs",
                self.materials.pairs_len()
            ));
        }
        let b = &self.bodies;
        let n = b.id.len();
        for (what, len) in [
            ("bodies.position", b.position.len()),
            ("bodies.velocity", b.velocity.len()),
            ("bodies.angular_velocity", b.angular_velocity.len()),
            ("bodies.force", b.force.len()),
            ("bodies.torque", b.torque.len()),
            ("bodies.radius", b.radius.len()),
            ("bodies.mass", b.mass.len()),
            ("bodies.inertia", b.inertia.len()),
            ("bodies.material", b.material.len()),
            ("bodies.flags", b.flags.len()),
            ("bodies.damping_dissipated", b.damping_dissipated.len()),
        ] {
            same_len(what, len, n, "bodies")?;
        }
        for (what, v) in [("bodies.owner", &b.owner), ("bodies.slot", &b.slot)] {
            if !(v.is_empty() || v.len() == n) {
                return Err(format!("{what} has {} entries for {n} bodies", v.len()));
            }
        }
        let mut seen = HashSet::with_capacity(n);
        for (i, &id) in b.id.iter().enumerate() {
            if !seen.insert(id) {
                return Err(format!("body id {id} appears twice"));
            }
            if b.material[i] as usize >= nm {
                return Err(format!("body {id} has material {} of {nm}", b.material[i]));
            }
            if !(b.radius[i] > 0.0 && b.mass[i] > 0.0 && b.inertia[i] > 0.0) {
                return Err(format!(
                    "body {id} has radius {}, mass {}, inertia {}",
                    b.radius[i], b.mass[i], b.inertia[i]
                ));
            }
        }
        let nw = self.walls.len();
        for (name, list, other, nother) in [
            ("contacts", &self.contacts, "body", n),
            ("wall contacts", &self.wall_contacts, "wall", nw),
        ] {
            let len = list.pairs.len();
            same_len(&format!("{name}.ids"), list.ids.len(), len, "pairs")?;
            same_len(&format!("{name}.state"), list.state.len(), len, "pairs")?;
            if !(list.burgers.is_empty() || list.burgers.len() == len) {
                return Err(format!(
                    "{name}.burgers has {} entries for {len} pairs",
                    list.burgers.len()
                ));
            }
            for (k, &[i, j]) in list.pairs.iter().enumerate() {
                if i as usize >= n || j as usize >= nother {
                    return Err(format!(
                        "{name} pair {k} joins body {i} and {other} {j} of {n} bodies, {nother} {other}s"
                    ));
                }
                if list.ids[k] as usize >= list.table.len() {
                    return Err(format!(
                        "{name} pair {k} has coefficients {} of {}",
                        list.ids[k],
                        list.table.len()
                    ));
                }
            }
            if list.pairs.windows(2).any(|w| w[0] >= w[1]) {
                return Err(format!("{name} are not sorted by pair without repeats"));
            }
        }
        self.mesh_contacts.check_decoded(n, &self.walls)?;
        let bonds = &self.bonds;
        let nb = bonds.ids.len();
        same_len("bonds.bonds", bonds.bonds.len(), nb, "bonds")?;
        same_len("bonds.props", bonds.props.len(), nb, "bonds")?;
        // a checkpoint of a build before the memos holds none (filled at restore)
        if !bonds.memo.is_empty() {
            same_len("bonds.memo", bonds.memo.len(), nb, "bonds")?;
        }
        if let Some(m) = bonds
            .memo
            .iter()
            .find(|m| m.slots.iter().any(|v| !v.is_finite()))
        {
            return Err(format!("a bond memo holds a non-finite number: {m:?}"));
        }
        same_len("bonds.armed", bonds.armed.len(), nb, "bonds")?;
        same_len("bonds.dissipated", bonds.dissipated.len(), nb, "bonds")?;
        for &[i, j] in &bonds.ids {
            if !(seen.contains(&i) && seen.contains(&j)) || i == j {
                return Err(format!(
                    "a bond joins bodies {i} and {j}, not two bodies of the world"
                ));
            }
        }
        if bonds.retired.windows(2).any(|w| w[0].key >= w[1].key) {
            return Err("the retired bonds are not sorted by pair without repeats".into());
        }
        for r in &bonds.retired {
            let [i, j] = r.key;
            if !(seen.contains(&i) && seen.contains(&j)) || i == j {
                return Err(format!(
                    "a retired bond joins bodies {i} and {j}, not two bodies of the world"
                ));
            }
            if bonds.ids.binary_search(&r.key).is_ok() {
                return Err(format!("bodies {i} and {j} have a bond and a retired bond"));
            }
            if !(r.normal.iter().all(|c| c.is_finite()) && (r.normal.norm() - 1.0).abs() < 1e-6) {
                return Err(format!(
                    "the retired bond of bodies {i} and {j} has no unit normal"
                ));
            }
        }
        let c = &self.clumps;
        let nc = c.id.len();
        for (what, len) in [
            ("clumps.shape", c.shape.len()),
            ("clumps.material", c.material.len()),
            ("clumps.position", c.position.len()),
            ("clumps.velocity", c.velocity.len()),
            ("clumps.rotor", c.rotor.len()),
            ("clumps.mass", c.mass.len()),
            ("clumps.force", c.force.len()),
            ("clumps.torque", c.torque.len()),
            ("clumps.damping_dissipated", c.damping_dissipated.len()),
            ("clumps.start", c.start.len()),
        ] {
            same_len(what, len, nc, "clumps")?;
        }
        same_len(
            "clumps.offset",
            c.offset.len(),
            c.member.len(),
            "pebble slots",
        )?;
        for k in 0..nc {
            if c.shape[k] as usize >= c.shapes.len() || c.material[k] as usize >= nm {
                return Err(format!(
                    "clump {} has shape {} of {} and material {} of {nm}",
                    c.id[k],
                    c.shape[k],
                    c.shapes.len(),
                    c.material[k]
                ));
            }
            let end = c.start.get(k + 1).map_or(c.member.len(), |&s| s as usize);
            if c.start[k] as usize > end || end > c.member.len() {
                return Err(format!(
                    "clump {} has pebble slots {}..{end}",
                    c.id[k], c.start[k]
                ));
            }
            let want = c.shapes[c.shape[k] as usize].len();
            if end - c.start[k] as usize != want {
                return Err(format!(
                    "clump {} has {} pebble slots, its shape {} pebbles",
                    c.id[k],
                    end - c.start[k] as usize,
                    want
                ));
            }
        }
        if c.start.first().is_some_and(|&s| s != 0) {
            return Err("the first clump's pebble slots do not start at 0".into());
        }
        if c.member.iter().any(|&m| m as usize >= n) {
            return Err("a clump's pebble is not a body of the world".into());
        }
        let owners_ok = b.owner.iter().all(|&o| o == FREE || (o as usize) < nc);
        if !owners_ok {
            return Err("a body is owned by a clump the world does not hold".into());
        }
        let r = self.verlet.reference.len();
        if !(r == 0 || r == n) {
            return Err(format!(
                "the neighbour-list reference has {r} positions for {n} bodies"
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use crate::clump::{ClumpBuilder, ClumpTemplate};
    use crate::na::{Point3, Vector3};
    use crate::wall::{MeshWall, WallKind};
    use crate::{
        BodyBuilder, ContactModel, LinearSpringDashpot, Material, MaterialTable, Params, World,
        evaluate,
    };

    /// A sphere resting into a triangle-mesh floor (one mesh contact), a free sphere and
    /// a two-pebble clump, evaluated once: a state with every list the checks cover.
    fn world() -> World {
        let m = Material::new(1.0e7, 0.3, 2600.0).unwrap();
        let mut w = World::new(MaterialTable::new(vec![m]).unwrap());
        let floor = MeshWall::new(
            vec![
                Point3::new(-1.0, -1.0, 0.0),
                Point3::new(1.0, -1.0, 0.0),
                Point3::new(0.0, 1.0, 0.0),
            ],
            vec![[0, 1, 2]],
            0,
        )
        .unwrap();
        w.add_wall(WallKind::Mesh(floor)).unwrap();
        w.add_body(BodyBuilder::sphere(0.01).position(Point3::new(0.0, 0.0, 0.0099)))
            .unwrap();
        w.add_body(BodyBuilder::sphere(0.01).position(Point3::new(0.5, 0.5, 0.5)))
            .unwrap();
        let t = ClumpTemplate::from_spheres(
            &[Point3::new(0.0, 0.0, 0.0), Point3::new(0.01, 0.0, 0.0)],
            &[0.008, 0.008],
        )
        .unwrap();
        let shape = w.add_clump_template(&t).unwrap();
        w.add_clump(ClumpBuilder::new(shape).position(Point3::new(0.3, 0.0, 0.3)))
            .unwrap();
        let p = Params::new(
            1.0e-6,
            ContactModel::Linear(LinearSpringDashpot::hooke(1.0).unwrap()),
        )
        .unwrap()
        .with_gravity(Vector3::new(0.0, 0.0, -9.81))
        .unwrap();
        evaluate(&p, &mut w).unwrap();
        assert_eq!(w.mesh_contacts().len(), 1, "the sphere touches the floor");
        w
    }

    /// Each edit is a state no run makes; each is refused by the check that guards it
    /// (before these checks, the mesh ones panicked in `MeshContactSet::index` and the
    /// clump one read pebbles past its shape), and the unedited world passes.
    #[test]
    fn each_inconsistency_is_named() {
        assert_eq!(world().check_decoded(), Ok(()));
        type Edit = fn(&mut World);
        let cases: [(&str, Edit); 5] = [
            ("mesh contact 0 names body 7", |w| {
                w.mesh_contacts.pairs[0].body = 7
            }),
            ("not a mesh wall", |w| w.mesh_contacts.pairs[0].wall = 3),
            ("sorted", |w| {
                let p = w.mesh_contacts.pairs[0].clone();
                w.mesh_contacts.pairs.push(p)
            }),
            ("twice", |w| {
                let e = w.mesh_contacts.pairs[0].entries[0];
                w.mesh_contacts.pairs[0].entries.push(e)
            }),
            ("has 1 pebble slots, its shape 2 pebbles", |w| {
                // the two-pebble clump left with one slot
                w.clumps.member.pop();
                w.clumps.offset.pop();
            }),
        ];
        for (expected, edit) in cases {
            let mut w = world();
            edit(&mut w);
            match w.check_decoded() {
                Err(m) => assert!(m.contains(expected), "{expected}: {m}"),
                Ok(()) => panic!("{expected}: accepted"),
            }
        }
    }
}
