//! The findings of §4 of Zhou et al. (2018), checked against a run's pass summaries:
//! for each, whether our run shows it and the numbers that decide it. A finding that
//! does not appear is reported as such.

use coupling::PassSummary;
use serde::Serialize;
use std::collections::BTreeMap;

/// One finding and its verdict.
#[derive(Debug, Clone, Serialize)]
pub struct Finding {
    /// Short key.
    pub key: &'static str,
    /// The paper's statement.
    pub statement: &'static str,
    /// `Some(true)`: shown; `Some(false)`: not shown; `None`: the cases it needs were
    /// not run.
    pub shown: Option<bool>,
    /// The numbers that decide it.
    pub evidence: String,
}

/// Density (1 − air voids) of the whole slab after pass `p` (1-based; the last pass if
/// fewer).
fn density(passes: &[PassSummary], p: usize) -> Option<f64> {
    let s = passes.get(p.min(passes.len()).checked_sub(1)?)?;
    Some(1.0 - s.end.air_voids)
}

/// The findings from the pass summaries of each case (by name `case1` … `case4`),
/// the early stage taken at pass `early` (< 3) and the late stage at the last pass;
/// `midpoint` holds each case's first-pass midpoint air voids over time.
pub fn check(
    cases: &BTreeMap<String, Vec<PassSummary>>,
    first_pass_mid: &BTreeMap<String, Vec<f64>>,
    early: usize,
) -> Vec<Finding> {
    let get = |n: &str| cases.get(n).map(|v| v.as_slice());
    let last = |v: &[PassSummary]| v.len();
    let mut out = Vec::new();
    // Early stage ordering.
    let early_d: Option<Vec<f64>> = ["case1", "case2", "case3", "case4"]
        .iter()
        .map(|n| get(n).and_then(|v| density(v, early)))
        .collect();
    out.push(match early_d {
        Some(d) => Finding {
            key: "early_order",
            statement: "Early stage (passes < 3): density Case 1 > Case 2 > Case 3 > Case 4.",
            shown: Some(d[0] > d[1] && d[1] > d[2] && d[2] > d[3]),
            evidence: format!(
                "density after pass {early}: case1 {:.4}, case2 {:.4}, case3 {:.4}, case4 {:.4}",
                d[0], d[1], d[2], d[3]
            ),
        },
        None => missing(
            "early_order",
            "Early stage (passes < 3): density Case 1 > Case 2 > Case 3 > Case 4.",
        ),
    });
    // Late stage: case 2 > case 1.
    out.push(match (get("case1"), get("case2")) {
        (Some(a), Some(b)) => {
            let (da, db) = (density(a, last(a)), density(b, last(b)));
            let (da, db) = (da.unwrap_or(f64::NAN), db.unwrap_or(f64::NAN));
            Finding {
                key: "late_case2_over_case1",
                statement: "Late stage: the induction-heated mix at 60 °C ends denser (Case 2 > Case 1).",
                shown: Some(db > da),
                evidence: format!(
                    "density after the last pass: case1 {da:.4}, case2 {db:.4} (difference {:+.4})",
                    db - da
                ),
            }
        }
        _ => missing("late_case2_over_case1", "Late stage: Case 2 > Case 1."),
    });
    // Small effect of induction at 120 °C (smaller than at 60 °C).
    out.push(
        match (get("case1"), get("case2"), get("case3"), get("case4")) {
            (Some(a), Some(b), Some(c), Some(d)) => {
                let e60 = density(b, last(b)).unwrap_or(f64::NAN)
                    - density(a, last(a)).unwrap_or(f64::NAN);
                let e120 = density(d, last(d)).unwrap_or(f64::NAN)
                    - density(c, last(c)).unwrap_or(f64::NAN);
                Finding {
                    key: "small_effect_at_120",
                    statement: "The effect of induction is small at 120 °C (smaller than at 60 °C).",
                    shown: Some(e120.abs() < e60.abs()),
                    evidence: format!(
                        "final density change by induction: at 60 °C {e60:+.4}, at 120 °C {e120:+.4}"
                    ),
                }
            }
            _ => missing("small_effect_at_120", "The effect of induction is small at 120 °C."),
        },
    );
    // 60 °C with induction: bottom densifies more than top.
    out.push(match get("case2") {
        Some(v) if !v.is_empty() => {
            let (first, end) = (&v[0].end, &v[v.len() - 1].end);
            // Densification from the first pass's end to the last, per third.
            let dt = first.air_voids_top - end.air_voids_top;
            let db = first.air_voids_bottom - end.air_voids_bottom;
            Finding {
                key: "case2_bottom_over_top",
                statement: "At 60 °C with induction (Case 2) the bottom densifies more than the top.",
                shown: Some(db > dt),
                evidence: format!(
                    "air-void fall from pass 1 to the last: top {:.2} points, bottom {:.2} points; final top {:.2} %, bottom {:.2} %",
                    100.0 * dt,
                    100.0 * db,
                    100.0 * end.air_voids_top,
                    100.0 * end.air_voids_bottom
                ),
            }
        }
        _ => missing("case2_bottom_over_top", "Case 2: bottom densifies more than top."),
    });
    // 120 °C with induction: top ≈ bottom (difference under 1 point).
    out.push(match get("case4") {
        Some(v) if !v.is_empty() => {
            let end = &v[v.len() - 1].end;
            let diff = end.air_voids_top - end.air_voids_bottom;
            Finding {
                key: "case4_top_equals_bottom",
                statement: "At 120 °C with induction (Case 4) top and bottom densities are alike (within 1 point of air voids).",
                shown: Some(diff.abs() < 0.01),
                evidence: format!(
                    "final air voids top {:.2} %, bottom {:.2} % (difference {:+.2} points)",
                    100.0 * end.air_voids_top,
                    100.0 * end.air_voids_bottom,
                    100.0 * diff
                ),
            }
        }
        _ => missing("case4_top_equals_bottom", "Case 4: top ≈ bottom."),
    });
    // First-pass fluctuation at the midpoint: falls, rises as the drum passes over, falls.
    out.push(match first_pass_mid.get("case2").or_else(|| first_pass_mid.values().next()) {
        Some(series) if series.len() >= 3 => {
            let rises: usize = series.windows(2).filter(|w| w[1] > w[0]).count();
            let falls: usize = series.windows(2).filter(|w| w[1] < w[0]).count();
            let (lo, hi) = series
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
            Finding {
                key: "first_pass_fluctuation",
                statement: "During the first pass the midpoint's air voids fluctuate: they fall as the drum approaches, rise slightly as it passes over (bonds break in tension), and fall again.",
                shown: Some(rises > 0 && falls > 0),
                evidence: format!(
                    "{} records in pass 1: {falls} falls, {rises} rises, range {:.2}-{:.2} %",
                    series.len(),
                    100.0 * lo,
                    100.0 * hi
                ),
            }
        }
        _ => missing("first_pass_fluctuation", "The first-pass fluctuation at the midpoint."),
    });
    out
}

fn missing(key: &'static str, statement: &'static str) -> Finding {
    Finding {
        key,
        statement,
        shown: None,
        evidence: "the cases it compares were not run".into(),
    }
}

/// The findings as a short Markdown report.
pub fn markdown(findings: &[Finding], title: &str) -> String {
    let mut s = format!(
        "# Findings of §4, checked against our run\n\n{title}\n\n| finding | shown | evidence |\n|---|---|---|\n"
    );
    for f in findings {
        let v = match f.shown {
            Some(true) => "yes",
            Some(false) => "**no**",
            None => "not run",
        };
        s.push_str(&format!("| {} | {v} | {} |\n", f.statement, f.evidence));
    }
    s
}
