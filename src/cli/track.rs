//! `redarm track DESIGN --path FILE --method M`: a task path followed by a local
//! redundancy resolution, cycle after cycle ([`crate::resolve::track`]); SVG plots of
//! the motion.

use std::path::PathBuf;
use std::process::ExitCode;

use super::args::{DesignArg, numbers};
use super::{CliError, load, output};
use crate::collision::Scene;
use crate::dynamics::Integrator;
use crate::kinematics::tool_pose;
use crate::model::Robot;
use crate::report::TrackReport;
use crate::resolve::track::{TrackOptions, TrackStatus, track};
use crate::resolve::{Constraint, Method, Objectives, Options, Weights};
use crate::spec::SpecError;
use crate::spec::path::PathDesc;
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
    #[arg(long, allow_hyphen_values = true, value_name = "Q")]
    pub start: Option<String>,
    /// Scene files (YAML): clearance along the motion, and the obstacles the methods
    /// avoid.
    #[arg(long = "obstacles", num_args = 1.., value_name = "SCENE")]
    pub obstacles: Vec<PathBuf>,
    /// Print one JSON document instead of a summary.
    #[arg(long)]
    pub json: bool,
    /// Directory for the SVG plots.
    #[arg(long, value_name = "DIR")]
    pub svg: Option<PathBuf>,
}

#[derive(Debug, clap::Args)]
pub struct TrackArgs {
    #[command(flatten)]
    pub path: PathArgs,
    /// pinv | dls | nullspace | wpinv | extended-jacobian | qp.
    #[arg(long, value_name = "M")]
    pub method: String,
    /// Cycles of the (closed) path, instead of the path's count.
    #[arg(long, value_name = "K")]
    pub cycles: Option<usize>,
    /// Feedback gain on the task error, 1/s.
    #[arg(long, default_value_t = 10.0, value_name = "K")]
    pub gain: f64,
    /// Singular values of the unit-free task Jacobian below this count as zero.
    #[arg(long, default_value_t = 1e-6, value_name = "TOL")]
    pub rank_tol: f64,
    /// dls: damping starts below this sigma_min (unit-free).
    #[arg(long, default_value_t = 0.05, value_name = "EPS")]
    pub dls_threshold: f64,
    /// dls: the largest damping (unit-free).
    #[arg(long, default_value_t = 0.05, value_name = "LAMBDA")]
    pub dls_lambda: f64,
    /// nullspace: objective weights, e.g. joint-limits=1,manipulability=2,clearance=1.
    #[arg(long, default_value = "joint-limits=1", value_name = "LIST")]
    pub objectives: String,
    /// nullspace: gain of the projected gradient, 1/s.
    #[arg(long, default_value_t = 1.0, value_name = "K")]
    pub nullspace_gain: f64,
    /// wpinv and qp: joint weights w1,w2,... or `inertia` (minimum kinetic energy).
    #[arg(long, value_name = "W")]
    pub weights: Option<String>,
    /// extended-jacobian: H = 1/2 sum w_i q_i^2, as w1,w2,... (default all 1).
    #[arg(long, value_name = "W")]
    pub objective_weights: Option<String>,
    /// extended-jacobian: a linear constraint a1,...,an:b (a . q = b) instead of H.
    #[arg(long, allow_hyphen_values = true, value_name = "A:B")]
    pub constraint: Option<String>,
    /// extended-jacobian: gain driving the constraint back to zero, 1/s.
    #[arg(long, default_value_t = 10.0, value_name = "K")]
    pub constraint_gain: f64,
    /// qp: control step dt (s): position limits become velocity bounds over it, and the
    /// motion is integrated by explicit Euler steps of it.
    #[arg(long, default_value_t = 1e-3, value_name = "DT")]
    pub control_step: f64,
    /// Integrator: dp5 (adaptive, default; qp: euler), rk4 or euler.
    #[arg(long, value_name = "NAME")]
    pub integrator: Option<String>,
    /// Step of rk4 or euler, s (default: the control step).
    #[arg(long, value_name = "H")]
    pub step: Option<f64>,
    /// Relative tolerance of dp5.
    #[arg(long, default_value_t = 1e-10, value_name = "TOL")]
    pub rtol: f64,
}

/// The robot, the path from the start configuration, that configuration, and the scene.
pub(super) fn setup(a: &PathArgs) -> Result<(Robot, TaskPath, Vec<f64>, Scene), CliError> {
    let robot = load(&a.design.design, a.design.tip.as_deref())?;
    let desc = PathDesc::read(&a.path)?;
    let q0 = match (&a.start, &desc.start) {
        (Some(s), _) => numbers("--start", s)?,
        (None, Some(q)) => q.clone(),
        (None, None) => robot.home.clone(),
    };
    if q0.len() != robot.dof() {
        let msg = format!(
            "the start configuration has {} values, the arm has {} joints",
            q0.len(),
            robot.dof()
        );
        return Err(match &a.start {
            Some(_) => CliError::Usage(format!("--start: {msg}")),
            None => SpecError::invalid(desc.start_location.clone(), msg).into(),
        });
    }
    let path = desc.task_path(&robot, &tool_pose(&robot.chain, &q0))?;
    let (_, scene) = super::eval::scene(&robot, &a.obstacles)?;
    Ok((robot, path, q0, scene))
}

/// `v`, when it is finite and > 0.
pub(super) fn positive(v: f64, flag: &str) -> Result<f64, CliError> {
    if v > 0.0 && v.is_finite() {
        Ok(v)
    } else {
        Err(CliError::Usage(format!(
            "{flag} {v}: expected a number > 0"
        )))
    }
}

fn objectives(text: &str) -> Result<Objectives, CliError> {
    let mut o = Objectives {
        joint_limits: 0.0,
        ..Objectives::default()
    };
    for item in text.split(',').filter(|s| !s.trim().is_empty()) {
        let (k, v) = item.split_once('=').ok_or_else(|| {
            CliError::Usage(format!("--objectives {text}: expected NAME=WEIGHT items"))
        })?;
        let v = numbers(&format!("--objectives {item}:"), v)?[0];
        match k.trim() {
            "joint-limits" => o.joint_limits = v,
            "manipulability" => o.manipulability = v,
            "clearance" => o.clearance = v,
            other => {
                return Err(CliError::Usage(format!(
                    "--objectives: unknown objective `{other}`: expected joint-limits, manipulability or clearance"
                )));
            }
        }
    }
    Ok(o)
}

fn constraint(a: &TrackArgs, robot: &Robot) -> Result<Constraint, CliError> {
    Ok(match (&a.constraint, &a.objective_weights) {
        (Some(c), _) => {
            let (lhs, b) = c.split_once(':').ok_or_else(|| {
                CliError::Usage(format!("--constraint {c}: expected a1,...,an:b"))
            })?;
            Constraint::Linear {
                a: numbers("--constraint", lhs)?,
                b: numbers("--constraint", b)?[0],
            }
        }
        (None, Some(w)) => Constraint::Optimal {
            weights: numbers("--objective-weights", w)?,
        },
        (None, None) => Constraint::Optimal {
            weights: vec![1.0; robot.dof()],
        },
    })
}

fn options(a: &TrackArgs, robot: &Robot) -> Result<TrackOptions, CliError> {
    let method = Method::parse(&a.method).ok_or_else(|| {
        CliError::Usage(format!(
            "--method {}: expected one of {}",
            a.method,
            Method::ALL.map(|m| m.name()).join(", ")
        ))
    })?;
    let step = positive(a.step.unwrap_or(a.control_step), "--step")?;
    let integrator = match a.integrator.as_deref() {
        None => None,
        Some("dp5") => Some(Integrator::DormandPrince {
            rtol: positive(a.rtol, "--rtol")?,
            atol: a.rtol * 1e-2,
        }),
        Some("rk4") => Some(Integrator::Rk4 { step }),
        Some("euler") => Some(Integrator::Euler { step }),
        Some(other) => {
            return Err(CliError::Usage(format!(
                "--integrator {other}: expected dp5, rk4 or euler"
            )));
        }
    };
    if !(a.gain >= 0.0 && a.gain.is_finite()) {
        return Err(CliError::Usage(format!(
            "--gain {}: expected a number >= 0",
            a.gain
        )));
    }
    Ok(TrackOptions {
        resolve: Options {
            method,
            rank_tol: positive(a.rank_tol, "--rank-tol")?,
            dls_threshold: positive(a.dls_threshold, "--dls-threshold")?,
            dls_lambda: positive(a.dls_lambda, "--dls-lambda")?,
            objectives: objectives(&a.objectives)?,
            nullspace_gain: a.nullspace_gain,
            weights: match a.weights.as_deref() {
                None => Weights::Uniform,
                Some("inertia") => Weights::Inertia,
                Some(w) => Weights::Joints(numbers("--weights", w)?),
            },
            constraint: constraint(a, robot)?,
            constraint_gain: a.constraint_gain,
            ..Options::default()
        },
        gain: a.gain,
        integrator,
        rtol: positive(a.rtol, "--rtol")?,
        control_step: positive(a.control_step, "--control-step")?,
        cycles: a.cycles,
        ..TrackOptions::default()
    })
}

pub fn run(a: &TrackArgs) -> Result<ExitCode, CliError> {
    let (robot, path, q0, scene) = setup(&a.path)?;
    let opts = options(a, &robot)?;
    let step_flag = if a.step.is_some() || opts.integrator.is_some() {
        "--step"
    } else {
        "--control-step"
    };
    let scene_ref = (!scene.is_empty()).then_some(&scene);
    let result = track(&robot, &path, &q0, &opts, scene_ref).map_err(|e| match e {
        crate::resolve::track::TrackError::TooManySteps { step, .. } => {
            CliError::Usage(format!("{step_flag} {step}: {e}"))
        }
        other => CliError::Usage(other.to_string()),
    })?;
    let method = opts.resolve.method.name();
    let r = TrackReport::new(&robot, &path, method, &result);
    if a.path.json {
        output::print_json(&r)?;
    } else {
        summary(&r);
    }
    if let Some(dir) = &a.path.svg {
        let plots = crate::report::motion::track_plots(&robot, &scene, &path, &result, method)?;
        output::write_files(dir, &plots)?;
    }
    Ok(if result.status == TrackStatus::Ok {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

fn summary(r: &TrackReport) {
    let n = r.cycles.len();
    println!(
        "{} along {} by {}: {} after {n} cycle{}",
        r.design,
        r.path,
        r.method,
        r.status,
        if n == 1 { "" } else { "s" }
    );
    let d = &r.status_detail;
    match (d.status, d.t) {
        ("algorithmic_singularity", Some(t)) => println!(
            "  algorithmic singularity at t = {t:.4} s (scaled det {:.3e})",
            d.det.unwrap_or(f64::NAN)
        ),
        ("failed", Some(t)) => println!(
            "  failed at t = {t:.4} s: {}",
            d.message.as_deref().unwrap_or("")
        ),
        _ => {}
    }
    for (k, c) in r.cycles.iter().enumerate() {
        println!(
            "  cycle {}: drift {:.3e} (rad, m), cost {:.6} rad^2/s",
            k + 1,
            c.drift_norm,
            c.cost
        );
    }
    println!("  cost {:.6} rad^2/s", r.cost);
    println!(
        "  max tracking error {:.3e} m, {:.3e} rad",
        r.max_tracking_error.position, r.max_tracking_error.orientation
    );
    println!("  min sigma_min {:.4e} (unit-free)", r.min_sigma_min);
    if let Some(c) = r.min_clearance {
        println!("  min clearance {c:.4} m");
    }
    for v in &r.limit_violations {
        println!(
            "  limit violation: joint {} ({}) {} by {:.3e} at t = {:.4} s",
            v.joint, v.name, v.kind, v.amount, v.t
        );
    }
    let q: Vec<String> = r.q_final.iter().map(|v| format!("{v:.6}")).collect();
    println!("  q_final [{}] (rad, m)", q.join(", "));
}
