//! The `ihc` binary as a user runs it: outputs written, bad arguments refused with one
//! line and exit code 2.

use std::process::Command;

fn ihc() -> Command {
    Command::new(env!("CARGO_BIN_EXE_ihc"))
}

fn scratch(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("ihc-it-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn mortar_writes_csv_and_png() {
    let out = scratch("ok");
    let o = ihc()
        .args([
            "mortar", "--from", "20", "--to", "140", "--step", "40", "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    // 20, 60, 100, 140 °C; E*(60 °C) = 4.14756 MPa in the table
    assert!(stdout.contains("4.14756e0"), "{stdout}");
    let csv = std::fs::read_to_string(out.join("mortar.csv")).unwrap();
    assert_eq!(csv.lines().count(), 5);
    let png = std::fs::read(out.join("mortar.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn bad_arguments_exit_2_with_one_line() {
    let cases: [&[&str]; 5] = [
        &["mortar", "--step", "0"],
        &["mortar", "--from", "100", "--to", "50"],
        &["mortar", "--from", "-40"],
        &["mortar", "--step", "ten"],
        &["frobnicate"],
    ];
    for args in cases {
        let out = scratch("bad");
        let o = ihc().args(args).arg("--out").arg(&out).output().unwrap();
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
        assert!(err.starts_with("error:"), "{args:?}: {err}");
        assert!(!out.exists(), "{args:?} must not write outputs");
    }
}

#[test]
fn calibrate_prints_the_current_of_a_target_rise_and_refuses_a_bad_one() {
    let o = ihc().args(["calibrate", "--rise", "30"]).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.starts_with("target") && stdout.contains("--rise"),
        "{stdout}"
    );
    assert_eq!(stdout.lines().count(), 2, "{stdout}");
    let o = ihc().args(["calibrate", "--json"]).output().unwrap();
    assert!(o.status.success());
    let rows: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let currents: Vec<f64> = rows
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["current"].as_f64().unwrap())
        .collect();
    // the default scene's two induction cases, +30 K and +22 K: I ∝ √rise
    assert_eq!(currents.len(), 2);
    assert!((currents[0] / currents[1] - (30.0f64 / 22.0).sqrt()).abs() < 1e-9);
    for args in [
        &["calibrate", "--rise", "-5"][..],
        &["calibrate", "--speed", "0"][..],
    ] {
        let o = ihc().args(args).output().unwrap();
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
        assert!(err.starts_with("error:"), "{args:?}: {err}");
    }
}

/// A scene small enough for a test: a 5 × 4 × 4 cm slab (about 200 stones), short
/// packing, one pass at 20× speed, four records.
const TINY: &str = r#"
title = "tiny"
[specimen]
length = 0.05
width = 0.04
thickness = 0.04
[specimen.pack]
relax_steps = 200
settle_steps = 400
[roller]
passes = 2
settle_time = 0.002
[dem]
speed_up = 20.0
[measure]
records_per_pass = 4
midpoint_half_width = 0.01
voxel = 0.001
"#;

#[test]
fn the_default_scene_prints_and_checks() {
    let o = ihc().args(["scene", "--print-default"]).output().unwrap();
    assert!(o.status.success());
    let dir = scratch("scene");
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("default.toml");
    std::fs::write(&p, &o.stdout).unwrap();
    let c = ihc().args(["scene", "--check"]).arg(&p).output().unwrap();
    assert!(c.status.success(), "{}", String::from_utf8_lossy(&c.stderr));
    // An unknown key: refused with exit code 2, naming the key and its line.
    std::fs::write(&p, "[roller]\nspeed = 1.0\nsped = 2.0\n").unwrap();
    let c = ihc().args(["scene", "--check"]).arg(&p).output().unwrap();
    assert_eq!(c.status.code(), Some(2));
    let err = String::from_utf8_lossy(&c.stderr);
    assert!(err.contains("sped") && err.contains("line 3"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_run_stopped_and_resumed_writes_the_records_of_an_uninterrupted_run() {
    let dir = scratch("resume");
    std::fs::create_dir_all(&dir).unwrap();
    let scene = dir.join("tiny.toml");
    std::fs::write(&scene, TINY).unwrap();
    let (whole, cut) = (dir.join("whole"), dir.join("cut"));
    let run = |extra: &[&str], out: &std::path::Path| {
        let o = ihc()
            .arg("run")
            .args(extra)
            .args(["--case", "2", "--quiet", "--out"])
            .arg(out)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    };
    run(&[scene.to_str().unwrap()], &whole);
    // Stop part-way through the first pass, then resume.
    run(&[scene.to_str().unwrap(), "--max-cycles", "100"], &cut);
    assert!(!cut.join("summary.json").exists());
    // Resume and stop again past the first pass's end (cycle 132 of this scene: 4
    // records 33 cycles apart), so that a frame and a pass end lie before the second
    // stop, then run to the end.
    for extra in [&["--max-cycles", "100"][..], &[]] {
        let o = ihc()
            .args(["run", "--quiet", "--case", "2"])
            .args(extra)
            .arg("--resume")
            .arg(&cut)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    // Header + 4 records per pass × 2 passes (at least); header + 2 passes; header +
    // the profile before rolling and after each of the 2 passes.
    for (f, lines) in [
        ("case2/records.csv", 9),
        ("case2/passes.csv", 3),
        ("case2/heights.csv", 4),
    ] {
        let a = std::fs::read_to_string(whole.join(f)).unwrap();
        let b = std::fs::read_to_string(cut.join(f)).unwrap();
        assert!(a.lines().count() >= lines, "{f}: {a}");
        assert_eq!(a, b, "{f}");
    }
    // The surface, the layers and the bands: the same rows, for passes 0, 1 and 2.
    for f in ["case2/surface.csv", "case2/layers.csv", "case2/bands.csv"] {
        let a = std::fs::read_to_string(whole.join(f)).unwrap();
        let b = std::fs::read_to_string(cut.join(f)).unwrap();
        assert_eq!(a, b, "{f}");
        let passes: std::collections::BTreeSet<&str> = a
            .lines()
            .skip(1)
            .filter_map(|l| l.split(',').next())
            .collect();
        assert_eq!(
            passes.into_iter().collect::<Vec<_>>(),
            ["0", "1", "2"],
            "{f}"
        );
    }
    for f in ["case2/surface.png", "case2/layers.png", "case2/bands.png"] {
        let png = std::fs::read(whole.join(f)).unwrap();
        assert!(png.starts_with(b"\x89PNG"), "{f} is not a PNG");
    }
    let world = |d: &std::path::Path| std::fs::read(d.join("case2/state/world.bin")).unwrap();
    assert_eq!(world(&whole), world(&cut));
    // The VTK collections list the same frames at the same times: the frames written
    // before the stop keep their times through the checkpoint (a collection rebuilt on
    // resume from nothing listed them at time 0).
    for stem in ["stones", "bonds", "drum"] {
        let f = format!("case2/vtk/{stem}.pvd");
        let a = std::fs::read_to_string(whole.join(&f)).unwrap();
        let b = std::fs::read_to_string(cut.join(&f)).unwrap();
        assert_eq!(a, b, "{f}");
        // One frame at the start and one per pass, at strictly increasing times.
        let times: Vec<f64> = a
            .lines()
            .filter_map(|l| l.split("timestep=\"").nth(1))
            .filter_map(|t| t.split('"').next())
            .map(|t| t.parse().unwrap())
            .collect();
        assert_eq!(times.len(), 3, "{f}: {a}");
        assert!(times.windows(2).all(|w| w[1] > w[0]), "{f}: {times:?}");
    }
    for f in [
        "fig11a.png",
        "fig11b.png",
        "fig11c.png",
        "findings.json",
        "findings.md",
    ] {
        assert!(cut.join(f).exists(), "{f}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// A packing scene small enough for a test: a 5 × 4 × 4 cm slab of PA 0/16 spheres
/// (about 200 stones, the specimen of `TINY`), short relaxation and settling.
const TINY_PACK: &str = r#"
seed = 1
[slab]
length = 0.05
width = 0.04
thickness = 0.04
target_air_voids = 0.2
initial_air_voids = 0.25
[pack]
relax_steps = 300
settle_steps = 600
"#;

#[test]
fn the_default_pack_scene_prints_and_checks() {
    let o = ihc().args(["pack", "--print-default"]).output().unwrap();
    assert!(o.status.success());
    let text = String::from_utf8_lossy(&o.stdout);
    // The embedded default is the reduced 15 × 15 × 8 cm slab.
    assert!(text.contains("length = 0.15"), "{text}");
    assert!(text.contains("thickness = 0.08"), "{text}");
    let dir = scratch("pack-scene");
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("default.toml");
    std::fs::write(&p, &o.stdout).unwrap();
    let c = ihc().arg("pack").arg(&p).arg("--check").output().unwrap();
    assert!(c.status.success(), "{}", String::from_utf8_lossy(&c.stderr));
    // An unknown key and an out-of-range value: exit code 2, the key named, nothing
    // packed or written.
    for (text, key) in [
        ("[pack]\nstages = 4\nstagez = 5\n", "stagez"),
        ("pebbles = 100\n", "pebbles"),
        ("[measure]\nvoxel_size = 0.01\n", "measure.voxel_size"),
    ] {
        std::fs::write(&p, text).unwrap();
        let out = dir.join("never");
        let c = ihc()
            .arg("pack")
            .arg(&p)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        assert_eq!(c.status.code(), Some(2), "{text}");
        let err = String::from_utf8_lossy(&c.stderr);
        assert!(err.contains(key), "{text}: {err}");
        assert!(!out.exists(), "{text}: a refused scene must write nothing");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn pack_writes_the_specimen_its_vtk_and_a_summary() {
    let dir = scratch("pack");
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("tiny.toml");
    std::fs::write(&p, TINY_PACK).unwrap();
    let out = dir.join("out");
    let o = ihc()
        .arg("pack")
        .arg(&p)
        .arg("--out")
        .arg(&out)
        .arg("--json")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("free surface at"), "{stdout}");
    for f in [
        "scene.toml",
        "specimen.bin",
        "specimen.json",
        "pebbles.vtu",
        "progress.csv",
        "summary.json",
    ] {
        assert!(out.join(f).exists(), "{f} missing");
    }
    // Spheres: no polyhedra file.
    assert!(!out.join("polyhedra.vtu").exists());
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let specimen =
        pavement_gen::io::from_bytes(&std::fs::read(out.join("specimen.bin")).unwrap()).unwrap();
    assert_eq!(
        summary["stones"].as_u64().unwrap() as usize,
        specimen.stones.len()
    );
    assert!(specimen.stones.len() > 20, "{}", specimen.stones.len());
    // The box holds exactly the solids of the set 25 % (module docs of
    // pavement_gen::pack): the exact air voids of the whole box differ only by the
    // lenses of the overlaps left, under 1 % of the radius each, i.e. a relative
    // volume ~1e-4 per contact: 0.2 points is far above that and far below any error
    // of the budget or the measure (a stone lost or counted twice moves it by ~1 point).
    let box_voids = summary["air_voids_box"]["air_voids"].as_f64().unwrap();
    assert!((box_voids - 0.25).abs() < 2e-3, "{box_voids}");
    // Settled under gravity the stones sink below the lid: the free surface stands
    // below the box top and the air voids below it are lower than the box's.
    let h_box = summary["box_size"][2].as_f64().unwrap();
    let h_s = summary["surface_height"].as_f64().unwrap();
    assert!(h_s > 0.5 * h_box && h_s <= h_box + 1e-9, "{h_s} vs {h_box}");
    let below = summary["air_voids_below_surface"]["air_voids"]
        .as_f64()
        .unwrap();
    assert!(below < box_voids, "{below} vs {box_voids}");
    // The progress lines: header plus one per check, every stage present.
    let progress = std::fs::read_to_string(out.join("progress.csv")).unwrap();
    let stages: std::collections::BTreeSet<&str> = progress
        .lines()
        .skip(1)
        .filter_map(|l| l.split(',').next())
        .collect();
    assert_eq!(stages.len(), 11, "10 growth stages and the settling");
    let _ = std::fs::remove_dir_all(&dir);
}
