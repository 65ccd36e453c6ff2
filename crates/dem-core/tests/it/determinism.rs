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
    let (mut w, p) = jittered_box(64, 11, false);
    for _ in 0..300 {
        step(&p, &mut w).unwrap();
    }
    let dir = std::env::temp_dir().join(format!("dem-core-ckpt-{}", std::process::id()));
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
        matches!(&err, DemError::Checkpoint { reason, .. } if reason.contains("truncated")),
        "{err}"
    );
    let mut bad = bytes.clone();
    let k = bad.len() - 20;
    bad[k] = if bad[k] == b'1' { b'2' } else { b'1' };
    let err = checkpoint::from_bytes(&bad, "bad").unwrap_err();
    assert!(
        matches!(&err, DemError::Checkpoint { reason, .. } if reason.contains("corrupt")),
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
