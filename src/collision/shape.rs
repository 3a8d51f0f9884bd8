//! Obstacle shapes and obstacles, built in memory and validated once: a shape that
//! exists has positive sizes, a convex polygon with area, a hull with volume; an obstacle
//! that exists has a name, a finite pose and a margin of at least 0.
//!
//! Frames and units: each shape is given in its own frame, metres, centred on its origin
//! (a box's `size` is its side lengths; a planar capsule runs along x, a spatial capsule
//! and cylinder along z). An obstacle's `pose` places that frame in the base frame; a
//! planar obstacle's pose is a rotation about z and a translation in the xy-plane.
//!
//! ```
//! use redarm::collision::{Obstacle, PlanarShape, planar_pose};
//!
//! let wall = Obstacle::new("wall", PlanarShape::rectangle([0.2, 3.0])?, planar_pose(1.5, 0.0, 0.0))?
//!     .with_margin(0.01)?;
//! assert_eq!(wall.name(), "wall");
//! assert!(PlanarShape::circle(-1.0).is_err());
//! # Ok::<(), redarm::collision::CollisionError>(())
//! ```

use nalgebra::{Isometry3, Point2, Translation3, UnitQuaternion, Vector3};

use super::CollisionError;
use crate::model::range::{self, RangeError};
pub use crate::model::shape::{ShapeError, SpatialShape};

/// A planar shape in its own frame (xy-plane).
#[derive(Debug, Clone, PartialEq)]
pub enum PlanarShape {
    /// A disc centred on the origin.
    Circle { radius: f64 },
    /// A rectangle centred on the origin.
    Box { half_extents: [f64; 2] },
    /// Counter-clockwise vertices of a convex polygon with positive area.
    Polygon { points: Vec<Point2<f64>> },
    /// A segment along x centred on the origin, thickened by `radius`.
    Capsule { half_length: f64, radius: f64 },
}

impl PlanarShape {
    /// A disc of `radius` (m).
    pub fn circle(radius: f64) -> Result<Self, ShapeError> {
        Ok(Self::Circle {
            radius: range::length(radius, "circle radius")?,
        })
    }

    /// A rectangle of side lengths `size` along x and y (m).
    pub fn rectangle(size: [f64; 2]) -> Result<Self, ShapeError> {
        Ok(Self::Box {
            half_extents: [
                range::length(size[0], "box size x")? / 2.0,
                range::length(size[1], "box size y")? / 2.0,
            ],
        })
    }

    /// A segment of `length` along x thickened by `radius` (m).
    pub fn capsule(length: f64, radius: f64) -> Result<Self, ShapeError> {
        Ok(Self::Capsule {
            half_length: range::length(length, "capsule length")? / 2.0,
            radius: range::length(radius, "capsule radius")?,
        })
    }

    /// The convex polygon through `points` in order (either sense; stored
    /// counter-clockwise). Refuses fewer than three points, repeated or collinear-only
    /// points (no area) and non-convex or self-crossing outlines.
    pub fn polygon(points: &[[f64; 2]]) -> Result<Self, ShapeError> {
        for p in points {
            range::point(p, "a point coordinate")?;
        }
        Ok(Self::Polygon {
            points: convex_polygon(points)?,
        })
    }
}

/// A pose in the base plane: a translation (m) and a rotation about z (rad).
pub fn planar_pose(x: f64, y: f64, angle: f64) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(x, y, 0.0),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), angle),
    )
}

/// A named obstacle: a shape placed in the base frame, with a clearance margin (m): a
/// configuration is collision-free when every link's distance to it exceeds the margin.
#[derive(Debug, Clone, PartialEq)]
pub struct Obstacle<S> {
    name: String,
    shape: S,
    pose: Isometry3<f64>,
    margin: f64,
}

impl<S> Obstacle<S> {
    /// `shape` placed by `pose` (its frame in the base frame), margin 0.
    pub fn new(name: &str, shape: S, pose: Isometry3<f64>) -> Result<Self, CollisionError> {
        if name.trim().is_empty() {
            return Err(CollisionError::EmptyName);
        }
        range::point(
            pose.translation.vector.as_slice(),
            "the obstacle's position",
        )
        .map_err(CollisionError::Range)?;
        if pose.rotation.coords.iter().any(|v| !v.is_finite()) {
            return Err(CollisionError::Range(RangeError {
                what: "the obstacle's rotation".into(),
                value: f64::NAN,
                expected: "a finite rotation".into(),
            }));
        }
        Ok(Self {
            name: name.to_string(),
            shape,
            pose,
            margin: 0.0,
        })
    }

    /// The same obstacle with a clearance margin (m, at least 0).
    pub fn with_margin(mut self, margin: f64) -> Result<Self, CollisionError> {
        self.margin = range::thickness(margin, "margin").map_err(CollisionError::Range)?;
        Ok(self)
    }

    pub fn name(&self) -> &str {
        &self.name
    }
    pub fn shape(&self) -> &S {
        &self.shape
    }
    /// The shape's frame in the base frame.
    pub fn pose(&self) -> &Isometry3<f64> {
        &self.pose
    }
    /// Clearance margin, m.
    pub fn margin(&self) -> f64 {
        self.margin
    }
}

/// The obstacles of a scene: planar (for planar arms) or spatial.
#[derive(Debug, Clone, PartialEq)]
pub enum Obstacles {
    Planar(Vec<Obstacle<PlanarShape>>),
    Spatial(Vec<Obstacle<SpatialShape>>),
}

impl Obstacles {
    pub fn len(&self) -> usize {
        match self {
            Obstacles::Planar(o) => o.len(),
            Obstacles::Spatial(o) => o.len(),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Name and margin of every obstacle, in order.
    pub fn names_and_margins(&self) -> Vec<(&str, f64)> {
        match self {
            Obstacles::Planar(o) => o.iter().map(|o| (o.name(), o.margin())).collect(),
            Obstacles::Spatial(o) => o.iter().map(|o| (o.name(), o.margin())).collect(),
        }
    }
}

/// The vertices of a convex polygon, counter-clockwise.
fn convex_polygon(points: &[[f64; 2]]) -> Result<Vec<Point2<f64>>, ShapeError> {
    let degenerate = |why: String| ShapeError::DegeneratePolygon { why };
    if points.len() < 3 {
        return Err(degenerate(format!("{} vertices", points.len())));
    }
    let pts: Vec<Point2<f64>> = points.iter().map(|p| Point2::new(p[0], p[1])).collect();
    let n = pts.len();
    let area2: f64 = (0..n)
        .map(|i| {
            let (a, b) = (pts[i], pts[(i + 1) % n]);
            a.x * b.y - a.y * b.x
        })
        .sum();
    let scale = pts
        .iter()
        .map(|p| p.coords.amax())
        .fold(0.0_f64, f64::max)
        .max(1e-300);
    if area2.abs() <= 1e-12 * scale * scale {
        return Err(degenerate("its area is zero".into()));
    }
    let sense = area2.signum();
    for i in 0..n {
        let (a, b, c) = (pts[i], pts[(i + 1) % n], pts[(i + 2) % n]);
        if (b - a).norm() <= 1e-12 * scale {
            return Err(degenerate(format!(
                "vertex {} repeats vertex {}",
                (i + 1) % n,
                i
            )));
        }
        let turn = (b - a).perp(&(c - b));
        if turn * sense < -1e-12 * scale * scale {
            return Err(ShapeError::NotConvex {
                vertex: (i + 1) % n,
                x: b.x,
                y: b.y,
            });
        }
    }
    // The turning angles of a convex outline sum to one full turn; more means it winds
    // around twice (a star).
    let winding: f64 = (0..n)
        .map(|i| {
            let (a, b, c) = (pts[i], pts[(i + 1) % n], pts[(i + 2) % n]);
            let (u, v) = (b - a, c - b);
            u.perp(&v).atan2(u.dot(&v))
        })
        .sum();
    if (winding.abs() - std::f64::consts::TAU).abs() > 1e-6 {
        return Err(degenerate("the outline crosses itself".into()));
    }
    let mut pts = pts;
    if sense < 0.0 {
        pts.reverse();
    }
    Ok(pts)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn polygons_are_checked_and_made_counter_clockwise() {
        let cw = [[0.0, 0.0], [0.0, 1.0], [1.0, 1.0], [1.0, 0.0]];
        let p = convex_polygon(&cw).unwrap();
        assert_eq!(p[0], Point2::new(1.0, 0.0));
        assert!(convex_polygon(&[[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]]).is_err());
        assert!(convex_polygon(&[[0.0, 0.0], [1.0, 0.0]]).is_err());
        let dented = [[0.0, 0.0], [2.0, 0.0], [1.0, 0.5], [2.0, 2.0], [0.0, 2.0]];
        assert!(matches!(
            convex_polygon(&dented),
            Err(ShapeError::NotConvex { vertex: 2, .. })
        ));
        let star = [
            [0.0, 1.0],
            [0.59, -0.81],
            [-0.95, 0.31],
            [0.95, 0.31],
            [-0.59, -0.81],
        ];
        assert!(convex_polygon(&star).is_err());
    }

    #[test]
    fn obstacles_need_a_name_and_a_margin_of_at_least_zero() {
        let s = SpatialShape::sphere(0.1).unwrap();
        assert_eq!(
            Obstacle::new(" ", s.clone(), Isometry3::identity()),
            Err(CollisionError::EmptyName)
        );
        let o = Obstacle::new("ball", s, Isometry3::identity()).unwrap();
        assert!(o.clone().with_margin(-0.1).is_err());
        assert_eq!(o.with_margin(0.05).unwrap().margin(), 0.05);
    }
}
