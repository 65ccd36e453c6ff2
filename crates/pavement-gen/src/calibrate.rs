//! Calibration of eq. (1), `n = n0 + A·n̄_c` (Zhou et al. 2018, §3.2.3, Fig. 5): the
//! same specimen compressed step by step by a lid, `(n̄_c, n)` recorded at each step,
//! and the least-squares line through them.
//!
//! The lid (a plane wall) moves down from the box height `H_i` at a constant speed
//! chosen so that it travels `strain·H_i` over `records × steps_per_record` steps, with
//! gravity, friction and local damping on (quasi-static). After each block of steps the
//! mean stone coordination `n̄_c` ([`crate::measure::coordination`]) and the air voids
//! of the box under the lid, `n = 1 − V_stone/(φ_s L W h)`, `h` the lid's height, are
//! recorded; the fit is `mortar_model::AirVoidLaw::fit`, the law `mortar-model` reads.
//!
//! Table 3 as printed has `A > 0` (voids rise with contacts); `mortar-model` defaults to
//! the exchanged reading with `A < 0` ([`mortar_model::AirVoidLaw::PAPER_CORRECTED`]).
//! [`Calibration::supports_exchanged_reading`] says which sign the simulation gives. With
//! the default options on sphere specimens the answer depends on the specimen: a
//! 5 × 5 × 4 cm slab gives `A` = −0.043 (R² 0.89), a 10 × 10 × 6 cm slab `A` = +0.022
//! (R² 0.46) (`pack-eq1-calibration`): 4 % of lid travel in a closed mould does not
//! decide the sign; longer and slower compression is the next thing to try.

use crate::error::{Result, positive};
use crate::measure::coordination;
use crate::pack::run_params;
use crate::specimen::{DemSettings, Specimen, StoneGeometry, Walls};
use dem_core::step;
use mortar_model::{AirVoidFit, AirVoidLaw};
use serde::{Deserialize, Serialize};

/// Verlet skin of the compression, as a multiple of the smallest pebble radius: a fifth,
/// short enough that the listed contacts' critical step stays above the step of a
/// specimen compressed by the lid (the run refuses a step above it).
const CALIBRATION_SKIN: f64 = 0.2;

/// Options of the compression.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CalibrationOptions {
    /// Total lid travel as a fraction of the box height (0–0.5).
    pub strain: f64,
    /// Number of `(n̄_c, n)` records (≥ 2).
    pub records: usize,
    /// DEM steps between records (≥ 1).
    pub steps_per_record: usize,
    /// Friction coefficient of the stones.
    pub friction: f64,
    /// Gravity, m/s².
    pub gravity: f64,
    /// Contact settings.
    pub dem: DemSettings,
}

impl Default for CalibrationOptions {
    /// 4 % compression in 8 records of 500 steps, friction 0.5, g = 9.81 m/s².
    fn default() -> Self {
        CalibrationOptions {
            strain: 0.04,
            records: 8,
            steps_per_record: 500,
            friction: 0.5,
            gravity: 9.81,
            dem: DemSettings::default(),
        }
    }
}

/// The result of [`calibrate`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Calibration {
    /// The `(n̄_c, n)` records (n as a fraction).
    pub points: Vec<(f64, f64)>,
    /// The fitted law with `R²`.
    pub fit: AirVoidFit,
}

impl Calibration {
    /// Whether the fitted slope has the sign of the exchanged reading of Table 3
    /// (`A < 0`, `mortar-model`'s default) rather than of Table 3 as printed (`A > 0`).
    pub fn supports_exchanged_reading(&self) -> bool {
        self.fit.law.a < 0.0
    }
    /// The fitted law in the JSON form `mortar_model::AirVoidLaw` deserialises.
    pub fn law_json(&self) -> String {
        format!(
            "{{ \"n0\": {:?}, \"a\": {:?} }}",
            self.fit.law.n0, self.fit.law.a
        )
    }
}

/// Fits eq. (1) to `(n̄_c, n)` pairs (a thin wrapper of `AirVoidLaw::fit`).
pub fn fit_eq1(points: &[(f64, f64)]) -> Result<AirVoidFit> {
    Ok(AirVoidLaw::fit(points)?)
}

/// Compresses `specimen` (module docs) and fits eq. (1).
pub fn calibrate(
    specimen: &Specimen,
    geometry: &StoneGeometry,
    options: &CalibrationOptions,
) -> Result<Calibration> {
    crate::error::fraction("calibration.strain", options.strain, 1e-6, 0.5)?;
    positive(
        "calibration.records",
        options.records.saturating_sub(1) as f64,
    )?;
    positive(
        "calibration.steps_per_record",
        options.steps_per_record as f64,
    )?;
    options.dem.validate()?;
    let h0 = specimen.box_size[2];
    // A first world to find the time step; the lid speed follows from it.
    let probe = specimen.world(
        geometry,
        &options.dem,
        options.friction,
        1.0,
        Walls {
            lid: Some(h0),
            lid_speed: 0.0,
        },
    )?;
    let dt = run_params(&probe, &options.dem, options.gravity, CALIBRATION_SKIN)?.dt();
    let total_steps = (options.records * options.steps_per_record) as f64;
    let speed = options.strain * h0 / (total_steps * dt);
    let mut world = specimen.world(
        geometry,
        &options.dem,
        options.friction,
        1.0,
        Walls {
            lid: Some(h0),
            lid_speed: speed,
        },
    )?;
    let params =
        run_params(&world, &options.dem, options.gravity, CALIBRATION_SKIN)?.with_dt(dt)?;
    let vol = specimen.mix.volumetrics()?;
    let [l, w, _] = specimen.box_size;
    let v_stone = specimen.stone_volume();
    let mut points = Vec::with_capacity(options.records);
    for _ in 0..options.records {
        for _ in 0..options.steps_per_record {
            step(&params, &mut world)?;
        }
        let h = h0 - speed * world.time();
        let n = vol.air_voids(v_stone, l * w * h);
        points.push((coordination(&world, specimen.stones.len()).mean, n));
    }
    let fit = fit_eq1(&points)?;
    Ok(Calibration { points, fit })
}
