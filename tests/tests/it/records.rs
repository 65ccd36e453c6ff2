//! The JSON record schema of DESIGN.md and the driver's case selection.

use tests::case::Kind;
use tests::driver::{Options, fmt_num, render_table, select};
use tests::record::{Check, Record, Row};

#[test]
fn verification_row_serialises_to_the_documented_schema() {
    let row = Row::relative("max_overlap", 2.74e-4, 2.75e-4, 0.01, "m");
    let v: serde_json::Value = serde_json::to_value(&row).unwrap();
    assert_eq!(v["quantity"], "max_overlap");
    assert_eq!(v["value"], 2.74e-4);
    assert_eq!(v["reference"], 2.75e-4);
    assert_eq!(v["tolerance"], 0.01);
    assert_eq!(v["unit"], "m");
    assert_eq!(v["pass"], true); // |2.74 − 2.75|/2.75 = 0.36 % ≤ 1 %
    assert!(v.get("threads").is_none());
}

#[test]
fn checks_judge_as_documented() {
    assert!(
        Check::Relative {
            reference: 100.0,
            tolerance: 0.01
        }
        .passes(101.0)
    );
    assert!(
        !Check::Relative {
            reference: 100.0,
            tolerance: 0.01
        }
        .passes(101.01)
    );
    assert!(
        Check::Absolute {
            reference: 0.0,
            tolerance: 1e-3
        }
        .passes(-1e-3)
    );
    assert!(
        !Check::Absolute {
            reference: 0.0,
            tolerance: 1e-3
        }
        .passes(2e-3)
    );
    let slope = Check::Range {
        low: Some(-0.012),
        high: Some(-0.008),
    };
    assert!(slope.passes(-0.010));
    assert!(!slope.passes(-0.007));
    assert!(
        Check::Range {
            low: None,
            high: Some(1.0)
        }
        .passes(-1e300)
    );
    // NaN never passes any check
    assert!(
        !Check::Range {
            low: None,
            high: None
        }
        .passes(f64::NAN)
    );
    assert!(
        !Check::Absolute {
            reference: 0.0,
            tolerance: f64::INFINITY
        }
        .passes(f64::NAN)
    );
}

#[test]
fn records_round_trip_through_json() {
    let rec = Record {
        case: "x".into(),
        krate: "mortar-model".into(),
        summary: "s".into(),
        rows: vec![
            Row::range("slope", -0.01, Some(-0.012), Some(-0.008), "1/min"),
            Row::measured("particle_steps_per_s_threads_2", 4.2e6, "1/s").with_threads(2),
            Row::absolute("gap", 0.5, 0.0, 1.0, "m"),
        ],
        elapsed_s: 0.25,
        date: "2026-12-13T00:00:00Z".into(),
        pass: true,
    };
    let text = serde_json::to_string(&rec).unwrap();
    assert!(text.contains("\"crate\":\"mortar-model\""));
    let back: Record = serde_json::from_str(&text).unwrap();
    assert_eq!(back, rec);
}

#[test]
fn selection_by_name_and_prefix() {
    let all = select(Kind::Verify, &[]).unwrap();
    assert!(all.iter().any(|c| c.name == "mortar-table3"));
    let by_prefix = select(Kind::Verify, &["mortar-".into()]).unwrap();
    assert!(by_prefix.iter().all(|c| c.name.starts_with("mortar-")));
    assert!(by_prefix.len() >= 3);
    let err = select(Kind::Verify, &["no-such-case".into()]).unwrap_err();
    assert!(
        err.contains("no-such-case") && err.contains("mortar-table3"),
        "{err}"
    );
}

#[test]
fn options_parse_and_refuse() {
    let o = Options::parse(
        Kind::Bench,
        ["--threads".into(), "1,2".into(), "settle-30k".into()],
    )
    .unwrap();
    assert_eq!(o.threads, vec![1, 2]);
    assert_eq!(o.selected, vec!["settle-30k".to_owned()]);
    assert!(Options::parse(Kind::Bench, ["--threads".into(), "0".into()]).is_err());
    assert!(Options::parse(Kind::Verify, ["--bogus".into()]).is_err());
}

#[test]
fn table_lists_every_row() {
    let rec = Record {
        case: "mortar-table3".into(),
        krate: "mortar-model".into(),
        summary: "Summary.".into(),
        rows: vec![Row::relative(
            "modulus_60c",
            4.1476e6,
            4.1476e6,
            1e-12,
            "Pa",
        )],
        elapsed_s: 0.001,
        date: "2026-12-13T00:00:00Z".into(),
        pass: true,
    };
    let md = render_table(Kind::Verify, &[rec], "cargo xtask verify");
    assert!(md.contains("## `mortar-table3` (mortar-model)"));
    assert!(
        md.contains("| modulus_60c | 4.148e6 | 4.148e6 | rel ≤ 1.000e-12 | Pa | yes |"),
        "{md}"
    );
    assert!(md.contains("1 of 1 cases pass."));
    assert_eq!(fmt_num(0.25), "0.2500");
    // four significant digits
    assert_eq!(fmt_num(1234.56), "1235");
    assert_eq!(fmt_num(-2.5e-7), "-2.500e-7");
}

#[test]
fn a_subset_run_keeps_the_other_cases_of_the_table() {
    use tests::driver::merge_tables;
    let old = "# Verification\n\nintro\n\n2 of 3 cases pass.\n\n## `a` (x)\n\nold a\n| q | 1 | 1 | rel | 1 | yes |\n\n## `b` (x)\n\n| q | 2 | 1 | rel | 1 | no |\n\n## `c` (x)\n\n| q | 1 | 1 | rel | 1 | yes |\n";
    let fresh = "# Verification\n\nintro\n\n1 of 1 cases pass.\n\n## `a` (x)\n\nnew a\n| q | 1 | 1 | rel | 1 | yes |\n";
    let md = merge_tables(old, fresh, Kind::Verify);
    assert!(md.contains("new a") && !md.contains("old a"), "{md}");
    assert!(
        md.contains("## `b` (x)") && md.contains("## `c` (x)"),
        "{md}"
    );
    // b still fails: 2 of 3.
    assert!(md.contains("2 of 3 cases pass."), "{md}");
    // Sections in name order, each once.
    let (ia, ib, ic) = (
        md.find("`a`").unwrap(),
        md.find("`b`").unwrap(),
        md.find("`c`").unwrap(),
    );
    assert!(ia < ib && ib < ic);
    assert_eq!(md.matches("## `a`").count(), 1);
}
