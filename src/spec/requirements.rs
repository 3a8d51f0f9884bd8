//! Requirements a design file states on its figures of merit (checked by `redarm
//! check`): the scenes to evaluate in, the grid, and bounds on named figures.
//!
//! ```yaml
//! requirements:
//!   scenes: [../obstacles/wall.yaml]     # relative to the design file
//!   resolution: 33                       # nodes per axis of the coarsest level (optional)
//!   tolerance: 0.2%                      # refine until every error is within (optional)
//!   figures:
//!     - { figure: w_free, min: 25.0 }
//!     - { figure: reach_behind_depth, obstacle: wall, min: 0.8 }
//!     - { figure: singular_interior, max: 0.01 }
//! ```

use std::path::{Path, PathBuf};

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use serde_saphyr::Spanned;

use super::design::at;
use super::error::{Location, SpecError};

/// The requirements block as written.
#[derive(Debug, Clone, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RequirementsSpec {
    /// Scene files, relative to the design file.
    #[serde(default)]
    pub scenes: Vec<String>,
    /// Nodes per axis of the coarsest level (default: the `eval` default for the arm).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub resolution: Option<usize>,
    /// Refine until every error estimate is within this: `0.01` (the figure's unit),
    /// `1%` (of W0, or of the reach for depths) or `none` (default: the `eval` default).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(with = "Option<String>")]
    pub tolerance: Option<super::tolerance::ToleranceSetting>,
    /// Threshold of singular_interior (default 0.02).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub eps: Option<f64>,
    #[schemars(with = "Vec<RequirementSpec>")]
    pub figures: Vec<Spanned<RequirementSpec>>,
}

/// A figure of merit a requirement can bound.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize, JsonSchema)]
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

impl Figure {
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

/// One bound as written.
#[derive(Debug, Clone, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RequirementSpec {
    pub figure: Figure,
    /// The obstacle, for per-obstacle figures.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub obstacle: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max: Option<f64>,
}

/// A validated requirement.
#[derive(Debug, Clone, PartialEq)]
pub struct Requirement {
    pub figure: Figure,
    pub obstacle: Option<String>,
    pub min: Option<f64>,
    pub max: Option<f64>,
    pub location: Location,
}

impl Requirement {
    /// `figure` or `figure(obstacle)`.
    pub fn label(&self) -> String {
        match &self.obstacle {
            Some(o) => format!("{}({o})", self.figure.name()),
            None => self.figure.name().to_string(),
        }
    }

    /// `>= min`, `<= max` or `in [min, max]`.
    pub fn bound(&self) -> String {
        match (self.min, self.max) {
            (Some(a), Some(b)) => format!("in [{a}, {b}]"),
            (Some(a), None) => format!(">= {a}"),
            (None, Some(b)) => format!("<= {b}"),
            (None, None) => "any".to_string(),
        }
    }

    pub fn holds(&self, value: f64) -> bool {
        self.min.is_none_or(|a| value >= a) && self.max.is_none_or(|b| value <= b)
    }
}

/// A design's validated requirements.
#[derive(Debug, Clone, PartialEq)]
pub struct Requirements {
    pub scenes: Vec<PathBuf>,
    pub resolution: Option<usize>,
    /// None: the default; Some(None): no refinement.
    pub tolerance: Option<Option<super::tolerance::Tolerance>>,
    pub eps: Option<f64>,
    pub items: Vec<Requirement>,
    pub location: Location,
}

impl RequirementsSpec {
    /// Validate against the design file at `path` (scene paths become relative to it).
    pub fn resolve(&self, path: &Path, location: &Location) -> Result<Requirements, SpecError> {
        let dir = path.parent().unwrap_or(Path::new("."));
        if self.resolution.is_some_and(|r| r < 5) {
            return Err(SpecError::invalid(
                location.clone(),
                "requirements.resolution must be at least 5 nodes per axis",
            ));
        }
        let tolerance = self.tolerance.map(|t| t.0);
        if self.eps.is_some_and(|e| !(e > 0.0)) {
            return Err(SpecError::invalid(
                location.clone(),
                "requirements.eps must be > 0",
            ));
        }
        let items = self
            .figures
            .iter()
            .map(|r| {
                let loc = at(path, &r.referenced);
                let v = &r.value;
                if v.min.is_none() && v.max.is_none() {
                    return Err(SpecError::invalid(
                        loc,
                        format!(
                            "requirement on {} needs `min`, `max` or both",
                            v.figure.name()
                        ),
                    ));
                }
                if let (Some(a), Some(b)) = (v.min, v.max)
                    && !(a <= b)
                {
                    return Err(SpecError::invalid(loc, format!("min {a} exceeds max {b}")));
                }
                if v.min.is_some_and(|a| !a.is_finite()) || v.max.is_some_and(|b| !b.is_finite()) {
                    return Err(SpecError::invalid(loc, "bounds must be finite numbers"));
                }
                match (v.figure.per_obstacle(), &v.obstacle) {
                    (true, None) => {
                        return Err(SpecError::invalid(
                            loc,
                            format!(
                                "{} belongs to one obstacle: name it with `obstacle`",
                                v.figure.name()
                            ),
                        ));
                    }
                    (false, Some(_)) => {
                        return Err(SpecError::invalid(
                            loc,
                            format!(
                                "{} is a figure of the whole design: remove `obstacle`",
                                v.figure.name()
                            ),
                        ));
                    }
                    _ => {}
                }
                Ok(Requirement {
                    figure: v.figure,
                    obstacle: v.obstacle.clone(),
                    min: v.min,
                    max: v.max,
                    location: loc,
                })
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Requirements {
            scenes: self.scenes.iter().map(|s| dir.join(s)).collect(),
            resolution: self.resolution,
            tolerance,
            eps: self.eps,
            items,
            location: location.clone(),
        })
    }
}
