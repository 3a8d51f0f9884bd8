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
        for _ in 0..MAX_SWEEPS {
            self.sweeps += 1;
            let mut rotated = false;
            for p in 0..n {
                for q in p + 1..n {
                    let (mut alpha, mut beta, mut gamma) = (0.0, 0.0, 0.0);
                    for k in 0..m {
                        let (x, y) = (self.w[(k, p)], self.w[(k, q)]);
                        alpha += x * x;
                        beta += y * y;
                        gamma += x * y;
                    }
                    if gamma == 0.0
                        || gamma.abs() <= eps * (alpha * beta).sqrt()
                        || alpha <= tiny
                        || beta <= tiny
                    {
                        continue;
                    }
                    rotated = true;
                    let zeta = (beta - alpha) / (2.0 * gamma);
                    let t = zeta.signum() / (zeta.abs() + (1.0 + zeta * zeta).sqrt());
                    let c = 1.0 / (1.0 + t * t).sqrt();
                    let s = c * t;
                    for k in 0..m {
                        let (x, y) = (self.w[(k, p)], self.w[(k, q)]);
                        self.w[(k, p)] = c * x - s * y;
                        self.w[(k, q)] = s * x + c * y;
                    }
                    for k in 0..n {
                        let (x, y) = (self.v[(k, p)], self.v[(k, q)]);
                        self.v[(k, p)] = c * x - s * y;
                        self.v[(k, q)] = s * x + c * y;
                    }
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
}
