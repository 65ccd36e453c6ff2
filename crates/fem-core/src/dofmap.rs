//! The degree-of-freedom map seen by assembly: which global DOFs a cell touches, and
//! with which sign.
//!
//! A Lagrange space ([`crate::FunctionSpace`]) has all signs +1. An edge space
//! ([`crate::EdgeSpace`]) has one DOF per global edge, and a cell's local basis function
//! of edge `(a, b)` is the global one times `s = ±1` (the sign of the local edge against
//! the global orientation, lower to higher node number: [`crate::EdgeMap`]). A kernel
//! computes its local matrix `A_K` in the local orientation; the scatter adds
//! `s_i s_j A_K[i, j]` to the global entry `(dof_i, dof_j)`, and `s_i b_K[i]` to a
//! vector. The pattern ([`crate::assembly::pattern`]) and the thread-count-independent
//! scatter of [`crate::assembly`] work through this trait alone.

/// The cell-to-DOF map of a function space (with orientation signs).
pub trait DofMap: Sync {
    /// Number of global DOFs.
    fn n_dofs(&self) -> usize;
    /// Number of cells.
    fn n_cells(&self) -> usize;
    /// Local DOFs per cell.
    fn dofs_per_cell(&self) -> usize;
    /// Global DOFs of cell `c`, in local order.
    fn cell_dofs(&self, c: usize) -> &[usize];
    /// Signs (±1) of the local basis functions of cell `c` against the global ones, or
    /// `None` when all are +1 (Lagrange spaces).
    fn cell_signs(&self, c: usize) -> Option<&[f64]>;
}

/// A shared space is a DOF map (so `pattern(&arc_space)` works as before).
impl<T: DofMap + Send + ?Sized> DofMap for std::sync::Arc<T> {
    fn n_dofs(&self) -> usize {
        (**self).n_dofs()
    }
    fn n_cells(&self) -> usize {
        (**self).n_cells()
    }
    fn dofs_per_cell(&self) -> usize {
        (**self).dofs_per_cell()
    }
    fn cell_dofs(&self, c: usize) -> &[usize] {
        (**self).cell_dofs(c)
    }
    fn cell_signs(&self, c: usize) -> Option<&[f64]> {
        (**self).cell_signs(c)
    }
}
