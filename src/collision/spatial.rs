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
        let mut kinds = Vec::new();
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
                    SpatialShape::Mesh { mesh, mode } => {
                        let m =
                            super::mesh::shape(mesh, *mode).map_err(|e| CollisionError::Mesh {
                                obstacle: k,
                                name: o.name().to_string(),
                                why: e.to_string(),
                            })?;
                        kinds.push((k, m.convex, m.solid_surface));
                        m.shape
                    }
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
        let mut o = Self::from_shapes(shapes);
        for (k, convex, solid) in kinds {
            o.convex[k] = convex;
            o.solid_surface[k] = solid;
        }
        Ok(o)
    }

    /// Where obstacle k's surface crosses the plane z = `z` (base frame): segments in
    /// base-frame xy (primitives as their triangulations: 48-gons for round shapes).
    pub(super) fn section(&self, k: usize, z: f64) -> Vec<[[f64; 2]; 2]> {
        let mut out = Vec::new();
        let (pose, shape) = &self.shapes[k];
        section_of(pose, shape, z, &mut out);
        out
    }

    /// Closest approach of a body part (`shape` at `pose`, base frame) to obstacle k when
    /// closer than `prediction`.
    pub(super) fn part_proximity(
        &self,
        k: usize,
        pose: &Pose,
        shape: &dyn parry3d_f64::shape::Shape,
        prediction: f64,
    ) -> Option<super::Proximity> {
        let (opose, oshape) = &self.shapes[k];
        // parry grows bounding boxes by the prediction: never by less than 0.
        let c =
            parry3d_f64::query::contact(pose, shape, opose, oshape.as_ref(), prediction.max(0.0))
                .ok()
                .flatten()
                .filter(|c| c.dist <= prediction);
        let centre = {
            let b = shape.compute_aabb(pose);
            from_parry((b.mins + b.maxs) / 2.0)
        };
        self.proximity(k, &centre, 0.0, c)
    }
}

/// The triangles of a shape (None for one without a triangulation here).
fn triangles_of(shape: &SharedShape) -> Option<(Vec<Vector>, Vec<[u32; 3]>)> {
    if let Some(t) = shape.as_trimesh() {
        return Some((t.vertices().to_vec(), t.indices().to_vec()));
    }
    if let Some(c) = shape.as_convex_polyhedron() {
        return Some(c.to_trimesh());
    }
    if let Some(c) = shape.as_cuboid() {
        return Some(c.to_trimesh());
    }
    if let Some(b) = shape.as_ball() {
        return Some(b.to_trimesh(48, 24));
    }
    if let Some(c) = shape.as_cylinder() {
        return Some(c.to_trimesh(48));
    }
    shape.as_capsule().map(|c| c.to_trimesh(48, 24))
}

fn section_of(pose: &Pose, shape: &SharedShape, z: f64, out: &mut Vec<[[f64; 2]; 2]>) {
    if let Some(c) = shape.as_compound() {
        for (p, part) in c.shapes() {
            section_of(&(pose * *p), part, z, out);
        }
        return;
    }
    let Some((v, t)) = triangles_of(shape) else {
        return;
    };
    let w: Vec<Vector> = v.iter().map(|p| pose * *p).collect();
    for tri in t {
        let p = tri.map(|i| w[i as usize]);
        let mut hits: Vec<[f64; 2]> = Vec::with_capacity(2);
        for e in 0..3 {
            let (a, b) = (p[e], p[(e + 1) % 3]);
            if (a.z - z) * (b.z - z) < 0.0 {
                let s = (z - a.z) / (b.z - a.z);
                hits.push([a.x + s * (b.x - a.x), a.y + s * (b.y - a.y)]);
            }
        }
        if let [a, b] = hits[..] {
            out.push([a, b]);
        }
    }
}
