//! Small dense kernels on fixed-size stack arrays (m <= 6), allocation-free.

/// Solve the m x m symmetric positive definite system whose lower triangle is in `a`
/// (overwritten by its Cholesky factor) for `b`, into `x`. False if the matrix is not
/// positive definite to working precision (a pivot below 1e-28 of the largest diagonal).
#[allow(clippy::needless_range_loop)] // triangular index loops read clearer
pub fn spd_solve(a: &mut [[f64; 6]; 6], m: usize, b: &[f64; 6], x: &mut [f64; 6]) -> bool {
    let scale = (0..m).map(|i| a[i][i]).fold(0.0, f64::max);
    for j in 0..m {
        let mut d = a[j][j];
        for k in 0..j {
            d -= a[j][k] * a[j][k];
        }
        if !(d > 1e-28 * scale) {
            return false;
        }
        let d = d.sqrt();
        a[j][j] = d;
        for i in j + 1..m {
            let mut s = a[i][j];
            for k in 0..j {
                s -= a[i][k] * a[j][k];
            }
            a[i][j] = s / d;
        }
    }
    for i in 0..m {
        let mut s = b[i];
        for k in 0..i {
            s -= a[i][k] * x[k];
        }
        x[i] = s / a[i][i];
    }
    for i in (0..m).rev() {
        let mut s = x[i];
        for k in i + 1..m {
            s -= a[k][i] * x[k];
        }
        x[i] = s / a[i][i];
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_an_spd_system() {
        let full = [[4.0, 1.0, 0.5], [1.0, 3.0, -0.2], [0.5, -0.2, 2.0]];
        let mut a = [[0.0; 6]; 6];
        for i in 0..3 {
            for k in 0..=i {
                a[i][k] = full[i][k];
            }
        }
        let b = [1.0, -2.0, 0.5, 0.0, 0.0, 0.0];
        let mut x = [0.0; 6];
        assert!(spd_solve(&mut a, 3, &b, &mut x));
        for i in 0..3 {
            let r: f64 = (0..3).map(|k| full[i][k] * x[k]).sum();
            assert!((r - b[i]).abs() < 1e-14);
        }
        let mut singular = [[0.0; 6]; 6];
        singular[0][0] = 1.0;
        singular[1][0] = 1.0;
        singular[1][1] = 1.0;
        assert!(!spd_solve(&mut singular, 2, &b, &mut x));
    }
}
