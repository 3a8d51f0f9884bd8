//! What an evaluation produced: the finest lattice, its nodes' verdicts, the shadows,
//! the figures; and the postures a map draws from it.

use super::grid::Grid;
use super::{Cell, EvalOptions, Figures};
use crate::collision::Scene;
use crate::model::Robot;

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
    /// The boundary of every drawn set at each of `EvalOptions::surfaces`' strides
    /// (spatial designs; empty otherwise), in the order of the sets and strides.
    pub surfaces: Vec<super::Surface>,
    /// Planar designs: the sets a workspace map draws, as the finest lattice measures
    /// them (the shadows, `excluded`, W_free, the reach behind each obstacle and the
    /// singular interior, in that order); empty in space.
    pub regions: Vec<super::Region>,
}

/// Whether the level after one of `n` nodes per axis (2n - 1) fits `max_nodes`.
pub(super) fn next_fits(space: crate::model::Space, n: usize, max_nodes: usize) -> bool {
    let dims = match space {
        crate::model::Space::Planar => 2,
        crate::model::Space::Spatial => 3,
    };
    ((2 * n - 1) as u128).pow(dims) <= max_nodes as u128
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
