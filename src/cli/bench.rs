//! `redarm bench`: nanoseconds per call of the kernels, each also as a ratio to a naive
//! forward kinematics timed in the same run ([`crate::bench`]).

use std::process::ExitCode;

use super::args::RobotArg;
use super::output;
use super::{CliError, load};
use crate::report::BenchReport;

#[derive(Debug, clap::Args)]
pub struct BenchArgs {
    #[command(flatten)]
    pub robot: RobotArg,
    /// Print one JSON document instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Seconds spent timing each kernel (0 < S <= 60).
    #[arg(long, default_value_t = 0.5, value_name = "S", value_parser = super::args::within("(0, 60]", |v| v > 0.0 && v <= crate::bench::MAX_SECONDS))]
    pub seconds: f64,
}

pub fn run(a: &BenchArgs) -> Result<ExitCode, CliError> {
    let robot = load(&a.robot.robot, a.robot.tip.as_deref())?;
    let rows = crate::bench::run(&robot, a.seconds).map_err(|e| CliError::Usage(e.to_string()))?;
    output::print(&BenchReport::new(&robot.name, robot.dof(), &rows), a.json)?;
    Ok(ExitCode::SUCCESS)
}
