//! [`BudgetAlloc`]: the fuzz harnesses' global allocator. It is the system allocator,
//! and on a thread inside a [`BudgetAlloc::limited`] scope it also counts the bytes
//! that thread allocates and refuses an allocation that would take the count past the
//! scope's limit.
//!
//! Invariants (each guarded by a test in `tests/tests/fuzz.rs`):
//! - **Only the limited thread is ever refused.** Every other thread (the test
//!   harness's main thread, a test waiting for its turn, an output-capture buffer)
//!   allocates exactly as with [`System`]. A process-wide cap, as the `cap` crate
//!   gives, lets a target at its budget starve those threads: libtest's main thread
//!   then fails to allocate the next test's name and the whole test binary aborts,
//!   with no input named.
//! - **The count is the thread's own, from zero.** It is the net of the bytes that
//!   thread allocated and freed since the scope began (negative when it frees more
//!   than it took, which gives it that much more room). A limit set as "live bytes of
//!   the process now, plus the budget" instead moves with every other thread: when one
//!   freed memory between the reading and the setting, a reservation one byte over
//!   the budget was granted.
//! - **State is thread-local and never dropped.** The four cells are `const`
//!   initialised and have no destructor, so reading them inside the allocator neither
//!   allocates nor fails, also while a thread is being torn down.
//!
//! Memory a limited thread allocates and another thread frees stays counted against
//! the first (conservative). Work a target hands to other threads is not counted on
//! them: [`super::check`] therefore runs each target on a one-thread rayon pool whose
//! worker is the limited thread, so that a world stepped in parallel is counted whole.

// The one module of the workspace with `unsafe` (tests/Cargo.toml says why).
#![allow(unsafe_code)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

thread_local! {
    /// Whether this thread is inside a [`BudgetAlloc::limited`] scope.
    static LIMITED: Cell<bool> = const { Cell::new(false) };
    /// Net bytes this thread allocated since its scope began.
    static NET: Cell<isize> = const { Cell::new(0) };
    /// Bytes this thread may hold net within its scope.
    static LIMIT: Cell<isize> = const { Cell::new(isize::MAX) };
    /// Allocations (and growing reallocations) this thread made since its scope began.
    static COUNT: Cell<u64> = const { Cell::new(0) };
}

/// The system allocator with a per-thread byte budget (see the module's invariants).
/// Install it as `#[global_allocator]` in a harness; without it installed,
/// [`BudgetAlloc::limited`] scopes count nothing and refuse nothing.
#[derive(Debug, Default)]
pub struct BudgetAlloc;

impl BudgetAlloc {
    /// The allocator (a unit: its state is each thread's).
    pub const fn new() -> Self {
        Self
    }

    /// Runs `f` with this thread limited to `bytes` net bytes of new allocation: an
    /// allocation past it fails (a fallible one returns its error, an infallible one
    /// aborts the process). The previous state is restored afterwards, also when `f`
    /// panics. Scopes nest: the inner limit applies to the inner count.
    pub fn limited<R>(&self, bytes: usize, f: impl FnOnce() -> R) -> R {
        // on the way out the outer scope's counts take the inner one's
        struct Restore(bool, isize, isize, u64);
        impl Drop for Restore {
            fn drop(&mut self) {
                LIMITED.set(self.0);
                NET.set(self.1.saturating_add(NET.get()));
                LIMIT.set(self.2);
                COUNT.set(self.3.saturating_add(COUNT.get()));
            }
        }
        let _restore = Restore(LIMITED.get(), NET.get(), LIMIT.get(), COUNT.get());
        NET.set(0);
        COUNT.set(0);
        LIMIT.set(isize::try_from(bytes).unwrap_or(isize::MAX));
        LIMITED.set(true);
        f()
    }

    /// Lifts the limit of the calling thread for the rest of its scope (a panic hook
    /// calls it, so that reporting a panic may allocate whatever it needs).
    pub fn lift_on_this_thread(&self) {
        LIMITED.set(false);
    }

    /// Whether the calling thread is limited now.
    pub fn is_limited(&self) -> bool {
        LIMITED.get()
    }

    /// Allocations the calling thread has made in its current [`BudgetAlloc::limited`]
    /// scope: `alloc`, `alloc_zeroed` and every `realloc` that grows a block (what a
    /// steady-state loop should not do at all).
    pub fn allocations(&self) -> u64 {
        COUNT.get()
    }

    /// Takes `size` more bytes from the calling thread's budget, or refuses them.
    #[inline]
    fn take(size: usize) -> bool {
        if !LIMITED.get() {
            return true;
        }
        let size = isize::try_from(size).unwrap_or(isize::MAX);
        let net = NET.get().saturating_add(size);
        if net > LIMIT.get() {
            return false;
        }
        NET.set(net);
        COUNT.set(COUNT.get() + 1);
        true
    }

    /// A fresh block of `size` bytes from `forward` (the system allocator) if the budget
    /// takes it: null when refused, and the bytes given back when the system fails.
    #[inline]
    fn counted(size: usize, forward: impl FnOnce() -> *mut u8) -> *mut u8 {
        if !Self::take(size) {
            return std::ptr::null_mut();
        }
        let p = forward();
        if p.is_null() {
            Self::give(size);
        }
        p
    }

    /// Gives `size` bytes back to the calling thread's budget.
    #[inline]
    fn give(size: usize) {
        if LIMITED.get() {
            let size = isize::try_from(size).unwrap_or(isize::MAX);
            NET.set(NET.get().saturating_sub(size));
        }
    }
}

// SAFETY: every call is forwarded to `System` with the same layout and pointer; the
// bookkeeping only decides whether to forward an allocation, and touches nothing but
// this thread's `const` cells.
unsafe impl GlobalAlloc for BudgetAlloc {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // SAFETY: the caller's layout contract is passed on unchanged.
        Self::counted(layout.size(), || unsafe { System.alloc(layout) })
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        // SAFETY: as for `alloc`.
        Self::counted(layout.size(), || unsafe { System.alloc_zeroed(layout) })
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` was allocated by `System` (every allocation is forwarded).
        unsafe { System.dealloc(ptr, layout) };
        Self::give(layout.size());
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let old = layout.size();
        if new_size > old && !Self::take(new_size - old) {
            return std::ptr::null_mut();
        }
        // SAFETY: as for `dealloc`; `new_size` is the caller's, checked by it.
        let p = unsafe { System.realloc(ptr, layout, new_size) };
        match (p.is_null(), new_size > old) {
            (true, true) => Self::give(new_size - old),
            (false, false) => Self::give(old - new_size),
            _ => {}
        }
        p
    }
}
