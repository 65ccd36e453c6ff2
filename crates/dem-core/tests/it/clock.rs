//! Simulated time accumulates across a change of the time step. It used to be
//! recomputed as `steps × Δt` with the current step, so changing `Δt` mid-run (after
//! mass scaling, say) rewrote the elapsed time that the bond and Burgers hooks receive.

use crate::bond_engine::{bonded_box, weak_bond};
use dem_core::bond::{BondModel, BondProperties, BondQuery, ConstantBondModel, GapRule};
use dem_core::step;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

/// A bond model that records the latest time it was asked at (bits of an `f64`).
struct Recorder {
    inner: ConstantBondModel,
    last_time: AtomicU64,
}

impl BondModel for Recorder {
    fn properties(&self, q: &BondQuery) -> dem_core::Result<BondProperties> {
        self.last_time
            .fetch_max(q.time.to_bits(), Ordering::Relaxed);
        self.inner.properties(q)
    }
}

#[test]
fn time_accumulates_across_a_change_of_step_and_the_bond_hook_sees_it() {
    let (mut w, p) = bonded_box(96, 5);
    let recorder = Arc::new(Recorder {
        inner: ConstantBondModel::new(weak_bond()).unwrap(),
        last_time: AtomicU64::new(0),
    });
    let p = p.with_bonds(recorder.clone(), Arc::new(GapRule::new(1.0e-4).unwrap()));
    let (dt1, n1) = (p.dt(), 300u64);
    for _ in 0..n1 {
        step(&p, &mut w).unwrap();
    }
    assert_eq!(w.time(), n1 as f64 * dt1);
    // The hook must be asked for the test to mean anything.
    assert!(!w.bonds().is_empty(), "no bonds");
    // Halve the step mid-run, as after mass scaling by 1/4.
    let dt2 = 0.5 * dt1;
    let p2 = p.clone().with_dt(dt2).unwrap();
    let n2 = 500u64;
    for _ in 0..n2 {
        step(&p2, &mut w).unwrap();
    }
    let expected = n1 as f64 * dt1 + n2 as f64 * dt2;
    // The old clock gave (n1 + n2)·dt2 = 8e-4 s here instead of 1.1e-3 s.
    assert_eq!(w.steps(), n1 + n2);
    assert!(
        (w.time() - expected).abs() <= 4.0 * f64::EPSILON * expected,
        "t = {} s, expected {expected} s",
        w.time()
    );
    // The hook was last asked at the world's time.
    let seen = f64::from_bits(recorder.last_time.load(Ordering::Relaxed));
    assert_eq!(seen, w.time());
    // And back to the first step: time goes on growing.
    let t = w.time();
    step(&p, &mut w).unwrap();
    assert!((w.time() - (t + dt1)).abs() <= 4.0 * f64::EPSILON * t);
}
