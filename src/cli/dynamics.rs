//! `redarm dyn`: per-sample inverse dynamics as JSON lines (tau, inertia, gravity_torque).

use std::path::PathBuf;
use std::process::ExitCode;

use nalgebra::DMatrix;
use serde_json::json;

use super::args::RobotArg;
use super::output::{flush, print_json_line, rows};
use super::{CliError, load};
use crate::dynamics::{CrbaScratch, RneaScratch, gravity_torque, inertia_matrix, rnea};
use crate::spec::samples::read_samples;
use crate::spec::{Location, SpecError};

#[derive(Debug, clap::Args)]
pub struct DynArgs {
    #[command(flatten)]
    pub robot: RobotArg,
    /// JSON samples with q, v and a (rad, m, rad/s, m/s, rad/s^2, m/s^2).
    #[arg(long, value_name = "SAMPLES.json")]
    pub at: PathBuf,
}

pub fn run(a: &DynArgs) -> Result<ExitCode, CliError> {
    let robot = load(&a.robot.robot, a.robot.tip.as_deref())?;
    let n = robot.dof();
    let samples = read_samples(&a.at, n)?;
    let mut rs = RneaScratch::new(&robot.chain);
    let mut cs = CrbaScratch::new(&robot.chain);
    let mut h = DMatrix::zeros(n, n);
    let mut tau = vec![0.0; n];
    let mut g = vec![0.0; n];
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    for (index, s) in samples.iter().enumerate() {
        let (Some(v), Some(a)) = (&s.v, &s.a) else {
            return Err(SpecError::invalid(
                Location::start(&a.at),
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
