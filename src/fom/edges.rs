//! Sub-cell boundaries: where each set's membership changes along the lattice's edges.
//!
//! For every edge whose two nodes disagree on a set, the crossing is found by bisection
//! on the segment between them: `depth` halvings when the self-motion search decides
//! (each halving evaluates the point from both nodes' postures, warm), 40 when geometry
//! alone does (an obstacle face, a shadow ray, the reach sphere). The bits that agree at
//! both ends are taken as constant along the edge (no feature smaller than a cell), so
//! a crossing of an obstacle face inside W0 costs no search at all. The crossing is the
//! middle of the last bracket: within `2^-(depth+1)` of a cell edge of the true one.
//!
//! On a spatial edge, a probe that one solve from a warm start settles (reachable for
//! W0, collision-free for W_free and the sets made of it) takes that solve instead of
//! the whole search, and such an edge's probes go in the order of least expected cost
//! (`plan`): on the same grid of 2^depth points, so the same last bracket wherever
//! membership is monotone along the edge, with fewer whole searches.
//!
//! In the plane, an edge whose nodes agree on W_free but which lies in a cell where
//! W_free changes is probed at its quarter points: a tongue of the set (or of its
//! complement) can cross it between two nodes that agree, as where the arm reaching
//! behind an obstacle finds a narrow band of free positions (`Tongues`). So is the
//! stretch outside the obstacle of an edge from a node inside one to a node outside
//! W_free (`gap`): a strip of W_free can run along the obstacle's face there, with no
//! node in it (along the back face near a corner the arm reaches round; between the
//! near face and an inner hole of W0). Where a probe differs from the ends, both
//! crossings are bisected.
//!
//! Edges are the lattice's axis edges, and in space also the face and body diagonals
//! of the Kuhn split of each cube into six tetrahedra (all in the + direction, so
//! neighbouring cubes share them). Crossings are keyed by `node * offsets + offset`.

use std::collections::HashMap;

use nalgebra::Vector3;
use rayon::prelude::*;

use super::evaluate::{Cell, PointEval};
use super::grid::Grid;
use super::plan::Plan;
use super::sets::{Bits, Set};
use crate::collision::Scene;
use crate::model::joint_space::stream_seed;

/// Edge offsets of a planar lattice.
pub const OFFSETS_2D: [[usize; 3]; 2] = [[1, 0, 0], [0, 1, 0]];
/// Edge offsets of a spatial lattice: axes, face diagonals, the body diagonal.
pub const OFFSETS_3D: [[usize; 3]; 7] = [
    [1, 0, 0],
    [0, 1, 0],
    [0, 0, 1],
    [1, 1, 0],
    [1, 0, 1],
    [0, 1, 1],
    [1, 1, 1],
];

pub fn offsets(grid: &Grid) -> &'static [[usize; 3]] {
    match grid.dims() {
        2 => &OFFSETS_2D,
        _ => &OFFSETS_3D,
    }
}

/// Index of an offset vector in [`offsets`].
pub fn offset_index(grid: &Grid, v: [usize; 3]) -> usize {
    offsets(grid)
        .iter()
        .position(|o| *o == v)
        .expect("a lattice edge offset")
}

/// The node `stride` offsets from `i`, if inside the lattice.
pub fn step(grid: &Grid, i: usize, o: [usize; 3], stride: usize) -> Option<usize> {
    let c = grid.coords(i);
    let n = grid.resolution;
    let k = [
        c[0] + stride * o[0],
        c[1] + stride * o[1],
        c[2] + stride * o[2],
    ];
    let dims = grid.dims();
    if k[..dims].iter().any(|&v| v >= n) {
        return None;
    }
    Some(grid.index(k[0], k[1], k[2]))
}

/// Everything the bisections read.
pub(super) struct Lattice<'a> {
    pub grid: &'a Grid,
    pub scene: &'a Scene,
    /// Whether a posture can collide at all (obstacles, or checked link pairs).
    pub checks: bool,
    pub cells: &'a [Cell],
    pub postures: &'a [Vec<Vec<f64>>],
    pub interior: &'a [bool],
    /// `searched[i]`: node i was searched at this level (every node of the first level;
    /// on a finer one, those outside the coarse level's uniform cells, `inherit`).
    pub searched: &'a [bool],
    /// `shadow[k][i]`.
    pub shadow: &'a [Vec<bool>],
    pub sets: &'a [Set],
    /// `member[s][i]`: node i is in set s.
    pub member: &'a [Vec<bool>],
    pub eps: f64,
    pub base: Vector3<f64>,
    pub reach: f64,
}

impl Lattice<'_> {
    pub fn bits(&self, i: usize, set: Set) -> Bits {
        let shadow = set.obstacle().is_some_and(|k| self.shadow[k][i]);
        Bits::of(&self.cells[i], self.eps, self.interior[i], shadow)
    }
}

/// Shadow of obstacle k at x: within `reach` of `base`, outside the obstacle, and its
/// segment to `base` meets it.
pub fn shadow_at(
    scene: &Scene,
    base: &Vector3<f64>,
    reach: f64,
    k: usize,
    x: &Vector3<f64>,
) -> bool {
    (x - base).norm() <= reach && !scene.contains(k, x) && scene.segment_meets(k, base, x)
}

/// Crossings of one set: edge key -> parameter t in (0, 1) from the edge's first node.
pub type Crossings = HashMap<usize, f64>;

/// Where one set's membership changes twice along an edge whose nodes agree on it (a
/// tongue of the set, or of its complement, narrower than the edge): edge key ->
/// (t1, t2), 0 < t1 < t2 < 1 from the edge's first node.
pub type Tongues = HashMap<usize, (f64, f64)>;

/// The points an edge whose nodes agree is probed at: its quarters, in units of
/// 2^-FINEST.
const PROBES: [u64; 3] = [1 << (FINEST - 2), 1 << (FINEST - 1), 3 << (FINEST - 2)];

/// Whether the planar edge a -> b (offset `o`) is probed for a tongue of W_free: both
/// nodes in W0 and outside the obstacles, agreeing on W_free, and either both excluded
/// (the excluded region is small, and a band of W_free can cross it anywhere) or in a
/// cell where W_free changes (one of the two cells the edge bounds has a corner that
/// differs).
fn probed(lat: &Lattice, a: usize, b: usize, o: [usize; 3]) -> bool {
    let (ca, cb) = (&lat.cells[a], &lat.cells[b]);
    if !(ca.reachable && cb.reachable) || ca.occupied || cb.occupied || ca.free != cb.free {
        return false;
    }
    // Both nodes took their verdicts from a uniform coarse cell (`inherit`): the coarse
    // level probed that cell's edges, and a tongue found there has its cells searched.
    if !(lat.searched[a] || lat.searched[b]) {
        return false;
    }
    // Both excluded: a band of W_free can cross the excluded region between them.
    if !ca.free {
        return true;
    }
    let grid = lat.grid;
    let (x, y) = {
        let c = grid.coords(a);
        (c[0] as isize, c[1] as isize)
    };
    let n = grid.resolution as isize;
    // The nodes across the edge on either side.
    let across: [(isize, isize); 4] = if o[0] == 1 {
        [(x, y - 1), (x + 1, y - 1), (x, y + 1), (x + 1, y + 1)]
    } else {
        [(x - 1, y), (x - 1, y + 1), (x + 1, y), (x + 1, y + 1)]
    };
    across.iter().any(|&(i, j)| {
        (0..n).contains(&i)
            && (0..n).contains(&j)
            && lat.cells[grid.index(i as usize, j as usize, 0)].free != ca.free
    })
}

/// The stretch of the planar edge a -> b, in units of 2^-FINEST, that lies outside the
/// obstacles and within W0 when neither node is in W_free and one is inside an obstacle
/// (the other not): a strip of W_free can run there, between an obstacle's face and
/// W0's boundary or the excluded region (the arm reaching round an obstacle's corner,
/// close along its back face; the gap between an obstacle's near face and an inner hole
/// of W0), with no node in it and no crossing of W_free to show it. The face is found
/// from the geometry (`Scene::ray_interval`); W0's boundary is the edge's crossing of W0 (`w0`, from the first
/// pass). None when the stretch is empty or the edge is not such.
fn gap(lat: &Lattice, a: usize, b: usize, w0: Option<f64>) -> Option<(u64, u64)> {
    let (ca, cb) = (&lat.cells[a], &lat.cells[b]);
    if ca.free || cb.free || ca.occupied == cb.occupied || !(ca.reachable || cb.reachable) {
        return None;
    }
    if !(lat.searched[a] || lat.searched[b]) {
        return None;
    }
    // The face: where the edge, followed from the node inside, leaves the obstacles
    // that node is in (exactly, along the ray).
    let (inside, outside) = if ca.occupied { (a, b) } else { (b, a) };
    let (x, y) = (lat.grid.centre(inside), lat.grid.centre(outside));
    let (dir, length) = ((y - x).normalize(), (y - x).norm());
    let exit = (0..lat.scene.len())
        .filter(|&k| lat.scene.contains(k, &x))
        .filter_map(|k| lat.scene.ray_interval(k, &x, &dir))
        .fold(0.0f64, |e, (_, exit)| e.max(exit));
    let units = |t: f64| (t.clamp(0.0, 1.0) * (1u64 << FINEST) as f64) as u64;
    let (mut from, mut to) = if ca.occupied {
        (units(exit / length), 1u64 << FINEST)
    } else {
        (0, units(1.0 - exit / length))
    };
    if ca.reachable != cb.reachable {
        let t = units(w0?);
        if ca.reachable {
            to = to.min(t);
        } else {
            from = from.max(t);
        }
    }
    (to > from + 4).then_some((from, to))
}

/// Every edge a -> b (offset o) of the lattice for which `f(a, b, o)` is Some, with its
/// key, in key order.
fn edge_keys<T: Send>(
    grid: &Grid,
    f: impl Fn(usize, usize, [usize; 3]) -> Option<T> + Sync,
) -> Vec<(usize, T)> {
    let offs = offsets(grid);
    (0..grid.len())
        .into_par_iter()
        .flat_map_iter(|a| {
            offs.iter()
                .enumerate()
                .filter_map(|(oi, &o)| {
                    let b = step(grid, a, o, 1)?;
                    f(a, b, o).map(|t| (a * offs.len() + oi, t))
                })
                .collect::<Vec<_>>()
        })
        .collect()
}

/// Find the crossings of every set on every edge where its nodes disagree, and the
/// tongues (module docs) on the probed edges where they agree; also returns how many
/// point evaluations the searches took.
pub(super) fn crossings<'r>(
    lat: &Lattice,
    make_eval: &(dyn Fn() -> PointEval<'r> + Sync),
    depth: usize,
    seed: u64,
) -> (Vec<Crossings>, Vec<Tongues>, usize) {
    let grid = lat.grid;
    // Jobs: (edge key, sets that change on it), in key order.
    let jobs: Vec<(usize, Vec<usize>)> = edge_keys(grid, |a, b, _| {
        let sets: Vec<usize> = (0..lat.sets.len())
            .filter(|&s| lat.member[s][a] != lat.member[s][b])
            .collect();
        (!sets.is_empty()).then_some(sets)
    });
    // Per edge: its key, (set, crossing) pairs, the searches it ran.
    type EdgeResult = (usize, Vec<(usize, f64)>, usize);
    let results: Vec<EdgeResult> = jobs
        .par_iter()
        .map_init(make_eval, |eval, (key, sets)| {
            let mut edge = Edge::new(lat, *key, stream_seed(seed, (grid.len() + key) as u64));
            let found: Vec<(usize, f64)> = sets
                .iter()
                .map(|&s| (s, edge.bisect(eval, lat.sets[s], depth)))
                .collect();
            (*key, found, edge.memo.len())
        })
        .collect();
    let mut out = vec![Crossings::new(); lat.sets.len()];
    let mut evaluations = 0;
    for (key, found, n) in results {
        evaluations += n;
        for (s, t) in found {
            out[s].insert(key, t);
        }
    }
    // Tongues: planar lattices with obstacles (without, W_free is W0). An edge whose
    // nodes agree is probed at its quarter points, one beside an obstacle at the
    // quarter points of its stretch outside it (`gap`).
    let n_off = offsets(grid).len();
    let w0 = lat.sets.iter().position(|&x| x == Set::W0).unwrap();
    let probes: Vec<(usize, [u64; 3])> = if grid.dims() == 2 && lat.checks {
        edge_keys(grid, |a, b, o| {
            if probed(lat, a, b, o) {
                return Some(PROBES);
            }
            let key = a * n_off + offset_index(grid, o);
            let (from, to) = gap(lat, a, b, out[w0].get(&key).copied())?;
            Some([1, 2, 3].map(|k| from + k * (to - from) / 4))
        })
    } else {
        Vec::new()
    };
    type TongueResult = (usize, Vec<(usize, (f64, f64))>, usize);
    let found: Vec<TongueResult> = probes
        .par_iter()
        .map_init(make_eval, |eval, &(key, at)| {
            let seed = stream_seed(seed, (2 * grid.len() + key) as u64);
            let mut edge = Edge::new(lat, key, seed);
            let t = edge.tongues(eval, depth, at);
            (key, t, edge.memo.len())
        })
        .collect();
    let mut tongues = vec![Tongues::new(); lat.sets.len()];
    for (key, t, n) in found {
        evaluations += n;
        for (s, pair) in t {
            tongues[s].insert(key, pair);
        }
    }
    (out, tongues, evaluations)
}

/// One edge's bisections, sharing the search's results between sets.
struct Edge<'a, 'b> {
    lat: &'a Lattice<'b>,
    a: usize,
    b: usize,
    xa: Vector3<f64>,
    xb: Vector3<f64>,
    /// (t as a multiple of 2^-40, the point's result, its postures).
    memo: Vec<(u64, Cell, Vec<Vec<f64>>)>,
    /// (t as a multiple of 2^-40, a posture there): the solves of the halvings that
    /// one posture settled (`bits_at`), warm starts for their neighbours.
    hints: Vec<(u64, Vec<f64>)>,
    seed: u64,
    /// W0's crossing, once bisected across its boundary (`bisect`).
    reach: Option<f64>,
}

const FINEST: u32 = 40;

/// Deepest search done in a planned order (`plan`): 2^depth slots, O(4^depth) to plan.
const MAX_PLANNED_DEPTH: usize = 10;

/// Halvings beyond `depth` of W0's crossing on a planar edge across its boundary: with
/// its arcs (`march`), W0's measure is otherwise limited by its crossings' rounding
/// alone. A set whose boundary is W0's there takes W0's crossing (`Edge::bisect`).
/// Measured on 40 random annuli at 17 to 49 nodes (160 cases, with the share of `fom`'s
/// module docs): with 8 halvings in all, W0's estimate held in 97.5 % of them, but its
/// median true/estimate was 0.25 (the rounding, not the geometry, decided the error);
/// with 12, 98.8 % and 0.23; with these 6 more (14), 98.8 % and 0.62.
pub const REACH_HALVINGS: usize = 6;

impl<'a, 'b> Edge<'a, 'b> {
    /// The edge with key `key` (node * offsets + offset), its searches seeded by `seed`.
    fn new(lat: &'a Lattice<'b>, key: usize, seed: u64) -> Self {
        let grid = lat.grid;
        let offs = offsets(grid);
        let (a, oi) = (key / offs.len(), key % offs.len());
        let b = step(grid, a, offs[oi], 1).expect("an edge inside the lattice");
        Edge {
            lat,
            a,
            b,
            xa: grid.centre(a),
            xb: grid.centre(b),
            memo: Vec::new(),
            hints: Vec::new(),
            seed,
            reach: None,
        }
    }

    /// The crossing of `set` on this edge, bisected `depth` times where the search
    /// decides it, `REACH_HALVINGS` more for W0 on a planar edge across its boundary;
    /// another set that shares W0's boundary (`Set::shares_reach`) takes W0's crossing
    /// where its own last bracket holds it (W0 is bisected first).
    fn bisect(&mut self, eval: &mut PointEval, set: Set, depth: usize) -> f64 {
        let (ba, bb) = (self.lat.bits(self.a, set), self.lat.bits(self.b, set));
        let start = set.holds(&ba);
        let search = set.needs_search() && ba.search_differs(&bb);
        let across = search && ba.reach != bb.reach && self.lat.grid.dims() == 2;
        let halvings = if !search {
            FINEST as usize
        } else if across && set == Set::W0 {
            depth + REACH_HALVINGS
        } else {
            depth
        };
        // A spatial edge with a cheap side: the probes in the order of least expected
        // cost (`plan`), on the same grid of 2^depth slots, so the same bracket.
        if let Some((cheap_low, ratio)) = self.cheap_side(set, &ba, &bb).filter(|_| search)
            && halvings == depth
            && depth <= MAX_PLANNED_DEPTH
        {
            let plan = Plan::new(1 << depth, ratio);
            let shift = FINEST - depth as u32;
            let (lo, hi) = plan.find(cheap_low, |slot| {
                let at = (slot as u64) << shift;
                set.holds(&self.bits_at(eval, set, at, &ba, &bb, true)) == start
            });
            return 0.5 * (lo + hi) as f64 / (1u64 << depth) as f64;
        }
        // Integer bracket in units of 2^-FINEST.
        let (mut lo, mut hi) = (0u64, 1u64 << FINEST);
        for k in 0..halvings.min(FINEST as usize) {
            let mid = (lo + hi) / 2;
            // W0's own halvings past `depth` ask only whether the point is reachable.
            let holds = if k >= depth && set == Set::W0 {
                self.reachable_at(eval, mid)
            } else {
                set.holds(&self.bits_at(eval, set, mid, &ba, &bb, search))
            };
            if holds == start {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let scale = (1u64 << FINEST) as f64;
        let t = 0.5 * (lo + hi) as f64 / scale;
        if across && set == Set::W0 {
            self.reach = Some(t);
        } else if across
            && set.shares_reach()
            && let Some(r) = self
                .reach
                .filter(|&r| lo as f64 / scale <= r && r <= hi as f64 / scale)
        {
            return r;
        }
        t
    }

    /// Where one side of a spatial edge is cheap to probe: whether it is node a's
    /// (slot 0's), and the cost of a probe on the other side in cheap probes. The
    /// cheap side is the one whose node has the bit one posture settles
    /// ([`Set::settled_by_posture`]): W0's reachable side, W_free's free side for the
    /// sets made of W_free. Measured on the Panda-like 7R at the shelf: such a probe
    /// took 22 us on average, a whole search 0.42 ms at an unreachable point and
    /// 4.3 ms at a reachable one with no free posture (tracing every component, then
    /// the window search). The ratios are kept well below those (about 19 and 195):
    /// 32 already makes W_free's plan a scan from the free end, and 8 leans W0's
    /// towards the reachable end without giving up its halving where the crossing is
    /// far from it.
    fn cheap_side(&self, set: Set, ba: &Bits, bb: &Bits) -> Option<(bool, f64)> {
        if self.lat.grid.dims() != 3 {
            return None;
        }
        let need_free = set.settled_by_posture()?;
        let bit = |b: &Bits| if need_free { b.free } else { b.reach };
        let ratio = if need_free { 32.0 } else { 8.0 };
        (bit(ba) != bit(bb)).then_some((bit(ba), ratio))
    }

    /// The tongues of W_free and of each reach-behind set on this edge, whose nodes
    /// agree on them: (set, (t1, t2)) where a probe (`probes`, increasing, in units of
    /// 2^-FINEST) differs from the ends, each crossing bisected `depth` times between
    /// that probe and the next one (or node) that agrees.
    fn tongues(
        &mut self,
        eval: &mut PointEval,
        depth: usize,
        probes: [u64; 3],
    ) -> Vec<(usize, (f64, f64))> {
        let lat = self.lat;
        let mut out = Vec::new();
        for (s, &set) in lat.sets.iter().enumerate() {
            if !matches!(set, Set::Free | Set::Behind(_)) {
                continue;
            }
            let (ba, bb) = (lat.bits(self.a, set), lat.bits(self.b, set));
            if set.holds(&ba) != set.holds(&bb) {
                continue;
            }
            let start = set.holds(&ba);
            let mut flipped = Vec::new();
            for p in probes {
                if set.holds(&self.bits_at(eval, set, p, &ba, &bb, true)) != start {
                    flipped.push(p);
                }
            }
            let (Some(&first), Some(&last)) = (flipped.first(), flipped.last()) else {
                continue;
            };
            let before = probes.iter().copied().filter(|&p| p < first).max();
            let after = probes.iter().copied().filter(|&p| p > last).min();
            let t1 = self.bracket(
                eval,
                set,
                before.unwrap_or(0),
                first,
                start,
                depth,
                &ba,
                &bb,
            );
            let t2 = self.bracket(
                eval,
                set,
                last,
                after.unwrap_or(1 << FINEST),
                !start,
                depth,
                &ba,
                &bb,
            );
            out.push((s, (t1, t2)));
        }
        out
    }

    /// Bisect `depth` times between `lo` (where membership is `at_lo`) and `hi` (in
    /// units of 2^-FINEST); the middle of the last bracket.
    #[allow(clippy::too_many_arguments)]
    fn bracket(
        &mut self,
        eval: &mut PointEval,
        set: Set,
        mut lo: u64,
        mut hi: u64,
        at_lo: bool,
        depth: usize,
        ba: &Bits,
        bb: &Bits,
    ) -> f64 {
        for _ in 0..depth {
            let mid = (lo + hi) / 2;
            if mid == lo {
                break;
            }
            if set.holds(&self.bits_at(eval, set, mid, ba, bb, true)) == at_lo {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi) as f64 / (1u64 << FINEST) as f64
    }

    fn bits_at(
        &mut self,
        eval: &mut PointEval,
        set: Set,
        at: u64,
        ba: &Bits,
        bb: &Bits,
        search: bool,
    ) -> Bits {
        let t = at as f64 / (1u64 << FINEST) as f64;
        let x = self.xa + t * (self.xb - self.xa);
        let near = if t < 0.5 { ba } else { bb };
        let mut bits = Bits {
            occupied: self.lat.scene.contains_any(&x),
            shadow: set.obstacle().is_some_and(|k| {
                let lat = self.lat;
                shadow_at(lat.scene, &lat.base, lat.reach, k, &x)
            }),
            interior: near.interior,
            ..*near
        };
        // A halving on a spatial edge that one verified posture settles: W0's (a
        // converged solve puts the point in W0), and W_free's or a set made of W_free
        // and the rest (a converged solve at a free posture puts it in W_free, so in
        // W_free n shadow and out of the excluded set). Newton from the warm starts
        // decides it without the whole search (tracing every component, the window
        // search), which the other side of the crossing still takes. Its posture is
        // kept as a warm start (`hints`), not memoised: it is not a whole point's
        // result. Planar edges keep the whole search, bit for bit as before.
        if search
            && self.lat.grid.dims() == 3
            && let Some(need_free) = set.settled_by_posture()
            && !self.memo.iter().any(|m| m.0 == at)
        {
            let warm = self.warm(at);
            let hit = eval.solve_from_warm(&x, &warm, need_free);
            drop(warm);
            if let Some(q) = hit {
                self.hints.push((at, q));
                bits.reach = true;
                bits.free |= need_free;
                return bits;
            }
        }
        if search {
            let c = self.searched(eval, at, &x);
            let s = Bits::of(&c, self.lat.eps, bits.interior, bits.shadow);
            bits.reach = s.reach;
            bits.free = s.free;
            bits.singular = s.singular;
            bits.trapped = s.trapped;
        }
        bits
    }

    /// Whether the point at `at` (units of 2^-FINEST) is in W0: the memo's verdict, else
    /// [`PointEval::reachable`] from the same warm starts as `searched` (not memoised:
    /// it is not a whole point's result).
    fn reachable_at(&mut self, eval: &mut PointEval, at: u64) -> bool {
        if let Some((_, c, _)) = self.memo.iter().find(|m| m.0 == at) {
            return c.reachable;
        }
        let t = at as f64 / (1u64 << FINEST) as f64;
        let x = self.xa + t * (self.xb - self.xa);
        eval.reachable(&x, &self.warm(at), stream_seed(self.seed, at))
    }

    /// Warm starts at `at`: the postures of the nearest point already searched, the
    /// posture of the nearest halving settled by one solve (spatial edges), and both
    /// nodes'.
    fn warm(&self, at: u64) -> Vec<&[f64]> {
        let lat = self.lat;
        let nearest = self.memo.iter().min_by_key(|m| m.0.abs_diff(at));
        let hint = self.hints.iter().min_by_key(|h| h.0.abs_diff(at));
        hint.map(|h| &h.1)
            .into_iter()
            .chain(nearest.into_iter().flat_map(|m| &m.2))
            .chain(&lat.postures[self.a])
            .chain(&lat.postures[self.b])
            .map(|q| q.as_slice())
            .collect()
    }

    fn searched(&mut self, eval: &mut PointEval, at: u64, x: &Vector3<f64>) -> Cell {
        if let Some((_, c, _)) = self.memo.iter().find(|m| m.0 == at) {
            return *c;
        }
        let warm = self.warm(at);
        let mut found = Vec::new();
        let c = eval.point(x, &warm, stream_seed(self.seed, at), &mut found);
        drop(warm);
        self.memo.push((at, c, found));
        c
    }
}
