//! How [`crate::EddyProblem::solve_with`] solves the complex system `(K + jωM_σ) a = f`:
//! [`EmSolver`].
//!
//! - **Direct**: exact to round-off, the choice in 2D. In 2D the `LDLᵀ` of the
//!   real-equivalent quasi-definite form ([`fem_core::ComplexSymmetricLdlt`]: 1.2·10⁵
//!   P2 unknowns in 2.1 s, 2.7× faster than the LU; 1.1·10⁵ P1 in 1.6 s), handing the system to the LU if
//!   its assumption (`K` positive definite) fails; in 3D the sparse LU
//!   ([`fem_core::ComplexLu`]). Before factorising, the factor's size is estimated and
//!   refused by [`crate::EmError::FactorTooLarge`] above a memory budget
//!   ([`DEFAULT_MEMORY_BUDGET`] unless given): in 2D exactly, from the `LDLᵀ`'s symbolic
//!   analysis; in 3D, where the factor of the Nédélec system grows like `n^{4/3}` or
//!   faster (0.78 GB estimated at 32,680 edges, about twice that measured), from the
//!   symbolic Cholesky analysis of the pattern (the fill of LU with partial pivoting is
//!   at least that of `L` and `U = Lᵀ` with the same ordering; 16 bytes per complex
//!   value and 8 per index).
//! - **Iterative** (3D only): COCG ([`fem_core::cocg()`]), the conjugate gradient method
//!   of complex-symmetric matrices, preconditioned by the Hiptmair–Xu auxiliary-space
//!   preconditioner ([`fem_core::HiptmairXu`]) built from the real SPD matrix
//!   `K_ν + M_reg + ωM_σ`. It needs the gauge regularisation to be positive (the
//!   preconditioner's gradient space is then definite in the air). Its iteration count
//!   depends little on the mesh size (25 → 30 iterations from 4³ to 8³ cubes in the
//!   tests), and its memory is that of the nodal factors, a small fraction of LU's.
//!   The relative residual `rtol` is a speed–accuracy knob; `docs/speed-accuracy-em.md`
//!   measures it against the direct solve.

use fem_core::hiptmair_xu::Cycle;

/// The default memory budget of a direct factorisation, bytes (4 GiB: a sixth of this
/// project's 24 GiB reference machine, so that a factor, its workspace and the rest of a
/// run fit together).
pub const DEFAULT_MEMORY_BUDGET: f64 = 4.0 * 1024.0 * 1024.0 * 1024.0;

/// The default relative residual of the iterative solver: its Joule power then differs
/// from the direct solve's by less than 1e-6 relative on the verification meshes
/// (`docs/speed-accuracy-em.md`), far below the discretisation error.
pub const DEFAULT_RTOL: f64 = 1e-8;

/// The default iteration limit of the iterative solver (the tests converge in 20–60).
pub const DEFAULT_MAX_ITER: usize = 1000;

/// Which solver [`crate::EddyProblem::solve_with`] uses.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[non_exhaustive]
pub enum EmSolver {
    /// Direct in 2D; iterative ([`EmSolver::iterative`]'s defaults) in 3D.
    #[default]
    Auto,
    /// A direct factorisation (`LDLᵀ` of the real-equivalent form in 2D, LU in 3D; see
    /// the module docs), refused before factorising when its estimated size exceeds
    /// `memory_budget` bytes.
    Direct {
        /// Largest admissible factor, bytes (> 0).
        memory_budget: f64,
    },
    /// The sparse LU ([`fem_core::ComplexLu`]) in 2D too: what the 2D `LDLᵀ` hands a
    /// system to when its assumption fails, and its reference in the benchmarks. Refused
    /// like [`EmSolver::Direct`] above `memory_budget` bytes (the LU's lower-bound
    /// estimate).
    Lu {
        /// Largest admissible factor, bytes (> 0).
        memory_budget: f64,
    },
    /// COCG preconditioned by Hiptmair–Xu (3D only).
    Iterative {
        /// Relative residual `‖f − Aa‖/‖f‖` to reach, in (0, 1).
        rtol: f64,
        /// Iteration limit (≥ 1).
        max_iter: usize,
        /// How the preconditioner combines its smoother and auxiliary corrections.
        cycle: Cycle,
    },
}

impl EmSolver {
    /// The direct solver with [`DEFAULT_MEMORY_BUDGET`].
    pub fn direct() -> EmSolver {
        EmSolver::Direct {
            memory_budget: DEFAULT_MEMORY_BUDGET,
        }
    }
    /// The sparse LU with [`DEFAULT_MEMORY_BUDGET`].
    pub fn lu() -> EmSolver {
        EmSolver::Lu {
            memory_budget: DEFAULT_MEMORY_BUDGET,
        }
    }
    /// The iterative solver with [`DEFAULT_RTOL`], [`DEFAULT_MAX_ITER`] and the
    /// multiplicative cycle (about half the additive cycle's iterations for a little more
    /// work each).
    pub fn iterative() -> EmSolver {
        EmSolver::Iterative {
            rtol: DEFAULT_RTOL,
            max_iter: DEFAULT_MAX_ITER,
            cycle: Cycle::Multiplicative,
        }
    }
}

/// The estimated size of the sparse LU factor of a matrix of pattern `pattern`, bytes:
/// `2 nnz(L) (16 + 8)` from the symbolic Cholesky analysis (see the module docs).
pub fn estimated_factor_bytes(pattern: &fem_core::CscMatrix) -> crate::Result<f64> {
    let nnz = fem_core::cholesky_factor_nonzeros(pattern)?;
    Ok(2.0 * nnz as f64 * 24.0)
}
