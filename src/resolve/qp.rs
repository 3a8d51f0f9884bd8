//! The bounded QP step (clarabel):
//!
//!   minimise 1/2 qdot^T W qdot + 1/2 rho |s|^2,  s = v - J qdot (the task's slack)
//!   subject to lb_i <= qdot_i <= ub_i                (velocity and position limits)
//!              -grad c^T qdot <= xi (c - c_s) / (c_i - c_s)   when c < c_i
//!
//! solved with the slack substituted: P = W + rho J^T J, q = -rho J^T v, so that the
//! problem has n variables and 2n + 1 inequalities (the damper row is kept, loose, when
//! no obstacle is near, so that the pattern never changes and clarabel's factorisation
//! is set up once per resolver and updated in place each step).
//!
//! with lb_i = max(-vmax_i, beta (lower_i - q_i) / dt) and ub_i likewise: a joint may
//! cover at most the fraction beta of its remaining range in one control step dt, so a
//! step of explicit Euler (the per-step controller's zero-order hold) never crosses a
//! limit. The last row is the velocity damper of the closest link-obstacle pair (c its
//! clearance, c_i the influence distance, c_s the safety distance, xi the approach speed
//! at c_i). rho weighs the slack heavily: the task is met whenever the bounds allow, and
//! |s| says how much of it was given up otherwise.

// Small dense kernels: joint and row indices read clearer than iterator chains.
#![allow(clippy::needless_range_loop)]

use super::{ResolveError, Resolver, StepInfo, Weights};
use crate::collision::{clearance, clearance_gradient};
use crate::dynamics::inertia_matrix;
use crate::qp::{Pattern, Qp};

/// The solver, set up once per resolver with the problem's fixed pattern, then updated
/// in place each step.
pub type QpState = Qp;

/// The velocity bounds of joint i at q for a control step dt.
pub fn bounds(r: &Resolver, q: &[f64], dt: f64, i: usize) -> (f64, f64) {
    let l = &r.robot.chain.joints()[i].limits;
    let beta = r.opts.qp.limit_gain;
    let vmax = l.velocity;
    let lo = (-vmax).max(beta * (l.lower - q[i]) / dt);
    let hi = vmax.min(beta * (l.upper - q[i]) / dt);
    // Already beyond a limit (a start outside it): move back, never further out.
    (lo.min(hi.max(0.0)), hi.max(lo.min(0.0)))
}

pub(super) fn step(
    r: &mut Resolver,
    q: &[f64],
    v: &[f64],
    dt: f64,
    qdot: &mut [f64],
) -> Result<StepInfo, ResolveError> {
    let (m, n) = r.task.scaled.shape();
    let o = r.opts.qp;
    if matches!(r.opts.weights, Weights::Inertia) {
        inertia_matrix(&r.robot.chain, q, &mut r.crba, &mut r.h);
    }
    let rows = 2 * n + 1;
    let mut damper_row = [0.0; 64];
    let mut damper_bound = 1e6;
    if let Some(scene) = r.scene {
        let c = clearance(r.robot, scene, &r.task.data, o.influence);
        if c.link.is_some() && c.value < o.influence {
            clearance_gradient(r.robot, &c, &r.task.data, &mut r.grad);
            for i in 0..n {
                damper_row[i] = -r.grad[i];
            }
            damper_bound = o.damper_speed * (c.value - o.safety) / (o.influence - o.safety);
        }
    }
    let weights = &r.opts.weights;
    let h = &r.h;
    let j = &r.task.scaled;
    let rho = o.slack_weight;
    let p_at = |i: usize, k: usize| -> f64 {
        let w = match weights {
            Weights::Uniform => f64::from(u8::from(i == k)),
            Weights::Joints(w) => {
                if i == k {
                    w[i]
                } else {
                    0.0
                }
            }
            Weights::Inertia => h[(i, k)],
        };
        w + rho * (0..m).map(|t| j[(t, i)] * j[(t, k)]).sum::<f64>()
    };
    let a_at = |row: usize, col: usize| {
        if row < n {
            f64::from(u8::from(col == row))
        } else if row < 2 * n {
            -f64::from(u8::from(col == row - n))
        } else {
            damper_row[col]
        }
    };
    let mut qlin = vec![0.0; n];
    for (c, x) in qlin.iter_mut().enumerate() {
        *x = -rho * (0..m).map(|t| j[(t, c)] * v[t]).sum::<f64>();
    }
    let mut lo = [0.0; 64];
    let mut hi = [0.0; 64];
    let mut b = vec![0.0; rows];
    for i in 0..n {
        (lo[i], hi[i]) = bounds(r, q, dt, i);
        b[i] = hi[i];
        b[n + i] = -lo[i];
    }
    b[2 * n] = damper_bound;
    let qp_error = |e: crate::qp::QpError| ResolveError::Qp(e.to_string());
    match r.qp.as_mut() {
        Some(state) => state.update(p_at, &qlin, a_at, &b).map_err(qp_error)?,
        None => {
            let p = Pattern::from_columns(n, n, |c| (0..=c).collect());
            let a = Pattern::from_columns(rows, n, |c| vec![c, n + c, 2 * n]);
            r.qp = Some(Qp::new(p, p_at, &qlin, a, a_at, &b).map_err(qp_error)?);
        }
    }
    let state = r.qp.as_mut().expect("set up");
    let x = state.solve().map_err(qp_error)?;
    for i in 0..n {
        // The solver meets the bounds to its tolerance: project onto them exactly.
        qdot[i] = x[i].clamp(lo[i], hi[i]);
    }
    let mut slack2 = 0.0;
    for t in 0..m {
        let s = v[t] - (0..n).map(|c| j[(t, c)] * qdot[c]).sum::<f64>();
        slack2 += s * s;
    }
    Ok(StepInfo {
        slack: slack2.sqrt(),
        ..StepInfo::default()
    })
}
