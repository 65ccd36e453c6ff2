//! Thermal materials: density ρ (kg/m³), specific heat c (J/(kg·K)) and conductivity
//! k (W/(m·K)), constant or a piecewise-linear function of temperature (°C); optionally
//! a volumetric heat capacity ρc(T) (J/(m³·K)), a piecewise-linear [`Capacity`] table in
//! °C, and with it the enthalpy `H(T) = ∫₀ᵀ ρc(s) ds` (J/m³, relative to 0 °C) that the
//! solvers conserve (see [`crate::problem`]).
//!
//! Typical values (research notes of the project): a dense-graded asphalt lift
//! k = 2.0, ρ = 2000, c = 1000 (PaveCool, `pavecool.h`); an asphalt base
//! k = 1.51, ρ = 2000, c = 1025 (same source); HMA k = 0.896 W/(m·K) (Carlson et al.
//! 2010, J. Mater. Civ. Eng. 22(2):186).

use crate::error::{HeatError, Result, finite, positive};
use serde::{Deserialize, Serialize};

/// Thermal conductivity, W/(m·K).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Conductivity {
    /// The same at every temperature.
    Constant(f64),
    /// `(temperature °C, k)` pairs, increasing in temperature; linear between, constant
    /// beyond the ends.
    Table(Vec<(f64, f64)>),
}

impl Conductivity {
    /// k at temperature `t_c` (°C). An empty table (refused by [`Material::validate`],
    /// which every solver runs) gives NaN rather than a panic, as [`Capacity::at`] does.
    pub fn at(&self, t_c: f64) -> f64 {
        match self {
            Conductivity::Constant(k) => *k,
            Conductivity::Table(tab) => {
                let n = tab.len();
                let Some(&(t0, k0)) = tab.first() else {
                    return f64::NAN;
                };
                if t_c <= t0 {
                    return k0;
                }
                if t_c >= tab[n - 1].0 {
                    return tab[n - 1].1;
                }
                let i = tab.partition_point(|p| p.0 <= t_c).clamp(1, n - 1);
                let (a, b) = (tab[i - 1], tab[i]);
                a.1 + (b.1 - a.1) * (t_c - a.0) / (b.0 - a.0)
            }
        }
    }
    /// Whether k depends on temperature.
    pub fn is_nonlinear(&self) -> bool {
        matches!(self, Conductivity::Table(t) if t.len() > 1)
    }
    fn validate(&self) -> Result<()> {
        match self {
            Conductivity::Constant(k) => positive("material.conductivity", *k).map(|_| ()),
            Conductivity::Table(t) => {
                if t.is_empty() {
                    return Err(HeatError::InvalidParameter {
                        field: "material.conductivity (table length)",
                        value: 0.0,
                        reason: "needs at least one point",
                    });
                }
                for (i, &(tc, k)) in t.iter().enumerate() {
                    finite("material.conductivity table temperature", tc)?;
                    positive("material.conductivity table value", k)?;
                    if i > 0 && tc <= t[i - 1].0 {
                        return Err(HeatError::InvalidParameter {
                            field: "material.conductivity table temperature",
                            value: tc,
                            reason: "temperatures must increase strictly",
                        });
                    }
                }
                Ok(())
            }
        }
    }
}

/// Volumetric heat capacity ρc(T), J/(m³·K): `(temperature °C, ρc)` pairs, increasing in
/// temperature; linear between, constant beyond the ends (as [`Conductivity::Table`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Capacity {
    points: Vec<(f64, f64)>,
}

impl Capacity {
    /// A table of `(temperature °C, ρc J/(m³·K))` points; validated (at least one point,
    /// finite temperatures increasing strictly, every ρc finite and > 0).
    pub fn table(points: Vec<(f64, f64)>) -> Result<Capacity> {
        let c = Capacity { points };
        c.validate()?;
        Ok(c)
    }
    /// The table points.
    pub fn points(&self) -> &[(f64, f64)] {
        &self.points
    }
    /// ρc at temperature `t_c` (°C).
    pub fn at(&self, t_c: f64) -> f64 {
        let tab = &self.points;
        let n = tab.len();
        if n == 0 || t_c <= tab[0].0 {
            return tab.first().map_or(f64::NAN, |p| p.1);
        }
        if t_c >= tab[n - 1].0 {
            return tab[n - 1].1;
        }
        let i = tab.partition_point(|p| p.0 <= t_c).clamp(1, n - 1);
        let (a, b) = (tab[i - 1], tab[i]);
        a.1 + (b.1 - a.1) * (t_c - a.0) / (b.0 - a.0)
    }
    /// `G(t) = ∫_{t₀}^{t} ρc ds` from the first table temperature `t₀` (exact: the
    /// integrand is piecewise linear).
    fn integral_from_start(&self, t: f64) -> f64 {
        let tab = &self.points;
        let Some(&(t0, c0)) = tab.first() else {
            return f64::NAN;
        };
        if t <= t0 {
            return c0 * (t - t0);
        }
        let mut g = 0.0;
        for w in tab.windows(2) {
            let (a, b) = (w[0], w[1]);
            if t <= b.0 {
                return g + 0.5 * (a.1 + self.at(t)) * (t - a.0);
            }
            g += 0.5 * (a.1 + b.1) * (b.0 - a.0);
        }
        let (tn, cn) = tab[tab.len() - 1];
        g + cn * (t - tn)
    }
    /// Enthalpy `H(t_c) = ∫₀^{t_c} ρc(s) ds`, J/m³ (exact for the piecewise-linear ρc).
    pub fn enthalpy(&self, t_c: f64) -> f64 {
        self.integral_from_start(t_c) - self.integral_from_start(0.0)
    }
    /// Whether ρc varies (two points or more with different values).
    pub fn is_nonlinear(&self) -> bool {
        self.points.windows(2).any(|w| w[0].1 != w[1].1)
    }
    fn validate(&self) -> Result<()> {
        let t = &self.points;
        if t.is_empty() {
            return Err(HeatError::InvalidParameter {
                field: "material.capacity (table length)",
                value: 0.0,
                reason: "needs at least one point",
            });
        }
        for (i, &(tc, c)) in t.iter().enumerate() {
            finite("material.capacity table temperature", tc)?;
            positive("material.capacity table value", c)?;
            if i > 0 && tc <= t[i - 1].0 {
                return Err(HeatError::InvalidParameter {
                    field: "material.capacity table temperature",
                    value: tc,
                    reason: "temperatures must increase strictly",
                });
            }
        }
        Ok(())
    }
}

/// A thermal material.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Material {
    /// Density ρ, kg/m³.
    pub density: f64,
    /// Specific heat capacity c, J/(kg·K).
    pub heat_capacity: f64,
    /// Conductivity k, W/(m·K).
    pub conductivity: Conductivity,
    /// Volumetric heat capacity ρc(T), J/(m³·K); `None`: the constant
    /// `density · heat_capacity`. When given, it replaces `density · heat_capacity` in the
    /// solvers (ρ and c then describe the reference state only).
    #[serde(default)]
    pub capacity: Option<Capacity>,
}

impl Material {
    /// A material of constant properties; validated.
    pub fn new(conductivity: f64, density: f64, heat_capacity: f64) -> Result<Material> {
        let m = Material {
            density,
            heat_capacity,
            conductivity: Conductivity::Constant(conductivity),
            capacity: None,
        };
        m.validate()?;
        Ok(m)
    }
    /// Dense-graded asphalt lift of PaveCool: k 2.0, ρ 2000, c 1000.
    pub fn pavecool_dense_graded() -> Material {
        Material {
            density: 2000.0,
            heat_capacity: 1000.0,
            conductivity: Conductivity::Constant(2.0),
            capacity: None,
        }
    }
    /// Asphalt base of PaveCool: k 1.51, ρ 2000, c 1025.
    pub fn pavecool_asphalt_base() -> Material {
        Material {
            density: 2000.0,
            heat_capacity: 1025.0,
            conductivity: Conductivity::Constant(1.51),
            capacity: None,
        }
    }
    /// The same material with the volumetric heat capacity ρc(T) `capacity`.
    pub fn with_capacity(mut self, capacity: Capacity) -> Result<Material> {
        capacity.validate()?;
        self.capacity = Some(capacity);
        Ok(self)
    }
    /// Volumetric heat capacity ρc, J/(m³·K): `density · heat_capacity` (the reference
    /// value; see [`Material::rho_c_at`] for a temperature-dependent capacity).
    pub fn rho_c(&self) -> f64 {
        self.density * self.heat_capacity
    }
    /// Volumetric heat capacity at `t_c` °C, J/(m³·K).
    pub fn rho_c_at(&self, t_c: f64) -> f64 {
        match &self.capacity {
            Some(c) => c.at(t_c),
            None => self.rho_c(),
        }
    }
    /// Enthalpy relative to 0 °C, `H(t_c) = ∫₀^{t_c} ρc ds`, J/m³.
    pub fn enthalpy(&self, t_c: f64) -> f64 {
        match &self.capacity {
            Some(c) => c.enthalpy(t_c),
            None => self.rho_c() * t_c,
        }
    }
    /// Whether ρc depends on temperature.
    pub fn capacity_varies(&self) -> bool {
        self.capacity.as_ref().is_some_and(Capacity::is_nonlinear)
    }
    /// The constant volumetric heat capacity the solvers use when ρc does not vary:
    /// the (uniform) table value if a table is given, else `density · heat_capacity`.
    pub(crate) fn constant_rho_c(&self) -> f64 {
        match &self.capacity {
            Some(c) => c.at(0.0),
            None => self.rho_c(),
        }
    }
    /// Checks every property (finite, positive; table increasing).
    pub fn validate(&self) -> Result<()> {
        positive("material.density", self.density)?;
        positive("material.heat_capacity", self.heat_capacity)?;
        if let Some(c) = &self.capacity {
            c.validate()?;
        }
        self.conductivity.validate()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_is_linear_between_points_and_constant_beyond() {
        let k = Conductivity::Table(vec![(0.0, 1.0), (100.0, 10.0)]);
        assert_eq!(k.at(-5.0), 1.0);
        assert_eq!(k.at(50.0), 5.5);
        assert_eq!(k.at(150.0), 10.0);
        // an empty table (a field literal that was never validated) is NaN, not a panic,
        // and validation names it
        let empty = Conductivity::Table(vec![]);
        assert!(empty.at(20.0).is_nan());
        let m = Material {
            conductivity: empty,
            ..Material::pavecool_dense_graded()
        };
        let e = m.validate().unwrap_err();
        assert!(e.to_string().contains("table length"), "{e}");
        let bad = Material {
            conductivity: Conductivity::Table(vec![(0.0, 1.0), (0.0, 2.0)]),
            ..Material::pavecool_dense_graded()
        };
        assert!(bad.validate().is_err());
        assert!(
            Material::new(1.0, -2.0, 3.0)
                .unwrap_err()
                .to_string()
                .contains("density")
        );
    }

    #[test]
    fn capacity_enthalpy_is_the_exact_integral_of_the_table() {
        // ρc = 1e6 (1 + 0.01 T) on [0, 100], constant 2e6 above and 1e6 below:
        // H(T) = 1e6 (T + 0.005 T²) on [0, 100]; H(150) = H(100) + 2e6·50 = 1.5e8 + 1e8;
        // H(−10) = −1e7
        let c = Capacity::table(vec![(0.0, 1e6), (100.0, 2e6)]).unwrap();
        assert_eq!(c.at(50.0), 1.5e6);
        for (t, h) in [
            (40.0, 1e6 * (40.0 + 0.005 * 1600.0)),
            (150.0, 2.5e8),
            (-10.0, -1e7),
        ] {
            assert!(
                (c.enthalpy(t) - h).abs() < 1e-9 * h.abs(),
                "H({t}) = {} vs {h}",
                c.enthalpy(t)
            );
        }
        // a table starting above 0 °C: H still relative to 0 °C, 3e6·20 below the table
        let c = Capacity::table(vec![(20.0, 3e6), (40.0, 5e6)]).unwrap();
        assert!((c.enthalpy(30.0) - (3e6 * 20.0 + 0.5 * (3e6 + 4e6) * 10.0)).abs() < 1e-6);
        assert!(c.is_nonlinear());
        assert!(
            !Capacity::table(vec![(0.0, 2e6), (9.0, 2e6)])
                .unwrap()
                .is_nonlinear()
        );
    }

    #[test]
    fn a_capacity_that_is_not_positive_and_finite_is_refused_with_its_field() {
        for bad in [0.0, -1e6, f64::NAN, f64::INFINITY] {
            let e = Capacity::table(vec![(0.0, 1e6), (50.0, bad)]).unwrap_err();
            assert!(
                e.to_string().contains("material.capacity table value"),
                "{e}"
            );
        }
        let e = Capacity::table(vec![(f64::NAN, 1e6)]).unwrap_err();
        assert!(
            e.to_string()
                .contains("material.capacity table temperature"),
            "{e}"
        );
        let e = Capacity::table(vec![(10.0, 1e6), (10.0, 2e6)]).unwrap_err();
        assert!(e.to_string().contains("increase strictly"), "{e}");
        assert!(Capacity::table(vec![]).is_err());
        // a material carrying a bad table (built field by field) is refused at validation
        let m = Material {
            capacity: Some(Capacity {
                points: vec![(0.0, -5.0)],
            }),
            ..Material::pavecool_dense_graded()
        };
        assert!(
            m.validate()
                .unwrap_err()
                .to_string()
                .contains("material.capacity")
        );
    }
}
