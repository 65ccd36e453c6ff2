//! Checkpoints: bitwise restarts of every kind of scene through the binary and the JSON
//! form, the documented byte layout against an independent CRC-32, each refusal by its
//! named error, and atomic, durable replacement when a write fails.

use crate::scenes::jittered_box;
use dem_core::io::{self, checkpoint};
use dem_core::{DemError, Params, World, step};
use std::io::Write;
use std::path::{Path, PathBuf};

/// CRC-32 (IEEE 802.3: reflected polynomial 0xEDB88320, initial and final XOR all
/// ones), bit by bit: an implementation independent of the one the writer uses.
fn crc32(bytes: &[u8]) -> u32 {
    let mut c = 0xffff_ffffu32;
    for &b in bytes {
        c ^= b as u32;
        for _ in 0..8 {
            c = if c & 1 != 0 {
                (c >> 1) ^ 0xedb8_8320
            } else {
                c >> 1
            };
        }
    }
    !c
}

/// Rewrites the CRC-32 field of a binary checkpoint to match its contents, so that a
/// test can change one field and see the check meant for that field refuse it.
fn reseal(bytes: &mut [u8]) {
    let n = bytes.len();
    let crc = crc32(&bytes[..n - 8]);
    bytes[n - 8..n - 4].copy_from_slice(&crc.to_le_bytes());
}

/// A fresh scratch directory for one test.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("dem-core-ckpt-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn names_in(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// Bits of the whole evolving state: bodies (position, velocity, spin, force), bonds,
/// every pair and wall contact with its history, clumps, time and step count.
fn state_bits(w: &World) -> Vec<u64> {
    let mut out = crate::bond_engine::bond_bits(w);
    for list in [w.contacts(), w.wall_contacts()] {
        for k in 0..list.len() {
            let (i, j) = list.pair(k);
            let s = list.state(k);
            out.extend([i as u64, j as u64]);
            for v in [s.shear, s.rolling, s.force] {
                out.extend(v.iter().map(|x| x.to_bits()));
            }
            for x in [
                s.overlap,
                s.normal_force,
                s.dissipated,
                s.elastic,
                s.wall_work,
            ] {
                out.push(x.to_bits());
            }
        }
    }
    out.extend(crate::clump_engine::clump_bits(w));
    out.extend([w.time().to_bits(), w.steps()]);
    out
}

#[derive(Clone, Copy, Debug)]
enum Form {
    Binary,
    Json,
}

/// Steps `n`, saves in `form`, goes on `m` steps; loads the file and steps `m`: the
/// reloaded run must match the uninterrupted one bit for bit (bodies, contact
/// histories, bonds, clumps, walls, mesh contacts, energy account, rebuild count).
fn restarts_bitwise(name: &str, scene: (World, Params), n: usize, m: usize, form: Form) {
    let (mut w, p) = scene;
    for _ in 0..n {
        step(&p, &mut w).unwrap();
    }
    // A checkpoint without live contact histories would test little.
    assert!(
        w.contacts().touching() + w.wall_contacts().touching() + w.mesh_contacts().touching() > 0,
        "{name}: nothing touches at the checkpoint"
    );
    let dir = scratch(&format!("{name}-{form:?}"));
    let path = dir.join("run.ckpt");
    match form {
        Form::Binary => checkpoint::save(&path, &w).unwrap(),
        Form::Json => checkpoint::save_json(&path, &w).unwrap(),
    }
    let mut r = checkpoint::load(&path).unwrap();
    assert_eq!(state_bits(&w), state_bits(&r), "{name}: state as saved");
    for _ in 0..m {
        step(&p, &mut w).unwrap();
        step(&p, &mut r).unwrap();
    }
    assert_eq!(state_bits(&w), state_bits(&r), "{name} ({form:?})");
    assert_eq!(w.walls(), r.walls(), "{name}");
    let mesh = |w: &World| w.mesh_contacts().iter().cloned().collect::<Vec<_>>();
    assert_eq!(mesh(&w), mesh(&r), "{name}");
    assert_eq!(w.bonds().totals(), r.bonds().totals(), "{name}");
    assert_eq!(w.periodic(), r.periodic(), "{name}");
    assert_eq!(w.energy(&p), r.energy(&p), "{name}");
    assert_eq!(w.list_builds(), r.list_builds(), "{name}");
    let _ = std::fs::remove_dir_all(&dir);
}

fn both_forms(name: &str, scene: impl Fn() -> (World, Params), n: usize, m: usize) {
    restarts_bitwise(name, scene(), n, m, Form::Binary);
    restarts_bitwise(name, scene(), n, m, Form::Json);
}

#[test]
fn spheres_restart_bitwise_from_either_form() {
    both_forms("linear", || jittered_box(64, 11, false), 300, 300);
    both_forms("hertz", || jittered_box(64, 12, true), 300, 300);
}

#[test]
fn bonded_spheres_restart_bitwise_from_either_form() {
    let scene = || crate::bond_engine::bonded_box(64, 11);
    let (w, _) = scene();
    assert!(!w.bonds().is_empty(), "the scene must hold bonds");
    both_forms("bonds", scene, 300, 300);
}

#[test]
fn clumps_restart_bitwise_from_either_form() {
    both_forms("clumps", crate::clump_engine::settling_clumps, 1500, 1000);
}

#[test]
fn a_driven_mesh_roller_restarts_bitwise_from_either_form() {
    // A faceted drum (mesh wall) free vertically (driven wall) rolling on the spheres.
    let scene = || crate::mesh_engine::box_with_roller(9);
    both_forms("roller", scene, 2000, 1000);
}

#[test]
fn a_moving_piston_restarts_bitwise_from_either_form() {
    // The lid starts 1 mm above the sphere at 0.5 m/s: save after 1.2 mm of travel,
    // with the sphere squeezed, and go on for 0.2 mm.
    let dt = crate::walls_io::piston().1.dt();
    let steps = |travel: f64| (travel / 0.5 / dt) as usize;
    both_forms(
        "piston",
        crate::walls_io::piston,
        steps(0.0012),
        steps(0.0002),
    );
}

#[test]
fn a_periodic_gas_restarts_bitwise_from_either_form() {
    let scene = || crate::periodic::gas(5, 2);
    assert!(scene().0.periodic().is_periodic());
    both_forms("periodic", scene, 400, 400);
}

#[test]
fn a_binary_checkpoint_exported_to_json_loads_to_the_same_bits() {
    let (mut w, p) = crate::bond_engine::bonded_box(27, 3);
    for _ in 0..200 {
        step(&p, &mut w).unwrap();
    }
    let dir = scratch("export");
    let (bin, json) = (dir.join("run.ckpt"), dir.join("run.json"));
    checkpoint::save(&bin, &w).unwrap();
    checkpoint::export_json(&bin, &json).unwrap();
    let text = std::fs::read(&json).unwrap();
    assert!(text.starts_with(b"dem-core checkpoint 1\nlength "));
    // The fourth line on is plain JSON of the world, readable by any JSON tool.
    let state = text.splitn(4, |&b| b == b'\n').nth(3).unwrap();
    let v: serde_json::Value = serde_json::from_slice(state).unwrap();
    assert_eq!(v["steps"], 200);
    assert_eq!(
        v["time"].as_f64().unwrap().to_bits(),
        w.time().to_bits(),
        "JSON floats round-trip exactly"
    );
    let (mut a, mut b) = (
        checkpoint::load(&bin).unwrap(),
        checkpoint::load(&json).unwrap(),
    );
    for _ in 0..200 {
        step(&p, &mut a).unwrap();
        step(&p, &mut b).unwrap();
    }
    assert_eq!(state_bits(&a), state_bits(&b));
    let _ = std::fs::remove_dir_all(&dir);
}

/// A small world with contacts and bonds, and its binary checkpoint.
fn small() -> (World, Vec<u8>) {
    let (mut w, p) = crate::bond_engine::bonded_box(8, 3);
    for _ in 0..20 {
        step(&p, &mut w).unwrap();
    }
    let bytes = checkpoint::to_bytes(&w).unwrap();
    (w, bytes)
}

#[test]
fn the_binary_layout_is_the_documented_one() {
    assert_eq!(crc32(b"123456789"), 0xcbf4_3926, "the CRC-32 check value");
    let (w, bytes) = small();
    let n = bytes.len();
    assert_eq!(&bytes[..8], b"\x89DEM\r\n\x1a\n");
    assert_eq!(u32::from_le_bytes(bytes[8..12].try_into().unwrap()), 2);
    assert_eq!(
        u64::from_le_bytes(bytes[12..20].try_into().unwrap()),
        checkpoint::layout_fingerprint().unwrap()
    );
    let state = u64::from_le_bytes(bytes[n - 16..n - 8].try_into().unwrap());
    assert_eq!(state as usize, n - 36, "header 20 + trailer 16 bytes");
    let crc = u32::from_le_bytes(bytes[n - 8..n - 4].try_into().unwrap());
    assert_eq!(crc, crc32(&bytes[..n - 8]));
    assert_eq!(&bytes[n - 4..], b"END\x89");
    // Every f64 takes its 8 bytes: the state cannot be smaller than the positions,
    // velocities and spins of the bodies, and is well under the JSON's size.
    let json = checkpoint::to_json_bytes(&w).unwrap();
    assert!(state as usize > 9 * 8 * w.bodies().len());
    assert!(n < json.len() / 2, "binary {n} B, JSON {} B", json.len());
}

#[test]
fn the_binary_writer_streams_into_any_writer_and_counts_its_bytes() {
    let (w, bytes) = small();
    let mut out = Vec::new();
    let n = checkpoint::write(&mut out, &w, "vec").unwrap();
    assert_eq!(n as usize, out.len());
    assert_eq!(out, bytes, "the same state gives the same bytes");
    let r = checkpoint::read(&out[..], "slice").unwrap();
    assert_eq!(state_bits(&r), state_bits(&w));
}

#[test]
fn a_truncated_binary_checkpoint_is_refused_as_truncated_at_every_cut() {
    let (_, bytes) = small();
    let n = bytes.len();
    // Inside the magic, the version, the fingerprint, the state, the trailer, and every
    // other length besides: a file cut anywhere is refused, never decoded or panicked on.
    for cut in (0..n).filter(|c| *c < 40 || c % 7 == 0 || *c > n - 20) {
        match checkpoint::from_bytes(&bytes[..cut], "cut") {
            Err(DemError::CheckpointTruncated { path, len, .. }) => {
                assert_eq!(path, "cut");
                assert_eq!(len, cut as u64);
            }
            other => panic!("cut at {cut} of {n}: {other:?}"),
        }
    }
    let msg = checkpoint::from_bytes(&bytes[..10], "f.ckpt")
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("f.ckpt is truncated") && msg.contains("version"),
        "{msg}"
    );
}

#[test]
fn any_changed_byte_of_a_binary_checkpoint_is_refused_by_the_check_of_its_field() {
    let (_, bytes) = small();
    let n = bytes.len();
    for k in 0..n {
        let mut bad = bytes.clone();
        bad[k] ^= 0x20;
        let err = checkpoint::from_bytes(&bad, "flip").unwrap_err();
        let ok = match k {
            0..8 => matches!(err, DemError::CheckpointBadMagic { .. }),
            8..12 => matches!(err, DemError::CheckpointVersion { found, .. } if found != 2),
            _ if k >= n - 4 => matches!(err, DemError::CheckpointTruncated { .. }),
            // Fingerprint, state, declared length, CRC: CRC-32 detects every error
            // burst up to 32 bits, so one changed byte never passes.
            _ => matches!(&err, DemError::CheckpointCorrupt { path, .. } if path == "flip"),
        };
        assert!(ok, "byte {k} of {n}: {err:?}");
    }
    let mut bad = bytes.clone();
    bad[n / 2] ^= 1;
    let msg = checkpoint::from_bytes(&bad, "f.ckpt")
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("f.ckpt is corrupt") && msg.contains("CRC-32"),
        "{msg}"
    );
}

#[test]
fn foreign_files_are_refused_by_their_magic() {
    for foreign in [
        &b"hello world, this is text"[..],
        b"\x89PNG\r\n\x1a\n\0\0\0\rIHDR",
        b"{\"time\": 0.0}",
        b"dem-core restart 1\n{}",
    ] {
        match checkpoint::from_bytes(foreign, "x") {
            Err(DemError::CheckpointBadMagic { path, found }) => {
                assert_eq!(path, "x");
                assert!(!found.is_empty());
            }
            other => panic!("{foreign:?}: {other:?}"),
        }
    }
    let msg = checkpoint::from_bytes(b"GIF89a....", "pic.gif")
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("pic.gif is not a dem-core checkpoint"),
        "{msg}"
    );
    // An empty file is what an interrupted non-atomic write leaves: truncated.
    assert!(matches!(
        checkpoint::from_bytes(b"", "empty"),
        Err(DemError::CheckpointTruncated { len: 0, .. })
    ));
}

#[test]
fn a_future_version_is_refused_by_version_in_either_form() {
    let (w, bytes) = small();
    for v in [3u32, 7, u32::MAX, 0, 1] {
        let mut future = bytes.clone();
        future[8..12].copy_from_slice(&v.to_le_bytes());
        reseal(&mut future);
        match checkpoint::from_bytes(&future, "f") {
            Err(DemError::CheckpointVersion { found, .. }) => assert_eq!(found, v),
            other => panic!("binary version {v}: {other:?}"),
        }
    }
    let json = checkpoint::to_json_bytes(&w).unwrap();
    let mut future = b"dem-core checkpoint 9".to_vec();
    future.extend_from_slice(&json[b"dem-core checkpoint 1".len()..]);
    match checkpoint::from_bytes(&future, "j") {
        Err(e @ DemError::CheckpointVersion { found: 9, .. }) => {
            assert!(
                e.to_string().contains("reads 1 (JSON) and 2 (binary)"),
                "{e}"
            );
        }
        other => panic!("JSON version 9: {other:?}"),
    }
}

#[test]
fn a_binary_checkpoint_of_another_state_layout_is_refused_by_layout() {
    let (_, bytes) = small();
    let mut other = bytes.clone();
    let this = checkpoint::layout_fingerprint().unwrap();
    other[12..20].copy_from_slice(&(this ^ 1).to_le_bytes());
    reseal(&mut other);
    match checkpoint::from_bytes(&other, "old") {
        Err(DemError::CheckpointLayout {
            found, expected, ..
        }) => {
            assert_eq!(found, this ^ 1);
            assert_eq!(expected, this);
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn intact_framing_around_a_state_that_does_not_decode_is_refused_by_name() {
    let (_, bytes) = small();
    // The real header and a state of 0xff bytes, framed and sealed correctly.
    let mut forged = bytes[..20].to_vec();
    forged.extend_from_slice(&[0xff; 64]);
    forged.extend_from_slice(&64u64.to_le_bytes());
    forged.extend_from_slice(&[0; 4]);
    forged.extend_from_slice(b"END\x89");
    reseal(&mut forged);
    match checkpoint::from_bytes(&forged, "forged") {
        Err(DemError::Checkpoint { path, reason }) => {
            assert_eq!(path, "forged");
            assert!(reason.contains("does not decode"), "{reason}");
        }
        other => panic!("{other:?}"),
    }
    // A real state with bytes appended inside the frame: decoded, then refused.
    let n = bytes.len();
    let mut padded = bytes[..n - 16].to_vec();
    padded.extend_from_slice(&[0, 0, 0]);
    padded.extend_from_slice(&((n - 36 + 3) as u64).to_le_bytes());
    padded.extend_from_slice(&[0; 4]);
    padded.extend_from_slice(b"END\x89");
    reseal(&mut padded);
    match checkpoint::from_bytes(&padded, "padded") {
        Err(DemError::Checkpoint { reason, .. }) => {
            assert!(reason.contains("3 bytes are left over"), "{reason}")
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_damaged_json_checkpoint_is_refused_by_name() {
    let (w, _) = small();
    let json = checkpoint::to_json_bytes(&w).unwrap();
    assert!(checkpoint::from_bytes(&json, "ok").is_ok());
    let n = json.len();
    for cut in [5, 21, 30, n / 2, n - 1] {
        assert!(
            matches!(
                checkpoint::from_bytes(&json[..cut], "j"),
                Err(DemError::CheckpointTruncated { .. })
            ),
            "cut at {cut}"
        );
    }
    let mut bad = json.clone();
    let k = n - 20;
    bad[k] = if bad[k] == b'1' { b'2' } else { b'1' };
    match checkpoint::from_bytes(&bad, "j") {
        Err(DemError::CheckpointCorrupt { reason, .. }) => {
            assert!(reason.contains("FNV-1a"), "{reason}")
        }
        other => panic!("{other:?}"),
    }
    let mut long = json.clone();
    long.push(b' ');
    assert!(matches!(
        checkpoint::from_bytes(&long, "j"),
        Err(DemError::CheckpointCorrupt { .. })
    ));
}

/// A writer that fails with "injected" once `left` bytes have gone through.
struct FailAfter<W> {
    inner: W,
    left: usize,
}

impl<W: Write> Write for FailAfter<W> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        if self.left == 0 {
            return Err(std::io::Error::other("injected"));
        }
        let n = buf.len().min(self.left);
        let n = self.inner.write(&buf[..n])?;
        self.left -= n;
        Ok(n)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.inner.flush()
    }
}

#[test]
fn a_write_that_fails_anywhere_leaves_the_old_checkpoint_whole() {
    let (old, _) = small();
    let (mut new, p) = jittered_box(64, 5, false);
    for _ in 0..50 {
        step(&p, &mut new).unwrap();
    }
    let size = checkpoint::to_bytes(&new).unwrap().len();
    let dir = scratch("atomic");
    let path = dir.join("run.ckpt");
    checkpoint::save(&path, &old).unwrap();
    let before = std::fs::read(&path).unwrap();
    for left in [0, 7, 20, 4096, size / 2, size - 17, size - 1] {
        for json in [false, true] {
            let err = io::write_durably(&path, |file| {
                let sink = FailAfter { inner: file, left };
                if json {
                    checkpoint::write_json(sink, &new, "sink").map(|_| ())
                } else {
                    checkpoint::write(sink, &new, "sink").map(|_| ())
                }
            })
            .unwrap_err();
            match err {
                DemError::Io { path, source } => {
                    assert_eq!(path, "sink");
                    assert_eq!(source.to_string(), "injected", "after {left} bytes");
                }
                other => panic!("after {left} bytes: {other:?}"),
            }
            assert_eq!(std::fs::read(&path).unwrap(), before, "after {left} bytes");
            assert_eq!(names_in(&dir), ["run.ckpt"], "no temporary file is left");
        }
    }
    assert_eq!(
        state_bits(&checkpoint::load(&path).unwrap()),
        state_bits(&old)
    );
    // The same write without the failure replaces it.
    checkpoint::save(&path, &new).unwrap();
    assert_eq!(
        state_bits(&checkpoint::load(&path).unwrap()),
        state_bits(&new)
    );
    assert_eq!(names_in(&dir), ["run.ckpt"]);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_rename_or_directory_that_fails_leaves_everything_as_it_was() {
    let (w, _) = small();
    let dir = scratch("rename");
    // The target is a non-empty directory: the rename fails, the directory stays.
    let target = dir.join("run.ckpt");
    std::fs::create_dir(&target).unwrap();
    std::fs::write(target.join("keep"), b"kept").unwrap();
    assert!(matches!(
        checkpoint::save(&target, &w),
        Err(DemError::Io { .. })
    ));
    assert_eq!(std::fs::read(target.join("keep")).unwrap(), b"kept");
    assert_eq!(names_in(&dir), ["run.ckpt"], "no temporary file is left");
    // The parent is a file: nothing can be created under it.
    let file = dir.join("plain");
    std::fs::write(&file, b"x").unwrap();
    assert!(matches!(
        checkpoint::save(&file.join("run.ckpt"), &w),
        Err(DemError::Io { .. })
    ));
    assert_eq!(std::fs::read(&file).unwrap(), b"x");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_temporary_file_left_by_a_crash_changes_nothing() {
    // A writer killed before its rename leaves a temporary sibling and the old file.
    let (w, bytes) = small();
    let dir = scratch("crash");
    let path = dir.join("run.ckpt");
    checkpoint::save(&path, &w).unwrap();
    let stale = dir.join(".run.ckpt.1.0.tmp");
    std::fs::write(&stale, &bytes[..bytes.len() / 3]).unwrap();
    assert_eq!(
        state_bits(&checkpoint::load(&path).unwrap()),
        state_bits(&w)
    );
    checkpoint::save(&path, &w).unwrap();
    assert_eq!(std::fs::read(&path).unwrap(), bytes);
    let _ = std::fs::remove_dir_all(&dir);
}
