//! What a user is shown of a self-motion set: one solution per component (the
//! best-conditioned point of a traced curve, the IK solution that began a sampled
//! component), and per component its sigma_min range, clearance range and free fraction.

use super::{SearchReport, SelfMotion, TracePoint};
use crate::collision::{self, Scene};
use crate::ik::Solver;
use crate::kinematics::Data;
use crate::model::Robot;

/// Below this sigma_min (unit-free) a solution counts as singular: the arm is within
/// about 1e-3 rad of a singular configuration.
pub const SINGULAR: f64 = 1e-3;

/// One configuration per component: an isolated posture; the best-conditioned point of
/// a traced curve; the start of a sampled component's walk (its IK solution).
pub fn solutions(sm: &SelfMotion) -> Vec<&TracePoint> {
    match sm {
        SelfMotion::Isolated(p) => p.iter().collect(),
        SelfMotion::Curves(c) => c
            .iter()
            .map(|c| {
                c.points
                    .iter()
                    .max_by(|x, y| x.sigma_min.total_cmp(&y.sigma_min))
                    .expect("a traced curve has points")
            })
            .collect(),
        SelfMotion::Sampled { walks, .. } => walks.iter().filter_map(|w| w.first()).collect(),
    }
}

/// Why a target has no solution to show.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum TargetError {
    #[error(
        "target {target} is unreachable: no configuration within the joint limits reaches it ({why})"
    )]
    Unreachable { target: String, why: String },
    #[error(
        "target {target} is singular: every solution found has sigma_min below {SINGULAR:e} (the arm is stretched or folded there)"
    )]
    Singular { target: String },
}

/// The solutions of a search at `target` (a position, for messages), refused when there
/// is none or when every one is singular.
pub fn checked_solutions<'a>(
    sm: &'a SelfMotion,
    report: &SearchReport,
    target: &nalgebra::Vector3<f64>,
) -> Result<Vec<&'a TracePoint>, TargetError> {
    let target = format!(
        "({})",
        target
            .iter()
            .map(|v| format!("{v}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    let reps = solutions(sm);
    if reps.is_empty() {
        return Err(TargetError::Unreachable {
            target,
            why: match report.solver {
                Solver::ClosedForm(_) | Solver::Sweep(_) | Solver::ArmAngle => {
                    format!("{}: none within the limits", report.solver.name())
                }
                Solver::MultiStart => format!("{} starts tried", report.starts),
            },
        });
    }
    if reps.iter().all(|p| p.sigma_min < SINGULAR) {
        return Err(TargetError::Singular { target });
    }
    Ok(reps)
}

/// A range of values along a component.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Span {
    pub min: f64,
    pub max: f64,
}

/// One component's figures over its points.
#[derive(Debug, Clone, PartialEq)]
pub struct ComponentFigures {
    pub points: usize,
    /// Unit-free.
    pub sigma_min: Span,
    /// m; None without obstacles.
    pub clearance: Option<Span>,
    /// The share of points with a clearance above the contact tolerance (free as the
    /// figures of merit count it).
    pub free_fraction: f64,
}

/// The figures of `points` in `scene` (clearance measured up to L).
pub fn figures(robot: &Robot, scene: &Scene, points: &[TracePoint]) -> ComponentFigures {
    let mut data = Data::new(&robot.chain);
    let clearances: Vec<collision::Clearance> = points
        .iter()
        .map(|p| {
            data.forward(&robot.chain, &p.q);
            collision::clearance(robot, scene, &data, robot.characteristic_length)
        })
        .collect();
    let free = clearances.iter().filter(|c| c.is_free()).count();
    let clear = clearances.iter().map(|c| c.value);
    ComponentFigures {
        points: points.len(),
        sigma_min: Span {
            min: points
                .iter()
                .map(|p| p.sigma_min)
                .fold(f64::INFINITY, f64::min),
            max: points.iter().map(|p| p.sigma_min).fold(0.0, f64::max),
        },
        clearance: collision::checks_anything(robot, scene).then(|| Span {
            min: clear.clone().fold(f64::INFINITY, f64::min),
            max: clear.fold(f64::NEG_INFINITY, f64::max),
        }),
        free_fraction: free as f64 / points.len().max(1) as f64,
    }
}
