//! Stage 5: self-motion. For a task point x the self-motion set is every configuration
//! within limits with f(q) = x (SPEC "Self-motion"). With r = 1 it is a union of closed
//! curves, or arcs cut by joint limits: [`find_components`] finds them by multi-start IK
//! and traces each by continuation ([`trace`]). With r > 1 it is sampled by random walks
//! in the null space ([`sample`]). The planar 3R has a closed form ([`planar3r`]) used to
//! cross-check both.
//!
//! Joint-space lengths and steps are Euclidean in q (radians and metres); revolute
//! joints without limits are compared modulo 2 pi. The singularity measures along the
//! curves use the goal's Jacobian rows with linear rows divided by L (unit-free).

pub mod planar3r;
mod sample;
mod trace;

pub use sample::{SampleOptions, sample};
pub use trace::{End, Trace, TraceOptions, TracePoint, trace};

use crate::ik::{self, IkOptions, IkScratch, IkSolution};
use crate::model::Robot;
use crate::model::joint_space::{posture_distance, random_configuration, rng, wrap_unlimited};
use crate::task::{Goal, TaskScratch};

/// What [`find_components`] found at one point.
#[derive(Debug, Clone)]
pub enum SelfMotion {
    /// r = 0: the finitely many solutions.
    Isolated(Vec<TracePoint>),
    /// r = 1: one traced curve per component.
    Curves(Vec<Trace>),
    /// r > 1: each component represented by its IK solution and sampled by a random
    /// walk from it (`walks[k]` belongs to `representatives[k]`).
    Sampled {
        representatives: Vec<IkSolution>,
        walks: Vec<Vec<TracePoint>>,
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
    /// samples.
    pub fn points(&self) -> Box<dyn Iterator<Item = &TracePoint> + '_> {
        match self {
            SelfMotion::Isolated(p) => Box::new(p.iter()),
            SelfMotion::Curves(c) => Box::new(c.iter().flat_map(|c| c.points.iter())),
            SelfMotion::Sampled { walks, .. } => Box::new(walks.iter().flatten()),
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
}

/// Reusable scratch for [`find_components`].
#[derive(Debug, Clone)]
pub struct SearchScratch {
    pub ik: IkScratch,
    pub trace: TaskScratch,
}

impl SearchScratch {
    pub fn new(robot: &Robot, goal: &Goal) -> Self {
        Self {
            ik: IkScratch::new(robot, goal),
            trace: TaskScratch::new(robot, goal),
        }
    }
}

/// Every self-motion component found from `seeds` and `opts.ik.starts` random starts.
///
/// r = 0: distinct IK solutions (distinct postures: revolute joints modulo 2 pi). r = 1: a new solution that lies within
/// `opts.trace.same_component` of an already traced curve belongs to it, any other is
/// traced. r > 1: solutions joined by a straight joint-space path projected onto the
/// self-motion set are one component; samples come from random walks from each.
pub fn find_components(
    robot: &Robot,
    goal: &Goal,
    seeds: &[&[f64]],
    opts: &SearchOptions,
    s: &mut SearchScratch,
) -> SelfMotion {
    let r = robot.dof() as isize - goal.dim() as isize;
    let mut rng = rng(opts.ik.seed);
    let mut q0 = vec![0.0; robot.dof()];
    let total = seeds.len() + opts.ik.starts;
    let mut solutions: Vec<IkSolution> = Vec::new();
    let mut curves: Vec<Trace> = Vec::new();
    for k in 0..total {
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
        match r {
            ..=0 => {
                // Isolated solutions are postures: q and q + 2 pi are one.
                if solutions
                    .iter()
                    .all(|f| posture_distance(robot, &f.q, &sol.q) > DISTINCT)
                {
                    solutions.push(sol);
                }
            }
            1 => {
                if curves
                    .iter()
                    .all(|c| c.distance_to(robot, &sol.q) > opts.trace.same_component)
                {
                    curves.push(trace(robot, goal, &sol.q, &opts.trace, &mut s.trace));
                }
            }
            _ => {
                let joined = solutions.iter().any(|f| {
                    trace::connected(robot, goal, &f.q, &sol.q, &opts.trace, &mut s.trace)
                });
                if !joined {
                    solutions.push(sol);
                }
            }
        }
    }
    match r {
        ..=0 => SelfMotion::Isolated(
            solutions
                .into_iter()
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
        ),
        1 => SelfMotion::Curves(curves),
        _ => {
            let walks = solutions
                .iter()
                .enumerate()
                .map(|(i, rep)| {
                    let o = SampleOptions {
                        seed: opts.sample.seed.wrapping_add(i as u64),
                        ..opts.sample.clone()
                    };
                    sample(robot, goal, &rep.q, &o, &opts.trace, &mut s.trace)
                })
                .collect();
            SelfMotion::Sampled {
                representatives: solutions,
                walks,
            }
        }
    }
}
