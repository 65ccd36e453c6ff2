//! Time integration of `M T' + A(T) T = b(T, t)`.
//!
//! With `Δt = t¹ − t⁰` (Hairer & Wanner 1996, §IV.3 and §V.1; Thomée 2006, ch. 7–8):
//!
//! ```text
//! backward Euler   (M/Δt + A¹) T¹ = M/Δt T⁰ + b¹
//! Crank–Nicolson   (M/Δt + ½A¹) T¹ = M/Δt T⁰ − ½A⁰T⁰ + ½(b⁰ + b¹)
//! BDF2             (a₀M/Δt + A¹) T¹ = M/Δt (a₁T⁰ − a₂T⁻¹) + b¹,
//!                  ω = Δt/Δt_prev, a₀ = (1+2ω)/(1+ω), a₁ = 1+ω, a₂ = ω²/(1+ω)
//! ```
//!
//! (`A¹ = A(T¹)`, `b¹ = b(T¹, t¹)`; Picard iteration on `T¹` when the problem is
//! nonlinear.) With a temperature-dependent capacity every `M T` above is the heat
//! content `E(T)` of the enthalpy form (see [`crate::problem`]): e.g. BDF2
//! `(a₀E(T¹) − a₁E(T⁰) + a₂E(T⁻¹))/Δt + A¹T¹ = b¹`, iterated to convergence within the step.
//! Crank–Nicolson is A- but not L-stable: its amplification factor tends to
//! −1 for stiff modes, so discontinuous data (a coil switching on, a sudden surface
//! condition) ring for many steps when `Δt` is far above the diffusive time `h²/α`. The
//! damped start (Rannacher 1984; Luskin & Rannacher 1982) takes the first
//! `damped_steps` steps with backward Euler. BDF2 starts with one backward-Euler step.
//!
//! [`HeatSolver::step`] takes the step the caller chooses (BDF2 accepts a varying step);
//! [`HeatSolver::advance_adaptive`] chooses it by step doubling (Hairer, Nørsett &
//! Wanner 1993, §II.4): one step of `Δt` and two of `Δt/2` from the same state give the
//! error estimate `e = max|T_{Δt/2} − T_{Δt}| / (2^p − 1)` (`p` the order); the step is
//! accepted when `e ≤ tol` (keeping the two half steps) and the next one is
//! `Δt·clamp(0.9 (tol/e)^{1/(p+1)}, 0.2, 5)`.
//!
//! **The chord iteration.** When the only nonlinearity is surface radiation (constant
//! conductivities and capacities), a step solves `S(T) T = r(T)` with
//! `S = c_m M/Δt + θA(T)` by the chord (simplified Newton) iteration
//! `T_{k+1} = T_k + S*⁻¹ (r(T_k) − S(T_k) T_k)` (Kelley 1995, §5.4), where `S*` is a
//! factor of `S` at an earlier iterate, kept across iterations and steps: each
//! iteration costs the radiation matrix, two sparse products and the triangular
//! solves, not a factorisation. `S*` is refreshed at the current iterate when `c_m/Δt`
//! or `θ` change, every `CHORD_REFRESH` (5) iterations of a step, and whenever a
//! correction shrinks by less than half (then the iteration is Picard's). Its fixed
//! point is Picard's: the same tolerance on the correction ends both.
//! [`HeatProblem::with_full_reassembly`] restores Picard with the whole operator
//! reassembled and factorised at every iteration.

use crate::error::{HeatError, Result};
use crate::history::TemperatureHistory;
use crate::problem::{HeatProblem, lift};
use fem_core::{CscMatrix, LinearSolver, ScalarField};
use serde::{Deserialize, Serialize};

/// Time-integration scheme.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Scheme {
    /// First order, L-stable.
    BackwardEuler,
    /// Second order, A-stable; the first `damped_steps` steps are backward Euler.
    CrankNicolson {
        /// Backward-Euler steps at the start (0: plain Crank–Nicolson; 2–4 recommended).
        damped_steps: usize,
    },
    /// Second-order backward differentiation, L-stable (variable step; BE first step).
    Bdf2,
}

/// Controls of [`HeatSolver::advance_adaptive`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Adaptive {
    /// Accepted local error estimate, K (maximum over the DOFs).
    pub tol: f64,
    /// Smallest step, s (a step this small is accepted whatever its error).
    pub dt_min: f64,
    /// Largest step, s.
    pub dt_max: f64,
}

/// What [`HeatSolver::advance_adaptive`] did.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct AdaptiveReport {
    /// Accepted steps (each made of two half steps).
    pub accepted: usize,
    /// Rejected trial steps.
    pub rejected: usize,
    /// The accepted step sizes, s.
    pub steps: Vec<f64>,
    /// Warnings met.
    pub warnings: Vec<String>,
}

struct Snapshot {
    time: f64,
    steps: usize,
    t: Vec<f64>,
    t_prev: Option<(Vec<f64>, f64)>,
}

/// What one step did.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct StepInfo {
    /// Picard iterations (1 for a linear problem).
    pub iterations: usize,
    /// Warnings, e.g. a moving source that jumps more than an element in one step.
    pub warnings: Vec<String>,
}

/// The state of a transient solve: time, temperatures (°C at the DOFs), history.
pub struct HeatSolver {
    problem: HeatProblem,
    scheme: Scheme,
    time: f64,
    steps: usize,
    t: Vec<f64>,
    t_prev: Option<(Vec<f64>, f64)>,
    /// `A⁰T⁰ − b⁰` at the current time (Crank–Nicolson), if known.
    explicit: Option<Vec<f64>>,
    /// Factorised system of a linear problem, keyed by (mass factor, θ) bits.
    cached: Option<((u64, u64), LinearSolver, CscMatrix)>,
    /// The factor of a nonlinear problem's iteration matrix, keyed by (mass factor, θ)
    /// bits: the chord iteration's fixed factor (constant capacity), or the last Picard
    /// iteration's (temperature-dependent capacity). Every iteration has the same
    /// pattern, so a new factor reuses the symbolic analysis
    /// ([`LinearSolver::refactor`]).
    nonlinear: Option<((u64, u64), LinearSolver)>,
}

impl std::fmt::Debug for HeatSolver {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("HeatSolver")
            .field("scheme", &self.scheme)
            .field("time", &self.time)
            .field("steps", &self.steps)
            .finish()
    }
}

impl HeatSolver {
    /// Starts at time `t0` (s) from the initial temperature field `initial` (°C), sampled at
    /// the DOF points; Dirichlet DOFs take their boundary values.
    pub fn new(
        problem: HeatProblem,
        scheme: Scheme,
        initial: &dyn ScalarField,
        t0: f64,
    ) -> Result<HeatSolver> {
        crate::error::finite("t0", t0)?;
        let mut t: Vec<f64> = problem
            .space
            .dof_points()
            .iter()
            .map(|p| initial.value(p, t0))
            .collect();
        for (i, v) in t.iter_mut().enumerate() {
            if problem.fixed[i] {
                *v = problem.dirichlet[i];
            }
            if !v.is_finite() {
                return Err(problem.non_finite(0, t0, i));
            }
        }
        Ok(HeatSolver {
            problem,
            scheme,
            time: t0,
            steps: 0,
            t,
            t_prev: None,
            explicit: None,
            cached: None,
            nonlinear: None,
        })
    }

    /// Current time, s.
    pub fn time(&self) -> f64 {
        self.time
    }
    /// Steps taken.
    pub fn steps(&self) -> usize {
        self.steps
    }
    /// Temperatures at the DOFs, °C.
    pub fn temperature(&self) -> &[f64] {
        &self.t
    }
    /// The problem.
    pub fn problem(&self) -> &HeatProblem {
        &self.problem
    }

    /// Advances by `dt` s.
    pub fn step(&mut self, dt: f64) -> Result<StepInfo> {
        crate::error::positive("dt", dt)?;
        let p = &self.problem;
        let mut info = StepInfo::default();
        let jump = p.source_speed * dt;
        if p.source.is_some() && jump > p.min_cell_size {
            info.warnings.push(format!(
                "step {}: the source moves {jump:.3e} m in one step, more than the smallest element ({:.3e} m); the heat track is not resolved",
                self.steps + 1,
                p.min_cell_size
            ));
        }
        let t1 = self.time + dt;
        // (mass factor c_m, θ, history vector h) so that (c_m M/Δt + θA¹)T¹ = M/Δt h + θb¹ − (1−θ)(A⁰T⁰ − b⁰)
        let (cm, theta, hist): (f64, f64, Vec<f64>) = match self.scheme {
            Scheme::BackwardEuler => (1.0, 1.0, self.t.clone()),
            Scheme::CrankNicolson { damped_steps } if self.steps < damped_steps => {
                (1.0, 1.0, self.t.clone())
            }
            Scheme::CrankNicolson { .. } => (1.0, 0.5, self.t.clone()),
            Scheme::Bdf2 => match &self.t_prev {
                None => (1.0, 1.0, self.t.clone()),
                Some((tp, dtp)) => {
                    let w = dt / dtp;
                    let a0 = (1.0 + 2.0 * w) / (1.0 + w);
                    let a1 = 1.0 + w;
                    let a2 = w * w / (1.0 + w);
                    (
                        a0,
                        1.0,
                        self.t
                            .iter()
                            .zip(tp)
                            .map(|(x, y)| a1 * x - a2 * y)
                            .collect(),
                    )
                }
            },
        };
        let n = self.t.len();
        let variable = p.capacity_varies;
        let mut base = vec![0.0; n];
        if variable {
            // the same history in enthalpy: E(T⁰), or a₁E(T⁰) − a₂E(T⁻¹) for BDF2
            base = p.enthalpy_vector(&self.t);
            if let (Scheme::Bdf2, Some((tp, dtp))) = (self.scheme, &self.t_prev) {
                let w = dt / dtp;
                let (a1, a2) = (1.0 + w, w * w / (1.0 + w));
                let ep = p.enthalpy_vector(tp);
                base.iter_mut()
                    .zip(&ep)
                    .for_each(|(x, y)| *x = a1 * *x - a2 * y);
            }
        } else {
            p.mass.mul_vec_sym(&hist, &mut base);
        }
        base.iter_mut().for_each(|v| *v /= dt);
        if theta < 1.0 {
            let e = match self.explicit.take() {
                Some(e) => e,
                None => {
                    explicit_part(p, &self.t, self.time).map_err(|e| e.at_step(self.steps + 1))?
                }
            };
            for i in 0..n {
                base[i] -= (1.0 - theta) * e[i];
            }
        }
        let f1 = p.source_rhs(t1).map_err(|e| e.at_step(self.steps + 1))?;
        let mut guess = self.t.clone();
        let mut change = f64::INFINITY;
        let mut prev_change = f64::INFINITY;
        let mut it = 0;
        let iterate = !p.linear || variable;
        let mut mass_now: Option<CscMatrix> = None;
        while it < p.picard_max {
            it += 1;
            let b1 = {
                let mut g = p.boundary_rhs(&guess)?;
                g.iter_mut().zip(&f1).for_each(|(x, y)| *x += y);
                g
            };
            let mut r: Vec<f64> = base.iter().zip(&b1).map(|(x, y)| x + theta * y).collect();
            if variable {
                // modified Picard: r += c_m/Δt (M_C T* − E(T*))
                let mc = p.capacity_matrix(&guess);
                let e = p.enthalpy_vector(&guess);
                let mut mt = vec![0.0; n];
                mc.mul_vec_sym(&guess, &mut mt);
                for i in 0..n {
                    r[i] += cm / dt * (mt[i] - e[i]);
                }
                mass_now = Some(mc);
            }
            let new = if p.linear && !variable {
                let key = ((cm / dt).to_bits(), theta.to_bits());
                if self.cached.as_ref().is_none_or(|c| c.0 != key) {
                    let a = p
                        .constant_operator
                        .as_ref()
                        .ok_or(HeatError::InvalidParameter {
                            field: "operator",
                            value: 0.0,
                            reason: "linear problem without its operator",
                        })?;
                    let mut s =
                        p.mass
                            .lin_comb(cm / dt, theta, a)
                            .ok_or(HeatError::InvalidParameter {
                                field: "operator pattern",
                                value: 0.0,
                                reason: "mass and operator patterns differ",
                            })?;
                    let coupling = s.eliminate(&p.fixed);
                    let solver = LinearSolver::new(&s, p.solver)?;
                    self.cached = Some((key, solver, coupling));
                }
                let (_, solver, coupling) =
                    self.cached.as_ref().ok_or(HeatError::InvalidParameter {
                        field: "cache",
                        value: 0.0,
                        reason: "missing factor",
                    })?;
                lift(coupling, &p.fixed, &p.dirichlet, &mut r);
                let mut x = guess.clone();
                solver
                    .solve_into(&r, &mut x)
                    .map_err(|e| p.solver_error(e, self.steps + 1, t1))?;
                x
            } else {
                let a = match &p.constant_operator {
                    Some(a) => a.clone(),
                    None => p.operator_matrix(&guess)?,
                };
                let mut s = mass_now
                    .as_ref()
                    .unwrap_or(&p.mass)
                    .lin_comb(cm / dt, theta, &a)
                    .ok_or(HeatError::InvalidParameter {
                        field: "operator pattern",
                        value: 0.0,
                        reason: "mass and operator patterns differ",
                    })?;
                let key = ((cm / dt).to_bits(), theta.to_bits());
                if p.full_reassembly {
                    p.solve_with_dirichlet(s, r, self.steps + 1, t1)?
                } else if !variable && p.fixed_operator.is_some() {
                    // The chord iteration (module docs): the correction of the residual
                    // R(T*) = r(T*) − S(T*) T* through a kept factor of S, refreshed
                    // when (c_m, θ) change and every CHORD_REFRESH iterations of a step.
                    let mut res = r;
                    let (mut mt, mut at) = (vec![0.0; n], vec![0.0; n]);
                    p.mass.mul_vec_sym(&guess, &mut mt);
                    a.mul_vec_sym(&guess, &mut at);
                    for i in 0..n {
                        res[i] -= cm / dt * mt[i] + theta * at[i];
                        if p.fixed[i] {
                            // the iterate holds the Dirichlet values: no correction
                            res[i] = 0.0;
                        }
                    }
                    let fresh = self.nonlinear.as_ref().is_some_and(|(k, _)| *k == key);
                    // the last correction shrank by less than half: the kept factor is
                    // too far from S(T*), so take a Picard step with a fresh one
                    let slow = it > 2 && change > 0.5 * prev_change;
                    if !fresh || slow || (it > 1 && (it - 1).is_multiple_of(CHORD_REFRESH)) {
                        s.eliminate(&p.fixed);
                        refactor_into(&mut self.nonlinear, key, &s, p.solver)?;
                    }
                    let solver = factor_of(&self.nonlinear)?;
                    let mut d = vec![0.0; n];
                    solver
                        .solve_into(&res, &mut d)
                        .map_err(|e| p.solver_error(e, self.steps + 1, t1))?;
                    guess.iter().zip(&d).map(|(t, d)| t + d).collect()
                } else {
                    // Same elimination as `solve_with_dirichlet`; the factor's symbolic
                    // analysis is the previous iteration's (every iteration and step
                    // has the pattern of `p.pattern`).
                    let coupling = s.eliminate(&p.fixed);
                    lift(&coupling, &p.fixed, &p.dirichlet, &mut r);
                    refactor_into(&mut self.nonlinear, key, &s, p.solver)?;
                    let mut x = guess.clone();
                    factor_of(&self.nonlinear)?
                        .solve_into(&r, &mut x)
                        .map_err(|e| p.solver_error(e, self.steps + 1, t1))?;
                    x
                }
            };
            prev_change = change;
            change =
                picard_change(&new, &guess).map_err(|dof| p.non_finite(self.steps + 1, t1, dof))?;
            guess = new;
            if !iterate || change < p.picard_tol {
                break;
            }
        }
        if iterate && change >= p.picard_tol {
            return Err(HeatError::NotConverged {
                step: self.steps + 1,
                time: t1,
                change,
                iterations: it,
            });
        }
        info.iterations = it;
        let old = std::mem::replace(&mut self.t, guess);
        self.t_prev = Some((old, dt));
        self.time = t1;
        self.steps += 1;
        // the explicit part at the new time is needed by a following Crank–Nicolson step
        self.explicit = None;
        Ok(info)
    }

    /// Takes `n` steps of `dt`, pushing the state into `history` every `every` steps
    /// (and the initial state if the history is empty). Returns the warnings met.
    pub fn run(
        &mut self,
        dt: f64,
        n: usize,
        every: usize,
        history: &mut TemperatureHistory,
    ) -> Result<Vec<String>> {
        if history.is_empty() {
            history.push(self.time, self.t.clone())?;
        }
        let mut warnings = Vec::new();
        for k in 0..n {
            let info = self.step(dt)?;
            if warnings.is_empty() {
                warnings.extend(info.warnings);
            }
            if (k + 1) % every.max(1) == 0 {
                history.push(self.time, self.t.clone())?;
            }
        }
        Ok(warnings)
    }
}

impl HeatSolver {
    fn snapshot(&self) -> Snapshot {
        Snapshot {
            time: self.time,
            steps: self.steps,
            t: self.t.clone(),
            t_prev: self.t_prev.clone(),
        }
    }

    fn restore(&mut self, s: Snapshot) {
        self.time = s.time;
        self.steps = s.steps;
        self.t = s.t;
        self.t_prev = s.t_prev;
        self.explicit = None;
    }

    fn order(&self) -> i32 {
        match self.scheme {
            Scheme::BackwardEuler => 1,
            Scheme::CrankNicolson { damped_steps } if self.steps < damped_steps => 1,
            Scheme::CrankNicolson { .. } => 2,
            Scheme::Bdf2 => 2,
        }
    }

    /// Advances to `t_end` with steps chosen by step doubling (see the module docs),
    /// starting with `dt0`. Returns the accepted steps; `history`, if given, receives
    /// every accepted state.
    pub fn advance_adaptive(
        &mut self,
        t_end: f64,
        dt0: f64,
        ctl: Adaptive,
        mut history: Option<&mut TemperatureHistory>,
    ) -> Result<AdaptiveReport> {
        crate::error::positive("adaptive.tol", ctl.tol)?;
        crate::error::positive("adaptive.dt_min", ctl.dt_min)?;
        crate::error::positive("adaptive.dt_max", ctl.dt_max)?;
        crate::error::positive("dt0", dt0)?;
        let mut rep = AdaptiveReport::default();
        let mut dt = dt0.clamp(ctl.dt_min, ctl.dt_max);
        while t_end - self.time > 1e-12 * t_end.abs().max(1.0) {
            let h = dt.min(t_end - self.time);
            let p = self.order();
            let start = self.snapshot();
            self.step(h)?;
            let big = self.t.clone();
            self.restore(start);
            let start = self.snapshot();
            let i1 = self.step(0.5 * h)?;
            let i2 = self.step(0.5 * h)?;
            let e = self
                .t
                .iter()
                .zip(&big)
                .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()))
                / (2f64.powi(p) - 1.0);
            let factor = if e > 0.0 {
                (0.9 * (ctl.tol / e).powf(1.0 / (p as f64 + 1.0))).clamp(0.2, 5.0)
            } else {
                5.0
            };
            if e <= ctl.tol || h <= ctl.dt_min * (1.0 + 1e-12) {
                rep.accepted += 1;
                rep.steps.push(h);
                for w in i1.warnings.into_iter().chain(i2.warnings) {
                    if rep.warnings.len() < 10 {
                        rep.warnings.push(w);
                    }
                }
                if let Some(hist) = history.as_deref_mut() {
                    hist.push(self.time, self.t.clone())?;
                }
                dt = (h * factor).clamp(ctl.dt_min, ctl.dt_max);
            } else {
                self.restore(start);
                rep.rejected += 1;
                dt = (h * factor).max(ctl.dt_min);
            }
        }
        Ok(rep)
    }
}

/// `A(T)T − b(T, t)`.
fn explicit_part(p: &HeatProblem, t: &[f64], time: f64) -> Result<Vec<f64>> {
    let a = match &p.constant_operator {
        Some(a) => a.clone(),
        None => p.operator_matrix(t)?,
    };
    let mut at = vec![0.0; t.len()];
    a.mul_vec_sym(t, &mut at);
    let mut b = p.boundary_rhs(t)?;
    let f = p.source_rhs(time)?;
    b.iter_mut().zip(&f).for_each(|(x, y)| *x += y);
    Ok(at.iter().zip(&b).map(|(x, y)| x - y).collect())
}

/// Iterations of the chord iteration within a step between refreshes of its factor: a
/// factor from a few iterations back still contracts (the radiation part of `S` is a
/// small share of `c_m M/Δt + θK`), and a refresh after five bounds the slowdown when
/// it does not.
const CHORD_REFRESH: usize = 5;

/// Factorises `s` into `slot` under `key`, reusing the symbolic analysis of the factor
/// already there (every iteration matrix has the problem's pattern).
fn refactor_into(
    slot: &mut Option<((u64, u64), LinearSolver)>,
    key: (u64, u64),
    s: &CscMatrix,
    options: fem_core::SolverOptions,
) -> Result<()> {
    match slot {
        Some((k, solver)) => {
            solver.refactor(s)?;
            *k = key;
        }
        None => *slot = Some((key, LinearSolver::new(s, options)?)),
    }
    Ok(())
}

/// The factor in `slot`.
fn factor_of(slot: &Option<((u64, u64), LinearSolver)>) -> Result<&LinearSolver> {
    slot.as_ref()
        .map(|(_, s)| s)
        .ok_or(HeatError::InvalidParameter {
            field: "cache",
            value: 0.0,
            reason: "missing factor",
        })
}

/// One Picard iterate's check, shared by the FE solver and the column: the largest
/// change from the previous iterate, K, or the first DOF whose temperature is not
/// finite (each caller names it: [`HeatProblem::non_finite`], the column's depth).
pub(crate) fn picard_change(new: &[f64], guess: &[f64]) -> std::result::Result<f64, usize> {
    if let Some(i) = new.iter().position(|v| !v.is_finite()) {
        return Err(i);
    }
    Ok(new
        .iter()
        .zip(guess)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs())))
}
