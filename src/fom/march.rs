//! Measures from node membership and edge crossings: marching squares in the plane (the
//! polygon cut from each square by the crossings on its four edges), marching
//! tetrahedra in space (each cube split into six Kuhn tetrahedra along its main
//! diagonal). The boundary is piecewise linear through the crossings, so a smooth
//! boundary's measure is off by O(h^2), and it moves continuously with the crossings.
//!
//! In the plane, a chord of W0's boundary (arcs of circles about the joints, for a
//! planar arm) also takes the circular segment between it and the arc through its
//! neighbouring chords' far ends (`Field::arc`, signed: added where the set is convex,
//! taken off where it is concave), and so does a chord of another set where it runs
//! along W0's boundary ([`Arcs`]). The polygon alone loses about L^3 kappa / 12 on each
//! chord of length L, 2 pi L^2 / 12 round a circle, always the same way: with the arcs,
//! a disc's measure is exact but for its crossings' errors (unit tests). Other
//! boundaries (obstacle faces, shadow rays, clearance boundaries with their corners)
//! keep the polygon: their O(h^2) error changes sign along them, and the level
//! differences of the error estimate measure it.
//!
//! `stride` 1 measures on the lattice, 2 on every other node, 4 on every fourth (the
//! coarse levels of the error estimate), whose crossings come from the fine ones: a
//! coarse edge is two edges of the next finer level, and the set changes on exactly
//! one of them.

use super::edges::{Crossings, Tongues, offset_index, offsets, step};
use super::grid::Grid;

/// The shortest distance (square edges) from a chord's end to the boundary point next
/// to it that `Field::arc` takes for the arc's curvature (`Field::neighbour_chord`).
const NEIGHBOUR_SPAN: f64 = 0.25;
/// The most squares `Field::neighbour_chord` walks along the boundary for it.
const NEIGHBOUR_STEPS: usize = 3;

/// The six Kuhn tetrahedra of the unit cube, along its main diagonal (vertices in cube
/// coordinates, each componentwise at most the next): one per order of the axes.
const KUHN: [[[usize; 3]; 4]; 6] = {
    const ORDERS: [[usize; 3]; 6] = [
        [0, 1, 2],
        [0, 2, 1],
        [1, 0, 2],
        [1, 2, 0],
        [2, 0, 1],
        [2, 1, 0],
    ];
    let mut out = [[[0usize; 3]; 4]; 6];
    let mut i = 0;
    while i < 6 {
        let p = ORDERS[i];
        out[i][1][p[0]] = 1;
        out[i][2] = out[i][1];
        out[i][2][p[1]] = 1;
        out[i][3] = [1, 1, 1];
        i += 1;
    }
    out
};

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
    /// Which chords take the arc over them (`square`).
    pub arcs: Arcs<'a>,
}

/// Which of a set's chords are taken as chords of a smooth arc (`Field::square`).
#[derive(Clone, Copy)]
pub(super) enum Arcs<'a> {
    /// None: the polygon alone.
    None,
    /// Every chord (the set's boundary is W0's).
    All,
    /// Those whose two ends are also crossings of W0 (its membership and crossings):
    /// W0's boundary where the set shares it.
    Shared(&'a [bool], &'a Crossings),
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

    /// The set's boundary in space from nodes `stride` apart (base frame, m): in every
    /// Kuhn tetrahedron whose corners differ, the triangle or the two triangles through
    /// its crossings that [`Self::measure`] cuts it by (a quadrilateral split along the
    /// diagonal its prism takes), each with its vertices counter-clockwise seen from
    /// outside the set (the normal points out). Neighbouring tetrahedra share their
    /// crossings, so where the set stays off the lattice's faces the surface is closed
    /// and the volume it encloses is `measure(stride)`, to rounding. Empty in the plane.
    /// With each triangle, for each of its vertices the node at the set's end of the
    /// edge the vertex lies on.
    pub fn surface(&self, stride: usize) -> Vec<([nalgebra::Vector3<f64>; 3], [usize; 3])> {
        let g = self.grid;
        let mut out = Vec::new();
        if g.dims() != 3 {
            return out;
        }
        let span = |d: usize| g.sub_lattice_span(stride, 0, d);
        for iz in (span(2).0..span(2).1).step_by(stride) {
            for iy in (span(1).0..span(1).1).step_by(stride) {
                for ix in (span(0).0..span(0).1).step_by(stride) {
                    let a = g.index(ix, iy, iz);
                    for tet in &KUHN {
                        self.tet_surface(a, tet, stride, &mut out);
                    }
                }
            }
        }
        out
    }

    /// The piece of the set's boundary in one Kuhn tetrahedron (as [`Self::tet`] cuts
    /// it), oriented out of the set. Each crossing is placed from its edge's two nodes
    /// alone, so that every tetrahedron around an edge puts it at the same bits.
    fn tet_surface(
        &self,
        a: usize,
        v: &[[usize; 3]; 4],
        stride: usize,
        out: &mut Vec<([nalgebra::Vector3<f64>; 3], [usize; 3])>,
    ) {
        let g = self.grid;
        let node = |k: usize| step(g, a, v[k], stride).unwrap();
        let inside: [bool; 4] = std::array::from_fn(|k| self.member[node(k)]);
        let count = inside.iter().filter(|&&b| b).count();
        if count == 0 || count == 4 {
            return;
        }
        let cut = |j: usize, k: usize| {
            let (lo, hi) = if j < k { (j, k) } else { (k, j) };
            let d = [0, 1, 2].map(|c| v[hi][c] - v[lo][c]);
            let t = self.t(node(lo), offset_index(g, d), stride);
            let (p, q) = (g.centre(node(lo)), g.centre(node(hi)));
            let inner = if inside[j] { node(j) } else { node(k) };
            (p + t * (q - p), inner)
        };
        let ins: Vec<usize> = (0..4).filter(|&k| inside[k]).collect();
        let outs: Vec<usize> = (0..4).filter(|&k| !inside[k]).collect();
        let mean = |ks: &[usize]| {
            ks.iter()
                .map(|&k| g.centre(node(k)))
                .sum::<nalgebra::Vector3<f64>>()
                / ks.len() as f64
        };
        // Outward: from the inside corners towards the outside ones.
        let outward = mean(&outs) - mean(&ins);
        let mut push = |v: [(nalgebra::Vector3<f64>, usize); 3]| {
            let t = v.map(|(p, _)| p);
            let n = (t[1] - t[0]).cross(&(t[2] - t[0]));
            let order = if n.dot(&outward) < 0.0 {
                [0, 2, 1]
            } else {
                [0, 1, 2]
            };
            out.push((order.map(|k| v[k].0), order.map(|k| v[k].1)));
        };
        match count {
            1 | 3 => {
                let j = if count == 1 { ins[0] } else { outs[0] };
                let k: Vec<usize> = (0..4).filter(|&k| k != j).collect();
                push([cut(j, k[0]), cut(j, k[1]), cut(j, k[2])]);
            }
            _ => {
                // `tet`'s prism: its quadrilateral face (a1, a2, b2, b1), split along
                // a2-b1 as the prism's tetrahedra split it.
                let a1 = cut(ins[0], outs[0]);
                let a2 = cut(ins[0], outs[1]);
                let b1 = cut(ins[1], outs[0]);
                let b2 = cut(ins[1], outs[1]);
                push([a1, a2, b1]);
                push([a2, b2, b1]);
            }
        }
    }

    /// The set in the plane as [`Self::measure`] cuts it from nodes `stride` apart: the
    /// lower corner nodes of the squares wholly inside it, and the polygon of every
    /// square its boundary crosses (base frame, m, counter-clockwise), each chord that
    /// takes an arc in the measure drawn as that arc through [`ARC_POINTS`] points between
    /// its ends. The squares' and the polygons' areas sum to `measure(stride)` but for
    /// the arcs' sampling (unit tests). Empty in space.
    pub fn regions(&self, stride: usize) -> Regions {
        let g = self.grid;
        let mut out = Regions::default();
        if g.dims() != 2 {
            return out;
        }
        let span = |d: usize| g.sub_lattice_span(stride, 0, d);
        let side = g.cell * stride as f64;
        for iy in (span(1).0..span(1).1).step_by(stride) {
            for ix in (span(0).0..span(0).1).step_by(stride) {
                let a = g.index(ix, iy, 0);
                let poly = match self.polygon(a, stride) {
                    Shape::Full => {
                        out.full.push(a);
                        continue;
                    }
                    Shape::Empty => continue,
                    Shape::Cut(p) => p,
                };
                let o = g.centre(a);
                let world = |p: [f64; 2]| [o.x + side * p[0], o.y + side * p[1]];
                let mut outline = Vec::with_capacity(poly.len + 2 * ARC_POINTS);
                for i in 0..poly.len {
                    let j = (i + 1) % poly.len;
                    outline.push(world(poly.pts[i]));
                    let (Tag::Crossing(ki), Tag::Crossing(kj)) = (poly.tags[i], poly.tags[j])
                    else {
                        continue;
                    };
                    if ki == kj || !(self.takes_arc(a, stride, ki) && self.takes_arc(a, stride, kj))
                    {
                        continue;
                    }
                    let (b, c) = (poly.pts[i], poly.pts[j]);
                    let kappa = self.arc_curvature(a, stride, b, c, ki, kj);
                    outline.extend(arc_points(b, c, kappa).into_iter().map(world));
                }
                out.cut.push(outline);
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

    /// The part of the square with lower corner `a` inside the set: the polygon through
    /// its corners inside and the crossings (a tongue's two among them) in order round
    /// the square (counter-clockwise, the set on the left of each side), in the square's
    /// coordinates (0 to 1 on each axis).
    fn polygon(&self, a: usize, stride: usize) -> Shape {
        let g = self.grid;
        let c = [
            a,
            step(g, a, [1, 0, 0], stride).unwrap(),
            step(g, a, [1, 1, 0], stride).unwrap(),
            step(g, a, [0, 1, 0], stride).unwrap(),
        ];
        let inside = c.map(|i| self.member[i]);
        let edges = square_edges(&c);
        let tongue = |k: usize| {
            let (from, oi, _) = edges[k];
            self.tongue(from, oi, stride)
        };
        let tongued = (0..4).any(|k| tongue(k).is_some());
        if !tongued && inside.iter().all(|&b| b) {
            return Shape::Full;
        }
        if !tongued && !inside.iter().any(|&b| b) {
            return Shape::Empty;
        }
        const P: [[f64; 2]; 4] = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        let along = |k: usize, s: f64| {
            let k1 = (k + 1) % 4;
            [
                P[k][0] + s * (P[k1][0] - P[k][0]),
                P[k][1] + s * (P[k1][1] - P[k][1]),
            ]
        };
        let mut poly = Polygon::default();
        for k in 0..4 {
            if inside[k] {
                poly.push(P[k], Tag::Corner);
            }
            if inside[k] != inside[(k + 1) % 4] {
                let (from, oi, rev) = edges[k];
                let t = self.t(from, oi, stride);
                poly.push(along(k, if rev { 1.0 - t } else { t }), Tag::Crossing(k));
            } else if let Some((t1, t2)) = tongue(k) {
                let rev = edges[k].2;
                let (s1, s2) = if rev { (1.0 - t2, 1.0 - t1) } else { (t1, t2) };
                poly.push(along(k, s1), Tag::Tongue);
                poly.push(along(k, s2), Tag::Tongue);
            }
        }
        if poly.len < 3 {
            return Shape::Empty;
        }
        Shape::Cut(poly)
    }

    /// Fraction of the square with lower corner `a` inside the set: its polygon's area
    /// plus, on each chord of the boundary across it, the circular segment between the
    /// chord and the arc through the neighbouring chords' far ends (`arc`). Marching
    /// alone cuts each arc's segment off a convex boundary (and adds it on a concave
    /// one): about L^3 kappa / 12 a chord of length L, 2 pi L^2 / 12 round a circle,
    /// the whole of its O(h^2) error, biased one way.
    fn square(&self, a: usize, stride: usize) -> f64 {
        let poly = match self.polygon(a, stride) {
            Shape::Full => return 1.0,
            Shape::Empty => return 0.0,
            Shape::Cut(p) => p,
        };
        let n = poly.len;
        let mut area = 0.0;
        for k in 0..n {
            let (p, q) = (poly.pts[k], poly.pts[(k + 1) % n]);
            area += p[0] * q[1] - q[0] * p[1];
        }
        let mut segments = 0.0;
        for (b, c, kb, kc) in poly.chords() {
            if self.takes_arc(a, stride, kb) && self.takes_arc(a, stride, kc) {
                segments += self.arc(a, stride, b, c, kb, kc);
            }
        }
        0.5 * area.abs() + segments
    }

    /// Whether a chord's end on edge `k` of the square with lower corner `a` is on an
    /// arc (`Arcs`).
    fn takes_arc(&self, a: usize, stride: usize, k: usize) -> bool {
        match self.arcs {
            Arcs::None => false,
            Arcs::All => true,
            Arcs::Shared(member, crossings) => {
                let g = self.grid;
                let corners = [
                    a,
                    step(g, a, [1, 0, 0], stride).unwrap(),
                    step(g, a, [1, 1, 0], stride).unwrap(),
                    step(g, a, [0, 1, 0], stride).unwrap(),
                ];
                let (from, oi, _) = square_edges(&corners)[k];
                let to = step(g, from, offsets(g)[oi], stride).unwrap();
                if member[from] == member[to] {
                    return false;
                }
                let reach = Field {
                    grid: g,
                    member,
                    crossings,
                    tongues: None,
                    arcs: Arcs::None,
                };
                reach.t(from, oi, stride) == self.t(from, oi, stride)
            }
        }
    }

    /// The signed segment between the chord from `b` (on the square's edge `kb`) to
    /// `c` (on edge `kc`) and the arc of the boundary over it, in square measures:
    /// positive where the boundary turns left (towards the set, which lies on the left
    /// of the chord), so that the arc bulges out of the polygon. The arc's curvature is
    /// the mean of the circles through (a, b, c) and (b, c, d), where a and d are the
    /// boundary's next points beyond b and c (`neighbour_chord`: the far ends of the
    /// chords across `kb` and `kc` in the neighbouring squares, or further on where
    /// those are short), each weighted by its distance from b or c (a short chord's
    /// direction is mostly its crossings' bisection error). 0 where neither side has
    /// one (the lattice's border, a tongue).
    fn arc(&self, a: usize, stride: usize, b: [f64; 2], c: [f64; 2], kb: usize, kc: usize) -> f64 {
        segment(dist(b, c), self.arc_curvature(a, stride, b, c, kb, kc))
    }

    /// The signed curvature (1 / square side; positive turning left) of the arc `arc`
    /// lays over the chord from `b` to `c`: the chords' Menger curvatures with their
    /// neighbours, weighted by the neighbours' lengths (0 without neighbours).
    fn arc_curvature(
        &self,
        a: usize,
        stride: usize,
        b: [f64; 2],
        c: [f64; 2],
        kb: usize,
        kc: usize,
    ) -> f64 {
        let before = self.neighbour_chord(a, stride, kb, false, b);
        let after = self.neighbour_chord(a, stride, kc, true, c);
        let mut weight = 0.0;
        let mut sum = 0.0;
        if let Some(p) = before {
            let w = dist(p, b);
            sum += w * menger(p, b, c);
            weight += w;
        }
        if let Some(d) = after {
            let w = dist(c, d);
            sum += w * menger(b, c, d);
            weight += w;
        }
        if weight <= 0.0 {
            return 0.0;
        }
        sum / weight
    }

    /// The point of the boundary next to `a`'s chord across its edge `k` (in `a`'s
    /// square coordinates): the far end of the chord that meets it on that edge in the
    /// neighbouring square, the chord leaving the edge if `leaving` (the boundary runs
    /// on from `a` into it), the one arriving otherwise. Where that end lies within
    /// [`NEIGHBOUR_SPAN`] of `end` (`a`'s chord's end on `k`), the walk goes on along
    /// the boundary into the next square, at most [`NEIGHBOUR_STEPS`] squares: a
    /// boundary through a node, or grazing one, leaves a chord a bisection bracket long
    /// beside it, whose direction is its crossings' rounding. None at the lattice's
    /// border or where the boundary's next end is a tongue's.
    fn neighbour_chord(
        &self,
        a: usize,
        stride: usize,
        k: usize,
        leaving: bool,
        end: [f64; 2],
    ) -> Option<[f64; 2]> {
        let g = self.grid;
        let [mut ix, mut iy, _] = g.coords(a);
        let (mut edge, mut shift) = (k, [0.0, 0.0]);
        let mut found = None;
        for _ in 0..NEIGHBOUR_STEPS {
            let (nx, ny, dx, dy) = match edge {
                0 if iy >= stride => (ix, iy - stride, 0.0, -1.0),
                1 => (ix + stride, iy, 1.0, 0.0),
                2 => (ix, iy + stride, 0.0, 1.0),
                3 if ix >= stride => (ix - stride, iy, -1.0, 0.0),
                _ => return found,
            };
            if nx + stride >= g.resolution || ny + stride >= g.resolution {
                return found;
            }
            let Shape::Cut(poly) = self.polygon(g.index(nx, ny, 0), stride) else {
                return found;
            };
            let shared = (edge + 2) % 4;
            let Some((far, next)) = poly.chords().find_map(|(p, q, kp, kq)| {
                if leaving {
                    (kp == shared).then_some((q, kq))
                } else {
                    (kq == shared).then_some((p, kp))
                }
            }) else {
                return found;
            };
            shift = [shift[0] + dx, shift[1] + dy];
            let point = [far[0] + shift[0], far[1] + shift[1]];
            found = Some(point);
            if dist(point, end) >= NEIGHBOUR_SPAN {
                break;
            }
            (ix, iy, edge) = (nx, ny, next);
        }
        found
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
        KUHN.iter()
            .fold(0.0, |total, v| total + self.tet(a, v, stride) / 6.0)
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

/// The edges of a square with corners `c` (counter-clockwise from the lower one): edge k
/// runs from corner k to corner k + 1, as (its first node, offset, reversed).
fn square_edges(c: &[usize; 4]) -> [(usize, usize, bool); 4] {
    [
        (c[0], 0, false),
        (c[1], 1, false),
        (c[3], 0, true),
        (c[0], 1, true),
    ]
}

/// What of a square is inside a set. Returned by value and never stored.
#[allow(clippy::large_enum_variant)]
enum Shape {
    Empty,
    Full,
    Cut(Polygon),
}

/// What a polygon's vertex is on the square.
#[derive(Clone, Copy, Default, PartialEq)]
enum Tag {
    #[default]
    Corner,
    /// The crossing on edge k (from corner k to corner k + 1).
    Crossing(usize),
    /// One end of a tongue.
    Tongue,
}

/// The part of a square inside a set: at most its four corners and two points on each
/// edge, counter-clockwise.
#[derive(Default)]
struct Polygon {
    pts: [[f64; 2]; 12],
    tags: [Tag; 12],
    len: usize,
}

impl Polygon {
    fn push(&mut self, p: [f64; 2], tag: Tag) {
        self.pts[self.len] = p;
        self.tags[self.len] = tag;
        self.len += 1;
    }

    /// The sides across the square: (from, to, from's edge, to's edge), each between
    /// crossings on two different edges, the set on its left.
    fn chords(&self) -> impl Iterator<Item = ([f64; 2], [f64; 2], usize, usize)> + '_ {
        (0..self.len).filter_map(|i| {
            let j = (i + 1) % self.len;
            match (self.tags[i], self.tags[j]) {
                (Tag::Crossing(ki), Tag::Crossing(kj)) if ki != kj => {
                    Some((self.pts[i], self.pts[j], ki, kj))
                }
                _ => None,
            }
        })
    }
}

fn dist(p: [f64; 2], q: [f64; 2]) -> f64 {
    (q[0] - p[0]).hypot(q[1] - p[1])
}

/// Signed curvature of the circle through p, q, r (positive turning left at q), 0 where
/// two of them coincide.
fn menger(p: [f64; 2], q: [f64; 2], r: [f64; 2]) -> f64 {
    let cross = (q[0] - p[0]) * (r[1] - q[1]) - (q[1] - p[1]) * (r[0] - q[0]);
    let d = dist(p, q) * dist(q, r) * dist(p, r);
    if d > 0.0 { 2.0 * cross / d } else { 0.0 }
}

/// Points drawn between a chord's ends on the arc over it.
pub const ARC_POINTS: usize = 6;

/// A planar set as drawn ([`Field::regions`]).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Regions {
    /// Lower corner nodes of the squares wholly inside the set.
    pub full: Vec<usize>,
    /// The polygons cut from the squares the boundary crosses (m, counter-clockwise).
    pub cut: Vec<Vec<[f64; 2]>>,
}

/// The area (m^2) of `full` whole squares `side` (m) wide and the polygons `cut`.
pub fn drawn_area(full: usize, cut: &[Vec<[f64; 2]>], side: f64) -> f64 {
    full as f64 * side * side + cut.iter().map(|p| polygon_area(p)).sum::<f64>()
}

/// The signed area of a polygon (positive counter-clockwise), by the shoelace formula.
fn polygon_area(p: &[[f64; 2]]) -> f64 {
    let n = p.len();
    0.5 * (0..n)
        .map(|k| p[k][0] * p[(k + 1) % n][1] - p[(k + 1) % n][0] * p[k][1])
        .sum::<f64>()
}

/// [`ARC_POINTS`] points strictly between `b` and `c` on the circular arc of signed
/// curvature `kappa` over the chord (at most a half circle, as [`segment`] takes it):
/// to the chord's right where `kappa` > 0 (a counter-clockwise outline turning left
/// bulges out), to its left where it is negative.
fn arc_points(b: [f64; 2], c: [f64; 2], kappa: f64) -> Vec<[f64; 2]> {
    let l = dist(b, c);
    let x = (0.5 * l * kappa.abs()).min(1.0);
    if l <= 0.0 || x <= 0.0 {
        return Vec::new();
    }
    let r = 0.5 * l / x;
    let (dx, dy) = ((c[0] - b[0]) / l, (c[1] - b[1]) / l);
    // The right-hand normal, turned to the arc's side.
    let (nx, ny) = (dy * kappa.signum(), -dx * kappa.signum());
    let base = (r * r - 0.25 * l * l).max(0.0).sqrt();
    (1..=ARC_POINTS)
        .map(|k| {
            let u = k as f64 / (ARC_POINTS + 1) as f64;
            let along = (u - 0.5) * l;
            let h = (r * r - along * along).max(0.0).sqrt() - base;
            [b[0] + u * l * dx + h * nx, b[1] + u * l * dy + h * ny]
        })
        .collect()
}

/// Signed area between a chord of length `l` and the circular arc of curvature `kappa`
/// over it (at most a half disc): R^2 (phi - sin phi) / 2, phi the arc's angle.
fn segment(l: f64, kappa: f64) -> f64 {
    let x = (0.5 * l * kappa.abs()).min(1.0);
    let area = if x < 1e-4 {
        l * l * l * kappa.abs() / 12.0
    } else {
        let phi = 2.0 * x.asin();
        let r = 0.5 * l / x;
        0.5 * r * r * (phi - phi.sin())
    };
    area.copysign(kappa)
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
            arcs: Arcs::None,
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
            arcs: Arcs::All,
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
            arcs: Arcs::All,
        };
        assert_eq!(f.tongue(0, 0, 2), None);
        let member = vec![false; g.len()];
        let two: Tongues = [(0, (0.1, 0.3)), (g.index(1, 0, 0) * n_off, (0.2, 0.6))].into();
        let f = Field {
            grid: &g,
            member: &member,
            crossings: &crossings,
            tongues: Some(&two),
            arcs: Arcs::All,
        };
        assert_eq!(f.tongue(0, 0, 2), None);
        assert_eq!(f.tongue(0, 0, 1), Some((0.1, 0.3)));
    }

    /// The lattice of `grid()`'s spacing, `n` nodes per axis, with the disc of radius
    /// `r` about (cx, cy) as the set and its exact crossings.
    fn disc(n: usize, cx: f64, cy: f64, r: f64) -> (Grid, Vec<bool>, Crossings) {
        let g = Grid {
            resolution: n,
            ..grid()
        };
        let inside = |x: &nalgebra::Vector3<f64>| (x.x - cx).hypot(x.y - cy) < r;
        let member: Vec<bool> = (0..g.len()).map(|i| inside(&g.centre(i))).collect();
        let n_off = offsets(&g).len();
        let mut crossings = Crossings::new();
        for a in 0..g.len() {
            for (oi, &o) in offsets(&g).iter().enumerate() {
                let Some(b) = step(&g, a, o, 1) else { continue };
                if member[a] == member[b] {
                    continue;
                }
                // |xa + t (xb - xa) - c| = r, the root in [0, 1].
                let (xa, xb) = (g.centre(a), g.centre(b));
                let (dx, dy) = (xb.x - xa.x, xb.y - xa.y);
                let (px, py) = (xa.x - cx, xa.y - cy);
                let (qa, qb, qc) = (
                    dx * dx + dy * dy,
                    2.0 * (px * dx + py * dy),
                    px * px + py * py - r * r,
                );
                let root = (qb * qb - 4.0 * qa * qc).sqrt();
                let t = [(-qb - root) / (2.0 * qa), (-qb + root) / (2.0 * qa)]
                    .into_iter()
                    .find(|t| (0.0..=1.0).contains(t))
                    .unwrap();
                crossings.insert(a * n_off + oi, t);
            }
        }
        (g, member, crossings)
    }

    /// Two overlapping balls on a spatial lattice of unit spacing, `n` nodes per axis,
    /// with their exact crossings (the root on each edge of the sphere it leaves by).
    fn two_balls(n: usize) -> (Grid, Vec<bool>, Crossings) {
        // Off the origin and not of unit spacing, so that crossings are placed with
        // rounding.
        let g = Grid {
            space: Space::Spatial,
            resolution: n,
            lower: nalgebra::Vector3::new(-1.3, 0.2, -0.9),
            cell: 0.9,
        };
        let balls = [([8.3, 9.1, 8.7], 5.2), ([13.1, 10.4, 11.9], 4.1)];
        let inside = |x: &nalgebra::Vector3<f64>| {
            balls.iter().any(|(c, r)| {
                ((x.x - c[0]).powi(2) + (x.y - c[1]).powi(2) + (x.z - c[2]).powi(2)).sqrt() < *r
            })
        };
        let member: Vec<bool> = (0..g.len()).map(|i| inside(&g.centre(i))).collect();
        let n_off = offsets(&g).len();
        let mut crossings = Crossings::new();
        for a in 0..g.len() {
            for (oi, &o) in offsets(&g).iter().enumerate() {
                let Some(b) = step(&g, a, o, 1) else { continue };
                if member[a] == member[b] {
                    continue;
                }
                let (xa, xb) = (g.centre(a), g.centre(b));
                // The first point along the edge where membership flips, by bisection.
                let (mut lo, mut hi) = (0.0, 1.0);
                for _ in 0..60 {
                    let mid = 0.5 * (lo + hi);
                    if inside(&(xa + mid * (xb - xa))) == member[a] {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                crossings.insert(a * n_off + oi, 0.5 * (lo + hi));
            }
        }
        (g, member, crossings)
    }

    /// The marched surface is closed (every edge in two triangles, once each way), its
    /// normals point out, and it encloses what the set measures, at every stride.
    #[test]
    fn the_surface_is_closed_and_encloses_the_measure() {
        let (g, member, crossings) = two_balls(23);
        let field = Field {
            grid: &g,
            member: &member,
            crossings: &crossings,
            tongues: None,
            arcs: Arcs::None,
        };
        for stride in [1, 2, 4] {
            let marched = field.surface(stride);
            for (t, nodes) in &marched {
                for k in 0..3 {
                    assert!(
                        member[nodes[k]],
                        "stride {stride}: a vertex's node is outside"
                    );
                    let d = (t[k] - g.centre(nodes[k])).norm();
                    assert!(
                        d <= 3f64.sqrt() * g.cell * stride as f64 + 1e-12,
                        "stride {stride}: a far node"
                    );
                }
            }
            let tris: Vec<_> = marched.into_iter().map(|(t, _)| t).collect();
            assert!(
                tris.len() > 100,
                "stride {stride}: {} triangles",
                tris.len()
            );
            let key = |p: &nalgebra::Vector3<f64>| [p.x, p.y, p.z].map(f64::to_bits);
            let mut edges = std::collections::HashMap::new();
            for t in &tris {
                for k in 0..3 {
                    let (p, q) = (key(&t[k]), key(&t[(k + 1) % 3]));
                    *edges.entry((p, q)).or_insert(0i32) += 1;
                }
            }
            for (&(p, q), &n) in &edges {
                assert_eq!(n, 1, "stride {stride}: a directed edge taken {n} times");
                assert_eq!(
                    edges.get(&(q, p)),
                    Some(&1),
                    "stride {stride}: an open edge"
                );
            }
            let enclosed: f64 = tris
                .iter()
                .map(|t| t[0].dot(&t[1].cross(&t[2])) / 6.0)
                .sum();
            let measured = field.measure(stride);
            assert!(
                (enclosed - measured).abs() <= 1e-10 * measured,
                "stride {stride}: encloses {enclosed}, measures {measured}"
            );
            // Out of the set: the normals of the first ball's far side point away from
            // its centre.
            let c = nalgebra::Vector3::new(8.3, 9.1, 8.7);
            for t in tris.iter().filter(|t| t[0].x < 6.0) {
                let n = (t[1] - t[0]).cross(&(t[2] - t[0]));
                assert!(
                    n.dot(&(t[0] - c)) > 0.0,
                    "stride {stride}: an inward normal"
                );
            }
        }
    }

    /// A disc's chords lose its segments (about 2 pi L^2 / 12 of a cell measure round
    /// it); with the arcs over them the measure is within 1e-4 of pi r^2, at every
    /// stride, and at least 50 times closer than the polygon alone.
    #[test]
    fn arcs_over_a_disc_s_chords_restore_its_area() {
        let (cx, cy, r) = (16.3, 15.8, 10.7);
        let (g, member, crossings) = disc(33, cx, cy, r);
        let exact = std::f64::consts::PI * r * r;
        let field = |arcs| Field {
            grid: &g,
            member: &member,
            crossings: &crossings,
            tongues: None,
            arcs,
        };
        for stride in [1, 2, 4] {
            let with = field(Arcs::All).measure(stride) - exact;
            let without = field(Arcs::None).measure(stride) - exact;
            assert!(
                without < 0.0,
                "stride {stride}: the polygon is inside the disc"
            );
            assert!(
                with.abs() < 1e-4 * exact && with.abs() * 50.0 < without.abs(),
                "stride {stride}: {with} with arcs, {without} without"
            );
        }
    }

    /// What a planar set is drawn as is what it measures: the full squares and the cut
    /// polygons sum to `measure` exactly without arcs, and with them (sampled by
    /// `ARC_POINTS` points) to within 5 % of what the arcs add; the crossings and the
    /// arcs' points lie on the disc's circle to 4e-3 of a cell per stride, and so do the
    /// hole's, whose arcs bend inwards.
    #[test]
    fn planar_regions_draw_what_is_measured() {
        let (cx, cy, r) = (16.3, 15.8, 10.7);
        let (g, member, crossings) = disc(33, cx, cy, r);
        let outside: Vec<bool> = member.iter().map(|&b| !b).collect();
        let area =
            |r: &Regions, stride: usize| drawn_area(r.full.len(), &r.cut, g.cell * stride as f64);
        for set in [&member, &outside] {
            let field = |arcs| Field {
                grid: &g,
                member: set,
                crossings: &crossings,
                tongues: None,
                arcs,
            };
            for stride in [1, 2, 4] {
                let (with, without) = (field(Arcs::All), field(Arcs::None));
                let plain = area(&without.regions(stride), stride);
                assert!(
                    (plain - without.measure(stride)).abs() < 1e-9,
                    "stride {stride}: {plain} vs {}",
                    without.measure(stride)
                );
                let arcs = with.measure(stride) - without.measure(stride);
                let drawn = area(&with.regions(stride), stride) - plain;
                assert!(
                    arcs.abs() > 0.0 && (drawn - arcs).abs() < 0.05 * arcs.abs(),
                    "stride {stride}: the arcs add {arcs}, drawn {drawn}"
                );
                // Every drawn point but the lattice's nodes (at half-integer coordinates
                // here) is a crossing or on an arc: on the circle.
                let node = |x: f64| (x - x.floor() - 0.5).abs() < 1e-12;
                let worst = with
                    .regions(stride)
                    .cut
                    .iter()
                    .flatten()
                    .filter(|p| !(node(p[0]) && node(p[1])))
                    .map(|p| ((p[0] - cx).hypot(p[1] - cy) - r).abs())
                    .fold(0.0, f64::max);
                assert!(worst < 4e-3 * stride as f64, "stride {stride}: {worst}");
            }
        }
    }

    /// A hole's chords cut into it: the arcs take the segments back off (the measure of
    /// the lattice's square less the disc), and a straight boundary takes none.
    #[test]
    fn arcs_bend_the_right_way_and_not_at_all_on_a_line() {
        let (cx, cy, r) = (10.2, 9.9, 6.1);
        let (g, member, crossings) = disc(21, cx, cy, r);
        let outside: Vec<bool> = member.iter().map(|&b| !b).collect();
        let hole = Field {
            grid: &g,
            member: &outside,
            crossings: &crossings,
            tongues: None,
            arcs: Arcs::All,
        };
        let square = 20.0 * 20.0;
        let exact = square - std::f64::consts::PI * r * r;
        let m = hole.measure(1);
        assert!((m - exact).abs() < 1e-4 * exact, "{m} against {exact}");
        // The half plane x < 2.8 (nodes at i + 0.5, from 0.5): exact with arcs.
        let g = grid();
        let member: Vec<bool> = (0..g.len()).map(|i| g.centre(i).x < 3.3).collect();
        let crossings: Crossings = (0..g.len())
            .filter(|&i| g.coords(i)[0] == 2)
            .map(|i| (i * offsets(&g).len(), 0.3))
            .collect();
        let half = Field {
            grid: &g,
            member: &member,
            crossings: &crossings,
            tongues: None,
            arcs: Arcs::All,
        };
        assert!(
            (half.measure(1) - 2.3 * 4.0).abs() < 1e-12,
            "{}",
            half.measure(1)
        );
    }
}
