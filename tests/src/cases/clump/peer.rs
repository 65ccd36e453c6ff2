//! The LAMMPS side of `clumps-4k`: the same bed of four-pebble clumps for
//! `fix rigid/small` (Debian package `lammps`: GRANULAR and RIGID packages).
//!
//! The peer gets the same pebbles (centres and radii in the principal frame), the same
//! lattice (pitch, 16 × 16 × 16 points), box, plane walls, gravity, time step, skin and
//! number of settling and timed steps. Its contact law is `gran/hooke/history` with the
//! normal stiffness of our settled bed's contacts, `k_t = 2k_n/7` (its default), Coulomb
//! `μ = 0.5`, and the normal damping `γ_n = 2ζ√(k_n/m*)` per unit mass that gives
//! `e = 0.5` for two clumps of mass `M` (`m* = M/2`; `M` against a wall), with
//! `ζ = −ln e/√(π² + ln² e)`. Orientations are LAMMPS's own random ones. LAMMPS sums
//! the pebble masses of a clump (overlaps counted twice), so its clumps are heavier than
//! ours: the comparison is of cost per clump-step on the same geometry, not of the
//! same trajectory.

use dem_core::World;
use std::fmt::Write;

/// Inputs of the LAMMPS run: `(molecule file, input script)`.
pub struct LammpsClumps {
    /// The molecule template (`clump.mol`).
    pub molecule: String,
    /// The input script (`lammps-clumps.in`).
    pub input: String,
}

/// What the LAMMPS scene needs from ours.
pub struct BedSpec {
    /// Lattice pitch and number of points per side (`n × n × n`), m and count.
    pub pitch: f64,
    /// Points per side.
    pub n: usize,
    /// Time step, s.
    pub dt: f64,
    /// Verlet skin, m.
    pub skin: f64,
    /// Settling steps, then timed steps.
    pub steps: (u64, u64),
    /// Normal stiffness of pebble–pebble and pebble–wall contacts, N/m.
    pub kn: (f64, f64),
    /// Material density, kg/m³.
    pub density: f64,
    /// Restitution and friction.
    pub restitution: f64,
    /// Coulomb friction coefficient.
    pub friction: f64,
}

/// The LAMMPS inputs for the clumps of `world` (its first shape) on `spec`.
pub fn lammps_clumps(world: &World, spec: &BedSpec) -> LammpsClumps {
    let shape = &world.clumps().shapes()[0];
    let pebbles = shape.principal().template.pebbles();
    let vol = |r: f64| 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
    let mut mol = format!(
        "# clump of {} pebbles\n{} atoms\n\nCoords\n\n",
        pebbles.len(),
        pebbles.len()
    );
    for (k, p) in pebbles.iter().enumerate() {
        let c = p.centre;
        let _ = writeln!(mol, "{} {:e} {:e} {:e}", k + 1, c.x, c.y, c.z);
    }
    mol.push_str("\nTypes\n\n");
    for k in 0..pebbles.len() {
        let _ = writeln!(mol, "{} 1", k + 1);
    }
    mol.push_str("\nDiameters\n\n");
    for (k, p) in pebbles.iter().enumerate() {
        let _ = writeln!(mol, "{} {:e}", k + 1, 2.0 * p.radius);
    }
    mol.push_str("\nMasses\n\n");
    for (k, p) in pebbles.iter().enumerate() {
        let _ = writeln!(mol, "{} {:e}", k + 1, spec.density * vol(p.radius));
    }
    let m: f64 = world.clumps().mass(0);
    let ln_e = spec.restitution.ln();
    let zeta = -ln_e / (std::f64::consts::PI.powi(2) + ln_e * ln_e).sqrt();
    let gamma = |kn: f64, m_eff: f64| 2.0 * zeta * (kn / m_eff).sqrt();
    let (kn, kw) = spec.kn;
    let (gp, gw) = (gamma(kn, 0.5 * m), gamma(kw, m));
    let side = spec.n as f64 * spec.pitch;
    let reach = shape.principal().template.bounding_radius();
    let r_max = pebbles.iter().map(|p| p.radius).fold(0.0, f64::max);
    // Ghost atoms must reach a whole clump beyond the pair cutoff.
    let ghost = 2.0 * reach + 2.0 * r_max + spec.skin;
    let mu = spec.friction;
    let wall = |name: &str, plane: &str| {
        format!("fix {name} all wall/gran hooke/history {kw:e} NULL {gw:e} NULL {mu} 1 {plane}\n")
    };
    let mut input = String::new();
    let _ = write!(
        input,
        "# clumps-4k peer: {n}^3 clumps of {np} pebbles, fix rigid/small\n\
         units si\n\
         atom_style sphere\n\
         atom_modify map array\n\
         boundary f f f\n\
         newton off\n\
         comm_modify vel yes cutoff {ghost:e}\n\
         region box block 0 {side:e} 0 {side:e} 0 {top:e} units box\n\
         create_box 1 box\n\
         fix prop all property/atom mol ghost yes\n\
         molecule clump clump.mol\n\
         lattice sc {pitch:e} origin 0.5 0.5 0.5\n\
         region latt block 0 {side:e} 0 {side:e} 0 {side:e} units box\n\
         create_atoms 0 region latt mol clump 4242\n\
         neighbor {skin:e} bin\n\
         neigh_modify delay 0 every 1 check yes exclude molecule/intra all\n\
         pair_style gran/hooke/history {kn:e} NULL {gp:e} NULL {mu} 1\n\
         pair_coeff * *\n\
         fix rig all rigid/small molecule\n\
         fix g all gravity 9.81 vector 0 0 -1\n",
        n = spec.n,
        np = pebbles.len(),
        top = 1.5 * side,
        pitch = spec.pitch,
        skin = spec.skin,
    );
    input.push_str(&wall("wz", "zplane 0.0 NULL"));
    input.push_str(&wall("wx", &format!("xplane 0.0 {side:e}")));
    input.push_str(&wall("wy", &format!("yplane 0.0 {side:e}")));
    let _ = write!(
        input,
        "timestep {dt:e}\n\
         compute_modify thermo_temp dynamic/dof yes\n\
         thermo_style custom step atoms\n\
         thermo {every}\n\
         run {settle}\n\
         run {timed}\n",
        dt = spec.dt,
        every = spec.steps.0.max(1),
        settle = spec.steps.0,
        timed = spec.steps.1,
    );
    LammpsClumps {
        molecule: mol,
        input,
    }
}
