//! Collision. The only user of parry: scenes are built in memory from validated
//! obstacles ([`shape`]; primitives and meshes), turned into parry shapes once, and the
//! arm's links are measured against them and against each other.
//!
//! Frames and signs: everything is in the base frame (planar scenes in its xy-plane).
//! Link i is the capsule around the segment from joint i's origin to joint i+1's (the
//! last one to the tool point) with the joint's radius, or, for an arm with collision
//! bodies (a URDF's `<collision>` elements), the body joint i carries ([`arm()`]). The
//! *distance* of a link to an obstacle or to another link is the signed distance between
//! the two shapes (negative when they overlap). The *clearance* of a configuration is the
//! least of (distance - the obstacle's margin) over links and obstacles and of the
//! distance over the checked link pairs: a configuration is collision-free when it
//! exceeds [`CONTACT_TOLERANCE`].
//!
//! Broad phase: every obstacle's axis-aligned box (grown by its margin) is computed once;
//! a link-obstacle pair is measured exactly only when the gap between their boxes is
//! smaller than the best clearance found so far (branch and bound), so far obstacles cost
//! a box test; a body's box comes from its bounding sphere, and a link pair is measured
//! only when their spheres are within reach.

mod arm;
mod backend;
pub mod lint;
mod mesh;
mod planar;
pub mod shape;
mod spatial;
pub mod tessellate;

pub use arm::{Allowance, AllowedPair, Arm, arm};
pub use mesh::{MeshShapeError, approximation_gap};
pub use shape::{Obstacle, Obstacles, PlanarShape, ShapeError, SpatialShape, planar_pose};

use nalgebra::Vector3;

use crate::kinematics::Data;
use crate::model::range::RangeError;
use crate::model::{Chain, JointKind, Robot, Space};

/// Why obstacles do not make a scene for an arm.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum CollisionError {
    #[error("a {scene} scene cannot be used with a {arm} arm")]
    SpaceMismatch {
        scene: &'static str,
        arm: &'static str,
    },
    #[error("duplicate obstacle name `{name}`: names must be unique")]
    DuplicateName { obstacle: usize, name: String },
    #[error("obstacle name must not be empty")]
    EmptyName,
    #[error(transparent)]
    Range(RangeError),
    #[error(transparent)]
    Shape(#[from] ShapeError),
    #[error(
        "obstacle `{name}`: a planar obstacle's pose is a rotation about z and a translation in the xy-plane"
    )]
    NotPlanar { obstacle: usize, name: String },
    #[error("obstacle `{name}`: its shape is degenerate")]
    Degenerate { obstacle: usize, name: String },
    #[error("obstacle `{name}`: {why}")]
    Mesh {
        obstacle: usize,
        name: String,
        why: String,
    },
}

/// Closest approach between a link capsule and an obstacle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Proximity {
    /// Signed distance, m (negative: penetration depth).
    pub distance: f64,
    /// Witness point on the link's surface, base frame.
    pub on_link: Vector3<f64>,
    /// Witness point on the obstacle's surface, base frame.
    pub on_obstacle: Vector3<f64>,
    /// Unit normal pointing from the obstacle towards the link: moving the link's witness
    /// point along it increases the distance.
    pub normal: Vector3<f64>,
}

/// The other body of a self-contact.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Other {
    /// The fixed base.
    Base,
    /// Link j (carried by joint j, 0-based).
    Link(usize),
}

/// The smallest clearance of a configuration and where it is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Clearance {
    /// min over link-obstacle pairs of (distance - margin) and over checked link-link
    /// pairs of their distance, m; capped at the horizon the query was asked with when
    /// nothing is closer.
    pub value: f64,
    /// The active pair (None when nothing was within the horizon): link `link` and
    /// either obstacle `obstacle` or, for a self-contact, the `other` body (then the
    /// proximity's `on_obstacle` is on that body, and its normal points from it to the
    /// link).
    pub link: Option<usize>,
    pub obstacle: Option<usize>,
    pub other: Option<Other>,
    pub proximity: Option<Proximity>,
}

impl Clearance {
    /// Nothing within `horizon`.
    pub fn none(horizon: f64) -> Self {
        Self {
            value: horizon,
            link: None,
            obstacle: None,
            other: None,
            proximity: None,
        }
    }

    /// Collision-free: the clearance exceeds [`CONTACT_TOLERANCE`] (as [`Scene::is_free`]).
    pub fn is_free(&self) -> bool {
        self.value > CONTACT_TOLERANCE
    }
}

/// What the collision backends provide, per obstacle `k`, in base-frame coordinates.
trait Geometry {
    fn len(&self) -> usize;
    fn contains(&self, k: usize, p: &Vector3<f64>) -> bool;
    /// Distance from p to the obstacle (0 inside).
    fn point_distance(&self, k: usize, p: &Vector3<f64>) -> f64;
    /// Whether the segment a-b meets the obstacle.
    fn segment_meets(&self, k: usize, a: &Vector3<f64>, b: &Vector3<f64>) -> bool;
    /// Closest approach of the capsule (a, b, radius) when closer than `prediction`.
    fn capsule_proximity(
        &self,
        k: usize,
        a: &Vector3<f64>,
        b: &Vector3<f64>,
        radius: f64,
        prediction: f64,
    ) -> Option<Proximity>;
    /// Where the ray from `origin` along the unit `dir` is inside the obstacle: (entry,
    /// exit) distances, entry 0 when `origin` is inside; None when it misses.
    fn ray_interval(
        &self,
        k: usize,
        origin: &Vector3<f64>,
        dir: &Vector3<f64>,
    ) -> Option<(f64, f64)>;
    /// A point inside the obstacle (its centre of mass).
    fn interior_point(&self, k: usize) -> Vector3<f64>;
    /// Whether the capsule (a, b, radius) meets the obstacle (distance <= 0): a
    /// boolean query, cheaper than [`Geometry::capsule_proximity`] since it needs no
    /// penetration depth.
    fn capsule_within(&self, k: usize, a: &Vector3<f64>, b: &Vector3<f64>, radius: f64) -> bool;
    /// Axis-aligned bounds (min, max).
    fn bounds(&self, k: usize) -> (Vector3<f64>, Vector3<f64>);
}

enum Backend {
    Planar(planar::Obstacles),
    Spatial(spatial::Obstacles),
}

impl Backend {
    fn geometry(&self) -> &dyn Geometry {
        match self {
            Backend::Planar(o) => o,
            Backend::Spatial(o) => o,
        }
    }
}

/// An obstacle's name and margin, with its bounds grown by the margin.
#[derive(Debug, Clone)]
pub struct ObstacleInfo {
    pub name: String,
    pub margin: f64,
    pub lower: Vector3<f64>,
    pub upper: Vector3<f64>,
}

/// All obstacles an arm is measured against.
pub struct Scene {
    backend: Backend,
    info: Vec<ObstacleInfo>,
    /// Outlines of planar obstacles (for drawing), base-frame xy.
    outlines: Vec<Vec<[f64; 2]>>,
    obstacles: Obstacles,
}

impl std::fmt::Debug for Scene {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Scene")
            .field("obstacles", &self.info)
            .finish()
    }
}

impl Scene {
    /// The scene of `obstacles` for an arm moving in `space`. Names must be unique.
    pub fn new(space: Space, obstacles: Obstacles) -> Result<Self, CollisionError> {
        let names = obstacles.names_and_margins();
        for (k, (name, _)) in names.iter().enumerate() {
            if names[..k].iter().any(|(n, _)| n == name) {
                return Err(CollisionError::DuplicateName {
                    obstacle: k,
                    name: name.to_string(),
                });
            }
        }
        let mut outlines = Vec::new();
        let backend = match (space, &obstacles) {
            (Space::Planar, Obstacles::Planar(all)) => {
                for (k, o) in all.iter().enumerate() {
                    let t = o.pose().translation.vector;
                    let axis = o
                        .pose()
                        .rotation
                        .axis()
                        .map_or(Vector3::z(), |a| a.into_inner());
                    if t.z != 0.0 || axis.x.abs() + axis.y.abs() > 1e-12 {
                        return Err(CollisionError::NotPlanar {
                            obstacle: k,
                            name: o.name().to_string(),
                        });
                    }
                }
                outlines = planar::outlines(all);
                Backend::Planar(planar::Obstacles::new(all)?)
            }
            (Space::Spatial, Obstacles::Spatial(all)) => {
                Backend::Spatial(spatial::Obstacles::new(all)?)
            }
            (Space::Planar, Obstacles::Spatial(o)) if !o.is_empty() => {
                return Err(CollisionError::SpaceMismatch {
                    scene: "spatial",
                    arm: "planar",
                });
            }
            (Space::Spatial, Obstacles::Planar(o)) if !o.is_empty() => {
                return Err(CollisionError::SpaceMismatch {
                    scene: "planar",
                    arm: "spatial",
                });
            }
            (Space::Planar, _) => Backend::Planar(planar::Obstacles::new(&[])?),
            (Space::Spatial, _) => Backend::Spatial(spatial::Obstacles::new(&[])?),
        };
        let g = backend.geometry();
        let info = (0..g.len())
            .map(|k| {
                let (lo, hi) = g.bounds(k);
                let margin = names[k].1;
                let m = Vector3::repeat(margin);
                ObstacleInfo {
                    name: names[k].0.to_string(),
                    margin,
                    lower: lo - m,
                    upper: hi + m,
                }
            })
            .collect();
        Ok(Self {
            backend,
            info,
            outlines,
            obstacles,
        })
    }

    /// A scene with no obstacles.
    pub fn empty(space: Space) -> Self {
        let none = match space {
            Space::Planar => Obstacles::Planar(Vec::new()),
            Space::Spatial => Obstacles::Spatial(Vec::new()),
        };
        Self::new(space, none).expect("an empty scene is valid")
    }

    /// The obstacles the scene was built from.
    pub fn description(&self) -> &Obstacles {
        &self.obstacles
    }

    pub fn len(&self) -> usize {
        self.info.len()
    }
    pub fn is_empty(&self) -> bool {
        self.info.is_empty()
    }
    pub fn obstacles(&self) -> &[ObstacleInfo] {
        &self.info
    }
    /// Outline polygons of planar obstacles (empty for spatial scenes), base-frame xy.
    pub fn outlines(&self) -> &[Vec<[f64; 2]>] {
        &self.outlines
    }

    /// Where obstacle k's surface crosses the horizontal plane at height `z` (spatial
    /// scenes; base frame): segments in the base xy-plane, for drawing. Empty for planar
    /// scenes (their outlines are [`Scene::outlines`]).
    pub fn section(&self, k: usize, z: f64) -> Vec<[[f64; 2]; 2]> {
        match &self.backend {
            Backend::Spatial(g) => g.section(k, z),
            Backend::Planar(_) => Vec::new(),
        }
    }

    /// Whether p lies in obstacle k (its geometry, without the margin).
    pub fn contains(&self, k: usize, p: &Vector3<f64>) -> bool {
        let i = &self.info[k];
        let m = Vector3::repeat(i.margin);
        inside_box(p, &(i.lower + m), &(i.upper - m)) && self.backend.geometry().contains(k, p)
    }

    /// Whether p lies in any obstacle.
    pub fn contains_any(&self, p: &Vector3<f64>) -> bool {
        (0..self.len()).any(|k| self.contains(k, p))
    }

    /// Distance from p to obstacle k's geometry (0 inside).
    pub fn point_distance(&self, k: usize, p: &Vector3<f64>) -> f64 {
        self.backend.geometry().point_distance(k, p)
    }

    /// Where the ray from `origin` along the unit vector `dir` is inside obstacle k's
    /// geometry (convex, so one stretch): (entry, exit) distances in m, entry 0 when
    /// `origin` is inside; None when the ray misses. In the plane z is ignored.
    pub fn ray_interval(
        &self,
        k: usize,
        origin: &Vector3<f64>,
        dir: &Vector3<f64>,
    ) -> Option<(f64, f64)> {
        self.backend.geometry().ray_interval(k, origin, dir)
    }

    /// A point inside obstacle k's geometry (its centre of mass; the shapes are convex).
    pub fn interior_point(&self, k: usize) -> Vector3<f64> {
        self.backend.geometry().interior_point(k)
    }

    /// Whether the segment a-b meets obstacle k's geometry.
    pub fn segment_meets(&self, k: usize, a: &Vector3<f64>, b: &Vector3<f64>) -> bool {
        let i = &self.info[k];
        let m = Vector3::repeat(i.margin);
        let (lo, hi) = (a.inf(b), a.sup(b));
        box_gap(&lo, &hi, &(i.lower + m), &(i.upper - m)) <= 0.0
            && self.backend.geometry().segment_meets(k, a, b)
    }

    /// Closest approach of link capsule (a, b, radius) to obstacle k, if closer than
    /// `horizon` (m).
    pub fn capsule_proximity(
        &self,
        k: usize,
        a: &Vector3<f64>,
        b: &Vector3<f64>,
        radius: f64,
        horizon: f64,
    ) -> Option<Proximity> {
        self.backend
            .geometry()
            .capsule_proximity(k, a, b, radius, horizon)
    }

    /// The clearance of the link capsules through `points` (joint origins then the tool
    /// point) with `radii` (one per link), measured exactly up to `horizon` (m):
    /// pairs whose bounding boxes are farther apart cost only the box test.
    pub fn clearance(&self, points: &[Vector3<f64>], radii: &[f64], horizon: f64) -> Clearance {
        debug_assert_eq!(points.len(), radii.len() + 1);
        self.clearance_with(points, |i| radii[i], horizon)
    }

    /// [`Scene::clearance`] of the chain's link capsules through `points`.
    pub fn clearance_links(
        &self,
        chain: &Chain,
        points: &[Vector3<f64>],
        horizon: f64,
    ) -> Clearance {
        let joints = chain.joints();
        debug_assert_eq!(points.len(), joints.len() + 1);
        self.clearance_with(points, |i| joints[i].radius, horizon)
    }

    fn clearance_with(
        &self,
        points: &[Vector3<f64>],
        radius: impl Fn(usize) -> f64,
        horizon: f64,
    ) -> Clearance {
        let mut best = Clearance::none(horizon);
        let g = self.backend.geometry();
        for i in 0..points.len() - 1 {
            let r = radius(i);
            let (a, b) = (&points[i], &points[i + 1]);
            let rv = Vector3::repeat(r);
            let (lo, hi) = (a.inf(b) - rv, a.sup(b) + rv);
            for (k, o) in self.info.iter().enumerate() {
                // A positive box gap bounds (distance - margin) from below; overlapping
                // boxes bound nothing (the pair may penetrate deeper than the best).
                let gap = box_gap(&lo, &hi, &o.lower, &o.upper);
                if gap > 0.0 && gap >= best.value {
                    continue;
                }
                if let Some(p) = g.capsule_proximity(k, a, b, r, best.value + o.margin) {
                    let value = p.distance - o.margin;
                    if value < best.value {
                        best = Clearance {
                            value,
                            link: Some(i),
                            obstacle: Some(k),
                            other: None,
                            proximity: Some(p),
                        };
                    }
                }
            }
        }
        best
    }

    /// Whether the links are collision-free (clearance > [`CONTACT_TOLERANCE`]); cheaper than
    /// [`Scene::clearance`] since it stops at the first contact.
    pub fn is_free(&self, points: &[Vector3<f64>], radii: &[f64]) -> bool {
        self.is_free_with(points, |i| radii[i])
    }

    /// [`Scene::is_free`] for the chain's link capsules through `points`.
    pub fn is_free_links(&self, chain: &Chain, points: &[Vector3<f64>]) -> bool {
        let joints = chain.joints();
        self.is_free_with(points, |i| joints[i].radius)
    }

    fn is_free_with(&self, points: &[Vector3<f64>], radius: impl Fn(usize) -> f64) -> bool {
        let g = self.backend.geometry();
        for i in 0..points.len() - 1 {
            let r = radius(i);
            let (a, b) = (&points[i], &points[i + 1]);
            let rv = Vector3::repeat(r);
            let (lo, hi) = (a.inf(b) - rv, a.sup(b) + rv);
            for (k, o) in self.info.iter().enumerate() {
                if box_gap(&lo, &hi, &o.lower, &o.upper) > CONTACT_TOLERANCE {
                    continue;
                }
                // distance - margin <= CONTACT_TOLERANCE exactly when the capsule grown
                // by margin + CONTACT_TOLERANCE meets the obstacle.
                if g.capsule_within(k, a, b, r + o.margin + CONTACT_TOLERANCE) {
                    return false;
                }
            }
        }
        true
    }
}

impl Scene {
    /// Whether every collision body clears every obstacle by more than its margin and
    /// [`CONTACT_TOLERANCE`]: [`Scene::clearance_bodies`] stopping at the first contact.
    fn is_free_bodies(&self, robot: &Robot, arm: &Arm, data: &Data) -> bool {
        let Backend::Spatial(g) = &self.backend else {
            return true;
        };
        for (b, body) in arm.bodies.iter().enumerate().skip(1) {
            if body.radius < 0.0 {
                continue;
            }
            let (w, lo, hi) = arm::body_bounds(robot, data, b, body);
            for (k, o) in self.info.iter().enumerate() {
                if box_gap(&lo, &hi, &o.lower, &o.upper) > CONTACT_TOLERANCE {
                    continue;
                }
                let reach = o.margin + CONTACT_TOLERANCE;
                for (pose, shape) in &body.parts {
                    if g.part_proximity(k, &(w * *pose), shape.as_ref(), reach)
                        .is_some()
                    {
                        return false;
                    }
                }
            }
        }
        true
    }

    /// [`Scene::clearance`] of the arm's collision bodies (spatial arms only).
    fn clearance_bodies(&self, robot: &Robot, arm: &Arm, data: &Data, horizon: f64) -> Clearance {
        let mut best = Clearance::none(horizon);
        let Backend::Spatial(g) = &self.backend else {
            return best;
        };
        for (b, body) in arm.bodies.iter().enumerate().skip(1) {
            if body.radius < 0.0 {
                continue;
            }
            let (w, lo, hi) = arm::body_bounds(robot, data, b, body);
            for (k, o) in self.info.iter().enumerate() {
                let gap = box_gap(&lo, &hi, &o.lower, &o.upper);
                if gap > 0.0 && gap >= best.value {
                    continue;
                }
                for (pose, shape) in &body.parts {
                    let at = w * *pose;
                    if let Some(p) = g.part_proximity(k, &at, shape.as_ref(), best.value + o.margin)
                    {
                        let value = p.distance - o.margin;
                        if value < best.value {
                            best = Clearance {
                                value,
                                link: Some(b - 1),
                                obstacle: Some(k),
                                other: None,
                                proximity: Some(p),
                            };
                        }
                    }
                }
            }
        }
        best
    }
}

/// Clearance (m) a configuration must exceed to count as collision-free: ten times the
/// IK's position tolerance, so that a posture that reaches its target only to within
/// the solver's tolerance is never counted free while touching (or just inside) an
/// obstacle.
pub const CONTACT_TOLERANCE: f64 = 1e-8;

fn inside_box(p: &Vector3<f64>, lo: &Vector3<f64>, hi: &Vector3<f64>) -> bool {
    (0..3).all(|i| p[i] >= lo[i] && p[i] <= hi[i])
}

/// Euclidean gap between two axis-aligned boxes (0 when they overlap).
fn box_gap(lo1: &Vector3<f64>, hi1: &Vector3<f64>, lo2: &Vector3<f64>, hi2: &Vector3<f64>) -> f64 {
    let mut s = 0.0;
    for i in 0..3 {
        let d = (lo2[i] - hi1[i]).max(lo1[i] - hi2[i]).max(0.0);
        s += d * d;
    }
    s.sqrt()
}

/// Clearance of the configuration whose kinematics are in `data`: to the scene (see
/// [`Scene::clearance`]) and between the arm's checked link pairs ([`arm()`]).
pub fn clearance(robot: &Robot, scene: &Scene, data: &Data, horizon: f64) -> Clearance {
    let best = scene_clearance(robot, scene, data, horizon);
    let own = self_clearance(robot, data, best.value);
    if own.link.is_some() { own } else { best }
}

/// The clearance of the arm to the scene alone (no self-contacts).
pub fn scene_clearance(robot: &Robot, scene: &Scene, data: &Data, horizon: f64) -> Clearance {
    let arm = arm(robot);
    if arm.has_bodies() {
        scene.clearance_bodies(robot, &arm, data, horizon)
    } else {
        scene.clearance_links(&robot.chain, &data.points, horizon)
    }
}

/// The least distance between the arm's checked link pairs, if below `horizon` (else
/// the horizon, with no pair).
pub fn self_clearance(robot: &Robot, data: &Data, horizon: f64) -> Clearance {
    let arm = arm(robot);
    match arm::self_clearance(robot, &arm, data, horizon) {
        Some((a, b, p)) => Clearance {
            value: p.distance,
            link: Some(a - 1),
            obstacle: None,
            other: Some(if b == 0 {
                Other::Base
            } else {
                Other::Link(b - 1)
            }),
            proximity: Some(p),
        },
        None => Clearance::none(horizon),
    }
}

/// Whether the configuration whose kinematics are in `data` is collision-free: clear of
/// the scene and of itself.
pub fn is_free(robot: &Robot, scene: &Scene, data: &Data) -> bool {
    let arm = arm(robot);
    let scene_free = if arm.has_bodies() {
        scene.is_free_bodies(robot, &arm, data)
    } else {
        scene.is_free_links(&robot.chain, &data.points)
    };
    scene_free && arm::self_free(robot, &arm, data, CONTACT_TOLERANCE)
}

/// Whether [`is_free`] can ever be false: the scene has obstacles or the arm checks
/// pairs of its own links (else every posture is free, and callers may skip the test).
pub fn checks_anything(robot: &Robot, scene: &Scene) -> bool {
    !scene.is_empty() || arm(robot).checks_self()
}

/// One pair in contact (distance at most [`CONTACT_TOLERANCE`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Contact {
    pub link: usize,
    pub obstacle: Option<usize>,
    pub other: Option<Other>,
    pub proximity: Proximity,
}

/// Every pair in contact at the configuration in `data`: links with obstacles (the
/// closest contact of each pair), then checked link pairs.
pub fn contacts(robot: &Robot, scene: &Scene, data: &Data) -> Vec<Contact> {
    let arm = arm(robot);
    let mut out = Vec::new();
    let links = robot.dof();
    for link in 0..links {
        for k in 0..scene.len() {
            let c = single_pair(robot, &arm, scene, data, link, k);
            if let Some(p) = c
                && p.distance - scene.info[k].margin <= CONTACT_TOLERANCE
            {
                out.push(Contact {
                    link,
                    obstacle: Some(k),
                    other: None,
                    proximity: p,
                });
            }
        }
    }
    for (a, b, p) in arm::self_contacts(robot, &arm, data, CONTACT_TOLERANCE) {
        out.push(Contact {
            link: a - 1,
            obstacle: None,
            other: Some(if b == 0 {
                Other::Base
            } else {
                Other::Link(b - 1)
            }),
            proximity: p,
        });
    }
    out
}

/// Closest approach of one link to one obstacle (within 1 m beyond its margin).
fn single_pair(
    robot: &Robot,
    arm: &Arm,
    scene: &Scene,
    data: &Data,
    link: usize,
    k: usize,
) -> Option<Proximity> {
    let horizon = scene.info[k].margin + CONTACT_TOLERANCE;
    if arm.has_bodies() {
        let Backend::Spatial(g) = &scene.backend else {
            return None;
        };
        let w = arm::body_pose(robot, data, link + 1);
        let mut best: Option<Proximity> = None;
        for (pose, shape) in &arm.bodies[link + 1].parts {
            let limit = best.map_or(horizon, |p| p.distance);
            if let Some(p) = g.part_proximity(k, &(w * *pose), shape.as_ref(), limit)
                && best.is_none_or(|b| p.distance < b.distance)
            {
                best = Some(p);
            }
        }
        best
    } else {
        let r = robot.chain.joints()[link].radius;
        scene.capsule_proximity(k, &data.points[link], &data.points[link + 1], r, horizon)
    }
}

/// The gradient of the clearance with respect to q at the active pair of `c` (computed
/// at the same q, whose frames are in `s`): d clearance / dq_j = normal . (d witness /
/// dq_j), where the witness point rides on link i and so moves with joints 1..=i.
/// Zero when no pair was within the horizon.
pub fn clearance_gradient(robot: &Robot, c: &Clearance, data: &Data, grad: &mut [f64]) {
    grad.fill(0.0);
    let (Some(link), Some(p)) = (c.link, c.proximity) else {
        return;
    };
    // The witness on the link moves with joints 1..=link; for a self-contact the other
    // body's witness moves with joints 1..=other, the other way along the normal.
    let velocity = |j: usize, at: &Vector3<f64>| {
        let (f, joint) = (&data.frames[j], &robot.chain.aligned()[j]);
        let axis = f.rot.column(2).into_owned();
        match joint.kind {
            JointKind::Revolute => axis.cross(&(at - f.pos)),
            JointKind::Prismatic => axis,
        }
    };
    for (j, g) in grad.iter_mut().enumerate().take(link + 1) {
        *g = p.normal.dot(&velocity(j, &p.on_link));
    }
    if let Some(Other::Link(other)) = c.other {
        for (j, g) in grad.iter_mut().enumerate().take(other + 1) {
            *g -= p.normal.dot(&velocity(j, &p.on_obstacle));
        }
    }
}
