//! Null-space projection of objective gradients: qdot = J^+ v + k (I - J^+ J) grad H,
//! the pseudo-inverse velocity plus the self-motion that climbs H fastest (Liegeois).
//! The objectives and their weights are in [`super::objectives`]; k is the gain (1/s).

// Small dense kernels: joint and row indices read clearer than iterator chains.
#![allow(clippy::needless_range_loop)]

use super::objectives::gradient;
use super::pinv::apply;
use super::{Resolver, StepInfo};
use crate::task::Goal;
use crate::task::step::MAX_TASK;

pub(super) fn step(
    r: &mut Resolver,
    goal: &Goal,
    q: &[f64],
    v: &[f64],
    qdot: &mut [f64],
) -> StepInfo {
    let tol = r.opts.rank_tol;
    let n = q.len();
    let rank_deficient = apply(&r.task.scaled, v, tol, &mut r.task.svd, qdot);
    gradient(r, goal, q);
    // P g = g - J^+ (J g).
    let m = r.task.scaled.nrows();
    let mut jg = [0.0; MAX_TASK];
    for (i, x) in jg.iter_mut().enumerate().take(m) {
        *x = (0..n).map(|c| r.task.scaled[(i, c)] * r.grad[c]).sum();
    }
    apply(
        &r.task.scaled,
        &jg[..m],
        tol,
        &mut r.task.svd,
        &mut r.tmp[..n],
    );
    let k = r.opts.nullspace_gain;
    for c in 0..n {
        qdot[c] += k * (r.grad[c] - r.tmp[c]);
    }
    StepInfo {
        rank_deficient,
        ..StepInfo::default()
    }
}
