//! The five aggregate shapes of Zhou et al. (2018), Fig. 3, as convex polyhedra, and the
//! clumps of pebbles fitted to them.
//!
//! # Construction of a polyhedron
//!
//! A seeded random convex hull fitted to `L:W:H`: `n` directions drawn uniformly on the
//! unit sphere (Marsaglia 1972, from a ChaCha8 stream of the shape's seed) put `n`
//! points on the ellipsoid of semi-axes `(L, W, H)/2`; their convex hull
//! ([`crate::polyhedron`]) is then scaled along `x`, `y`, `z` so that its extents are
//! exactly `L`, `W`, `H`, and moved so that its centroid is the origin. With `n` = 14
//! points the hulls have 24 triangular faces on average, angular like crushed stone.
//! Two seeds per ratio give Fig. 3's pairs (a, b) and (c, d). A unit shape has `W` = 1 m
//! (the sieve size, [`crate::stones`]), so a stone of sieve size `d` is the unit shape
//! scaled by `d` and has the volume `κ d³`, `κ` the unit shape's volume.
//!
//! # Clump fitted to a polyhedron
//!
//! `n` pebbles (the fidelity knob) are placed at the centres of a centroidal Voronoi
//! partition of the polyhedron (Lloyd's k-means on a 24³ grid of interior points,
//! started from farthest-point sampling, so deterministic); pebble `i` starts with the
//! radius `δ_i` of the largest sphere about its centre inside the polyhedron. Four
//! parameters, a common radius factor `α` (`r_i = α δ_i`) and a scale `β_x, β_y, β_z` of
//! the centre coordinates, are then fitted by Levenberg–Marquardt to the residuals
//!
//! `(V_c/V_p − 1, I₁c/I₁p − 1, I₂c/I₂p − 1, I₃c/I₃p − 1)`,
//!
//! the volume and ascending principal moments per unit density of the pebble union
//! (`dem-core`'s union method, [`FIT_RESOLUTION`] cells) against the polyhedron's exact
//! ones. One pebble can match the volume and only the mean moment; more pebbles match
//! the elongation as well. [`FittedClump`] reports the errors left.

use crate::error::{PavementError, Result};
use crate::polyhedron::{Polyhedron, SolidProperties};
use dem_core::clump::{ClumpTemplate, Pebble};
use nalgebra::{Matrix4, Point3, Vector3, Vector4};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// Grid cells along a clump at which its union volume and moments are computed while
/// fitting (relative error ≈ 10⁻³, `dem_core::clump::mass`).
pub const FIT_RESOLUTION: usize = 80;

/// Stated fit errors for the five shapes of [`AggregateShape::paper_five`]:
/// `(pebbles, |V_c/V_p − 1| bound, max_k |I_kc/I_kp − 1| bound)`, the largest over the
/// five shapes as measured (`fitted_clumps_are_within_the_stated_figures` and the
/// `pack-clump-fit` case), rounded up. Counts in between are bounded by the row below.
pub const FIT_ERROR_BOUNDS: [(usize, f64, f64); 5] = [
    (1, 0.12, 0.71),
    (2, 0.12, 0.32),
    (4, 0.012, 0.045),
    (8, 0.004, 0.018),
    (16, 0.001, 0.002),
];

/// Points on the ellipsoid whose hull makes a shape.
pub const HULL_POINTS: usize = 14;

/// One aggregate shape: its `L:W:H` and its unit polyhedron (`W` = 1 m).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AggregateShape {
    /// Name, e.g. `"1:0.8:0.6 (c)"`.
    pub name: String,
    /// `L:W:H` as fractions of `L` (`[1, w, h]`, `1 ≥ w ≥ h > 0`).
    pub ratio: [f64; 3],
    /// The polyhedron at sieve size 1 m (`W` = 1 m), centroid at the origin, `L`, `W`, `H`
    /// along `x`, `y`, `z`.
    pub polyhedron: Polyhedron,
    /// Its volume, exact, m³ (at `W` = 1 m this is the factor `κ` of `V = κ d³`).
    pub volume: f64,
    /// Its inertia per unit density, m⁵.
    pub properties: SolidProperties,
}

impl AggregateShape {
    /// The hull of [`HULL_POINTS`] seeded points fitted to `ratio = [1, w, h]` (module
    /// docs), `1 ≥ w ≥ h > 0`.
    pub fn random_hull(name: &str, ratio: [f64; 3], seed: u64) -> Result<AggregateShape> {
        let [l, w, h] = ratio;
        if !(l == 1.0 && w <= 1.0 && h <= w && h > 0.0) {
            return Err(PavementError::InvalidParameter {
                field: "shape.ratio",
                value: h,
                reason: "must be [1, w, h] with 1 ≥ w ≥ h > 0",
            });
        }
        let size = Vector3::new(l / w, 1.0, h / w); // W = 1
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut points = Vec::with_capacity(HULL_POINTS);
        while points.len() < HULL_POINTS {
            // Marsaglia (1972): uniform on the sphere from a point in the unit disc.
            let (u, v) = (
                2.0 * rng.random::<f64>() - 1.0,
                2.0 * rng.random::<f64>() - 1.0,
            );
            let s = u * u + v * v;
            if s >= 1.0 || s == 0.0 {
                continue;
            }
            let r = 2.0 * (1.0 - s).sqrt();
            let dir = Vector3::new(u * r, v * r, 1.0 - 2.0 * s);
            points.push(Point3::from(0.5 * dir.component_mul(&size)));
        }
        let hull = Polyhedron::hull(&points)?;
        let (lo, hi) = hull.bounding_box();
        let ext = hi - lo;
        let scaled = hull.transformed(&Vector3::zeros(), &size.component_div(&ext));
        let c = scaled.properties().centroid;
        let polyhedron = scaled.transformed(&-c.coords, &Vector3::repeat(1.0));
        let properties = polyhedron.properties();
        Ok(AggregateShape {
            name: name.to_string(),
            ratio,
            volume: properties.volume,
            properties,
            polyhedron,
        })
    }

    /// The five shapes of Fig. 3: `1:1:1` (a, b), `1:0.8:0.6` (c, d), `1:0.5:0.25` (e),
    /// from fixed seeds 1–5.
    pub fn paper_five() -> Result<Vec<AggregateShape>> {
        let spec: [(&str, [f64; 3]); 5] = [
            ("1:1:1 (a)", [1.0, 1.0, 1.0]),
            ("1:1:1 (b)", [1.0, 1.0, 1.0]),
            ("1:0.8:0.6 (c)", [1.0, 0.8, 0.6]),
            ("1:0.8:0.6 (d)", [1.0, 0.8, 0.6]),
            ("1:0.5:0.25 (e)", [1.0, 0.5, 0.25]),
        ];
        spec.iter()
            .enumerate()
            .map(|(k, (n, r))| AggregateShape::random_hull(n, *r, k as u64 + 1))
            .collect()
    }
}

/// A clump fitted to a polyhedron, with the errors left.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FittedClump {
    /// The pebbles in the polyhedron's frame, at the polyhedron's size.
    pub template: ClumpTemplate,
    /// `V_c/V_p − 1` (dimensionless).
    pub volume_error: f64,
    /// `I_kc/I_kp − 1` for the ascending principal moments (dimensionless).
    pub moment_errors: [f64; 3],
}

impl FittedClump {
    /// The largest relative inertia error `max_k |I_kc/I_kp − 1|`.
    pub fn inertia_error(&self) -> f64 {
        self.moment_errors.iter().fold(0.0, |a, e| a.max(e.abs()))
    }
}

/// Fits `count ≥ 1` pebbles to `shape` (module docs).
pub fn fit_clump(shape: &AggregateShape, count: usize) -> Result<FittedClump> {
    if count == 0 || count > 64 {
        return Err(PavementError::InvalidParameter {
            field: "clump.pebbles",
            value: count as f64,
            reason: "must be 1 to 64",
        });
    }
    let poly = &shape.polyhedron;
    let planes = poly.planes();
    let (lo, hi) = poly.bounding_box();
    let g = 24;
    let mut inside = Vec::new();
    for i in 0..g {
        for j in 0..g {
            for k in 0..g {
                let f = |n: usize, a: f64, b: f64| a + (n as f64 + 0.5) / g as f64 * (b - a);
                let x = Point3::new(f(i, lo.x, hi.x), f(j, lo.y, hi.y), f(k, lo.z, hi.z));
                if Polyhedron::contains(&planes, &x) {
                    inside.push(x);
                }
            }
        }
    }
    let centres = lloyd(&inside, count);
    let depth: Vec<f64> = centres
        .iter()
        .map(|c| {
            planes
                .iter()
                .map(|(n, h)| h - n.dot(&c.coords))
                .fold(f64::INFINITY, f64::min)
                .max(1e-3)
        })
        .collect();
    let target_v = shape.volume;
    let target_m = shape.properties.principal_moments();
    let residual = |p: &Vector4<f64>| -> Result<Vector4<f64>> {
        let t = template(&centres, &depth, p)?;
        let mp = t.mass_properties(1.0, FIT_RESOLUTION)?;
        let props = SolidProperties {
            volume: mp.volume,
            centroid: mp.centre,
            inertia: mp.inertia,
        };
        let m = props.principal_moments();
        Ok(Vector4::new(
            mp.volume / target_v - 1.0,
            m[0] / target_m[0] - 1.0,
            m[1] / target_m[1] - 1.0,
            m[2] / target_m[2] - 1.0,
        ))
    };
    // Levenberg–Marquardt from three starting radius factors; the best fit is kept.
    let mut best: Option<(Vector4<f64>, Vector4<f64>)> = None;
    for alpha in [1.0, 1.25, 1.5] {
        let (p, r) = levenberg_marquardt(&residual, Vector4::new(alpha, 1.0, 1.0, 1.0))?;
        if best
            .as_ref()
            .is_none_or(|(_, b)| weighted(&r) < weighted(b))
        {
            best = Some((p, r));
        }
    }
    let Some((p, r)) = best else {
        return Err(PavementError::Fit {
            what: "clump",
            reason: "no start converged".into(),
        });
    };
    Ok(FittedClump {
        template: template(&centres, &depth, &p)?,
        volume_error: r[0],
        moment_errors: [r[1], r[2], r[3]],
    })
}

/// The objective: squared residuals, the volume counted twice (it sets the mass).
fn weighted(r: &Vector4<f64>) -> f64 {
    2.0 * r[0] * r[0] + r[1] * r[1] + r[2] * r[2] + r[3] * r[3]
}

/// Levenberg–Marquardt on `p = (α, β_x, β_y, β_z)` with a finite-difference Jacobian
/// (Nocedal & Wright, *Numerical Optimization*, §10.3); returns `p` and its residual.
fn levenberg_marquardt(
    residual: &dyn Fn(&Vector4<f64>) -> Result<Vector4<f64>>,
    mut p: Vector4<f64>,
) -> Result<(Vector4<f64>, Vector4<f64>)> {
    let w = Vector4::new(2f64.sqrt(), 1.0, 1.0, 1.0);
    let mut r = residual(&p)?.component_mul(&w);
    let mut lambda = 1e-2;
    for _ in 0..40 {
        let mut jac = Matrix4::zeros();
        for c in 0..4 {
            let mut q = p;
            let h = 1e-4 * p[c].abs().max(1e-2);
            q[c] += h;
            let rq = residual(&q)?.component_mul(&w);
            jac.set_column(c, &((rq - r) / h));
        }
        let jtj = jac.transpose() * jac;
        let jtr = jac.transpose() * r;
        let mut improved = false;
        for _ in 0..8 {
            let a = jtj + Matrix4::from_diagonal(&jtj.diagonal().map(|d| lambda * d.max(1e-9)));
            let Some(step) = a.lu().solve(&(-jtr)) else {
                lambda *= 10.0;
                continue;
            };
            let q = (p + step).map(|x| x.clamp(0.05, 3.0));
            let rq = residual(&q)?.component_mul(&w);
            if rq.norm_squared() < r.norm_squared() {
                p = q;
                r = rq;
                lambda = (lambda * 0.3).max(1e-9);
                improved = true;
                break;
            }
            lambda *= 10.0;
        }
        if !improved || r.norm() < 1e-6 {
            break;
        }
    }
    Ok((p, r.component_div(&w)))
}

fn template(centres: &[Point3<f64>], depth: &[f64], p: &Vector4<f64>) -> Result<ClumpTemplate> {
    let beta = Vector3::new(p[1], p[2], p[3]);
    let pebbles = centres
        .iter()
        .zip(depth)
        .map(|(c, d)| Pebble {
            centre: Point3::from(c.coords.component_mul(&beta)),
            radius: p[0] * d,
        })
        .collect();
    Ok(ClumpTemplate::new(pebbles)?)
}

/// Lloyd's k-means of `points` into `k` cells, started from farthest-point sampling
/// (first centre nearest the mean); returns the centres.
fn lloyd(points: &[Point3<f64>], k: usize) -> Vec<Point3<f64>> {
    let mean = points.iter().fold(Vector3::zeros(), |a, p| a + p.coords) / points.len() as f64;
    let nearest = |c: &Vector3<f64>| {
        let mut best = (0, f64::INFINITY);
        for (i, p) in points.iter().enumerate() {
            let d = (p.coords - c).norm_squared();
            if d < best.1 {
                best = (i, d);
            }
        }
        best.0
    };
    let mut centres = vec![points[nearest(&mean)]];
    let mut dist: Vec<f64> = points
        .iter()
        .map(|p| (p - centres[0]).norm_squared())
        .collect();
    while centres.len() < k {
        let (i, _) = dist
            .iter()
            .enumerate()
            .fold((0, -1.0), |b, (i, &d)| if d > b.1 { (i, d) } else { b });
        centres.push(points[i]);
        for (d, p) in dist.iter_mut().zip(points) {
            *d = d.min((p - points[i]).norm_squared());
        }
    }
    for _ in 0..50 {
        let mut sum = vec![Vector3::zeros(); k];
        let mut n = vec![0usize; k];
        for p in points {
            let mut best = (0, f64::INFINITY);
            for (c, q) in centres.iter().enumerate() {
                let d = (p - q).norm_squared();
                if d < best.1 {
                    best = (c, d);
                }
            }
            sum[best.0] += p.coords;
            n[best.0] += 1;
        }
        let mut moved = 0.0f64;
        for c in 0..k {
            if n[c] > 0 {
                let new = Point3::from(sum[c] / n[c] as f64);
                moved = moved.max((new - centres[c]).norm());
                centres[c] = new;
            }
        }
        if moved < 1e-9 {
            break;
        }
    }
    centres
}

/// The stone kinds a specimen may be made of.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum StoneModel {
    /// Spheres of diameter `d`: the cheapest (one body per stone; exact air voids).
    Spheres,
    /// The five polyhedra of Fig. 3, each stone a clump of this many pebbles fitted to
    /// its polyhedron.
    Clumps {
        /// Pebbles per clump (1–64).
        pebbles: usize,
    },
}
