//! Singular value decomposition of a small m x n matrix by one-sided Jacobi (Hestenes)
//! rotations: accurate to working precision even for tiny singular values, and
//! allocation-free with a [`SvdScratch`] made once per matrix shape.
//!
//! Rotations V (n x n) are applied to the columns of B = A until they are mutually
//! orthogonal: A V = W, the column norms of W are the singular values and the columns of
//! V with zero norm span the null space of A.

use nalgebra::{DMatrix, DVector};

/// Scratch space and result of a decomposition of an m x n matrix.
#[derive(Debug, Clone)]
pub struct SvdScratch {
    /// A V after the sweeps (m x n); column j has norm sigma_j (unsorted).
    pub w: DMatrix<f64>,
    /// Right singular vectors (n x n), unsorted, matching the columns of `w`.
    pub v: DMatrix<f64>,
    /// Column norms of `w`.
    pub norms: DVector<f64>,
    /// Column indices sorted by decreasing singular value.
    pub order: Vec<usize>,
    /// Sweeps used by the last decomposition.
    pub sweeps: usize,
}

impl SvdScratch {
    pub fn new(m: usize, n: usize) -> Self {
        Self {
            w: DMatrix::zeros(m, n),
            v: DMatrix::identity(n, n),
            norms: DVector::zeros(n),
            order: (0..n).collect(),
            sweeps: 0,
        }
    }

    /// Decompose `a` (same shape as the scratch). Afterwards `sigma(k)` is the k-th
    /// largest singular value and `right(k)` its right singular vector.
    pub fn decompose(&mut self, a: &DMatrix<f64>) {
        let (m, n) = a.shape();
        assert_eq!(
            (m, n),
            self.w.shape(),
            "matrix shape differs from the scratch"
        );
        self.w.copy_from(a);
        self.v.fill_with_identity();
        self.sweep(m, n);
    }

    /// Decompose `a` starting from the right vectors of the previous decomposition:
    /// for a matrix close to the last one (a step along a path) the columns of A V are
    /// already nearly orthogonal and one or two sweeps finish the job. Same result as
    /// [`SvdScratch::decompose`] to rounding.
    pub fn decompose_warm(&mut self, a: &DMatrix<f64>) {
        let (m, n) = a.shape();
        assert_eq!(
            (m, n),
            self.w.shape(),
            "matrix shape differs from the scratch"
        );
        self.w.gemm(1.0, a, &self.v, 0.0);
        self.sweep(m, n);
    }

    fn sweep(&mut self, m: usize, n: usize) {
        const MAX_SWEEPS: usize = 60;
        let eps = f64::EPSILON;
        // Columns whose squared norm is below this are zero to working precision (the
        // n - m null columns of a wide matrix end up there): rotating them only stirs
        // rounding noise and would keep the sweeps from ever finishing.
        let tiny = {
            let frob2 = self.w.norm_squared();
            frob2 * eps * eps
        };
        self.sweeps = 0;
        // Column-major storage: column j of W is w[j m..(j + 1) m], of V v[j n..].
        let w = self.w.as_mut_slice();
        let v = self.v.as_mut_slice();
        // Squared column norms, taken afresh at each sweep and updated exactly by each
        // rotation in between (alpha' = alpha - t gamma, beta' = beta + t gamma), so a
        // pair costs one dot product instead of three.
        let norm2 = self.norms.as_mut_slice();
        for _ in 0..MAX_SWEEPS {
            self.sweeps += 1;
            for (j, n2) in norm2.iter_mut().enumerate() {
                *n2 = w[j * m..(j + 1) * m].iter().map(|x| x * x).sum();
            }
            let mut rotated = false;
            for p in 0..n {
                for q in p + 1..n {
                    let (alpha, beta) = (norm2[p], norm2[q]);
                    if alpha <= tiny || beta <= tiny {
                        continue;
                    }
                    let (head, tail) = w.split_at_mut(q * m);
                    let (wp, wq) = (&mut head[p * m..(p + 1) * m], &mut tail[..m]);
                    let gamma: f64 = wp.iter().zip(wq.iter()).map(|(x, y)| x * y).sum();
                    if gamma == 0.0 || gamma.abs() <= eps * (alpha * beta).sqrt() {
                        continue;
                    }
                    rotated = true;
                    let (c, s, t) = jacobi_rotation(alpha, beta, gamma);
                    rotate(wp, wq, c, s);
                    let (head, tail) = v.split_at_mut(q * n);
                    rotate(&mut head[p * n..(p + 1) * n], &mut tail[..n], c, s);
                    norm2[p] = alpha - t * gamma;
                    norm2[q] = beta + t * gamma;
                }
            }
            if !rotated {
                break;
            }
        }
        for j in 0..n {
            self.norms[j] = self.w.column(j).norm();
        }
        for (i, o) in self.order.iter_mut().enumerate() {
            *o = i;
        }
        let norms = &self.norms;
        // Insertion sort: n is small and this allocates nothing.
        for i in 1..n {
            let mut j = i;
            while j > 0 && norms[self.order[j - 1]] < norms[self.order[j]] {
                self.order.swap(j - 1, j);
                j -= 1;
            }
        }
    }

    /// The k-th largest singular value (k < n; those beyond min(m, n) are zero up to
    /// rounding).
    pub fn sigma(&self, k: usize) -> f64 {
        self.norms[self.order[k]]
    }

    /// Right singular vector of the k-th largest singular value.
    pub fn right(&self, k: usize) -> nalgebra::DVectorView<'_, f64> {
        self.v.column(self.order[k])
    }

    /// Numerical rank: singular values above `tol`.
    pub fn rank(&self, tol: f64) -> usize {
        let (m, n) = self.w.shape();
        (0..m.min(n)).filter(|&k| self.sigma(k) > tol).count()
    }
}

/// The singular values of a wide m x n matrix `a` (m <= n), largest first, into
/// `sigma[..m]`, without the right vectors: one-sided Jacobi on the columns of A^T (the
/// m rows of A, each n long, copied into `rows`), so a sweep rotates m (m - 1) / 2 pairs
/// instead of the n (n - 1) / 2 of [`SvdScratch::decompose`], and nothing accumulates
/// the rotations. The same relative accuracy (Hestenes' method either way); the values
/// agree with `decompose` to rounding, not bit for bit. For the measures sigma_min and
/// manipulability at many postures (a self-motion set's samples), where the null space
/// is not asked for. `rows` is resized to m n; `sigma` must hold m values.
pub fn singular_values_wide(a: &DMatrix<f64>, rows: &mut Vec<f64>, sigma: &mut [f64]) {
    const MAX_SWEEPS: usize = 60;
    let (m, n) = a.shape();
    assert!(
        m <= n && sigma.len() >= m,
        "a wide matrix and room for its values"
    );
    let eps = f64::EPSILON;
    rows.clear();
    rows.resize(m * n, 0.0);
    // Column i of B = A^T (the i-th row of A) is rows[i n..(i + 1) n].
    for (i, col) in rows.chunks_exact_mut(n).enumerate() {
        for (k, b) in col.iter_mut().enumerate() {
            *b = a[(i, k)];
        }
    }
    let mut norm2 = [0.0; 6];
    assert!(m <= norm2.len(), "at most six task rows");
    let tiny = rows.iter().map(|x| x * x).sum::<f64>() * eps * eps;
    for _ in 0..MAX_SWEEPS {
        for (i, n2) in norm2[..m].iter_mut().enumerate() {
            *n2 = rows[i * n..(i + 1) * n].iter().map(|x| x * x).sum();
        }
        let mut rotated = false;
        for p in 0..m {
            for q in p + 1..m {
                let (alpha, beta) = (norm2[p], norm2[q]);
                if alpha <= tiny || beta <= tiny {
                    continue;
                }
                let (head, tail) = rows.split_at_mut(q * n);
                let (bp, bq) = (&mut head[p * n..(p + 1) * n], &mut tail[..n]);
                let gamma: f64 = bp.iter().zip(bq.iter()).map(|(x, y)| x * y).sum();
                if gamma == 0.0 || gamma.abs() <= eps * (alpha * beta).sqrt() {
                    continue;
                }
                rotated = true;
                let (c, s, t) = jacobi_rotation(alpha, beta, gamma);
                rotate(bp, bq, c, s);
                norm2[p] = alpha - t * gamma;
                norm2[q] = beta + t * gamma;
            }
        }
        if !rotated {
            break;
        }
    }
    for (i, out) in sigma[..m].iter_mut().enumerate() {
        *out = rows[i * n..(i + 1) * n]
            .iter()
            .map(|x| x * x)
            .sum::<f64>()
            .sqrt();
    }
    sigma[..m].sort_by(|x, y| y.total_cmp(x));
}

/// The rotation (c, s, t = s / c) that makes two columns with squared norms alpha,
/// beta and dot product gamma orthogonal (the smaller angle of the two that do); the
/// squared norms become alpha - t gamma and beta + t gamma.
fn jacobi_rotation(alpha: f64, beta: f64, gamma: f64) -> (f64, f64, f64) {
    let zeta = (beta - alpha) / (2.0 * gamma);
    let t = zeta.signum() / (zeta.abs() + (1.0 + zeta * zeta).sqrt());
    let c = 1.0 / (1.0 + t * t).sqrt();
    (c, c * t, t)
}

/// The plane rotation (x, y) <- (c x - s y, s x + c y) of two columns.
fn rotate(x: &mut [f64], y: &mut [f64], c: f64, s: f64) {
    for (a, b) in x.iter_mut().zip(y.iter_mut()) {
        let (xa, yb) = (*a, *b);
        *a = c * xa - s * yb;
        *b = s * xa + c * yb;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reconstructs_and_orthogonalises() {
        let a = DMatrix::from_row_slice(2, 3, &[1.0, 2.0, 3.0, -1.0, 0.5, 2.0]);
        let mut s = SvdScratch::new(2, 3);
        s.decompose(&a);
        // V orthogonal
        let vtv = s.v.transpose() * &s.v;
        assert!((vtv - DMatrix::identity(3, 3)).norm() < 1e-14);
        // A V = W
        assert!((&a * &s.v - &s.w).norm() < 1e-13);
        // sigma^2 are the eigenvalues of A A^T
        let aat = &a * a.transpose();
        let e = aat.symmetric_eigenvalues();
        let mut e: Vec<f64> = e.iter().map(|x| x.sqrt()).collect();
        e.sort_by(|x, y| y.total_cmp(x));
        assert!((s.sigma(0) - e[0]).abs() < 1e-13);
        assert!((s.sigma(1) - e[1]).abs() < 1e-13);
        assert!(s.sigma(2) < 1e-14);
        // the last right vector spans the null space
        assert!((&a * s.right(2)).norm() < 1e-14);
        assert_eq!(s.rank(1e-10), 2);
    }

    /// The transposed sweep gives the singular values of `decompose` to rounding, on
    /// generic, nearly rank-deficient and rank-deficient wide matrices.
    #[test]
    fn singular_values_wide_match_the_full_decomposition() {
        let mut rows = Vec::new();
        for (m, n) in [(3, 7), (3, 4), (6, 7), (2, 5), (1, 3)] {
            for case in 0..3 {
                let mut a = DMatrix::from_fn(m, n, |i, j| {
                    ((i * 11 + j * 3 + case) as f64 * 0.61).cos() + if i == j { 0.2 } else { 0.0 }
                });
                if case >= 1 && m > 1 {
                    // The last row nearly (case 1) or exactly (case 2) the sum of the others.
                    let sum: Vec<f64> = (0..n)
                        .map(|j| (0..m - 1).map(|i| a[(i, j)]).sum())
                        .collect();
                    for (j, v) in sum.iter().enumerate() {
                        a[(m - 1, j)] = v + if case == 1 {
                            1e-9 * (j as f64).sin()
                        } else {
                            0.0
                        };
                    }
                }
                let mut full = SvdScratch::new(m, n);
                full.decompose(&a);
                let mut sigma = [0.0; 6];
                singular_values_wide(&a, &mut rows, &mut sigma);
                for (k, s) in sigma[..m].iter().enumerate() {
                    let tol = 1e-14 * full.sigma(0) + 1e-12 * full.sigma(k);
                    assert!(
                        (s - full.sigma(k)).abs() <= tol,
                        "{m}x{n} case {case} k {k}: {s} vs {}",
                        full.sigma(k)
                    );
                }
                assert!(sigma[..m].windows(2).all(|w| w[0] >= w[1]));
            }
        }
    }

    #[test]
    fn wide_matrices_cold_and_warm() {
        // A 6 x 7 matrix (a 7-joint arm's pose Jacobian), then a nearby one warm.
        let mut a = DMatrix::from_fn(6, 7, |i, j| {
            ((i * 7 + j) as f64 * 0.37).sin() + if i == j { 0.1 } else { 0.0 }
        });
        let mut s = SvdScratch::new(6, 7);
        for warm in [false, true] {
            if warm {
                a[(2, 3)] += 1e-3;
                s.decompose_warm(&a);
            } else {
                s.decompose(&a);
            }
            let vtv = s.v.transpose() * &s.v;
            assert!((vtv - DMatrix::identity(7, 7)).norm() < 1e-13);
            assert!((&a * &s.v - &s.w).norm() < 1e-13);
            let e = (&a * a.transpose()).symmetric_eigenvalues();
            let mut e: Vec<f64> = e.iter().map(|x| x.max(0.0).sqrt()).collect();
            e.sort_by(|x, y| y.total_cmp(x));
            for (k, ek) in e.iter().enumerate() {
                assert!(
                    (s.sigma(k) - ek).abs() < 1e-12 * e[0],
                    "{k}: {} {ek}",
                    s.sigma(k)
                );
            }
            assert!((&a * s.right(6)).norm() < 1e-13);
        }
    }
}
