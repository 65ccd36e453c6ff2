//! The per-cycle bond update: the temperature at each bond's contact point, then the
//! mortar law at `(T, n_c)`, written into the dem-core bond (the design card: "the
//! coupling crate samples the moving heat field at each bond contact and the DEM
//! updates bond stiffness, strength, friction and radius every cycle").
//!
//! For a bond between stones `i` and `j` at time `t` ([`dem_core::bond::BondQuery`],
//! stone-level quantities):
//!
//! - `T = T(x_c, t)`, the case's [`crate::TemperatureField`] at the contact point;
//! - `n_c = ½(n_i + n_j)`, the mean coordination of the two stones (the law takes a
//!   real `n_c`; eq. (8)'s `γ_nc` and eq. (12)'s `ε` are the stones');
//! - `E* = max(E*(T), E_floor)` (eq. 2 and [`crate::scene::MortarScene::modulus_floor`]);
//! - normal and shear stiffness per area `k̄_n = k̄_s = E*/L` (eq. 3), `L` the
//!   centroid distance;
//! - tensile strength `σ̄_c = min(σ_c(T), ε̄_r(T)·E*)` (eqs. 4–6);
//! - Mohr–Coulomb cohesion `c` and friction angle `φ = γ_nc·φ_t(T)` (eqs. 7–8);
//! - bond radius `r_c = ε(n_c)·ζ0·R̄ / √m` (eqs. 9–12), `R̄` the smaller of the two
//!   stones' equivalent-sphere radii (the paper: "the minimal radius R̄ of equivalent
//!   sphere with the same volume as the bonded particles"), and `m` the number of bond
//!   sites the two stones share: between two clumps touching through `m` pebble pairs
//!   each pebble bond takes `1/m` of the one stone-level bond's area `π(ζR̄)²`, so the
//!   mortar volume of eq. (9) and the pair's total stiffness `k̄Ā` and strength `σ̄_cĀ`
//!   are those of one stone-level bond, while the spread of the sites resists bending.
//!   Between spheres `m = 1`.
//!
//! **The law at each bond is remembered** ([`dem_core::bond::BondMemo`]). The law's
//! terms that depend on `(T, n_c)` alone (`E*`, `σ̄_c`, `c`, `φ`, `ζ`: three
//! exponentials and a sine and cosine) are kept at the bond with the `T` and `n_c`
//! they were evaluated at; the next cycle reuses them while `n_c` is the same and
//! `|T − T_kept| ≤ δT`, and evaluates the law afresh otherwise (the terms that depend on
//! the geometry, `K = E*/L` and `r_c ∝ R̄/√m`, are formed every cycle). With
//! `δT = 0` (`MortarScene::temperature_tolerance`) a term is reused only at the
//! identical temperature, so every bond gets the same bits as a fresh evaluation and
//! the saving is where the field is uniform (no coil, or ahead of it). With `δT > 0` the
//! properties are those of a temperature within `δT` of the bond's: `E*` is then within
//! a relative `α·δT` of its value (`α = 0.135 /°C` in eq. 2: 1.35·10⁻³ at
//! `δT = 0.01 K`). The kept temperature is the one the law was evaluated at, so the
//! error never accumulates beyond `δT`. The memo is saved in checkpoints, so a resumed
//! run is bit for bit the uninterrupted one at any `δT`. A scene's default is
//! `δT = 0.01 K` (`MortarScene::temperature_tolerance` gives why); `δT = 0` is the exact
//! law for a check of the coupling against `mortar-model`.
//!
//! **The field is prepared once per cycle.** Where the coil is (the pass and the drum's
//! position) is the same for every bond of a cycle. Through
//! [`dem_core::bond::BondModel::with_cycle`] the bonds hand the engine the field at the
//! cycle's time ([`crate::FieldAt`]), and each bond's sample is then only its depth and
//! coil-frame lookups. The answers are those of [`TemperatureField::at`] to the bit.

use crate::error::Result;
use crate::temperature::TemperatureField;
use dem_core::bond::{BondMemo, BondModel, BondProperties, BondQuery};
use dem_core::{DemError, Result as DemResult};
use mortar_model::MortarLaw;
use std::sync::Arc;

/// The mortar bonds of a case: a [`BondModel`] over a temperature field and a mortar law
/// (module docs).
#[derive(Clone)]
pub struct MortarBonds {
    law: Arc<dyn MortarLaw>,
    field: Arc<TemperatureField>,
    modulus_floor: f64,
    moment_factor: f64,
    tolerance: f64,
}

impl std::fmt::Debug for MortarBonds {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MortarBonds")
            .field("modulus_floor", &self.modulus_floor)
            .field("moment_factor", &self.moment_factor)
            .field("temperature_tolerance", &self.tolerance)
            .finish_non_exhaustive()
    }
}

/// The terms of the law that depend on `(T, n_c)` alone (module docs): what a bond's
/// memo keeps.
#[derive(Debug, Clone, Copy, PartialEq)]
struct LawTerms {
    /// `E* = max(E*(T), E_floor)`, Pa.
    modulus: f64,
    /// `σ̄_c = min(σ_c, ε̄_r·E*)`, Pa.
    strength: f64,
    /// Mohr–Coulomb cohesion `c`, Pa.
    cohesion: f64,
    /// `φ = γ_nc·φ_t`, rad.
    friction_angle: f64,
    /// `ζ = ε(n_c)·ζ0`.
    radius_ratio: f64,
}

/// The memo tag of [`MortarBonds`]: slots `[T, n_c, E*, σ̄_c, c, φ, ζ]`.
const MEMO_TAG: u32 = 0x4d4f_5254; // "MORT"

impl MortarBonds {
    /// Bonds following `law` at the temperatures of `field`, with the modulus floored at
    /// `modulus_floor` (Pa, ≥ 0), moment factor `moment_factor` (in [0, 1]), and the
    /// law re-evaluated at a bond when its temperature has moved by more than
    /// `temperature_tolerance` (K, ≥ 0 and finite; 0: only an identical temperature reuses
    /// the law; module docs).
    pub fn new(
        law: Arc<dyn MortarLaw>,
        field: Arc<TemperatureField>,
        modulus_floor: f64,
        moment_factor: f64,
        temperature_tolerance: f64,
    ) -> Result<MortarBonds> {
        crate::error::non_negative("mortar.modulus_floor", modulus_floor)?;
        crate::error::in_range(
            "mortar.moment_factor",
            moment_factor,
            0.0,
            1.0,
            "must be in [0, 1]",
        )?;
        crate::error::non_negative("mortar.temperature_tolerance", temperature_tolerance)?;
        Ok(MortarBonds {
            law,
            field,
            modulus_floor,
            moment_factor,
            tolerance: temperature_tolerance,
        })
    }

    /// The temperature field.
    pub fn field(&self) -> &TemperatureField {
        &self.field
    }

    /// The temperature tolerance `δT` of the law's reuse at a bond, K (module docs).
    pub fn temperature_tolerance(&self) -> f64 {
        self.tolerance
    }

    /// The law's terms at `(t_c, n_c)` (module docs).
    fn terms(&self, t_c: f64, n_c: f64) -> DemResult<LawTerms> {
        let s = self
            .law
            .state(t_c, n_c)
            .map_err(|e| DemError::InvalidParameter {
                field: "bond.temperature",
                value: t_c,
                reason: leak_reason(e),
            })?;
        let e = s.modulus.max(self.modulus_floor);
        Ok(LawTerms {
            modulus: e,
            strength: s.tensile_strength.min(s.critical_strain * e),
            cohesion: s.cohesion,
            friction_angle: s.friction_angle,
            radius_ratio: s.radius_ratio,
        })
    }

    /// The bond properties of `terms` for the geometry of `query`.
    fn assemble(&self, t: &LawTerms, query: &BondQuery) -> BondProperties {
        let k = t.modulus / query.bond_length;
        let r_bar = query.equivalent_radius[0].min(query.equivalent_radius[1]);
        let radius = match query.shared {
            // √1 = 1 exactly: the same bits without the root (spheres, most stone pairs)
            0 | 1 => t.radius_ratio * r_bar,
            m => t.radius_ratio * r_bar / f64::from(m).sqrt(),
        };
        BondProperties {
            normal_stiffness: k,
            shear_stiffness: k,
            radius,
            tensile_strength: t.strength,
            cohesion: t.cohesion,
            friction_angle: t.friction_angle,
            moment_factor: self.moment_factor,
            normal_viscosity: 0.0,
        }
    }

    /// The stones' mean coordination `n_c = ½(n_i + n_j)` of `query`.
    fn coordination(query: &BondQuery) -> f64 {
        0.5 * f64::from(query.coordination[0] + query.coordination[1])
    }

    /// The bond properties at temperature `t_c` (°C) for `query` (module docs).
    pub fn properties_at(&self, t_c: f64, query: &BondQuery) -> DemResult<BondProperties> {
        let terms = self.terms(t_c, Self::coordination(query))?;
        Ok(self.assemble(&terms, query))
    }

    /// The bond properties at temperature `t_c` for `query`, reusing the law's terms kept
    /// in `memo` when they were evaluated at the same `n_c` and within the tolerance of
    /// `t_c`, and keeping fresh ones otherwise (module docs).
    #[inline]
    pub fn properties_at_memo(
        &self,
        t_c: f64,
        query: &BondQuery,
        memo: &mut BondMemo,
    ) -> DemResult<BondProperties> {
        let n_c = Self::coordination(query);
        let m = &memo.slots;
        let terms = if memo.tag == MEMO_TAG && m[1] == n_c && (t_c - m[0]).abs() <= self.tolerance {
            LawTerms {
                modulus: m[2],
                strength: m[3],
                cohesion: m[4],
                friction_angle: m[5],
                radius_ratio: m[6],
            }
        } else {
            let t = self.terms(t_c, n_c)?;
            *memo = BondMemo {
                tag: MEMO_TAG,
                slots: [
                    t_c,
                    n_c,
                    t.modulus,
                    t.strength,
                    t.cohesion,
                    t.friction_angle,
                    t.radius_ratio,
                ],
            };
            t
        };
        Ok(self.assemble(&terms, query))
    }
}

/// The mortar law's refusal as a static reason (the law refuses only temperatures out of
/// its range or a negative coordination, checked before the run starts; this is the
/// guard for a field that leaves the range anyway).
fn leak_reason(_e: mortar_model::MortarError) -> &'static str {
    "the mortar law refused the temperature or coordination at this bond"
}

impl BondModel for MortarBonds {
    fn properties(&self, query: &BondQuery) -> DemResult<BondProperties> {
        let t = self.field.at(&query.contact_point, query.time);
        self.properties_at(t, query)
    }

    fn properties_memo(&self, query: &BondQuery, memo: &mut BondMemo) -> DemResult<BondProperties> {
        let t = self.field.at(&query.contact_point, query.time);
        self.properties_at_memo(t, query, memo)
    }

    /// The bonds at the cycle's time: the field's pass and drum position found once
    /// ([`crate::FieldAt`]) for all the bonds of the cycle.
    fn with_cycle(&self, time: f64, cycle: &mut dyn FnMut(Option<&dyn BondModel>)) {
        cycle(Some(&MortarBondsAt {
            bonds: self,
            field: self.field.at_time(time),
        }))
    }
}

/// [`MortarBonds`] for the bonds of one cycle ([`BondModel::with_cycle`]): the field at
/// the cycle's time. A query at another time is answered by [`MortarBonds`] itself, so
/// that the answers are its answers whatever the engine asks.
struct MortarBondsAt<'a> {
    bonds: &'a MortarBonds,
    field: crate::FieldAt<'a>,
}

impl MortarBondsAt<'_> {
    /// The temperature at the contact point of `query`, °C.
    #[inline]
    fn temperature(&self, query: &BondQuery) -> f64 {
        if query.time.to_bits() == self.field.time().to_bits() {
            self.field.at(&query.contact_point)
        } else {
            self.bonds.field.at(&query.contact_point, query.time)
        }
    }
}

impl BondModel for MortarBondsAt<'_> {
    fn properties(&self, query: &BondQuery) -> DemResult<BondProperties> {
        self.bonds.properties_at(self.temperature(query), query)
    }

    fn properties_memo(&self, query: &BondQuery, memo: &mut BondMemo) -> DemResult<BondProperties> {
        self.bonds
            .properties_at_memo(self.temperature(query), query, memo)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mortar_model::PaperLaw;
    use nalgebra::Point3;

    #[test]
    fn a_bond_at_a_known_temperature_gets_the_mortar_law_directly() {
        let law = Arc::new(PaperLaw::paper());
        let field = Arc::new(TemperatureField::Uniform { t0: 60.0 });
        let m = MortarBonds::new(law.clone(), field, 0.0, 1.0, 0.0).unwrap();
        let q = BondQuery {
            contact_point: Point3::new(0.0, 0.0, 0.0),
            bond_length: 0.012,
            coordination: [4, 6],
            equivalent_radius: [0.004, 0.006],
            shared: 1,
            time: 0.0,
        };
        let p = m.properties(&q).unwrap();
        let s = law.state(60.0, 5.0).unwrap();
        // Eq. (2) at 60 °C by hand: 13664 MPa · e^(−0.135·60).
        let e = 13664.0e6 * (-0.135f64 * 60.0).exp();
        assert!((s.modulus - e).abs() < 1e-9 * e);
        assert_eq!(p.normal_stiffness, s.modulus / 0.012);
        assert_eq!(p.shear_stiffness, p.normal_stiffness);
        assert_eq!(p.tensile_strength, s.effective_strength);
        assert_eq!(p.friction_angle, s.friction_angle);
        assert_eq!(p.cohesion, s.cohesion);
        // r_c = ε(n_c)·ζ0·min(R̄): ε = √(1 + 0.06·5), ζ0 = 0.06.
        let r = (1.0f64 + 0.06 * 5.0).sqrt() * 0.06 * 0.004;
        assert!((p.radius - r).abs() < 1e-15, "{} vs {r}", p.radius);
        // Two bond sites between the same stones share the area: r/√2 each.
        let two = m.properties(&BondQuery { shared: 2, ..q }).unwrap();
        assert!((two.radius - r / 2f64.sqrt()).abs() < 1e-15);
    }

    #[test]
    fn the_cycle_model_answers_as_the_bonds_do_to_the_bit() {
        // The induction field over two passes (the coil on in the first), bonds at
        // points ahead of, over and behind the coil: the model that `with_cycle` hands
        // the engine (the field's pass and drum found once) gives the properties and
        // leaves the memo that `MortarBonds` itself gives and leaves, at the cycle's
        // time and, through its fallback, at another.
        let rise = crate::RiseTable {
            xi0: -0.1,
            dxi: 0.02,
            nxi: 8,
            dd: 0.02,
            nd: 3,
            values: (0..24).map(|k| 30.0 - 1.1 * k as f64).collect(),
        };
        let schedule = crate::PassSchedule::new(0.0, 0.4, 1.0, 0.002, 5.0e-4);
        let field = Arc::new(TemperatureField::Induction {
            t0: 60.0,
            rise,
            schedule,
            lead: 0.15,
            heated_passes: 1,
            surface: 0.05,
        });
        let m = MortarBonds::new(Arc::new(PaperLaw::paper()), field, 0.0, 1.0, 0.01).unwrap();
        let tp = schedule.pass_duration();
        for time in [0.0, 0.1, 0.25, tp + 0.1] {
            let mut asked = 0;
            m.with_cycle(time, &mut |prepared| {
                let prepared = prepared.expect("the mortar bonds prepare the cycle");
                asked += 1;
                for ix in 0..30 {
                    for t_q in [time, time + 1.0e-3] {
                        let q = BondQuery {
                            contact_point: Point3::new(-0.1 + 0.025 * ix as f64, 0.0, 0.03),
                            time: t_q,
                            ..query([4, 5], 0.011)
                        };
                        let (mut a, mut b) = (BondMemo::EMPTY, BondMemo::EMPTY);
                        for _ in 0..2 {
                            let want = m.properties_memo(&q, &mut a).unwrap();
                            let got = prepared.properties_memo(&q, &mut b).unwrap();
                            assert_eq!(got, want, "x {ix}, t {t_q}");
                            assert_eq!(b, a);
                        }
                        assert_eq!(prepared.properties(&q).unwrap(), m.properties(&q).unwrap());
                    }
                }
            });
            assert_eq!(asked, 1);
        }
    }

    fn query(coordination: [u32; 2], bond_length: f64) -> BondQuery {
        BondQuery {
            contact_point: Point3::origin(),
            bond_length,
            coordination,
            equivalent_radius: [0.004, 0.006],
            shared: 1,
            time: 0.0,
        }
    }

    #[test]
    fn the_memo_reuses_the_law_within_the_tolerance_and_only_there() {
        let law = Arc::new(PaperLaw::paper());
        let field = Arc::new(TemperatureField::Uniform { t0: 60.0 });
        let exact = MortarBonds::new(law.clone(), field.clone(), 0.0, 1.0, 0.0).unwrap();
        let loose = MortarBonds::new(law, field, 0.0, 1.0, 0.1).unwrap();
        let (mut m0, mut m1) = (BondMemo::EMPTY, BondMemo::EMPTY);
        // a bond warming by 0.03 K per cycle, its length and coordination changing
        let mut t = 60.0;
        let mut kept = t;
        for cycle in 0..40 {
            let q = query([4 + cycle / 20, 6], 0.012 * (1.0 + 1e-4 * cycle as f64));
            // δT = 0: the same bits as the law evaluated afresh, every cycle
            let fresh = exact.properties_at(t, &q).unwrap();
            assert_eq!(exact.properties_at_memo(t, &q, &mut m0).unwrap(), fresh);
            // δT = 0.1 K: the law of the kept temperature until T moves past it, or until
            // n_c changes; the geometry's terms are always the current ones
            let got = loose.properties_at_memo(t, &q, &mut m1).unwrap();
            let n_c_changed = cycle == 20;
            if (t - kept).abs() > 0.1 || n_c_changed {
                kept = t;
            }
            assert_eq!(got, loose.properties_at(kept, &q).unwrap(), "cycle {cycle}");
            // E* within α·δT (α = 0.135 /°C, eq. 2) of the bond's own
            let e = |p: &BondProperties| p.normal_stiffness * q.bond_length;
            assert!((e(&got) / e(&fresh) - 1.0).abs() <= 0.135 * 0.1 * 1.0001);
            t += 0.03;
        }
        // the memo holds the temperature the law was last evaluated at
        assert_eq!(m1.slots[0], kept);
    }

    #[test]
    fn the_floor_lifts_the_modulus_and_the_strain_limited_strength() {
        let law = Arc::new(PaperLaw::paper());
        let field = Arc::new(TemperatureField::Uniform { t0: 142.0 });
        let q = BondQuery {
            contact_point: Point3::origin(),
            bond_length: 0.01,
            coordination: [6, 6],
            equivalent_radius: [0.005, 0.005],
            shared: 1,
            time: 0.0,
        };
        let bare = MortarBonds::new(law.clone(), field.clone(), 0.0, 1.0, 0.0)
            .unwrap()
            .properties(&q)
            .unwrap();
        // E*(142 °C) ≈ 65 Pa (Table 3's law).
        let e = 13664.0e6 * (-0.135f64 * 142.0).exp();
        assert!((bare.normal_stiffness * 0.01 - e).abs() < 1e-9 * e);
        assert!((60.0..70.0).contains(&e));
        let floored = MortarBonds::new(law.clone(), field, 1.0e4, 1.0, 0.0)
            .unwrap()
            .properties(&q)
            .unwrap();
        assert_eq!(floored.normal_stiffness, 1.0e4 / 0.01);
        let s = law.state(142.0, 6.0).unwrap();
        assert_eq!(
            floored.tensile_strength,
            s.tensile_strength.min(s.critical_strain * 1.0e4)
        );
    }
}
