//! Requirements on figures of merit, and their verdicts. A verdict is one of three: pass
//! (the bound holds with the error estimate to spare), fail (it is broken by more than the
//! error), uncertain (the margin is within the error estimate: a finer evaluation could go
//! either way).

use serde::Serialize;

use super::{Figure, Figures};
use crate::collision::Scene;

/// A bound on one figure (per-obstacle figures name their obstacle): `min <= value`,
/// `value <= max`, or both, in the figure's unit.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Requirement {
    pub figure: Figure,
    pub obstacle: Option<String>,
    pub min: Option<f64>,
    pub max: Option<f64>,
}

/// A requirement that cannot be judged.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum RequirementError {
    #[error("requirement on {figure} needs `min`, `max` or both", figure = .figure.name())]
    NoBound { figure: Figure },
    #[error("min {min} exceeds max {max}")]
    Inverted { min: f64, max: f64 },
    #[error("bounds must be finite numbers")]
    NotFinite,
    #[error("{} belongs to one obstacle: name it with `obstacle`", .figure.name())]
    NeedsObstacle { figure: Figure },
    #[error("{} is a figure of the whole design: remove `obstacle`", .figure.name())]
    NoObstacleExpected { figure: Figure },
    #[error("no obstacle `{name}` in the requirement scenes (they have: {known})")]
    UnknownObstacle { name: String, known: String },
}

impl Requirement {
    /// A requirement, checked: at least one finite bound, min <= max, an obstacle exactly
    /// for per-obstacle figures.
    pub fn new(
        figure: Figure,
        obstacle: Option<String>,
        min: Option<f64>,
        max: Option<f64>,
    ) -> Result<Self, RequirementError> {
        if min.is_none() && max.is_none() {
            return Err(RequirementError::NoBound { figure });
        }
        if let (Some(a), Some(b)) = (min, max)
            && !(a <= b)
        {
            return Err(RequirementError::Inverted { min: a, max: b });
        }
        if min.is_some_and(|a| !a.is_finite()) || max.is_some_and(|b| !b.is_finite()) {
            return Err(RequirementError::NotFinite);
        }
        match (figure.per_obstacle(), &obstacle) {
            (true, None) => return Err(RequirementError::NeedsObstacle { figure }),
            (false, Some(_)) => return Err(RequirementError::NoObstacleExpected { figure }),
            _ => {}
        }
        Ok(Self {
            figure,
            obstacle,
            min,
            max,
        })
    }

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

    /// The obstacle it names must be in `scene`.
    pub fn check_obstacle(&self, scene: &Scene) -> Result<(), RequirementError> {
        match &self.obstacle {
            Some(name) if !scene.obstacles().iter().any(|o| &o.name == name) => {
                let known: Vec<&str> = scene.obstacles().iter().map(|o| o.name.as_str()).collect();
                Err(RequirementError::UnknownObstacle {
                    name: name.clone(),
                    known: if known.is_empty() {
                        "none".to_string()
                    } else {
                        known.join(", ")
                    },
                })
            }
            _ => Ok(()),
        }
    }
}

/// A requirement's verdict.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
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
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Outcome {
    /// The requirement's index in the list checked.
    pub index: usize,
    pub requirement: Requirement,
    pub value: f64,
    pub error: f64,
    /// The unit of value and error (`m^2`, `m`, ...).
    pub unit: &'static str,
    pub verdict: Verdict,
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

/// The outcome of every requirement whose figure is in `figures`, in order, with units
/// for an arm in `space`.
pub fn check(
    figures: &Figures,
    requirements: &[Requirement],
    space: crate::model::Space,
) -> Vec<Outcome> {
    requirements
        .iter()
        .enumerate()
        .filter_map(|(index, r)| {
            let m = r.figure.value(figures, r.obstacle.as_deref())?;
            Some(Outcome {
                index,
                requirement: r.clone(),
                value: m.value,
                error: m.error,
                unit: r.figure.unit(space),
                verdict: verdict(r, m.value, m.error),
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn verdicts_take_the_error_into_account() {
        let r = Requirement::new(Figure::WFree, None, Some(1.0), None).unwrap();
        assert_eq!(verdict(&r, 1.5, 0.1), Verdict::Pass);
        assert_eq!(verdict(&r, 1.05, 0.1), Verdict::Uncertain);
        assert_eq!(verdict(&r, 0.95, 0.1), Verdict::Uncertain);
        assert_eq!(verdict(&r, 0.5, 0.1), Verdict::Fail);
        assert_eq!(verdict(&r, f64::NAN, 0.1), Verdict::Fail);
        assert_eq!(r.bound(), ">= 1");
    }

    #[test]
    fn requirements_are_checked_on_construction() {
        assert!(Requirement::new(Figure::W0, None, None, None).is_err());
        assert!(Requirement::new(Figure::W0, None, Some(2.0), Some(1.0)).is_err());
        assert!(Requirement::new(Figure::Shadow, None, Some(1.0), None).is_err());
        assert!(Requirement::new(Figure::W0, Some("wall".into()), Some(1.0), None).is_err());
        let r = Requirement::new(Figure::Shadow, Some("wall".into()), None, Some(1.0)).unwrap();
        assert_eq!(r.label(), "shadow(wall)");
    }
}
