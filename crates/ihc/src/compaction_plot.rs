//! The PNG plots of a compaction run in the style of Fig. 11 of Zhou et al. (2018):
//! (a) the midpoint's air voids against time, (b) air voids per pass for every case,
//! (c), (d) the top and bottom thirds per pass for Cases 2 and 4 (or any case).

use coupling::{PassProfile, PassSummary, Record};
use plotters::prelude::*;
use std::path::Path;

static FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

fn fail<E: std::fmt::Debug>(e: E) -> String {
    format!("drawing a plot: {e:?}")
}

/// A series: label, points, colour.
pub type Series = (String, Vec<(f64, f64)>, RGBColor);

const COLOURS: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
];

/// The colour of series `k`.
pub fn colour(k: usize) -> RGBColor {
    COLOURS[k % COLOURS.len()]
}

/// Draws `series` into a PNG at `path` with the given title and axis labels.
pub fn lines(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
    markers: bool,
) -> Result<(), String> {
    plotters::style::register_font("sans-serif", FontStyle::Normal, FONT)
        .map_err(|_| "the embedded font could not be read".to_owned())?;
    let pts = series.iter().flat_map(|s| s.1.iter());
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for &(x, y) in pts {
        if x.is_finite() && y.is_finite() {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
    }
    if !x0.is_finite() {
        (x0, x1, y0, y1) = (0.0, 1.0, 0.0, 1.0);
    }
    let pad = 0.08 * (y1 - y0).max(1e-3);
    let (y0, y1) = (y0 - pad, y1 + pad);
    let x1 = if x1 > x0 { x1 } else { x0 + 1.0 };
    let root = BitMapBackend::new(path, (900, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(fail)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 22))
        .margin(16)
        .x_label_area_size(44)
        .y_label_area_size(64)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(fail)?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .label_style(("sans-serif", 15))
        .draw()
        .map_err(fail)?;
    for (label, p, c) in series {
        let c = *c;
        chart
            .draw_series(LineSeries::new(p.iter().copied(), c.stroke_width(2)))
            .map_err(fail)?
            .label(label.as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
        if markers {
            chart
                .draw_series(p.iter().map(|&q| Circle::new(q, 4, c.filled())))
                .map_err(fail)?;
        }
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 15))
        .draw()
        .map_err(fail)?;
    root.present().map_err(fail)?;
    Ok(())
}

/// Fig. 11a: the midpoint region's air voids (%) against time.
pub fn fig11a(path: &Path, case: &str, records: &[Record]) -> Result<(), String> {
    let p: Vec<(f64, f64)> = records
        .iter()
        .map(|r| (r.time, 100.0 * r.air_voids_mid))
        .collect();
    lines(
        path,
        &format!("Fig. 11a analogue: midpoint air voids, {case}"),
        "time (s)",
        "air voids (%)",
        &[(case.to_string(), p, colour(0))],
        false,
    )
}

/// Fig. 11b: whole-slab air voids (%) per pass for each case (pass 0: before rolling).
pub fn fig11b(path: &Path, cases: &[(String, f64, Vec<PassSummary>)]) -> Result<(), String> {
    let series: Vec<Series> = cases
        .iter()
        .enumerate()
        .map(|(k, (name, n0, passes))| {
            let mut p = vec![(0.0, 100.0 * n0)];
            p.extend(
                passes
                    .iter()
                    .map(|s| (f64::from(s.pass), 100.0 * s.end.air_voids)),
            );
            (name.clone(), p, colour(k))
        })
        .collect();
    lines(
        path,
        "Fig. 11b analogue: air voids per pass",
        "roller passes",
        "air voids (%)",
        &series,
        true,
    )
}

/// Fig. 11c/d: percent density (100 − air voids) of the top and bottom thirds per pass.
pub fn fig11cd(path: &Path, label: &str, case: &str, passes: &[PassSummary]) -> Result<(), String> {
    let top: Vec<(f64, f64)> = passes
        .iter()
        .map(|s| (f64::from(s.pass), 100.0 * (1.0 - s.end.air_voids_top)))
        .collect();
    let bottom: Vec<(f64, f64)> = passes
        .iter()
        .map(|s| (f64::from(s.pass), 100.0 * (1.0 - s.end.air_voids_bottom)))
        .collect();
    lines(
        path,
        &format!("Fig. 11{label} analogue: density by depth, {case}"),
        "roller passes",
        "percent density (%)",
        &[
            ("top third".into(), top, colour(1)),
            ("bottom third".into(), bottom, colour(0)),
        ],
        true,
    )
}

/// The passes a profile plot shows: before rolling, after the first, the middle and the
/// last pass (each once).
fn shown(profiles: &[PassProfile]) -> Vec<&PassProfile> {
    let n = profiles.len();
    let mut k: Vec<usize> = [0, 1, n / 2, n.saturating_sub(1)]
        .into_iter()
        .filter(|&i| i < n)
        .collect();
    k.dedup();
    k.into_iter().map(|i| &profiles[i]).collect()
}

fn pass_label(p: &PassProfile) -> String {
    if p.pass == 0 {
        "before rolling".into()
    } else {
        format!("after pass {}", p.pass)
    }
}

/// The slab's surface along `x` (the mean column top over `y` of each row of columns,
/// mm, against `x`, cm) and the air voids (%) of its fixed-height layers against their
/// mid-height (mm) up to the layer holding `h_s`, and the air voids (%) of the bands
/// along the slab, each to its own surface, against the band centre (cm), before
/// rolling and after the first, middle and last pass ([`coupling::PassProfile`]):
/// `surface.png`, `layers.png` and `bands.png` in `dir`.
pub fn profiles(dir: &Path, case: &str, profiles: &[PassProfile]) -> Result<(), String> {
    let shown = shown(profiles);
    // One series per shown pass, its points from `points`.
    let series = |points: &dyn Fn(&PassProfile) -> Vec<(f64, f64)>| -> Vec<Series> {
        shown
            .iter()
            .enumerate()
            .map(|(k, p)| (pass_label(p), points(p), colour(k)))
            .collect()
    };
    let surface = series(&|p| {
        p.surface
            .iter()
            .filter(|c| c.mean.is_finite())
            .map(|c| (100.0 * c.x, 1000.0 * c.mean))
            .collect()
    });
    lines(
        &dir.join("surface.png"),
        &format!("surface along the slab (mean column top), {case}"),
        "x (cm)",
        "surface height (mm)",
        &surface,
        false,
    )?;
    let layers = series(&|p| {
        p.layers
            .iter()
            .filter(|l| l.z0 < p.height)
            .map(|l| (500.0 * (l.z0 + l.z1), 100.0 * l.air_voids))
            .collect()
    });
    lines(
        &dir.join("layers.png"),
        &format!("air voids of fixed-height layers, {case}"),
        "layer mid-height (mm)",
        "air voids (%)",
        &layers,
        true,
    )?;
    let bands = series(&|p| {
        p.bands
            .iter()
            .filter(|b| b.air_voids.is_finite())
            .map(|b| (50.0 * (b.x0 + b.x1), 100.0 * b.air_voids))
            .collect()
    });
    lines(
        &dir.join("bands.png"),
        &format!("air voids of bands along the slab, each to its own surface, {case}"),
        "band centre x (cm)",
        "air voids (%)",
        &bands,
        false,
    )
}
