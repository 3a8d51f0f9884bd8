//! A task path in time: the tool position, velocity and acceleration, and the tool
//! orientation with its angular velocity and acceleration, at any time of one cycle.
//!
//! The geometry is parametrised by arc length s in [0, S] (m): lines and circular arcs
//! exactly, splines (C2 natural cubics through the points, chord-length parameter)
//! through an arc-length table inverted by Newton steps. The timing law maps t in [0, T]
//! to s(t), and x(t) = P(s(t)), xdot = P' sdot, xddot = P'' sdot^2 + P' sddot.
//! Orientation within a segment moves by slerp in arc length: R = R_a Exp(sigma w), so
//! the angular velocity (base frame) is (R_a w) dsigma/dt. Base frame, m, rad, s.
//!
//! A path is described first ([`PathDef`], in memory or from a file) and then placed at
//! the start configuration's tool pose by [`TaskPath::new`].

mod def;
mod spline;

pub use def::{
    EndOrientation, Law, MAX_CYCLES, MAX_DURATION, MAX_POINTS, MAX_SEGMENTS, MIN_DURATION, PathDef,
    PathError, PathPart, Segment, SegmentDef,
};
use spline::Spline;

use nalgebra::{Matrix3, Rotation3, Vector3};

use super::goal::rotation_log;
use crate::model::frame::rotation_rpy;
use crate::model::{Frame, Robot, Space};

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
    pub cycles: usize,
    /// Whether the path ends where it starts (position and orientation).
    pub closed: bool,
}

impl TaskPath {
    /// The path of `def` from the tool pose `start` (the start configuration's) for
    /// `robot`: the points must have the arm's dimension (2 planar, 3 spatial), no
    /// segment may have zero length, and a path of several cycles must be closed.
    pub fn new(def: &PathDef, robot: &Robot, start: &Frame) -> Result<Self, PathError> {
        def.validate()?;
        let want = match robot.space {
            Space::Planar => 2,
            Space::Spatial => 3,
        };
        if def.dim() != want {
            return Err(PathError::SpaceMismatch {
                found: def.dim(),
                expected: want,
                space: if want == 2 { "planar" } else { "spatial" },
            });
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
        for (i, seg) in def.segments.iter().enumerate() {
            let s_seg = s;
            let mut push =
                |piece: Piece, len: f64, at: &mut Vector3<f64>| -> Result<(), PathError> {
                    if !(len > 1e-9 * scale) {
                        return Err(PathError::NoLength { segment: i });
                    }
                    *at = piece.at(len).0;
                    pieces.push((s, s + len, piece));
                    s += len;
                    Ok(())
                };
            match &seg.segment {
                Segment::Line { to } => {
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
                Segment::Polyline { points } => {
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
                Segment::Circle {
                    centre,
                    turns: k,
                    normal,
                } => {
                    let n = Vector3::from(*normal).normalize();
                    let c = point(centre);
                    // In the plane through the current point, perpendicular to the normal.
                    let c = c + n * n.dot(&(at - c));
                    let r_vec = at - c;
                    let radius = r_vec.norm();
                    if !(radius > 1e-9 * scale) {
                        return Err(PathError::NoRadius { segment: i });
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
                Segment::Spline { points } => {
                    let mut pts = vec![at];
                    pts.extend(points.iter().map(|p| point(p)));
                    if pts.windows(2).any(|w| (w[1] - w[0]).norm() <= 1e-9 * scale) {
                        return Err(PathError::CoincidentPoints { segment: i });
                    }
                    let sp = Spline::new(&pts);
                    let len = sp.length();
                    let last = *pts.last().expect("points");
                    push(Piece::Spline(sp, false), len, &mut at)?;
                    at = last;
                }
            }
            let end_rot = match seg.end {
                EndOrientation::Keep => rot,
                EndOrientation::Angle(a) => {
                    *Rotation3::from_axis_angle(&Vector3::z_axis(), a).matrix()
                }
                EndOrientation::Rpy(r) => *rotation_rpy(r).to_rotation_matrix().matrix(),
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
        if def.cycles > 1 && !closed {
            return Err(PathError::NotClosed {
                cycles: def.cycles,
                gap: (at - start.pos).norm(),
            });
        }
        Ok(TaskPath {
            name: def.name.clone(),
            pieces,
            turns,
            length: s,
            duration: def.duration,
            law: def.law,
            cycles: def.cycles,
            closed,
        })
    }

    /// A straight move of `length` (m) from `start` toward this path's end point, with
    /// this path's timing law and duration and one cycle (the moves a torque sweep
    /// compares); None when the path ends where `start` is.
    pub fn line_toward_end(
        &self,
        robot: &Robot,
        start: &Frame,
        length: f64,
    ) -> Option<Result<TaskPath, PathError>> {
        let d: Vector3<f64> = self.at(self.duration).position - start.pos;
        if !(d.norm() > 1e-9) {
            return None;
        }
        let to = start.pos + d * (length / d.norm());
        let dim = match robot.space {
            Space::Planar => 2,
            Space::Spatial => 3,
        };
        let def = PathDef::new(
            &format!("{} (line of {length} m)", self.name),
            self.law,
            self.duration,
        )
        .line(&to.as_slice()[..dim]);
        Some(TaskPath::new(&def, robot, start))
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
            Law::Trapezoidal { ramp: r } => {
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

    fn desc(segments: Vec<Segment>, law: Law) -> PathDef {
        segments
            .into_iter()
            .fold(PathDef::new("t", law, 2.0), PathDef::segment)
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
        for law in [
            Law::ConstantSpeed,
            Law::Quintic,
            Law::Trapezoidal { ramp: 0.25 },
        ] {
            let p = TaskPath::new(
                &desc(
                    vec![
                        Segment::Circle {
                            centre: vec![1.5, 1.0],
                            turns: 0.75,
                            normal: [0.0, 0.0, 1.0],
                        },
                        Segment::Line { to: vec![0.5, 2.0] },
                        Segment::Spline {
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
                vec![Segment::Circle {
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
    }
}
