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

/// A planar set as a workspace map draws it: marching squares' polygons, arcs and all
/// (`march::Field::regions`), from the finest level's nodes.
#[derive(Debug, Clone, PartialEq)]
pub struct Region {
    pub set: Set,
    /// Lower corner nodes (indices into [`Evaluation::cells`](super::Evaluation::cells))
    /// of the lattice's squares wholly inside the set.
    pub full: Vec<usize>,
    /// The polygons cut from the squares the set's boundary crosses (base frame, m,
    /// counter-clockwise).
    pub cut: Vec<Vec<[f64; 2]>>,
}

impl Region {
    /// The area drawn (m^2): the whole squares, `cell` (m) wide, and the polygons.
    pub fn area(&self, cell: f64) -> f64 {
        super::march::drawn_area(self.full.len(), &self.cut, cell)
    }
}

/// Whether a planar set is drawn on a workspace map, and in which order (the first
/// painted first): the shadows, `excluded`, W_free, the reach behind, the singular
/// interior. W0 is their union with the obstacles' part, which the obstacles cover.
pub(super) fn mapped(set: Set) -> Option<u8> {
    match set {
        Set::Shadow(_) => Some(0),
        Set::Excluded => Some(1),
        Set::Free => Some(2),
        Set::Behind(_) => Some(3),
        Set::Singular => Some(4),
        Set::W0 | Set::Occupied | Set::Trap => None,
    }
}

/// Whether a set's boundary is drawn: every set but the shadows (unbounded but for the
/// reach) and the obstacles' part of W0 (the obstacles are drawn themselves).
pub(super) fn drawn(set: Set) -> bool {
    !matches!(set, Set::Shadow(_) | Set::Occupied)
}
