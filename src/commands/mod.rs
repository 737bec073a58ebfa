//! The program's commands, as clap definitions and the functions that carry them out.
// reason: clap prints these doc comments as the `--help` text, where `out/<scenario>` is meant
// literally, not as HTML.
#![allow(rustdoc::invalid_html_tags)]

mod prepare;
mod simulate;
mod study;
mod surface;
mod sweep;
mod terrain;
mod view;

pub use prepare::ScenarioArgs;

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
    /// Run a scenario over a grid of values of some of its keys (a design sweep) and write
    /// one row of results per run.
    Sweep(SweepArgs),
    /// Design studies: a scenario over a grid, Latin hypercube, Sobol or random design of
    /// any of its keys, with Parquet/CSV results, resume, shards and Slurm, and a report.
    #[command(subcommand)]
    Study(study::StudyCommand),
    /// Rebuild the 3D replay page of run folders (several: their tracks on one terrain);
    /// serve it on localhost, or render a video.
    View(ViewArgs),
    /// List the built-in scenarios.
    Scenarios,
    /// Check, evaluate or compile a terrain (`.surf`) file.
    #[command(subcommand)]
    Surface(SurfaceCommand),
    /// Describe, check or preview a terrain model (GeoTIFF, ESRI ASCII grid).
    #[command(subcommand)]
    Terrain(TerrainCommand),
}

/// `tumbleweed simulate`.
#[derive(Debug, clap::Args)]
pub struct SimulateArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Output directory [default: out/<scenario>].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// No progress bar and no messages on stderr (the report still goes to stdout).
    #[arg(long, short)]
    pub quiet: bool,
    /// Skip the plots (trajectory and summary only).
    #[arg(long)]
    pub no_plots: bool,
    /// Skip `replay.html`, the self-contained 3D replay page.
    #[arg(long)]
    pub no_replay: bool,
}

/// `tumbleweed sweep`.
#[derive(Debug, clap::Args)]
pub struct SweepArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// A key to vary and its values: `KEY=START:STOP:COUNT` (evenly spaced, ends included)
    /// or `KEY=V1,V2,…` (repeatable; the runs are every combination).
    #[arg(
        long,
        value_name = "KEY=VALUES",
        required = true,
        allow_hyphen_values = true
    )]
    pub vary: Vec<String>,
    /// Output directory for sweep.csv [default: out/<scenario>-sweep].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Runs at a time [default: the machine's cores].
    #[arg(long)]
    pub jobs: Option<std::num::NonZeroUsize>,
    /// No progress on stderr.
    #[arg(long, short)]
    pub quiet: bool,
}

/// `tumbleweed view`.
#[derive(Debug, clap::Args)]
pub struct ViewArgs {
    /// Output folders of `tumbleweed simulate` (each with trajectory.csv and summary.json).
    #[arg(required = true, value_name = "OUT_DIR")]
    pub dirs: Vec<PathBuf>,
    /// Where to write the page [default: OUT_DIR/replay.html; ./replay.html for several].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Serve the page on http://127.0.0.1:PORT/ and print the address (until stopped).
    #[arg(long)]
    pub serve: bool,
    /// Port for --serve [default: a free one].
    #[arg(long, default_value_t = 0)]
    pub port: u16,
    /// Render a video of the first run: `NAME.mp4` (needs ffmpeg) or `NAME.gif`.
    #[arg(long, value_name = "FILE")]
    pub video: Option<PathBuf>,
    /// Video frames per second.
    #[arg(long, default_value_t = 15, value_parser = clap::value_parser!(u32).range(1..=60))]
    pub fps: u32,
    /// Video playback speed (simulated seconds per second of video).
    #[arg(long, default_value_t = 2.0)]
    pub video_speed: f64,
    /// Video frame size, `WIDTHxHEIGHT`.
    #[arg(long, default_value = "640x360")]
    pub size: String,
    /// Terrain mesh extent `X0,X1,Y0,Y1` (m) [default: the tracks' box with a margin].
    #[arg(long, allow_hyphen_values = true)]
    pub extent: Option<String>,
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
        /// The `.surf` file, or a terrain model (`.tif`, `.asc`, a built-in model's name).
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

/// A terrain model and how to make it (the command-line form of `[surface.terrain]`).
#[derive(Debug, clap::Args)]
pub struct ModelArgs {
    /// The terrain model: a GeoTIFF (`.tif`), an ESRI ASCII grid (`.asc`) or a built-in
    /// model (`jacksboro`).
    pub file: PathBuf,
    /// Gaussian smoothing before the spline, σ in metres.
    #[arg(long, value_name = "SIGMA")]
    pub smooth: Option<f64>,
    /// Only this window of the grid: first column, first row from the south, columns, rows.
    #[arg(long, value_name = "I0,J0,NX,NY")]
    pub window: Option<String>,
    /// Node spacing in metres, for a file without georeferencing.
    #[arg(long, value_name = "DX,DY")]
    pub spacing: Option<String>,
    /// Vertical scale s of f = z − s·h.
    #[arg(long, allow_hyphen_values = true)]
    pub relief: Option<f64>,
}

/// `tumbleweed terrain …`.
#[derive(Debug, Subcommand)]
pub enum TerrainCommand {
    /// Size, spacing, extent, CRS, the map coordinates of the origin, heights.
    Info {
        #[command(flatten)]
        model: ModelArgs,
        /// Print the model's description as JSON.
        #[arg(long)]
        json: bool,
        /// Also print the model coordinates of this map point (`E,N`, or `LON,LAT`).
        #[arg(long, value_name = "E,N", allow_hyphen_values = true)]
        map: Option<String>,
    },
    /// The largest curvature against 1/r and where, with a PNG map of the curvature margin;
    /// exit code 1 if a sphere of radius r cannot follow the terrain.
    Check {
        #[command(flatten)]
        model: ModelArgs,
        /// The sphere's radius r (m).
        #[arg(long, default_value_t = 1.0)]
        radius: f64,
        #[command(flatten)]
        map: MapArgs,
    },
    /// A shaded-relief PNG.
    Preview {
        #[command(flatten)]
        model: ModelArgs,
        #[command(flatten)]
        map: MapArgs,
    },
}

/// Where `terrain check` and `terrain preview` write their PNG map.
#[derive(Debug, clap::Args)]
pub struct MapArgs {
    /// Output directory [default: out/<stem>, the model's file name without extension]; the
    /// map is `curvature.png` (check) or `relief.png` (preview) in it.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// The map's file, instead of one in the output directory.
    #[arg(long, conflicts_with = "out")]
    pub png: Option<PathBuf>,
}

/// An error a command reports (exit code 1).
pub type Error = Box<dyn std::error::Error>;

/// Carries out a command.
pub fn run(cli: Cli) -> Result<(), Error> {
    match cli.command {
        Command::Simulate(args) => simulate::run(&args),
        Command::Sweep(args) => sweep::run(&args),
        Command::Study(command) => study::run(command),
        Command::View(args) => view::run(&args),
        Command::Scenarios => {
            use std::io::Write;
            let mut out = std::io::stdout().lock();
            for b in crate::scenario::BUILTIN_SCENARIOS {
                writeln!(out, "{:<22} {}", b.name, b.summary)?;
            }
            Ok(())
        }
        Command::Surface(command) => surface::run(command),
        Command::Terrain(command) => terrain::run(command),
    }
}
