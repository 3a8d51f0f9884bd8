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
use super::error::{Located, Location, SpecError, read_text};
use super::yaml::{FileKind, expect_kind, parse_yaml};
use crate::model::{Frame, Robot, range};
use crate::task::path::{
    EndOrientation, PathDef, PathError, PathPart, Segment, SegmentDef, TaskPath,
};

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
pub enum LawSpec {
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
    pub law: LawSpec,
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

/// A start configuration that does not fit the arm: the one given, or the file's.
#[derive(Debug, thiserror::Error)]
pub enum StartError {
    #[error("{0}")]
    Given(String),
    #[error(transparent)]
    File(SpecError),
}

/// A path file read and validated: the domain's description, the start configuration,
/// and where each part is written.
#[derive(Debug, Clone)]
pub struct PathDesc {
    pub def: PathDef,
    pub path: PathBuf,
    /// None: home.
    pub start: Option<Vec<f64>>,
    pub start_location: Location,
    /// One per segment.
    pub segment_locations: Vec<Location>,
    pub timing_location: Location,
    pub cycles_location: Location,
    /// The file as a whole.
    pub location: Location,
}

impl PathDesc {
    /// Where the part a path error names is written.
    pub fn locate(&self, e: PathError) -> SpecError {
        let at = match e.part() {
            PathPart::Whole => &self.location,
            PathPart::Segment(i) => self.segment_locations.get(i).unwrap_or(&self.location),
            PathPart::Timing => &self.timing_location,
            PathPart::Cycles => &self.cycles_location,
        };
        SpecError::invalid(at.clone(), e.to_string())
    }

    /// The path from the tool pose `start` for `robot` ([`TaskPath::new`]), its errors
    /// located in the file.
    pub fn task_path(&self, robot: &Robot, start: &Frame) -> Result<TaskPath, SpecError> {
        TaskPath::new(&self.def, robot, start).map_err(|e| self.locate(e))
    }

    /// The start configuration for `robot`: `given` (a command line's), else the file's,
    /// else home; the file's is refused, where it is written, when its length is not the
    /// arm's.
    pub fn start(&self, robot: &Robot, given: Option<Vec<f64>>) -> Result<Vec<f64>, StartError> {
        let (q0, from_file) = match (given, &self.start) {
            (Some(q), _) => (q, false),
            (None, Some(q)) => (q.clone(), true),
            (None, None) => (robot.home.clone(), false),
        };
        if q0.len() == robot.dof() {
            return Ok(q0);
        }
        let msg = format!(
            "the start configuration has {} values, the arm has {} joints",
            q0.len(),
            robot.dof()
        );
        Err(if from_file {
            StartError::File(SpecError::invalid(self.start_location.clone(), msg))
        } else {
            StartError::Given(msg)
        })
    }

    /// The path file at `path` read for `robot` and started at [`PathDesc::start`]'s
    /// configuration: the task path and that configuration.
    pub fn load(
        path: &Path,
        robot: &Robot,
        given: Option<Vec<f64>>,
    ) -> Result<(TaskPath, Vec<f64>), StartError> {
        let desc = Self::read(path).map_err(StartError::File)?;
        let q0 = desc.start(robot, given)?;
        let pose = crate::kinematics::tool_pose(&robot.chain, &q0);
        let task = desc.task_path(robot, &pose).map_err(StartError::File)?;
        Ok((task, q0))
    }

    /// Read and validate a path file.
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
                            )
                            .located(&loc)?;
                        }
                        (Some(q.clone()), loc)
                    }
                }
            }
        };
        let mut segments = Vec::with_capacity(file.segments.len());
        let mut segment_locations = Vec::with_capacity(file.segments.len());
        for s in &file.segments {
            let loc = at(path, &s.referenced);
            segments.push(s.value.segment(&loc)?);
            segment_locations.push(loc);
        }
        let t = &file.timing;
        let timing_location = at(path, &t.referenced);
        let law = match (t.value.law, t.value.ramp) {
            (LawSpec::Trapezoidal, r) => crate::task::path::Law::Trapezoidal {
                ramp: r.unwrap_or(0.25),
            },
            (_, Some(_)) => {
                return Err(SpecError::invalid(
                    timing_location,
                    "`ramp` belongs to the trapezoidal law",
                ));
            }
            (LawSpec::ConstantSpeed, None) => crate::task::path::Law::ConstantSpeed,
            (LawSpec::Quintic, None) => crate::task::path::Law::Quintic,
        };
        let (cycles, cycles_location) = match &file.cycles {
            None => (1, whole.clone()),
            Some(c) => (c.value, at(path, &c.referenced)),
        };
        let name = file.name.clone().unwrap_or_else(|| {
            path.file_stem()
                .map_or("path".into(), |s| s.to_string_lossy().into_owned())
        });
        let desc = Self {
            def: PathDef {
                name,
                segments,
                law,
                duration: t.value.duration,
                cycles,
            },
            path: path.to_path_buf(),
            start,
            start_location,
            segment_locations,
            timing_location,
            cycles_location,
            location: whole,
        };
        desc.def.validate().map_err(|e| desc.locate(e))?;
        Ok(desc)
    }
}

impl SegmentSpec {
    /// The segment as the domain describes it: the fields its kind takes, and no other.
    fn segment(&self, loc: &Location) -> Result<SegmentDef, SpecError> {
        let g = self;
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
                loc.clone(),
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
        let segment = match g.kind {
            SegmentKind::Line => {
                need(g.to.is_some(), "to")?;
                Segment::Line {
                    to: g.to.clone().unwrap_or_default(),
                }
            }
            SegmentKind::Circle => {
                need(g.centre.is_some(), "centre")?;
                need(g.turns.is_some(), "turns")?;
                Segment::Circle {
                    centre: g.centre.clone().unwrap_or_default(),
                    turns: g.turns.unwrap_or(0.0),
                    normal: g.normal.unwrap_or([0.0, 0.0, 1.0]),
                }
            }
            SegmentKind::Polyline => {
                need(g.points.is_some(), "points")?;
                Segment::Polyline {
                    points: g.points.clone().unwrap_or_default(),
                }
            }
            SegmentKind::Spline => {
                need(g.points.is_some(), "points")?;
                Segment::Spline {
                    points: g.points.clone().unwrap_or_default(),
                }
            }
        };
        let end = match (angle(g.angle, g.angle_deg, "angle", loc)?, g.rpy, g.rpy_deg) {
            (None, None, None) => EndOrientation::Keep,
            (Some(a), None, None) => EndOrientation::Angle(a),
            (None, Some(r), None) => EndOrientation::Rpy(r),
            (None, None, Some(r)) => EndOrientation::Rpy(r.map(f64::to_radians)),
            _ => {
                return Err(SpecError::invalid(
                    loc.clone(),
                    "give one end orientation: angle, angle_deg, rpy or rpy_deg",
                ));
            }
        };
        Ok(SegmentDef { segment, end })
    }
}
