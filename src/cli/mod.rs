//! The last stage: the command line. Parses arguments (clap), turns them into validated
//! options, calls the core and exports results. Errors become exit codes: 0 ok, 1 a check
//! or requirement failed, 2 bad input (reported with file:line:column via miette).

mod bench;
mod check;
mod diagnostics;
mod dynamics;
mod kin;
pub mod output;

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
    /// Validate design files (and, where they state them, check their requirements).
    Check {
        #[arg(required = true)]
        files: Vec<PathBuf>,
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
        Command::Check { files } => check::run(&files),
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
