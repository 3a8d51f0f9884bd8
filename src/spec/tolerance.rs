//! The accuracy a user asks of the figures of merit (`--tolerance`, a study's
//! `evaluation.tolerance`, a design's `requirements.tolerance`).

/// How accurate the reported measures must be: refinement stops when every error
/// estimate is at most this (or the node budget is spent).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Tolerance {
    /// In each figure's own unit (m^2 or m^3 for measures, m for depths).
    Absolute(f64),
    /// A fraction of W0's measure (for measures) and of the reach (for depths).
    Relative(f64),
}

impl Tolerance {
    /// The tolerance of a length (m) for an arm of `reach` (m).
    pub fn length(self, reach: f64) -> f64 {
        match self {
            Tolerance::Absolute(t) => t,
            Tolerance::Relative(r) => r * reach,
        }
    }

    /// Parse `0.01` (absolute) or `1%` (relative).
    pub fn parse(s: &str) -> Result<Tolerance, String> {
        let t = s.trim();
        let (num, rel) = match t.strip_suffix('%') {
            Some(n) => (n.trim(), true),
            None => (t, false),
        };
        let v: f64 = num
            .parse()
            .map_err(|_| format!("expected a tolerance like 0.01 or 1%, got `{s}`"))?;
        if !(v > 0.0) || !v.is_finite() {
            return Err(format!("a tolerance must be positive, got `{s}`"));
        }
        Ok(if rel {
            Tolerance::Relative(v / 100.0)
        } else {
            Tolerance::Absolute(v)
        })
    }
}

/// Parse a tolerance option: [`Tolerance::parse`], or `none` (no refinement).
pub fn parse_tolerance(s: &str) -> Result<Option<Tolerance>, String> {
    if s.trim().eq_ignore_ascii_case("none") {
        return Ok(None);
    }
    Tolerance::parse(s).map(Some)
}

impl std::fmt::Display for Tolerance {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Tolerance::Absolute(v) => write!(f, "{v}"),
            Tolerance::Relative(v) => write!(f, "{}%", v * 100.0),
        }
    }
}

/// A tolerance setting as written in a file or on the command line: a tolerance, or
/// `none` (no refinement). Parsed once, where it is read.
#[derive(Debug, Clone, Copy, PartialEq, serde::Deserialize, serde::Serialize)]
#[serde(try_from = "String", into = "String")]
pub struct ToleranceSetting(pub Option<Tolerance>);

impl TryFrom<String> for ToleranceSetting {
    type Error = String;
    fn try_from(s: String) -> Result<Self, String> {
        parse_tolerance(&s).map(ToleranceSetting)
    }
}

impl std::str::FromStr for ToleranceSetting {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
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
