//! The temperature history of a transient solve as a [`ScalarField`] in space and time.
//!
//! `T(x, t)` is the finite-element interpolant in space and linear in time between the
//! two stored states that bracket `t` (constant before the first and after the last).
//! Points that move a little between samples (DEM contact points) are evaluated in batch
//! by [`ScalarField::values_tracked`] with a [`MovingPoints`] cache: each point's cell is
//! found by walking from its previous one (`fem_core::moving_points`), then interpolated
//! in space and time exactly as [`ScalarField::value`] does.

use crate::error::{HeatError, Result};
use fem_core::locate::{Location, PointCache, eval_at};
use fem_core::{FunctionSpace, LocatedField, Locator, MovingPoints, ScalarField};
use nalgebra::{Point3, Vector3};
use std::sync::Arc;

/// Stored temperature states (°C at the DOFs) at increasing times (s).
#[derive(Debug, Clone)]
pub struct TemperatureHistory {
    space: Arc<FunctionSpace>,
    locator: Arc<Locator>,
    times: Vec<f64>,
    states: Vec<Vec<f64>>,
    outside: f64,
}

impl TemperatureHistory {
    /// An empty history on `space`. Points outside the mesh evaluate to NaN unless
    /// [`TemperatureHistory::with_outside`] sets a value.
    pub fn new(space: Arc<FunctionSpace>) -> TemperatureHistory {
        let locator = Arc::new(Locator::new(space.mesh().clone()));
        TemperatureHistory {
            space,
            locator,
            times: vec![],
            states: vec![],
            outside: f64::NAN,
        }
    }
    /// The same history with value `v` (°C) outside the mesh.
    pub fn with_outside(mut self, v: f64) -> TemperatureHistory {
        self.outside = v;
        self
    }
    /// Appends the state `t` (°C at the DOFs) at `time` (s), later than the last one.
    pub fn push(&mut self, time: f64, t: Vec<f64>) -> Result<()> {
        if t.len() != self.space.n_dofs() {
            return Err(fem_core::FemError::LengthMismatch {
                what: "temperature state",
                expected: self.space.n_dofs(),
                got: t.len(),
            }
            .into());
        }
        if self.times.last().is_some_and(|&l| time <= l) || !time.is_finite() {
            return Err(HeatError::InvalidParameter {
                field: "history time",
                value: time,
                reason: "must be finite and later than the last stored time",
            });
        }
        self.times.push(time);
        self.states.push(t);
        Ok(())
    }
    /// Whether nothing is stored.
    pub fn is_empty(&self) -> bool {
        self.times.is_empty()
    }
    /// Stored times, s.
    pub fn times(&self) -> &[f64] {
        &self.times
    }
    /// Stored states.
    pub fn states(&self) -> &[Vec<f64>] {
        &self.states
    }
    /// The locator (for [`Locator::cache`]).
    pub fn locator(&self) -> &Arc<Locator> {
        &self.locator
    }

    fn at(&self, loc: &Location, t: f64) -> f64 {
        let n = self.times.len();
        if n == 0 || loc.cell >= self.space.mesh().n_cells() {
            return f64::NAN;
        }
        let k = self.times.partition_point(|&s| s <= t);
        if k == 0 {
            return eval_at(&self.space, &self.states[0], loc);
        }
        if k >= n {
            return eval_at(&self.space, &self.states[n - 1], loc);
        }
        let (t0, t1) = (self.times[k - 1], self.times[k]);
        let w = (t - t0) / (t1 - t0);
        let a = eval_at(&self.space, &self.states[k - 1], loc);
        let b = eval_at(&self.space, &self.states[k], loc);
        (1.0 - w) * a + w * b
    }

    /// Writes every stored state as `dir/<name>_<k>.vtu` (point field `temperature`, °C,
    /// at the mesh nodes) and the series `dir/<name>.pvd` for ParaView.
    pub fn write_vtk(&self, dir: &std::path::Path, name: &str) -> Result<()> {
        std::fs::create_dir_all(dir).map_err(|e| fem_core::FemError::Io {
            path: dir.display().to_string(),
            reason: e.to_string(),
        })?;
        let mesh = self.space.mesh();
        let mut steps = Vec::with_capacity(self.times.len());
        for (k, (t, state)) in self.times.iter().zip(&self.states).enumerate() {
            let file = format!("{name}_{k:05}.vtu");
            fem_core::vtk::write_vtu(
                &dir.join(&file),
                mesh,
                &[("temperature", &state[..mesh.n_nodes()])],
                &[],
            )?;
            steps.push((*t, file));
        }
        fem_core::vtk::write_pvd(&dir.join(format!("{name}.pvd")), &steps)?;
        Ok(())
    }

    /// Values at cached points (see [`Locator::cache`]) at time `t`, °C.
    pub fn values_cached(&self, cache: &PointCache, t: f64, out: &mut [f64]) {
        use rayon::prelude::*;
        out.par_iter_mut()
            .zip(&cache.locations)
            .for_each(|(o, l)| *o = l.as_ref().map_or(self.outside, |l| self.at(l, t)));
    }
}

impl LocatedField for TemperatureHistory {
    fn locator(&self) -> &Arc<Locator> {
        &self.locator
    }
    /// Temperature at a location and time `t`, °C (NaN for an empty history or a cell out
    /// of range).
    fn value_at_location(&self, loc: &Location, t: f64) -> f64 {
        self.at(loc, t)
    }
    fn outside_value(&self) -> f64 {
        self.outside
    }
}

impl ScalarField for TemperatureHistory {
    /// Temperature at `x` and `t`, °C.
    fn value(&self, x: &Point3<f64>, t: f64) -> f64 {
        self.locator
            .locate(x)
            .map_or(self.outside, |l| self.at(&l, t))
    }
    /// Temperatures at `x − shift` and `t`, °C, relocating the points in `cache`.
    fn values_tracked(
        &self,
        cache: &mut MovingPoints,
        xs: &[Point3<f64>],
        shift: &Vector3<f64>,
        t: f64,
        out: &mut [f64],
    ) {
        cache.sample(self, xs, shift, t, out);
    }
}
