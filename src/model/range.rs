//! The physical ranges every value of a model must sit in, checked once where a value
//! enters (a builder, or a file adapter, which adds where the value is written) so that
//! an absurd number is refused before any computation sees it. Bounds are generous (a
//! robot cell is metres, not kilometres); a value beyond them is a unit mistake or a
//! typo. To model beyond them, scale the units.
//!
//! | quantity | range |
//! | --- | --- |
//! | lengths, sizes (link lengths, obstacle sizes, radii) | 1e-6 m to 1e4 m (radii and margins may be 0) |
//! | coordinates (origins, positions, offsets) | within 1e4 m of the origin |
//! | angles | within 1e4 rad |
//! | joint position limits | within 1e4 (rad or m) |
//! | speed limits | up to 1e6 (rad/s or m/s) |
//! | effort limits | up to 1e9 (N m or N) |
//! | masses | 0 to 1e6 kg |
//! | inertia entries | within 1e9 kg m^2 |
//! | gravity components | within 1e3 m/s^2 |

/// A value outside its physical range: what it is, the value, and what was expected.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{what} is {}: expected {expected}", compact(*.value))]
pub struct RangeError {
    /// What the value is (`the link length`, `joint `j2`: upper limit`).
    pub what: String,
    pub value: f64,
    /// The range it must be in, in words with units.
    pub expected: String,
}

pub const MIN_LENGTH: f64 = 1e-6;
pub const MAX_LENGTH: f64 = 1e4;
pub const MAX_ANGLE: f64 = 1e4;
pub const MAX_POSITION_LIMIT: f64 = 1e4;
pub const MAX_SPEED: f64 = 1e6;
pub const MAX_EFFORT: f64 = 1e9;
pub const MAX_MASS: f64 = 1e6;
pub const MAX_INERTIA: f64 = 1e9;
pub const MAX_GRAVITY: f64 = 1e3;

/// A number as written by a person: plain when moderate, else in exponent form.
fn compact(v: f64) -> String {
    if v == 0.0 || (1e-4..1e6).contains(&v.abs()) || !v.is_finite() {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

fn refuse(what: &str, value: f64, expected: String) -> RangeError {
    RangeError {
        what: what.to_string(),
        value,
        expected,
    }
}

/// A length or size: finite, in [1e-6, 1e4] m.
pub fn length(v: f64, what: &str) -> Result<f64, RangeError> {
    if (MIN_LENGTH..=MAX_LENGTH).contains(&v) {
        Ok(v)
    } else {
        Err(refuse(
            what,
            v,
            format!("a length from {MIN_LENGTH:e} m to {MAX_LENGTH:e} m"),
        ))
    }
}

/// A radius or margin: finite, in [0, 1e4] m.
pub fn thickness(v: f64, what: &str) -> Result<f64, RangeError> {
    if (0.0..=MAX_LENGTH).contains(&v) {
        Ok(v)
    } else {
        Err(refuse(
            what,
            v,
            format!("a length from 0 to {MAX_LENGTH} m"),
        ))
    }
}

/// A coordinate: finite, within 1e4 m of the origin.
pub fn coordinate(v: f64, what: &str) -> Result<f64, RangeError> {
    if v.abs() <= MAX_LENGTH {
        Ok(v)
    } else {
        Err(refuse(
            what,
            v,
            format!("a coordinate within {MAX_LENGTH} m of the origin"),
        ))
    }
}

/// Every coordinate of a point.
pub fn point(p: &[f64], what: &str) -> Result<(), RangeError> {
    for &v in p {
        coordinate(v, what)?;
    }
    Ok(())
}

/// An angle: finite, within 1e4 rad.
pub fn angle(v: f64, what: &str) -> Result<f64, RangeError> {
    if v.abs() <= MAX_ANGLE {
        Ok(v)
    } else {
        Err(refuse(what, v, format!("an angle within {MAX_ANGLE} rad")))
    }
}

/// A value within `[-max, max]`, or unbounded (infinite) when `allow_infinite`.
pub fn magnitude(
    v: f64,
    max: f64,
    allow_infinite: bool,
    what: &str,
    unit: &str,
) -> Result<f64, RangeError> {
    if v.abs() <= max || (allow_infinite && v.is_infinite()) {
        Ok(v)
    } else {
        Err(refuse(what, v, format!("a value within {max} {unit}")))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn out_of_range_values_say_what_was_expected() {
        assert_eq!(length(0.5, "l").unwrap(), 0.5);
        let e = length(-1.0, "the link length").unwrap_err();
        assert_eq!(
            e.to_string(),
            "the link length is -1: expected a length from 1e-6 m to 1e4 m"
        );
        assert!(coordinate(f64::NAN, "x").is_err());
        assert!(magnitude(f64::INFINITY, 1.0, true, "v", "m/s").is_ok());
        assert!(magnitude(f64::INFINITY, 1.0, false, "v", "m/s").is_err());
        assert_eq!(
            thickness(3e7, "r").unwrap_err().to_string(),
            "r is 3e7: expected a length from 0 to 10000 m"
        );
    }
}
