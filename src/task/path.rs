//! A task path in time: the tool position, velocity and acceleration, and the tool
//! orientation with its angular velocity and acceleration, at any time of one cycle.
//!
//! The geometry is parametrised by arc length s in [0, S] (m): lines and circular arcs
//! exactly, splines (C2 natural cubics through the points, chord-length parameter)
//! through an arc-length table inverted by Newton steps. The timing law maps t in [0, T]
//! to s(t), and x(t) = P(s(t)), xdot = P' sdot, xddot = P'' sdot^2 + P' sddot.
//! Orientation within a segment moves by slerp in arc length: R = R_a Exp(sigma w), so
//! the angular velocity (base frame) is (R_a w) dsigma/dt. Base frame, m, rad, s.

use nalgebra::{Matrix3, Rotation3, Vector3};

use super::goal::rotation_log;
use crate::model::{Frame, Robot, Space};
use crate::spec::SpecError;
use crate::spec::chain::rotation_rpy;
use crate::spec::path::{EndDesc, Law, PathDesc, SegmentDesc};

/// The tool at one time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathSample {
    pub position: Vector3<f64>,
    pub velocity: Vector3<f64>,
    pub acceleration: Vector3<f64>,
    pub rotation: Matrix3<f64>,
    /// Angular velocity, base frame, rad/s.
    pub omega: Vector3<f64>,
    /// Angular acceleration, base frame, rad/s^2.
    pub alpha: Vector3<f64>,
}

/// One piece of geometry in arc length.
#[derive(Debug, Clone)]
enum Piece {
    Line {
        a: Vector3<f64>,
        dir: Vector3<f64>,
    },
    Arc {
        centre: Vector3<f64>,
        e1: Vector3<f64>,
        e2: Vector3<f64>,
        radius: f64,
        /// +1 counter-clockwise about the normal, -1 clockwise.
        sense: f64,
    },
    /// A spline, traversed backwards when the flag is set.
    Spline(Spline, bool),
}

/// A natural cubic spline through points with chord-length parameter, with its
/// arc-length table.
#[derive(Debug, Clone)]
struct Spline {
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
    fn new(points: &[Vector3<f64>]) -> Spline {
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

    fn length(&self) -> f64 {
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
    fn at(&self, s: f64) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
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

impl Piece {
    fn at(&self, s: f64) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        match self {
            Piece::Line { a, dir } => (a + dir * s, *dir, Vector3::zeros()),
            Piece::Arc {
                centre,
                e1,
                e2,
                radius,
                sense,
            } => {
                let phi = sense * s / radius;
                let (sn, cs) = phi.sin_cos();
                let radial = e1 * cs + e2 * sn;
                (
                    centre + radial * *radius,
                    (e2 * cs - e1 * sn) * *sense,
                    -radial / *radius,
                )
            }
            Piece::Spline(sp, false) => sp.at(s),
            Piece::Spline(sp, true) => {
                let (p, t, k) = sp.at(sp.length() - s);
                (p, -t, k)
            }
        }
    }
}

/// The orientation along one path segment: from `start` by `w` (body frame) over
/// [s0, s1].
#[derive(Debug, Clone, Copy)]
struct Turn {
    s0: f64,
    s1: f64,
    start: Matrix3<f64>,
    /// The rotation vector of the whole segment, body frame.
    w: Vector3<f64>,
}

/// A path ready to sample: geometry by arc length and a timing law.
#[derive(Debug, Clone)]
pub struct TaskPath {
    pub name: String,
    pieces: Vec<(f64, f64, Piece)>,
    turns: Vec<Turn>,
    /// S, m.
    pub length: f64,
    /// T, s.
    pub duration: f64,
    pub law: Law,
    ramp: f64,
    pub cycles: usize,
    /// Whether the path ends where it starts (position and orientation).
    pub closed: bool,
}

impl TaskPath {
    /// The path of `desc` from the tool pose `start` (the start configuration's).
    /// Errors point into the path file.
    pub fn new(desc: &PathDesc, robot: &Robot, start: &Frame) -> Result<Self, SpecError> {
        let want = match robot.space {
            Space::Planar => 2,
            Space::Spatial => 3,
        };
        if desc.dim != want {
            return Err(SpecError::invalid(
                desc.location.clone(),
                format!(
                    "the path's points have {} coordinates, but a {} arm's have {want}",
                    desc.dim,
                    if want == 2 { "planar" } else { "spatial" }
                ),
            ));
        }
        let point = |v: &[f64]| match want {
            2 => Vector3::new(v[0], v[1], start.pos.z),
            _ => Vector3::new(v[0], v[1], v[2]),
        };
        let scale = 1.0 + start.pos.norm();
        let mut at = start.pos;
        let mut rot = start.rot;
        let mut s = 0.0;
        let mut pieces = Vec::new();
        let mut turns = Vec::new();
        for (seg, end, loc) in &desc.segments {
            let s_seg = s;
            let mut push =
                |piece: Piece, len: f64, at: &mut Vector3<f64>| -> Result<(), SpecError> {
                    if !(len > 1e-9 * scale) {
                        return Err(SpecError::invalid(
                            loc.clone(),
                            "this segment has no length: it ends where it starts",
                        ));
                    }
                    *at = piece.at(len).0;
                    pieces.push((s, s + len, piece));
                    s += len;
                    Ok(())
                };
            match seg {
                SegmentDesc::Line { to } => {
                    let b = point(to);
                    let len = (b - at).norm();
                    let dir = if len > 0.0 {
                        (b - at) / len
                    } else {
                        Vector3::zeros()
                    };
                    push(Piece::Line { a: at, dir }, len, &mut at)?;
                    at = b;
                }
                SegmentDesc::Polyline { points } => {
                    for p in points {
                        let b = point(p);
                        let len = (b - at).norm();
                        let dir = if len > 0.0 {
                            (b - at) / len
                        } else {
                            Vector3::zeros()
                        };
                        push(Piece::Line { a: at, dir }, len, &mut at)?;
                        at = b;
                    }
                }
                SegmentDesc::Circle {
                    centre,
                    turns: k,
                    normal,
                } => {
                    let n = Vector3::from(*normal);
                    let c = point(centre);
                    // In the plane through the current point, perpendicular to the normal.
                    let c = c + n * n.dot(&(at - c));
                    let r_vec = at - c;
                    let radius = r_vec.norm();
                    if !(radius > 1e-9 * scale) {
                        return Err(SpecError::invalid(
                            loc.clone(),
                            "the circle's centre is the current tool point: it has no radius",
                        ));
                    }
                    let e1 = r_vec / radius;
                    let e2 = n.cross(&e1);
                    let len = radius * std::f64::consts::TAU * k.abs();
                    let sense = k.signum();
                    push(
                        Piece::Arc {
                            centre: c,
                            e1,
                            e2,
                            radius,
                            sense,
                        },
                        len,
                        &mut at,
                    )?;
                }
                SegmentDesc::Spline { points } => {
                    let mut pts = vec![at];
                    pts.extend(points.iter().map(|p| point(p)));
                    if pts.windows(2).any(|w| (w[1] - w[0]).norm() <= 1e-9 * scale) {
                        return Err(SpecError::invalid(
                            loc.clone(),
                            "two consecutive spline points coincide",
                        ));
                    }
                    let sp = Spline::new(&pts);
                    let len = sp.length();
                    let last = *pts.last().expect("points");
                    push(Piece::Spline(sp, false), len, &mut at)?;
                    at = last;
                }
            }
            let end_rot = match end {
                EndDesc::Keep => rot,
                EndDesc::Angle(a) => *Rotation3::from_axis_angle(&Vector3::z_axis(), *a).matrix(),
                EndDesc::Rpy(r) => *rotation_rpy(*r).to_rotation_matrix().matrix(),
            };
            turns.push(Turn {
                s0: s_seg,
                s1: s,
                start: rot,
                w: rotation_log(&(rot.transpose() * end_rot)),
            });
            rot = end_rot;
        }
        let closed = (at - start.pos).norm() <= 1e-9 * scale
            && rotation_log(&(rot.transpose() * start.rot)).norm() <= 1e-9;
        if desc.cycles > 1 && !closed {
            return Err(SpecError::invalid(
                desc.location.clone(),
                format!(
                    "cycles is {}, but the path does not end where it starts (it ends {:.3e} m away): only a closed path repeats",
                    desc.cycles,
                    (at - start.pos).norm()
                ),
            ));
        }
        Ok(TaskPath {
            name: desc.name.clone(),
            pieces,
            turns,
            length: s,
            duration: desc.duration,
            law: desc.law,
            ramp: desc.ramp,
            cycles: desc.cycles,
            closed,
        })
    }

    /// The same geometry and timing traversed backwards (from its end to its start).
    pub fn reversed(&self) -> TaskPath {
        let mut r = self.clone();
        r.name = format!("{} (reversed)", self.name);
        let total = self.length;
        r.pieces = self
            .pieces
            .iter()
            .rev()
            .map(|(a, b, piece)| {
                let len = b - a;
                let rev = match piece {
                    Piece::Line { a: p0, dir } => Piece::Line {
                        a: p0 + dir * len,
                        dir: -dir,
                    },
                    Piece::Arc {
                        centre,
                        e1,
                        e2,
                        radius,
                        sense,
                    } => {
                        let phi = sense * len / radius;
                        let (sn, cs) = phi.sin_cos();
                        let e1n = e1 * cs + e2 * sn;
                        let e2n = e2 * cs - e1 * sn;
                        Piece::Arc {
                            centre: *centre,
                            e1: e1n,
                            e2: e2n,
                            radius: *radius,
                            sense: -sense,
                        }
                    }
                    Piece::Spline(sp, back) => Piece::Spline(sp.clone(), !back),
                };
                (total - b, total - a, rev)
            })
            .collect();
        r.turns = self
            .turns
            .iter()
            .rev()
            .map(|t| {
                let end = t.start * Rotation3::new(t.w).matrix();
                Turn {
                    s0: total - t.s1,
                    s1: total - t.s0,
                    start: end,
                    w: -t.w,
                }
            })
            .collect();
        r
    }

    /// s, ds/dt, d2s/dt2 at time t of a cycle (clamped into [0, T]).
    pub fn timing(&self, t: f64) -> (f64, f64, f64) {
        let (big_s, big_t) = (self.length, self.duration);
        let tau = (t / big_t).clamp(0.0, 1.0);
        match self.law {
            Law::ConstantSpeed => (big_s * tau, big_s / big_t, 0.0),
            Law::Quintic => {
                let (t2, t3) = (tau * tau, tau * tau * tau);
                (
                    big_s * (10.0 * t3 - 15.0 * t3 * tau + 6.0 * t3 * t2),
                    big_s / big_t * (30.0 * t2 - 60.0 * t3 + 30.0 * t2 * t2),
                    big_s / (big_t * big_t) * (60.0 * tau - 180.0 * t2 + 120.0 * t3),
                )
            }
            Law::Trapezoidal => {
                let r = self.ramp;
                // Peak speed and acceleration in normalised time: v = 1 / (1 - r), a = v / r.
                let v = 1.0 / (1.0 - r);
                let a = v / r;
                let (u, du, ddu) = if tau < r {
                    (0.5 * a * tau * tau, a * tau, a)
                } else if tau <= 1.0 - r {
                    (0.5 * a * r * r + v * (tau - r), v, 0.0)
                } else {
                    let e = 1.0 - tau;
                    (1.0 - 0.5 * a * e * e, a * e, -a)
                };
                (big_s * u, big_s / big_t * du, big_s / (big_t * big_t) * ddu)
            }
        }
    }

    /// Position, tangent and curvature vector (d2P/ds2) at arc length s.
    pub fn geometry(&self, s: f64) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        let s = s.clamp(0.0, self.length);
        let k = match self.pieces.binary_search_by(|(a, _, _)| a.total_cmp(&s)) {
            Ok(k) => k,
            Err(k) => k.saturating_sub(1),
        };
        let (a, _, piece) = &self.pieces[k.min(self.pieces.len() - 1)];
        piece.at(s - a)
    }

    /// Orientation at arc length s, and the angular rate per unit arc length (base
    /// frame, rad/m).
    pub fn orientation(&self, s: f64) -> (Matrix3<f64>, Vector3<f64>) {
        let s = s.clamp(0.0, self.length);
        let turn = self
            .turns
            .iter()
            .find(|t| s <= t.s1)
            .or(self.turns.last())
            .expect("a path has a segment");
        let span = turn.s1 - turn.s0;
        let sigma = if span > 0.0 {
            ((s - turn.s0) / span).clamp(0.0, 1.0)
        } else {
            1.0
        };
        let r = turn.start * Rotation3::new(turn.w * sigma).matrix();
        let rate = if span > 0.0 {
            turn.start * turn.w / span
        } else {
            Vector3::zeros()
        };
        (r, rate)
    }

    /// The tool at time t of a cycle.
    pub fn at(&self, t: f64) -> PathSample {
        self.sample(t, true)
    }

    /// The tool at time t; without `orientation` the rotation is the identity and the
    /// angular rates zero (for position tasks, which do not read them).
    pub fn sample(&self, t: f64, orientation: bool) -> PathSample {
        let (s, sd, sdd) = self.timing(t);
        let (p, dp, ddp) = self.geometry(s);
        let (rotation, rate) = if orientation {
            self.orientation(s)
        } else {
            (Matrix3::identity(), Vector3::zeros())
        };
        PathSample {
            position: p,
            velocity: dp * sd,
            acceleration: ddp * (sd * sd) + dp * sdd,
            rotation,
            omega: rate * sd,
            alpha: rate * sdd,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::RobotBuilder;
    use crate::spec::Location;

    fn desc(segments: Vec<SegmentDesc>, law: Law) -> PathDesc {
        let loc = Location::start(std::path::Path::new("t.yaml"));
        PathDesc {
            name: "t".into(),
            path: "t.yaml".into(),
            start: None,
            start_location: loc.clone(),
            dim: 2,
            segments: segments
                .into_iter()
                .map(|s| (s, EndDesc::Keep, loc.clone()))
                .collect(),
            law,
            duration: 2.0,
            ramp: 0.25,
            cycles: 1,
            location: loc,
        }
    }

    fn start() -> (Robot, Frame) {
        let r = RobotBuilder::planar(&[1.0, 1.0]).build().unwrap();
        let f = Frame {
            rot: Matrix3::identity(),
            pos: Vector3::new(2.0, 1.0, 0.0),
        };
        (r, f)
    }

    /// Velocity and acceleration are the time derivatives of position (central
    /// differences), for every piece kind and timing law.
    #[test]
    fn derivatives_are_consistent() {
        let (robot, f) = start();
        for law in [Law::ConstantSpeed, Law::Quintic, Law::Trapezoidal] {
            let p = TaskPath::new(
                &desc(
                    vec![
                        SegmentDesc::Circle {
                            centre: vec![1.5, 1.0],
                            turns: 0.75,
                            normal: [0.0, 0.0, 1.0],
                        },
                        SegmentDesc::Line { to: vec![0.5, 2.0] },
                        SegmentDesc::Spline {
                            points: vec![vec![0.9, 2.4], vec![1.3, 2.0], vec![1.0, 1.6]],
                        },
                    ],
                    law,
                ),
                &robot,
                &f,
            )
            .unwrap();
            let h = 1e-6;
            for k in 1..40 {
                let t = 2.0 * k as f64 / 40.0 + 0.0123;
                let (a, b, c) = (p.at(t - h), p.at(t), p.at(t + h));
                let v = (c.position - a.position) / (2.0 * h);
                let acc = (c.velocity - a.velocity) / (2.0 * h);
                assert!(
                    (v - b.velocity).norm() < 1e-6 * (1.0 + v.norm()),
                    "{law:?} t {t}: {v} vs {}",
                    b.velocity
                );
                // Corners between pieces have a jump in acceleration: skip their neighbourhood.
                if (acc - b.acceleration).norm() > 1e-4 * (1.0 + acc.norm()) {
                    let s = p.timing(t).0;
                    assert!(
                        p.pieces.iter().any(|(a0, _, _)| (s - a0).abs() < 1e-3),
                        "{law:?} t {t}: {acc} vs {}",
                        b.acceleration
                    );
                }
            }
            assert!((p.at(0.0).position - f.pos).norm() < 1e-12);
            assert!((p.at(2.0).position - Vector3::new(1.0, 1.6, 0.0)).norm() < 1e-9);
        }
    }

    #[test]
    fn a_circle_closes_and_its_reverse_retraces_it() {
        let (robot, f) = start();
        let p = TaskPath::new(
            &desc(
                vec![SegmentDesc::Circle {
                    centre: vec![1.5, 1.0],
                    turns: 1.0,
                    normal: [0.0, 0.0, 1.0],
                }],
                Law::ConstantSpeed,
            ),
            &robot,
            &f,
        )
        .unwrap();
        assert!(p.closed);
        assert!((p.length - std::f64::consts::PI).abs() < 1e-12);
        // Counter-clockwise: from (2, 1) the tool first moves in +y.
        assert!(p.at(0.0).velocity.y > 0.0);
        let r = p.reversed();
        for k in 0..=10 {
            let t = 0.2 * k as f64;
            assert!((r.at(t).position - p.at(2.0 - t).position).norm() < 1e-12);
        }
        // A spline keeps its length to the table's accuracy.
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
