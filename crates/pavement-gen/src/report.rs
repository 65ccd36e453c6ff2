//! What a packed specimen is, measured: the summary that `ihc pack` prints and writes
//! as `summary.json` ([`PackReport`]).
//!
//! It gathers the measurements of [`crate::measure`] for one [`Packed`] result: the
//! counts (stones, bodies, touching contacts, DEM steps), the air voids of the whole
//! box (the set initial air voids by construction, less the overlaps left) and below
//! the free surface with the thirds of that height (Fig. 11c,d), the mean stone
//! coordination `n̄_c` (the abscissa of eq. 1), and the gradation by mass of the stones
//! drawn against the mix's curve (Table 1 for PA 0/16).

use crate::error::Result;
use crate::measure::{
    AirVoids, Region, air_void_profile_to, air_voids_exact, air_voids_to, air_voids_voxel,
    coordination, specimen_gradation, surface_height,
};
use crate::pack::Packed;
use crate::shape::StoneModel;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;

/// One sieve of the gradation check.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SieveRow {
    /// Sieve aperture, mm.
    pub sieve_mm: f64,
    /// Cumulative % retained of the mix design.
    pub target: f64,
    /// Cumulative % retained of the stones drawn (the finer material in the mix's
    /// share, [`crate::measure::specimen_gradation`]).
    pub generated: f64,
}

/// The summary of a packed specimen (module docs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PackReport {
    /// Stones (bodies for spheres, clumps otherwise).
    pub stones: usize,
    /// Pebbles per stone (0 for spheres).
    pub pebbles_per_stone: usize,
    /// DEM bodies (spheres or pebbles).
    pub bodies: usize,
    /// Touching contacts at the end (body–body and body–wall).
    pub contacts: usize,
    /// DEM steps of the whole procedure.
    pub steps: u64,
    /// The box `L × W × H_i`, m.
    pub box_size: [f64; 3],
    /// The air voids the box was sized for (the slab's initial air voids), fraction.
    pub set_air_voids: f64,
    /// Air voids of the whole box.
    pub air_voids_box: AirVoids,
    /// Height of the free surface ([`crate::measure::surface_height`]), m.
    pub surface_height: f64,
    /// Air voids from the floor to the free surface.
    pub air_voids_below_surface: AirVoids,
    /// Air voids of the bottom, middle and top thirds of the free-surface height.
    pub thirds: [AirVoids; 3],
    /// Mean stone coordination `n̄_c` (stones touching stones).
    pub coordination: f64,
    /// Mean relative overlap at the end of each growth stage.
    pub stage_overlap: Vec<f64>,
    /// The gradation check, coarsest sieve first, down to the cut size.
    pub gradation: Vec<SieveRow>,
}

impl PackReport {
    /// Measures `packed`; voxel counts (clumps) use cells of side `voxel_size` (m).
    pub fn new(packed: &Packed, voxel_size: f64) -> Result<PackReport> {
        let s = &packed.specimen;
        let w = &packed.world;
        let g = &packed.geometry;
        let whole = Region::whole(s);
        let air_voids_box = match s.model {
            StoneModel::Spheres => air_voids_exact(s, w, &whole)?,
            StoneModel::Clumps { .. } => air_voids_voxel(s, g, &whole, voxel_size)?,
        };
        let h_s = surface_height(s, w, 0.0, s.box_size[0]);
        let (below, thirds) = if h_s > 0.0 {
            (
                air_voids_to(s, w, g, voxel_size, h_s)?,
                air_void_profile_to(s, w, g, voxel_size, h_s)?,
            )
        } else {
            // No stone at all: the box's own (empty) figure everywhere.
            (air_voids_box, [air_voids_box; 3])
        };
        let generated = specimen_gradation(s)?;
        let gradation = s
            .mix
            .gradation
            .sieves_mm()
            .iter()
            .zip(s.mix.gradation.cumulative_retained())
            .zip(generated)
            .map(|((&sieve_mm, &target), generated)| SieveRow {
                sieve_mm,
                target,
                generated,
            })
            .collect();
        Ok(PackReport {
            stones: s.stones.len(),
            pebbles_per_stone: match s.model {
                StoneModel::Spheres => 0,
                StoneModel::Clumps { pebbles } => pebbles,
            },
            bodies: w.bodies().len(),
            contacts: w.contacts().touching(),
            steps: packed.steps,
            box_size: s.box_size,
            set_air_voids: s.slab.initial_air_voids,
            air_voids_box,
            surface_height: h_s,
            air_voids_below_surface: below,
            thirds,
            coordination: coordination(w, s.stones.len()).mean,
            stage_overlap: packed.stage_overlap.clone(),
            gradation,
        })
    }

    /// The report as pretty JSON.
    pub fn to_json(&self) -> String {
        // Plain data: serialising cannot fail (non-finite numbers become null).
        serde_json::to_string_pretty(self).unwrap_or_default()
    }

    /// The report as lines for a terminal.
    pub fn text(&self) -> String {
        let pct = |a: &AirVoids| 100.0 * a.air_voids;
        let mut t = String::new();
        let kind = if self.pebbles_per_stone == 0 {
            "spheres".to_string()
        } else {
            format!("clumps of {} pebbles", self.pebbles_per_stone)
        };
        let _ = writeln!(
            t,
            "{} stones ({kind}), {} bodies, {} contacts, {} DEM steps",
            self.stones, self.bodies, self.contacts, self.steps
        );
        let [l, w, h] = self.box_size;
        let _ = writeln!(
            t,
            "box {:.3} x {:.3} x {:.4} m: air voids {:.2} % (set {:.2} %)",
            l,
            w,
            h,
            pct(&self.air_voids_box),
            100.0 * self.set_air_voids
        );
        let [b, m, top] = &self.thirds;
        let _ = writeln!(
            t,
            "free surface at {:.4} m: air voids below it {:.2} % (bottom {:.2}, middle {:.2}, top {:.2} %)",
            self.surface_height,
            pct(&self.air_voids_below_surface),
            pct(b),
            pct(m),
            pct(top)
        );
        let _ = writeln!(t, "mean stone coordination {:.3}", self.coordination);
        let _ = writeln!(t, "sieve mm   target %   generated % (cumulative retained)");
        for r in &self.gradation {
            let _ = writeln!(
                t,
                "{:7.3}   {:8.2}   {:11.2}",
                r.sieve_mm, r.target, r.generated
            );
        }
        t
    }
}
