//! Task path files (YAML, under `designs/paths/`): a tool path made of segments, from the
//! start configuration's tool point, with a timing law and a cycle count.
//!
//! ```yaml
//! name: circle-3r
//! start: home                      # or a joint vector [q1, q2, ...] (rad or m)
//! segments:                        # from the start configuration's tool point
//!   - { type: circle, centre: [1.5, 1.0], turns: 1 }   # through the current point; turns < 0: clockwise
//!   - { type: line, to: [0.5, 2.0] }
//!   - { type: polyline, points: [[1.0, 2.0], [1.5, 1.5]] }
//!   - { type: spline, points: [[1.2, 1.0], [1.8, 1.2]] }   # C2 cubic through the points
//! timing: { law: constant_speed, duration: 1.0 }         # constant_speed | quintic | trapezoidal
//! cycles: 1                        # repeat a closed path
//! ```
//!
//! Points are 2 numbers for planar arms and 3 for spatial ones (m, base frame). A circle
//! turns about `normal` (default +z) through the current point; a segment may end with an
//! orientation for pose tasks (`rpy` or `rpy_deg`, the URDF convention) or a tool angle
//! for planar position-and-angle tasks (`angle` or `angle_deg`), reached by slerp (or
//! linearly in the angle) along the segment. `trapezoidal` timing spends `ramp` (default
//! 0.25) of the duration accelerating and as much decelerating.

use std::path::{Path, PathBuf};

use schemars::JsonSchema;
use serde::Deserialize;
use serde_saphyr::Spanned;

use super::design::{angle, at};
use super::error::{Location, SpecError, read_text};
use super::range;
use super::yaml::{FileKind, expect_kind, parse_yaml};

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

/// The start configuration: `home` or a joint vector.
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(untagged)]
pub enum StartSpec {
    Named(String),
    Joints(Vec<f64>),
}

/// The kinds of segment.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum SegmentKind {
    /// A straight line to `to`.
    Line,
    /// `turns` turns about `centre` through the current point (negative: clockwise seen
    /// from `normal`, default +z).
    Circle,
    /// Straight lines through `points` in turn.
    Polyline,
    /// A C2 cubic spline through the current point and `points` (natural ends).
    Spline,
}

/// One segment as written: `type` and the fields that kind takes, and optionally the
/// orientation it ends in.
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SegmentSpec {
    #[serde(rename = "type")]
    pub kind: SegmentKind,
    /// line: the end point, m.
    #[serde(default)]
    pub to: Option<Vec<f64>>,
    /// circle: the centre, m.
    #[serde(default)]
    pub centre: Option<Vec<f64>>,
    /// circle: turns (negative: clockwise).
    #[serde(default)]
    pub turns: Option<f64>,
    /// circle (spatial): the axis the circle turns about.
    #[serde(default)]
    pub normal: Option<[f64; 3]>,
    /// polyline, spline: the points, m.
    #[serde(default)]
    pub points: Option<Vec<Vec<f64>>>,
    /// End orientation of a pose task, roll-pitch-yaw in rad.
    #[serde(default)]
    pub rpy: Option<[f64; 3]>,
    /// End orientation of a pose task, roll-pitch-yaw in degrees.
    #[serde(default)]
    pub rpy_deg: Option<[f64; 3]>,
    /// End tool angle of a planar position-and-angle task, rad.
    #[serde(default)]
    pub angle: Option<f64>,
    /// End tool angle of a planar position-and-angle task, degrees.
    #[serde(default)]
    pub angle_deg: Option<f64>,
}

/// A timing law over one cycle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Law {
    /// Constant tool speed along the path.
    ConstantSpeed,
    /// Rest to rest: s(t) a quintic with zero speed and acceleration at both ends.
    Quintic,
    /// Rest to rest: constant acceleration, cruise, constant deceleration.
    Trapezoidal,
}

#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct TimingSpec {
    pub law: Law,
    /// Duration of one cycle, s.
    pub duration: f64,
    /// Trapezoidal only: the fraction of the duration spent accelerating (0 < ramp <= 0.5).
    #[serde(default)]
    pub ramp: Option<f64>,
}

/// A path file as written.
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PathFile {
    #[serde(default)]
    pub name: Option<String>,
    #[serde(default)]
    pub description: Option<String>,
    #[serde(default)]
    #[schemars(with = "Option<StartSpec>")]
    pub start: Option<Spanned<StartSpec>>,
    #[schemars(with = "Vec<SegmentSpec>")]
    pub segments: Vec<Spanned<SegmentSpec>>,
    #[schemars(with = "TimingSpec")]
    pub timing: Spanned<TimingSpec>,
    #[serde(default)]
    #[schemars(with = "Option<usize>")]
    pub cycles: Option<Spanned<usize>>,
}

/// A validated segment: points have the path's dimension (2 or 3).
#[derive(Debug, Clone, PartialEq)]
pub enum SegmentDesc {
    Line {
        to: Vec<f64>,
    },
    Circle {
        centre: Vec<f64>,
        turns: f64,
        normal: [f64; 3],
    },
    Polyline {
        points: Vec<Vec<f64>>,
    },
    Spline {
        points: Vec<Vec<f64>>,
    },
}

/// A segment's end orientation, validated (radians).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum EndDesc {
    Keep,
    Rpy([f64; 3]),
    Angle(f64),
}

/// A validated path file.
#[derive(Debug, Clone)]
pub struct PathDesc {
    pub name: String,
    pub path: PathBuf,
    /// None: home.
    pub start: Option<Vec<f64>>,
    pub start_location: Location,
    /// Point dimension: 2 (planar) or 3 (spatial).
    pub dim: usize,
    pub segments: Vec<(SegmentDesc, EndDesc, Location)>,
    pub law: Law,
    pub duration: f64,
    pub ramp: f64,
    pub cycles: usize,
    pub location: Location,
}

impl PathDesc {
    pub fn read(path: &Path) -> Result<Self, SpecError> {
        let text = read_text(path)?;
        expect_kind(path, &text, FileKind::Path)?;
        let file: PathFile = parse_yaml(path, &text)?;
        let whole = Location::start(path);
        let (start, start_location) = match &file.start {
            None => (None, whole.clone()),
            Some(s) => {
                let loc = at(path, &s.referenced);
                match &s.value {
                    StartSpec::Named(n) if n == "home" => (None, loc),
                    StartSpec::Named(n) => {
                        return Err(SpecError::invalid(
                            loc,
                            format!("start `{n}`: expected `home` or a joint vector [q1, q2, ...]"),
                        ));
                    }
                    StartSpec::Joints(q) => {
                        for &v in q {
                            range::magnitude(
                                v,
                                range::MAX_POSITION_LIMIT,
                                false,
                                "a start joint value",
                                "(rad or m)",
                                &loc,
                            )?;
                        }
                        (Some(q.clone()), loc)
                    }
                }
            }
        };
        if file.segments.is_empty() {
            return Err(SpecError::invalid(
                whole,
                "a path needs at least one segment",
            ));
        }
        if file.segments.len() > MAX_SEGMENTS {
            return Err(SpecError::invalid(
                whole,
                format!("{} segments: at most {MAX_SEGMENTS}", file.segments.len()),
            ));
        }
        let mut dim: Option<usize> = None;
        let mut check_point = |p: &[f64], loc: &Location| -> Result<(), SpecError> {
            if !(p.len() == 2 || p.len() == 3) {
                return Err(SpecError::invalid(
                    loc.clone(),
                    format!(
                        "a point has {} coordinates: expected 2 (planar) or 3 (spatial)",
                        p.len()
                    ),
                ));
            }
            if let Some(d) = dim
                && d != p.len()
            {
                return Err(SpecError::invalid(
                    loc.clone(),
                    format!(
                        "a point has {} coordinates where the path's others have {d}",
                        p.len()
                    ),
                ));
            }
            dim = Some(p.len());
            range::point(p, "a path point", loc)
        };
        let mut segments = Vec::with_capacity(file.segments.len());
        for s in &file.segments {
            let loc = at(path, &s.referenced);
            let g = &s.value;
            let given = [
                ("to", g.to.is_some()),
                ("centre", g.centre.is_some()),
                ("turns", g.turns.is_some()),
                ("normal", g.normal.is_some()),
                ("points", g.points.is_some()),
            ];
            let takes: &[&str] = match g.kind {
                SegmentKind::Line => &["to"],
                SegmentKind::Circle => &["centre", "turns", "normal"],
                SegmentKind::Polyline | SegmentKind::Spline => &["points"],
            };
            if let Some((extra, _)) = given.iter().find(|(k, set)| *set && !takes.contains(k)) {
                return Err(SpecError::invalid(
                    loc,
                    format!(
                        "a {:?} segment takes no `{extra}` (it takes {})",
                        g.kind,
                        takes.join(", ")
                    )
                    .to_lowercase(),
                ));
            }
            let need = |v: bool, what: &str| {
                if v {
                    Ok(())
                } else {
                    Err(SpecError::invalid(
                        loc.clone(),
                        format!("this segment needs `{what}`"),
                    ))
                }
            };
            let seg = match g.kind {
                SegmentKind::Line => {
                    need(g.to.is_some(), "to")?;
                    let to = g.to.clone().unwrap_or_default();
                    check_point(&to, &loc)?;
                    SegmentDesc::Line { to }
                }
                SegmentKind::Circle => {
                    need(g.centre.is_some(), "centre")?;
                    need(g.turns.is_some(), "turns")?;
                    let centre = g.centre.clone().unwrap_or_default();
                    let turns = g.turns.unwrap_or(0.0);
                    check_point(&centre, &loc)?;
                    if !(turns.abs() > 1e-9 && turns.abs() <= 1e4) {
                        return Err(SpecError::invalid(
                            loc,
                            format!(
                                "turns is {turns}: expected a non-zero number of turns within 1e4 (negative: clockwise)"
                            ),
                        ));
                    }
                    let normal = g.normal.unwrap_or([0.0, 0.0, 1.0]);
                    let len = (normal[0].powi(2) + normal[1].powi(2) + normal[2].powi(2)).sqrt();
                    if !(len > 1e-9 && len.is_finite()) {
                        return Err(SpecError::invalid(
                            loc,
                            "the circle's normal must be a non-zero vector",
                        ));
                    }
                    SegmentDesc::Circle {
                        centre,
                        turns,
                        normal: [normal[0] / len, normal[1] / len, normal[2] / len],
                    }
                }
                SegmentKind::Polyline | SegmentKind::Spline => {
                    need(g.points.is_some(), "points")?;
                    let points = g.points.clone().unwrap_or_default();
                    if points.is_empty() || points.len() > MAX_POINTS {
                        return Err(SpecError::invalid(
                            loc,
                            format!("{} points: expected 1 to {MAX_POINTS}", points.len()),
                        ));
                    }
                    for p in &points {
                        check_point(p, &loc)?;
                    }
                    if g.kind == SegmentKind::Spline {
                        SegmentDesc::Spline { points }
                    } else {
                        SegmentDesc::Polyline { points }
                    }
                }
            };
            let end = g;
            let end = match (
                angle(end.angle, end.angle_deg, "angle", &loc)?,
                end.rpy,
                end.rpy_deg,
            ) {
                (None, None, None) => EndDesc::Keep,
                (Some(a), None, None) => EndDesc::Angle(range::angle(a, "the end angle", &loc)?),
                (None, Some(r), None) => EndDesc::Rpy(r),
                (None, None, Some(r)) => EndDesc::Rpy(r.map(f64::to_radians)),
                _ => {
                    return Err(SpecError::invalid(
                        loc,
                        "give one end orientation: angle, angle_deg, rpy or rpy_deg",
                    ));
                }
            };
            if let EndDesc::Rpy(r) = end {
                for v in r {
                    range::angle(v, "an end rpy angle", &loc)?;
                }
            }
            segments.push((seg, end, loc));
        }
        let t = &file.timing;
        let tloc = at(path, &t.referenced);
        if !(t.value.duration >= MIN_DURATION && t.value.duration <= MAX_DURATION) {
            return Err(SpecError::invalid(
                tloc,
                format!(
                    "duration is {:e} s: expected {MIN_DURATION} s to {MAX_DURATION:e} s",
                    t.value.duration
                ),
            ));
        }
        let ramp = match (t.value.law, t.value.ramp) {
            (Law::Trapezoidal, r) => {
                let r = r.unwrap_or(0.25);
                if !(r > 0.0 && r <= 0.5) {
                    return Err(SpecError::invalid(
                        tloc,
                        format!("ramp is {r}: expected a fraction of the duration in (0, 0.5]"),
                    ));
                }
                r
            }
            (_, Some(_)) => {
                return Err(SpecError::invalid(
                    tloc,
                    "`ramp` belongs to the trapezoidal law",
                ));
            }
            (_, None) => 0.0,
        };
        let cycles = match &file.cycles {
            None => 1,
            Some(c) if (1..=MAX_CYCLES).contains(&c.value) => c.value,
            Some(c) => {
                return Err(SpecError::invalid(
                    at(path, &c.referenced),
                    format!("cycles is {}: expected 1 to {MAX_CYCLES}", c.value),
                ));
            }
        };
        let name = file.name.clone().unwrap_or_else(|| {
            path.file_stem()
                .map_or("path".into(), |s| s.to_string_lossy().into_owned())
        });
        Ok(Self {
            name,
            path: path.to_path_buf(),
            start,
            start_location,
            dim: dim.unwrap_or(2),
            segments,
            law: t.value.law,
            duration: t.value.duration,
            ramp,
            cycles,
            location: whole,
        })
    }
}
