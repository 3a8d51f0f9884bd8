//! The physical ranges every input value must sit in, checked where each value is read
//! (with its location) so that an absurd number is refused before any computation sees
//! it. Bounds are generous (a robot cell is metres, not kilometres); a value beyond them
//! is a unit mistake or a typo. To model beyond them, scale the units.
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

use super::error::{Location, SpecError};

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

fn refuse(location: &Location, what: &str, v: f64, expected: &str) -> SpecError {
    SpecError::invalid(
        location.clone(),
        format!("{what} is {}: expected {expected}", compact(v)),
    )
}

/// A length or size: finite, in [1e-6, 1e4] m.
pub fn length(v: f64, what: &str, location: &Location) -> Result<f64, SpecError> {
    if (MIN_LENGTH..=MAX_LENGTH).contains(&v) {
        Ok(v)
    } else {
        Err(refuse(
            location,
            what,
            v,
            &format!("a length from {MIN_LENGTH:e} m to {MAX_LENGTH:e} m"),
        ))
    }
}

/// A radius or margin: finite, in [0, 1e4] m.
pub fn thickness(v: f64, what: &str, location: &Location) -> Result<f64, SpecError> {
    if (0.0..=MAX_LENGTH).contains(&v) {
        Ok(v)
    } else {
        Err(refuse(
            location,
            what,
            v,
            &format!("a length from 0 to {MAX_LENGTH} m"),
        ))
    }
}

/// A coordinate: finite, within 1e4 m of the origin.
pub fn coordinate(v: f64, what: &str, location: &Location) -> Result<f64, SpecError> {
    if v.abs() <= MAX_LENGTH {
        Ok(v)
    } else {
        Err(refuse(
            location,
            what,
            v,
            &format!("a coordinate within {MAX_LENGTH} m of the origin"),
        ))
    }
}

/// Every coordinate of a point.
pub fn point(p: &[f64], what: &str, location: &Location) -> Result<(), SpecError> {
    for &v in p {
        coordinate(v, what, location)?;
    }
    Ok(())
}

/// An angle: finite, within 1e4 rad.
pub fn angle(v: f64, what: &str, location: &Location) -> Result<f64, SpecError> {
    if v.abs() <= MAX_ANGLE {
        Ok(v)
    } else {
        Err(refuse(
            location,
            what,
            v,
            &format!("an angle within {MAX_ANGLE} rad"),
        ))
    }
}

/// A value within `[-max, max]`, or unbounded (infinite) when `allow_infinite`.
pub fn magnitude(
    v: f64,
    max: f64,
    allow_infinite: bool,
    what: &str,
    unit: &str,
    location: &Location,
) -> Result<f64, SpecError> {
    if v.abs() <= max || (allow_infinite && v.is_infinite()) {
        Ok(v)
    } else {
        Err(refuse(
            location,
            what,
            v,
            &format!("a value within {max} {unit}"),
        ))
    }
}
