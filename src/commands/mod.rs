//! The program's commands, as clap definitions and the functions that carry them out.

mod simulate;
mod surface;

use clap::{Parser, Subcommand};
use std::path::PathBuf;

/// Simulate spherical "tumbleweed" rovers rolling without slip on terrains f(x, y, z) = 0.
#[derive(Debug, Parser)]
#[command(name = "tumbleweed", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run a scenario and write its trajectory, summary and plots.
    Simulate(SimulateArgs),
    /// List the built-in scenarios.
    Scenarios,
    /// Check, evaluate or compile a terrain (`.surf`) file.
    #[command(subcommand)]
    Surface(SurfaceCommand),
}

/// `tumbleweed simulate`.
#[derive(Debug, clap::Args)]
pub struct SimulateArgs {
    /// A built-in scenario (see `tumbleweed scenarios`) or a scenario file (TOML).
    pub scenario: String,
    /// Output directory [default: out/<scenario>].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Simulated time (s); overrides `duration`.
    #[arg(long, allow_negative_numbers = true)]
    pub duration: Option<f64>,
    /// Relative tolerance; overrides `integrator.rtol`.
    #[arg(long, allow_negative_numbers = true)]
    pub rtol: Option<f64>,
    /// Absolute tolerance; overrides `integrator.atol`.
    #[arg(long, allow_negative_numbers = true)]
    pub atol: Option<f64>,
    /// Sampling interval of the outputs (s); overrides `integrator.sample`.
    #[arg(long, allow_negative_numbers = true)]
    pub sample: Option<f64>,
    /// Terrain: a built-in surface or a `.surf` file, interpreted (`FILE.surf[:NAME]`).
    #[arg(long)]
    pub surface: Option<String>,
    /// Override any scenario key, e.g. `--set rover.m_payload=8` (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// No progress bar.
    #[arg(long, short)]
    pub quiet: bool,
    /// Skip the plots (trajectory and summary only).
    #[arg(long)]
    pub no_plots: bool,
}

/// `tumbleweed surface …`.
#[derive(Debug, Subcommand)]
pub enum SurfaceCommand {
    /// Report every error and warning of a `.surf` file; exit code 1 on any error.
    Check {
        /// The `.surf` file.
        file: PathBuf,
    },
    /// Print f, ∇f and the Hessian of a surface at a point.
    Eval {
        /// The `.surf` file.
        file: PathBuf,
        /// The surface to evaluate, when the file has several.
        #[arg(long = "surface")]
        name: Option<String>,
        /// The point, `X,Y,Z`.
        #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true)]
        at: String,
        /// Set a parameter, `PARAM=VALUE` (repeatable).
        #[arg(long = "set", value_name = "PARAM=VALUE")]
        set: Vec<String>,
        /// Print JSON (`f`, `grad`, `hessian`).
        #[arg(long)]
        json: bool,
    },
    /// Print the Rust code generated for a `.surf` file.
    Emit {
        /// The `.surf` file.
        file: PathBuf,
    },
}

/// An error a command reports (exit code 1).
pub type Error = Box<dyn std::error::Error>;

/// Carries out a command.
pub fn run(cli: Cli) -> Result<(), Error> {
    match cli.command {
        Command::Simulate(args) => simulate::run(&args),
        Command::Scenarios => {
            for b in crate::scenario::BUILTIN_SCENARIOS {
                println!("{:<22} {}", b.name, b.summary);
            }
            Ok(())
        }
        Command::Surface(command) => surface::run(command),
    }
}
