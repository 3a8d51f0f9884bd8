//! Cholesky factorisation and solves of small symmetric positive definite systems, in
//! place on a flat slice: the m x m systems J J^T of the task layer (on the stack) and
//! the n x n inertia matrices of dynamics alike. Allocation-free.
//!
//! Layout: `a[i * n + k]` is entry (i, k). Only the lower triangle (k <= i) is read, and
//! the factor L overwrites it. A symmetric nalgebra matrix can be passed through
//! `as_mut_slice()` (column-major storage reads as the transpose, which is the same).

/// Factor A = L L^T in place. False when a pivot is not above `rel_tol` times the largest
/// diagonal entry (not positive definite to that tolerance; NaN fails too).
#[allow(clippy::needless_range_loop)] // triangular index loops read clearer
pub fn factor(a: &mut [f64], n: usize, rel_tol: f64) -> bool {
    debug_assert!(a.len() >= n * n);
    let scale = (0..n).map(|i| a[i * n + i]).fold(0.0, f64::max);
    let floor = rel_tol * scale;
    for j in 0..n {
        let mut d = a[j * n + j];
        for k in 0..j {
            d -= a[j * n + k] * a[j * n + k];
        }
        if !(d > floor) {
            return false;
        }
        let d = d.sqrt();
        a[j * n + j] = d;
        for i in j + 1..n {
            let mut s = a[i * n + j];
            for k in 0..j {
                s -= a[i * n + k] * a[j * n + k];
            }
            a[i * n + j] = s / d;
        }
    }
    true
}

/// Solve L L^T x = b in place (`b` becomes x) with the factor from [`factor`].
pub fn solve(l: &[f64], n: usize, b: &mut [f64]) {
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= l[i * n + k] * b[k];
        }
        b[i] = s / l[i * n + i];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s -= l[k * n + i] * b[k];
        }
        b[i] = s / l[i * n + i];
    }
}

/// Factor and solve: false (and `b` untouched) when A is not positive definite.
pub fn spd_solve(a: &mut [f64], n: usize, rel_tol: f64, b: &mut [f64]) -> bool {
    if !factor(a, n, rel_tol) {
        return false;
    }
    solve(a, n, b);
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_an_spd_system_and_refuses_a_singular_one() {
        let full = [4.0, 1.0, 0.5, 1.0, 3.0, -0.2, 0.5, -0.2, 2.0];
        let mut a = full;
        let b = [1.0, -2.0, 0.5];
        let mut x = b;
        assert!(spd_solve(&mut a, 3, 1e-28, &mut x));
        for i in 0..3 {
            let r: f64 = (0..3).map(|k| full[i * 3 + k] * x[k]).sum();
            assert!((r - b[i]).abs() < 1e-14);
        }
        let mut singular = [1.0, 1.0, 1.0, 1.0];
        let mut y = [1.0, 2.0];
        assert!(!spd_solve(&mut singular, 2, 1e-28, &mut y));
        assert_eq!(y, [1.0, 2.0]);
        let mut nan = [f64::NAN];
        assert!(!factor(&mut nan, 1, 0.0));
    }

    #[test]
    fn nalgebra_storage_reads_the_same() {
        let h = nalgebra::DMatrix::from_row_slice(2, 2, &[2.0, 0.5, 0.5, 1.0]);
        let mut l = h.clone();
        let mut x = [1.0, 1.0];
        assert!(spd_solve(l.as_mut_slice(), 2, 0.0, &mut x));
        let r = &h * nalgebra::DVector::from_column_slice(&x);
        assert!((r[0] - 1.0).abs() < 1e-15 && (r[1] - 1.0).abs() < 1e-15);
    }
}
