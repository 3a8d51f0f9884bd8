//! Requirements against figures of merit: the measured value of each, and whether it
//! meets its bound. A requirement passes when the measured value does; the error
//! estimate is reported beside it, not used to widen or narrow the bound.

use super::{Figures, Measure};
use crate::collision::Scene;
use crate::spec::SpecError;
use crate::spec::requirements::{Figure, Requirement};

/// One requirement's outcome.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    pub requirement: Requirement,
    pub value: f64,
    pub error: f64,
    pub pass: bool,
}

/// The unit of a figure for an arm in `space`: `m^2` or `m^3` for measures, `m` for
/// depths, `1` for unit-free dexterity.
pub fn unit(f: Figure, space: crate::model::Space) -> &'static str {
    use crate::spec::requirements::Quantity;
    match (f.quantity(), space) {
        (Quantity::Measure, crate::model::Space::Planar) => "m^2",
        (Quantity::Measure, crate::model::Space::Spatial) => "m^3",
        (Quantity::Length, _) => "m",
        (Quantity::UnitFree, _) => "1",
    }
}

/// Every named obstacle must be in the scene.
pub fn validate(requirements: &[Requirement], scene: &Scene) -> Result<(), SpecError> {
    for r in requirements {
        if let Some(name) = &r.obstacle
            && !scene.obstacles().iter().any(|o| &o.name == name)
        {
            let known: Vec<&str> = scene.obstacles().iter().map(|o| o.name.as_str()).collect();
            return Err(SpecError::invalid(
                r.location.clone(),
                format!(
                    "no obstacle `{name}` in the requirement scenes (they have: {})",
                    if known.is_empty() {
                        "none".to_string()
                    } else {
                        known.join(", ")
                    }
                ),
            ));
        }
    }
    Ok(())
}

fn value_of(f: &Figures, r: &Requirement) -> Measure {
    figure_value(f, r.figure, r.obstacle.as_deref()).expect("validated against the scene")
}

/// The value of a figure (per-obstacle figures need the obstacle's name); None when the
/// obstacle is not in the figures.
pub fn figure_value(f: &Figures, figure: Figure, obstacle: Option<&str>) -> Option<Measure> {
    let obstacle = || {
        f.obstacles
            .iter()
            .find(|o| Some(o.name.as_str()) == obstacle)
    };
    let median = |s: &Option<super::Stats>| Measure {
        value: s.as_ref().map_or(0.0, |s| s.median),
        error: 0.0,
    };
    Some(match figure {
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

/// The outcome of every requirement, in order.
pub fn check(figures: &Figures, requirements: &[Requirement]) -> Vec<Outcome> {
    requirements
        .iter()
        .map(|r| {
            let m = value_of(figures, r);
            Outcome {
                requirement: r.clone(),
                value: m.value,
                error: m.error,
                pass: r.holds(m.value),
            }
        })
        .collect()
}
