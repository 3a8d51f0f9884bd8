//! `plan`: the velocity-optimal motions along a task path (boundary value problems by
//! shooting), against the pseudo-inverse and a direct transcription. Costs are the
//! integral of |qdot|^2 dt (rad^2/s); joint values rad and m, rates rad/s and m/s.

use serde::Serialize;

use crate::model::Robot;
use crate::plan::{Formulation, Plan};

/// The largest tracking errors of a solution.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlanTracking {
    /// m.
    pub position: f64,
    /// rad.
    pub orientation: f64,
}

/// One solution of the boundary value problem.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlanSolution {
    pub cost: f64,
    pub q_start: Vec<f64>,
    pub qdot_start: Vec<f64>,
    pub q_end: Vec<f64>,
    pub qdot_end: Vec<f64>,
    /// The initial null-space velocity (rad/s).
    pub alpha0: Vec<f64>,
    /// Arc length on the start's self-motion component (rad, m).
    pub phi: Option<f64>,
    pub component: Option<usize>,
    /// The shooting residual's norm.
    pub residual: f64,
    pub max_tracking_error: PlanTracking,
    /// The least clearance along the motion (to the scene and between checked link
    /// pairs), m; absent when nothing can collide.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub min_clearance: Option<f64>,
}

/// A sample of the shooting landscape.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LandscapeReport {
    pub component: usize,
    /// phi (natural, periodic) or alpha0 (two-point).
    pub parameter: f64,
    pub alpha0: f64,
    /// Null where the initial value problem failed.
    pub cost: Option<f64>,
    pub residual: Option<f64>,
}

/// `redarm plan`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlanReport {
    pub design: String,
    pub path: String,
    /// `initial`, `natural`, `two-point` or `periodic`.
    pub bvp: String,
    pub formulation: &'static str,
    pub cost_unit: &'static str,
    /// Least cost first.
    pub solutions: Vec<PlanSolution>,
    /// The pseudo-inverse from the same start (per cycle for a periodic problem).
    pub pinv_cost: f64,
    /// The direct transcription's optimum, and its cost started from the pseudo-inverse
    /// alone (null when not run).
    pub transcription_cost: Option<f64>,
    pub transcription_cost_from_pinv: Option<f64>,
    /// Initial value problems solved.
    pub evaluations: usize,
    pub landscape: Vec<LandscapeReport>,
}

impl PlanReport {
    /// The same report with each solution's least clearance along its motion in `scene`
    /// ([`super::min_clearance`]).
    pub fn with_clearance(
        mut self,
        robot: &Robot,
        scene: &crate::collision::Scene,
        p: &Plan,
    ) -> Self {
        for (r, s) in self.solutions.iter_mut().zip(&p.solutions) {
            r.min_clearance = super::min_clearance(robot, scene, &s.motion.q);
        }
        self
    }

    pub fn new(robot: &Robot, path: &str, p: &Plan, formulation: Formulation) -> Self {
        Self {
            design: robot.name.clone(),
            path: path.to_string(),
            bvp: p.bvp.clone(),
            formulation: formulation.name(),
            cost_unit: "rad^2/s",
            solutions: p
                .solutions
                .iter()
                .map(|s| PlanSolution {
                    cost: s.cost,
                    q_start: s.q_start.clone(),
                    qdot_start: s.qdot_start.clone(),
                    q_end: s.q_end.clone(),
                    qdot_end: s.qdot_end.clone(),
                    alpha0: s.alpha0.clone(),
                    phi: s.phi,
                    component: s.component,
                    residual: s.residual,
                    max_tracking_error: PlanTracking {
                        position: s.max_position_error,
                        orientation: s.max_orientation_error,
                    },
                    min_clearance: None,
                })
                .collect(),
            pinv_cost: p.pinv_cost,
            transcription_cost: p.transcription_cost,
            transcription_cost_from_pinv: p.transcription_cost_from_pinv,
            evaluations: p.evaluations,
            landscape: p
                .landscape
                .iter()
                .map(|l| LandscapeReport {
                    component: l.component,
                    parameter: l.parameter,
                    alpha0: l.alpha0,
                    cost: l.cost,
                    residual: l.residual,
                })
                .collect(),
        }
    }
}
