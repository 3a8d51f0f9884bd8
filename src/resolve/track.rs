//! Tracking a task path with a local method, cycle after cycle: the joint motion solves
//!
//!   qdot = resolve(q, S xdot_d(t) + K e(t, q))
//!
//! with S the task's row scaling (1/L on linear rows), xdot_d the path's velocity and
//! angular velocity, e the unit-free task error (position / L, rotation vector) and K
//! the feedback gain (1/s): closed-loop correction keeps the tracking error at the
//! integration tolerance. The QP, a per-step controller integrated by explicit Euler
//! steps of its control step dt, aims each step at the path's next point instead:
//! v = e(t + dt, q) / dt. The integral of |qdot|^2 rides along as an extra state.
//!
//! At every accepted step the diagnostics are taken: tracking error (m, rad), sigma_min
//! of the unit-free task Jacobian, clearance, position and velocity limit violations,
//! the QP's slack and the extended Jacobian's determinant. A cycle's drift is q at its
//! end minus q at its start (revolute joints without limits compared modulo 2 pi).

use std::cell::RefCell;

use super::{Method, Options, ResolveError, Resolver, StepInfo, extended};
use crate::collision::{Scene, clearance};
use crate::dynamics::integrate::{Control, IntegrateError, Integrator, OdeScratch, integrate};
use crate::model::Robot;
use crate::model::joint_space::wrap_if_unlimited;
use crate::task::Goal;
use crate::task::path::TaskPath;

/// Settings of a tracking run.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackOptions {
    pub resolve: Options,
    /// Feedback gain K on the task error, 1/s.
    pub gain: f64,
    /// The integrator (default: Dormand-Prince with `rtol` and an absolute tolerance of
    /// `rtol` / 100; for `qp`, explicit Euler with the control step).
    pub integrator: Option<Integrator>,
    /// Relative tolerance of the default Dormand-Prince integrator.
    pub rtol: f64,
    /// The control step dt of the QP's bounds and of its Euler steps, s.
    pub control_step: f64,
    /// Cycles to run (default: the path's).
    pub cycles: Option<usize>,
    /// Samples kept for the trajectory output (every accepted step up to this many,
    /// then every other, and so on).
    pub max_samples: usize,
}

impl Default for TrackOptions {
    fn default() -> Self {
        Self {
            resolve: Options::default(),
            gain: 10.0,
            integrator: None,
            rtol: 1e-10,
            control_step: 1e-3,
            cycles: None,
            max_samples: 20_000,
        }
    }
}

impl TrackOptions {
    /// The integrator this run uses.
    pub fn integrator(&self) -> Integrator {
        self.integrator.unwrap_or(match self.resolve.method {
            Method::Qp => Integrator::Euler {
                step: self.control_step,
            },
            _ => Integrator::DormandPrince {
                rtol: self.rtol,
                atol: self.rtol * 1e-2,
            },
        })
    }
}

/// Fixed integration steps along a whole run at most (duration x cycles / step).
pub const MAX_FIXED_STEPS: f64 = 1e8;

/// How a run ended.
#[derive(Debug, Clone, PartialEq)]
pub enum TrackStatus {
    /// Every cycle ran to its end.
    Ok,
    /// The extended Jacobian lost rank at time t (total time from the start).
    AlgorithmicSingularity { t: f64, det: f64 },
    /// The step could not be made (a failed QP, a non-finite state, a step size that
    /// collapsed near a singularity) at time t.
    Failed { t: f64, message: String },
}

impl TrackStatus {
    pub fn name(&self) -> &'static str {
        match self {
            TrackStatus::Ok => "ok",
            TrackStatus::AlgorithmicSingularity { .. } => "algorithmic_singularity",
            TrackStatus::Failed { .. } => "failed",
        }
    }
}

/// One cycle's outcome.
#[derive(Debug, Clone, PartialEq)]
pub struct CycleResult {
    /// q at the end minus q at the start (rad, m).
    pub drift: Vec<f64>,
    pub drift_norm: f64,
    /// The integral of |qdot|^2 dt over the cycle (rad^2/s).
    pub cost: f64,
    pub q_end: Vec<f64>,
}

/// The state at one accepted step.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackSample {
    /// Time from the start of the run, s.
    pub t: f64,
    pub q: Vec<f64>,
    pub qdot: Vec<f64>,
    /// |position error|, m.
    pub position_error: f64,
    /// |orientation error| over the prescribed angular rows, rad.
    pub orientation_error: f64,
    pub sigma_min: f64,
    /// m; None without a scene.
    pub clearance: Option<f64>,
    pub step: StepInfo,
}

/// Whether a limit is a position or a velocity limit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LimitKind {
    Position,
    Velocity,
}

/// The worst excess of one joint over one of its limits.
#[derive(Debug, Clone, PartialEq)]
pub struct Violation {
    pub joint: usize,
    pub kind: LimitKind,
    /// When the excess was largest, s.
    pub t: f64,
    /// By how much (rad, m, rad/s or m/s), > 0.
    pub amount: f64,
}

/// A whole run.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct TrackResult {
    pub status: TrackStatus,
    /// The start configuration (for the extended Jacobian: after moving it onto the
    /// constraint along its self-motion).
    pub q_start: Vec<f64>,
    pub q_final: Vec<f64>,
    pub cycles: Vec<CycleResult>,
    /// Integral of |qdot|^2 dt over the whole run.
    pub cost: f64,
    pub max_position_error: f64,
    pub max_orientation_error: f64,
    pub min_sigma_min: f64,
    pub min_clearance: Option<f64>,
    pub violations: Vec<Violation>,
    /// qp: the largest task slack (unit-free).
    pub max_slack: f64,
    /// extended-jacobian: the smallest |scaled determinant|.
    pub min_det: Option<f64>,
    pub samples: Vec<TrackSample>,
    /// Right-hand side evaluations (resolution steps).
    pub evaluations: usize,
}

/// Why a run could not start.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum TrackError {
    #[error(transparent)]
    Resolve(#[from] ResolveError),
    #[error("the start configuration has {found} values, the arm has {expected} joints")]
    StartLength { expected: usize, found: usize },
    #[error(
        "{steps:.3e} steps over the {duration:.6} s motion; at most {MAX_FIXED_STEPS:e} (raise the step of {step} s)"
    )]
    TooManySteps {
        steps: f64,
        step: f64,
        duration: f64,
    },
}

/// The goal of the robot's task at the path sample.
fn goal_at(
    robot: &Robot,
    path: &TaskPath,
    t: f64,
    fixed: Option<nalgebra::Matrix3<f64>>,
) -> (Goal, crate::task::path::PathSample) {
    let angular = robot.task.rows(robot.space).iter().any(|&r| r >= 3);
    let s = path.sample(t, angular);
    let goal = Goal::for_task(robot, s.position, Some(fixed.unwrap_or(s.rotation)));
    (goal, s)
}

/// The unit-free task velocity plus feedback into `v`.
fn task_velocity(
    goal: &Goal,
    sample: &crate::task::path::PathSample,
    residual: &[f64],
    inv_l: f64,
    gain: f64,
    v: &mut [f64],
) {
    for (i, &row) in goal.rows.iter().enumerate() {
        let ff = if row < 3 {
            sample.velocity[row] * inv_l
        } else {
            sample.omega[row - 3]
        };
        v[i] = ff + gain * residual[i];
    }
}

/// Track `path` from `q0` (whose tool pose must be the path's start).
///
/// ```
/// use redarm::kinematics::tool_pose;
/// use redarm::model::RobotBuilder;
/// use redarm::resolve::track::{TrackOptions, TrackStatus, track};
/// use redarm::task::path::{Law, PathDef, TaskPath};
///
/// let robot = RobotBuilder::planar(&[1.0, 1.0, 1.0])
///     .home(&[0.0, std::f64::consts::FRAC_PI_2, -std::f64::consts::FRAC_PI_2])
///     .build()?;
/// let def = PathDef::new("line", Law::Quintic, 1.0).line(&[0.5, 2.0]);
/// let path = TaskPath::new(&def, &robot, &tool_pose(&robot.chain, &robot.home))?;
/// let r = track(&robot, &path, &robot.home, &TrackOptions::default(), None)?;
/// assert_eq!(r.status, TrackStatus::Ok);
/// assert!(r.max_position_error < 1e-6);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn track(
    robot: &Robot,
    path: &TaskPath,
    q0: &[f64],
    opts: &TrackOptions,
    scene: Option<&Scene>,
) -> Result<TrackResult, TrackError> {
    let n = robot.dof();
    if q0.len() != n {
        return Err(TrackError::StartLength {
            expected: n,
            found: q0.len(),
        });
    }
    if let Integrator::Euler { step } | Integrator::Rk4 { step } = opts.integrator() {
        let duration = path.duration * opts.cycles.unwrap_or(path.cycles).max(1) as f64;
        let steps = duration / step;
        if !(steps <= MAX_FIXED_STEPS) {
            return Err(TrackError::TooManySteps {
                steps,
                step,
                duration,
            });
        }
    }
    // The orientation is the path's: it starts at the start configuration's tool
    // orientation (for a task that holds one fixed, the start should already hold it).
    let fixed = None;
    let (goal0, _) = goal_at(robot, path, 0.0, fixed);
    let resolver = RefCell::new(Resolver::new(robot, &goal0, opts.resolve.clone(), scene)?);
    let mut q_start = q0.to_vec();
    if opts.resolve.method == Method::ExtendedJacobian {
        extended::project(&mut resolver.borrow_mut(), &goal0, &mut q_start)?;
    }
    let inv_l = 1.0 / robot.characteristic_length;
    let integrator = opts.integrator();
    let dt = opts.control_step;
    // The QP under explicit Euler is a per-step controller of step dt.
    let discrete = matches!(integrator, Integrator::Euler { step } if step == dt)
        && opts.resolve.method == Method::Qp;
    let cycles = opts.cycles.unwrap_or(path.cycles).max(1);
    let mut out = TrackResult {
        status: TrackStatus::Ok,
        q_start: q_start.clone(),
        q_final: q_start.clone(),
        cycles: Vec::with_capacity(cycles),
        cost: 0.0,
        max_position_error: 0.0,
        max_orientation_error: 0.0,
        min_sigma_min: f64::INFINITY,
        min_clearance: None,
        violations: Vec::new(),
        max_slack: 0.0,
        min_det: None,
        samples: Vec::new(),
        evaluations: 0,
    };
    let mut y = q_start.clone();
    y.push(0.0);
    let mut ode = OdeScratch::default();
    let mut v = vec![0.0; 6];
    let mut vo = vec![0.0; 6];
    let mut qdot_obs = vec![0.0; n];
    let mut worst: Vec<Option<Violation>> = vec![None; 2 * n];
    let mut stride = 1usize;
    let mut seen = 0usize;
    for cycle in 0..cycles {
        let t_base = cycle as f64 * path.duration;
        let q_begin: Vec<f64> = y[..n].to_vec();
        y[n] = 0.0;
        let mut failure: Option<TrackStatus> = None;
        let result = integrate(
            &mut y,
            0.0,
            path.duration,
            integrator,
            &mut ode,
            |t, y, dy| -> Result<(), ResolveError> {
                let mut r = resolver.borrow_mut();
                let q = &y[..n];
                let goal = if discrete {
                    // A per-step controller aims each step at the path's next point: the
                    // step lands on it up to O(dt^2).
                    let (goal, _) = goal_at(robot, path, (t + dt).min(path.duration), fixed);
                    r.task.linearise(robot, &goal, q);
                    let m = goal.dim();
                    for (vi, e) in v.iter_mut().zip(&r.task.residual[..m]) {
                        *vi = e / dt;
                    }
                    goal
                } else {
                    let (goal, sample) = goal_at(robot, path, t, fixed);
                    r.task.linearise(robot, &goal, q);
                    let m = goal.dim();
                    task_velocity(
                        &goal,
                        &sample,
                        &r.task.residual[..m],
                        inv_l,
                        opts.gain,
                        &mut v,
                    );
                    goal
                };
                let m = goal.dim();
                let (qdot, cost) = dy.split_at_mut(n);
                r.velocity(&goal, q, &v[..m], dt, qdot)?;
                cost[0] = qdot.iter().map(|x| x * x).sum();
                Ok(())
            },
            |t, y| {
                let mut r = resolver.borrow_mut();
                let (goal, sample) = goal_at(robot, path, t, fixed);
                let q = &y[..n];
                let res = r.task.linearise(robot, &goal, q);
                let m = goal.dim();
                task_velocity(
                    &goal,
                    &sample,
                    &r.task.residual[..m],
                    inv_l,
                    opts.gain,
                    &mut vo,
                );
                let info = match r.velocity(&goal, q, &vo[..m], dt, &mut qdot_obs) {
                    Ok(i) => i,
                    Err(e) => {
                        failure = Some(status_of(&e, t_base + t));
                        return Control::Stop;
                    }
                };
                r.task.linearise(robot, &goal, q);
                let (sigma_min, _) = r.task.decompose(false);
                let c = r
                    .scene
                    .map(|s| clearance(robot, s, &r.task.data, robot.characteristic_length).value);
                let time = t_base + t;
                out.max_position_error = out.max_position_error.max(res.position);
                out.max_orientation_error = out.max_orientation_error.max(res.orientation);
                out.min_sigma_min = out.min_sigma_min.min(sigma_min);
                if let Some(c) = c {
                    out.min_clearance = Some(out.min_clearance.map_or(c, |m: f64| m.min(c)));
                }
                out.max_slack = out.max_slack.max(info.slack);
                if opts.resolve.method == Method::ExtendedJacobian {
                    out.min_det = Some(
                        out.min_det
                            .map_or(info.det.abs(), |d: f64| d.min(info.det.abs())),
                    );
                }
                for (i, j) in robot.chain.joints().iter().enumerate() {
                    let l = &j.limits;
                    let pos = (l.lower - q[i]).max(q[i] - l.upper);
                    let vel = qdot_obs[i].abs() - l.velocity;
                    for (slot, kind, amount) in [
                        (2 * i, LimitKind::Position, pos),
                        (2 * i + 1, LimitKind::Velocity, vel),
                    ] {
                        if amount > 0.0 && worst[slot].as_ref().is_none_or(|w| amount > w.amount) {
                            worst[slot] = Some(Violation {
                                joint: i,
                                kind,
                                t: time,
                                amount,
                            });
                        }
                    }
                }
                if seen.is_multiple_of(stride) {
                    out.samples.push(TrackSample {
                        t: time,
                        q: q.to_vec(),
                        qdot: qdot_obs.clone(),
                        position_error: res.position,
                        orientation_error: res.orientation,
                        sigma_min,
                        clearance: c,
                        step: info,
                    });
                    if out.samples.len() >= opts.max_samples.max(2) {
                        // Thin to every other sample and keep half as many from now on.
                        let kept: Vec<TrackSample> =
                            out.samples.iter().step_by(2).cloned().collect();
                        out.samples = kept;
                        stride *= 2;
                    }
                }
                seen += 1;
                let _ = sample;
                Control::Continue
            },
        );
        match result {
            Ok(stats) => {
                out.evaluations += stats.evaluations;
                if let Some(f) = failure {
                    out.status = f;
                    break;
                }
            }
            Err(e) => {
                out.status = match e {
                    IntegrateError::Rhs(e) => status_of(&e, t_base),
                    IntegrateError::StepTooSmall { h, t } => TrackStatus::Failed {
                        t: t_base + t,
                        message: format!(
                            "the step fell below {h:e} s: the joint speeds grow without bound (a singularity?)"
                        ),
                    },
                    IntegrateError::NonFinite(t) => TrackStatus::Failed {
                        t: t_base + t,
                        message: "the joint state became non-finite".into(),
                    },
                    other => TrackStatus::Failed {
                        t: t_base,
                        message: other.to_string(),
                    },
                };
                break;
            }
        }
        let q_end: Vec<f64> = y[..n].to_vec();
        let drift: Vec<f64> = (0..n)
            .map(|i| wrap_if_unlimited(robot, i, q_end[i] - q_begin[i]))
            .collect();
        let drift_norm = drift.iter().map(|d| d * d).sum::<f64>().sqrt();
        out.cost += y[n];
        out.cycles.push(CycleResult {
            drift,
            drift_norm,
            cost: y[n],
            q_end,
        });
    }
    out.q_final = y[..n].to_vec();
    out.violations = worst.into_iter().flatten().collect();
    if !out.min_sigma_min.is_finite() {
        out.min_sigma_min = 0.0;
    }
    Ok(out)
}

fn status_of(e: &ResolveError, t: f64) -> TrackStatus {
    match e {
        ResolveError::AlgorithmicSingularity { det } => {
            TrackStatus::AlgorithmicSingularity { t, det: *det }
        }
        other => TrackStatus::Failed {
            t,
            message: other.to_string(),
        },
    }
}
