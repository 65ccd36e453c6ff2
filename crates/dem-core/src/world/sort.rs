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
        let hist = std::mem::take(&mut self.contacts.burgers);
        let ContactList {
            pairs,
            ids,
            table,
            state,
            ..
        } = std::mem::take(&mut self.contacts);
        let hist = burgers_law::remap_history(&pairs, hist, &new_of, false);
        // Entries move with their constant slots; the table itself is unchanged.
        let mut entries: Vec<([u32; 2], u32, ContactState)> = pairs
            .iter()
            .zip(ids)
            .zip(state)
            .map(|((&[i, j], co), mut st)| {
                let (ni, nj) = (new_of[i as usize], new_of[j as usize]);
                if ni < nj {
                    ([ni, nj], co, st)
                } else {
                    st.shear = -st.shear;
                    st.force = -st.force;
                    st.rolling = -st.rolling;
                    ([nj, ni], co, st)
                }
            })
            .collect();
        entries.sort_by_key(|e| e.0);
        self.contacts = ContactList::from_ids(
            entries.iter().map(|e| e.0).collect(),
            entries.iter().map(|e| e.1).collect(),
            table,
            entries.into_iter().map(|e| e.2).collect(),
        );
        self.contacts.burgers = hist;
        let wall_hist = std::mem::take(&mut self.wall_contacts.burgers);
        let ContactList {
            pairs,
            ids,
            table,
            state,
            ..
        } = std::mem::take(&mut self.wall_contacts);
        let wall_hist = burgers_law::remap_history(&pairs, wall_hist, &new_of, true);
        let mut entries: Vec<([u32; 2], u32, ContactState)> = pairs
            .iter()
            .zip(ids)
            .zip(state)
            .map(|((&[i, k], co), st)| ([new_of[i as usize], k], co, st))
            .collect();
        entries.sort_by_key(|e| e.0);
        self.wall_contacts = ContactList::from_ids(
            entries.iter().map(|e| e.0).collect(),
            entries.iter().map(|e| e.1).collect(),
            table,
            entries.into_iter().map(|e| e.2).collect(),
        );
        self.wall_contacts.burgers = wall_hist;
        self.mesh_contacts.remap(&new_of);
    }
}
