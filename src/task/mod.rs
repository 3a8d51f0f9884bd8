//! The task layer, the one place where a task's rows, scaling and residual
//! live. IK, the self-motion tracer and sampler, and every redundancy resolver are built
//! on it.
//!
//! - [`Goal`]: prescribed rows, target, the unit-free residual (position / L, rotation
//!   vector in rad) and the scaled task Jacobian (linear rows / L).
//! - [`step::damped_min_norm_step`]: the damped minimum-norm step.
//! - [`cholesky`]: small SPD solves (m x m here, n x n in dynamics).
//! - [`TaskScratch`]: one robot's [`Data`] plus the scaled task Jacobian, its SVD, the
//!   null space and the Newton corrector back onto f(q) = x.

pub mod cholesky;
mod goal;
pub mod path;
pub mod step;

pub use goal::{CoordinatesError, Goal, Residual, point_of, pose_of, rotation_log, task_rotation};
pub use step::damped_min_norm_step;

use nalgebra::{DMatrix, DVectorView};

use crate::kinematics::measures::Measures;
use crate::kinematics::{Data, SvdScratch, svd};
use crate::model::Robot;

/// One robot's linearisation of one goal: kinematic data, the unit-free task Jacobian
/// and its decomposition. Allocate once per robot and task dimension; reuse per call.
#[derive(Debug, Clone)]
pub struct TaskScratch {
    pub data: Data,
    /// Unit-free task Jacobian (m x n) of the last [`TaskScratch::linearise`].
    pub scaled: DMatrix<f64>,
    /// Decomposition of `scaled` after [`TaskScratch::decompose`].
    pub svd: SvdScratch,
    /// Unit-free residual of the last linearise (first m entries).
    pub residual: [f64; 6],
    /// Unit null vector of `scaled` after [`TaskScratch::decompose_corank_one`].
    null: Vec<f64>,
    dq: Vec<f64>,
    /// The rows of `scaled` for [`TaskScratch::singular_measures`].
    rows: Vec<f64>,
    inv_l: f64,
}

impl TaskScratch {
    pub fn new(robot: &Robot, goal: &Goal) -> Self {
        Self::with_dim(robot, goal.dim())
    }

    /// Scratch for tasks of dimension `m`.
    pub fn with_dim(robot: &Robot, m: usize) -> Self {
        let n = robot.dof();
        Self {
            data: Data::new(&robot.chain),
            scaled: DMatrix::zeros(m, n),
            svd: SvdScratch::new(m, n),
            residual: [0.0; 6],
            null: vec![0.0; n],
            dq: vec![0.0; n],
            rows: Vec::with_capacity(m * n),
            inv_l: 1.0 / robot.characteristic_length,
        }
    }

    /// Task dimension m.
    pub fn dim(&self) -> usize {
        self.scaled.nrows()
    }

    /// 1 / L.
    /// The commanded task acceleration with PD feedback at the current linearisation
    /// (`linearise` at q first), scaled rows: out_i = s_i (a_ref - Jdot qdot)_row
    /// + kv (s_i v_ref - (J qdot)_i) + kp residual_i.
    pub fn reference_acceleration(
        &self,
        robot: &Robot,
        goal: &Goal,
        sample: &path::PathSample,
        qdot: &[f64],
        (kp, kv): (f64, f64),
        out: &mut [f64],
    ) {
        let d = &self.data;
        let drift = crate::kinematics::drift_from_frames(&robot.chain, &d.frames, &d.tool, qdot);
        let inv_l = self.inv_l();
        for (i, &row) in goal.rows.iter().enumerate() {
            let scale = Goal::row_scale(row, inv_l);
            let (acc, vel) = if row < 3 {
                (sample.acceleration[row], sample.velocity[row])
            } else {
                (sample.alpha[row - 3], sample.omega[row - 3])
            };
            let jq: f64 = qdot
                .iter()
                .enumerate()
                .map(|(k, v)| self.scaled[(i, k)] * v)
                .sum();
            out[i] = scale * (acc - drift[row]) + kv * (scale * vel - jq) + kp * self.residual[i];
        }
    }

    pub fn inv_l(&self) -> f64 {
        self.inv_l
    }

    /// Forward kinematics, the Jacobian, the unit-free task Jacobian and residual at q.
    pub fn linearise(&mut self, robot: &Robot, goal: &Goal, q: &[f64]) -> Residual {
        self.data.jacobian(&robot.chain, q);
        goal.task_jacobian(&self.data.jac, self.inv_l, &mut self.scaled);
        goal.residual(&self.data.tool, self.inv_l, &mut self.residual)
    }

    /// Decompose the unit-free task Jacobian (warm-started from the last decomposition
    /// when `warm`, for a nearby configuration); returns (sigma_min, manipulability).
    pub fn decompose(&mut self, warm: bool) -> (f64, f64) {
        if warm {
            self.svd.decompose_warm(&self.scaled);
        } else {
            self.svd.decompose(&self.scaled);
        }
        let (m, n) = self.scaled.shape();
        if m > n {
            // More task coordinates than joints: rank-deficient everywhere.
            return (0.0, 0.0);
        }
        let sigma_min = if m == 0 { 0.0 } else { self.svd.sigma(m - 1) };
        let manip = (0..m).map(|k| self.svd.sigma(k)).product();
        (sigma_min, manip)
    }

    /// (sigma_min, manipulability) of the unit-free task Jacobian of the last
    /// linearise, like [`TaskScratch::decompose`] (cold) but without the right singular
    /// vectors: with three or more rows and at least as many joints, by the transposed
    /// sweep [`svd::singular_values_wide`] (m (m - 1) / 2 pairs per sweep instead of
    /// n (n - 1) / 2: a 3 x 7 position Jacobian rotates 3 pairs, not 21); otherwise by
    /// `decompose`. `svd` is current afterwards only in that other case. For the
    /// measures of postures whose null space is not asked for.
    pub fn singular_measures(&mut self) -> (f64, f64) {
        let (m, n) = self.scaled.shape();
        if m < 3 || m > n || m > 6 {
            return self.decompose(false);
        }
        let mut sigma = [0.0; 6];
        svd::singular_values_wide(&self.scaled, &mut self.rows, &mut sigma);
        (sigma[m - 1], sigma[..m].iter().product())
    }

    /// [`TaskScratch::decompose`] for a task with one more joint than rows (r = 1,
    /// the tracer's case): (sigma_min, manipulability), and the unit null vector into
    /// [`TaskScratch::null`] (its sign is arbitrary). A 2 x 3 Jacobian (planar
    /// position, three joints) is done in closed form: the null vector is the cross
    /// product c of the two rows, manipulability |c| (Lagrange's identity: det J J^T =
    /// |c|^2, free of cancellation) and sigma_min = |c| / sigma_max. Other shapes, and a
    /// 2 x 3 Jacobian with c = 0, go through the SVD; `svd` is then current, otherwise
    /// it is left as it was.
    pub fn decompose_corank_one(&mut self, warm: bool) -> (f64, f64) {
        let (m, n) = self.scaled.shape();
        if (m, n) == (2, 3) {
            let j = &self.scaled;
            let (a, b) = (
                nalgebra::Vector3::new(j[(0, 0)], j[(0, 1)], j[(0, 2)]),
                nalgebra::Vector3::new(j[(1, 0)], j[(1, 1)], j[(1, 2)]),
            );
            let c = a.cross(&b);
            if let Some(out) = self.two_row_measures() {
                for (k, v) in self.null.iter_mut().enumerate() {
                    *v = c[k] / out.1;
                }
                return out;
            }
        }
        let out = self.decompose(warm);
        let k = self.svd.v.nrows() - 1;
        for (d, v) in self.null.iter_mut().zip(self.svd.right(k).iter()) {
            *d = *v;
        }
        out
    }

    /// (sigma_min, manipulability) of a two-row task Jacobian (planar position) in
    /// closed form, without the SVD: with rows a and b, manipulability^2 = det J J^T =
    /// |a|^2 |b|^2 - (a.b)^2 = the sum of the squared 2 x 2 minors (Lagrange's identity,
    /// free of cancellation), lambda_max of J J^T from its 2 x 2 eigenproblem and
    /// sigma_min = manipulability / sigma_max. None for other shapes, and when the rows
    /// are parallel (rank < 2) or not finite: the SVD decides those. `svd` is untouched.
    pub fn two_row_measures(&self) -> Option<(f64, f64)> {
        let (m, n) = self.scaled.shape();
        if m != 2 || n < 2 {
            return None;
        }
        let j = &self.scaled;
        let (mut aa, mut bb, mut ab, mut minors) = (0.0, 0.0, 0.0, 0.0);
        for i in 0..n {
            let (ai, bi) = (j[(0, i)], j[(1, i)]);
            aa += ai * ai;
            bb += bi * bi;
            ab += ai * bi;
            for k in i + 1..n {
                let d = ai * j[(1, k)] - j[(0, k)] * bi;
                minors += d * d;
            }
        }
        let manip = minors.sqrt();
        if !(manip > 0.0 && manip.is_finite()) {
            return None;
        }
        let half = 0.5 * (aa - bb);
        let lambda_max = 0.5 * (aa + bb) + (half * half + ab * ab).sqrt();
        Some((manip / lambda_max.sqrt(), manip))
    }

    /// Remove from `v` its component in the row space of the task Jacobian of the last
    /// linearise: v <- v - J^T (J J^T)^-1 J v, the orthogonal projection onto the null
    /// space, by a Cholesky solve of the m x m Gram matrix (no SVD). False, with `v`
    /// untouched, when J J^T is not positive definite to 1e-10 of its scale (near a
    /// singularity, where the SVD's basis is the better one).
    pub fn project_null(&self, v: &mut [f64]) -> bool {
        let (m, n) = self.scaled.shape();
        debug_assert_eq!(v.len(), n);
        if m == 0 || m > n || m > 6 {
            return m == 0;
        }
        let j = &self.scaled;
        let mut gram = [0.0; 36];
        let mut y = [0.0; 6];
        for r in 0..m {
            y[r] = (0..n).map(|k| j[(r, k)] * v[k]).sum();
            for c in 0..=r {
                gram[r * m + c] = (0..n).map(|k| j[(r, k)] * j[(c, k)]).sum();
            }
        }
        if !cholesky::spd_solve(&mut gram[..m * m], m, 1e-10, &mut y[..m]) {
            return false;
        }
        for (k, vk) in v.iter_mut().enumerate() {
            *vk -= (0..m).map(|r| j[(r, k)] * y[r]).sum::<f64>();
        }
        true
    }

    /// The unit null vector of the last [`TaskScratch::decompose_corank_one`].
    pub fn null(&self) -> &[f64] {
        &self.null
    }

    /// Decompose (cold) and summarise into `out`.
    pub fn measures(&mut self, rank_tol: f64, out: &mut Measures) {
        self.svd.decompose(&self.scaled);
        out.update(&self.svd, rank_tol);
    }

    /// The right singular vector of the smallest singular value: the null vector when
    /// r = 1 (unit length; its sign is arbitrary).
    pub fn null_vector(&self) -> DVectorView<'_, f64> {
        self.svd.right(self.svd.v.nrows() - 1)
    }

    /// An orthonormal basis of the null space (n x (n - rank)) from the last
    /// decomposition, into `out` (resized only if its shape differs).
    pub fn null_space(&self, rank: usize, out: &mut DMatrix<f64>) {
        let n = self.svd.v.nrows();
        if out.shape() != (n, n - rank) {
            *out = DMatrix::zeros(n, n - rank);
        }
        for (c, k) in (rank..n).enumerate() {
            out.column_mut(c).copy_from(&self.svd.right(k));
        }
    }

    /// Newton steps dq = J^+ e (undamped minimum norm) until |e| <= tol; the iterations
    /// used, or None if it does not converge in `max_iterations` (or J J^T is singular).
    /// Joints marked in `hold` do not move (a traced point clamped at a limit stays
    /// there).
    pub fn correct(
        &mut self,
        robot: &Robot,
        goal: &Goal,
        q: &mut [f64],
        tol: f64,
        max_iterations: usize,
        hold: Option<&[bool]>,
    ) -> Option<usize> {
        let m = self.dim();
        for it in 0..=max_iterations {
            let norm = self.linearise(robot, goal, q).norm2.sqrt();
            if norm <= tol {
                return Some(it);
            }
            if it == max_iterations || !norm.is_finite() {
                return None;
            }
            if !damped_min_norm_step(&self.scaled, &self.residual[..m], 0.0, hold, &mut self.dq) {
                return None;
            }
            for (qc, d) in q.iter_mut().zip(&self.dq) {
                *qc += d;
            }
        }
        None
    }
}

/// The singularity measures of the robot's own task at q (the task's rows, linear rows
/// divided by L), with the default rank tolerance. `s` must be made for the robot's task.
pub fn measures(robot: &Robot, q: &[f64], s: &mut TaskScratch) -> Measures {
    let goal = Goal::for_task(
        robot,
        nalgebra::Vector3::zeros(),
        Some(nalgebra::Matrix3::identity()),
    );
    s.linearise(robot, &goal, q);
    let mut out = Measures::empty();
    s.measures(crate::kinematics::RANK_TOL, &mut out);
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::RobotBuilder;
    use nalgebra::DVector;

    #[test]
    fn null_space_is_annihilated_by_the_task_jacobian() {
        let robot = RobotBuilder::planar(&[1.0, 0.8, 0.5]).build().unwrap();
        let goal = Goal::for_task(&robot, nalgebra::Vector3::new(1.2, 0.4, 0.0), None);
        let mut s = TaskScratch::new(&robot, &goal);
        s.linearise(&robot, &goal, &[0.3, 0.9, -0.4]);
        s.decompose(false);
        let mut basis = DMatrix::zeros(0, 0);
        s.null_space(2, &mut basis);
        assert_eq!(basis.shape(), (3, 1));
        assert!((&s.scaled * &basis).norm() < 1e-14);
        assert!((basis.norm() - 1.0).abs() < 1e-14);
    }

    #[test]
    fn corank_one_closed_form_matches_the_svd() {
        let robot = RobotBuilder::planar(&[1.0, 0.8, 0.5]).build().unwrap();
        let goal = Goal::for_task(&robot, nalgebra::Vector3::new(1.2, 0.4, 0.0), None);
        let mut s = TaskScratch::new(&robot, &goal);
        // Generic postures, one close to stretched out (sigma_min ~ 1e-7) and one
        // exactly stretched out (c = 0: the SVD fallback).
        for q in [
            [0.3, 0.9, -0.4],
            [-2.0, 0.1, 2.5],
            [0.7, 1e-7, -1e-7],
            [0.0, 0.0, 0.0],
        ] {
            s.linearise(&robot, &goal, &q);
            let (sigma, manip) = s.decompose_corank_one(false);
            let null = DVector::from_column_slice(s.null());
            let (sigma_svd, manip_svd) = s.decompose(false);
            assert!(
                (sigma - sigma_svd).abs() <= 1e-15 + 1e-12 * sigma_svd,
                "{q:?}"
            );
            assert!(
                (manip - manip_svd).abs() <= 1e-15 + 1e-12 * manip_svd,
                "{q:?}"
            );
            // The cross product's components carry rounding of eps |a| |b| each, so
            // |J n| is eps sigma_max / sigma_min (the SVD's is eps sigma_max); the null
            // direction itself is that ill-conditioned either way.
            let residual = (&s.scaled * &null).norm();
            assert!(residual < 4e-16 * (1.0 + 2.0 / sigma), "{q:?}: {residual}");
            assert!((null.norm() - 1.0).abs() < 1e-15, "{q:?}");
            let along = null.dot(&s.null_vector()).abs();
            assert!((along - 1.0).abs() < 1e-12, "{q:?}");
        }
    }

    /// The two-row closed form agrees with the SVD on a planar 4R (r = 2), generic and
    /// near-stretched; the Gram projection leaves a vector the Jacobian annihilates and
    /// is idempotent.
    #[test]
    fn two_row_measures_and_null_projection_match_the_svd() {
        let robot = RobotBuilder::planar(&[1.0, 0.8, 0.5, 0.3]).build().unwrap();
        let goal = Goal::for_task(&robot, nalgebra::Vector3::new(1.2, 0.4, 0.0), None);
        let mut s = TaskScratch::new(&robot, &goal);
        for q in [
            [0.3, 0.9, -0.4, 1.1],
            [-2.0, 0.2, 2.5, -0.7],
            [0.1, 1e-7, -1e-7, 2e-7],
        ] {
            s.linearise(&robot, &goal, &q);
            let (sigma, manip) = s.two_row_measures().expect("rank 2");
            let (sigma_svd, manip_svd) = s.decompose(false);
            assert!(
                (sigma - sigma_svd).abs() <= 1e-14 * s.svd.sigma(0),
                "{q:?}: {sigma} vs {sigma_svd}"
            );
            assert!(
                (manip - manip_svd).abs() <= 1e-15 + 1e-12 * manip_svd,
                "{q:?}: {manip} vs {manip_svd}"
            );
            let mut v = vec![0.7, -0.2, 0.4, 0.9];
            if s.project_null(&mut v) {
                let jv = &s.scaled * DVector::from_column_slice(&v);
                assert!(
                    jv.norm() < 1e-13 / sigma.max(1e-3),
                    "{q:?}: |J v| {}",
                    jv.norm()
                );
                let mut w = v.clone();
                assert!(s.project_null(&mut w));
                let moved: f64 = v.iter().zip(&w).map(|(a, b)| (a - b).abs()).sum();
                assert!(
                    moved < 1e-13,
                    "{q:?}: a second projection moved it by {moved}"
                );
            } else {
                assert!(sigma < 1e-4, "{q:?}: refused at sigma_min {sigma}");
            }
        }
        // Stretched out along x: the x row is zero, no closed form, the SVD decides.
        s.linearise(&robot, &goal, &[0.0, 0.0, 0.0, 0.0]);
        assert!(s.two_row_measures().is_none());
    }
}
