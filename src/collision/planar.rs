//! Planar obstacles on parry2d: shapes in the base xy-plane (z is ignored); the queries
//! are [`super::backend`]'s.

use nalgebra::Vector3;
use parry2d_f64::math::{Pose, Vector};
use parry2d_f64::shape::SharedShape;

use super::CollisionError;
use super::backend::parry_obstacles;
use super::shape::{Obstacle, PlanarShape};

fn to_parry(p: &Vector3<f64>) -> Vector {
    Vector::new(p.x, p.y)
}

fn from_parry(p: Vector) -> Vector3<f64> {
    Vector3::new(p.x, p.y, 0.0)
}

/// Planar bounds extend without limit along z.
fn bounds_of(lo: Vector3<f64>, hi: Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    (
        Vector3::new(lo.x, lo.y, f64::NEG_INFINITY),
        Vector3::new(hi.x, hi.y, f64::INFINITY),
    )
}

fn pose_of(o: &Obstacle<PlanarShape>) -> Pose {
    let t = o.pose().translation.vector;
    Pose::new(Vector::new(t.x, t.y), o.pose().rotation.euler_angles().2)
}

fn degenerate<S>(k: usize, o: &Obstacle<S>) -> CollisionError {
    CollisionError::Degenerate {
        obstacle: k,
        name: o.name().to_string(),
    }
}

parry_obstacles!(parry2d_f64);

impl Obstacles {
    pub(super) fn new(obstacles: &[Obstacle<PlanarShape>]) -> Result<Self, CollisionError> {
        let shapes = obstacles
            .iter()
            .enumerate()
            .map(|(k, o)| {
                let shape = match o.shape() {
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
                    .ok_or_else(|| degenerate(k, o))?,
                };
                Ok((pose_of(o), shape))
            })
            .collect::<Result<_, CollisionError>>()?;
        Ok(Self::from_shapes(shapes))
    }
}

/// Each obstacle's outline (circles and capsule ends as 48-gons), base-frame xy.
pub(super) fn outlines(obstacles: &[Obstacle<PlanarShape>]) -> Vec<Vec<[f64; 2]>> {
    {
        const N: usize = 48;
        let arc = |c: Vector, r: f64, from: f64, to: f64, out: &mut Vec<Vector>| {
            for i in 0..=N / 2 {
                let t = from + (to - from) * i as f64 / (N / 2) as f64;
                out.push(c + Vector::new(r * t.cos(), r * t.sin()));
            }
        };
        obstacles
            .iter()
            .map(|o| {
                let (pose, shape) = (pose_of(o), o.shape());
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
