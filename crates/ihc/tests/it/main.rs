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
