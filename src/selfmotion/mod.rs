//! Self-motion. For a task point x the self-motion set is every configuration
//! within limits with f(q) = x (SPEC "Self-motion"). With r = 1 it is a union of closed
//! curves, or arcs cut by joint limits: [`find_components`] finds them by multi-start IK
//! and traces each by continuation ([`trace`]). With r > 1 it is sampled by random walks
//! in the null space ([`sample`]), and by every later start's solution that lands on a
//! component found before; components that a path steered on the set joins are one.
//! The planar 3R has a closed form ([`planar3r`]) used to cross-check both.
//!
//! Joint-space lengths and steps are Euclidean in q (radians and metres); revolute
//! joints without limits are compared modulo 2 pi. The singularity measures along the
//! curves use the goal's Jacobian rows with linear rows divided by L (unit-free).

mod locked;
pub mod planar3r;
mod sample;
pub mod summary;
pub mod sweep;
mod trace;

pub use locked::{
    ArmAngleError, HeldSearch, Hold, HoldError, Lock, LockedSearch, search_arm_angle,
    search_holding, search_locked,
};
pub use sample::{SampleOptions, sample};
pub use summary::{ComponentFigures, Span, TargetError, checked_solutions, solutions};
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
    /// (which covers a patch of the manifold round where it began), and the walks and
    /// samples of the components that a later start showed to be this one.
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

    /// Apply `f` to every configuration held (the isolated solutions, the traced
    /// points, the representatives, walks and joined samples).
    pub fn map_configurations(&mut self, mut f: impl FnMut(&mut Vec<f64>)) {
        match self {
            SelfMotion::Isolated(p) => p.iter_mut().for_each(|p| f(&mut p.q)),
            SelfMotion::Curves(c) => c
                .iter_mut()
                .flat_map(|c| c.points.iter_mut())
                .for_each(|p| f(&mut p.q)),
            SelfMotion::Sampled {
                representatives,
                walks,
                joined,
            } => {
                representatives.iter_mut().for_each(|r| f(&mut r.q));
                walks
                    .iter_mut()
                    .chain(joined.iter_mut())
                    .flatten()
                    .for_each(|p| f(&mut p.q));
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
    /// r > 1: tell components apart only as the starts meet them, as a sampler would: a
    /// solution near a walk's sample, or joined by a straight projected chord to a
    /// component's first solution, is that component's; any other gets a walk of its
    /// own, and nothing is merged later. Cheaper, and each component is one more warm
    /// start for a neighbouring point (the figures of merit's per-cell search), but the
    /// count can exceed the true one by far on joints of several turns. False (the
    /// default): a solution joins every component it is found to lie on, and those
    /// merge (see [`search`]).
    pub keep_apart: bool,
}

impl SearchOptions {
    /// The complete search of `ik` and `selfmotion` (the CLI's and the Python
    /// package's): at most `starts` random starts after the seeds, stopping once
    /// `patience` in a row found nothing new (0: try them all), from `seed`.
    pub fn complete_search(starts: usize, patience: usize, seed: u64) -> Self {
        let mut opts = Self {
            complete: true,
            ..Self::default()
        };
        opts.ik.starts = starts;
        opts.ik.seed = seed;
        opts.ik.adaptive = (patience > 0).then_some(crate::ik::Adaptive { patience });
        opts.sample.seed = seed;
        opts
    }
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
    /// The joint the complete sweep held (0-based; [`Solver::Sweep`] only).
    pub held: Option<usize>,
}

impl SearchReport {
    /// Chao's bias-corrected estimate of the components no start found,
    /// f1 (f1 - 1) / (2 (f2 + 1)): 0 for a closed form.
    pub fn estimated_missing(&self) -> f64 {
        let (f1, f2) = (self.found_once as f64, self.found_twice as f64);
        match self.solver {
            Solver::ClosedForm(_) | Solver::Sweep(_) | Solver::ArmAngle => 0.0,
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

/// Every posture of a full pose from the arm's closed form, polished and mapped into the
/// joint limits: the solutions [`search`] reports for a goal with r = 0, without their
/// singularity measures. None when the goal is redundant or the arm has no closed form.
pub fn closed_form_postures(
    robot: &Robot,
    goal: &Goal,
    opts: &SearchOptions,
    s: &mut SearchScratch,
) -> Option<Vec<IkSolution>> {
    if robot.dof() != goal.dim() {
        return None;
    }
    let cf = s.closed.as_ref()?;
    ik::solve_closed_form(robot, goal, cf, &opts.ik, DISTINCT, &mut s.ik)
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
/// a random walk from its solution. A later solution lies on every component that has
/// a sample within `opts.trace.same_component` of it, or whose sample nearest to it is
/// joined to it on the set (steered along the set's tangent from one to the other, in
/// either direction, sliding along a joint limit it meets); it is kept as one more
/// sample of the first (in `joined`, with a walk of its own when no sample is near),
/// and the others merge into that one: on a set several turns long in some joint, two
/// distant solutions are often joined only through a third. A solution on no component
/// is a new one. Last, any two components whose nearest samples are joined so are
/// merged. With `opts.keep_apart` a solution goes to the first component a
/// sample is near or a chord joins, and nothing merges (see [`SearchOptions`]).
///
/// ```
/// use nalgebra::Vector3;
/// use redarm::model::RobotBuilder;
/// use redarm::selfmotion::{SearchOptions, SearchScratch, search};
/// use redarm::task::Goal;
///
/// // The unit planar 3R at 0.5 m from its base: two closed self-motion curves (the
/// // closed form of `planar3r` says the same).
/// let robot = RobotBuilder::planar(&[1.0, 1.0, 1.0]).build()?;
/// let goal = Goal::for_task(&robot, Vector3::new(0.5, 0.0, 0.0), None);
/// let mut s = SearchScratch::new(&robot, &goal);
/// let (sm, _) = search(&robot, &goal, &[&robot.home], &SearchOptions::default(), &mut s);
/// assert_eq!(sm.components(), 2);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn search(
    robot: &Robot,
    goal: &Goal,
    seeds: &[&[f64]],
    opts: &SearchOptions,
    s: &mut SearchScratch,
) -> (SelfMotion, SearchReport) {
    let r = robot.dof() as isize - goal.dim() as isize;
    if let Some(sols) = closed_form_postures(robot, goal, opts, s)
        && let Some(cf) = &s.closed
    {
        let report = SearchReport {
            solver: Solver::ClosedForm(cf.family),
            starts: 0,
            found_once: 0,
            found_twice: 0,
            held: None,
        };
        return (isolated(robot, goal, sols, &mut s.trace), report);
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
            held: Some(held.joint),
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
    // r > 1: walks made so far (each walk's seed; merges do not reuse one).
    let mut walks_made: u64 = 0;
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
        if r > 1 {
            // The components the solution lies on: all of them (they are one from now
            // on), or with `keep_apart` the first that a sample is near or a chord
            // joins to.
            let on = if opts.keep_apart {
                walks
                    .iter()
                    .position(|w| {
                        w.iter().any(|p| {
                            joint_distance(robot, &p.q, &sol.q) <= opts.trace.same_component
                        })
                    })
                    .or_else(|| {
                        solutions.iter().position(|f| {
                            trace::chord_connected(
                                robot,
                                goal,
                                &f.q,
                                &sol.q,
                                &opts.trace,
                                &mut s.trace,
                            )
                        })
                    })
                    // With `keep_apart` the solution is only ever kept as a sample.
                    .map(|i| (i, true))
                    .into_iter()
                    .collect()
            } else {
                sampled_components_of(robot, goal, &sol.q, &walks, &joined, opts, s)
            };
            let seed = opts.sample.seed.wrapping_add(walks_made);
            let Some((&(first, _), rest)) = on.split_first() else {
                hits.push(1);
                last_new = k + 1;
                walks.push(walk(robot, goal, &sol.q, seed, opts, s));
                walks_made += 1;
                joined.push(Vec::new());
                solutions.push(sol);
                continue;
            };
            // Later components the solution joins to an earlier one are that one: their
            // walks and samples become its samples (latest first, so the indices still
            // to merge stay put).
            for &(j, _) in rest.iter().rev() {
                merge(first, j, &mut solutions, &mut walks, &mut joined, &mut hits);
            }
            hits[first] += 1;
            // A landing away from every sample of the components it joins is walked from
            // too: a walk covers a patch round where it starts, and the figures of merit
            // look for a free configuration among the samples.
            if on.iter().any(|&(_, near)| near) {
                joined[first].push(sample::point(robot, goal, &sol.q, &mut s.trace));
            } else {
                joined[first].extend(walk(robot, goal, &sol.q, seed, opts, s));
                walks_made += 1;
            }
            continue;
        }
        let known = if r <= 0 {
            // Isolated solutions are postures: q and q + 2 pi are one.
            solutions
                .iter()
                .position(|f| posture_distance(robot, &f.q, &sol.q) <= DISTINCT)
        } else {
            curves
                .iter()
                .position(|c| c.distance_to(robot, &sol.q) <= opts.trace.same_component)
        };
        match known {
            Some(i) => hits[i] += 1,
            None => {
                hits.push(1);
                last_new = k + 1;
                if r == 1 {
                    curves.push(trace(robot, goal, &sol.q, &opts.trace, &mut s.trace));
                } else {
                    solutions.push(sol);
                }
            }
        }
    }
    if r > 1 && !opts.keep_apart {
        merge_joined(
            robot,
            goal,
            &mut solutions,
            &mut walks,
            &mut joined,
            &mut hits,
            opts,
            s,
        );
    }
    let report = SearchReport {
        solver: Solver::MultiStart,
        starts: tried,
        found_once: hits.iter().filter(|h| **h == 1).count(),
        found_twice: hits.iter().filter(|h| **h == 2).count(),
        held: None,
    };
    let motion = match r {
        ..=0 => isolated(robot, goal, solutions, &mut s.trace),
        1 => SelfMotion::Curves(curves),
        _ => SelfMotion::Sampled {
            representatives: solutions,
            walks,
            joined,
        },
    };
    (motion, report)
}

/// Whether the steering of [`trace::connected`] joins a to b or b to a (it stops where
/// the set turns away from its target, which is not where it turns away from the
/// other).
fn joined_either_way(
    robot: &Robot,
    goal: &Goal,
    a: &[f64],
    b: &[f64],
    opts: &SearchOptions,
    s: &mut SearchScratch,
) -> bool {
    trace::connected(robot, goal, a, b, &opts.trace, &mut s.trace)
        || trace::connected(robot, goal, b, a, &opts.trace, &mut s.trace)
}

/// The random walk of `opts.sample` (with its seed replaced by `seed`) from q.
fn walk(
    robot: &Robot,
    goal: &Goal,
    q: &[f64],
    seed: u64,
    opts: &SearchOptions,
    s: &mut SearchScratch,
) -> Vec<TracePoint> {
    let o = SampleOptions {
        seed,
        ..opts.sample.clone()
    };
    sample(robot, goal, q, &o, &opts.trace, &mut s.trace)
}

/// r > 1: the components (ascending indices) that q lies on, each with whether one of
/// its samples is within `opts.trace.same_component` of q: those with such a sample, and
/// those whose sample nearest to q is joined to it on the set ([`joined_either_way`]).
/// A walk's first sample is its component's representative.
fn sampled_components_of(
    robot: &Robot,
    goal: &Goal,
    q: &[f64],
    walks: &[Vec<TracePoint>],
    joined: &[Vec<TracePoint>],
    opts: &SearchOptions,
    s: &mut SearchScratch,
) -> Vec<(usize, bool)> {
    (0..walks.len())
        .filter_map(|i| {
            let (d, nearest) = walks[i]
                .iter()
                .chain(&joined[i])
                .map(|p| (joint_distance(robot, &p.q, q), p.q.as_slice()))
                .min_by(|a, b| a.0.total_cmp(&b.0))
                .expect("a walk has its first sample");
            let near = d <= opts.trace.same_component;
            (near || joined_either_way(robot, goal, nearest, q, opts, s)).then_some((i, near))
        })
        .collect()
}

/// r > 1: component j (> i) becomes part of component i: its walk and samples become
/// i's samples, its starts i's.
fn merge(
    i: usize,
    j: usize,
    solutions: &mut Vec<IkSolution>,
    walks: &mut Vec<Vec<TracePoint>>,
    joined: &mut Vec<Vec<TracePoint>>,
    hits: &mut Vec<usize>,
) {
    debug_assert!(i < j);
    solutions.remove(j);
    let walk = walks.remove(j);
    let more = joined.remove(j);
    joined[i].extend(walk.into_iter().chain(more));
    hits[i] += hits.remove(j);
}

/// r > 1: merges every two components whose nearest samples are joined on the set
/// ([`joined_either_way`]): starts that landed on one component far apart leave it as
/// two until a start lands between them, which may never come. Pairs are tried in order
/// (i < j), and a merged component's samples join the earlier one's, as in [`search`].
#[allow(clippy::too_many_arguments)]
fn merge_joined(
    robot: &Robot,
    goal: &Goal,
    solutions: &mut Vec<IkSolution>,
    walks: &mut Vec<Vec<TracePoint>>,
    joined: &mut Vec<Vec<TracePoint>>,
    hits: &mut Vec<usize>,
    opts: &SearchOptions,
    s: &mut SearchScratch,
) {
    let mut i = 0;
    while i < solutions.len() {
        let mut j = i + 1;
        while j < solutions.len() {
            let (_, a, b) = thinned(&walks[i], &joined[i])
                .flat_map(|a| {
                    thinned(&walks[j], &joined[j])
                        .map(move |b| (joint_distance(robot, &a.q, &b.q), a, b))
                })
                .min_by(|x, y| x.0.total_cmp(&y.0))
                .expect("a component has samples");
            if joined_either_way(robot, goal, &a.q, &b.q, opts, s) {
                merge(i, j, solutions, walks, joined, hits);
                // i has more samples now: pairs (i, k < j) may join through them.
                j = i + 1;
            } else {
                j += 1;
            }
        }
        i += 1;
    }
}

/// At most [`MERGE_SAMPLES`] of a component's samples, evenly spread over its walk and
/// joined samples, for the pairwise search of [`merge_joined`].
fn thinned<'a>(
    walk: &'a [TracePoint],
    joined: &'a [TracePoint],
) -> impl Iterator<Item = &'a TracePoint> + Clone {
    let stride = (walk.len() + joined.len()).div_ceil(MERGE_SAMPLES).max(1);
    walk.iter().chain(joined).step_by(stride)
}

/// Samples per component that [`merge_joined`] compares.
const MERGE_SAMPLES: usize = 256;

/// Isolated solutions with their singularity measures.
fn isolated(robot: &Robot, goal: &Goal, sols: Vec<IkSolution>, s: &mut TaskScratch) -> SelfMotion {
    SelfMotion::Isolated(
        sols.into_iter()
            .map(|sol| {
                s.linearise(robot, goal, &sol.q);
                let (sigma_min, manipulability) = s.singular_measures();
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
