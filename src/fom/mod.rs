//! Stage 6: figures of merit of a design in a scene (SPEC "Figures of merit"), on a grid
//! over task-position space.
//!
//! Definitions as implemented (planar measures are areas in m^2, spatial ones volumes in
//! m^3; the tool orientation is the task's fixed one):
//! - A cell is in a set when its centre is ([`grid`]). W0: some configuration within
//!   limits reaches the centre; W_free: some such configuration is collision-free
//!   (clearance > margin for every link and obstacle); O: the centre is inside an
//!   obstacle.
//! - `excluded` = |W0 \ (W_free U O)|, `occupied` = |W0 n O|.
//! - Shadow of obstacle k: centres outside it whose segment to joint 1's origin meets it.
//!   `reach_behind_area` = |W_free n shadow|; `reach_behind_depth` = the largest distance
//!   from such a centre to the obstacle.
//! - Interior of W_free: cells in W_free whose face neighbours (4 in the plane, 6 in
//!   space) are all in W_free; cells on the grid's border are never interior.
//!   `singular_interior(eps)` = |interior cells whose best sigma_min < eps|, best over
//!   the collision-free configurations found.
//! - Error estimates: a set's measure is off by at most the cells its boundary passes
//!   through; we report half the number of cells on either side of the set's boundary
//!   (cells in the set with a face neighbour outside it, and vice versa) times the cell
//!   measure. Depths carry half a cell diagonal. These bound the discretisation error;
//!   they do not cover a configuration the search failed to find.

pub mod check;
mod evaluate;
pub mod grid;

pub use evaluate::Cell;
pub use grid::{Grid, available_memory};

use std::sync::atomic::{AtomicUsize, Ordering};

use rayon::prelude::*;
use serde::Serialize;

use crate::collision::Scene;
use crate::model::Robot;
use crate::selfmotion::SearchOptions;

/// Why an evaluation cannot run.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum FomError {
    #[error(
        "a grid of {cells} cells needs about {bytes} bytes of results, more than the {limit} bytes allowed: lower --resolution (or raise --max-memory)"
    )]
    TooLarge {
        cells: u128,
        bytes: u128,
        limit: u64,
    },
    #[error("{0}")]
    Options(String),
}

/// Default threshold of `singular_interior` on sigma_min (unit-free).
pub const DEFAULT_EPS: f64 = crate::kinematics::DEFAULT_SINGULAR_EPS;

/// Default cells per axis of a single evaluation (`eval`, `check`, `compare`).
pub fn default_resolution(space: crate::model::Space) -> usize {
    match space {
        crate::model::Space::Planar => 128,
        crate::model::Space::Spatial => 24,
    }
}

/// Default cells per axis of each design of a study (many designs: coarser).
pub fn study_resolution(space: crate::model::Space) -> usize {
    match space {
        crate::model::Space::Planar => 48,
        crate::model::Space::Spatial => 12,
    }
}

/// Settings of an evaluation.
#[derive(Debug, Clone)]
pub struct EvalOptions {
    /// Cells per axis.
    pub resolution: usize,
    /// Threshold of `singular_interior` on sigma_min (unit-free).
    pub eps: f64,
    /// Seed of the random IK starts (combined with each cell's index).
    pub seed: u64,
    /// The self-motion search at each cell; `search.ik.starts` random starts per cell.
    pub search: SearchOptions,
    /// Refuse grids whose results would need more bytes than this.
    pub memory_limit: u64,
    /// Worker threads (None: rayon's default, one per core).
    pub threads: Option<usize>,
}

impl Default for EvalOptions {
    fn default() -> Self {
        let mut search = SearchOptions::default();
        search.ik.starts = 4;
        // Coarser curves than a single self-motion analysis: the best sigma_min over a
        // curve sampled every 0.3 rad is within a few per mille of the finely traced one.
        search.trace.max_step = 0.3;
        search.trace.step = 0.1;
        search.trace.tolerance = 1e-9;
        search.trace.same_component = 0.3;
        search.sample.samples = 60;
        Self {
            resolution: 64,
            eps: DEFAULT_EPS,
            seed: 0,
            search,
            memory_limit: 4 << 30,
            threads: None,
        }
    }
}

/// A measure with its error estimate (same units).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Measure {
    pub value: f64,
    pub error: f64,
}

/// Distribution of a per-cell quantity.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Stats {
    pub cells: usize,
    pub min: f64,
    pub p10: f64,
    pub median: f64,
    pub p90: f64,
    pub max: f64,
    pub mean: f64,
}

impl Stats {
    fn of(mut v: Vec<f64>) -> Option<Stats> {
        if v.is_empty() {
            return None;
        }
        v.sort_by(f64::total_cmp);
        let q = |p: f64| v[((v.len() - 1) as f64 * p).round() as usize];
        Some(Stats {
            cells: v.len(),
            min: v[0],
            p10: q(0.1),
            median: q(0.5),
            p90: q(0.9),
            max: v[v.len() - 1],
            mean: v.iter().sum::<f64>() / v.len() as f64,
        })
    }
}

/// Figures of merit of one obstacle.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ObstacleFom {
    pub name: String,
    /// |shadow| (outside the obstacle, behind it as seen from joint 1).
    pub shadow: Measure,
    pub reach_behind_area: Measure,
    /// m; 0 when nothing behind the obstacle is reachable.
    pub reach_behind_depth: Measure,
}

/// Dexterity over W_free: the best sigma_min and manipulability per cell.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Dexterity {
    /// None (left out of JSON) when no cell is collision-free: there is nothing to rank.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sigma_min: Option<Stats>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub manipulability: Option<Stats>,
}

/// Self-motion over W0.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SelfMotionSummary {
    /// How many cells had k components, for k = 0, 1, 2, ...
    pub components_histogram: Vec<usize>,
    /// Mean over W0 cells of the collision-free fraction of the configurations found.
    pub mean_free_fraction: f64,
}

/// The figures of merit.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Figures {
    pub w0: Measure,
    pub w_free: Measure,
    pub excluded: Measure,
    pub occupied: Measure,
    pub singular_interior: Measure,
    pub eps: f64,
    pub obstacles: Vec<ObstacleFom>,
    pub dexterity: Dexterity,
    pub self_motion: SelfMotionSummary,
}

/// Everything an evaluation produced: the grid, each cell, the shadows and the figures.
#[derive(Debug, Clone)]
pub struct Evaluation {
    pub grid: Grid,
    pub cells: Vec<Cell>,
    /// `shadow[k][i]`: cell i is in obstacle k's shadow.
    pub shadow: Vec<Vec<bool>>,
    /// Interior cells of W_free.
    pub interior: Vec<bool>,
    pub figures: Figures,
}

/// Evaluate `robot` in `scene` on a grid. `progress(done, total)` is called as lines
/// finish (from worker threads).
pub fn evaluate(
    robot: &Robot,
    scene: &Scene,
    opts: &EvalOptions,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Evaluation, FomError> {
    if robot.redundancy() < 0 {
        return Err(FomError::Options(format!(
            "the task prescribes {} coordinates but the arm has only {} joints",
            robot.task_dim(),
            robot.dof()
        )));
    }
    if !(opts.eps > 0.0) {
        return Err(FomError::Options(format!(
            "eps must be > 0, got {}",
            opts.eps
        )));
    }
    let grid = Grid::new(robot, opts.resolution, scene.len(), opts.memory_limit)?;
    let lines = grid.lines();
    let done = AtomicUsize::new(0);
    let run = || -> Vec<Cell> {
        (0..lines)
            .into_par_iter()
            .flat_map_iter(|l| {
                let cells = evaluate::line(robot, scene, &grid, l, &opts.search, opts.seed);
                progress(done.fetch_add(1, Ordering::Relaxed) + 1, lines);
                cells
            })
            .collect()
    };
    let cells = match opts.threads {
        Some(t) => rayon::ThreadPoolBuilder::new()
            .num_threads(t.max(1))
            .build()
            .map_err(|e| FomError::Options(format!("cannot start {t} threads: {e}")))?
            .install(run),
        None => run(),
    };
    let base = robot.chain.base_point();
    let shadow: Vec<Vec<bool>> = (0..scene.len())
        .map(|k| {
            (0..grid.len())
                .into_par_iter()
                .map(|i| {
                    let x = grid.centre(i);
                    !scene.contains(k, &x) && scene.segment_meets(k, &base, &x)
                })
                .collect()
        })
        .collect();
    let interior: Vec<bool> = (0..grid.len())
        .map(|i| cells[i].free && grid.neighbours(i).all(|j| j.is_some_and(|j| cells[j].free)))
        .collect();
    let figures = figures(scene, &grid, &cells, &shadow, &interior, opts.eps);
    Ok(Evaluation {
        grid,
        cells,
        shadow,
        interior,
        figures,
    })
}

impl Evaluation {
    /// The cell behind obstacle k (in its shadow and in W_free) farthest from it, with
    /// that distance (m): where `reach_behind_depth` is attained.
    pub fn deepest_behind(&self, scene: &Scene, k: usize) -> Option<(usize, f64)> {
        deepest_behind(scene, &self.grid, &self.cells, &self.shadow, k)
    }

    /// The clearest collision-free configuration found at the centre of cell `i` (None
    /// when none is free): what a map draws there.
    pub fn clearest_posture(
        &self,
        robot: &Robot,
        scene: &Scene,
        opts: &EvalOptions,
        i: usize,
    ) -> Option<Vec<f64>> {
        let goal = crate::task::Goal::for_task(robot, self.grid.centre(i), None);
        let mut s = crate::selfmotion::SearchScratch::new(robot, &goal);
        let sm =
            crate::selfmotion::find_components(robot, &goal, &[&robot.home], &opts.search, &mut s);
        let mut data = crate::kinematics::Data::new(&robot.chain);
        sm.points()
            .map(|p| {
                data.forward(&robot.chain, &p.q);
                let c =
                    crate::collision::clearance(robot, scene, &data, robot.characteristic_length);
                (c.value, p)
            })
            .filter(|(c, _)| *c > 0.0)
            .max_by(|a, b| a.0.total_cmp(&b.0))
            .map(|(_, p)| p.q.clone())
    }
}

fn deepest_behind(
    scene: &Scene,
    grid: &Grid,
    cells: &[Cell],
    shadow: &[Vec<bool>],
    k: usize,
) -> Option<(usize, f64)> {
    (0..grid.len())
        .filter(|&i| shadow[k][i] && cells[i].free)
        .map(|i| (i, scene.point_distance(k, &grid.centre(i))))
        .max_by(|a, b| a.1.total_cmp(&b.1))
}

/// Measure of the cells where `f` holds, with the boundary error estimate.
fn measure(grid: &Grid, f: impl Fn(usize) -> bool) -> Measure {
    let mut count = 0usize;
    let mut boundary = 0usize;
    for i in 0..grid.len() {
        let inside = f(i);
        count += inside as usize;
        // Cells beyond the grid are outside every set.
        if grid.neighbours(i).any(|j| j.is_some_and(&f) != inside) {
            boundary += 1;
        }
    }
    let c = grid.cell_measure();
    Measure {
        value: count as f64 * c,
        error: 0.5 * boundary as f64 * c,
    }
}

fn figures(
    scene: &Scene,
    grid: &Grid,
    cells: &[Cell],
    shadow: &[Vec<bool>],
    interior: &[bool],
    eps: f64,
) -> Figures {
    let w0 = measure(grid, |i| cells[i].reachable);
    let w_free = measure(grid, |i| cells[i].free);
    let excluded = measure(grid, |i| {
        cells[i].reachable && !cells[i].free && !cells[i].occupied
    });
    let occupied = measure(grid, |i| cells[i].reachable && cells[i].occupied);
    let singular_interior = measure(grid, |i| interior[i] && !(cells[i].best_sigma_min >= eps));
    let half_diagonal = 0.5 * grid.cell * (grid.dims() as f64).sqrt();
    let obstacles = scene
        .obstacles()
        .iter()
        .enumerate()
        .map(|(k, o)| {
            let behind = |i: usize| shadow[k][i] && cells[i].free;
            let depth = deepest_behind(scene, grid, cells, shadow, k).map_or(0.0, |(_, d)| d);
            ObstacleFom {
                name: o.name.clone(),
                shadow: measure(grid, |i| shadow[k][i]),
                reach_behind_area: measure(grid, behind),
                reach_behind_depth: Measure {
                    value: depth,
                    error: if depth > 0.0 { half_diagonal } else { 0.0 },
                },
            }
        })
        .collect();
    let free: Vec<&Cell> = cells.iter().filter(|c| c.free).collect();
    let dexterity = Dexterity {
        sigma_min: Stats::of(free.iter().map(|c| c.best_sigma_min).collect()),
        manipulability: Stats::of(free.iter().map(|c| c.best_manipulability).collect()),
    };
    let reach: Vec<&Cell> = cells.iter().filter(|c| c.reachable).collect();
    let max_k = reach
        .iter()
        .map(|c| c.components as usize)
        .max()
        .unwrap_or(0);
    let mut histogram = vec![0usize; max_k + 1];
    for c in cells.iter().filter(|c| c.reachable || c.components > 0) {
        histogram[c.components as usize] += 1;
    }
    let mean_free_fraction = if reach.is_empty() {
        0.0
    } else {
        reach.iter().map(|c| c.free_fraction as f64).sum::<f64>() / reach.len() as f64
    };
    Figures {
        w0,
        w_free,
        excluded,
        occupied,
        singular_interior,
        eps,
        obstacles,
        dexterity,
        self_motion: SelfMotionSummary {
            components_histogram: histogram,
            mean_free_fraction,
        },
    }
}
