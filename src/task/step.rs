//! The damped minimum-norm step: the one linear solve every solver of the task layer
//! shares (IK's Levenberg-Marquardt step, the self-motion corrector, the resolvers).
//!
//! For a task Jacobian J (m x n, m <= 6), a residual e and damping lambda >= 0, the step
//! is dq = J_F^T (J_F J_F^T + lambda I)^-1 e over the free columns F: the smallest
//! |dq| that minimises |J dq - e|^2 + lambda |dq|^2 with the other joints held.

use nalgebra::DMatrix;

use super::cholesky;

/// Largest task dimension.
pub const MAX_TASK: usize = 6;

/// Pivots below this fraction of the largest diagonal of J J^T + lambda I count as
/// singular.
pub const PIVOT_TOL: f64 = 1e-28;

/// The damped minimum-norm step into `dq` (zero on fixed columns). `free[c]` says
/// whether column c may move (None: all). False, with `dq` untouched, when
/// J_F J_F^T + lambda I is singular to working precision. Allocation-free.
pub fn damped_min_norm_step(
    j: &DMatrix<f64>,
    e: &[f64],
    lambda: f64,
    free: Option<&[bool]>,
    dq: &mut [f64],
) -> bool {
    let (m, n) = j.shape();
    assert!(m <= MAX_TASK, "task dimension {m} > {MAX_TASK}");
    let js = j.as_slice(); // column-major: (i, c) at c * m + i
    let is_free = |c: usize| free.is_none_or(|f| f[c]);
    let mut a = [0.0; MAX_TASK * MAX_TASK];
    for c in (0..n).filter(|&c| is_free(c)) {
        let col = &js[c * m..c * m + m];
        for i in 0..m {
            for k in 0..=i {
                a[i * m + k] += col[i] * col[k];
            }
        }
    }
    for i in 0..m {
        a[i * m + i] += lambda;
    }
    let mut y = [0.0; MAX_TASK];
    y[..m].copy_from_slice(&e[..m]);
    if !cholesky::spd_solve(&mut a[..m * m], m, PIVOT_TOL, &mut y[..m]) {
        return false;
    }
    for (c, d) in dq.iter_mut().enumerate().take(n) {
        *d = if is_free(c) {
            js[c * m..c * m + m]
                .iter()
                .zip(&y[..m])
                .map(|(a, b)| a * b)
                .sum()
        } else {
            0.0
        };
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn undamped_step_is_the_pseudo_inverse_solution() {
        let j = DMatrix::from_row_slice(2, 3, &[1.0, 2.0, 3.0, -1.0, 0.5, 2.0]);
        let e = [0.3, -0.7];
        let mut dq = [0.0; 3];
        assert!(damped_min_norm_step(&j, &e, 0.0, None, &mut dq));
        let pinv = j.clone().pseudo_inverse(1e-14).unwrap();
        let want = pinv * nalgebra::DVector::from_column_slice(&e);
        for c in 0..3 {
            assert!((dq[c] - want[c]).abs() < 1e-14);
        }
        // Holding joint 1: the step uses the other two and leaves it at zero.
        let mut held = [9.0; 3];
        assert!(damped_min_norm_step(
            &j,
            &e,
            0.0,
            Some(&[true, false, true]),
            &mut held
        ));
        assert_eq!(held[1], 0.0);
        let r0 = held[0] * 1.0 + held[2] * 3.0;
        let r1 = -held[0] + held[2] * 2.0;
        assert!((r0 - e[0]).abs() < 1e-14 && (r1 - e[1]).abs() < 1e-14);
    }
}
