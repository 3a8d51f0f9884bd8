//! A robot as described, before validation: what a [`super::RobotBuilder`] collects
//! and [`super::RobotBuilder::build`] judges. Frames as in [`super::Joint`]; units m,
//! rad, kg.

use nalgebra::{Isometry3, Vector3};

use super::{JointKind, Limits, LinkGeometry, RigidBody, SelfCollision, Space, Task};

/// One joint and the link it carries, as described (before validation). Frames as in
/// [`super::Joint`]: `placement` is the joint frame in the previous joint frame (the base
/// frame for the first) at q = 0; the joint turns about or slides along `axis` (joint
/// frame, any non-zero length); `body` is the link's mass properties in the joint frame
/// (None: massless). Units: m, rad, kg.
#[derive(Debug, Clone, PartialEq)]
pub struct JointDesc {
    pub name: String,
    pub kind: JointKind,
    pub placement: Isometry3<f64>,
    pub axis: Vector3<f64>,
    pub limits: Limits,
    /// Capsule radius of the link from this joint to the next one (or the tool), m.
    pub radius: f64,
    pub body: Option<RigidBody>,
}

impl JointDesc {
    /// A joint of `kind` without limits, radius or mass.
    pub fn new(name: &str, kind: JointKind, placement: Isometry3<f64>, axis: Vector3<f64>) -> Self {
        Self {
            name: name.to_string(),
            kind,
            placement,
            axis,
            limits: Limits::UNLIMITED,
            radius: 0.0,
            body: None,
        }
    }
}

/// Every part of a robot as described.
#[derive(Debug, Clone)]
pub struct Description {
    pub name: String,
    pub space: Space,
    pub joints: Vec<JointDesc>,
    /// The tool frame in the last joint frame.
    pub tool: Isometry3<f64>,
    /// None: zero, clamped into the limits.
    pub home: Option<Vec<f64>>,
    pub task: Task,
    /// Base frame, m/s^2 (None: 0 for planar arms, -9.81 along z for spatial ones).
    pub gravity: Option<Vector3<f64>>,
    /// L, m (None: the described length).
    pub characteristic_length: Option<f64>,
    /// Things noticed while describing the arm.
    pub notes: Vec<String>,
    /// The shapes that collide (default: the link capsules of the joint radii).
    pub geometry: LinkGeometry,
    /// Which link pairs are checked against each other (default: every pair that can
    /// touch, computed).
    pub self_collision: SelfCollision,
}

impl Description {
    /// The sum of the described link segments and bounded prismatic strokes, m (what
    /// the characteristic length defaults to).
    pub fn described_length(&self) -> f64 {
        let n = self.joints.len();
        (0..n)
            .map(|i| {
                let seg = if i + 1 < n {
                    self.joints[i + 1].placement.translation.vector.norm()
                } else {
                    self.tool.translation.vector.norm()
                };
                let j = &self.joints[i];
                let stroke = if j.kind == JointKind::Prismatic && j.limits.is_bounded() {
                    j.limits.lower.abs().max(j.limits.upper.abs())
                } else {
                    0.0
                };
                seg + stroke
            })
            .sum()
    }
}
