//! The last stage: the command line. Parses arguments (clap), turns them into validated
//! options, calls the core and exports results. Errors become exit codes: 0 ok, 1 a check
//! or requirement failed, 2 bad input (reported with file:line:column via miette).

mod args;
mod bench;
mod check;
mod diagnostics;
mod dynamics;
mod eval;
mod ik;
mod kin;
pub mod output;
mod progress;
mod selfmotion;
mod study;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

pub use diagnostics::CliError;

/// redarm: design and motion programming of kinematically redundant manipulators.
#[derive(Debug, Parser)]
#[command(name = "redarm", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Forward kinematics per sample: tool pose, joint frames, Jacobian, drift, measures.
    Kin {
        /// Design YAML or URDF.
        robot: PathBuf,
        /// URDF tool link (default: the only leaf).
        #[arg(long)]
        tip: Option<String>,
        /// JSON samples: an array of {q, v?} or an object with a `samples` array.
        #[arg(long)]
        at: PathBuf,
    },
    /// Inverse dynamics per sample: tau, inertia matrix, gravity torques.
    Dyn {
        /// Design YAML or URDF.
        robot: PathBuf,
        /// URDF tool link (default: the only leaf).
        #[arg(long)]
        tip: Option<String>,
        /// JSON samples with q, v and a.
        #[arg(long)]
        at: PathBuf,
    },
    /// Time the kernels (ns per call), with ratios against a naive baseline.
    Bench {
        robot: PathBuf,
        #[arg(long)]
        tip: Option<String>,
        /// Print one JSON document instead of a table.
        #[arg(long)]
        json: bool,
        /// Seconds spent timing each kernel.
        #[arg(long, default_value_t = 0.5)]
        seconds: f64,
    },
    /// Inverse kinematics: every distinct solution found (one per self-motion component).
    Ik {
        /// Design YAML or URDF.
        robot: PathBuf,
        #[arg(long)]
        tip: Option<String>,
        /// Tool position X,Y (planar) or X,Y,Z (spatial), metres; the task's fixed
        /// orientation applies.
        #[arg(long, allow_hyphen_values = true)]
        point: Option<String>,
        /// Tool pose X,Y,ANGLE (planar) or X,Y,Z,ROLL,PITCH,YAW (spatial), metres and
        /// radians.
        #[arg(long, allow_hyphen_values = true)]
        pose: Option<String>,
        /// Random starts after the home configuration.
        #[arg(long, default_value_t = 64)]
        starts: usize,
        #[arg(long, default_value_t = 0)]
        seed: u64,
        #[arg(long)]
        json: bool,
    },
    /// Figures of merit of a design in obstacle scenes, on a grid over the workspace.
    Eval {
        design: PathBuf,
        #[arg(long)]
        tip: Option<String>,
        /// Scene files (YAML); obstacle names must be unique across them.
        #[arg(long = "obstacles", num_args = 1..)]
        obstacles: Vec<PathBuf>,
        /// Cells per axis (default 128 for planar arms, 24 for spatial ones).
        #[arg(long)]
        resolution: Option<usize>,
        /// Threshold on sigma_min of singular_interior (unit-free).
        #[arg(long, default_value_t = 0.02)]
        eps: f64,
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Worker threads (default: one per core); results do not depend on it.
        #[arg(long)]
        threads: Option<usize>,
        /// Refuse grids needing more memory than this (e.g. 512M, 4G; default: what is
        /// available).
        #[arg(long)]
        max_memory: Option<String>,
        #[arg(long)]
        json: bool,
        /// Directory for the SVG workspace maps.
        #[arg(long)]
        svg: Option<PathBuf>,
    },
    /// The self-motion set at a task point: components, lengths, singularity, clearance.
    Selfmotion {
        design: PathBuf,
        #[arg(long)]
        tip: Option<String>,
        /// Tool position X,Y (planar) or X,Y,Z (spatial), metres.
        #[arg(long, allow_hyphen_values = true)]
        point: String,
        #[arg(long = "obstacles", num_args = 1..)]
        obstacles: Vec<PathBuf>,
        #[arg(long, default_value_t = 0)]
        seed: u64,
        #[arg(long)]
        json: bool,
        /// SVG file for the self-motion plot.
        #[arg(long)]
        svg: Option<PathBuf>,
    },
    /// Run a design study: sample, evaluate every design, stream rows (JSON lines, CSV).
    Study {
        study: PathBuf,
        /// Output directory (default: `studies/<name>`).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Run part K of N (designs with index % N == K - 1); `/N` takes K from
        /// SLURM_ARRAY_TASK_ID.
        #[arg(long)]
        shard: Option<String>,
        /// Continue an interrupted run in the same directory.
        #[arg(long)]
        resume: bool,
        #[arg(long)]
        threads: Option<usize>,
        #[arg(long)]
        json: bool,
        /// Also write report.md and report.html (with maps of the best designs) into
        /// the output directory.
        #[arg(long)]
        report: bool,
    },
    /// Study reports (Markdown or HTML by the extension of --out) with SVG plots.
    Report {
        #[arg(required = true)]
        results: Vec<PathBuf>,
        #[arg(long)]
        out: PathBuf,
    },
    /// Two designs (evaluated in the same scenes) or two studies, side by side.
    Compare {
        a: PathBuf,
        b: PathBuf,
        #[arg(long = "obstacles", num_args = 1..)]
        obstacles: Vec<PathBuf>,
        #[arg(long)]
        resolution: Option<usize>,
        /// Markdown file (designs) or Markdown/HTML report (studies).
        #[arg(long)]
        out: PathBuf,
    },
    /// Merge the shards of a study run (checks completeness and that they are one study).
    Merge { dir: PathBuf },
    /// Validate design files (and, where they state them, check their requirements).
    Check {
        #[arg(required = true)]
        files: Vec<PathBuf>,
        /// Write a JUnit XML report here.
        #[arg(long)]
        junit: Option<PathBuf>,
    },
    /// Print the JSON Schema of the design file.
    Schema,
}

/// Parse the process arguments, run, print any error, and give the exit code.
pub fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return ExitCode::from(code);
        }
    };
    match run(cli) {
        Ok(code) => code,
        Err(e) => {
            e.report();
            ExitCode::from(e.exit_code())
        }
    }
}

/// Run one parsed command.
pub fn run(cli: Cli) -> Result<ExitCode, CliError> {
    match cli.command {
        Command::Kin { robot, tip, at } => kin::run(&robot, tip.as_deref(), &at),
        Command::Dyn { robot, tip, at } => dynamics::run(&robot, tip.as_deref(), &at),
        Command::Bench {
            robot,
            tip,
            json,
            seconds,
        } => bench::run(&robot, tip.as_deref(), json, seconds),
        Command::Ik {
            robot,
            tip,
            point,
            pose,
            starts,
            seed,
            json,
        } => ik::run(&ik::IkArgs {
            robot: &robot,
            tip: tip.as_deref(),
            point: point.as_deref(),
            pose: pose.as_deref(),
            json,
            starts,
            seed,
        }),
        Command::Eval {
            design,
            tip,
            obstacles,
            resolution,
            eps,
            seed,
            threads,
            max_memory,
            json,
            svg,
        } => eval::run(&eval::EvalArgs {
            design: &design,
            tip: tip.as_deref(),
            obstacles: &obstacles,
            resolution,
            eps,
            seed,
            threads,
            max_memory: max_memory.as_deref(),
            json,
            svg: svg.as_deref(),
        }),
        Command::Selfmotion {
            design,
            tip,
            point,
            obstacles,
            seed,
            json,
            svg,
        } => selfmotion::run(&selfmotion::SelfMotionArgs {
            design: &design,
            tip: tip.as_deref(),
            point: &point,
            obstacles: &obstacles,
            seed,
            json,
            svg: svg.as_deref(),
        }),
        Command::Study {
            study,
            out,
            shard,
            resume,
            threads,
            json,
            report,
        } => study::run(&study::StudyArgs {
            study: &study,
            out: out.as_deref(),
            shard: shard.as_deref(),
            resume,
            threads,
            json,
            report,
        }),
        Command::Report { results, out } => study::report(&results, &out),
        Command::Compare {
            a,
            b,
            obstacles,
            resolution,
            out,
        } => study::compare(&a, &b, &obstacles, resolution, &out),
        Command::Merge { dir } => study::merge(&dir),
        Command::Check { files, junit } => check::run(&files, junit.as_deref()),
        Command::Schema => {
            output::print_json(&crate::spec::design_schema())?;
            Ok(ExitCode::SUCCESS)
        }
    }
}

/// Load a robot, printing its load notes on stderr.
pub(crate) fn load(
    path: &std::path::Path,
    tip: Option<&str>,
) -> Result<crate::model::Robot, CliError> {
    let robot = crate::model::load_robot(path, tip)?;
    for note in &robot.notes {
        eprintln!("note: {}: {note}", path.display());
    }
    Ok(robot)
}
