//! Triangle meshes of what collides, for drawing and export: each obstacle and each of
//! the arm's links at a configuration, in the base frame (m). Primitives are
//! tessellated by parry (spheres and round ends in `SEGMENTS` steps about their axis), a
//! convex hull is its hull's triangles, a mesh is drawn as its own triangles (whatever
//! `MeshMode` the collision queries use). Planar scenes are drawn in the base frame's
//! xy-plane as prisms `PLANAR_THICKNESS` deep.

use nalgebra::{Isometry3, Matrix3, Point3, Vector3};
use parry3d_f64::shape::{Ball, Capsule, Cuboid, Cylinder};

use super::Scene;
use super::shape::{Obstacles, PlanarShape, SpatialShape};
use crate::kinematics::Data;
use crate::model::{LinkGeometry, Robot};

/// Steps about a round shape's axis (and half as many from pole to pole).
pub const SEGMENTS: u32 = 24;
/// Depth (m) of the prisms that draw planar obstacles and links.
pub const PLANAR_THICKNESS: f64 = 0.02;
/// Radius (m) a link of radius 0 (a line) is drawn with.
pub const LINE_RADIUS: f64 = 0.005;

/// A named triangle mesh in the base frame (m), triangles counter-clockwise seen from
/// outside.
#[derive(Debug, Clone, PartialEq)]
pub struct Tessellation {
    pub name: String,
    pub vertices: Vec<Point3<f64>>,
    pub triangles: Vec<[u32; 3]>,
}

impl Tessellation {
    fn empty(name: &str) -> Self {
        Self {
            name: name.to_string(),
            vertices: Vec::new(),
            triangles: Vec::new(),
        }
    }

    /// Append `vertices` (in a frame at `pose`) and their triangles.
    fn push(&mut self, pose: &Isometry3<f64>, vertices: &[Point3<f64>], triangles: &[[u32; 3]]) {
        let first = self.vertices.len() as u32;
        self.vertices.extend(vertices.iter().map(|p| pose * p));
        self.triangles
            .extend(triangles.iter().map(|t| t.map(|i| i + first)));
    }

    /// Append a spatial shape at `pose`.
    fn push_shape(&mut self, pose: &Isometry3<f64>, shape: &SpatialShape) {
        let p = |v: Vec<parry3d_f64::math::Vector3>| -> Vec<Point3<f64>> {
            v.into_iter().map(|v| Point3::new(v.x, v.y, v.z)).collect()
        };
        match shape {
            SpatialShape::Sphere { radius } => {
                let (v, t) = Ball::new(*radius).to_trimesh(SEGMENTS, SEGMENTS / 2);
                self.push(pose, &p(v), &t);
            }
            SpatialShape::Box { half_extents: h } => {
                let (v, t) =
                    Cuboid::new(parry3d_f64::math::Vector::new(h[0], h[1], h[2])).to_trimesh();
                self.push(pose, &p(v), &t);
            }
            SpatialShape::Capsule {
                half_length,
                radius,
            } => {
                let (v, t) =
                    Capsule::new_z(*half_length, *radius).to_trimesh(SEGMENTS, SEGMENTS / 2);
                self.push(pose, &p(v), &t);
            }
            // parry's cylinder runs along y, the model's along z.
            SpatialShape::Cylinder {
                radius,
                half_length,
            } => {
                let (v, t) = Cylinder::new(*half_length, *radius).to_trimesh(SEGMENTS);
                let turn = Isometry3::rotation(Vector3::x() * std::f64::consts::FRAC_PI_2);
                self.push(&(pose * turn), &p(v), &t);
            }
            SpatialShape::ConvexHull { points } => {
                let pts: Vec<parry3d_f64::math::Vector3> = points
                    .iter()
                    .map(|q| parry3d_f64::math::Vector3::new(q.x, q.y, q.z))
                    .collect();
                if let Ok((v, t)) = parry3d_f64::transformation::try_convex_hull(&pts) {
                    self.push(pose, &p(v), &t);
                }
            }
            SpatialShape::Mesh { mesh, .. } => self.push(pose, mesh.vertices(), mesh.triangles()),
        }
    }

    /// Append a planar shape at `pose` (in the xy-plane) as a prism
    /// `PLANAR_THICKNESS` deep about z = 0.
    fn push_planar(&mut self, pose: &Isometry3<f64>, shape: &PlanarShape) {
        let outline: Vec<[f64; 2]> = match shape {
            PlanarShape::Circle { radius } => circle(*radius, 0.0, 0.0),
            PlanarShape::Box {
                half_extents: [x, y],
            } => {
                vec![[-x, -y], [*x, -y], [*x, *y], [-x, *y]]
            }
            PlanarShape::Capsule {
                half_length,
                radius,
            } => stadium(*half_length, *radius),
            PlanarShape::Polygon { points } => points.iter().map(|p| [p.x, p.y]).collect(),
        };
        let (v, t) = prism(&outline);
        self.push(pose, &v, &t);
    }
}

/// Every obstacle of the scene, named as in the scene file.
pub fn obstacles(scene: &Scene) -> Vec<Tessellation> {
    match scene.description() {
        Obstacles::Spatial(all) => all
            .iter()
            .map(|o| {
                let mut t = Tessellation::empty(o.name());
                t.push_shape(o.pose(), o.shape());
                t
            })
            .collect(),
        Obstacles::Planar(all) => all
            .iter()
            .map(|o| {
                let mut t = Tessellation::empty(o.name());
                t.push_planar(o.pose(), o.shape());
                t
            })
            .collect(),
    }
}

/// A link's mesh in its own frame (m), each vertex tied to one of the link's two ends:
/// placed by a [`Placement`], vertex `v` with end `e` goes to `ends[e] + rotation v`. A
/// rigid body (a URDF's collision parts) has every vertex at end 0 and both ends at its
/// frame's origin; a capsule about a link segment has its round ends about the segment's
/// end points, so that it stays exact when a prismatic joint changes the segment's length.
#[derive(Debug, Clone, PartialEq)]
pub struct LocalLink {
    pub name: String,
    pub vertices: Vec<Point3<f64>>,
    /// Per vertex, 0 or 1: the end it moves with.
    pub ends: Vec<u8>,
    pub triangles: Vec<[u32; 3]>,
}

/// Where a [`LocalLink`] is at one configuration, in the base frame (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Placement {
    pub rotation: Matrix3<f64>,
    pub ends: [Vector3<f64>; 2],
}

impl LocalLink {
    /// This link at `placement`: its triangles in the base frame.
    pub fn placed(&self, placement: &Placement) -> Tessellation {
        Tessellation {
            name: self.name.clone(),
            vertices: self
                .vertices
                .iter()
                .zip(&self.ends)
                .map(|(v, &e)| {
                    Point3::from(placement.ends[e as usize] + placement.rotation * v.coords)
                })
                .collect(),
            triangles: self.triangles.clone(),
        }
    }
}

/// The arm's links in their own frames, one per body ([`Robot::body_names`]; the base
/// first, when it has a shape), in the order [`placements`] places them.
pub fn local_links(robot: &Robot) -> Vec<LocalLink> {
    let names = robot.body_names();
    match &robot.geometry {
        LinkGeometry::Bodies(bodies) => bodies
            .iter()
            .enumerate()
            .filter(|(_, b)| !b.parts.is_empty())
            .map(|(b, body)| {
                let mut t = Tessellation::empty(&names[b]);
                for part in &body.parts {
                    t.push_shape(&part.origin, &part.shape);
                }
                LocalLink {
                    name: t.name,
                    ends: vec![0; t.vertices.len()],
                    vertices: t.vertices,
                    triangles: t.triangles,
                }
            })
            .collect(),
        LinkGeometry::Capsules => robot
            .chain
            .joints()
            .iter()
            .enumerate()
            .map(|(i, joint)| {
                let radius = if joint.radius > 0.0 {
                    joint.radius
                } else {
                    LINE_RADIUS
                };
                // A capsule of half length 1 about z: its caps' vertices are at |z| >= 1,
                // each moved to its end's centre.
                let (v, triangles) = Capsule::new_z(1.0, radius).to_trimesh(SEGMENTS, SEGMENTS / 2);
                let (vertices, ends) = v
                    .into_iter()
                    .map(|v| {
                        let top = v.z > 0.0;
                        let z = if top { v.z - 1.0 } else { v.z + 1.0 };
                        (Point3::new(v.x, v.y, z), u8::from(top))
                    })
                    .unzip();
                LocalLink {
                    name: names[i + 1].clone(),
                    vertices,
                    ends,
                    triangles,
                }
            })
            .collect(),
    }
}

/// Where each of [`local_links`] is at the configuration whose kinematics are in `data`
/// (after [`Data::forward`]).
pub fn placements(robot: &Robot, data: &Data) -> Vec<Placement> {
    match &robot.geometry {
        LinkGeometry::Bodies(bodies) => bodies
            .iter()
            .enumerate()
            .filter(|(_, b)| !b.parts.is_empty())
            .map(|(b, _)| {
                if b == 0 {
                    Placement {
                        rotation: Matrix3::identity(),
                        ends: [Vector3::zeros(); 2],
                    }
                } else {
                    let f = &data.frames[b - 1];
                    let a = &robot.chain.aligned()[b - 1].align;
                    Placement {
                        rotation: f.rot * a.transpose(),
                        ends: [f.pos; 2],
                    }
                }
            })
            .collect(),
        LinkGeometry::Capsules => data
            .segments()
            .map(|(a, b)| Placement {
                rotation: *segment_pose(a, b).rotation.to_rotation_matrix().matrix(),
                ends: [*a, *b],
            })
            .collect(),
    }
}

/// The arm's links at the configuration whose kinematics are in `data` (after
/// [`Data::forward`]), one per body ([`Robot::body_names`]; the base first, when it has a
/// shape): a URDF's collision bodies, or the capsule about each link segment.
pub fn links(robot: &Robot, data: &Data) -> Vec<Tessellation> {
    local_links(robot)
        .iter()
        .zip(placements(robot, data))
        .map(|(l, p)| l.placed(&p))
        .collect()
}

/// The pose whose z axis runs from `a` to `b`, at their middle.
fn segment_pose(a: &Vector3<f64>, b: &Vector3<f64>) -> Isometry3<f64> {
    let d = b - a;
    let rot = nalgebra::UnitQuaternion::rotation_between(&Vector3::z(), &d).unwrap_or_else(|| {
        if d.z < 0.0 {
            nalgebra::UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
        } else {
            nalgebra::UnitQuaternion::identity()
        }
    });
    Isometry3::from_parts(nalgebra::Translation3::from(0.5 * (a + b)), rot)
}

/// A circle of `r` about (cx, cy), counter-clockwise.
fn circle(r: f64, cx: f64, cy: f64) -> Vec<[f64; 2]> {
    (0..SEGMENTS)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / SEGMENTS as f64;
            [cx + r * a.cos(), cy + r * a.sin()]
        })
        .collect()
}

/// The outline of a segment along x of half length `h` thickened by `r`.
fn stadium(h: f64, r: f64) -> Vec<[f64; 2]> {
    let half = SEGMENTS / 2;
    let arc = |cx: f64, from: f64| {
        (0..=half).map(move |k| {
            let a = from + std::f64::consts::PI * k as f64 / half as f64;
            [cx + r * a.cos(), r * a.sin()]
        })
    };
    arc(h, -std::f64::consts::FRAC_PI_2)
        .chain(arc(-h, std::f64::consts::FRAC_PI_2))
        .collect()
}

/// A prism over a convex counter-clockwise outline, `PLANAR_THICKNESS` deep about z = 0.
fn prism(outline: &[[f64; 2]]) -> (Vec<Point3<f64>>, Vec<[u32; 3]>) {
    let n = outline.len() as u32;
    let z = 0.5 * PLANAR_THICKNESS;
    let mut v: Vec<Point3<f64>> = outline
        .iter()
        .map(|p| Point3::new(p[0], p[1], -z))
        .collect();
    v.extend(outline.iter().map(|p| Point3::new(p[0], p[1], z)));
    let mut t = Vec::new();
    for k in 1..n - 1 {
        t.push([0, k + 1, k]);
        t.push([n, n + k, n + k + 1]);
    }
    for k in 0..n {
        let j = (k + 1) % n;
        t.push([k, j, n + j]);
        t.push([k, n + j, n + k]);
    }
    (v, t)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn volume(t: &Tessellation) -> f64 {
        t.triangles
            .iter()
            .map(|tri| {
                let [a, b, c] = tri.map(|i| t.vertices[i as usize].coords);
                a.dot(&b.cross(&c)) / 6.0
            })
            .sum()
    }

    /// Each primitive's tessellation is closed and outward (its enclosed volume is
    /// positive) and close to the shape's volume, wherever it is placed.
    #[test]
    fn primitives_enclose_their_volumes() {
        let pose = Isometry3::new(Vector3::new(0.3, -0.2, 1.1), Vector3::new(0.4, -0.7, 0.2));
        let pi = std::f64::consts::PI;
        let cases = [
            (
                SpatialShape::sphere(0.2).unwrap(),
                4.0 / 3.0 * pi * 0.008,
                0.03,
            ),
            (SpatialShape::cuboid([0.1, 0.2, 0.3]).unwrap(), 0.006, 1e-12),
            (
                SpatialShape::Cylinder {
                    radius: 0.1,
                    half_length: 0.25,
                },
                pi * 0.01 * 0.5,
                0.02,
            ),
            (
                SpatialShape::Capsule {
                    half_length: 0.25,
                    radius: 0.1,
                },
                pi * 0.01 * 0.5 + 4.0 / 3.0 * pi * 0.001,
                0.03,
            ),
        ];
        for (shape, exact, rel) in cases {
            let mut t = Tessellation::empty("s");
            t.push_shape(&pose, &shape);
            let v = volume(&t);
            assert!(
                v > 0.0 && (v - exact).abs() <= rel * exact,
                "{shape:?}: {v} vs {exact}"
            );
        }
        let (v, t) = prism(&stadium(0.3, 0.1));
        let mut s = Tessellation::empty("p");
        s.push(&Isometry3::identity(), &v, &t);
        let exact = (0.6 * 0.2 + pi * 0.01) * PLANAR_THICKNESS;
        assert!((volume(&s) - exact).abs() < 0.02 * exact, "{}", volume(&s));
    }

    /// A capsule link placed from its local mesh is the capsule about its segment,
    /// vertex for vertex, at any configuration, also when a prismatic joint stretches it.
    #[test]
    fn local_links_placed_are_the_capsules_about_the_segments() {
        use crate::model::RobotBuilder;
        let robot = RobotBuilder::spatial("rp")
            .revolute("a", Isometry3::identity(), Vector3::z())
            .prismatic(
                "b",
                Isometry3::new(Vector3::new(0.0, 0.0, 0.4), Vector3::new(0.3, 0.0, 0.0)),
                Vector3::x(),
            )
            .revolute(
                "c",
                Isometry3::translation(0.2, 0.0, 0.1),
                Vector3::new(0.0, 1.0, 1.0).normalize(),
            )
            .radius(0, 0.05)
            .radius(2, 0.03)
            .tool(Isometry3::translation(0.0, 0.25, 0.0))
            .build()
            .unwrap();
        let local = local_links(&robot);
        let mut data = Data::new(&robot.chain);
        for q in [[0.0, 0.0, 0.0], [0.7, 0.35, -1.2], [-2.0, -0.1, 3.0]] {
            data.forward(&robot.chain, &q);
            let placed = links(&robot, &data);
            assert_eq!(placed.len(), local.len());
            for (i, ((a, b), t)) in data.segments().zip(&placed).enumerate() {
                let r = robot.chain.joints()[i].radius;
                let mut direct = Tessellation::empty(&t.name);
                direct.push_shape(
                    &segment_pose(a, b),
                    &SpatialShape::Capsule {
                        half_length: 0.5 * (b - a).norm(),
                        radius: if r > 0.0 { r } else { LINE_RADIUS },
                    },
                );
                assert_eq!(direct.triangles, t.triangles);
                for (u, v) in direct.vertices.iter().zip(&t.vertices) {
                    assert!((u - v).norm() < 1e-14, "{q:?} link {i}: {u} vs {v}");
                }
            }
        }
    }

    #[test]
    fn a_segment_pose_runs_its_z_axis_along_the_segment() {
        for (a, b) in [
            (Vector3::new(0.1, 0.2, 0.3), Vector3::new(0.5, -0.1, 0.9)),
            (Vector3::new(0.0, 0.0, 1.0), Vector3::new(0.0, 0.0, 0.0)),
        ] {
            let p = segment_pose(&a, &b);
            let h = 0.5 * (b - a).norm();
            assert!((p * Point3::new(0.0, 0.0, h) - Point3::from(b)).norm() < 1e-14);
            assert!((p * Point3::new(0.0, 0.0, -h) - Point3::from(a)).norm() < 1e-14);
        }
    }
}
