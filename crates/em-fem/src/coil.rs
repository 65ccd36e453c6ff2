//! Stranded coils: uniform current density over each cross-section, no eddy currents
//! inside (the strands are thin and insulated), driven by a current or a voltage.
//!
//! A coil is a set of *sections*, each a mesh region carrying the coil's `turns` in the
//! direction `+1` or `−1` (out of or into the plane in 2D planar; `+φ` or `−φ` in
//! axisymmetric). A section of cross-section `S` (m², the area of its region) carries the
//! current density `J = ±N I / S` (A/m²). The paper's single-turn coil, long across the
//! lane, is in 2D planar a pair of sections: the go conductor `+1` and the return `−1`.

use crate::error::{EmError, Result};
use fem_core::c64;

/// How a coil is driven (phasors: peak amplitude and phase, `e^{jωt}` convention).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Drive {
    /// The terminal current, A (peak).
    Current(c64),
    /// The terminal voltage, V (peak); V/m per unit length in 2D planar. The current
    /// follows from the computed impedance matrix (the problem is linear).
    Voltage(c64),
}

/// A stranded coil. Build with [`Coil::new`] and the `with_*` methods.
#[derive(Debug, Clone, PartialEq)]
pub struct Coil {
    pub(crate) name: String,
    pub(crate) sections: Vec<(u32, f64)>,
    pub(crate) turns: f64,
    pub(crate) drive: Drive,
    pub(crate) resistance: f64,
}

impl Coil {
    /// A coil named `name` (for errors and outputs) of `turns` turns, driven by `drive`,
    /// with sections `(region, direction)`, direction `+1.0` or `−1.0`.
    pub fn new(name: &str, sections: &[(u32, f64)], turns: f64, drive: Drive) -> Result<Coil> {
        let bad = |reason: String| EmError::InvalidCoil {
            coil: name.to_owned(),
            reason,
        };
        if sections.is_empty() {
            return Err(bad("has no sections".into()));
        }
        for (i, &(r, d)) in sections.iter().enumerate() {
            if d != 1.0 && d != -1.0 {
                return Err(bad(format!(
                    "section {i} (region {r}): direction {d} is not +1 or -1"
                )));
            }
            if sections[..i].iter().any(|s| s.0 == r) {
                return Err(bad(format!("region {r} is listed twice")));
            }
        }
        if !(turns.is_finite() && turns > 0.0) {
            return Err(bad(format!("turns = {turns} must be finite and > 0")));
        }
        let (Drive::Current(v) | Drive::Voltage(v)) = drive;
        if !(v.re.is_finite() && v.im.is_finite()) {
            return Err(bad("drive amplitude is not finite".into()));
        }
        Ok(Coil {
            name: name.to_owned(),
            sections: sections.to_vec(),
            turns,
            drive,
            resistance: 0.0,
        })
    }
    /// The same coil with a winding resistance `r` ≥ 0 (Ω; Ω/m in 2D planar) added to
    /// its self-impedance (a stranded coil has no eddy loss of its own in the model).
    pub fn with_resistance(mut self, r: f64) -> Result<Coil> {
        if !(r.is_finite() && r >= 0.0) {
            return Err(EmError::InvalidCoil {
                coil: self.name.clone(),
                reason: format!("resistance = {r} must be finite and >= 0"),
            });
        }
        self.resistance = r;
        Ok(self)
    }
    /// The coil's name.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// The sections `(region, direction)`.
    pub fn sections(&self) -> &[(u32, f64)] {
        &self.sections
    }
    /// Number of turns.
    pub fn turns(&self) -> f64 {
        self.turns
    }
    /// The drive.
    pub fn drive(&self) -> Drive {
        self.drive
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coils_are_validated_by_name() {
        let one = Drive::Current(c64::new(1.0, 0.0));
        assert!(Coil::new("pair", &[(3, 1.0), (4, -1.0)], 1.0, one).is_ok());
        let e = Coil::new("c", &[], 1.0, one).unwrap_err();
        assert!(e.to_string().contains("coil `c`: has no sections"), "{e}");
        assert!(Coil::new("c", &[(3, 2.0)], 1.0, one).is_err());
        assert!(Coil::new("c", &[(3, 1.0), (3, -1.0)], 1.0, one).is_err());
        assert!(Coil::new("c", &[(3, 1.0)], 0.0, one).is_err());
        let c = Coil::new("c", &[(3, 1.0)], 1.0, one).unwrap();
        assert!(c.clone().with_resistance(-1.0).is_err());
        assert_eq!(c.with_resistance(2.0).unwrap().resistance, 2.0);
    }
}
