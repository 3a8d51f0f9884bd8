//! A robot built in memory: [`RobotBuilder`] collects a description joint by joint and
//! [`RobotBuilder::build`] validates it once (the same rules for an arm written in code
//! and one read from a file, which [`crate::spec`] turns into a builder).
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

use nalgebra::{Isometry3, Matrix3, Vector3};

use super::description::{Description, JointDesc};
use super::error::ModelError;
use super::validate::assemble;
use super::{JointKind, RigidBody, Robot, Space, Task};

/// Builds a [`Robot`] joint by joint; [`RobotBuilder::build`] validates everything.
///
/// Joint indices in the editing methods ([`RobotBuilder::limits`] and the like) are
/// 0-based; an index past the last joint is ignored.
#[derive(Debug, Clone)]
pub struct RobotBuilder {
    d: Description,
}

impl std::ops::Deref for RobotBuilder {
    type Target = Description;
    fn deref(&self) -> &Description {
        &self.d
    }
}

impl std::ops::DerefMut for RobotBuilder {
    fn deref_mut(&mut self) -> &mut Description {
        &mut self.d
    }
}

impl RobotBuilder {
    /// An empty arm moving in `space` (position task; gravity, when not set, is 0 for a
    /// planar arm and -9.81 m/s^2 along base z for a spatial one).
    pub fn new(name: &str, space: Space) -> Self {
        Self {
            d: Description {
                name: name.to_string(),
                space,
                joints: Vec::new(),
                tool: Isometry3::identity(),
                home: None,
                task: Task::Position,
                gravity: None,
                characteristic_length: None,
                notes: Vec::new(),
                geometry: Default::default(),
                self_collision: Default::default(),
            },
        }
    }

    /// An empty spatial arm.
    pub fn spatial(name: &str) -> Self {
        Self::new(name, Space::Spatial)
    }

    /// A planar arm of revolute joints about base z with links of `lengths` (m) along
    /// each joint's x axis, as a design file's `planar:` writes it (no gravity).
    pub fn planar(lengths: &[f64]) -> Self {
        let mut b = Self::new(&format!("planar-{}r", lengths.len()), Space::Planar);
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

    /// Revolute joints from Denavit-Hartenberg rows (each turning about its frame's z
    /// axis), named j1, j2, ...; the tool frame becomes the rows' last constant frame
    /// (see [`super::dh`]).
    pub fn dh(mut self, convention: super::dh::DhConvention, rows: &[super::dh::DhRow]) -> Self {
        let (placements, tool) = super::dh::placements(convention, rows);
        let first = self.joints.len();
        for (i, p) in placements.into_iter().enumerate() {
            self = self.revolute(&format!("j{}", first + i + 1), p, Vector3::z());
        }
        self.tool = tool;
        self
    }

    /// Append a described joint.
    pub fn joint(mut self, joint: JointDesc) -> Self {
        self.joints.push(joint);
        self
    }

    /// A revolute joint placed by `placement` in the previous joint frame (the base for
    /// the first), turning about `axis` (joint frame).
    pub fn revolute(self, name: &str, placement: Isometry3<f64>, axis: Vector3<f64>) -> Self {
        self.joint(JointDesc::new(name, JointKind::Revolute, placement, axis))
    }

    /// A prismatic joint sliding along `axis` (joint frame).
    pub fn prismatic(self, name: &str, placement: Isometry3<f64>, axis: Vector3<f64>) -> Self {
        self.joint(JointDesc::new(name, JointKind::Prismatic, placement, axis))
    }

    fn edit(mut self, joint: usize, f: impl FnOnce(&mut JointDesc)) -> Self {
        if let Some(j) = self.joints.get_mut(joint) {
            f(j);
        }
        self
    }

    /// Position limits of joint `joint`, rad or m.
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
        self.edit(joint, |j| j.body = Some(RigidBody { mass, com, inertia }))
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

    /// Something noticed while describing the arm, kept in [`Robot::notes`].
    pub fn note(mut self, note: impl Into<String>) -> Self {
        self.notes.push(note.into());
        self
    }

    /// Validate and build.
    pub fn build(self) -> Result<Robot, ModelError> {
        assemble(self.d)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Part;

    #[test]
    fn bad_values_are_refused_naming_the_part() {
        let e = RobotBuilder::planar(&[1.0, 1.0])
            .limits(1, 1.0, -1.0)
            .build()
            .unwrap_err();
        assert_eq!(e.part(), Part::Joint(1));
        assert_eq!(
            e.to_string(),
            "joint `j2`: expected lower <= upper limit, found [1, -1]"
        );
        assert_eq!(
            RobotBuilder::spatial("none").build().unwrap_err(),
            ModelError::NoJoints
        );
        let g = RobotBuilder::planar(&[1.0])
            .gravity(Vector3::new(f64::NAN, 0.0, 0.0))
            .build()
            .unwrap_err();
        assert_eq!(g.part(), Part::Gravity);
    }
}
