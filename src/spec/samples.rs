//! Sample files for `redarm kin` and `redarm dyn`: JSON, either an array of samples or an
//! object with a `samples` array (the layout of the reference files, whose other keys are
//! ignored). Each sample has `q` and optionally `v` and `a` (rad, rad/s, rad/s^2; m for
//! prismatic joints).

use std::path::Path;

use serde::Deserialize;

use super::error::{Located, Location, SpecError, read_text};

/// Largest |q| of a sample (rad or m), |v| (rad/s or m/s) and |a| (rad/s^2 or m/s^2).
pub const MAX_Q: f64 = 1e4;
pub const MAX_V: f64 = 1e4;
pub const MAX_A: f64 = 1e6;

/// One configuration with optional velocity and acceleration.
#[derive(Debug, Clone, Deserialize)]
pub struct Sample {
    pub q: Vec<f64>,
    #[serde(default)]
    pub v: Option<Vec<f64>>,
    #[serde(default)]
    pub a: Option<Vec<f64>>,
}

#[derive(Deserialize)]
#[serde(untagged)]
enum SampleFile {
    List(Vec<Sample>),
    Object { samples: Vec<Sample> },
}

/// Read samples and check that every vector has `dof` entries.
pub fn read_samples(path: &Path, dof: usize) -> Result<Vec<Sample>, SpecError> {
    let text = read_text(path)?;
    let value: serde_json::Value = serde_json::from_str(&text).map_err(|e| json_error(path, &e))?;
    let file: SampleFile = serde_json::from_value(value).map_err(|e| {
        SpecError::invalid(
            Location::start(path),
            format!("expected an array of samples {{\"q\": [...], \"v\": [...], \"a\": [...]}} or an object with a `samples` array: {e}"),
        )
    })?;
    let samples = match file {
        SampleFile::List(s) | SampleFile::Object { samples: s } => s,
    };
    for (i, s) in samples.iter().enumerate() {
        for (key, vec) in [("q", Some(&s.q)), ("v", s.v.as_ref()), ("a", s.a.as_ref())] {
            if let Some(vec) = vec
                && vec.len() != dof
            {
                return Err(SpecError::invalid(
                    Location::start(path),
                    format!(
                        "sample {i}: `{key}` has {} entries, the robot has {dof} joints",
                        vec.len()
                    ),
                ));
            }
            // Physical magnitudes only: beyond them the torques and poses overflow.
            let (max, unit) = match key {
                "q" => (MAX_Q, "rad or m"),
                "v" => (MAX_V, "rad/s or m/s"),
                _ => (MAX_A, "rad/s^2 or m/s^2"),
            };
            for (j, &x) in vec.into_iter().flatten().enumerate() {
                crate::model::range::magnitude(
                    x,
                    max,
                    false,
                    &format!("sample {i}: `{key}`[{j}]"),
                    unit,
                )
                .located(&Location::start(path))?;
            }
        }
    }
    Ok(samples)
}

fn json_error(path: &Path, e: &serde_json::Error) -> SpecError {
    SpecError::invalid(
        Location::new(path, e.line() as u64, e.column() as u64),
        format!("not valid JSON: {e}"),
    )
}

/// A sample with all three of q, v and a (for dynamics).
#[derive(Debug, Clone)]
pub struct MotionSample {
    pub q: Vec<f64>,
    pub v: Vec<f64>,
    pub a: Vec<f64>,
}

/// Read samples as [`read_samples`] does, each of which must also give `v` and `a`.
pub fn read_motion_samples(path: &Path, dof: usize) -> Result<Vec<MotionSample>, SpecError> {
    read_samples(path, dof)?
        .into_iter()
        .enumerate()
        .map(|(i, s)| match (s.v, s.a) {
            (Some(v), Some(a)) => Ok(MotionSample { q: s.q, v, a }),
            _ => Err(SpecError::invalid(
                Location::start(path),
                format!("sample {i}: dynamics needs `v` and `a` besides `q`"),
            )),
        })
        .collect()
}
