//! The figures of one level from its nodes and crossings: each set marched on the
//! lattice and on its sub-lattices (the error estimate), the obstacles' hidden parts,
//! the bisection's rounding share, the dexterity and self-motion statistics.

use super::estimate::{ERROR_FACTOR, Levels};
use super::{
    Cell, Dexterity, Figures, Measure, ObstacleFom, SelfMotionSummary, Set, Stats, edges, hidden,
    march, shadow,
};

/// Set `s` of a level as the figures march it: with its tongues, and W0's boundary
/// as arcs (of circles about the joints, for a planar arm): W0 takes the arc over every
/// chord, a set that shares W0's boundary over the chords it shares (`march::Arcs`).
pub(super) fn field<'a>(
    lat: &'a edges::Lattice<'_>,
    crossings: &'a [edges::Crossings],
    tongues: &'a [edges::Tongues],
    s: usize,
) -> march::Field<'a> {
    let w0 = lat.sets.iter().position(|&x| x == Set::W0).unwrap();
    march::Field {
        grid: lat.grid,
        member: &lat.member[s],
        crossings: &crossings[s],
        tongues: Some(&tongues[s]),
        arcs: if s == w0 {
            march::Arcs::All
        } else if lat.sets[s].shares_reach() {
            march::Arcs::Shared(&lat.member[w0], &crossings[w0])
        } else {
            march::Arcs::None
        },
    }
}

/// The figures of a level; `dips`: the thin singular bands' measure at strides 1, 2
/// and 4 (`dip`), part of `singular_trap`; `missed[s]`: the nodes of set s that both
/// searches are taken to have missed (`spread`).
pub(super) fn figures(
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
    let field = |s: usize| field(lat, crossings, tongues, s);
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
