//! The one clarabel user: a convex QP of fixed sparsity,
//!
//!   minimise 1/2 x^T P x + q^T x  subject to  A x <= b,
//!
//! set up once (clarabel keeps its symbolic factorisation) and updated in place with new
//! values of the same pattern at every control step. P is given by its upper triangle.
//! The settings are those of a small per-step problem: no presolve, no zero dropping (so
//! the pattern stays fixed), one thread, 100 iterations at most.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus};

/// A sparse matrix of fixed pattern in compressed columns: `colptr[c]..colptr[c + 1]`
/// index the rows `rowval` stored in column c (zeros included).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Pattern {
    pub rows: usize,
    pub cols: usize,
    pub colptr: Vec<usize>,
    pub rowval: Vec<usize>,
}

impl Pattern {
    /// The pattern whose column c stores the rows `column(c)`.
    pub fn from_columns(rows: usize, cols: usize, column: impl Fn(usize) -> Vec<usize>) -> Self {
        let mut colptr = Vec::with_capacity(cols + 1);
        let mut rowval = Vec::new();
        colptr.push(0);
        for c in 0..cols {
            rowval.extend(column(c));
            colptr.push(rowval.len());
        }
        Self {
            rows,
            cols,
            colptr,
            rowval,
        }
    }

    /// The values at the stored entries, column by column, from `at(row, col)`.
    pub fn values(&self, at: impl Fn(usize, usize) -> f64) -> Vec<f64> {
        let mut v = Vec::with_capacity(self.rowval.len());
        for c in 0..self.cols {
            for &r in &self.rowval[self.colptr[c]..self.colptr[c + 1]] {
                v.push(at(r, c));
            }
        }
        v
    }

    fn matrix(&self, values: &[f64]) -> CscMatrix<f64> {
        CscMatrix::new(
            self.rows,
            self.cols,
            self.colptr.clone(),
            self.rowval.clone(),
            values.to_vec(),
        )
    }
}

/// Why the QP could not be set up, updated or solved.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum QpError {
    #[error("QP setup: {0}")]
    Setup(String),
    #[error("QP update: {0}")]
    Update(String),
    /// The solver stopped without a solution (infeasible, or out of iterations).
    #[error("{0}")]
    Unsolved(String),
}

/// A QP of fixed pattern, set up once and solved again and again (with its own copy of
/// the values, which clarabel's in-place updates read).
pub struct Qp {
    solver: DefaultSolver<f64>,
    p_pattern: Pattern,
    a_pattern: Pattern,
    p: Vec<f64>,
    q: Vec<f64>,
    a: Vec<f64>,
    b: Vec<f64>,
}

impl std::fmt::Debug for Qp {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Qp").finish_non_exhaustive()
    }
}

/// Overwrite `values` with `at(row, col)` at every stored entry of `pattern`.
fn fill(pattern: &Pattern, at: impl Fn(usize, usize) -> f64, values: &mut [f64]) {
    let mut k = 0;
    for c in 0..pattern.cols {
        for &r in &pattern.rowval[pattern.colptr[c]..pattern.colptr[c + 1]] {
            values[k] = at(r, c);
            k += 1;
        }
    }
}

impl Qp {
    /// Set up with P (upper triangle) and A of their patterns, their entries from
    /// `p_at(row, col)` and `a_at(row, col)`, and q and b.
    pub fn new(
        p_pattern: Pattern,
        p_at: impl Fn(usize, usize) -> f64,
        q: &[f64],
        a_pattern: Pattern,
        a_at: impl Fn(usize, usize) -> f64,
        b: &[f64],
    ) -> Result<Self, QpError> {
        let settings = DefaultSettings {
            verbose: false,
            max_iter: 100,
            presolve_enable: false,
            input_sparse_dropzeros: false,
            max_threads: 1,
            iterative_refinement_enable: false,
            ..DefaultSettings::default()
        };
        let p = p_pattern.values(p_at);
        let a = a_pattern.values(a_at);
        let cones = [NonnegativeConeT(a_pattern.rows)];
        let solver = DefaultSolver::new(
            &p_pattern.matrix(&p),
            q,
            &a_pattern.matrix(&a),
            b,
            &cones,
            settings,
        )
        .map_err(|e| QpError::Setup(format!("{e:?}")))?;
        Ok(Self {
            solver,
            p_pattern,
            a_pattern,
            p,
            q: q.to_vec(),
            a,
            b: b.to_vec(),
        })
    }

    /// New values of the same patterns (q and b as long as at setup). Allocation-free.
    pub fn update(
        &mut self,
        p_at: impl Fn(usize, usize) -> f64,
        q: &[f64],
        a_at: impl Fn(usize, usize) -> f64,
        b: &[f64],
    ) -> Result<(), QpError> {
        let fail = |e: clarabel::solver::DataUpdateError| QpError::Update(format!("{e:?}"));
        fill(&self.p_pattern, p_at, &mut self.p);
        fill(&self.a_pattern, a_at, &mut self.a);
        self.q.copy_from_slice(q);
        self.b.copy_from_slice(b);
        self.solver.update_P(&self.p).map_err(fail)?;
        self.solver.update_q(&self.q).map_err(fail)?;
        self.solver.update_A(&self.a).map_err(fail)?;
        self.solver.update_b(&self.b).map_err(fail)?;
        Ok(())
    }

    /// Solve: the minimiser (solved, or almost solved to the tolerances), or why not.
    pub fn solve(&mut self) -> Result<&[f64], QpError> {
        self.solver.solve();
        match self.solver.solution.status {
            SolverStatus::Solved | SolverStatus::AlmostSolved => Ok(&self.solver.solution.x),
            other => Err(QpError::Unsolved(format!("{other:?}"))),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// min 1/2 (x^2 + y^2) - x - y subject to x + y <= 1: x = y = 1/2; then with the
    /// bound moved to 3 (inactive), x = y = 1.
    #[test]
    fn a_small_qp_solves_and_resolves_in_place() {
        let p = Pattern::from_columns(2, 2, |c| (0..=c).collect());
        let a = Pattern::from_columns(1, 2, |_| vec![0]);
        let p_at = |r: usize, c: usize| f64::from(u8::from(r == c));
        let mut qp = Qp::new(p, p_at, &[-1.0, -1.0], a, |_, _| 1.0, &[1.0]).unwrap();
        let x = qp.solve().unwrap();
        assert!(
            (x[0] - 0.5).abs() < 1e-6 && (x[1] - 0.5).abs() < 1e-6,
            "{x:?}"
        );
        qp.update(p_at, &[-1.0, -1.0], |_, _| 1.0, &[3.0]).unwrap();
        let x = qp.solve().unwrap();
        assert!(
            (x[0] - 1.0).abs() < 1e-6 && (x[1] - 1.0).abs() < 1e-6,
            "{x:?}"
        );
    }
}
