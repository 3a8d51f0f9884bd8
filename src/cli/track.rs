//! `redarm track DESIGN --path FILE --method M`: a task path followed by a local
//! redundancy resolution, cycle after cycle, with its drift, cost, tracking error,
//! singularity approach, clearance and limit violations; SVG plots of the motion.

use std::path::PathBuf;
use std::process::ExitCode;

use serde_json::json;

use super::args::DesignArg;
use super::args::numbers;
use super::{CliError, load, output};
use crate::dynamics::Integrator;
use crate::kinematics::tool_pose;
use crate::model::Robot;
use crate::resolve::track::{TrackOptions, TrackResult, TrackStatus, track};
use crate::resolve::{Constraint, Method, Objectives, Options, Weights};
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

/// The robot, the path from the start configuration, and that configuration.
pub(super) fn setup(
    a: &PathArgs,
) -> Result<(Robot, TaskPath, Vec<f64>, crate::collision::Scene), CliError> {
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
            None => crate::spec::SpecError::invalid(desc.start_location.clone(), msg).into(),
        });
    }
    let path = TaskPath::new(&desc, &robot, &tool_pose(&robot.chain, &q0))?;
    let (_, scene) = super::eval::scene(&robot, &a.obstacles)?;
    Ok((robot, path, q0, scene))
}

fn options(a: &TrackArgs, robot: &Robot) -> Result<TrackOptions, CliError> {
    let method = Method::parse(&a.method).ok_or_else(|| {
        CliError::Usage(format!(
            "--method {}: expected one of {}",
            a.method,
            Method::ALL.map(|m| m.name()).join(", ")
        ))
    })?;
    let positive = |v: f64, flag: &str| {
        if v > 0.0 && v.is_finite() {
            Ok(v)
        } else {
            Err(CliError::Usage(format!(
                "{flag} {v}: expected a number > 0"
            )))
        }
    };
    let mut objectives = Objectives {
        joint_limits: 0.0,
        ..Objectives::default()
    };
    for item in a.objectives.split(',').filter(|s| !s.trim().is_empty()) {
        let (k, v) = item.split_once('=').ok_or_else(|| {
            CliError::Usage(format!(
                "--objectives {}: expected NAME=WEIGHT items",
                a.objectives
            ))
        })?;
        let v: f64 = v
            .trim()
            .parse()
            .ok()
            .filter(|v: &f64| v.is_finite())
            .ok_or_else(|| {
                CliError::Usage(format!(
                    "--objectives {item}: the weight is not a finite number"
                ))
            })?;
        match k.trim() {
            "joint-limits" => objectives.joint_limits = v,
            "manipulability" => objectives.manipulability = v,
            "clearance" => objectives.clearance = v,
            other => {
                return Err(CliError::Usage(format!(
                    "--objectives: unknown objective `{other}`: expected joint-limits, manipulability or clearance"
                )));
            }
        }
    }
    let weights = match a.weights.as_deref() {
        None => Weights::Uniform,
        Some("inertia") => Weights::Inertia,
        Some(w) => Weights::Joints(numbers("--weights", w)?),
    };
    let constraint = match (&a.constraint, &a.objective_weights) {
        (Some(c), _) => {
            let (lhs, b) = c.split_once(':').ok_or_else(|| {
                CliError::Usage(format!("--constraint {c}: expected a1,...,an:b"))
            })?;
            Constraint::Linear {
                a: numbers("--constraint", lhs)?,
                b: numbers("--constraint", b)?.first().copied().unwrap_or(0.0),
            }
        }
        (None, Some(w)) => Constraint::Optimal {
            weights: numbers("--objective-weights", w)?,
        },
        (None, None) => Constraint::Optimal {
            weights: vec![1.0; robot.dof()],
        },
    };
    let step = match a.step {
        Some(h) => positive(h, "--step")?,
        None => positive(a.control_step, "--control-step")?,
    };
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
    let integrator = integrator.or(match method {
        Method::Qp => None,
        _ => Some(Integrator::DormandPrince {
            rtol: positive(a.rtol, "--rtol")?,
            atol: a.rtol * 1e-2,
        }),
    });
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
            objectives,
            nullspace_gain: a.nullspace_gain,
            weights,
            constraint,
            constraint_gain: a.constraint_gain,
            ..Options::default()
        },
        gain: a.gain,
        integrator,
        control_step: positive(a.control_step, "--control-step")?,
        cycles: a.cycles,
        ..TrackOptions::default()
    })
}

/// The JSON document of a tracking run.
pub(super) fn document(
    robot: &Robot,
    path: &TaskPath,
    method: &str,
    r: &TrackResult,
) -> serde_json::Value {
    let status = match &r.status {
        TrackStatus::Ok => json!({"status": "ok"}),
        TrackStatus::AlgorithmicSingularity { t, det } => {
            json!({"status": "algorithmic_singularity", "t": t, "det": det})
        }
        TrackStatus::Failed { t, message } => {
            json!({"status": "failed", "t": t, "message": message})
        }
    };
    // Figures that do not apply (clearance without obstacles, slack without the QP, the
    // determinant without the extended Jacobian) are left out rather than written as null.
    let mut doc = json!({
        "design": robot.name,
        "path": path.name,
        "method": method,
        "status": r.status.name(),
        "status_detail": status,
        "q_start": r.q_start,
        "q_final": r.q_final,
        "cycles": r.cycles.iter().map(|c| json!({"drift": c.drift, "drift_norm": c.drift_norm, "cost": c.cost})).collect::<Vec<_>>(),
        "cost": r.cost,
        "cost_unit": "rad^2/s",
        "max_tracking_error": {"position": r.max_position_error, "position_unit": "m", "orientation": r.max_orientation_error, "orientation_unit": "rad"},
        "min_sigma_min": r.min_sigma_min,
        "min_clearance": r.min_clearance,
        "limit_violations": r.violations.iter().map(|v| json!({
            "joint": v.joint + 1,
            "name": robot.chain.joints()[v.joint].name,
            "kind": match v.kind { crate::resolve::track::LimitKind::Position => "position", crate::resolve::track::LimitKind::Velocity => "velocity" },
            "t": v.t,
            "amount": v.amount,
        })).collect::<Vec<_>>(),
        "max_slack": r.max_slack,
        "min_det": r.min_det,
        "evaluations": r.evaluations,
        "trajectory": {
            "t": r.samples.iter().map(|s| s.t).collect::<Vec<_>>(),
            "q": r.samples.iter().map(|s| s.q.clone()).collect::<Vec<_>>(),
            "qdot": r.samples.iter().map(|s| s.qdot.clone()).collect::<Vec<_>>(),
            "position_error": r.samples.iter().map(|s| s.position_error).collect::<Vec<_>>(),
            "sigma_min": r.samples.iter().map(|s| s.sigma_min).collect::<Vec<_>>(),
        },
    });
    if let Some(o) = doc.as_object_mut() {
        o.retain(|k, v| {
            !(v.is_null() && matches!(k.as_str(), "min_clearance" | "min_det" | "max_slack"))
        });
    }
    doc
}

pub fn run(a: &TrackArgs) -> Result<ExitCode, CliError> {
    let (robot, path, q0, scene) = setup(&a.path)?;
    let opts = options(a, &robot)?;
    let cycles = opts.cycles.unwrap_or(path.cycles);
    match opts.integrator {
        Some(Integrator::Euler { step } | Integrator::Rk4 { step }) => {
            super::args::check_steps(path.duration, cycles, step, "--step")?
        }
        None if opts.resolve.method == crate::resolve::Method::Qp => {
            super::args::check_steps(path.duration, cycles, opts.control_step, "--control-step")?
        }
        _ => {}
    }
    let scene_ref = (!scene.is_empty()).then_some(&scene);
    let result =
        track(&robot, &path, &q0, &opts, scene_ref).map_err(|e| CliError::Usage(e.to_string()))?;
    let doc = document(&robot, &path, opts.resolve.method.name(), &result);
    if a.path.json {
        output::print_json(&doc)?;
    } else {
        println!(
            "{} along {} by {}: {} after {} cycle{}",
            robot.name,
            path.name,
            opts.resolve.method.name(),
            result.status.name(),
            result.cycles.len(),
            if result.cycles.len() == 1 { "" } else { "s" }
        );
        if let TrackStatus::AlgorithmicSingularity { t, det } = &result.status {
            println!("  algorithmic singularity at t = {t:.4} s (scaled det {det:.3e})");
        }
        if let TrackStatus::Failed { t, message } = &result.status {
            println!("  failed at t = {t:.4} s: {message}");
        }
        for (k, c) in result.cycles.iter().enumerate() {
            println!(
                "  cycle {}: drift {:.3e} (rad, m), cost {:.6} rad^2/s",
                k + 1,
                c.drift_norm,
                c.cost
            );
        }
        println!("  cost {:.6} rad^2/s", result.cost);
        println!(
            "  max tracking error {:.3e} m, {:.3e} rad",
            result.max_position_error, result.max_orientation_error
        );
        println!("  min sigma_min {:.4e} (unit-free)", result.min_sigma_min);
        if let Some(c) = result.min_clearance {
            println!("  min clearance {c:.4} m");
        }
        for v in &result.violations {
            println!(
                "  limit violation: joint {} ({}) {:?} by {:.3e} at t = {:.4} s",
                v.joint + 1,
                robot.chain.joints()[v.joint].name,
                v.kind,
                v.amount,
                v.t
            );
        }
        let q: Vec<String> = result.q_final.iter().map(|v| format!("{v:.6}")).collect();
        println!("  q_final [{}] (rad, m)", q.join(", "));
    }
    if let Some(dir) = &a.path.svg {
        for (name, svg) in plots(&robot, &scene, &path, &result, opts.resolve.method.name())? {
            let p = dir.join(name);
            output::write_atomic(&p, svg.as_bytes())?;
            eprintln!("wrote {}", p.display());
        }
    }
    Ok(if result.status == TrackStatus::Ok {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

/// Joint angles, the arm along the path, sigma_min, and drift per cycle.
fn plots(
    robot: &Robot,
    scene: &crate::collision::Scene,
    path: &TaskPath,
    r: &TrackResult,
    method: &str,
) -> Result<Vec<(String, String)>, CliError> {
    use crate::report::motion;
    let n = robot.dof();
    let joints: Vec<(String, Vec<(f64, f64)>)> = (0..n)
        .map(|i| {
            let unit = match robot.chain.joints()[i].kind {
                crate::model::JointKind::Revolute => "rad",
                crate::model::JointKind::Prismatic => "m",
            };
            (
                format!("{} ({unit})", robot.chain.joints()[i].name),
                r.samples.iter().map(|s| (s.t, s.q[i])).collect(),
            )
        })
        .collect();
    let title = format!("{} along {} by {method}", robot.name, path.name);
    let mut out = vec![(
        "joints.svg".to_string(),
        motion::lines(
            &format!("{title}: joint coordinates"),
            "t (s)",
            "q (rad or m)",
            &joints,
        )?,
    )];
    out.push((
        "sigma-min.svg".to_string(),
        motion::lines(
            &format!("{title}: sigma_min"),
            "t (s)",
            "sigma_min (unit-free)",
            &[(
                "sigma_min".to_string(),
                r.samples.iter().map(|s| (s.t, s.sigma_min)).collect(),
            )],
        )?,
    ));
    let tool: Vec<[f64; 3]> = r
        .samples
        .iter()
        .map(|s| tool_pose(&robot.chain, &s.q).pos.into())
        .collect();
    let k = r.samples.len();
    let snaps: Vec<Vec<f64>> = (0..=8)
        .map(|j| r.samples[(j * (k.max(1) - 1)) / 8].q.clone())
        .collect();
    out.push((
        "arm.svg".to_string(),
        motion::arm_along_path(
            robot,
            scene,
            &tool,
            &snaps,
            &format!("{title}: the arm along the path"),
        )?,
    ));
    if !r.cycles.is_empty() {
        let drift: Vec<(String, f64)> = r
            .cycles
            .iter()
            .enumerate()
            .map(|(i, c)| ((i + 1).to_string(), c.drift_norm))
            .collect();
        out.push((
            "drift.svg".to_string(),
            motion::bars(
                &format!("{title}: drift per cycle"),
                "cycle",
                "|q_end - q_start| (rad, m)",
                &drift,
            )?,
        ));
    }
    Ok(out)
}
