//! Continuation along a one-dimensional self-motion (r = 1): predictor along the null
//! vector of the task Jacobian, corrector back onto f(q) = x by minimum-norm Newton
//! steps, step length adapted to the curve, until the curve closes, meets a joint limit
//! in both directions, or the point budget runs out.

use nalgebra::{DMatrix, Matrix6xX};

use crate::kinematics::dense::spd_solve;
use crate::kinematics::ik::{Goal, joint_distance, residual};
use crate::kinematics::jacobian::jacobian;
use crate::kinematics::svd::SvdScratch;
use crate::model::{Frame, Robot};

/// Settings of the tracer.
#[derive(Debug, Clone, PartialEq)]
pub struct TraceOptions {
    /// First step, joint-space length.
    pub step: f64,
    /// Largest step.
    pub max_step: f64,
    /// Smallest step before giving up (also how close an end gets to a joint limit).
    pub min_step: f64,
    /// Points per curve before stopping (the curve is then reported as truncated).
    pub max_points: usize,
    /// Corrector tolerance on the unit-free residual (position / L, orientation in rad).
    pub tolerance: f64,
    /// A solution this close (joint space) to a traced curve lies on it.
    pub same_component: f64,
    /// sigma_min below which a local minimum along the curve counts as a singular
    /// crossing.
    pub singular_eps: f64,
}

impl Default for TraceOptions {
    fn default() -> Self {
        Self {
            step: 0.05,
            max_step: 0.1,
            min_step: 1e-5,
            max_points: 20_000,
            tolerance: 1e-11,
            same_component: 0.15,
            singular_eps: 0.02,
        }
    }
}

/// How one direction of a curve ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum End {
    /// Back at the start: a closed curve.
    Closed,
    /// At the limit of this joint.
    Limit(usize),
    /// The corrector failed even with the smallest step (a singular point or a cusp).
    Stuck,
    /// Point budget used up.
    Truncated,
}

/// One point on a self-motion curve.
#[derive(Debug, Clone, PartialEq)]
pub struct TracePoint {
    pub q: Vec<f64>,
    /// Joint-space arc length from the curve's first point.
    pub arc: f64,
    /// Smallest singular value of the unit-free task Jacobian.
    pub sigma_min: f64,
    /// Product of its singular values.
    pub manipulability: f64,
}

/// A traced component.
#[derive(Debug, Clone, PartialEq)]
pub struct Trace {
    /// Points in order along the curve (for an arc, from one end to the other).
    pub points: Vec<TracePoint>,
    /// How each end of the curve ended (both `Closed` for a closed curve).
    pub ends: [End; 2],
    /// Joint-space length (closed curves include the closing step).
    pub length: f64,
}

impl Trace {
    pub fn closed(&self) -> bool {
        self.ends[0] == End::Closed
    }

    /// Smallest joint-space distance from q to a point of the curve.
    pub fn distance_to(&self, robot: &Robot, q: &[f64]) -> f64 {
        self.points
            .iter()
            .map(|p| joint_distance(robot, &p.q, q))
            .fold(f64::INFINITY, f64::min)
    }

    /// Local minima of sigma_min below `eps` along the curve.
    pub fn singular_crossings(&self, eps: f64) -> usize {
        let s: Vec<f64> = self.points.iter().map(|p| p.sigma_min).collect();
        let n = s.len();
        if n < 3 {
            return 0;
        }
        let closed = self.closed();
        (0..n)
            .filter(|&i| {
                let prev = if i > 0 {
                    Some(s[i - 1])
                } else if closed {
                    Some(s[n - 1])
                } else {
                    None
                };
                let next = if i + 1 < n {
                    Some(s[i + 1])
                } else if closed {
                    Some(s[0])
                } else {
                    None
                };
                s[i] < eps
                    && prev.is_none_or(|p| s[i] < p)
                    && next.is_none_or(|x| s[i] <= x)
                    && (prev.is_some() || next.is_some())
            })
            .count()
    }
}

/// Scratch of the tracer: Jacobians and the decomposition.
#[derive(Debug, Clone)]
pub struct TraceScratch {
    frames: Vec<Frame>,
    jac: Matrix6xX<f64>,
    /// Unit-free task Jacobian of the goal's rows (m x n).
    pub(super) scaled: DMatrix<f64>,
    pub(super) svd: SvdScratch,
    pub(super) residual: [f64; 6],
}

impl TraceScratch {
    pub fn new(robot: &Robot, goal: &Goal) -> Self {
        let n = robot.dof();
        let m = goal.dim();
        Self {
            frames: vec![Frame::IDENTITY; n],
            jac: Matrix6xX::zeros(n),
            scaled: DMatrix::zeros(m, n),
            svd: SvdScratch::new(m, n),
            residual: [0.0; 6],
        }
    }
}

/// Fill the unit-free task Jacobian and residual at q; returns |residual|.
pub(super) fn linearise(robot: &Robot, goal: &Goal, q: &[f64], s: &mut TraceScratch) -> f64 {
    let tool = jacobian(&robot.chain, q, &mut s.frames, &mut s.jac);
    let inv_l = 1.0 / robot.characteristic_length;
    let (norm2, _, _) = residual(goal, &tool, inv_l, &mut s.residual);
    for (i, &r) in goal.rows.iter().enumerate() {
        let w = if r < 3 { inv_l } else { 1.0 };
        for c in 0..s.jac.ncols() {
            s.scaled[(i, c)] = s.jac[(r, c)] * w;
        }
    }
    norm2.sqrt()
}

/// Newton steps dq = J^T (J J^T)^-1 e until |e| <= tol; the iterations used, or None if
/// it does not converge in `max_iterations` (or J J^T is singular).
#[allow(clippy::needless_range_loop)] // small dense kernel: indices read clearer
pub(super) fn correct(
    robot: &Robot,
    goal: &Goal,
    q: &mut [f64],
    tol: f64,
    max_iterations: usize,
    s: &mut TraceScratch,
) -> Option<usize> {
    let (m, n) = s.scaled.shape();
    let mut a = [[0.0; 6]; 6];
    let mut y = [0.0; 6];
    for it in 0..=max_iterations {
        let norm = linearise(robot, goal, q, s);
        if norm <= tol {
            return Some(it);
        }
        if it == max_iterations || !norm.is_finite() {
            return None;
        }
        for i in 0..m {
            for k in 0..=i {
                let mut sum = 0.0;
                for c in 0..n {
                    sum += s.scaled[(i, c)] * s.scaled[(k, c)];
                }
                a[i][k] = sum;
            }
        }
        if !spd_solve(&mut a, m, &s.residual, &mut y) {
            return None;
        }
        for (c, qc) in q.iter_mut().enumerate() {
            let mut dq = 0.0;
            for (i, yi) in y.iter().enumerate().take(m) {
                dq += s.scaled[(i, c)] * yi;
            }
            *qc += dq;
        }
    }
    None
}

/// Decompose the current unit-free Jacobian (warm when `warm`) and return sigma_min and
/// the manipulability; the null vector is then `s.svd.right(n - 1)`.
pub(super) fn measures(s: &mut TraceScratch, warm: bool) -> (f64, f64) {
    if warm {
        s.svd.decompose_warm(&s.scaled);
    } else {
        s.svd.decompose(&s.scaled);
    }
    let (m, n) = s.scaled.shape();
    if m > n {
        // More task coordinates than joints: rank-deficient everywhere.
        return (0.0, 0.0);
    }
    let sigma_min = s.svd.sigma(m - 1);
    let manip = (0..m).map(|k| s.svd.sigma(k)).product();
    (sigma_min, manip)
}

fn out_of_limits(robot: &Robot, q: &[f64]) -> Option<usize> {
    robot
        .chain
        .joints()
        .iter()
        .zip(q)
        .position(|(j, v)| !j.limits.contains(*v))
}

/// Trace the self-motion curve through `q0` (which must satisfy the goal; it is
/// corrected first). The curve is followed in both directions unless it closes.
pub fn trace(
    robot: &Robot,
    goal: &Goal,
    q0: &[f64],
    opts: &TraceOptions,
    s: &mut TraceScratch,
) -> Trace {
    let n = robot.dof();
    let mut start = q0.to_vec();
    let _ = correct(robot, goal, &mut start, opts.tolerance, 8, s);
    linearise(robot, goal, &start, s);
    let (sigma, manip) = measures(s, false);
    let t0: Vec<f64> = s.svd.right(n - 1).iter().copied().collect();
    let first = TracePoint {
        q: start.clone(),
        arc: 0.0,
        sigma_min: sigma,
        manipulability: manip,
    };
    let budget = opts.max_points.max(2);
    let (forward, end_f, closing) = walk(robot, goal, &first, &t0, 1.0, budget, opts, s);
    if end_f == End::Closed {
        let mut points = vec![first];
        points.extend(forward);
        let length = points.last().map_or(0.0, |p| p.arc) + closing;
        return Trace {
            points,
            ends: [End::Closed, End::Closed],
            length,
        };
    }
    let left = budget.saturating_sub(forward.len() + 1).max(1);
    let (backward, end_b, _) = walk(robot, goal, &first, &t0, -1.0, left, opts, s);
    // Order: backward end ... start ... forward end, arc measured from the backward end.
    let mut points: Vec<TracePoint> = backward.into_iter().rev().collect();
    points.push(first);
    points.extend(forward);
    let mut arc = 0.0;
    for i in 0..points.len() {
        if i > 0 {
            arc += joint_distance(robot, &points[i - 1].q, &points[i].q);
        }
        points[i].arc = arc;
    }
    Trace {
        points,
        ends: [end_b, end_f],
        length: arc,
    }
}

/// Follow the curve from `from` along `sign * t0`; the points after `from`, how it ended,
/// and (for a closed curve) the length of the closing step.
#[allow(clippy::too_many_arguments)]
fn walk(
    robot: &Robot,
    goal: &Goal,
    from: &TracePoint,
    t0: &[f64],
    sign: f64,
    budget: usize,
    opts: &TraceOptions,
    s: &mut TraceScratch,
) -> (Vec<TracePoint>, End, f64) {
    let n = robot.dof();
    let mut points = Vec::new();
    let mut q = from.q.clone();
    let mut t: Vec<f64> = t0.iter().map(|v| v * sign).collect();
    let mut h = opts.step.min(opts.max_step);
    let mut arc = 0.0;
    let mut trial = vec![0.0; n];
    let mut t_new = vec![0.0; n];
    // Re-decompose from the start point (the caller's decomposition may be of another).
    linearise(robot, goal, &q, s);
    measures(s, false);
    loop {
        if points.len() + 1 >= budget {
            return (points, End::Truncated, 0.0);
        }
        for i in 0..n {
            trial[i] = q[i] + h * t[i];
        }
        let corrected = correct(robot, goal, &mut trial, opts.tolerance, 6, s);
        let drift = trial
            .iter()
            .zip(&q)
            .zip(&t)
            .map(|((a, b), ti)| a - b - h * ti)
            .map(|d| d * d)
            .sum::<f64>()
            .sqrt();
        let ok = corrected.is_some() && drift <= 0.5 * h;
        let (sigma, manip) = if ok { measures(s, true) } else { (0.0, 0.0) };
        let mut turn = 0.0;
        if ok {
            for (i, v) in s.svd.right(n - 1).iter().enumerate() {
                t_new[i] = *v;
            }
            turn = t_new.iter().zip(&t).map(|(a, b)| a * b).sum::<f64>();
            if turn < 0.0 {
                t_new.iter_mut().for_each(|v| *v = -*v);
                turn = -turn;
            }
        }
        if !ok || turn < 0.9 {
            h *= 0.5;
            if h < opts.min_step {
                return (points, End::Stuck, 0.0);
            }
            continue;
        }
        if let Some(j) = out_of_limits(robot, &trial) {
            if h > 2.0 * opts.min_step {
                h *= 0.5;
                continue;
            }
            return (points, End::Limit(j), 0.0);
        }
        let step = joint_distance(robot, &q, &trial);
        arc += step;
        q.copy_from_slice(&trial);
        std::mem::swap(&mut t, &mut t_new);
        points.push(TracePoint {
            q: q.clone(),
            arc,
            sigma_min: sigma,
            manipulability: manip,
        });
        // Closed when the start is within one step ahead.
        let back = joint_distance(robot, &q, &from.q);
        if arc > 3.0 * opts.max_step.min(h.max(opts.step)) && back <= 1.05 * h.max(opts.min_step) {
            let ahead: f64 = (0..n)
                .map(|i| {
                    let d =
                        crate::kinematics::ik::wrap_angle_if_unlimited(robot, i, from.q[i] - q[i]);
                    d * t[i]
                })
                .sum();
            if ahead >= 0.0 {
                return (points, End::Closed, back);
            }
        }
        if corrected.is_some_and(|it| it <= 2) && turn > 0.98 {
            h = (h * 1.5).min(opts.max_step);
        }
    }
}

/// Whether a and b (both on the self-motion set) are joined by the straight joint-space
/// path between them, projected onto the set in steps of at most `max_step`, within limits.
pub(super) fn connected(
    robot: &Robot,
    goal: &Goal,
    a: &[f64],
    b: &[f64],
    opts: &TraceOptions,
    s: &mut TraceScratch,
) -> bool {
    let n = robot.dof();
    let delta: Vec<f64> = (0..n)
        .map(|i| crate::kinematics::ik::wrap_angle_if_unlimited(robot, i, b[i] - a[i]))
        .collect();
    let dist = delta.iter().map(|d| d * d).sum::<f64>().sqrt();
    let steps = (dist / opts.max_step).ceil().max(1.0) as usize;
    let mut q = a.to_vec();
    for _ in 0..steps {
        for i in 0..n {
            q[i] += delta[i] / steps as f64;
        }
        if correct(robot, goal, &mut q, opts.tolerance, 8, s).is_none()
            || out_of_limits(robot, &q).is_some()
        {
            return false;
        }
    }
    joint_distance(robot, &q, b) <= opts.same_component
}
