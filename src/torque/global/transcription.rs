//! The direct transcription: phi(t) a uniform cubic B-spline clamped at the start (and
//! at the end when coming to rest), the cost by three-point Gauss per interval,
//! minimised by Levenberg-Marquardt on the torques at the Gauss points; its optimum
//! gives the shooting its initial costates.

use nalgebra::{DMatrix, DVector};

use super::GlobalSolution;
use super::param::Param;

/// The direct transcription of the same problem.
pub(super) struct Transcription<'p, 'a> {
    pub(super) p: &'p mut Param<'a>,
    /// The start configuration (every evaluation continues from it).
    pub(super) q0: Vec<f64>,
    /// Knot spacing, s; N intervals.
    pub(super) h: f64,
    pub(super) n: usize,
    pub(super) phi0: f64,
    pub(super) rest: bool,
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
    pub(super) fn controls(&self, free: &[f64]) -> Vec<f64> {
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
    pub(super) fn dependence(&self, k: usize) -> (usize, f64) {
        match k {
            0 => (0, 1.0),
            1 => (0, -0.5),
            k if self.rest && k == self.n + 2 => (self.n - 2, 1.0),
            k => (k - 2, 1.0),
        }
    }

    pub(super) fn free_count(&self) -> usize {
        if self.rest { self.n } else { self.n + 1 }
    }

    /// The interval and local coordinate of t.
    pub(super) fn locate(&self, t: f64) -> (usize, f64) {
        let x = (t / self.h).clamp(0.0, self.n as f64);
        let k = (x.floor() as usize).min(self.n - 1);
        (k, x - k as f64)
    }

    /// phi, phidot, phiddot at t from the control points.
    pub(super) fn eval(&self, c: &[f64], t: f64) -> (f64, f64, f64) {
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
    pub(super) fn minimise(&mut self, mut free: Vec<f64>) -> Option<(f64, Vec<f64>)> {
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
    pub(super) fn costates(&mut self, c: &[f64], ts: &[f64]) -> Option<Vec<(Vec<f64>, [f64; 4])>> {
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
    pub(super) fn motion(&mut self, c: &[f64], cost: f64, per: usize) -> Option<GlobalSolution> {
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
