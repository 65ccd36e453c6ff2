//! Every verification case, at quick fidelity, passes every row.

use tests::case::{Context, Kind};
use tests::registry;

#[test]
fn every_verification_case_passes_at_quick_fidelity() {
    let ctx = Context::quick();
    let mut failures = Vec::new();
    for case in registry::cases()
        .into_iter()
        .filter(|c| c.kind == Kind::Verify)
    {
        match case.record(&ctx) {
            Ok(rec) => {
                assert!(!rec.rows.is_empty(), "case {} produced no rows", case.name);
                for row in rec.rows.iter().filter(|r| !r.ok()) {
                    failures.push(format!(
                        "{}: {} = {} {:?}",
                        case.name, row.quantity, row.value, row.check
                    ));
                }
            }
            Err(e) => failures.push(format!("{}: could not run: {e}", case.name)),
        }
    }
    assert!(
        failures.is_empty(),
        "failing rows:\n{}",
        failures.join("\n")
    );
}

#[test]
fn every_benchmark_case_runs_at_quick_fidelity() {
    // Benchmarks carry no checks, but their code must run and produce finite figures.
    let ctx = Context {
        peers: false,
        ..Context::quick()
    };
    for case in registry::cases()
        .into_iter()
        .filter(|c| c.kind == Kind::Bench)
    {
        let rec = case
            .record(&ctx)
            .unwrap_or_else(|e| panic!("{}: {e}", case.name));
        assert!(!rec.rows.is_empty(), "{}", case.name);
        for row in &rec.rows {
            assert!(
                row.value.is_finite(),
                "{}: {} = {}",
                case.name,
                row.quantity,
                row.value
            );
            // A benchmark that compares its thread counts reports 1 for identical bits.
            if row.quantity == "identical_across_threads" {
                assert_eq!(
                    row.value, 1.0,
                    "{}: results differ across threads",
                    case.name
                );
            }
        }
    }
}

#[test]
fn case_names_are_unique_and_well_formed() {
    let cases = registry::cases();
    for (i, a) in cases.iter().enumerate() {
        assert!(
            a.name
                .chars()
                .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '-' || c == '.'),
            "case name '{}' must be lowercase-kebab (digits and '.' allowed: it is a file name)",
            a.name
        );
        assert!(!a.summary.is_empty(), "{} has no summary", a.name);
        for b in &cases[i + 1..] {
            assert_ne!(a.name, b.name, "duplicate case name");
        }
    }
}
