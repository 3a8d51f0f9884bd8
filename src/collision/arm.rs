//! The arm's own shapes, built once per robot and kept in its cache: the parry shapes of
//! its collision bodies (spatial arms with `<collision>` geometry), and the pairs of
//! links checked against each other, computed as MoveIt's setup assistant does: adjacent
//! bodies never, and of the others those that never or always touch over a seeded sample
//! of the joint space are allowed; the design's `allow` and `check` lists override.
//!
//! Frames: body 0 is the base (base frame); body i + 1 rides on joint i, in joint i's
//! frame F_i = G_i A_i^T ([`crate::model::AlignedJoint`]). Units: m.

use nalgebra::{Matrix3, Vector3};
use parry3d_f64::math::{Mat3, Pose, Rot3, Vector};
use parry3d_f64::shape::SharedShape;
use rand::{Rng, SeedableRng};

use super::{Proximity, mesh};
use crate::kinematics::Data;
use crate::model::{LinkGeometry, Robot, SpatialShape};

/// Why a pair of bodies is not checked.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Allowance {
    /// Joined by a joint (bodies without shapes between them do not count).
    Adjacent,
    /// Never touched over the sample.
    Never,
    /// Touched at every sample.
    Always,
    /// Named in the design's `allow` list.
    Listed,
}

/// A pair of bodies that is not checked, and why.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct AllowedPair {
    pub a: String,
    pub b: String,
    pub why: Allowance,
}

/// One collision body's shapes in its own frame, with a bounding sphere for the broad
/// phase (centre in the body frame, radius; radius < 0 when the body has no shape).
pub(super) struct BodyShapes {
    pub parts: Vec<(Pose, SharedShape)>,
    pub centre: Vector3<f64>,
    pub radius: f64,
}

/// What the collision layer keeps per robot.
pub struct Arm {
    /// Bodies of shapes (empty for capsule links).
    pub(super) bodies: Vec<BodyShapes>,
    /// Checked pairs (a, b) of body indices, a > b (body 0 the base, i + 1 link i).
    pub(super) pairs: Vec<(usize, usize)>,
    /// Pairs not checked, and why.
    pub allowed: Vec<AllowedPair>,
    /// Body names (base, then one per joint).
    pub names: Vec<String>,
    /// Things to tell the user (meshes approximated, and by how much).
    pub notes: Vec<String>,
}

impl Arm {
    /// Whether any pair of links is checked.
    pub fn checks_self(&self) -> bool {
        !self.pairs.is_empty()
    }
    /// The checked pairs by name.
    pub fn checked_pairs(&self) -> Vec<[String; 2]> {
        self.pairs
            .iter()
            .map(|&(a, b)| [self.names[b].clone(), self.names[a].clone()])
            .collect()
    }
    /// Whether the arm has bodies of shapes (rather than capsules).
    pub fn has_bodies(&self) -> bool {
        !self.bodies.is_empty()
    }
}

/// The robot's collision shapes and checked pairs (built the first time, then cached).
pub fn arm(robot: &Robot) -> std::sync::Arc<Arm> {
    robot.cache.get_or_init(|| build(robot))
}

fn rot3(m: &Matrix3<f64>) -> Rot3 {
    Rot3::from_mat3(&Mat3::from_cols_slice(m.as_slice())).normalize()
}

pub(super) fn pose_of(rot: &Matrix3<f64>, pos: &Vector3<f64>) -> Pose {
    Pose::from_parts(Vector::new(pos.x, pos.y, pos.z), rot3(rot))
}

fn iso_pose(iso: &nalgebra::Isometry3<f64>) -> Pose {
    let t = iso.translation.vector;
    let q = iso.rotation.into_inner().coords;
    Pose::from_parts(
        Vector::new(t.x, t.y, t.z),
        Rot3::from_xyzw(q.x, q.y, q.z, q.w),
    )
}

/// Body `b`'s frame in the base frame at the configuration in `data`.
pub(super) fn body_pose(robot: &Robot, data: &Data, b: usize) -> Pose {
    if b == 0 {
        return Pose::IDENTITY;
    }
    let f = &data.frames[b - 1];
    let a = &robot.chain.aligned()[b - 1].align;
    pose_of(&(f.rot * a.transpose()), &f.pos)
}

/// Body `b`'s frame at the configuration in `data`, and the axis-aligned box around its
/// bounding sphere (base frame).
pub(super) fn body_bounds(
    robot: &Robot,
    data: &Data,
    b: usize,
    body: &BodyShapes,
) -> (Pose, Vector3<f64>, Vector3<f64>) {
    let w = body_pose(robot, data, b);
    let c = w * Vector::new(body.centre.x, body.centre.y, body.centre.z);
    let (c, r) = (Vector3::new(c.x, c.y, c.z), Vector3::repeat(body.radius));
    (w, c - r, c + r)
}

fn build(robot: &Robot) -> Arm {
    let names = robot.body_names();
    let mut notes = Vec::new();
    let bodies: Vec<BodyShapes> = match &robot.geometry {
        LinkGeometry::Capsules => Vec::new(),
        LinkGeometry::Bodies(bodies) => bodies.iter().map(|b| body_shapes(b, &mut notes)).collect(),
    };
    let n = names.len();
    let has_shape = |b: usize| match &robot.geometry {
        LinkGeometry::Capsules => b > 0 && robot.chain.joints()[b - 1].radius > 0.0,
        LinkGeometry::Bodies(_) => bodies[b].radius >= 0.0,
    };
    // Adjacent: consecutive bodies with shapes.
    let shaped: Vec<usize> = (0..n).filter(|&b| has_shape(b)).collect();
    let mut arm = Arm {
        bodies,
        pairs: Vec::new(),
        allowed: Vec::new(),
        names: names.clone(),
        notes,
    };
    let sc = &robot.self_collision;
    if !sc.enabled {
        return arm;
    }
    let listed = |list: &[[String; 2]], a: usize, b: usize| {
        list.iter()
            .any(|[x, y]| (x == &names[a] && y == &names[b]) || (x == &names[b] && y == &names[a]))
    };
    let mut candidates = Vec::new();
    for (ia, &a) in shaped.iter().enumerate() {
        for (ib, &b) in shaped.iter().enumerate().take(ia) {
            let why = if ia == ib + 1 {
                Some(Allowance::Adjacent)
            } else if listed(&sc.allow, a, b) {
                Some(Allowance::Listed)
            } else {
                None
            };
            match why {
                Some(why) => arm.allowed.push(AllowedPair {
                    a: names[b].clone(),
                    b: names[a].clone(),
                    why,
                }),
                None => candidates.push((a, b)),
            }
        }
    }
    // Over a seeded sample of the joint space: how often each candidate pair touches.
    let mut touches = vec![0usize; candidates.len()];
    let samples = if candidates.is_empty() { 0 } else { sc.samples };
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0x5e1f);
    let mut data = Data::new(&robot.chain);
    let mut q = vec![0.0; robot.dof()];
    let span = robot.characteristic_length;
    for _ in 0..samples {
        for (qi, j) in q.iter_mut().zip(robot.chain.joints()) {
            let (lo, hi) = match (j.limits.is_bounded(), j.kind) {
                (true, _) => (j.limits.lower, j.limits.upper),
                (false, crate::model::JointKind::Revolute) => {
                    (-std::f64::consts::PI, std::f64::consts::PI)
                }
                (false, crate::model::JointKind::Prismatic) => (-span, span),
            };
            *qi = lo + (hi - lo) * rng.random::<f64>();
        }
        data.forward(&robot.chain, &q);
        for (c, &(a, b)) in candidates.iter().enumerate() {
            if pair_distance(robot, &arm, &data, a, b, 0.0).is_some_and(|p| p.distance <= 0.0) {
                touches[c] += 1;
            }
        }
    }
    for (c, &(a, b)) in candidates.iter().enumerate() {
        let why = match touches[c] {
            0 => Some(Allowance::Never),
            t if t == sc.samples => Some(Allowance::Always),
            _ => None,
        };
        match why {
            Some(why) if !listed(&sc.check, a, b) => arm.allowed.push(AllowedPair {
                a: names[b].clone(),
                b: names[a].clone(),
                why,
            }),
            _ => arm.pairs.push((a, b)),
        }
    }
    arm
}

fn body_shapes(body: &crate::model::Body, notes: &mut Vec<String>) -> BodyShapes {
    let mut parts = Vec::new();
    for p in &body.parts {
        let origin = iso_pose(&p.origin);
        let (shape, local) = match &p.shape {
            SpatialShape::Sphere { radius } => (SharedShape::ball(*radius), Pose::IDENTITY),
            SpatialShape::Box {
                half_extents: [x, y, z],
            } => (SharedShape::cuboid(*x, *y, *z), Pose::IDENTITY),
            SpatialShape::Capsule {
                half_length,
                radius,
            } => (
                SharedShape::capsule_z(*half_length, *radius),
                Pose::IDENTITY,
            ),
            // parry's cylinder runs along y, the model's (and URDF's) along z.
            SpatialShape::Cylinder {
                radius,
                half_length,
            } => (
                SharedShape::cylinder(*half_length, *radius),
                Pose::from_rotation(Rot3::from_rotation_x(std::f64::consts::FRAC_PI_2)),
            ),
            SpatialShape::ConvexHull { points } => {
                let pts: Vec<Vector> = points.iter().map(|p| Vector::new(p.x, p.y, p.z)).collect();
                match SharedShape::convex_hull(&pts) {
                    Some(s) => (s, Pose::IDENTITY),
                    None => continue,
                }
            }
            SpatialShape::Mesh { mesh: m, mode } => match mesh::shape(m, *mode) {
                Ok(s) => {
                    notes.push(format!(
                        "link `{}`: mesh `{}` ({} triangles) as {}: its surface is within {:.2} mm of the mesh",
                        body.name,
                        m.name(),
                        m.triangles().len(),
                        mode.name(),
                        mesh::gap_of(m, &s) * 1e3
                    ));
                    (s.shape, Pose::IDENTITY)
                }
                Err(e) => {
                    notes.push(format!("link `{}`: {e}; the part is left out", body.name));
                    continue;
                }
            },
        };
        parts.push((origin * local, shape));
    }
    // A bounding sphere of all parts (centre of their joint bounds).
    let (mut lo, mut hi) = (
        Vector3::repeat(f64::INFINITY),
        Vector3::repeat(f64::NEG_INFINITY),
    );
    for (pose, s) in &parts {
        let b = s.compute_aabb(pose);
        lo = lo.inf(&Vector3::new(b.mins.x, b.mins.y, b.mins.z));
        hi = hi.sup(&Vector3::new(b.maxs.x, b.maxs.y, b.maxs.z));
    }
    let (centre, radius) = if parts.is_empty() {
        (Vector3::zeros(), -1.0)
    } else {
        ((lo + hi) / 2.0, (hi - lo).norm() / 2.0)
    };
    BodyShapes {
        parts,
        centre,
        radius,
    }
}

/// Closest approach of bodies a and b (a > b) when closer than `prediction`: witness
/// `on_link` on a, `on_obstacle` on b, the normal pointing from b towards a.
pub(super) fn pair_distance(
    robot: &Robot,
    arm: &Arm,
    data: &Data,
    a: usize,
    b: usize,
    prediction: f64,
) -> Option<Proximity> {
    if arm.bodies.is_empty() {
        let r = |k: usize| robot.chain.joints()[k - 1].radius;
        let (pa, pb) = (&data.points[a - 1], &data.points[a]);
        let (qa, qb) = (&data.points[b - 1], &data.points[b]);
        return capsule_capsule(pa, pb, r(a), qa, qb, r(b), prediction);
    }
    let (ba, bb) = (&arm.bodies[a], &arm.bodies[b]);
    let (wa, wb) = (body_pose(robot, data, a), body_pose(robot, data, b));
    let ca = wa * Vector::new(ba.centre.x, ba.centre.y, ba.centre.z);
    let cb = wb * Vector::new(bb.centre.x, bb.centre.y, bb.centre.z);
    if (ca - cb).length() - ba.radius - bb.radius > prediction {
        return None;
    }
    let mut best: Option<Proximity> = None;
    for (pa, sa) in &ba.parts {
        for (pb, sb) in &bb.parts {
            let limit = best.map_or(prediction, |p| p.distance.min(prediction));
            let c = parry3d_f64::query::contact(
                &(wa * *pa),
                sa.as_ref(),
                &(wb * *pb),
                sb.as_ref(),
                limit.max(0.0),
            )
            .map(|c| c.filter(|c| c.dist <= limit));
            if let Ok(Some(c)) = c
                && best.is_none_or(|p| c.dist < p.distance)
            {
                best = Some(Proximity {
                    distance: c.dist,
                    on_link: Vector3::new(c.point1.x, c.point1.y, c.point1.z),
                    on_obstacle: Vector3::new(c.point2.x, c.point2.y, c.point2.z),
                    normal: -Vector3::new(c.normal1.x, c.normal1.y, c.normal1.z),
                });
            }
        }
    }
    best
}

/// Closest points of segments p1-q1 and p2-q2 (Ericson, Real-Time Collision Detection
/// 5.1.9): parameters (s, t) in [0, 1].
fn segment_params(
    p1: &Vector3<f64>,
    q1: &Vector3<f64>,
    p2: &Vector3<f64>,
    q2: &Vector3<f64>,
) -> (f64, f64) {
    let (d1, d2, r) = (q1 - p1, q2 - p2, p1 - p2);
    let (a, e, f) = (d1.norm_squared(), d2.norm_squared(), d2.dot(&r));
    const EPS: f64 = 1e-300;
    if a <= EPS && e <= EPS {
        return (0.0, 0.0);
    }
    if a <= EPS {
        return (0.0, (f / e).clamp(0.0, 1.0));
    }
    let c = d1.dot(&r);
    if e <= EPS {
        return ((-c / a).clamp(0.0, 1.0), 0.0);
    }
    let b = d1.dot(&d2);
    let denom = a * e - b * b;
    let mut s = if denom > 1e-14 * a * e {
        ((b * f - c * e) / denom).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let mut t = (b * s + f) / e;
    if t < 0.0 {
        t = 0.0;
        s = (-c / a).clamp(0.0, 1.0);
    } else if t > 1.0 {
        t = 1.0;
        s = ((b - c) / a).clamp(0.0, 1.0);
    }
    (s, t)
}

/// Closest approach of two capsules, when closer than `prediction`.
pub(super) fn capsule_capsule(
    p1: &Vector3<f64>,
    q1: &Vector3<f64>,
    r1: f64,
    p2: &Vector3<f64>,
    q2: &Vector3<f64>,
    r2: f64,
    prediction: f64,
) -> Option<Proximity> {
    let (s, t) = segment_params(p1, q1, p2, q2);
    let (c1, c2) = (p1 + (q1 - p1) * s, p2 + (q2 - p2) * t);
    let gap = (c1 - c2).norm();
    let distance = gap - r1 - r2;
    if distance > prediction {
        return None;
    }
    // Axes that cross: any direction across both.
    let normal = (c1 - c2).try_normalize(1e-300).unwrap_or_else(|| {
        let n = (q1 - p1).cross(&(q2 - p2));
        n.try_normalize(1e-300).unwrap_or_else(Vector3::z)
    });
    Some(Proximity {
        distance,
        on_link: c1 - normal * r1,
        on_obstacle: c2 + normal * r2,
        normal,
    })
}

/// The least distance between checked pairs, when below `horizon`: (distance, a, b,
/// proximity).
pub(super) fn self_clearance(
    robot: &Robot,
    arm: &Arm,
    data: &Data,
    horizon: f64,
) -> Option<(usize, usize, Proximity)> {
    let mut best: Option<(usize, usize, Proximity)> = None;
    for &(a, b) in &arm.pairs {
        let limit = best.map_or(horizon, |(_, _, p)| p.distance);
        if let Some(p) = pair_distance(robot, arm, data, a, b, limit)
            && p.distance < limit
        {
            best = Some((a, b, p));
        }
    }
    best
}

/// Whether every checked pair is apart by more than `tolerance`.
pub(super) fn self_free(robot: &Robot, arm: &Arm, data: &Data, tolerance: f64) -> bool {
    arm.pairs.iter().all(|&(a, b)| {
        pair_distance(robot, arm, data, a, b, tolerance).is_none_or(|p| p.distance > tolerance)
    })
}

/// Every checked pair closer than `tolerance`, by body index.
pub(super) fn self_contacts(
    robot: &Robot,
    arm: &Arm,
    data: &Data,
    tolerance: f64,
) -> Vec<(usize, usize, Proximity)> {
    arm.pairs
        .iter()
        .filter_map(|&(a, b)| {
            pair_distance(robot, arm, data, a, b, tolerance)
                .filter(|p| p.distance <= tolerance)
                .map(|p| (a, b, p))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn capsule_distances_match_closed_forms() {
        let v = Vector3::new;
        // Crossing at right angles, 1 apart along z.
        let p = capsule_capsule(
            &v(-1.0, 0.0, 0.0),
            &v(1.0, 0.0, 0.0),
            0.1,
            &v(0.0, -1.0, 1.0),
            &v(0.0, 1.0, 1.0),
            0.2,
            10.0,
        )
        .unwrap();
        assert!((p.distance - 0.7).abs() < 1e-15);
        assert!((p.normal - v(0.0, 0.0, -1.0)).norm() < 1e-15);
        // Parallel, overlapping: 0.5 apart.
        let p = capsule_capsule(
            &v(0.0, 0.0, 0.0),
            &v(1.0, 0.0, 0.0),
            0.1,
            &v(0.5, 0.5, 0.0),
            &v(2.0, 0.5, 0.0),
            0.1,
            10.0,
        )
        .unwrap();
        assert!((p.distance - 0.3).abs() < 1e-15);
        // End to end, 1 apart.
        let p = capsule_capsule(
            &v(0.0, 0.0, 0.0),
            &v(1.0, 0.0, 0.0),
            0.0,
            &v(2.0, 0.0, 0.0),
            &v(3.0, 0.0, 0.0),
            0.0,
            10.0,
        )
        .unwrap();
        assert!((p.distance - 1.0).abs() < 1e-15);
        assert!(
            capsule_capsule(
                &v(0.0, 0.0, 0.0),
                &v(1.0, 0.0, 0.0),
                0.0,
                &v(2.0, 0.0, 0.0),
                &v(3.0, 0.0, 0.0),
                0.0,
                0.5
            )
            .is_none()
        );
    }

    #[test]
    fn segment_params_agree_with_a_fine_search() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        for _ in 0..200 {
            let mut r = || {
                Vector3::new(
                    rng.random::<f64>(),
                    rng.random::<f64>(),
                    rng.random::<f64>(),
                )
            };
            let (p1, q1, p2, q2) = (r(), r(), r(), r());
            let (s, t) = segment_params(&p1, &q1, &p2, &q2);
            let d = ((p1 + (q1 - p1) * s) - (p2 + (q2 - p2) * t)).norm();
            let n = 200;
            let mut best = f64::INFINITY;
            for i in 0..=n {
                for j in 0..=n {
                    let (a, b) = (i as f64 / n as f64, j as f64 / n as f64);
                    best = best.min(((p1 + (q1 - p1) * a) - (p2 + (q2 - p2) * b)).norm());
                }
            }
            assert!(d <= best + 1e-12, "{d} > {best}");
            assert!(best - d < 1e-2);
        }
    }
}
