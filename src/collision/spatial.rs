//! Spatial obstacles on parry3d, in the base frame.

use nalgebra::Vector3;
use parry3d_f64::math::{Pose, Rot3, Vector};
use parry3d_f64::query::{self, Ray};
use parry3d_f64::shape::{Ball, Capsule, Shape, SharedShape};

use super::{CollisionError, Geometry, Proximity};
use crate::spec::SpecError;
use crate::spec::scene::{ObstacleDesc, SpatialShape};

pub(super) struct Obstacles {
    shapes: Vec<(Pose, SharedShape)>,
}

fn v(p: &Vector3<f64>) -> Vector {
    Vector::new(p.x, p.y, p.z)
}

fn n(p: Vector) -> Vector3<f64> {
    Vector3::new(p.x, p.y, p.z)
}

impl Obstacles {
    pub(super) fn new(obstacles: &[ObstacleDesc<SpatialShape>]) -> Result<Self, CollisionError> {
        let shapes = obstacles
            .iter()
            .map(|o| {
                let t = o.pose.translation.vector;
                let q = o.pose.rotation.into_inner().coords;
                let pose = Pose::from_parts(v(&t), Rot3::from_xyzw(q.x, q.y, q.z, q.w));
                let shape = match &o.shape {
                    SpatialShape::Sphere { radius } => SharedShape::ball(*radius),
                    SpatialShape::Box {
                        half_extents: [x, y, z],
                    } => SharedShape::cuboid(*x, *y, *z),
                    SpatialShape::Capsule {
                        half_length,
                        radius,
                    } => SharedShape::capsule_z(*half_length, *radius),
                    // parry's cylinder runs along y; turn it onto z.
                    SpatialShape::Cylinder {
                        radius,
                        half_length,
                    } => SharedShape::cylinder(*half_length, *radius),
                    SpatialShape::ConvexHull { points } => SharedShape::convex_hull(
                        &points
                            .iter()
                            .map(|p| Vector::new(p.x, p.y, p.z))
                            .collect::<Vec<_>>(),
                    )
                    .ok_or_else(|| {
                        SpecError::invalid(o.location.clone(), "degenerate convex hull")
                    })?,
                };
                let pose = match &o.shape {
                    SpatialShape::Cylinder { .. } => {
                        pose * Pose::from_rotation(Rot3::from_rotation_x(
                            std::f64::consts::FRAC_PI_2,
                        ))
                    }
                    _ => pose,
                };
                Ok((pose, shape))
            })
            .collect::<Result<_, CollisionError>>()?;
        Ok(Self { shapes })
    }
}

impl Geometry for Obstacles {
    fn len(&self) -> usize {
        self.shapes.len()
    }

    fn contains(&self, k: usize, p: &Vector3<f64>) -> bool {
        let (pose, shape) = &self.shapes[k];
        shape.contains_point(pose, v(p))
    }

    fn point_distance(&self, k: usize, p: &Vector3<f64>) -> f64 {
        let (pose, shape) = &self.shapes[k];
        shape.distance_to_point(pose, v(p), true)
    }

    fn segment_meets(&self, k: usize, a: &Vector3<f64>, b: &Vector3<f64>) -> bool {
        let (pose, shape) = &self.shapes[k];
        let (a, b) = (v(a), v(b));
        shape.contains_point(pose, a) || shape.intersects_ray(pose, &Ray::new(a, b - a), 1.0)
    }

    fn capsule_proximity(
        &self,
        k: usize,
        a: &Vector3<f64>,
        b: &Vector3<f64>,
        radius: f64,
        prediction: f64,
    ) -> Option<Proximity> {
        let (pose, shape) = &self.shapes[k];
        let (a3, b3) = (v(a), v(b));
        let degenerate = (b3 - a3).length() <= 1e-12;
        let (link, link_pose): (Box<dyn Shape>, Pose) = if degenerate {
            (
                Box::new(Ball::new(radius.max(1e-12))),
                Pose::from_translation(a3),
            )
        } else {
            (Box::new(Capsule::new(a3, b3, radius)), Pose::IDENTITY)
        };
        let c = query::contact(&link_pose, link.as_ref(), pose, shape.as_ref(), prediction)
            .ok()
            .flatten()?;
        Some(Proximity {
            distance: c.dist,
            on_link: n(c.point1),
            on_obstacle: n(c.point2),
            normal: -n(c.normal1),
        })
    }

    fn bounds(&self, k: usize) -> (Vector3<f64>, Vector3<f64>) {
        let (pose, shape) = &self.shapes[k];
        let aabb = shape.compute_aabb(pose);
        (n(aabb.mins), n(aabb.maxs))
    }
}
