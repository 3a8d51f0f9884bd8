//! `redarm plan DESIGN --path FILE --bvp initial|natural|two-point|periodic`: the
//! velocity-optimal joint motions along a task path, every shooting solution with its
//! cost, against the pseudo-inverse and a direct transcription; SVG plots.

use std::process::ExitCode;

use serde_json::json;

use super::args::numbers;
use super::track::{PathArgs, setup};
use super::{CliError, output};
use crate::plan::shooting::plan;
use crate::plan::{Bvp, Formulation, Plan, PlanOptions};
use crate::resolve::track::{TrackOptions, track};
use crate::resolve::{Method, Options};

#[derive(Debug, clap::Args)]
pub struct PlanArgs {
    #[command(flatten)]
    pub path: PathArgs,
    /// initial | natural | two-point | periodic.
    #[arg(long, value_name = "BVP")]
    pub bvp: String,
    /// two-point: the end configuration q1,q2,... (rad, m); default where pinv ends.
    #[arg(long, allow_hyphen_values = true, value_name = "Q")]
    pub end: Option<String>,
    /// initial: the initial null-space velocity (rad/s, r values).
    #[arg(
        long,
        allow_hyphen_values = true,
        default_value = "0",
        value_name = "A"
    )]
    pub alpha0: String,
    /// direct | nullspace-velocity | reduced: the form of the optimality condition.
    #[arg(long, default_value = "direct", value_name = "F")]
    pub formulation: String,
    /// Shooting samples per self-motion component (or over alpha0).
    #[arg(long, default_value_t = 32, value_name = "N")]
    pub scan: usize,
    /// Nodes of the direct transcription that checks the optimum (0: skip it).
    #[arg(long, default_value_t = 80, value_name = "N")]
    pub nodes: usize,
    /// Relative tolerance of the integrator.
    #[arg(long, default_value_t = 1e-10, value_name = "TOL")]
    pub rtol: f64,
}

pub fn run(a: &PlanArgs) -> Result<ExitCode, CliError> {
    let (robot, path, q0, scene) = setup(&a.path)?;
    let formulation = match a.formulation.as_str() {
        "direct" => Formulation::Direct,
        "nullspace-velocity" => Formulation::NullspaceVelocity,
        "reduced" => Formulation::Reduced,
        other => {
            return Err(CliError::Usage(format!(
                "--formulation {other}: expected direct, nullspace-velocity or reduced"
            )));
        }
    };
    let bvp = match a.bvp.as_str() {
        "initial" => Bvp::Initial {
            alpha0: numbers("--alpha0", &a.alpha0)?,
        },
        "natural" => Bvp::Natural,
        "periodic" => Bvp::Periodic,
        "two-point" => {
            let end = match &a.end {
                Some(e) => numbers("--end", e)?,
                None => {
                    // Where the pseudo-inverse ends from the same start.
                    let opts = TrackOptions {
                        resolve: Options {
                            method: Method::Pinv,
                            ..Options::default()
                        },
                        cycles: Some(1),
                        ..TrackOptions::default()
                    };
                    track(&robot, &path, &q0, &opts, None)
                        .map_err(|e| CliError::Usage(e.to_string()))?
                        .q_final
                }
            };
            Bvp::TwoPoint { end }
        }
        other => {
            return Err(CliError::Usage(format!(
                "--bvp {other}: expected initial, natural, two-point or periodic"
            )));
        }
    };
    if !(a.rtol > 0.0 && a.rtol < 1e-2) {
        return Err(CliError::Usage(format!(
            "--rtol {}: expected a tolerance in (0, 0.01)",
            a.rtol
        )));
    }
    let opts = PlanOptions {
        bvp,
        formulation,
        scan: a.scan.clamp(4, 100_000),
        transcription_nodes: a.nodes.min(100_000),
        rtol: a.rtol,
        ..PlanOptions::default()
    };
    let started = std::time::Instant::now();
    let p = plan(&robot, &path, &q0, &opts).map_err(|e| CliError::Usage(e.to_string()))?;
    eprintln!(
        "plan: {} initial value problems in {:.3} s",
        p.evaluations,
        started.elapsed().as_secs_f64()
    );
    let doc = document(&robot, &path.name, &p, formulation);
    if a.path.json {
        output::print_json(&doc)?;
    } else {
        println!(
            "{} along {}: {} boundary value problem, {} solution{} ({} formulation)",
            robot.name,
            path.name,
            p.bvp,
            p.solutions.len(),
            if p.solutions.len() == 1 { "" } else { "s" },
            formulation.name()
        );
        for (k, s) in p.solutions.iter().enumerate() {
            let q: Vec<String> = s.q_start.iter().map(|v| format!("{v:.4}")).collect();
            println!(
                "  {}: cost {:.6} rad^2/s, start [{}] (rad, m), |qdot(T)| {:.3e} rad/s, tracking {:.1e} m",
                k + 1,
                s.cost,
                q.join(", "),
                s.qdot_end.iter().map(|x| x * x).sum::<f64>().sqrt(),
                s.max_position_error
            );
        }
        println!(
            "  pinv cost {:.6} rad^2/s{}",
            p.pinv_cost,
            if p.bvp == "periodic" {
                " per cycle (settled orbit)"
            } else {
                ""
            }
        );
        if let Some(c) = p.transcription_cost {
            println!("  direct transcription cost {c:.6} rad^2/s");
        }
    }
    if let Some(dir) = &a.path.svg {
        use crate::report::motion;
        let n = robot.dof();
        let title = format!("{} along {} ({})", robot.name, path.name, p.bvp);
        let mut files = Vec::new();
        if !p.landscape.is_empty() {
            let pts: Vec<(f64, f64)> = p
                .landscape
                .iter()
                .filter_map(|l| l.cost.map(|c| (l.parameter, c)))
                .collect();
            let res: Vec<(f64, f64)> = p
                .landscape
                .iter()
                .filter_map(|l| l.residual.map(|c| (l.parameter, c)))
                .collect();
            let xl = if p.bvp == "two-point" {
                "alpha0 (rad/s)"
            } else {
                "phi: arc length on the start's self-motion (rad, m)"
            };
            files.push((
                "landscape-cost.svg".to_string(),
                motion::lines(
                    &format!("{title}: cost over the shooting parameter"),
                    xl,
                    "cost (rad^2/s)",
                    &[("cost".into(), pts)],
                )?,
            ));
            files.push((
                "landscape-residual.svg".to_string(),
                motion::lines(
                    &format!("{title}: shooting residual"),
                    xl,
                    "residual (rad/s or rad)",
                    &[("residual".into(), res)],
                )?,
            ));
        }
        for i in 0..n {
            let mut series = vec![(
                "pinv".to_string(),
                p.pinv
                    .t
                    .iter()
                    .zip(&p.pinv.q)
                    .map(|(t, q)| (*t, q[i]))
                    .collect::<Vec<_>>(),
            )];
            for (k, s) in p.solutions.iter().enumerate().take(7) {
                series.push((
                    format!("solution {} (cost {:.3})", k + 1, s.cost),
                    s.motion
                        .t
                        .iter()
                        .zip(&s.motion.q)
                        .map(|(t, q)| (*t, q[i]))
                        .collect(),
                ));
            }
            files.push((
                format!("joint-{}.svg", i + 1),
                motion::lines(
                    &format!("{title}: {}", robot.chain.joints()[i].name),
                    "t (s)",
                    "q (rad or m)",
                    &series,
                )?,
            ));
        }
        if let Some(best) = p.solutions.first() {
            let tool: Vec<[f64; 3]> = best
                .motion
                .q
                .iter()
                .map(|q| crate::kinematics::tool_pose(&robot.chain, q).pos.into())
                .collect();
            let k = best.motion.q.len();
            let snaps: Vec<Vec<f64>> = (0..=8)
                .map(|j| best.motion.q[(j * (k.max(1) - 1)) / 8].clone())
                .collect();
            files.push((
                "arm.svg".to_string(),
                motion::arm_along_path(
                    &robot,
                    &scene,
                    &tool,
                    &snaps,
                    &format!("{title}: least-cost solution"),
                )?,
            ));
        }
        for (name, svg) in files {
            let path = dir.join(name);
            output::write_atomic(&path, svg.as_bytes())?;
            eprintln!("wrote {}", path.display());
        }
    }
    Ok(if p.solutions.is_empty() {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    })
}

fn document(
    robot: &crate::model::Robot,
    path: &str,
    p: &Plan,
    form: Formulation,
) -> serde_json::Value {
    json!({
        "design": robot.name,
        "path": path,
        "bvp": p.bvp,
        "formulation": form.name(),
        "cost_unit": "rad^2/s",
        "solutions": p.solutions.iter().map(|s| json!({
            "cost": s.cost,
            "q_start": s.q_start,
            "qdot_start": s.qdot_start,
            "q_end": s.q_end,
            "qdot_end": s.qdot_end,
            "alpha0": s.alpha0,
            "phi": s.phi,
            "component": s.component,
            "residual": s.residual,
            "max_tracking_error": {"position": s.max_position_error, "orientation": s.max_orientation_error},
        })).collect::<Vec<_>>(),
        "pinv_cost": p.pinv_cost,
        "transcription_cost": p.transcription_cost,
        "transcription_cost_from_pinv": p.transcription_cost_from_pinv,
        "evaluations": p.evaluations,
        "landscape": p.landscape.iter().map(|l| json!({"component": l.component, "parameter": l.parameter, "alpha0": l.alpha0, "cost": l.cost, "residual": l.residual})).collect::<Vec<_>>(),
    })
}
