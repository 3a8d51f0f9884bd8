//! The accuracy asked of the figures of merit: refinement stops when every error
//! estimate is within a [`Tolerance`] (or the node budget is spent).

/// A tolerance that cannot be read.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ToleranceError {
    #[error("expected a tolerance like 0.01 or 1%, got `{0}`")]
    NotANumber(String),
    #[error("a tolerance must be positive, got `{0}`")]
    NotPositive(String),
}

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
    pub fn parse(s: &str) -> Result<Tolerance, ToleranceError> {
        let t = s.trim();
        let (num, rel) = match t.strip_suffix('%') {
            Some(n) => (n.trim(), true),
            None => (t, false),
        };
        let v: f64 = num
            .parse()
            .map_err(|_| ToleranceError::NotANumber(s.to_string()))?;
        if !(v > 0.0) || !v.is_finite() {
            return Err(ToleranceError::NotPositive(s.to_string()));
        }
        Ok(if rel {
            Tolerance::Relative(v / 100.0)
        } else {
            Tolerance::Absolute(v)
        })
    }
}

/// Parse a tolerance option: [`Tolerance::parse`], or `none` (no refinement).
pub fn parse_tolerance(s: &str) -> Result<Option<Tolerance>, ToleranceError> {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tolerances_parse_and_print_back() {
        assert_eq!(Tolerance::parse("0.01"), Ok(Tolerance::Absolute(0.01)));
        assert_eq!(Tolerance::parse(" 2% "), Ok(Tolerance::Relative(0.02)));
        assert_eq!(parse_tolerance("none"), Ok(None));
        assert!(Tolerance::parse("-1").is_err());
        assert!(Tolerance::parse("x%").is_err());
        assert_eq!(Tolerance::Relative(0.02).to_string(), "2%");
        assert_eq!(Tolerance::Relative(0.02).length(3.0), 0.06);
    }
}
