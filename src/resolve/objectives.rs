//! Objectives H(q) the null-space method climbs, and their gradients (per joint, in the
//! joint's unit): each is maximised.
//!
//! - joint limits: H = -sum over bounded joints of ((q_i - mid_i) / range_i)^2, largest
//!   at the middle of every range;
//! - manipulability: H = w = sqrt(det(J J^T)) of the unit-free task Jacobian, with
//!   dw/dq_k = sum_i (prod_{j != i} sigma_j) u_i^T (dJ/dq_k) v_i (well defined at a
//!   singularity, where one sigma is zero), from the analytic dJ/dq_k
//!   ([`crate::kinematics::jacobian_derivative`]);
//! - clearance: H = the clearance c while it is below the influence distance d, its
//!   gradient weighted by (1 - c / d), so that near obstacles push and far ones do not.

use super::Resolver;
use crate::collision::{clearance, clearance_gradient};
use crate::kinematics::jacobian_derivative;
use crate::task::Goal;

/// grad H of the weighted objectives at q (linearised in `r.task`) into `r.grad`.
pub(crate) fn gradient(r: &mut Resolver, goal: &Goal, q: &[f64]) {
    let o = r.opts.objectives;
    let n = q.len();
    r.grad.fill(0.0);
    if o.joint_limits != 0.0 {
        for (i, j) in r.robot.chain.joints().iter().enumerate() {
            let l = &j.limits;
            if l.is_bounded() && l.upper > l.lower {
                let mid = 0.5 * (l.lower + l.upper);
                let range = l.upper - l.lower;
                r.grad[i] += o.joint_limits * (-2.0 * (q[i] - mid) / (range * range));
            }
        }
    }
    if o.manipulability != 0.0 {
        manipulability_gradient(r, goal);
        for i in 0..n {
            r.grad[i] += o.manipulability * r.tmp[i];
        }
    }
    if o.clearance != 0.0
        && let Some(scene) = r.scene
    {
        let d = o.influence;
        let c = clearance(r.robot, scene, &r.task.data, d);
        if c.link.is_some() && c.value < d {
            clearance_gradient(r.robot, &c, &r.task.data, &mut r.tmp[..n]);
            let w = o.clearance * (1.0 - c.value / d).clamp(0.0, 1.0);
            for i in 0..n {
                r.grad[i] += w * r.tmp[i];
            }
        }
    }
}

/// dw/dq of the manipulability of the unit-free task Jacobian into `r.tmp[..n]`.
pub(crate) fn manipulability_gradient(r: &mut Resolver, goal: &Goal) {
    let t = &mut r.task;
    let (m, n) = t.scaled.shape();
    t.svd.decompose_warm(&t.scaled);
    let inv_l = t.inv_l();
    let sigma: Vec<f64> = (0..m).map(|k| t.svd.sigma(k)).collect();
    for k in 0..n {
        jacobian_derivative(
            &r.robot.chain,
            &t.data.frames,
            &t.data.tool,
            &t.data.jac,
            k,
            &mut r.dj,
        );
        let mut dw = 0.0;
        for (a, &s_a) in sigma.iter().enumerate() {
            let others: f64 = sigma
                .iter()
                .enumerate()
                .filter(|(b, _)| *b != a)
                .map(|(_, s)| s)
                .product();
            if others == 0.0 {
                continue;
            }
            let c = t.svd.order[a];
            // d sigma_a = u_a^T dJ v_a with u_a = w_a / sigma_a (w_a = J v_a); an exactly
            // zero sigma_a leaves u_a undefined, and its term is left out.
            let mut term = 0.0;
            for (i, &row) in goal.rows.iter().enumerate() {
                let scale = Goal::row_scale(row, inv_l);
                let mut dj_v = 0.0;
                for col in 0..n {
                    dj_v += r.dj[(row, col)] * scale * t.svd.v[(col, c)];
                }
                term += t.svd.w[(i, c)] * dj_v;
            }
            if s_a > 0.0 {
                dw += others * term / s_a;
            }
        }
        r.tmp[k] = dw;
    }
}
