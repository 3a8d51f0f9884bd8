//! `redarm kin`: per-sample kinematics as JSON lines, keys as in the reference data.

use std::path::Path;
use std::process::ExitCode;

use serde_json::json;

use super::output::{flush, num, print_json_line, rows};
use super::{CliError, load};
use crate::kinematics::measures::{RANK_TOL, measures_into, select_task_rows};
use crate::kinematics::{KinScratch, Measures, drift_acceleration, jacobian, joint_frame};
use crate::spec::samples::read_samples;

pub fn run(robot_path: &Path, tip: Option<&str>, at: &Path) -> Result<ExitCode, CliError> {
    let robot = load(robot_path, tip)?;
    let samples = read_samples(at, robot.dof())?;
    let chain = &robot.chain;
    let mut s = KinScratch::new(&robot);
    let mut m = Measures::empty();
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    for (index, sample) in samples.iter().enumerate() {
        let tool = jacobian(chain, &sample.q, &mut s.frames, &mut s.jac);
        let frames: Vec<_> = s
            .frames
            .iter()
            .enumerate()
            .map(|(i, g)| json!(joint_frame(chain, i, g).to_rows()))
            .collect();
        select_task_rows(&robot, &mut s);
        measures_into(&mut s, RANK_TOL, &mut m);
        let mut doc = json!({
            "index": index,
            "q": sample.q,
            "tool_pose": tool.to_rows(),
            "joint_frames": frames,
            "jacobian_world": rows(&s.jac),
            "task": {
                "type": robot.task.name(),
                "jacobian": rows(&s.task),
                "singular_values": m.singular_values,
                "sigma_min": m.sigma_min,
                "condition": num(m.condition),
                "manipulability": m.manipulability,
                "rank": m.rank,
            },
        });
        if let Some(v) = &sample.v {
            let drift = drift_acceleration(chain, &sample.q, v, &mut s.frames);
            doc["v"] = json!(v);
            doc["drift_acceleration_world"] = json!(drift.as_slice());
        }
        print_json_line(&mut out, &doc)?;
    }
    flush(&mut out)?;
    Ok(ExitCode::SUCCESS)
}
