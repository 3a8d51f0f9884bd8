//! Sample files for `redarm kin` and `redarm dyn`: JSON, either an array of samples or an
//! object with a `samples` array (the layout of the reference files, whose other keys are
//! ignored). Each sample has `q` and optionally `v` and `a` (rad, rad/s, rad/s^2; m for
//! prismatic joints).

use std::path::Path;

use serde::Deserialize;

use super::error::{Location, SpecError, read_text};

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
