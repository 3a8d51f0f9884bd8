//! Point by point: the self-motion set at a task point, tested against the scene.
//!
//! [`point`] is the one evaluation every node of the lattice and every bisection point
//! on its edges goes through. [`line`] runs it along a line of nodes in x: each node is
//! seeded with the postures found at the previous node (warm start) plus the home
//! configuration and a few random starts whose seed is derived from the node index. A
//! node's result therefore depends only on its line, never on the thread that ran it or
//! the order lines finished in: results are identical for any thread count.

use nalgebra::Vector3;

use super::climb::{self, ClimbOptions};
use super::grid::{Grid, MAX_POSTURES};
use super::window::{self, WindowOptions};
use crate::collision::{self, Scene};
use crate::ik;
use crate::model::Robot;
use crate::model::joint_space::stream_seed;
use crate::selfmotion::{self, SearchOptions, SearchScratch, SelfMotion, TracePoint};
use crate::task::Goal;

/// What one task point x is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cell {
    /// In W0: some configuration within limits reaches x (obstacles ignored).
    pub reachable: bool,
    /// In W_free: some reaching configuration is collision-free, with a clearance above
    /// [`collision::CONTACT_TOLERANCE`]; never inside an obstacle.
    pub free: bool,
    /// Inside an obstacle.
    pub occupied: bool,
    /// Some self-motion component with a collision-free configuration has sigma_min
    /// below eps at every configuration found on it (`singular_trap`).
    pub trapped: bool,
    /// Self-motion components found (isolated solutions for r = 0).
    pub components: u16,
    /// Fraction of the configurations found that are collision-free.
    pub free_fraction: f32,
    /// max sigma_min over the collision-free configurations found (NaN if none).
    pub best_sigma_min: f64,
    /// max manipulability over the collision-free configurations found (NaN if none).
    pub best_manipulability: f64,
}

impl Cell {
    pub const OUTSIDE: Cell = Cell {
        reachable: false,
        free: false,
        occupied: false,
        trapped: false,
        components: 0,
        free_fraction: 0.0,
        best_sigma_min: f64::NAN,
        best_manipulability: f64::NAN,
    };

    /// In the singular set of `singular_interior(eps)`: free, and the best posture's
    /// sigma_min is below eps.
    pub fn singular(&self, eps: f64) -> bool {
        self.free && !(self.best_sigma_min >= eps)
    }
}

/// One reusable evaluator: the goal and the search scratch of a thread.
pub(super) struct PointEval<'a> {
    robot: &'a Robot,
    scene: &'a Scene,
    search: SearchOptions,
    eps: f64,
    goal: Goal,
    scratch: SearchScratch,
    base: Vector3<f64>,
    reach: f64,
    window: WindowOptions,
    climb: ClimbOptions,
}

impl<'a> PointEval<'a> {
    pub fn new(robot: &'a Robot, scene: &'a Scene, search: &SearchOptions, eps: f64) -> Self {
        // One goal for all points: only its position changes.
        let goal = Goal::for_task(robot, Vector3::zeros(), None);
        let scratch = SearchScratch::new(robot, &goal);
        Self {
            robot,
            scene,
            search: search.clone(),
            eps,
            goal,
            scratch,
            base: robot.chain.base_point(),
            reach: robot.chain.reach().unwrap_or(f64::INFINITY),
            window: WindowOptions::default(),
            climb: ClimbOptions::default(),
        }
    }

    /// Whether x is in W0, as [`PointEval::point`] finds it: at once where Newton from
    /// one of `warm` converges (the search starts from them first), else the search's
    /// verdict. For the last halvings of a W0 crossing, where nothing else is asked.
    pub fn reachable(&mut self, x: &Vector3<f64>, warm: &[&[f64]], seed: u64) -> bool {
        if (x - self.base).norm() > self.reach * (1.0 + 1e-12) {
            return false;
        }
        if self.solve_from_warm(x, warm, false).is_some() {
            return true;
        }
        let robot = self.robot;
        self.search.ik.seed = seed;
        let mut seeds: Vec<&[f64]> = warm.to_vec();
        seeds.push(&robot.home);
        !selfmotion::find_components(robot, &self.goal, &seeds, &self.search, &mut self.scratch)
            .is_empty()
    }

    /// A posture at x from Newton started at one of `warm` (the same solver and
    /// convergence test as [`PointEval::point`]), collision-free when `need_free`
    /// (the same clearance test, and a tool point outside every obstacle): a verified
    /// posture, so x is in W0, and in W_free when `need_free`, whatever a whole search
    /// would add. None says nothing (ask [`PointEval::point`]). For the halvings of a
    /// crossing on a spatial edge, where one solve settles the side it reaches, and
    /// the first step of [`PointEval::reachable`].
    pub fn solve_from_warm(
        &mut self,
        x: &Vector3<f64>,
        warm: &[&[f64]],
        need_free: bool,
    ) -> Option<Vec<f64>> {
        if (x - self.base).norm() > self.reach * (1.0 + 1e-12)
            || (need_free && self.scene.contains_any(x))
        {
            return None;
        }
        let (robot, scene) = (self.robot, self.scene);
        let checks = need_free && collision::checks_anything(robot, scene);
        self.goal.position = *x;
        for q in warm {
            let sol = ik::solve(robot, &self.goal, q, &self.search.ik, &mut self.scratch.ik);
            if !sol.converged() {
                continue;
            }
            let data = &mut self.scratch.trace.data;
            if !checks || {
                data.forward(&robot.chain, &sol.q);
                collision::is_free(robot, scene, data)
            } {
                return Some(sol.q);
            }
        }
        None
    }

    /// Evaluate x from the postures `warm` (plus home and random starts seeded by
    /// `seed`); the postures found (up to [`MAX_POSTURES`]) are appended to `found`.
    pub fn point(
        &mut self,
        x: &Vector3<f64>,
        warm: &[&[f64]],
        seed: u64,
        found: &mut Vec<Vec<f64>>,
    ) -> Cell {
        let occupied = self.scene.contains_any(x);
        if (x - self.base).norm() > self.reach * (1.0 + 1e-12) {
            return Cell {
                occupied,
                ..Cell::OUTSIDE
            };
        }
        let robot = self.robot;
        self.goal.position = *x;
        self.search.ik.seed = seed;
        let mut seeds: Vec<&[f64]> = warm.to_vec();
        seeds.push(&robot.home);
        let sm =
            selfmotion::find_components(robot, &self.goal, &seeds, &self.search, &mut self.scratch);
        let (mut total, mut free) = (0usize, 0usize);
        let (mut best_s, mut best_m) = (f64::NAN, f64::NAN);
        let data = &mut self.scratch.trace.data;
        let scene = self.scene;
        let checks = collision::checks_anything(robot, scene);
        // A tool point inside an obstacle is in contact whatever the posture.
        let mut is_free = |p: &TracePoint| {
            !occupied
                && (!checks || {
                    data.forward(&robot.chain, &p.q);
                    collision::is_free(robot, scene, data)
                })
        };
        let eps = self.eps;
        // Per component: whether some configuration found on it is free, and whether
        // one escapes (sigma_min >= eps); and its first free configuration, the warm
        // start this node passes on for that component.
        let mut verdicts: Vec<(bool, bool)> = Vec::new();
        let mut free_q: Vec<Option<Vec<f64>>> = Vec::new();
        let mut component = |points: &mut dyn Iterator<Item = &TracePoint>| {
            let (mut any_free, mut escapes) = (false, false);
            let mut first: Option<Vec<f64>> = None;
            for p in points {
                total += 1;
                escapes |= p.sigma_min >= eps;
                if is_free(p) {
                    if !any_free {
                        first = Some(p.q.clone());
                    }
                    any_free = true;
                    free += 1;
                    best_s = nan_max(best_s, p.sigma_min);
                    best_m = nan_max(best_m, p.manipulability);
                }
            }
            verdicts.push((any_free, escapes));
            free_q.push(first);
        };
        match &sm {
            SelfMotion::Isolated(p) => p.iter().for_each(|p| component(&mut std::iter::once(p))),
            SelfMotion::Curves(c) => c.iter().for_each(|c| component(&mut c.points.iter())),
            SelfMotion::Sampled { walks, joined, .. } => walks
                .iter()
                .zip(joined)
                .for_each(|(w, j)| component(&mut w.iter().chain(j))),
        }
        // Nothing free among the samples: look for a free window between a curve's
        // samples (`window`), or climb a sampled component's clearance from its
        // clearest samples (`climb`).
        if free == 0 && !occupied && checks {
            for (k, verdict) in verdicts.iter_mut().enumerate() {
                let s = &mut self.scratch.trace;
                let hit = match &sm {
                    SelfMotion::Isolated(_) => None,
                    SelfMotion::Curves(c) => {
                        let c = &c[k];
                        window::find_free(
                            robot,
                            scene,
                            &self.goal,
                            &c.points,
                            c.closed(),
                            &self.window,
                            s,
                        )
                    }
                    SelfMotion::Sampled { walks, joined, .. } => {
                        let samples: Vec<TracePoint> =
                            walks[k].iter().chain(&joined[k]).cloned().collect();
                        climb::climb_free(robot, scene, &self.goal, &samples, &self.climb, s)
                    }
                };
                if let Some(p) = hit {
                    total += 1;
                    free += 1;
                    best_s = nan_max(best_s, p.sigma_min);
                    best_m = nan_max(best_m, p.manipulability);
                    verdict.0 = true;
                    verdict.1 |= p.sigma_min >= eps;
                    free_q[k] = Some(p.q);
                    break;
                }
            }
        }
        let trapped = verdicts
            .iter()
            .any(|&(any_free, escapes)| any_free && !escapes);
        // Each component's first free configuration where it has one (so that a
        // neighbour searched from it starts free), else its representative.
        found.extend(
            sm.representatives()
                .into_iter()
                .enumerate()
                .take(MAX_POSTURES)
                .map(|(k, q)| match free_q.get_mut(k).and_then(Option::take) {
                    Some(f) => f,
                    None => q.to_vec(),
                }),
        );
        Cell {
            reachable: !sm.is_empty(),
            free: free > 0,
            occupied,
            trapped,
            components: sm.components().min(u16::MAX as usize) as u16,
            free_fraction: if total > 0 {
                free as f32 / total as f32
            } else {
                0.0
            },
            best_sigma_min: best_s,
            best_manipulability: best_m,
        }
    }
}

/// The larger of two values, NaN standing for none yet.
fn nan_max(best: f64, v: f64) -> f64 {
    if best.is_nan() { v } else { best.max(v) }
}

/// Evaluate one line of nodes (index `line` of [`Grid::lines`]): each node's result, the
/// postures found there, and whether it was searched. A node `decided` already (by the
/// coarser level, `inherit`) is taken as it is, with no postures; the others are seeded
/// with the postures of the last node searched on the line and with `hint`'s for their
/// position.
pub(super) fn line<'h>(
    eval: &mut PointEval,
    grid: &Grid,
    line: usize,
    seed: u64,
    decided: &(dyn Fn(usize, &Vector3<f64>) -> Option<Cell> + Sync),
    hint: &(dyn Fn(&Vector3<f64>) -> &'h [Vec<f64>] + Sync),
) -> Vec<(Cell, Vec<Vec<f64>>, bool)> {
    let n = grid.resolution;
    let mut out: Vec<(Cell, Vec<Vec<f64>>, bool)> = Vec::with_capacity(n);
    let mut last: Option<usize> = None;
    for ix in 0..n {
        let i = line * n + ix;
        let x = grid.centre(i);
        if let Some(cell) = decided(i, &x) {
            out.push((cell, Vec::new(), false));
            continue;
        }
        // Warm: the postures found at the last node searched, then the hint's.
        let seeds: Vec<&[f64]> = last
            .into_iter()
            .flat_map(|k| out[k].1.iter().map(|q| q.as_slice()))
            .chain(hint(&x).iter().map(|q| q.as_slice()))
            .collect();
        let mut found = Vec::new();
        let cell = eval.point(&x, &seeds, stream_seed(seed, i as u64), &mut found);
        last = Some(out.len());
        out.push((cell, found, true));
    }
    out
}
