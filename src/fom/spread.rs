//! Free postures carried across the lattice: a node found in W0 but not in W_free, beside
//! a node found free, is searched again from that neighbour's postures and with
//! [`STARTS_FACTOR`] times the random starts.
//!
//! The nodes of a line are searched in order, each warm-started from the last one
//! (`evaluate::line`), so a free posture travels along the first axis only; random
//! starts find the rest. Where the free configurations are a small part of the
//! self-motion (an arm bent round an obstacle's end), a few random starts can miss them
//! at a node whose neighbour on the next line found one. A free verdict is a
//! certificate (a collision-free configuration that reaches the node), so it is kept; a
//! search that finds none leaves the node as it was. The search is repeated from the
//! nodes that turned free, until none does. Each round reads only the previous round's
//! results, so the outcome does not depend on the thread count.
//!
//! Only nodes searched at this level take part: a node that took its verdict from a
//! uniform coarse cell (`inherit`) has no postures to pass on and none is asked for.
//!
//! W0 the same way ([`reach_spread`]): a node within reach found unreachable, more than
//! half of whose face neighbours were found reachable, is searched again from their
//! postures. A node whose line reaches it from beyond reach (the first node of a line
//! inside W0) has no warm start but home, and a few random starts can all fail there,
//! most often for joints whose limits span several turns: a hole of one node in W0.
//! Reaching the node is a certificate too; a node W0 does not contain stays as it was.

use nalgebra::Vector3;
use rayon::prelude::*;

use super::evaluate::{Cell, PointEval};
use super::grid::Grid;
use crate::model::joint_space::stream_seed;

/// The second search at a node beside a free one tries this many times the random
/// starts of the first: such nodes are few (W_free's boundary), and it is where a missed
/// free configuration moves the boundary.
pub const STARTS_FACTOR: usize = 4;

/// Search again, from their free neighbours' postures, the nodes `searched` at this
/// level that are reachable, not free and outside the obstacles; update `cells` and
/// `postures` where a free configuration is found. Returns the searches run and the
/// nodes that turned free, in index order.
pub(super) fn spread<'r>(
    grid: &Grid,
    cells: &mut [Cell],
    postures: &mut [Vec<Vec<f64>>],
    searched: &[bool],
    make_eval: &(dyn Fn() -> PointEval<'r> + Sync),
    seed: u64,
) -> (usize, Vec<usize>) {
    let n = grid.len();
    // Nodes whose free postures have not yet been offered to their neighbours.
    let mut fresh: Vec<bool> = (0..n)
        .map(|i| searched[i] && cells[i].free && !postures[i].is_empty())
        .collect();
    let mut searches = 0;
    let mut turned = Vec::new();
    for round in 0u64.. {
        let cells_now: &[Cell] = cells;
        let candidates: Vec<(usize, Vec<usize>)> = (0..n)
            .filter(|&i| {
                let c = &cells_now[i];
                searched[i] && c.reachable && !c.free && !c.occupied
            })
            .filter_map(|i| {
                let from: Vec<usize> = grid.neighbours(i).flatten().filter(|&j| fresh[j]).collect();
                (!from.is_empty()).then_some((i, from))
            })
            .collect();
        if candidates.is_empty() {
            break;
        }
        searches += candidates.len();
        let results = search_round(grid, &candidates, postures, make_eval, seed, round);
        keep(
            results,
            |c| c.free,
            cells,
            postures,
            &mut fresh,
            &mut turned,
        );
        if !fresh.iter().any(|&f| f) {
            break;
        }
    }
    turned.sort_unstable();
    (searches, turned)
}

/// Search again, from their reachable neighbours' postures, the nodes `searched` at this
/// level within `reach` of `base` that were found unreachable, where more than half of
/// their face neighbours were found reachable (3 of 4 in the plane, 4 of 6 in space: an
/// isolated miss, not the ring beyond W0's boundary, whose nodes cost every random start
/// each); update `cells` and `postures`
/// where one is reached. Repeated from the nodes that turned, for their neighbours, until
/// none does. Returns the searches run and the nodes that turned reachable, in index
/// order.
#[allow(clippy::too_many_arguments)]
pub(super) fn reach_spread<'r>(
    grid: &Grid,
    cells: &mut [Cell],
    postures: &mut [Vec<Vec<f64>>],
    searched: &[bool],
    base: &Vector3<f64>,
    reach: f64,
    make_eval: &(dyn Fn() -> PointEval<'r> + Sync),
    seed: u64,
) -> (usize, Vec<usize>) {
    let n = grid.len();
    let within = |i: usize| (grid.centre(i) - base).norm() <= reach * (1.0 + 1e-12);
    // Nodes that turned in the last round (every reachable one before the first).
    let mut fresh: Vec<bool> = cells.iter().map(|c| c.reachable).collect();
    let mut searches = 0;
    let mut turned = Vec::new();
    for round in 0u64.. {
        let cells_now: &[Cell] = cells;
        let posture_now: &[Vec<Vec<f64>>] = postures;
        let candidates: Vec<(usize, Vec<usize>)> = (0..n)
            .filter(|&i| searched[i] && !cells_now[i].reachable && within(i))
            .filter_map(|i| {
                let from: Vec<usize> = grid
                    .neighbours(i)
                    .flatten()
                    .filter(|&j| cells_now[j].reachable && !posture_now[j].is_empty())
                    .collect();
                (from.len() > grid.dims() && from.iter().any(|&j| fresh[j])).then_some((i, from))
            })
            .collect();
        if candidates.is_empty() {
            break;
        }
        searches += candidates.len();
        let results = search_round(grid, &candidates, postures, make_eval, seed, round);
        keep(
            results,
            |c| c.reachable,
            cells,
            postures,
            &mut fresh,
            &mut turned,
        );
        if !fresh.iter().any(|&f| f) {
            break;
        }
    }
    turned.sort_unstable();
    (searches, turned)
}

/// One round of a spread: each candidate node searched from its listed neighbours'
/// postures, then its own (so that no component found before is lost), with a seed of
/// the round and the node.
fn search_round<'r>(
    grid: &Grid,
    candidates: &[(usize, Vec<usize>)],
    postures: &[Vec<Vec<f64>>],
    make_eval: &(dyn Fn() -> PointEval<'r> + Sync),
    seed: u64,
    round: u64,
) -> Vec<(usize, Cell, Vec<Vec<f64>>)> {
    candidates
        .par_iter()
        .map_init(make_eval, |eval, (i, from)| {
            let warm: Vec<&[f64]> = from
                .iter()
                .flat_map(|&j| &postures[j])
                .chain(&postures[*i])
                .map(|q| q.as_slice())
                .collect();
            let mut found = Vec::new();
            let s = stream_seed(stream_seed(seed, round), *i as u64);
            let cell = eval.point(&grid.centre(*i), &warm, s, &mut found);
            (*i, cell, found)
        })
        .collect()
}

/// Keep the round's results that `turned_by` accepts (a certificate: free, or reached),
/// marking those nodes fresh for the next round; the others change nothing.
fn keep(
    results: Vec<(usize, Cell, Vec<Vec<f64>>)>,
    turned_by: impl Fn(&Cell) -> bool,
    cells: &mut [Cell],
    postures: &mut [Vec<Vec<f64>>],
    fresh: &mut [bool],
    turned: &mut Vec<usize>,
) {
    fresh.iter_mut().for_each(|f| *f = false);
    for (i, cell, found) in results {
        if turned_by(&cell) {
            cells[i] = cell;
            postures[i] = found;
            fresh[i] = true;
            turned.push(i);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::collision::{self, Scene};
    use crate::selfmotion::SearchOptions;

    /// The shipped planar 3R behind the shipped wall at 13 nodes per axis: a free node
    /// beside free ones whose first search is taken to have missed (not free, no
    /// postures) is free again after the spread, with a posture that reaches it and is
    /// collision-free; no node loses its verdict, and a node the first search could not
    /// make free (its own postures and its neighbours' are the warm starts) stays so.
    #[test]
    fn a_missed_free_node_beside_free_ones_is_found_from_their_postures() {
        let robot = crate::testing::planar_3r();
        let scene = crate::testing::wall();
        let grid = Grid::new(&robot, 13, scene.len(), u64::MAX).unwrap();
        let search = SearchOptions::default();
        let make_eval = || PointEval::new(&robot, &scene, &search, 0.02);
        let mut eval = make_eval();
        let mut postures = vec![Vec::new(); grid.len()];
        let mut cells: Vec<Cell> = (0..grid.len())
            .map(|i| eval.point(&grid.centre(i), &[], i as u64, &mut postures[i]))
            .collect();
        let before = cells.clone();
        // A free node all of whose neighbours are free, nearest the wall.
        let wall = nalgebra::Vector3::new(1.6, 0.0, 0.0);
        let missed = (0..grid.len())
            .filter(|&i| grid.neighbours(i).all(|j| j.is_some_and(|j| cells[j].free)))
            .filter(|&i| cells[i].free)
            .min_by(|&a, &b| {
                let d = |i: usize| (grid.centre(i) - wall).norm();
                d(a).total_cmp(&d(b))
            })
            .unwrap();
        cells[missed].free = false;
        postures[missed].clear();
        let searched = vec![true; grid.len()];
        let (searches, turned) = spread(&grid, &mut cells, &mut postures, &searched, &make_eval, 7);
        assert!(searches >= 1);
        assert!(turned.contains(&missed));
        assert!(cells[missed].free, "the missed node is free again");
        let x = grid.centre(missed);
        let mut data = crate::kinematics::Data::new(&robot.chain);
        let certified = postures[missed].iter().any(|q| {
            data.forward(&robot.chain, q);
            (data.points.last().unwrap() - x).norm() < 1e-6
                && collision::is_free(&robot, &scene, &data)
        });
        assert!(
            certified,
            "a posture found reaches the node without collision"
        );
        for (i, (now, was)) in cells.iter().zip(&before).enumerate() {
            assert!(!was.free || now.free, "node {i} lost its free verdict");
            assert_eq!(now.reachable, was.reachable, "node {i}");
            assert_eq!(now.occupied, was.occupied, "node {i}");
        }
    }

    /// The unit 3R at 13 nodes: a node of W0 whose search is taken to have failed (no
    /// postures, unreachable) is reached again from its neighbours' postures; no other
    /// node changes, and the nodes beyond reach are not searched.
    #[test]
    fn a_missed_node_of_w0_is_reached_from_its_neighbours_postures() {
        let robot = crate::testing::planar_3r();
        let scene = Scene::empty(robot.space);
        let grid = Grid::new(&robot, 13, 0, u64::MAX).unwrap();
        let search = SearchOptions::default();
        let make_eval = || PointEval::new(&robot, &scene, &search, 0.02);
        let mut eval = make_eval();
        let mut postures = vec![Vec::new(); grid.len()];
        let mut cells: Vec<Cell> = (0..grid.len())
            .map(|i| eval.point(&grid.centre(i), &[], i as u64, &mut postures[i]))
            .collect();
        let before = cells.clone();
        // The node of W0 nearest its boundary (2.6 m out) whose neighbours are all in W0.
        let base = robot.chain.base_point();
        let missed = (0..grid.len())
            .filter(|&i| {
                grid.neighbours(i)
                    .all(|j| j.is_some_and(|j| cells[j].reachable))
            })
            .filter(|&i| cells[i].reachable)
            .min_by(|&a, &b| {
                let d = |i: usize| ((grid.centre(i) - base).norm() - 2.6).abs();
                d(a).total_cmp(&d(b))
            })
            .unwrap();
        cells[missed] = Cell::OUTSIDE;
        postures[missed].clear();
        let searched = vec![true; grid.len()];
        let reach = robot.chain.reach().unwrap();
        let (searches, turned) = reach_spread(
            &grid,
            &mut cells,
            &mut postures,
            &searched,
            &base,
            reach,
            &make_eval,
            7,
        );
        assert_eq!((searches, turned.clone()), (1, vec![missed]));
        assert!(cells[missed].reachable && cells[missed].free);
        let x = grid.centre(missed);
        let mut data = crate::kinematics::Data::new(&robot.chain);
        assert!(postures[missed].iter().any(|q| {
            data.forward(&robot.chain, q);
            (data.points.last().unwrap() - x).norm() < 1e-6
        }));
        for (i, (now, was)) in cells.iter().zip(&before).enumerate() {
            assert_eq!(now.reachable, was.reachable, "node {i}");
        }
    }
}
