//! `redarm kin` and `redarm dyn`: per-sample kinematics and dynamics as JSON lines,
//! keys as in the reference data.

use std::path::PathBuf;
use std::process::ExitCode;

use super::args::RobotArg;
use super::output::{flush, write_json};
use super::{CliError, load};
use crate::report::PerSample;
use crate::spec::samples::{read_motion_samples, read_samples};

#[derive(Debug, clap::Args)]
pub struct SamplesArgs {
    #[command(flatten)]
    pub robot: RobotArg,
    /// JSON samples: an array of {q, v, a} (v optional for kin) or an object with a
    /// `samples` array (rad, m; rad/s, m/s; rad/s^2, m/s^2).
    #[arg(long, value_name = "SAMPLES.json")]
    pub at: PathBuf,
}

pub fn kin(a: &SamplesArgs) -> Result<ExitCode, CliError> {
    let robot = load(&a.robot.robot, a.robot.tip.as_deref())?;
    let samples = read_samples(&a.at, robot.dof())?;
    let mut k = PerSample::new(&robot);
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    for (index, s) in samples.iter().enumerate() {
        write_json(&mut out, &k.kin(index, &s.q, s.v.as_deref()), false)?;
    }
    flush(&mut out)?;
    Ok(ExitCode::SUCCESS)
}

pub fn dynamics(a: &SamplesArgs) -> Result<ExitCode, CliError> {
    let robot = load(&a.robot.robot, a.robot.tip.as_deref())?;
    let samples = read_motion_samples(&a.at, robot.dof())?;
    let mut k = PerSample::new(&robot);
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    for (index, s) in samples.iter().enumerate() {
        write_json(&mut out, &k.dynamics(index, &s.q, &s.v, &s.a), false)?;
    }
    flush(&mut out)?;
    Ok(ExitCode::SUCCESS)
}
