//! Checking files for CI (`redarm check`): a design file (or URDF) is loaded and
//! validated; when it states requirements, it is evaluated in their scenes at their
//! accuracy and every requirement gets a verdict ([`crate::fom::requirement`]), located
//! where it is written. A study file is loaded and validated. One file's failure is its
//! own: [`check_file`] returns it as a value, so that a run over many files reports each.

use std::path::Path;

use serde::Serialize;

use crate::collision::Scene;
use crate::fom::{self, EvalOptions, FomError, Outcome};
use crate::spec::design::LoadedDesign;
use crate::spec::scene::{self, SceneDesc};
use crate::spec::yaml::{FileKind, kind_of};
use crate::spec::{Location, SpecError, is_urdf, load_robot};
use crate::study::{Study, StudyError};

/// Why a file could not be checked.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum CheckError {
    #[error(transparent)]
    Spec(#[from] SpecError),
    #[error(transparent)]
    Fom(#[from] FomError),
    #[error(transparent)]
    Study(#[from] StudyError),
}

impl CheckError {
    /// Where the problem is written, when it is in an input file.
    pub fn location(&self) -> Option<&Location> {
        match self {
            CheckError::Spec(e) => e.location(),
            CheckError::Study(StudyError::Spec(e)) => e.location(),
            _ => None,
        }
    }

    /// The message without its location.
    pub fn message(&self) -> String {
        match self {
            CheckError::Spec(e) => e.message(),
            CheckError::Study(StudyError::Spec(e)) => e.message(),
            other => other.to_string(),
        }
    }
}

/// One requirement's outcome and where the requirement is written.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CheckedRequirement {
    #[serde(flatten)]
    pub outcome: Outcome,
    #[serde(serialize_with = "location_text")]
    pub location: Location,
}

fn location_text<S: serde::Serializer>(l: &Location, s: S) -> Result<S::Ok, S::Error> {
    s.collect_str(l)
}

/// A checked file.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FileCheck {
    /// `name (n joints, task t, r = k)`, or what a study file holds.
    pub summary: String,
    /// One per requirement, in file order (empty when the file states none).
    pub outcomes: Vec<CheckedRequirement>,
    /// Warnings from loading the design (likely unit mistakes), each with its location.
    pub notes: Vec<String>,
}

impl FileCheck {
    /// Outcomes with `verdict`.
    pub fn count(&self, verdict: fom::Verdict) -> usize {
        self.outcomes
            .iter()
            .filter(|o| o.outcome.verdict == verdict)
            .count()
    }
}

/// Validate a design file, URDF or study file and check the requirements a design
/// states.
///
/// ```no_run
/// let c = redarm::check::check_file(std::path::Path::new("designs/planar-3r.yaml"))?;
/// assert_eq!(c.count(redarm::fom::Verdict::Fail), 0);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn check_file(file: &Path) -> Result<FileCheck, CheckError> {
    let is_study = !is_urdf(file)
        && std::fs::read_to_string(file).is_ok_and(|t| kind_of(&t) == Some(FileKind::Study));
    if is_study {
        let s = Study::load(file)?;
        return Ok(FileCheck {
            summary: format!(
                "study {} ({} designs over {} parameters)",
                s.desc.name,
                s.len(),
                s.params.len()
            ),
            outcomes: Vec::new(),
            notes: Vec::new(),
        });
    }
    check_design(file)
}

/// Validate a design file (or URDF) and check the requirements it states.
pub fn check_design(file: &Path) -> Result<FileCheck, CheckError> {
    let robot = load_robot(file, None)?;
    let summary = format!(
        "{} ({} joints, task {}, r = {})",
        robot.name,
        robot.dof(),
        robot.task.name(),
        robot.redundancy()
    );
    let none = FileCheck {
        summary,
        outcomes: Vec::new(),
        notes: robot.notes.clone(),
    };
    if is_urdf(file) {
        return Ok(none);
    }
    let Some(requirements) = LoadedDesign::read(file)?.requirements()? else {
        return Ok(none);
    };
    let scenes = requirements
        .scenes
        .iter()
        .map(|p| SceneDesc::read(p))
        .collect::<Result<Vec<_>, SpecError>>()?;
    let scene: Scene = scene::scene(&scenes, robot.space)?;
    for (r, loc) in requirements.items.iter().zip(&requirements.locations) {
        r.check_obstacle(&scene)
            .map_err(|e| SpecError::invalid(loc.clone(), e.to_string()))?;
    }
    let single = EvalOptions::single(robot.space);
    let opts = EvalOptions {
        resolution: requirements.resolution.unwrap_or(single.resolution),
        tolerance: requirements.tolerance.unwrap_or(single.tolerance),
        eps: requirements.eps.unwrap_or(fom::DEFAULT_EPS),
        ..single
    };
    let e = fom::evaluate(&robot, &scene, &opts, &|_, _| {})?;
    let outcomes = fom::requirement::check(&e.figures, &requirements.items, robot.space)
        .into_iter()
        .map(|outcome| CheckedRequirement {
            location: requirements.locations[outcome.index].clone(),
            outcome,
        })
        .collect();
    Ok(FileCheck { outcomes, ..none })
}
