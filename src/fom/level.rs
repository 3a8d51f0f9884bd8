//! One level of the refinement: every node searched (or its verdict inherited from the
//! coarse level), the spreads that search again beside free and reachable nodes, the
//! shadows, the crossings on every edge where a set changes, the thin singular bands,
//! the figures, and the depths refined where they are attained.

use std::sync::atomic::{AtomicUsize, Ordering};

use rayon::prelude::*;

use super::evaluation::{Evaluation, next_fits};
use super::grid::Grid;
use super::{
    Cell, EvalOptions, FomError, Measure, Set, Surface, depth, dip, edges, evaluate, inherit,
    march, measure, spread, surface,
};
use crate::collision::Scene;
use crate::model::Robot;
use crate::model::joint_space::stream_seed;

/// The postures found at each node of a level (empty where none was searched).
pub(super) type NodePostures = Vec<Vec<Vec<f64>>>;

/// One level: every node (those in uniform cells of the `coarse` level take its
/// verdicts, `inherit`), then the crossings on every edge where a set changes. Also
/// returns the postures found at each node.
pub(super) fn level(
    robot: &Robot,
    scene: &Scene,
    opts: &EvalOptions,
    resolution: usize,
    coarse: Option<&inherit::Coarse>,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<(Evaluation, NodePostures), FomError> {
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
            if crate::model::stop::requested(opts.stop.as_ref()) {
                return Vec::new();
            }
            let out = evaluate::line(ev, &grid, l, opts.seed, &decided, &hint);
            progress(done.fetch_add(1, Ordering::Relaxed) + 1, lines);
            out
        })
        .flatten_iter()
        .collect();
    if crate::model::stop::requested(opts.stop.as_ref()) {
        return Err(FomError::Stopped);
    }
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
    let (spread_searches, turned) = if !crate::collision::checks_anything(robot, scene) {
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
        checks: crate::collision::checks_anything(robot, scene),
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
    let mut figures = measure::figures(&lat, &crossings, &tongues, depth, &dips.measure, &missed);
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
    let surfaces = if robot.space == crate::model::Space::Spatial {
        sets.iter()
            .enumerate()
            .filter(|&(_, &set)| surface::drawn(set))
            .flat_map(|(s, &set)| {
                let field = march::Field {
                    grid: &grid,
                    member: &lat.member[s],
                    crossings: &crossings[s],
                    tongues: None,
                    arcs: march::Arcs::None,
                };
                opts.surfaces
                    .iter()
                    .map(|&stride| {
                        let (triangles, nodes) = field.surface(stride).into_iter().unzip();
                        Surface {
                            set,
                            stride,
                            triangles,
                            nodes,
                        }
                    })
                    .collect::<Vec<_>>()
            })
            .collect()
    } else {
        Vec::new()
    };
    let mut regions: Vec<super::Region> = Vec::new();
    if robot.space == crate::model::Space::Planar {
        let mut order: Vec<(u8, usize)> = sets
            .iter()
            .enumerate()
            .filter_map(|(s, &set)| surface::mapped(set).map(|o| (o, s)))
            .collect();
        order.sort();
        regions = order
            .into_iter()
            .map(|(_, s)| {
                let r = measure::field(&lat, &crossings, &tongues, s).regions(1);
                super::Region {
                    set: sets[s],
                    full: r.full,
                    cut: r.cut,
                }
            })
            .collect();
    }
    let e = Evaluation {
        surfaces,
        regions,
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
