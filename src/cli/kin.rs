//! `redarm kin` and `redarm dyn`: per-sample kinematics and dynamics as JSON lines,
//! keys as in the reference data.

use std::io::Write;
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

#[derive(Debug, clap::Args)]
pub struct ClearanceArgs {
    #[command(flatten)]
    pub samples: SamplesArgs,
    #[command(flatten)]
    pub scene: super::eval::SceneArgs,
    /// JSON lines (one object per sample) instead of text.
    #[arg(long)]
    pub json: bool,
}

pub fn clearance(a: &ClearanceArgs) -> Result<ExitCode, CliError> {
    let robot = load(&a.samples.robot.robot, a.samples.robot.tip.as_deref())?;
    let scene = a.scene.load(&robot)?;
    let samples = read_samples(&a.samples.at, robot.dof())?;
    crate::collision::arm(&robot)
        .notes
        .iter()
        .for_each(|n| eprintln!("note: {n}"));
    let mut data = crate::kinematics::Data::new(&robot.chain);
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    for (index, s) in samples.iter().enumerate() {
        let r = crate::report::ClearanceReport::new(&robot, &scene, index, &s.q, &mut data);
        match a.json {
            true => write_json(&mut out, &r, false)?,
            false => writeln!(out, "{r}").map_err(super::output::stdout_error)?,
        }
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
