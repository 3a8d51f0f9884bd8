//! Robots from files: a design YAML or a URDF read into a [`RobotBuilder`], with where
//! each part is written, and built by the model's own validation. A [`ModelError`]
//! comes back located at the part it names.

use std::path::Path;

use nalgebra::{Isometry3, Vector3};

use super::design::{CollisionSource, LoadedDesign, TaskSpec};
use super::error::{Location, SpecError};
use super::{is_urdf, urdf};
use crate::model::{
    Body, JointDesc, JointKind, LinkGeometry, ModelError, Part, Robot, RobotBuilder, SelfCollision,
    Space, SpatialShape, Task,
};

/// A chain as read from a file: the model's joint descriptions, where each joint is
/// written, the tool frame (in the last joint frame) and whether the file describes a
/// planar arm.
#[derive(Debug, Clone)]
pub struct ChainDesc {
    pub joints: Vec<JointDesc>,
    /// One per joint.
    pub locations: Vec<Location>,
    pub tool: Isometry3<f64>,
    pub planar: bool,
    /// Where the chain as a whole is written.
    pub location: Location,
    /// Collision bodies read from the file (a URDF's `<collision>` elements): the base,
    /// then one per joint; None when the file has none.
    /// Err: why they cannot be used (where, and what), said when the design asks for
    /// them and noted when it falls back to capsules.
    pub bodies: Option<Result<Vec<crate::model::Body>, (Location, String)>>,
}

/// Where each part of a robot description is written.
#[derive(Debug, Clone)]
pub struct Sites {
    pub chain: Location,
    pub joints: Vec<Location>,
    pub home: Location,
    pub task: Location,
    pub characteristic_length: Location,
    pub gravity: Location,
}

impl Sites {
    /// Every part at `location` (a file whose parts have no positions of their own).
    pub fn all_at(location: Location, joints: usize) -> Self {
        Self {
            joints: vec![location.clone(); joints],
            home: location.clone(),
            task: location.clone(),
            characteristic_length: location.clone(),
            gravity: location.clone(),
            chain: location,
        }
    }

    /// Where `part` is written.
    pub fn of(&self, part: Part) -> &Location {
        match part {
            Part::Chain | Part::Tool => &self.chain,
            Part::Joint(i) => self.joints.get(i).unwrap_or(&self.chain),
            Part::Home => &self.home,
            Part::Task => &self.task,
            Part::CharacteristicLength => &self.characteristic_length,
            Part::Gravity => &self.gravity,
        }
    }

    /// The model's error, located.
    pub fn locate(&self, e: ModelError) -> SpecError {
        SpecError::invalid(self.of(e.part()).clone(), e.to_string())
    }
}

/// Load a robot from a design YAML or a URDF. `tip` selects the URDF tool link (for a
/// design file that names a URDF, its `urdf.tip` is used unless `tip` is given).
///
/// ```
/// let robot = redarm::spec::load_robot(std::path::Path::new("designs/planar-3r.yaml"), None)?;
/// assert_eq!((robot.name.as_str(), robot.dof()), ("planar-3r", 3));
/// // An error says where: file, line and column.
/// let e = redarm::spec::load_robot(std::path::Path::new("obstacles/wall.yaml"), None).unwrap_err();
/// assert!(e.to_string().starts_with("obstacles/wall.yaml:1:1: this is a scene file"));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn load_robot(path: &Path, tip: Option<&str>) -> Result<Robot, SpecError> {
    if is_urdf(path) {
        let (chain, notes) = urdf::read_chain_with_notes(path, tip)?;
        let name = path
            .file_stem()
            .map_or("robot".into(), |s| s.to_string_lossy().into_owned());
        let sites = Sites {
            joints: chain.locations.clone(),
            ..Sites::all_at(chain.location.clone(), 0)
        };
        let bodies = chain.bodies.clone();
        let mut b = builder_of(&name, Space::Spatial, chain);
        for n in notes {
            b = b.note(n);
        }
        b = with_geometry(b, bodies, None)?;
        // A bare URDF cannot state L; a chain with no length gets 1 m, said on stderr.
        if !(b.described_length() > 1e-12) {
            b = b
                .note("the chain has no link length: singularity measures use L = 1 m")
                .characteristic_length(1.0);
        }
        return b.build().map_err(|e| sites.locate(e));
    }
    build_robot(&LoadedDesign::read(path)?, tip)
}

/// A mesh this many times the arm's size draws a warning (a file in millimetres is 1000
/// times too large).
pub const SUSPICIOUS_MESH_RATIO: f64 = 100.0;

/// The builder with the collision geometry `source` asks for (None: the URDF's when it
/// has collision elements that can all be read, else capsules, with a note saying why).
fn with_geometry(
    mut b: RobotBuilder,
    bodies: Option<Result<Vec<Body>, (Location, String)>>,
    source: Option<(CollisionSource, Location)>,
) -> Result<RobotBuilder, SpecError> {
    let bodies = match (source, bodies) {
        (Some((CollisionSource::Capsules, _)), _) | (None, None) => return Ok(b),
        (Some((CollisionSource::Urdf, at)), None) => {
            return Err(SpecError::invalid(
                at,
                "collision: urdf needs a URDF arm with <collision> elements; this arm has none (use capsules and joint radii)",
            ));
        }
        (Some((CollisionSource::Urdf, _)), Some(Err((at, why)))) => {
            return Err(SpecError::invalid(at, why));
        }
        (None, Some(Err((at, why)))) => {
            return Ok(b.note(format!(
                "{at}: {why}: the links are capsules of the joint radii instead (write `collision: urdf` to make this an error)"
            )));
        }
        (_, Some(Ok(bodies))) => bodies,
    };
    let size = b.described_length().max(1e-3);
    for body in &bodies {
        for p in &body.parts {
            if let SpatialShape::Mesh { mesh, .. } = &p.shape
                && mesh.size() > SUSPICIOUS_MESH_RATIO * size
            {
                b = b.note(format!(
                    "warning: mesh {} of link `{}` spans {:.4} m, over {SUSPICIOUS_MESH_RATIO} times the arm's {:.4} m: is it in millimetres? give its scale (0.001)",
                    mesh.name(),
                    body.name,
                    mesh.size(),
                    size
                ));
            }
        }
    }
    b.geometry = LinkGeometry::Bodies(bodies);
    Ok(b)
}

fn builder_of(name: &str, space: Space, chain: ChainDesc) -> RobotBuilder {
    chain
        .joints
        .into_iter()
        .fold(RobotBuilder::new(name, space), RobotBuilder::joint)
        .tool(chain.tool)
}

/// A robot from a design already read (or made in memory, as a study does: locations
/// then point into the base design's file).
pub fn build_robot(design: &LoadedDesign, tip: Option<&str>) -> Result<Robot, SpecError> {
    let path = design.path.as_path();
    let (chain, notes) = design.chain(tip)?;
    let space = if chain.planar {
        Space::Planar
    } else {
        Space::Spatial
    };
    let kinds: Vec<JointKind> = chain.joints.iter().map(|j| j.kind).collect();
    let start = || Location::start(path);
    let f = &design.file;
    let mut sites = Sites {
        joints: chain.locations.clone(),
        ..Sites::all_at(chain.location.clone(), 0)
    };
    sites.home = f
        .home
        .as_ref()
        .or(f.home_deg.as_ref())
        .map_or_else(start, |s| design.location_of(&s.referenced));
    sites.task = f
        .task
        .as_ref()
        .map_or_else(start, |t| design.location_of(&t.referenced));
    if let Some(l) = &f.characteristic_length {
        sites.characteristic_length = design.location_of(&l.referenced);
    }
    if let Some(g) = &f.gravity {
        sites.gravity = design.location_of(&g.referenced);
    }
    let name = f.name.clone().unwrap_or_else(|| {
        path.file_stem()
            .map_or("design".into(), |s| s.to_string_lossy().into_owned())
    });
    let bodies = chain.bodies.clone();
    let mut b = builder_of(&name, space, chain);
    for n in notes {
        b = b.note(n);
    }
    let source = f
        .collision
        .as_ref()
        .map(|c| (c.value, design.location_of(&c.referenced)));
    b = with_geometry(b, bodies, source)?;
    if let Some(s) = &f.self_collision {
        let s = &s.value;
        b.self_collision = SelfCollision {
            enabled: s.enabled,
            allow: s.allow.clone(),
            check: s.check.clone(),
            samples: s.samples.unwrap_or(SelfCollision::default().samples),
        };
    }
    if let Some(h) = design.home(&kinds)? {
        b = b.home(&h);
    }
    if let Some(t) = &f.task {
        let task = match &t.value {
            TaskSpec::Position => Task::Position,
            TaskSpec::PositionAngle { .. } => Task::PositionAngle {
                angle: t.value.planar_angle(&sites.task)?,
            },
            TaskSpec::PositionOrientation { .. } => Task::PositionOrientation {
                orientation: t.value.orientation(&sites.task)?,
            },
            TaskSpec::Pose => Task::Pose,
        };
        b = b.task(task);
    }
    if let Some(l) = &f.characteristic_length {
        b = b.characteristic_length(l.value);
    }
    if let Some(g) = &f.gravity {
        b = b.gravity(Vector3::from(g.value));
    }
    b.build().map_err(|e| sites.locate(e))
}
