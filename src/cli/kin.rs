//! `redarm kin`, `redarm dyn` and `redarm clearance`: per-sample kinematics, dynamics
//! and clearances as JSON lines (keys as in the reference data), clearances also as text.

use std::path::PathBuf;
use std::process::ExitCode;

use super::args::RobotArg;
use super::output::{json_lines, text_lines};
use super::{CliError, load};
use crate::report::{ClearanceReport, PerSample};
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
    let each = samples.iter().enumerate();
    json_lines(each.map(|(i, s)| k.kin(i, &s.q, s.v.as_deref())))
}

pub fn dynamics(a: &SamplesArgs) -> Result<ExitCode, CliError> {
    let robot = load(&a.robot.robot, a.robot.tip.as_deref())?;
    let samples = read_motion_samples(&a.at, robot.dof())?;
    let mut k = PerSample::new(&robot);
    let each = samples.iter().enumerate();
    json_lines(each.map(|(i, s)| k.dynamics(i, &s.q, &s.v, &s.a)))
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
    (crate::collision::arm(&robot).notes.iter()).for_each(|n| eprintln!("note: {n}"));
    let mut data = crate::kinematics::Data::new(&robot.chain);
    let each = samples.iter().enumerate();
    let reports = each.map(|(i, s)| ClearanceReport::new(&robot, &scene, i, &s.q, &mut data));
    match a.json {
        true => json_lines(reports),
        false => text_lines(reports),
    }
}
