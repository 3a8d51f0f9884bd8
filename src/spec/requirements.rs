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
use super::error::{Located, Location, SpecError};
pub use crate::fom::{Figure, Requirement};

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
// The JSON Schema's view of [`Figure`] (the domain type stays free of schemars).
#[derive(JsonSchema)]
#[schemars(rename = "Figure")]
#[serde(rename_all = "snake_case")]
#[allow(dead_code)]
pub(crate) enum FigureName {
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

/// One bound as written.
#[derive(Debug, Clone, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RequirementSpec {
    #[schemars(with = "FigureName")]
    pub figure: Figure,
    /// The obstacle, for per-obstacle figures.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub obstacle: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max: Option<f64>,
}

/// A design's validated requirements.
#[derive(Debug, Clone, PartialEq)]
pub struct Requirements {
    pub scenes: Vec<PathBuf>,
    pub resolution: Option<usize>,
    /// None: the default; Some(None): no refinement.
    pub tolerance: Option<Option<crate::fom::Tolerance>>,
    pub eps: Option<f64>,
    pub items: Vec<Requirement>,
    /// Where each item is written.
    pub locations: Vec<Location>,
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
        let locations: Vec<Location> = self
            .figures
            .iter()
            .map(|r| at(path, &r.referenced))
            .collect();
        let items = self
            .figures
            .iter()
            .zip(&locations)
            .map(|(r, loc)| {
                let v = &r.value;
                Requirement::new(v.figure, v.obstacle.clone(), v.min, v.max).located(loc)
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Requirements {
            scenes: self.scenes.iter().map(|s| dir.join(s)).collect(),
            resolution: self.resolution,
            tolerance,
            eps: self.eps,
            items,
            locations,
            location: location.clone(),
        })
    }
}
