//! Clump templates: pebble centres and radii in a body frame, and shape generators.
//!
//! A template is data: it can be written, read and edited, and a specimen generator
//! builds aggregate particles from it. The pebble count is the shape-fidelity knob:
//! more pebbles follow the target shape more closely and cost more contacts per step.
//!
//! # Ellipsoid generator
//!
//! [`ClumpTemplate::ellipsoid`] fits pebbles to the ellipsoid
//! `x²/a² + y²/b² + z²/c² ≤ 1` with `a ≥ b ≥ c` (`L:W:H = 2a:2b:2c`), pebbles centred
//! on the longest (`x`) and middle (`y`) principal axes. A pebble centred on an axis at
//! `t` is the largest sphere there that stays inside the ellipsoid. For the axis with
//! semi-axis `s ≥ c` its radius is the distance from `(t, 0, 0)` to the ellipse
//! `x²/s² + z²/c² = 1` (the nearest surface point lies in the plane of the axis and the
//! shortest axis `c`):
//!
//! - `r(t) = c·√(1 − t²/(s² − c²))` for `|t| ≤ t* = (s² − c²)/s`,
//! - `r(t) = s − |t|` beyond, where the nearest point is the tip
//!
//! (the normal from `(t, 0)` to the ellipse meets the axis at `t = (s² − c²)/s·cos φ`,
//! so points beyond `t*` are nearest to the tip; e.g. Eberly, *Distance from a point to
//! an ellipse*, 2011). The end pebbles sit at `±t*`, where `r = c²/s` and the pebble
//! touches the tip: the union spans exactly `2a × 2b × 2c` once the `y` axis carries
//! pebbles and no shrinking (below) is needed. The `n` pebbles are shared between the
//! axes in proportion to `a − c` and `b − c`, the `y` axis taking the largest even
//! number not above its share (in `±` pairs), the `x` axis the rest. With an odd count
//! a pebble of
//! radius `c` sits at the centre and the height is exactly `2c`; with an even count the
//! `x` chain straddles the centre and the height falls short by the sag between its two
//! middle pebbles. The union must be one rigid body: if neighbouring pebbles would not
//! overlap (few pebbles on a long shape), a chain is drawn towards the centre, its end
//! positions scaled by a factor `λ` lowered from 1 in steps of 0.01: first the `x`
//! chain until it is joined, then the `y` chain until every pebble is joined to the
//! others (centres closer than 0.9 times the sum of the radii). Such a clump is shorter
//! than `2a` or narrower than `2b`: the shape fidelity that few pebbles can give. A sphere (`a = b = c`) is one
//! pebble whatever the count asked for.

use crate::error::{DemError, Result, positive};
use nalgebra::{Point3, Vector3};
use serde::{Deserialize, Serialize};

/// One sphere of a clump, in the clump's body frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Pebble {
    /// Centre in the body frame, m.
    pub centre: Point3<f64>,
    /// Radius, m.
    pub radius: f64,
}

/// A rigid clump of (possibly overlapping) spheres, as data in its body frame.
///
/// Built through [`ClumpTemplate::new`], which validates every pebble; the fields are
/// private so a template in hand is always valid. Deserialisation validates too (it
/// fails with the message of [`ClumpTemplate::new`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "RawTemplate")]
pub struct ClumpTemplate {
    pebbles: Vec<Pebble>,
}

/// The serialised form, validated on the way in.
#[derive(Deserialize)]
struct RawTemplate {
    pebbles: Vec<Pebble>,
}

impl TryFrom<RawTemplate> for ClumpTemplate {
    type Error = DemError;
    fn try_from(raw: RawTemplate) -> Result<ClumpTemplate> {
        ClumpTemplate::new(raw.pebbles)
    }
}

impl ClumpTemplate {
    /// A template of `pebbles` (at least one; finite centres, finite radii > 0, m).
    pub fn new(pebbles: Vec<Pebble>) -> Result<ClumpTemplate> {
        if pebbles.is_empty() {
            return Err(DemError::InvalidParameter {
                field: "clump.pebbles",
                value: 0.0,
                reason: "a clump needs at least one pebble",
            });
        }
        for p in &pebbles {
            positive("clump.pebble.radius", p.radius)?;
            if let Some(&bad) = p.centre.coords.iter().find(|x| !x.is_finite()) {
                return Err(DemError::InvalidParameter {
                    field: "clump.pebble.centre",
                    value: bad,
                    reason: "every component must be finite",
                });
            }
        }
        Ok(ClumpTemplate { pebbles })
    }

    /// A template from parallel lists of centres (m) and radii (m).
    pub fn from_spheres(centres: &[Point3<f64>], radii: &[f64]) -> Result<ClumpTemplate> {
        if centres.len() != radii.len() {
            return Err(DemError::InvalidParameter {
                field: "clump.radii",
                value: radii.len() as f64,
                reason: "needs as many radii as centres",
            });
        }
        ClumpTemplate::new(
            centres
                .iter()
                .zip(radii)
                .map(|(&centre, &radius)| Pebble { centre, radius })
                .collect(),
        )
    }

    /// Pebbles fitted to the ellipsoid of full lengths `length ≥ width ≥ height` (m)
    /// along body `x`, `y`, `z` (see the module docs), `count ≥ 1` pebbles (one for a
    /// sphere). Lengths in any order are sorted, so `(1, 0.5, 0.25)·L` and
    /// `(0.25, 1, 0.5)·L` give the same clump.
    pub fn ellipsoid(length: f64, width: f64, height: f64, count: usize) -> Result<ClumpTemplate> {
        let mut axes = [
            positive("clump.ellipsoid.length", length)?,
            positive("clump.ellipsoid.width", width)?,
            positive("clump.ellipsoid.height", height)?,
        ];
        if count == 0 {
            return Err(DemError::InvalidParameter {
                field: "clump.ellipsoid.count",
                value: 0.0,
                reason: "must be at least 1",
            });
        }
        axes.sort_by(|p, q| q.total_cmp(p));
        let [a, b, c] = axes.map(|l| 0.5 * l);
        let tiny = 1e-12 * a;
        if a - c <= tiny {
            return ClumpTemplate::new(vec![Pebble {
                centre: Point3::origin(),
                radius: a,
            }]);
        }
        // Pebbles on y in ± pairs, in proportion to the excess of each semi-axis over c.
        let share = (b - c) / ((a - c) + (b - c));
        let mut n_y = 2 * ((count as f64 * share) / 2.0).floor() as usize;
        if n_y >= count {
            n_y = (count - 1) & !1;
        }
        if b - c <= tiny {
            n_y = 0;
        }
        let n_x = count - n_y;
        let tip = |s: f64| (s * s - c * c) / s;
        let radius = |s: f64, t: f64| {
            let t_star = tip(s);
            if t.abs() <= t_star {
                c * (1.0 - t * t / (s * s - c * c)).max(0.0).sqrt()
            } else {
                s - t.abs()
            }
        };
        // Chains ending at λ_x·t*_x and λ_y·t*_y; λ = 1 reaches the tips.
        let build = |lambda_x: f64, lambda_y: f64| {
            let mut pebbles = Vec::with_capacity(count);
            let tx = lambda_x * tip(a);
            for k in 0..n_x {
                let t = if n_x == 1 {
                    0.0
                } else {
                    -tx + 2.0 * tx * k as f64 / (n_x - 1) as f64
                };
                pebbles.push(Pebble {
                    centre: Point3::new(t, 0.0, 0.0),
                    radius: radius(a, t),
                });
            }
            let m = n_y / 2;
            let ty = lambda_y * tip(b);
            for k in 1..=m {
                let t = ty * k as f64 / m as f64;
                for sign in [-1.0, 1.0] {
                    pebbles.push(Pebble {
                        centre: Point3::new(0.0, sign * t, 0.0),
                        radius: radius(b, t),
                    });
                }
            }
            pebbles
        };
        // The largest λ_x (steps of 1 %) joining the x chain, then the largest λ_y
        // joining the whole (λ = 0 stacks a chain at the centre, which is joined).
        let lambdas = || (0..=100).map(|k| 1.0 - k as f64 / 100.0);
        let lambda_x = lambdas()
            .find(|&l| connected(&build(l, 0.0)[..n_x]))
            .unwrap_or(0.0);
        let lambda_y = lambdas()
            .find(|&l| connected(&build(lambda_x, l)))
            .unwrap_or(0.0);
        let pebbles = build(lambda_x, lambda_y);
        ClumpTemplate::new(pebbles)
    }

    /// The pebbles, in the body frame.
    pub fn pebbles(&self) -> &[Pebble] {
        &self.pebbles
    }

    /// Number of pebbles.
    pub fn len(&self) -> usize {
        self.pebbles.len()
    }

    /// Always false: a template has at least one pebble.
    pub fn is_empty(&self) -> bool {
        self.pebbles.is_empty()
    }

    /// Axis-aligned bounding box of the union, `(low, high)` corners in the body frame, m.
    pub fn bounding_box(&self) -> (Point3<f64>, Point3<f64>) {
        let mut lo = Vector3::repeat(f64::INFINITY);
        let mut hi = Vector3::repeat(f64::NEG_INFINITY);
        for p in &self.pebbles {
            let r = Vector3::repeat(p.radius);
            lo = lo.inf(&(p.centre.coords - r));
            hi = hi.sup(&(p.centre.coords + r));
        }
        (Point3::from(lo), Point3::from(hi))
    }

    /// Radius of the smallest sphere about the body origin holding every pebble, m.
    pub fn bounding_radius(&self) -> f64 {
        self.pebbles
            .iter()
            .map(|p| p.centre.coords.norm() + p.radius)
            .fold(0.0, f64::max)
    }
}

/// Whether the pebbles form one body, two pebbles being joined when their centres are
/// closer than [`JOIN`] times the sum of their radii.
fn connected(pebbles: &[Pebble]) -> bool {
    let n = pebbles.len();
    let mut reached = vec![false; n];
    let mut stack = vec![0usize];
    reached[0] = true;
    while let Some(i) = stack.pop() {
        for j in 0..n {
            if !reached[j]
                && (pebbles[i].centre - pebbles[j].centre).norm()
                    < JOIN * (pebbles[i].radius + pebbles[j].radius)
            {
                reached[j] = true;
                stack.push(j);
            }
        }
    }
    reached.iter().all(|&r| r)
}

/// Joined pebbles overlap by at least 10 % of the sum of their radii.
const JOIN: f64 = 0.9;
