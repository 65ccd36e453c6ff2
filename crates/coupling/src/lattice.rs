//! A verification specimen: equal spheres stacked simple-cubic, touching, in a box.
//! With it a run's geometry is known in closed form (every bond between face
//! neighbours, `L = d`, `n_c` = the number of face neighbours and walls), so the
//! coupling can be checked against the mortar law directly, and whole runs are small
//! enough for tests.

use dem_core::na::{Point3, UnitQuaternion};
use pavement_gen::{MixDesign, Sides, Slab, Specimen, Stone, StoneModel};
use std::f64::consts::PI;

/// Squeeze of the lattice spacing (relative) so that neighbours overlap slightly and
/// touch at set-up.
pub const SQUEEZE: f64 = 1.0e-3;

/// A box of `nx × ny × layers` spheres of diameter `d` (m), spaced `(1 − SQUEEZE)·d`,
/// the first layer on the floor; the slab takes the box's size and the PA 0/16 mix.
pub fn lattice(nx: usize, ny: usize, layers: usize, d: f64) -> crate::Result<Specimen> {
    lattice_with_sides(nx, ny, layers, d, Sides::Walls)
}

/// [`lattice`] with the slab's sides `sides`. Across a periodic width the period is
/// `W = ny·(1 − SQUEEZE)·d`, so that the spheres of the rows `j = 0` and `j = ny − 1`
/// touch through the side as every other pair of neighbours does: every sphere then has
/// two neighbours along `y`, and the lattice's `nx·ny·layers` bonds along `y` (against
/// `nx·(ny − 1)·layers` between walls) are known in closed form.
pub fn lattice_with_sides(
    nx: usize,
    ny: usize,
    layers: usize,
    d: f64,
    sides: Sides,
) -> crate::Result<Specimen> {
    let s = (1.0 - SQUEEZE) * d;
    let w = match sides {
        Sides::Walls => ny as f64 * d,
        Sides::Periodic => ny as f64 * s,
    };
    let (l, h) = (nx as f64 * d, layers as f64 * d);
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
        slab: Slab::new(l, w, h, 0.2, 0.25)?.with_sides(sides),
        model: StoneModel::Spheres,
        seed: 0,
        box_size: [l, w, h],
        stones,
        origin,
        orientation: vec![UnitQuaternion::identity(); n],
    })
}

/// A lattice specimen of `nx × ny × layers` spheres of diameter `d` (m, [`lattice`])
/// with a scene sized to it for short whole-run checks, and its stone geometry
/// (spheres). The scene is the default one with:
///
/// - the slab of the box's size, 2 passes, a 2 ms rest, a 20 % margin;
/// - no drum damper (`roller.damping_time = 0`), so the drum is carried by its
///   contacts alone and momentum checks on it have no damper term;
/// - soft stones (`E = 20 MPa`) and a step at 0.1 of the set-up's critical one (the
///   lattice's contacts multiply as it is rolled, from the 6 face neighbours at
///   set-up, so the step must stay below the critical one of the denser state);
/// - the drum 20 times faster (`dem.speed_up = 20`), 4 records per pass, a midpoint
///   region of half the slab, 1 mm voxels.
pub fn lattice_scene(
    nx: usize,
    ny: usize,
    layers: usize,
    d: f64,
) -> crate::Result<(crate::Scene, Specimen, pavement_gen::StoneGeometry)> {
    lattice_scene_with_sides(nx, ny, layers, d, Sides::Walls)
}

/// [`lattice_scene`] on [`lattice_with_sides`]: the scene's `specimen.sides` is
/// `sides`.
pub fn lattice_scene_with_sides(
    nx: usize,
    ny: usize,
    layers: usize,
    d: f64,
    sides: Sides,
) -> crate::Result<(crate::Scene, Specimen, pavement_gen::StoneGeometry)> {
    let sp = lattice_with_sides(nx, ny, layers, d, sides)?;
    let [l, w, h] = sp.box_size;
    let mut s = crate::Scene::default();
    s.specimen.length = l;
    s.specimen.width = w;
    s.specimen.thickness = h;
    s.specimen.sides = sides;
    s.roller.passes = 2;
    s.roller.settle_time = 0.002;
    s.roller.margin = 0.2;
    s.roller.damping_time = 0.0;
    s.dem.young_modulus = 2.0e7;
    s.dem.dt_fraction = 0.1;
    s.dem.speed_up = 20.0;
    s.measure.records_per_pass = 4;
    s.measure.midpoint_half_width = 0.25 * l;
    s.measure.voxel = 1.0e-3;
    let g = pavement_gen::StoneGeometry::new(StoneModel::Spheres)?;
    Ok((s, sp, g))
}
