//! Adaptive refinement: what a finer level takes from the coarser one without a search.
//!
//! When a level is refined (n -> 2n - 1 nodes per axis), a new node inside a coarse cell
//! whose corners (4 in the plane, 8 in space) agree on every set a search decides (W0,
//! W_free, trapped, singular, the component count) and on the geometry (inside an
//! obstacle, in each shadow) at the new node itself, takes the corners' verdicts: no
//! boundary runs through that cell at the coarse level's resolution. Its dexterity values
//! are the corners' mean. Only nodes in cells where something changes, or whose own
//! geometry differs from the corners' (an obstacle corner inside the cell), are searched:
//! the refinement follows the boundaries, as a quadtree or octree would, on one lattice.
//!
//! A cell with a corner beside a singular band thinner than a cell (`dip`) is searched
//! too: its corners agree, but the band runs between them.
//!
//! What this assumes is what the error estimate already does not cover: a feature that
//! lies inside one coarse cell without reaching any of its corners.

use nalgebra::Vector3;

use super::edges;
use super::evaluate::Cell;
use super::grid::Grid;
use crate::collision::Scene;

/// The coarse level's nodes, as a finer level reads them.
pub(super) struct Coarse<'a> {
    pub grid: &'a Grid,
    pub cells: &'a [Cell],
    /// `shadow[k][i]` as in [`super::Evaluation::shadow`].
    pub shadow: &'a [Vec<bool>],
    /// Postures found at each coarse node (seeds for the fine nodes near it).
    pub postures: &'a [Vec<Vec<f64>>],
    /// Nodes beside a singular band thinner than a cell (`dip`).
    pub dipped: &'a [bool],
    pub eps: f64,
}

impl Coarse<'_> {
    /// The postures found at the coarse node nearest to x.
    pub fn seeds(&self, x: &Vector3<f64>) -> &[Vec<f64>] {
        let g = self.grid;
        let n = g.resolution;
        let mut c = [0usize; 3];
        for (a, k) in c.iter_mut().enumerate().take(g.dims()) {
            let u = ((x[a] - g.lower[a]) / g.cell - 0.5).round();
            *k = if u.is_finite() {
                u.clamp(0.0, (n - 1) as f64) as usize
            } else {
                0
            };
        }
        &self.postures[g.index(c[0], c[1], c[2])]
    }

    /// The verdicts node x takes from the coarse level, if its cell is uniform.
    pub fn decide(
        &self,
        scene: &Scene,
        base: &Vector3<f64>,
        reach: f64,
        x: &Vector3<f64>,
    ) -> Option<Cell> {
        let (corners, count) = self.grid.cell_corners(x)?;
        let corners = &corners[..count];
        if corners.iter().any(|&k| self.dipped[k]) {
            return None;
        }
        let first = &self.cells[corners[0]];
        let key = |c: &Cell| {
            (
                c.reachable,
                c.free,
                c.occupied,
                c.trapped,
                c.components,
                c.singular(self.eps),
            )
        };
        if corners.iter().any(|&k| key(&self.cells[k]) != key(first)) {
            return None;
        }
        if scene.contains_any(x) != first.occupied {
            return None;
        }
        for k in 0..scene.len() {
            let here = edges::shadow_at(scene, base, reach, k, x);
            if corners.iter().any(|&c| self.shadow[k][c] != here) {
                return None;
            }
        }
        let mean = |f: &dyn Fn(&Cell) -> f64| {
            corners.iter().map(|&k| f(&self.cells[k])).sum::<f64>() / count as f64
        };
        Some(Cell {
            free_fraction: mean(&|c| c.free_fraction as f64) as f32,
            best_sigma_min: mean(&|c| c.best_sigma_min),
            best_manipulability: mean(&|c| c.best_manipulability),
            ..*first
        })
    }
}
