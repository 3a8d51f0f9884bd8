//! The last stage: the command line. Parses arguments (clap), turns them into validated
//! options, calls the core and exports results. Errors become exit codes: 0 ok, 1 a check
//! or requirement failed, 2 bad input (reported with file:line:column via miette).

mod args;
mod bench;
mod check;
mod diagnostics;
mod eval;
mod ik;
mod kin;
pub mod output;
mod plan;
mod progress;
mod study;
mod torque;
mod track;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

pub use diagnostics::CliError;

/// redarm: design and motion programming of kinematically redundant manipulators.
#[derive(Debug, Parser)]
#[command(name = "redarm", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
    /// Directories searched first for `package://NAME/` meshes (then ROS_PACKAGE_PATH, the URDF's directory and its parents).
    #[arg(long, global = true, value_name = "DIR")]
    pub package_path: Vec<std::path::PathBuf>,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Forward kinematics per sample: tool pose, joint frames, Jacobian, drift, measures.
    Kin(kin::SamplesArgs),
    /// Inverse dynamics per sample: tau, inertia matrix, gravity torques.
    Dyn(kin::SamplesArgs),
    /// Time the kernels (ns per call), with ratios against a naive baseline.
    Bench(bench::BenchArgs),
    /// Per sample: least distance to the scene and to itself, closest pair, contacts.
    Clearance(kin::ClearanceArgs),
    /// Inverse kinematics: every distinct solution found (one per self-motion component).
    Ik(ik::IkArgs),
    /// Figures of merit of a design in obstacle scenes, on a grid over the workspace.
    Eval(eval::EvalArgs),
    /// The self-motion set at a task point: components, lengths, singularity, clearance.
    Selfmotion(ik::SelfMotionArgs),
    /// Follow a task path by a local redundancy resolution: drift, cost, singularity, limits.
    Track(Box<track::TrackArgs>),
    /// Velocity-optimal motions along a task path: boundary value problems, shooting.
    Plan(Box<plan::PlanArgs>),
    /// Joint torques along a task path under torque-oriented resolutions; --sweep lengths.
    Torque(Box<torque::TorqueArgs>),
    /// Run a design study: sample, evaluate every design, stream rows (JSON lines, CSV).
    Study(study::StudyArgs),
    /// Study reports (Markdown or HTML by the extension of --out) with SVG plots.
    Report(study::ReportArgs),
    /// Two designs (evaluated in the same scenes) or two studies, side by side.
    Compare(study::CompareArgs),
    /// Write one design of a study (by index, or its optimum) as a design YAML to check.
    Export(study::ExportArgs),
    /// Merge the shards of a study run (checks completeness and that they are one study).
    Merge(study::MergeArgs),
    /// Validate design files (and, where they state them, check their requirements).
    Check(check::CheckArgs),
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
        // Every error is bad input or a failure to run (a failed check or requirement
        // is a result, exit code 1, not an error).
        Err(e) => {
            e.report();
            ExitCode::from(2)
        }
    }
}

/// Run one parsed command.
pub fn run(cli: Cli) -> Result<ExitCode, CliError> {
    crate::spec::set_package_path(cli.package_path);
    match cli.command {
        Command::Kin(a) => kin::kin(&a),
        Command::Clearance(a) => kin::clearance(&a),
        Command::Dyn(a) => kin::dynamics(&a),
        Command::Bench(a) => bench::run(&a),
        Command::Ik(a) => ik::ik(&a),
        Command::Eval(a) => eval::run(&a),
        Command::Selfmotion(a) => ik::selfmotion(&a),
        Command::Track(a) => track::run(&a),
        Command::Plan(a) => plan::run(&a),
        Command::Torque(a) => torque::run(&a),
        Command::Study(a) => study::run(&a),
        Command::Report(a) => study::report(&a),
        Command::Compare(a) => study::compare(&a),
        Command::Merge(a) => study::merge(&a),
        Command::Export(a) => study::export(&a),
        Command::Check(a) => check::run(&a),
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
    let robot = crate::spec::load_robot(path, tip)?;
    (robot.notes.iter()).for_each(|n| eprintln!("note: {}: {n}", path.display()));
    Ok(robot)
}
