//! `redarm kin` and `redarm dyn`: per-sample kinematics and dynamics as JSON lines,
//! keys as in the reference data.

use std::path::PathBuf;
use std::process::ExitCode;

use super::args::RobotArg;
use super::output::{flush, print_json_line};
use super::{CliError, load};
use crate::report::PerSample;
use crate::spec::samples::read_samples;
use crate::spec::{Location, SpecError};

#[derive(Debug, clap::Args)]
pub struct KinArgs {
    #[command(flatten)]
    pub robot: RobotArg,
    /// JSON samples: an array of {q, v?} or an object with a `samples` array (rad, m,
    /// rad/s, m/s).
    #[arg(long, value_name = "SAMPLES.json")]
    pub at: PathBuf,
}

#[derive(Debug, clap::Args)]
pub struct DynArgs {
    #[command(flatten)]
    pub robot: RobotArg,
    /// JSON samples with q, v and a (rad, m, rad/s, m/s, rad/s^2, m/s^2).
    #[arg(long, value_name = "SAMPLES.json")]
    pub at: PathBuf,
}

pub fn kin(a: &KinArgs) -> Result<ExitCode, CliError> {
    let robot = load(&a.robot.robot, a.robot.tip.as_deref())?;
    let samples = read_samples(&a.at, robot.dof())?;
    let mut k = PerSample::new(&robot);
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    for (index, s) in samples.iter().enumerate() {
        print_json_line(&mut out, &k.kin(index, &s.q, s.v.as_deref()))?;
    }
    flush(&mut out)?;
    Ok(ExitCode::SUCCESS)
}

pub fn dynamics(a: &DynArgs) -> Result<ExitCode, CliError> {
    let robot = load(&a.robot.robot, a.robot.tip.as_deref())?;
    let samples = read_samples(&a.at, robot.dof())?;
    let mut k = PerSample::new(&robot);
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    for (index, s) in samples.iter().enumerate() {
        let (Some(v), Some(acc)) = (&s.v, &s.a) else {
            return Err(SpecError::invalid(
                Location::start(&a.at),
                format!("sample {index}: `redarm dyn` needs `v` and `a` besides `q`"),
            )
            .into());
        };
        print_json_line(&mut out, &k.dynamics(index, &s.q, v, acc))?;
    }
    flush(&mut out)?;
    Ok(ExitCode::SUCCESS)
}
