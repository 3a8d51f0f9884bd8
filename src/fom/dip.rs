//! Singular bands thinner than a cell, for arms without redundancy (r = 0).
//!
//! `singular_trap` of a non-redundant arm is where some collision-free posture has
//! sigma_min below eps. Where two postures fold into each other inside the workspace
//! (the UR5-like arm at a fixed tool orientation, where its posture count changes
//! between 8 and 4), sigma_min falls as the square root of the distance to the fold, so
//! the band below eps is about (eps / c)^2 thick; where a posture passes near a
//! singular surface, sigma_min dips as the distance, and the band is about
//! eps / |grad sigma_min| thick. At the default eps both are thinner than a cell, so a
//! band often lies between two nodes, neither of which is in it, and the lattice's
//! measure cannot see it.
//!
//! [`measure`] probes each posture of each interior node outside the trap once: its
//! sigma_min and the gradient of sigma_min (forward differences). On each axis edge
//! between two such nodes, each posture of either end is first tested against its
//! tangent (sigma_min is convex near a crossing, and a fold's square root brings the
//! tangent to eps within twice the fold's distance), which rules most edges out at no
//! cost. Otherwise the posture is followed along the edge by the task corrector (at
//! most a quarter of the edge per step): Newton's method on sigma_min = eps until a
//! point is below eps or out of the posture's reach, then regula falsi or bisection
//! inside that bracket; the far end of the band likewise from the edge's end, or by
//! bisection onto the fold. The posture must be collision-free where the band starts.
//! The bands found on one edge from both ends and by every posture are merged (a point
//! is in the set if some posture is singular there).
//!
//! Each band on an edge along axis k stands for its length times the cross-section of
//! the lines along k (line quadrature), weighted by n_k^2 where n is the unit gradient
//! of sigma_min where the band starts: the weights of the d axes add up to one, and an
//! axis that runs along the band (whose lines mostly miss it or lie inside it) gets
//! none. The same is done on the edges between every other and every fourth node, for
//! the error estimate (module `fom`'s docs). Units: m^2 or m^3; parameters t along an
//! edge in (0, 1) from its first node.

use nalgebra::Vector3;
use rayon::prelude::*;

use super::edges::{Lattice, step};
use crate::collision;
use crate::model::Robot;
use crate::model::joint_space::out_of_limits;
use crate::task::{Goal, TaskScratch};

/// The strides of the lattice the bands are measured on: the lattice, every other node,
/// every fourth.
pub(super) const STRIDES: [usize; 3] = [1, 2, 4];

/// Thin bands of one level.
#[derive(Debug, Clone, Default, PartialEq)]
pub(super) struct Dips {
    /// Their measure (m^2 or m^3) at each of [`STRIDES`].
    pub measure: [f64; 3],
    /// Nodes at an end of a lattice edge (stride 1) with a band: a finer level searches
    /// the cells around them instead of inheriting their verdicts.
    pub touched: Vec<bool>,
}

/// How closely the band's ends are found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct DipOptions {
    /// Corrector tolerance (unit-free residual).
    pub tolerance: f64,
    /// Iterations per end of a band.
    pub iterations: usize,
    /// A bracket this short (in edges) ends the search for a band's end.
    pub bracket: f64,
    /// |sigma_min - eps| at which an end is taken as found, relative to eps.
    pub accuracy: f64,
    /// Forward-difference step, as a fraction of the edge.
    pub delta: f64,
}

impl Default for DipOptions {
    fn default() -> Self {
        Self {
            tolerance: 1e-12,
            iterations: 40,
            bracket: 1e-5,
            accuracy: 1e-3,
            delta: 1e-4,
        }
    }
}

/// The thin singular bands of a level: nothing for an arm with redundancy, whose trap
/// needs a whole self-motion component below eps (a node property, not a band).
pub(super) fn measure(robot: &Robot, lat: &Lattice, trapped: &[bool]) -> Dips {
    let grid = lat.grid;
    if robot.redundancy() != 0 || grid.is_empty() {
        return Dips {
            touched: vec![false; grid.len()],
            ..Dips::default()
        };
    }
    let dims = grid.dims();
    let opts = DipOptions::default();
    // An edge qualifies when both ends are interior nodes outside the trap.
    let open = |i: usize| lat.interior[i] && !trapped[i];
    // Each open node's postures, corrected onto the task, with sigma_min and its
    // gradient (per m of task position): computed once, read by every edge.
    let probes: Vec<Vec<Probe>> = (0..grid.len())
        .into_par_iter()
        .map_init(
            || Follower::new(robot, lat, opts),
            |f, i| {
                if !open(i) {
                    return Vec::new();
                }
                let x = grid.centre(i);
                lat.postures[i]
                    .iter()
                    .filter_map(|q| f.probe(&x, q))
                    .collect()
            },
        )
        .collect();
    let mut out = Dips {
        touched: vec![false; grid.len()],
        ..Dips::default()
    };
    for (s, &stride) in STRIDES.iter().enumerate() {
        let per_node: Vec<(f64, [bool; 3])> = (0..grid.len())
            .into_par_iter()
            .map_init(
                || Follower::new(robot, lat, opts),
                |f, a| {
                    let mut total = 0.0;
                    let mut hit = [false; 3];
                    let c = grid.coords(a);
                    if !open(a) || c[..dims].iter().any(|v| v % stride != 0) {
                        return (total, hit);
                    }
                    for (axis, h) in hit.iter_mut().enumerate().take(dims) {
                        let mut o = [0usize; 3];
                        o[axis] = 1;
                        let Some(b) = step(grid, a, o, stride) else {
                            continue;
                        };
                        if !open(b) {
                            continue;
                        }
                        let band = f.edge((a, &probes[a]), (b, &probes[b]), axis);
                        *h = band > 0.0;
                        total += band;
                    }
                    (total, hit)
                },
            )
            .collect();
        // Summed in node order: the same for any thread count.
        let cross = (grid.cell * stride as f64).powi(dims as i32);
        out.measure[s] = per_node.iter().map(|p| p.0).sum::<f64>() * cross;
        if stride == 1 {
            for (a, (_, hit)) in per_node.iter().enumerate() {
                for (axis, _) in hit.iter().enumerate().filter(|h| *h.1) {
                    let mut o = [0usize; 3];
                    o[axis] = 1;
                    out.touched[a] = true;
                    if let Some(b) = step(grid, a, o, 1) {
                        out.touched[b] = true;
                    }
                }
            }
        }
    }
    out
}

/// A node's posture: corrected onto the task, its sigma_min and the gradient of
/// sigma_min in task position (per m).
#[derive(Debug, Clone)]
struct Probe {
    q: Vec<f64>,
    sigma: f64,
    gradient: [f64; 3],
}

/// One band on an edge: [t1, t2] and its weight n_k^2.
#[derive(Debug, Clone, Copy)]
struct Band {
    t1: f64,
    t2: f64,
    weight: f64,
}

/// Follows postures along edges: one per thread.
struct Follower<'a> {
    robot: &'a Robot,
    lat: &'a Lattice<'a>,
    opts: DipOptions,
    goal: Goal,
    s: TaskScratch,
    eps: f64,
    /// The edge being followed: its first node and its vector (m).
    from: Vector3<f64>,
    along: Vector3<f64>,
}

/// A point followed along an edge: its parameter, configuration and sigma_min.
#[derive(Debug, Clone)]
struct Point {
    t: f64,
    q: Vec<f64>,
    sigma: f64,
}

impl<'a> Follower<'a> {
    fn new(robot: &'a Robot, lat: &'a Lattice<'a>, opts: DipOptions) -> Self {
        let goal = Goal::for_task(robot, Vector3::zeros(), None);
        let s = TaskScratch::new(robot, &goal);
        Self {
            robot,
            lat,
            opts,
            goal,
            s,
            eps: lat.eps,
            from: Vector3::zeros(),
            along: Vector3::zeros(),
        }
    }

    /// `q` corrected onto the task at x, with sigma_min and its gradient.
    fn probe(&mut self, x: &Vector3<f64>, q: &[f64]) -> Option<Probe> {
        self.from = *x;
        let mut q = q.to_vec();
        let sigma = self.sigma_at(0.0, &mut q)?;
        let at = Point { t: 0.0, q, sigma };
        let gradient = self.gradient(*x, &at)?;
        Some(Probe {
            q: at.q,
            sigma,
            gradient,
        })
    }

    /// The gradient of sigma_min in task position (per m) at x for `p`'s configuration
    /// (on the task there): forward differences of [`DipOptions::delta`] cell edges
    /// along each axis. The edge being followed is left as it was.
    fn gradient(&mut self, x: Vector3<f64>, p: &Point) -> Option<[f64; 3]> {
        let h = self.lat.grid.cell;
        let (from, along) = (self.from, self.along);
        self.from = x;
        let here = Point {
            t: 0.0,
            ..p.clone()
        };
        let mut gradient = Some([0.0; 3]);
        for k in 0..self.lat.grid.dims() {
            self.along = Vector3::zeros();
            self.along[k] = h;
            match (self.slope(&here, 1.0), gradient.as_mut()) {
                (Some(s), Some(g)) => g[k] = s / h,
                _ => gradient = None,
            }
        }
        self.from = from;
        self.along = along;
        gradient
    }

    /// The weighted band length (in edges) on the edge from node a to node b along
    /// `axis`.
    fn edge(&mut self, a: (usize, &[Probe]), b: (usize, &[Probe]), axis: usize) -> f64 {
        merged_length(&mut self.edge_bands(a, b, axis))
    }

    /// The bands on the edge from node a to node b along `axis`: from a's postures
    /// forward and from b's backward (a posture that folds into another between them
    /// exists at one end only); parameters from a.
    fn edge_bands(&mut self, a: (usize, &[Probe]), b: (usize, &[Probe]), axis: usize) -> Vec<Band> {
        let grid = self.lat.grid;
        let mut bands: Vec<Band> = Vec::new();
        for (start, end, flip) in [(a, b, false), (b, a, true)] {
            self.from = grid.centre(start.0);
            self.along = grid.centre(end.0) - self.from;
            let sign = if flip { -1.0 } else { 1.0 };
            for p in start.1 {
                let slope = sign * p.gradient[axis] * self.along.norm();
                if let Some(b) = self.band(p, slope, axis) {
                    bands.push(if flip {
                        Band {
                            t1: 1.0 - b.t2,
                            t2: 1.0 - b.t1,
                            ..b
                        }
                    } else {
                        b
                    });
                }
            }
        }
        bands
    }

    /// sigma_min at parameter t for configuration q (corrected onto the task there, in
    /// place); None when the corrector fails or leaves the joint limits.
    fn sigma_at(&mut self, t: f64, q: &mut [f64]) -> Option<f64> {
        self.goal.position = self.from + t * self.along;
        let (robot, goal, tol) = (self.robot, &self.goal, self.opts.tolerance);
        self.s.correct(robot, goal, q, tol, 20, None)?;
        if out_of_limits(robot, q).is_some() {
            return None;
        }
        Some(self.s.singular_measures().0)
    }

    /// Follow `p` to parameter t, in steps of at most a quarter of the edge.
    fn follow(&mut self, p: &Point, t: f64) -> Option<Point> {
        let mut q = p.q.clone();
        let steps = ((t - p.t).abs() / 0.25).ceil().max(1.0) as usize;
        let mut sigma = p.sigma;
        for k in 1..=steps {
            let tk = p.t + (t - p.t) * k as f64 / steps as f64;
            sigma = self.sigma_at(tk, &mut q)?;
        }
        Some(Point { t, q, sigma })
    }

    /// d sigma_min / dt at p (a forward difference towards `direction`, +1 or -1).
    fn slope(&mut self, p: &Point, direction: f64) -> Option<f64> {
        let d = direction * self.opts.delta;
        let mut q = p.q.clone();
        let s = self.sigma_at(p.t + d, &mut q)?;
        Some((s - p.sigma) / d)
    }

    /// Where the band starts, going from `p` (sigma_min above eps there) towards
    /// `direction`. Newton's method on sigma_min = eps until a point is below eps or
    /// out of the posture's reach (it folds into another, where sigma_min falls as the
    /// square root of the distance, so a tangent overshoots; or it meets a limit); then
    /// regula falsi (Illinois) inside that bracket, or bisection where its far end is
    /// out of reach. None when the minimum on the way stays above eps or the far end of
    /// the edge comes first.
    fn end(&mut self, mut p: Point, direction: f64) -> Option<Point> {
        let eps = self.eps;
        let accuracy = self.opts.accuracy * eps;
        let done = |q: &Point| (q.sigma - eps).abs() <= accuracy;
        // The edge's end in this direction.
        let bound = 0.5 + 0.5 * direction;
        // The far side of the bracket: t, and the point there if the posture reaches it
        // (sigma_min below eps), with the Illinois weight on its value.
        let mut far: Option<(f64, Option<Point>)> = None;
        let mut weight = 1.0;
        for _ in 0..self.opts.iterations {
            if done(&p) {
                return Some(p);
            }
            let t = match &far {
                None => {
                    let s = self.slope(&p, direction)? * direction;
                    if s >= 0.0 {
                        return None;
                    }
                    let t = p.t + direction * (p.sigma - eps) / -s;
                    if (t - bound) * direction <= 0.0 {
                        t
                    } else if p.t != bound {
                        // Past the edge's end: try the end itself once.
                        bound
                    } else {
                        return None;
                    }
                }
                Some((f, None)) => 0.5 * (p.t + f),
                Some((f, Some(q))) => {
                    let (gp, gq) = (p.sigma - eps, weight * (q.sigma - eps));
                    p.t + (f - p.t) * gp / (gp - gq)
                }
            };
            match self.follow(&p, t) {
                Some(next) if next.sigma >= eps => {
                    p = next;
                    weight *= 0.5;
                }
                next => {
                    if next.as_ref().is_some_and(done) {
                        return next;
                    }
                    far = Some((t, next));
                    weight = 1.0;
                }
            }
            if let Some((f, _)) = &far
                && (f - p.t).abs() <= self.opts.bracket
            {
                break;
            }
        }
        match far {
            // The bracket is closed: its far point where the posture reaches it, else
            // the last point before it.
            Some((_, Some(q))) => Some(q),
            _ => Some(p),
        }
    }

    /// The band the node's posture `p` crosses on this edge, if any; `slope`: d
    /// sigma_min / dt at the node, along the edge.
    fn band(&mut self, p: &Probe, slope: f64, axis: usize) -> Option<Band> {
        let eps = self.eps;
        let sigma = p.sigma;
        if sigma < eps {
            return None;
        }
        // Tangent test: where sigma is convex (a crossing) it stays above its tangent,
        // so a tangent above eps on [0, 1] rules the band out; where the posture folds
        // at t_f <= 1 (sigma ~ c sqrt(t_f - t), concave), the tangent falls to eps
        // within 2 t_f. Twice the edge covers both.
        if slope >= 0.0 || sigma + 2.0 * slope > eps {
            return None;
        }
        let start = Point {
            t: 0.0,
            q: p.q.clone(),
            sigma,
        };
        let enter = self.end(start, 1.0)?;
        // Collision-free where the band starts: a configuration the trap can count.
        if self.lat.checks {
            self.s.data.forward(&self.robot.chain, &enter.q);
            if !collision::is_free(self.robot, self.lat.scene, &self.s.data) {
                return None;
            }
        }
        let weight = self.weight(&enter, axis)?;
        // The far side: follow to the edge's end (or as far as the posture goes), then
        // Newton back to where sigma rises through eps.
        let t2 = match self.follow(&enter, 1.0) {
            Some(far) if far.sigma >= eps => self.end(far, -1.0).map_or(1.0, |p| p.t),
            Some(_) => 1.0,
            None => self.last_reached(&enter),
        };
        (t2 > enter.t).then_some(Band {
            t1: enter.t,
            t2,
            weight,
        })
    }

    /// Where the posture stops (it folds into another, or meets a limit) between `p`
    /// and the edge's end: by bisection on whether the corrector reaches t, to
    /// [`DipOptions::bracket`].
    fn last_reached(&mut self, p: &Point) -> f64 {
        let (mut lo, mut hi) = (p.t, 1.0);
        let mut at = p.clone();
        while hi - lo > self.opts.bracket {
            let mid = 0.5 * (lo + hi);
            match self.follow(&at, mid) {
                Some(next) => {
                    lo = mid;
                    at = next;
                }
                None => hi = mid,
            }
        }
        lo
    }

    /// n_axis^2 of the unit gradient n of sigma_min (in task position) at p.
    fn weight(&mut self, p: &Point, axis: usize) -> Option<f64> {
        let grad = self.gradient(self.from + p.t * self.along, p)?;
        let norm2: f64 = grad.iter().map(|g| g * g).sum();
        (norm2 > 0.0).then(|| grad[axis] * grad[axis] / norm2)
    }
}

/// The weighted length of the union of `bands` (each merged run takes the largest
/// weight of its parts), in edges.
fn merged_length(bands: &mut [Band]) -> f64 {
    bands.sort_by(|a, b| a.t1.total_cmp(&b.t1));
    let mut total = 0.0;
    let mut run: Option<Band> = None;
    for b in bands.iter() {
        match &mut run {
            Some(r) if b.t1 <= r.t2 => {
                r.t2 = r.t2.max(b.t2);
                r.weight = r.weight.max(b.weight);
            }
            _ => {
                if let Some(r) = run {
                    total += (r.t2 - r.t1) * r.weight;
                }
                run = Some(*b);
            }
        }
    }
    if let Some(r) = run {
        total += (r.t2 - r.t1) * r.weight;
    }
    total
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::collision::Scene;
    use crate::fom::grid::Grid;
    use crate::ik::closed_form::ClosedForm;

    /// The union length (in edges) of {t: some posture has sigma_min < eps} on the
    /// segment from x to x + along, from every closed-form posture: sampled at 200
    /// points, each change refined by bisection.
    fn scanned_length(
        robot: &Robot,
        cf: &ClosedForm,
        x: Vector3<f64>,
        along: Vector3<f64>,
        eps: f64,
    ) -> f64 {
        let mut goal = Goal::for_task(robot, x, None);
        let mut s = TaskScratch::new(robot, &goal);
        let mut candidates = Vec::new();
        let mut below = |t: f64| {
            goal.position = x + t * along;
            candidates.clear();
            if cf
                .solve(&goal.rotation, &goal.position, &mut candidates)
                .is_err()
            {
                return true;
            }
            candidates.iter().any(|q| {
                s.linearise(robot, &goal, &q[..]);
                s.singular_measures().0 < eps
            })
        };
        let n = 200;
        let mut length = 0.0;
        let mut last = (0.0, below(0.0));
        let mut start = 0.0;
        for k in 1..=n {
            let t = k as f64 / n as f64;
            let here = below(t);
            if here != last.1 {
                let (mut lo, mut hi) = (last.0, t);
                for _ in 0..30 {
                    let mid = 0.5 * (lo + hi);
                    if below(mid) == last.1 {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                let cut = 0.5 * (lo + hi);
                if here {
                    start = cut;
                } else {
                    length += cut - start;
                }
            }
            last = (t, here);
        }
        length
    }

    #[test]
    fn bands_between_nodes_are_where_a_dense_closed_form_scan_finds_them() {
        let robot = crate::testing::ur5_like();
        let cf = ClosedForm::detect(&robot).unwrap();
        let grid = Grid::new(&robot, 25, 0, u64::MAX).unwrap();
        let scene = Scene::empty(robot.space);
        let eps = 0.02;
        let lat = Lattice {
            grid: &grid,
            scene: &scene,
            checks: collision::checks_anything(&robot, &scene),
            cells: &[],
            postures: &[],
            interior: &[],
            searched: &[],
            shadow: &[],
            sets: &[],
            member: &[],
            eps,
            base: robot.chain.base_point(),
            reach: robot.chain.reach().unwrap(),
        };
        let mut f = Follower::new(&robot, &lat, DipOptions::default());
        // A node's postures from the closed form, probed; None when one is below eps.
        let postures = |f: &mut Follower, i: usize| -> Option<Vec<Probe>> {
            let x = grid.centre(i);
            let goal = Goal::for_task(&robot, x, None);
            let mut c = Vec::new();
            cf.solve(&goal.rotation, &goal.position, &mut c).ok()?;
            let p: Vec<Probe> = c.iter().filter_map(|q| f.probe(&x, &q[..])).collect();
            (!p.is_empty() && p.iter().all(|p| p.sigma >= eps)).then_some(p)
        };
        let (mut edges, mut with_band) = (0, 0);
        // Lines along y through the middle of the lattice in x, at several heights.
        let ix = 11;
        for iz in (4..21).step_by(4) {
            for iy in 0..24 {
                let (a, b) = (grid.index(ix, iy, iz), grid.index(ix, iy + 1, iz));
                let (Some(pa), Some(pb)) = (postures(&mut f, a), postures(&mut f, b)) else {
                    continue;
                };
                let mut bands: Vec<Band> = f
                    .edge_bands((a, &pa), (b, &pb), 1)
                    .into_iter()
                    .map(|b| Band { weight: 1.0, ..b })
                    .collect();
                let found = merged_length(&mut bands);
                let (x, along) = (grid.centre(a), grid.centre(b) - grid.centre(a));
                let scanned = scanned_length(&robot, &cf, x, along, eps);
                assert!(
                    (found - scanned).abs() < 5e-4,
                    "edge {a} -> {b}: found {found}, scanned {scanned}"
                );
                edges += 1;
                with_band += (scanned > 0.0) as usize;
            }
        }
        assert!(
            edges >= 40 && with_band >= 4,
            "{edges} edges, {with_band} with a band"
        );
    }

    #[test]
    fn overlapping_bands_count_once() {
        let b = |t1, t2, weight| Band { t1, t2, weight };
        let mut v = vec![b(0.5, 0.7, 0.5), b(0.1, 0.2, 1.0), b(0.6, 0.8, 1.0)];
        // [0.1, 0.2] at 1 and [0.5, 0.8] at 1.
        assert!((merged_length(&mut v) - 0.4).abs() < 1e-15);
        assert_eq!(merged_length(&mut []), 0.0);
    }
}
