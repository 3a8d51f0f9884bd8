//! Continuation along a one-dimensional self-motion (r = 1): predictor along the null
//! vector of the task Jacobian, corrector back onto f(q) = x by minimum-norm Newton
//! steps, step length adapted to the curve, until the curve closes, meets a joint limit
//! in both directions, or the point budget runs out.

use crate::model::Robot;
use crate::model::joint_space::{joint_distance, out_of_limits, wrap_if_unlimited};
use crate::task::{Goal, TaskScratch};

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
            singular_eps: crate::kinematics::DEFAULT_SINGULAR_EPS,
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

/// Trace the self-motion curve through `q0` (which must satisfy the goal; it is
/// corrected first). The curve is followed in both directions unless it closes.
pub fn trace(
    robot: &Robot,
    goal: &Goal,
    q0: &[f64],
    opts: &TraceOptions,
    s: &mut TaskScratch,
) -> Trace {
    let mut start = q0.to_vec();
    let _ = s.correct(robot, goal, &mut start, opts.tolerance, 8, None);
    s.linearise(robot, goal, &start);
    let (sigma, manip) = s.decompose_corank_one(false);
    let t0 = s.null().to_vec();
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
    s: &mut TaskScratch,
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
    s.linearise(robot, goal, &q);
    s.decompose_corank_one(false);
    loop {
        if points.len() + 1 >= budget {
            return (points, End::Truncated, 0.0);
        }
        for i in 0..n {
            trial[i] = q[i] + h * t[i];
        }
        let corrected = s.correct(robot, goal, &mut trial, opts.tolerance, 6, None);
        let drift = trial
            .iter()
            .zip(&q)
            .zip(&t)
            .map(|((a, b), ti)| a - b - h * ti)
            .map(|d| d * d)
            .sum::<f64>()
            .sqrt();
        let ok = corrected.is_some() && drift <= 0.5 * h;
        let (sigma, manip) = if ok {
            s.decompose_corank_one(true)
        } else {
            (0.0, 0.0)
        };
        let mut turn = 0.0;
        if ok {
            t_new.copy_from_slice(s.null());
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
                    let d = wrap_if_unlimited(robot, i, from.q[i] - q[i]);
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
        // Near a singular point another branch of the set passes close by: steps no
        // longer than 4 sigma_min keep the predictor on this one.
        h = h.min((4.0 * sigma).max(opts.min_step * 16.0));
    }
}

/// Whether a and b (both on the self-motion set) are joined by the straight joint-space
/// path between them, projected onto the set in steps of at most `max_step`, within limits.
/// Cheaper than [`connected`], and blind to a set that curves away from the chord.
pub(super) fn chord_connected(
    robot: &Robot,
    goal: &Goal,
    a: &[f64],
    b: &[f64],
    opts: &TraceOptions,
    s: &mut TaskScratch,
) -> bool {
    let n = robot.dof();
    let delta: Vec<f64> = (0..n)
        .map(|i| wrap_if_unlimited(robot, i, b[i] - a[i]))
        .collect();
    let dist = delta.iter().map(|d| d * d).sum::<f64>().sqrt();
    let steps = (dist / opts.max_step).ceil().max(1.0) as usize;
    let mut q = a.to_vec();
    for _ in 0..steps {
        for i in 0..n {
            q[i] += delta[i] / steps as f64;
        }
        if s.correct(robot, goal, &mut q, opts.tolerance, 8, None)
            .is_none()
            || out_of_limits(robot, &q).is_some()
        {
            return false;
        }
    }
    joint_distance(robot, &q, b) <= opts.same_component
}

/// Whether a and b (both on the self-motion set) are joined on it, by steering from a
/// towards b: each step, of at most `max_step`, runs along the chord to b projected onto
/// the null space at the current point (the set's tangent), is corrected back onto the
/// set (a joint the step takes past a limit is held at it, so the path slides along the
/// set's edge there), must stay within limits and end closer to b (a step that does not
/// is halved, at most three times); joined once within `same_component` of b. The
/// steering follows the set's curvature, where a fixed chord leaves it; it stops where
/// b lies along the set's normal (a nearest point of the set that is not b) or round
/// a corner of the limits.
pub(super) fn connected(
    robot: &Robot,
    goal: &Goal,
    a: &[f64],
    b: &[f64],
    opts: &TraceOptions,
    s: &mut TaskScratch,
) -> bool {
    let n = robot.dof();
    let mut q = a.to_vec();
    let mut dir = vec![0.0; n];
    let mut trial = vec![0.0; n];
    let mut held = vec![false; n];
    let mut dist = joint_distance(robot, &q, b);
    // Steps of at least a quarter of max_step's progress on average.
    let budget = (4.0 * dist / opts.max_step).ceil() as usize + 8;
    s.linearise(robot, goal, &q);
    'steps: for _ in 0..budget {
        if dist <= opts.same_component {
            return true;
        }
        for (i, d) in dir.iter_mut().enumerate() {
            *d = wrap_if_unlimited(robot, i, b[i] - q[i]);
        }
        // Near a singularity the chord itself, which the correction projects.
        s.project_null(&mut dir);
        let norm = dir.iter().map(|v| v * v).sum::<f64>().sqrt();
        if norm <= 1e-6 * dist {
            return false;
        }
        let mut h = opts.max_step.min(dist);
        for _ in 0..4 {
            // A joint the step takes past a limit stays at it while the others correct:
            // the steering slides along the set's edge at the limit.
            for (i, j) in robot.chain.joints().iter().enumerate() {
                let v = q[i] + h * dir[i] / norm;
                trial[i] = v.clamp(j.limits.lower, j.limits.upper);
                held[i] = trial[i] != v;
            }
            let hold = held.contains(&true).then_some(held.as_slice());
            let on = s
                .correct(robot, goal, &mut trial, opts.tolerance, 8, hold)
                .is_some()
                && out_of_limits(robot, &trial).is_none();
            let d = joint_distance(robot, &trial, b);
            if on && d < dist {
                // A successful correction ends linearised at the trial point.
                q.copy_from_slice(&trial);
                dist = d;
                continue 'steps;
            }
            h *= 0.5;
        }
        return false;
    }
    dist <= opts.same_component
}
