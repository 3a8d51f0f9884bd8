//! Meshes as parry shapes (spatial only), one mode each ([`MeshMode`]): built once per
//! scene or robot, with their bounding-volume hierarchies, never per query. Also the
//! measured error of an approximation: how far its surface strays from the exact mesh.
//!
//! Frames and units: the mesh's own frame, m.

use parry3d_f64::math::{Pose, Vector};
use parry3d_f64::shape::{SharedShape, TriMeshFlags};

use crate::model::{Mesh, MeshMode};

/// A mesh's collision shape and what its queries must know.
pub(super) struct MeshShape {
    pub shape: SharedShape,
    /// The exact, closed triangle mesh: parry treats it as a surface, so a shape wholly
    /// inside it is found by a containment test.
    pub solid_surface: bool,
    /// One convex shape (its ray meets it in one stretch).
    pub convex: bool,
}

/// Why a mesh cannot be used as asked.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum MeshShapeError {
    #[error("mesh `{mesh}` is flat: it has no convex hull; use `mode: exact` (a surface)")]
    Flat { mesh: String },
    #[error("mesh `{mesh}`: the triangle mesh cannot be built: {why}")]
    TriMesh { mesh: String, why: String },
}

fn to_parry(p: &nalgebra::Point3<f64>) -> Vector {
    Vector::new(p.x, p.y, p.z)
}

fn trimesh(mesh: &Mesh, triangles: &[usize], closed: bool) -> Result<SharedShape, MeshShapeError> {
    let vertices: Vec<Vector> = mesh.vertices().iter().map(to_parry).collect();
    let indices: Vec<[u32; 3]> = triangles.iter().map(|&t| mesh.triangles()[t]).collect();
    let flags = if closed {
        TriMeshFlags::ORIENTED
    } else {
        TriMeshFlags::empty()
    };
    SharedShape::trimesh_with_flags(vertices, indices, flags).map_err(|e| MeshShapeError::TriMesh {
        mesh: mesh.name().to_string(),
        why: e.to_string(),
    })
}

fn hull(mesh: &Mesh, points: &[nalgebra::Point3<f64>]) -> Result<SharedShape, MeshShapeError> {
    let pts: Vec<Vector> = points.iter().map(to_parry).collect();
    SharedShape::convex_hull(&pts).ok_or_else(|| MeshShapeError::Flat {
        mesh: mesh.name().to_string(),
    })
}

/// `mesh` as a parry shape in the mode asked.
pub(super) fn shape(mesh: &Mesh, mode: MeshMode) -> Result<MeshShape, MeshShapeError> {
    let all: Vec<usize> = (0..mesh.triangles().len()).collect();
    Ok(match mode {
        MeshMode::Hull => MeshShape {
            shape: hull(mesh, mesh.vertices())?,
            solid_surface: false,
            convex: true,
        },
        // An open piece is a surface, which parry cannot nest in a compound of hulls:
        // a mesh with one is used as its triangles.
        MeshMode::Parts if !mesh.is_closed() => MeshShape {
            shape: trimesh(mesh, &all, false)?,
            solid_surface: false,
            convex: false,
        },
        MeshMode::Parts => {
            let mut parts = Vec::with_capacity(mesh.pieces().len());
            for k in 0..mesh.pieces().len() {
                parts.push((Pose::IDENTITY, hull(mesh, &mesh.piece_vertices(k))?));
            }
            if parts.len() == 1 {
                MeshShape {
                    shape: parts.pop().expect("one part").1,
                    solid_surface: false,
                    convex: true,
                }
            } else {
                MeshShape {
                    shape: SharedShape::compound(parts),
                    solid_surface: false,
                    convex: false,
                }
            }
        }
        MeshMode::Decomposition => {
            let vertices: Vec<Vector> = mesh.vertices().iter().map(to_parry).collect();
            MeshShape {
                shape: SharedShape::convex_decomposition(&vertices, mesh.triangles()),
                solid_surface: false,
                convex: false,
            }
        }
        MeshMode::Exact => MeshShape {
            shape: trimesh(mesh, &all, mesh.is_closed())?,
            solid_surface: mesh.is_closed(),
            convex: false,
        },
    })
}

/// How far the surface of `mesh` used as `mode` strays from the exact mesh: the largest
/// distance from a point of the approximation's convex pieces (their vertices, edge
/// midpoints and face centroids) to the mesh's triangles, m; 0 for the exact mode.
pub fn approximation_gap(mesh: &Mesh, mode: MeshMode) -> Result<f64, MeshShapeError> {
    Ok(gap_of(mesh, &shape(mesh, mode)?))
}

/// [`approximation_gap`] of a shape already built.
pub(super) fn gap_of(mesh: &Mesh, approx: &MeshShape) -> f64 {
    if approx.solid_surface || approx.shape.as_trimesh().is_some() {
        return 0.0;
    }
    let all: Vec<usize> = (0..mesh.triangles().len()).collect();
    let Ok(exact) = trimesh(mesh, &all, false) else {
        return f64::NAN;
    };
    let mut gap = 0.0_f64;
    let mut measure = |p: Vector| {
        gap = gap.max(exact.distance_to_local_point(p, false));
    };
    let mut visit = |s: &dyn parry3d_f64::shape::Shape, pose: &Pose| {
        let Some(convex) = s.as_convex_polyhedron() else {
            return;
        };
        let (vs, ts) = convex.to_trimesh();
        for t in ts {
            let [a, b, c] = t.map(|i| pose * vs[i as usize]);
            for p in [
                a,
                b,
                c,
                (a + b) / 2.0,
                (b + c) / 2.0,
                (c + a) / 2.0,
                (a + b + c) / 3.0,
            ] {
                measure(p);
            }
        }
    };
    match approx.shape.as_compound() {
        Some(c) => {
            for (pose, part) in c.shapes() {
                visit(part.as_ref(), pose);
            }
        }
        None => visit(approx.shape.as_ref(), &Pose::IDENTITY),
    }
    gap
}
