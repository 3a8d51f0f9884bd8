//! `redarm plan DESIGN --path FILE --bvp initial|natural|two-point|periodic`: the
//! velocity-optimal joint motions along a task path ([`crate::plan::solve`]), every
//! shooting solution with its cost, against the pseudo-inverse and a direct
//! transcription; SVG plots.

use std::process::ExitCode;

use super::args::{Numbers, numbers};
use super::track::{PathArgs, setup};
use super::{CliError, output};
use crate::plan::{Bvp, BvpKind, Formulation, PlanOptions};
use crate::report::PlanReport;

#[derive(Debug, clap::Args)]
pub struct PlanArgs {
    #[command(flatten)]
    pub path: PathArgs,
    /// initial | natural | two-point | periodic: the boundary value problem.
    #[arg(long, value_name = "BVP", value_parser = super::args::parsed::<BvpKind>)]
    pub bvp: BvpKind,
    /// two-point: the end configuration q1,q2,... (rad, m); default where pinv ends.
    #[arg(long, allow_hyphen_values = true, value_name = "Q", value_parser = numbers)]
    pub end: Option<Numbers>,
    /// initial: the initial null-space velocity (rad/s, r values).
    #[arg(long, allow_hyphen_values = true, default_value = "0", value_name = "A", value_parser = numbers)]
    pub alpha0: Numbers,
    /// direct | nullspace-velocity | reduced: the form of the optimality condition.
    #[arg(long, default_value = "direct", value_name = "F", value_parser = super::args::parsed::<Formulation>)]
    pub formulation: Formulation,
    /// Shooting samples per self-motion component (or over alpha0).
    #[arg(long, default_value_t = 32, value_name = "N")]
    pub scan: usize,
    /// Nodes of the direct transcription that checks the optimum (0: skip it).
    #[arg(long, default_value_t = 80, value_name = "N")]
    pub nodes: usize,
    /// Relative tolerance of the integrator.
    #[arg(long, default_value_t = 1e-10, value_name = "TOL", value_parser = super::args::within("(0, 0.01)", |v| v > 0.0 && v < 0.01))]
    pub rtol: f64,
}

fn options(a: &PlanArgs) -> PlanOptions {
    let bvp = Bvp::of(a.bvp, &a.alpha0.0, a.end.as_ref().map(|e| e.0.as_slice()));
    PlanOptions {
        bvp,
        formulation: a.formulation,
        scan: a.scan.clamp(4, 100_000),
        transcription_nodes: a.nodes.min(100_000),
        rtol: a.rtol,
        ..PlanOptions::default()
    }
}

pub fn run(a: &PlanArgs) -> Result<ExitCode, CliError> {
    let (robot, path, q0, scene) = setup(&a.path)?;
    let opts = options(a);
    let started = std::time::Instant::now();
    let p = crate::plan::solve(&robot, &path, &q0, &opts)
        .map_err(|e| CliError::Usage(e.to_string()))?;
    let (n, secs) = (p.evaluations, started.elapsed().as_secs_f64());
    eprintln!("plan: {n} initial value problems in {secs:.3} s");
    let r = PlanReport::new(&robot, &path.name, &p, opts.formulation)
        .with_clearance(&robot, &scene, &p);
    if let Some(file) = &a.path.html {
        let view = crate::report::motion3d::of_plan(&robot, &scene, &path, &p);
        let best = p.solutions.first();
        let figures = [
            (
                "least cost (integral of |qdot|^2 dt)",
                best.map_or(f64::NAN, |s| s.cost),
                "rad^2/s",
            ),
            ("pseudo-inverse cost", p.pinv_cost, "rad^2/s"),
            ("solutions", p.solutions.len() as f64, "1"),
        ];
        let title = format!("{} along {} ({})", robot.name, path.name, p.bvp);
        let subtitle = if best.is_some() {
            "plan: the least-cost solution"
        } else {
            "plan: no solution; the pseudo-inverse's motion"
        };
        output::write_motion_page(file, &title, subtitle, &view, &figures)?;
    }
    output::emit(&r, a.path.json, a.path.svg.as_deref(), || {
        crate::report::motion::plan_plots(&robot, &scene, &path.name, &p)
    })?;
    Ok(output::status(!p.solutions.is_empty()))
}
