//! `track`: a task path followed by a local redundancy resolution. Joint values rad
//! (revolute) and m (prismatic), rates rad/s and m/s, times s; the cost is the integral
//! of |qdot|^2 dt (rad^2/s).

use serde::Serialize;

use crate::model::Robot;
use crate::resolve::track::{LimitKind, TrackResult, TrackStatus};
use crate::task::path::TaskPath;

/// How the run ended, with where.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StatusDetail {
    /// `ok`, `algorithmic_singularity` or `failed`.
    pub status: &'static str,
    /// When it ended early, s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub t: Option<f64>,
    /// The extended Jacobian's scaled determinant there.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub det: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub message: Option<String>,
}

/// One cycle of a closed path.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CycleReport {
    /// q at the end minus q at the start (rad, m).
    pub drift: Vec<f64>,
    pub drift_norm: f64,
    /// rad^2/s.
    pub cost: f64,
}

/// The largest tracking errors.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrackingError {
    pub position: f64,
    pub position_unit: &'static str,
    pub orientation: f64,
    pub orientation_unit: &'static str,
}

/// The worst excess of a joint over one of its limits.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ViolationReport {
    /// 1-based.
    pub joint: usize,
    pub name: String,
    /// `position` or `velocity`.
    pub kind: &'static str,
    /// When the excess was largest, s.
    pub t: f64,
    /// By how much (rad, m, rad/s or m/s).
    pub amount: f64,
}

/// The motion, sample by sample.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Trajectory {
    pub t: Vec<f64>,
    pub q: Vec<Vec<f64>>,
    pub qdot: Vec<Vec<f64>>,
    /// m.
    pub position_error: Vec<f64>,
    pub sigma_min: Vec<f64>,
}

/// `redarm track`: the run's diagnostics and its trajectory. Figures that do not apply
/// (clearance without obstacles, slack without the QP, the determinant without the
/// extended Jacobian) are left out.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrackReport {
    pub design: String,
    pub path: String,
    pub method: &'static str,
    pub status: &'static str,
    pub status_detail: StatusDetail,
    pub q_start: Vec<f64>,
    pub q_final: Vec<f64>,
    pub cycles: Vec<CycleReport>,
    pub cost: f64,
    pub cost_unit: &'static str,
    pub max_tracking_error: TrackingError,
    /// Unit-free.
    pub min_sigma_min: f64,
    /// m.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub min_clearance: Option<f64>,
    pub limit_violations: Vec<ViolationReport>,
    /// qp: the largest task slack (unit-free).
    #[serde(skip_serializing_if = "not_finite")]
    pub max_slack: f64,
    /// extended-jacobian: the smallest |scaled determinant|.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub min_det: Option<f64>,
    /// Resolution steps.
    pub evaluations: usize,
    pub trajectory: Trajectory,
}

fn not_finite(x: &f64) -> bool {
    !x.is_finite()
}

impl TrackReport {
    pub fn new(robot: &Robot, path: &TaskPath, method: &'static str, r: &TrackResult) -> Self {
        let status_detail = match &r.status {
            TrackStatus::Ok => StatusDetail {
                status: "ok",
                t: None,
                det: None,
                message: None,
            },
            TrackStatus::AlgorithmicSingularity { t, det } => StatusDetail {
                status: "algorithmic_singularity",
                t: Some(*t),
                det: Some(*det),
                message: None,
            },
            TrackStatus::Failed { t, message } => StatusDetail {
                status: "failed",
                t: Some(*t),
                det: None,
                message: Some(message.clone()),
            },
        };
        Self {
            design: robot.name.clone(),
            path: path.name.clone(),
            method,
            status: r.status.name(),
            status_detail,
            q_start: r.q_start.clone(),
            q_final: r.q_final.clone(),
            cycles: r
                .cycles
                .iter()
                .map(|c| CycleReport {
                    drift: c.drift.clone(),
                    drift_norm: c.drift_norm,
                    cost: c.cost,
                })
                .collect(),
            cost: r.cost,
            cost_unit: "rad^2/s",
            max_tracking_error: TrackingError {
                position: r.max_position_error,
                position_unit: "m",
                orientation: r.max_orientation_error,
                orientation_unit: "rad",
            },
            min_sigma_min: r.min_sigma_min,
            min_clearance: r.min_clearance.filter(|c| c.is_finite()),
            limit_violations: r
                .violations
                .iter()
                .map(|v| ViolationReport {
                    joint: v.joint + 1,
                    name: robot.chain.joints()[v.joint].name.clone(),
                    kind: match v.kind {
                        LimitKind::Position => "position",
                        LimitKind::Velocity => "velocity",
                    },
                    t: v.t,
                    amount: v.amount,
                })
                .collect(),
            max_slack: r.max_slack,
            min_det: r.min_det.filter(|d| d.is_finite()),
            evaluations: r.evaluations,
            trajectory: Trajectory {
                t: r.samples.iter().map(|s| s.t).collect(),
                q: r.samples.iter().map(|s| s.q.clone()).collect(),
                qdot: r.samples.iter().map(|s| s.qdot.clone()).collect(),
                position_error: r.samples.iter().map(|s| s.position_error).collect(),
                sigma_min: r.samples.iter().map(|s| s.sigma_min).collect(),
            },
        }
    }
}
