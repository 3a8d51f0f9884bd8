//! `reach_behind_depth` refined where it is attained: zooming windows around the
//! deepest points of the lattice.
//!
//! The depth is a maximum, over the set W_free n shadow(k), of the distance to obstacle
//! k (m). It is attained at a point of the set's boundary, usually a corner where a
//! shadow ray meets the edge of the free workspace, and a lattice of spacing h finds it
//! only to O(h): refining the whole lattice for one point is what made depths the
//! costliest figure. Here the lattice only says where to look. Its member nodes and
//! crossings within `sqrt(dims) h` of the deepest (distance is 1-Lipschitz, so no
//! point of a set without sub-cell features can be deeper than that above them) are
//! the candidates, merged when closer than 2 h, the deepest [`MAX_CANDIDATES`] kept.
//! Around each, a window of `(2 M + 1)^dims` points of spacing s = h / 2, h / 4, ...
//! is evaluated: each point in the shadow by the self-motion search (warm from the
//! nearest points already searched), and every axis edge whose ends disagree by
//! bisection. A window whose deepest point lies on its border moves there (the
//! deepest region runs out of it) before it shrinks.
//!
//! Every window point counted is a member that was evaluated (a crossing counts as the
//! member end of its last bracket), so the value, which starts from the lattice's
//! deepest point, is the deepest point found and can only grow. What a window misses
//! is where the set's boundary turns between its points: a corner where a shadow ray
//! meets the edge of the free workspace, or the tip of a wedge thinner than a window
//! cell, which the marching-squares chord across that cell cuts off. In the plane the
//! error estimate is therefore geometric ([`corner_bound`]): each chord's two
//! neighbouring chords, extended past its ends, meet at the corner it cut off (exactly,
//! where the two sides are straight; about half a chord times their turn outside a
//! smooth arc), and [`CORNER_FACTOR`] times the deepest such meeting less the value,
//! plus the last bracket's width, is the estimate. Past the [`FIXED_ZOOMS`] halvings
//! (windows finer than h / 8, zoomed for a tolerance) it is at least the larger of the
//! last growth and half the one before: there the search's own resolution shows in
//! which points near a tip are found free, and the corner alone fell short of the next
//! levels in 26 of 66 designs at 0.005 %. In space, and in a plane window whose chords meet no deeper than the
//! value (the point found lies on a feature they do not see), it is [`ERROR_FACTOR`]
//! times that growth, plus [`FLOOR`] times the last spacing s (the growth alone can be
//! zero for a halving or two when no new line of the window passes nearer the corner).
//! Each holds where the set has no feature thinner than a window cell, and it covers
//! every candidate (the largest value plus error of any window, above the value).
//! Zooming runs at least [`FIXED_ZOOMS`] halvings, then stops when the estimate is
//! within the target, or after [`MAX_ZOOMS`].
//!
//! When no node is behind the obstacle, the shadow may still pass between the nodes
//! (a board seen nearly edge-on casts a wedge thinner than a cell). Then every cell
//! with a corner in W_free that the shadow crosses (at a 4^dims sub-lattice of the
//! cell) and no corner of which is in it is probed once, at its shadow point nearest a
//! free corner ([`frontier`]). The members found are the candidates, and the shadow's
//! measure in their cells is added to `reach_behind_area`'s error (the lattice, which
//! saw none of it, may have missed that much). The Panda's lower shelf board: 0 at
//! 25^3 without probing; 0.1583 +- 0.0152 m with it, against 0.1596 at 65^3.
//!
//! Measured on the 66 feasible designs of the shipped study at count 200, against the
//! deepest value of references at 0.1, 0.02 and 0.005 % (a depth found is a lower
//! bound), the plane estimate without the factor held in all 66 at 25 nodes and at 49
//! (5 of those within the references' own spread of it), with medians of true error
//! over estimate of 0.79 and 0.38; at 0.005 % (zoomed past the fixed halvings) it held
//! in all 66, median 0.14. Behind a small box, where the depth has a closed form
//! (`tests/fom.rs`), it held at all 31 odd resolutions from 11 to 71, median 0.49. On
//! the planar 3R behind the pillars (a circle, a hexagon, a capsule) and the window, at
//! 25, 33, 41 and 49 nodes, it held in 19 of 20 (the capsule at 25 nodes: 1.09 times
//! its estimate; the rest 0.38 to 0.92), hence the factor of 1.2, which divides those
//! ratios by 1.2 (20 of 20 held; behind the box the median is then 0.435). The
//! growth-and-floor rule it replaced in the plane held as often, with medians of 0.31
//! and 0.02 on the study and 0.05 behind the box.

use std::collections::HashMap;

use nalgebra::Vector3;
use rayon::prelude::*;

use super::edges::{Lattice, shadow_at};
use super::evaluate::PointEval;
use super::march::Field;
use crate::model::joint_space::stream_seed;

/// Candidate regions zoomed into, per obstacle.
pub const MAX_CANDIDATES: usize = 3;
/// Halvings of the window's spacing at most.
pub const MAX_ZOOMS: usize = 10;
/// Halvings without a target (an evaluation at a fixed resolution).
pub const FIXED_ZOOMS: usize = 3;
/// Cells probed between the nodes at most, when no node is behind.
const MAX_PROBES: usize = 4096;
/// Window half-width in points.
const M: i64 = 2;
/// Moves of a window per zoom level at most.
const MAX_MOVES: usize = 4;
/// See the module docs.
pub const ERROR_FACTOR: f64 = 1.0;
/// See the module docs.
pub const FLOOR: f64 = 0.25;
/// The plane estimate's margin over the corner the chords point to: behind curved
/// obstacles (a circle, a capsule) the sides bow, and the straight extensions fell
/// short by up to 9 % (module docs).
pub const CORNER_FACTOR: f64 = 1.2;

/// The refined depth of one obstacle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Depth {
    pub value: f64,
    pub error: f64,
    /// To add to `reach_behind_area`'s error: the shadow's measure in the cells where
    /// members were found between the nodes ([`frontier`]).
    pub area_error: f64,
    /// Self-motion searches the windows ran.
    pub searches: usize,
}

/// Refine obstacle k's depth from the lattice's set `field` (that of `Behind(k)`):
/// zoom until the estimate is within `target` (m), or [`FIXED_ZOOMS`] times without
/// one. None when the lattice has no member of the set (nothing behind is reachable).
pub(super) fn refine<'r>(
    lat: &Lattice,
    field: &Field,
    k: usize,
    make_eval: &(dyn Fn() -> PointEval<'r> + Sync),
    bisection: usize,
    seed: u64,
    target: Option<f64>,
) -> Option<Depth> {
    let grid = lat.grid;
    let h = grid.cell;
    let dims = grid.dims();
    let depth_at = |x: &Vector3<f64>| lat.scene.point_distance(k, x);
    let mut frontier_searches = 0;
    let mut points: Vec<(f64, Vector3<f64>)> = (0..grid.len())
        .filter(|&i| field.member[i])
        .map(|i| grid.centre(i))
        .chain(field.boundary_points(1))
        .map(|x| (depth_at(&x), x))
        .collect();
    let mut area_error = 0.0;
    if points.is_empty() {
        // No node is behind: look where the shadow passes between nodes (a shadow
        // thinner than a cell, cast by a board seen edge-on).
        let found = frontier(lat, k, make_eval, seed);
        if found.points.is_empty() {
            return (found.searches > 0).then_some(Depth {
                value: 0.0,
                error: 0.0,
                area_error: 0.0,
                searches: found.searches,
            });
        }
        points = found.points;
        area_error = found.area;
        frontier_searches = found.searches;
    }
    points.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1[0].total_cmp(&b.1[0])));
    let deepest = points[0].0;
    let reach = (dims as f64).sqrt() * h;
    let mut candidates: Vec<Vector3<f64>> = Vec::new();
    for (d, x) in &points {
        if *d < deepest - reach || candidates.len() == MAX_CANDIDATES {
            break;
        }
        if candidates.iter().all(|c| (c - x).norm() > 2.0 * h) {
            candidates.push(*x);
        }
    }
    let zooms: Vec<Zoomed> = candidates
        .par_iter()
        .enumerate()
        .map_init(make_eval, |eval, (c, x)| {
            let seed = stream_seed(seed, (c as u64) << 32 | k as u64);
            let mut w = Window::new(lat, k, eval, bisection, seed);
            w.warm_from_lattice(x);
            w.zoom(*x, depth_at(x), target)
        })
        .collect();
    // The deepest window's value (each starts from its candidate, the first from the
    // lattice's deepest); the error covers every window's value plus its error.
    let value = zooms
        .iter()
        .map(|z| z.value)
        .fold(f64::NEG_INFINITY, f64::max);
    let bound = zooms
        .iter()
        .map(|z| z.value + z.error)
        .fold(f64::NEG_INFINITY, f64::max);
    Some(Depth {
        value,
        error: (bound - value).max(0.0),
        area_error,
        searches: frontier_searches + zooms.iter().map(|z| z.searches).sum::<usize>(),
    })
}

/// Members of W_free n shadow(k) found between the lattice's nodes.
struct Frontier {
    /// (depth, point) of each member found.
    points: Vec<(f64, Vector3<f64>)>,
    /// The shadow's measure in the cells where a member was found (m^2 or m^3): what
    /// the lattice's `reach_behind_area` may have missed there.
    area: f64,
    searches: usize,
}

/// Probe the cells with a corner in W_free that the shadow of obstacle k passes
/// through although no corner is in it: in each, the point of a 4^dims sub-lattice in
/// the shadow nearest to a free corner is searched (warm from the corners' postures).
/// At most [`MAX_PROBES`] cells, in lattice order.
fn frontier<'r>(
    lat: &Lattice,
    k: usize,
    make_eval: &(dyn Fn() -> PointEval<'r> + Sync),
    seed: u64,
) -> Frontier {
    let grid = lat.grid;
    let dims = grid.dims();
    let h = grid.cell;
    const SUB: usize = 4;
    let subs = SUB.pow(dims as u32);
    // (cell corner, probe point, shadow fraction of the cell).
    let probes: Vec<(usize, Vector3<f64>, f64)> = (0..grid.len())
        .into_par_iter()
        .filter_map(|a| {
            let (corners, count) = grid.corners_of(a)?;
            let corners = &corners[..count];
            if corners.iter().any(|&i| lat.shadow[k][i])
                || !corners.iter().any(|&i| lat.cells[i].free)
            {
                return None;
            }
            let lo = grid.centre(a);
            let mut best: Option<(f64, Vector3<f64>)> = None;
            let mut inside = 0usize;
            for s in 0..subs {
                let mut x = lo;
                let mut r = s;
                for d in 0..dims {
                    x[d] += ((r % SUB) as f64 + 0.5) * h / SUB as f64;
                    r /= SUB;
                }
                if !shadow_at(lat.scene, &lat.base, lat.reach, k, &x) {
                    continue;
                }
                inside += 1;
                let gap = corners
                    .iter()
                    .filter(|&&i| lat.cells[i].free)
                    .map(|&i| (grid.centre(i) - x).norm())
                    .fold(f64::INFINITY, f64::min);
                if best.as_ref().is_none_or(|b| gap < b.0) {
                    best = Some((gap, x));
                }
            }
            best.map(|(_, x)| (a, x, inside as f64 / subs as f64))
        })
        .collect();
    let probes = &probes[..probes.len().min(MAX_PROBES)];
    let results: Vec<Option<(f64, Vector3<f64>, f64)>> = probes
        .par_iter()
        .map_init(make_eval, |eval, &(a, x, fraction)| {
            let seed = stream_seed(seed, (1u64 << 40) + a as u64);
            let mut w = Window::new(lat, k, eval, 0, seed);
            w.warm_from_lattice(&x);
            w.member(&x)
                .then(|| (lat.scene.point_distance(k, &x), x, fraction))
        })
        .collect();
    let found: Vec<(f64, Vector3<f64>, f64)> = results.into_iter().flatten().collect();
    Frontier {
        area: found.iter().map(|f| f.2).sum::<f64>() * grid.cell_measure(),
        points: found.iter().map(|f| (f.0, f.1)).collect(),
        searches: probes.len(),
    }
}

struct Zoomed {
    value: f64,
    error: f64,
    searches: usize,
}

/// One window's outcome.
struct Evaluated {
    /// The deepest member point's depth (m), and where it is.
    value: f64,
    at: Vector3<f64>,
    /// Whether that point is on the window's border.
    border: bool,
    /// In the plane: the largest depth of a corner of the set that the window's
    /// boundary points cut off ([`corner_bound`]), if any.
    corner: Option<f64>,
}

/// The deepest corner of the set that a planar window's marching-squares chords cut
/// off (m), from its crossings keyed by (node, axis) of the edge from that node along
/// the axis (`side` nodes per row).
///
/// Each cell whose boundary is one chord (two crossings) is continued at both ends by
/// the chords of the cells across those edges. Where the two neighbouring chords,
/// extended beyond the cell's, meet (a corner of the set, or a wedge's tip, that the
/// chord cut off; on a smooth arc, a point just outside it), the depth there bounds
/// what the chord missed. Meetings farther from the chord's middle than twice the
/// longest of the three chords are not taken (nearly parallel boundaries), nor those of
/// neighbours turning by less than 1e-9 rad. None when no chord has both neighbours.
fn corner_bound(
    crossings: &HashMap<(usize, usize), Vector3<f64>>,
    side: usize,
    depth_at: &dyn Fn(&Vector3<f64>) -> f64,
) -> Option<f64> {
    // The edges of cell (cx, cy), counter-clockwise from the bottom, each with the
    // cell across it.
    let cells = side - 1;
    let edges_of = |cx: usize, cy: usize| {
        let i = cy * side + cx;
        [
            ((i, 0), (cy > 0).then(|| (cx, cy - 1))),
            ((i + 1, 1), (cx + 1 < cells).then(|| (cx + 1, cy))),
            ((i + side, 0), (cy + 1 < cells).then(|| (cx, cy + 1))),
            ((i, 1), (cx > 0).then(|| (cx - 1, cy))),
        ]
    };
    // A cell's chord: its two crossings' edges, when it has exactly two.
    let chord = |cx: usize, cy: usize| -> Option<[(usize, usize); 2]> {
        let mut found = edges_of(cx, cy)
            .into_iter()
            .map(|(e, _)| e)
            .filter(|e| crossings.contains_key(e));
        let (a, b) = (found.next()?, found.next()?);
        found.next().is_none().then_some([a, b])
    };
    // The far end of the chord across edge e of cell (cx, cy).
    let beyond = |cx: usize, cy: usize, e: (usize, usize)| -> Option<Vector3<f64>> {
        let (_, across) = edges_of(cx, cy).into_iter().find(|(f, _)| *f == e)?;
        let (nx, ny) = across?;
        let [a, b] = chord(nx, ny)?;
        let far = if a == e { b } else { a };
        crossings.get(&far).copied()
    };
    let mut deepest: Option<f64> = None;
    let mut take = |d: f64| {
        if deepest.is_none_or(|v| d > v) {
            deepest = Some(d);
        }
    };
    for cy in 0..cells {
        for cx in 0..cells {
            let Some([ea, eb]) = chord(cx, cy) else {
                continue;
            };
            let (a, b) = (crossings[&ea], crossings[&eb]);
            let (Some(pa), Some(pb)) = (beyond(cx, cy, ea), beyond(cx, cy, eb)) else {
                continue;
            };
            // a + t (a - pa) = b + u (b - pb), with t, u > 0: both neighbours run on
            // past the chord's ends and meet.
            let (da, db) = (a - pa, b - pb);
            let det = da[0] * (-db[1]) - da[1] * (-db[0]);
            let span = (b - a).norm();
            if det.abs() <= 1e-9 * da.norm() * db.norm() || span == 0.0 {
                continue;
            }
            let r = b - a;
            let t = (r[0] * (-db[1]) - r[1] * (-db[0])) / det;
            let u = (da[0] * r[1] - da[1] * r[0]) / det;
            if t <= 0.0 || u <= 0.0 {
                continue;
            }
            let meet = a + t * da;
            if (meet - 0.5 * (a + b)).norm() > 2.0 * span.max(da.norm()).max(db.norm()) {
                continue;
            }
            take(depth_at(&meet));
        }
    }
    deepest
}

/// One candidate's windows: the points searched so far and their postures.
struct Window<'a, 'b, 'r> {
    lat: &'a Lattice<'b>,
    k: usize,
    eval: &'a mut PointEval<'r>,
    /// Points searched: position and the postures found there.
    known: Vec<(Vector3<f64>, Vec<Vec<f64>>)>,
    /// Membership of the window lattices' points, by finest-lattice coordinates.
    memo: HashMap<[i64; 3], bool>,
    bisection: usize,
    seed: u64,
    counter: u64,
    searches: usize,
}

impl<'a, 'b, 'r> Window<'a, 'b, 'r> {
    fn new(
        lat: &'a Lattice<'b>,
        k: usize,
        eval: &'a mut PointEval<'r>,
        bisection: usize,
        seed: u64,
    ) -> Self {
        Self {
            lat,
            k,
            eval,
            known: Vec::new(),
            memo: HashMap::new(),
            bisection,
            seed,
            counter: 0,
            searches: 0,
        }
    }

    /// Seed the warm starts with the postures of the lattice nodes around x.
    fn warm_from_lattice(&mut self, x: &Vector3<f64>) {
        let g = self.lat.grid;
        let Some((corners, count)) = g.cell_corners(x) else {
            return;
        };
        for &i in &corners[..count] {
            let p = &self.lat.postures[i];
            if !p.is_empty() {
                self.known.push((g.centre(i), p.clone()));
            }
        }
    }

    /// Membership of x in W_free n shadow(k): geometry first, the search only in the
    /// shadow.
    fn member(&mut self, x: &Vector3<f64>) -> bool {
        let lat = self.lat;
        if !shadow_at(lat.scene, &lat.base, lat.reach, self.k, x) {
            return false;
        }
        // Warm: the postures of the two nearest points searched.
        let mut near: Vec<(f64, usize)> = self
            .known
            .iter()
            .enumerate()
            .map(|(i, (y, _))| ((y - x).norm_squared(), i))
            .collect();
        near.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let warm: Vec<&[f64]> = near
            .iter()
            .take(2)
            .flat_map(|&(_, i)| self.known[i].1.iter().map(|q| q.as_slice()))
            .collect();
        let mut found = Vec::new();
        self.counter += 1;
        let c = self
            .eval
            .point(x, &warm, stream_seed(self.seed, self.counter), &mut found);
        drop(warm);
        self.searches += 1;
        if !found.is_empty() {
            self.known.push((*x, found));
        }
        c.free
    }

    /// Zoom from `centre` (depth `start`, a lattice point of spacing h).
    fn zoom(&mut self, mut centre: Vector3<f64>, start: f64, target: Option<f64>) -> Zoomed {
        let h = self.lat.grid.cell;
        let mut history = vec![start];
        let mut best = start;
        let mut error = f64::INFINITY;
        let mut corner = None;
        let zooms = if target.is_some() {
            MAX_ZOOMS
        } else {
            FIXED_ZOOMS
        };
        for z in 1..=zooms {
            let s = h * 0.5f64.powi(z as i32);
            for moves in 0.. {
                let Evaluated {
                    value,
                    at,
                    border,
                    corner: c,
                } = self.window(&centre, z);
                corner = c;
                // This window holds the deepest point so far: the next one (if it moves)
                // is centred there.
                if value >= best {
                    best = value;
                    centre = at;
                }
                if !(border && value >= best) || moves == MAX_MOVES {
                    break;
                }
            }
            history.push(best);
            let n = history.len();
            let growth = history[n - 1] - history[n - 2];
            let before = if n >= 3 {
                history[n - 2] - history[n - 3]
            } else {
                0.0
            };
            let grown = growth.max(0.5 * before);
            error = match corner {
                // In the plane: the deepest corner the window's boundary points to,
                // and the last bracket's width, where that corner is at least as deep
                // as the deepest point found (else the window's chords do not see
                // the feature that point lies on); past the fixed halvings, at least
                // the growth (module docs).
                Some(c) if c >= best => {
                    let cut = CORNER_FACTOR * (c - best) + s * 0.5f64.powi(self.bisection as i32);
                    if z > FIXED_ZOOMS { cut.max(grown) } else { cut }
                }
                _ => ERROR_FACTOR * grown + FLOOR * s,
            };
            if z >= FIXED_ZOOMS && target.is_some_and(|t| error <= t) {
                break;
            }
        }
        Zoomed {
            value: best,
            error,
            searches: self.searches,
        }
    }

    /// Position of a point of the finest window lattice (units of h 2^-MAX_ZOOMS from
    /// the lattice's first node).
    fn position(&self, c: [i64; 3]) -> Vector3<f64> {
        let g = self.lat.grid;
        let u = g.cell * 0.5f64.powi(MAX_ZOOMS as i32);
        let first = g.centre(0);
        let mut x = first;
        for a in 0..g.dims() {
            x[a] += c[a] as f64 * u;
        }
        x
    }

    /// Membership at a point of the finest window lattice, remembered.
    fn member_at(&mut self, c: [i64; 3]) -> bool {
        if let Some(&m) = self.memo.get(&c) {
            return m;
        }
        let x = self.position(c);
        let m = self.member(&x);
        self.memo.insert(c, m);
        m
    }

    /// Evaluate the window of zoom level z (spacing h 2^-z, aligned with the lattice and
    /// every finer window) nearest to `centre`: the deepest member point (node or
    /// crossing), where it is, and whether that is on the window's border.
    fn window(&mut self, centre: &Vector3<f64>, z: usize) -> Evaluated {
        let g = self.lat.grid;
        let dims = g.dims();
        let unit = 1i64 << (MAX_ZOOMS - z);
        let s = g.cell * 0.5f64.powi(z as i32);
        let first = g.centre(0);
        let mut mid = [0i64; 3];
        for a in 0..dims {
            mid[a] = ((centre[a] - first[a]) / s).round() as i64 * unit;
        }
        let side = (2 * M + 1) as usize;
        let count = side.pow(dims as u32);
        let offset = |i: usize| -> [i64; 3] {
            let mut o = [0i64; 3];
            let mut r = i;
            for v in o.iter_mut().take(dims) {
                *v = (r % side) as i64 - M;
                r /= side;
            }
            o
        };
        let coords = |o: [i64; 3]| {
            [
                mid[0] + o[0] * unit,
                mid[1] + o[1] * unit,
                mid[2] + o[2] * unit,
            ]
        };
        let nodes: Vec<(Vector3<f64>, bool)> = (0..count)
            .map(|i| {
                let c = coords(offset(i));
                (self.position(c), self.member_at(c))
            })
            .collect();
        let (lat, k) = (self.lat, self.k);
        let depth_at = |x: &Vector3<f64>| lat.scene.point_distance(k, x);
        type Best = Option<(f64, Vector3<f64>, [i64; 3])>;
        let mut best: Best = None;
        let consider = |d: f64, x: Vector3<f64>, o: [i64; 3], best: &mut Best| {
            if best.as_ref().is_none_or(|b| d > b.0) {
                *best = Some((d, x, o));
            }
        };
        for (i, p) in nodes.iter().enumerate() {
            if p.1 {
                consider(depth_at(&p.0), p.0, offset(i), &mut best);
            }
        }
        // Axis edges whose ends disagree: the member end of the last bracket.
        let mut crossings: HashMap<(usize, usize), Vector3<f64>> = HashMap::new();
        for (i, p) in nodes.iter().enumerate() {
            let o = offset(i);
            for axis in 0..dims {
                if o[axis] == M {
                    continue;
                }
                let stride = side.pow(axis as u32);
                let q = nodes[i + stride];
                if p.1 == q.1 {
                    continue;
                }
                let (inside, outside) = if p.1 { (p.0, q.0) } else { (q.0, p.0) };
                let x = self.bisect(inside, outside);
                crossings.insert((i, axis), x);
                // The edge's border-most node stands for where it is.
                let mut oe = o;
                if !p.1 {
                    oe[axis] += 1;
                }
                consider(depth_at(&x), x, oe, &mut best);
            }
        }
        let corner = (dims == 2)
            .then(|| corner_bound(&crossings, side, &depth_at))
            .flatten();
        match best {
            Some((d, x, o)) => Evaluated {
                value: d,
                at: x,
                border: o.iter().take(dims).any(|v| v.abs() == M),
                corner,
            },
            None => Evaluated {
                value: 0.0,
                at: *centre,
                border: false,
                corner: None,
            },
        }
    }

    /// The member end of the last bracket between a member and a non-member point.
    fn bisect(&mut self, mut inside: Vector3<f64>, mut outside: Vector3<f64>) -> Vector3<f64> {
        for _ in 0..self.bisection {
            let mid = 0.5 * (inside + outside);
            if self.member(&mid) {
                inside = mid;
            } else {
                outside = mid;
            }
        }
        inside
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The crossings of a 5 x 5 window of unit spacing (node i at (i % 5, i / 5)) with
    /// the set `inside`, each bisected to 1e-15.
    fn crossings_of(
        inside: &dyn Fn(&Vector3<f64>) -> bool,
    ) -> HashMap<(usize, usize), Vector3<f64>> {
        let side = 5;
        let at = |i: usize| Vector3::new((i % side) as f64, (i / side) as f64, 0.0);
        let mut out = HashMap::new();
        for i in 0..side * side {
            for (axis, stride) in [(0, 1), (1, side)] {
                if (axis == 0 && i % side == side - 1) || (axis == 1 && i / side == side - 1) {
                    continue;
                }
                let (p, q) = (at(i), at(i + stride));
                if inside(&p) == inside(&q) {
                    continue;
                }
                let (mut a, mut b) = if inside(&p) { (p, q) } else { (q, p) };
                for _ in 0..60 {
                    let m = 0.5 * (a + b);
                    if inside(&m) {
                        a = m;
                    } else {
                        b = m;
                    }
                }
                out.insert((i, axis), a);
            }
        }
        out
    }

    /// A wedge whose tip (2.6, 2.3) lies inside a cell: every crossing is short of the
    /// tip, and the neighbouring chords, on the wedge's two straight sides, meet at it.
    #[test]
    fn neighbouring_chords_meet_at_a_wedge_tip_that_the_cell_cut_off() {
        let tip = Vector3::new(2.6, 2.3, 0.0);
        let inside = |x: &Vector3<f64>| {
            let (dx, dy) = (tip[0] - x[0], x[1] - tip[1]);
            dy <= 0.5 * dx && dy >= -0.8 * dx
        };
        let c = crossings_of(&inside);
        let depth = |x: &Vector3<f64>| x[0];
        let found = c.values().map(|x| x[0]).fold(f64::NEG_INFINITY, f64::max);
        assert!(found < tip[0] - 0.3, "{found}");
        let bound = corner_bound(&c, 5, &depth).unwrap();
        assert!((bound - tip[0]).abs() < 1e-12, "{bound}");
    }

    /// A straight boundary has no corner: its chords are parallel.
    #[test]
    fn a_straight_boundary_has_no_corner() {
        let c = crossings_of(&|x: &Vector3<f64>| x[1] < 0.3 * x[0] + 1.75);
        assert!(!c.is_empty());
        assert_eq!(corner_bound(&c, 5, &|x| x[1]), None);
    }

    /// On a disc of radius 3.3 cells the neighbouring chords meet just outside the arc:
    /// the bound is at least the arc's deepest point and exceeds it by a sixth of a cell.
    #[test]
    fn on_a_smooth_arc_the_bound_is_tight() {
        let (centre, r) = (Vector3::new(0.4, 1.9, 0.0), 3.3);
        let c = crossings_of(&|x: &Vector3<f64>| (x - centre).norm() < r);
        let depth = |x: &Vector3<f64>| x[0];
        let found = c.values().map(|x| x[0]).fold(f64::NEG_INFINITY, f64::max);
        let bound = corner_bound(&c, 5, &depth).unwrap();
        let exact = centre[0] + r;
        assert!(found < exact && exact <= bound, "{found} {exact} {bound}");
        // Neighbouring chords turn by about 1 / r: they meet about half a chord times
        // that outside the middle one.
        assert!(
            bound - exact < 0.5 / r,
            "{bound} against {exact}, found {found}"
        );
    }
}
