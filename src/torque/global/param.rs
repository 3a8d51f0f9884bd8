//! The parametrisation every global method shares: the redundancy as phi = m^T q (m the
//! unit null vector at the start), q = Q(t, phi) by Newton continued in time, and the
//! torques as tau = tau0 + a phiddot with their partials.

use nalgebra::DMatrix;

use super::super::local::{TorqueError, goal_at};
use crate::dynamics::{CrbaScratch, RneaScratch, inertia_matrix, rnea};
use crate::kinematics::drift_from_frames;
use crate::model::Robot;
use crate::resolve::extended::{cofactor_null, eliminate};
use crate::task::path::TaskPath;
use crate::task::{Goal, TaskScratch};

/// The largest joint change, rad, between a warm start and the configuration it gives:
/// beyond it the configuration is taken to be on another branch (rejected).
const BRANCH: f64 = 0.5;

/// The redundancy parametrisation and the torques it gives.
pub struct Param<'a> {
    pub robot: &'a Robot,
    pub path: &'a TaskPath,
    /// The unit vector m of phi = m^T q.
    pub m: Vec<f64>,
    task: TaskScratch,
    rnea: RneaScratch,
    crba: CrbaScratch,
    h: DMatrix<f64>,
    /// The last configuration found (the warm start of the next).
    pub q: Vec<f64>,
}

/// The torques at one instant: tau = tau0 + a phiddot, with the configuration.
pub struct Instant {
    pub q: Vec<f64>,
    pub qdot: Vec<f64>,
    pub tau0: Vec<f64>,
    pub a: Vec<f64>,
}

impl<'a> Param<'a> {
    pub fn new(robot: &'a Robot, path: &'a TaskPath, q0: &[f64]) -> Result<Self, TorqueError> {
        let n = robot.dof();
        let goal = goal_at(robot, path, 0.0).0;
        if goal.dim() + 1 != n {
            return Err(TorqueError::NotRedundant(n as isize - goal.dim() as isize));
        }
        let mut task = TaskScratch::new(robot, &goal);
        task.linearise(robot, &goal, q0);
        let mut m = vec![0.0; n];
        cofactor_null(&task.scaled, &mut m);
        let len = m.iter().map(|x| x * x).sum::<f64>().sqrt();
        if !(len > 1e-12) {
            return Err(TorqueError::Options(
                "the start configuration is singular: phi cannot be defined there".into(),
            ));
        }
        m.iter_mut().for_each(|x| *x /= len);
        Ok(Self {
            robot,
            path,
            m,
            task,
            rnea: RneaScratch::new(&robot.chain),
            crba: CrbaScratch::new(&robot.chain),
            h: DMatrix::zeros(n, n),
            q: q0.to_vec(),
        })
    }

    pub fn phi_of(&self, q: &[f64]) -> f64 {
        self.m.iter().zip(q).map(|(a, b)| a * b).sum()
    }

    /// J_e (row-major n x n) at the current linearisation.
    pub(super) fn extended(&self) -> Vec<f64> {
        let (mm, n) = self.task.scaled.shape();
        let mut a = vec![0.0; n * n];
        for i in 0..n {
            for c in 0..n {
                a[i * n + c] = if i < mm {
                    self.task.scaled[(i, c)]
                } else {
                    self.m[c]
                };
            }
        }
        a
    }

    /// Q(t, phi) from the warm start; None where it does not converge (J_e singular).
    pub fn configuration(&mut self, t: f64, phi: f64) -> Option<Vec<f64>> {
        let (goal, _) = goal_at(self.robot, self.path, t);
        let n = self.q.len();
        let mut q = self.q.clone();
        for _ in 0..30 {
            let r = self.task.linearise(self.robot, &goal, &q);
            let g = phi - self.phi_of(&q);
            if r.norm2.sqrt() < 1e-14 && g.abs() < 1e-14 {
                if q.iter().zip(&self.q).any(|(a, b)| (a - b).abs() > BRANCH) {
                    return None;
                }
                self.q.clone_from(&q);
                return Some(q);
            }
            let mut a = self.extended();
            let mut rhs: Vec<f64> = (0..n)
                .map(|i| if i + 1 < n { self.task.residual[i] } else { g })
                .collect();
            if eliminate(&mut a, n, Some(&mut rhs)).abs() < 1e-14 {
                return None;
            }
            // A limited step keeps Newton on the branch it starts on.
            let big = rhs.iter().fold(0.0_f64, |m, d| m.max(d.abs()));
            let scale = if big > 0.2 { 0.2 / big } else { 1.0 };
            for (qi, d) in q.iter_mut().zip(&rhs) {
                *qi += scale * d;
            }
            if q.iter().zip(&self.q).any(|(a, b)| (a - b).abs() > BRANCH) {
                return None;
            }
        }
        let r = self.task.linearise(self.robot, &goal, &q);
        if r.norm2.sqrt() < 1e-10 && !q.iter().zip(&self.q).any(|(a, b)| (a - b).abs() > BRANCH) {
            self.q.clone_from(&q);
            Some(q)
        } else {
            None
        }
    }

    /// The torques at (t, phi, phidot) as tau0 + a phiddot.
    pub fn instant(&mut self, t: f64, phi: f64, phidot: f64) -> Option<Instant> {
        let q = self.configuration(t, phi)?;
        let n = q.len();
        let (goal, s) = goal_at(self.robot, self.path, t);
        self.task.linearise(self.robot, &goal, &q);
        let inv_l = self.task.inv_l();
        let a_e = self.extended();
        let mut rhs: Vec<f64> = (0..n)
            .map(|i| {
                if i + 1 < n {
                    let row = goal.rows[i];
                    let v = if row < 3 {
                        s.velocity[row]
                    } else {
                        s.omega[row - 3]
                    };
                    v * Goal::row_scale(row, inv_l)
                } else {
                    phidot
                }
            })
            .collect();
        let mut a1 = a_e.clone();
        if eliminate(&mut a1, n, Some(&mut rhs)).abs() < 1e-14 {
            return None;
        }
        let qdot = rhs;
        let d = &self.task.data;
        let drift = drift_from_frames(&self.robot.chain, &d.frames, &d.tool, &qdot);
        let mut acc: Vec<f64> = (0..n)
            .map(|i| {
                if i + 1 < n {
                    let row = goal.rows[i];
                    let acc = if row < 3 {
                        s.acceleration[row]
                    } else {
                        s.alpha[row - 3]
                    };
                    Goal::row_scale(row, inv_l) * (acc - drift[row])
                } else {
                    0.0
                }
            })
            .collect();
        let mut a2 = a_e.clone();
        eliminate(&mut a2, n, Some(&mut acc));
        let mut b = vec![0.0; n];
        b[n - 1] = 1.0;
        let mut a3 = a_e;
        eliminate(&mut a3, n, Some(&mut b));
        let mut tau0 = vec![0.0; n];
        rnea(
            &self.robot.chain,
            &self.robot.gravity,
            &q,
            &qdot,
            &acc,
            &mut self.rnea,
            &mut tau0,
        );
        inertia_matrix(&self.robot.chain, &q, &mut self.crba, &mut self.h);
        let a: Vec<f64> = (0..n)
            .map(|i| (0..n).map(|k| self.h[(i, k)] * b[k]).sum())
            .collect();
        Some(Instant { q, qdot, tau0, a })
    }

    /// |tau|^2 at (t, phi, phidot, u).
    pub(super) fn tau2(&mut self, t: f64, phi: f64, phidot: f64, u: f64) -> Option<f64> {
        let i = self.instant(t, phi, phidot)?;
        Some(
            i.tau0
                .iter()
                .zip(&i.a)
                .map(|(t0, a)| (t0 + a * u).powi(2))
                .sum(),
        )
    }

    /// tau at (t, phi, phidot, u) with its partials in phi and phidot (central
    /// differences; d tau / du = a exactly). The warm start moves to this instant.
    pub(super) fn linear(&mut self, t: f64, phi: f64, phidot: f64, u: f64) -> Option<Linear> {
        let i = self.instant(t, phi, phidot)?;
        let base = self.q.clone();
        let tau_at = |p: &mut Self, phi: f64, phidot: f64| -> Option<Vec<f64>> {
            p.q.clone_from(&base);
            let i = p.instant(t, phi, phidot)?;
            Some(i.tau0.iter().zip(&i.a).map(|(t0, a)| t0 + a * u).collect())
        };
        let hp = 1e-6 * (1.0 + phi.abs());
        let hv = 1e-6 * (1.0 + phidot.abs());
        let pp = tau_at(self, phi + hp, phidot);
        let pm = tau_at(self, phi - hp, phidot);
        let vp = tau_at(self, phi, phidot + hv);
        let vm = tau_at(self, phi, phidot - hv);
        self.q = base;
        let (pp, pm, vp, vm) = (pp?, pm?, vp?, vm?);
        let tau = i.tau0.iter().zip(&i.a).map(|(t0, a)| t0 + a * u).collect();
        Some(Linear {
            tau,
            d_phi: pp
                .iter()
                .zip(&pm)
                .map(|(a, b)| (a - b) / (2.0 * hp))
                .collect(),
            d_phidot: vp
                .iter()
                .zip(&vm)
                .map(|(a, b)| (a - b) / (2.0 * hv))
                .collect(),
            at: i,
        })
    }
}

/// tau = tau0 + a u at one instant with its partials.
pub struct Linear {
    pub tau: Vec<f64>,
    pub d_phi: Vec<f64>,
    pub d_phidot: Vec<f64>,
    pub at: Instant,
}
