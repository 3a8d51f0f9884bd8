//! A natural cubic spline through points (C2, chord-length parameter, natural ends) and
//! its arc-length parametrisation: an 8-point Gauss-Legendre arc-length table per
//! interval, inverted at nodes uniform in arc length and interpolated between them, so
//! that the spline is sampled by arc length s (m) like the other pieces of a path.

use nalgebra::Vector3;

/// A natural cubic spline through points with chord-length parameter, with its
/// arc-length table.
#[derive(Debug, Clone)]
pub(super) struct Spline {
    /// Per interval: p(t) = a + b t + c t^2 + d t^3, t in [0, h].
    coeffs: Vec<[Vector3<f64>; 4]>,
    h: Vec<f64>,
    /// Arc length at the start of each interval (len = intervals + 1).
    lengths: Vec<f64>,
    /// Per interval: the arc length at the start of each of its `PANELS` panels.
    panels: Vec<[f64; PANELS + 1]>,
    /// Per interval: (t, dt/ds, d2t/ds2) at `NODES + 1` nodes uniform in arc length.
    nodes: Vec<[(f64, f64, f64); NODES + 1]>,
}

/// Arc-length nodes per spline interval of the reparametrisation.
const NODES: usize = 32;

/// Panels per spline interval of the arc-length table.
const PANELS: usize = 16;

/// Gauss-Legendre nodes and weights on [0, 1] (8 points).
#[allow(clippy::excessive_precision)]
const GL: [(f64, f64); 8] = [
    (0.019855071751231856, 0.05061426814518813),
    (0.10166676129318664, 0.11119051722668724),
    (0.2372337950418355, 0.15685332293894363),
    (0.4082826787521751, 0.18134189168918100),
    (0.5917173212478249, 0.18134189168918100),
    (0.7627662049581645, 0.15685332293894363),
    (0.8983332387068134, 0.11119051722668724),
    (0.9801449282487682, 0.05061426814518813),
];

impl Spline {
    pub(super) fn new(points: &[Vector3<f64>]) -> Spline {
        let m = points.len() - 1;
        let h: Vec<f64> = (0..m).map(|i| (points[i + 1] - points[i]).norm()).collect();
        // Natural spline: second derivatives M_i with M_0 = M_m = 0, tridiagonal solve.
        let mut mm = vec![Vector3::zeros(); m + 1];
        if m >= 2 {
            let k = m - 1;
            let mut diag = vec![0.0; k];
            let mut rhs = vec![Vector3::zeros(); k];
            let mut upper = vec![0.0; k];
            for j in 0..k {
                let i = j + 1;
                diag[j] = 2.0 * (h[i - 1] + h[i]);
                upper[j] = h[i];
                rhs[j] = 6.0
                    * ((points[i + 1] - points[i]) / h[i] - (points[i] - points[i - 1]) / h[i - 1]);
            }
            // Thomas algorithm (sub-diagonal j: h[j]).
            for j in 1..k {
                let w = h[j] / diag[j - 1];
                diag[j] -= w * upper[j - 1];
                let r = rhs[j - 1];
                rhs[j] -= r * w;
            }
            let mut x = vec![Vector3::zeros(); k];
            x[k - 1] = rhs[k - 1] / diag[k - 1];
            for j in (0..k - 1).rev() {
                x[j] = (rhs[j] - x[j + 1] * upper[j]) / diag[j];
            }
            mm[1..m].copy_from_slice(&x);
        }
        let coeffs: Vec<[Vector3<f64>; 4]> = (0..m)
            .map(|i| {
                let hi = h[i];
                let a = points[i];
                let b = (points[i + 1] - points[i]) / hi - (mm[i + 1] + mm[i] * 2.0) * (hi / 6.0);
                let c = mm[i] / 2.0;
                let d = (mm[i + 1] - mm[i]) / (6.0 * hi);
                [a, b, c, d]
            })
            .collect();
        let mut s = Spline {
            coeffs,
            h,
            lengths: vec![0.0; m + 1],
            panels: vec![[0.0; PANELS + 1]; m],
            nodes: Vec::new(),
        };
        for i in 0..m {
            let w = s.h[i] / PANELS as f64;
            for p in 0..PANELS {
                let a = p as f64 * w;
                s.panels[i][p + 1] = s.panels[i][p] + s.gauss(i, a, a + w);
            }
            s.lengths[i + 1] = s.lengths[i] + s.panels[i][PANELS];
        }
        s.reparametrise();
        s
    }

    /// Gauss-Legendre (8 points) of the speed over [a, b] of interval i.
    fn gauss(&self, i: usize, a: f64, b: f64) -> f64 {
        let w = b - a;
        GL.iter()
            .map(|(x, g)| g * w * self.derivs(i, a + x * w).1.norm())
            .sum()
    }

    pub(super) fn length(&self) -> f64 {
        *self.lengths.last().unwrap_or(&0.0)
    }

    /// p, dp/dt, d2p/dt2 on interval i at local t.
    fn derivs(&self, i: usize, t: f64) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        let [a, b, c, d] = self.coeffs[i];
        (
            a + (b + (c + d * t) * t) * t,
            b + (c * 2.0 + d * (3.0 * t)) * t,
            c * 2.0 + d * (6.0 * t),
        )
    }

    /// Arc length from interval i's start to local t: the panel table, then
    /// Gauss-Legendre over the last partial panel, so that the position (through the
    /// inverted table) and the velocity (the unit tangent) agree to rounding.
    fn arc(&self, i: usize, t: f64) -> f64 {
        let w = self.h[i] / PANELS as f64;
        let p = ((t / w) as usize).min(PANELS - 1);
        let a = p as f64 * w;
        self.panels[i][p] + self.gauss(i, a, t)
    }

    /// The interval and local parameter at arc length s, by Newton on the arc-length
    /// table (used once per node when the spline is built).
    fn invert(&self, s: f64) -> (usize, f64) {
        let m = self.coeffs.len();
        let i = match self.lengths.binary_search_by(|l| l.total_cmp(&s)) {
            Ok(i) => i.min(m - 1),
            Err(i) => i.saturating_sub(1).min(m - 1),
        };
        let target = (s - self.lengths[i]).clamp(0.0, self.lengths[i + 1] - self.lengths[i]);
        let (mut lo, mut hi) = (0.0, self.h[i]);
        // Start from the panel table: t(S) by the cubic Hermite interpolant with
        // dt/dS = 1 / speed at the panel's ends, then Newton steps.
        let table = &self.panels[i];
        let p = table
            .partition_point(|&v| v <= target)
            .saturating_sub(1)
            .min(PANELS - 1);
        let w = self.h[i] / PANELS as f64;
        let (s0, s1) = (table[p], table[p + 1]);
        let ds = (s1 - s0).max(1e-300);
        let x = ((target - s0) / ds).clamp(0.0, 1.0);
        let (t0, t1) = (p as f64 * w, (p + 1) as f64 * w);
        let (m0, m1) = (
            ds / self.derivs(i, t0).1.norm().max(1e-300),
            ds / self.derivs(i, t1).1.norm().max(1e-300),
        );
        let (x2, x3) = (x * x, x * x * x);
        let mut t = (2.0 * x3 - 3.0 * x2 + 1.0) * t0
            + (x3 - 2.0 * x2 + x) * m0
            + (-2.0 * x3 + 3.0 * x2) * t1
            + (x3 - x2) * m1;
        let tol = 4.0 * f64::EPSILON * self.length().max(1.0);
        for _ in 0..30 {
            let f = self.arc(i, t) - target;
            if f.abs() <= tol {
                break;
            }
            if f > 0.0 {
                hi = t;
            } else {
                lo = t;
            }
            let speed = self.derivs(i, t).1.norm();
            let newton = t - f / speed.max(1e-300);
            let next = if newton > lo && newton < hi {
                newton
            } else {
                0.5 * (lo + hi)
            };
            let done = (next - t).abs() <= 1e-15 * self.h[i];
            t = next;
            if done {
                break;
            }
        }
        (i, t)
    }
}

impl Spline {
    /// Reparametrise by arc length: per interval, `NODES` nodes uniform in s with the
    /// exact parameter t and its first two derivatives in s (dt/ds = 1 / |p'|,
    /// d2t/ds2 = -(p' . p'') / |p'|^4), joined by quintic Hermite pieces. Position,
    /// velocity and acceleration are then exact derivatives of one smooth function of s.
    fn reparametrise(&mut self) {
        let m = self.coeffs.len();
        self.nodes = Vec::with_capacity(m);
        for i in 0..m {
            let span = self.lengths[i + 1] - self.lengths[i];
            let mut nodes = [(0.0, 0.0, 0.0); NODES + 1];
            for (k, node) in nodes.iter_mut().enumerate() {
                let t = if k == 0 {
                    0.0
                } else if k == NODES {
                    self.h[i]
                } else {
                    self.invert(self.lengths[i] + span * k as f64 / NODES as f64)
                        .1
                };
                let (_, d1, d2) = self.derivs(i, t);
                let v2 = d1.norm_squared().max(1e-300);
                let v = v2.sqrt();
                *node = (t, 1.0 / v, -d1.dot(&d2) / (v2 * v2));
            }
            self.nodes.push(nodes);
        }
    }

    /// p, dp/ds, d2p/ds2 at arc length s.
    pub(super) fn at(&self, s: f64) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        let m = self.coeffs.len();
        let i = match self.lengths.binary_search_by(|l| l.total_cmp(&s)) {
            Ok(i) => i.min(m - 1),
            Err(i) => i.saturating_sub(1).min(m - 1),
        };
        let span = self.lengths[i + 1] - self.lengths[i];
        let ds = span / NODES as f64;
        let local = (s - self.lengths[i]).clamp(0.0, span);
        let k = ((local / ds.max(1e-300)) as usize).min(NODES - 1);
        let x = ((local - k as f64 * ds) / ds.max(1e-300)).clamp(0.0, 1.0);
        let (t0, a0, b0) = self.nodes[i][k];
        let (t1, a1, b1) = self.nodes[i][k + 1];
        // Quintic Hermite in x in [0, 1] with derivatives scaled by ds.
        let (v0, v1, w0, w1) = (a0 * ds, a1 * ds, b0 * ds * ds, b1 * ds * ds);
        let (x2, x3, x4, x5) = (x * x, x * x * x, x.powi(4), x.powi(5));
        let h = [
            1.0 - 10.0 * x3 + 15.0 * x4 - 6.0 * x5,
            x - 6.0 * x3 + 8.0 * x4 - 3.0 * x5,
            0.5 * (x2 - 3.0 * x3 + 3.0 * x4 - x5),
            10.0 * x3 - 15.0 * x4 + 6.0 * x5,
            -4.0 * x3 + 7.0 * x4 - 3.0 * x5,
            0.5 * (x3 - 2.0 * x4 + x5),
        ];
        let dh = [
            -30.0 * x2 + 60.0 * x3 - 30.0 * x4,
            1.0 - 18.0 * x2 + 32.0 * x3 - 15.0 * x4,
            0.5 * (2.0 * x - 9.0 * x2 + 12.0 * x3 - 5.0 * x4),
            30.0 * x2 - 60.0 * x3 + 30.0 * x4,
            -12.0 * x2 + 28.0 * x3 - 15.0 * x4,
            0.5 * (3.0 * x2 - 8.0 * x3 + 5.0 * x4),
        ];
        let ddh = [
            -60.0 * x + 180.0 * x2 - 120.0 * x3,
            -36.0 * x + 96.0 * x2 - 60.0 * x3,
            0.5 * (2.0 - 18.0 * x + 36.0 * x2 - 20.0 * x3),
            60.0 * x - 180.0 * x2 + 120.0 * x3,
            -24.0 * x + 84.0 * x2 - 60.0 * x3,
            0.5 * (6.0 * x - 24.0 * x2 + 20.0 * x3),
        ];
        let c = [t0, v0, w0, t1, v1, w1];
        let dot = |b: &[f64; 6]| b.iter().zip(&c).map(|(a, b)| a * b).sum::<f64>();
        let t = dot(&h);
        let dt = dot(&dh) / ds;
        let ddt = dot(&ddh) / (ds * ds);
        let (p, d1, d2) = self.derivs(i, t);
        (p, d1 * dt, d2 * (dt * dt) + d1 * ddt)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_straight_spline_keeps_its_length_and_unit_speed() {
        let sp = Spline::new(&[
            Vector3::zeros(),
            Vector3::new(1.0, 0.0, 0.0),
            Vector3::new(2.0, 0.0, 0.0),
        ]);
        assert!((sp.length() - 2.0).abs() < 1e-12);
        let (q, t, _) = sp.at(0.7);
        assert!((q.x - 0.7).abs() < 1e-12 && (t.x - 1.0).abs() < 1e-12);
    }
}
