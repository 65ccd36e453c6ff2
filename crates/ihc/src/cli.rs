//! The command line: what a user can type.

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
    /// Tabulate and plot the mortar laws (Zhou et al. 2018, eqs. 2-8 and 12) over temperature.
    Mortar(MortarArgs),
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
