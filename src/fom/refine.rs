//! The refinement driver: a level at the coarsest lattice, then n -> 2n - 1 nodes per
//! axis (the coarse nodes kept, their verdicts inherited in uniform cells) while an error
//! estimate exceeds the tolerance and the next level fits the node budget; and what an
//! evaluation produced.

use super::evaluation::{Evaluation, next_fits};
use super::grid::Grid;
use super::level::{NodePostures, level};
use super::{EvalOptions, FomError, inherit};
use crate::collision::Scene;
use crate::model::Robot;

/// Evaluate `robot` in `scene`: at `opts.resolution` nodes per axis (raised to the next
/// 4k + 1, [`Grid::nested_resolution`]), then refined
/// (n -> 2n - 1) while an error estimate exceeds `opts.tolerance` and the next level
/// fits `opts.max_nodes`. `progress(done, total)` is called as lines of nodes finish
/// (from worker threads).
///
/// ```
/// use redarm::collision::Scene;
/// use redarm::fom::{EvalOptions, Tolerance, evaluate};
/// use redarm::model::{RobotBuilder, Space};
///
/// // A planar 2R of links 1.5 and 1 m without limits reaches the annulus 0.5 <= r <= 2.5.
/// let robot = RobotBuilder::planar(&[1.5, 1.0]).build()?;
/// let opts = EvalOptions {
///     resolution: 33,
///     tolerance: Some(Tolerance::Relative(0.001)),
///     ..EvalOptions::default()
/// };
/// let e = evaluate(&robot, &Scene::empty(Space::Planar), &opts, &|_, _| {})?;
/// let annulus = std::f64::consts::PI * (2.5f64.powi(2) - 0.5f64.powi(2));
/// assert!((e.figures.w0.value - annulus).abs() <= e.figures.w0.error.max(1e-3));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn evaluate(
    robot: &Robot,
    scene: &Scene,
    opts: &EvalOptions,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Evaluation, FomError> {
    if robot.redundancy() < 0 {
        return Err(FomError::TooFewJoints {
            task: robot.task_dim(),
            joints: robot.dof(),
        });
    }
    if !(opts.eps > 0.0) {
        return Err(FomError::Eps(opts.eps));
    }
    if let Some(&s) = opts.surfaces.iter().find(|&&s| !matches!(s, 1 | 2 | 4)) {
        return Err(FomError::SurfaceStride(s));
    }
    let go = || -> Result<Evaluation, FomError> {
        let mut n = Grid::nested_resolution(opts.resolution);
        let mut levels = Vec::new();
        let mut searches = 0;
        let mut coarse: Option<(Evaluation, NodePostures)> = None;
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
            .map_err(|e| FomError::Threads {
                threads: t,
                message: e.to_string(),
            })?
            .install(go),
        None => go(),
    }
}
