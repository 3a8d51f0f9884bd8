//! The accuracy a user asks of the figures of merit as written (`--tolerance`, a study's
//! `evaluation.tolerance`, a design's `requirements.tolerance`): a
//! [`crate::fom::Tolerance`] or `none`.

pub use crate::fom::tolerance::{Tolerance, ToleranceError, parse_tolerance};

/// A tolerance setting as written in a file or on the command line: a tolerance, or
/// `none` (no refinement). Parsed once, where it is read.
#[derive(Debug, Clone, Copy, PartialEq, serde::Deserialize, serde::Serialize)]
#[serde(try_from = "String", into = "String")]
pub struct ToleranceSetting(pub Option<Tolerance>);

impl TryFrom<String> for ToleranceSetting {
    type Error = ToleranceError;
    fn try_from(s: String) -> Result<Self, ToleranceError> {
        parse_tolerance(&s).map(ToleranceSetting)
    }
}

impl std::str::FromStr for ToleranceSetting {
    type Err = ToleranceError;
    fn from_str(s: &str) -> Result<Self, ToleranceError> {
        parse_tolerance(s).map(ToleranceSetting)
    }
}

impl std::fmt::Display for ToleranceSetting {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.0 {
            Some(t) => t.fmt(f),
            None => f.write_str("none"),
        }
    }
}

impl From<ToleranceSetting> for String {
    fn from(t: ToleranceSetting) -> String {
        t.to_string()
    }
}
