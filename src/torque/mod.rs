//! Torque-optimal redundancy resolution (seed section 5), local and global.
//!
//! Every method resolves the task at the acceleration level with PD feedback on the
//! task error: with b = xddot_d + Kv (xdot_d - J qdot) + Kp e - Jdot qdot (unit-free
//! rows), the joint acceleration satisfies J qddot = b and the torques are
//! tau = H qddot + c(q, qdot) + g(q) (RNEA):
//!
//! - [`TorqueMethod::Upi`] (seed eq. 31): qddot = J^+ b, the least |qddot|;
//! - [`TorqueMethod::Iwpi`] (32): qddot = H^-1 J^T (J H^-1 J^T)^-1 b, the least qddot^T H qddot;
//! - [`TorqueMethod::Uns`] (33): qddot = J^+ b + N zeta with the null-space acceleration zeta
//!   that brings tau nearest the middle of the torque ranges (tau+ + tau-) / 2, in the
//!   least-squares sense;
//! - [`TorqueMethod::Wns`] (34): the same, each joint weighted by 1 / half its torque range
//!   squared, so that joints with little torque to spare keep nearer their middle.
//!
//! For r = 1 the null-space term goes through the null vector n: zeta = (H n)^T d / |H n|^2
//! (a pseudo-inverse of the rank-deficient H (I - J^+ J) would be fragile). The global
//! methods are in [`global`], the per-step QP with torque, velocity and position limits
//! in [`qp`]; [`local`] simulates the local ones and detects instability.

pub mod global;
pub mod local;
pub mod qp;
pub mod sweep;

pub use local::TorqueError;
pub use sweep::{SweepError, SweepRow, sweep};

use crate::model::Robot;
use crate::task::TaskScratch;
use crate::task::path::TaskPath;

/// The torque methods.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TorqueMethod {
    Upi,
    Iwpi,
    Uns,
    Wns,
    /// The global optimum of the integral of |tau|^2 over the motion ([`global`]).
    Global,
    /// A per-step QP with torque, velocity and position limits ([`qp`]).
    Qp,
}

impl TorqueMethod {
    /// The methods asked for, each once in the order given; all of them when none is
    /// given. None when several are given but `several` is false.
    pub fn selection(given: &[TorqueMethod], several: bool) -> Option<Vec<TorqueMethod>> {
        let mut out: Vec<TorqueMethod> = Vec::new();
        for m in given {
            if !out.contains(m) {
                out.push(*m);
            }
        }
        match out.len() {
            0 => Some(Self::ALL.to_vec()),
            1 => Some(out),
            _ => several.then_some(out),
        }
    }

    pub const ALL: [TorqueMethod; 6] = [
        TorqueMethod::Upi,
        TorqueMethod::Iwpi,
        TorqueMethod::Uns,
        TorqueMethod::Wns,
        TorqueMethod::Global,
        TorqueMethod::Qp,
    ];
    pub const LOCAL: [TorqueMethod; 4] = [
        TorqueMethod::Upi,
        TorqueMethod::Iwpi,
        TorqueMethod::Uns,
        TorqueMethod::Wns,
    ];

    pub fn name(&self) -> &'static str {
        match self {
            TorqueMethod::Upi => "upi",
            TorqueMethod::Iwpi => "iwpi",
            TorqueMethod::Uns => "uns",
            TorqueMethod::Wns => "wns",
            TorqueMethod::Global => "global",
            TorqueMethod::Qp => "qp",
        }
    }

    pub fn parse(s: &str) -> Option<TorqueMethod> {
        TorqueMethod::ALL.iter().copied().find(|m| m.name() == s)
    }
}

/// A torque method name that is not one.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("`{0}` is not one of upi, iwpi, uns, wns, global, qp")]
pub struct UnknownMethod(pub String);

impl std::str::FromStr for TorqueMethod {
    type Err = UnknownMethod;
    fn from_str(s: &str) -> Result<Self, UnknownMethod> {
        Self::parse(s.trim()).ok_or_else(|| UnknownMethod(s.to_string()))
    }
}

/// Settings of the torque methods.
#[derive(Debug, Clone, PartialEq)]
pub struct TorqueOptions {
    pub method: TorqueMethod,
    /// Feedback on the task position error, 1/s^2.
    pub kp: f64,
    /// Feedback on the task velocity error, 1/s.
    pub kv: f64,
    /// Relative tolerance of the integrator.
    pub rtol: f64,
    /// global: also require the arm to come to rest at the end (qdot(T) = 0).
    pub come_to_rest: bool,
    /// global: nodes of the direct transcription (its cross-check and its start).
    pub nodes: usize,
    /// qp: the control step (s), and the fraction of each limit's remaining margin
    /// allowed per step.
    pub control_step: f64,
}

impl Default for TorqueOptions {
    fn default() -> Self {
        Self {
            method: TorqueMethod::Upi,
            kp: 100.0,
            kv: 20.0,
            rtol: 1e-9,
            come_to_rest: false,
            nodes: 40,
            control_step: 1e-3,
        }
    }
}

/// A kind of trouble along a motion.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Trouble {
    /// A joint speed beyond ten times its limit (or 50 rad/s without one).
    Speed,
    /// A torque beyond ten times its effort limit.
    Torque,
    /// The tool more than 1 % of the reach (or 0.05 rad) off the path.
    LeavesPath,
    /// Two consecutive links aligned (|sin| of their angle below 0.02, or passing through
    /// parallel between two samples): the redundancy is partially lost there.
    Alignment,
}

impl Trouble {
    pub fn name(&self) -> &'static str {
        match self {
            Trouble::Speed => "speed",
            Trouble::Torque => "torque",
            Trouble::LeavesPath => "leaves_path",
            Trouble::Alignment => "alignment",
        }
    }
}

/// When trouble of one kind first appeared.
#[derive(Debug, Clone, PartialEq)]
pub struct Event {
    pub kind: Trouble,
    pub t: f64,
    /// For alignment: the two links (1-based); for speed and torque: the joint.
    pub detail: String,
}

/// How a motion ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TorqueStatus {
    Ok,
    /// Speed, torque or the path blew up (see [`TorqueResult::unstable_at`]).
    Unstable,
    /// The motion could not be computed to the end (see [`TorqueResult::message`]).
    Failed,
}

impl TorqueStatus {
    pub fn name(&self) -> &'static str {
        match self {
            TorqueStatus::Ok => "ok",
            TorqueStatus::Unstable => "unstable",
            TorqueStatus::Failed => "failed",
        }
    }
}

/// A motion with its torques.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct TorqueResult {
    pub method: TorqueMethod,
    pub status: TorqueStatus,
    pub message: Option<String>,
    /// Integral of |tau|^2 dt, N^2 m^2 s.
    pub int_tau2: f64,
    /// max |tau_i| over the motion and the joints, N m or N.
    pub peak_tau: f64,
    /// max over the motion and the joints of |tau_i| / effort_i (inf without limits).
    pub peak_tau_ratio: f64,
    /// |qdot| at the end, rad/s.
    pub final_qdot: f64,
    /// The first time the motion blew up (speed, torque or path), or None.
    pub unstable_at: Option<f64>,
    pub events: Vec<Event>,
    pub max_tracking_error: f64,
    /// Integral of |qdot|^2 dt, rad^2/s.
    pub int_qdot2: f64,
    pub t: Vec<f64>,
    pub q: Vec<Vec<f64>>,
    pub qdot: Vec<Vec<f64>>,
    pub tau: Vec<Vec<f64>>,
    /// The global method's cross-check and search (None for the others).
    pub global: Option<GlobalInfo>,
}

/// How the global optimum was found and checked.
#[derive(Debug, Clone, PartialEq)]
pub struct GlobalInfo {
    /// The optimal cost of the direct transcription, N^2 m^2 s.
    pub transcription_cost: f64,
    /// phiddot(0) and phidddot(0) (seed section 5.2's unknown initial derivatives).
    pub phi_ddot0: f64,
    pub phi_dddot0: f64,
    /// The end (and matching) conditions left unmet by the shooting.
    pub residual: f64,
    /// Shooting segments of the reported solution (1: single shooting; 0: the
    /// transcription's motion, when the shooting did not converge).
    pub segments: usize,
    /// The local methods' costs it started from (method, int_tau2, status).
    pub starts: Vec<(TorqueMethod, f64, String)>,
    /// Whether the shooting converged (else the transcription's motion is reported).
    pub shooting_converged: bool,
}

/// The motion of one method from q0 with joint velocity qdot0 along the path, with its
/// torques.
///
/// The global method first runs the four local ones from the same start (their motions
/// start its transcription); it needs r = 1 and starts at rest in the null space
/// (m^T qdot0 = 0, as any pseudo-inverse start is).
///
/// ```
/// use nalgebra::{Matrix3, Vector3};
/// use redarm::kinematics::tool_pose;
/// use redarm::model::RobotBuilder;
/// use redarm::task::path::{Law, PathDef, TaskPath};
/// use redarm::torque::{TorqueMethod, TorqueOptions, TorqueStatus, solve};
///
/// // A planar 3R of 1 kg slender links, a short rest-to-rest move by UNS.
/// let mut b = RobotBuilder::planar(&[1.0, 1.0, 1.0])
///     .home(&[0.0, std::f64::consts::FRAC_PI_2, -std::f64::consts::FRAC_PI_2]);
/// for j in 0..3 {
///     let inertia = Matrix3::from_diagonal(&Vector3::new(1e-4, 1.0 / 12.0, 1.0 / 12.0));
///     b = b.body(j, 1.0, Vector3::new(0.5, 0.0, 0.0), inertia).rates(j, 3.0, 100.0);
/// }
/// let robot = b.build()?;
/// let def = PathDef::new("line", Law::Quintic, 1.0).line(&[1.6, 1.3]);
/// let path = TaskPath::new(&def, &robot, &tool_pose(&robot.chain, &robot.home))?;
/// let opts = TorqueOptions { method: TorqueMethod::Uns, ..TorqueOptions::default() };
/// let r = solve(&robot, &path, &robot.home, &[0.0; 3], &opts)?;
/// assert_eq!(r.status, TorqueStatus::Ok);
/// assert!(r.int_tau2 > 0.0);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn solve(
    robot: &Robot,
    path: &TaskPath,
    q0: &[f64],
    qdot0: &[f64],
    opts: &TorqueOptions,
) -> Result<TorqueResult, TorqueError> {
    match opts.method {
        TorqueMethod::Upi | TorqueMethod::Iwpi | TorqueMethod::Uns | TorqueMethod::Wns => {
            local::simulate(robot, path, q0, qdot0, opts)
        }
        TorqueMethod::Qp => {
            let duration = path.duration * path.cycles.max(1) as f64;
            let steps = duration / opts.control_step;
            if !(steps <= crate::resolve::track::MAX_FIXED_STEPS) {
                return Err(TorqueError::TooManySteps {
                    steps,
                    step: opts.control_step,
                    duration,
                });
            }
            qp::simulate(robot, path, q0, qdot0, opts)
        }
        TorqueMethod::Global => {
            let mut starts = Vec::new();
            let mut info = Vec::new();
            for m in TorqueMethod::LOCAL {
                let o = TorqueOptions {
                    method: m,
                    ..opts.clone()
                };
                match local::simulate(robot, path, q0, qdot0, &o) {
                    Ok(r) => {
                        info.push((m, r.int_tau2, r.status.name().to_string()));
                        if r.status == TorqueStatus::Ok {
                            starts.push((r.t, r.q));
                        }
                    }
                    Err(e) => info.push((m, f64::NAN, format!("failed: {e}"))),
                }
            }
            let outcome = global::solve(
                robot,
                path,
                q0,
                &starts,
                opts.nodes,
                opts.come_to_rest,
                opts.rtol,
            )?;
            let transcription_cost = outcome.transcription.as_ref().map_or(f64::NAN, |s| s.cost);
            let converged = outcome.shooting.is_some();
            let Some(sol) = outcome.shooting.or(outcome.transcription) else {
                let mut out = local::Watch::new(robot, TorqueMethod::Global).out;
                out.status = TorqueStatus::Failed;
                out.message = Some("the direct transcription found no motion along the path (no start could be evaluated)".into());
                out.int_tau2 = f64::NAN;
                out.global = Some(GlobalInfo {
                    transcription_cost,
                    phi_ddot0: f64::NAN,
                    phi_dddot0: f64::NAN,
                    residual: f64::NAN,
                    segments: 0,
                    starts: info,
                    shooting_converged: false,
                });
                return Ok(out);
            };
            let mut watch = local::Watch::new(robot, TorqueMethod::Global);
            let mut task = TaskScratch::new(robot, &local::goal_at(robot, path, 0.0).0);
            for k in 0..sol.t.len() {
                let goal = local::goal_at(robot, path, sol.t[k]).0;
                let r = task.linearise(robot, &goal, &sol.q[k]);
                let links = task.data.points.clone();
                watch.observe(
                    sol.t[k],
                    &sol.q[k],
                    &sol.qdot[k],
                    &sol.tau[k],
                    (r.position, r.orientation),
                    &links,
                );
            }
            let mut out = watch.out;
            out.int_tau2 = sol.cost;
            out.int_qdot2 = trapezoid(&sol.t, &sol.qdot);
            if out.unstable_at.is_some() {
                out.status = TorqueStatus::Unstable;
            }
            if !converged {
                out.message = Some("the shooting did not converge on up to 16 segments; the direct transcription's motion is reported".into());
            }
            out.global = Some(GlobalInfo {
                transcription_cost,
                phi_ddot0: sol.phi_ddot0,
                phi_dddot0: sol.phi_dddot0,
                residual: if converged { sol.residual } else { f64::NAN },
                segments: sol.segments,
                starts: info,
                shooting_converged: converged,
            });
            Ok(out)
        }
    }
}

/// Integral of |v|^2 dt by the trapezoid rule over recorded samples.
fn trapezoid(t: &[f64], v: &[Vec<f64>]) -> f64 {
    let sq = |x: &[f64]| x.iter().map(|a| a * a).sum::<f64>();
    t.windows(2)
        .zip(v.windows(2))
        .map(|(t, v)| 0.5 * (t[1] - t[0]) * (sq(&v[0]) + sq(&v[1])))
        .sum()
}
