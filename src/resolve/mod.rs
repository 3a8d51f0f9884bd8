//! Local redundancy resolution (seed sections 3.1 and 4.1). Each method maps
//! a task velocity to a joint velocity at one instant, on the task layer's unit-free
//! task Jacobian J (linear rows divided by L); [`track`] integrates one along a task
//! path with closed-loop correction of the task error.
//!
//! With v the unit-free task velocity (linear rows / L, angular rows in rad/s):
//! - [`Method::Pinv`]: qdot = J^+ v (Moore-Penrose; singular values below the rank
//!   tolerance dropped) ([`pinv`]);
//! - [`Method::Dls`]: qdot = J^T (J J^T + lambda^2 I)^-1 v, lambda zero until sigma_min
//!   falls below a threshold ([`dls`]);
//! - [`Method::Nullspace`]: qdot = J^+ v + k (I - J^+ J) grad H for objectives H (joint
//!   limit distance, manipulability, obstacle clearance) ([`nullspace`], [`objectives`]);
//! - [`Method::Wpinv`]: qdot = W^-1 J^T (J W^-1 J^T)^-1 v with joint weights or the
//!   inertia matrix ([`wpinv`]);
//! - [`Method::ExtendedJacobian`] (r = 1): J augmented with grad g^T for a functional
//!   constraint g(q) = 0 ([`extended`]);
//! - [`Method::Qp`]: a bounded quadratic program (clarabel) with joint position and
//!   velocity limits and an obstacle velocity damper, the task relaxed by a heavily
//!   weighted slack when it cannot be met ([`qp`]).

pub mod dls;
pub mod extended;
pub mod nullspace;
pub mod objectives;
pub mod parse;
pub mod pinv;
pub mod qp;
pub mod track;
pub mod wpinv;

use nalgebra::DMatrix;

use crate::collision::Scene;
use crate::dynamics::CrbaScratch;
use crate::model::Robot;
use crate::task::{Goal, TaskScratch};

/// The local methods.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    Pinv,
    Dls,
    Nullspace,
    Wpinv,
    ExtendedJacobian,
    Qp,
}

impl Method {
    pub const ALL: [Method; 6] = [
        Method::Pinv,
        Method::Dls,
        Method::Nullspace,
        Method::Wpinv,
        Method::ExtendedJacobian,
        Method::Qp,
    ];

    pub fn name(&self) -> &'static str {
        match self {
            Method::Pinv => "pinv",
            Method::Dls => "dls",
            Method::Nullspace => "nullspace",
            Method::Wpinv => "wpinv",
            Method::ExtendedJacobian => "extended-jacobian",
            Method::Qp => "qp",
        }
    }
}

/// Joint weights of the weighted pseudo-inverse and the QP's velocity norm.
#[derive(Debug, Clone, PartialEq)]
pub enum Weights {
    /// W = I.
    Uniform,
    /// W = diag(w), each w > 0.
    Joints(Vec<f64>),
    /// W = H(q), the joint-space inertia matrix (minimum kinetic energy).
    Inertia,
}

/// Weights of the null-space objectives (each term is maximised; 0 leaves it out).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Objectives {
    /// H = -sum ((q_i - mid_i) / range_i)^2 over joints with limits.
    pub joint_limits: f64,
    /// H = Yoshikawa's manipulability of the unit-free task Jacobian.
    pub manipulability: f64,
    /// H = the clearance (m) while it is below `influence`, weighted by how far below.
    pub clearance: f64,
    /// Distance within which obstacles push, m.
    pub influence: f64,
}

impl Default for Objectives {
    fn default() -> Self {
        Self {
            joint_limits: 1.0,
            manipulability: 0.0,
            clearance: 0.0,
            influence: 0.2,
        }
    }
}

/// The functional constraint of the extended Jacobian.
#[derive(Debug, Clone, PartialEq)]
pub enum Constraint {
    /// g = n . grad H = 0 with H = 1/2 sum w_i q_i^2 (n the null vector): H stationary
    /// along the self-motion.
    Optimal { weights: Vec<f64> },
    /// phi(q) = a . q - b = 0.
    Linear { a: Vec<f64>, b: f64 },
}

impl Constraint {
    /// `given`, else H stationary with `weights` (else all 1 over `dof` joints).
    pub fn or_optimal(given: Option<&Constraint>, weights: Option<&[f64]>, dof: usize) -> Self {
        given.cloned().unwrap_or_else(|| Constraint::Optimal {
            weights: weights.map_or_else(|| vec![1.0; dof], <[f64]>::to_vec),
        })
    }
}

/// Settings of the QP method.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QpOptions {
    /// Weight of the task slack against the joint-velocity norm (unit-free).
    pub slack_weight: f64,
    /// Fraction of the remaining distance to a position limit allowed per step (0, 1].
    pub limit_gain: f64,
    /// Obstacle velocity damper: distance where it starts, m.
    pub influence: f64,
    /// Obstacle velocity damper: distance the links keep, m.
    pub safety: f64,
    /// Obstacle velocity damper: approach speed at the influence distance, m/s.
    pub damper_speed: f64,
}

impl Default for QpOptions {
    fn default() -> Self {
        Self {
            slack_weight: 1e6,
            limit_gain: 1.0,
            influence: 0.2,
            safety: 0.01,
            damper_speed: 1.0,
        }
    }
}

/// Settings of the local methods.
#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    pub method: Method,
    /// Singular values of the unit-free task Jacobian below this are zero (pinv and the
    /// projections).
    pub rank_tol: f64,
    /// dls: the damping starts when sigma_min falls below this.
    pub dls_threshold: f64,
    /// dls: the largest damping lambda (at sigma_min = 0).
    pub dls_lambda: f64,
    /// nullspace: the objective weights and the gain k (1/s).
    pub objectives: Objectives,
    pub nullspace_gain: f64,
    /// wpinv and qp: the joint weights.
    pub weights: Weights,
    /// extended-jacobian: the constraint and the gain driving it back to zero (1/s).
    pub constraint: Constraint,
    pub constraint_gain: f64,
    pub qp: QpOptions,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            method: Method::Pinv,
            rank_tol: 1e-6,
            dls_threshold: 0.05,
            dls_lambda: 0.05,
            objectives: Objectives::default(),
            nullspace_gain: 1.0,
            weights: Weights::Uniform,
            constraint: Constraint::Optimal {
                weights: Vec::new(),
            },
            constraint_gain: 10.0,
            qp: QpOptions::default(),
        }
    }
}

/// Why a resolution step could not be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ResolveError {
    #[error(
        "the extended Jacobian is singular (scaled determinant {det:.3e}): an algorithmic singularity of the constraint"
    )]
    AlgorithmicSingularity { det: f64 },
    #[error("the extended Jacobian needs one degree of redundancy, this task leaves {0}")]
    NotRedundantByOne(isize),
    #[error(
        "the inertia matrix is not positive definite (a massless link?): it cannot weight the pseudo-inverse"
    )]
    SingularInertia,
    #[error("the QP could not be solved: {0}")]
    Qp(String),
    #[error("{0}")]
    Options(String),
}

/// What one step used or found, for the diagnostics.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StepInfo {
    /// The step fell back to the truncated SVD (sigma_min below the rank tolerance).
    pub rank_deficient: bool,
    /// dls: the damping lambda used.
    pub damping: f64,
    /// extended-jacobian: the scaled determinant of the extended Jacobian.
    pub det: f64,
    /// qp: the norm of the task slack (unit-free): how much of the task was given up.
    pub slack: f64,
}

/// A local method with its scratch, for one robot and task dimension.
pub struct Resolver<'a> {
    pub robot: &'a Robot,
    pub opts: Options,
    pub scene: Option<&'a Scene>,
    /// The linearisation every method reads: fill it with [`TaskScratch::linearise`] at
    /// q before [`Resolver::velocity`].
    pub task: TaskScratch,
    pub(crate) grad: Vec<f64>,
    pub(crate) tmp: Vec<f64>,
    pub(crate) crba: CrbaScratch,
    pub(crate) h: DMatrix<f64>,
    pub(crate) jw: DMatrix<f64>,
    pub(crate) dj: nalgebra::Matrix6xX<f64>,
    pub(crate) eig: Vec<f64>,
    pub(crate) ext: extended::Scratch,
    pub(crate) qp: Option<qp::QpState>,
}

impl<'a> Resolver<'a> {
    pub fn new(
        robot: &'a Robot,
        goal: &Goal,
        opts: Options,
        scene: Option<&'a Scene>,
    ) -> Result<Self, ResolveError> {
        let n = robot.dof();
        let m = goal.dim();
        if m > n {
            return Err(ResolveError::Options(format!(
                "the task prescribes {m} coordinates but the arm has only {n} joints"
            )));
        }
        if opts.method == Method::ExtendedJacobian && n != m + 1 {
            return Err(ResolveError::NotRedundantByOne(n as isize - m as isize));
        }
        match &opts.weights {
            Weights::Joints(w)
                if w.len() != n || w.iter().any(|x| !(*x > 0.0 && x.is_finite())) =>
            {
                return Err(ResolveError::Options(format!(
                    "expected {n} joint weights, each > 0, found {w:?}"
                )));
            }
            _ => {}
        }
        match &opts.constraint {
            Constraint::Optimal { weights } if !weights.is_empty() && weights.len() != n => {
                return Err(ResolveError::Options(format!(
                    "expected {n} objective weights (one per joint), found {}",
                    weights.len()
                )));
            }
            Constraint::Linear { a, .. } if a.len() != n => {
                return Err(ResolveError::Options(format!(
                    "expected {n} constraint coefficients (one per joint), found {}",
                    a.len()
                )));
            }
            _ => {}
        }
        let mut eig = vec![0.0; m];
        if let Some(e) = eig.first_mut() {
            *e = 1.0;
        }
        Ok(Self {
            robot,
            opts,
            scene,
            task: TaskScratch::new(robot, goal),
            grad: vec![0.0; n],
            tmp: vec![0.0; n.max(m)],
            crba: CrbaScratch::new(&robot.chain),
            h: DMatrix::zeros(n, n),
            jw: DMatrix::zeros(m, n),
            dj: nalgebra::Matrix6xX::zeros(n),
            eig,
            ext: extended::Scratch::new(robot, goal),
            qp: None,
        })
    }

    /// The joint velocity for unit-free task velocity `v` at q, whose linearisation is
    /// in `self.task` (with `goal`, the task at this instant). `dt` is the control step
    /// (the QP turns position limits into velocity bounds over it).
    pub fn velocity(
        &mut self,
        goal: &Goal,
        q: &[f64],
        v: &[f64],
        dt: f64,
        qdot: &mut [f64],
    ) -> Result<StepInfo, ResolveError> {
        match self.opts.method {
            Method::Pinv => Ok(pinv::step(self, v, qdot)),
            Method::Dls => Ok(dls::step(self, v, qdot)),
            Method::Nullspace => Ok(nullspace::step(self, goal, q, v, qdot)),
            Method::Wpinv => wpinv::step(self, q, v, qdot),
            Method::ExtendedJacobian => extended::step(self, goal, q, v, qdot),
            Method::Qp => qp::step(self, q, v, dt, qdot),
        }
    }
}
