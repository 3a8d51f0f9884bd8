//! The figures of merit of an evaluation: measures with their error estimates (m^2 for
//! planar arms, m^3 for spatial ones; depths in m), per-obstacle figures, dexterity and
//! self-motion statistics; and whether they meet a tolerance.

use serde::Serialize;

use super::Tolerance;

/// A measure with its error estimate (same units).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Measure {
    pub value: f64,
    pub error: f64,
}

/// Distribution of a per-cell quantity.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Stats {
    pub cells: usize,
    pub min: f64,
    pub p10: f64,
    pub median: f64,
    pub p90: f64,
    pub max: f64,
    pub mean: f64,
}

impl Stats {
    pub(super) fn of(mut v: Vec<f64>) -> Option<Stats> {
        if v.is_empty() {
            return None;
        }
        v.sort_by(f64::total_cmp);
        let q = |p: f64| v[((v.len() - 1) as f64 * p).round() as usize];
        Some(Stats {
            cells: v.len(),
            min: v[0],
            p10: q(0.1),
            median: q(0.5),
            p90: q(0.9),
            max: v[v.len() - 1],
            mean: v.iter().sum::<f64>() / v.len() as f64,
        })
    }
}

/// Figures of merit of one obstacle.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ObstacleFom {
    pub name: String,
    /// |shadow| within reach (points within the reach of joint 1's origin, outside the
    /// obstacle, behind it as seen from there).
    pub shadow: Measure,
    pub reach_behind_area: Measure,
    /// m; 0 when nothing behind the obstacle is reachable.
    pub reach_behind_depth: Measure,
}

/// Dexterity over W_free: the best sigma_min and manipulability per cell.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Dexterity {
    /// None (left out of JSON) when no cell is collision-free: there is nothing to rank.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sigma_min: Option<Stats>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub manipulability: Option<Stats>,
}

/// Self-motion over W0.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SelfMotionSummary {
    /// How many cells had k components, for k = 0, 1, 2, ...
    pub components_histogram: Vec<usize>,
    /// Mean over W0 cells of the collision-free fraction of the configurations found.
    pub mean_free_fraction: f64,
}

/// The figures of merit.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Figures {
    pub w0: Measure,
    pub w_free: Measure,
    pub excluded: Measure,
    pub occupied: Measure,
    pub singular_interior: Measure,
    pub singular_trap: Measure,
    pub eps: f64,
    pub obstacles: Vec<ObstacleFom>,
    pub dexterity: Dexterity,
    pub self_motion: SelfMotionSummary,
}

impl Figures {
    /// Whether every error estimate is within `tol` (see [`Tolerance`]).
    pub fn within(&self, tol: Tolerance, reach: f64) -> bool {
        let length = tol.length(reach);
        self.areas_within(tol)
            && self
                .obstacles
                .iter()
                .all(|o| o.reach_behind_depth.error <= length)
    }

    /// Whether every area's (volume's) error estimate is within `tol`, depths aside.
    pub fn areas_within(&self, tol: Tolerance) -> bool {
        let area = match tol {
            Tolerance::Absolute(t) => t,
            Tolerance::Relative(r) => r * self.w0.value,
        };
        let mut measures = vec![
            &self.w0,
            &self.w_free,
            &self.excluded,
            &self.occupied,
            &self.singular_interior,
            &self.singular_trap,
        ];
        for o in &self.obstacles {
            measures.push(&o.shadow);
            measures.push(&o.reach_behind_area);
        }
        measures.iter().all(|m| m.error <= area)
    }
}
