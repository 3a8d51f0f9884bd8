//! One design of a study as a standalone design file. Its requirements block names the
//! study's scenes (relative to the file written) and its evaluation settings, so that
//! `redarm check FILE` evaluates it exactly as the study did (any requirement figures of
//! the base design are kept).

use std::path::Path;

use super::row::{Row, Value};
use super::space::parameter_name;
use super::{Study, StudyError};
use crate::spec::requirements::RequirementsSpec;
use crate::spec::tolerance::ToleranceSetting;

/// Which design to export.
#[derive(Debug, Clone, PartialEq)]
pub enum Which {
    /// Design `k` of the samples.
    Design(usize),
    /// The optimiser's optimum, read from the run directory's `optimum.json`.
    Optimum,
}

impl std::str::FromStr for Which {
    type Err = ExportError;
    /// A design index, or `optimum`.
    fn from_str(s: &str) -> Result<Self, ExportError> {
        match s.trim() {
            "optimum" => Ok(Which::Optimum),
            k => k
                .parse()
                .map(Which::Design)
                .map_err(|_| ExportError::Which(s.to_string())),
        }
    }
}

/// Why a design cannot be exported.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ExportError {
    #[error("DESIGN must be a design index or `optimum`, got `{0}`")]
    Which(String),
    #[error("design {index} does not exist: the study has designs 0 to {last}")]
    NoDesign { index: usize, last: usize },
    #[error("cannot read {path}: {message} (run the study with an optimiser first)")]
    NoOptimum { path: String, message: String },
    #[error("{path}: the optimum has no parameter `{name}`: is it from this study?")]
    ForeignOptimum { path: String, name: String },
    #[error("{label}: {message}")]
    Invalid { label: String, message: String },
    #[error("cannot write the design: {0}")]
    Yaml(String),
    #[error(transparent)]
    Study(#[from] StudyError),
}

/// The text of the design file for `which`, to be written to `out` (paths in it are
/// relative to `out`'s directory); `run_dir` holds the study's run (for the optimum).
pub fn export(
    study: &Study,
    which: &Which,
    run_dir: &Path,
    out: &Path,
) -> Result<String, ExportError> {
    let (label, values) = match which {
        Which::Optimum => ("optimum".to_string(), optimum_values(study, run_dir)?),
        Which::Design(k) => {
            if *k >= study.len() {
                return Err(ExportError::NoDesign {
                    index: *k,
                    last: study.len().saturating_sub(1),
                });
            }
            (format!("design-{k}"), study.values(*k))
        }
    };
    let design = study.design_of(&values).map_err(|e| ExportError::Invalid {
        label: label.clone(),
        message: e.to_string(),
    })?;
    let out_dir = out
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let mut file = design.file;
    let base_dir = study.base.path.parent().unwrap_or(Path::new("."));
    file.name = Some(format!("{}-{label}", study.desc.name));
    file.description = Some(format!(
        "Design {label} of study {} ({}): {}.",
        study.desc.name,
        study.desc.path.display(),
        study
            .params
            .iter()
            .zip(&values)
            .map(|(p, v)| format!("{} = {v}", parameter_name(p)))
            .collect::<Vec<_>>()
            .join(", ")
    ));
    if let Some(u) = file.urdf.as_mut() {
        u.value.file = relative_to(&base_dir.join(&u.value.file), out_dir);
    }
    let scenes: Vec<String> = study
        .desc
        .scenes
        .iter()
        .map(|p| relative_to(p, out_dir))
        .collect();
    let eval = &study.eval;
    let tolerance = Some(ToleranceSetting(eval.tolerance));
    match file.requirements.as_mut() {
        Some(r) => {
            r.value.scenes = scenes;
            r.value.resolution = Some(eval.resolution);
            r.value.tolerance = tolerance;
            r.value.eps = Some(eval.eps);
        }
        None => {
            file.requirements = Some(serde_saphyr::Spanned::new(
                RequirementsSpec {
                    scenes,
                    resolution: Some(eval.resolution),
                    tolerance,
                    eps: Some(eval.eps),
                    figures: Vec::new(),
                },
                serde_saphyr::Location::UNKNOWN,
                serde_saphyr::Location::UNKNOWN,
            ))
        }
    }
    let text = serde_saphyr::to_string(&file).map_err(|e| ExportError::Yaml(e.to_string()))?;
    Ok(format!(
        "# Exported by `redarm export` from study {}; `redarm check` evaluates it as the study did.\n{text}",
        study.desc.name
    ))
}

/// The optimum's parameter values, in the study's order.
fn optimum_values(study: &Study, run_dir: &Path) -> Result<Vec<Value>, ExportError> {
    let path = run_dir.join("optimum.json");
    let shown = path.display().to_string();
    let no = |message: String| ExportError::NoOptimum {
        path: shown.clone(),
        message,
    };
    let text = std::fs::read_to_string(&path).map_err(|e| no(e.to_string()))?;
    let doc: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| no(format!("not an optimum file: {e}")))?;
    let row: Row = serde_json::from_value(doc["optimum"].clone())
        .map_err(|e| no(format!("no optimum row: {e}")))?;
    study
        .params
        .iter()
        .map(|p| {
            let name = parameter_name(p);
            row.parameters
                .get(name)
                .cloned()
                .ok_or_else(|| ExportError::ForeignOptimum {
                    path: shown.clone(),
                    name: name.to_string(),
                })
        })
        .collect()
}

/// `path` relative to directory `dir` (both made absolute), with `/` separators.
fn relative_to(path: &Path, dir: &Path) -> String {
    let abs = |p: &Path| std::fs::canonicalize(p).unwrap_or_else(|_| p.to_path_buf());
    let (p, d) = (abs(path), abs(dir));
    let pc: Vec<_> = p.components().collect();
    let dc: Vec<_> = d.components().collect();
    let common = pc.iter().zip(&dc).take_while(|(a, b)| a == b).count();
    let mut parts: Vec<String> = vec!["..".to_string(); dc.len() - common];
    parts.extend(
        pc[common..]
            .iter()
            .map(|c| c.as_os_str().to_string_lossy().into_owned()),
    );
    parts.join("/")
}
