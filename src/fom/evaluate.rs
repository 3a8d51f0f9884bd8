//! Cell by cell: the self-motion set at each cell centre, tested against the scene.
//!
//! Lines of cells along x are independent jobs (run in parallel); within a line each
//! cell is seeded with the components found in the previous cell (warm start) plus the
//! home configuration and a few random starts whose seed is derived from the cell index.
//! A cell's result therefore depends only on its line, never on the thread that ran it
//! or the order lines finished in: results are identical for any thread count.

use nalgebra::Vector3;

use super::grid::Grid;
use crate::collision::{self, Scene};
use crate::model::Robot;
use crate::model::joint_space::stream_seed;
use crate::selfmotion::{self, SearchOptions, SearchScratch};
use crate::task::Goal;

/// What one cell's centre x is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cell {
    /// In W0: some configuration within limits reaches x (obstacles ignored).
    pub reachable: bool,
    /// In W_free: some reaching configuration is collision-free.
    pub free: bool,
    /// Inside an obstacle.
    pub occupied: bool,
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
        components: 0,
        free_fraction: 0.0,
        best_sigma_min: f64::NAN,
        best_manipulability: f64::NAN,
    };
}

/// Evaluate one line of cells (index `line` of [`Grid::lines`]).
pub(super) fn line(
    robot: &Robot,
    scene: &Scene,
    grid: &Grid,
    line: usize,
    search: &SearchOptions,
    seed: u64,
) -> Vec<Cell> {
    let n = grid.resolution;
    let base = robot.chain.base_point();
    let reach = robot.chain.reach().unwrap_or(f64::INFINITY);
    // One goal for the line: only its position changes from cell to cell.
    let mut goal = Goal::for_task(robot, Vector3::zeros(), None);
    let mut scratch = SearchScratch::new(robot, &goal);
    let mut warm: Vec<Vec<f64>> = Vec::new();
    let mut out = Vec::with_capacity(n);
    let mut opts = search.clone();
    for ix in 0..n {
        let i = line * n + ix;
        let x = grid.centre(i);
        let occupied = scene.contains_any(&x);
        if (x - base).norm() > reach * (1.0 + 1e-12) {
            warm.clear();
            out.push(Cell {
                occupied,
                ..Cell::OUTSIDE
            });
            continue;
        }
        goal.position = x;
        opts.ik.seed = stream_seed(seed, i as u64);
        let mut seeds: Vec<&[f64]> = warm.iter().map(|q| q.as_slice()).collect();
        seeds.push(&robot.home);
        let sm = selfmotion::find_components(robot, &goal, &seeds, &opts, &mut scratch);
        let (mut total, mut free) = (0usize, 0usize);
        let (mut best_s, mut best_m) = (f64::NAN, f64::NAN);
        for p in sm.points() {
            total += 1;
            let ok = scene.is_empty() || {
                let data = &mut scratch.trace.data;
                data.forward(&robot.chain, &p.q);
                collision::is_free(robot, scene, data)
            };
            if ok {
                free += 1;
                best_s = if best_s.is_nan() {
                    p.sigma_min
                } else {
                    best_s.max(p.sigma_min)
                };
                best_m = if best_m.is_nan() {
                    p.manipulability
                } else {
                    best_m.max(p.manipulability)
                };
            }
        }
        warm = sm
            .representatives()
            .into_iter()
            .map(|q| q.to_vec())
            .collect();
        out.push(Cell {
            reachable: !sm.is_empty(),
            free: free > 0,
            occupied,
            components: sm.components().min(u16::MAX as usize) as u16,
            free_fraction: if total > 0 {
                free as f32 / total as f32
            } else {
                0.0
            },
            best_sigma_min: best_s,
            best_manipulability: best_m,
        });
    }
    out
}
