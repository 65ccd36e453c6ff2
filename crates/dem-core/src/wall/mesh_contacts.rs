//! The contacts of spheres with triangle-mesh walls in the engine: one tangential
//! history per (sphere, wall, feature).
//!
//! A mesh may touch a sphere at several features at once (two faces of a valley) and
//! the features a sphere touches change while it moves (from a face onto an edge and
//! the next face). The set therefore holds, per listed (sphere, mesh) **candidate**
//! (found at each contact-list rebuild from the mesh's bounding box loosened by the
//! sphere radius and the skin, then its nearest-point distance, as the plane and drum
//! pairs are), a small sorted set of [`MeshEntry`]: a feature, its [`ContactState`] and
//! its last normal. Every step, for every candidate, [`crate::wall::MeshWall::contacts_into`]
//! gives the features touched now, in increasing feature order, and
//!
//! 1. a feature already in the set continues its history;
//! 2. a new feature takes over the history of a feature that is no longer reported,
//!    when the two share a vertex (the contact passed from a face to its edge or to the
//!    next face: the same contact, moved) and their normals lie within 90° of each
//!    other; among several, the one with the closest normal (largest `n̂_old·n̂_new`,
//!    then the lowest feature). Otherwise it starts fresh;
//! 3. a feature no longer reported and not taken over closes its energy books as a
//!    contact that opens (its last force acts for half the step, its stored energy is
//!    released; `release` of [`crate::contact`]) and is dropped; its dissipation and wall
//!    work stay booked on the candidate.
//!
//! Each entry then goes through the shared kernel with the same law as a plane contact
//! (wall radius and mass infinite, `R* = R_i`, `m* = m_i`), normal `n̂` from the sphere
//! to the mesh, lever `a_i = R_i − δ`, and the mesh's surface velocity at the contact
//! point as the wall velocity. The candidate's force and torque on its sphere are the
//! sums over its entries in feature order; a sphere sums its candidates in list order
//! (sorted by sphere, then wall): the result is the same with any number of threads.
//!
//! Plane and drum contacts never enter this set, so a scene without meshes does no
//! work here (the engine tests for an empty set once per step).

use super::WallKind;
use super::mesh::MeshFeature;
use crate::contact::{
    Coefficients, ContactForce, ContactLaw, ContactState, Kinematics, release, respond,
};
use crate::periodic::WallImages;
use nalgebra::{Point3, Vector3};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Candidates per parallel work item (fixed: results never depend on the split).
const CHUNK: usize = crate::split::MESH;

/// One touching feature of a (sphere, mesh) candidate.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MeshEntry {
    /// The feature touched.
    pub feature: MeshFeature,
    /// Its history and last force (force on the sphere, N).
    pub state: ContactState,
    /// Unit normal from the sphere's centre towards the mesh at the last evaluation.
    pub normal: Vector3<f64>,
}

/// One (sphere, mesh) candidate: its constants, its touching features, and the books
/// of the features it has closed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MeshPair {
    pub(crate) body: u32,
    pub(crate) wall: u32,
    coeff: Coefficients,
    pub(crate) entries: Vec<MeshEntry>,
    retired_dissipated: f64,
    retired_wall_work: f64,
}

impl MeshPair {
    /// Storage index of the sphere.
    pub fn body(&self) -> usize {
        self.body as usize
    }
    /// Index of the mesh wall.
    pub fn wall(&self) -> usize {
        self.wall as usize
    }
    /// Constants of the pair (the same for all its features).
    pub fn coefficients(&self) -> &Coefficients {
        &self.coeff
    }
    /// The touching features, in increasing feature order.
    pub fn entries(&self) -> &[MeshEntry] {
        &self.entries
    }
    /// Dissipated (J) and wall work (J) of features closed so far.
    pub fn retired(&self) -> (f64, f64) {
        (self.retired_dissipated, self.retired_wall_work)
    }
}

/// All (sphere, mesh) candidates of a world with their per-feature histories, sorted by
/// sphere then wall (module docs).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct MeshContactSet {
    pub(crate) pairs: Vec<MeshPair>,
    /// Force and torque of each candidate on its sphere this step; not saved.
    #[serde(skip)]
    pub(crate) out: Vec<ContactForce>,
    /// Candidates of body `i` are `start[i]..start[i + 1]`; not saved.
    #[serde(skip)]
    pub(crate) start: Vec<u32>,
}

impl MeshContactSet {
    /// Number of listed candidates.
    pub fn len(&self) -> usize {
        self.pairs.len()
    }
    /// Whether no candidate is listed.
    pub fn is_empty(&self) -> bool {
        self.pairs.is_empty()
    }
    /// Candidate `k`.
    pub fn pair(&self, k: usize) -> &MeshPair {
        &self.pairs[k]
    }
    /// All candidates, in list order.
    pub fn iter(&self) -> impl Iterator<Item = &MeshPair> {
        self.pairs.iter()
    }
    /// Number of touching (sphere, feature) contacts.
    pub fn touching(&self) -> usize {
        self.pairs.iter().map(|p| p.entries.len()).sum()
    }

    /// Merges the fresh sorted candidate list `pairs` (`[body, wall]`) into `old`:
    /// kept candidates keep their features (constants recomputed when `recompute`),
    /// new ones get constants from `make`; a dropped candidate that still touches stays
    /// listed until the force loop has seen it apart; the others retire their books
    /// (returned: dissipated, wall work, J).
    pub(crate) fn merge(
        old: MeshContactSet,
        pairs: Vec<[u32; 2]>,
        recompute: bool,
        make: impl Fn([u32; 2]) -> Coefficients,
    ) -> (MeshContactSet, f64, f64) {
        let (mut dissipated, mut work) = (0.0, 0.0);
        let mut next: Vec<MeshPair> = Vec::with_capacity(pairs.len());
        let mut old = old.pairs.into_iter().peekable();
        let mut retire = |p: MeshPair, next: &mut Vec<MeshPair>| {
            if p.entries.is_empty() {
                dissipated += p.retired_dissipated;
                work += p.retired_wall_work;
            } else {
                next.push(p);
            }
        };
        for &[i, k] in &pairs {
            while let Some(p) = old.next_if(|p| [p.body, p.wall] < [i, k]) {
                retire(p, &mut next);
            }
            match old.next_if(|p| [p.body, p.wall] == [i, k]) {
                Some(mut p) => {
                    if recompute {
                        p.coeff = make([i, k]);
                    }
                    next.push(p);
                }
                None => next.push(MeshPair {
                    body: i,
                    wall: k,
                    coeff: make([i, k]),
                    entries: Vec::new(),
                    retired_dissipated: 0.0,
                    retired_wall_work: 0.0,
                }),
            }
        }
        for p in old {
            retire(p, &mut next);
        }
        (
            MeshContactSet {
                pairs: next,
                out: Vec::new(),
                start: Vec::new(),
            },
            dissipated,
            work,
        )
    }

    /// Rebuilds the per-body index and the force buffer for `n` bodies.
    /// The consistency of a decoded set ([`crate::World`]'s checkpoint check): every
    /// candidate joins a body of the `n` and a mesh wall of `walls`, sorted by
    /// `(body, wall)` without repeats, with at most one entry per feature.
    pub(crate) fn check_decoded(&self, n: usize, walls: &super::WallSet) -> Result<(), String> {
        for (k, p) in self.pairs.iter().enumerate() {
            let (i, w) = (p.body as usize, p.wall as usize);
            if i >= n {
                return Err(format!("mesh contact {k} names body {i} of {n} bodies"));
            }
            if !matches!(walls.try_get(w), Ok(super::WallKind::Mesh(_))) {
                return Err(format!(
                    "mesh contact {k} names wall {w}, not a mesh wall of the {} walls",
                    walls.len()
                ));
            }
            for (a, e) in p.entries.iter().enumerate() {
                if p.entries[..a].iter().any(|f| f.feature == e.feature) {
                    return Err(format!(
                        "mesh contact {k} holds feature {:?} twice",
                        e.feature
                    ));
                }
            }
        }
        if self
            .pairs
            .windows(2)
            .any(|w| [w[0].body, w[0].wall] >= [w[1].body, w[1].wall])
        {
            return Err("mesh contacts are not sorted by (body, wall) without repeats".into());
        }
        Ok(())
    }

    pub(crate) fn index(&mut self, n: usize) {
        let mut start = vec![0u32; n + 1];
        for p in &self.pairs {
            start[p.body as usize + 1] += 1;
        }
        for k in 0..n {
            start[k + 1] += start[k];
        }
        self.start = start;
        self.out = vec![ContactForce::default(); self.pairs.len()];
    }

    /// Renames bodies after a spatial sort (`new_of[old] = new`), keeping every history
    /// (a wall contact's vectors do not depend on the body order), and re-sorts.
    pub(crate) fn remap(&mut self, new_of: &[u32]) {
        for p in &mut self.pairs {
            p.body = new_of[p.body as usize];
        }
        self.pairs.sort_by_key(|p| [p.body, p.wall]);
    }

    /// Drops the candidates of wall `k`, closing their books (returned: dissipated,
    /// including the stored energy they release, and wall work, J); with `renumber`
    /// (wall `k` is removed) the walls after `k` move down by one.
    pub(crate) fn drop_wall(&mut self, k: usize, renumber: bool) -> (f64, f64) {
        let (mut d, mut w) = (0.0, 0.0);
        self.pairs.retain(|p| {
            if p.wall as usize != k {
                return true;
            }
            d += p.retired_dissipated;
            w += p.retired_wall_work;
            for x in &p.entries {
                d += x.state.dissipated + x.state.elastic;
                w += x.state.wall_work;
            }
            false
        });
        if renumber {
            for p in &mut self.pairs {
                if p.wall as usize > k {
                    p.wall -= 1;
                }
            }
        }
        (d, w)
    }

    /// `(dissipated, wall work, elastic)` of every entry and closed feature, J.
    pub(crate) fn books(&self) -> (f64, f64, f64) {
        let (mut d, mut w, mut e) = (0.0, 0.0, 0.0);
        for p in &self.pairs {
            d += p.retired_dissipated;
            w += p.retired_wall_work;
            for x in &p.entries {
                d += x.state.dissipated;
                w += x.state.wall_work;
                e += x.state.elastic;
            }
        }
        (d, w, e)
    }

    /// Adds each sphere's touching mesh contacts to `counts` (storage order).
    pub(crate) fn count_into(&self, counts: &mut [u32]) {
        for p in &self.pairs {
            counts[p.body as usize] += p.entries.len() as u32;
        }
    }

    /// Touching mesh contacts of body `i` (needs [`MeshContactSet::index`]).
    #[inline]
    pub(crate) fn count_of(&self, i: usize) -> usize {
        let (a, e) = (self.start[i] as usize, self.start[i + 1] as usize);
        self.pairs[a..e].iter().map(|p| p.entries.len()).sum()
    }

    /// Adds the force and torque of body `i`'s candidates, in list order.
    #[inline(always)]
    pub(crate) fn add_to(&self, i: usize, f: &mut Vector3<f64>, t: &mut Vector3<f64>) {
        let (a, e) = (self.start[i] as usize, self.start[i + 1] as usize);
        for c in &self.out[a..e] {
            *f += c.force;
            *t += c.torque_i;
        }
    }

    /// Adds the reaction on each wall (minus the forces on the spheres), list order.
    pub(crate) fn reactions_into(&self, r: &mut [Vector3<f64>]) {
        for (p, o) in self.pairs.iter().zip(&self.out) {
            r[p.wall as usize] -= o.force;
        }
    }

    /// The critical-step data of body `i`'s candidates: `(constants, touching
    /// features)` each, in list order.
    pub(crate) fn limits_of(&self, i: usize) -> impl Iterator<Item = (&Coefficients, usize)> {
        let (a, e) = (self.start[i] as usize, self.start[i + 1] as usize);
        self.pairs[a..e].iter().map(|p| (&p.coeff, p.entries.len()))
    }

    /// The critical-step data of every candidate: `(body, constants, touching
    /// features)` each, in list order.
    pub(crate) fn limits(&self) -> impl Iterator<Item = (usize, &Coefficients, usize)> {
        self.pairs
            .iter()
            .map(|p| (p.body as usize, &p.coeff, p.entries.len()))
    }

    /// Computes the contacts of every candidate this step (module docs), in parallel
    /// over candidates.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn forces<L: ContactLaw>(
        &mut self,
        law: &L,
        walls: &[WallKind],
        images: &WallImages,
        pos: &[Vector3<f64>],
        vel: &[Vector3<f64>],
        omega: &[Vector3<f64>],
        rad: &[f64],
        dt: f64,
    ) {
        let per_item = crate::split::len(CHUNK);
        self.pairs
            .par_chunks_mut(per_item)
            .zip(self.out.par_chunks_mut(per_item))
            .for_each_init(Vec::new, |buf, (pairs, outs)| {
                for (p, o) in pairs.iter_mut().zip(outs.iter_mut()) {
                    pair_forces(law, p, o, walls, images, pos, vel, omega, rad, dt, buf);
                }
            });
    }
}

/// One candidate's step: match the reported features to the stored ones, close the
/// vanished, respond for the touching, sum (module docs).
#[allow(clippy::too_many_arguments)]
#[inline]
fn pair_forces<L: ContactLaw>(
    law: &L,
    p: &mut MeshPair,
    o: &mut ContactForce,
    walls: &[WallKind],
    images: &WallImages,
    pos: &[Vector3<f64>],
    vel: &[Vector3<f64>],
    omega: &[Vector3<f64>],
    rad: &[f64],
    dt: f64,
    buf: &mut Vec<super::MeshContact>,
) {
    *o = ContactForce::default();
    let WallKind::Mesh(mesh) = &walls[p.wall as usize] else {
        return;
    };
    let i = p.body as usize;
    let (x, v, w, r) = (
        images.of(&pos[i], p.wall as usize),
        vel[i],
        omega[i],
        rad[i],
    );
    mesh.contacts_into(&Point3::from(x), r, buf);
    if buf.is_empty() && p.entries.is_empty() {
        return;
    }
    let old = std::mem::take(&mut p.entries);
    let mut used = vec![false; old.len()];
    // Rule 1: same feature (both lists sorted by feature).
    let mut src: Vec<Option<usize>> = Vec::with_capacity(buf.len());
    let mut j = 0;
    for c in buf.iter() {
        while j < old.len() && old[j].feature < c.feature {
            j += 1;
        }
        if j < old.len() && old[j].feature == c.feature {
            src.push(Some(j));
            used[j] = true;
        } else {
            src.push(None);
        }
    }
    // Rule 2: a new feature takes over the history of an adjacent vanished one.
    for (c, s) in buf.iter().zip(src.iter_mut()) {
        if s.is_some() {
            continue;
        }
        let n_new = -c.normal;
        let mut best: Option<(usize, f64)> = None;
        for (k, e) in old.iter().enumerate() {
            if used[k] || !mesh.adjacent(e.feature, c.feature) {
                continue;
            }
            let dot = e.normal.dot(&n_new);
            if dot > 0.0 && best.is_none_or(|(_, b)| dot > b) {
                best = Some((k, dot));
            }
        }
        if let Some((k, _)) = best {
            *s = Some(k);
            used[k] = true;
        }
    }
    // Rule 3: the vanished close their books.
    for (k, e) in old.iter().enumerate() {
        if used[k] {
            continue;
        }
        let mut s = e.state;
        if s.overlap > 0.0 {
            let n = e.normal;
            let y = Point3::from(x + n * (r - s.overlap));
            let v_wall = mesh.surface_velocity(&y);
            let v_c = v_wall - (v + w.cross(&n) * r);
            s.wall_work += 0.5 * dt * s.force.dot(&v_wall);
            release(&mut s, &mut ContactForce::default(), &v_c, &w, dt);
        }
        p.retired_dissipated += s.dissipated;
        p.retired_wall_work += s.wall_work;
    }
    // The touching features, through the shared kernel.
    let mut entries = Vec::with_capacity(buf.len());
    for (c, s) in buf.iter().zip(src) {
        let mut st = s.map_or_else(ContactState::default, |k| old[k].state);
        let n = -c.normal;
        let a_i = r - c.overlap;
        let kin = Kinematics {
            n,
            overlap: c.overlap,
            a_i,
            a_j: 0.0,
            v_c: c.velocity - (v + w.cross(&n) * a_i),
            w_rel: w,
        };
        let f_prev = st.force;
        let mut f = ContactForce::default();
        respond(law, &p.coeff, &mut st, &mut f, &kin, dt);
        st.wall_work += 0.5 * dt * (f_prev + st.force).dot(&c.velocity);
        o.force += f.force;
        o.torque_i += f.torque_i;
        entries.push(MeshEntry {
            feature: c.feature,
            state: st,
            normal: n,
        });
    }
    p.entries = entries;
}
