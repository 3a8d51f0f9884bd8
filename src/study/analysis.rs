//! After a study's samples (and its optimiser): the multi-objective search when the study
//! asks for one ([`super::nsga`]), the Pareto front of every design evaluated
//! ([`super::front`], `front.json`), and the sensitivities at the optimum and the front's
//! points ([`super::sensitivity`], `sensitivity.json`).
//!
//! The front is taken over the samples, the optimiser's candidates and the search's
//! children together, all evaluated at the study's own resolution and tolerance.

use std::path::Path;

use super::front::{self, Front};
use super::nsga::{self, ParetoSearch};
use super::optimise;
use super::row::{Row, RowId};
use super::sensitivity::{self, SensitivityReport};
use super::{Study, StudyError};
use crate::spec::study::SensitivitySpec;

/// At most this many Pareto points get sensitivities (spread evenly along the front's
/// first axis), unless the study says otherwise.
pub const PARETO_POINTS: usize = 32;

/// What the analysis did.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct Analysis {
    pub search: Option<ParetoSearch>,
    pub front: Option<Front>,
    pub sensitivity: Option<SensitivityReport>,
}

/// Every row of a run in `dir`: the samples, the optimiser's candidates and the search's
/// children.
pub fn rows_of_run(dir: &Path) -> Result<Vec<Row>, StudyError> {
    let (_, mut rows) = super::run::read_results(&dir.join("results.jsonl"))?;
    if let Some(o) = optimise::read(dir)? {
        rows.extend(o.history);
    }
    rows.extend(nsga::read(dir)?);
    Ok(rows)
}

/// Run the analysis of a whole run in `dir` (after [`super::run::run`] and the
/// optimiser), writing its files there. `progress(stage, done, total)`.
pub fn analyse_run(
    study: &Study,
    dir: &Path,
    progress: &(dyn Fn(&str, usize, usize) + Sync),
) -> Result<Analysis, StudyError> {
    let file = &study.desc.file;
    let search = match &file.pareto_search {
        Some(spec) => {
            let (_, sampled) = super::run::read_results(&dir.join("results.jsonl"))?;
            Some(nsga::search(study, dir, &sampled, &spec.value, &|d, t| {
                progress("pareto search", d, t)
            })?)
        }
        None => None,
    };
    let rows = rows_of_run(dir)?;
    let front = front::front(&study.header().pareto, &rows);
    if let Some(f) = &front {
        front::write(dir, f)?;
    }
    let spec: SensitivitySpec = file
        .sensitivity
        .as_ref()
        .map(|s| s.value.clone())
        .unwrap_or_default();
    let optimum = optimise::read(dir)?;
    let sensitivity = if spec.enabled && (optimum.is_some() || front.is_some()) {
        let mut designs = Vec::new();
        let mut jobs: Vec<(RowId, &Row, crate::fom::EvalOptions, bool)> = Vec::new();
        if let Some(o) = &optimum {
            jobs.push((
                RowId::Label("optimum".into()),
                &o.optimum,
                optimise::verification_options(study),
                true,
            ));
        }
        let chosen: Vec<&Row> = front
            .as_ref()
            .map(|f| {
                let n = f.points.len();
                let take = n.min(spec.pareto_points.unwrap_or(PARETO_POINTS));
                (0..take)
                    .map(|k| {
                        if take > 1 {
                            k * (n - 1) / (take - 1)
                        } else {
                            0
                        }
                    })
                    .filter_map(|i| rows.iter().find(|r| r.index == f.points[i].index))
                    .collect()
            })
            .unwrap_or_default();
        for r in chosen {
            jobs.push((r.index.clone(), r, study.eval.clone(), false));
        }
        let total = jobs.len();
        for (k, (id, row, eval, tolerance)) in jobs.into_iter().enumerate() {
            progress("sensitivities", k, total);
            let Some(values) = sensitivity::values_of(study, row) else {
                continue;
            };
            designs.push(sensitivity::at(
                study, id, &values, row, &eval, &spec, tolerance,
            ));
        }
        progress("sensitivities", total, total);
        let report = SensitivityReport {
            step: spec.step,
            tolerance: spec.tolerance,
            designs,
        };
        sensitivity::write(dir, &report)?;
        Some(report)
    } else {
        None
    };
    Ok(Analysis {
        search,
        front,
        sensitivity,
    })
}
