//! Inverse kinematics. Damped Newton (Levenberg-Marquardt) within joint
//! limits, from one start or many, on the task layer ([`crate::task`]): the [`Goal`]
//! says which tool coordinates to reach, its residual is unit-free (position / L,
//! rotation vector in rad). A solve has converged when the position error is at most `tolerance` metres and the
//! orientation error at most `tolerance` radians.
//!
//! Each step solves (J J^T + lambda I) y = e and moves by J^T y, projected onto the joint
//! limits; lambda shrinks tenfold after a step that lowers |e| and grows tenfold after one
//! that does not (then the step is retried from the same point).

pub mod arm_angle;
pub mod closed_form;
pub mod general;
pub mod subproblems;

use rand_chacha::ChaCha8Rng;

use std::f64::consts::TAU;

use crate::model::joint_space::{
    clamp_to_limits, joint_distance, posture_distance, random_configuration, rng, wrap_unlimited,
};
use crate::model::{Robot, Space};
use crate::task::{Goal, TaskScratch, damped_min_norm_step};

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
    /// Adaptive multi-start: stop before `starts` once enough starts in a row found
    /// nothing new (None: always `starts`).
    pub adaptive: Option<Adaptive>,
}

impl Default for IkOptions {
    fn default() -> Self {
        Self {
            tolerance: 1e-9,
            max_iterations: 100,
            starts: 32,
            seed: 0,
            damping: 1e-3,
            adaptive: None,
        }
    }
}

/// The stopping rule of an adaptive multi-start: stop once `patience` random starts in
/// a row found no new solution (or at the cap [`IkOptions::starts`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Adaptive {
    pub patience: usize,
}

impl Default for Adaptive {
    fn default() -> Self {
        Self { patience: 64 }
    }
}

impl Adaptive {
    /// Whether a search that has tried `tried` random starts, the last of them that found
    /// something new being number `last_new` (0 for none), stops here.
    pub fn done(&self, tried: usize, last_new: usize) -> bool {
        tried >= last_new + self.patience.max(1)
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
    task: TaskScratch,
    q_try: Vec<f64>,
    dq: Vec<f64>,
    free: Vec<bool>,
}

impl IkScratch {
    pub fn new(robot: &Robot, goal: &Goal) -> Self {
        Self::with_dim(robot, goal.dim())
    }

    /// Scratch for goals of dimension `m`.
    pub fn with_dim(robot: &Robot, m: usize) -> Self {
        let n = robot.dof();
        Self {
            task: TaskScratch::with_dim(robot, m),
            q_try: vec![0.0; n],
            dq: vec![0.0; n],
            free: vec![true; n],
        }
    }
}

/// Damped Newton from `q0` (clamped into the limits first).
#[allow(clippy::needless_range_loop)] // columns index q, the step, the mask and J alike
pub fn solve(
    robot: &Robot,
    goal: &Goal,
    q0: &[f64],
    opts: &IkOptions,
    s: &mut IkScratch,
) -> IkSolution {
    let m = goal.dim();
    let n = robot.dof();
    let tol = opts.tolerance;
    let mut q = q0.to_vec();
    clamp_to_limits(robot, &mut q);
    let mut r = s.task.linearise(robot, goal, &q);
    let mut lambda = opts.damping;
    let mut slow = 0;
    let end = |q, status, iterations, r: &crate::task::Residual| IkSolution {
        q,
        status,
        iterations,
        position_error: r.position,
        orientation_error: r.orientation,
    };
    for it in 0..opts.max_iterations {
        if r.position <= tol && r.orientation <= tol {
            return end(q, IkStatus::Converged, it, &r);
        }
        // Active set: a joint whose step would leave its limits is held at the limit and
        // the others are solved for the residual that remains (at most n passes).
        s.free.fill(true);
        let mut target = s.task.residual;
        let mut solved = false;
        for _pass in 0..=n {
            if !damped_min_norm_step(
                &s.task.scaled,
                &target[..m],
                lambda,
                Some(&s.free),
                &mut s.dq,
            ) {
                break;
            }
            let mut blocked = false;
            for c in 0..n {
                if !s.free[c] {
                    continue;
                }
                s.q_try[c] = q[c] + s.dq[c];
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
                for (i, t) in target.iter_mut().enumerate().take(m) {
                    *t -= s.task.scaled[(i, c)] * (bound - q[c]);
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
                return end(q, IkStatus::Stalled, it + 1, &r);
            }
            continue;
        }
        let tool_try = crate::kinematics::tool_pose(&robot.chain, &s.q_try);
        let mut e_try = [0.0; 6];
        let r_try = goal.residual(&tool_try, s.task.inv_l(), &mut e_try);
        if r_try.norm2 < r.norm2 {
            // Progress below 1 % per step, three times running, far from the goal: a
            // local minimum of the error (usually against a limit); give up this start.
            slow = if r_try.norm2 > 0.99 * r.norm2 && r_try.norm2 > 1e6 * tol * tol {
                slow + 1
            } else {
                0
            };
            if slow >= 3 {
                return end(q, IkStatus::Stalled, it + 1, &r);
            }
            q.copy_from_slice(&s.q_try);
            lambda = (lambda * 0.1).max(1e-12);
            r = s.task.linearise(robot, goal, &q);
        } else {
            lambda *= 10.0;
            if lambda > 1e8 {
                return end(q, IkStatus::Stalled, it + 1, &r);
            }
        }
    }
    let status = if r.position <= tol && r.orientation <= tol {
        IkStatus::Converged
    } else {
        IkStatus::MaxIterations
    };
    end(q, status, opts.max_iterations, &r)
}

/// Every distinct converged solution from `seeds` and then `opts.starts` random starts
/// (fewer when [`IkOptions::adaptive`] stops early):
/// two solutions are the same when their [`joint_distance`] is below `distinct`.
/// Solutions come in the order found (deterministic for a given seed), with revolute
/// joints without limits wrapped into (-pi, pi].
///
/// ```
/// use nalgebra::Vector3;
/// use redarm::ik::{IkOptions, IkScratch, solve_all};
/// use redarm::model::RobotBuilder;
/// use redarm::task::Goal;
///
/// // A planar 2R reaches a point inside its annulus with the elbow up and down.
/// let robot = RobotBuilder::planar(&[1.0, 1.0]).build()?;
/// let goal = Goal::for_task(&robot, Vector3::new(1.2, 0.6, 0.0), None);
/// let mut s = IkScratch::new(&robot, &goal);
/// let found = solve_all(&robot, &goal, &[], &IkOptions::default(), 1e-6, &mut s);
/// assert_eq!(found.len(), 2);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn solve_all(
    robot: &Robot,
    goal: &Goal,
    seeds: &[&[f64]],
    opts: &IkOptions,
    distinct: f64,
    s: &mut IkScratch,
) -> Vec<IkSolution> {
    let mut found: Vec<IkSolution> = Vec::new();
    let mut rng = rng(opts.seed);
    let mut q0 = vec![0.0; robot.dof()];
    let total = seeds.len() + opts.starts;
    let mut last_new: usize = 0;
    for k in 0..total {
        if k < seeds.len() {
            q0.copy_from_slice(seeds[k]);
        } else {
            let random = k - seeds.len();
            if opts
                .adaptive
                .is_some_and(|a| a.done(random, last_new.saturating_sub(seeds.len())))
            {
                break;
            }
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
            last_new = k + 1;
        }
    }
    found
}

/// How a set of solutions was found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Solver {
    /// Every solution, from the closed form of the chain's [`closed_form::Family`].
    ClosedForm(closed_form::Family),
    /// Damped Newton from many starts (complete only with high probability).
    MultiStart,
    /// A redundant seven-joint arm (r = 1): one joint held at a sweep of values, the
    /// other six in closed form, the solutions linked into curves (complete for every
    /// component that crosses a swept value).
    Sweep(closed_form::Family),
    /// Every posture at one arm angle of a spherical-shoulder-and-wrist arm
    /// ([`arm_angle::ArmAngle`]), in closed form.
    ArmAngle,
}

impl Solver {
    pub fn name(self) -> &'static str {
        match self {
            Solver::ClosedForm(f) => f.name(),
            Solver::MultiStart => "numerical multi-start",
            Solver::Sweep(_) => "complete sweep (one joint held, the other six in closed form)",
            Solver::ArmAngle => "arm angle (spherical shoulder and wrist, closed form)",
        }
    }
}

/// Whether `goal` is a full spatial pose (the closed forms solve those).
pub fn is_full_pose(robot: &Robot, goal: &Goal) -> bool {
    robot.space == Space::Spatial && goal.dim() == 6
}

/// Every posture for a full-pose goal from the closed form `cf`: each candidate is
/// mapped into the joint limits (for a joint wider than 2 pi, the representative nearest
/// its home value), polished by damped Newton to `opts.tolerance`, and kept when it
/// converged within limits; postures closer than `distinct` (revolute joints modulo
/// 2 pi) are one. None when the pose leaves a joint free (a singular pose): search
/// instead.
pub fn solve_closed_form(
    robot: &Robot,
    goal: &Goal,
    cf: &closed_form::ClosedForm,
    opts: &IkOptions,
    distinct: f64,
    s: &mut IkScratch,
) -> Option<Vec<IkSolution>> {
    debug_assert!(is_full_pose(robot, goal));
    let mut candidates = Vec::with_capacity(8);
    cf.solve(&goal.rotation, &goal.position, &mut candidates)
        .ok()?;
    let mut found: Vec<IkSolution> = Vec::with_capacity(candidates.len());
    let mut q = vec![0.0; 6];
    let polish = IkOptions {
        max_iterations: opts.max_iterations.min(30),
        ..opts.clone()
    };
    'candidates: for c in &candidates {
        for (i, j) in robot.chain.joints().iter().enumerate() {
            let Some(v) = into_limits(c[i], j.limits.lower, j.limits.upper, robot.home[i]) else {
                continue 'candidates;
            };
            q[i] = v;
        }
        let mut sol = solve(robot, goal, &q, &polish, s);
        if !sol.converged() {
            continue;
        }
        wrap_unlimited(robot, &mut sol.q);
        if found
            .iter()
            .all(|f| posture_distance(robot, &f.q, &sol.q) > distinct)
        {
            found.push(sol);
        }
    }
    Some(found)
}

/// Every posture at arm angle `psi` (rad) for a full-pose goal, from `aa`'s closed form:
/// each candidate mapped into the joint limits (as [`solve_closed_form`] does), polished
/// by Newton on the goal and the arm angle together ([`arm_angle::ArmAngle::polish`],
/// clamped into the limits), and kept when it reaches the goal within `opts.tolerance`;
/// postures closer than `distinct` are one. Err where the arm angle is undefined at the
/// goal or a joint is left free.
pub fn solve_arm_angle(
    robot: &Robot,
    goal: &Goal,
    aa: &arm_angle::ArmAngle,
    psi: f64,
    opts: &IkOptions,
    distinct: f64,
) -> Result<Vec<IkSolution>, subproblems::Degenerate> {
    debug_assert!(is_full_pose(robot, goal));
    let mut candidates = Vec::with_capacity(8);
    aa.solve(psi, &goal.rotation, &goal.position, &mut candidates)?;
    let mut found: Vec<IkSolution> = Vec::with_capacity(candidates.len());
    let mut ts = TaskScratch::new(robot, goal);
    'candidates: for c in &candidates {
        let mut q = vec![0.0; 7];
        for (i, j) in robot.chain.joints().iter().enumerate() {
            let Some(v) = into_limits(c[i], j.limits.lower, j.limits.upper, robot.home[i]) else {
                continue 'candidates;
            };
            q[i] = v;
        }
        let iterations = aa.polish(robot, goal, psi, &mut q, &mut ts);
        clamp_to_limits(robot, &mut q);
        let t = crate::kinematics::tool_pose(&robot.chain, &q);
        let position_error = (t.pos - goal.position).norm();
        let orientation_error =
            crate::task::rotation_log(&(goal.rotation * t.rot.transpose())).norm();
        if position_error > opts.tolerance || orientation_error > opts.tolerance {
            continue;
        }
        wrap_unlimited(robot, &mut q);
        if found
            .iter()
            .all(|f| posture_distance(robot, &f.q, &q) > distinct)
        {
            found.push(IkSolution {
                q,
                status: IkStatus::Converged,
                iterations,
                position_error,
                orientation_error,
            });
        }
    }
    Ok(found)
}

/// The angle `a + 2 pi k` within [lower, upper] nearest `near`, allowing 1e-9 rad past a
/// limit (then clamped); None when no turn of `a` is within the limits.
pub fn into_limits(a: f64, lower: f64, upper: f64, near: f64) -> Option<f64> {
    const SLACK: f64 = 1e-9;
    let k_lo = ((lower - SLACK - a) / TAU).ceil();
    let k_hi = ((upper + SLACK - a) / TAU).floor();
    if k_lo > k_hi {
        return None;
    }
    let k = ((near - a) / TAU).round().clamp(k_lo, k_hi);
    Some((a + TAU * k).clamp(lower, upper))
}

/// The best of several starts: `seeds`, then `opts.starts` random ones drawn from `rng`
/// (whose state moves on, so that successive calls draw new starts): the first that
/// converges, else the one with the smallest residual. Stops at the first success.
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
