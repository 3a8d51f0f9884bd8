//! `torque`: the joint torques of a motion under a torque-oriented resolution, and the
//! sweep that compares methods over moves of increasing length. Torques N m (revolute)
//! and N (prismatic); the cost is the integral of |tau|^2 dt (N^2 m^2 s).

use serde::Serialize;

use crate::model::Robot;
use crate::torque::{SweepRow as Row, TorqueResult};

/// One torque event: the first time trouble of one kind appeared.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EventReport {
    /// `speed`, `torque`, `leaves_path` or `alignment`.
    pub kind: &'static str,
    /// s.
    pub t: f64,
    /// The joint, or the two aligned links (1-based).
    pub detail: String,
}

/// A local method the global one started from.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StartReport {
    pub method: &'static str,
    pub status: String,
    /// N^2 m^2 s (left out when it could not be evaluated).
    #[serde(skip_serializing_if = "not_finite")]
    pub int_tau2: f64,
}

/// How the global optimum was found and checked; figures that do not exist (no
/// residual when the shooting did not converge) are left out.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GlobalReport {
    /// The direct transcription's optimum, N^2 m^2 s.
    #[serde(skip_serializing_if = "not_finite")]
    pub transcription_cost: f64,
    /// phiddot(0) and phidddot(0): the seed's unknown initial derivatives.
    #[serde(skip_serializing_if = "not_finite")]
    pub phi_ddot0: f64,
    #[serde(skip_serializing_if = "not_finite")]
    pub phi_dddot0: f64,
    /// The end conditions the shooting left unmet.
    #[serde(skip_serializing_if = "not_finite")]
    pub residual: f64,
    pub shooting_converged: bool,
    /// Shooting segments (0: the transcription's motion is reported).
    pub segments: usize,
    pub starts: Vec<StartReport>,
}

fn not_finite(x: &f64) -> bool {
    !x.is_finite()
}

/// `redarm torque`: one method along the path.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TorqueReport {
    pub design: String,
    pub path: String,
    pub method: &'static str,
    /// `ok`, `unstable` or `failed`.
    pub status: &'static str,
    pub message: Option<String>,
    pub int_tau2: f64,
    pub int_tau2_unit: &'static str,
    /// max |tau_i| over the motion and the joints, N m or N.
    pub peak_tau: f64,
    /// max |tau_i| / effort limit (null without limits).
    pub peak_tau_ratio: f64,
    /// |qdot| at the end.
    pub final_qdot: f64,
    pub final_qdot_unit: &'static str,
    /// The first time the motion blew up, s.
    pub unstable_at: Option<f64>,
    pub max_tracking_error: f64,
    pub max_tracking_error_unit: &'static str,
    /// The least clearance along the motion (to the scene and between checked link
    /// pairs), m; absent when nothing can collide.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub min_clearance: Option<f64>,
    /// Integral of |qdot|^2 dt, rad^2/s.
    pub int_qdot2: f64,
    pub events: Vec<EventReport>,
    pub global: Option<GlobalReport>,
    /// Samples of the motion.
    pub samples: usize,
}

impl TorqueReport {
    /// The same report with the least clearance along the motion in `scene`
    /// ([`super::min_clearance`]).
    pub fn with_clearance(
        mut self,
        robot: &Robot,
        scene: &crate::collision::Scene,
        r: &TorqueResult,
    ) -> Self {
        self.min_clearance = super::min_clearance(robot, scene, &r.q);
        self
    }

    pub fn new(robot: &Robot, path: &str, r: &TorqueResult) -> Self {
        Self {
            design: robot.name.clone(),
            path: path.to_string(),
            method: r.method.name(),
            status: r.status.name(),
            message: r.message.clone(),
            int_tau2: r.int_tau2,
            int_tau2_unit: "N^2 m^2 s",
            peak_tau: r.peak_tau,
            peak_tau_ratio: r.peak_tau_ratio,
            final_qdot: r.final_qdot,
            final_qdot_unit: "rad/s",
            unstable_at: r.unstable_at,
            max_tracking_error: r.max_tracking_error,
            max_tracking_error_unit: "m",
            min_clearance: None,
            int_qdot2: r.int_qdot2,
            events: r
                .events
                .iter()
                .map(|e| EventReport {
                    kind: e.kind.name(),
                    t: e.t,
                    detail: e.detail.clone(),
                })
                .collect(),
            global: r.global.as_ref().map(|g| GlobalReport {
                transcription_cost: g.transcription_cost,
                phi_ddot0: g.phi_ddot0,
                phi_dddot0: g.phi_dddot0,
                residual: g.residual,
                shooting_converged: g.shooting_converged,
                segments: g.segments,
                starts: g
                    .starts
                    .iter()
                    .map(|(m, c, s)| StartReport {
                        method: m.name(),
                        status: s.clone(),
                        int_tau2: *c,
                    })
                    .collect(),
            }),
            samples: r.t.len(),
        }
    }
}

/// One row of a sweep: a method along a move of one length.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum SweepRow {
    Done {
        #[serde(flatten)]
        report: Box<TorqueReport>,
        /// The move's length, m.
        length: f64,
    },
    /// The method could not start.
    Failed {
        method: &'static str,
        status: &'static str,
        message: String,
        length: f64,
    },
}

/// `redarm torque --sweep`: every method along straight moves of each length.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepReport {
    pub design: String,
    pub path: String,
    pub rows: Vec<SweepRow>,
    /// Each move's duration, s (for the text table).
    #[serde(skip)]
    pub duration: f64,
}

impl SweepReport {
    pub fn new(robot: &Robot, path: &str, duration: f64, rows: &[Row]) -> Self {
        Self {
            design: robot.name.clone(),
            path: path.to_string(),
            duration,
            rows: rows
                .iter()
                .map(|row| match &row.result {
                    Ok(r) => SweepRow::Done {
                        report: Box::new(TorqueReport::new(robot, path, r)),
                        length: row.length,
                    },
                    Err(e) => SweepRow::Failed {
                        method: row.method.name(),
                        status: "failed",
                        message: e.to_string(),
                        length: row.length,
                    },
                })
                .collect(),
        }
    }
}
