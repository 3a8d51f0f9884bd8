//! Measures from node membership and edge crossings: marching squares in the plane (the
//! polygon cut from each square by the crossings on its four edges), marching
//! tetrahedra in space (each cube split into six Kuhn tetrahedra along its main
//! diagonal). The boundary is piecewise linear through the crossings, so a smooth
//! boundary's measure is off by O(h^2), and it moves continuously with the crossings.
//!
//! `stride` 1 measures on the lattice, 2 on every other node, 4 on every fourth (the
//! coarse levels of the error estimate), whose crossings come from the fine ones: a
//! coarse edge is two edges of the next finer level, and the set changes on exactly
//! one of them.

use super::edges::{Crossings, Tongues, offset_index, offsets, step};
use super::grid::Grid;

/// Membership and crossings of one set.
pub(super) struct Field<'a> {
    pub grid: &'a Grid,
    pub member: &'a [bool],
    pub crossings: &'a Crossings,
    /// Tongues on edges whose nodes agree (planar lattices). A coarse edge (a `stride`
    /// above 1) has the tongue of the one fine edge along it that has one, when its
    /// nodes all agree: each level sees the same tongues along its edges, and the level
    /// difference is that of interpolating them across its cells.
    pub tongues: Option<&'a Tongues>,
}

impl Field<'_> {
    /// Crossing parameter on the edge from node `a` along offset `oi`, `stride` fine
    /// edges long, from `a`. Only asked where the ends differ.
    fn t(&self, a: usize, oi: usize, stride: usize) -> f64 {
        let o = offsets(self.grid)[oi];
        let n_off = offsets(self.grid).len();
        let fine = |i: usize| self.crossings.get(&(i * n_off + oi)).copied();
        if stride == 1 {
            return fine(a).unwrap_or(0.5);
        }
        let half = stride / 2;
        let m = step(self.grid, a, o, half).expect("a coarse edge's middle node");
        if self.member[a] == self.member[m] {
            0.5 + 0.5 * self.t(m, oi, half)
        } else {
            0.5 * self.t(a, oi, half)
        }
    }

    /// The measure of the set (m^2 or m^3), from nodes `stride` apart.
    pub fn measure(&self, stride: usize) -> f64 {
        self.measure_from(stride, 0)
    }

    /// The measure of the set from the sub-lattice of every `stride`-th node starting
    /// at node 0 or 1 on each axis, a bit of `origin` per axis
    /// ([`Grid::sub_lattice_span`]).
    pub fn measure_from(&self, stride: usize, origin: usize) -> f64 {
        let g = self.grid;
        let o = |d: usize| g.sub_lattice_span(stride, origin, d).0;
        let last = |d: usize| g.sub_lattice_span(stride, origin, d).1;
        let cell = g.cell * stride as f64;
        let mut total = 0.0;
        match g.dims() {
            2 => {
                for iy in (o(1)..last(1)).step_by(stride) {
                    for ix in (o(0)..last(0)).step_by(stride) {
                        total += self.square(g.index(ix, iy, 0), stride);
                    }
                }
                total * cell * cell
            }
            _ => {
                for iz in (o(2)..last(2)).step_by(stride) {
                    for iy in (o(1)..last(1)).step_by(stride) {
                        for ix in (o(0)..last(0)).step_by(stride) {
                            total += self.cube(g.index(ix, iy, iz), stride);
                        }
                    }
                }
                total * cell * cell * cell
            }
        }
    }

    /// Points where the set's boundary crosses edges (base frame), from nodes `stride`
    /// apart: with the member nodes, where an extreme over the set is sought.
    pub fn boundary_points(&self, stride: usize) -> Vec<nalgebra::Vector3<f64>> {
        let g = self.grid;
        let offs = offsets(g);
        let mut out = Vec::new();
        for a in 0..g.len() {
            let c = g.coords(a);
            if c[..g.dims()].iter().any(|v| v % stride != 0) {
                continue;
            }
            for (oi, &o) in offs.iter().enumerate() {
                let Some(b) = step(g, a, o, stride) else {
                    continue;
                };
                let (xa, xb) = (g.centre(a), g.centre(b));
                if self.member[a] != self.member[b] {
                    let t = self.t(a, oi, stride);
                    out.push(xa + t * (xb - xa));
                } else if let Some((t1, t2)) = self.tongue(a, oi, stride) {
                    out.push(xa + t1 * (xb - xa));
                    out.push(xa + t2 * (xb - xa));
                }
            }
        }
        out
    }

    /// Fraction of the cell with lower corner `a` inside the set: the lattice's cell at
    /// `stride` 1, the every-`stride`-th-node sub-lattice's otherwise.
    pub fn cell_fraction(&self, a: usize, stride: usize) -> f64 {
        match self.grid.dims() {
            2 => self.square(a, stride),
            _ => self.cube(a, stride),
        }
    }

    /// The tongue on the edge from `a` along offset `oi`, `stride` fine edges long, in
    /// that edge's parameter: the one fine edge along it with a tongue, if its nodes all
    /// agree with `a` and no other fine edge has one.
    fn tongue(&self, a: usize, oi: usize, stride: usize) -> Option<(f64, f64)> {
        let tongues = self.tongues?;
        let n_off = offsets(self.grid).len();
        if stride == 1 {
            return tongues.get(&(a * n_off + oi)).copied();
        }
        let o = offsets(self.grid)[oi];
        let mut found = None;
        for k in 0..=stride {
            let i = step(self.grid, a, o, k).expect("a coarse edge's node");
            if self.member[i] != self.member[a] {
                return None;
            }
            if k == stride {
                break;
            }
            if let Some(&(t1, t2)) = tongues.get(&(i * n_off + oi)) {
                if found.is_some() {
                    return None;
                }
                let s = stride as f64;
                found = Some(((k as f64 + t1) / s, (k as f64 + t2) / s));
            }
        }
        found
    }

    /// Fraction of the square with lower corner `a` inside the set: the polygon through
    /// its corners inside and the crossings (a tongue's two among them) in order round
    /// the square.
    fn square(&self, a: usize, stride: usize) -> f64 {
        let g = self.grid;
        let c = [
            a,
            step(g, a, [1, 0, 0], stride).unwrap(),
            step(g, a, [1, 1, 0], stride).unwrap(),
            step(g, a, [0, 1, 0], stride).unwrap(),
        ];
        let inside = c.map(|i| self.member[i]);
        // Edge k runs from corner k to corner k+1: (its first node, offset, reversed).
        let edges = [
            (c[0], 0, false),
            (c[1], 1, false),
            (c[3], 0, true),
            (c[0], 1, true),
        ];
        let tongue = |k: usize| {
            let (from, oi, _) = edges[k];
            self.tongue(from, oi, stride)
        };
        let tongued = (0..4).any(|k| tongue(k).is_some());
        if !tongued && inside.iter().all(|&b| b) {
            return 1.0;
        }
        if !tongued && !inside.iter().any(|&b| b) {
            return 0.0;
        }
        const P: [[f64; 2]; 4] = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        let mut poly: Vec<[f64; 2]> = Vec::with_capacity(8);
        for k in 0..4 {
            let k1 = (k + 1) % 4;
            if inside[k] {
                poly.push(P[k]);
            }
            if inside[k] != inside[k1] {
                let (from, oi, rev) = edges[k];
                let t = self.t(from, oi, stride);
                let s = if rev { 1.0 - t } else { t };
                poly.push([
                    P[k][0] + s * (P[k1][0] - P[k][0]),
                    P[k][1] + s * (P[k1][1] - P[k][1]),
                ]);
            } else if let Some((t1, t2)) = tongue(k) {
                let rev = edges[k].2;
                let (s1, s2) = if rev { (1.0 - t2, 1.0 - t1) } else { (t1, t2) };
                for s in [s1, s2] {
                    poly.push([
                        P[k][0] + s * (P[k1][0] - P[k][0]),
                        P[k][1] + s * (P[k1][1] - P[k][1]),
                    ]);
                }
            }
        }
        if poly.len() < 3 {
            return 0.0;
        }
        let mut area = 0.0;
        for k in 0..poly.len() {
            let (p, q) = (poly[k], poly[(k + 1) % poly.len()]);
            area += p[0] * q[1] - q[0] * p[1];
        }
        0.5 * area.abs()
    }

    /// Fraction of the cube with lower corner `a` inside the set.
    fn cube(&self, a: usize, stride: usize) -> f64 {
        let g = self.grid;
        let corner = |v: [usize; 3]| step(g, a, v, stride).unwrap();
        let mut any = false;
        let mut all = true;
        for v in 0..8usize {
            let b = self.member[corner([v & 1, (v >> 1) & 1, v >> 2])];
            any |= b;
            all &= b;
        }
        if all {
            return 1.0;
        }
        if !any {
            return 0.0;
        }
        const PERMS: [[usize; 3]; 6] = [
            [0, 1, 2],
            [0, 2, 1],
            [1, 0, 2],
            [1, 2, 0],
            [2, 0, 1],
            [2, 1, 0],
        ];
        let mut total = 0.0;
        for p in PERMS {
            let mut v = [[0usize; 3]; 4];
            v[1][p[0]] = 1;
            v[2] = v[1];
            v[2][p[1]] = 1;
            v[3] = [1, 1, 1];
            total += self.tet(a, &v, stride) / 6.0;
        }
        total
    }

    /// Fraction of a Kuhn tetrahedron (vertices in cube coordinates, each vertex
    /// componentwise at most the next) inside the set.
    fn tet(&self, a: usize, v: &[[usize; 3]; 4], stride: usize) -> f64 {
        let g = self.grid;
        let node = |k: usize| step(g, a, v[k], stride).unwrap();
        let inside: [bool; 4] = std::array::from_fn(|k| self.member[node(k)]);
        let count = inside.iter().filter(|&&b| b).count();
        if count == 0 {
            return 0.0;
        }
        if count == 4 {
            return 1.0;
        }
        // Fraction of edge (j, k) from vertex j at which the set changes.
        let from = |j: usize, k: usize| -> f64 {
            let (lo, hi) = if j < k { (j, k) } else { (k, j) };
            let d = [0, 1, 2].map(|c| v[hi][c] - v[lo][c]);
            let t = self.t(node(lo), offset_index(g, d), stride);
            if j < k { t } else { 1.0 - t }
        };
        let lone = |want: bool| (0..4).find(|&k| inside[k] == want).unwrap();
        match count {
            1 => {
                let j = lone(true);
                (0..4).filter(|&k| k != j).map(|k| from(j, k)).product()
            }
            3 => {
                let j = lone(false);
                1.0 - (0..4)
                    .filter(|&k| k != j)
                    .map(|k| from(j, k))
                    .product::<f64>()
            }
            _ => {
                // Two in (i0, i1), two out (o0, o1): the prism between the triangles
                // (i0, i0->o0, i0->o1) and (i1, i1->o0, i1->o1).
                let ins: Vec<usize> = (0..4).filter(|&k| inside[k]).collect();
                let outs: Vec<usize> = (0..4).filter(|&k| !inside[k]).collect();
                let pos = |k: usize| v[k].map(|c| c as f64);
                let cut = |j: usize, k: usize| {
                    let (p, q, s) = (pos(j), pos(k), from(j, k));
                    [0, 1, 2].map(|c| p[c] + s * (q[c] - p[c]))
                };
                let a0 = pos(ins[0]);
                let a1 = cut(ins[0], outs[0]);
                let a2 = cut(ins[0], outs[1]);
                let b0 = pos(ins[1]);
                let b1 = cut(ins[1], outs[0]);
                let b2 = cut(ins[1], outs[1]);
                let vol = tet_volume(&a0, &a1, &a2, &b0)
                    + tet_volume(&a1, &a2, &b0, &b1)
                    + tet_volume(&a2, &b0, &b1, &b2);
                let whole = tet_volume(&pos(0), &pos(1), &pos(2), &pos(3));
                vol / whole
            }
        }
    }
}

fn tet_volume(a: &[f64; 3], b: &[f64; 3], c: &[f64; 3], d: &[f64; 3]) -> f64 {
    let u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    let v = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
    let w = [d[0] - a[0], d[1] - a[1], d[2] - a[2]];
    (u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0])
        + u[2] * (v[0] * w[1] - v[1] * w[0]))
        .abs()
        / 6.0
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Space;

    /// A 5 x 5 planar lattice of unit spacing.
    fn grid() -> Grid {
        Grid {
            space: Space::Planar,
            resolution: 5,
            lower: nalgebra::Vector3::zeros(),
            cell: 1.0,
        }
    }

    /// A 3 x 3 block of member nodes (2 to 4 on each axis of a 7 x 7 lattice), its
    /// boundary half-way between nodes: the lattice and the nested every-other-node
    /// sub-lattice see the square with cut corners (9 - 4 / 8); a sub-lattice starting
    /// at node 1 on one axis sees two member nodes (a 3 x 2 rectangle with cut ends),
    /// and on both axes one (a diamond of half-diagonal 1.5).
    #[test]
    fn each_sub_lattice_of_every_other_node_measures_its_own_nodes() {
        let g = Grid {
            resolution: 7,
            ..grid()
        };
        let member: Vec<bool> = (0..g.len())
            .map(|i| g.coords(i)[..2].iter().all(|c| (2..=4).contains(c)))
            .collect();
        let crossings = Crossings::new();
        let f = Field {
            grid: &g,
            member: &member,
            crossings: &crossings,
            tongues: None,
        };
        assert!((f.measure(1) - 8.5).abs() < 1e-12, "{}", f.measure(1));
        for (origin, expected) in [(0, 8.5), (1, 7.5), (2, 7.5), (3, 4.5)] {
            let m = f.measure_from(2, origin);
            assert!((m - expected).abs() < 1e-12, "origin {origin}: {m}");
        }
        assert_eq!(f.measure_from(2, 0), f.measure(2));
    }

    /// A strip of the set between x = 1.2 and 1.6 with no node in it, as tongues on the
    /// x edges from node (1, y): every stride measures it whole (0.4 x 4), since each
    /// coarse edge takes the tongue of the fine edge along it.
    #[test]
    fn a_strip_of_tongues_is_measured_alike_at_every_stride() {
        let g = grid();
        let member = vec![false; g.len()];
        let crossings = Crossings::new();
        let n_off = offsets(&g).len();
        let tongues: Tongues = (0..5)
            .map(|y| (g.index(1, y, 0) * n_off, (0.2, 0.6)))
            .collect();
        let f = Field {
            grid: &g,
            member: &member,
            crossings: &crossings,
            tongues: Some(&tongues),
        };
        for stride in [1, 2, 4] {
            assert!(
                (f.measure(stride) - 1.6).abs() < 1e-12,
                "stride {stride}: {}",
                f.measure(stride)
            );
        }
        // The coarse edge from node (0, 0) two fine edges long: the tongue of its second.
        let (t1, t2) = f.tongue(0, 0, 2).unwrap();
        assert!((t1 - 0.6).abs() < 1e-15 && (t2 - 0.8).abs() < 1e-15);
        assert_eq!(f.tongue(g.index(2, 0, 0), 0, 2), None);
    }

    /// A coarse edge takes no tongue when a node along it differs (the set crosses the
    /// edge at the node instead) or when two fine edges along it have one.
    #[test]
    fn a_coarse_edge_takes_one_tongue_or_none() {
        let g = grid();
        let n_off = offsets(&g).len();
        let crossings = Crossings::new();
        let mut member = vec![false; g.len()];
        let one: Tongues = [(g.index(1, 0, 0) * n_off, (0.2, 0.6))].into();
        member[g.index(1, 0, 0)] = true;
        let f = Field {
            grid: &g,
            member: &member,
            crossings: &crossings,
            tongues: Some(&one),
        };
        assert_eq!(f.tongue(0, 0, 2), None);
        let member = vec![false; g.len()];
        let two: Tongues = [(0, (0.1, 0.3)), (g.index(1, 0, 0) * n_off, (0.2, 0.6))].into();
        let f = Field {
            grid: &g,
            member: &member,
            crossings: &crossings,
            tongues: Some(&two),
        };
        assert_eq!(f.tongue(0, 0, 2), None);
        assert_eq!(f.tongue(0, 0, 1), Some((0.1, 0.3)));
    }
}
