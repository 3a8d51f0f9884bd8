//! Inverse kinematics: damped Newton (Levenberg-Marquardt) within joint limits, from one
//! start or many.
//!
//! A [`Goal`] prescribes some of the tool's coordinates: the rows of the geometric
//! Jacobian it constrains (linear x y z = 0 1 2, angular x y z = 3 4 5), a target
//! position (base frame, m) and a target orientation (base frame). The residual of the
//! linear rows is the position error divided by the characteristic length L; that of the
//! angular rows is the rotation vector of R_goal R_tool^T (rad), so both are unit-free.
//! A solve has converged when the position error is at most `tolerance` metres and the
//! orientation error at most `tolerance` radians.
//!
//! Each step solves (J J^T + lambda I) y = e and moves by J^T y, projected onto the joint
//! limits; lambda shrinks tenfold after a step that lowers |e| and grows tenfold after one
//! that does not (then the step is retried from the same point).

use nalgebra::{Matrix3, Matrix6xX, Rotation3, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::dense::spd_solve;
use super::forward::{rotation_log, tool_pose};
use super::jacobian::jacobian;
use crate::model::{Frame, JointKind, Robot, Space, Task};

/// Which tool coordinates to reach, and where.
#[derive(Debug, Clone, PartialEq)]
pub struct Goal {
    /// Prescribed rows of the geometric Jacobian (a subset of 0..6, increasing).
    pub rows: Vec<usize>,
    /// Target tool position, base frame, m.
    pub position: Vector3<f64>,
    /// Target tool orientation, base frame (used by the angular rows).
    pub rotation: Matrix3<f64>,
}

impl Goal {
    /// The robot's own task at tool position `position`, with the task's fixed
    /// orientation (planar angle, or spatial orientation). For a full-pose task the
    /// orientation must be given: pass it in `rotation`, else the home tool orientation
    /// is used.
    pub fn for_task(robot: &Robot, position: Vector3<f64>, rotation: Option<Matrix3<f64>>) -> Goal {
        let rows = robot.task.rows(robot.space).to_vec();
        let rotation = rotation.unwrap_or_else(|| task_rotation(robot));
        Goal {
            rows,
            position,
            rotation,
        }
    }

    /// Position only (planar: x, y; spatial: x, y, z).
    pub fn position(space: Space, position: Vector3<f64>) -> Goal {
        Goal {
            rows: match space {
                Space::Planar => vec![0, 1],
                Space::Spatial => vec![0, 1, 2],
            },
            position,
            rotation: Matrix3::identity(),
        }
    }

    /// Position and orientation (planar: x, y and the angle about z).
    pub fn pose(space: Space, position: Vector3<f64>, rotation: Matrix3<f64>) -> Goal {
        Goal {
            rows: match space {
                Space::Planar => vec![0, 1, 5],
                Space::Spatial => vec![0, 1, 2, 3, 4, 5],
            },
            position,
            rotation,
        }
    }

    pub fn dim(&self) -> usize {
        self.rows.len()
    }
}

/// The orientation a task holds fixed (planar angle, spatial orientation); for position
/// and full-pose tasks, the tool orientation at home.
pub fn task_rotation(robot: &Robot) -> Matrix3<f64> {
    match robot.task {
        Task::PositionAngle { angle } => {
            *Rotation3::from_axis_angle(&Vector3::z_axis(), angle).matrix()
        }
        Task::PositionOrientation { orientation } => *orientation.to_rotation_matrix().matrix(),
        Task::Position | Task::Pose => tool_pose(&robot.chain, &robot.home).rot,
    }
}

/// Solver settings.
#[derive(Debug, Clone, PartialEq)]
pub struct IkOptions {
    /// Convergence tolerance (see the module docs).
    pub tolerance: f64,
    /// Newton steps per start.
    pub max_iterations: usize,
    /// Random starts tried after the given seeds (multi-start only).
    pub starts: usize,
    /// Seed of the random starts.
    pub seed: u64,
    /// Initial damping lambda.
    pub damping: f64,
}

impl Default for IkOptions {
    fn default() -> Self {
        Self {
            tolerance: 1e-9,
            max_iterations: 100,
            starts: 32,
            seed: 0,
            damping: 1e-3,
        }
    }
}

/// How a solve ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum IkStatus {
    Converged,
    /// Ran out of iterations.
    MaxIterations,
    /// The damping grew without any step lowering the residual (a local minimum of the
    /// error, typically at a joint limit or outside the reachable set).
    Stalled,
}

/// One solve's outcome.
#[derive(Debug, Clone, PartialEq)]
pub struct IkSolution {
    pub q: Vec<f64>,
    pub status: IkStatus,
    pub iterations: usize,
    /// |position error|, m.
    pub position_error: f64,
    /// |rotation vector of the orientation error|, rad (0 without angular rows).
    pub orientation_error: f64,
}

impl IkSolution {
    pub fn converged(&self) -> bool {
        self.status == IkStatus::Converged
    }
}

/// Scratch for [`solve`]: allocate once per robot and goal size.
#[derive(Debug, Clone)]
pub struct IkScratch {
    frames: Vec<Frame>,
    jac: Matrix6xX<f64>,
    q_try: Vec<f64>,
    free: Vec<bool>,
}

impl IkScratch {
    pub fn new(robot: &Robot) -> Self {
        let n = robot.dof();
        Self {
            frames: vec![Frame::IDENTITY; n],
            jac: Matrix6xX::zeros(n),
            q_try: vec![0.0; n],
            free: vec![true; n],
        }
    }
}

/// Errors of a tool pose against the goal: the unit-free residual (first `goal.dim()`
/// entries of `e`), its squared norm, |position error| and |orientation error|.
pub(crate) fn residual(goal: &Goal, tool: &Frame, inv_l: f64, e: &mut [f64; 6]) -> (f64, f64, f64) {
    let dp = goal.position - tool.pos;
    let has_angular = goal.rows.iter().any(|&r| r >= 3);
    let dw = if has_angular {
        rotation_log(&(goal.rotation * tool.rot.transpose()))
    } else {
        Vector3::zeros()
    };
    let (mut pos2, mut rot2) = (0.0, 0.0);
    for (i, &r) in goal.rows.iter().enumerate() {
        if r < 3 {
            e[i] = dp[r] * inv_l;
            pos2 += dp[r] * dp[r];
        } else {
            e[i] = dw[r - 3];
            rot2 += dw[r - 3] * dw[r - 3];
        }
    }
    let cost = e[..goal.dim()].iter().map(|v| v * v).sum();
    (cost, pos2.sqrt(), rot2.sqrt())
}

/// Clamp q into the robot's joint limits.
pub fn clamp_to_limits(robot: &Robot, q: &mut [f64]) {
    for (qi, j) in q.iter_mut().zip(robot.chain.joints()) {
        *qi = qi.clamp(j.limits.lower, j.limits.upper);
    }
}

/// Wrap revolute joints without limits into (-pi, pi] (the same configuration).
pub fn wrap_unlimited(robot: &Robot, q: &mut [f64]) {
    for (qi, j) in q.iter_mut().zip(robot.chain.joints()) {
        if j.kind == JointKind::Revolute
            && j.limits.lower == f64::NEG_INFINITY
            && j.limits.upper == f64::INFINITY
        {
            *qi = wrap_angle(*qi);
        }
    }
}

/// An angle in (-pi, pi].
pub fn wrap_angle(a: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    let w = a - TAU * ((a + PI) / TAU).floor();
    if w <= -PI { w + TAU } else { w }
}

/// A joint-coordinate difference, wrapped into (-pi, pi] for revolute joint `i` without
/// limits (unchanged otherwise).
pub fn wrap_angle_if_unlimited(robot: &Robot, i: usize, d: f64) -> f64 {
    let j = &robot.chain.joints()[i];
    if j.kind == JointKind::Revolute
        && j.limits.lower == f64::NEG_INFINITY
        && j.limits.upper == f64::INFINITY
    {
        wrap_angle(d)
    } else {
        d
    }
}

/// Distance between two arm postures: like [`joint_distance`] but with every revolute
/// joint compared modulo 2 pi (q and q + 2 pi put the arm in the same place even when
/// the limits allow both).
pub fn posture_distance(robot: &Robot, a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .zip(robot.chain.joints())
        .map(|((x, y), j)| {
            let d = match j.kind {
                JointKind::Revolute => wrap_angle(x - y),
                JointKind::Prismatic => x - y,
            };
            d * d
        })
        .sum::<f64>()
        .sqrt()
}

/// Joint-space distance between two configurations, with revolute joints without limits
/// compared modulo 2 pi.
pub fn joint_distance(robot: &Robot, a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .enumerate()
        .map(|(i, (x, y))| {
            let d = wrap_angle_if_unlimited(robot, i, x - y);
            d * d
        })
        .sum::<f64>()
        .sqrt()
}

/// Damped Newton from `q0` (clamped into the limits first).
#[allow(clippy::needless_range_loop)] // small dense kernel: indices read clearer
pub fn solve(
    robot: &Robot,
    goal: &Goal,
    q0: &[f64],
    opts: &IkOptions,
    s: &mut IkScratch,
) -> IkSolution {
    let m = goal.dim();
    let n = robot.dof();
    let inv_l = 1.0 / robot.characteristic_length;
    let pos_tol = opts.tolerance;
    let mut q = q0.to_vec();
    clamp_to_limits(robot, &mut q);
    let mut e = [0.0; 6];
    let mut e_try = [0.0; 6];
    let tool = jacobian(&robot.chain, &q, &mut s.frames, &mut s.jac);
    let (mut cost, mut pe, mut oe) = residual(goal, &tool, inv_l, &mut e);
    let mut lambda = opts.damping;
    let mut slow = 0;
    let stalled = |q, iterations, position_error, orientation_error| IkSolution {
        q,
        status: IkStatus::Stalled,
        iterations,
        position_error,
        orientation_error,
    };
    let mut a = [[0.0; 6]; 6];
    let mut y = [0.0; 6];
    let weight = |r: usize| if r < 3 { inv_l } else { 1.0 };
    for it in 0..opts.max_iterations {
        if pe <= pos_tol && oe <= opts.tolerance {
            return IkSolution {
                q,
                status: IkStatus::Converged,
                iterations: it,
                position_error: pe,
                orientation_error: oe,
            };
        }
        // Active set: a joint whose step would leave its limits is held at the limit and
        // the others are solved for the residual that remains (at most n passes).
        s.free.fill(true);
        let mut target = e;
        let mut solved = false;
        for _pass in 0..=n {
            // A = Jw Jw^T + lambda I over the goal rows and free joints.
            for (i, &ri) in goal.rows.iter().enumerate() {
                for (k, &rk) in goal.rows.iter().enumerate().take(i + 1) {
                    let mut sum = 0.0;
                    for c in (0..n).filter(|&c| s.free[c]) {
                        sum += s.jac[(ri, c)] * s.jac[(rk, c)];
                    }
                    a[i][k] = sum * weight(ri) * weight(rk);
                }
            }
            for (i, row) in a.iter_mut().enumerate().take(m) {
                row[i] += lambda;
            }
            if !spd_solve(&mut a, m, &target, &mut y) {
                break;
            }
            let mut blocked = false;
            for c in (0..n).filter(|&c| s.free[c]) {
                let mut dq = 0.0;
                for (i, &ri) in goal.rows.iter().enumerate() {
                    dq += s.jac[(ri, c)] * weight(ri) * y[i];
                }
                s.q_try[c] = q[c] + dq;
            }
            for c in 0..n {
                if !s.free[c] {
                    continue;
                }
                let lim = &robot.chain.joints()[c].limits;
                let bound = if s.q_try[c] > lim.upper {
                    lim.upper
                } else if s.q_try[c] < lim.lower {
                    lim.lower
                } else {
                    continue;
                };
                s.free[c] = false;
                s.q_try[c] = bound;
                blocked = true;
                for (i, &ri) in goal.rows.iter().enumerate() {
                    target[i] -= s.jac[(ri, c)] * weight(ri) * (bound - q[c]);
                }
            }
            if !blocked {
                solved = true;
                break;
            }
        }
        if !solved {
            lambda *= 10.0;
            if lambda > 1e8 {
                return stalled(q, it + 1, pe, oe);
            }
            continue;
        }
        let tool_try = tool_pose(&robot.chain, &s.q_try);
        let (cost_try, pe_try, oe_try) = residual(goal, &tool_try, inv_l, &mut e_try);
        if cost_try < cost {
            // Progress below 1 % per step, three times running, far from the goal: a
            // local minimum of the error (usually against a limit); give up this start.
            slow = if cost_try > 0.99 * cost && cost_try > 1e6 * pos_tol * pos_tol {
                slow + 1
            } else {
                0
            };
            if slow >= 3 {
                return stalled(q, it + 1, pe, oe);
            }
            q.copy_from_slice(&s.q_try);
            e = e_try;
            (cost, pe, oe) = (cost_try, pe_try, oe_try);
            lambda = (lambda * 0.1).max(1e-12);
            jacobian(&robot.chain, &q, &mut s.frames, &mut s.jac);
        } else {
            lambda *= 10.0;
            if lambda > 1e8 {
                return stalled(q, it + 1, pe, oe);
            }
        }
    }
    let status = if pe <= pos_tol && oe <= opts.tolerance {
        IkStatus::Converged
    } else {
        IkStatus::MaxIterations
    };
    IkSolution {
        q,
        status,
        iterations: opts.max_iterations,
        position_error: pe,
        orientation_error: oe,
    }
}

/// A random configuration within limits (revolute joints without limits in [-pi, pi],
/// prismatic ones in [-L, L]).
pub fn random_configuration(robot: &Robot, rng: &mut ChaCha8Rng, q: &mut [f64]) {
    for (qi, j) in q.iter_mut().zip(robot.chain.joints()) {
        let (lo, hi) = match j.kind {
            JointKind::Revolute => (
                j.limits.lower.max(-std::f64::consts::PI),
                j.limits.upper.min(std::f64::consts::PI),
            ),
            JointKind::Prismatic => (
                j.limits.lower.max(-robot.characteristic_length),
                j.limits.upper.min(robot.characteristic_length),
            ),
        };
        // Limits narrower than the default window (or entirely outside it) win.
        let (lo, hi) = if lo <= hi {
            (lo, hi)
        } else {
            (j.limits.lower, j.limits.upper)
        };
        *qi = lo + (hi - lo) * rng.random::<f64>();
    }
}

/// The seed of stream `i` of a run seeded with `seed` (SplitMix64 finaliser): cells,
/// designs and samples each get their own, so results do not depend on order.
pub fn stream_seed(seed: u64, i: u64) -> u64 {
    let mut z = seed ^ i.wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A seeded random-number generator for starts and samples.
pub fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

/// Every distinct converged solution from `seeds` and then `opts.starts` random starts:
/// two solutions are the same when their [`joint_distance`] is below `distinct`.
/// Solutions come in the order found (deterministic for a given seed), with revolute
/// joints without limits wrapped into (-pi, pi].
pub fn solve_all(
    robot: &Robot,
    goal: &Goal,
    seeds: &[Vec<f64>],
    opts: &IkOptions,
    distinct: f64,
    s: &mut IkScratch,
) -> Vec<IkSolution> {
    let mut found: Vec<IkSolution> = Vec::new();
    let mut rng = rng(opts.seed);
    let mut q0 = vec![0.0; robot.dof()];
    let total = seeds.len() + opts.starts;
    for k in 0..total {
        if k < seeds.len() {
            q0.copy_from_slice(&seeds[k]);
        } else {
            random_configuration(robot, &mut rng, &mut q0);
        }
        let mut sol = solve(robot, goal, &q0, opts, s);
        if !sol.converged() {
            continue;
        }
        wrap_unlimited(robot, &mut sol.q);
        if found
            .iter()
            .all(|f| joint_distance(robot, &f.q, &sol.q) > distinct)
        {
            found.push(sol);
        }
    }
    found
}

/// The best of several starts: the first that converges, else the one with the smallest
/// residual. Stops at the first success.
pub fn solve_first(
    robot: &Robot,
    goal: &Goal,
    seeds: &[&[f64]],
    opts: &IkOptions,
    rng: &mut ChaCha8Rng,
    s: &mut IkScratch,
) -> IkSolution {
    let mut best: Option<IkSolution> = None;
    let mut q0 = vec![0.0; robot.dof()];
    for k in 0..seeds.len() + opts.starts {
        if k < seeds.len() {
            q0.copy_from_slice(seeds[k]);
        } else {
            random_configuration(robot, rng, &mut q0);
        }
        let sol = solve(robot, goal, &q0, opts, s);
        if sol.converged() {
            return sol;
        }
        let better = best.as_ref().is_none_or(|b| {
            sol.position_error + sol.orientation_error < b.position_error + b.orientation_error
        });
        if better {
            best = Some(sol);
        }
    }
    best.unwrap_or_else(|| solve(robot, goal, &q0, opts, s))
}
