//! Same scene, same bits: across thread counts and across a checkpoint restart.

use crate::scenes::{bits, jittered_box, on_threads};
use dem_core::io::checkpoint;
use dem_core::{DemError, step};

fn run(threads: usize, hertz: bool) -> Vec<u64> {
    on_threads(threads, || {
        let (mut w, p) = jittered_box(96, 7, hertz);
        let mut touching = 0;
        for _ in 0..1500 {
            step(&p, &mut w).unwrap();
            touching = touching.max(w.contacts().touching() + w.wall_contacts().touching());
        }
        // The scene must have contacts for the test to mean anything.
        assert!(touching > 10, "only {touching} contacts formed");
        bits(&w)
    })
}

#[test]
fn one_and_two_threads_give_identical_bits_linear() {
    assert_eq!(run(1, false), run(2, false));
}

#[test]
fn one_and_two_threads_give_identical_bits_hertz() {
    assert_eq!(run(1, true), run(2, true));
}

#[test]
fn restart_from_checkpoint_continues_bitwise() {
    restart_continues_bitwise(false);
}

#[test]
fn restart_from_checkpoint_continues_bitwise_with_bonds() {
    restart_continues_bitwise(true);
}

/// Checkpoint after 300 steps, go on 300; reload, go on 300: same bits (bond states
/// and counters too when `bonded`).
fn restart_continues_bitwise(bonded: bool) {
    let (mut w, p) = if bonded {
        crate::bond_engine::bonded_box(64, 11)
    } else {
        jittered_box(64, 11, false)
    };
    for _ in 0..300 {
        step(&p, &mut w).unwrap();
    }
    let dir = std::env::temp_dir().join(format!("dem-core-ckpt-{}-{bonded}", std::process::id()));
    let path = dir.join("run.ckpt");
    checkpoint::save(&path, &w).unwrap();
    for _ in 0..300 {
        step(&p, &mut w).unwrap();
    }
    let mut r = checkpoint::load(&path).unwrap();
    assert_eq!(r.steps(), 300);
    for _ in 0..300 {
        step(&p, &mut r).unwrap();
    }
    assert_eq!(bits(&w), bits(&r));
    assert_eq!(
        crate::bond_engine::bond_bits(&w),
        crate::bond_engine::bond_bits(&r)
    );
    assert_eq!(w.bonds().totals(), r.bonds().totals());
    assert_eq!(bonded, !w.bonds().is_empty());
    assert_eq!(w.energy(&p), r.energy(&p));
    assert_eq!(w.list_builds(), r.list_builds());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn truncated_or_corrupt_checkpoints_are_refused() {
    let (mut w, p) = jittered_box(8, 3, false);
    for _ in 0..10 {
        step(&p, &mut w).unwrap();
    }
    let bytes = checkpoint::to_bytes(&w).unwrap();
    assert!(checkpoint::from_bytes(&bytes, "ok").is_ok());
    let cut = &bytes[..bytes.len() - 7];
    let err = checkpoint::from_bytes(cut, "cut").unwrap_err();
    assert!(
        matches!(&err, DemError::CheckpointTruncated { path, .. } if path == "cut"),
        "{err}"
    );
    let mut bad = bytes.clone();
    let k = bad.len() - 20;
    bad[k] = if bad[k] == b'1' { b'2' } else { b'1' };
    let err = checkpoint::from_bytes(&bad, "bad").unwrap_err();
    assert!(
        matches!(&err, DemError::CheckpointCorrupt { path, .. } if path == "bad"),
        "{err}"
    );
    let err = checkpoint::from_bytes(b"hello\n", "foreign").unwrap_err();
    assert!(
        err.to_string().contains("not a dem-core checkpoint"),
        "{err}"
    );
    let err = checkpoint::from_bytes(&bytes[..10], "short").unwrap_err();
    assert!(err.to_string().contains("truncated"), "{err}");
}

fn by_id(w: &dem_core::World) -> Vec<(u64, [f64; 3])> {
    let b = w.bodies();
    let mut v: Vec<(u64, [f64; 3])> = (0..b.len())
        .map(|i| (b.id(i), b.position(i).coords.into()))
        .collect();
    v.sort_by_key(|e| e.0);
    v
}

#[test]
fn spatial_sort_keeps_determinism_restarts_and_the_physics() {
    let run = |threads: usize, sort: u32, steps: usize| {
        on_threads(threads, || {
            let (mut w, p) = jittered_box(96, 5, false);
            let p = p.with_spatial_sort(sort);
            for _ in 0..steps {
                step(&p, &mut w).unwrap();
            }
            w
        })
    };
    let a = run(1, 1, 400);
    let b = run(2, 1, 400);
    assert_eq!(bits(&a), bits(&b), "sorted runs differ across threads");
    assert!(a.list_builds() > 3, "the test must cross several rebuilds");
    // The order of the bodies changed: some storage index holds another body now.
    assert!((0..a.bodies().len()).any(|i| a.bodies().id(i) != i as u64));
    // Reordering changes only the order of floating-point sums: over 100 steps the
    // trajectories agree with the unsorted run to round-off, far inside 1e-12 m.
    let (s, u) = (run(1, 1, 100), run(1, 0, 100));
    for ((ia, pa), (ib, pb)) in by_id(&s).into_iter().zip(by_id(&u)) {
        assert_eq!(ia, ib);
        for k in 0..3 {
            assert!((pa[k] - pb[k]).abs() < 1e-12, "body {ia}: {pa:?} vs {pb:?}");
        }
    }
}
