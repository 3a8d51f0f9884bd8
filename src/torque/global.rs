//! Global torque optimisation (seed section 5.2): the motion along the whole path that
//! minimises the integral of |tau|^2, for r = 1.
//!
//! The redundancy is parametrised by phi = m^T q (m the unit null vector at the start):
//! x(t) and phi fix q = Q(t, phi) (Newton on [f(q) - x; m^T q - phi] = 0, continued in
//! time from the start so that the branch never jumps), and with J_e = [J; m^T],
//! qdot = J_e^-1 [xdot; phidot] and qddot = J_e^-1 ([xddot; phiddot] - [Jdot qdot; 0]),
//! so tau = tau0 + a phiddot with a = H J_e^-1 e_n. The cost is a functional of phi,
//! phidot and phiddot; its Euler-Lagrange equation is of fourth order in phi. It is
//! integrated in its Hamiltonian form (the same equation, first order): state
//! (phi, phidot), costates (l1, l2), phiddot = -(l2 / 2 + a^T tau0) / |a|^2
//! (stationarity), l1' = -d|tau|^2/dphi, l2' = -d|tau|^2/dphidot - l1 (partials at fixed
//! phiddot, by central differences).
//!
//! Start: the given configuration (phi(0), phidot(0)). Free end: the transversality
//! conditions l1(T) = l2(T) = 0; come to rest: l1(T) = 0 and phidot(T) = 0 (qdot(T) = 0
//! on a rest-to-rest path). Shooting over the two unknown initial values (equivalently the
//! unknown initial derivatives phiddot(0) and phidddot(0)) by Newton. The Hamiltonian
//! flow is unstable (costates grow exponentially on long moves), so when single shooting
//! fails the same problem is solved by multiple shooting: 2, 4, ... segments whose start
//! states and costates are unknowns too, matched at the joins.
//!
//! The direct transcription: phi(t) as a uniform cubic B-spline clamped at the start (and
//! at the end when coming to rest), the cost by three-point Gauss per interval. The cost is
//! a sum of squares of torques, so it is minimised by Levenberg-Marquardt on the torques
//! at the Gauss points (d tau / d phiddot = a exactly, the other partials by central
//! differences), from the local methods' motions. Its optimum gives the shooting its
//! initial costates (l2 = -2 a^T tau, l1 = -l2' - d|tau|^2/dphidot along it), and the two
//! must agree.

use nalgebra::{DMatrix, DVector};

use super::local::{TorqueError, goal_at};
use crate::dynamics::integrate::{Control, Integrator, OdeScratch, integrate};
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
    fn extended(&self) -> Vec<f64> {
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
    fn tau2(&mut self, t: f64, phi: f64, phidot: f64, u: f64) -> Option<f64> {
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
    fn linear(&mut self, t: f64, phi: f64, phidot: f64, u: f64) -> Option<Linear> {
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

/// A global solution (the shooting's or the transcription's motion).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct GlobalSolution {
    /// Integral of |tau|^2 dt, N^2 m^2 s.
    pub cost: f64,
    /// phiddot(0) and phidddot(0): the unknown initial derivatives found.
    pub phi_ddot0: f64,
    pub phi_dddot0: f64,
    /// The end and matching conditions left unmet (0 for the transcription).
    pub residual: f64,
    /// Shooting segments (1: single shooting; 0: the transcription).
    pub segments: usize,
    pub t: Vec<f64>,
    pub q: Vec<Vec<f64>>,
    pub qdot: Vec<Vec<f64>>,
    pub tau: Vec<Vec<f64>>,
}

/// The end of one integrated segment.
struct Shot {
    /// (phi, phidot, l1, l2, cost) at the end.
    y: [f64; 5],
    /// (t, phiddot) at the accepted steps.
    controls: Vec<(f64, f64)>,
}

/// Integrate the Hamiltonian system over [t0, t1] from (phi, phidot, l1, l2) = y0 with
/// the warm start `q_warm`; with `record`, append the motion to `sol`.
fn shoot(
    p: &mut Param,
    t0: f64,
    t1: f64,
    y0: [f64; 4],
    q_warm: &[f64],
    rtol: f64,
    mut sol: Option<&mut GlobalSolution>,
) -> Option<Shot> {
    p.q = q_warm.to_vec();
    let mut y = [y0[0], y0[1], y0[2], y0[3], 0.0];
    let mut ode = OdeScratch::default();
    let cell = std::cell::RefCell::new(&mut *p);
    let control = |p: &mut Param, t: f64, y: &[f64]| -> Option<(f64, Instant)> {
        let i = p.instant(t, y[0], y[1])?;
        let aa: f64 = i.a.iter().map(|x| x * x).sum();
        let at: f64 = i.a.iter().zip(&i.tau0).map(|(a, b)| a * b).sum();
        Some((-(y[3] / 2.0 + at) / aa, i))
    };
    let mut controls: Vec<(f64, f64)> = Vec::new();
    let result = integrate(
        &mut y,
        t0,
        t1,
        Integrator::DormandPrince {
            rtol,
            atol: rtol * 1e-2,
        },
        &mut ode,
        |t, y, dy| -> Result<(), ()> {
            let mut p = cell.borrow_mut();
            let (u, i) = control(&mut p, t, y).ok_or(())?;
            let tau2: f64 = i
                .tau0
                .iter()
                .zip(&i.a)
                .map(|(t0, a)| (t0 + a * u).powi(2))
                .sum();
            let hp = 1e-6 * (1.0 + y[0].abs());
            let hv = 1e-6 * (1.0 + y[1].abs());
            let dphi = (p.tau2(t, y[0] + hp, y[1], u).ok_or(())?
                - p.tau2(t, y[0] - hp, y[1], u).ok_or(())?)
                / (2.0 * hp);
            let dphidot = (p.tau2(t, y[0], y[1] + hv, u).ok_or(())?
                - p.tau2(t, y[0], y[1] - hv, u).ok_or(())?)
                / (2.0 * hv);
            // Back to this instant's configuration for the next warm start.
            p.configuration(t, y[0]).ok_or(())?;
            dy[0] = y[1];
            dy[1] = u;
            dy[2] = -dphi;
            dy[3] = -dphidot - y[2];
            dy[4] = tau2;
            Ok(())
        },
        |t, y| {
            let mut p = cell.borrow_mut();
            if let Some((u, i)) = control(&mut p, t, y) {
                controls.push((t, u));
                if let Some(sol) = sol.as_deref_mut() {
                    // A join repeats the previous segment's last sample.
                    if sol.t.last().is_none_or(|&last| t > last) {
                        sol.t.push(t);
                        sol.tau
                            .push(i.tau0.iter().zip(&i.a).map(|(t0, a)| t0 + a * u).collect());
                        sol.q.push(i.q);
                        sol.qdot.push(i.qdot);
                    }
                }
            }
            Control::Continue
        },
    );
    result.ok()?;
    Some(Shot { y, controls })
}

/// The direct transcription of the same problem.
struct Transcription<'p, 'a> {
    p: &'p mut Param<'a>,
    /// The start configuration (every evaluation continues from it).
    q0: Vec<f64>,
    /// Knot spacing, s; N intervals.
    h: f64,
    n: usize,
    phi0: f64,
    rest: bool,
}

/// Three-point Gauss on [0, 1]: (abscissa, weight).
const GAUSS: [(f64, f64); 3] = [
    (0.112_701_665_379_258_3, 5.0 / 18.0),
    (0.5, 8.0 / 18.0),
    (0.887_298_334_620_741_7, 5.0 / 18.0),
];

/// The uniform cubic B-spline's four basis values at u in [0, 1] and their first and
/// second derivatives in u.
fn basis(u: f64) -> ([f64; 4], [f64; 4], [f64; 4]) {
    let (u2, u3) = (u * u, u * u * u);
    let v = [
        (1.0 - u).powi(3),
        3.0 * u3 - 6.0 * u2 + 4.0,
        -3.0 * u3 + 3.0 * u2 + 3.0 * u + 1.0,
        u3,
    ]
    .map(|x| x / 6.0);
    let d = [
        -3.0 * (1.0 - u).powi(2),
        9.0 * u2 - 12.0 * u,
        -9.0 * u2 + 6.0 * u + 3.0,
        3.0 * u2,
    ]
    .map(|x| x / 6.0);
    let dd = [6.0 * (1.0 - u), 18.0 * u - 12.0, -18.0 * u + 6.0, 6.0 * u].map(|x| x / 6.0);
    (v, d, dd)
}

/// The torques at the Gauss points, weighted so that their squares sum to the cost, and
/// their Jacobian in the free control points.
struct Residuals {
    r: DVector<f64>,
    jac: Option<DMatrix<f64>>,
}

impl Transcription<'_, '_> {
    /// All N + 3 control points from the free ones (start clamped: phi(0) = phi0,
    /// phidot(0) = 0; with `rest` also phidot(T) = 0).
    fn controls(&self, free: &[f64]) -> Vec<f64> {
        // c[k] is the coefficient of B(t/h - k + 1), k = 0..N+2 (c_{-1} .. c_{N+1}).
        let n = self.n;
        let mut c = vec![0.0; n + 3];
        c[2..2 + free.len()].copy_from_slice(free);
        // phidot(0) = (c_1 - c_{-1}) / 2h = 0: c_{-1} = c_1; phi(0) = (c_{-1} + 4 c_0 + c_1) / 6.
        c[0] = c[2];
        c[1] = (6.0 * self.phi0 - 2.0 * c[2]) / 4.0;
        if self.rest {
            c[n + 2] = c[n];
        }
        c
    }

    /// d c_k / d free_j: the free index and factor each control point depends on.
    fn dependence(&self, k: usize) -> (usize, f64) {
        match k {
            0 => (0, 1.0),
            1 => (0, -0.5),
            k if self.rest && k == self.n + 2 => (self.n - 2, 1.0),
            k => (k - 2, 1.0),
        }
    }

    fn free_count(&self) -> usize {
        if self.rest { self.n } else { self.n + 1 }
    }

    /// The interval and local coordinate of t.
    fn locate(&self, t: f64) -> (usize, f64) {
        let x = (t / self.h).clamp(0.0, self.n as f64);
        let k = (x.floor() as usize).min(self.n - 1);
        (k, x - k as f64)
    }

    /// phi, phidot, phiddot at t from the control points.
    fn eval(&self, c: &[f64], t: f64) -> (f64, f64, f64) {
        let (k, u) = self.locate(t);
        let (v, d, dd) = basis(u);
        let dot = |w: [f64; 4]| (0..4).map(|i| w[i] * c[k + i]).sum::<f64>();
        (dot(v), dot(d) / self.h, dot(dd) / (self.h * self.h))
    }

    /// The weighted torques at every Gauss point, continued in time from q0; None where
    /// a configuration does not exist on the branch.
    fn residuals(&mut self, free: &[f64], with_jac: bool) -> Option<Residuals> {
        let c = self.controls(free);
        let dof = self.q0.len();
        let points = 3 * self.n;
        let mut r = DVector::zeros(points * dof);
        let mut jac = with_jac.then(|| DMatrix::zeros(points * dof, self.free_count()));
        self.p.q.clone_from(&self.q0);
        for k in 0..self.n {
            for (g, (x, w)) in GAUSS.iter().enumerate() {
                let t = (k as f64 + x) * self.h;
                let (phi, phid, phidd) = self.eval(&c, t);
                let s = (w * self.h).sqrt();
                let row = (3 * k + g) * dof;
                if let Some(jac) = jac.as_mut() {
                    let lin = self.p.linear(t, phi, phid, phidd)?;
                    let (v, d, dd) = basis(*x);
                    for i in 0..dof {
                        r[row + i] = s * lin.tau[i];
                        for b in 0..4 {
                            let (j, f) = self.dependence(k + b);
                            let dc = lin.d_phi[i] * v[b]
                                + lin.d_phidot[i] * d[b] / self.h
                                + lin.at.a[i] * dd[b] / (self.h * self.h);
                            jac[(row + i, j)] += s * f * dc;
                        }
                    }
                } else {
                    let i = self.p.instant(t, phi, phid)?;
                    for d in 0..dof {
                        r[row + d] = s * (i.tau0[d] + i.a[d] * phidd);
                    }
                }
            }
        }
        Some(Residuals { r, jac })
    }

    /// Levenberg-Marquardt from `free`: the optimal free control points and the cost.
    fn minimise(&mut self, mut free: Vec<f64>) -> Option<(f64, Vec<f64>)> {
        let mut cur = self.residuals(&free, true)?;
        let mut cost = cur.r.norm_squared();
        let mut lambda = 1e-3;
        for _ in 0..200 {
            let jac = cur.jac.as_ref()?;
            let jtj = jac.transpose() * jac;
            let g = jac.transpose() * &cur.r;
            let mut accepted = None;
            while lambda < 1e12 {
                let mut a = jtj.clone();
                for i in 0..a.nrows() {
                    a[(i, i)] += lambda * (jtj[(i, i)] + 1e-12);
                }
                let Some(chol) = a.cholesky() else {
                    lambda *= 10.0;
                    continue;
                };
                let step = chol.solve(&(-&g));
                let cand: Vec<f64> = free.iter().zip(step.iter()).map(|(x, d)| x + d).collect();
                if let Some(rc) = self.residuals(&cand, false) {
                    let c = rc.r.norm_squared();
                    if c < cost {
                        accepted = Some((cand, c, step.amax()));
                        break;
                    }
                }
                lambda *= 4.0;
            }
            let Some((cand, c, step)) = accepted else {
                break;
            };
            let gain = cost - c;
            free = cand;
            cost = c;
            lambda = (lambda / 5.0).max(1e-12);
            if gain <= 1e-14 * cost
                || step <= 1e-12 * (1.0 + free.iter().fold(0.0_f64, |m, x| m.max(x.abs())))
            {
                break;
            }
            cur = self.residuals(&free, true)?;
        }
        Some((cost, free))
    }

    /// Along the optimum at the (sorted) times `ts`: the configuration and the costates
    /// (l1, l2) the Hamiltonian system needs there.
    fn costates(&mut self, c: &[f64], ts: &[f64]) -> Option<Vec<(Vec<f64>, [f64; 4])>> {
        let big_t = self.h * self.n as f64;
        let dt = 1e-4 * big_t;
        self.p.q.clone_from(&self.q0);
        let mut walk = 0.0;
        let mut out = Vec::with_capacity(ts.len());
        for &t in ts {
            // Continue the branch in small steps up to t.
            while walk + 0.25 * self.h < t {
                walk += 0.25 * self.h;
                let (phi, ..) = self.eval(c, walk);
                self.p.configuration(walk, phi)?;
            }
            let (phi, phid, phidd) = self.eval(c, t);
            let lin = self.p.linear(t, phi, phid, phidd)?;
            let base = self.p.q.clone();
            let l2_of = |tr: &mut Self, s: f64| -> Option<f64> {
                tr.p.q.clone_from(&base);
                let (phi, phid, phidd) = tr.eval(c, s);
                let i = tr.p.instant(s, phi, phid)?;
                Some(
                    -2.0 * i
                        .a
                        .iter()
                        .zip(&i.tau0)
                        .map(|(a, t0)| a * (t0 + a * phidd))
                        .sum::<f64>(),
                )
            };
            let l2 = -2.0
                * lin
                    .at
                    .a
                    .iter()
                    .zip(&lin.tau)
                    .map(|(a, t)| a * t)
                    .sum::<f64>();
            let (lo, hi) = ((t - dt).max(0.0), (t + dt).min(big_t));
            let l2dot = (l2_of(self, hi)? - l2_of(self, lo)?) / (hi - lo);
            self.p.q.clone_from(&base);
            let dv = 2.0
                * lin
                    .tau
                    .iter()
                    .zip(&lin.d_phidot)
                    .map(|(a, b)| a * b)
                    .sum::<f64>();
            out.push((lin.at.q.clone(), [phi, phid, -l2dot - dv, l2]));
            walk = t;
        }
        Some(out)
    }

    /// The optimum's motion sampled `per` times per interval.
    fn motion(&mut self, c: &[f64], cost: f64, per: usize) -> Option<GlobalSolution> {
        let mut sol = GlobalSolution {
            cost,
            ..GlobalSolution::default()
        };
        self.p.q.clone_from(&self.q0);
        for j in 0..=self.n * per {
            let t = self.h * j as f64 / per as f64;
            let (phi, phid, phidd) = self.eval(c, t);
            let i = self.p.instant(t, phi, phid)?;
            sol.tau.push(
                i.tau0
                    .iter()
                    .zip(&i.a)
                    .map(|(t0, a)| t0 + a * phidd)
                    .collect(),
            );
            sol.t.push(t);
            sol.q.push(i.q);
            sol.qdot.push(i.qdot);
            if j == 0 {
                sol.phi_ddot0 = phidd;
                let (k, _) = self.locate(0.0);
                sol.phi_dddot0 =
                    (c[k + 3] - 3.0 * c[k + 2] + 3.0 * c[k + 1] - c[k]) / self.h.powi(3);
            }
        }
        Some(sol)
    }
}

/// What the global method found: the shooting's solution (when it converged) and the
/// transcription's.
#[derive(Debug, Clone, PartialEq)]
pub struct GlobalOutcome {
    pub shooting: Option<GlobalSolution>,
    pub transcription: Option<GlobalSolution>,
}

/// Multiple shooting over `k` segments from the transcription's states and costates at
/// the joins. Unknowns: (l1, l2) at the start, (phi, phidot, l1, l2) at each later join;
/// conditions: continuity at the joins and the end conditions.
fn multiple_shooting(
    p: &mut Param,
    q0: &[f64],
    guesses: &[(Vec<f64>, [f64; 4])],
    rest: bool,
    rtol: f64,
) -> Option<GlobalSolution> {
    let k = guesses.len();
    let big_t = p.path.duration;
    let times: Vec<f64> = (0..=k).map(|s| big_t * s as f64 / k as f64).collect();
    let warm: Vec<Vec<f64>> = std::iter::once(q0.to_vec())
        .chain(guesses[1..].iter().map(|g| g.0.clone()))
        .collect();
    let (phi0, phidot0) = (guesses[0].1[0], 0.0);
    let dim = 4 * k - 2;
    let mut x: Vec<f64> = std::iter::once(&guesses[0].1[2..4])
        .chain(guesses[1..].iter().map(|g| &g.1[..]))
        .flatten()
        .copied()
        .collect();
    let start = |x: &[f64], s: usize| -> [f64; 4] {
        if s == 0 {
            [phi0, phidot0, x[0], x[1]]
        } else {
            [x[4 * s - 2], x[4 * s - 1], x[4 * s], x[4 * s + 1]]
        }
    };
    // The residual block of segment s from its end state.
    let block = |x: &[f64], s: usize, y: &[f64; 5]| -> Vec<f64> {
        if s + 1 < k {
            let next = start(x, s + 1);
            (0..4).map(|i| y[i] - next[i]).collect()
        } else if rest {
            vec![y[2], y[1]]
        } else {
            vec![y[2], y[3]]
        }
    };
    let ends = |p: &mut Param, x: &[f64]| -> Option<Vec<[f64; 5]>> {
        (0..k)
            .map(|s| {
                shoot(p, times[s], times[s + 1], start(x, s), &warm[s], rtol, None).map(|sh| sh.y)
            })
            .collect()
    };
    let assemble = |x: &[f64], ends: &[[f64; 5]]| -> Vec<f64> {
        (0..k).flat_map(|s| block(x, s, &ends[s])).collect()
    };
    let mut y_ends = ends(p, &x)?;
    let mut r = assemble(&x, &y_ends);
    let norm = |r: &[f64]| r.iter().map(|v| v * v).sum::<f64>().sqrt();
    let scale = |x: &[f64]| 1.0 + x.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    for _ in 0..40 {
        let nr = norm(&r);
        if nr < 1e-10 * scale(&x) {
            break;
        }
        // The Jacobian: a segment's start variables move its own end (forward
        // differences) and, through the matching, the previous block (exactly -1).
        let mut jac = DMatrix::<f64>::zeros(dim, dim);
        for s in 0..k {
            let vars: Vec<usize> = if s == 0 {
                vec![0, 1]
            } else {
                (4 * s - 2..4 * s + 2).collect()
            };
            for &v in &vars {
                let h = 1e-6 * (1.0 + x[v].abs());
                let mut xp = x.clone();
                xp[v] += h;
                let yp = shoot(
                    p,
                    times[s],
                    times[s + 1],
                    start(&xp, s),
                    &warm[s],
                    rtol,
                    None,
                )?
                .y;
                let (bp, b0) = (block(&xp, s, &yp), block(&x, s, &y_ends[s]));
                for (i, (a, b)) in bp.iter().zip(&b0).enumerate() {
                    jac[(4 * s + i, v)] = (a - b) / h;
                }
                if s > 0 {
                    // Block s - 1 is y_{s-1}(end) - start(s): d/dv = -1 on its own row.
                    jac[(4 * (s - 1) + (v + 2 - 4 * s), v)] = -1.0;
                }
            }
        }
        let step = jac
            .lu()
            .solve(&DVector::from_iterator(dim, r.iter().map(|v| -v)))?;
        let mut t = 1.0;
        let mut improved = false;
        for _ in 0..12 {
            let cand: Vec<f64> = x.iter().zip(step.iter()).map(|(a, d)| a + t * d).collect();
            if let Some(ye) = ends(p, &cand) {
                let rc = assemble(&cand, &ye);
                if norm(&rc) < nr {
                    x = cand;
                    r = rc;
                    y_ends = ye;
                    improved = true;
                    break;
                }
            }
            t *= 0.5;
        }
        if !improved {
            break;
        }
    }
    let residual = norm(&r);
    if !(residual < 1e-6 * scale(&x)) {
        return None;
    }
    let mut sol = GlobalSolution {
        residual,
        segments: k,
        ..GlobalSolution::default()
    };
    for s in 0..k {
        let shot = shoot(
            p,
            times[s],
            times[s + 1],
            start(&x, s),
            &warm[s],
            rtol,
            Some(&mut sol),
        )?;
        sol.cost += shot.y[4];
        if s == 0
            && let [(t0, u0), (t1, u1), ..] = shot.controls[..]
        {
            sol.phi_ddot0 = u0;
            sol.phi_dddot0 = (u1 - u0) / (t1 - t0).max(1e-300);
        }
    }
    p.q = q0.to_vec();
    Some(sol)
}

/// The global optimum from q0 at rest: the transcription from each of `starts` (earlier
/// motions as (t, q) lists) and from phi = phi(0), then shooting from the best, on 1, 2,
/// 4, ... segments until it converges.
pub fn solve(
    robot: &Robot,
    path: &TaskPath,
    q0: &[f64],
    starts: &[(Vec<f64>, Vec<Vec<f64>>)],
    nodes: usize,
    rest: bool,
    rtol: f64,
) -> Result<GlobalOutcome, TorqueError> {
    let mut p = Param::new(robot, path, q0)?;
    let phi0 = p.phi_of(q0);
    let nodes = nodes.max(4);
    let big_t = path.duration;
    let mut tr = Transcription {
        p: &mut p,
        q0: q0.to_vec(),
        h: big_t / nodes as f64,
        n: nodes,
        phi0,
        rest,
    };
    let count = tr.free_count();
    // Knot values of phi from each start, as the free control points.
    let mut guesses = vec![vec![phi0; count]];
    for (ts, qs) in starts {
        if ts.len() < 2 {
            continue;
        }
        let at = |t: f64| -> f64 {
            let i = ts
                .partition_point(|&s| s <= t)
                .saturating_sub(1)
                .min(ts.len() - 2);
            let w = ((t - ts[i]) / (ts[i + 1] - ts[i]).max(1e-300)).clamp(0.0, 1.0);
            let (a, b) = (tr.p.phi_of(&qs[i]), tr.p.phi_of(&qs[i + 1]));
            a + w * (b - a)
        };
        guesses.push(
            (0..count)
                .map(|k| at(((k + 1) as f64 * tr.h).min(big_t)))
                .collect(),
        );
    }
    let mut best: Option<(f64, Vec<f64>)> = None;
    for g in guesses {
        if let Some((cost, free)) = tr.minimise(g)
            && best.as_ref().is_none_or(|b| cost < b.0)
        {
            best = Some((cost, free));
        }
    }
    let Some((cost, free)) = best else {
        return Ok(GlobalOutcome {
            shooting: None,
            transcription: None,
        });
    };
    let c = tr.controls(&free);
    let transcription = tr.motion(&c, cost, 8);
    let mut shooting = None;
    for k in [1, 2, 4, 8, 16] {
        let ts: Vec<f64> = (0..k).map(|s| big_t * s as f64 / k as f64).collect();
        let Some(guesses) = tr.costates(&c, &ts) else {
            break;
        };
        if let Some(sol) = multiple_shooting(tr.p, q0, &guesses, rest, rtol) {
            shooting = Some(sol);
            break;
        }
    }
    Ok(GlobalOutcome {
        shooting,
        transcription,
    })
}
