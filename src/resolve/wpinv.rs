//! The weighted pseudo-inverse qdot = W^-1 J^T (J W^-1 J^T)^-1 v: the velocity of least
//! qdot^T W qdot that meets the task. With W = L L^T it is L^-T (J L^-T)^+ v, so the
//! unweighted step serves: for joint weights L = diag(sqrt(w)); for W = H(q) (the inertia
//! matrix, minimum kinetic energy) L is its Cholesky factor.

// Small dense kernels: joint and row indices read clearer than iterator chains.
#![allow(clippy::needless_range_loop)]

use super::pinv::apply;
use super::{ResolveError, Resolver, StepInfo, Weights};
use crate::dynamics::inertia_matrix;
use crate::task::cholesky;

pub(super) fn step(
    r: &mut Resolver,
    q: &[f64],
    v: &[f64],
    qdot: &mut [f64],
) -> Result<StepInfo, ResolveError> {
    let tol = r.opts.rank_tol;
    let (m, n) = r.task.scaled.shape();
    let rank_deficient = match &r.opts.weights {
        Weights::Uniform => apply(&r.task.scaled, v, tol, &mut r.task.svd, qdot),
        Weights::Joints(w) => {
            for c in 0..n {
                let s = 1.0 / w[c].sqrt();
                for i in 0..m {
                    r.jw[(i, c)] = r.task.scaled[(i, c)] * s;
                }
            }
            let d = apply(&r.jw, v, tol, &mut r.task.svd, qdot);
            for c in 0..n {
                qdot[c] /= w[c].sqrt();
            }
            d
        }
        Weights::Inertia => {
            inertia_matrix(&r.robot.chain, q, &mut r.crba, &mut r.h);
            let l = r.h.as_mut_slice();
            if !cholesky::factor(l, n, 1e-14) {
                return Err(ResolveError::SingularInertia);
            }
            // Row i of J L^-T is (L^-1 J_i^T)^T: forward substitution per row.
            for i in 0..m {
                for c in 0..n {
                    let mut s = r.task.scaled[(i, c)];
                    for k in 0..c {
                        s -= l[c * n + k] * r.jw[(i, k)];
                    }
                    r.jw[(i, c)] = s / l[c * n + c];
                }
            }
            let d = apply(&r.jw, v, tol, &mut r.task.svd, qdot);
            // qdot = L^-T z: back substitution.
            for c in (0..n).rev() {
                let mut s = qdot[c];
                for k in c + 1..n {
                    s -= l[k * n + c] * qdot[k];
                }
                qdot[c] = s / l[c * n + c];
            }
            d
        }
    };
    Ok(StepInfo {
        rank_deficient,
        ..StepInfo::default()
    })
}
