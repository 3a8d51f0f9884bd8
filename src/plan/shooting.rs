//! Shooting: the boundary value problems of [`super::Bvp`] as root finding over the
//! initial value problems of [`super::ode`].
//!
//! Start postures are parametrised by arc length phi along each self-motion component at
//! the path's start (traced by [`crate::selfmotion`]); a posture is reached from the
//! nearest traced point by integrating dq/ds = n(q) (the unit null vector, continued)
//! and correcting onto f(q) = x, so that phi -> q is smooth and roots refine to full
//! accuracy.

use nalgebra::DMatrix;

use super::ode::{Formulation, Motion, PlanOde, goal_at, ibvp, pinv_velocity};
use super::{LandscapePoint, PlanError, Solution};
use crate::dynamics::integrate::{Control, Integrator, OdeScratch, integrate};
use crate::model::Robot;
use crate::model::joint_space::{posture_distance, wrap_if_unlimited};
use crate::selfmotion::{self, SearchOptions, SearchScratch, SelfMotion, Trace};
use crate::task::path::TaskPath;
use crate::task::{Goal, TaskScratch};
use rayon::prelude::*;

/// The self-motion components at the path's start, and postures along them by arc
/// length.
#[derive(Clone)]
struct StartPostures {
    curves: Vec<Trace>,
    goal: Goal,
    task: TaskScratch,
    ode: OdeScratch,
}

impl StartPostures {
    fn new(robot: &Robot, path: &TaskPath, q0: &[f64]) -> Result<Self, PlanError> {
        let (goal, _) = goal_at(robot, path, 0.0);
        let mut s = SearchScratch::new(robot, &goal);
        let sm =
            selfmotion::find_components(robot, &goal, &[q0], &SearchOptions::default(), &mut s);
        let curves = match sm {
            SelfMotion::Curves(c) => c,
            _ => {
                return Err(PlanError::NotRedundantByOne(
                    robot.dof() as isize - goal.dim() as isize,
                ));
            }
        };
        Ok(Self {
            task: TaskScratch::new(robot, &goal),
            goal,
            curves,
            ode: OdeScratch::default(),
        })
    }

    /// The posture at arc length phi along component c.
    fn at(&mut self, robot: &Robot, c: usize, phi: f64) -> Option<Vec<f64>> {
        let curve = &self.curves[c];
        let pts = &curve.points;
        let phi = if curve.closed() {
            phi.rem_euclid(curve.length)
        } else {
            phi.clamp(0.0, curve.length)
        };
        let i = pts.partition_point(|p| p.arc <= phi).saturating_sub(1);
        let mut q = pts[i].q.clone();
        let next = if i + 1 < pts.len() {
            &pts[i + 1].q
        } else {
            &pts[0].q
        };
        let dir: Vec<f64> = (0..q.len())
            .map(|k| wrap_if_unlimited(robot, k, next[k] - q[k]))
            .collect();
        let span = phi - pts[i].arc;
        if span > 0.0 {
            let n = q.len();
            let goal = self.goal.clone();
            let task = &mut self.task;
            let mut sign = 1.0;
            let mut first = true;
            integrate::<()>(
                &mut q,
                0.0,
                span,
                Integrator::DormandPrince {
                    rtol: 1e-12,
                    atol: 1e-14,
                },
                &mut self.ode,
                |_, q, dq| {
                    task.linearise(robot, &goal, q);
                    task.decompose(true);
                    let nv: Vec<f64> = task.null_vector().iter().copied().collect();
                    if first {
                        let d: f64 = nv.iter().zip(&dir).map(|(a, b)| a * b).sum();
                        sign = if d < 0.0 { -1.0 } else { 1.0 };
                        first = false;
                    }
                    for k in 0..n {
                        dq[k] = sign * nv[k];
                    }
                    Ok(())
                },
                |_, _| Control::Continue,
            )
            .ok()?;
        }
        self.task
            .correct(robot, &self.goal, &mut q, 1e-13, 20, None)?;
        Some(q)
    }
}

/// The difference a - b with revolute joints without limits wrapped.
fn diff(robot: &Robot, a: &[f64], b: &[f64]) -> Vec<f64> {
    (0..a.len())
        .map(|i| wrap_if_unlimited(robot, i, a[i] - b[i]))
        .collect()
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// qdot(0) = J^+ xdot(0) + N alpha0 at q0 (N anchored at q0).
fn start_velocity(k: &mut PlanOde, q0: &[f64], alpha0: &[f64]) -> Vec<f64> {
    let n = q0.len();
    let mut qd = vec![0.0; n];
    pinv_velocity(k, 0.0, q0, &mut qd);
    k.anchor(0.0, q0);
    for (c, a) in alpha0.iter().enumerate() {
        for (j, x) in qd.iter_mut().enumerate() {
            *x += k.e[(j, c)] * a;
        }
    }
    qd
}

/// A root in [a, b] of a scalar function with f(a) f(b) < 0, by the Illinois variant of
/// false position (superlinear, never leaves the bracket), to |f| <= ftol or a bracket
/// narrower than tol.
fn bracketed_root(
    mut a: f64,
    mut fa: f64,
    mut b: f64,
    mut fb: f64,
    tol: f64,
    ftol: f64,
    f: &mut dyn FnMut(f64) -> Option<f64>,
) -> Option<(f64, f64, Option<f64>)> {
    let mut side = 0;
    // The slope through the last two points (for the polish's first step).
    let slope = |x0: f64, f0: f64, x1: f64, f1: f64| {
        let s = (f1 - f0) / (x1 - x0);
        (s.is_finite() && s != 0.0).then_some(s)
    };
    for _ in 0..80 {
        let c = (a * fb - b * fa) / (fb - fa);
        let c = if c.is_finite() && c > a.min(b) && c < a.max(b) {
            c
        } else {
            0.5 * (a + b)
        };
        let fc = f(c)?;
        if fc.abs() <= ftol || (b - a).abs() < tol {
            return Some((c, fc, slope(b, fb, c, fc)));
        }
        if fc * fb < 0.0 {
            a = b;
            fa = fb;
            side = 0;
        } else {
            fa *= if side == 1 { 0.5 } else { 1.0 };
            side = 1;
        }
        b = c;
        fb = fc;
    }
    Some((b, fb, None))
}

/// Polish a root x0 of f by secant steps to |f| <= ftol: the first from x0 along
/// `slope` (the bracketing's, when known and the step it gives is short), else from x0
/// and x0 + dx. The steps stay within `bracket` (where the scan saw the sign change):
/// a step out of it ends the polish with the best point so far, rather than chasing a
/// root the scan did not bracket (far out, where every evaluation is an IVP of violent
/// motion and costly).
fn polish(
    x0: f64,
    dx: f64,
    ftol: f64,
    slope: Option<f64>,
    bracket: (f64, f64),
    f: &mut dyn FnMut(f64) -> Option<f64>,
) -> Option<(f64, f64)> {
    let (lo, hi) = (bracket.0.min(bracket.1), bracket.0.max(bracket.1));
    let inside = |x: f64| x >= lo && x <= hi;
    let (mut a, mut fa) = (x0, f(x0)?);
    if fa.abs() <= ftol {
        return Some((a, fa));
    }
    let first = match slope {
        Some(s) if (fa / s).abs() <= 1e3 * dx.abs() && fa / s != 0.0 => x0 - fa / s,
        _ => x0 + dx,
    };
    if !inside(first) {
        return Some((a, fa));
    }
    let (mut b, mut fb) = (first, f(first)?);
    for _ in 0..8 {
        if fb.abs() <= ftol || fb == fa {
            break;
        }
        let c = b - fb * (b - a) / (fb - fa);
        if !c.is_finite() || !inside(c) {
            break;
        }
        (a, fa) = (b, fb);
        b = c;
        fb = f(b)?;
    }
    Some(if fb.abs() < fa.abs() {
        (b, fb)
    } else {
        (a, fa)
    })
}

pub(super) struct Shooter<'a, 'b> {
    pub(super) k: &'b mut PlanOde<'a>,
    pub(super) form: Formulation,
    pub(super) evaluations: usize,
    /// The scan's integrator (looser) and the refinement's.
    pub(super) coarse: Integrator,
    pub(super) fine: Integrator,
}

impl Shooter<'_, '_> {
    fn run(&mut self, q0: &[f64], alpha0: &[f64], record: bool) -> Option<Motion> {
        self.run_with(self.fine, q0, alpha0, record)
    }

    /// A survey evaluation: ten times looser than the coarse tolerance (at most 1e-4).
    fn survey(&mut self, q0: &[f64], alpha0: &[f64]) -> Option<Motion> {
        let loose = match self.coarse {
            Integrator::DormandPrince { rtol, atol } => Integrator::DormandPrince {
                rtol: (10.0 * rtol).min(1e-4).max(rtol),
                atol: (10.0 * atol).min(1e-6).max(atol),
            },
            other => other,
        };
        self.run_with(loose, q0, alpha0, false)
    }

    /// A scan evaluation at the coarse tolerance.
    fn scan(&mut self, q0: &[f64], alpha0: &[f64]) -> Option<Motion> {
        self.run_with(self.coarse, q0, alpha0, false)
    }

    fn run_with(
        &mut self,
        integrator: Integrator,
        q0: &[f64],
        alpha0: &[f64],
        record: bool,
    ) -> Option<Motion> {
        self.evaluations += 1;
        self.k.integrator = integrator;
        let qd = start_velocity(self.k, q0, alpha0);
        let m = ibvp(self.k, self.form, q0, &qd, record).ok();
        self.k.integrator = self.fine;
        m
    }

    pub(super) fn solution(
        &mut self,
        q0: &[f64],
        alpha0: &[f64],
        phi: Option<f64>,
        component: Option<usize>,
        residual: f64,
    ) -> Option<Solution> {
        let m = self.run(q0, alpha0, true)?;
        Some(Solution {
            cost: m.cost,
            q_start: q0.to_vec(),
            qdot_start: m.qdot.first().cloned().unwrap_or_default(),
            q_end: m.q_end.clone(),
            qdot_end: m.qdot_end.clone(),
            phi,
            component,
            alpha0: alpha0.to_vec(),
            residual,
            max_position_error: m.max_position_error,
            max_orientation_error: m.max_orientation_error,
            motion: m,
        })
    }
}

/// Natural and periodic problems: shooting over the start postures of every self-motion
/// component at the path's start (components in parallel for the natural problem,
/// merged in component order: the same result for any thread count).
#[allow(clippy::too_many_arguments)]
pub(super) fn over_postures(
    robot: &Robot,
    path: &TaskPath,
    sh: &mut Shooter,
    q_start: &[f64],
    scan: usize,
    range: f64,
    periodic: bool,
    solutions: &mut Vec<Solution>,
    landscape: &mut Vec<LandscapePoint>,
) -> Result<(), PlanError> {
    let r = sh.k.r();
    if r != 1 {
        return Err(PlanError::NotRedundantByOne(r as isize));
    }
    let mut postures = StartPostures::new(robot, path, q_start)?;
    let mut jobs = Vec::new();
    for c in 0..postures.curves.len() {
        let (len, closed) = (postures.curves[c].length, postures.curves[c].closed());
        let m = scan.max(4);
        let count = if closed { m } else { m + 1 };
        let phis: Vec<f64> = (0..count).map(|i| len * i as f64 / m as f64).collect();
        if periodic {
            periodic_roots(
                robot,
                sh,
                &mut postures,
                c,
                &phis,
                range,
                solutions,
                landscape,
            );
            continue;
        }
        jobs.push((c, phis, len, closed));
    }
    // The components are independent: one shooter each, in parallel, merged in
    // component order (the same result for any thread count).
    let parts: Vec<(Vec<Solution>, Vec<LandscapePoint>, usize)> = jobs
        .into_par_iter()
        .map(|(c, phis, len, closed)| {
            let mut k = sh.k.clone();
            let mut own = Shooter {
                k: &mut k,
                form: sh.form,
                evaluations: 0,
                coarse: sh.coarse,
                fine: sh.fine,
            };
            let mut post = postures.clone();
            let (sols, land) = natural_component(robot, &mut own, &mut post, c, &phis, len, closed);
            (sols, land, own.evaluations)
        })
        .collect();
    for (sols, land, evaluations) in parts {
        sh.evaluations += evaluations;
        landscape.extend(land);
        for s in sols {
            if solutions
                .iter()
                .all(|o| posture_distance(robot, &o.q_start, &s.q_start) >= 1e-6)
            {
                solutions.push(s);
            }
        }
    }
    Ok(())
}

/// Two-point problems: shooting over the initial null-space velocity alpha(0) for the
/// zeros of n(q_end)^T (q(T) - q_end), each root checked to reach `end` itself.
#[allow(clippy::too_many_arguments)]
pub(super) fn over_alpha(
    robot: &Robot,
    path: &TaskPath,
    sh: &mut Shooter,
    q_start: &[f64],
    end: &[f64],
    scan: usize,
    range: f64,
    solutions: &mut Vec<Solution>,
    landscape: &mut Vec<LandscapePoint>,
) -> Result<(), PlanError> {
    let r = sh.k.r();
    if r != 1 {
        return Err(PlanError::NotRedundantByOne(r as isize));
    }
    if end.len() != robot.dof() {
        return Err(PlanError::Options(format!(
            "the end configuration has {} values, the arm has {} joints",
            end.len(),
            robot.dof()
        )));
    }
    sh.k.anchor(path.duration, end);
    let n_end: Vec<f64> = (0..robot.dof()).map(|j| sh.k.e[(j, 0)]).collect();
    let m = scan.max(4);
    let alphas: Vec<f64> = (0..=m)
        .map(|i| -range + 2.0 * range * i as f64 / m as f64)
        .collect();
    let f = |a: f64, sh: &mut Shooter, coarse: bool| -> Option<(f64, f64, f64)> {
        let mo = if coarse {
            sh.scan(q_start, &[a])?
        } else {
            sh.run(q_start, &[a], false)?
        };
        let d = diff(robot, &mo.q_end, end);
        Some((
            d.iter().zip(&n_end).map(|(x, y)| x * y).sum(),
            mo.cost,
            norm(&d),
        ))
    };
    let values: Vec<Option<(f64, f64, f64)>> = alphas.iter().map(|&a| f(a, sh, true)).collect();
    for (a, v) in alphas.iter().zip(&values) {
        landscape.push(LandscapePoint {
            component: 0,
            parameter: *a,
            alpha0: *a,
            cost: v.as_ref().map(|v| v.1),
            residual: v.as_ref().map(|v| v.0),
        });
    }
    for i in 0..m {
        let (Some(a), Some(b)) = (&values[i], &values[i + 1]) else {
            continue;
        };
        if a.0 * b.0 >= 0.0 && a.0 != 0.0 {
            continue;
        }
        let root = if a.0 == 0.0 {
            Some((alphas[i], 0.0))
        } else {
            bracketed_root(
                alphas[i],
                a.0,
                alphas[i + 1],
                b.0,
                1e-12 * range,
                1e-6,
                &mut |x| f(x, sh, true).map(|v| v.0),
            )
            .and_then(|(x, _, slope)| {
                polish(
                    x,
                    1e-7 * range,
                    1e-11,
                    slope,
                    (alphas[i], alphas[i + 1]),
                    &mut |x| f(x, sh, false).map(|v| v.0),
                )
            })
        };
        let Some((alpha, _)) = root else { continue };
        // The end must be the given configuration, not another point of its
        // self-motion where the projection also vanishes.
        let Some((_, _, miss)) = f(alpha, sh, false) else {
            continue;
        };
        if !(miss < 1e-7) {
            continue;
        }
        if let Some(s) = sh.solution(q_start, &[alpha], None, None, miss) {
            solutions.push(s);
        }
    }
    Ok(())
}

/// Periodic solutions from seeds (phi, alpha0 in {-range/2, 0, range/2}) on component c,
/// by a damped two-dimensional Newton search on
/// R = (n0^T (q(T) - q(0)), alpha(T) - alpha(0)): first at the scan's tolerance from
/// every seed, then, for each distinct root, polished at the full tolerance.
#[allow(clippy::too_many_arguments)]
fn periodic_roots(
    robot: &Robot,
    sh: &mut Shooter,
    postures: &mut StartPostures,
    c: usize,
    phis: &[f64],
    range: f64,
    solutions: &mut Vec<Solution>,
    landscape: &mut Vec<LandscapePoint>,
) {
    let len = postures.curves[c].length;
    let closed = postures.curves[c].closed();
    let residual = |phi: f64,
                    alpha: f64,
                    coarse: bool,
                    sh: &mut Shooter,
                    postures: &mut StartPostures|
     -> Option<([f64; 2], f64, Vec<f64>, f64)> {
        let q0 = postures.at(robot, c, phi)?;
        let m = if coarse {
            sh.scan(&q0, &[alpha])?
        } else {
            sh.run(&q0, &[alpha], false)?
        };
        let d = diff(robot, &m.q_end, &q0);
        let e: Vec<f64> = (0..robot.dof()).map(|j| sh.k.e[(j, 0)]).collect();
        let r0: f64 = d.iter().zip(&e).map(|(a, b)| a * b).sum();
        Some(([r0, m.alpha_end[0] - alpha], m.cost, q0, norm(&d)))
    };
    // Newton with a finite-difference Jacobian, refreshed by Broyden's update after each
    // accepted step (and recomputed when a step fails).
    let newton = |mut phi: f64,
                  mut alpha: f64,
                  coarse: bool,
                  tol: f64,
                  sh: &mut Shooter,
                  postures: &mut StartPostures|
     -> Option<(f64, f64)> {
        let (mut r, ..) = residual(phi, alpha, coarse, sh, postures)?;
        let scale = if coarse { 1e-5 } else { 1e-7 };
        let fd = |phi: f64,
                  alpha: f64,
                  r: [f64; 2],
                  sh: &mut Shooter,
                  postures: &mut StartPostures|
         -> Option<DMatrix<f64>> {
            let (hp, ha) = (scale * len.max(1.0), scale * (1.0 + alpha.abs()));
            let rp = residual(phi + hp, alpha, coarse, sh, postures)?.0;
            let ra = residual(phi, alpha + ha, coarse, sh, postures)?.0;
            Some(DMatrix::from_row_slice(
                2,
                2,
                &[
                    (rp[0] - r[0]) / hp,
                    (ra[0] - r[0]) / ha,
                    (rp[1] - r[1]) / hp,
                    (ra[1] - r[1]) / ha,
                ],
            ))
        };
        let mut jac = fd(phi, alpha, r, sh, postures)?;
        let mut fresh = true;
        for _ in 0..30 {
            let nr = r[0].hypot(r[1]);
            if nr < tol {
                return Some((phi, alpha));
            }
            let Some(step) = jac
                .clone()
                .lu()
                .solve(&nalgebra::DVector::from_column_slice(&[-r[0], -r[1]]))
            else {
                if fresh {
                    return None;
                }
                jac = fd(phi, alpha, r, sh, postures)?;
                fresh = true;
                continue;
            };
            // Damped: at most a tenth of the component per step, halved until the
            // residual falls.
            let mut t = (0.1 * len / step[0].abs().max(1e-300)).min(1.0);
            let mut accepted = false;
            for _ in 0..10 {
                let (p2, a2) = (phi + t * step[0], alpha + t * step[1]);
                let p2 = if closed { p2 } else { p2.clamp(0.0, len) };
                if let Some((r2, ..)) = residual(p2, a2, coarse, sh, postures)
                    && r2[0].hypot(r2[1]) < nr
                {
                    // Broyden: J += (dr - J dx) dx^T / |dx|^2.
                    let dx = nalgebra::DVector::from_column_slice(&[p2 - phi, a2 - alpha]);
                    let dr = nalgebra::DVector::from_column_slice(&[r2[0] - r[0], r2[1] - r[1]]);
                    let u = (&dr - &jac * &dx) / dx.norm_squared().max(1e-300);
                    jac += u * dx.transpose();
                    (phi, alpha, r) = (p2, a2, r2);
                    accepted = true;
                    fresh = false;
                    break;
                }
                t *= 0.5;
            }
            if !accepted {
                if fresh {
                    return None;
                }
                jac = fd(phi, alpha, r, sh, postures)?;
                fresh = true;
            }
        }
        None
    };
    // The residual over a grid of seeds; Newton starts from its local minima along phi
    // (for each alpha row), where roots lie nearby.
    let alphas = [-0.5 * range, 0.0, 0.5 * range];
    let grid: Vec<Vec<Option<f64>>> = alphas
        .iter()
        .map(|&alpha| {
            phis.iter()
                .map(|&phi| {
                    let (r, cost, ..) = residual(phi, alpha, true, sh, postures)?;
                    let nr = r[0].hypot(r[1]);
                    landscape.push(LandscapePoint {
                        component: c,
                        parameter: phi,
                        alpha0: alpha,
                        cost: Some(cost),
                        residual: Some(nr),
                    });
                    Some(nr)
                })
                .collect()
        })
        .collect();
    let count = phis.len();
    let mut seeds = Vec::new();
    for (row, &alpha) in grid.iter().zip(&alphas) {
        for i in 0..count {
            let Some(v) = row[i] else { continue };
            let neighbour = |j: isize| -> Option<f64> {
                let j = if closed {
                    j.rem_euclid(count as isize)
                } else {
                    j
                };
                if j < 0 || j >= count as isize {
                    None
                } else {
                    row[j as usize]
                }
            };
            let lower = |o: Option<f64>| o.is_none_or(|w| v <= w);
            if lower(neighbour(i as isize - 1)) && lower(neighbour(i as isize + 1)) {
                seeds.push((phis[i], alpha));
            }
        }
    }
    let mut coarse_roots: Vec<(f64, f64)> = Vec::new();
    for (phi, alpha) in seeds {
        let Some((p, a)) = newton(phi, alpha, true, 1e-7, sh, postures) else {
            continue;
        };
        let p = if closed { p.rem_euclid(len) } else { p };
        let seen = coarse_roots.iter().any(|&(p0, a0)| {
            let dp = (p - p0).abs();
            let dp = if closed { dp.min(len - dp) } else { dp };
            dp < 1e-4 * len.max(1.0) && (a - a0).abs() < 1e-4 * (1.0 + a.abs())
        });
        if !seen {
            coarse_roots.push((p, a));
        }
    }
    for (phi, alpha) in coarse_roots {
        let Some((phi, alpha)) = newton(phi, alpha, false, 1e-11, sh, postures) else {
            continue;
        };
        let Some((r, _, q0, miss)) = residual(phi, alpha, false, sh, postures) else {
            continue;
        };
        if !(miss < 1e-7) {
            continue;
        }
        if solutions.iter().any(|s| {
            posture_distance(robot, &s.q_start, &q0) < 1e-6 && (s.alpha0[0] - alpha).abs() < 1e-6
        }) {
            continue;
        }
        let phi = if closed {
            phi.rem_euclid(len.max(1e-300))
        } else {
            phi
        };
        if let Some(s) = sh.solution(&q0, &[alpha], Some(phi), Some(c), r[0].hypot(r[1])) {
            solutions.push(s);
        }
    }
}

/// The natural problem's roots on self-motion component c at the start: scan phi at the
/// coarse tolerance, bracket every sign change of alpha(T), polish at the fine one.
fn natural_component(
    robot: &Robot,
    sh: &mut Shooter,
    postures: &mut StartPostures,
    c: usize,
    phis: &[f64],
    len: f64,
    closed: bool,
) -> (Vec<Solution>, Vec<LandscapePoint>) {
    let count = phis.len();
    let mut solutions: Vec<Solution> = Vec::new();
    let mut landscape = Vec::new();
    let f = |phi: f64,
             sh: &mut Shooter,
             postures: &mut StartPostures,
             coarse: bool|
     -> Option<(f64, f64, Vec<f64>)> {
        let q0 = postures.at(robot, c, phi)?;
        let m = if coarse {
            sh.scan(&q0, &[0.0])?
        } else {
            sh.run(&q0, &[0.0], false)?
        };
        Some((m.alpha_end[0], m.cost, q0))
    };
    // The survey only needs the signs of alpha(T): a looser tolerance still (the
    // brackets are refined at the coarse one, the roots at the fine one).
    let values: Vec<Option<(f64, f64, Vec<f64>)>> = phis
        .iter()
        .map(|&p| {
            let q0 = postures.at(robot, c, p)?;
            let m = sh.survey(&q0, &[0.0])?;
            Some((m.alpha_end[0], m.cost, q0))
        })
        .collect();
    for (p, v) in phis.iter().zip(&values) {
        landscape.push(LandscapePoint {
            component: c,
            parameter: *p,
            alpha0: 0.0,
            cost: v.as_ref().map(|v| v.1),
            residual: v.as_ref().map(|v| v.0),
        });
    }
    let pairs: Vec<(usize, usize)> = (0..count - 1)
        .map(|i| (i, i + 1))
        .chain(closed.then_some((count - 1, 0)))
        .collect();
    for (i, j) in pairs {
        let (Some(a), Some(b)) = (&values[i], &values[j]) else {
            continue;
        };
        let (pa, pb) = (phis[i], if j == 0 { len } else { phis[j] });
        let hit = if a.0 == 0.0 {
            Some((pa, 0.0))
        } else if a.0 * b.0 < 0.0 {
            bracketed_root(pa, a.0, pb, b.0, 1e-12 * len.max(1.0), 1e-6, &mut |p| {
                f(p, sh, postures, true).map(|v| v.0)
            })
            .and_then(|(p, _, slope)| {
                polish(p, 1e-7 * len.max(1.0), 1e-11, slope, (pa, pb), &mut |p| {
                    f(p, sh, postures, false).map(|v| v.0)
                })
            })
        } else {
            None
        };
        let Some((phi, res)) = hit else { continue };
        // A sign change through a pole is no root.
        if !(res.abs() < 1e-7) {
            continue;
        }
        let Some(q0) = postures.at(robot, c, phi) else {
            continue;
        };
        if solutions
            .iter()
            .any(|s| posture_distance(robot, &s.q_start, &q0) < 1e-6)
        {
            continue;
        }
        if let Some(s) = sh.solution(&q0, &[0.0], Some(phi), Some(c), res.abs()) {
            solutions.push(s);
        }
    }
    (solutions, landscape)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A root bracketed in (0, 1) is refined there; from a flat flank, where the secant
    /// would step to x = -5 and beyond, the polish stops inside the bracket, and f is
    /// never evaluated outside it.
    #[test]
    fn polish_stays_within_its_bracket() {
        let mut seen = Vec::new();
        let mut f = |x: f64| {
            seen.push(x);
            Some((20.0 * (x - 0.5)).atan())
        };
        let (x, fx) = polish(0.52, 1e-7, 1e-11, None, (0.0, 1.0), &mut f).unwrap();
        assert!((x - 0.5).abs() < 1e-9 && fx.abs() < 1e-9, "{x} {fx}");
        // At 0.95 the slope is 0.24 and f 1.46: the secant's next point is near -5.
        let (x, _) = polish(0.95, 1e-7, 1e-11, None, (0.0, 1.0), &mut f).unwrap();
        assert!((0.0..=1.0).contains(&x), "{x}");
        assert!(seen.iter().all(|x| (0.0..=1.0).contains(x)), "{seen:?}");
    }
}
