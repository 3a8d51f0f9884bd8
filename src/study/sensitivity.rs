//! Sensitivities: how much each figure (and the score) moves per metre of each continuous
//! parameter (lengths and radii), at a design, by central differences; and a tolerance
//! analysis of the score when every such parameter is off by a manufacturing tolerance.
//!
//! - **Steps:** `h = step * (max - min)` of each parameter's range, and `h/2` as the check.
//!   The figures are measured on a lattice with an error estimate `e`, so a difference
//!   over a step much smaller than the error would be noise: the step is a fair part of
//!   the range, and the derivative's error says how much of it is noise.
//! - **Derivative** `D(h) = (f(x + h) - f(x - h)) / 2h`, with the error
//!   `(e(x + h) + e(x - h)) / 2h` (the figures' errors) plus `4/3 |D(h) - D(h/2)|` (the
//!   truncation, as Richardson's estimate gives it for a step of `h`). The two steps are
//!   *consistent* when they differ by no more than the figures' errors allow.
//! - The designs at `x +- h` may leave the study's range or break a constraint: they are
//!   evaluated anyway (the derivative is of the figure, not of the feasible set). A design
//!   that cannot be built there has no derivative for that parameter (the reason is kept).
//! - **Tolerance analysis:** every continuous parameter off by at most `t` m. To first
//!   order the score lies within `S +- sum |dS/dp| t` (the worst case) and has the
//!   standard deviation `sqrt(sum (dS/dp t)^2 / 3)` when each error is uniform on
//!   `[-t, t]` and independent. The worst corner (each parameter moved by `t` against
//!   the score) is evaluated, and *agrees* when its score is the predicted worst within
//!   both evaluations' errors and the spread's own error.
//!
//! Units: parameters in m; a derivative in the figure's unit per m.

use std::collections::BTreeMap;
use std::path::Path;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::row::{Row, RowId, Status, Value};
use super::space;
use super::{Study, StudyError};
use crate::fom::EvalOptions;
use crate::spec::study::{ParameterSpec, SensitivitySpec};

/// The column name of the score among the derivatives.
pub const SCORE: &str = "score";

/// One figure's derivative with respect to one parameter.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Derivative {
    /// A figure column, or `score`.
    pub figure: String,
    /// The figure's unit per m (`m^2/m`, `1/m`).
    pub unit: String,
    /// At the step `h`.
    pub value: f64,
    pub error: f64,
    /// At the step `h/2` (the check).
    pub half_step: f64,
    /// The two steps differ by no more than the figures' errors allow.
    pub consistent: bool,
}

/// Every figure's derivative with respect to one parameter.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParameterSensitivity {
    pub parameter: String,
    /// The design's value, m.
    pub value: f64,
    /// The step h, m.
    pub step: f64,
    pub derivatives: Vec<Derivative>,
    /// Why there are none (a design at x +- h that cannot be built or evaluated).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
}

/// The score of a design whose every continuous parameter is off by the tolerance.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ToleranceAnalysis {
    /// m, every length and radius.
    pub tolerance: f64,
    pub score: f64,
    pub score_error: f64,
    /// First-order worst case: `sum |dS/dp| t`.
    pub worst_spread: f64,
    /// Its error: `sum err(dS/dp) t`.
    pub worst_spread_error: f64,
    /// First-order standard deviation for independent errors uniform on [-t, t].
    pub standard_deviation: f64,
    /// The parameters of the worst corner.
    pub corner: BTreeMap<String, Value>,
    /// Predicted: score - worst_spread.
    pub predicted: f64,
    /// Evaluated at the corner.
    pub evaluated: f64,
    pub evaluated_error: f64,
    pub agrees: bool,
}

/// The sensitivities at one design.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sensitivities {
    /// `optimum`, or a Pareto point's design.
    pub design: RowId,
    pub parameters: BTreeMap<String, Value>,
    /// The evaluations' coarsest level (nodes per axis).
    pub resolution: usize,
    pub by_parameter: Vec<ParameterSensitivity>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tolerance: Option<ToleranceAnalysis>,
}

/// The sensitivities of a run (`sensitivity.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensitivityReport {
    /// The step as a fraction of each parameter's range.
    pub step: f64,
    /// The manufacturing tolerance, m.
    pub tolerance: f64,
    /// The optimum first (when the study has an optimiser), then the Pareto points.
    pub designs: Vec<Sensitivities>,
}

fn per_m(unit: &str) -> String {
    match unit {
        "" | "1" => "1/m".into(),
        u => format!("{u}/m"),
    }
}

/// The value with parameter `i` moved by `dx` (m).
fn moved(values: &[Value], i: usize, dx: f64) -> Vec<Value> {
    let mut v = values.to_vec();
    if let Value::Real(x) = v[i] {
        v[i] = Value::Real(x + dx);
    }
    v
}

fn usable(r: &Row) -> bool {
    matches!(r.status, Status::Ok | Status::Infeasible) && r.score.is_some()
}

/// The sensitivities at the design `values` (scored `row` at `eval`), with the tolerance
/// analysis when `tolerance` is given.
pub fn at(
    study: &Study,
    design: RowId,
    values: &[Value],
    row: &Row,
    eval: &EvalOptions,
    spec: &SensitivitySpec,
    tolerance: bool,
) -> Sensitivities {
    let header = study.header();
    let columns: Vec<(String, String)> = header
        .figures
        .iter()
        .map(|c| (c.name.clone(), c.unit.clone()))
        .chain(std::iter::once((SCORE.to_string(), String::new())))
        .collect();
    let continuous: Vec<(usize, f64)> = study
        .params
        .iter()
        .enumerate()
        .filter_map(|(i, p)| match p {
            ParameterSpec::Length { min, max, .. } | ParameterSpec::Radius { min, max, .. } => {
                let range = max - min;
                (range > 0.0).then_some((i, spec.step * range))
            }
            _ => None,
        })
        .collect();
    // Four designs per parameter: x + h, x - h, x + h/2, x - h/2.
    let jobs: Vec<(usize, Vec<Value>)> = continuous
        .iter()
        .enumerate()
        .flat_map(|(k, &(i, h))| {
            [h, -h, h / 2.0, -h / 2.0]
                .into_iter()
                .map(move |dx| (k, moved(values, i, dx)))
        })
        .collect();
    let rows: Vec<Row> = jobs
        .par_iter()
        .enumerate()
        .map(|(j, (_, v))| {
            study.evaluate_candidate(RowId::Label(format!("sensitivity-{j}")), v, eval)
        })
        .collect();
    let get = |r: &Row, c: &str| -> Option<(f64, f64)> {
        if c == SCORE {
            Some((r.score?, r.score_error.unwrap_or(0.0)))
        } else {
            Some((*r.figures.get(c)?, r.errors.get(c).copied().unwrap_or(0.0)))
        }
    };
    let by_parameter: Vec<ParameterSensitivity> = continuous
        .iter()
        .enumerate()
        .map(|(k, &(i, h))| {
            let name = space::parameter_name(&study.params[i]).to_string();
            let x = match values[i] {
                Value::Real(x) => x,
                _ => f64::NAN,
            };
            let four = &rows[4 * k..4 * k + 4];
            let mut out = ParameterSensitivity {
                parameter: name,
                value: x,
                step: h,
                derivatives: Vec::new(),
                reason: None,
            };
            if let Some(bad) = four.iter().find(|r| !usable(r)) {
                out.reason = Some(format!(
                    "the design at {} = {:.6} m: {}",
                    out.parameter,
                    match &bad.parameters.get(&out.parameter) {
                        Some(Value::Real(v)) => *v,
                        _ => f64::NAN,
                    },
                    bad.reason.as_deref().unwrap_or(bad.status.name())
                ));
                return out;
            }
            for (c, unit) in &columns {
                let vals: Option<Vec<(f64, f64)>> = four.iter().map(|r| get(r, c)).collect();
                let Some(v) = vals else { continue };
                let d1 = (v[0].0 - v[1].0) / (2.0 * h);
                let d2 = (v[2].0 - v[3].0) / h;
                let noise1 = (v[0].1 + v[1].1) / (2.0 * h);
                let noise2 = (v[2].1 + v[3].1) / h;
                out.derivatives.push(Derivative {
                    figure: c.clone(),
                    unit: per_m(unit),
                    value: d1,
                    error: noise1 + 4.0 / 3.0 * (d1 - d2).abs(),
                    half_step: d2,
                    consistent: (d1 - d2).abs() <= noise1 + noise2,
                });
            }
            out
        })
        .collect();
    let tolerance = (tolerance && spec.tolerance > 0.0)
        .then(|| tolerance_analysis(study, values, row, eval, &continuous, &by_parameter, spec))
        .flatten();
    Sensitivities {
        design,
        parameters: study.parameters_of(values),
        resolution: eval.resolution,
        by_parameter,
        tolerance,
    }
}

fn tolerance_analysis(
    study: &Study,
    values: &[Value],
    row: &Row,
    eval: &EvalOptions,
    continuous: &[(usize, f64)],
    by_parameter: &[ParameterSensitivity],
    spec: &SensitivitySpec,
) -> Option<ToleranceAnalysis> {
    if continuous.is_empty() {
        return None;
    }
    let t = spec.tolerance;
    let (score, score_error) = (row.score?, row.score_error.unwrap_or(0.0));
    let mut corner = values.to_vec();
    let (mut spread, mut spread_error, mut variance) = (0.0, 0.0, 0.0);
    for ((i, _), p) in continuous.iter().zip(by_parameter) {
        let d = p.derivatives.iter().find(|d| d.figure == SCORE)?;
        spread += d.value.abs() * t;
        spread_error += d.error * t;
        variance += (d.value * t).powi(2) / 3.0;
        corner = moved(&corner, *i, -t * d.value.signum());
    }
    let worst = study.evaluate_candidate(RowId::Label("tolerance-corner".into()), &corner, eval);
    let (evaluated, evaluated_error) = (worst.score?, worst.score_error.unwrap_or(0.0));
    let predicted = score - spread;
    Some(ToleranceAnalysis {
        tolerance: t,
        score,
        score_error,
        worst_spread: spread,
        worst_spread_error: spread_error,
        standard_deviation: variance.sqrt(),
        corner: study.parameters_of(&corner),
        predicted,
        evaluated,
        evaluated_error,
        agrees: (evaluated - predicted).abs() <= evaluated_error + score_error + spread_error,
    })
}

/// The values of a row's parameters, in the study's order (None when one is missing).
pub fn values_of(study: &Study, row: &Row) -> Option<Vec<Value>> {
    study
        .params
        .iter()
        .map(|p| row.parameters.get(space::parameter_name(p)).cloned())
        .collect()
}

/// Write `sensitivity.json` into `dir`, atomically.
pub fn write(dir: &Path, r: &SensitivityReport) -> Result<(), StudyError> {
    super::write_json(dir, "sensitivity.json", r)
}

/// The `sensitivity.json` of a run directory; None when it has none.
pub fn read(dir: &Path) -> Result<Option<SensitivityReport>, StudyError> {
    super::read_json(dir, "sensitivity.json")
}
