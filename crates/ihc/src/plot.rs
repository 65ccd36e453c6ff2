//! `mortar.png`: the curves of the paper's Figs. 6–7 (modulus and strengths against
//! temperature) and the friction angles of eqs. (7)–(8), drawn with plotters and an
//! embedded DejaVu Sans, so no system font library is needed.

use crate::mortar_report::Report;
use plotters::prelude::*;
use std::path::Path;

/// DejaVu Sans (Bitstream Vera licence, `assets/DejaVuSans-LICENSE.txt`).
static FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

/// Registers the embedded font under the family `sans-serif` (idempotent).
fn register_font() -> Result<(), String> {
    plotters::style::register_font("sans-serif", FontStyle::Normal, FONT)
        .map_err(|_| "the embedded font could not be read".to_owned())
}

/// A labelled curve: label, points (°C, value), colour, line width in px.
type Curve = (&'static str, Vec<(f64, f64)>, RGBColor, u32);

fn fail<E: std::fmt::Debug>(e: E) -> String {
    format!("drawing mortar.png: {e:?}")
}

/// Log-axis bounds of positive values, padded by a factor 2 either side.
fn log_bounds(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| *v > 0.0 && v.is_finite())
        .fold((f64::INFINITY, 0.0f64), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if lo.is_finite() && hi > 0.0 {
        (lo / 2.0, hi * 2.0)
    } else {
        (1e-6, 1.0)
    }
}

/// Draws the three panels of the report into a PNG at `path`.
pub fn mortar_png(report: &Report, path: &Path) -> Result<(), String> {
    register_font()?;
    let t: Vec<f64> = report.rows.iter().map(|r| r.state.temperature_c).collect();
    let (t0, t1) = match (t.first(), t.last()) {
        (Some(&a), Some(&b)) if b > a => (a, b),
        (Some(&a), _) => (a - 1.0, a + 1.0),
        _ => return Err("no temperatures to plot".into()),
    };
    let mpa = |f: fn(&crate::mortar_report::ReportRow) -> f64| -> Vec<(f64, f64)> {
        report
            .rows
            .iter()
            .map(|r| (r.state.temperature_c, f(r) / 1e6))
            .collect()
    };
    let modulus = mpa(|r| r.state.modulus);
    let tensile = mpa(|r| r.state.tensile_strength);
    let strain_limit = mpa(|r| r.state.critical_strain * r.state.modulus);
    let effective = mpa(|r| r.state.effective_strength);
    let phi_t: Vec<(f64, f64)> = report
        .rows
        .iter()
        .map(|r| (r.state.temperature_c, r.state.friction_angle_t.to_degrees()))
        .collect();
    let phi: Vec<(f64, f64)> = report
        .rows
        .iter()
        .map(|r| (r.state.temperature_c, r.state.friction_angle_deg()))
        .collect();

    let root = BitMapBackend::new(path, (1800, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(fail)?;
    let panels = root.split_evenly((1, 3));

    // (a) Fig. 6: dynamic modulus, eq. (2)
    let (lo, hi) = log_bounds(modulus.iter().map(|p| p.1));
    let mut a = ChartBuilder::on(&panels[0])
        .caption("(a) Dynamic modulus, eq. (2)", ("sans-serif", 24))
        .margin(20)
        .x_label_area_size(50)
        .y_label_area_size(90)
        .build_cartesian_2d(t0..t1, (lo..hi).log_scale())
        .map_err(fail)?;
    a.configure_mesh()
        .x_desc("Temperature T [°C]")
        .y_desc("E* [MPa]")
        .y_label_formatter(&|v| format!("{v:.0e}"))
        .label_style(("sans-serif", 16))
        .draw()
        .map_err(fail)?;
    a.draw_series(LineSeries::new(modulus, BLUE.stroke_width(3)))
        .map_err(fail)?
        .label("E* = 13664·exp(−0.135 T) MPa")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], BLUE.stroke_width(3)));
    a.configure_series_labels()
        .label_font(("sans-serif", 16))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(fail)?;

    // (b) Fig. 7: strengths, eqs. (4)–(6)
    let (lo, hi) = log_bounds(
        tensile
            .iter()
            .chain(&strain_limit)
            .chain(&effective)
            .map(|p| p.1),
    );
    let mut b = ChartBuilder::on(&panels[1])
        .caption("(b) Bond strength, eqs. (4)–(6)", ("sans-serif", 24))
        .margin(20)
        .x_label_area_size(50)
        .y_label_area_size(90)
        .build_cartesian_2d(t0..t1, (lo..hi).log_scale())
        .map_err(fail)?;
    b.configure_mesh()
        .x_desc("Temperature T [°C]")
        .y_desc("strength [MPa]")
        .y_label_formatter(&|v| format!("{v:.0e}"))
        .label_style(("sans-serif", 16))
        .draw()
        .map_err(fail)?;
    let series: [Curve; 3] = [
        ("σ_c, eq. (4)", tensile, RGBColor(230, 120, 0), 6),
        (
            "ε_r·E*, eqs. (2), (6)",
            strain_limit,
            RGBColor(0, 150, 60),
            4,
        ),
        ("σ̄_c = min, eq. (5)", effective, BLACK, 2),
    ];
    for (label, pts, color, width) in series {
        b.draw_series(LineSeries::new(pts, color.stroke_width(width)))
            .map_err(fail)?
            .label(label)
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 24, y)], color.stroke_width(width))
            });
    }
    b.configure_series_labels()
        .label_font(("sans-serif", 16))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(fail)?;

    // (c) friction angles, eqs. (7)–(8)
    let (plo, phi_hi) = phi
        .iter()
        .chain(&phi_t)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), p| {
            (l.min(p.1), h.max(p.1))
        });
    let pad = ((phi_hi - plo) * 0.1).max(0.5);
    let mut c = ChartBuilder::on(&panels[2])
        .caption("(c) Friction angle, eqs. (7)–(8)", ("sans-serif", 24))
        .margin(20)
        .x_label_area_size(50)
        .y_label_area_size(70)
        .build_cartesian_2d(t0..t1, (plo - pad)..(phi_hi + pad))
        .map_err(fail)?;
    c.configure_mesh()
        .x_desc("Temperature T [°C]")
        .y_desc("friction angle [°]")
        .label_style(("sans-serif", 16))
        .draw()
        .map_err(fail)?;
    c.draw_series(LineSeries::new(phi_t, RED.stroke_width(3)))
        .map_err(fail)?
        .label("φ_t, eq. (7)")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], RED.stroke_width(3)));
    let nc_label = format!("φ = γ_nc·φ_t at n_c = {}, eq. (8)", report.coordination);
    c.draw_series(LineSeries::new(phi, MAGENTA.stroke_width(3)))
        .map_err(fail)?
        .label(nc_label)
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], MAGENTA.stroke_width(3)));
    c.configure_series_labels()
        .label_font(("sans-serif", 16))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(fail)?;

    root.present().map_err(fail)
}
