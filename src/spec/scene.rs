//! Scene files (YAML): named obstacles around an arm.
//!
//! A scene is either `planar` (shapes in the base xy-plane) or `spatial` (shapes in the
//! base frame). Every obstacle has a name (unique in the scene), a shape given in its own
//! frame, a pose placing that frame in the base frame, and an optional clearance margin
//! (m, default 0): a configuration is collision-free when every link's distance to the
//! obstacle exceeds the margin. Sizes are full extents (a box's `size` is its side
//! lengths), metres; angles radians unless the field ends in `_deg`.
//!
//! Parsing checks everything that can be judged from the file alone (positive sizes,
//! convex non-degenerate polygons, hulls with volume, unique names) and reports it with
//! its line and column; [`crate::collision`] turns the result into geometry.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use nalgebra::{Isometry3, Point2, Point3, Translation3, UnitQuaternion, Vector3};
use schemars::JsonSchema;
use serde::Deserialize;
use serde_saphyr::Spanned;

use super::design::{PoseSpec, angle, at};
use super::error::{Location, SpecError, read_text};
use super::yaml::{FileKind, expect_kind, parse_yaml};

/// A scene file.
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SceneFile {
    /// Short name used in reports (default: the file stem).
    #[serde(default)]
    pub name: Option<String>,
    #[serde(default)]
    pub description: Option<String>,
    /// Obstacles of a planar scene (for planar arms).
    #[serde(default)]
    #[schemars(with = "Option<Vec<PlanarObstacleSpec>>")]
    pub planar: Option<Spanned<Vec<Spanned<PlanarObstacleSpec>>>>,
    /// Obstacles of a spatial scene (for spatial arms).
    #[serde(default)]
    #[schemars(with = "Option<Vec<SpatialObstacleSpec>>")]
    pub spatial: Option<Spanned<Vec<Spanned<SpatialObstacleSpec>>>>,
}

/// A planar obstacle as written.
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PlanarObstacleSpec {
    pub name: String,
    #[schemars(with = "PlanarShapeSpec")]
    pub shape: Spanned<PlanarShapeSpec>,
    /// Pose of the shape's frame in the base plane (default: identity).
    #[serde(default)]
    pub pose: PlanarPoseSpec,
    /// Clearance margin, m (>= 0).
    #[serde(default)]
    #[schemars(with = "Option<f64>")]
    pub margin: Option<Spanned<f64>>,
}

/// A spatial obstacle as written.
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SpatialObstacleSpec {
    pub name: String,
    #[schemars(with = "SpatialShapeSpec")]
    pub shape: Spanned<SpatialShapeSpec>,
    /// Pose of the shape's frame in the base frame (default: identity).
    #[serde(default)]
    pub pose: PoseSpec,
    /// Clearance margin, m (>= 0).
    #[serde(default)]
    #[schemars(with = "Option<f64>")]
    pub margin: Option<Spanned<f64>>,
}

/// A pose in the plane: translation (m) and rotation about z.
#[derive(Debug, Clone, Default, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PlanarPoseSpec {
    #[serde(default)]
    pub xy: [f64; 2],
    #[serde(default)]
    pub angle: Option<f64>,
    #[serde(default)]
    pub angle_deg: Option<f64>,
}

/// Planar shapes, each in its own frame.
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum PlanarShapeSpec {
    /// A disc centred on the origin.
    Circle { radius: f64 },
    /// A rectangle centred on the origin with side lengths `size` along x and y.
    Box { size: [f64; 2] },
    /// A convex polygon with these vertices in order (either sense).
    Polygon { points: Vec<[f64; 2]> },
    /// A segment of `length` along x centred on the origin, thickened by `radius`.
    Capsule { length: f64, radius: f64 },
}

/// Spatial shapes, each in its own frame.
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum SpatialShapeSpec {
    /// A ball centred on the origin.
    Sphere { radius: f64 },
    /// A box centred on the origin with side lengths `size` along x, y, z.
    Box { size: [f64; 3] },
    /// A cylinder of `length` along z centred on the origin.
    Cylinder { radius: f64, length: f64 },
    /// A segment of `length` along z centred on the origin, thickened by `radius`.
    Capsule { length: f64, radius: f64 },
    /// The convex hull of these points (at least four, not all in one plane).
    ConvexHull { points: Vec<[f64; 3]> },
}

/// A validated planar shape (sizes positive, polygon convex with area).
#[derive(Debug, Clone, PartialEq)]
pub enum PlanarShape {
    Circle {
        radius: f64,
    },
    Box {
        half_extents: [f64; 2],
    },
    /// Counter-clockwise vertices of a convex polygon with positive area.
    Polygon {
        points: Vec<Point2<f64>>,
    },
    Capsule {
        half_length: f64,
        radius: f64,
    },
}

/// A validated spatial shape (sizes positive, hull with volume).
#[derive(Debug, Clone, PartialEq)]
pub enum SpatialShape {
    Sphere { radius: f64 },
    Box { half_extents: [f64; 3] },
    Cylinder { radius: f64, half_length: f64 },
    Capsule { half_length: f64, radius: f64 },
    ConvexHull { points: Vec<Point3<f64>> },
}

/// One validated obstacle. `pose` places the shape frame in the base frame (planar:
/// a rotation about z and a translation in the xy-plane).
#[derive(Debug, Clone)]
pub struct ObstacleDesc<S> {
    pub name: String,
    pub shape: S,
    pub pose: Isometry3<f64>,
    pub margin: f64,
    pub location: Location,
}

/// The obstacles of one scene, planar or spatial.
#[derive(Debug, Clone)]
pub enum SceneObstacles {
    Planar(Vec<ObstacleDesc<PlanarShape>>),
    Spatial(Vec<ObstacleDesc<SpatialShape>>),
}

/// A validated scene file.
#[derive(Debug, Clone)]
pub struct SceneDesc {
    pub name: String,
    pub path: PathBuf,
    pub obstacles: SceneObstacles,
}

/// Obstacles per scene file at most.
pub const MAX_OBSTACLES: usize = 10_000;

impl SceneDesc {
    /// Read and validate a scene file.
    pub fn read(path: &Path) -> Result<Self, SpecError> {
        let text = read_text(path)?;
        expect_kind(path, &text, FileKind::Scene)?;
        let file: SceneFile = parse_yaml(path, &text)?;
        let name = file.name.clone().unwrap_or_else(|| {
            path.file_stem()
                .map_or_else(|| "scene".to_string(), |s| s.to_string_lossy().into_owned())
        });
        let obstacles = match (&file.planar, &file.spatial) {
            (Some(_), Some(s)) => {
                return Err(SpecError::invalid(
                    at(path, &s.referenced),
                    "a scene is either planar or spatial: give `planar` or `spatial`, not both",
                ));
            }
            (None, None) => {
                return Err(SpecError::invalid(
                    Location::start(path),
                    "expected `planar:` or `spatial:` with a list of obstacles",
                ));
            }
            (Some(p), _) if p.value.len() > MAX_OBSTACLES => {
                return Err(SpecError::invalid(
                    at(path, &p.referenced),
                    format!(
                        "{} obstacles: a scene holds at most {MAX_OBSTACLES} (split it into several scene files)",
                        p.value.len()
                    ),
                ));
            }
            (_, Some(sp)) if sp.value.len() > MAX_OBSTACLES => {
                return Err(SpecError::invalid(
                    at(path, &sp.referenced),
                    format!(
                        "{} obstacles: a scene holds at most {MAX_OBSTACLES} (split it into several scene files)",
                        sp.value.len()
                    ),
                ));
            }
            (Some(p), None) => SceneObstacles::Planar(
                p.value
                    .iter()
                    .map(|o| o.value.validate(path, &at(path, &o.referenced)))
                    .collect::<Result<_, _>>()?,
            ),
            (None, Some(s)) => SceneObstacles::Spatial(
                s.value
                    .iter()
                    .map(|o| o.value.validate(path, &at(path, &o.referenced)))
                    .collect::<Result<_, _>>()?,
            ),
        };
        let scene = Self {
            name,
            path: path.to_path_buf(),
            obstacles,
        };
        unique_names(std::slice::from_ref(&scene))?;
        Ok(scene)
    }

    pub fn len(&self) -> usize {
        match &self.obstacles {
            SceneObstacles::Planar(o) => o.len(),
            SceneObstacles::Spatial(o) => o.len(),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Name and location of every obstacle, in file order.
    pub fn names(&self) -> Vec<(&str, &Location)> {
        match &self.obstacles {
            SceneObstacles::Planar(o) => o.iter().map(|o| (o.name.as_str(), &o.location)).collect(),
            SceneObstacles::Spatial(o) => {
                o.iter().map(|o| (o.name.as_str(), &o.location)).collect()
            }
        }
    }
}

/// Obstacle names must be unique over all the scenes used together.
pub fn unique_names(scenes: &[SceneDesc]) -> Result<(), SpecError> {
    let mut seen: BTreeMap<&str, &Location> = BTreeMap::new();
    for scene in scenes {
        for (name, location) in scene.names() {
            if let Some(first) = seen.insert(name, location) {
                return Err(SpecError::invalid(
                    location.clone(),
                    format!(
                        "duplicate obstacle name `{name}` (first defined at {first}): names must be unique"
                    ),
                ));
            }
        }
    }
    Ok(())
}

fn positive(v: f64, what: &str, location: &Location) -> Result<f64, SpecError> {
    super::range::length(v, what, location)
}

fn margin_of(margin: &Option<Spanned<f64>>, path: &Path) -> Result<f64, SpecError> {
    match margin {
        None => Ok(0.0),
        Some(m) => super::range::thickness(m.value, "margin", &at(path, &m.referenced)),
    }
}

fn finite_points<const N: usize>(
    points: &[[f64; N]],
    location: &Location,
) -> Result<(), SpecError> {
    for p in points {
        super::range::point(p, "a point coordinate", location)?;
    }
    Ok(())
}

impl PlanarObstacleSpec {
    fn validate(
        &self,
        path: &Path,
        location: &Location,
    ) -> Result<ObstacleDesc<PlanarShape>, SpecError> {
        let sloc = at(path, &self.shape.referenced);
        let shape = match &self.shape.value {
            PlanarShapeSpec::Circle { radius } => PlanarShape::Circle {
                radius: positive(*radius, "circle radius", &sloc)?,
            },
            PlanarShapeSpec::Box { size } => PlanarShape::Box {
                half_extents: [
                    positive(size[0], "box size x", &sloc)? / 2.0,
                    positive(size[1], "box size y", &sloc)? / 2.0,
                ],
            },
            PlanarShapeSpec::Capsule { length, radius } => PlanarShape::Capsule {
                half_length: positive(*length, "capsule length", &sloc)? / 2.0,
                radius: positive(*radius, "capsule radius", &sloc)?,
            },
            PlanarShapeSpec::Polygon { points } => {
                finite_points(points, &sloc)?;
                PlanarShape::Polygon {
                    points: convex_polygon(points, &sloc)?,
                }
            }
        };
        let p = &self.pose;
        super::range::point(&p.xy, "pose xy", location)?;
        let theta = angle(p.angle, p.angle_deg, "angle", location)?.unwrap_or(0.0);
        super::range::angle(theta, "pose angle", location)?;
        let pose = Isometry3::from_parts(
            Translation3::new(p.xy[0], p.xy[1], 0.0),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), theta),
        );
        Ok(ObstacleDesc {
            name: checked_name(&self.name, location)?,
            shape,
            pose,
            margin: margin_of(&self.margin, path)?,
            location: location.clone(),
        })
    }
}

impl SpatialObstacleSpec {
    fn validate(
        &self,
        path: &Path,
        location: &Location,
    ) -> Result<ObstacleDesc<SpatialShape>, SpecError> {
        let sloc = at(path, &self.shape.referenced);
        let shape = match &self.shape.value {
            SpatialShapeSpec::Sphere { radius } => SpatialShape::Sphere {
                radius: positive(*radius, "sphere radius", &sloc)?,
            },
            SpatialShapeSpec::Box { size } => SpatialShape::Box {
                half_extents: [
                    positive(size[0], "box size x", &sloc)? / 2.0,
                    positive(size[1], "box size y", &sloc)? / 2.0,
                    positive(size[2], "box size z", &sloc)? / 2.0,
                ],
            },
            SpatialShapeSpec::Cylinder { radius, length } => SpatialShape::Cylinder {
                radius: positive(*radius, "cylinder radius", &sloc)?,
                half_length: positive(*length, "cylinder length", &sloc)? / 2.0,
            },
            SpatialShapeSpec::Capsule { length, radius } => SpatialShape::Capsule {
                half_length: positive(*length, "capsule length", &sloc)? / 2.0,
                radius: positive(*radius, "capsule radius", &sloc)?,
            },
            SpatialShapeSpec::ConvexHull { points } => {
                finite_points(points, &sloc)?;
                SpatialShape::ConvexHull {
                    points: hull_points(points, &sloc)?,
                }
            }
        };
        super::range::point(&self.pose.xyz, "pose xyz", location)?;
        Ok(ObstacleDesc {
            name: checked_name(&self.name, location)?,
            shape,
            pose: self.pose.isometry(location)?,
            margin: margin_of(&self.margin, path)?,
            location: location.clone(),
        })
    }
}

fn checked_name(name: &str, location: &Location) -> Result<String, SpecError> {
    if name.trim().is_empty() {
        Err(SpecError::invalid(
            location.clone(),
            "obstacle name must not be empty",
        ))
    } else {
        Ok(name.to_string())
    }
}

/// The vertices of a convex polygon, counter-clockwise; refuses fewer than three points,
/// repeated or collinear-only points (no area) and non-convex or self-crossing outlines.
fn convex_polygon(points: &[[f64; 2]], location: &Location) -> Result<Vec<Point2<f64>>, SpecError> {
    let degenerate = |why: &str| {
        SpecError::invalid(
            location.clone(),
            format!(
                "degenerate polygon: {why}; expected at least three vertices of a convex polygon in order"
            ),
        )
    };
    if points.len() < 3 {
        return Err(degenerate(&format!("{} vertices", points.len())));
    }
    let pts: Vec<Point2<f64>> = points.iter().map(|p| Point2::new(p[0], p[1])).collect();
    let n = pts.len();
    let area2: f64 = (0..n)
        .map(|i| {
            let (a, b) = (pts[i], pts[(i + 1) % n]);
            a.x * b.y - a.y * b.x
        })
        .sum();
    let scale = pts
        .iter()
        .map(|p| p.coords.amax())
        .fold(0.0_f64, f64::max)
        .max(1e-300);
    if area2.abs() <= 1e-12 * scale * scale {
        return Err(degenerate("its area is zero"));
    }
    let sense = area2.signum();
    for i in 0..n {
        let (a, b, c) = (pts[i], pts[(i + 1) % n], pts[(i + 2) % n]);
        if (b - a).norm() <= 1e-12 * scale {
            return Err(degenerate(&format!(
                "vertex {} repeats vertex {}",
                (i + 1) % n,
                i
            )));
        }
        let turn = (b - a).perp(&(c - b));
        if turn * sense < -1e-12 * scale * scale {
            return Err(SpecError::invalid(
                location.clone(),
                format!(
                    "polygon is not convex at vertex {} ({}, {}): list the vertices of a convex polygon in order",
                    (i + 1) % n,
                    b.x,
                    b.y
                ),
            ));
        }
    }
    // The turning angles of a convex outline sum to one full turn; more means it winds
    // around twice (a star).
    let winding: f64 = (0..n)
        .map(|i| {
            let (a, b, c) = (pts[i], pts[(i + 1) % n], pts[(i + 2) % n]);
            let (u, v) = (b - a, c - b);
            u.perp(&v).atan2(u.dot(&v))
        })
        .sum();
    if (winding.abs() - std::f64::consts::TAU).abs() > 1e-6 {
        return Err(degenerate("the outline crosses itself"));
    }
    let mut pts = pts;
    if sense < 0.0 {
        pts.reverse();
    }
    Ok(pts)
}

/// Points of a convex hull with volume (at least four, not all in a plane).
fn hull_points(points: &[[f64; 3]], location: &Location) -> Result<Vec<Point3<f64>>, SpecError> {
    let pts: Vec<Point3<f64>> = points
        .iter()
        .map(|p| Point3::new(p[0], p[1], p[2]))
        .collect();
    let degenerate = |why: &str| {
        SpecError::invalid(
            location.clone(),
            format!(
                "degenerate convex hull: {why}; expected at least four points not all in one plane"
            ),
        )
    };
    if pts.len() < 4 {
        return Err(degenerate(&format!("{} points", pts.len())));
    }
    let scale = pts
        .iter()
        .map(|p| p.coords.amax())
        .fold(0.0_f64, f64::max)
        .max(1e-300);
    let p0 = pts[0];
    let far = |f: &dyn Fn(&Point3<f64>) -> f64| {
        pts.iter()
            .copied()
            .max_by(|a, b| f(a).total_cmp(&f(b)))
            .expect("non-empty")
    };
    let p1 = far(&|p| (p - p0).norm());
    let axis = p1 - p0;
    let p2 = far(&|p| axis.cross(&(p - p0)).norm());
    let normal = axis.cross(&(p2 - p0));
    let p3 = far(&|p| normal.dot(&(p - p0)).abs());
    let volume6 = normal.dot(&(p3 - p0)).abs();
    if volume6 <= 1e-12 * scale.powi(3) {
        return Err(degenerate("the points have no volume"));
    }
    Ok(pts)
}

/// JSON Schema of the scene file.
pub fn scene_schema() -> serde_json::Value {
    serde_json::to_value(schemars::schema_for!(SceneFile)).expect("schema serialises")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn loc() -> Location {
        Location::start(Path::new("t.yaml"))
    }

    #[test]
    fn polygons_are_checked_and_made_counter_clockwise() {
        let cw = [[0.0, 0.0], [0.0, 1.0], [1.0, 1.0], [1.0, 0.0]];
        let p = convex_polygon(&cw, &loc()).unwrap();
        assert_eq!(p[0], Point2::new(1.0, 0.0));
        assert!(convex_polygon(&[[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]], &loc()).is_err());
        assert!(convex_polygon(&[[0.0, 0.0], [1.0, 0.0]], &loc()).is_err());
        let dented = [[0.0, 0.0], [2.0, 0.0], [1.0, 0.5], [2.0, 2.0], [0.0, 2.0]];
        assert!(convex_polygon(&dented, &loc()).is_err());
        let star = [
            [0.0, 1.0],
            [0.59, -0.81],
            [-0.95, 0.31],
            [0.95, 0.31],
            [-0.59, -0.81],
        ];
        assert!(convex_polygon(&star, &loc()).is_err());
    }

    #[test]
    fn hulls_need_volume() {
        let flat = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [1.0, 1.0, 0.0],
        ];
        assert!(hull_points(&flat, &loc()).is_err());
        let tet = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
        ];
        assert_eq!(hull_points(&tet, &loc()).unwrap().len(), 4);
    }
}
