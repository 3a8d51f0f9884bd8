//! `redarm track DESIGN --path FILE --method M`: a task path followed by a local
//! redundancy resolution, cycle after cycle ([`crate::resolve::track`]); SVG plots of
//! the motion.

use std::path::PathBuf;
use std::process::ExitCode;

use super::args::{self, DesignArg, Numbers, numbers};
use super::{CliError, load, output};
use crate::collision::Scene;
use crate::dynamics::Integrator;
use crate::model::Robot;
use crate::report::TrackReport;
use crate::resolve::track::{TrackOptions, TrackStatus, track};
use crate::resolve::{Constraint, Method, Objectives, Options, Weights};
use crate::spec::path::{PathDesc, StartError};
use crate::task::path::TaskPath;

/// Options shared by the commands that follow a path (`track`, `plan`, `torque`).
#[derive(Debug, Clone, clap::Args)]
pub struct PathArgs {
    #[command(flatten)]
    pub design: DesignArg,
    /// Task path file (YAML, see designs/paths/).
    #[arg(long, value_name = "FILE")]
    pub path: PathBuf,
    /// Start configuration q1,q2,... (rad, m), instead of the path's.
    #[arg(long, allow_hyphen_values = true, value_name = "Q", value_parser = numbers)]
    pub start: Option<Numbers>,
    // Obstacles: the clearance along the motion, and what the methods avoid.
    #[command(flatten)]
    pub scenes: super::eval::SceneArgs,
    /// Print one JSON document instead of a summary.
    #[arg(long)]
    pub json: bool,
    /// Directory for the SVG plots.
    #[arg(long, value_name = "DIR")]
    pub svg: Option<PathBuf>,
    /// Write the motion as one self-contained HTML page that works offline: the arm
    /// moving in 3D (planar arms in their plane) with a time slider, the task path and
    /// the tool's path, and the diagnostics as plots linked to the slider.
    #[arg(long, value_name = "FILE")]
    pub html: Option<PathBuf>,
}

#[derive(Debug, clap::Args)]
pub struct TrackArgs {
    #[command(flatten)]
    pub path: PathArgs,
    /// pinv | dls | nullspace | wpinv | extended-jacobian | qp.
    #[arg(long, value_name = "M", value_parser = args::parsed::<Method>)]
    pub method: Method,
    /// Cycles of the (closed) path, instead of the path's count.
    #[arg(long, value_name = "K")]
    pub cycles: Option<usize>,
    /// Feedback gain on the task error, 1/s.
    #[arg(long, default_value_t = 10.0, value_name = "K", value_parser = args::within("[0, 1e6]", |v| (0.0..=1e6).contains(&v)))]
    pub gain: f64,
    /// Singular values of the unit-free task Jacobian below this count as zero.
    #[arg(long, default_value_t = 1e-6, value_name = "TOL", value_parser = args::positive)]
    pub rank_tol: f64,
    /// dls: damping starts below this sigma_min (unit-free).
    #[arg(long, default_value_t = 0.05, value_name = "EPS", value_parser = args::positive)]
    pub dls_threshold: f64,
    /// dls: the largest damping (unit-free).
    #[arg(long, default_value_t = 0.05, value_name = "LAMBDA", value_parser = args::positive)]
    pub dls_lambda: f64,
    /// nullspace: objective weights, e.g. joint-limits=1,manipulability=2,clearance=1.
    #[arg(long, default_value = "joint-limits=1", value_name = "LIST", value_parser = args::parsed::<Objectives>)]
    pub objectives: Objectives,
    /// nullspace: gain of the projected gradient, 1/s.
    #[arg(long, default_value_t = 1.0, value_name = "K")]
    pub nullspace_gain: f64,
    /// wpinv and qp: joint weights w1,w2,... or `inertia` (minimum kinetic energy).
    #[arg(long, value_name = "W", value_parser = args::parsed::<Weights>)]
    pub weights: Option<Weights>,
    /// extended-jacobian: H = 1/2 sum w_i q_i^2, as w1,w2,... (default all 1).
    #[arg(long, value_name = "W", value_parser = numbers)]
    pub objective_weights: Option<Numbers>,
    /// extended-jacobian: a linear constraint a1,...,an:b (a . q = b) instead of H.
    #[arg(long, allow_hyphen_values = true, value_name = "A:B", value_parser = args::parsed::<Constraint>)]
    pub constraint: Option<Constraint>,
    /// extended-jacobian: gain driving the constraint back to zero, 1/s.
    #[arg(long, default_value_t = 10.0, value_name = "K")]
    pub constraint_gain: f64,
    /// qp: control step dt (s): position limits become velocity bounds over it, and the
    /// motion is integrated by explicit Euler steps of it.
    #[arg(long, default_value_t = 1e-3, value_name = "DT", value_parser = args::positive)]
    pub control_step: f64,
    /// Integrator: dp5 (adaptive, default; qp: euler), rk4 or euler.
    #[arg(long, value_name = "NAME", value_parser = ["dp5", "rk4", "euler"])]
    pub integrator: Option<String>,
    /// Step of rk4 or euler, s (default: the control step).
    #[arg(long, value_name = "H", value_parser = args::positive)]
    pub step: Option<f64>,
    /// Relative tolerance of dp5.
    #[arg(long, default_value_t = 1e-10, value_name = "TOL", value_parser = args::positive)]
    pub rtol: f64,
}

/// The robot, the path from the start configuration, that configuration, and the scene.
pub(super) fn setup(a: &PathArgs) -> Result<(Robot, TaskPath, Vec<f64>, Scene), CliError> {
    let robot = load(&a.design.design, a.design.tip.as_deref())?;
    let given = a.start.clone().map(|s| s.0);
    let (path, q0) = PathDesc::load(&a.path, &robot, given).map_err(|e| match e {
        StartError::Given(m) => CliError::Usage(format!("--start: {m}")),
        StartError::File(e) => e.into(),
    })?;
    let scene = a.scenes.load(&robot)?;
    Ok((robot, path, q0, scene))
}

fn options(a: &TrackArgs, robot: &Robot) -> TrackOptions {
    let step = a.step.unwrap_or(a.control_step);
    let weights = a.objective_weights.as_ref().map(|w| w.0.as_slice());
    let constraint = Constraint::or_optimal(a.constraint.as_ref(), weights, robot.dof());
    TrackOptions {
        resolve: Options {
            method: a.method,
            rank_tol: a.rank_tol,
            dls_threshold: a.dls_threshold,
            dls_lambda: a.dls_lambda,
            objectives: a.objectives,
            nullspace_gain: a.nullspace_gain,
            weights: a.weights.clone().unwrap_or(Weights::Uniform),
            constraint,
            constraint_gain: a.constraint_gain,
            ..Options::default()
        },
        gain: a.gain,
        integrator: a
            .integrator
            .as_deref()
            .and_then(|n| Integrator::named(n, step, a.rtol)),
        rtol: a.rtol,
        control_step: a.control_step,
        cycles: a.cycles,
        ..TrackOptions::default()
    }
}

pub fn run(a: &TrackArgs) -> Result<ExitCode, CliError> {
    let (robot, path, q0, scene) = setup(&a.path)?;
    let opts = options(a, &robot);
    let step_flag = if a.step.is_some() || opts.integrator.is_some() {
        "--step"
    } else {
        "--control-step"
    };
    let scene_ref = crate::collision::checks_anything(&robot, &scene).then_some(&scene);
    let result = track(&robot, &path, &q0, &opts, scene_ref).map_err(|e| match e {
        crate::resolve::track::TrackError::TooManySteps { step, .. } => {
            CliError::Usage(format!("{step_flag} {step}: {e}"))
        }
        other => CliError::Usage(other.to_string()),
    })?;
    let method = opts.resolve.method.name();
    let r = TrackReport::new(&robot, &path, method, &result);
    if let Some(file) = &a.path.html {
        let view = crate::report::motion3d::of_track(&robot, &scene, &path, &result);
        let figures = [
            ("cost (integral of |qdot|^2 dt)", result.cost, "rad^2/s"),
            ("max position error", result.max_position_error, "m"),
            ("min sigma_min", result.min_sigma_min, "1"),
            (
                "min clearance",
                result.min_clearance.unwrap_or(f64::NAN),
                "m",
            ),
        ];
        let title = format!("{} along {} ({method})", robot.name, path.name);
        output::write_motion_page(
            file,
            &title,
            &format!(
                "track: {}, {} samples",
                result.status.name(),
                result.samples.len()
            ),
            &view,
            &figures,
        )?;
    }
    output::emit(&r, a.path.json, a.path.svg.as_deref(), || {
        crate::report::motion::track_plots(&robot, &scene, &path, &result, method)
    })?;
    Ok(output::status(result.status == TrackStatus::Ok))
}
