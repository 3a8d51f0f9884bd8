//! The extended Jacobian (r = 1): the task Jacobian augmented with the gradient of a
//! functional constraint g(q) = 0, so that x and the constraint together fix q:
//! [J; grad g^T] qdot = [v; -k g]. Repeating a closed task path then repeats the joint
//! path (the method is cyclic), unlike the pseudo-inverse.
//!
//! Constraints ([`super::Constraint`]):
//! - optimal: g = n^T grad H with H = 1/2 sum w_i q_i^2 and n the null vector of J taken
//!   as the cofactor vector n_i = (-1)^i det(J without column i) (smooth in q, unlike a
//!   unit null vector whose sign is arbitrary): H stationary along the self-motion;
//! - linear: g = a . q - b.
//!
//! grad g of the optimal constraint is by central differences (h = 1e-6 rad). Where the
//! extended Jacobian loses rank the constraint cannot be followed: an algorithmic
//! singularity, reported with its scaled determinant det / prod |row_i|.

use nalgebra::DMatrix;

use super::{Constraint, ResolveError, Resolver, StepInfo};
use crate::kinematics::Data;
use crate::model::Robot;
use crate::task::Goal;

/// Below this scaled determinant the extended Jacobian counts as singular.
pub const SINGULAR_DET: f64 = 1e-9;

/// Scratch for the constraint's value and gradient.
pub struct Scratch {
    data: Data,
    js: DMatrix<f64>,
    q: Vec<f64>,
    n: Vec<f64>,
    rows: &'static [usize],
}

impl Scratch {
    pub fn new(robot: &Robot, goal: &Goal) -> Self {
        let n = robot.dof();
        Self {
            data: Data::new(&robot.chain),
            js: DMatrix::zeros(goal.dim(), n),
            q: vec![0.0; n],
            n: vec![0.0; n],
            rows: goal.rows,
        }
    }
}

/// The determinant of the m x m row-major matrix in `a` (destroyed), by Gaussian
/// elimination with partial pivoting; with `b` (length m) solved in place when given.
pub(crate) fn eliminate(a: &mut [f64], m: usize, mut b: Option<&mut [f64]>) -> f64 {
    let mut det = 1.0;
    for c in 0..m {
        let p = (c..m)
            .max_by(|&i, &j| a[i * m + c].abs().total_cmp(&a[j * m + c].abs()))
            .unwrap_or(c);
        if a[p * m + c] == 0.0 {
            return 0.0;
        }
        if p != c {
            for k in 0..m {
                a.swap(p * m + k, c * m + k);
            }
            if let Some(b) = b.as_deref_mut() {
                b.swap(p, c);
            }
            det = -det;
        }
        let d = a[c * m + c];
        det *= d;
        for i in c + 1..m {
            let f = a[i * m + c] / d;
            if f != 0.0 {
                for k in c..m {
                    a[i * m + k] -= f * a[c * m + k];
                }
                if let Some(b) = b.as_deref_mut() {
                    b[i] -= f * b[c];
                }
            }
        }
    }
    if let Some(b) = b {
        for i in (0..m).rev() {
            let mut s = b[i];
            for k in i + 1..m {
                s -= a[i * m + k] * b[k];
            }
            b[i] = s / a[i * m + i];
        }
    }
    det
}

/// The cofactor null vector of the m x (m + 1) matrix `j` into `out`: smooth in the
/// entries of j, so its orientation is consistent from one configuration to the next.
pub fn cofactor_null(j: &DMatrix<f64>, out: &mut [f64]) {
    let (m, n) = j.shape();
    let mut minor = [0.0; 36];
    for (skip, o) in out.iter_mut().enumerate().take(n) {
        for i in 0..m {
            for (k, c) in (0..n).filter(|&c| c != skip).enumerate() {
                minor[i * m + k] = j[(i, c)];
            }
        }
        let d = eliminate(&mut minor[..m * m], m, None);
        *o = if skip % 2 == 0 { d } else { -d };
    }
}

/// g(q).
pub fn value(robot: &Robot, constraint: &Constraint, q: &[f64], s: &mut Scratch) -> f64 {
    match constraint {
        Constraint::Linear { a, b } => a.iter().zip(q).map(|(a, q)| a * q).sum::<f64>() - b,
        Constraint::Optimal { weights } => {
            s.data.jacobian(&robot.chain, q);
            let inv_l = 1.0 / robot.characteristic_length;
            for c in 0..q.len() {
                for (i, &r) in s.rows.iter().enumerate() {
                    s.js[(i, c)] = s.data.jac[(r, c)] * Goal::row_scale(r, inv_l);
                }
            }
            cofactor_null(&s.js, &mut s.n);
            s.n.iter()
                .zip(q)
                .enumerate()
                .map(|(i, (n, q))| n * weights.get(i).copied().unwrap_or(1.0) * q)
                .sum()
        }
    }
}

/// grad g(q) into `grad`.
pub fn gradient(
    robot: &Robot,
    constraint: &Constraint,
    q: &[f64],
    s: &mut Scratch,
    grad: &mut [f64],
) {
    match constraint {
        Constraint::Linear { a, .. } => grad.copy_from_slice(a),
        Constraint::Optimal { .. } => {
            let h = 1e-6;
            for k in 0..q.len() {
                s.q.copy_from_slice(q);
                s.q[k] = q[k] + h;
                let mut qq = std::mem::take(&mut s.q);
                let fp = value(robot, constraint, &qq, s);
                qq[k] = q[k] - h;
                let fm = value(robot, constraint, &qq, s);
                s.q = qq;
                grad[k] = (fp - fm) / (2.0 * h);
            }
        }
    }
}

/// Solve [J; grad g^T] x = rhs (n x n) in place of `rhs`; the scaled determinant.
fn solve_extended(j: &DMatrix<f64>, grad: &[f64], rhs: &mut [f64]) -> f64 {
    let (m, n) = j.shape();
    let mut a = [0.0; 64];
    let mut norms = 1.0;
    for i in 0..n {
        let mut r2 = 0.0;
        for c in 0..n {
            let v = if i < m { j[(i, c)] } else { grad[c] };
            a[i * n + c] = v;
            r2 += v * v;
        }
        norms *= r2.sqrt();
    }
    let det = eliminate(&mut a[..n * n], n, Some(rhs));
    if norms > 0.0 { det / norms } else { 0.0 }
}

pub(super) fn step(
    r: &mut Resolver,
    _goal: &Goal,
    q: &[f64],
    v: &[f64],
    qdot: &mut [f64],
) -> Result<StepInfo, ResolveError> {
    let n = q.len();
    let m = n - 1;
    let g = value(r.robot, &r.opts.constraint, q, &mut r.ext);
    gradient(r.robot, &r.opts.constraint, q, &mut r.ext, &mut r.grad);
    qdot[..m].copy_from_slice(&v[..m]);
    qdot[m] = -r.opts.constraint_gain * g;
    let det = solve_extended(&r.task.scaled, &r.grad, qdot);
    if !(det.abs() > SINGULAR_DET) || qdot.iter().any(|x| !x.is_finite()) {
        return Err(ResolveError::AlgorithmicSingularity { det });
    }
    Ok(StepInfo {
        det,
        ..StepInfo::default()
    })
}

/// Move q along its self-motion (the task point held) onto g = 0, by Newton steps on
/// [f(q) - x; g(q)] = 0; the iterations used.
pub fn project(r: &mut Resolver, goal: &Goal, q: &mut [f64]) -> Result<usize, ResolveError> {
    let n = q.len();
    let m = n - 1;
    let mut rhs = vec![0.0; n];
    for it in 0..50 {
        let res = r.task.linearise(r.robot, goal, q);
        let g = value(r.robot, &r.opts.constraint, q, &mut r.ext);
        if res.norm2.sqrt() <= 1e-14 && g.abs() <= 1e-13 {
            return Ok(it);
        }
        gradient(r.robot, &r.opts.constraint, q, &mut r.ext, &mut r.grad);
        rhs[..m].copy_from_slice(&r.task.residual[..m]);
        rhs[m] = -g;
        let det = solve_extended(&r.task.scaled, &r.grad, &mut rhs);
        if !(det.abs() > SINGULAR_DET) {
            return Err(ResolveError::AlgorithmicSingularity { det });
        }
        // Damp long steps: the constraint manifold may be far along the self-motion.
        let len = rhs.iter().map(|x| x * x).sum::<f64>().sqrt();
        let f = if len > 0.2 { 0.2 / len } else { 1.0 };
        for (qi, d) in q.iter_mut().zip(&rhs) {
            *qi += f * d;
        }
    }
    Ok(50)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn elimination_solves_and_gives_the_determinant() {
        let a0 = [2.0, 1.0, 0.0, 1.0, 3.0, 1.0, 0.0, 1.0, 4.0];
        let mut a = a0;
        let mut b = [1.0, 2.0, 3.0];
        let det = eliminate(&mut a, 3, Some(&mut b));
        assert!((det - 18.0).abs() < 1e-12);
        for i in 0..3 {
            let r: f64 = (0..3).map(|k| a0[i * 3 + k] * b[k]).sum();
            assert!((r - [1.0, 2.0, 3.0][i]).abs() < 1e-12);
        }
        // The cofactor vector is a null vector.
        let j = DMatrix::from_row_slice(2, 3, &[1.0, 2.0, 3.0, -1.0, 0.5, 2.0]);
        let mut n = [0.0; 3];
        cofactor_null(&j, &mut n);
        let jn = &j * nalgebra::DVector::from_column_slice(&n);
        assert!(jn.norm() < 1e-12 && n.iter().any(|x| x.abs() > 0.1));
    }
}
