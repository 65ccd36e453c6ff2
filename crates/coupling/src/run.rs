//! A case run: the specimen bonded at its touching contacts, the drum on top, the
//! passes (rest, roll, return), the per-cycle bond update and the records.
//!
//! State is explicit ([`CaseRun`]) and advanced by [`CaseRun::advance`], in the manner
//! of a physics pipeline's `step`; the run does no I/O (the command line writes
//! outputs and checkpoints from [`CaseRun::state`]).
//!
//! **The drum** ([`dem_core::wall::CylinderWall`], or a faceted
//! [`dem_core::wall::MeshWall::drum`] with [`crate::scene::RollerScene::drum_facets`];
//! axis `y`, radius `R`, as wide as the slab) is force-driven along `z` with the mass `M = m_wheel·W/W_wheel` under gravity
//! (it carries its weight on the slab), and kinematic along `x`: at rest during the first
//! `settle_time` of each pass, then rolling at `v` with spin `v/R` about `+y` (no slip:
//! the lowest point of the drum is at rest), or turning freely under the contact
//! torques ([`crate::scene::RollerScene::free_spin`]). At the end of a pass it is moved
//! back to the start ([`dem_core::World::move_wall`], contact histories cleared) and
//! lowered to just above the slab there, and the next pass begins.
//!
//! **Invariants.** Pass `k` (0-based) occupies steps `[k·N_p, (k+1)·N_p)` of the
//! world's step counter, `N_p` = [`PassSchedule::steps_per_pass`]; the drum's motion at
//! step `n` is a function of `n` alone, so the temperature field (which follows the
//! coil, [`crate::TemperatureField`]) is a pure function of time and a run resumed from
//! a checkpoint repeats the same bits.

use crate::bond_law::MortarBonds;
use crate::cooling::CoolingTable;
use crate::error::{CouplingError, Result, state, state_finite};
use crate::induction::{InductionReport, calibrated_rise};
use crate::measure::{
    PassProfile, Record, air_voids, mean_coordination, pass_profile, surface_height,
};
use crate::scene::{CaseScene, HeatModel, Scene};
use crate::temperature::{PassSchedule, TemperatureField};
use dem_core::bond::GapRule;
use dem_core::na::{Point3, UnitQuaternion, Vector3};
use dem_core::wall::{CylinderWall, DrivenMotion, MeshWall, WallMotion};
use dem_core::{
    ContactHistories, ContactModel, Damping, LinearSpringDashpot, Params, WallKind, World,
    evaluate, step,
};
use mortar_model::{MortarLaw, PaperLaw};
use pavement_gen::{
    DemSettings, MixDesign, PackProgress, Packed, Specimen, StoneGeometry, StoneModel, Walls,
};
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// Clearance between the drum and the highest stone under it when the drum is placed
/// at the start of a pass, m (it then settles under its weight during the rest).
const CLEARANCE: f64 = 2.0e-4;

/// Per-pass summary.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PassSummary {
    /// Pass, 1-based.
    pub pass: u32,
    /// The record at the end of the pass.
    pub end: Record,
    /// Bonds broken during the pass.
    pub broken: u64,
    /// Bonds re-glued during the pass.
    pub reglued: u64,
}

/// Everything a resumed run needs besides the world (serde; `run.json` of a
/// checkpoint).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunState {
    /// The case.
    pub case: CaseScene,
    /// The time step, s.
    pub dt: f64,
    /// The pass timing.
    pub schedule: PassSchedule,
    /// The temperature field.
    pub field: TemperatureField,
    /// The calibration of the coil, for cases with induction.
    pub induction: Option<InductionReport>,
    /// Index of the drum among the walls.
    pub drum: usize,
    /// Drum mass, kg.
    pub drum_mass: f64,
    /// The drum's first resting height (centre), m, once known.
    pub rest_z: Option<f64>,
    /// Records so far.
    pub records: Vec<Record>,
    /// Pass summaries so far.
    pub passes: Vec<PassSummary>,
    /// Bonds made at set-up.
    pub initial_bonds: u64,
    /// Air voids of the specimen before rolling (whole slab).
    pub initial_air_voids: f64,
    /// Times of the VTK frames booked so far ([`CaseRun::book_frame`]), s, frame `k`
    /// at `frames[k]`: kept with the checkpoint so that the `.pvd` collection of a
    /// resumed run lists the frames written before the stop at their own times.
    #[serde(default)]
    pub frames: Vec<f64>,
    /// The slab's profile before rolling (pass 0) and at the end of each pass
    /// ([`crate::measure::PassProfile`]); empty in a checkpoint written before profiles
    /// were kept, whose run then books only the passes it closes after resuming.
    #[serde(default)]
    pub profiles: Vec<PassProfile>,
}

/// A case in progress (module docs).
pub struct CaseRun {
    scene: Scene,
    params: Params,
    world: World,
    specimen: Specimen,
    geometry: StoneGeometry,
    state: RunState,
}

impl std::fmt::Debug for CaseRun {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CaseRun")
            .field("case", &self.state.case.name)
            .field("step", &self.world.steps())
            .finish_non_exhaustive()
    }
}

/// The DEM contact settings of the compaction (scene `dem`, with the stiffness knob).
fn dem_settings(scene: &Scene) -> DemSettings {
    let d = &scene.dem;
    DemSettings {
        young_modulus: d.young_modulus * d.stiffness_scale,
        poisson_ratio: d.poisson_ratio,
        restitution: d.restitution,
        characteristic_velocity: 1.0,
        local_damping: d.local_damping,
        dt_fraction: d.dt_fraction,
    }
}

/// The mortar law of the scene.
pub fn mortar_law(scene: &Scene) -> Result<Arc<dyn MortarLaw>> {
    Ok(Arc::new(PaperLaw::new(scene.mortar.law)?))
}

/// The temperature field of `case` (uniform, with the calibrated coil, or the column
/// model's cooling lift when the scene asks for it), with the coil's calibration.
pub fn temperature_field(
    scene: &Scene,
    case: &CaseScene,
    schedule: &PassSchedule,
    surface: f64,
) -> Result<(TemperatureField, Option<InductionReport>)> {
    let column = scene.induction.heat_model == HeatModel::Column;
    let Some(target) = case.induction_rise else {
        if column {
            let table = cooling_table(scene, case, schedule, None)?;
            return Ok((column_field(scene, case, schedule, surface, table, 0), None));
        }
        return Ok((TemperatureField::Uniform { t0: case.t0 }, None));
    };
    let (rise, report) = calibrated_rise(
        &scene.induction,
        scene.specimen.thickness,
        scene.roller.speed,
        target,
    )?;
    if column {
        let table = cooling_table(scene, case, schedule, Some(&rise))?;
        let n = scene.induction.heated_passes;
        return Ok((
            column_field(scene, case, schedule, surface, table, n),
            Some(report),
        ));
    }
    Ok((
        TemperatureField::Induction {
            t0: case.t0,
            rise,
            schedule: *schedule,
            lead: scene.induction.lead,
            heated_passes: scene.induction.heated_passes,
            surface,
        },
        Some(report),
    ))
}

/// The column model's tables for `case` ([`crate::cooling`]): radiation linearised at
/// the mid-range surface temperature, the tables long enough for every pass.
fn cooling_table(
    scene: &Scene,
    case: &CaseScene,
    schedule: &PassSchedule,
    rise: Option<&crate::RiseTable>,
) -> Result<CoolingTable> {
    let c = &scene.cooling;
    if let Some(r) = rise {
        // A pass's deposit is tabulated complete (the coil's reach behind its centre,
        // −ξ₀, past every point): the coil must clear the slab by the end of a pass.
        let clear = schedule.x_end + scene.induction.lead - scene.specimen.length;
        if clear < -r.xi0 {
            return Err(CouplingError::InvalidParameter {
                field: "induction.lead",
                value: scene.induction.lead,
                reason: "the column model needs the coil's heat past the slab's end at the end of a pass: lead >= slab end - drum's last position + the coil's reach",
            });
        }
    }
    let surface_rise = rise.map_or(0.0, |r| r.behind(0.0));
    let p = c.params(
        scene.specimen.thickness,
        scene.induction.heat_capacity,
        case.t0 + 0.5 * surface_rise,
    );
    let passes = f64::from(scene.roller.passes);
    let clock_end = passes * (schedule.pass_duration() + c.return_time);
    // The oldest deposit, at the slab's start (x = 0) at the end of the run, with a
    // pass to spare.
    let age_end = clock_end
        + schedule.pass_duration()
        + (schedule.x_start + scene.induction.lead) / schedule.speed;
    CoolingTable::build(&p, case.t0, rise, schedule.speed, clock_end, age_end)
}

fn column_field(
    scene: &Scene,
    case: &CaseScene,
    schedule: &PassSchedule,
    surface: f64,
    table: CoolingTable,
    heated_passes: u32,
) -> TemperatureField {
    TemperatureField::Column {
        t0: case.t0,
        table,
        schedule: *schedule,
        lead: scene.induction.lead,
        heated_passes,
        surface,
        return_time: scene.cooling.return_time,
    }
}

/// The drum's vertical motion: free along `z` under its weight, with the scene's damper.
fn drum_motion(scene: &Scene, mass: f64) -> Result<DrivenMotion> {
    let m = DrivenMotion::vertical(mass)?;
    let tau = scene.roller.damping_time;
    Ok(if tau > 0.0 {
        m.with_damping(mass / tau)?
    } else {
        m
    })
}

/// The lowest height of the drum centre over the bodies near `x` (the drum touching the
/// highest point of the slab under its arc), m.
fn drum_height_at(world: &World, x: f64, radius: f64) -> f64 {
    let b = world.bodies();
    let mut z = 0.0f64;
    for i in 0..b.len() {
        let p = b.position(i);
        let r = b.radii()[i] + radius;
        let dx = p.x - x;
        if dx.abs() < r {
            z = z.max(p.z + (r * r - dx * dx).sqrt());
        }
    }
    z
}

fn params_for(
    scene: &Scene,
    field: Arc<TemperatureField>,
    dt: f64,
    world: &World,
) -> Result<Params> {
    let law = mortar_law(scene)?;
    let bonds = MortarBonds::new(
        law,
        field,
        scene.mortar.modulus_floor,
        scene.mortar.moment_factor,
        scene.mortar.temperature_tolerance,
    )?;
    let radii = world.bodies().radii();
    let r_min = radii.iter().cloned().fold(f64::INFINITY, f64::min);
    let skin = if r_min.is_finite() { 0.2 * r_min } else { 1e-4 };
    let p = Params::new(dt, ContactModel::Linear(LinearSpringDashpot::hooke(1.0)?))?
        .with_gravity(Vector3::new(0.0, 0.0, -scene.specimen.pack.gravity))?
        .with_damping(Damping::new(scene.dem.local_damping, 0.0)?)
        .with_skin(skin)?
        .with_bonds(
            Arc::new(bonds),
            Arc::new(GapRule::new(scene.mortar.reglue_gap)?),
        );
    Ok(p)
}

impl CaseRun {
    /// Sets up `case` of `scene` on the packed `specimen` (of stones `geometry`): the stones at their
    /// settled poses with the compaction's contact settings, bonded at every touching
    /// contact, the drum resting just above the slab at the start, the temperature
    /// field (the coil calibrated when the case has induction) and its validity
    /// checked against the mortar law for every temperature the case can reach.
    pub fn new(
        scene: &Scene,
        case: &CaseScene,
        specimen: &Specimen,
        geometry: &StoneGeometry,
    ) -> Result<CaseRun> {
        scene.validate()?;
        let dem = dem_settings(scene);
        let specimen = specimen.clone();
        let geometry = geometry.clone();
        let mut world = specimen.world(
            &geometry,
            &dem,
            scene.mortar.contact_friction,
            1.0,
            Walls {
                lid: None,
                lid_speed: 0.0,
            },
        )?;
        world.set_mass_scale(scene.dem.mass_scale)?;
        let [l, w, _] = specimen.box_size;
        let r = 0.5 * scene.roller.diameter;
        let x_start = scene.roller.margin * l;
        let x_end = (1.0 - scene.roller.margin) * l;
        let z0 = drum_height_at(&world, x_start, r) + CLEARANCE;
        let drum_mass = scene.roller.drum_mass(w);
        let centre = Point3::new(x_start, 0.5 * w, z0);
        let drum = match scene.roller.drum_facets {
            0 => WallKind::Cylinder(CylinderWall::new(centre, Vector3::y(), r, w, 0)?),
            n => WallKind::Mesh(
                MeshWall::drum(Point3::origin(), Vector3::y(), r, w, n as usize, 1, 0)?
                    .with_pose(centre, UnitQuaternion::identity())?,
            ),
        };
        let mut motion = drum_motion(scene, drum_mass)?;
        if scene.roller.free_spin {
            // A solid drum: I = M R²/2 (the paper's shell is thin; the inertia only
            // matters while the spin adapts at the start of a pass).
            motion = motion.with_free_spin(0.5 * drum_mass * r * r)?;
        }
        let drum_index = world.add_wall_with(drum, WallMotion::Driven(motion))?;
        // Time step from the critical one, with a placeholder field (the bonds'
        // stiffness enters; their temperature is the case's T0 at set-up).
        let probe = Arc::new(TemperatureField::Uniform { t0: case.t0 });
        let p0 = params_for(scene, probe.clone(), 1.0, &world)?;
        let dt_c = world.estimate_critical_timestep(&p0);
        let dt = crate::error::positive("dem.dt", scene.dem.dt_fraction * dt_c)?;
        let tau = scene.roller.damping_time;
        if tau > 0.0 && tau < dt {
            // The explicit damper is stable for Δt < 2τ; refuse well before.
            return Err(CouplingError::InvalidParameter {
                field: "roller.damping_time",
                value: tau,
                reason: "must be 0 (no damper) or at least the time step",
            });
        }
        let speed = scene.roller.speed * scene.dem.speed_up;
        let schedule = PassSchedule::new(x_start, x_end, speed, scene.roller.settle_time, dt);
        let surface = surface_height(&specimen, &world, 0.0, l);
        let (field, induction) = temperature_field(scene, case, &schedule, surface)?;
        let law = mortar_law(scene)?;
        let (lo, hi) = field.range();
        let valid = law.valid_temperatures();
        if !(valid.contains(lo) && valid.contains(hi)) {
            return Err(CouplingError::TemperatureOutOfRange {
                case: case.name.clone(),
                min_c: lo,
                max_c: hi,
                law_min_c: valid.min_c,
                law_max_c: valid.max_c,
            });
        }
        let field = Arc::new(field);
        let params = params_for(scene, field.clone(), dt, &world)?;
        // The first evaluation already bonds every pair the gap rule accepts (formation
        // runs in every force evaluation); bond_touching catches any it did not list.
        evaluate(&params, &mut world)?;
        world.bond_touching(&params)?;
        let initial_bonds = world.bonds().len() as u64;
        let mut run = CaseRun {
            scene: scene.clone(),
            params,
            world,
            specimen,
            geometry,
            state: RunState {
                case: case.clone(),
                dt,
                schedule,
                field: (*field).clone(),
                induction,
                drum: drum_index,
                drum_mass,
                rest_z: None,
                records: Vec::new(),
                passes: Vec::new(),
                initial_bonds,
                initial_air_voids: 0.0,
                frames: Vec::new(),
                profiles: Vec::new(),
            },
        };
        let first = run.measure()?;
        run.state.initial_air_voids = first.air_voids;
        let profile = run.profile(0)?;
        run.state.profiles.push(profile);
        Ok(run)
    }

    /// Continues a run from a saved `state` and `world` (a checkpoint of
    /// [`CaseRun::state`] and [`CaseRun::world`]) with the same `scene`, `specimen` and
    /// `geometry`: the continuation repeats the bits of an uninterrupted run.
    ///
    /// The state is checked against the scene and the world first
    /// ([`RunState::validate`]), and its field against the mortar law's temperatures
    /// as [`CaseRun::new`] checks it: a hand-edited or corrupted `run.json` is refused
    /// with the value named, never used.
    pub fn resume(
        scene: &Scene,
        specimen: &Specimen,
        geometry: &StoneGeometry,
        state: RunState,
        world: World,
    ) -> Result<CaseRun> {
        scene.validate()?;
        state.validate(scene, &world)?;
        let law = mortar_law(scene)?;
        let (lo, hi) = state.field.range();
        let valid = law.valid_temperatures();
        if !(valid.contains(lo) && valid.contains(hi)) {
            return Err(CouplingError::TemperatureOutOfRange {
                case: state.case.name.clone(),
                min_c: lo,
                max_c: hi,
                law_min_c: valid.min_c,
                law_max_c: valid.max_c,
            });
        }
        let field = Arc::new(state.field.clone());
        let params = params_for(scene, field, state.dt, &world)?;
        let mut specimen = specimen.clone();
        specimen.read_poses(&world, 1.0);
        Ok(CaseRun {
            scene: scene.clone(),
            params,
            world,
            specimen,
            geometry: geometry.clone(),
            state,
        })
    }

    /// The world.
    pub fn world(&self) -> &World {
        &self.world
    }
    /// The run's parameters.
    pub fn params(&self) -> &Params {
        &self.params
    }
    /// The run's state (records, passes, schedule, field).
    pub fn state(&self) -> &RunState {
        &self.state
    }
    /// The specimen with the poses of the last record.
    pub fn specimen(&self) -> &Specimen {
        &self.specimen
    }
    /// The stone geometry.
    pub fn geometry(&self) -> &StoneGeometry {
        &self.geometry
    }
    /// Total cycles of the run (all passes).
    pub fn total_cycles(&self) -> u64 {
        self.state.schedule.steps_per_pass * u64::from(self.scene.roller.passes)
    }
    /// Whether every pass is done.
    pub fn finished(&self) -> bool {
        self.world.steps() >= self.total_cycles()
    }
    /// Whether the world's current cycle is a checkpoint cycle: a multiple of
    /// `measure.checkpoint_every` counted from the run's start (none when it is 0), or
    /// the end of a pass. Counted from the start, so a resumed run checkpoints at the
    /// same cycles as an uninterrupted one.
    pub fn checkpoint_due(&self) -> bool {
        let n = self.world.steps();
        let every = self.scene.measure.checkpoint_every;
        n > 0
            && (n.is_multiple_of(self.state.schedule.steps_per_pass)
                || (every > 0 && n.is_multiple_of(every)))
    }

    /// Cycles from now to the next checkpoint cycle ([`CaseRun::checkpoint_due`]) or
    /// the end of the run, whichever comes first (at least 1 unless finished): advancing
    /// by at most this many lands on every checkpoint cycle.
    pub fn cycles_to_checkpoint(&self) -> u64 {
        let n = self.world.steps();
        let to_next = |every: u64| every - n % every;
        let mut k = to_next(self.state.schedule.steps_per_pass);
        let every = self.scene.measure.checkpoint_every;
        if every > 0 {
            k = k.min(to_next(every));
        }
        k.min(self.total_cycles().saturating_sub(n))
    }

    /// Books a VTK frame of the world now: its index in the series and its time (s);
    /// [`crate::vtk::pvd`] of [`RunState::frames`] is the series' collection.
    pub fn book_frame(&mut self) -> (usize, f64) {
        let t = self.world.time();
        self.state.frames.push(t);
        (self.state.frames.len() - 1, t)
    }

    /// Cycles between records.
    fn record_every(&self) -> u64 {
        (self.state.schedule.steps_per_pass / self.scene.measure.records_per_pass as u64).max(1)
    }

    /// Measures the world now (a [`Record`]).
    pub fn measure(&mut self) -> Result<Record> {
        self.specimen.read_poses(&self.world, 1.0);
        let me = &self.scene.measure;
        let (mid, whole, top, bottom, h) = air_voids(
            &self.specimen,
            &self.geometry,
            &self.world,
            me.midpoint_half_width,
            me.voxel,
        )?;
        let drum = self.world.walls().get(self.state.drum);
        let c = drum.position();
        let reaction = match self.world.walls().motion(self.state.drum) {
            WallMotion::Driven(m) => m.reaction().z,
            WallMotion::Kinematic => 0.0,
        };
        let totals = self.world.bonds().totals();
        let t = self.world.time();
        let (mut tsum, mut tn) = (0.0, 0u64);
        let b = self.world.bodies();
        for (ids, bond) in self.world.bonds().iter() {
            if !bond.is_intact() {
                continue;
            }
            let (Some(i), Some(j)) = (b.index_of(ids[0]), b.index_of(ids[1])) else {
                continue;
            };
            let x = Point3::from(0.5 * (b.position(i).coords + b.position(j).coords));
            tsum += self.state.field.at(&x, t);
            tn += 1;
        }
        let (pass, _) = self.state.schedule.pass_at(t);
        let rest = self.state.rest_z.unwrap_or(c.z);
        let e = self.world.energy(&self.params);
        Ok(Record {
            time: t,
            cycle: self.world.steps(),
            pass: u32::try_from(pass)
                .unwrap_or(u32::MAX)
                .saturating_add(1)
                .min(self.scene.roller.passes),
            drum_x: c.x,
            drum_z: c.z,
            sinkage: rest - c.z,
            reaction,
            air_voids_mid: mid,
            air_voids: whole,
            air_voids_top: top,
            air_voids_bottom: bottom,
            height: h,
            coordination: mean_coordination(&self.world, self.specimen.stones.len()),
            bonds_intact: self.world.bonds().intact() as u64,
            bonds_broken: totals.broken_tension + totals.broken_shear,
            bonds_reglued: totals.reglued,
            bond_temperature: if tn > 0 { tsum / tn as f64 } else { f64::NAN },
            kinetic_energy: e.kinetic_translational + e.kinetic_rotational,
        })
    }

    /// Advances at most `cycles` DEM cycles (stopping at the end of the last pass),
    /// driving the drum and taking the records; returns the cycles run.
    pub fn advance(&mut self, cycles: u64) -> Result<u64> {
        let s = self.state.schedule;
        let r = 0.5 * self.scene.roller.diameter;
        let every = self.record_every();
        let mut done = 0;
        while done < cycles && !self.finished() {
            let n = self.world.steps();
            let k = n / s.steps_per_pass;
            let in_pass = n % s.steps_per_pass;
            if in_pass == 0 && k > 0 {
                self.start_pass()?;
            }
            if in_pass == s.settle_steps {
                self.world
                    .set_wall_velocity(self.state.drum, Vector3::new(s.speed, 0.0, 0.0))?;
                if !self.scene.roller.free_spin {
                    self.world
                        .set_wall_spin(self.state.drum, Vector3::new(0.0, s.speed / r, 0.0))?;
                }
                if self.state.rest_z.is_none() {
                    self.state.rest_z = Some(self.world.walls().get(self.state.drum).position().z);
                }
            }
            step(&self.params, &mut self.world)?;
            done += 1;
            let n = n + 1;
            let end_of_pass = n.is_multiple_of(s.steps_per_pass);
            if n.is_multiple_of(every) || end_of_pass {
                let rec = self.measure()?;
                self.state.records.push(rec);
                if end_of_pass {
                    self.close_pass(rec)?;
                }
            }
        }
        Ok(done)
    }

    /// The slab's profile now ([`crate::measure::pass_profile`]), labelled `pass`.
    /// `specimen` holds the poses of the last [`CaseRun::measure`].
    fn profile(&self, pass: u32) -> Result<PassProfile> {
        let me = &self.scene.measure;
        pass_profile(
            &self.specimen,
            &self.geometry,
            &self.world,
            me.profile_layer,
            2.0 * me.midpoint_half_width,
            me.voxel,
            pass,
        )
    }

    /// Books the summary and the profile of the pass that ended with `end` (measured
    /// just before).
    fn close_pass(&mut self, end: Record) -> Result<()> {
        let (b0, g0) = self
            .state
            .passes
            .last()
            .map_or((0, 0), |p| (p.end.bonds_broken, p.end.bonds_reglued));
        let pass = self.state.passes.len() as u32 + 1;
        self.state.passes.push(PassSummary {
            pass,
            end: Record { pass, ..end },
            broken: end.bonds_broken.saturating_sub(b0),
            reglued: end.bonds_reglued.saturating_sub(g0),
        });
        let profile = self.profile(pass)?;
        self.state.profiles.push(profile);
        Ok(())
    }

    /// Moves the drum back to the start, at rest, just above the slab.
    fn start_pass(&mut self) -> Result<()> {
        let s = self.state.schedule;
        let r = 0.5 * self.scene.roller.diameter;
        let k = self.state.drum;
        let c = self.world.walls().get(k).position();
        let z = drum_height_at(&self.world, s.x_start, r) + CLEARANCE;
        let to = Point3::new(s.x_start, c.y, z);
        self.world.set_wall_velocity(k, Vector3::zeros())?;
        if !self.scene.roller.free_spin {
            self.world.set_wall_spin(k, Vector3::zeros())?;
        }
        let mut motion = drum_motion(&self.scene, self.state.drum_mass)?;
        if self.scene.roller.free_spin {
            motion = motion.with_free_spin(0.5 * self.state.drum_mass * r * r)?;
        }
        self.world.set_wall_motion(k, WallMotion::Driven(motion))?;
        self.world.move_wall(k, to, ContactHistories::Clear)?;
        Ok(())
    }
}

impl RunState {
    /// Checks a state read from a checkpoint against the `scene` and the `world` it is
    /// resumed with: a step `dt` finite, > 0 and the schedule's (a step above the
    /// critical one is refused by the engine when the run continues,
    /// [`dem_core::DemError::TimeStepAboveCritical`]); a valid schedule and field ([`PassSchedule::validate`],
    /// [`TemperatureField::validate`]); the drum a driven cylinder of the world; a
    /// finite drum mass > 0, rest height, air voids in [0, 1] and frame times; as many
    /// pass summaries as the world's cycle count has closed. The error names the value
    /// ([`CouplingError::InvalidState`]).
    pub fn validate(&self, scene: &Scene, world: &World) -> Result<()> {
        state(
            "dt",
            self.dt,
            self.dt.is_finite() && self.dt > 0.0,
            "must be finite and > 0",
        )?;
        self.schedule.validate()?;
        state(
            "schedule.dt",
            self.schedule.dt,
            self.schedule.dt.to_bits() == self.dt.to_bits(),
            "must equal the state's dt",
        )?;
        self.field.validate(scene.roller.passes)?;
        let kind_ok = match world.walls().try_get(self.drum) {
            Ok(WallKind::Cylinder(_)) => scene.roller.drum_facets == 0,
            Ok(WallKind::Mesh(_)) => scene.roller.drum_facets > 0,
            _ => false,
        };
        let drum_ok = kind_ok && matches!(world.walls().motion(self.drum), WallMotion::Driven(_));
        state(
            "drum",
            self.drum as f64,
            drum_ok,
            "must be the index of a driven drum wall of the world, of the scene's kind \
             (roller.drum_facets)",
        )?;
        state(
            "drum_mass",
            self.drum_mass,
            self.drum_mass.is_finite() && self.drum_mass > 0.0,
            "must be finite and > 0",
        )?;
        if let Some(z) = self.rest_z {
            state_finite("rest_z", z)?;
        }
        state(
            "initial_air_voids",
            self.initial_air_voids,
            (0.0..=1.0).contains(&self.initial_air_voids),
            "must be in [0, 1]",
        )?;
        if let Some(&t) = self.frames.iter().find(|t| !t.is_finite()) {
            state_finite("frames", t)?;
        }
        let closed =
            (world.steps() / self.schedule.steps_per_pass).min(u64::from(scene.roller.passes));
        // A step above the world's critical step is the engine's to refuse, by name, at
        // the first neighbour-list build of the resumed run (`TimeStepPolicy::Refuse`):
        // the same check as an uninterrupted run's, so none is repeated here.
        state(
            "passes",
            self.passes.len() as f64,
            self.passes.len() as u64 == closed,
            "must hold one summary per pass the world's cycle count has closed",
        )?;
        state(
            "profiles",
            self.profiles.len() as f64,
            self.profiles.len() <= self.passes.len() + 1
                && self
                    .profiles
                    .iter()
                    .all(|p| p.pass as usize <= self.passes.len()),
            "must hold at most one profile per closed pass and the one before rolling",
        )
    }
}

/// Packs the scene's specimen (PA 0/16, [`pavement_gen::pack()`]), reporting progress to
/// `progress`.
pub fn pack_specimen(scene: &Scene, progress: &mut dyn FnMut(&PackProgress)) -> Result<Packed> {
    let s = &scene.specimen;
    let slab = pavement_gen::Slab::new(
        s.length,
        s.width,
        s.thickness,
        s.target_air_voids,
        s.initial_air_voids,
    )?
    .with_sides(s.sides);
    let model = if s.pebbles == 0 {
        StoneModel::Spheres
    } else {
        StoneModel::Clumps { pebbles: s.pebbles }
    };
    Ok(pavement_gen::pack(
        &MixDesign::pa_0_16(),
        &slab,
        model,
        s.seed,
        &s.pack,
        progress,
    )?)
}
