//! The sets' boundaries in space as triangle surfaces (base frame, m), marched from the
//! finest level's nodes and crossings by the same tetrahedra that measure the sets
//! (`march::Field::surface`): what a 3D view draws and a glTF export writes. A surface
//! is closed where its set stays inside the lattice, its triangles counter-clockwise
//! seen from outside the set.

use nalgebra::Vector3;

use super::Set;

/// The boundary of one set, marched from every `stride`-th node of the finest level.
#[derive(Debug, Clone, PartialEq)]
pub struct Surface {
    pub set: Set,
    /// 1: the finest level's lattice; 2 and 4: the coarser views of it that the error
    /// estimate measures.
    pub stride: usize,
    /// Triangles, vertices in the base frame (m), normals out of the set.
    pub triangles: Vec<[Vector3<f64>; 3]>,
    /// For each triangle's vertex, the lattice node (an index into
    /// [`Evaluation::cells`](super::Evaluation::cells)) at the set's end of the edge
    /// the vertex lies on: where a measure drawn on the surface is read.
    pub nodes: Vec<[usize; 3]>,
}

impl Surface {
    /// The volume the surface encloses (m^3, divergence theorem). For a closed surface
    /// it is the marched measure of its set: the figure before the obstacles' hidden
    /// parts and the other corrections the figures add (docs/figures-of-merit.md),
    /// which lie within the figure's error estimate.
    pub fn enclosed_volume(&self) -> f64 {
        // About the first vertex, so that the terms stay small far from the origin.
        let Some(o) = self.triangles.first().map(|t| t[0]) else {
            return 0.0;
        };
        self.triangles
            .iter()
            .map(|t| (t[0] - o).dot(&(t[1] - o).cross(&(t[2] - o))) / 6.0)
            .sum()
    }

    /// The surface's area (m^2).
    pub fn area(&self) -> f64 {
        self.triangles
            .iter()
            .map(|t| 0.5 * (t[1] - t[0]).cross(&(t[2] - t[0])).norm())
            .sum()
    }
}

/// Whether a set's boundary is drawn: every set but the shadows (unbounded but for the
/// reach) and the obstacles' part of W0 (the obstacles are drawn themselves).
pub(super) fn drawn(set: Set) -> bool {
    !matches!(set, Set::Shadow(_) | Set::Occupied)
}
