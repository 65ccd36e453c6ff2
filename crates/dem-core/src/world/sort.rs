//! Spatial sort: bodies permuted into cell order so neighbours sit close in memory, every history remapped.

use super::World;
use crate::contact::burgers_law::{self};
use crate::contact::{ContactList, ContactState};
use nalgebra::Vector3;

impl World {
    /// Permutes the bodies into the raster order of a grid of cell `2R_min + skin`
    /// (ties by global id) and remaps both contact lists, keeping every history: a pair
    /// whose order flips has its vectors expressed for the other body. In a periodic
    /// domain the positions were wrapped just before (in `rebuild`), so the cells cover
    /// the box, and a flipped pair's minimum image is the exact negative of the old one.
    pub(super) fn spatial_sort(&mut self, skin: f64) {
        let b = &mut self.bodies;
        let n = b.len();
        if n < 2 {
            return;
        }
        let r_min = b.radius.iter().copied().fold(f64::INFINITY, f64::min);
        let cell = 2.0 * r_min + skin;
        let lo = b
            .position
            .iter()
            .fold(Vector3::repeat(f64::INFINITY), |a, p| a.inf(p));
        let key = |p: &Vector3<f64>| -> [u64; 3] {
            let c = (p - lo) / cell;
            [c.z as u64, c.y as u64, c.x as u64]
        };
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by_key(|&i| (key(&b.position[i]), b.id[i]));
        let mut new_of = vec![0u32; n];
        for (new, &old) in order.iter().enumerate() {
            new_of[old] = new as u32;
        }
        fn permute<T: Copy>(v: &mut Vec<T>, order: &[usize]) {
            let out: Vec<T> = order.iter().map(|&i| v[i]).collect();
            *v = out;
        }
        permute(&mut b.id, &order);
        permute(&mut b.position, &order);
        permute(&mut b.velocity, &order);
        permute(&mut b.angular_velocity, &order);
        permute(&mut b.force, &order);
        permute(&mut b.torque, &order);
        permute(&mut b.radius, &order);
        permute(&mut b.mass, &order);
        permute(&mut b.inertia, &order);
        permute(&mut b.material, &order);
        permute(&mut b.flags, &order);
        permute(&mut b.damping_dissipated, &order);
        permute(&mut b.owner, &order);
        permute(&mut b.slot, &order);
        b.reindex();
        self.clumps.remap(&new_of);
        if self.verlet.reference.len() == n {
            permute(&mut self.verlet.reference, &order);
        }
        self.contacts = remapped(std::mem::take(&mut self.contacts), &new_of, false);
        self.wall_contacts = remapped(std::mem::take(&mut self.wall_contacts), &new_of, true);
        self.mesh_contacts.remap(&new_of);
    }
}

/// `list` with its bodies renumbered by `new_of` and its entries re-sorted, each keeping
/// its constants' slot (the table is unchanged), history and Burgers history. A body
/// pair whose order flips has its vectors expressed for the other body; a wall list
/// (`wall`) only renumbers its bodies.
fn remapped(list: ContactList, new_of: &[u32], wall: bool) -> ContactList {
    let ContactList {
        pairs,
        ids,
        table,
        state,
        burgers,
        ..
    } = list;
    let burgers = burgers_law::remap_history(&pairs, burgers, new_of, wall);
    let mut entries: Vec<([u32; 2], u32, ContactState)> = pairs
        .iter()
        .zip(ids)
        .zip(state)
        .map(|((&[i, j], slot), mut st)| {
            let ni = new_of[i as usize];
            if wall {
                return ([ni, j], slot, st);
            }
            let nj = new_of[j as usize];
            if ni < nj {
                ([ni, nj], slot, st)
            } else {
                st.shear = -st.shear;
                st.force = -st.force;
                st.rolling = -st.rolling;
                ([nj, ni], slot, st)
            }
        })
        .collect();
    entries.sort_by_key(|e| e.0);
    let mut out = ContactList::from_ids(
        entries.iter().map(|e| e.0).collect(),
        entries.iter().map(|e| e.1).collect(),
        table,
        entries.into_iter().map(|e| e.2).collect(),
    );
    out.burgers = burgers;
    out
}
