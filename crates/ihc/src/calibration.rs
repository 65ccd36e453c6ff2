//! `ihc calibrate`: the coil current that gives a target surface temperature rise.
//!
//! The paper (§3.1) reports the surface rises of its induction heating (+30 K from
//! 60 °C, +22 K from 120 °C), not the coil current. The eddy-current problem is linear,
//! so the Joule heat scales with `I²`: one solve of the scene's coils at 1 A
//! ([`coupling::induction::calibrated_rise`], a 2D planar em-fem solve of the go and
//! return conductors over the lift) and the scene's heat model fix the current `I` whose
//! surface rise behind the coil is the target ([`em_fem::calibrate_current`]). Because σ
//! of the mix scales `q` in this thin-skin regime, a different σ changes the current,
//! not the calibrated heat (`em_fem::calibrate`).

use coupling::Scene;
use serde::Serialize;

/// One calibration: a target and what it takes.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CalibrationRow {
    /// Where the target came from: a case name, or `--rise`.
    pub target: String,
    /// Target surface rise behind the coil, K.
    pub target_rise: f64,
    /// Coil speed, m/s.
    pub speed: f64,
    /// The coil current (peak, the coils in series), A.
    pub current: f64,
    /// Joule power per metre of coil length at that current, W/m.
    pub power_per_length: f64,
    /// Coil resistance per metre at the scene's frequency, Ω/m.
    pub resistance_per_length: f64,
    /// Coil inductance per metre, H/m.
    pub inductance_per_length: f64,
    /// The calibrated surface rise (the target, to the calibration's tolerance), K.
    pub surface_rise: f64,
    /// The calibrated rise at the bottom of the lift, K.
    pub bottom_rise: f64,
    /// Triangles of the eddy-current mesh.
    pub mesh_cells: usize,
}

/// Why a calibration did not run.
#[derive(Debug)]
pub enum CalibrationFailure {
    /// A bad argument or a scene with nothing to calibrate (exit code 2).
    Usage(String),
    /// The solve itself failed (exit code 1).
    Solve(coupling::CouplingError),
}

/// Calibrates the scene's coil to `rise` (K), or to every case's induction rise when
/// `rise` is `None`, at `speed` (m/s; default the scene's roller speed).
pub fn calibrate(
    scene: &Scene,
    rise: Option<f64>,
    speed: Option<f64>,
) -> Result<Vec<CalibrationRow>, CalibrationFailure> {
    if let Some(r) = rise
        && !(r.is_finite() && r > 0.0)
    {
        return Err(CalibrationFailure::Usage(format!(
            "--rise {r}: the target surface rise must be a finite number of kelvin > 0"
        )));
    }
    if let Some(v) = speed
        && !(v.is_finite() && v > 0.0)
    {
        return Err(CalibrationFailure::Usage(format!(
            "--speed {v}: the coil speed must be finite and > 0 m/s"
        )));
    }
    let speed = speed.unwrap_or(scene.roller.speed);
    let targets: Vec<(String, f64)> = match rise {
        Some(r) => vec![("--rise".to_owned(), r)],
        None => scene
            .cases
            .iter()
            .filter_map(|c| c.induction_rise.map(|r| (c.name.clone(), r)))
            .collect(),
    };
    if targets.is_empty() {
        return Err(CalibrationFailure::Usage(
            "the scene has no case with an induction rise: give one with --rise".into(),
        ));
    }
    targets
        .into_iter()
        .map(|(target, r)| {
            let (_, report) = coupling::induction::calibrated_rise(
                &scene.induction,
                scene.specimen.thickness,
                speed,
                r,
            )
            .map_err(CalibrationFailure::Solve)?;
            Ok(CalibrationRow {
                target,
                target_rise: r,
                speed,
                current: report.current,
                power_per_length: report.power_per_length_1a * report.current * report.current,
                resistance_per_length: report.resistance,
                inductance_per_length: report.inductance,
                surface_rise: report.surface_rise,
                bottom_rise: report.bottom_rise,
                mesh_cells: report.cells,
            })
        })
        .collect()
}

/// The rows as a text table.
pub fn table(rows: &[CalibrationRow]) -> String {
    let mut s = String::from(
        "target    rise (K)  speed (m/s)  current (A)  power (W/m)  R (Ohm/m)   L (H/m)     bottom rise (K)\n",
    );
    for r in rows {
        s.push_str(&format!(
            "{:<9} {:>8.2}  {:>11.3}  {:>11.4e}  {:>11.4e}  {:>10.4e}  {:>10.4e}  {:>8.2}\n",
            r.target,
            r.target_rise,
            r.speed,
            r.current,
            r.power_per_length,
            r.resistance_per_length,
            r.inductance_per_length,
            r.bottom_rise
        ));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_scene_calibrates_both_induction_cases_and_the_heat_goes_as_i_squared() {
        let scene = Scene::default();
        let rows = calibrate(&scene, None, None).unwrap();
        let names: Vec<&str> = rows.iter().map(|r| r.target.as_str()).collect();
        assert_eq!(names, ["case2", "case4"]);
        for r in &rows {
            // the calibration lands on the target (its secant tolerance is 1e-12)
            assert!((r.surface_rise - r.target_rise).abs() < 1e-9 * r.target_rise);
            assert!(r.current > 0.0 && r.bottom_rise > 0.0 && r.bottom_rise < r.surface_rise);
            // Poynting per metre: P = ½ R I²
            let half_ri2 = 0.5 * r.resistance_per_length * r.current * r.current;
            assert!((r.power_per_length - half_ri2).abs() < 1e-6 * half_ri2);
        }
        // the rise is linear in the heat and the heat quadratic in the current:
        // I₂/I₄ = √(30/22), independently of the solve
        let ratio = rows[0].current / rows[1].current;
        assert!((ratio - (30.0f64 / 22.0).sqrt()).abs() < 1e-9, "{ratio}");
        // --rise gives the case's current; a slower coil needs less current (I ∝ √v)
        let one = calibrate(&scene, Some(30.0), None).unwrap();
        assert_eq!(one.len(), 1);
        assert!((one[0].current - rows[0].current).abs() < 1e-12 * rows[0].current);
        let slow = calibrate(&scene, Some(30.0), Some(0.25 * scene.roller.speed)).unwrap();
        assert!((slow[0].current - 0.5 * rows[0].current).abs() < 1e-9 * rows[0].current);
        let text = table(&rows);
        assert_eq!(text.lines().count(), 3);
        assert!(text.contains("case2") && text.contains("case4"));
    }

    #[test]
    fn bad_targets_and_speeds_are_refused_by_name() {
        let scene = Scene::default();
        for (rise, speed, word) in [
            (Some(-1.0), None, "--rise"),
            (Some(f64::NAN), None, "--rise"),
            (None, Some(0.0), "--speed"),
        ] {
            match calibrate(&scene, rise, speed) {
                Err(CalibrationFailure::Usage(m)) => assert!(m.contains(word), "{m}"),
                other => panic!("expected a usage error, got {other:?}"),
            }
        }
        let mut none = Scene::default();
        none.cases.iter_mut().for_each(|c| c.induction_rise = None);
        assert!(matches!(
            calibrate(&none, None, None),
            Err(CalibrationFailure::Usage(_))
        ));
    }
}
