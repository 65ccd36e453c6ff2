//! The critical time step: the per-body bound of the listed contacts and bonds, the driven walls' bound, and the estimate before any contact exists.
//!
//! **Invariant.** The bonds' rows of the bound ([`BondRows`]) checked after a list
//! build are those of the bonds at the last build of the body list: a rebuild of the
//! wall lists alone (the roller moving over a still bed) changes no bond, so it checks
//! the new wall rows against the kept bond rows instead of evaluating every bond again
//! (on a still bonded lattice under the drum that evaluation was a fifth of the cycle).
//! Bonds formed, broken or given new properties since the body list's build enter at
//! its next build, as every change of the bonds between builds does.

use super::{Params, World};
use crate::clump::motion as clump_motion;
use crate::contact::ContactModel;
use crate::contact::burgers_law;
use crate::wall::{Wall, WallKind, WallMotion};
use rayon::prelude::*;

impl World {
    /// The critical step of the listed contacts and what sets it (`None` before the
    /// first step or with no contacts listed). Linear laws: the per-body bound
    /// `2(√(1+ζ²) − ζ)/ω_max`, `ω²_max = max_i Σ_c k_c(1/m̃_i + 1/√(m̃_i m̃_j))` over the
    /// listed contacts (touching or within the skin), `ζ` the largest damping ratio
    /// among them, and for each force-driven wall of mass `M` the step `2/√(Σ_c k_c/M)`
    /// of its listed contacts; Burgers: the same bound with the step stiffness `1/C` of
    /// each contact and no dashpot term ([`crate::contact::burgers_law`]); other laws:
    /// the smallest per-contact step (Rayleigh for Hertz).
    pub fn critical_timestep(&self, params: &Params) -> Option<(f64, String)> {
        self.critical_timestep_with(params, &self.bond_rows_now())
    }

    /// The bonds' rows of the critical-step bound now ([`BondSet::add_bounds`]; empty
    /// without bonds), tagged with the current list build.
    ///
    /// [`BondSet::add_bounds`]: crate::bond::BondSet
    pub(super) fn bond_rows_now(&self) -> BondRows {
        let n = self.bodies.len();
        let mut rows = BondRows {
            builds: Some(self.verlet.builds),
            ..BondRows::default()
        };
        if !self.bonds.is_empty() {
            rows.bound = vec![0.0; n];
            rows.zeta = vec![0.0; n];
            rows.count = vec![0; n];
            self.bonds.add_bounds(
                &self.bodies,
                self.mass_scale,
                self.verlet.builds,
                &mut rows.bound,
                &mut rows.zeta,
                &mut rows.count,
            );
        }
        rows
    }

    /// [`World::critical_timestep`] with the bonds' rows `bonds` (module docs).
    pub(super) fn critical_timestep_with(
        &self,
        params: &Params,
        bonds: &BondRows,
    ) -> Option<(f64, String)> {
        if let ContactModel::Burgers(b) = &params.model {
            return burgers_law::critical_timestep(
                b,
                params.dt,
                &self.bodies,
                self.mass_scale,
                &self.contacts,
                &self.wall_contacts,
                bonds,
                !self.bonds.is_empty(),
            );
        }
        let law = params.model.law();
        let name = law.name();
        let b = &self.bodies;
        if law.constant_stiffness() {
            let n = b.len();
            let (mut bound, mut zeta, mut count) = if self.csr_is_current() {
                self.contact_bounds_gathered()
            } else {
                self.contact_bounds_scattered()
            };
            bonds.add_to(&mut bound, &mut zeta, &mut count);
            clump_motion::gather_bounds(&self.clumps, &mut bound, &mut zeta, &mut count);
            let movable = |i: usize| !(b.flags[i].fixed || b.flags[i].ghost);
            // The smallest step, the first body among equals (the serial scan's choice).
            let best = (0..n)
                .into_par_iter()
                .with_min_len(crate::split::len(crate::split::BODIES))
                .filter(|&i| movable(i) && bound[i] > 0.0)
                .map(|i| {
                    let z = zeta[i];
                    (2.0 / bound[i].sqrt() * ((1.0 + z * z).sqrt() - z), i)
                })
                .reduce_with(|a, c| {
                    if c.0 < a.0 || (c.0 == a.0 && c.1 < a.1) || a.0.is_nan() {
                        c
                    } else {
                        a
                    }
                })
                .filter(|(dt, _)| !dt.is_nan());
            let bodies = best.map(|(dt, i)| {
                (
                    dt,
                    format!(
                        "the {name} {} of body {} ({} listed)",
                        if self.bonds.is_empty() {
                            "contacts"
                        } else {
                            "contacts and bonds"
                        },
                        b.id[i],
                        count[i]
                    ),
                )
            });
            return match self.driven_wall_critical_timestep() {
                Some(w) if bodies.as_ref().is_none_or(|b| w.0 < b.0) => Some(w),
                _ => bodies,
            };
        }
        let mut best: Option<(f64, String)> = None;
        if !bonds.bound.is_empty() {
            let (bound, zeta, count) = (&bonds.bound, &bonds.zeta, &bonds.count);
            for i in (0..bound.len()).filter(|&i| bound[i] > 0.0) {
                let z = zeta[i];
                let dt = 2.0 / bound[i].sqrt() * ((1.0 + z * z).sqrt() - z);
                if best.as_ref().is_none_or(|b| dt < b.0) {
                    best = Some((dt, format!("the bonds of body {} ({})", b.id[i], count[i])));
                }
            }
        }
        for (list, wall) in [(&self.contacts, false), (&self.wall_contacts, true)] {
            let Some((k, c)) = list
                .coeffs()
                .enumerate()
                .min_by(|a, b| a.1.critical_dt.total_cmp(&b.1.critical_dt))
            else {
                continue;
            };
            if best.as_ref().is_none_or(|b| c.critical_dt < b.0) {
                let [i, j] = list.pairs[k];
                let what = if wall {
                    format!("{name} contact of body {} with wall {j}", b.id[i as usize])
                } else {
                    format!(
                        "{name} contact of bodies {} and {}",
                        b.id[i as usize], b.id[j as usize]
                    )
                };
                best = Some((c.critical_dt, what));
            }
        }
        for (k, p) in self.mesh_contacts.iter().enumerate() {
            let c = p.coefficients();
            if best.as_ref().is_none_or(|b| c.critical_dt < b.0) {
                let what = format!(
                    "{name} contact of body {} with mesh wall {} (candidate {k})",
                    b.id[p.body()],
                    p.wall()
                );
                best = Some((c.critical_dt, what));
            }
        }
        best
    }

    /// The smallest critical step of the force-driven walls' free motion under linear
    /// contacts: `2/√(Σ_c k_c/M)` over the wall's listed contacts (its bodies held still:
    /// the wall on its springs), `None` without driven walls or contacts.
    pub(super) fn driven_wall_critical_timestep(&self) -> Option<(f64, String)> {
        if !self.walls.any_driven() {
            return None;
        }
        let mut stiffness = vec![0.0f64; self.walls.len()];
        // Rotational stiffness of a free spin: `Σ_c k_t R²`, the tangential springs at
        // the mantle's lever arm.
        let mut turning = vec![0.0f64; self.walls.len()];
        for (c, &[_, k]) in self.wall_contacts.coeffs().zip(&self.wall_contacts.pairs) {
            stiffness[k as usize] += c.kn;
            if let WallKind::Cylinder(drum) = &self.walls.walls[k as usize] {
                turning[k as usize] += c.kt * drum.radius() * drum.radius();
            }
        }
        for p in self.mesh_contacts.iter() {
            stiffness[p.wall()] += p.coefficients().kn * p.entries().len().max(1) as f64;
        }
        let mut best: Option<(f64, String)> = None;
        for (k, m) in self.walls.motions.iter().enumerate() {
            if let WallMotion::Driven(d) = m
                && stiffness[k] > 0.0
            {
                let dt = 2.0 / (stiffness[k] / d.mass()).sqrt();
                if best.as_ref().is_none_or(|b| dt < b.0) {
                    best = Some((
                        dt,
                        format!("the contacts of driven wall {k} (mass {:e} kg)", d.mass()),
                    ));
                }
            }
            if let WallMotion::Driven(d) = m
                && let Some(inertia) = d.spin_inertia()
                && turning[k] > 0.0
            {
                let dt = 2.0 / (turning[k] / inertia).sqrt();
                if best.as_ref().is_none_or(|b| dt < b.0) {
                    best = Some((
                        dt,
                        format!("the free spin of driven wall {k} (inertia {inertia} kg m²)"),
                    ));
                }
            }
        }
        best
    }

    /// Whether the per-body contact index matches the lists (it is rebuilt with them;
    /// a world just loaded has none yet).
    pub(super) fn csr_is_current(&self) -> bool {
        let (n, c) = (self.bodies.len(), &self.csr);
        c.start.len() == n + 1
            && c.entries.len() == 2 * self.contacts.len()
            && c.wall_start.len() == n + 1
            && c.wall_start[n] as usize == self.wall_contacts.len()
            && (self.mesh_contacts.is_empty() || self.mesh_contacts.start.len() == n + 1)
    }

    /// The contact rows of the linear bound (per body: `Σ k_c/m̃_i + k_c/√(m̃_i m̃_j)`
    /// over its listed body contacts in list order, then its wall contacts, then its
    /// mesh candidates), the largest damping ratio and the count, in parallel over the
    /// bodies through the per-body index: each body adds its terms in the order of
    /// [`World::contact_bounds_scattered`], so both give the same bits. A pair's terms
    /// are evaluated once, before the per-body sums (on the settled 20,000-sphere PA
    /// 0/16 bed, 56,000 listed pairs: 4.9 ms per build on one thread when each body
    /// evaluated its own, 2.1 ms so).
    pub(super) fn contact_bounds_gathered(&self) -> (Vec<f64>, Vec<f64>, Vec<u32>) {
        let (b, s, csr) = (&self.bodies, self.mass_scale, &self.csr);
        let (cs, ws, ms) = (&self.contacts, &self.wall_contacts, &self.mesh_contacts);
        let movable = |i: usize| !(b.flags[i].fixed || b.flags[i].ghost);
        let n = b.len();
        let mut bound = vec![0.0f64; n];
        let mut zeta = vec![0.0f64; n];
        let mut count = vec![0u32; n];
        // Each pair's terms once, in parallel over the pairs in list order: what it adds
        // to the bound of its first and of its second body, and its damping ratio. The
        // per-body sums below then add them in contact order, bit for bit the sums of
        // the same expressions evaluated per entry (twice per pair, each with its
        // divisions and square roots, and the masses and constants gathered twice).
        let terms: Vec<[f64; 3]> = cs
            .pairs
            .par_iter()
            .with_min_len(crate::split::len(crate::split::CONTACTS))
            .enumerate()
            .map(|(k, &[i, j])| {
                let c = cs.coefficients(k);
                let (i, j) = (i as usize, j as usize);
                let (mi, mj) = (s * b.mass[i], s * b.mass[j]);
                let (z, cross) = pair_terms(c, (mi, movable(i)), (mj, movable(j)));
                [
                    c.kn / mi + if movable(j) { cross } else { 0.0 },
                    c.kn / mj + if movable(i) { cross } else { 0.0 },
                    z,
                ]
            })
            .collect();
        for_each_row(
            &mut bound,
            &mut zeta,
            &mut count,
            |a, bound, zeta, count| {
                for &e in &csr.entries[csr.start[a] as usize..csr.start[a + 1] as usize] {
                    let t = &terms[(e >> 1) as usize];
                    *bound += t[(e & 1) as usize];
                    *zeta = f64::max(*zeta, t[2]);
                    *count += 1;
                }
                let ma = s * b.mass[a];
                for k in csr.wall_start[a] as usize..csr.wall_start[a + 1] as usize {
                    let c = ws.coefficients(k);
                    *bound += c.kn / ma;
                    *zeta = f64::max(*zeta, c.gn / (2.0 * (c.kn * ma).sqrt()));
                    *count += 1;
                }
                if !ms.is_empty() {
                    for (c, features) in ms.limits_of(a) {
                        *bound += c.kn / ma * features.max(1) as f64;
                        *zeta = f64::max(*zeta, c.gn / (2.0 * (c.kn * ma).sqrt()));
                        *count += features.max(1) as u32;
                    }
                }
            },
        );
        (bound, zeta, count)
    }

    /// [`World::contact_bounds_gathered`] by a serial scatter over the lists, for a
    /// world whose per-body index is not built yet.
    pub(super) fn contact_bounds_scattered(&self) -> (Vec<f64>, Vec<f64>, Vec<u32>) {
        let (b, s) = (&self.bodies, self.mass_scale);
        let n = b.len();
        let mut bound = vec![0.0f64; n];
        let mut zeta = vec![0.0f64; n];
        let mut count = vec![0u32; n];
        let movable = |i: usize| !(b.flags[i].fixed || b.flags[i].ghost);
        for (c, &[i, j]) in self.contacts.coeffs().zip(&self.contacts.pairs) {
            let (i, j) = (i as usize, j as usize);
            let (mi, mj) = (s * b.mass[i], s * b.mass[j]);
            let (z, cross) = pair_terms(c, (mi, movable(i)), (mj, movable(j)));
            for (a, ma, other) in [(i, mi, movable(j)), (j, mj, movable(i))] {
                bound[a] += c.kn / ma + if other { cross } else { 0.0 };
                zeta[a] = zeta[a].max(z);
                count[a] += 1;
            }
        }
        for (c, &[i, _]) in self.wall_contacts.coeffs().zip(&self.wall_contacts.pairs) {
            let i = i as usize;
            let mi = s * b.mass[i];
            bound[i] += c.kn / mi;
            zeta[i] = zeta[i].max(c.gn / (2.0 * (c.kn * mi).sqrt()));
            count[i] += 1;
        }
        // A mesh candidate stiffens its sphere once per touching feature (once at
        // least: it may touch by the next evaluation).
        for (i, c, features) in self.mesh_contacts.limits() {
            let mi = s * b.mass[i];
            bound[i] += c.kn / mi * features.max(1) as f64;
            zeta[i] = zeta[i].max(c.gn / (2.0 * (c.kn * mi).sqrt()));
            count[i] += features.max(1) as u32;
        }
        (bound, zeta, count)
    }

    /// An estimate of the critical step before any contact exists: every body against
    /// a copy of itself and against every wall, s (`∞` without bodies).
    pub fn estimate_critical_timestep(&self, params: &Params) -> f64 {
        let law = params.model.law();
        let mut dt = f64::INFINITY;
        for i in 0..self.bodies.len() {
            dt = dt.min(
                law.coefficients(&self.pair_properties(i, Some(i)))
                    .critical_dt,
            );
            for w in &self.walls.walls {
                let mut p = self.pair_properties(i, None);
                p.pair = *self.materials.pair(self.bodies.material(i), w.material());
                dt = dt.min(law.coefficients(&p).critical_dt);
            }
        }
        dt
    }
}

/// The bonds' rows of the critical-step bound ([`World::critical_timestep`]): per body,
/// the `ω²` row sum of its intact bonds (1/s²), their largest damping ratio and their
/// count, at list build `builds` (module docs; all empty without bonds).
#[derive(Debug, Clone, Default)]
pub(crate) struct BondRows {
    /// The list build the rows were taken at (`None`: never).
    pub builds: Option<u64>,
    /// Row sums, 1/s².
    pub bound: Vec<f64>,
    /// Largest damping ratio.
    pub zeta: Vec<f64>,
    /// Bonds per body.
    pub count: Vec<u32>,
}

impl BondRows {
    /// Adds the rows to a bound of the same bodies (nothing when empty).
    pub(crate) fn add_to(&self, bound: &mut [f64], zeta: &mut [f64], count: &mut [u32]) {
        if self.bound.len() != bound.len() {
            return;
        }
        for_each_row(bound, zeta, count, |i, b, z, c| {
            *b += self.bound[i];
            *z = z.max(self.zeta[i]);
            *c += self.count[i];
        });
    }
}

/// Runs `f(body, row, damping ratio, count)` on every body's row of a critical-step
/// bound, in parallel over the bodies; each row alone, so its bits do not depend on
/// the split.
pub(crate) fn for_each_row(
    bound: &mut [f64],
    zeta: &mut [f64],
    count: &mut [u32],
    f: impl Fn(usize, &mut f64, &mut f64, &mut u32) + Sync + Send,
) {
    bound
        .par_iter_mut()
        .zip(zeta.par_iter_mut())
        .zip(count.par_iter_mut())
        .with_min_len(crate::split::len(crate::split::BODIES))
        .enumerate()
        .for_each(|(i, ((b, z), c))| f(i, b, z, c));
}

/// The damping ratio `γ_n/(2√(k_n m_eff))` of a body contact and its cross term
/// `k_n/√(m̃_i m̃_j)`, from the scaled masses and whether each body moves (`m_eff` is the
/// moving body's mass when the other is held, else the reduced mass).
#[inline]
fn pair_terms(
    c: &crate::contact::Coefficients,
    (mi, move_i): (f64, bool),
    (mj, move_j): (f64, bool),
) -> (f64, f64) {
    let m_eff = match (move_i, move_j) {
        (true, false) => mi,
        (false, true) => mj,
        _ => mi * mj / (mi + mj),
    };
    (
        c.gn / (2.0 * (c.kn * m_eff).sqrt()),
        c.kn / (mi * mj).sqrt(),
    )
}
