//! A robot built in memory, without a file: the same validation as a design file's, with
//! errors located at `<builder>:J:1` for joint J (line 0 for the whole chain).
//!
//! ```
//! use redarm::model::{RobotBuilder, Task};
//! use nalgebra::{Isometry3, Vector3};
//!
//! // A planar 3R arm of unit links, joint 1 limited to +-170 degrees.
//! let robot = RobotBuilder::planar(&[1.0, 1.0, 1.0])
//!     .limits_deg(0, -170.0, 170.0)
//!     .home(&[0.0, 1.0, -1.0])
//!     .build()
//!     .unwrap();
//! assert_eq!(robot.dof(), 3);
//!
//! // A spatial arm joint by joint: each placed in the previous joint frame.
//! let arm = RobotBuilder::spatial("two-link")
//!     .revolute("shoulder", Isometry3::identity(), Vector3::z())
//!     .revolute("elbow", Isometry3::translation(0.0, 0.0, 0.5), Vector3::y())
//!     .tool(Isometry3::translation(0.4, 0.0, 0.0))
//!     .task(Task::Position)
//!     .build()
//!     .unwrap();
//! assert_eq!(arm.redundancy(), -1);
//! ```

use std::path::Path;

use nalgebra::{Isometry3, Matrix3, Vector3};

use super::build::{ModelError, Parts, assemble};
use super::{Robot, Space, Task};
use crate::spec::Location;
use crate::spec::chain::{BodyDesc, ChainDesc, JointDesc, JointKindDesc, LimitsDesc};

/// Builds a [`Robot`] joint by joint; [`RobotBuilder::build`] validates everything.
#[derive(Debug, Clone)]
pub struct RobotBuilder {
    name: String,
    space: Space,
    joints: Vec<JointDesc>,
    tool: Isometry3<f64>,
    home: Option<Vec<f64>>,
    task: Task,
    gravity: Option<Vector3<f64>>,
    characteristic_length: Option<f64>,
}

fn here(line: u64) -> Location {
    Location::new(Path::new("<builder>"), line, 1)
}

impl RobotBuilder {
    /// An empty spatial arm (position task, gravity -9.81 m/s^2 along base z).
    pub fn spatial(name: &str) -> Self {
        Self {
            name: name.to_string(),
            space: Space::Spatial,
            joints: Vec::new(),
            tool: Isometry3::identity(),
            home: None,
            task: Task::Position,
            gravity: None,
            characteristic_length: None,
        }
    }

    /// A planar arm of revolute joints about base z with links of `lengths` (m) along
    /// each joint's x axis, as a design file's `planar:` writes it (no gravity).
    pub fn planar(lengths: &[f64]) -> Self {
        let mut b = Self {
            name: format!("planar-{}r", lengths.len()),
            space: Space::Planar,
            ..Self::spatial("")
        };
        let mut previous = 0.0;
        for (i, &l) in lengths.iter().enumerate() {
            b = b.revolute(
                &format!("j{}", i + 1),
                Isometry3::translation(previous, 0.0, 0.0),
                Vector3::z(),
            );
            previous = l;
        }
        b.tool = Isometry3::translation(previous, 0.0, 0.0);
        b
    }

    pub fn name(mut self, name: &str) -> Self {
        self.name = name.to_string();
        self
    }

    fn joint(
        mut self,
        name: &str,
        kind: JointKindDesc,
        placement: Isometry3<f64>,
        axis: Vector3<f64>,
    ) -> Self {
        let line = self.joints.len() as u64 + 1;
        self.joints.push(JointDesc {
            name: name.to_string(),
            kind,
            placement,
            axis,
            limits: LimitsDesc::default(),
            radius: 0.0,
            body: None,
            location: here(line),
        });
        self
    }

    /// A revolute joint placed by `placement` in the previous joint frame (the base for
    /// the first), turning about `axis` (joint frame).
    pub fn revolute(self, name: &str, placement: Isometry3<f64>, axis: Vector3<f64>) -> Self {
        self.joint(name, JointKindDesc::Revolute, placement, axis)
    }

    /// A prismatic joint sliding along `axis` (joint frame).
    pub fn prismatic(self, name: &str, placement: Isometry3<f64>, axis: Vector3<f64>) -> Self {
        self.joint(name, JointKindDesc::Prismatic, placement, axis)
    }

    fn edit(mut self, joint: usize, f: impl FnOnce(&mut JointDesc)) -> Self {
        if let Some(j) = self.joints.get_mut(joint) {
            f(j);
        }
        self
    }

    /// Position limits of joint `joint` (0-based), rad or m.
    pub fn limits(self, joint: usize, lower: f64, upper: f64) -> Self {
        self.edit(joint, |j| {
            j.limits.lower = lower;
            j.limits.upper = upper;
        })
    }

    /// Position limits of revolute joint `joint` in degrees.
    pub fn limits_deg(self, joint: usize, lower: f64, upper: f64) -> Self {
        self.limits(joint, lower.to_radians(), upper.to_radians())
    }

    /// Speed (rad/s or m/s) and effort (N m or N) limits of joint `joint`.
    pub fn rates(self, joint: usize, velocity: f64, effort: f64) -> Self {
        self.edit(joint, |j| {
            j.limits.velocity = velocity;
            j.limits.effort = effort;
        })
    }

    /// Capsule radius of the link after joint `joint`, m.
    pub fn radius(self, joint: usize, radius: f64) -> Self {
        self.edit(joint, |j| j.radius = radius)
    }

    /// Mass (kg), centre of mass (m, joint frame) and inertia about it (kg m^2, joint
    /// frame axes) of the link after joint `joint`.
    pub fn body(self, joint: usize, mass: f64, com: Vector3<f64>, inertia: Matrix3<f64>) -> Self {
        self.edit(joint, |j| j.body = Some(BodyDesc { mass, com, inertia }))
    }

    /// The tool frame in the last joint frame.
    pub fn tool(mut self, tool: Isometry3<f64>) -> Self {
        self.tool = tool;
        self
    }

    /// Home configuration (rad, m); default: zero clamped into the limits.
    pub fn home(mut self, q: &[f64]) -> Self {
        self.home = Some(q.to_vec());
        self
    }

    pub fn task(mut self, task: Task) -> Self {
        self.task = task;
        self
    }

    /// Gravity in the base frame, m/s^2.
    pub fn gravity(mut self, g: Vector3<f64>) -> Self {
        self.gravity = Some(g);
        self
    }

    /// L, m (default: the sum of link lengths and prismatic strokes).
    pub fn characteristic_length(mut self, l: f64) -> Self {
        self.characteristic_length = Some(l);
        self
    }

    /// Validate and build.
    pub fn build(self) -> Result<Robot, ModelError> {
        if self.joints.is_empty() {
            return Err(ModelError::Spec(crate::spec::SpecError::invalid(
                here(0),
                "an arm needs at least one joint",
            )));
        }
        if self.joints.len() > crate::spec::MAX_JOINTS {
            return Err(ModelError::Spec(crate::spec::SpecError::invalid(
                here(0),
                format!(
                    "{} joints: an arm has at most {}",
                    self.joints.len(),
                    crate::spec::MAX_JOINTS
                ),
            )));
        }
        let whole = here(0);
        assemble(Parts {
            name: self.name,
            desc: ChainDesc {
                joints: self.joints,
                tool: self.tool,
                planar: self.space == Space::Planar,
                location: whole.clone(),
            },
            space: self.space,
            home: self.home.map(|h| (h, whole.clone())),
            task: (self.task, whole.clone()),
            characteristic_length: self.characteristic_length.map(|l| (l, whole.clone())),
            gravity: self.gravity.map(|g| (g, whole)),
            notes: Vec::new(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_values_are_refused_with_the_joint_located() {
        let e = RobotBuilder::planar(&[1.0, 1.0])
            .limits(1, 1.0, -1.0)
            .build()
            .unwrap_err();
        assert!(e.to_string().starts_with("<builder>:2:1:"), "{e}");
        assert!(RobotBuilder::spatial("none").build().is_err());
        let g = RobotBuilder::planar(&[1.0])
            .gravity(Vector3::new(f64::NAN, 0.0, 0.0))
            .build();
        assert!(g.is_err());
    }
}
