//! Requirements against figures of merit: the measured value of each, its error
//! estimate, and a verdict of three: pass (the bound holds with the error estimate to
//! spare), fail (it is broken by more than the error), uncertain (the margin is within
//! the error estimate: a finer evaluation could go either way).
//!
//! [`check_design`] is the whole pipeline of `redarm check` for one design file: load,
//! read the requirements and their scenes, evaluate, judge.

use std::path::Path;

use super::{EvalOptions, Figures, FomError, Measure};
use crate::collision::{CollisionError, Scene};
use crate::model::{ModelError, load_robot};
use crate::spec::design::LoadedDesign;
use crate::spec::requirements::{Figure, Requirement};
use crate::spec::scene::SceneDesc;
use crate::spec::{SpecError, is_urdf};

/// A requirement's verdict.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// Met, with the error estimate to spare.
    Pass,
    /// Broken by more than the error estimate.
    Fail,
    /// The margin is within the error estimate.
    Uncertain,
}

impl Verdict {
    pub fn name(&self) -> &'static str {
        match self {
            Verdict::Pass => "pass",
            Verdict::Fail => "FAIL",
            Verdict::Uncertain => "uncertain",
        }
    }
}

/// One requirement's outcome.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct Outcome {
    pub requirement: Requirement,
    pub value: f64,
    pub error: f64,
    /// The unit of value and error (`m^2`, `m`, ...).
    pub unit: &'static str,
    pub verdict: Verdict,
}

/// Why a design file could not be checked.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum CheckError {
    #[error(transparent)]
    Spec(#[from] SpecError),
    #[error(transparent)]
    Model(#[from] ModelError),
    #[error(transparent)]
    Collision(#[from] CollisionError),
    #[error(transparent)]
    Fom(#[from] FomError),
}

/// A checked design file.
#[derive(Debug, Clone)]
#[non_exhaustive]
pub struct DesignCheck {
    /// `name (n joints, task t, r = k)`.
    pub summary: String,
    /// One per requirement, in file order (empty when the file states none).
    pub outcomes: Vec<Outcome>,
    /// Warnings from loading the design (likely unit mistakes), each with its location.
    pub notes: Vec<String>,
}

impl DesignCheck {
    /// A file that states no requirements.
    pub fn summary_only(summary: String) -> Self {
        Self {
            summary,
            outcomes: Vec::new(),
            notes: Vec::new(),
        }
    }
}

/// Validate a design file (or URDF) and check the requirements it states.
pub fn check_design(file: &Path) -> Result<DesignCheck, CheckError> {
    let robot = load_robot(file, None)?;
    let summary = format!(
        "{} ({} joints, task {}, r = {})",
        robot.name,
        robot.dof(),
        robot.task.name(),
        robot.redundancy()
    );
    let notes = robot.notes.clone();
    let none = |summary| DesignCheck {
        notes: notes.clone(),
        ..DesignCheck::summary_only(summary)
    };
    if is_urdf(file) {
        return Ok(none(summary));
    }
    let Some(requirements) = LoadedDesign::read(file)?.requirements()? else {
        return Ok(none(summary));
    };
    let scenes = requirements
        .scenes
        .iter()
        .map(|p| SceneDesc::read(p))
        .collect::<Result<Vec<_>, SpecError>>()?;
    let scene = Scene::new(&scenes, robot.space)?;
    validate(&requirements.items, &scene)?;
    let opts = EvalOptions {
        resolution: requirements
            .resolution
            .unwrap_or_else(|| super::default_resolution(robot.space)),
        tolerance: requirements
            .tolerance
            .unwrap_or(Some(super::default_tolerance(robot.space))),
        eps: requirements.eps.unwrap_or(super::DEFAULT_EPS),
        memory_limit: super::available_memory(),
        ..EvalOptions::default()
    };
    let e = super::evaluate(&robot, &scene, &opts, &|_, _| {})?;
    let mut outcomes = check(&e.figures, &requirements.items);
    for o in &mut outcomes {
        o.unit = unit(o.requirement.figure, robot.space);
    }
    Ok(DesignCheck {
        summary,
        outcomes,
        notes,
    })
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

/// The verdict on `value` with error estimate `error` against the requirement's bounds.
pub fn verdict(r: &Requirement, value: f64, error: f64) -> Verdict {
    let error = error.max(0.0);
    if !value.is_finite() {
        return Verdict::Fail;
    }
    if r.holds(value - error) && r.holds(value + error) {
        Verdict::Pass
    } else if !r.holds(value - error) && !r.holds(value + error) && !r.holds(value) {
        Verdict::Fail
    } else {
        Verdict::Uncertain
    }
}

/// The outcome of every requirement, in order (units unset: see [`check_design`]).
pub fn check(figures: &Figures, requirements: &[Requirement]) -> Vec<Outcome> {
    requirements
        .iter()
        .filter_map(|r| {
            let m = figure_value(figures, r.figure, r.obstacle.as_deref())?;
            Some(Outcome {
                requirement: r.clone(),
                value: m.value,
                error: m.error,
                unit: "",
                verdict: verdict(r, m.value, m.error),
            })
        })
        .collect()
}
