//! Work-split sizes of the parallel loops, in one place.
//!
//! Results never depend on these sizes: every per-contact, per-bond and per-body term
//! is computed alone into its own slot, and every sum runs over a fixed order
//! (contact-list order per body, chunk order for counters and errors), so a loop
//! split in two gives the same bits as the loop run whole. The sizes only decide when
//! a loop is worth splitting: below them rayon runs it on one thread.
//!
//! That makes a determinism test on a small scene meaningless (it runs serially on
//! any thread count). [`set_divisor`] is the test hook: it divides every size (down to
//! one item), so that small scenes split over threads too and the parallel paths are
//! the ones compared. Each loop reads the size once, so changing the divisor while a
//! step runs (another test on another thread) cannot mix sizes within a loop.

use std::sync::atomic::{AtomicUsize, Ordering};

/// Bodies per work item in per-body loops (kick, drift, force sums, Verlet test).
pub const BODIES: usize = 4096;
/// Bodies per work item in the force summation.
pub const FORCE_SUMS: usize = 2048;
/// Contacts per work item in the contact kernels.
pub const CONTACTS: usize = 2048;
/// Bonds per work item in the bond cycle.
pub const BONDS: usize = 1024;
/// Mesh candidates per work item.
pub const MESH: usize = 256;
/// Clumps per work item in the clump integration.
pub const CLUMPS: usize = 256;
/// Bodies per work item in the neighbour search.
pub const SEARCH: usize = 512;

static DIVISOR: AtomicUsize = AtomicUsize::new(1);

/// Divides every split size by `divisor` (≥ 1; 1 restores them), for tests: with
/// `set_divisor(1 << 20)` every loop of more than one item splits. Results do not
/// change (module docs); only how the work is spread does.
pub fn set_divisor(divisor: usize) {
    DIVISOR.store(divisor.max(1), Ordering::Relaxed);
}

/// The split size for a loop whose base size is `base` (≥ 1).
#[inline]
pub(crate) fn len(base: usize) -> usize {
    (base / DIVISOR.load(Ordering::Relaxed)).max(1)
}
