//! `redarm dyn`: per-sample inverse dynamics as JSON lines (tau, inertia, gravity_torque).

use std::path::Path;
use std::process::ExitCode;

use nalgebra::DMatrix;
use serde_json::json;

use super::output::{flush, print_json_line, rows};
use super::{CliError, load};
use crate::dynamics::{CrbaScratch, RneaScratch, gravity_torque, inertia_matrix, rnea};
use crate::spec::samples::read_samples;
use crate::spec::{Location, SpecError};

pub fn run(robot_path: &Path, tip: Option<&str>, at: &Path) -> Result<ExitCode, CliError> {
    let robot = load(robot_path, tip)?;
    let n = robot.dof();
    let samples = read_samples(at, n)?;
    let mut rs = RneaScratch::new(&robot.chain);
    let mut cs = CrbaScratch::new(&robot.chain);
    let mut h = DMatrix::zeros(n, n);
    let mut tau = vec![0.0; n];
    let mut g = vec![0.0; n];
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    for (index, s) in samples.iter().enumerate() {
        let (Some(v), Some(a)) = (&s.v, &s.a) else {
            return Err(SpecError::invalid(
                Location::start(at),
                format!("sample {index}: `redarm dyn` needs `v` and `a` besides `q`"),
            )
            .into());
        };
        rnea(&robot.chain, &robot.gravity, &s.q, v, a, &mut rs, &mut tau);
        inertia_matrix(&robot.chain, &s.q, &mut cs, &mut h);
        gravity_torque(&robot, &s.q, &mut rs, &mut g);
        let doc = json!({
            "index": index,
            "q": s.q,
            "v": v,
            "a": a,
            "tau": tau,
            "inertia": rows(&h),
            "gravity_torque": g,
        });
        print_json_line(&mut out, &doc)?;
    }
    flush(&mut out)?;
    Ok(ExitCode::SUCCESS)
}
