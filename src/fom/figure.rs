//! The figures of merit by name: what a requirement, a study's objective or a report
//! column can name, the kind of quantity each is (for its unit), and its value in an
//! evaluation's [`Figures`].

use serde::{Deserialize, Serialize};

use super::{Figures, Measure, Stats};
use crate::model::Space;

/// A figure of merit a requirement, objective or column can name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Figure {
    W0,
    WFree,
    Excluded,
    Occupied,
    SingularInterior,
    /// Per obstacle.
    ReachBehindArea,
    /// Per obstacle.
    ReachBehindDepth,
    /// Per obstacle.
    Shadow,
    /// Median over W_free of the best sigma_min.
    SigmaMinMedian,
    /// Median over W_free of the best manipulability.
    ManipulabilityMedian,
}

/// The kind of quantity a figure is, for its unit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    /// An area (planar, m^2) or a volume (spatial, m^3).
    Measure,
    /// A distance, m.
    Length,
    /// Unit-free.
    UnitFree,
}

impl Figure {
    /// Every figure.
    pub const ALL: &'static [Figure] = &[
        Figure::W0,
        Figure::WFree,
        Figure::Excluded,
        Figure::Occupied,
        Figure::SingularInterior,
        Figure::ReachBehindArea,
        Figure::ReachBehindDepth,
        Figure::Shadow,
        Figure::SigmaMinMedian,
        Figure::ManipulabilityMedian,
    ];

    /// Figures of the whole design, in column order.
    pub const WHOLE_DESIGN: &'static [Figure] = &[
        Figure::W0,
        Figure::WFree,
        Figure::Excluded,
        Figure::Occupied,
        Figure::SingularInterior,
        Figure::SigmaMinMedian,
        Figure::ManipulabilityMedian,
    ];

    /// Figures of each obstacle, in column order.
    pub const PER_OBSTACLE: &'static [Figure] = &[
        Figure::Shadow,
        Figure::ReachBehindArea,
        Figure::ReachBehindDepth,
    ];

    /// What kind of quantity the figure is.
    pub fn quantity(&self) -> Quantity {
        match self {
            Figure::ReachBehindDepth => Quantity::Length,
            Figure::SigmaMinMedian | Figure::ManipulabilityMedian => Quantity::UnitFree,
            _ => Quantity::Measure,
        }
    }

    pub fn name(&self) -> &'static str {
        match self {
            Figure::W0 => "w0",
            Figure::WFree => "w_free",
            Figure::Excluded => "excluded",
            Figure::Occupied => "occupied",
            Figure::SingularInterior => "singular_interior",
            Figure::ReachBehindArea => "reach_behind_area",
            Figure::ReachBehindDepth => "reach_behind_depth",
            Figure::Shadow => "shadow",
            Figure::SigmaMinMedian => "sigma_min_median",
            Figure::ManipulabilityMedian => "manipulability_median",
        }
    }

    /// Whether the figure belongs to one obstacle.
    pub fn per_obstacle(&self) -> bool {
        matches!(
            self,
            Figure::ReachBehindArea | Figure::ReachBehindDepth | Figure::Shadow
        )
    }

    /// The unit of the figure for an arm in `space`: `m^2` or `m^3` for measures, `m`
    /// for depths, `1` for unit-free dexterity.
    pub fn unit(&self, space: Space) -> &'static str {
        match (self.quantity(), space) {
            (Quantity::Measure, Space::Planar) => "m^2",
            (Quantity::Measure, Space::Spatial) => "m^3",
            (Quantity::Length, _) => "m",
            (Quantity::UnitFree, _) => "1",
        }
    }

    /// The figure's value and error estimate in `f` (per-obstacle figures need the
    /// obstacle's name); None when the obstacle is not in the figures.
    pub fn value(&self, f: &Figures, obstacle: Option<&str>) -> Option<Measure> {
        let obstacle = || {
            f.obstacles
                .iter()
                .find(|o| Some(o.name.as_str()) == obstacle)
        };
        let median = |s: &Option<Stats>| Measure {
            value: s.as_ref().map_or(0.0, |s| s.median),
            error: 0.0,
        };
        Some(match self {
            Figure::W0 => f.w0,
            Figure::WFree => f.w_free,
            Figure::Excluded => f.excluded,
            Figure::Occupied => f.occupied,
            Figure::SingularInterior => f.singular_interior,
            Figure::ReachBehindArea => obstacle()?.reach_behind_area,
            Figure::ReachBehindDepth => obstacle()?.reach_behind_depth,
            Figure::Shadow => obstacle()?.shadow,
            Figure::SigmaMinMedian => median(&f.dexterity.sigma_min),
            Figure::ManipulabilityMedian => median(&f.dexterity.manipulability),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_the_serde_names_and_units_follow_the_space() {
        for f in Figure::ALL {
            let json = serde_json::to_string(f).unwrap();
            assert_eq!(json, format!("\"{}\"", f.name()));
            assert_eq!(serde_json::from_str::<Figure>(&json).unwrap(), *f);
        }
        assert_eq!(Figure::WFree.unit(Space::Spatial), "m^3");
        assert_eq!(Figure::ReachBehindDepth.unit(Space::Planar), "m");
        assert_eq!(Figure::SigmaMinMedian.unit(Space::Planar), "1");
        assert_eq!(
            Figure::ALL.len(),
            Figure::WHOLE_DESIGN.len() + Figure::PER_OBSTACLE.len()
        );
    }
}
