//! The validated model. A [`Robot`] is a serial [`Chain`] of revolute and
//! prismatic joints with limits, link capsules and mass properties, plus the task it is
//! asked to do. Once built, every value has been checked: axes are unit vectors, limits
//! are ordered, inertias are physical, the home configuration is within limits.
//!
//! Frames: the base frame is the world frame. Joint i's frame is placed in joint i-1's
//! frame by a constant pose and moves about or along its axis; the kernels use an
//! equivalent "aligned" form in which every joint axis is the local z axis (see
//! [`Chain::aligned`]). Units: SI, radians.

mod builder;
mod description;
pub mod dh;
mod error;
pub mod frame;
pub mod geometry;
pub mod joint_space;
mod lock;
pub mod mesh;
pub mod range;
pub mod shape;
pub mod stop;
mod validate;

pub use builder::RobotBuilder;
pub use description::{Description, JointDesc};
pub use error::{ModelError, Part};
pub use frame::{AxisPermutation, Frame};
pub use geometry::{Body, BodyPart, LinkGeometry, SelfCollision};
pub use lock::joint_pose;
pub use mesh::{MAX_MESH_TRIANGLES, Mesh, MeshError, MeshMode};
pub use shape::{ShapeError, SpatialShape};
pub use stop::Stop;

/// Movable joints per arm at most: a bound that keeps every per-joint table small,
/// refused with a clear error beyond it.
pub const MAX_JOINTS: usize = 256;

use nalgebra::{Isometry3, Matrix3, Unit, UnitQuaternion, Vector3};

/// Revolute (angle about the axis) or prismatic (displacement along it).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    Revolute,
    Prismatic,
}

/// Position (rad or m), speed (rad/s or m/s) and effort (N m or N) limits; infinite
/// where unlimited. Invariant: lower <= upper, velocity > 0, effort > 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    pub lower: f64,
    pub upper: f64,
    pub velocity: f64,
    pub effort: f64,
}

impl Limits {
    /// No position, speed or effort limit.
    pub const UNLIMITED: Limits = Limits {
        lower: f64::NEG_INFINITY,
        upper: f64::INFINITY,
        velocity: f64::INFINITY,
        effort: f64::INFINITY,
    };

    pub fn contains(&self, q: f64) -> bool {
        q >= self.lower && q <= self.upper
    }
    pub fn is_bounded(&self) -> bool {
        self.lower.is_finite() && self.upper.is_finite()
    }
}

/// Mass properties of a link in a given frame: mass (kg), centre of mass (m) and inertia
/// about the centre of mass (kg m^2). Invariant: mass >= 0, inertia symmetric positive
/// semi-definite with principal moments satisfying the triangle inequality.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigidBody {
    pub mass: f64,
    pub com: Vector3<f64>,
    pub inertia: Matrix3<f64>,
}

impl RigidBody {
    pub const MASSLESS: RigidBody = RigidBody {
        mass: 0.0,
        com: Vector3::new(0.0, 0.0, 0.0),
        inertia: Matrix3::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    };

    /// The same body described in the parent frame P, where `pose` is this body's frame
    /// in P.
    pub fn transformed(&self, pose: &Isometry3<f64>) -> RigidBody {
        let r = pose.rotation.to_rotation_matrix().into_inner();
        RigidBody {
            mass: self.mass,
            com: (pose * nalgebra::Point3::from(self.com)).coords,
            inertia: r * self.inertia * r.transpose(),
        }
    }

    /// The rigid union of two bodies given in the same frame (parallel-axis theorem).
    pub fn merged(&self, other: &RigidBody) -> RigidBody {
        let mass = self.mass + other.mass;
        if mass <= 0.0 {
            return RigidBody::MASSLESS;
        }
        let com = (self.com * self.mass + other.com * other.mass) / mass;
        let shift = |b: &RigidBody| {
            let d = b.com - com;
            b.inertia + b.mass * (Matrix3::identity() * d.norm_squared() - d * d.transpose())
        };
        RigidBody {
            mass,
            com,
            inertia: shift(self) + shift(other),
        }
    }

    /// The body expressed in a frame rotated by `r^T` (new coordinates = r^T old).
    pub fn rotated_into(&self, r: &Matrix3<f64>) -> RigidBody {
        let rt = r.transpose();
        RigidBody {
            mass: self.mass,
            com: rt * self.com,
            inertia: rt * self.inertia * r,
        }
    }
}

/// One joint and the link it carries, as described (joint frame conventions).
#[derive(Debug, Clone)]
pub struct Joint {
    pub name: String,
    pub kind: JointKind,
    /// Joint frame in the previous joint frame (base frame for the first) at q = 0.
    pub placement: Isometry3<f64>,
    /// Unit axis in the joint frame.
    pub axis: Unit<Vector3<f64>>,
    pub limits: Limits,
    /// Capsule radius of the link from this joint to the next joint (or the tool), m.
    pub radius: f64,
    /// The link's mass properties in the joint frame.
    pub body: RigidBody,
}

/// The kernel form of one joint: axis along local z.
///
/// With A_i a rotation taking z to joint i's axis, the aligned frame is G_i = F_i A_i and
/// G_i = G_{i-1} * placement * M_z(q_i), where M_z is a rotation about or a translation
/// along z. `align` is A_i, so F_i = G_i A_i^T.
///
/// A placement rotation within [`AXES_TOL`] of a signed permutation is taken as exactly
/// that permutation (`axes`): a URDF's `rpy="1.5707963267948966 0 0"` is a quarter turn,
/// and its matrix's 6e-17 entries are rounding, not geometry.
#[derive(Debug, Clone, Copy)]
pub struct AlignedJoint {
    pub kind: JointKind,
    pub placement: Frame,
    /// `placement.rot` as a signed permutation, when it is one.
    pub axes: Option<AxisPermutation>,
    pub align: Matrix3<f64>,
    /// The link's mass properties in the aligned frame G_i.
    pub body: RigidBody,
}

/// Entry tolerance under which a placement rotation is a signed axis permutation.
pub const AXES_TOL: f64 = 4.0 * f64::EPSILON;

impl AlignedJoint {
    /// `placement.rot * u`.
    #[inline(always)]
    pub fn place(&self, u: &Vector3<f64>) -> Vector3<f64> {
        match &self.axes {
            Some(p) => p.apply(u),
            None => self.placement.rot * u,
        }
    }

    /// `placement.rot^T * v`.
    #[inline(always)]
    pub fn unplace(&self, v: &Vector3<f64>) -> Vector3<f64> {
        match &self.axes {
            Some(p) => p.apply_transpose(v),
            None => self.placement.rot.transpose() * v,
        }
    }

    /// `m * placement.rot`.
    #[inline(always)]
    pub fn placed(&self, m: &Matrix3<f64>) -> Matrix3<f64> {
        match &self.axes {
            Some(p) => p.right_of(m),
            None => m * self.placement.rot,
        }
    }
}

/// A validated serial chain.
#[derive(Debug, Clone)]
pub struct Chain {
    joints: Vec<Joint>,
    tool: Isometry3<f64>,
    aligned: Vec<AlignedJoint>,
    aligned_tool: Frame,
}

impl Chain {
    pub(crate) fn new(joints: Vec<Joint>, tool: Isometry3<f64>) -> Self {
        let mut aligned = Vec::with_capacity(joints.len());
        let mut prev_align = Matrix3::identity();
        for j in &joints {
            let a = aligning_rotation(&j.axis);
            let p = Frame::from_isometry(&j.placement);
            let mut placement = Frame {
                rot: prev_align.transpose() * p.rot * a,
                pos: prev_align.transpose() * p.pos,
            };
            let axes = AxisPermutation::near(&placement.rot, AXES_TOL);
            if let Some(axes) = &axes {
                placement.rot = axes.matrix();
            }
            aligned.push(AlignedJoint {
                kind: j.kind,
                placement,
                axes,
                align: a,
                body: j.body.rotated_into(&a),
            });
            prev_align = a;
        }
        let t = Frame::from_isometry(&tool);
        let aligned_tool = Frame {
            rot: prev_align.transpose() * t.rot,
            pos: prev_align.transpose() * t.pos,
        };
        Self {
            joints,
            tool,
            aligned,
            aligned_tool,
        }
    }

    pub fn dof(&self) -> usize {
        self.joints.len()
    }
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }
    /// Tool frame in the last joint frame.
    pub fn tool(&self) -> &Isometry3<f64> {
        &self.tool
    }
    /// The kernel form of the joints (axis along local z).
    pub fn aligned(&self) -> &[AlignedJoint] {
        &self.aligned
    }
    /// Tool frame in the last aligned joint frame.
    pub fn aligned_tool(&self) -> &Frame {
        &self.aligned_tool
    }
    /// Total mass of the moving links, kg.
    pub fn mass(&self) -> f64 {
        self.joints.iter().map(|j| j.body.mass).sum()
    }
    /// Length of each link segment: joint i's origin to joint i+1's (or the tool), m.
    pub fn segment_lengths(&self) -> Vec<f64> {
        let n = self.joints.len();
        (0..n)
            .map(|i| {
                if i + 1 < n {
                    self.joints[i + 1].placement.translation.vector.norm()
                } else {
                    self.tool.translation.vector.norm()
                }
            })
            .collect()
    }
}

impl Chain {
    /// An upper bound on how far the tool point gets from joint 1's origin: the link
    /// segment lengths plus each prismatic joint's largest extension, m; None when a
    /// prismatic joint has no limits (the workspace is unbounded).
    pub fn reach(&self) -> Option<f64> {
        let mut r: f64 = self.segment_lengths().iter().sum();
        for j in &self.joints {
            if j.kind == JointKind::Prismatic {
                if !j.limits.is_bounded() {
                    return None;
                }
                r += j.limits.lower.abs().max(j.limits.upper.abs());
            }
        }
        Some(r)
    }

    /// The plane the whole chain moves in, if it has one, as (unit normal, a point on it)
    /// in the base frame: every revolute axis along the normal, every prismatic axis
    /// across it, and every joint origin and the tool point in the plane at q = 0 (to
    /// 1e-9 of the chain's size). A rotation about the normal and a translation across it
    /// keep all three true at every q.
    pub fn motion_plane(&self) -> Option<(Vector3<f64>, Vector3<f64>)> {
        let mut frame = Isometry3::identity();
        let mut normal: Option<Vector3<f64>> = None;
        let mut points = Vec::with_capacity(self.joints.len() + 1);
        let mut prismatic = Vec::new();
        for j in &self.joints {
            frame *= j.placement;
            points.push(frame.translation.vector);
            let axis = frame.rotation * j.axis.into_inner();
            match j.kind {
                JointKind::Revolute => match normal {
                    None => normal = Some(axis),
                    Some(n) if n.cross(&axis).norm() > 1e-9 => return None,
                    Some(_) => {}
                },
                JointKind::Prismatic => prismatic.push(axis),
            }
        }
        points.push((frame * self.tool).translation.vector);
        let n = normal?;
        let size = self.segment_lengths().iter().sum::<f64>().max(1.0);
        let origin = points[0];
        let flat = prismatic.iter().all(|a| a.dot(&n).abs() <= 1e-9)
            && points
                .iter()
                .all(|p| (p - origin).dot(&n).abs() <= 1e-9 * size);
        flat.then_some((n, origin))
    }

    /// Joint 1's origin in the base frame (it does not move with q).
    pub fn base_point(&self) -> Vector3<f64> {
        self.aligned
            .first()
            .map_or_else(|| self.tool.translation.vector, |j| j.placement.pos)
    }
}

/// A rotation taking z to `axis`, exact (entries 0 and +-1) for coordinate axes.
fn aligning_rotation(axis: &Unit<Vector3<f64>>) -> Matrix3<f64> {
    let a = axis.into_inner();
    if a == Vector3::z() {
        return Matrix3::identity();
    }
    // Helper: the coordinate axis least aligned with a.
    let k = a.iamin();
    let mut e = Vector3::zeros();
    e[k] = 1.0;
    let u = e.cross(&a).normalize();
    let v = a.cross(&u);
    Matrix3::from_columns(&[u, v, a])
}

/// Whether the arm moves in the base xy-plane or in space.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Space {
    Planar,
    Spatial,
}

/// The tool coordinates a task prescribes (SPEC "Conventions").
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Task {
    /// Planar: x, y. Spatial: x, y, z.
    Position,
    /// Planar: x, y and the tool angle about z; `angle` is the fixed angle used by
    /// workspace maps (rad).
    PositionAngle { angle: f64 },
    /// Spatial: position with the tool orientation fixed at `orientation` (base frame).
    PositionOrientation { orientation: UnitQuaternion<f64> },
    /// Spatial: full pose.
    Pose,
}

impl Task {
    /// Rows of the 6 x n geometric Jacobian (linear x y z, angular x y z) this task
    /// prescribes.
    pub fn rows(&self, space: Space) -> &'static [usize] {
        match (space, self) {
            (Space::Planar, Task::Position) => &[0, 1],
            (Space::Planar, _) => &[0, 1, 5],
            (Space::Spatial, Task::Position) => &[0, 1, 2],
            (Space::Spatial, _) => &[0, 1, 2, 3, 4, 5],
        }
    }

    pub fn name(&self) -> &'static str {
        match self {
            Task::Position => "position",
            Task::PositionAngle { .. } => "position_angle",
            Task::PositionOrientation { .. } => "position_orientation",
            Task::Pose => "pose",
        }
    }
}

/// An arm, validated, with its task.
#[derive(Debug, Clone)]
pub struct Robot {
    pub name: String,
    pub chain: Chain,
    pub space: Space,
    pub task: Task,
    /// Home configuration (within limits).
    pub home: Vec<f64>,
    /// Gravity in the base frame, m/s^2.
    pub gravity: Vector3<f64>,
    /// L: linear Jacobian rows are divided by it in singularity measures (m, > 0).
    pub characteristic_length: f64,
    /// Things noticed while loading (locked joints), for stderr.
    pub notes: Vec<String>,
    /// The shapes that collide (link capsules, or bodies of shapes).
    pub geometry: LinkGeometry,
    /// Which pairs of links are checked against each other.
    pub self_collision: SelfCollision,
    /// What the collision layer derives from the geometry once (its shapes, the pairs
    /// it checks); empty again in a clone, so an edited copy never sees stale shapes.
    pub cache: Cache,
}

/// A value derived from a [`Robot`] once, by a later layer, and kept with it.
#[derive(Default)]
pub struct Cache(std::sync::OnceLock<std::sync::Arc<dyn std::any::Any + Send + Sync>>);

impl Cache {
    /// The value, made by `make` the first time.
    pub fn get_or_init<T: std::any::Any + Send + Sync>(
        &self,
        make: impl FnOnce() -> T,
    ) -> std::sync::Arc<T> {
        let any = self.0.get_or_init(|| std::sync::Arc::new(make())).clone();
        any.downcast::<T>().expect("a robot's cache holds one type")
    }
}

impl Clone for Cache {
    fn clone(&self) -> Self {
        Self::default()
    }
}

impl std::fmt::Debug for Cache {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(if self.0.get().is_some() {
            "Cache(filled)"
        } else {
            "Cache(empty)"
        })
    }
}

impl Robot {
    /// The names of the collision bodies: the base's, then one per joint.
    pub fn body_names(&self) -> Vec<String> {
        validate::body_names(&self.chain, &self.geometry)
    }
    pub fn dof(&self) -> usize {
        self.chain.dof()
    }
    /// The 0-based index of the joint named `name`.
    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.chain.joints().iter().position(|j| j.name == name)
    }
    /// Task dimension m.
    pub fn task_dim(&self) -> usize {
        self.task.rows(self.space).len()
    }
    /// Degree of redundancy r = n - m (negative when the arm cannot do the task).
    pub fn redundancy(&self) -> isize {
        self.dof() as isize - self.task_dim() as isize
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn merging_point_masses_gives_parallel_axis_inertia() {
        let a = RigidBody {
            mass: 1.0,
            com: Vector3::new(1.0, 0.0, 0.0),
            inertia: Matrix3::zeros(),
        };
        let b = RigidBody {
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
        let b = RigidBody {
            mass: 2.0,
            com: Vector3::new(1.0, 0.0, 0.0),
            inertia: Matrix3::from_diagonal(&Vector3::new(1.0, 2.0, 3.0)),
        };
        let pose = Isometry3::from_parts(
            nalgebra::Translation3::new(0.0, 0.0, 1.0),
            UnitQuaternion::from_euler_angles(0.0, 0.0, std::f64::consts::FRAC_PI_2),
        );
        let t = b.transformed(&pose);
        assert!((t.com - Vector3::new(0.0, 1.0, 1.0)).norm() < 1e-15);
        assert!((t.inertia - Matrix3::from_diagonal(&Vector3::new(2.0, 1.0, 3.0))).norm() < 1e-14);
    }
}
