//! The resolution options as text (`joint-limits=1,clearance=2`, `inertia`,
//! `1,0,-1:0.5`): parsed once into the typed options, for command lines and scripts.

use std::str::FromStr;

use super::{Constraint, Method, Objectives, Weights};

/// Text that is not an option of the expected form.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum ParseError {
    #[error("`{0}` is not a finite number")]
    Number(String),
    #[error("expected NAME=WEIGHT items, found `{0}`")]
    Item(String),
    #[error("unknown objective `{0}`: expected joint-limits, manipulability or clearance")]
    Objective(String),
    #[error("expected a1,...,an:b, found `{0}`")]
    Constraint(String),
    #[error(
        "unknown method `{0}`: expected one of pinv, dls, nullspace, wpinv, extended-jacobian, qp"
    )]
    Method(String),
}

/// A method by its name: `pinv`, `dls`, `nullspace`, `wpinv`, `extended-jacobian`, `qp`.
impl FromStr for Method {
    type Err = ParseError;
    fn from_str(name: &str) -> Result<Self, ParseError> {
        Method::ALL
            .into_iter()
            .find(|m| m.name() == name.trim())
            .ok_or_else(|| ParseError::Method(name.to_string()))
    }
}

/// Comma-separated finite numbers.
pub fn numbers(text: &str) -> Result<Vec<f64>, ParseError> {
    text.split(',')
        .map(|t| {
            t.trim()
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| ParseError::Number(t.trim().to_string()))
        })
        .collect()
}

/// `joint-limits=1,manipulability=2,clearance=1`: the weights named (the others 0).
impl FromStr for Objectives {
    type Err = ParseError;
    fn from_str(text: &str) -> Result<Self, ParseError> {
        let mut o = Objectives {
            joint_limits: 0.0,
            ..Objectives::default()
        };
        for item in text.split(',').filter(|s| !s.trim().is_empty()) {
            let (k, v) = item
                .split_once('=')
                .ok_or_else(|| ParseError::Item(item.to_string()))?;
            let v = numbers(v)?[0];
            match k.trim() {
                "joint-limits" => o.joint_limits = v,
                "manipulability" => o.manipulability = v,
                "clearance" => o.clearance = v,
                other => return Err(ParseError::Objective(other.to_string())),
            }
        }
        Ok(o)
    }
}

/// `inertia` (minimum kinetic energy) or joint weights `w1,w2,...`.
impl FromStr for Weights {
    type Err = ParseError;
    fn from_str(text: &str) -> Result<Self, ParseError> {
        match text.trim() {
            "inertia" => Ok(Weights::Inertia),
            w => numbers(w).map(Weights::Joints),
        }
    }
}

/// `a1,...,an:b`: the linear constraint a . q = b.
impl FromStr for Constraint {
    type Err = ParseError;
    fn from_str(text: &str) -> Result<Self, ParseError> {
        let (lhs, b) = text
            .split_once(':')
            .ok_or_else(|| ParseError::Constraint(text.to_string()))?;
        Ok(Constraint::Linear {
            a: numbers(lhs)?,
            b: numbers(b)?[0],
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn options_parse_and_refuse() {
        let o: Objectives = "manipulability=2, clearance=1".parse().unwrap();
        assert_eq!(
            (o.joint_limits, o.manipulability, o.clearance),
            (0.0, 2.0, 1.0)
        );
        assert!("speed=1".parse::<Objectives>().is_err());
        assert!("joint-limits".parse::<Objectives>().is_err());
        assert_eq!("inertia".parse::<Weights>().unwrap(), Weights::Inertia);
        assert_eq!(
            "1,2".parse::<Weights>().unwrap(),
            Weights::Joints(vec![1.0, 2.0])
        );
        assert_eq!(
            "1,0,-1:0.5".parse::<Constraint>().unwrap(),
            Constraint::Linear {
                a: vec![1.0, 0.0, -1.0],
                b: 0.5
            }
        );
        assert_eq!(numbers("1,nan"), Err(ParseError::Number("nan".into())));
        for m in Method::ALL {
            assert_eq!(m.name().parse::<Method>(), Ok(m));
        }
        assert!("pseudo".parse::<Method>().is_err());
    }
}
