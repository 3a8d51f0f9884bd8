//! The differential equations of velocity-optimal motions along a task path (seed
//! section 4.2), and their initial value problem.
//!
//! Minimising the integral of |qdot|^2 subject to f(q(t)) = x(t) gives the
//! Euler-Lagrange condition N^T qddot = 0: the null-space component of the joint
//! acceleration vanishes (N an orthonormal basis of the null space of J). Three ways to
//! integrate it:
//!
//! - [`Formulation::Direct`]: qddot = J^+ (xddot - Jdot qdot), 2n states (q, qdot);
//! - [`Formulation::NullspaceVelocity`]: qdot = J^+ xdot + N alpha with the null-space
//!   velocity alpha = N^T qdot (r values) as state: alphadot = -N^T D, where D is the
//!   rate of change of J^+ xdot + N alpha along the motion with alpha held, n + r
//!   states, for any r;
//! - [`Formulation::Reduced`] (r = 1): a redundancy parameter phi = m^T q (m the unit
//!   null vector at the start) and its rate as states, qdot = [J; m^T]^-1 [xdot; phidot],
//!   phiddot = -n^T D / n^T b with b = [J; m^T]^-1 e_n: n + 2 states, with a removable
//!   singularity where m^T n = 0.
//!
//! All three share the task layer's unit-free rows, and all hold the task with
//! feedback that vanishes on an exact solution (velocity level: K e; acceleration level:
//! Kp e + Kd edot), so that they give the same motion to integration tolerance. N is
//! kept smooth by orthonormalising P E, with P the null-space projector and E the basis at
//! the start. The cost integral rides along as an extra state.

use nalgebra::DMatrix;

use super::PlanError;
use crate::dynamics::integrate::{Control, IntegrateError, Integrator, OdeScratch, integrate};
use crate::model::Robot;
use crate::resolve::pinv::{apply, certified_solve};
use crate::task::path::{PathSample, TaskPath};
use crate::task::step::MAX_TASK;
use crate::task::{Goal, TaskScratch};

/// How the optimality condition is integrated.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Formulation {
    Direct,
    NullspaceVelocity,
    Reduced,
}

impl Formulation {
    pub const ALL: [Formulation; 3] = [
        Formulation::Direct,
        Formulation::NullspaceVelocity,
        Formulation::Reduced,
    ];

    pub fn name(&self) -> &'static str {
        match self {
            Formulation::Direct => "direct",
            Formulation::NullspaceVelocity => "nullspace-velocity",
            Formulation::Reduced => "reduced",
        }
    }

    /// The formulation of this name.
    pub fn parse(s: &str) -> Option<Formulation> {
        Self::ALL.into_iter().find(|f| f.name() == s)
    }
}

/// A formulation name that is not one.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("expected direct, nullspace-velocity or reduced, found `{0}`")]
pub struct UnknownFormulation(pub String);

impl std::str::FromStr for Formulation {
    type Err = UnknownFormulation;
    fn from_str(s: &str) -> Result<Self, UnknownFormulation> {
        Self::parse(s).ok_or_else(|| UnknownFormulation(s.to_string()))
    }
}

/// A velocity-optimal motion candidate (one initial value problem).
#[derive(Debug, Clone, PartialEq)]
pub struct Motion {
    pub t: Vec<f64>,
    pub q: Vec<Vec<f64>>,
    pub qdot: Vec<Vec<f64>>,
    /// Integral of |qdot|^2 dt (rad^2/s).
    pub cost: f64,
    pub q_end: Vec<f64>,
    pub qdot_end: Vec<f64>,
    /// The null-space velocity N^T qdot at the end (r values, N continued from the start).
    pub alpha_end: Vec<f64>,
    pub max_position_error: f64,
    pub max_orientation_error: f64,
}

/// A joint-velocity field w(t, q) evaluated on the kinematics.
type VelocityField<'f, 'a> = dyn FnMut(&mut PlanOde<'a>, f64, &[f64], &mut [f64]) + 'f;

/// The kinematics every formulation evaluates, for one robot and path.
#[derive(Clone)]
pub struct PlanOde<'a> {
    pub robot: &'a Robot,
    pub path: &'a TaskPath,
    pub task: TaskScratch,
    /// The fixed basis E that the null basis is continued from (n x r).
    pub e: DMatrix<f64>,
    pub basis: DMatrix<f64>,
    pub kp: f64,
    pub kd: f64,
    pub k: f64,
    pub rank_tol: f64,
    pub integrator: Integrator,
    v: [f64; MAX_TASK],
    tmp: Vec<f64>,
    w0: Vec<f64>,
    w1: Vec<f64>,
    w2: Vec<f64>,
    qh: Vec<f64>,
}

impl<'a> PlanOde<'a> {
    pub fn new(robot: &'a Robot, path: &'a TaskPath) -> Result<Self, PlanError> {
        let goal = goal_at(robot, path, 0.0).0;
        let n = robot.dof();
        let m = goal.dim();
        if m >= n {
            return Err(PlanError::NotRedundant(n as isize - m as isize));
        }
        Ok(Self {
            robot,
            path,
            task: TaskScratch::new(robot, &goal),
            e: DMatrix::zeros(n, n - m),
            basis: DMatrix::zeros(n, n - m),
            kp: 100.0,
            kd: 20.0,
            k: 20.0,
            rank_tol: 1e-8,
            integrator: Integrator::DormandPrince {
                rtol: 1e-10,
                atol: 1e-12,
            },
            v: [0.0; MAX_TASK],
            tmp: vec![0.0; n],
            w0: vec![0.0; n],
            w1: vec![0.0; n],
            w2: vec![0.0; n],
            qh: vec![0.0; n],
        })
    }

    pub fn n(&self) -> usize {
        self.robot.dof()
    }

    /// Degree of redundancy r.
    pub fn r(&self) -> usize {
        self.e.ncols()
    }

    /// Fix the continuation basis E from the null space at q (time t). For r = 1 it is
    /// the normalised cofactor vector, whose orientation is the same for neighbouring
    /// configurations (so that a null-space velocity means the same direction across a
    /// scan of start postures).
    pub fn anchor(&mut self, t: f64, q: &[f64]) {
        let goal = goal_at(self.robot, self.path, t).0;
        self.task.linearise(self.robot, &goal, q);
        let m = goal.dim();
        let n = self.n();
        if n == m + 1 {
            let mut c = vec![0.0; n];
            crate::resolve::extended::cofactor_null(&self.task.scaled, &mut c);
            let len = c.iter().map(|x| x * x).sum::<f64>().sqrt();
            if len > 1e-300 {
                for (k, ck) in c.iter().enumerate() {
                    self.e[(k, 0)] = ck / len;
                }
                self.basis.copy_from(&self.e);
                return;
            }
        }
        self.task.decompose(false);
        self.task.null_space(m, &mut self.e);
        self.basis.copy_from(&self.e);
    }

    /// The null basis at the current linearisation: P E orthonormalised (Gram-Schmidt).
    fn update_basis(&mut self) {
        let (n, r) = (self.n(), self.r());
        let tol = self.rank_tol;
        for c in 0..r {
            // P e = e - J^+ J e.
            let m = self.task.scaled.nrows();
            let mut je = [0.0; MAX_TASK];
            for (i, x) in je.iter_mut().enumerate().take(m) {
                *x = (0..n)
                    .map(|k| self.task.scaled[(i, k)] * self.e[(k, c)])
                    .sum();
            }
            apply(
                &self.task.scaled,
                &je[..m],
                tol,
                &mut self.task.svd,
                &mut self.tmp,
            );
            for k in 0..n {
                self.basis[(k, c)] = self.e[(k, c)] - self.tmp[k];
            }
            for prev in 0..c {
                let d: f64 = (0..n)
                    .map(|k| self.basis[(k, c)] * self.basis[(k, prev)])
                    .sum();
                for k in 0..n {
                    self.basis[(k, c)] -= d * self.basis[(k, prev)];
                }
            }
            let norm = (0..n)
                .map(|k| self.basis[(k, c)].powi(2))
                .sum::<f64>()
                .sqrt();
            if norm > 0.0 {
                for k in 0..n {
                    self.basis[(k, c)] /= norm;
                }
            }
        }
    }

    /// Linearise at (t, q); the task velocity with velocity-level feedback into `self.v`.
    fn linearise(&mut self, t: f64, q: &[f64]) -> (Goal, PathSample) {
        let (goal, s) = goal_at(self.robot, self.path, t);
        self.task.linearise(self.robot, &goal, q);
        let inv_l = self.task.inv_l();
        for (i, &row) in goal.rows.iter().enumerate() {
            let ff = if row < 3 {
                s.velocity[row] * inv_l
            } else {
                s.omega[row - 3]
            };
            self.v[i] = ff + self.k * self.task.residual[i];
        }
        (goal, s)
    }

    /// w = J^+ v + N a at (t, q) into `out` (a: r null-space velocities).
    fn nv_velocity(&mut self, t: f64, q: &[f64], a: &[f64], out: &mut [f64]) {
        let (goal, _) = self.linearise(t, q);
        let m = goal.dim();
        let v = self.v;
        apply(
            &self.task.scaled,
            &v[..m],
            self.rank_tol,
            &mut self.task.svd,
            out,
        );
        self.update_basis();
        for (c, ac) in a.iter().enumerate() {
            for (k, o) in out.iter_mut().enumerate() {
                *o += self.basis[(k, c)] * ac;
            }
        }
    }

    /// The rate of change D of the velocity field `field(t, q)` along the motion (q moving
    /// with qdot), by central differences (one-sided second order at the path's ends).
    fn along(
        &mut self,
        t: f64,
        q: &[f64],
        qdot: &[f64],
        field: &mut VelocityField<'_, 'a>,
    ) -> Vec<f64> {
        let n = q.len();
        let big_t = self.path.duration;
        let h = 1e-5 * big_t.max(1e-3);
        let mut eval = |s: &mut Self, dt: f64, out: &mut Vec<f64>| {
            for k in 0..n {
                s.qh[k] = q[k] + dt * qdot[k];
            }
            let qh = s.qh.clone();
            let mut o = std::mem::take(out);
            field(s, t + dt, &qh, &mut o);
            *out = o;
        };
        let (mut w0, mut w1, mut w2) = (
            std::mem::take(&mut self.w0),
            std::mem::take(&mut self.w1),
            std::mem::take(&mut self.w2),
        );
        let d: Vec<f64> = if t - h >= 0.0 && t + h <= big_t {
            eval(self, h, &mut w1);
            eval(self, -h, &mut w2);
            (0..n).map(|k| (w1[k] - w2[k]) / (2.0 * h)).collect()
        } else {
            let s = if t - h < 0.0 { 1.0 } else { -1.0 };
            eval(self, 0.0, &mut w0);
            eval(self, s * h, &mut w1);
            eval(self, 2.0 * s * h, &mut w2);
            (0..n)
                .map(|k| s * (-3.0 * w0[k] + 4.0 * w1[k] - w2[k]) / (2.0 * h))
                .collect()
        };
        self.w0 = w0;
        self.w1 = w1;
        self.w2 = w2;
        d
    }

    /// The initial state of a formulation from q0 and qdot0 (at t = 0), with E anchored
    /// at q0.
    fn initial(&mut self, form: Formulation, q0: &[f64], qdot0: &[f64]) -> Vec<f64> {
        self.anchor(0.0, q0);
        let n = q0.len();
        let r = self.r();
        let mut y: Vec<f64> = q0.to_vec();
        match form {
            Formulation::Direct => y.extend_from_slice(qdot0),
            Formulation::NullspaceVelocity => {
                for c in 0..r {
                    y.push((0..n).map(|k| self.basis[(k, c)] * qdot0[k]).sum());
                }
            }
            Formulation::Reduced => {
                let phi: f64 = (0..n).map(|k| self.e[(k, 0)] * q0[k]).sum();
                let phidot: f64 = (0..n).map(|k| self.e[(k, 0)] * qdot0[k]).sum();
                y.push(phi);
                y.push(phidot);
            }
        }
        y.push(0.0);
        y
    }

    /// The state derivative of a formulation; writes qdot (the joint velocity) too.
    fn rhs(
        &mut self,
        form: Formulation,
        t: f64,
        y: &[f64],
        dy: &mut [f64],
        qdot: &mut [f64],
    ) -> Result<(), PlanError> {
        let n = self.n();
        let r = self.r();
        let q = &y[..n];
        match form {
            Formulation::Direct => {
                qdot.copy_from_slice(&y[n..2 * n]);
                let (goal, s) = goal_at(self.robot, self.path, t);
                self.task.linearise(self.robot, &goal, q);
                let m = goal.dim();
                let mut a = [0.0; MAX_TASK];
                self.task.reference_acceleration(
                    self.robot,
                    &goal,
                    &s,
                    qdot,
                    (self.kp, self.kd),
                    &mut a[..m],
                );
                let (_, rest) = dy.split_at_mut(n);
                let (qddot, _) = rest.split_at_mut(n);
                apply(
                    &self.task.scaled,
                    &a[..m],
                    self.rank_tol,
                    &mut self.task.svd,
                    qddot,
                );
                dy[..n].copy_from_slice(qdot);
            }
            Formulation::NullspaceVelocity => {
                let a: Vec<f64> = y[n..n + r].to_vec();
                self.nv_velocity(t, q, &a, qdot);
                let basis = self.basis.clone();
                let qd = qdot.to_vec();
                let d = self.along(t, q, &qd, &mut |s, t, q, out| {
                    s.nv_velocity(t, q, &a, out);
                });
                dy[..n].copy_from_slice(qdot);
                for c in 0..r {
                    dy[n + c] = -(0..n).map(|k| basis[(k, c)] * d[k]).sum::<f64>();
                }
            }
            Formulation::Reduced => {
                let phidot = y[n + 1];
                let mvec: Vec<f64> = (0..n).map(|k| self.e[(k, 0)]).collect();
                let b = self.rr_velocity(t, q, &mvec, phidot, qdot)?;
                self.update_basis();
                let nvec: Vec<f64> = (0..n).map(|k| self.basis[(k, 0)]).collect();
                let qd = qdot.to_vec();
                let mut failed = false;
                let d = self.along(t, q, &qd, &mut |s, t, q, out| {
                    if s.rr_velocity(t, q, &mvec, phidot, out).is_err() {
                        failed = true;
                    }
                });
                if failed {
                    return Err(PlanError::RemovableSingularity { t });
                }
                let nb: f64 = nvec.iter().zip(&b).map(|(a, b)| a * b).sum();
                let nd: f64 = nvec.iter().zip(&d).map(|(a, b)| a * b).sum();
                if !(nb.abs() > 1e-12) {
                    return Err(PlanError::RemovableSingularity { t });
                }
                dy[..n].copy_from_slice(qdot);
                dy[n] = phidot;
                dy[n + 1] = -nd / nb;
            }
        }
        let last = dy.len() - 1;
        dy[last] = qdot.iter().map(|x| x * x).sum();
        Ok(())
    }

    /// RR: qdot = [J; m^T]^-1 [v; phidot] into `out`; returns b = [J; m^T]^-1 e_n.
    fn rr_velocity(
        &mut self,
        t: f64,
        q: &[f64],
        mvec: &[f64],
        phidot: f64,
        out: &mut [f64],
    ) -> Result<Vec<f64>, PlanError> {
        let (goal, _) = self.linearise(t, q);
        let m = goal.dim();
        let n = q.len();
        let mut a = vec![0.0; n * n];
        for i in 0..n {
            for c in 0..n {
                a[i * n + c] = if i < m {
                    self.task.scaled[(i, c)]
                } else {
                    mvec[c]
                };
            }
        }
        let mut rhs: Vec<f64> = (0..n)
            .map(|i| if i < m { self.v[i] } else { phidot })
            .collect();
        let mut a2 = a.clone();
        let det = crate::resolve::extended::eliminate(&mut a2, n, Some(&mut rhs));
        if !(det.abs() > 1e-14) {
            return Err(PlanError::RemovableSingularity { t });
        }
        out.copy_from_slice(&rhs);
        let mut e = vec![0.0; n];
        e[n - 1] = 1.0;
        crate::resolve::extended::eliminate(&mut a, n, Some(&mut e));
        Ok(e)
    }
}

/// The goal of the robot's task at time t of the path (the path's orientation).
pub fn goal_at(robot: &Robot, path: &TaskPath, t: f64) -> (Goal, PathSample) {
    let angular = robot.task.rows(robot.space).iter().any(|&r| r >= 3);
    let s = path.sample(t, angular);
    (Goal::for_task(robot, s.position, Some(s.rotation)), s)
}

/// The minimum-norm joint velocity J^+ xdot at (t, q) (no feedback).
pub fn pinv_velocity(k: &mut PlanOde, t: f64, q: &[f64], out: &mut [f64]) {
    let gain = k.k;
    k.k = 0.0;
    let (goal, _) = k.linearise(t, q);
    k.k = gain;
    let v = k.v;
    let m = goal.dim();
    let mut a = [0.0; MAX_TASK * MAX_TASK];
    let mut y = v;
    if certified_solve(&k.task.scaled, k.rank_tol, &mut a, &mut y[..m]) {
        crate::resolve::pinv::transpose_times(&k.task.scaled, &y[..m], out);
    } else {
        apply(&k.task.scaled, &v[..m], k.rank_tol, &mut k.task.svd, out);
    }
}

/// Integrate a formulation from (q0, qdot0) over the path's duration. `record` keeps
/// every accepted step.
pub fn ibvp(
    k: &mut PlanOde,
    form: Formulation,
    q0: &[f64],
    qdot0: &[f64],
    record: bool,
) -> Result<Motion, PlanError> {
    if form == Formulation::Reduced && k.r() != 1 && k.n() > 0 {
        let r = k.robot.dof() as isize - goal_at(k.robot, k.path, 0.0).0.dim() as isize;
        if r != 1 {
            return Err(PlanError::NotRedundantByOne(r));
        }
    }
    let mut y = k.initial(form, q0, qdot0);
    let n = k.n();
    let mut qdot = vec![0.0; n];
    let mut motion = Motion {
        t: Vec::new(),
        q: Vec::new(),
        qdot: Vec::new(),
        cost: 0.0,
        q_end: Vec::new(),
        qdot_end: Vec::new(),
        alpha_end: Vec::new(),
        max_position_error: 0.0,
        max_orientation_error: 0.0,
    };
    let mut ode = OdeScratch::default();
    let mut failure: Option<PlanError> = None;
    let cell = std::cell::RefCell::new(k);
    let mut dq_obs = vec![0.0; n];
    let mut dy_obs = vec![0.0; y.len()];
    let integrator = cell.borrow().integrator;
    let duration = cell.borrow().path.duration;
    let result = integrate(
        &mut y,
        0.0,
        duration,
        integrator,
        &mut ode,
        |t, y, dy| cell.borrow_mut().rhs(form, t, y, dy, &mut qdot),
        |t, y| {
            if !record && t < duration {
                return Control::Continue;
            }
            let mut k = cell.borrow_mut();
            if let Err(e) = k.rhs(form, t, y, &mut dy_obs, &mut dq_obs) {
                failure = Some(e);
                return Control::Stop;
            }
            let (goal, _) = goal_at(k.robot, k.path, t);
            let robot = k.robot;
            let res = k.task.linearise(robot, &goal, &y[..n]);
            motion.max_position_error = motion.max_position_error.max(res.position);
            motion.max_orientation_error = motion.max_orientation_error.max(res.orientation);
            if record {
                motion.t.push(t);
                motion.q.push(y[..n].to_vec());
                motion.qdot.push(dq_obs.clone());
            }
            Control::Continue
        },
    );
    let k = cell.into_inner();
    match result {
        Ok(_) => {}
        Err(IntegrateError::Rhs(e)) => return Err(e),
        Err(e) => return Err(PlanError::Integration(e.to_string())),
    }
    if let Some(e) = failure {
        return Err(e);
    }
    motion.cost = *y.last().expect("cost state");
    motion.q_end = y[..n].to_vec();
    motion.qdot_end = dq_obs.clone();
    // The null-space velocity at the end, in the basis continued from the start.
    let (goal, _) = goal_at(k.robot, k.path, duration);
    k.task.linearise(k.robot, &goal, &motion.q_end);
    k.update_basis();
    motion.alpha_end = (0..k.r())
        .map(|c| (0..n).map(|j| k.basis[(j, c)] * motion.qdot_end[j]).sum())
        .collect();
    Ok(motion)
}

/// The null basis at (t, q) continued from the anchored E (n x r).
pub fn basis_at(k: &mut PlanOde, t: f64, q: &[f64]) -> DMatrix<f64> {
    let (goal, _) = goal_at(k.robot, k.path, t);
    k.task.linearise(k.robot, &goal, q);
    k.update_basis();
    k.basis.clone()
}

/// The pseudo-inverse motion qdot = J^+ (xdot + K e) from q0 over `cycles` cycles (the
/// last cycle recorded); the cost of each cycle.
pub fn pinv_motion(
    k: &mut PlanOde,
    q0: &[f64],
    cycles: usize,
    settle: f64,
) -> Result<(Motion, Vec<f64>), PlanError> {
    let n = k.n();
    let mut y: Vec<f64> = q0.to_vec();
    y.push(0.0);
    let mut ode = OdeScratch::default();
    let mut costs = Vec::new();
    let duration = k.path.duration;
    let integrator = k.integrator;
    let mut motion = None;
    for cycle in 0..cycles.max(1) {
        let start: Vec<f64> = y[..n].to_vec();
        y[n] = 0.0;
        let mut rec = Motion {
            t: Vec::new(),
            q: Vec::new(),
            qdot: Vec::new(),
            cost: 0.0,
            q_end: Vec::new(),
            qdot_end: Vec::new(),
            alpha_end: Vec::new(),
            max_position_error: 0.0,
            max_orientation_error: 0.0,
        };
        let cell = std::cell::RefCell::new(&mut *k);
        let mut qd = vec![0.0; n];
        let mut qd_obs = vec![0.0; n];
        integrate(
            &mut y,
            0.0,
            duration,
            integrator,
            &mut ode,
            |t, y, dy| -> Result<(), PlanError> {
                let mut k = cell.borrow_mut();
                let (goal, _) = k.linearise(t, &y[..n]);
                let m = goal.dim();
                let v = k.v;
                let tol = k.rank_tol;
                let task = &mut k.task;
                apply(&task.scaled, &v[..m], tol, &mut task.svd, &mut qd);
                dy[..n].copy_from_slice(&qd);
                dy[n] = qd.iter().map(|x| x * x).sum();
                Ok(())
            },
            |t, y| {
                let mut k = cell.borrow_mut();
                let (goal, _) = k.linearise(t, &y[..n]);
                let m = goal.dim();
                let v = k.v;
                let tol = k.rank_tol;
                let res = k.task.residual;
                let _ = res;
                let task = &mut k.task;
                apply(&task.scaled, &v[..m], tol, &mut task.svd, &mut qd_obs);
                let r = {
                    let g = goal_at(k.robot, k.path, t).0;
                    let robot = k.robot;
                    k.task.linearise(robot, &g, &y[..n])
                };
                rec.max_position_error = rec.max_position_error.max(r.position);
                rec.max_orientation_error = rec.max_orientation_error.max(r.orientation);
                rec.t.push(t);
                rec.q.push(y[..n].to_vec());
                rec.qdot.push(qd_obs.clone());
                Control::Continue
            },
        )
        .map_err(|e| match e {
            IntegrateError::Rhs(e) => e,
            other => PlanError::Integration(other.to_string()),
        })?;
        rec.cost = y[n];
        rec.q_end = y[..n].to_vec();
        rec.qdot_end = qd_obs.clone();
        costs.push(y[n]);
        motion = Some(rec);
        let drift: f64 = (0..n)
            .map(|i| {
                crate::model::joint_space::wrap_if_unlimited(k.robot, i, y[i] - start[i]).powi(2)
            })
            .sum::<f64>()
            .sqrt();
        if cycle > 0 && drift < settle {
            break;
        }
    }
    Ok((motion.expect("at least one cycle"), costs))
}
