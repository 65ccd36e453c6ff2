//! The consistency of a decoded [`World`]: a checkpoint whose bytes are intact (its
//! checksum holds) may still hold a state no run could have made, from a hand edit or
//! another tool. Every length and index the engine relies on is checked here before
//! the world is rebuilt ([`World::restore`]) or stepped, so that such a file is refused
//! by name ([`crate::DemError::Checkpoint`]) instead of panicking at the first step.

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
        let bonds = &self.bonds;
        let nb = bonds.ids.len();
        same_len("bonds.bonds", bonds.bonds.len(), nb, "bonds")?;
        same_len("bonds.props", bonds.props.len(), nb, "bonds")?;
        same_len("bonds.armed", bonds.armed.len(), nb, "bonds")?;
        same_len("bonds.dissipated", bonds.dissipated.len(), nb, "bonds")?;
        for &[i, j] in &bonds.ids {
            if !(seen.contains(&i) && seen.contains(&j)) || i == j {
                return Err(format!(
                    "a bond joins bodies {i} and {j}, not two bodies of the world"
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
