//! The per-step torque QP (clarabel), one of the seed's open problems: at every control
//! step dt the joint acceleration qddot minimises
//!
//!   |W^1/2 (tau - mid)|^2 + rho |J qddot - b|^2,   tau = H qddot + c + g
//!
//! (W = 1 / half the torque range squared, b the task acceleration with PD feedback)
//! subject to
//!
//! - torque limits: tau- <= H qddot + c + g <= tau+;
//! - velocity and position limits on the next step: with semi-implicit Euler
//!   (qdot' = qdot + dt qddot, q' = q + dt qdot'), lb <= qdot' <= ub where
//!   ub = min(vmax, beta (upper - q) / dt) and lb likewise, so that q' never crosses a
//!   limit (beta the fraction of the remaining range allowed per step).
//!
//! The task is met whenever the limits allow; otherwise the slack J qddot - b says how
//! much was given up. When no acceleration meets every limit (the torques cannot stop
//! the arm in time) the step fails and the run ends with that status.

use super::local::{Accel, TorqueError, Watch, goal_at};
use super::{TorqueMethod, TorqueOptions, TorqueResult, TorqueStatus};
use crate::model::Robot;
use crate::qp::{Pattern, Qp, QpError};
use crate::task::path::TaskPath;
use crate::task::step::MAX_TASK;

/// Weight of the task against the torque norm.
const RHO: f64 = 1e8;

/// Fraction of the remaining range a joint may cover in one step.
const BETA: f64 = 0.5;

/// Simulate the torque QP from (q0, qdot0) along the path with control step dt.
pub fn simulate(
    robot: &Robot,
    path: &TaskPath,
    q0: &[f64],
    qdot0: &[f64],
    opts: &TorqueOptions,
) -> Result<TorqueResult, TorqueError> {
    let n = robot.dof();
    let dt = opts.control_step;
    if !(dt > 0.0 && dt <= path.duration) {
        return Err(TorqueError::Options(format!(
            "the control step must be in (0, {}] s, found {dt}",
            path.duration
        )));
    }
    let mut acc = Accel::new(robot, path, opts.kp, opts.kv);
    let mut watch = Watch::new(robot, TorqueMethod::Qp);
    let (mut q, mut qd) = (q0.to_vec(), qdot0.to_vec());
    let steps = (path.duration / dt).ceil() as usize;
    let h = path.duration / steps as f64;
    let mut b = [0.0; MAX_TASK];
    let mut qdd = vec![0.0; n];
    let mut tau = vec![0.0; n];
    let mut solver: Option<Qp> = None;
    let mut cost = 0.0;
    let mut cost_v = 0.0;
    let joints = robot.chain.joints();
    for k in 0..=steps {
        let t = k as f64 * h;
        let err = acc.prepare(t, &q, &qd, &mut b);
        let m = goal_at(robot, path, t).0.dim();
        // P = H^T W H + rho J^T J (upper triangle), lin = H^T W (bias - mid) - rho J^T b.
        let w: Vec<f64> = (0..n).map(|i| 1.0 / acc.half[i].powi(2)).collect();
        let j = &acc.task.scaled;
        let hm = &acc.h;
        let p_at = |r: usize, c: usize| -> f64 {
            let hw: f64 = (0..n).map(|i| hm[(i, r)] * w[i] * hm[(i, c)]).sum();
            hw + RHO * (0..m).map(|t| j[(t, r)] * j[(t, c)]).sum::<f64>()
        };
        let lin: Vec<f64> = (0..n)
            .map(|c| {
                (0..n)
                    .map(|i| hm[(i, c)] * w[i] * (acc.bias[i] - acc.mid[i]))
                    .sum::<f64>()
                    - RHO * (0..m).map(|t| j[(t, c)] * b[t]).sum::<f64>()
            })
            .collect();
        // Rows: H qdd <= tau+ - bias; -H qdd <= bias - tau-; dt qdd <= ub - qd;
        // -dt qdd <= qd - lb.
        let rows = 4 * n;
        let mut rhs = vec![0.0; rows];
        for i in 0..n {
            let l = &joints[i].limits;
            // The solver meets its bounds to its tolerance: give it a margin inside them.
            let e = l.effort * (1.0 - 1e-6);
            rhs[i] = e - acc.bias[i];
            rhs[n + i] = acc.bias[i] + e;
            let ub = l.velocity.min(BETA * (l.upper - q[i]) / h) - 1e-9;
            let lb = (-l.velocity).max(BETA * (l.lower - q[i]) / h) + 1e-9;
            rhs[2 * n + i] = ub - qd[i];
            rhs[3 * n + i] = qd[i] - lb;
        }
        let a_at = |r: usize, c: usize| -> f64 {
            if r < n {
                hm[(r, c)]
            } else if r < 2 * n {
                -hm[(r - n, c)]
            } else if r < 3 * n {
                if r - 2 * n == c { h } else { 0.0 }
            } else if r - 3 * n == c {
                -h
            } else {
                0.0
            }
        };
        let rhs_clean: Vec<f64> = rhs
            .iter()
            .map(|v| if v.is_finite() { *v } else { 1e12 })
            .collect();
        let integration = |e: QpError| TorqueError::Integration(e.to_string());
        match solver.as_mut() {
            Some(s) => s
                .update(p_at, &lin, a_at, &rhs_clean)
                .map_err(integration)?,
            None => {
                let p = Pattern::from_columns(n, n, |c| (0..=c).collect());
                let a = Pattern::from_columns(rows, n, |_| (0..rows).collect());
                let s = Qp::new(p, p_at, &lin, a, a_at, &rhs_clean);
                solver = Some(s.map_err(integration)?);
            }
        }
        let s = solver.as_mut().expect("set up above");
        let x = match s.solve() {
            Ok(x) => x,
            Err(e) => {
                let mut out = watch.out;
                out.status = TorqueStatus::Failed;
                out.message = Some(format!(
                    "at t = {t:.4} s no acceleration meets every limit ({e}): the torques cannot hold the arm within its limits"
                ));
                out.int_tau2 = cost;
                out.int_qdot2 = cost_v;
                return Ok(out);
            }
        };
        qdd.copy_from_slice(&x[..n]);
        // Meet the bounds exactly (the solver meets them to its tolerance): clip the next
        // velocity into its box, and the torques into theirs.
        for i in 0..n {
            let l = &joints[i].limits;
            let ub = l.velocity.min(BETA * (l.upper - q[i]) / h);
            let lb = (-l.velocity).max(BETA * (l.lower - q[i]) / h);
            let next = (qd[i] + h * qdd[i]).clamp(lb, ub);
            qdd[i] = (next - qd[i]) / h;
        }
        acc.torque(&qdd, &mut tau);
        for i in 0..n {
            tau[i] = tau[i].clamp(-joints[i].limits.effort, joints[i].limits.effort);
        }
        let links = acc.task.data.points.clone();
        watch.observe(t, &q, &qd, &tau, err, &links);
        if k == steps {
            break;
        }
        cost += h * tau.iter().map(|x| x * x).sum::<f64>();
        cost_v += h * qd.iter().map(|x| x * x).sum::<f64>();
        for i in 0..n {
            qd[i] += h * qdd[i];
            q[i] += h * qd[i];
        }
    }
    let mut out = watch.out;
    out.int_tau2 = cost;
    out.int_qdot2 = cost_v;
    if out.unstable_at.is_some() {
        out.status = TorqueStatus::Unstable;
    }
    Ok(out)
}
