//! The neutral description of a serial chain that every input format (design YAML with
//! planar, origin/axis or Denavit-Hartenberg joints; URDF) is turned into, before the
//! model layer validates it.
//!
//! Frames: each joint's `placement` is the pose of the joint frame in the previous joint's
//! frame (the base frame for the first joint) at q = 0; the joint moves about (revolute)
//! or along (prismatic) `axis`, given in its own joint frame; the child link is rigidly
//! attached to the joint frame after the motion. `tool` is the pose of the tool frame in
//! the last joint frame. Units: metres, radians, kilograms.

use nalgebra::{Isometry3, Matrix3, Translation3, UnitQuaternion, Vector3};

use super::error::Location;

/// Revolute or prismatic: the only joint kinds a chain is made of.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKindDesc {
    Revolute,
    Prismatic,
}

/// Joint limits as written (infinite where absent).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LimitsDesc {
    pub lower: f64,
    pub upper: f64,
    pub velocity: f64,
    pub effort: f64,
}

impl Default for LimitsDesc {
    fn default() -> Self {
        Self {
            lower: f64::NEG_INFINITY,
            upper: f64::INFINITY,
            velocity: f64::INFINITY,
            effort: f64::INFINITY,
        }
    }
}

/// Mass properties of a rigid body in a frame `F`: mass (kg), centre of mass (m, in F)
/// and the inertia tensor about the centre of mass with F's axes (kg m^2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyDesc {
    pub mass: f64,
    pub com: Vector3<f64>,
    pub inertia: Matrix3<f64>,
}

impl BodyDesc {
    pub const ZERO: BodyDesc = BodyDesc {
        mass: 0.0,
        com: Vector3::new(0.0, 0.0, 0.0),
        inertia: Matrix3::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    };

    /// The same body described in the parent frame P, where `pose` is F in P.
    pub fn transformed(&self, pose: &Isometry3<f64>) -> BodyDesc {
        let r = pose.rotation.to_rotation_matrix().into_inner();
        BodyDesc {
            mass: self.mass,
            com: (pose * nalgebra::Point3::from(self.com)).coords,
            inertia: r * self.inertia * r.transpose(),
        }
    }

    /// The rigid union of two bodies given in the same frame (parallel-axis theorem).
    pub fn merged(&self, other: &BodyDesc) -> BodyDesc {
        let mass = self.mass + other.mass;
        if mass <= 0.0 {
            return BodyDesc::ZERO;
        }
        let com = (self.com * self.mass + other.com * other.mass) / mass;
        let shift = |b: &BodyDesc| {
            let d = b.com - com;
            b.inertia + b.mass * (Matrix3::identity() * d.norm_squared() - d * d.transpose())
        };
        BodyDesc {
            mass,
            com,
            inertia: shift(self) + shift(other),
        }
    }
}

/// One movable joint and the link it carries.
#[derive(Debug, Clone)]
pub struct JointDesc {
    pub name: String,
    pub kind: JointKindDesc,
    pub placement: Isometry3<f64>,
    pub axis: Vector3<f64>,
    pub limits: LimitsDesc,
    /// Capsule radius of the link from this joint to the next one (or the tool), m.
    pub radius: f64,
    /// Mass properties of the child link in the joint frame (None: massless).
    pub body: Option<BodyDesc>,
    /// Where the joint is written, for error messages.
    pub location: Location,
}

/// A whole chain as read from a file.
#[derive(Debug, Clone)]
pub struct ChainDesc {
    pub joints: Vec<JointDesc>,
    pub tool: Isometry3<f64>,
    /// True when the chain was written as a planar arm (all axes along base z, all
    /// origins in the base xy-plane).
    pub planar: bool,
    pub location: Location,
}

/// `Rz(yaw) Ry(pitch) Rx(roll)`, the URDF convention.
pub fn rotation_rpy(rpy: [f64; 3]) -> UnitQuaternion<f64> {
    UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2])
}

/// A pose from a translation and URDF roll-pitch-yaw angles.
pub fn pose_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Isometry3<f64> {
    Isometry3::from_parts(Translation3::new(xyz[0], xyz[1], xyz[2]), rotation_rpy(rpy))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn merging_point_masses_gives_parallel_axis_inertia() {
        let a = BodyDesc {
            mass: 1.0,
            com: Vector3::new(1.0, 0.0, 0.0),
            inertia: Matrix3::zeros(),
        };
        let b = BodyDesc {
            com: Vector3::new(-1.0, 0.0, 0.0),
            ..a
        };
        let m = a.merged(&b);
        assert_eq!(m.mass, 2.0);
        assert!(m.com.norm() < 1e-15);
        assert!((m.inertia - Matrix3::from_diagonal(&Vector3::new(0.0, 2.0, 2.0))).norm() < 1e-15);
    }

    #[test]
    fn transforming_a_body_moves_its_com_and_rotates_its_inertia() {
        let b = BodyDesc {
            mass: 2.0,
            com: Vector3::new(1.0, 0.0, 0.0),
            inertia: Matrix3::from_diagonal(&Vector3::new(1.0, 2.0, 3.0)),
        };
        let pose = pose_xyz_rpy([0.0, 0.0, 1.0], [0.0, 0.0, std::f64::consts::FRAC_PI_2]);
        let t = b.transformed(&pose);
        assert!((t.com - Vector3::new(0.0, 1.0, 1.0)).norm() < 1e-15);
        assert!((t.inertia - Matrix3::from_diagonal(&Vector3::new(2.0, 1.0, 3.0))).norm() < 1e-14);
    }
}
