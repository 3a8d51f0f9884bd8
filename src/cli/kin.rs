//! `redarm kin`: per-sample kinematics as JSON lines, keys as in the reference data.

use std::path::PathBuf;
use std::process::ExitCode;

use serde_json::json;

use super::args::RobotArg;
use super::output::{flush, num, print_json_line, rows};
use super::{CliError, load};
use crate::kinematics::{Data, Measures, RANK_TOL, drift_acceleration, joint_frame};
use crate::spec::samples::read_samples;
use crate::task::{Goal, TaskScratch};

#[derive(Debug, clap::Args)]
pub struct KinArgs {
    #[command(flatten)]
    pub robot: RobotArg,
    /// JSON samples: an array of {q, v?} or an object with a `samples` array (rad, m,
    /// rad/s, m/s).
    #[arg(long, value_name = "SAMPLES.json")]
    pub at: PathBuf,
}

pub fn run(a: &KinArgs) -> Result<ExitCode, CliError> {
    let robot = load(&a.robot.robot, a.robot.tip.as_deref())?;
    let samples = read_samples(&a.at, robot.dof())?;
    let chain = &robot.chain;
    // The task's rows at whatever point the sample reaches: only the Jacobian is used.
    let goal = Goal::for_task(&robot, nalgebra::Vector3::zeros(), None);
    let mut s = TaskScratch::new(&robot, &goal);
    let mut task = nalgebra::DMatrix::zeros(goal.dim(), robot.dof());
    let mut m = Measures::empty();
    let mut drift_frames = Data::new(chain).frames;
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    for (index, sample) in samples.iter().enumerate() {
        s.linearise(&robot, &goal, &sample.q);
        let tool = s.data.tool;
        let frames: Vec<_> = s
            .data
            .frames
            .iter()
            .enumerate()
            .map(|(i, g)| json!(joint_frame(chain, i, g).to_rows()))
            .collect();
        goal.task_jacobian(&s.data.jac, 1.0, &mut task);
        s.measures(RANK_TOL, &mut m);
        let mut doc = json!({
            "index": index,
            "q": sample.q,
            "tool_pose": tool.to_rows(),
            "joint_frames": frames,
            "jacobian_world": rows(&s.data.jac),
            "task": {
                "type": robot.task.name(),
                "jacobian": rows(&task),
                "singular_values": m.singular_values,
                "sigma_min": m.sigma_min,
                "condition": num(m.condition),
                "manipulability": m.manipulability,
                "rank": m.rank,
            },
        });
        if let Some(v) = &sample.v {
            let drift = drift_acceleration(chain, &sample.q, v, &mut drift_frames);
            doc["v"] = json!(v);
            doc["drift_acceleration_world"] = json!(drift.as_slice());
        }
        print_json_line(&mut out, &doc)?;
    }
    flush(&mut out)?;
    Ok(ExitCode::SUCCESS)
}
