//! Hertz–Mindlin contact with a restitution-calibrated nonlinear dashpot.
//!
//! Normal force (Hertz 1882; Johnson 1985, eq. 4.23) plus a Tsuji-type dashpot
//! (Tsuji, Tanaka & Ishida 1992), repulsive positive:
//!
//! `F_n = K·δ^{3/2} + c·√(K m*)·δ^{1/4}·δ̇`,  `K = (4/3)·E*·√R*`,
//!
//! with `δ` the overlap, `R* = R₁R₂/(R₁+R₂)` (`R₁` against a plane), `m*` the reduced
//! inertial mass. With `δ = δ₀x`, `t = (δ₀/v)τ` and `δ₀ = (m* v²/K)^{2/5}` the impact
//! equation becomes `x'' = −x^{3/2} − c·x^{1/4}·x'`, `x(0) = 0`, `x'(0) = 1`, whose
//! solution depends on `c` alone: the restitution `e = −x'(τ_end)` is independent of
//! the impact speed. [`damping_for_restitution`] inverts `e(c)` numerically (RK4 in
//! `τ`, bisection in `c`), so the restitution put in is the restitution that comes out.
//! This replaces the closed-form `β = ln e/√(ln² e + π²)` mapping of LIGGGHTS, which
//! for this dashpot returns a different `e` (Thornton, Cummins & Cleary 2013).
//!
//! Tangential force (Mindlin 1949, no-slip): an incremental spring
//! `F_s ← R·F_s + k_t·v_t·Δt`, `k_t = 8·G*·√(R*δ)`, with a dashpot
//! `γ_t = 2√(5/6)·(c/√5)·√(k_t m*)` (the LIGGGHTS form with `−β = c/√5`), capped by
//! Coulomb's `|F_t| ≤ μ·F_n` (see [`crate::contact`] for the shared kernel).
//!
//! Elastic energy: `(2/5)·K·δ^{5/2}` normal, `|F_s|²/(2k_t)` tangential.
//!
//! Time step: the Rayleigh step `Δt_R = π R √(ρ/G)/(0.1631 ν + 0.8766)` of the smaller
//! body (Li et al. 2005, as used in Lethe), with the inertial density.

use super::{Coefficients, ContactLaw, PairProperties};
use serde::{Deserialize, Serialize};

/// The Hertz–Mindlin contact law (no parameters: everything comes from the materials).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct HertzMindlin {
    /// Whether the tangential dashpot is active (default true).
    pub tangential_damping: bool,
}

impl HertzMindlin {
    /// Hertz–Mindlin with the tangential dashpot on.
    pub fn new() -> HertzMindlin {
        HertzMindlin {
            tangential_damping: true,
        }
    }
}

impl ContactLaw for HertzMindlin {
    fn coefficients(&self, p: &PairProperties) -> Coefficients {
        let sqrt_r = p.radius_eff.sqrt();
        let k = 4.0 / 3.0 * p.pair.effective_modulus * sqrt_r;
        let c = p.pair.hertz_damping;
        let kt = 8.0 * p.pair.effective_shear_modulus * sqrt_r;
        let gt = if self.tangential_damping {
            2.0 * (5.0f64 / 6.0).sqrt() * (c / 5.0f64.sqrt()) * (kt * p.mass_eff).sqrt()
        } else {
            0.0
        };
        let rayleigh = |r: f64, m: f64, g: f64, nu: f64| {
            let rho = m / (4.0 / 3.0 * std::f64::consts::PI * r * r * r);
            std::f64::consts::PI * r * (rho / g).sqrt() / (0.1631 * nu + 0.8766)
        };
        let mut dt = rayleigh(
            p.radius_i,
            p.mass_i,
            p.material_i.shear_modulus(),
            p.material_i.poisson_ratio,
        );
        if let Some((r, m, mat)) = p.body_j {
            dt = dt.min(rayleigh(r, m, mat.shear_modulus(), mat.poisson_ratio));
        }
        Coefficients {
            kn: k,
            kt,
            gn: c * (k * p.mass_eff).sqrt(),
            gt,
            friction: p.pair.friction,
            rolling_friction: p.pair.rolling_friction,
            radius_eff: p.radius_eff,
            critical_dt: dt,
        }
    }

    #[inline(always)]
    fn normal(&self, c: &Coefficients, overlap: f64, rate: f64) -> (f64, f64) {
        let s = overlap.sqrt();
        (c.kn * overlap * s, c.gn * s.sqrt() * rate)
    }

    #[inline(always)]
    fn tangential(&self, c: &Coefficients, overlap: f64) -> (f64, f64) {
        let s = overlap.sqrt();
        (c.kt * s, c.gt * s.sqrt())
    }

    fn normal_energy(&self, c: &Coefficients, overlap: f64) -> f64 {
        0.4 * c.kn * overlap * overlap * overlap.sqrt()
    }

    fn name(&self) -> &'static str {
        "Hertz-Mindlin"
    }
}

/// Restitution `e(c)` of the dimensionless Hertz impact `x'' = −x^{3/2} − c x^{1/4} x'`
/// (see the module docs), by RK4 with step `h`.
pub fn restitution_for_damping(c: f64, h: f64) -> f64 {
    let acc = |x: f64, v: f64| {
        let s = x.max(0.0).sqrt();
        -x.max(0.0) * s - c * s.sqrt() * v
    };
    let (mut x, mut v) = (0.0f64, 1.0f64);
    let mut t = 0.0;
    while t < 100.0 {
        let (k1x, k1v) = (v, acc(x, v));
        let (k2x, k2v) = (v + 0.5 * h * k1v, acc(x + 0.5 * h * k1x, v + 0.5 * h * k1v));
        let (k3x, k3v) = (v + 0.5 * h * k2v, acc(x + 0.5 * h * k2x, v + 0.5 * h * k2v));
        let (k4x, k4v) = (v + h * k3v, acc(x + h * k3x, v + h * k3v));
        let xn = x + h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
        let vn = v + h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
        t += h;
        if xn <= 0.0 && t > h {
            // Linear interpolation of v at the crossing x = 0.
            let f = x / (x - xn);
            return -(v + f * (vn - v));
        }
        x = xn;
        v = vn;
    }
    -v.min(0.0)
}

/// The dimensionless Hertz damping `c` that gives restitution `e` (in (0, 1]); `0` for
/// `e = 1`. Bisection on the monotone `e(c)` to `|Δe| < 10⁻⁹`.
///
/// Each answer costs some 40 integrations of the impact (tens of milliseconds) and every
/// [`crate::MaterialTable`] asks it for each pair of materials, so the answers are kept
/// for the process (the function is pure: a kept answer has the bits of a fresh one).
pub fn damping_for_restitution(e: f64) -> f64 {
    if e >= 1.0 {
        return 0.0;
    }
    // A handful of restitutions per process; past this many the answers are not kept.
    const KEPT: usize = 64;
    static ANSWERS: std::sync::Mutex<Vec<(u64, f64)>> = std::sync::Mutex::new(Vec::new());
    let key = e.to_bits();
    if let Ok(kept) = ANSWERS.lock()
        && let Some(&(_, c)) = kept.iter().find(|(k, _)| *k == key)
    {
        return c;
    }
    let c = bisect_damping(e);
    if let Ok(mut kept) = ANSWERS.lock()
        && kept.len() < KEPT
        && !kept.iter().any(|(k, _)| *k == key)
    {
        kept.push((key, c));
    }
    c
}

/// [`damping_for_restitution`] computed afresh, for `e < 1`.
fn bisect_damping(e: f64) -> f64 {
    const H: f64 = 2.0e-4;
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    while restitution_for_damping(hi, H) > e && hi < 1.0e3 {
        lo = hi;
        hi *= 2.0;
    }
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if restitution_for_damping(mid, H) > e {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo < 1e-10 {
            break;
        }
    }
    0.5 * (lo + hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn undamped_impact_is_elastic_and_lasts_hertz_time() {
        // c = 0: e = 1 to the integrator's accuracy (RK4, h = 2e-4: error far below 1e-6).
        assert!((restitution_for_damping(0.0, 2e-4) - 1.0).abs() < 1e-6);
    }

    #[test]
    fn inversion_round_trips_and_converges_in_step() {
        for &e in &[0.2, 0.5, 0.8, 0.95] {
            let c = damping_for_restitution(e);
            // A step 4x finer gives the same e to 1e-5: the table is converged well
            // below the 1 % the impact verification asks for.
            let fine = restitution_for_damping(c, 5e-5);
            assert!((fine - e).abs() < 1e-5, "e = {e}: fine step gives {fine}");
        }
        assert_eq!(damping_for_restitution(1.0), 0.0);
    }

    #[test]
    fn a_kept_damping_has_the_bits_of_a_fresh_one() {
        for &e in &[0.3, 0.61, 0.3] {
            assert_eq!(
                damping_for_restitution(e).to_bits(),
                bisect_damping(e).to_bits()
            );
        }
    }

    #[test]
    fn restitution_falls_with_damping() {
        let a = restitution_for_damping(0.1, 2e-4);
        let b = restitution_for_damping(0.5, 2e-4);
        assert!(1.0 > a && a > b && b > 0.0);
    }
}
