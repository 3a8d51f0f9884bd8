//! The Moore-Penrose pseudo-inverse step qdot = J^+ v, with a rank tolerance.
//!
//! When J J^T is certified well conditioned (its smallest eigenvalue is at least
//! 1 / trace((J J^T)^-1), and that bound clears the tolerance squared) the step is
//! J^T (J J^T)^-1 v by Cholesky, a few hundred flops. Otherwise it is the truncated SVD
//! sum over sigma_i > tol of (u_i . v / sigma_i) v_i, warm-started from the last
//! decomposition, so that a singular or near-singular J gives the minimum-norm
//! least-squares velocity instead of a blow-up.

use nalgebra::DMatrix;

use super::{Resolver, StepInfo};
use crate::kinematics::SvdScratch;
use crate::task::cholesky;
use crate::task::step::{MAX_TASK, PIVOT_TOL};

/// Factor A = J J^T into `a` (row-major m x m) and, when A is certified to have its
/// smallest eigenvalue above `tol^2`, solve A y = `y` in place. False (y untouched) when
/// it is not certified.
pub(crate) fn certified_solve(
    j: &DMatrix<f64>,
    tol: f64,
    a: &mut [f64; MAX_TASK * MAX_TASK],
    y: &mut [f64],
) -> bool {
    let (m, n) = j.shape();
    let js = j.as_slice();
    a[..m * m].fill(0.0);
    for c in 0..n {
        let col = &js[c * m..c * m + m];
        for i in 0..m {
            for k in 0..=i {
                a[i * m + k] += col[i] * col[k];
            }
        }
    }
    if !cholesky::factor(&mut a[..m * m], m, PIVOT_TOL) {
        return false;
    }
    // trace(A^-1) = |L^-1|_F^2: invert the triangular factor column by column.
    let mut trace = 0.0;
    let mut col = [0.0; MAX_TASK];
    for e in 0..m {
        for i in 0..m {
            let mut s = if i == e { 1.0 } else { 0.0 };
            for k in e..i {
                s -= a[i * m + k] * col[k];
            }
            col[i] = if i < e { 0.0 } else { s / a[i * m + i] };
        }
        trace += col[e..m].iter().map(|x| x * x).sum::<f64>();
    }
    if !(1.0 / trace > tol * tol) {
        return false;
    }
    cholesky::solve(&a[..m * m], m, &mut y[..m]);
    true
}

/// qdot = J^T y.
pub(crate) fn transpose_times(j: &DMatrix<f64>, y: &[f64], qdot: &mut [f64]) {
    let (m, n) = j.shape();
    let js = j.as_slice();
    for c in 0..n {
        qdot[c] = js[c * m..c * m + m].iter().zip(y).map(|(a, b)| a * b).sum();
    }
}

/// The truncated-SVD pseudo-inverse times v into `qdot` (from a warm decomposition).
pub(crate) fn svd_solve(
    j: &DMatrix<f64>,
    v: &[f64],
    tol: f64,
    svd: &mut SvdScratch,
    qdot: &mut [f64],
) {
    svd.decompose_warm(j);
    let (m, n) = j.shape();
    qdot[..n].fill(0.0);
    for k in 0..m.min(n) {
        let s = svd.sigma(k);
        if !(s > tol) {
            break;
        }
        let c = svd.order[k];
        let coef = (0..m).map(|i| svd.w[(i, c)] * v[i]).sum::<f64>() / (s * s);
        for (i, q) in qdot.iter_mut().enumerate().take(n) {
            *q += coef * svd.v[(i, c)];
        }
    }
}

/// J^+ v into `qdot`; true when it took the truncated SVD.
pub(crate) fn apply(
    j: &DMatrix<f64>,
    v: &[f64],
    tol: f64,
    svd: &mut SvdScratch,
    qdot: &mut [f64],
) -> bool {
    let m = j.nrows();
    let mut a = [0.0; MAX_TASK * MAX_TASK];
    let mut y = [0.0; MAX_TASK];
    y[..m].copy_from_slice(&v[..m]);
    if certified_solve(j, tol, &mut a, &mut y) {
        transpose_times(j, &y[..m], qdot);
        false
    } else {
        svd_solve(j, v, tol, svd, qdot);
        true
    }
}

pub(super) fn step(r: &mut Resolver, v: &[f64], qdot: &mut [f64]) -> StepInfo {
    let tol = r.opts.rank_tol;
    let t = &mut r.task;
    let rank_deficient = apply(&t.scaled, v, tol, &mut t.svd, qdot);
    StepInfo {
        rank_deficient,
        ..StepInfo::default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn both_paths_give_the_pseudo_inverse() {
        let j = DMatrix::from_row_slice(2, 3, &[1.0, 2.0, 3.0, -1.0, 0.5, 2.0]);
        let v = [0.3, -0.7];
        let want =
            j.clone().pseudo_inverse(1e-14).unwrap() * nalgebra::DVector::from_column_slice(&v);
        let mut svd = SvdScratch::new(2, 3);
        let mut q = [0.0; 3];
        assert!(!apply(&j, &v, 1e-6, &mut svd, &mut q));
        assert!((nalgebra::DVector::from_column_slice(&q) - &want).norm() < 1e-14);
        svd_solve(&j, &v, 1e-6, &mut svd, &mut q);
        assert!((nalgebra::DVector::from_column_slice(&q) - &want).norm() < 1e-14);
        // Rank one: the minimum-norm least-squares solution, no blow-up.
        let s = DMatrix::from_row_slice(2, 3, &[1.0, 2.0, 3.0, 2.0, 4.0, 6.0]);
        assert!(apply(&s, &v, 1e-6, &mut svd, &mut q));
        let want =
            s.clone().pseudo_inverse(1e-10).unwrap() * nalgebra::DVector::from_column_slice(&v);
        assert!((nalgebra::DVector::from_column_slice(&q) - want).norm() < 1e-12);
    }
}
