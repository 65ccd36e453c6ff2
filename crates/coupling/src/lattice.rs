//! A verification specimen: equal spheres stacked simple-cubic, touching, in a box.
//! With it a run's geometry is known in closed form (every bond between face
//! neighbours, `L = d`, `n_c` = the number of face neighbours and walls), so the
//! coupling can be checked against the mortar law directly, and whole runs are small
//! enough for tests.

use dem_core::na::{Point3, UnitQuaternion};
use pavement_gen::{MixDesign, Slab, Specimen, Stone, StoneModel};
use std::f64::consts::PI;

/// Squeeze of the lattice spacing (relative) so that neighbours overlap slightly and
/// touch at set-up.
pub const SQUEEZE: f64 = 1.0e-3;

/// A box of `nx × ny × layers` spheres of diameter `d` (m), spaced `(1 − SQUEEZE)·d`,
/// the first layer on the floor; the slab takes the box's size and the PA 0/16 mix.
pub fn lattice(nx: usize, ny: usize, layers: usize, d: f64) -> crate::Result<Specimen> {
    let (l, w, h) = (nx as f64 * d, ny as f64 * d, layers as f64 * d);
    let s = (1.0 - SQUEEZE) * d;
    let mut stones = Vec::with_capacity(nx * ny * layers);
    let mut origin = Vec::with_capacity(nx * ny * layers);
    for k in 0..layers {
        for j in 0..ny {
            for i in 0..nx {
                stones.push(Stone {
                    class: 0,
                    shape: 0,
                    size: d,
                    volume: PI * d * d * d / 6.0,
                });
                origin.push(Point3::new(
                    0.5 * d + i as f64 * s,
                    0.5 * d + j as f64 * s,
                    0.5 * d + k as f64 * s,
                ));
            }
        }
    }
    let n = stones.len();
    Ok(Specimen {
        mix: MixDesign::pa_0_16(),
        slab: Slab::new(l, w, h, 0.2, 0.25)?,
        model: StoneModel::Spheres,
        seed: 0,
        box_size: [l, w, h],
        stones,
        origin,
        orientation: vec![UnitQuaternion::identity(); n],
    })
}
