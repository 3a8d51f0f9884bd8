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
//! Edges are the lattice's axis edges, and in space also the face and body diagonals
//! of the Kuhn split of each cube into six tetrahedra (all in the + direction, so
//! neighbouring cubes share them). Crossings are keyed by `node * offsets + offset`.

use std::collections::HashMap;

use nalgebra::Vector3;
use rayon::prelude::*;

use super::evaluate::{Cell, PointEval};
use super::grid::Grid;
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
    pub cells: &'a [Cell],
    pub postures: &'a [Vec<Vec<f64>>],
    pub interior: &'a [bool],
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

/// Find the crossings of every set on every edge where its nodes disagree; also
/// returns how many point evaluations the searches took.
pub(super) fn crossings<'r>(
    lat: &Lattice,
    make_eval: &(dyn Fn() -> PointEval<'r> + Sync),
    depth: usize,
    seed: u64,
) -> (Vec<Crossings>, usize) {
    let grid = lat.grid;
    let offs = offsets(grid);
    // Jobs: (edge key, sets that change on it), in key order.
    let jobs: Vec<(usize, Vec<usize>)> = (0..grid.len())
        .into_par_iter()
        .flat_map_iter(|a| {
            offs.iter()
                .enumerate()
                .filter_map(move |(oi, &o)| {
                    let b = step(grid, a, o, 1)?;
                    let sets: Vec<usize> = (0..lat.sets.len())
                        .filter(|&s| lat.member[s][a] != lat.member[s][b])
                        .collect();
                    (!sets.is_empty()).then_some((a * offs.len() + oi, sets))
                })
                .collect::<Vec<_>>()
        })
        .collect();
    // Per edge: its key, (set, crossing) pairs, the searches it ran.
    type EdgeResult = (usize, Vec<(usize, f64)>, usize);
    let results: Vec<EdgeResult> = jobs
        .par_iter()
        .map_init(make_eval, |eval, (key, sets)| {
            let (a, oi) = (key / offs.len(), key % offs.len());
            let b = step(grid, a, offs[oi], 1).expect("an edge inside the lattice");
            let mut edge = Edge {
                lat,
                a,
                b,
                xa: grid.centre(a),
                xb: grid.centre(b),
                memo: Vec::new(),
                seed: stream_seed(seed, (grid.len() + key) as u64),
            };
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
    (out, evaluations)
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
    seed: u64,
}

const FINEST: u32 = 40;

impl Edge<'_, '_> {
    fn bisect(&mut self, eval: &mut PointEval, set: Set, depth: usize) -> f64 {
        let (ba, bb) = (self.lat.bits(self.a, set), self.lat.bits(self.b, set));
        let start = set.holds(&ba);
        let search = set.needs_search() && ba.search_differs(&bb);
        let depth = if search { depth } else { FINEST as usize };
        // Integer bracket in units of 2^-FINEST.
        let (mut lo, mut hi) = (0u64, 1u64 << FINEST);
        for _ in 0..depth.min(FINEST as usize) {
            let mid = (lo + hi) / 2;
            let bits = self.bits_at(eval, set, mid, &ba, &bb, search);
            if set.holds(&bits) == start {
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

    fn searched(&mut self, eval: &mut PointEval, at: u64, x: &Vector3<f64>) -> Cell {
        if let Some((_, c, _)) = self.memo.iter().find(|m| m.0 == at) {
            return *c;
        }
        // Warm: both nodes' postures and those of the nearest point already searched.
        let lat = self.lat;
        let nearest = self.memo.iter().min_by_key(|m| m.0.abs_diff(at));
        let warm: Vec<&[f64]> = nearest
            .into_iter()
            .flat_map(|m| &m.2)
            .chain(&lat.postures[self.a])
            .chain(&lat.postures[self.b])
            .map(|q| q.as_slice())
            .collect();
        let mut found = Vec::new();
        let c = eval.point(x, &warm, stream_seed(self.seed, at), &mut found);
        drop(warm);
        self.memo.push((at, c, found));
        c
    }
}
