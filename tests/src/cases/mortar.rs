//! Verification and benchmark cases of `mortar-model`.
//!
//! - `mortar-table3`: the paper's law at the temperatures of its four cases against
//!   independently computed closed forms and Table 3's printed effective strength.
//! - `mortar-air-void-fit`: eq. (1) calibrated from a synthetic compression series with
//!   known coefficients and seeded noise, as the paper calibrates it from its Fig. 5.
//! - `mortar-extremes`: the ends of the validity range answer finitely; the pole of
//!   eq. (7) and the stability extremes −30 °C and 250 °C are refused.
//! - `mortar-eval` (bench): full mortar states per second on one thread, the per-bond
//!   cost the coupling pays every DEM cycle.

use crate::case::{Case, CaseError, Context, Kind};
use crate::record::Row;
use mortar_model::{AirVoidLaw, MortarLaw, PaperLaw};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The cases of `mortar-model`.
pub fn cases() -> Vec<Case> {
    vec![
        Case {
            name: "mortar-table3",
            krate: "mortar-model",
            kind: Kind::Verify,
            summary: "Eqs. (2), (5)-(7) at 20, 60, 90, 120, 142 °C against closed forms computed independently and Table 3's printed effective strength.",
            run: table3,
        },
        Case {
            name: "mortar-air-void-fit",
            krate: "mortar-model",
            kind: Kind::Verify,
            summary: "Eq. (1) fitted to a seeded synthetic compression series (n = 28.765 % - 2.8706 %·n_c plus 0.3 % noise) recovers its coefficients within 4 standard errors.",
            run: air_void_fit,
        },
        Case {
            name: "mortar-extremes",
            krate: "mortar-model",
            kind: Kind::Verify,
            summary: "Finite states at the ends of the validity range; refusal (1 = refused) at the pole of eq. (7), -30 °C and 250 °C.",
            run: extremes,
        },
        Case {
            name: "mortar-eval",
            krate: "mortar-model",
            kind: Kind::Bench,
            summary: "Full mortar states (eqs. 2-12) per second on one thread over a sweep of temperature and coordination.",
            run: eval_bench,
        },
    ]
}

fn err(e: mortar_model::MortarError) -> CaseError {
    CaseError::from_err("mortar law", e)
}

/// Closed forms evaluated outside this code (double precision): (T, E* Pa, ε_r, φ_t °).
const CLOSED_FORMS: [(f64, f64, f64, f64); 5] = [
    (
        20.0,
        918_296_126.075_940_7,
        0.011_860_497_543_207_53,
        20.906_817_041_522_49,
    ),
    (
        60.0,
        4_147_558.782_709_628,
        0.005_773_123_935_963_968,
        20.773_742_142_857_14,
    ),
    (
        90.0,
        72_260.322_951_688_88,
        0.003_364_277_884_421_45,
        20.748_148_421_723_88,
    ),
    (
        120.0,
        1_258.946_418_035_112,
        0.001_960_527_057_647_063,
        20.735_426_671_436_01,
    ),
    (
        142.0,
        64.588_118_775_713_41,
        0.001_319_447_837_362_897,
        20.729_594_171_513_9,
    ),
];

fn table3(_: &Context) -> Result<Vec<Row>, CaseError> {
    let law = PaperLaw::paper();
    let mut rows = Vec::new();
    for (t, e, eps, phi_t) in CLOSED_FORMS {
        let s = law.state(t, 6.0).map_err(err)?;
        let tag = format!("{t:.0}c");
        // Same formula, other evaluation order: agreement to round-off.
        rows.push(Row::relative(
            &format!("modulus_{tag}"),
            s.modulus,
            e,
            1e-12,
            "Pa",
        ));
        rows.push(Row::relative(
            &format!("critical_strain_{tag}"),
            s.critical_strain,
            eps,
            1e-12,
            "1",
        ));
        rows.push(Row::relative(
            &format!("friction_angle_t_{tag}"),
            s.friction_angle_t.to_degrees(),
            phi_t,
            1e-12,
            "deg",
        ));
        // Table 3 prints 232.29 for 0.017·13664 = 232.288 (8.6e-6 apart): 1e-5.
        let table3 = 232.29e6 * (-0.153 * t).exp();
        rows.push(Row::relative(
            &format!("effective_strength_{tag}"),
            s.effective_strength,
            table3,
            1e-5,
            "Pa",
        ));
    }
    Ok(rows)
}

fn air_void_fit(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    let truth = AirVoidLaw::PAPER_CORRECTED;
    let points = if ctx.full() { 2000 } else { 200 };
    let noise = 0.003; // 0.3 % air voids: the scatter of a DEM compression series
    let mut rng = ChaCha8Rng::seed_from_u64(2018);
    let pairs: Vec<(f64, f64)> = (0..points)
        .map(|i| {
            let nc = 2.0 + 3.0 * i as f64 / (points - 1) as f64;
            // uniform noise of half-width √3·σ has standard deviation σ
            let u: f64 = rng.random_range(-1.0..1.0);
            (nc, truth.n0 + truth.a * nc + u * noise * 3f64.sqrt())
        })
        .collect();
    let fit = AirVoidLaw::fit(&pairs).map_err(err)?;
    // Standard errors of OLS: se(a) = σ/√Sxx, se(n0) = σ·√(1/m + x̄²/Sxx).
    let m = points as f64;
    let xm = pairs.iter().map(|p| p.0).sum::<f64>() / m;
    let sxx: f64 = pairs.iter().map(|p| (p.0 - xm).powi(2)).sum();
    let se_a = noise / sxx.sqrt();
    let se_n0 = noise * (1.0 / m + xm * xm / sxx).sqrt();
    Ok(vec![
        // 4 standard errors: a fixed seed, and a false failure rate of 6e-5 if it changed
        Row::absolute("slope_a", fit.law.a, truth.a, 4.0 * se_a, "1"),
        Row::absolute("intercept_n0", fit.law.n0, truth.n0, 4.0 * se_n0, "1"),
        // the research note's acceptance for the paper's Fig. 5 fit: R² > 0.9
        Row::range("r_squared", fit.r_squared, Some(0.9), Some(1.0), "1"),
    ])
}

fn extremes(_: &Context) -> Result<Vec<Row>, CaseError> {
    let law = PaperLaw::paper();
    let range = law.valid_temperatures();
    let mut rows = Vec::new();
    for (name, t) in [("min", range.min_c), ("max", range.max_c)] {
        let s = law.state(t, 0.0).map_err(err)?;
        let finite = [
            s.modulus,
            s.effective_strength,
            s.friction_angle,
            s.cohesion,
            s.radius_ratio,
        ]
        .iter()
        .all(|v| v.is_finite());
        rows.push(Row::absolute(
            &format!("finite_at_{name}"),
            f64::from(u8::from(finite)),
            1.0,
            0.0,
            "1",
        ));
    }
    for (name, t) in [
        ("refused_at_pole", mortar_model::friction::HOPKINS_POLE_C),
        ("refused_at_minus30c", -30.0),
        ("refused_at_250c", 250.0),
    ] {
        let refused = law.state(t, 6.0).is_err();
        rows.push(Row::absolute(
            name,
            f64::from(u8::from(refused)),
            1.0,
            0.0,
            "1",
        ));
    }
    Ok(rows)
}

fn eval_bench(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    let law = PaperLaw::paper();
    let n: usize = if ctx.full() { 4_000_000 } else { 40_000 };
    let mut times = Vec::new();
    let mut checksum = 0.0;
    for _ in 0..5 {
        let start = std::time::Instant::now();
        for i in 0..n {
            let t = 20.0 + 120.0 * (i % 1000) as f64 / 1000.0;
            let nc = (i % 13) as f64;
            let s = law.state(t, nc).map_err(err)?;
            checksum += s.effective_strength * 1e-30;
        }
        times.push(start.elapsed().as_secs_f64());
    }
    times.sort_by(f64::total_cmp);
    let median = times[times.len() / 2];
    std::hint::black_box(checksum);
    Ok(vec![
        Row::measured("states_per_s", n as f64 / median, "1/s").with_threads(1),
        Row::measured("ns_per_state", median / n as f64 * 1e9, "ns").with_threads(1),
    ])
}
