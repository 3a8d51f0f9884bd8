//! Spatial obstacles on parry3d, in the base frame: shapes from the scene descriptions;
//! the queries are [`super::backend`]'s.

use nalgebra::Vector3;
use parry3d_f64::math::{Pose, Rot3, Vector};
use parry3d_f64::shape::SharedShape;

use super::CollisionError;
use super::backend::parry_obstacles;
use super::shape::{Obstacle, SpatialShape};

fn to_parry(p: &Vector3<f64>) -> Vector {
    Vector::new(p.x, p.y, p.z)
}

fn from_parry(p: Vector) -> Vector3<f64> {
    Vector3::new(p.x, p.y, p.z)
}

fn bounds_of(lo: Vector3<f64>, hi: Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    (lo, hi)
}

fn degenerate<S>(k: usize, o: &Obstacle<S>) -> CollisionError {
    CollisionError::Degenerate {
        obstacle: k,
        name: o.name().to_string(),
    }
}

parry_obstacles!(parry3d_f64);

impl Obstacles {
    pub(super) fn new(obstacles: &[Obstacle<SpatialShape>]) -> Result<Self, CollisionError> {
        let shapes = obstacles
            .iter()
            .enumerate()
            .map(|(k, o)| {
                let t = o.pose().translation.vector;
                let q = o.pose().rotation.into_inner().coords;
                let pose = Pose::from_parts(to_parry(&t), Rot3::from_xyzw(q.x, q.y, q.z, q.w));
                let shape = match o.shape() {
                    SpatialShape::Sphere { radius } => SharedShape::ball(*radius),
                    SpatialShape::Box {
                        half_extents: [x, y, z],
                    } => SharedShape::cuboid(*x, *y, *z),
                    SpatialShape::Capsule {
                        half_length,
                        radius,
                    } => SharedShape::capsule_z(*half_length, *radius),
                    SpatialShape::Cylinder {
                        radius,
                        half_length,
                    } => SharedShape::cylinder(*half_length, *radius),
                    SpatialShape::ConvexHull { points } => SharedShape::convex_hull(
                        &points
                            .iter()
                            .map(|p| to_parry(&p.coords))
                            .collect::<Vec<_>>(),
                    )
                    .ok_or_else(|| degenerate(k, o))?,
                };
                // parry's cylinder runs along y; the scene's along z.
                let pose = match o.shape() {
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
        Ok(Self::from_shapes(shapes))
    }
}
