//! Robots from files: a design YAML or a URDF read into a [`RobotBuilder`], with where
//! each part is written, and built by the model's own validation. A [`ModelError`]
//! comes back located at the part it names.

use std::path::Path;

use nalgebra::{Isometry3, Vector3};

use super::design::{LoadedDesign, TaskSpec};
use super::error::{Location, SpecError};
use super::{is_urdf, urdf};
use crate::model::{JointDesc, JointKind, ModelError, Part, Robot, RobotBuilder, Space, Task};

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
        let mut b = builder_of(&name, Space::Spatial, chain);
        for n in notes {
            b = b.note(n);
        }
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
    let mut b = builder_of(&name, space, chain);
    for n in notes {
        b = b.note(n);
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
