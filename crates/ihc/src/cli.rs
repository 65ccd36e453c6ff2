//! The command line: what a user can type. The argument types and their parser are a
//! library module, so that the parsing a user's arguments go through can be tested and
//! fuzzed without running a command (the binary `ihc` is `src/main.rs`).
//!
//! ```
//! use clap::Parser;
//! use ihc::cli::{Cli, Command};
//!
//! let cli = Cli::try_parse_from(["ihc", "mortar", "--from", "-10", "--step", "5"]).unwrap();
//! let Command::Mortar(args) = cli.command else { panic!("not `ihc mortar`") };
//! assert_eq!((args.from, args.to, args.step), (-10.0, 160.0, 5.0));
//! // a bad argument is clap's error, never a panic
//! assert!(Cli::try_parse_from(["ihc", "mortar", "--step", "ten"]).is_err());
//! let cli = Cli::try_parse_from(["ihc", "pack", "scene.toml", "--json"]).unwrap();
//! let Command::Pack(args) = cli.command else { panic!("not `ihc pack`") };
//! assert!(args.json && !args.print_default);
//! ```

use clap::{Parser, Subcommand};
use std::path::PathBuf;

/// Induction-heating-assisted compaction of porous asphalt.
#[derive(Debug, Parser)]
#[command(name = "ihc", version, about, long_about = None)]
pub struct Cli {
    /// What to run.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run the compaction cases of a scene (default: the embedded reduced scene with the
    /// paper's four cases) and write CSV, PNG, VTK, JSON and the findings report.
    Run(RunArgs),
    /// Print or check a scene.
    Scene(SceneArgs),
    /// Pack a specimen by shrink-and-grow (Zhou et al. 2018, Fig. 8) from a packing scene
    /// (default: the embedded 15 x 15 x 8 cm slab of PA 0/16 in spheres) and write the
    /// specimen, VTK of pebbles and polyhedra, the progress and a measured summary.
    Pack(PackArgs),
    /// Tabulate and plot the mortar laws (Zhou et al. 2018, eqs. 2-8 and 12) over temperature.
    Mortar(MortarArgs),
    /// Calibrate the coil current to a target surface temperature rise (paper §3.1): one
    /// eddy-current solve of the scene's coils at 1 A over its lift, then the current
    /// whose Joule heat (q ∝ I²) gives the rise; prints the current, the coil's R and L
    /// per metre, the power and the rise at the bottom of the lift.
    Calibrate(CalibrateArgs),
}

/// Arguments of `ihc calibrate`.
#[derive(Debug, clap::Args)]
pub struct CalibrateArgs {
    /// A scene file (TOML; see `ihc scene --print-default`): its `[induction]` coil,
    /// lift thickness and roller speed. Without it, the embedded default scene.
    pub scene: Option<PathBuf>,
    /// Target surface rise behind the coil, K (> 0). Without it, the induction rise of
    /// every case of the scene that has one (the paper: +30 K from 60 °C, +22 K from
    /// 120 °C).
    #[arg(long, allow_negative_numbers = true)]
    pub rise: Option<f64>,
    /// Coil speed, m/s (> 0). Without it, the scene's roller speed (1 m/s).
    #[arg(long, allow_negative_numbers = true)]
    pub speed: Option<f64>,
    /// Print JSON (one record per target) instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// Arguments of `ihc mortar`.
#[derive(Debug, clap::Args)]
pub struct MortarArgs {
    /// First temperature of the sweep, °C.
    #[arg(long, default_value_t = -10.0, allow_negative_numbers = true)]
    pub from: f64,
    /// Last temperature of the sweep, °C (included when the steps land on it).
    #[arg(long, default_value_t = 160.0, allow_negative_numbers = true)]
    pub to: f64,
    /// Temperature step, °C.
    #[arg(long, default_value_t = 10.0, allow_negative_numbers = true)]
    pub step: f64,
    /// Coordination number at which φ (eq. 8) and the radius ratio (eq. 12) are shown.
    #[arg(long, default_value_t = 6.0, allow_negative_numbers = true)]
    pub coordination: f64,
    /// Reference bond length L for the stiffness per area K = E*/L (eq. 3), m. The
    /// default 10 mm is the centroid distance of two touching 10 mm stones, the middle
    /// of PA 0/16's coarse fractions (Table 1).
    #[arg(long, default_value_t = 0.010, allow_negative_numbers = true)]
    pub bond_length: f64,
    /// A TOML file of mortar-law coefficients (any subset of `PaperLawParams`; the rest
    /// keeps the paper's Table 2 and Table 3).
    #[arg(long)]
    pub params: Option<PathBuf>,
    /// Directory for `mortar.csv` and `mortar.png`.
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
}

/// Arguments of `ihc run`.
#[derive(Debug, clap::Args)]
pub struct RunArgs {
    /// A scene file (TOML; see `ihc scene --print-default`). Without it, the embedded
    /// default scene.
    pub scene: Option<PathBuf>,
    /// Output directory.
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
    /// Run one case only: its name (`case2`) or 1-based index (`2`).
    #[arg(long)]
    pub case: Option<String>,
    /// Continue the stopped run in this directory (its scene.toml, specimen and
    /// checkpoints), bit for bit.
    #[arg(long, conflicts_with = "scene")]
    pub resume: Option<PathBuf>,
    /// Stop after this many DEM cycles (a checkpoint is written; continue with
    /// `--resume`).
    #[arg(long)]
    pub max_cycles: Option<u64>,
    /// No progress bars or report on the terminal.
    #[arg(long)]
    pub quiet: bool,
}

/// Arguments of `ihc scene`.
#[derive(Debug, clap::Args)]
pub struct SceneArgs {
    /// Print the embedded default scene as TOML.
    #[arg(long)]
    pub print_default: bool,
    /// Check a scene file: parse and validate it, naming any bad key and its line.
    #[arg(long)]
    pub check: Option<PathBuf>,
}

/// Arguments of `ihc pack`.
#[derive(Debug, clap::Args)]
pub struct PackArgs {
    /// A packing scene (TOML; see `ihc pack --print-default`). Without it, the embedded
    /// default.
    pub scene: Option<PathBuf>,
    /// Output directory.
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
    /// Print the embedded default packing scene as TOML and stop.
    #[arg(long)]
    pub print_default: bool,
    /// Check the scene file (parse and validate, naming any bad key and its line) and
    /// stop.
    #[arg(long, requires = "scene")]
    pub check: bool,
    /// Also write the specimen as JSON (`specimen.json`).
    #[arg(long)]
    pub json: bool,
    /// No progress bar or report on the terminal.
    #[arg(long)]
    pub quiet: bool,
}
