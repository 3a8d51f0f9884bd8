//! Typed study results: the header every results file starts with and one [`Row`] per
//! design, through serde. A row's [`Status`] is an enum, never a string to match.
//!
//! Units: parameters in their own units (m for lengths and radii, none for choices and
//! counts), `reach` and `total_length` in m, `mass` in kg, figures in the units the
//! header states (m^2 or m^3 for measures, m for depths, unit-free for dexterity).

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

/// How a design's evaluation ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum Status {
    /// Evaluated: figures and score are present.
    Ok,
    /// The parameter values do not make a valid design (see `reason`).
    Invalid,
    /// A valid design that breaks a constraint (see `reason`).
    Infeasible,
    /// The evaluation failed (see `reason`).
    Failed,
}

impl Status {
    pub fn name(&self) -> &'static str {
        match self {
            Status::Ok => "ok",
            Status::Invalid => "invalid",
            Status::Infeasible => "infeasible",
            Status::Failed => "failed",
        }
    }
}

/// A row's identity: a sampled design's index, or a label for designs the optimiser
/// made (`opt-12`, `optimum`).
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(untagged)]
pub enum RowId {
    Design(usize),
    Label(String),
}

impl std::fmt::Display for RowId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RowId::Design(i) => write!(f, "{i}"),
            RowId::Label(s) => f.write_str(s),
        }
    }
}

/// A parameter's value in one design.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Value {
    /// A joint count.
    Count(usize),
    /// A length or radius, m.
    Real(f64),
    /// A discrete choice by name (joint type, axis).
    Choice(String),
}

impl std::fmt::Display for Value {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Value::Count(n) => write!(f, "{n}"),
            Value::Real(x) => write!(f, "{x} m"),
            Value::Choice(c) => write!(f, "{c}"),
        }
    }
}

/// One design's results.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[non_exhaustive]
pub struct Row {
    pub index: RowId,
    pub parameters: BTreeMap<String, Value>,
    pub status: Status,
    /// Why the status is not `ok`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
    /// How far the tool gets from joint 1: link lengths plus prismatic strokes, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reach: Option<f64>,
    /// Sum of the link segment lengths (strokes not included), m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub total_length: Option<f64>,
    /// Total link mass, kg.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mass: Option<f64>,
    /// Figure values by column name.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub figures: BTreeMap<String, f64>,
    /// Error estimates of the figures, same columns and units.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub errors: BTreeMap<String, f64>,
    /// The objective: the weighted sum of the figures (maximised).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub score: Option<f64>,
    /// The error estimate of the score (weights times figure errors, summed).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub score_error: Option<f64>,
    /// For an infeasible optimiser candidate: how far it breaks its constraints, as the
    /// sum of each broken bound's relative excess (unit-free).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub violation: Option<f64>,
}

impl Row {
    /// A row with the given identity and parameters, status `status` and nothing else.
    pub fn new(index: RowId, parameters: BTreeMap<String, Value>, status: Status) -> Self {
        Self {
            index,
            parameters,
            status,
            reason: None,
            reach: None,
            total_length: None,
            mass: None,
            figures: BTreeMap::new(),
            errors: BTreeMap::new(),
            score: None,
            score_error: None,
            violation: None,
        }
    }

    pub fn is_ok(&self) -> bool {
        self.status == Status::Ok
    }

    /// The sampled design's index (None for the optimiser's rows).
    pub fn design(&self) -> Option<usize> {
        match self.index {
            RowId::Design(i) => Some(i),
            RowId::Label(_) => None,
        }
    }

    /// The score, or minus infinity for a row that has none (ranks last).
    pub fn score_or_worst(&self) -> f64 {
        self.score.unwrap_or(f64::NEG_INFINITY)
    }
}

/// A figure column of the results: its name and unit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Column {
    pub name: String,
    /// `m`, `m^2`, `m^3`, `kg` or `1` (unit-free).
    pub unit: String,
}

/// A parameter of the study as the results describe it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParameterColumn {
    pub name: String,
    /// `m` for lengths and radii, `1` for counts and choices.
    pub unit: String,
    /// The choices of a discrete parameter, in order (empty for a continuous one).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub choices: Vec<String>,
}

/// One objective term.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectiveTerm {
    pub column: String,
    pub weight: f64,
}

/// One Pareto axis.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParetoAxis {
    pub column: String,
    /// `max` or `min`.
    pub sense: String,
    /// The hypervolume's reference value, in the figure's units (absent: the worst
    /// value among the feasible designs).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reference: Option<f64>,
}

impl ParetoAxis {
    /// +1 for `max`, -1 for `min`: the factor that makes larger better.
    pub fn sign(&self) -> f64 {
        if self.sense == "min" { -1.0 } else { 1.0 }
    }
}

/// The first line of every results and journal file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Header {
    pub study: String,
    /// FNV-1a of the study, base design and scene files.
    pub fingerprint: String,
    pub designs: usize,
    pub parameters: Vec<ParameterColumn>,
    pub figures: Vec<Column>,
    pub objective: Vec<ObjectiveTerm>,
    pub pareto: Vec<ParetoAxis>,
    /// `K/N` in a shard's journal (absent from results files).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shard: Option<String>,
}

impl Header {
    pub fn parameter_names(&self) -> Vec<String> {
        self.parameters.iter().map(|p| p.name.clone()).collect()
    }

    pub fn figure_names(&self) -> Vec<String> {
        self.figures.iter().map(|f| f.name.clone()).collect()
    }

    /// The unit of a figure column (empty if unknown).
    pub fn unit_of(&self, column: &str) -> &str {
        self.figures
            .iter()
            .find(|f| f.name == column)
            .map_or("", |f| f.unit.as_str())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_round_trip_and_refuse_unknown_fields() {
        let mut params = BTreeMap::new();
        params.insert("l1".to_string(), Value::Real(1.0));
        params.insert("n".to_string(), Value::Count(4));
        params.insert("t3".to_string(), Value::Choice("prismatic".into()));
        let mut row = Row::new(RowId::Design(7), params, Status::Ok);
        row.score = Some(1.5);
        row.figures.insert("w0".into(), 2.0);
        let text = serde_json::to_string(&row).unwrap();
        let back: Row = serde_json::from_str(&text).unwrap();
        assert_eq!(back, row);
        assert!(text.contains("\"status\":\"ok\""));
        let label = Row::new(
            RowId::Label("optimum".into()),
            BTreeMap::new(),
            Status::Failed,
        );
        let back: Row = serde_json::from_str(&serde_json::to_string(&label).unwrap()).unwrap();
        assert_eq!(back.index, RowId::Label("optimum".into()));
        assert!(
            serde_json::from_str::<Row>(r#"{"index":1,"parameters":{},"status":"ok","bogus":1}"#)
                .is_err()
        );
        assert!(
            serde_json::from_str::<Row>(r#"{"index":1,"parameters":{},"status":"fine"}"#).is_err()
        );
    }
}
