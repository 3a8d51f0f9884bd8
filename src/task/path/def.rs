//! A task path as described, before it is placed at a start pose: segments with their
//! end orientations, a timing law, a duration and a cycle count, built in memory
//! ([`PathDef::new`] and its segment methods) or read from a path file by
//! [`crate::spec::path`]. [`PathDef::validate`] judges every value that does not need the
//! robot; [`super::TaskPath::new`] the rest (the points' dimension against the arm, no
//! segment of zero length, closure when the path repeats).
//!
//! Points are 2 numbers for planar arms and 3 for spatial ones (m, base frame); angles
//! are radians.
//!
//! ```
//! use redarm::task::path::{Law, PathDef};
//!
//! let def = PathDef::new("square", Law::ConstantSpeed, 4.0)
//!     .line(&[2.0, 2.0])
//!     .polyline(&[&[1.0, 2.0], &[1.0, 1.0], &[2.0, 1.0]]);
//! assert!(def.validate().is_ok());
//! assert!(PathDef::new("none", Law::Quintic, 1.0).validate().is_err());
//! ```

use crate::model::range::{self, RangeError};

/// Segments per path at most.
pub const MAX_SEGMENTS: usize = 10_000;
/// Points per polyline or spline at most.
pub const MAX_POINTS: usize = 100_000;
/// Cycles at most.
pub const MAX_CYCLES: usize = 100_000;
/// Longest duration of one cycle, s.
pub const MAX_DURATION: f64 = 1e6;
/// Shortest duration of one cycle, s (shorter ones overflow velocities and accelerations).
pub const MIN_DURATION: f64 = 1e-3;

/// A timing law over one cycle: how the arc length s advances with time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Law {
    /// Constant tool speed along the path.
    ConstantSpeed,
    /// Rest to rest: s(t) a quintic with zero speed and acceleration at both ends.
    Quintic,
    /// Rest to rest: constant acceleration for `ramp` of the duration (0 < ramp <= 0.5),
    /// cruise, constant deceleration for as long.
    Trapezoidal { ramp: f64 },
}

impl Law {
    pub fn name(&self) -> &'static str {
        match self {
            Law::ConstantSpeed => "constant_speed",
            Law::Quintic => "quintic",
            Law::Trapezoidal { .. } => "trapezoidal",
        }
    }
}

/// The geometry of one segment, from the point where the previous one ends (the start
/// tool point for the first).
#[derive(Debug, Clone, PartialEq)]
pub enum Segment {
    /// A straight line to `to`.
    Line { to: Vec<f64> },
    /// `turns` turns about `centre` through the current point (negative: clockwise seen
    /// from `normal`); `normal` is a unit vector (planar paths: +z).
    Circle {
        centre: Vec<f64>,
        turns: f64,
        normal: [f64; 3],
    },
    /// Straight lines through `points` in turn.
    Polyline { points: Vec<Vec<f64>> },
    /// A C2 cubic spline through the current point and `points` (natural ends).
    Spline { points: Vec<Vec<f64>> },
}

/// The orientation a segment ends in, reached by slerp (or linearly in the angle)
/// along it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum EndOrientation {
    /// The orientation the segment starts in.
    Keep,
    /// Roll-pitch-yaw in the URDF convention, rad (pose tasks).
    Rpy([f64; 3]),
    /// The tool angle about z, rad (planar position-and-angle tasks).
    Angle(f64),
}

/// A segment and the orientation it ends in.
#[derive(Debug, Clone, PartialEq)]
pub struct SegmentDef {
    pub segment: Segment,
    pub end: EndOrientation,
}

/// A path as described: what [`super::TaskPath::new`] places at a start pose.
#[derive(Debug, Clone, PartialEq)]
pub struct PathDef {
    pub name: String,
    pub segments: Vec<SegmentDef>,
    pub law: Law,
    /// Duration of one cycle, s.
    pub duration: f64,
    /// How often a closed path is traversed.
    pub cycles: usize,
}

/// The part of a path description an error is about.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PathPart {
    Whole,
    /// Segment `i` (0-based).
    Segment(usize),
    Timing,
    Cycles,
}

/// A path description that does not make a path.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PathError {
    #[error("a path needs at least one segment")]
    NoSegments,
    #[error("{count} segments: at most {MAX_SEGMENTS}")]
    TooManySegments { count: usize },
    #[error("a point has {found} coordinates: expected 2 (planar) or 3 (spatial)")]
    PointDimension { segment: usize, found: usize },
    #[error("a point has {found} coordinates where the path's others have {others}")]
    MixedDimensions {
        segment: usize,
        found: usize,
        others: usize,
    },
    #[error("{count} points: expected 1 to {MAX_POINTS}")]
    PointCount { segment: usize, count: usize },
    #[error(
        "turns is {turns}: expected a non-zero number of turns within 1e4 (negative: clockwise)"
    )]
    Turns { segment: usize, turns: f64 },
    #[error("the circle's normal must be a non-zero vector")]
    ZeroNormal { segment: usize },
    #[error("{source}")]
    Range {
        segment: usize,
        #[source]
        source: RangeError,
    },
    #[error("duration is {duration:e} s: expected {MIN_DURATION} s to {MAX_DURATION:e} s")]
    Duration { duration: f64 },
    #[error("ramp is {ramp}: expected a fraction of the duration in (0, 0.5]")]
    Ramp { ramp: f64 },
    #[error("cycles is {cycles}: expected 1 to {MAX_CYCLES}")]
    Cycles { cycles: usize },
    #[error("the path's points have {found} coordinates, but a {space} arm's have {expected}")]
    SpaceMismatch {
        found: usize,
        expected: usize,
        space: &'static str,
    },
    #[error("this segment has no length: it ends where it starts")]
    NoLength { segment: usize },
    #[error("the circle's centre is the current tool point: it has no radius")]
    NoRadius { segment: usize },
    #[error("two consecutive spline points coincide")]
    CoincidentPoints { segment: usize },
    #[error(
        "cycles is {cycles}, but the path does not end where it starts (it ends {gap:.3e} m away): only a closed path repeats"
    )]
    NotClosed { cycles: usize, gap: f64 },
}

impl PathError {
    /// The part of the description the error is about.
    pub fn part(&self) -> PathPart {
        use PathError as E;
        match self {
            E::NoSegments | E::TooManySegments { .. } | E::SpaceMismatch { .. } => PathPart::Whole,
            E::NotClosed { .. } => PathPart::Whole,
            E::PointDimension { segment, .. }
            | E::MixedDimensions { segment, .. }
            | E::PointCount { segment, .. }
            | E::Turns { segment, .. }
            | E::ZeroNormal { segment }
            | E::Range { segment, .. }
            | E::NoLength { segment }
            | E::NoRadius { segment }
            | E::CoincidentPoints { segment } => PathPart::Segment(*segment),
            E::Duration { .. } | E::Ramp { .. } => PathPart::Timing,
            E::Cycles { .. } => PathPart::Cycles,
        }
    }
}

impl PathDef {
    /// An empty path of one cycle; add segments with [`PathDef::line`] and the like.
    pub fn new(name: &str, law: Law, duration: f64) -> Self {
        Self {
            name: name.to_string(),
            segments: Vec::new(),
            law,
            duration,
            cycles: 1,
        }
    }

    /// Append a segment that keeps its start orientation.
    pub fn segment(mut self, segment: Segment) -> Self {
        self.segments.push(SegmentDef {
            segment,
            end: EndOrientation::Keep,
        });
        self
    }

    /// A straight line to `to`.
    pub fn line(self, to: &[f64]) -> Self {
        self.segment(Segment::Line { to: to.to_vec() })
    }

    /// `turns` turns about `centre` in the base xy-plane (negative: clockwise).
    pub fn circle(self, centre: &[f64], turns: f64) -> Self {
        self.segment(Segment::Circle {
            centre: centre.to_vec(),
            turns,
            normal: [0.0, 0.0, 1.0],
        })
    }

    /// Straight lines through `points` in turn.
    pub fn polyline(self, points: &[&[f64]]) -> Self {
        self.segment(Segment::Polyline {
            points: points.iter().map(|p| p.to_vec()).collect(),
        })
    }

    /// A C2 cubic spline through the current point and `points`.
    pub fn spline(self, points: &[&[f64]]) -> Self {
        self.segment(Segment::Spline {
            points: points.iter().map(|p| p.to_vec()).collect(),
        })
    }

    /// The last segment ends in `end` (nothing without a segment).
    pub fn ending(mut self, end: EndOrientation) -> Self {
        if let Some(s) = self.segments.last_mut() {
            s.end = end;
        }
        self
    }

    /// Traverse the (closed) path `cycles` times.
    pub fn cycles(mut self, cycles: usize) -> Self {
        self.cycles = cycles;
        self
    }

    /// The points' dimension: 2 (planar) or 3 (spatial), from the first point (2 for a
    /// path without points).
    pub fn dim(&self) -> usize {
        self.segments
            .iter()
            .find_map(|s| match &s.segment {
                Segment::Line { to } => Some(to.len()),
                Segment::Circle { centre, .. } => Some(centre.len()),
                Segment::Polyline { points } | Segment::Spline { points } => {
                    points.first().map(Vec::len)
                }
            })
            .unwrap_or(2)
    }

    /// Check every value that does not depend on the robot.
    pub fn validate(&self) -> Result<(), PathError> {
        if self.segments.is_empty() {
            return Err(PathError::NoSegments);
        }
        if self.segments.len() > MAX_SEGMENTS {
            return Err(PathError::TooManySegments {
                count: self.segments.len(),
            });
        }
        let mut dim: Option<usize> = None;
        for (i, s) in self.segments.iter().enumerate() {
            let mut point = |p: &[f64]| -> Result<(), PathError> {
                if !(p.len() == 2 || p.len() == 3) {
                    return Err(PathError::PointDimension {
                        segment: i,
                        found: p.len(),
                    });
                }
                if let Some(d) = dim
                    && d != p.len()
                {
                    return Err(PathError::MixedDimensions {
                        segment: i,
                        found: p.len(),
                        others: d,
                    });
                }
                dim = Some(p.len());
                range::point(p, "a path point")
                    .map_err(|source| PathError::Range { segment: i, source })
            };
            match &s.segment {
                Segment::Line { to } => point(to)?,
                Segment::Circle {
                    centre,
                    turns,
                    normal,
                } => {
                    point(centre)?;
                    if !(turns.abs() > 1e-9 && turns.abs() <= 1e4) {
                        return Err(PathError::Turns {
                            segment: i,
                            turns: *turns,
                        });
                    }
                    let len = normal.iter().map(|v| v * v).sum::<f64>().sqrt();
                    if !(len > 1e-9 && len.is_finite()) {
                        return Err(PathError::ZeroNormal { segment: i });
                    }
                }
                Segment::Polyline { points } | Segment::Spline { points } => {
                    if points.is_empty() || points.len() > MAX_POINTS {
                        return Err(PathError::PointCount {
                            segment: i,
                            count: points.len(),
                        });
                    }
                    for p in points {
                        point(p)?;
                    }
                }
            }
            let angle = |v: f64, what: &str| {
                range::angle(v, what).map_err(|source| PathError::Range { segment: i, source })
            };
            match s.end {
                EndOrientation::Keep => {}
                EndOrientation::Angle(a) => {
                    angle(a, "the end angle")?;
                }
                EndOrientation::Rpy(r) => {
                    for v in r {
                        angle(v, "an end rpy angle")?;
                    }
                }
            }
        }
        if !(self.duration >= MIN_DURATION && self.duration <= MAX_DURATION) {
            return Err(PathError::Duration {
                duration: self.duration,
            });
        }
        if let Law::Trapezoidal { ramp } = self.law
            && !(ramp > 0.0 && ramp <= 0.5)
        {
            return Err(PathError::Ramp { ramp });
        }
        if !(1..=MAX_CYCLES).contains(&self.cycles) {
            return Err(PathError::Cycles {
                cycles: self.cycles,
            });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_values_name_their_part() {
        let ok = PathDef::new("p", Law::Quintic, 1.0).line(&[1.0, 0.0]);
        assert!(ok.validate().is_ok());
        let mixed = ok.clone().line(&[1.0, 0.0, 2.0]);
        assert_eq!(mixed.validate().unwrap_err().part(), PathPart::Segment(1));
        let turns = ok.clone().circle(&[0.0, 0.0], 0.0);
        assert!(matches!(
            turns.validate(),
            Err(PathError::Turns { segment: 1, .. })
        ));
        let ramp = PathDef {
            law: Law::Trapezoidal { ramp: 0.7 },
            ..ok.clone()
        };
        assert_eq!(ramp.validate().unwrap_err().part(), PathPart::Timing);
        assert_eq!(
            ok.clone().cycles(0).validate().unwrap_err(),
            PathError::Cycles { cycles: 0 }
        );
        let short = PathDef {
            duration: 1e-4,
            ..ok
        };
        assert_eq!(
            short.validate().unwrap_err().to_string(),
            "duration is 1e-4 s: expected 0.001 s to 1e6 s"
        );
    }
}
