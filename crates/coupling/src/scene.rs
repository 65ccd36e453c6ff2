//! The scene: everything a compaction run needs, as one serde value (TOML on disk).
//!
//! A scene holds the specimen (slab, mix, stone model, packing), the roller, the mortar
//! coupling, the induction coil, the DEM settings with the speed knobs, the
//! measurements and the cases. Every field has a default (the embedded reduced scene,
//! [`Scene::default`]); unknown keys are refused by name ([`Scene::from_toml`]).
//! [`Scene::validate`] checks every value and names the field.
//!
//! **Sources of the defaults.** The paper (Zhou et al. 2018, Table 3) gives the slab
//! (50 × 50 × 8 cm, PA 0/16), the wheel (1 m diameter, 2 m wide, 5 t), the speed (1 m/s,
//! §3.1), the mortar laws, and the four cases (§4). It does not give the contact
//! stiffness of the stones, their friction, the re-gluing gap, the coil's placement or
//! the number of passes of the reduced scene; those are chosen here, cited at each
//! field, and are parameters.

use crate::error::{CouplingError, Result, in_range, non_negative, positive};
use mortar_model::PaperLawParams;
use pavement_gen::{MixDesign, PackOptions, Sides};
use serde::{Deserialize, Serialize};

/// A compaction scene (module docs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Scene {
    /// Title shown in reports.
    pub title: String,
    /// The specimen.
    pub specimen: SpecimenScene,
    /// The roller and its passes.
    pub roller: RollerScene,
    /// The mortar bonds and the contacts between stones.
    pub mortar: MortarScene,
    /// The induction coil (used by the cases with induction only).
    pub induction: InductionScene,
    /// The lift's cooling (used by the column heat model only,
    /// `induction.heat_model = "column"`).
    pub cooling: CoolingScene,
    /// DEM settings and the speed knobs.
    pub dem: DemScene,
    /// What is measured and how often.
    pub measure: MeasureScene,
    /// The cases run by `ihc run` (all of them unless one is chosen).
    pub cases: Vec<CaseScene>,
}

/// The specimen: slab, stones and packing ([`pavement_gen`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SpecimenScene {
    /// Slab length along the rolling direction `x`, m.
    pub length: f64,
    /// Slab width across the lane `y`, m.
    pub width: f64,
    /// Compacted thickness, m (the paper: 0.08).
    pub thickness: f64,
    /// Target air voids of the compacted slab (fraction); sets the stone volume.
    pub target_air_voids: f64,
    /// Air voids of the loose specimen before rolling (fraction).
    pub initial_air_voids: f64,
    /// Pebbles per stone: 0 for spheres, else clumps fitted to the five polyhedra of
    /// Fig. 3.
    pub pebbles: usize,
    /// Seed of the stones and their placement.
    pub seed: u64,
    /// The slab's sides along the travel, `y = 0` and `y = W`: `"walls"` (the default,
    /// the paper's mould) or `"periodic"` (one period `W` of a lane repeating across
    /// its width, [`Sides::Periodic`]: no side walls, the drum spanning the period).
    /// Periodic sides need the analytic drum and `width ≥ 2 D_max + 2 mm` (4.7 cm for
    /// PA 0/16: the engine's minimum image, twice the search cutoff).
    pub sides: Sides,
    /// The packing procedure (Fig. 8).
    pub pack: PackOptions,
}

impl Default for SpecimenScene {
    /// The reduced default: 12 × 5 × 6 cm of PA 0/16 (all stones ≥ 2 mm, about 1,100
    /// spheres), 20 % target and 25 % loose air voids, spheres.
    fn default() -> Self {
        SpecimenScene {
            length: 0.12,
            width: 0.05,
            thickness: 0.06,
            target_air_voids: 0.20,
            initial_air_voids: 0.25,
            pebbles: 0,
            seed: 1,
            sides: Sides::Walls,
            // The packing of the figures in docs/reproduction.md and
            // docs/speed-accuracy-compaction.md: no growth damping and a skin of a
            // fifth of the smallest radius, stones in the order drawn (pavement-gen's
            // cheaper defaults would change every bit of the specimen, and this sphere
            // slab packs in seconds anyway).
            pack: PackOptions {
                relax_steps: 800,
                settle_steps: 2500,
                growth_damping: 0.0,
                skin: 0.2,
                spatial_order: false,
                ..PackOptions::default()
            },
        }
    }
}

/// The roller (paper, Table 3 and Fig. 9): a rigid drum carrying its share of one
/// wheel's weight, free to move vertically, rolling without slip at a set speed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RollerScene {
    /// Drum diameter, m (1.0).
    pub diameter: f64,
    /// Width of the real wheel, m (2.0): the modelled drum carries the share
    /// `slab width / wheel width` of the wheel's mass.
    pub wheel_width: f64,
    /// Mass of one wheel, kg (5 t).
    pub wheel_mass: f64,
    /// Forward speed, m/s (1.0, §3.1).
    pub speed: f64,
    /// Number of passes.
    pub passes: u32,
    /// Distance from the slab's ends at which a pass starts and ends (drum centre), as
    /// a fraction of the slab length.
    pub margin: f64,
    /// Time the drum rests at the start of each pass before rolling (it sinks under its
    /// weight), s.
    pub settle_time: f64,
    /// `true`: the drum turns freely under the contact torques; `false` (default):
    /// spin prescribed as `v/R` (rolling without slip, as the paper states).
    pub free_spin: bool,
    /// Time constant `τ` of a vertical damper on the drum, `c = M/τ` (s; 0: none). The
    /// drum's vertical mode is otherwise damped only by the dashpots of its contacts,
    /// which are sized by the light stones, so a heavy drum rings and bounces on the
    /// slab; a real roller's frame and suspension do not. Not in the paper; the default
    /// 20 ms stops the bouncing that otherwise dilates the slab at low mass scaling
    /// (docs/speed-accuracy-compaction.md), while 5 ms already holds the drum up.
    pub damping_time: f64,
    /// The drum's surface: 0 (default) the analytic cylinder
    /// ([`dem_core::wall::CylinderWall`]); `N` (3 to 4096) a faceted shell of `N` flat
    /// facets around its axis with their corners on the circle of radius `R`
    /// ([`dem_core::wall::MeshWall::drum`]: two triangles per facet, closed by its end
    /// caps), as
    /// the paper's PFC3D drum is a polyhedral shell. The facets lie inside the circle
    /// by at most the sagitta `R(1 − cos(π/N))` (0.6 mm for `R` = 0.5 m and `N` = 64).
    pub drum_facets: u32,
}

impl Default for RollerScene {
    /// The paper's drum and speed; 6 passes in the reduced default (the early stage,
    /// passes < 3, and the late stage of §4 both appear); a 20 ms vertical damper.
    fn default() -> Self {
        RollerScene {
            diameter: 1.0,
            wheel_width: 2.0,
            wheel_mass: 5000.0,
            speed: 1.0,
            passes: 6,
            margin: 0.1,
            settle_time: 0.01,
            free_spin: false,
            damping_time: 0.02,
            drum_facets: 0,
        }
    }
}

impl RollerScene {
    /// Mass of the modelled drum: `wheel_mass · slab_width / wheel_width`, kg.
    pub fn drum_mass(&self, slab_width: f64) -> f64 {
        self.wheel_mass * slab_width / self.wheel_width
    }
}

/// The mortar bonds (paper §3.2, eqs. 2–12, Table 3) and the stone contacts.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MortarScene {
    /// Coefficients of the mortar law (any subset; the rest keep Table 3).
    pub law: PaperLawParams,
    /// Floor on the dynamic modulus `E*`, Pa (0: none). Table 3's law gives
    /// `E*(142 °C) ≈ 65 Pa`; with the bonds' stiffness far below the stones' contact
    /// stiffness such a bond is numerically harmless (it neither limits the time step
    /// nor carries load), so the default follows the paper with no floor.
    pub modulus_floor: f64,
    /// Re-gluing gap `g_s`, m: a broken bond re-forms (and an unbonded pair bonds) when
    /// the surface gap falls to `g_s`. The paper does not give it; 0 (touching) is the
    /// PFC default of `contact method bond gap`.
    pub reglue_gap: f64,
    /// Moment contribution factor `β̄` of the bonds (PFC default 1).
    pub moment_factor: f64,
    /// Friction coefficient of the stone contacts (not given by the paper; 0.5 is the
    /// usual figure for crushed aggregate, e.g. Chen 2011 and the research notes).
    pub contact_friction: f64,
    /// Temperature tolerance `δT` of the mortar law's reuse at a bond, K (≥ 0): a bond
    /// keeps the law's terms of the temperature they were evaluated at until its
    /// temperature moves by more than `δT` ([`crate::bond_law`]; 0: only at the
    /// identical temperature, the same bits as evaluating the law every cycle).
    ///
    /// Default 0.01 K: half the 0.017–0.019 K by which the column field differs from 2D
    /// conduction through the coil's passage (the `coupling-cooling-lateral`
    /// verification case), so the reuse errs less than the field it samples; `E*` is
    /// then within a relative `α·δT = 1.35·10⁻³` (eq. 2) of its value at the bond's
    /// temperature. It takes the coupling's cost from about a fifth of a cycle to under
    /// a tenth (`cargo xtask bench coupling-overhead`); on the default scene's heated
    /// cases it moved the air voids after 1, 3 and 6 passes by at most 0.42 points, inside
    /// the scatter of one rounding change (docs/speed-accuracy-compaction.md).
    pub temperature_tolerance: f64,
}

impl Default for MortarScene {
    /// Table 3's law, no floor, `g_s = 0`, `β̄ = 1`, `μ = 0.5`, `δT = 0.01 K`.
    fn default() -> Self {
        MortarScene {
            law: PaperLawParams::default(),
            modulus_floor: 0.0,
            reglue_gap: 0.0,
            moment_factor: 1.0,
            contact_friction: 0.5,
            temperature_tolerance: 0.01,
        }
    }
}

/// How the induction heat becomes a temperature rise.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum HeatModel {
    /// Adiabatic: each material point keeps the Joule heat it receives while the coil
    /// passes, `ΔT = (1/ρc v) ∫ q dξ` (module [`crate::induction`]). Exact in the limit
    /// of the coil's Péclet number `v ℓ/α ≈ 10⁵`, where conduction over a pass is nil.
    Adiabatic,
    /// A rise uniform over the lift's depth (the depth-mean profile of the adiabatic
    /// rise, calibrated like it to the target at the surface, hence the target
    /// everywhere): the cheapest, for measuring what the depth profile does.
    UniformDepth,
    /// The lift cools through its surface during and between passes: heat-fem's 1D
    /// column with the coil's Joule heat as its moving source, tabulated against depth
    /// and the time since the coil passed (module [`crate::cooling`], settings in
    /// [`CoolingScene`]). Every case cools, with induction or without; the coil's
    /// current is the adiabatic calibration's.
    Column,
}

/// The lift's surface and thermal properties for the column heat model
/// ([`HeatModel::Column`], module [`crate::cooling`] for the equation and sources).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CoolingScene {
    /// Thermal conductivity of the mix `k`, W/(m·K) (1.0: asphalt 0.8–1.2, lowered by
    /// the air voids of porous asphalt; PaveCool's dense-graded 2.0 is an upper bound).
    pub thermal_conductivity: f64,
    /// Wind speed over the lift, m/s (8 km/h, PaveCool's default): the convection
    /// coefficient is Alford/Barber's `h_c = 7.4 + 6.39 v^0.75` W/(m²·K)
    /// ([`heat_fem::convection_alford`]; 19.0 at 8 km/h).
    pub wind: f64,
    /// Air (and sky) temperature, °C (10, PaveCool's default).
    pub air_temperature: f64,
    /// Surface emissivity, in [0, 1] (0.95, PaveCool), linearised once per case.
    pub emissivity: f64,
    /// Time the lift cools between two passes while the roller returns, s (0: the
    /// DEM schedule's own timing, the drum moved back at once). A real roller reverses
    /// over the lane: tens of seconds.
    pub return_time: f64,
    /// Largest spacing of the tabulated depths, m (1 mm; the column has two elements
    /// per spacing).
    pub depth_step: f64,
}

impl Default for CoolingScene {
    /// PaveCool's weather (10 °C, 8 km/h, ε = 0.95), `k` = 1 W/(m·K), no return time,
    /// 1 mm depths.
    fn default() -> Self {
        CoolingScene {
            thermal_conductivity: 1.0,
            wind: 8.0 / 3.6,
            air_temperature: 10.0,
            emissivity: 0.95,
            return_time: 0.0,
            depth_step: 1.0e-3,
        }
    }
}

impl CoolingScene {
    /// The column's inputs for a lift of `thickness` (m) and heat capacity `rho_c`
    /// (J/(m³·K)), radiation linearised at the surface temperature `t_ref` (°C).
    pub fn params(&self, thickness: f64, rho_c: f64, t_ref: f64) -> crate::cooling::CoolingParams {
        let hr = if self.emissivity > 0.0 {
            heat_fem::boundary::radiation_coefficient(self.emissivity, t_ref, self.air_temperature)
        } else {
            0.0
        };
        crate::cooling::CoolingParams {
            thickness,
            conductivity: self.thermal_conductivity,
            rho_c,
            h: heat_fem::convection_alford(self.wind) + hr,
            air: self.air_temperature,
            depth_step: self.depth_step,
        }
    }
}

/// The induction coil and its heat (paper §3.1; [`em_fem`]): a 2D planar eddy-current
/// solve of go/return conductor sections across the lane, calibrated to the target
/// surface rise of each case.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct InductionScene {
    /// Frequency, Hz (70 kHz, §3.1).
    pub frequency: f64,
    /// Number of single-turn coils side by side along `x` (2, §3.1).
    pub coils: usize,
    /// Width of each coil along `x`, between its go and return conductors, m (0.2).
    pub coil_width: f64,
    /// Height of each conductor section, m (0.01).
    pub conductor_height: f64,
    /// Width of each conductor section along `x`, m (not given: 0.01).
    pub conductor_width: f64,
    /// Gap between the conductors and the surface of the lift, m (not given: 0.02).
    pub lift_off: f64,
    /// Centre-to-centre distance of neighbouring coils, m (not given: 0.25).
    pub coil_spacing: f64,
    /// Distance the coil's centre runs ahead of the drum's centre, m (not given: 0.5,
    /// a roller drum's radius, so the heat is in place when the drum arrives).
    pub lead: f64,
    /// Electrical conductivity of the mix, S/m (not given: 1, see
    /// [`em_fem::Material::asphalt_mix`]; the calibration makes results insensitive).
    pub conductivity: f64,
    /// Volumetric heat capacity `ρc` of the mix, J/(m³·K) (2300 kg/m³ × 920 J/(kg·K),
    /// the PaveCool dense-graded figures of [`heat_fem::Material::pavecool_dense_graded`]).
    pub heat_capacity: f64,
    /// Passes with the coil running ahead of the drum (1: the mix is heated once, on
    /// the first pass, and keeps its heat; cooling is not modelled by the adiabatic
    /// shortcut).
    pub heated_passes: u32,
    /// How the heat becomes a temperature rise.
    pub heat_model: HeatModel,
    /// Element size of the eddy-current mesh in the lift near the coil, m.
    pub mesh_size: f64,
}

impl Default for InductionScene {
    /// §3.1 where the paper is specific; the chosen values above where it is silent.
    fn default() -> Self {
        InductionScene {
            frequency: 70e3,
            coils: 2,
            coil_width: 0.2,
            conductor_height: 0.01,
            conductor_width: 0.01,
            lift_off: 0.02,
            coil_spacing: 0.25,
            lead: 0.5,
            conductivity: 1.0,
            heat_capacity: 2300.0 * 920.0,
            heated_passes: 1,
            heat_model: HeatModel::Adiabatic,
            mesh_size: 0.004,
        }
    }
}

/// DEM settings of the compaction and its speed knobs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DemScene {
    /// Young's modulus of the stones for the contact stiffness (LIGGGHTS `hooke`), Pa,
    /// before [`DemScene::stiffness_scale`].
    pub young_modulus: f64,
    /// Poisson's ratio of the stones.
    pub poisson_ratio: f64,
    /// Restitution coefficient of stone contacts.
    pub restitution: f64,
    /// Local (Cundall) damping, in [0, 1).
    pub local_damping: f64,
    /// Time step as a fraction of the critical step, in (0, 1).
    pub dt_fraction: f64,
    /// Knob: mass scaling `s` (inertia `s·m`; ≥ 1 lengthens the step by `√s`).
    pub mass_scale: f64,
    /// Knob: factor on the contact modulus (< 1 softens contacts, lengthening the
    /// step by `1/√factor`, at the cost of larger overlaps).
    pub stiffness_scale: f64,
    /// Knob: factor on the roller's speed (> 1 finishes a pass in fewer cycles, at the
    /// cost of inertia the real roller does not have).
    pub speed_up: f64,
}

impl Default for DemScene {
    /// Stones of `E = 1 GPa` (the overlap under the roller stays near 1 % of a small
    /// stone's radius), `ν = 0.25`, `e = 0.3`, local damping 0.3, Δt at 0.3 of
    /// critical, mass scaling 100, no stiffness scaling, no speed-up.
    fn default() -> Self {
        DemScene {
            young_modulus: 1.0e9,
            poisson_ratio: 0.25,
            restitution: 0.3,
            local_damping: 0.3,
            dt_fraction: 0.3,
            mass_scale: 100.0,
            stiffness_scale: 1.0,
            speed_up: 1.0,
        }
    }
}

/// What is measured.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MeasureScene {
    /// Records (air voids, bonds, roller) per pass.
    pub records_per_pass: usize,
    /// Half-width of the midpoint region along `x` (Fig. 11a), m.
    pub midpoint_half_width: f64,
    /// Voxel size of the air-void counts of regions that do not span the slab's plan,
    /// m.
    pub voxel: f64,
    /// Write a VTK frame of stones, bonds and roller at every record (else at the end
    /// of each pass).
    pub vtk_every_record: bool,
    /// Checkpoint every this many cycles, counted from the run's start, besides the end
    /// of each pass (0: only at the end of each pass); see
    /// [`crate::CaseRun::checkpoint_due`].
    pub checkpoint_every: u64,
    /// Thickness of the fixed-height layers of the pass profiles
    /// ([`crate::measure::PassProfile`]), m.
    pub profile_layer: f64,
}

impl Default for MeasureScene {
    /// 40 records per pass, a 2 cm wide midpoint region, 0.5 mm voxels, VTK per pass,
    /// checkpoints at the end of each pass, 5 mm profile layers (under a third of the
    /// mix's 16 mm largest stone, so that a layer resolves the stone-scale skeleton).
    fn default() -> Self {
        MeasureScene {
            records_per_pass: 40,
            midpoint_half_width: 0.01,
            voxel: 5e-4,
            vtk_every_record: false,
            checkpoint_every: 0,
            profile_layer: 0.005,
        }
    }
}

/// One case of §4.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CaseScene {
    /// Name, e.g. `case1`.
    pub name: String,
    /// Mix temperature `T0`, °C.
    pub t0: f64,
    /// Target surface temperature rise of the induction heat, °C (none: no induction,
    /// and no eddy-current or heat model is built).
    #[serde(default)]
    pub induction_rise: Option<f64>,
}

impl Default for Scene {
    /// The embedded reduced scene with the paper's four cases.
    fn default() -> Self {
        Scene {
            title: "Induction-assisted roller compaction of porous asphalt (reduced slab)".into(),
            specimen: SpecimenScene::default(),
            roller: RollerScene::default(),
            mortar: MortarScene::default(),
            induction: InductionScene::default(),
            cooling: CoolingScene::default(),
            dem: DemScene::default(),
            measure: MeasureScene::default(),
            cases: paper_cases(),
        }
    }
}

/// The four cases of §4: `T0` = 60 °C and 120 °C, each without and with induction
/// (surface `≈ 90 °C`, i.e. +30 °C, and `≈ 142 °C`, i.e. +22 °C).
pub fn paper_cases() -> Vec<CaseScene> {
    vec![
        CaseScene {
            name: "case1".into(),
            t0: 60.0,
            induction_rise: None,
        },
        CaseScene {
            name: "case2".into(),
            t0: 60.0,
            induction_rise: Some(30.0),
        },
        CaseScene {
            name: "case3".into(),
            t0: 120.0,
            induction_rise: None,
        },
        CaseScene {
            name: "case4".into(),
            t0: 120.0,
            induction_rise: Some(22.0),
        },
    ]
}

impl Scene {
    /// Parses a TOML scene; every key left out keeps the value of the default scene
    /// ([`Scene::default`], printed by `ihc scene --print-default`), unknown keys and
    /// bad values are refused with the key and line ([`CouplingError::Scene`]), and the
    /// result is validated.
    ///
    /// The text is read twice. The first reading checks it as written, so an error
    /// names the line. The second reads it laid over the default scene's table, key by
    /// key: serde's defaults alone would fill a key left out of a section that *is*
    /// given from that section type's own `Default` (a `[specimen.pack]` without
    /// `skin` would take `PackOptions::default().skin`, not the default scene's), and
    /// a field-level `#[serde(default)]` from the type's zero. Arrays (the cases)
    /// replace the default's whole.
    pub fn from_toml(text: &str) -> Result<Scene> {
        let scene_error = |e: toml::de::Error| CouplingError::Scene(e.to_string());
        let given: toml::Table = toml::from_str(text).map_err(scene_error)?;
        let _checked: Scene = toml::from_str(text).map_err(scene_error)?;
        let mut merged: toml::Table =
            toml::from_str(&Scene::default().to_toml()).map_err(scene_error)?;
        overlay(&mut merged, given);
        let scene: Scene = merged.try_into().map_err(scene_error)?;
        scene.validate()?;
        Ok(scene)
    }

    /// The scene as TOML.
    pub fn to_toml(&self) -> String {
        // A scene is plain data: serialising cannot fail.
        toml::to_string(self).unwrap_or_default()
    }

    /// The case named `name`, or of 1-based index `name` (`"2"`).
    pub fn case(&self, name: &str) -> Result<&CaseScene> {
        if let Ok(k) = name.parse::<usize>()
            && k >= 1
            && k <= self.cases.len()
        {
            return Ok(&self.cases[k - 1]);
        }
        self.cases
            .iter()
            .find(|c| c.name == name)
            .ok_or_else(|| CouplingError::NoSuchCase(name.to_string()))
    }

    /// Checks every value; the error names the field.
    pub fn validate(&self) -> Result<()> {
        let s = &self.specimen;
        positive("specimen.length", s.length)?;
        positive("specimen.width", s.width)?;
        positive("specimen.thickness", s.thickness)?;
        in_range(
            "specimen.target_air_voids",
            s.target_air_voids,
            0.0,
            0.6,
            "must be in [0, 0.6]",
        )?;
        in_range(
            "specimen.initial_air_voids",
            s.initial_air_voids,
            s.target_air_voids,
            0.8,
            "must be in [target_air_voids, 0.8]",
        )?;
        if s.pebbles > 64 {
            return Err(CouplingError::InvalidParameter {
                field: "specimen.pebbles",
                value: s.pebbles as f64,
                reason: "must be 0 (spheres) to 64",
            });
        }
        s.pack.validate()?;
        let r = &self.roller;
        positive("roller.diameter", r.diameter)?;
        positive("roller.wheel_width", r.wheel_width)?;
        positive("roller.wheel_mass", r.wheel_mass)?;
        positive("roller.speed", r.speed)?;
        if r.passes == 0 || r.passes > 1000 {
            return Err(CouplingError::InvalidParameter {
                field: "roller.passes",
                value: f64::from(r.passes),
                reason: "must be 1 to 1000",
            });
        }
        in_range("roller.margin", r.margin, 0.0, 0.45, "must be in [0, 0.45]")?;
        non_negative("roller.settle_time", r.settle_time)?;
        non_negative("roller.damping_time", r.damping_time)?;
        if !(r.drum_facets == 0 || (3..=4096).contains(&r.drum_facets)) {
            return Err(CouplingError::InvalidParameter {
                field: "roller.drum_facets",
                value: f64::from(r.drum_facets),
                reason: "must be 0 (the analytic drum) or 3 to 4096 facets",
            });
        }
        if self.specimen.sides == Sides::Periodic {
            if r.drum_facets > 0 {
                return Err(CouplingError::InvalidParameter {
                    field: "roller.drum_facets",
                    value: f64::from(r.drum_facets),
                    reason: "a faceted drum cannot span a periodic width (its facets' \
                             end caps do not repeat): use 0, the analytic drum",
                });
            }
            // Twice the search cutoff 2·R_max + skin: the largest stone's diameter
            // plus a millimetre for the skin, which dem-core checks exactly by name.
            let d_max_mm = MixDesign::pa_0_16()
                .gradation
                .classes()
                .iter()
                .find(|c| c.mass_fraction > 0.0)
                .map_or(0.0, |c| c.upper_mm);
            let d_max = d_max_mm * 1e-3;
            let least = 2.0 * d_max + 2e-3;
            if self.specimen.width < least {
                return Err(CouplingError::InvalidParameter {
                    field: "specimen.width",
                    value: self.specimen.width,
                    reason: "a periodic width must be at least 2 D_max + 2 mm \
                             (0.0468 m for PA 0/16)",
                });
            }
        }
        let m = &self.mortar;
        m.law.validate()?;
        non_negative("mortar.modulus_floor", m.modulus_floor)?;
        non_negative("mortar.temperature_tolerance", m.temperature_tolerance)?;
        in_range(
            "mortar.reglue_gap",
            m.reglue_gap,
            -1e-3,
            1e-2,
            "must be in [-1 mm, 10 mm]",
        )?;
        in_range(
            "mortar.moment_factor",
            m.moment_factor,
            0.0,
            1.0,
            "must be in [0, 1]",
        )?;
        in_range(
            "mortar.contact_friction",
            m.contact_friction,
            0.0,
            10.0,
            "must be in [0, 10]",
        )?;
        let i = &self.induction;
        positive("induction.frequency", i.frequency)?;
        if i.coils == 0 || i.coils > 16 {
            return Err(CouplingError::InvalidParameter {
                field: "induction.coils",
                value: i.coils as f64,
                reason: "must be 1 to 16",
            });
        }
        positive("induction.coil_width", i.coil_width)?;
        positive("induction.conductor_height", i.conductor_height)?;
        positive("induction.conductor_width", i.conductor_width)?;
        if i.conductor_width >= i.coil_width {
            return Err(CouplingError::InvalidParameter {
                field: "induction.conductor_width",
                value: i.conductor_width,
                reason: "must be smaller than induction.coil_width",
            });
        }
        positive("induction.lift_off", i.lift_off)?;
        if i.coils > 1 && i.coil_spacing < i.coil_width + i.conductor_width {
            return Err(CouplingError::InvalidParameter {
                field: "induction.coil_spacing",
                value: i.coil_spacing,
                reason: "coils overlap: must be at least coil_width + conductor_width",
            });
        }
        non_negative("induction.lead", i.lead)?;
        positive("induction.conductivity", i.conductivity)?;
        positive("induction.heat_capacity", i.heat_capacity)?;
        positive("induction.mesh_size", i.mesh_size)?;
        let c = &self.cooling;
        positive("cooling.thermal_conductivity", c.thermal_conductivity)?;
        in_range(
            "cooling.wind",
            c.wind,
            0.0,
            100.0,
            "must be in [0, 100] m/s",
        )?;
        in_range(
            "cooling.air_temperature",
            c.air_temperature,
            -50.0,
            300.0,
            "must be in [-50, 300] °C",
        )?;
        in_range(
            "cooling.emissivity",
            c.emissivity,
            0.0,
            1.0,
            "must be in [0, 1]",
        )?;
        in_range(
            "cooling.return_time",
            c.return_time,
            0.0,
            1.0e5,
            "must be in [0, 1e5] s",
        )?;
        in_range(
            "cooling.depth_step",
            c.depth_step,
            1e-5,
            0.5 * s.thickness,
            "must be in [10 µm, half the slab thickness]",
        )?;
        let d = &self.dem;
        positive("dem.young_modulus", d.young_modulus)?;
        in_range(
            "dem.poisson_ratio",
            d.poisson_ratio,
            0.0,
            0.5,
            "must be in [0, 0.5]",
        )?;
        in_range(
            "dem.restitution",
            d.restitution,
            0.01,
            1.0,
            "must be in [0.01, 1]",
        )?;
        in_range(
            "dem.local_damping",
            d.local_damping,
            0.0,
            0.99,
            "must be in [0, 0.99]",
        )?;
        in_range(
            "dem.dt_fraction",
            d.dt_fraction,
            1e-6,
            0.9,
            "must be in (0, 0.9]",
        )?;
        in_range(
            "dem.mass_scale",
            d.mass_scale,
            1.0,
            1e8,
            "must be in [1, 1e8]",
        )?;
        in_range(
            "dem.stiffness_scale",
            d.stiffness_scale,
            1e-6,
            1e3,
            "must be in [1e-6, 1e3]",
        )?;
        in_range(
            "dem.speed_up",
            d.speed_up,
            1e-3,
            1e3,
            "must be in [1e-3, 1e3]",
        )?;
        let me = &self.measure;
        if me.records_per_pass == 0 || me.records_per_pass > 10_000 {
            return Err(CouplingError::InvalidParameter {
                field: "measure.records_per_pass",
                value: me.records_per_pass as f64,
                reason: "must be 1 to 10000",
            });
        }
        positive("measure.midpoint_half_width", me.midpoint_half_width)?;
        if 2.0 * me.midpoint_half_width > s.length {
            return Err(CouplingError::InvalidParameter {
                field: "measure.midpoint_half_width",
                value: me.midpoint_half_width,
                reason: "the midpoint region must fit in the slab length",
            });
        }
        positive("measure.voxel", me.voxel)?;
        positive("measure.profile_layer", me.profile_layer)?;
        if self.cases.is_empty() {
            return Err(CouplingError::InvalidParameter {
                field: "cases",
                value: 0.0,
                reason: "a scene needs at least one case",
            });
        }
        for c in &self.cases {
            in_range("cases.t0", c.t0, -50.0, 300.0, "must be in [-50, 300] °C")?;
            if let Some(r) = c.induction_rise {
                positive("cases.induction_rise", r)?;
            }
        }
        Ok(())
    }
}

/// Lays `given` over `base`: tables merge key by key, any other value (arrays too)
/// replaces the base's.
fn overlay(base: &mut toml::Table, given: toml::Table) {
    for (k, v) in given {
        match (base.get_mut(&k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(g)) => overlay(b, g),
            (_, v) => {
                base.insert(k, v);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_scene_round_trips_through_toml_and_validates() {
        let s = Scene::default();
        s.validate().unwrap();
        let back = Scene::from_toml(&s.to_toml()).unwrap();
        assert_eq!(back, s);
    }

    /// Every leaf key of a TOML table, as its path of names.
    fn leaf_paths(table: &toml::Table, prefix: &mut Vec<String>, out: &mut Vec<Vec<String>>) {
        for (k, v) in table {
            prefix.push(k.clone());
            match v {
                toml::Value::Table(t) => leaf_paths(t, prefix, out),
                // Array entries (the cases) have no defaults to fall back to.
                toml::Value::Array(_) => {}
                _ => out.push(prefix.clone()),
            }
            prefix.pop();
        }
    }

    #[test]
    fn a_key_left_out_keeps_the_default_scene_s_value_or_is_refused_by_name() {
        // A field-level `#[serde(default)]` inside a section would fill an omitted key
        // with the type's zero instead of the section's default: a scene that gives
        // `[roller]` without `damping_time` once ran with no drum damper. Every key is
        // dropped in turn, with its section still present.
        let text = Scene::default().to_toml();
        let full: toml::Table = toml::from_str(&text).unwrap();
        let mut paths = Vec::new();
        leaf_paths(&full, &mut Vec::new(), &mut paths);
        assert!(paths.len() > 60, "{} keys", paths.len());
        for path in &paths {
            let mut t = full.clone();
            let mut section = &mut t;
            for name in &path[..path.len() - 1] {
                section = section.get_mut(name).unwrap().as_table_mut().unwrap();
            }
            let leaf = path.last().unwrap();
            section.remove(leaf);
            let dotted = path.join(".");
            match Scene::from_toml(&toml::to_string(&t).unwrap()) {
                Ok(s) => assert_eq!(s, Scene::default(), "{dotted} left out"),
                Err(e) => assert!(e.to_string().contains(leaf.as_str()), "{dotted}: {e}"),
            }
        }
    }

    #[test]
    fn a_partial_section_keeps_the_default_scene_s_other_keys_and_cases_replace_whole() {
        // The default scene's packing differs from `PackOptions::default()` (skin 0.2
        // against 0.5, no growth damping against 0.01): the scene's values must win.
        let d = Scene::default();
        assert_ne!(
            d.specimen.pack.skin,
            pavement_gen::PackOptions::default().skin
        );
        let text = "[specimen.pack]\nrelax_steps = 200\n[roller]\npasses = 2\n\
                    [[cases]]\nname = \"hot\"\nt0 = 120.0\n";
        let s = Scene::from_toml(text).unwrap();
        assert_eq!(s.specimen.pack.relax_steps, 200);
        assert_eq!(s.specimen.pack.skin, d.specimen.pack.skin);
        assert_eq!(
            s.specimen.pack.growth_damping,
            d.specimen.pack.growth_damping
        );
        assert_eq!(s.roller.passes, 2);
        assert_eq!(s.roller.damping_time, d.roller.damping_time);
        assert_eq!(s.cases.len(), 1);
        assert_eq!(s.cases[0].name, "hot");
    }

    #[test]
    fn periodic_sides_refuse_a_faceted_drum_and_a_width_under_two_stones() {
        let ok = Scene::from_toml("[specimen]\nsides = \"periodic\"\n").unwrap();
        assert_eq!(ok.specimen.sides, Sides::Periodic);
        let e = Scene::from_toml("[specimen]\nsides = \"periodic\"\n[roller]\ndrum_facets = 64\n")
            .unwrap_err();
        assert!(e.to_string().contains("roller.drum_facets"), "{e}");
        // PA 0/16's largest stones pass 22.4 mm: 2 × 22.4 + 2 = 46.8 mm at least.
        let e = Scene::from_toml("[specimen]\nsides = \"periodic\"\nwidth = 0.0467\n").unwrap_err();
        assert!(e.to_string().contains("specimen.width"), "{e}");
        Scene::from_toml("[specimen]\nsides = \"periodic\"\nwidth = 0.0469\n").unwrap();
        let e = Scene::from_toml("[specimen]\nsides = \"open\"\n").unwrap_err();
        assert!(e.to_string().contains("sides"), "{e}");
    }

    #[test]
    fn unknown_keys_and_bad_values_are_named_with_their_line() {
        let e = Scene::from_toml("[roller]\nspeed = 1.0\nsped = 2.0\n").unwrap_err();
        let msg = e.to_string();
        assert!(msg.contains("sped") && msg.contains("line 3"), "{msg}");
        let e = Scene::from_toml("[roller]\nspeed = \"fast\"\n").unwrap_err();
        let msg = e.to_string();
        assert!(msg.contains("speed") && msg.contains("line 2"), "{msg}");
        let e = Scene::from_toml("[roller]\nspeed = -1.0\n").unwrap_err();
        assert!(e.to_string().contains("roller.speed"), "{e}");
    }

    #[test]
    fn cases_are_found_by_name_or_index() {
        let s = Scene::default();
        assert_eq!(s.case("2").unwrap().name, "case2");
        assert_eq!(s.case("case4").unwrap().induction_rise, Some(22.0));
        assert!(matches!(s.case("5"), Err(CouplingError::NoSuchCase(_))));
    }
}
