//! Thermal materials: density ρ (kg/m³), specific heat c (J/(kg·K)) and conductivity
//! k (W/(m·K)), constant or a piecewise-linear function of temperature (°C).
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
    /// k at temperature `t_c` (°C).
    pub fn at(&self, t_c: f64) -> f64 {
        match self {
            Conductivity::Constant(k) => *k,
            Conductivity::Table(tab) => {
                let n = tab.len();
                if t_c <= tab[0].0 {
                    return tab[0].1;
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

/// A thermal material.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Material {
    /// Density ρ, kg/m³.
    pub density: f64,
    /// Specific heat capacity c, J/(kg·K).
    pub heat_capacity: f64,
    /// Conductivity k, W/(m·K).
    pub conductivity: Conductivity,
}

impl Material {
    /// A material of constant properties; validated.
    pub fn new(conductivity: f64, density: f64, heat_capacity: f64) -> Result<Material> {
        let m = Material {
            density,
            heat_capacity,
            conductivity: Conductivity::Constant(conductivity),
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
        }
    }
    /// Asphalt base of PaveCool: k 1.51, ρ 2000, c 1025.
    pub fn pavecool_asphalt_base() -> Material {
        Material {
            density: 2000.0,
            heat_capacity: 1025.0,
            conductivity: Conductivity::Constant(1.51),
        }
    }
    /// Volumetric heat capacity ρc, J/(m³·K).
    pub fn rho_c(&self) -> f64 {
        self.density * self.heat_capacity
    }
    /// Checks every property (finite, positive; table increasing).
    pub fn validate(&self) -> Result<()> {
        positive("material.density", self.density)?;
        positive("material.heat_capacity", self.heat_capacity)?;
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
}
