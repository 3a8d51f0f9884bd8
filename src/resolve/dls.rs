//! Damped least squares: qdot = J^T (J J^T + lambda^2 I)^-1 v, the velocity that
//! minimises |J qdot - v|^2 + lambda^2 |qdot|^2. The damping is zero while sigma_min of
//! the unit-free task Jacobian is at least the threshold eps and grows as
//! lambda^2 = lambda_max^2 (1 - (sigma_min / eps)^2) below it (Nakamura and Hanafusa),
//! so the step is the exact pseudo-inverse away from singularities and bounded near
//! them. sigma_min^2 is the smallest eigenvalue of J J^T, found by inverse iteration
//! warm-started from the last step's eigenvector.

use super::{Resolver, StepInfo};
use crate::task::cholesky;
use crate::task::step::{MAX_TASK, PIVOT_TOL};

/// The smallest eigenvalue of the SPD matrix whose Cholesky factor is `l` (row-major
/// m x m), by three steps of inverse iteration from `x` (updated to the eigenvector).
fn smallest_eigenvalue(a: &[f64], l: &[f64], m: usize, x: &mut [f64]) -> f64 {
    let norm = |x: &[f64]| x.iter().map(|v| v * v).sum::<f64>().sqrt();
    if !(norm(x) > 0.0) {
        x.fill(0.0);
        x[0] = 1.0;
    }
    for _ in 0..3 {
        cholesky::solve(l, m, x);
        let n = norm(x);
        if !(n.is_finite() && n > 0.0) {
            x.fill(0.0);
            x[0] = 1.0;
            return 0.0;
        }
        x.iter_mut().for_each(|v| *v /= n);
    }
    // Rayleigh quotient with the full matrix (lower triangle stored in `a`).
    let mut q = 0.0;
    for i in 0..m {
        for k in 0..m {
            let aik = if k <= i { a[i * m + k] } else { a[k * m + i] };
            q += x[i] * aik * x[k];
        }
    }
    q.max(0.0)
}

pub(super) fn step(r: &mut Resolver, v: &[f64], qdot: &mut [f64]) -> StepInfo {
    let j = &r.task.scaled;
    let (m, n) = j.shape();
    let js = j.as_slice();
    let mut a = [0.0; MAX_TASK * MAX_TASK];
    for c in 0..n {
        let col = &js[c * m..c * m + m];
        for i in 0..m {
            for k in 0..=i {
                a[i * m + k] += col[i] * col[k];
            }
        }
    }
    let mut l = a;
    let sigma = if cholesky::factor(&mut l[..m * m], m, PIVOT_TOL) {
        smallest_eigenvalue(&a[..m * m], &l[..m * m], m, &mut r.eig).sqrt()
    } else {
        0.0
    };
    let eps = r.opts.dls_threshold;
    let lambda2 = if sigma >= eps {
        0.0
    } else {
        r.opts.dls_lambda.powi(2) * (1.0 - (sigma / eps).powi(2))
    };
    if lambda2 > 0.0 {
        l = a;
        for i in 0..m {
            l[i * m + i] += lambda2;
        }
        // J J^T + lambda^2 I is positive definite for lambda > 0.
        let ok = cholesky::factor(&mut l[..m * m], m, 0.0);
        debug_assert!(ok);
    }
    let mut y = [0.0; MAX_TASK];
    y[..m].copy_from_slice(&v[..m]);
    cholesky::solve(&l[..m * m], m, &mut y[..m]);
    super::pinv::transpose_times(j, &y[..m], qdot);
    StepInfo {
        damping: lambda2.sqrt(),
        ..StepInfo::default()
    }
}
