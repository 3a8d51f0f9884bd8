//! Scene files (YAML): named obstacles around an arm.
//!
//! A scene is either `planar` (shapes in the base xy-plane) or `spatial` (shapes in the
//! base frame). Every obstacle has a name (unique in the scene), a shape given in its own
//! frame, a pose placing that frame in the base frame, and an optional clearance margin
//! (m, default 0): a configuration is collision-free when every link's distance to the
//! obstacle exceeds the margin. Sizes are full extents (a box's `size` is its side
//! lengths), metres; angles radians unless the field ends in `_deg`.
//!
//! Reading builds the domain's shapes and obstacles ([`crate::collision::shape`]), whose
//! constructors judge every value (positive sizes, convex non-degenerate polygons, hulls
//! with volume); this adapter says where a refused value is written. [`scene`] joins the
//! scene files an arm is measured in.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use schemars::JsonSchema;
use serde::Deserialize;
use serde_saphyr::Spanned;

use super::design::{PoseSpec, angle, at};
use super::error::{Located, Location, SpecError, read_text};
use super::yaml::{FileKind, expect_kind, parse_yaml};
use crate::collision::{
    CollisionError, Obstacle, Obstacles, PlanarShape, Scene, SpatialShape, planar_pose,
};
use crate::model::{MeshMode, Space, range};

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
    /// A triangle mesh from a file (STL, OBJ, PLY or Collada), relative to this scene
    /// file (or `package://`, `file://`), times `scale` (one factor or one per axis;
    /// 0.001 for a file in millimetres), used as `mode` says (default `parts`: the
    /// convex hull of each connected piece).
    Mesh {
        file: String,
        #[serde(default)]
        #[schemars(with = "Option<serde_json::Value>")]
        scale: Option<ScaleSpec>,
        #[serde(default)]
        #[schemars(with = "Option<String>")]
        mode: Option<MeshMode>,
    },
}

/// A mesh's scale: one factor, or one per axis.
#[derive(Debug, Clone, Copy, Deserialize, JsonSchema)]
#[serde(untagged)]
pub enum ScaleSpec {
    Uniform(f64),
    PerAxis([f64; 3]),
}

impl ScaleSpec {
    pub fn factors(scale: Option<ScaleSpec>) -> [f64; 3] {
        match scale {
            None => [1.0; 3],
            Some(ScaleSpec::Uniform(s)) => [s; 3],
            Some(ScaleSpec::PerAxis(s)) => s,
        }
    }
}

/// A scene file read and validated: its obstacles (the domain's) and where each is
/// written.
#[derive(Debug, Clone)]
pub struct SceneDesc {
    pub name: String,
    pub path: PathBuf,
    pub obstacles: Obstacles,
    /// One per obstacle.
    pub locations: Vec<Location>,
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
            (Some(p), None) => {
                let locations: Vec<Location> =
                    p.value.iter().map(|o| at(path, &o.referenced)).collect();
                let obstacles = p
                    .value
                    .iter()
                    .zip(&locations)
                    .map(|(o, loc)| o.value.validate(path, loc))
                    .collect::<Result<_, _>>()?;
                (Obstacles::Planar(obstacles), locations)
            }
            (None, Some(s)) => {
                let locations: Vec<Location> =
                    s.value.iter().map(|o| at(path, &o.referenced)).collect();
                let obstacles = s
                    .value
                    .iter()
                    .zip(&locations)
                    .map(|(o, loc)| o.value.validate(path, loc))
                    .collect::<Result<_, _>>()?;
                (Obstacles::Spatial(obstacles), locations)
            }
        };
        let (obstacles, locations) = obstacles;
        let scene = Self {
            name,
            path: path.to_path_buf(),
            obstacles,
            locations,
        };
        unique_names(std::slice::from_ref(&scene))?;
        Ok(scene)
    }

    pub fn len(&self) -> usize {
        self.obstacles.len()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Name and location of every obstacle, in file order.
    pub fn names(&self) -> Vec<(&str, &Location)> {
        self.obstacles
            .names_and_margins()
            .into_iter()
            .map(|(n, _)| n)
            .zip(&self.locations)
            .collect()
    }
}

/// The scene files at `files` read and joined for `robot`, with a warning (where it is
/// written) for every obstacle out of the arm's reach ([`crate::collision::lint`]).
pub fn read_for(
    robot: &crate::model::Robot,
    files: &[PathBuf],
) -> Result<(Vec<SceneDesc>, Scene, Vec<String>), SpecError> {
    let descs = files
        .iter()
        .map(|f| SceneDesc::read(f))
        .collect::<Result<Vec<_>, _>>()?;
    let scene = scene(&descs, robot.space)?;
    let warnings = lint(robot, &descs, &scene);
    Ok((descs, scene, warnings))
}

/// A warning for every obstacle of `scene` (built from `descs`) out of the arm's reach
/// or far larger than the arm ([`crate::collision::lint`]), each where its obstacle is
/// written (nothing for an obstacle built in memory, with no file).
pub fn lint(robot: &crate::model::Robot, descs: &[SceneDesc], scene: &Scene) -> Vec<String> {
    let locations: Vec<&Location> = descs.iter().flat_map(|d| &d.locations).collect();
    let at = |k: usize| {
        locations
            .get(k)
            .filter(|l| l.line > 0)
            .map_or_else(String::new, |l| format!("{l}: "))
    };
    let far = crate::collision::lint::far_obstacles(robot, scene);
    let huge = crate::collision::lint::huge_meshes(robot, scene);
    (far.iter()
        .map(|f| format!("{}warning: {f}", at(f.obstacle))))
    .chain(
        huge.iter()
            .map(|m| format!("{}warning: {m}", at(m.obstacle))),
    )
    .collect()
}

/// The scene of every file in `scenes` together, for an arm moving in `space`: each file
/// must be of the arm's kind (planar or spatial), and names unique across the files.
pub fn scene(scenes: &[SceneDesc], space: Space) -> Result<Scene, SpecError> {
    unique_names(scenes)?;
    let mut planar = Vec::new();
    let mut spatial = Vec::new();
    let mut locations = Vec::new();
    for s in scenes {
        let (kind, fits) = match (&s.obstacles, space) {
            (Obstacles::Planar(o), Space::Planar) => {
                planar.extend(o.iter().cloned());
                ("planar", true)
            }
            (Obstacles::Spatial(o), Space::Spatial) => {
                spatial.extend(o.iter().cloned());
                ("spatial", true)
            }
            (Obstacles::Planar(_), Space::Spatial) => ("planar", false),
            (Obstacles::Spatial(_), Space::Planar) => ("spatial", false),
        };
        if !fits {
            return Err(SpecError::invalid(
                Location::start(&s.path),
                format!(
                    "a {kind} scene cannot be used with a {} arm",
                    if space == Space::Planar {
                        "planar"
                    } else {
                        "spatial"
                    }
                ),
            ));
        }
        locations.extend(s.locations.iter().cloned());
    }
    let all = match space {
        Space::Planar => Obstacles::Planar(planar),
        Space::Spatial => Obstacles::Spatial(spatial),
    };
    Scene::new(space, all).map_err(|e| {
        let at = match &e {
            CollisionError::DuplicateName { obstacle, .. }
            | CollisionError::NotPlanar { obstacle, .. }
            | CollisionError::Degenerate { obstacle, .. } => locations.get(*obstacle).cloned(),
            _ => None,
        };
        SpecError::invalid(
            at.or_else(|| scenes.first().map(|s| Location::start(&s.path)))
                .unwrap_or_else(|| Location::start(Path::new("<scene>"))),
            e.to_string(),
        )
    })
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

fn margin_of(margin: &Option<Spanned<f64>>, path: &Path) -> Result<f64, SpecError> {
    match margin {
        None => Ok(0.0),
        Some(m) => range::thickness(m.value, "margin").located(&at(path, &m.referenced)),
    }
}

impl PlanarObstacleSpec {
    fn validate(
        &self,
        path: &Path,
        location: &Location,
    ) -> Result<Obstacle<PlanarShape>, SpecError> {
        let shape = match &self.shape.value {
            PlanarShapeSpec::Circle { radius } => PlanarShape::circle(*radius),
            PlanarShapeSpec::Box { size } => PlanarShape::rectangle(*size),
            PlanarShapeSpec::Capsule { length, radius } => PlanarShape::capsule(*length, *radius),
            PlanarShapeSpec::Polygon { points } => PlanarShape::polygon(points),
        }
        .located(&at(path, &self.shape.referenced))?;
        let p = &self.pose;
        range::point(&p.xy, "pose xy").located(location)?;
        let theta = angle(p.angle, p.angle_deg, "angle", location)?.unwrap_or(0.0);
        range::angle(theta, "pose angle").located(location)?;
        let margin = margin_of(&self.margin, path)?;
        Obstacle::new(&self.name, shape, planar_pose(p.xy[0], p.xy[1], theta))
            .and_then(|o| o.with_margin(margin))
            .located(location)
    }
}

impl SpatialObstacleSpec {
    fn validate(
        &self,
        path: &Path,
        location: &Location,
    ) -> Result<Obstacle<SpatialShape>, SpecError> {
        let shape = match &self.shape.value {
            SpatialShapeSpec::Sphere { radius } => SpatialShape::sphere(*radius),
            SpatialShapeSpec::Box { size } => SpatialShape::cuboid(*size),
            SpatialShapeSpec::Cylinder { radius, length } => {
                SpatialShape::cylinder(*radius, *length)
            }
            SpatialShapeSpec::Capsule { length, radius } => SpatialShape::capsule(*length, *radius),
            SpatialShapeSpec::ConvexHull { points } => SpatialShape::convex_hull(points),
            SpatialShapeSpec::Mesh { file, scale, mode } => {
                let here = at(path, &self.shape.referenced);
                let near = path.parent().unwrap_or(Path::new("."));
                let file = super::mesh::resolve(file, near, &here)?;
                let mesh = super::mesh::read_mesh(&file, ScaleSpec::factors(*scale), &here)?;
                Ok(SpatialShape::mesh(mesh, mode.unwrap_or_default()))
            }
        }
        .located(&at(path, &self.shape.referenced))?;
        range::point(&self.pose.xyz, "pose xyz").located(location)?;
        let margin = margin_of(&self.margin, path)?;
        Obstacle::new(&self.name, shape, self.pose.isometry(location)?)
            .and_then(|o| o.with_margin(margin))
            .located(location)
    }
}

/// JSON Schema of the scene file.
pub fn scene_schema() -> serde_json::Value {
    serde_json::to_value(schemars::schema_for!(SceneFile)).expect("schema serialises")
}
