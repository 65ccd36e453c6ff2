//! Aggregate gradations: sieve apertures with the cumulative percentage retained, the
//! classes between sieves, and the cut between stones and mortar.
//!
//! A gradation is a list of sieve apertures `D = s₀ > s₁ > … > s_m ≥ 0` (mm; a last
//! aperture of 0 is the pan) with the cumulative percentage by mass retained on each,
//! `R₀ = 0 ≤ R₁ ≤ … ≤ R_m = 100`. Class `k` (1 ≤ k ≤ m) holds the material that passes
//! `s_{k−1}` and is retained on `s_k`: a mass fraction `(R_k − R_{k−1})/100` of the
//! aggregate. Percentages are of the aggregate (stone, sand and filler), not of the mix.
//!
//! [`Gradation::pa_0_16`] is Table 1 of Zhou et al. (2018), the Dutch single-layer porous
//! asphalt PA 0/16 of RAW 2005 (its cumulative values 16 mm 4 %, 11.2 mm 25 %, 8 mm 57 %,
//! 5.6 mm 80 %, 2 mm 85 %, 0.063 mm 95.5 % lie inside the RWS envelope 16: 0–7,
//! 11.2: 15–30, 8: 50–65, 5.6: 70–85, 2: 85, 0.063: 95.5 reported by van Vilsteren,
//! Rijkswaterstaat).

use crate::error::{PavementError, Result};
use serde::{Deserialize, Serialize};

/// Sums by weight may differ from 100 by this much (percentage points): inputs are
/// commonly printed with one decimal.
pub const SUM_TOLERANCE: f64 = 0.05;

/// One class of a gradation: material passing `upper_mm` and retained on `lower_mm`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SieveClass {
    /// Aperture the class passes, mm.
    pub upper_mm: f64,
    /// Aperture the class is retained on, mm (0 for the pan).
    pub lower_mm: f64,
    /// Mass fraction of the aggregate in this class (dimensionless, 0–1).
    pub mass_fraction: f64,
}

/// A validated gradation (see the module docs). Build it with
/// [`Gradation::from_cumulative_retained`], [`Gradation::from_retained_by_weight`] or
/// [`Gradation::pa_0_16`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "RawGradation", into = "RawGradation")]
pub struct Gradation {
    sieves_mm: Vec<f64>,
    cumulative_retained: Vec<f64>,
}

/// Serialised form: the sieves and either the cumulative % retained (written) or the %
/// retained by weight on each sieve (read only), validated on the way in.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawGradation {
    sieves_mm: Vec<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    cumulative_retained: Option<Vec<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    retained_by_weight: Option<Vec<f64>>,
}

impl TryFrom<RawGradation> for Gradation {
    type Error = PavementError;
    fn try_from(r: RawGradation) -> Result<Gradation> {
        match (r.cumulative_retained, r.retained_by_weight) {
            (Some(c), None) => Gradation::from_cumulative_retained(&r.sieves_mm, &c),
            (None, Some(w)) => Gradation::from_retained_by_weight(&r.sieves_mm, &w),
            (c, w) => Err(PavementError::Shape {
                reason: "give exactly one of cumulative_retained and retained_by_weight",
                sieves: r.sieves_mm.len(),
                values: c.map_or(0, |v| v.len()) + w.map_or(0, |v| v.len()),
            }),
        }
    }
}

impl From<Gradation> for RawGradation {
    fn from(g: Gradation) -> RawGradation {
        RawGradation {
            sieves_mm: g.sieves_mm,
            cumulative_retained: Some(g.cumulative_retained),
            retained_by_weight: None,
        }
    }
}

impl Gradation {
    /// PA 0/16 of Table 1 (Zhou et al. 2018, after RAW 2005): sieves 22.4, 16, 11.2, 8,
    /// 5.6, 2, 0.063 mm and the pan; cumulative % retained 0, 4, 25, 57, 80, 85, 95.5,
    /// 100.
    pub fn pa_0_16() -> Gradation {
        Gradation {
            sieves_mm: vec![22.4, 16.0, 11.2, 8.0, 5.6, 2.0, 0.063, 0.0],
            cumulative_retained: vec![0.0, 4.0, 25.0, 57.0, 80.0, 85.0, 95.5, 100.0],
        }
    }

    /// A gradation from sieve apertures (mm, strictly descending; the last may be 0, the
    /// pan) and the cumulative % retained on each (non-decreasing, 0 on the first sieve,
    /// which is the upper size `D`, and 100 on the last).
    pub fn from_cumulative_retained(sieves_mm: &[f64], cumulative: &[f64]) -> Result<Gradation> {
        check_sieves(sieves_mm, cumulative.len())?;
        for (i, &c) in cumulative.iter().enumerate() {
            if !(c.is_finite() && (0.0..=100.0).contains(&c)) {
                return Err(PavementError::PercentOutOfRange {
                    what: "cumulative retained",
                    index: i,
                    value: c,
                });
            }
            if i > 0 && c < cumulative[i - 1] {
                return Err(PavementError::NotMonotone {
                    index: i,
                    size_mm: sieves_mm[i],
                    value: c,
                    previous: cumulative[i - 1],
                });
            }
        }
        if cumulative[0] != 0.0 {
            return Err(PavementError::InvalidParameter {
                field: "gradation.cumulative_retained[0]",
                value: cumulative[0],
                reason: "the first (coarsest) sieve is the upper size D and must retain 0 %",
            });
        }
        let last = cumulative[cumulative.len() - 1];
        if (last - 100.0).abs() > SUM_TOLERANCE {
            return Err(PavementError::NotHundred {
                sum: last,
                tolerance: SUM_TOLERANCE,
            });
        }
        let mut cumulative = cumulative.to_vec();
        let n = cumulative.len();
        cumulative[n - 1] = 100.0;
        Ok(Gradation {
            sieves_mm: sieves_mm.to_vec(),
            cumulative_retained: cumulative,
        })
    }

    /// A gradation from sieve apertures (as in [`Gradation::from_cumulative_retained`])
    /// and the % by weight retained on each sieve (0 on the first; each in 0–100; the
    /// sum 100 within [`SUM_TOLERANCE`]).
    pub fn from_retained_by_weight(sieves_mm: &[f64], retained: &[f64]) -> Result<Gradation> {
        check_sieves(sieves_mm, retained.len())?;
        for (i, &p) in retained.iter().enumerate() {
            if !(p.is_finite() && (0.0..=100.0).contains(&p)) {
                return Err(PavementError::PercentOutOfRange {
                    what: "retained by weight",
                    index: i,
                    value: p,
                });
            }
        }
        let sum: f64 = retained.iter().sum();
        if (sum - 100.0).abs() > SUM_TOLERANCE {
            return Err(PavementError::NotHundred {
                sum,
                tolerance: SUM_TOLERANCE,
            });
        }
        let mut acc = 0.0;
        let cumulative: Vec<f64> = retained
            .iter()
            .map(|p| {
                acc += p;
                acc.min(100.0)
            })
            .collect();
        Gradation::from_cumulative_retained(sieves_mm, &cumulative)
    }

    /// Sieve apertures, mm, descending.
    pub fn sieves_mm(&self) -> &[f64] {
        &self.sieves_mm
    }
    /// Cumulative % retained on each sieve.
    pub fn cumulative_retained(&self) -> &[f64] {
        &self.cumulative_retained
    }
    /// % by weight retained on each sieve (0 on the first).
    pub fn retained_by_weight(&self) -> Vec<f64> {
        let c = &self.cumulative_retained;
        (0..c.len())
            .map(|i| if i == 0 { c[0] } else { c[i] - c[i - 1] })
            .collect()
    }
    /// The classes between consecutive sieves, coarsest first.
    pub fn classes(&self) -> Vec<SieveClass> {
        let (s, c) = (&self.sieves_mm, &self.cumulative_retained);
        (1..s.len())
            .map(|k| SieveClass {
                upper_mm: s[k - 1],
                lower_mm: s[k],
                mass_fraction: (c[k] - c[k - 1]) / 100.0,
            })
            .collect()
    }
    /// The classes retained on `cut_mm` or coarser: the stones. `cut_mm` must be one of
    /// the sieves (2 mm in the paper), and not the first.
    pub fn stone_classes(&self, cut_mm: f64) -> Result<Vec<SieveClass>> {
        let k = self.cut_index(cut_mm)?;
        Ok(self.classes()[..k].to_vec())
    }
    /// Mass fraction of the aggregate retained on `cut_mm` (the stones), dimensionless.
    pub fn stone_fraction(&self, cut_mm: f64) -> Result<f64> {
        let k = self.cut_index(cut_mm)?;
        Ok(self.cumulative_retained[k] / 100.0)
    }
    /// Position of the sieve `cut_mm` in the list (≥ 1).
    fn cut_index(&self, cut_mm: f64) -> Result<usize> {
        match self.sieves_mm.iter().position(|&s| s == cut_mm) {
            Some(k) if k >= 1 => Ok(k),
            _ => Err(PavementError::InvalidParameter {
                field: "cut_size_mm",
                value: cut_mm,
                reason: "must be one of the gradation's sieves other than the coarsest",
            }),
        }
    }
}

fn check_sieves(sieves: &[f64], values: usize) -> Result<()> {
    if sieves.len() != values {
        return Err(PavementError::Shape {
            reason: "needs one percentage per sieve",
            sieves: sieves.len(),
            values,
        });
    }
    if sieves.len() < 2 {
        return Err(PavementError::Shape {
            reason: "needs at least two sieves (the upper size and one below it)",
            sieves: sieves.len(),
            values,
        });
    }
    for (i, &s) in sieves.iter().enumerate() {
        let pan_ok = i == sieves.len() - 1 && s == 0.0;
        if !(s.is_finite() && (s > 0.0 || pan_ok)) {
            return Err(PavementError::InvalidParameter {
                field: "gradation.sieves_mm",
                value: s,
                reason: "apertures must be finite and > 0 (only the last may be 0, the pan)",
            });
        }
        if i > 0 && s >= sieves[i - 1] {
            return Err(PavementError::SievesNotDescending {
                index: i,
                size_mm: s,
                previous_mm: sieves[i - 1],
            });
        }
    }
    Ok(())
}
