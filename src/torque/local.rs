//! The local torque methods (UPI, IWPI, UNS, WNS) simulated along a task path: the
//! state (q, qdot) integrated with the method's joint acceleration, the torques computed
//! at every step, the integral of |tau|^2 riding along, and trouble detected as it
//! appears (see [`super::Trouble`]).

use nalgebra::{DMatrix, Vector3};

use super::{Event, TorqueMethod, TorqueOptions, TorqueResult, TorqueStatus, Trouble};
use crate::dynamics::integrate::{Control, IntegrateError, Integrator, OdeScratch, integrate};
use crate::dynamics::{CrbaScratch, RneaScratch, inertia_matrix, rnea};
use crate::model::Robot;
use crate::resolve::pinv::apply;
use crate::task::path::{PathSample, TaskPath};
use crate::task::step::MAX_TASK;
use crate::task::{Goal, TaskScratch, cholesky};

/// Why a local torque motion cannot be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum TorqueError {
    #[error("the inertia matrix is not positive definite (a massless link?): torques need masses")]
    SingularInertia,
    #[error("the task leaves no redundancy (r = {0})")]
    NotRedundant(isize),
    #[error("{0}")]
    Options(String),
    #[error("{0}")]
    Integration(String),
    #[error(
        "{steps:.3e} steps over the {duration:.6} s motion; at most {:e} (raise the control step of {step} s)",
        crate::resolve::track::MAX_FIXED_STEPS
    )]
    TooManySteps {
        steps: f64,
        step: f64,
        duration: f64,
    },
}

/// The acceleration-level resolution of one robot along one path.
pub struct Accel<'a> {
    pub robot: &'a Robot,
    pub path: &'a TaskPath,
    pub task: TaskScratch,
    rnea: RneaScratch,
    crba: CrbaScratch,
    pub h: DMatrix<f64>,
    l: DMatrix<f64>,
    pub bias: Vec<f64>,
    zeros: Vec<f64>,
    jw: DMatrix<f64>,
    basis: DMatrix<f64>,
    pub kp: f64,
    pub kv: f64,
    rank_tol: f64,
    /// Middle and half-range of each joint's torque limits.
    pub mid: Vec<f64>,
    pub half: Vec<f64>,
}

/// The goal of the robot's task at time t (the path's orientation).
pub fn goal_at(robot: &Robot, path: &TaskPath, t: f64) -> (Goal, PathSample) {
    let angular = robot.task.rows(robot.space).iter().any(|&r| r >= 3);
    let s = path.sample(t, angular);
    (Goal::for_task(robot, s.position, Some(s.rotation)), s)
}

impl<'a> Accel<'a> {
    pub fn new(robot: &'a Robot, path: &'a TaskPath, kp: f64, kv: f64) -> Self {
        let n = robot.dof();
        let goal = goal_at(robot, path, 0.0).0;
        let m = goal.dim();
        let (mid, half) = robot
            .chain
            .joints()
            .iter()
            .map(|j| {
                let e = j.limits.effort;
                if e.is_finite() { (0.0, e) } else { (0.0, 1.0) }
            })
            .unzip();
        Self {
            robot,
            path,
            task: TaskScratch::new(robot, &goal),
            rnea: RneaScratch::new(&robot.chain),
            crba: CrbaScratch::new(&robot.chain),
            h: DMatrix::zeros(n, n),
            l: DMatrix::zeros(n, n),
            bias: vec![0.0; n],
            zeros: vec![0.0; n],
            jw: DMatrix::zeros(m, n),
            basis: DMatrix::zeros(n, n - m.min(n)),
            kp,
            kv,
            rank_tol: 1e-9,
            mid,
            half,
        }
    }

    /// Linearise at (t, q, qdot): task Jacobian, b (into `b`), H and c + g. Returns the
    /// task error (m, rad).
    pub fn prepare(&mut self, t: f64, q: &[f64], qdot: &[f64], b: &mut [f64]) -> (f64, f64) {
        let (goal, s) = goal_at(self.robot, self.path, t);
        let res = self.task.linearise(self.robot, &goal, q);
        self.task
            .reference_acceleration(self.robot, &goal, &s, qdot, (self.kp, self.kv), b);
        inertia_matrix(&self.robot.chain, q, &mut self.crba, &mut self.h);
        let zeros = std::mem::take(&mut self.zeros);
        rnea(
            &self.robot.chain,
            &self.robot.gravity,
            q,
            qdot,
            &zeros,
            &mut self.rnea,
            &mut self.bias,
        );
        self.zeros = zeros;
        (res.position, res.orientation)
    }

    /// The method's joint acceleration for `b` (after [`Accel::prepare`]).
    pub fn acceleration(
        &mut self,
        method: TorqueMethod,
        b: &[f64],
        qddot: &mut [f64],
    ) -> Result<(), TorqueError> {
        let (m, n) = self.task.scaled.shape();
        match method {
            TorqueMethod::Upi | TorqueMethod::Uns | TorqueMethod::Wns => {
                apply(
                    &self.task.scaled,
                    &b[..m],
                    self.rank_tol,
                    &mut self.task.svd,
                    qddot,
                );
            }
            TorqueMethod::Iwpi => {
                self.l.copy_from(&self.h);
                let l = self.l.as_mut_slice();
                if !cholesky::factor(l, n, 1e-14) {
                    return Err(TorqueError::SingularInertia);
                }
                for i in 0..m {
                    for c in 0..n {
                        let mut s = self.task.scaled[(i, c)];
                        for k in 0..c {
                            s -= l[c * n + k] * self.jw[(i, k)];
                        }
                        self.jw[(i, c)] = s / l[c * n + c];
                    }
                }
                apply(&self.jw, &b[..m], self.rank_tol, &mut self.task.svd, qddot);
                for c in (0..n).rev() {
                    let mut s = qddot[c];
                    for k in c + 1..n {
                        s -= l[k * n + c] * qddot[k];
                    }
                    qddot[c] = s / l[c * n + c];
                }
            }
            TorqueMethod::Global | TorqueMethod::Qp => {
                return Err(TorqueError::Options(format!(
                    "{} is not a local method",
                    method.name()
                )));
            }
        }
        if matches!(method, TorqueMethod::Uns | TorqueMethod::Wns) {
            self.null_term(method == TorqueMethod::Wns, qddot);
        }
        Ok(())
    }

    /// Add N zeta, the null-space acceleration that brings tau nearest the middle of the
    /// torque ranges (weighted by 1 / half-range^2 for WNS).
    fn null_term(&mut self, weighted: bool, qddot: &mut [f64]) {
        let (m, n) = self.task.scaled.shape();
        let r = n - m;
        if r == 0 {
            return;
        }
        // The null basis: for r = 1 the normalised cofactor vector, else from the SVD.
        if r == 1 {
            let mut c = vec![0.0; n];
            crate::resolve::extended::cofactor_null(&self.task.scaled, &mut c);
            let len = c.iter().map(|x| x * x).sum::<f64>().sqrt();
            if !(len > 1e-300) {
                return;
            }
            for (k, ck) in c.iter().enumerate() {
                self.basis[(k, 0)] = ck / len;
            }
        } else {
            self.task.decompose(true);
            self.task.null_space(m, &mut self.basis);
        }
        // d = W^1/2 (mid - tau0), A = W^1/2 H N.
        let w = |i: usize| if weighted { 1.0 / self.half[i] } else { 1.0 };
        let mut d = vec![0.0; n];
        for (i, di) in d.iter_mut().enumerate() {
            let tau0: f64 = (0..n).map(|k| self.h[(i, k)] * qddot[k]).sum::<f64>() + self.bias[i];
            *di = w(i) * (self.mid[i] - tau0);
        }
        let mut a = DMatrix::zeros(n, r);
        for i in 0..n {
            for c in 0..r {
                a[(i, c)] = w(i)
                    * (0..n)
                        .map(|k| self.h[(i, k)] * self.basis[(k, c)])
                        .sum::<f64>();
            }
        }
        // zeta = (A^T A)^-1 A^T d.
        let mut ata = vec![0.0; r * r];
        let mut atd = vec![0.0; r];
        for p in 0..r {
            for q in 0..=p {
                ata[p * r + q] = (0..n).map(|i| a[(i, p)] * a[(i, q)]).sum();
            }
            atd[p] = (0..n).map(|i| a[(i, p)] * d[i]).sum();
        }
        if !cholesky::spd_solve(&mut ata, r, 1e-24, &mut atd) {
            return;
        }
        for (k, qk) in qddot.iter_mut().enumerate() {
            *qk += (0..r).map(|c| self.basis[(k, c)] * atd[c]).sum::<f64>();
        }
    }

    /// tau = H qddot + c + g.
    pub fn torque(&self, qddot: &[f64], tau: &mut [f64]) {
        let n = qddot.len();
        for (i, ti) in tau.iter_mut().enumerate() {
            *ti = (0..n).map(|k| self.h[(i, k)] * qddot[k]).sum::<f64>() + self.bias[i];
        }
    }
}

/// |sin| of the angle between consecutive links below which they count as aligned.
const ALIGNED: f64 = 0.02;

/// Trouble checks and the record of a motion, shared by the local methods and the QP.
pub(crate) struct Watch<'a> {
    robot: &'a Robot,
    pub out: TorqueResult,
    seen: [bool; 4],
    speed_limit: Vec<f64>,
    torque_limit: Vec<f64>,
    path_limit: f64,
    started_aligned: Vec<bool>,
    /// The previous sample's cross products of consecutive links (over their lengths).
    crosses: Vec<Vector3<f64>>,
}

impl<'a> Watch<'a> {
    pub fn new(robot: &'a Robot, method: TorqueMethod) -> Self {
        let speed_limit = robot
            .chain
            .joints()
            .iter()
            .map(|j| {
                if j.limits.velocity.is_finite() {
                    10.0 * j.limits.velocity
                } else {
                    50.0
                }
            })
            .collect();
        let torque_limit = robot
            .chain
            .joints()
            .iter()
            .map(|j| 10.0 * j.limits.effort)
            .collect();
        Self {
            robot,
            out: TorqueResult {
                method,
                status: TorqueStatus::Ok,
                message: None,
                int_tau2: 0.0,
                peak_tau: 0.0,
                peak_tau_ratio: 0.0,
                final_qdot: 0.0,
                unstable_at: None,
                events: Vec::new(),
                max_tracking_error: 0.0,
                int_qdot2: 0.0,
                t: Vec::new(),
                q: Vec::new(),
                qdot: Vec::new(),
                tau: Vec::new(),
                global: None,
            },
            seen: [false; 4],
            speed_limit,
            torque_limit,
            path_limit: 0.01 * robot.characteristic_length,
            started_aligned: Vec::new(),
            crosses: Vec::new(),
        }
    }

    fn event(&mut self, kind: Trouble, t: f64, detail: String) {
        let slot = kind as usize;
        if !self.seen[slot] {
            self.seen[slot] = true;
            if kind != Trouble::Alignment && self.out.unstable_at.is_none() {
                self.out.unstable_at = Some(t);
            }
            self.out.events.push(Event { kind, t, detail });
        }
    }

    /// Record one accepted state and look for trouble.
    pub fn observe(
        &mut self,
        t: f64,
        q: &[f64],
        qdot: &[f64],
        tau: &[f64],
        error: (f64, f64),
        links: &[Vector3<f64>],
    ) {
        self.out.max_tracking_error = self.out.max_tracking_error.max(error.0);
        for (i, j) in self.robot.chain.joints().iter().enumerate() {
            self.out.peak_tau = self.out.peak_tau.max(tau[i].abs());
            self.out.peak_tau_ratio = self.out.peak_tau_ratio.max(tau[i].abs() / j.limits.effort);
            if qdot[i].abs() > self.speed_limit[i] {
                self.event(Trouble::Speed, t, format!("joint {}", i + 1));
            }
            if tau[i].abs() > self.torque_limit[i] {
                self.event(Trouble::Torque, t, format!("joint {}", i + 1));
            }
        }
        if error.0 > self.path_limit || error.1 > 0.05 {
            self.event(
                Trouble::LeavesPath,
                t,
                format!("{:.3e} m, {:.3e} rad", error.0, error.1),
            );
        }
        // Consecutive link segments (joint origin to the next) nearly parallel, or passing
        // through parallel between two samples (their cross product flips).
        let dirs: Vec<Vector3<f64>> = links.windows(2).map(|w| w[1] - w[0]).collect();
        let crosses: Vec<Vector3<f64>> = dirs
            .windows(2)
            .map(|w| {
                let (a, b) = (w[0].norm(), w[1].norm());
                if a > 1e-9 && b > 1e-9 {
                    w[0].cross(&w[1]) / (a * b)
                } else {
                    Vector3::zeros()
                }
            })
            .collect();
        let aligned: Vec<bool> = crosses
            .iter()
            .zip(dirs.windows(2))
            .map(|(c, w)| w[0].norm() > 1e-9 && w[1].norm() > 1e-9 && c.norm() < ALIGNED)
            .collect();
        if self.started_aligned.is_empty() {
            self.started_aligned = aligned.clone();
            self.crosses = crosses.clone();
        }
        for (k, &al) in aligned.iter().enumerate() {
            let flipped = self.crosses[k].dot(&crosses[k]) < 0.0;
            if (al && !self.started_aligned[k]) || flipped {
                self.event(
                    Trouble::Alignment,
                    t,
                    format!("links {} and {}", k + 1, k + 2),
                );
            }
            if !al {
                self.started_aligned[k] = false;
            }
        }
        self.crosses = crosses;
        self.out.t.push(t);
        self.out.q.push(q.to_vec());
        self.out.qdot.push(qdot.to_vec());
        self.out.tau.push(tau.to_vec());
        self.out.final_qdot = qdot.iter().map(|x| x * x).sum::<f64>().sqrt();
    }
}

/// Simulate a local method from q0 at rest (qdot0) along the path.
pub fn simulate(
    robot: &Robot,
    path: &TaskPath,
    q0: &[f64],
    qdot0: &[f64],
    opts: &TorqueOptions,
) -> Result<TorqueResult, TorqueError> {
    let n = robot.dof();
    let m = goal_at(robot, path, 0.0).0.dim();
    if m >= n && matches!(opts.method, TorqueMethod::Uns | TorqueMethod::Wns) {
        return Err(TorqueError::NotRedundant(n as isize - m as isize));
    }
    let acc = std::cell::RefCell::new(Accel::new(robot, path, opts.kp, opts.kv));
    let mut watch = Watch::new(robot, opts.method);
    let mut y: Vec<f64> = q0.iter().chain(qdot0).copied().collect();
    y.push(0.0);
    y.push(0.0);
    let mut ode = OdeScratch::default();
    let mut b = [0.0; MAX_TASK];
    let mut bo = [0.0; MAX_TASK];
    let mut qdd = vec![0.0; n];
    let mut tau = vec![0.0; n];
    let mut tau_o = vec![0.0; n];
    let mut qdd_o = vec![0.0; n];
    let method = opts.method;
    let mut failure = None;
    let result = integrate(
        &mut y,
        0.0,
        path.duration,
        Integrator::DormandPrince {
            rtol: opts.rtol,
            atol: opts.rtol * 1e-2,
        },
        &mut ode,
        |t, y, dy| -> Result<(), TorqueError> {
            let mut a = acc.borrow_mut();
            let (q, qd) = (&y[..n], &y[n..2 * n]);
            a.prepare(t, q, qd, &mut b);
            a.acceleration(method, &b, &mut qdd)?;
            a.torque(&qdd, &mut tau);
            dy[..n].copy_from_slice(qd);
            dy[n..2 * n].copy_from_slice(&qdd);
            dy[2 * n] = tau.iter().map(|x| x * x).sum();
            dy[2 * n + 1] = qd.iter().map(|x| x * x).sum();
            Ok(())
        },
        |t, y| {
            let mut a = acc.borrow_mut();
            let (q, qd) = (&y[..n], &y[n..2 * n]);
            let err = a.prepare(t, q, qd, &mut bo);
            if let Err(e) = a.acceleration(method, &bo, &mut qdd_o) {
                failure = Some(e);
                return Control::Stop;
            }
            a.torque(&qdd_o, &mut tau_o);
            let links = a.task.data.points.clone();
            drop(a);
            watch.observe(t, q, qd, &tau_o, err, &links);
            // Far past blowing up there is nothing more to learn.
            if qd.iter().any(|v| v.abs() > 1e4) {
                return Control::Stop;
            }
            Control::Continue
        },
    );
    if let Some(e) = failure {
        return Err(e);
    }
    let mut out = watch.out;
    match result {
        Ok(_) => {}
        Err(IntegrateError::Rhs(e)) => return Err(e),
        Err(e) => {
            out.status = TorqueStatus::Failed;
            out.message = Some(e.to_string());
            if out.unstable_at.is_none() {
                out.unstable_at = out.t.last().copied();
            }
        }
    }
    out.int_tau2 = y[2 * n];
    out.int_qdot2 = y[2 * n + 1];
    if out.unstable_at.is_some() && out.status == TorqueStatus::Ok {
        out.status = TorqueStatus::Unstable;
    }
    Ok(out)
}
