//! Stage 6: figures of merit of a design in a scene (SPEC "Figures of merit"), on a grid
//! over task-position space.
//!
//! Definitions as implemented (planar measures are areas in m^2, spatial ones volumes in
//! m^3; the tool orientation is the task's fixed one):
//! - The lattice ([`grid`]) has `resolution` nodes per axis, the two outer layers beyond
//!   reach. Each node is evaluated (`evaluate`): W0, some configuration within limits
//!   reaches it; W_free, some such configuration is collision-free with clearance above
//!   [`crate::collision::CONTACT_TOLERANCE`] (and the node is outside every obstacle); O,
//!   the node is inside an obstacle.
//! - Sub-cell boundaries (`edges`): on every lattice edge whose nodes disagree on a
//!   set, the crossing is found by bisection (the self-motion search, warm-started, where
//!   it decides; geometry alone where it does). Measures integrate the piecewise-linear
//!   boundary through the crossings (`march`: marching squares, Kuhn tetrahedra), so
//!   they are continuous in the design and their error falls as h^2 (in the plane,
//!   W0's chords also take the arcs over them, `march`, and W0's error is then its
//!   crossings' rounding). In the plane a
//!   band of W_free narrower than a cell (a tongue) is sought on edges whose nodes
//!   agree: inside a cell where W_free changes, across the excluded region, and along
//!   an obstacle's face beside a node inside it (a strip between the face and W0's
//!   inner hole or the excluded region); each stride of the error estimate sees the
//!   tongues along its edges.
//! - Self-motion curves are sampled every 0.3 rad or less; where no sample is free, the
//!   stretches between samples are searched for a narrow free window (`window`).
//!   Sampled self-motion sets (r > 1) with no free sample are climbed along, up the
//!   clearance, from their clearest samples (`climb`). A node passes on to its
//!   neighbours, as warm starts, each component's first free configuration.
//! - A node in W0 but not in W_free beside a free one is searched again from that
//!   neighbour's postures with more random starts, until no node turns free
//!   (`spread`). The share of the free band (free nodes beside such a node) that the
//!   first search had missed is the rate at which the spread, no weaker, is taken to
//!   miss too: each node turned free adds that share of a cell measure to the error of
//!   its sets (a whole one, when the search had not yet decided the node, was the
//!   rule before: it grew as h, not h^2, and dominated the estimate at fine levels).
//!   A node within reach found unreachable, more than half of whose face neighbours
//!   were found reachable, is searched again the same way from their postures
//!   (`spread::reach_spread`): a line that enters W0 from beyond reach gives its first
//!   node no warm start.
//! - `excluded` = |W0 \ (W_free U O)|, `occupied` = |W0 n O|. In each cell an
//!   obstacle's boundary crosses, the obstacle's volume is measured along lines across
//!   the cell, exactly along each (`hidden`), and replaces the marched part: the
//!   difference moves between `occupied` and the sets within W0 \ O (a box's corner is
//!   not cut along a diagonal, a board thinner than the node spacing is not missed).
//!   `excluded` is the rest of W0, W0 - W_free - occupied at each stride (the partition
//!   holds by construction; marched on its own nodes it misses slivers with no
//!   excluded node, such as where the stretched arm grazes an obstacle).
//! - Shadow of obstacle k: points within reach of joint 1's origin, outside the
//!   obstacle, whose segment to that origin meets it. Its measure comes from the
//!   geometry alone, by quadrature over the directions seen from that origin (`shadow`,
//!   with its own error estimate), so an obstacle thinner than a cell still casts its
//!   whole shadow; its nodes and crossings serve `reach_behind_area` = |W_free n
//!   shadow|; `reach_behind_depth` = the largest distance from such a point to the
//!   obstacle, refined around the lattice's deepest points by zooming windows
//!   (`depth`, which states its own error estimate).
//! - Interior of W_free: nodes in W_free whose face neighbours (4 in the plane, 6 in
//!   space) are all in W_free. `singular_interior(eps)` = the interior where the best
//!   sigma_min over the collision-free configurations found is below eps (is there a
//!   posture that escapes?); `singular_trap(eps)` = the interior where some component
//!   with a collision-free configuration stays below eps all along (can an arm in that
//!   posture get out without changing posture? the seed's section 2 question). For an
//!   arm without redundancy its bands are often thinner than a cell (where a posture
//!   folds into another, below eps within about (eps / c)^2 of the fold): each posture
//!   is followed along the edges between interior nodes outside the set, and the bands
//!   found there are added by line quadrature, at every stride of the error estimate
//!   (`dip`).
//! - Error estimates: each measure is also integrated from every other node (2h), on
//!   each of the 2^dims such sub-lattices (starting at node 0 or 1 on each axis; the
//!   two outer layers beyond reach make each cover W0 whole), and from every fourth
//!   (4h), from the same crossings. The estimate is 0.55 x max(mean over the 2h
//!   sub-lattices of |M_h - M_2h|, |M_2h - M_4h| / 4, the nested 2h one) plus the
//!   bisection's share. One 2h sub-lattice alone samples a corner of the set, or a
//!   narrow band of it, wherever that happens to fall between its nodes; the mean over
//!   all of them does not depend on that. Where the 2h and 4h levels have not resolved
//!   the set (M_4h off M_h by more than half of it) and the differences grow as the
//!   lattice refines, the last difference is taken to grow once more in the same ratio
//!   (at most four times): a small reach-behind region is still being found. Measured
//!   on 66 designs behind the shipped wall against a 0.1 % reference at 25 nodes, every
//!   area's estimate holds in at least 64 and its median true/estimate is at least
//!   0.30 (README). Each crossing is the middle of its
//!   last bracket, off the true one by an error spread evenly over +-b, where b is
//!   2^-(depth+1) of a cell edge (2^-(depth+7) for W0's crossings in the plane, and a
//!   set's that are W0's: `edges::REACH_HALVINGS`), and independent between crossings:
//!   the N crossings of a set that the search placed contribute 2 b sqrt(N / 3) cell
//!   measures, two standard deviations of the sum (the worst case, N b, overstates it
//!   by sqrt(N)). In the plane the lattice is symmetric about both axes through the
//!   base, so a set symmetric about them (an arm without joint limits) has its
//!   crossings in fours whose brackets mirror each other, with one rounding error: the
//!   sum is taken over N / 4 groups of four, 2 b sqrt(4 N / 3);
//!   those from the geometry alone are exact to 2^-40; in `excluded` (W0 - W_free -
//!   occupied) a crossing W0 shares with W_free or with the obstacles' part cancels
//!   with its twin. The hidden shift is redone on each 2h and the 4h sub-lattice, so
//!   each level is the same partition. On closed-form annuli the
//!   estimate holds in at least 95 % of cases with a median true/estimate above 0.3
//!   (tests/fom.rs). It does not cover a feature smaller than a cell (a board thinner
//!   than the node spacing) or a configuration the search failed to find.
//! - `tolerance`: refine n -> 2n - 1 nodes per axis (the coarse nodes are kept) until
//!   every estimate is within it or the next level would pass `max_nodes`. Depths are
//!   zoomed on a level whose areas are within it (or the last level): they never
//!   refine the lattice unless their windows stop short of the tolerance.

mod climb;
mod depth;
mod dip;
mod edges;
mod evaluate;
pub mod figure;
pub mod grid;
mod hidden;
mod inherit;
mod march;
pub mod requirement;
mod sets;
mod shadow;
mod spread;
pub mod tolerance;
mod window;

pub use evaluate::Cell;
pub use figure::{Figure, Quantity};
pub use grid::{Grid, available_memory};
pub use requirement::{Outcome, Requirement, RequirementError, Verdict};
pub use sets::Set;

use std::sync::atomic::{AtomicUsize, Ordering};

use rayon::prelude::*;
use serde::Serialize;

use crate::collision::Scene;
use crate::model::Robot;
use crate::model::joint_space::stream_seed;
use crate::selfmotion::SearchOptions;

/// Why an evaluation cannot run.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum FomError {
    #[error(
        "a grid of {cells} nodes needs about {bytes} bytes of results, more than the {limit} bytes allowed: lower --resolution (or raise --max-memory)"
    )]
    TooLarge {
        cells: u128,
        bytes: u128,
        limit: u64,
    },
    #[error("{0}")]
    Options(String),
}

/// Version of the figures an evaluation produces: raised by every change that moves a
/// figure or its error estimate, so that a study journal written by an earlier build is
/// refused instead of mixed with new rows (it is part of a study's fingerprint).
pub const FIGURES_VERSION: u32 = 15;

/// Default threshold of `singular_interior` on sigma_min (unit-free).
pub const DEFAULT_EPS: f64 = crate::kinematics::DEFAULT_SINGULAR_EPS;

/// Default nodes per axis of the coarsest level of a single evaluation (`eval`,
/// `check`, `compare`). In space 25, not 17: the error estimate compares the lattice
/// with its every-other and every-fourth nodes, and 5 nodes per axis (17's fourth) are
/// too few to say anything, so 17 nearly always refined to 33^3 (the Panda at the
/// shelf: 61 to 88 s), where 25 is within 2 % of W0 in about 17 s.
pub fn default_resolution(space: crate::model::Space) -> usize {
    match space {
        crate::model::Space::Planar => 33,
        crate::model::Space::Spatial => 25,
    }
}

/// Default tolerance of a single evaluation (`eval`, `check`, `compare`): 0.2 % of W0
/// for planar arms, 5 % for spatial ones (and of the reach, for depths).
pub fn default_tolerance(space: crate::model::Space) -> Tolerance {
    match space {
        crate::model::Space::Planar => Tolerance::Relative(0.002),
        crate::model::Space::Spatial => Tolerance::Relative(0.05),
    }
}

/// Default nodes per axis of each design of a study (many designs: coarser).
pub fn study_resolution(space: crate::model::Space) -> usize {
    match space {
        crate::model::Space::Planar => 25,
        crate::model::Space::Spatial => 13,
    }
}

/// Default tolerance of a study's designs: 2 % of W0 (and of the reach, for depths).
pub const STUDY_TOLERANCE: Tolerance = Tolerance::Relative(0.02);

/// Default cap on the nodes of the finest level.
pub const DEFAULT_MAX_NODES: usize = 300_000;

pub use tolerance::{Tolerance, ToleranceError, parse_tolerance};

/// Settings of an evaluation.
#[derive(Debug, Clone)]
pub struct EvalOptions {
    /// Nodes per axis of the coarsest level (raised to the next 4k + 1,
    /// [`Grid::nested_resolution`]).
    pub resolution: usize,
    /// Refine (n -> 2n - 1 nodes per axis) until every error estimate is within this;
    /// None: evaluate at `resolution` only.
    pub tolerance: Option<Tolerance>,
    /// Never refine beyond this many nodes.
    pub max_nodes: usize,
    /// Halvings of each edge bisection that needs the self-motion search (None: 8 in
    /// the plane, 5 in space).
    pub bisection: Option<usize>,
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
        search.ik.starts = 3;
        // Coarser curves than a single self-motion analysis: the best sigma_min over a
        // curve sampled every 0.3 rad is within a few per mille of the finely traced one.
        search.trace.max_step = 0.3;
        search.trace.step = 0.1;
        search.trace.tolerance = 1e-9;
        search.trace.same_component = 0.3;
        search.sample.samples = 60;
        // r > 1: each cell's search is a sampler of free configurations, and every
        // component it keeps apart is one more warm start for the next cell.
        search.keep_apart = true;
        Self {
            resolution: 33,
            tolerance: None,
            max_nodes: DEFAULT_MAX_NODES,
            bisection: None,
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
    /// |shadow| within reach (points within the reach of joint 1's origin, outside the
    /// obstacle, behind it as seen from there).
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
    pub singular_trap: Measure,
    pub eps: f64,
    pub obstacles: Vec<ObstacleFom>,
    pub dexterity: Dexterity,
    pub self_motion: SelfMotionSummary,
}

/// Everything an evaluation produced: the finest lattice, each node, the shadows and
/// the figures.
#[derive(Debug, Clone)]
pub struct Evaluation {
    pub grid: Grid,
    pub cells: Vec<Cell>,
    /// `shadow[k][i]`: node i is in obstacle k's shadow (within reach).
    pub shadow: Vec<Vec<bool>>,
    /// Interior nodes of W_free.
    pub interior: Vec<bool>,
    /// Nodes at an end of an edge crossed by a singular band thinner than a cell
    /// (`dip`): a finer level searches the cells around them.
    pub dipped: Vec<bool>,
    pub figures: Figures,
    /// Nodes per axis of each level evaluated, coarsest first (the last is `grid`'s).
    pub levels: Vec<usize>,
    /// Self-motion searches run, at nodes and on edges, over all levels.
    pub searches: usize,
    /// Whether every error estimate met the tolerance (true without one).
    pub converged: bool,
}

/// Evaluate `robot` in `scene`: at `opts.resolution` nodes per axis (raised to the next
/// 4k + 1, [`Grid::nested_resolution`]), then refined
/// (n -> 2n - 1) while an error estimate exceeds `opts.tolerance` and the next level
/// fits `opts.max_nodes`. `progress(done, total)` is called as lines of nodes finish
/// (from worker threads).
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
    let go = || -> Result<Evaluation, FomError> {
        let mut n = Grid::nested_resolution(opts.resolution);
        let mut levels = Vec::new();
        let mut searches = 0;
        let mut coarse: Option<(Evaluation, Postures)> = None;
        loop {
            levels.push(n);
            let prior = coarse.as_ref().map(|(e, postures)| inherit::Coarse {
                grid: &e.grid,
                cells: &e.cells,
                shadow: &e.shadow,
                postures,
                dipped: &e.dipped,
                eps: opts.eps,
            });
            let (mut e, postures) = level(robot, scene, opts, n, prior.as_ref(), progress)?;
            searches += e.searches;
            let within = opts
                .tolerance
                .is_none_or(|t| e.figures.within(t, robot.chain.reach().unwrap_or(0.0)));
            let fits = next_fits(robot.space, n, opts.max_nodes);
            if within || !fits {
                e.levels = levels;
                e.searches = searches;
                e.converged = within;
                return Ok(e);
            }
            coarse = Some((e, postures));
            n = 2 * n - 1;
        }
    };
    match opts.threads {
        Some(t) => rayon::ThreadPoolBuilder::new()
            .num_threads(t.max(1))
            .build()
            .map_err(|e| FomError::Options(format!("cannot start {t} threads: {e}")))?
            .install(go),
        None => go(),
    }
}

/// Whether the level after one of `n` nodes per axis (2n - 1) fits `max_nodes`.
fn next_fits(space: crate::model::Space, n: usize, max_nodes: usize) -> bool {
    let dims = match space {
        crate::model::Space::Planar => 2,
        crate::model::Space::Spatial => 3,
    };
    ((2 * n - 1) as u128).pow(dims) <= max_nodes as u128
}

/// The postures found at each node of a level (empty where none was searched).
type Postures = Vec<Vec<Vec<f64>>>;

/// One level: every node (those in uniform cells of the `coarse` level take its
/// verdicts, `inherit`), then the crossings on every edge where a set changes. Also
/// returns the postures found at each node.
fn level(
    robot: &Robot,
    scene: &Scene,
    opts: &EvalOptions,
    resolution: usize,
    coarse: Option<&inherit::Coarse>,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<(Evaluation, Postures), FomError> {
    let grid = Grid::new(robot, resolution, scene.len(), opts.memory_limit)?;
    let lines = grid.lines();
    let done = AtomicUsize::new(0);
    let make_eval = || evaluate::PointEval::new(robot, scene, &opts.search, opts.eps);
    let base = robot.chain.base_point();
    let reach = robot.chain.reach().unwrap_or(f64::INFINITY);
    let decided = |_: usize, x: &nalgebra::Vector3<f64>| -> Option<Cell> {
        coarse.and_then(|c| c.decide(scene, &base, reach, x))
    };
    let hint = |x: &nalgebra::Vector3<f64>| -> &[Vec<f64>] { coarse.map_or(&[], |c| c.seeds(x)) };
    let nodes: Vec<(Cell, Vec<Vec<f64>>, bool)> = (0..lines)
        .into_par_iter()
        .map_init(make_eval, |ev, l| {
            let out = evaluate::line(ev, &grid, l, opts.seed, &decided, &hint);
            progress(done.fetch_add(1, Ordering::Relaxed) + 1, lines);
            out
        })
        .flatten_iter()
        .collect();
    let searched_node: Vec<bool> = nodes.iter().map(|n| n.2).collect();
    let (mut cells, mut postures): (Vec<Cell>, Vec<Vec<Vec<f64>>>) =
        nodes.into_iter().map(|(c, p, _)| (c, p)).unzip();
    let mut search = opts.search.clone();
    search.ik.starts *= spread::STARTS_FACTOR;
    let thorough = || evaluate::PointEval::new(robot, scene, &search, opts.eps);
    let (reach_searches, _) = spread::reach_spread(
        &grid,
        &mut cells,
        &mut postures,
        &searched_node,
        &base,
        reach,
        &thorough,
        stream_seed(opts.seed, u64::MAX / 3),
    );
    let (spread_searches, turned) = if scene.is_empty() {
        (0, Vec::new())
    } else {
        spread::spread(
            &grid,
            &mut cells,
            &mut postures,
            &searched_node,
            &thorough,
            stream_seed(opts.seed, u64::MAX / 2),
        )
    };
    let searched = searched_node.iter().filter(|&&s| s).count() + reach_searches + spread_searches;
    let shadow: Vec<Vec<bool>> = (0..scene.len())
        .map(|k| {
            (0..grid.len())
                .into_par_iter()
                .map(|i| edges::shadow_at(scene, &base, reach, k, &grid.centre(i)))
                .collect()
        })
        .collect();
    let interior: Vec<bool> = (0..grid.len())
        .map(|i| cells[i].free && grid.neighbours(i).all(|j| j.is_some_and(|j| cells[j].free)))
        .collect();
    let sets = Set::all(scene.len());
    let mut lat = edges::Lattice {
        grid: &grid,
        scene,
        cells: &cells,
        postures: &postures,
        interior: &interior,
        searched: &searched_node,
        shadow: &shadow,
        sets: &sets,
        member: &[],
        eps: opts.eps,
        base,
        reach,
    };
    let member: Vec<Vec<bool>> = sets
        .iter()
        .map(|&set| {
            (0..grid.len())
                .map(|i| set.holds(&lat.bits(i, set)))
                .collect()
        })
        .collect();
    lat.member = &member;
    // Each halving is a search. In space a crossing to 1/64 of a cell edge puts the
    // bisection's share (module docs) at a few cells' volume, a small part of the
    // tolerance, while each further halving would add a search on every boundary edge.
    let depth = opts.bisection.unwrap_or(match robot.space {
        crate::model::Space::Planar => 8,
        crate::model::Space::Spatial => 5,
    });
    let (crossings, tongues, edge_searches) = edges::crossings(&lat, &make_eval, depth, opts.seed);
    let trap = sets.iter().position(|&x| x == Set::Trap).unwrap();
    let mut dips = dip::measure(robot, &lat, &lat.member[trap]);
    // A finer level searches the cells beside a tongue: their corners agree, but the
    // set crosses the edge between them.
    let n_off = edges::offsets(&grid).len();
    for &key in tongues.iter().flat_map(|t| t.keys()) {
        let (a, o) = (key / n_off, edges::offsets(&grid)[key % n_off]);
        dips.touched[a] = true;
        if let Some(b) = edges::step(&grid, a, o, 1) {
            dips.touched[b] = true;
        }
    }
    // Nodes the first search missed and the spread found, per set they are now in, for
    // the sets a free verdict moves; and the share of the free band (free nodes beside
    // a reachable node that is neither free nor inside an obstacle, the nodes the
    // spread searched from) that the first search had missed. The spread, from the
    // neighbours' free postures and with more starts, misses no more often than the
    // first search: that share of the nodes it found is taken to remain.
    let band = (0..grid.len())
        .filter(|&i| {
            cells[i].free
                && grid.neighbours(i).flatten().any(|j| {
                    let c = &cells[j];
                    c.reachable && !c.free && !c.occupied
                })
        })
        .count();
    let miss_rate = if turned.is_empty() {
        0.0
    } else {
        (turned.len() as f64 / band.max(1) as f64).min(1.0)
    };
    let missed: Vec<f64> = sets
        .iter()
        .enumerate()
        .map(|(s, set)| {
            let moved = |&&i: &&usize| set.follows_free() && lat.member[s][i];
            turned.iter().filter(moved).count() as f64 * miss_rate
        })
        .collect();
    let mut figures = figures(&lat, &crossings, &tongues, depth, &dips.measure, &missed);
    let mut searches = searched + edge_searches;
    // Depths are refined where they are attained (`depth`), on the level that will be
    // reported: not on one that an area's error refines anyway.
    let target = opts
        .tolerance
        .map(|t| t.length(robot.chain.reach().unwrap_or(0.0)));
    let refined_anyway = opts.tolerance.is_some_and(|t| {
        !figures.areas_within(t) && next_fits(robot.space, resolution, opts.max_nodes)
    });
    if !refined_anyway {
        for (k, o) in figures.obstacles.iter_mut().enumerate() {
            let s = sets.iter().position(|&x| x == Set::Behind(k)).unwrap();
            let field = march::Field {
                grid: &grid,
                member: &lat.member[s],
                crossings: &crossings[s],
                tongues: Some(&tongues[s]),
                arcs: march::Arcs::None,
            };
            let seed = stream_seed(opts.seed, u64::MAX - k as u64);
            if let Some(d) = depth::refine(&lat, &field, k, &make_eval, depth, seed, target) {
                o.reach_behind_depth = Measure {
                    value: d.value,
                    error: d.error,
                };
                o.reach_behind_area.error += d.area_error;
                searches += d.searches;
            }
        }
    }
    let e = Evaluation {
        grid,
        cells,
        shadow,
        interior,
        dipped: dips.touched,
        figures,
        levels: vec![resolution],
        searches,
        converged: true,
    };
    Ok((e, postures))
}

impl Evaluation {
    /// The node behind obstacle k (in its shadow and in W_free) farthest from it, with
    /// that distance (m): near where `reach_behind_depth` is attained.
    pub fn deepest_behind(&self, scene: &Scene, k: usize) -> Option<(usize, f64)> {
        (0..self.grid.len())
            .filter(|&i| self.shadow[k][i] && self.cells[i].free)
            .map(|i| (i, scene.point_distance(k, &self.grid.centre(i))))
            .max_by(|a, b| a.1.total_cmp(&b.1))
    }

    /// The postures a map draws: the arm at home, and (planar arms) at the deepest
    /// reach-behind point of each obstacle in its clearest collision-free configuration,
    /// found by the search of `opts`.
    pub fn drawn_postures(
        &self,
        robot: &Robot,
        scene: &Scene,
        opts: &EvalOptions,
    ) -> Vec<Vec<f64>> {
        let mut arms = vec![robot.home.clone()];
        if self.grid.space == crate::model::Space::Planar {
            arms.extend((0..scene.len()).filter_map(|k| {
                self.deepest_behind(scene, k)
                    .and_then(|(i, _)| self.clearest_posture(robot, scene, opts, i))
            }));
        }
        arms
    }

    /// The clearest collision-free configuration found at node `i` (None when none is
    /// free): what a map draws there.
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
                (c, p)
            })
            .filter(|(c, _)| c.is_free())
            .max_by(|a, b| a.0.value.total_cmp(&b.0.value))
            .map(|(_, p)| p.q.clone())
    }
}

/// An error estimate is this times the level difference of [`Levels::difference`]
/// (module docs). Where the boundary is smooth (error O(h^2)) the fine level's error is
/// a third of the first difference: 0.55 leaves a margin for corners and sub-cell
/// features. Calibrated on closed-form annuli (tests/fom.rs) and on 66 designs of the
/// shipped study against a 0.1 % reference (README, "Held rates"); 0.6 with one 2h
/// sub-lattice before FIGURES_VERSION 11.
const ERROR_FACTOR: f64 = 0.55;

/// A measure at the three levels of its error estimate (m^2 or m^3).
struct Levels {
    /// On the lattice.
    fine: f64,
    /// On each sub-lattice of every other node (`march::Field::measure_from`); the
    /// first is the one nested in `quarter`'s.
    halves: Vec<f64>,
    /// On the sub-lattice of every fourth node.
    quarter: f64,
}

impl Levels {
    /// The level difference the error estimate scales (module docs): the mean, over the
    /// sub-lattices of every other node, of their difference from the lattice, or a
    /// quarter of the nested pair's difference where that is larger (the coarse levels
    /// are not yet converging as h^2). Where the levels have not resolved the set (the
    /// coarsest is off the lattice's value by more than half of it) and the differences
    /// grow as the lattice refines, the last difference is taken to grow once more in
    /// the same ratio, at most four times.
    fn difference(&self) -> f64 {
        let k = self.halves.len() as f64;
        let mean = self.halves.iter().sum::<f64>() / k;
        let spread = self
            .halves
            .iter()
            .map(|h| (self.fine - h).abs())
            .sum::<f64>()
            / k;
        let mut d = spread.max(0.25 * (self.halves[0] - self.quarter).abs());
        let (d1, d2) = ((self.fine - mean).abs(), (mean - self.quarter).abs());
        if d1 > d2 && (self.fine - self.quarter).abs() > 0.5 * self.fine.abs() {
            let growth = if d2 > 0.0 { (d1 / d2).min(4.0) } else { 4.0 };
            d = d.max(growth * d1);
        }
        d
    }
}

impl Figures {
    /// Whether every error estimate is within `tol` (see [`Tolerance`]).
    pub fn within(&self, tol: Tolerance, reach: f64) -> bool {
        let length = tol.length(reach);
        self.areas_within(tol)
            && self
                .obstacles
                .iter()
                .all(|o| o.reach_behind_depth.error <= length)
    }

    /// Whether every area's (volume's) error estimate is within `tol`, depths aside.
    pub fn areas_within(&self, tol: Tolerance) -> bool {
        let area = match tol {
            Tolerance::Absolute(t) => t,
            Tolerance::Relative(r) => r * self.w0.value,
        };
        let mut measures = vec![
            &self.w0,
            &self.w_free,
            &self.excluded,
            &self.occupied,
            &self.singular_interior,
            &self.singular_trap,
        ];
        for o in &self.obstacles {
            measures.push(&o.shadow);
            measures.push(&o.reach_behind_area);
        }
        measures.iter().all(|m| m.error <= area)
    }
}

/// The figures of a level; `dips`: the thin singular bands' measure at strides 1, 2
/// and 4 (`dip`), part of `singular_trap`; `missed[s]`: the nodes of set s that both
/// searches are taken to have missed (`spread`).
fn figures(
    lat: &edges::Lattice,
    crossings: &[edges::Crossings],
    tongues: &[edges::Tongues],
    depth: usize,
    dips: &[f64; 3],
    missed: &[f64],
) -> Figures {
    let grid = lat.grid;
    let index = |set: Set| lat.sets.iter().position(|&x| x == set).unwrap();
    let w0 = index(Set::W0);
    let field = |s: usize| march::Field {
        grid,
        member: &lat.member[s],
        crossings: &crossings[s],
        tongues: Some(&tongues[s]),
        // W0's boundary is arcs (of circles about the joints, for a planar arm): W0
        // takes the arc over every chord, a set that shares W0's boundary over the
        // chords it shares (`march::Arcs`).
        arcs: if s == w0 {
            march::Arcs::All
        } else if lat.sets[s].shares_reach() {
            march::Arcs::Shared(&lat.member[w0], &crossings[w0])
        } else {
            march::Arcs::None
        },
    };
    // Each crossing is known to within half a bracket of a cell edge: b.
    let resolution = 0.5f64.powi(depth as i32 + 1);
    // Two standard deviations of the sum of N independent errors, each uniform on
    // +-b cell measures (module docs).
    // The planar lattice is symmetric about both axes through the base: a set symmetric
    // about them (an arm without joint limits) has its crossings in fours whose
    // brackets mirror each other, with one rounding error, so the sum is taken over N
    // / 4 independent groups of four (module docs).
    let orbit = if grid.dims() == 2 { 4.0 } else { 1.0 };
    // Across W0's boundary, `REACH_HALVINGS` more (`edges`): (shallow, deep) counts.
    let deep = resolution * 0.5f64.powi(edges::REACH_HALVINGS as i32);
    let bisection_share = |(n, m): (usize, usize)| {
        2.0 * (orbit * (n as f64 * resolution * resolution + m as f64 * deep * deep) / 3.0).sqrt()
    };
    // Obstacle volume from the geometry in the cells an obstacle's boundary crosses
    // (`hidden`): the difference from the marched obstacle part moves between
    // `occupied` and the sets within W0 \ O, (value, error) in m^2 or m^3, on the
    // lattice and on its every-other and every-fourth-node sub-lattices (so that the
    // error estimate compares the same partition at each stride, not marching alone: a
    // board thinner than a cell lands on nodes at one stride and not at the next). The
    // error of the line quadrature and of the W0 part is the lattice's.
    let origins = 1usize << grid.dims();
    let hidden_fine = hidden::cells(lat, 1);
    let hidden_half: Vec<Vec<hidden::HiddenCell>> = (0..origins)
        .map(|o| hidden::cells_from(lat, 2, o))
        .collect();
    let hidden_quarter = hidden::cells(lat, 4);
    let hidden_shift = |set: Set, stride: usize, cells: &[hidden::HiddenCell]| -> (f64, f64) {
        if matches!(set, Set::W0 | Set::Shadow(_)) {
            return (0.0, 0.0);
        }
        let f = field(index(set));
        let w0 = field(index(Set::W0));
        let occupied = field(index(Set::Occupied));
        let v = grid.cell_measure() * (stride as f64).powi(grid.dims() as i32);
        cells.iter().fold((0.0, 0.0), |(value, error), c| {
            let reach = w0.cell_fraction(c.corner, stride);
            if reach <= 0.0 {
                return (value, error);
            }
            let marched = occupied.cell_fraction(c.corner, stride);
            // Where W0's boundary crosses the cell, the obstacle's part in W0 is taken
            // two ways (module `hidden`): their difference is part of the error.
            let spread = (c.in_w0 - c.fraction * reach).abs();
            let (moved, e) = ((c.in_w0 - marched) * v, (c.error * reach + spread) * v);
            if set == Set::Occupied {
                return (value + moved, error + e);
            }
            // The set's share of the cell's W0 part outside the marched obstacle.
            let rest = reach - marched;
            if rest <= 0.0 {
                return (value, error);
            }
            let share = (f.cell_fraction(c.corner, stride) / rest).min(1.0);
            (value - moved * share, error + e * share)
        })
    };
    // The crossings of set s that the self-motion search placed (`depth` halvings);
    // those of an obstacle face or a shadow ray are found from the geometry to 2^-40.
    // Occupied's only come from W0's boundary: on an obstacle face the geometry
    // (`hidden`) replaces the marched part.
    let n_off = edges::offsets(grid).len();
    let is_searched = |key: usize, set: Set| {
        let (a, o) = (key / n_off, edges::offsets(grid)[key % n_off]);
        edges::step(grid, a, o, 1).is_some_and(|b| match set {
            Set::Occupied => lat.cells[a].reachable != lat.cells[b].reachable,
            _ => lat.bits(a, set).search_differs(&lat.bits(b, set)),
        })
    };
    let across_reach = |key: usize| {
        if grid.dims() != 2 {
            return false;
        }
        let (a, o) = (key / n_off, edges::offsets(grid)[key % n_off]);
        edges::step(grid, a, o, 1).is_some_and(|b| lat.cells[a].reachable != lat.cells[b].reachable)
    };
    let searched = |s: usize, set: Set| {
        let (mut shallow, mut deep) = (2 * tongues[s].len(), 0);
        for (&key, t) in crossings[s]
            .iter()
            .filter(|&(&key, _)| is_searched(key, set))
        {
            if across_reach(key) && crossings[w0].get(&key) == Some(t) {
                deep += 1;
            } else {
                shallow += 1;
            }
        }
        (shallow, deep)
    };
    // Searched crossings where W0's and `set`'s are the same point (no point of the
    // bisection fell between the two sets' boundaries): their errors cancel in excluded.
    let shared = |set: Set| {
        let (w0, other) = (index(Set::W0), index(set));
        crossings[w0]
            .iter()
            .filter(|&(&key, t)| {
                crossings[other].get(&key) == Some(t)
                    && is_searched(key, Set::W0)
                    && is_searched(key, set)
            })
            .count()
    };
    // A tongue's extent across its edge is not measured: on each side of the edge whose
    // cell has no tongue on the parallel edge across it (which the marching would join
    // it to), a quarter of a cell that way times its measured width along the edge is
    // the error taken for it (cell measures; tongues are planar).
    let tongue_share = |s: usize| {
        let has = |i: Option<usize>, oi: usize| {
            i.is_some_and(|i| tongues[s].contains_key(&(i * n_off + oi)))
        };
        tongues[s]
            .iter()
            .map(|(&key, &(t1, t2))| {
                let (i, oi) = (key / n_off, key % n_off);
                let c = grid.coords(i);
                let axis = 1 - oi;
                let up = edges::step(grid, i, edges::offsets(grid)[axis], 1);
                let down = (c[axis] > 0).then(|| {
                    let mut d = c;
                    d[axis] -= 1;
                    grid.index(d[0], d[1], 0)
                });
                let open = [up, down].iter().filter(|&&j| !has(j, oi)).count();
                0.25 * open as f64 * (t2 - t1)
            })
            .sum::<f64>()
    };
    // A set's measure at strides 1, 2 (on each sub-lattice of every other node) and 4
    // (with the obstacle part from the geometry), its errors that no level difference
    // shows (the geometry's shift, then tongues and search misses), its crossings placed
    // by the search, and the size of the terms summed (for the rounding floor).
    let levels = |set: Set| -> (Levels, [f64; 2], (usize, usize), f64) {
        let s = index(set);
        let f = field(s);
        let (shift, shift_error) = hidden_shift(set, 1, &hidden_fine);
        let marched = f.measure(1);
        let half = |o: usize| f.measure_from(2, o) + hidden_shift(set, 2, &hidden_half[o]).0;
        let mut m = Levels {
            fine: marched + shift,
            // The thin singular bands (`dip`) are measured along the nested sub-lattice's
            // edges only.
            halves: if set == Set::Trap {
                vec![half(0)]
            } else {
                (0..origins).map(half).collect()
            },
            quarter: f.measure(4) + hidden_shift(set, 4, &hidden_quarter).0,
        };
        if set == Set::Trap {
            m.fine += dips[0];
            m.halves[0] += dips[1];
            m.quarter += dips[2];
        }
        // Where the first search missed nodes of the set, the second (`spread`) need not
        // have found them all: those taken to remain, a cell measure each. A search miss
        // is the same at every stride, so no level difference shows it.
        let misses = missed[s];
        (
            m,
            [
                shift_error,
                (tongue_share(s) + misses) * grid.cell_measure(),
            ],
            searched(s, set),
            marched.abs() + shift.abs(),
        )
    };
    let measure = |set: Set| {
        let (m, shift_error, n, terms) = if set == Set::Excluded {
            // The rest of W0 once W_free and the obstacles are taken out, cell by cell:
            // the partition holds by construction. Marched on its own nodes, the set
            // would miss a sliver between W_free's boundary and W0's (the stretched arm
            // grazing an obstacle) or at a junction of three sets, where no node is
            // excluded.
            let parts = [Set::W0, Set::Free, Set::Occupied].map(levels);
            let [w0, free, occupied] = &parts;
            let rest = |a: f64, b: f64, c: f64| a - b - c;
            // The geometry's shift moves a cell's obstacle part between `occupied` and
            // the rest of its W0 part, W_free taking its share: the same error enters
            // both with opposite signs, and excluded keeps only the rest's share of it
            // (occupied's error less W_free's, `hidden_shift`). Tongues and misses move
            // between W_free and excluded.
            (
                Levels {
                    fine: rest(w0.0.fine, free.0.fine, occupied.0.fine),
                    halves: (0..origins)
                        .map(|o| rest(w0.0.halves[o], free.0.halves[o], occupied.0.halves[o]))
                        .collect(),
                    quarter: rest(w0.0.quarter, free.0.quarter, occupied.0.quarter),
                },
                [
                    (occupied.1[0] - free.1[0]).max(0.0),
                    free.1[1] + occupied.1[1],
                ],
                // A crossing W0 shares with W_free or with the obstacles' part bounds
                // no excluded point: it is left out with its twin.
                (
                    parts.iter().map(|p| p.2.0).sum::<usize>(),
                    parts
                        .iter()
                        .map(|p| p.2.1)
                        .sum::<usize>()
                        .saturating_sub(2 * (shared(Set::Free) + shared(Set::Occupied))),
                ),
                parts.iter().map(|p| p.3).sum(),
            )
        } else {
            levels(set)
        };
        Measure {
            value: m.fine.max(0.0),
            error: ERROR_FACTOR * m.difference()
                + bisection_share(n) * grid.cell_measure()
                + shift_error[0]
                + shift_error[1]
                // A measure sums a term per cell, and the shift is a difference: their
                // rounding is far below 1e-12 of the terms, the floor of the estimate
                // (an exact measure's error is not 0; a zero measure's is).
                + 1e-12 * terms,
        }
    };
    let depth_of = |k: usize| {
        let s = index(Set::Behind(k));
        let f = field(s);
        let deepest = |stride: usize| {
            let nodes = (0..grid.len())
                .filter(|&i| lat.member[s][i] && grid.coords(i).iter().all(|c| c % stride == 0));
            nodes
                .map(|i| grid.centre(i))
                .chain(f.boundary_points(stride))
                .map(|x| lat.scene.point_distance(k, &x))
                .fold(0.0f64, f64::max)
        };
        // The deepest point is often a corner of the set, where the boundary points
        // approach it as h (not h^2): the full difference between levels.
        let (fine, coarse, coarsest) = (deepest(1), deepest(2), deepest(4));
        Measure {
            value: fine,
            error: if fine > 0.0 || coarse > 0.0 {
                (fine - coarse).abs().max(0.5 * (coarse - coarsest).abs()) + grid.cell * resolution
            } else {
                0.0
            },
        }
    };
    let obstacles = lat
        .scene
        .obstacles()
        .iter()
        .enumerate()
        .map(|(k, o)| ObstacleFom {
            name: o.name.clone(),
            // From the geometry, by quadrature (`shadow`); from the lattice only when
            // the reach is not finite.
            shadow: shadow::measure(lat.scene, k, &lat.base, lat.reach, grid.dims())
                .unwrap_or_else(|| measure(Set::Shadow(k))),
            reach_behind_area: measure(Set::Behind(k)),
            reach_behind_depth: depth_of(k),
        })
        .collect();
    let cells = lat.cells;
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
        w0: measure(Set::W0),
        w_free: measure(Set::Free),
        excluded: measure(Set::Excluded),
        occupied: measure(Set::Occupied),
        singular_interior: measure(Set::Singular),
        singular_trap: measure(Set::Trap),
        eps: lat.eps,
        obstacles,
        dexterity,
        self_motion: SelfMotionSummary {
            components_histogram: histogram,
            mean_free_fraction,
        },
    }
}

#[cfg(test)]
mod tests {
    use super::Levels;

    fn levels(fine: f64, halves: &[f64], quarter: f64) -> f64 {
        Levels {
            fine,
            halves: halves.to_vec(),
            quarter,
        }
        .difference()
    }

    /// Converging as h^2: the level difference; the nested pair's quarter where the
    /// coarse levels converge more slowly.
    #[test]
    fn a_converging_measure_takes_its_level_difference() {
        assert!((levels(1.0, &[1.03; 4], 1.12) - 0.03).abs() < 1e-12);
        assert!((levels(1.0, &[1.03; 4], 1.43) - 0.1).abs() < 1e-12);
    }

    /// The sub-lattices' differences from the lattice are averaged in magnitude: ones
    /// that straddle the lattice's value do not cancel.
    #[test]
    fn sub_lattices_on_both_sides_of_the_lattice_do_not_cancel() {
        let d = levels(1.0, &[1.05, 0.95, 1.02, 0.98], 1.05);
        assert!((d - 0.035).abs() < 1e-12, "{d}");
    }

    /// A small set the coarse levels have not resolved, and whose differences grow as
    /// the lattice refines: the last difference grown once more, at most four times.
    #[test]
    fn an_unresolved_growing_set_takes_the_next_difference() {
        // d1 = 0.075, d2 = 0.015: growth 5, capped at 4.
        assert!((levels(0.09, &[0.015; 4], 0.0) - 0.3).abs() < 1e-12);
        // d1 = 0.04, d2 = 0.02: growth 2.
        assert!((levels(0.1, &[0.06; 4], 0.04) - 0.08).abs() < 1e-12);
        // Nothing at the coarse levels: the cap.
        assert!((levels(0.01, &[0.0; 4], 0.0) - 0.04).abs() < 1e-12);
        // Resolved (the coarsest within half of the value): no growth.
        assert!((levels(1.0, &[0.99; 4], 0.985) - 0.01).abs() < 1e-12);
    }
}
