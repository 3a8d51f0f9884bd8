//! The driver of every boundary value problem: the pseudo-inverse from the same start,
//! the shooting of [`super::shooting`] for the problem asked, and the direct
//! transcription ([`super::transcription`]) that checks the least-cost solution.

use super::ode::{Formulation, PlanOde, pinv_motion};
use super::shooting::{self, Shooter};
use super::transcription;
use super::{Bvp, End, Plan, PlanError, PlanOptions, Solution};
use crate::dynamics::integrate::Integrator;
use crate::model::Robot;
use crate::resolve::track::{TrackOptions, track};
use crate::resolve::{Method, Options};
use crate::task::path::TaskPath;

/// Where the pseudo-inverse ends from `q_start` after one cycle (the default end of a
/// two-point problem).
fn pinv_end(robot: &Robot, path: &TaskPath, q_start: &[f64]) -> Result<Vec<f64>, PlanError> {
    let opts = TrackOptions {
        resolve: Options {
            method: Method::Pinv,
            ..Options::default()
        },
        cycles: Some(1),
        ..TrackOptions::default()
    };
    track(robot, path, q_start, &opts, None)
        .map(|r| r.q_final)
        .map_err(|e| PlanError::Options(e.to_string()))
}

/// Solve the boundary value problem of `opts` along `path` from `q_start`.
///
/// ```
/// use redarm::kinematics::tool_pose;
/// use redarm::model::RobotBuilder;
/// use redarm::plan::{Bvp, PlanOptions, solve};
/// use redarm::task::path::{Law, PathDef, TaskPath};
///
/// // The natural problem (both ends free on their self-motions) beats the pseudo-inverse.
/// let robot = RobotBuilder::planar(&[1.0, 1.0, 1.0])
///     .home(&[0.0, std::f64::consts::FRAC_PI_2, -std::f64::consts::FRAC_PI_2])
///     .build()?;
/// let def = PathDef::new("line", Law::Quintic, 1.0).line(&[0.5, 2.0]);
/// let path = TaskPath::new(&def, &robot, &tool_pose(&robot.chain, &robot.home))?;
/// let opts = PlanOptions { bvp: Bvp::Natural, scan: 8, transcription_nodes: 0, ..PlanOptions::default() };
/// let plan = solve(&robot, &path, &robot.home, &opts)?;
/// assert!(plan.solutions[0].cost < plan.pinv_cost);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn solve(
    robot: &Robot,
    path: &TaskPath,
    q_start: &[f64],
    opts: &PlanOptions,
) -> Result<Plan, PlanError> {
    let mut k = PlanOde::new(robot, path)?;
    k.integrator = Integrator::DormandPrince {
        rtol: opts.rtol,
        atol: opts.rtol * 1e-2,
    };
    let r = k.r();
    if opts.formulation == Formulation::Reduced && r != 1 {
        return Err(PlanError::NotRedundantByOne(r as isize));
    }
    let periodic = matches!(opts.bvp, Bvp::Periodic);
    if periodic && !path.closed {
        return Err(PlanError::OpenPath);
    }
    // The pseudo-inverse from the same start (periodic: the orbit its loops settle into,
    // found at the scan's tolerance and then run once at the full one).
    let (pinv, pinv_costs) = if periodic {
        let fine = k.integrator;
        k.integrator = Integrator::DormandPrince {
            rtol: opts.rtol.max(1e-7),
            atol: opts.rtol.max(1e-7) * 1e-2,
        };
        let (settling, _) = pinv_motion(&mut k, q_start, 1000, 1e-8)?;
        k.integrator = fine;
        pinv_motion(&mut k, &settling.q_end, 1, 0.0)?
    } else {
        pinv_motion(&mut k, q_start, 1, 0.0)?
    };
    let pinv_cost = *pinv_costs.last().expect("one cycle");
    let speed = pinv
        .qdot
        .iter()
        .flatten()
        .map(|x| x.abs())
        .fold(0.0, f64::max);
    let range = opts
        .alpha_range
        .unwrap_or(std::f64::consts::TAU / path.duration + 2.0 * speed);
    let fine = k.integrator;
    let mut sh = Shooter {
        k: &mut k,
        form: opts.formulation,
        evaluations: 0,
        coarse: Integrator::DormandPrince {
            rtol: opts.rtol.max(1e-5),
            atol: opts.rtol.max(1e-5) * 1e-2,
        },
        fine,
    };
    let mut solutions: Vec<Solution> = Vec::new();
    let mut landscape = Vec::new();
    let bvp = match &opts.bvp {
        Bvp::TwoPoint {
            end: End::WherePinvEnds,
        } => Bvp::TwoPoint {
            end: End::At(pinv_end(robot, path, q_start)?),
        },
        other => other.clone(),
    };
    match &bvp {
        Bvp::Initial { alpha0 } => {
            if alpha0.len() != r {
                return Err(PlanError::Options(format!(
                    "expected {r} initial null-space velocities, found {}",
                    alpha0.len()
                )));
            }
            if let Some(s) = sh.solution(q_start, alpha0, None, None, 0.0) {
                solutions.push(s);
            }
        }
        Bvp::Natural | Bvp::Periodic => shooting::over_postures(
            robot,
            path,
            &mut sh,
            q_start,
            opts.scan,
            range,
            periodic,
            &mut solutions,
            &mut landscape,
        )?,
        Bvp::TwoPoint { end } => {
            let end = end.configuration().expect("the end is resolved");
            shooting::over_alpha(
                robot,
                path,
                &mut sh,
                q_start,
                end,
                opts.scan,
                range,
                &mut solutions,
                &mut landscape,
            )?
        }
    }

    solutions.sort_by(|a, b| a.cost.total_cmp(&b.cost));
    let evaluations = sh.evaluations;
    let (transcription_cost, transcription_cost_from_pinv) = if opts.transcription_nodes > 0
        && r == 1
    {
        // From the pseudo-inverse alone (independent of the shooting), and from the
        // least-cost shooting solution.
        let reference = &pinv;
        let from_pinv =
            transcription::solve(&mut k, &bvp, reference, q_start, opts.transcription_nodes).ok();
        let from_best = solutions.first().and_then(|s| {
            transcription::solve(
                &mut k,
                &bvp,
                &s.motion,
                &s.q_start,
                opts.transcription_nodes,
            )
            .ok()
        });
        let best = match (from_pinv, from_best) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        };
        (best, from_pinv)
    } else {
        (None, None)
    };
    Ok(Plan {
        bvp: opts.bvp.name().to_string(),
        solutions,
        pinv_cost,
        pinv,
        transcription_cost,
        transcription_cost_from_pinv,
        landscape,
        evaluations,
    })
}
