//! Stage 5: self-motion. For a task point x the self-motion set is every configuration
//! within limits with f(q) = x (SPEC "Self-motion"). With r = 1 it is a union of closed
//! curves, or arcs cut by joint limits: [`find_components`] finds them by multi-start IK
//! and traces each by continuation ([`trace`]). With r > 1 it is sampled by random walks
//! in the null space ([`sample`]), and by every later start's solution that lands on a
//! component found before. The planar 3R has a closed form ([`planar3r`]) used to
//! cross-check both.
//!
//! Joint-space lengths and steps are Euclidean in q (radians and metres); revolute
//! joints without limits are compared modulo 2 pi. The singularity measures along the
//! curves use the goal's Jacobian rows with linear rows divided by L (unit-free).

pub mod planar3r;
mod sample;
pub mod sweep;
mod trace;

pub use sample::{SampleOptions, sample};
pub use trace::{End, Trace, TraceOptions, TracePoint, trace};

use crate::ik::closed_form::{ClosedForm, HeldJoint};
use crate::ik::{self, IkOptions, IkScratch, IkSolution, Solver};
use crate::model::Robot;
use crate::model::joint_space::{
    joint_distance, posture_distance, random_configuration, rng, wrap_unlimited,
};
use crate::task::{Goal, TaskScratch};

/// What [`find_components`] found at one point.
#[derive(Debug, Clone)]
pub enum SelfMotion {
    /// r = 0: the finitely many solutions.
    Isolated(Vec<TracePoint>),
    /// r = 1: one traced curve per component.
    Curves(Vec<Trace>),
    /// r > 1: each component represented by its IK solution and sampled by a random
    /// walk from it (`walks[k]` belongs to `representatives[k]`); `joined[k]`: the
    /// solutions of later starts that landed on that component, often far from its walk
    /// (which covers a patch of the manifold round where it began).
    Sampled {
        representatives: Vec<IkSolution>,
        walks: Vec<Vec<TracePoint>>,
        joined: Vec<Vec<TracePoint>>,
    },
}

impl SelfMotion {
    /// Number of components found (isolated solutions count one each; for r > 1, the
    /// IK solutions that no null-space path joined).
    pub fn components(&self) -> usize {
        match self {
            SelfMotion::Isolated(p) => p.len(),
            SelfMotion::Curves(c) => c.len(),
            SelfMotion::Sampled {
                representatives, ..
            } => representatives.len(),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.components() == 0
    }

    /// Every configuration found: the isolated solutions, the traced points, or the
    /// samples (the walks, then the joined solutions).
    pub fn points(&self) -> Box<dyn Iterator<Item = &TracePoint> + '_> {
        match self {
            SelfMotion::Isolated(p) => Box::new(p.iter()),
            SelfMotion::Curves(c) => Box::new(c.iter().flat_map(|c| c.points.iter())),
            SelfMotion::Sampled { walks, joined, .. } => {
                Box::new(walks.iter().flatten().chain(joined.iter().flatten()))
            }
        }
    }

    /// One configuration per component (a warm start for a neighbouring point).
    pub fn representatives(&self) -> Vec<&[f64]> {
        match self {
            SelfMotion::Isolated(p) => p.iter().map(|p| p.q.as_slice()).collect(),
            SelfMotion::Curves(c) => c.iter().map(|c| c.points[0].q.as_slice()).collect(),
            SelfMotion::Sampled {
                representatives, ..
            } => representatives.iter().map(|r| r.q.as_slice()).collect(),
        }
    }
}

/// Isolated solutions closer than this (rad or m) are one: near a singular target the
/// solver stops within about sqrt(tolerance) of the exact solution, from either side.
pub const DISTINCT: f64 = 1e-4;

/// Settings of the component search.
#[derive(Debug, Clone, Default)]
pub struct SearchOptions {
    pub ik: IkOptions,
    pub trace: TraceOptions,
    pub sample: SampleOptions,
    /// r = 1 under a full pose on a seven-revolute arm with a held-joint closed form:
    /// find the components by the complete sweep ([`sweep::sweep`]) and trace each,
    /// instead of the multi-start search.
    pub complete: bool,
}

/// Reusable scratch for [`find_components`]: the closed form of the arm, when its
/// geometry has one and the goal is a full pose, is detected once here.
#[derive(Debug, Clone)]
pub struct SearchScratch {
    pub ik: IkScratch,
    pub trace: TaskScratch,
    closed: Option<ClosedForm>,
    held: Option<HeldJoint>,
}

impl SearchScratch {
    pub fn new(robot: &Robot, goal: &Goal) -> Self {
        Self {
            ik: IkScratch::new(robot, goal),
            trace: TaskScratch::new(robot, goal),
            closed: ik::is_full_pose(robot, goal)
                .then(|| ClosedForm::detect(robot))
                .flatten(),
            held: ik::is_full_pose(robot, goal)
                .then(|| HeldJoint::detect(robot))
                .flatten(),
        }
    }
}

/// How a component search went: which solver, how many starts, and what may still be
/// missing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SearchReport {
    pub solver: Solver,
    /// Starts tried (the seeds and the random ones; 0 for a closed form).
    pub starts: usize,
    /// Components that exactly one start found (f1).
    pub found_once: usize,
    /// Components that exactly two starts found (f2).
    pub found_twice: usize,
}

impl SearchReport {
    /// Chao's bias-corrected estimate of the components no start found,
    /// f1 (f1 - 1) / (2 (f2 + 1)): 0 for a closed form.
    pub fn estimated_missing(&self) -> f64 {
        let (f1, f2) = (self.found_once as f64, self.found_twice as f64);
        match self.solver {
            Solver::ClosedForm(_) | Solver::Sweep(_) => 0.0,
            Solver::MultiStart => f1 * (f1 - 1.0).max(0.0) / (2.0 * (f2 + 1.0)),
        }
    }
}

/// Every self-motion component found from `seeds` and `opts.ik.starts` random starts
/// (see [`search`]).
pub fn find_components(
    robot: &Robot,
    goal: &Goal,
    seeds: &[&[f64]],
    opts: &SearchOptions,
    s: &mut SearchScratch,
) -> SelfMotion {
    search(robot, goal, seeds, opts, s).0
}

/// Every self-motion component found, and how.
///
/// r = 0 with a full-pose goal on an arm with a closed form ([`ClosedForm::detect`]):
/// every posture, from the closed form (the multi-start search is the fallback at a
/// pose that leaves a joint free). Otherwise from `seeds` and random starts, `opts.ik.starts`
/// of them or fewer when [`IkOptions::adaptive`] stops early:
/// r = 0: distinct IK solutions (distinct postures: revolute joints modulo 2 pi). r = 1: a
/// new solution that lies within `opts.trace.same_component` of an already traced curve
/// belongs to it, any other is traced. r > 1: each new component is sampled at once by
/// a random walk from its solution; a later solution within `opts.trace.same_component`
/// of a walk's sample belongs to that component, one joined to a component's solution
/// by a straight joint-space path projected onto the self-motion set too (and is kept
/// in `joined`, one more sample of it), any other is a new component.
pub fn search(
    robot: &Robot,
    goal: &Goal,
    seeds: &[&[f64]],
    opts: &SearchOptions,
    s: &mut SearchScratch,
) -> (SelfMotion, SearchReport) {
    let r = robot.dof() as isize - goal.dim() as isize;
    if r == 0
        && let Some(cf) = &s.closed
        && let Some(sols) = ik::solve_closed_form(robot, goal, cf, &opts.ik, DISTINCT, &mut s.ik)
    {
        let report = SearchReport {
            solver: Solver::ClosedForm(cf.family),
            starts: 0,
            found_once: 0,
            found_twice: 0,
        };
        return (isolated(robot, goal, sols, s), report);
    }
    if r == 1
        && opts.complete
        && let Some(held) = s.held.clone()
    {
        let swept = sweep::sweep(robot, goal, &held, &sweep::SweepOptions::default(), s);
        let curves = swept
            .iter()
            .map(|c| {
                let mid = &c.points[c.points.len() / 2];
                trace(robot, goal, mid, &opts.trace, &mut s.trace)
            })
            .collect();
        let report = SearchReport {
            solver: Solver::Sweep(held.family),
            starts: 0,
            found_once: 0,
            found_twice: 0,
        };
        return (SelfMotion::Curves(curves), report);
    }
    let mut rng = rng(opts.ik.seed);
    let mut q0 = vec![0.0; robot.dof()];
    let total = seeds.len() + opts.ik.starts;
    let mut solutions: Vec<IkSolution> = Vec::new();
    let mut curves: Vec<Trace> = Vec::new();
    // r > 1: each component's random walk, made when its representative is found.
    let mut walks: Vec<Vec<TracePoint>> = Vec::new();
    // r > 1: the solutions of later starts that landed on each component.
    let mut joined: Vec<Vec<TracePoint>> = Vec::new();
    // Starts that found each component, and the start that found the last new one.
    let mut hits: Vec<usize> = Vec::new();
    let mut last_new: usize = 0;
    let mut tried = 0;
    for k in 0..total {
        if k >= seeds.len()
            && let Some(ad) = &opts.ik.adaptive
            && ad.done(k - seeds.len(), last_new.saturating_sub(seeds.len()))
        {
            break;
        }
        tried = k + 1;
        if k < seeds.len() {
            q0.copy_from_slice(seeds[k]);
        } else {
            random_configuration(robot, &mut rng, &mut q0);
        }
        let mut sol = ik::solve(robot, goal, &q0, &opts.ik, &mut s.ik);
        if !sol.converged() {
            continue;
        }
        wrap_unlimited(robot, &mut sol.q);
        let known = match r {
            // Isolated solutions are postures: q and q + 2 pi are one.
            ..=0 => solutions
                .iter()
                .position(|f| posture_distance(robot, &f.q, &sol.q) <= DISTINCT),
            1 => curves
                .iter()
                .position(|c| c.distance_to(robot, &sol.q) <= opts.trace.same_component),
            // Near a sample of a known component's walk: that component (as a curve's
            // points are for r = 1); otherwise joined to a representative by a
            // projected straight path.
            _ => walks
                .iter()
                .position(|w| {
                    w.iter()
                        .any(|p| joint_distance(robot, &p.q, &sol.q) <= opts.trace.same_component)
                })
                .or_else(|| {
                    solutions.iter().position(|f| {
                        trace::connected(robot, goal, &f.q, &sol.q, &opts.trace, &mut s.trace)
                    })
                }),
        };
        match known {
            Some(i) => {
                hits[i] += 1;
                if r > 1 {
                    joined[i].push(sample::point(robot, goal, &sol.q, &mut s.trace));
                }
            }
            None => {
                hits.push(1);
                last_new = k + 1;
                if r == 1 {
                    curves.push(trace(robot, goal, &sol.q, &opts.trace, &mut s.trace));
                } else {
                    let o = SampleOptions {
                        seed: opts.sample.seed.wrapping_add(solutions.len() as u64),
                        ..opts.sample.clone()
                    };
                    walks.push(sample(robot, goal, &sol.q, &o, &opts.trace, &mut s.trace));
                    joined.push(Vec::new());
                    solutions.push(sol);
                }
            }
        }
    }
    let report = SearchReport {
        solver: Solver::MultiStart,
        starts: tried,
        found_once: hits.iter().filter(|h| **h == 1).count(),
        found_twice: hits.iter().filter(|h| **h == 2).count(),
    };
    let motion = match r {
        ..=0 => isolated(robot, goal, solutions, s),
        1 => SelfMotion::Curves(curves),
        _ => SelfMotion::Sampled {
            representatives: solutions,
            walks,
            joined,
        },
    };
    (motion, report)
}

/// Isolated solutions with their singularity measures.
fn isolated(
    robot: &Robot,
    goal: &Goal,
    sols: Vec<IkSolution>,
    s: &mut SearchScratch,
) -> SelfMotion {
    SelfMotion::Isolated(
        sols.into_iter()
            .map(|sol| {
                s.trace.linearise(robot, goal, &sol.q);
                let (sigma_min, manipulability) = s.trace.decompose(false);
                TracePoint {
                    q: sol.q,
                    arc: 0.0,
                    sigma_min,
                    manipulability,
                }
            })
            .collect(),
    )
}
