//! The task Jacobian and its singularity measures.
//!
//! The task Jacobian is the m x n selection of the geometric Jacobian's rows that the task
//! prescribes ([`crate::model::Task::rows`]). For the measures its linear rows are
//! divided by the characteristic length L, so that sigma_min, the condition number and
//! Yoshikawa's manipulability are unit-free (SPEC "Conventions").

use nalgebra::{DMatrix, Matrix6xX};

use super::svd::SvdScratch;
use crate::model::{Frame, Robot};

/// Singularity measures of one configuration.
#[derive(Debug, Clone, PartialEq)]
pub struct Measures {
    /// The min(m, n) singular values of the scaled task Jacobian, largest first.
    pub singular_values: Vec<f64>,
    pub sigma_min: f64,
    /// sigma_max / sigma_min (infinite at a singularity, and wherever sigma_min is below
    /// n eps sigma_max).
    pub condition: f64,
    /// Yoshikawa's manipulability sqrt(det(J J^T)) = product of the singular values.
    pub manipulability: f64,
    /// Singular values above the rank tolerance.
    pub rank: usize,
}

/// Scratch for Jacobians and measures of one robot: allocate once, reuse per call.
#[derive(Debug, Clone)]
pub struct KinScratch {
    pub frames: Vec<Frame>,
    pub jac: Matrix6xX<f64>,
    /// Task Jacobian (m x n), unscaled.
    pub task: DMatrix<f64>,
    /// Task Jacobian with linear rows divided by L.
    pub scaled: DMatrix<f64>,
    pub svd: SvdScratch,
}

/// Default rank tolerance on singular values of the scaled (unit-free) task Jacobian.
pub const RANK_TOL: f64 = 1e-10;

impl KinScratch {
    pub fn new(robot: &Robot) -> Self {
        let n = robot.dof();
        let m = robot.task_dim();
        Self {
            frames: vec![Frame::IDENTITY; n],
            jac: Matrix6xX::zeros(n),
            task: DMatrix::zeros(m, n),
            scaled: DMatrix::zeros(m, n),
            svd: SvdScratch::new(m, n),
        }
    }
}

/// Fill `s.task` and `s.scaled` from the geometric Jacobian in `s.jac`.
pub fn select_task_rows(robot: &Robot, s: &mut KinScratch) {
    let rows = robot.task.rows(robot.space);
    let inv_l = 1.0 / robot.characteristic_length;
    for (r, &row) in rows.iter().enumerate() {
        let scale = if row < 3 { inv_l } else { 1.0 };
        for c in 0..s.jac.ncols() {
            let v = s.jac[(row, c)];
            s.task[(r, c)] = v;
            s.scaled[(r, c)] = v * scale;
        }
    }
}

/// Decompose the scaled task Jacobian (already in `s.scaled`) and summarise it.
/// `out.singular_values` is reused (no allocation once it has capacity).
pub fn measures_into(s: &mut KinScratch, rank_tol: f64, out: &mut Measures) {
    s.svd.decompose(&s.scaled);
    let (m, n) = s.scaled.shape();
    let k = m.min(n);
    out.singular_values.clear();
    out.singular_values.extend((0..k).map(|i| s.svd.sigma(i)));
    let smax = out.singular_values.first().copied().unwrap_or(0.0);
    // With fewer joints than task coordinates the task Jacobian is rank-deficient.
    let smin = if n < m {
        0.0
    } else {
        out.singular_values.last().copied().unwrap_or(0.0)
    };
    out.sigma_min = smin;
    // Beyond 1 / (n eps) the condition number is rounding noise: report it as infinite.
    out.condition = if smin > smax * f64::EPSILON * n as f64 {
        smax / smin
    } else {
        f64::INFINITY
    };
    out.manipulability = if n < m {
        0.0
    } else {
        out.singular_values.iter().product()
    };
    out.rank = s.svd.rank(rank_tol);
}

impl Measures {
    pub fn empty() -> Self {
        Self {
            singular_values: Vec::with_capacity(6),
            sigma_min: 0.0,
            condition: f64::INFINITY,
            manipulability: 0.0,
            rank: 0,
        }
    }
}

/// Geometric Jacobian, task Jacobian and measures at q (convenience wrapper).
pub fn measures(robot: &Robot, q: &[f64], s: &mut KinScratch) -> Measures {
    super::jacobian::jacobian(&robot.chain, q, &mut s.frames, &mut s.jac);
    select_task_rows(robot, s);
    let mut out = Measures::empty();
    measures_into(s, RANK_TOL, &mut out);
    out
}

/// An orthonormal basis of the null space of the task Jacobian, one column per
/// direction (n x (n - rank)), from the last decomposition in `s`.
pub fn null_space(s: &KinScratch, rank: usize) -> DMatrix<f64> {
    let n = s.svd.v.nrows();
    let mut basis = DMatrix::zeros(n, n - rank);
    for (c, k) in (rank..n).enumerate() {
        basis.column_mut(c).copy_from(&s.svd.right(k));
    }
    basis
}
