//! The stones of a specimen: how many of each sieve class, their shapes and sizes, drawn
//! reproducibly (Zhou et al. 2018, §3.3 step (ii)).
//!
//! # Size of a stone
//!
//! A stone's sieve size `d` is its intermediate dimension `W` (a stone `L ≥ W ≥ H`
//! passes a square aperture `a` when its `W × H` cross-section fits, `W ≤ a`); a sphere's
//! is its diameter. A shape of volume `κ W³` (the shapes module) gives the stone volume
//! `V = κ d³`, the polyhedron's true volume.
//!
//! # Sizes within a class
//!
//! Within a class `[d_lo, d_hi]` the mass is taken as uniform in `ln d` (the straight
//! line between two points of a gradation chart with a logarithmic sieve axis), so the
//! number density is `∝ d⁻⁴` and a uniform `u ∈ [0, 1)` gives
//!
//! `d = (d_lo⁻³ − u (d_lo⁻³ − d_hi⁻³))^(−1/3)`.
//!
//! # Counts
//!
//! Class by class, stones are drawn (shape uniformly among the shapes given, then size)
//! and kept while the class volume `V_k` is not overshot by more than half the next
//! stone: the class ends within half a stone of its budget, whatever the shape mix.
//! Each class draws from its own ChaCha8 stream (`seed`, stream = class index), so the
//! stones of one class do not depend on the others and the specimen has the same bits on
//! every machine.

use crate::error::{PavementError, Result};
use crate::slab::StoneBudget;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// Most stones one specimen may hold (a guard against a slab far too large).
pub const MAX_STONES: usize = 20_000_000;

/// One stone of the specimen, before it is placed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Stone {
    /// Index of its sieve class in [`StoneBudget::classes`].
    pub class: u32,
    /// Index of its shape in the shape list used.
    pub shape: u32,
    /// Sieve size `d` (intermediate dimension, or diameter of a sphere), m.
    pub size: f64,
    /// True volume `κ d³` (of the polyhedron, or the sphere), m³.
    pub volume: f64,
}

/// Draws the stones of `budget` with shapes of volume factors `kappa` (`V = κ d³`, one
/// per shape, each finite and > 0) from `seed` (module docs).
pub fn draw_stones(budget: &StoneBudget, kappa: &[f64], seed: u64) -> Result<Vec<Stone>> {
    if kappa.is_empty() {
        return Err(PavementError::InvalidParameter {
            field: "shapes",
            value: 0.0,
            reason: "at least one shape is needed",
        });
    }
    for &k in kappa {
        crate::error::positive("shape.volume_factor", k)?;
    }
    let k_min = kappa.iter().cloned().fold(f64::INFINITY, f64::min);
    let mut stones = Vec::new();
    for (ci, (class, &v_k)) in budget.classes.iter().zip(&budget.class_volume).enumerate() {
        let (lo, hi) = (class.lower_mm * 1e-3, class.upper_mm * 1e-3);
        if v_k.is_nan() || v_k <= 0.0 {
            continue;
        }
        let most = v_k / (k_min * lo.powi(3));
        if most > MAX_STONES as f64 || stones.len() as f64 + most > 2.0 * MAX_STONES as f64 {
            return Err(PavementError::InvalidParameter {
                field: "slab",
                value: most,
                reason: "the slab would hold more stones than MAX_STONES in one class",
            });
        }
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(ci as u64);
        let (a, b) = (lo.powi(-3), hi.powi(-3));
        let mut sum = 0.0;
        loop {
            let shape = (rng.random::<f64>() * kappa.len() as f64) as usize;
            let shape = shape.min(kappa.len() - 1);
            let u: f64 = rng.random();
            let d = (a - u * (a - b)).powf(-1.0 / 3.0);
            let v = kappa[shape] * d * d * d;
            if sum + 0.5 * v > v_k {
                break;
            }
            sum += v;
            stones.push(Stone {
                class: ci as u32,
                shape: shape as u32,
                size: d,
                volume: v,
            });
        }
        if stones.len() > MAX_STONES {
            return Err(PavementError::InvalidParameter {
                field: "slab",
                value: stones.len() as f64,
                reason: "the slab would hold more stones than MAX_STONES",
            });
        }
    }
    Ok(stones)
}

/// Stone volume per class of `stones` (m³), `classes` entries.
pub fn class_volumes(stones: &[Stone], classes: usize) -> Vec<f64> {
    let mut v = vec![0.0; classes];
    for s in stones {
        v[s.class as usize] += s.volume;
    }
    v
}

/// Number of stones per class, `classes` entries.
pub fn class_counts(stones: &[Stone], classes: usize) -> Vec<usize> {
    let mut n = vec![0; classes];
    for s in stones {
        n[s.class as usize] += 1;
    }
    n
}
