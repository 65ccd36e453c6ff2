//! Periodic boundaries in `x` and/or `y`: the domain, wrapping and the minimum image.
//!
//! A periodic axis `k` has a period `[lo_k, hi_k)` of length `L_k = hi_k − lo_k`; space
//! repeats along it with the lattice vectors `n L_k e_k`, `n ∈ ℤ`. Two operations are
//! all the engine needs (Allen & Tildesley, *Computer Simulation of Liquids*, 2nd ed.
//! 2017, §1.6.2 and §5.2):
//!
//! - **wrap**: a position back into the box,
//!   `x_k ← x_k − L_k ⌊(x_k − lo_k)/L_k⌋`, so that `lo_k ≤ x_k < hi_k`;
//! - **minimum image**: the branch vector between two bodies through the nearest copy,
//!   `d_k ← d_k − L_k·round(d_k/L_k)`, so that `|d_k| ≤ L_k/2`.
//!
//! Non-periodic axes are left alone by both. The minimum image is the only image within
//! reach when every period is at least twice the largest search cutoff
//! `r_c = 2R_max + s (+ g_s)` (largest radius, Verlet skin, bond formation gap): two
//! images of one partner are then `L ≥ 2r_c` apart and at most one lies within `r_c`.
//! [`crate::World`] refuses a step (at every contact-list build) when that fails.
//!
//! Bodies, contacts and bonds use these as follows: positions are wrapped after every
//! drift; every `x_j − x_i` of the contact and bond loops, of the neighbour search
//! ([`crate::search`]) and of the Verlet displacement test is taken through
//! [`PeriodicDomain::min_image`]. Contact history and bonds are keyed by body pair, so a
//! body that wraps keeps them; since `min_image(−d) = −min_image(d)` (bitwise:
//! `round` is symmetric), a pair's normal keeps its sign through the boundary, and the
//! per-pair conventions (`n` from `i` to `j`, force on `i`) are those of the open domain. Rigid clumps are to wrap the centre of mass and place their pebbles from
//! it with the same two functions.

use crate::error::{DemError, Result};
use crate::wall::WallKind;
use nalgebra::Vector3;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// One periodic axis: the period `[lo, hi)`, m.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Period {
    lo: f64,
    hi: f64,
    length: f64,
    inv_length: f64,
}

impl Period {
    /// The period `[lo, hi)`, m: both finite, `hi > lo`. `axis` (`"x"` or `"y"`) names
    /// the field in errors.
    fn new(axis: Axis, lo: f64, hi: f64) -> Result<Period> {
        let (f_lo, f_hi, f_len) = axis.fields();
        for (field, v) in [(f_lo, lo), (f_hi, hi)] {
            if !v.is_finite() {
                return Err(DemError::InvalidParameter {
                    field,
                    value: v,
                    reason: "must be finite",
                });
            }
        }
        let length = hi - lo;
        if !(length > 0.0 && length.is_finite()) {
            return Err(DemError::InvalidParameter {
                field: f_len,
                value: length,
                reason: "the period hi − lo must be finite and > 0",
            });
        }
        Ok(Period {
            lo,
            hi,
            length,
            inv_length: 1.0 / length,
        })
    }
    /// Lower end of the period, m (inside the box).
    pub fn lo(&self) -> f64 {
        self.lo
    }
    /// Upper end of the period, m (outside the box: the box is `[lo, hi)`).
    pub fn hi(&self) -> f64 {
        self.hi
    }
    /// The period `L = hi − lo`, m.
    pub fn length(&self) -> f64 {
        self.length
    }

    /// `x` wrapped into `[lo, hi)`: `x − L⌊(x − lo)/L⌋`, m.
    #[inline]
    pub fn wrap(&self, x: f64) -> f64 {
        if x >= self.lo && x < self.hi {
            return x;
        }
        // The common case (a body that just crossed) is one period away: subtracting L
        // once is exact to one rounding, like the general formula below.
        let mut y = if x >= self.hi && x < self.hi + self.length {
            x - self.length
        } else if x < self.lo && x >= self.lo - self.length {
            x + self.length
        } else {
            x - self.length * ((x - self.lo) * self.inv_length).floor()
        };
        // Round-off can land exactly on `hi` (or a hair below `lo`).
        if y >= self.hi {
            y -= self.length;
        }
        if y < self.lo {
            y = self.lo;
        }
        y
    }

    /// The minimum image of a separation `d` along this axis: `d − L·round(d/L)`, m.
    #[inline(always)]
    pub fn min_image(&self, d: f64) -> f64 {
        d - self.length * (d * self.inv_length).round()
    }
}

#[derive(Debug, Clone, Copy)]
enum Axis {
    X,
    Y,
}

impl Axis {
    fn fields(self) -> (&'static str, &'static str, &'static str) {
        match self {
            Axis::X => ("periodic.x.lo", "periodic.x.hi", "periodic.x.length"),
            Axis::Y => ("periodic.y.lo", "periodic.y.hi", "periodic.y.length"),
        }
    }
}

/// Which of `x` and `y` are periodic, and their periods. The default is no periodic
/// axis (an open domain: [`PeriodicDomain::wrap`] and [`PeriodicDomain::min_image`]
/// are the identity).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct PeriodicDomain {
    x: Option<Period>,
    y: Option<Period>,
}

impl PeriodicDomain {
    /// No periodic axis.
    pub fn open() -> PeriodicDomain {
        PeriodicDomain::default()
    }

    /// Periodic in `x` over `[lo, hi)`, m (finite, `hi > lo`; errors name
    /// `periodic.x.lo`, `periodic.x.hi` or `periodic.x.length`).
    pub fn with_x(mut self, lo: f64, hi: f64) -> Result<PeriodicDomain> {
        self.x = Some(Period::new(Axis::X, lo, hi)?);
        Ok(self)
    }

    /// Periodic in `y` over `[lo, hi)`, m (finite, `hi > lo`; errors name
    /// `periodic.y.lo`, `periodic.y.hi` or `periodic.y.length`).
    pub fn with_y(mut self, lo: f64, hi: f64) -> Result<PeriodicDomain> {
        self.y = Some(Period::new(Axis::Y, lo, hi)?);
        Ok(self)
    }

    /// The period along `x`, if periodic.
    pub fn x(&self) -> Option<&Period> {
        self.x.as_ref()
    }
    /// The period along `y`, if periodic.
    pub fn y(&self) -> Option<&Period> {
        self.y.as_ref()
    }
    /// The period along axis `k` (0 = x, 1 = y; `None` for z or a non-periodic axis).
    pub fn axis(&self, k: usize) -> Option<&Period> {
        match k {
            0 => self.x.as_ref(),
            1 => self.y.as_ref(),
            _ => None,
        }
    }

    /// Whether any axis is periodic.
    pub fn is_periodic(&self) -> bool {
        self.x.is_some() || self.y.is_some()
    }

    /// Wraps `position` (m) into the box along every periodic axis:
    /// `x_k ← x_k − L_k⌊(x_k − lo_k)/L_k⌋`. Other components are untouched.
    #[inline]
    pub fn wrap(&self, position: &mut Vector3<f64>) {
        if let Some(p) = &self.x {
            position.x = p.wrap(position.x);
        }
        if let Some(p) = &self.y {
            position.y = p.wrap(position.y);
        }
    }

    /// `position` wrapped into the box (see [`PeriodicDomain::wrap`]), m.
    #[inline]
    pub fn wrapped(&self, mut position: Vector3<f64>) -> Vector3<f64> {
        self.wrap(&mut position);
        position
    }

    /// The minimum-image branch vector of a separation `d = x_j − x_i` (m):
    /// `d_k − L_k·round(d_k/L_k)` along every periodic axis, `d_k` otherwise.
    #[inline(always)]
    pub fn min_image(&self, mut d: Vector3<f64>) -> Vector3<f64> {
        if let Some(p) = &self.x {
            d.x = p.min_image(d.x);
        }
        if let Some(p) = &self.y {
            d.y = p.min_image(d.y);
        }
        d
    }

    /// Refuses a period shorter than `2·cutoff` (m), the condition for the minimum image
    /// to be the only image within reach. The error names the axis and the period.
    pub fn check_cutoff(&self, cutoff: f64) -> Result<()> {
        for (axis, p) in [(Axis::X, &self.x), (Axis::Y, &self.y)] {
            if let Some(p) = p
                && p.length < 2.0 * cutoff
            {
                return Err(DemError::InvalidParameter {
                    field: axis.fields().2,
                    value: p.length,
                    reason: "the period must be at least twice the search cutoff \
                             2·R_max + skin (+ bond formation gap)",
                });
            }
        }
        Ok(())
    }
}

impl PeriodicDomain {
    /// The image of `x` nearest to the point `c` (m): `x_k − L_k·round((x_k − c_k)/L_k)`
    /// along each periodic axis `k`; `x` itself, to the bit, where no shift is needed.
    #[inline]
    pub fn image_near(&self, x: &Vector3<f64>, c: &Vector3<f64>) -> Vector3<f64> {
        let mut y = *x;
        for (k, p) in [(0, self.x), (1, self.y)] {
            if let Some(p) = p {
                let m = ((x[k] - c[k]) * p.inv_length).round();
                if m != 0.0 {
                    y[k] = x[k] - m * p.length;
                }
            }
        }
        y
    }
}

/// Where the walls see the bodies: in a periodic domain each body at its image nearest
/// the wall's centre ([`WallKind::image_centre`]), so a wall near one periodic face acts
/// on the bodies near the other; in an open domain each body where it is. Exact when
/// [`check_walls`] accepts the walls.
pub(crate) struct WallImages {
    domain: PeriodicDomain,
    periodic: bool,
    centres: Vec<Vector3<f64>>,
}

impl WallImages {
    /// The images for `walls` in `domain` (no work in an open domain).
    pub(crate) fn new(domain: &PeriodicDomain, walls: &[WallKind]) -> WallImages {
        let periodic = domain.is_periodic();
        WallImages {
            domain: *domain,
            periodic,
            centres: if periodic {
                walls.iter().map(WallKind::image_centre).collect()
            } else {
                Vec::new()
            },
        }
    }
    /// Where wall `wall` sees the body at `x` (m).
    #[inline(always)]
    pub(crate) fn of(&self, x: &Vector3<f64>, wall: usize) -> Vector3<f64> {
        if self.periodic {
            self.domain.image_near(x, &self.centres[wall])
        } else {
            *x
        }
    }
}

/// Refuses a wall that the image rule of [`WallImages`] cannot serve: along each
/// periodic axis `k` of period `L`, a wall must either be the same all along the axis
/// (a plane whose normal has no `k` component; a drum whose axis is along `k` and
/// whose width covers the period) or reach no farther than `L/2` from its centre,
/// body reach `r` (largest radius plus skin) included: `h_k + r ≤ L/2`, `h_k` its
/// half-extent along `k`. Then the image of a body nearest the wall is the only one
/// the wall can touch.
pub(crate) fn check_walls(domain: &PeriodicDomain, walls: &[WallKind], reach: f64) -> Result<()> {
    for (w, wall) in walls.iter().enumerate() {
        for (k, p) in [(0, domain.x), (1, domain.y)] {
            let Some(p) = p else { continue };
            let (invariant, half) = match wall {
                WallKind::Plane(pl) => (pl.normal()[k] == 0.0, f64::INFINITY),
                WallKind::Cylinder(c) => {
                    let a = c.axis()[k].abs();
                    let half = a * 0.5 * c.width() + c.radius() * (1.0 - a * a).max(0.0).sqrt();
                    (a == 1.0 && c.width() >= p.length, half)
                }
                WallKind::Mesh(m) => {
                    let (lo, hi) = m.world_box();
                    (false, 0.5 * (hi[k] - lo[k]))
                }
            };
            if !invariant && half + reach > 0.5 * p.length {
                return Err(DemError::WallAcrossPeriod {
                    wall: w,
                    axis: if k == 0 { "x" } else { "y" },
                    reach: half + reach,
                    period: p.length,
                });
            }
        }
    }
    Ok(())
}

/// How the pair loops measure `x_j − x_i`: a small capability trait, so that each loop
/// is compiled once for open domains (the identity, no cost) and once for periodic ones.
pub(crate) trait Branch: Sync {
    /// The branch vector for the separation `d = x_j − x_i`, m.
    fn branch(&self, d: Vector3<f64>) -> Vector3<f64>;
    /// The point `x` (m) as stored (wrapped into the box when periodic).
    fn place(&self, x: Vector3<f64>) -> Vector3<f64>;
}

/// The open domain: `x_j − x_i` as it is.
pub(crate) struct Open;

impl Branch for Open {
    #[inline(always)]
    fn branch(&self, d: Vector3<f64>) -> Vector3<f64> {
        d
    }
    #[inline(always)]
    fn place(&self, x: Vector3<f64>) -> Vector3<f64> {
        x
    }
}

impl Branch for PeriodicDomain {
    #[inline(always)]
    fn branch(&self, d: Vector3<f64>) -> Vector3<f64> {
        self.min_image(d)
    }
    #[inline(always)]
    fn place(&self, x: Vector3<f64>) -> Vector3<f64> {
        self.wrapped(x)
    }
}

/// Wraps every position into the box (after the drift; only periodic scenes call it).
pub(crate) fn wrap_all(domain: &PeriodicDomain, positions: &mut [Vector3<f64>]) {
    positions
        .par_iter_mut()
        .with_min_len(crate::split::len(crate::split::BODIES))
        .for_each(|x| domain.wrap(x));
}

/// The checks of a periodic scene at every contact-list build: every period at least
/// twice the cutoff `2R_max + reach` (m; `reach` = skin + bond formation gap), and no
/// gravity along a periodic axis (the potential `−m g·x` would jump by `m g_k L_k`
/// at every wrap; vertical gravity is unaffected by wrapping in `x` and `y`).
pub(crate) fn check_scene(
    domain: &PeriodicDomain,
    radius: &[f64],
    reach: f64,
    gravity: &Vector3<f64>,
) -> Result<()> {
    for k in 0..2 {
        if domain.axis(k).is_some() && gravity[k] != 0.0 {
            return Err(DemError::InvalidParameter {
                field: "params.gravity",
                value: gravity[k],
                reason: "gravity must have no component along a periodic axis                          (the gravitational potential would jump at every wrap)",
            });
        }
    }
    let r_max = radius.iter().copied().fold(0.0, f64::max);
    domain.check_cutoff(2.0 * r_max + reach)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_and_min_image_follow_their_formulas() {
        let d = PeriodicDomain::open().with_x(-1.0, 3.0).unwrap();
        let p = d.x().unwrap();
        assert_eq!(p.length(), 4.0);
        // x − L⌊(x − lo)/L⌋ with L = 4, lo = −1.
        for (x, want) in [
            (3.0, -1.0),
            (3.5, -0.5),
            (-1.5, 2.5),
            (11.0, -1.0),
            (-9.25, 2.75),
        ] {
            assert_eq!(p.wrap(x), want, "wrap({x})");
        }
        // d − L·round(d/L).
        for (x, want) in [(1.5, 1.5), (2.5, -1.5), (-2.5, 1.5), (9.0, 1.0)] {
            assert_eq!(p.min_image(x), want, "min_image({x})");
        }
        let mut v = Vector3::new(3.25, 7.0, -4.0);
        d.wrap(&mut v);
        assert_eq!(v, Vector3::new(-0.75, 7.0, -4.0));
        assert_eq!(
            d.min_image(Vector3::new(3.0, 9.0, 9.0)),
            Vector3::new(-1.0, 9.0, 9.0)
        );
    }

    #[test]
    fn wrapped_values_stay_in_the_half_open_box() {
        let p = PeriodicDomain::open().with_y(0.1, 0.3).unwrap();
        let per = p.y().unwrap();
        let mut s: u64 = 7;
        for _ in 0..10_000 {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1);
            let x = ((s >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 10.0;
            let w = per.wrap(x);
            assert!((0.1..0.3).contains(&w), "wrap({x}) = {w}");
        }
        // A hair below lo would round onto hi; it must land on lo instead.
        assert!(per.wrap(0.1 - 1e-18) < 0.3);
    }

    #[test]
    fn invalid_periods_name_the_field() {
        let e = PeriodicDomain::open().with_x(1.0, 1.0).unwrap_err();
        assert!(e.to_string().contains("periodic.x.length"), "{e}");
        let e = PeriodicDomain::open().with_y(f64::NAN, 1.0).unwrap_err();
        assert!(e.to_string().contains("periodic.y.lo"), "{e}");
        let e = PeriodicDomain::open()
            .with_y(0.0, f64::INFINITY)
            .unwrap_err();
        assert!(e.to_string().contains("periodic.y.hi"), "{e}");
        let d = PeriodicDomain::open().with_x(0.0, 1.0).unwrap();
        assert!(d.check_cutoff(0.5).is_ok());
        let e = d.check_cutoff(0.5000001).unwrap_err();
        assert!(e.to_string().contains("periodic.x.length"), "{e}");
    }
}
