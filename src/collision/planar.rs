//! Planar obstacles on parry2d: shapes in the base xy-plane (z is ignored).

use nalgebra::Vector3;
use parry2d_f64::math::{Pose, Vector};
use parry2d_f64::query::{self, Ray};
use parry2d_f64::shape::{Ball, Capsule, Shape, SharedShape};

use super::{CollisionError, Geometry, Proximity};
use crate::spec::SpecError;
use crate::spec::scene::{ObstacleDesc, PlanarShape};

pub(super) struct Obstacles {
    shapes: Vec<(Pose, SharedShape, PlanarShape)>,
}

fn v2(p: &Vector3<f64>) -> Vector {
    Vector::new(p.x, p.y)
}

fn v3(p: Vector) -> Vector3<f64> {
    Vector3::new(p.x, p.y, 0.0)
}

impl Obstacles {
    pub(super) fn new(obstacles: &[ObstacleDesc<PlanarShape>]) -> Result<Self, CollisionError> {
        let shapes = obstacles
            .iter()
            .map(|o| {
                let t = o.pose.translation.vector;
                let angle = o.pose.rotation.euler_angles().2;
                let pose = Pose::new(Vector::new(t.x, t.y), angle);
                let shape = match &o.shape {
                    PlanarShape::Circle { radius } => SharedShape::ball(*radius),
                    PlanarShape::Box { half_extents } => {
                        SharedShape::cuboid(half_extents[0], half_extents[1])
                    }
                    PlanarShape::Capsule {
                        half_length,
                        radius,
                    } => SharedShape::capsule_x(*half_length, *radius),
                    PlanarShape::Polygon { points } => SharedShape::convex_polyline(
                        points.iter().map(|p| Vector::new(p.x, p.y)).collect(),
                    )
                    .ok_or_else(|| SpecError::invalid(o.location.clone(), "degenerate polygon"))?,
                };
                Ok((pose, shape, o.shape.clone()))
            })
            .collect::<Result<_, CollisionError>>()?;
        Ok(Self { shapes })
    }

    /// Each obstacle's outline (circles and capsule ends as 48-gons), base-frame xy.
    pub(super) fn outlines(&self) -> Vec<Vec<[f64; 2]>> {
        const N: usize = 48;
        let arc = |c: Vector, r: f64, from: f64, to: f64, out: &mut Vec<Vector>| {
            for i in 0..=N / 2 {
                let t = from + (to - from) * i as f64 / (N / 2) as f64;
                out.push(c + Vector::new(r * t.cos(), r * t.sin()));
            }
        };
        self.shapes
            .iter()
            .map(|(pose, _, shape)| {
                let mut local = Vec::new();
                match shape {
                    PlanarShape::Circle { radius } => {
                        arc(Vector::ZERO, *radius, 0.0, std::f64::consts::PI, &mut local);
                        arc(
                            Vector::ZERO,
                            *radius,
                            std::f64::consts::PI,
                            std::f64::consts::TAU,
                            &mut local,
                        );
                    }
                    PlanarShape::Box {
                        half_extents: [hx, hy],
                    } => {
                        local.extend([
                            Vector::new(-hx, -hy),
                            Vector::new(*hx, -hy),
                            Vector::new(*hx, *hy),
                            Vector::new(-hx, *hy),
                        ]);
                    }
                    PlanarShape::Capsule {
                        half_length,
                        radius,
                    } => {
                        let h = *half_length;
                        let half = std::f64::consts::FRAC_PI_2;
                        arc(Vector::new(h, 0.0), *radius, -half, half, &mut local);
                        arc(Vector::new(-h, 0.0), *radius, half, 3.0 * half, &mut local);
                    }
                    PlanarShape::Polygon { points } => {
                        local.extend(points.iter().map(|p| Vector::new(p.x, p.y)));
                    }
                }
                local
                    .into_iter()
                    .map(|p| {
                        let w = pose.transform_point(p);
                        [w.x, w.y]
                    })
                    .collect()
            })
            .collect()
    }
}

impl Geometry for Obstacles {
    fn len(&self) -> usize {
        self.shapes.len()
    }

    fn contains(&self, k: usize, p: &Vector3<f64>) -> bool {
        let (pose, shape, _) = &self.shapes[k];
        shape.contains_point(pose, v2(p))
    }

    fn point_distance(&self, k: usize, p: &Vector3<f64>) -> f64 {
        let (pose, shape, _) = &self.shapes[k];
        shape.distance_to_point(pose, v2(p), true)
    }

    fn segment_meets(&self, k: usize, a: &Vector3<f64>, b: &Vector3<f64>) -> bool {
        let (pose, shape, _) = &self.shapes[k];
        let (a, b) = (v2(a), v2(b));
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
        let (pose, shape, _) = &self.shapes[k];
        let (a2, b2) = (v2(a), v2(b));
        let link: Box<dyn Shape> = if (b2 - a2).length() > 1e-12 {
            Box::new(Capsule::new(a2, b2, radius))
        } else {
            Box::new(Ball::new(radius.max(1e-12)))
        };
        let link_pose = if (b2 - a2).length() > 1e-12 {
            Pose::IDENTITY
        } else {
            Pose::translation(a2.x, a2.y)
        };
        let c = query::contact(&link_pose, link.as_ref(), pose, shape.as_ref(), prediction)
            .ok()
            .flatten()?;
        Some(Proximity {
            distance: c.dist,
            on_link: v3(c.point1),
            on_obstacle: v3(c.point2),
            normal: -v3(c.normal1),
        })
    }

    fn bounds(&self, k: usize) -> (Vector3<f64>, Vector3<f64>) {
        let (pose, shape, _) = &self.shapes[k];
        let aabb = shape.compute_aabb(pose);
        (
            Vector3::new(aabb.mins.x, aabb.mins.y, f64::NEG_INFINITY),
            Vector3::new(aabb.maxs.x, aabb.maxs.y, f64::INFINITY),
        )
    }
}
