//! The design file (YAML): what a designer writes to describe an arm.
//!
//! Exactly one of `planar`, `spatial` or `urdf` describes the chain. Lengths are metres,
//! angles radians unless the field name ends in `_deg`; masses kilograms. Unknown fields
//! are rejected. The types here mirror the file; [`LoadedDesign::chain`] turns them into the
//! [`ChainDesc`] of the model's joint descriptions, and the model validates the values.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use nalgebra::{Isometry3, Matrix3, Translation3, UnitQuaternion, Vector3};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use serde_saphyr::Spanned;

use super::error::{Located, Location, SpecError, read_text};
use super::robot::ChainDesc;
use super::urdf;
use super::yaml::{FileKind, expect_kind, parse_yaml};
use crate::model::dh::{self, DhRow};
use crate::model::frame::{pose_xyz_rpy, rotation_rpy};
use crate::model::{JointDesc, JointKind, Limits, MAX_JOINTS, RigidBody, range};

/// A design file: one arm, its task and (later) its requirements.
#[derive(Debug, Clone, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct DesignFile {
    /// Short name used in reports (default: the file stem).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    /// A planar arm: revolute joints about the base z axis, links in the xy-plane.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(with = "Option<PlanarArm>")]
    pub planar: Option<Spanned<PlanarArm>>,
    /// A spatial arm: joints placed by origin and axis, or by Denavit-Hartenberg rows.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(with = "Option<SpatialArm>")]
    pub spatial: Option<Spanned<SpatialArm>>,
    /// A chain taken from a URDF file, with optional overrides.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(with = "Option<UrdfArm>")]
    pub urdf: Option<Spanned<UrdfArm>>,
    /// Home configuration in radians (revolute) and metres (prismatic).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(with = "Option<Vec<f64>>")]
    pub home: Option<Spanned<Vec<f64>>>,
    /// Home configuration in degrees (revolute) and metres (prismatic).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(with = "Option<Vec<f64>>")]
    pub home_deg: Option<Spanned<Vec<f64>>>,
    /// Gravity in the base frame, m/s^2 (default: (0, 0, -9.81) for spatial arms and
    /// URDFs; (0, 0, 0) for planar arms, which lie in a horizontal plane unless told).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(with = "Option<[f64; 3]>")]
    pub gravity: Option<Spanned<[f64; 3]>>,
    /// Which tool coordinates the task prescribes (default: position).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(with = "Option<TaskSpec>")]
    pub task: Option<Spanned<TaskSpec>>,
    /// Characteristic length L (m) that makes singularity measures unit-free (default:
    /// the sum of the link lengths).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(with = "Option<f64>")]
    pub characteristic_length: Option<Spanned<f64>>,
    /// The shapes that collide for a URDF arm: `urdf` (its `<collision>` elements) or
    /// `capsules` (the joint radii). Default: `urdf` when the URDF has collision
    /// elements and every mesh is found, else `capsules` (with a note saying why).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(with = "Option<CollisionSource>")]
    pub collision: Option<Spanned<CollisionSource>>,
    /// How link meshes become collision shapes: `hull`, `parts` (the default: the
    /// convex hull of each connected piece), `decomposition` or `exact`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(with = "Option<String>")]
    pub mesh_mode: Option<crate::model::MeshMode>,
    /// Which pairs of links are checked against each other (default: every pair that
    /// is not adjacent and that touches sometimes, but not always, over a sample of the
    /// joint space).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(with = "Option<SelfCollisionSpec>")]
    pub self_collision: Option<Spanned<SelfCollisionSpec>>,
    /// Requirements on the figures of merit, checked by `redarm check`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(with = "Option<super::requirements::RequirementsSpec>")]
    pub requirements: Option<Spanned<super::requirements::RequirementsSpec>>,
}

/// Where a URDF arm's collision shapes come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum CollisionSource {
    /// The URDF's `<collision>` elements.
    Urdf,
    /// Capsules of the joint radii.
    Capsules,
}

/// Self-collision settings. Link names are the URDF's (for capsule links, the joint
/// names, and `base`).
#[derive(Debug, Clone, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SelfCollisionSpec {
    /// Check pairs of links against each other (default true).
    #[serde(default = "yes")]
    pub enabled: bool,
    /// Pairs never checked, besides the computed ones.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub allow: Vec<[String; 2]>,
    /// Pairs checked even when the sample would allow them (never adjacent ones).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub check: Vec<[String; 2]>,
    /// Joint-space samples the allowed pairs are computed from (default 2000).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub samples: Option<usize>,
}

fn yes() -> bool {
    true
}

/// Revolute or prismatic.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize, Serialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum JointType {
    #[default]
    Revolute,
    Prismatic,
}

/// Position, velocity and effort limits of one joint. Absent means unlimited.
#[derive(Debug, Clone, Default, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct LimitsSpec {
    /// Lower position limit, rad or m.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lower: Option<f64>,
    /// Upper position limit, rad or m.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub upper: Option<f64>,
    /// Lower position limit of a revolute joint, degrees.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lower_deg: Option<f64>,
    /// Upper position limit of a revolute joint, degrees.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub upper_deg: Option<f64>,
    /// Speed limit, rad/s or m/s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub velocity: Option<f64>,
    /// Torque or force limit, N m or N.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub effort: Option<f64>,
}

/// Mass properties of the link a joint carries, in that joint's frame.
#[derive(Debug, Clone, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct InertialSpec {
    /// kg
    #[schemars(with = "f64")]
    pub mass: Spanned<f64>,
    /// Centre of mass in the joint frame, m (planar: x along the link).
    #[serde(default)]
    pub com: [f64; 3],
    /// Inertia tensor about the centre of mass, joint-frame axes, kg m^2.
    #[serde(default)]
    pub inertia: InertiaSpec,
}

/// The six independent entries of a symmetric inertia tensor.
#[derive(Debug, Clone, Default, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct InertiaSpec {
    #[serde(default)]
    pub ixx: f64,
    #[serde(default)]
    pub ixy: f64,
    #[serde(default)]
    pub ixz: f64,
    #[serde(default)]
    pub iyy: f64,
    #[serde(default)]
    pub iyz: f64,
    #[serde(default)]
    pub izz: f64,
}

impl InertiaSpec {
    pub fn matrix(&self) -> Matrix3<f64> {
        Matrix3::new(
            self.ixx, self.ixy, self.ixz, self.ixy, self.iyy, self.iyz, self.ixz, self.iyz,
            self.izz,
        )
    }
}

/// A planar arm: joint i turns about z by (offset + q_i), then its link of `length` runs
/// along the new x axis to the next joint (the last link ends at the tool point).
#[derive(Debug, Clone, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PlanarArm {
    #[schemars(with = "Vec<PlanarJoint>")]
    pub joints: Vec<Spanned<PlanarJoint>>,
}

#[derive(Debug, Clone, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PlanarJoint {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// revolute (about z) or prismatic (along the link direction).
    #[serde(default, rename = "type")]
    pub kind: JointType,
    /// Length of the link after this joint, m (> 0).
    #[schemars(with = "f64")]
    pub length: Spanned<f64>,
    /// Fixed angle added to the joint angle, rad.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub offset: Option<f64>,
    /// Fixed angle added to the joint angle, degrees.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub offset_deg: Option<f64>,
    #[serde(default)]
    pub limits: LimitsSpec,
    /// Capsule radius of the link, m (default 0: a line segment).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(with = "Option<f64>")]
    pub radius: Option<Spanned<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inertial: Option<InertialSpec>,
}

/// Denavit-Hartenberg convention of a spatial arm's rows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum DhConvention {
    /// Row i: T = Rz(theta + q) Tz(d) Tx(a) Rx(alpha).
    Standard,
    /// Row i (Craig): T = Rx(alpha) Tx(a) Rz(theta + q) Tz(d), with a and alpha those of
    /// the previous link.
    Modified,
}

#[derive(Debug, Clone, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SpatialArm {
    /// Set when joints are given as `dh` rows; then every joint must have one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dh: Option<DhConvention>,
    #[schemars(with = "Vec<SpatialJoint>")]
    pub joints: Vec<Spanned<SpatialJoint>>,
    /// Tool frame in the last joint frame (default: identity).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tool: Option<PoseSpec>,
}

#[derive(Debug, Clone, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SpatialJoint {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    #[serde(default, rename = "type")]
    pub kind: JointType,
    /// Joint frame in the previous joint frame at q = 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub origin: Option<PoseSpec>,
    /// Joint axis in its own frame (default z); normalised on load.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(with = "Option<[f64; 3]>")]
    pub axis: Option<Spanned<[f64; 3]>>,
    /// Denavit-Hartenberg row (instead of origin and axis).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dh: Option<DhRowSpec>,
    #[serde(default)]
    pub limits: LimitsSpec,
    /// Capsule radius of the link after this joint, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(with = "Option<f64>")]
    pub radius: Option<Spanned<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inertial: Option<InertialSpec>,
}

/// A pose: translation (m) and roll-pitch-yaw (URDF order: R = Rz(y) Ry(p) Rx(r)).
#[derive(Debug, Clone, Default, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PoseSpec {
    #[serde(default)]
    pub xyz: [f64; 3],
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rpy: Option<[f64; 3]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rpy_deg: Option<[f64; 3]>,
}

#[derive(Debug, Clone, Default, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
#[schemars(rename = "DhRow")]
pub struct DhRowSpec {
    #[serde(default)]
    pub a: f64,
    #[serde(default)]
    pub d: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub alpha: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub alpha_deg: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub theta: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub theta_deg: Option<f64>,
}

/// A chain read from a URDF file, from its root link to `tip`.
#[derive(Debug, Clone, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct UrdfArm {
    /// Path of the URDF, relative to the design file.
    pub file: String,
    /// Tool link (default: the only leaf link).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tip: Option<String>,
    /// Treat the chain as planar (all axes along base z, origins in the xy-plane).
    #[serde(default)]
    pub planar: bool,
    /// Per-joint overrides, by joint name.
    #[serde(default)]
    #[schemars(with = "BTreeMap<String, JointOverride>")]
    pub joints: BTreeMap<String, Spanned<JointOverride>>,
}

#[derive(Debug, Clone, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct JointOverride {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub limits: Option<LimitsSpec>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius: Option<f64>,
    /// How the meshes of the link this joint carries are used (default: the design's
    /// `mesh_mode`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(with = "Option<String>")]
    pub mesh_mode: Option<crate::model::MeshMode>,
}

/// The tool coordinates a task prescribes.
#[derive(Debug, Clone, Deserialize, Serialize, JsonSchema)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum TaskSpec {
    /// Tool position only (planar: x, y; spatial: x, y, z).
    Position,
    /// Planar: x, y and the tool angle about z. `angle`/`angle_deg` fixes the angle
    /// for workspace maps (default 0).
    PositionAngle {
        #[serde(default, skip_serializing_if = "Option::is_none")]
        angle: Option<f64>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        angle_deg: Option<f64>,
    },
    /// Spatial: position with the tool orientation held at a fixed value.
    PositionOrientation {
        #[serde(default, skip_serializing_if = "Option::is_none")]
        rpy: Option<[f64; 3]>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        rpy_deg: Option<[f64; 3]>,
    },
    /// Spatial: full pose (position and orientation both prescribed along a path).
    Pose,
}

/// A serde-saphyr location in `path`.
pub(crate) fn at(path: &Path, loc: &serde_saphyr::Location) -> Location {
    Location::from_yaml(path, loc)
}

/// `Some(value in radians)` from a radian field and a degree field, at most one set.
pub(crate) fn angle(
    rad: Option<f64>,
    deg: Option<f64>,
    what: &str,
    location: &Location,
) -> Result<Option<f64>, SpecError> {
    match (rad, deg) {
        (Some(_), Some(_)) => Err(SpecError::invalid(
            location.clone(),
            format!("give {what} or {what}_deg, not both"),
        )),
        (Some(r), None) => Ok(Some(r)),
        (None, Some(d)) => Ok(Some(d.to_radians())),
        (None, None) => Ok(None),
    }
}

fn rpy_of(
    rpy: Option<[f64; 3]>,
    rpy_deg: Option<[f64; 3]>,
    location: &Location,
) -> Result<[f64; 3], SpecError> {
    match (rpy, rpy_deg) {
        (Some(_), Some(_)) => Err(SpecError::invalid(
            location.clone(),
            "give rpy or rpy_deg, not both",
        )),
        (Some(r), None) => Ok(r),
        (None, Some(d)) => Ok(d.map(f64::to_radians)),
        (None, None) => Ok([0.0; 3]),
    }
}

impl PoseSpec {
    pub fn isometry(&self, location: &Location) -> Result<Isometry3<f64>, SpecError> {
        Ok(pose_xyz_rpy(
            self.xyz,
            rpy_of(self.rpy, self.rpy_deg, location)?,
        ))
    }
}

impl LimitsSpec {
    /// Whether the (lower, upper) limits are given in the radian (or metre) fields.
    pub fn radian_fields(&self) -> (bool, bool) {
        (self.lower.is_some(), self.upper.is_some())
    }

    /// Limits in SI units; degree fields only for revolute joints.
    pub fn resolve(&self, kind: JointType, location: &Location) -> Result<Limits, SpecError> {
        if kind == JointType::Prismatic && (self.lower_deg.is_some() || self.upper_deg.is_some()) {
            return Err(SpecError::invalid(
                location.clone(),
                "a prismatic joint's limits are lengths: use lower/upper in metres, not *_deg",
            ));
        }
        let mut limits = Limits::UNLIMITED;
        if let Some(v) = angle(self.lower, self.lower_deg, "lower", location)? {
            limits.lower = v;
        }
        if let Some(v) = angle(self.upper, self.upper_deg, "upper", location)? {
            limits.upper = v;
        }
        if let Some(v) = self.velocity {
            limits.velocity = v;
        }
        if let Some(v) = self.effort {
            limits.effort = v;
        }
        Ok(limits)
    }

    /// This override applied on top of `base`: fields given here replace those in base.
    pub fn apply_to(
        &self,
        base: Limits,
        kind: JointType,
        location: &Location,
    ) -> Result<Limits, SpecError> {
        let given = self.resolve(kind, location)?;
        let pick = |set: bool, v: f64, b: f64| if set { v } else { b };
        Ok(Limits {
            lower: pick(
                self.lower.is_some() || self.lower_deg.is_some(),
                given.lower,
                base.lower,
            ),
            upper: pick(
                self.upper.is_some() || self.upper_deg.is_some(),
                given.upper,
                base.upper,
            ),
            velocity: pick(self.velocity.is_some(), given.velocity, base.velocity),
            effort: pick(self.effort.is_some(), given.effort, base.effort),
        })
    }
}

impl InertialSpec {
    pub fn body(&self) -> RigidBody {
        RigidBody {
            mass: self.mass.value,
            com: Vector3::from(self.com),
            inertia: self.inertia.matrix(),
        }
    }
}

fn radius_of(radius: &Option<Spanned<f64>>, path: &Path) -> Result<f64, SpecError> {
    match radius {
        None => Ok(0.0),
        Some(r) if r.value >= 0.0 && r.value.is_finite() => Ok(r.value),
        Some(r) => Err(SpecError::invalid(
            at(path, &r.referenced),
            format!("radius must be a finite length >= 0, found {}", r.value),
        )),
    }
}

fn mass_checked(
    inertial: &Option<InertialSpec>,
    path: &Path,
) -> Result<Option<RigidBody>, SpecError> {
    match inertial {
        None => Ok(None),
        Some(i) if i.mass.value >= 0.0 && i.mass.value.is_finite() => Ok(Some(i.body())),
        Some(i) => Err(SpecError::invalid(
            at(path, &i.mass.referenced),
            format!("mass must be >= 0, found {}", i.mass.value),
        )),
    }
}

fn kind_of(kind: JointType) -> JointKind {
    match kind {
        JointType::Revolute => JointKind::Revolute,
        JointType::Prismatic => JointKind::Prismatic,
    }
}

fn rot_z(angle: f64) -> UnitQuaternion<f64> {
    UnitQuaternion::from_axis_angle(&Vector3::z_axis(), angle)
}

fn translation(x: f64, y: f64, z: f64) -> Isometry3<f64> {
    Isometry3::from_parts(Translation3::new(x, y, z), UnitQuaternion::identity())
}

/// Link lengths beyond this (m) draw a warning: millimetres written as metres?
pub const SUSPICIOUS_LENGTH: f64 = 20.0;
/// Revolute limits beyond this (rad) draw a warning: degrees written in a radian field?
pub const SUSPICIOUS_ANGLE: f64 = 4.0 * std::f64::consts::PI;

/// Warnings, with locations, for values that are valid but look like unit mistakes.
/// `radians[i]`: whether joint i's (lower, upper) limits were written in the radian
/// fields (`lower`, `upper`); a limit given in degrees draws no angle warning, however
/// many turns it spans.
pub fn unit_warnings(chain: &ChainDesc, radians: &[(bool, bool)]) -> Vec<String> {
    let mut notes = Vec::new();
    // Joint i's link runs to joint i + 1's origin (the last one's to the tool).
    let mut links: Vec<(f64, &Location)> = chain
        .joints
        .windows(2)
        .zip(&chain.locations)
        .map(|(w, l)| (w[1].placement.translation.vector.norm(), l))
        .collect();
    if let Some(last) = chain.locations.last() {
        links.push((chain.tool.translation.vector.norm(), last));
    }
    for (length, location) in links {
        if length > SUSPICIOUS_LENGTH {
            notes.push(format!(
                "{location}: warning: a link of {length} m (over {SUSPICIOUS_LENGTH} m): lengths are in metres; were millimetres meant?"
            ));
        }
    }
    for ((j, location), &(lower, upper)) in chain.joints.iter().zip(&chain.locations).zip(radians) {
        if j.kind == JointKind::Revolute {
            for (side, v, given) in [
                ("lower", j.limits.lower, lower),
                ("upper", j.limits.upper, upper),
            ] {
                if given && v.is_finite() && v.abs() > SUSPICIOUS_ANGLE {
                    notes.push(format!(
                        "{location}: warning: {side} limit {v} rad is beyond 4 pi: radian fields take radians; were degrees meant (use {side}_deg)?"
                    ));
                }
            }
        }
    }
    notes
}

impl PlanarArm {
    fn chain(&self, path: &Path, whole: &Location) -> Result<ChainDesc, SpecError> {
        if self.joints.is_empty() {
            return Err(SpecError::invalid(
                whole.clone(),
                "a planar arm needs at least one joint",
            ));
        }
        if self.joints.len() > MAX_JOINTS {
            return Err(SpecError::invalid(
                whole.clone(),
                format!(
                    "{} joints: a planar arm has at most {}",
                    self.joints.len(),
                    MAX_JOINTS
                ),
            ));
        }
        let mut joints = Vec::with_capacity(self.joints.len());
        let mut locations = Vec::with_capacity(self.joints.len());
        let mut previous_length = 0.0;
        for (i, spanned) in self.joints.iter().enumerate() {
            let j = &spanned.value;
            let location = at(path, &spanned.referenced);
            let length = range::length(j.length.value, "the link length")
                .located(&at(path, &j.length.referenced))?;
            let offset = angle(j.offset, j.offset_deg, "offset", &location)?.unwrap_or(0.0);
            let placement = translation(previous_length, 0.0, 0.0)
                * Isometry3::from_parts(Translation3::identity(), rot_z(offset));
            let axis = match j.kind {
                JointType::Revolute => Vector3::z(),
                JointType::Prismatic => Vector3::x(),
            };
            joints.push(JointDesc {
                name: j.name.clone().unwrap_or_else(|| format!("j{}", i + 1)),
                kind: kind_of(j.kind),
                placement,
                axis,
                limits: j.limits.resolve(j.kind, &location)?,
                radius: radius_of(&j.radius, path)?,
                body: mass_checked(&j.inertial, path)?,
            });
            locations.push(location);
            previous_length = length;
        }
        Ok(ChainDesc {
            joints,
            locations,
            tool: translation(previous_length, 0.0, 0.0),
            planar: true,
            location: whole.clone(),
            bodies: None,
        })
    }
}

impl SpatialArm {
    fn chain(&self, path: &Path, whole: &Location) -> Result<ChainDesc, SpecError> {
        if self.joints.is_empty() {
            return Err(SpecError::invalid(
                whole.clone(),
                "a spatial arm needs at least one joint",
            ));
        }
        if self.joints.len() > MAX_JOINTS {
            return Err(SpecError::invalid(
                whole.clone(),
                format!(
                    "{} joints: a spatial arm has at most {}",
                    self.joints.len(),
                    MAX_JOINTS
                ),
            ));
        }
        let mut joints = Vec::with_capacity(self.joints.len());
        let mut locations = Vec::with_capacity(self.joints.len());
        let mut rows = Vec::new();
        for (i, spanned) in self.joints.iter().enumerate() {
            let j = &spanned.value;
            let location = at(path, &spanned.referenced);
            let (placement, axis) = match (self.dh, &j.dh) {
                (Some(_), Some(row)) => {
                    if j.origin.is_some() || j.axis.is_some() {
                        return Err(SpecError::invalid(
                            location,
                            "a joint with a dh row takes no origin or axis",
                        ));
                    }
                    rows.push(DhRow {
                        a: row.a,
                        d: row.d,
                        alpha: angle(row.alpha, row.alpha_deg, "alpha", &location)?.unwrap_or(0.0),
                        theta: angle(row.theta, row.theta_deg, "theta", &location)?.unwrap_or(0.0),
                    });
                    // Placed below, once every row is read.
                    (Isometry3::identity(), Vector3::z())
                }
                (Some(_), None) => {
                    return Err(SpecError::invalid(
                        location,
                        "this arm uses dh rows (spatial.dh is set): expected a `dh` entry for every joint",
                    ));
                }
                (None, Some(_)) => {
                    return Err(SpecError::invalid(
                        location,
                        "a `dh` row needs the arm's convention: set spatial.dh to standard or modified",
                    ));
                }
                (None, None) => {
                    let placement = match &j.origin {
                        Some(o) => o.isometry(&location)?,
                        None => Isometry3::identity(),
                    };
                    let axis = j
                        .axis
                        .as_ref()
                        .map_or(Vector3::z(), |a| Vector3::from(a.value));
                    if let Some(a) = &j.axis {
                        let n = Vector3::from(a.value).norm();
                        if !(n > 1e-9 && n.is_finite()) {
                            return Err(SpecError::invalid(
                                at(path, &a.referenced),
                                format!(
                                    "joint axis must be a non-zero vector, found {:?}",
                                    a.value
                                ),
                            ));
                        }
                    }
                    (placement, axis)
                }
            };
            joints.push(JointDesc {
                name: j.name.clone().unwrap_or_else(|| format!("j{}", i + 1)),
                kind: kind_of(j.kind),
                placement,
                axis,
                limits: j.limits.resolve(j.kind, &location)?,
                radius: radius_of(&j.radius, path)?,
                body: mass_checked(&j.inertial, path)?,
            });
            locations.push(location);
        }
        let mut carried = Isometry3::identity();
        if let Some(convention) = self.dh {
            let convention = match convention {
                DhConvention::Standard => dh::DhConvention::Standard,
                DhConvention::Modified => dh::DhConvention::Modified,
            };
            let (placements, tail) = dh::placements(convention, &rows);
            for (j, p) in joints.iter_mut().zip(placements) {
                j.placement = p;
            }
            carried = tail;
        }
        let tool_spec = match &self.tool {
            Some(t) => t.isometry(whole)?,
            None => Isometry3::identity(),
        };
        Ok(ChainDesc {
            joints,
            locations,
            tool: carried * tool_spec,
            planar: false,
            location: whole.clone(),
            bodies: None,
        })
    }
}

/// Use every mesh of `body` as `mode` says.
fn set_mesh_mode(body: &mut crate::model::Body, mode: crate::model::MeshMode) {
    for p in &mut body.parts {
        if let crate::model::SpatialShape::Mesh { mode: m, .. } = &mut p.shape {
            *m = mode;
        }
    }
}

/// A design file read from disk, with the path it came from.
#[derive(Debug, Clone)]
pub struct LoadedDesign {
    pub path: PathBuf,
    pub file: DesignFile,
}

impl LoadedDesign {
    /// The design's requirements, validated (None when it states none).
    pub fn requirements(&self) -> Result<Option<super::requirements::Requirements>, SpecError> {
        self.file
            .requirements
            .as_ref()
            .map(|r| r.value.resolve(&self.path, &at(&self.path, &r.referenced)))
            .transpose()
    }

    pub fn read(path: &Path) -> Result<Self, SpecError> {
        let text = read_text(path)?;
        expect_kind(path, &text, FileKind::Design)?;
        Ok(Self {
            path: path.to_path_buf(),
            file: parse_yaml(path, &text)?,
        })
    }

    /// The chain this design describes (for `urdf:`, read and reduced from the URDF, to
    /// `tip` when given, else to the design's `urdf.tip`), with notes for stderr.
    pub fn chain(&self, tip: Option<&str>) -> Result<(ChainDesc, urdf::Notes), SpecError> {
        let path = &self.path;
        let f = &self.file;
        let given = [f.planar.is_some(), f.spatial.is_some(), f.urdf.is_some()]
            .iter()
            .filter(|&&b| b)
            .count();
        if given != 1 {
            return Err(SpecError::invalid(
                Location::start(path),
                format!(
                    "expected exactly one of `planar`, `spatial` or `urdf` to describe the arm, found {given}"
                ),
            ));
        }
        if let Some(p) = &f.planar {
            let chain = p.value.chain(path, &at(path, &p.referenced))?;
            let radians: Vec<_> = p
                .value
                .joints
                .iter()
                .map(|j| j.value.limits.radian_fields())
                .collect();
            let notes = unit_warnings(&chain, &radians);
            return Ok((chain, notes));
        }
        if let Some(s) = &f.spatial {
            let chain = s.value.chain(path, &at(path, &s.referenced))?;
            let radians: Vec<_> = s
                .value
                .joints
                .iter()
                .map(|j| j.value.limits.radian_fields())
                .collect();
            let notes = unit_warnings(&chain, &radians);
            return Ok((chain, notes));
        }
        let u = f.urdf.as_ref().expect("one of three is set");
        let arm = &u.value;
        let urdf_path = path.parent().unwrap_or(Path::new(".")).join(&arm.file);
        let (mut chain, notes) =
            urdf::read_chain_with_notes(&urdf_path, tip.or(arm.tip.as_deref()))?;
        if let (Some(mode), Some(Ok(bodies))) = (f.mesh_mode, &mut chain.bodies) {
            bodies.iter_mut().for_each(|b| set_mesh_mode(b, mode));
        }
        for (name, over) in &arm.joints {
            let location = at(path, &over.referenced);
            let joint = chain
                .joints
                .iter_mut()
                .find(|j| &j.name == name)
                .ok_or_else(|| {
                    SpecError::invalid(
                        location.clone(),
                        format!("no movable joint named `{name}` on the chain to the tip"),
                    )
                })?;
            let kind = match joint.kind {
                JointKind::Revolute => JointType::Revolute,
                JointKind::Prismatic => JointType::Prismatic,
            };
            if let Some(limits) = &over.value.limits {
                joint.limits = limits.apply_to(joint.limits, kind, &location)?;
            }
            if let Some(r) = over.value.radius {
                if !(r >= 0.0 && r.is_finite()) {
                    return Err(SpecError::invalid(
                        location,
                        format!("radius must be >= 0, found {r}"),
                    ));
                }
                joint.radius = r;
            }
            if let Some(mode) = over.value.mesh_mode {
                let i = chain
                    .joints
                    .iter()
                    .position(|j| &j.name == name)
                    .expect("found above");
                if let Some(Ok(bodies)) = &mut chain.bodies {
                    set_mesh_mode(&mut bodies[i + 1], mode);
                }
            }
        }
        chain.planar = arm.planar;
        Ok((chain, notes))
    }

    /// Home configuration from `home` or `home_deg`, if given.
    pub fn home(&self, kinds: &[JointKind]) -> Result<Option<Vec<f64>>, SpecError> {
        let f = &self.file;
        let (values, degrees, loc) = match (&f.home, &f.home_deg) {
            (Some(a), Some(_)) => {
                return Err(SpecError::invalid(
                    at(&self.path, &a.referenced),
                    "give home or home_deg, not both",
                ));
            }
            (Some(h), None) => (&h.value, false, at(&self.path, &h.referenced)),
            (None, Some(h)) => (&h.value, true, at(&self.path, &h.referenced)),
            (None, None) => return Ok(None),
        };
        if values.len() != kinds.len() {
            return Err(SpecError::invalid(
                loc,
                format!(
                    "expected {} home values (one per joint), found {}",
                    kinds.len(),
                    values.len()
                ),
            ));
        }
        Ok(Some(
            values
                .iter()
                .zip(kinds)
                .map(|(&v, k)| match (degrees, k) {
                    (true, JointKind::Revolute) => v.to_radians(),
                    _ => v,
                })
                .collect(),
        ))
    }

    pub fn location_of(&self, loc: &serde_saphyr::Location) -> Location {
        at(&self.path, loc)
    }
}

impl TaskSpec {
    /// The fixed planar tool angle (rad), if any.
    pub fn planar_angle(&self, location: &Location) -> Result<f64, SpecError> {
        match self {
            TaskSpec::PositionAngle {
                angle: a,
                angle_deg,
            } => Ok(angle(*a, *angle_deg, "angle", location)?.unwrap_or(0.0)),
            _ => Ok(0.0),
        }
    }

    /// The fixed spatial tool orientation, if any.
    pub fn orientation(&self, location: &Location) -> Result<UnitQuaternion<f64>, SpecError> {
        match self {
            TaskSpec::PositionOrientation { rpy, rpy_deg } => {
                Ok(rotation_rpy(rpy_of(*rpy, *rpy_deg, location)?))
            }
            _ => Ok(UnitQuaternion::identity()),
        }
    }
}
