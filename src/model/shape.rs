//! Spatial shapes in their own frame, built in memory and validated once: a shape that
//! exists has positive sizes, a hull has volume, a mesh has passed [`Mesh::new`]. The
//! same shapes describe obstacles ([`crate::collision`]) and the parts of a link's
//! collision geometry ([`super::geometry`]).
//!
//! Frames and units: metres, each shape centred on its own origin (a box's `size` is its
//! side lengths; a capsule and a cylinder run along z; a mesh is in its file's frame,
//! already scaled to metres).

use std::sync::Arc;

use nalgebra::Point3;

use super::mesh::{Mesh, MeshMode};
use super::range::{self, RangeError};

/// A shape that cannot be built: a size out of range, or a polygon or hull without area
/// or volume.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ShapeError {
    #[error(transparent)]
    Range(#[from] RangeError),
    #[error(
        "degenerate polygon: {why}; expected at least three vertices of a convex polygon in order"
    )]
    DegeneratePolygon { why: String },
    #[error(
        "polygon is not convex at vertex {vertex} ({x}, {y}): list the vertices of a convex polygon in order"
    )]
    NotConvex { vertex: usize, x: f64, y: f64 },
    #[error("degenerate convex hull: {why}; expected at least four points not all in one plane")]
    DegenerateHull { why: String },
}

/// A spatial shape in its own frame.
#[derive(Debug, Clone, PartialEq)]
pub enum SpatialShape {
    /// A ball centred on the origin.
    Sphere { radius: f64 },
    /// A box centred on the origin.
    Box { half_extents: [f64; 3] },
    /// A cylinder along z centred on the origin.
    Cylinder { radius: f64, half_length: f64 },
    /// A segment along z centred on the origin, thickened by `radius`.
    Capsule { half_length: f64, radius: f64 },
    /// The convex hull of these points (at least four, not all in one plane).
    ConvexHull { points: Vec<Point3<f64>> },
    /// A triangle mesh, used as `mode` says (its convex hull, the hulls of its pieces, a
    /// convex decomposition, or the triangles themselves).
    Mesh { mesh: Arc<Mesh>, mode: MeshMode },
}

impl SpatialShape {
    /// A ball of `radius` (m).
    pub fn sphere(radius: f64) -> Result<Self, ShapeError> {
        Ok(Self::Sphere {
            radius: range::length(radius, "sphere radius")?,
        })
    }

    /// A box of side lengths `size` along x, y and z (m).
    pub fn cuboid(size: [f64; 3]) -> Result<Self, ShapeError> {
        Ok(Self::Box {
            half_extents: [
                range::length(size[0], "box size x")? / 2.0,
                range::length(size[1], "box size y")? / 2.0,
                range::length(size[2], "box size z")? / 2.0,
            ],
        })
    }

    /// A cylinder of `radius` and `length` along z (m).
    pub fn cylinder(radius: f64, length: f64) -> Result<Self, ShapeError> {
        Ok(Self::Cylinder {
            radius: range::length(radius, "cylinder radius")?,
            half_length: range::length(length, "cylinder length")? / 2.0,
        })
    }

    /// A segment of `length` along z thickened by `radius` (m).
    pub fn capsule(length: f64, radius: f64) -> Result<Self, ShapeError> {
        Ok(Self::Capsule {
            half_length: range::length(length, "capsule length")? / 2.0,
            radius: range::length(radius, "capsule radius")?,
        })
    }

    /// The convex hull of `points` (m): at least four, not all in one plane.
    pub fn convex_hull(points: &[[f64; 3]]) -> Result<Self, ShapeError> {
        for p in points {
            range::point(p, "a point coordinate")?;
        }
        Ok(Self::ConvexHull {
            points: hull_points(points)?,
        })
    }

    /// A validated mesh used as `mode` says.
    pub fn mesh(mesh: Mesh, mode: MeshMode) -> Self {
        Self::Mesh {
            mesh: Arc::new(mesh),
            mode,
        }
    }
}

/// Points of a convex hull with volume (at least four, not all in a plane).
fn hull_points(points: &[[f64; 3]]) -> Result<Vec<Point3<f64>>, ShapeError> {
    let pts: Vec<Point3<f64>> = points
        .iter()
        .map(|p| Point3::new(p[0], p[1], p[2]))
        .collect();
    let degenerate = |why: String| ShapeError::DegenerateHull { why };
    if pts.len() < 4 {
        return Err(degenerate(format!("{} points", pts.len())));
    }
    let scale = pts
        .iter()
        .map(|p| p.coords.amax())
        .fold(0.0_f64, f64::max)
        .max(1e-300);
    let p0 = pts[0];
    let far = |f: &dyn Fn(&Point3<f64>) -> f64| {
        pts.iter()
            .copied()
            .max_by(|a, b| f(a).total_cmp(&f(b)))
            .expect("non-empty")
    };
    let p1 = far(&|p| (p - p0).norm());
    let axis = p1 - p0;
    let p2 = far(&|p| axis.cross(&(p - p0)).norm());
    let normal = axis.cross(&(p2 - p0));
    let p3 = far(&|p| normal.dot(&(p - p0)).abs());
    let volume6 = normal.dot(&(p3 - p0)).abs();
    if volume6 <= 1e-12 * scale.powi(3) {
        return Err(degenerate("the points have no volume".into()));
    }
    Ok(pts)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hulls_need_volume() {
        let flat = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [1.0, 1.0, 0.0],
        ];
        assert!(hull_points(&flat).is_err());
        let tet = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
        ];
        assert_eq!(hull_points(&tet).unwrap().len(), 4);
    }
}
