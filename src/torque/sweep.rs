//! Methods compared over moves of increasing length: for each length L, a straight move
//! of L (m) from the start's tool point toward the path's end point, with the path's
//! timing law and duration ([`TaskPath::line_toward_end`]), run by every method.

use super::{TorqueError, TorqueMethod, TorqueOptions, TorqueResult, solve};
use crate::kinematics::tool_pose;
use crate::model::Robot;
use crate::task::path::{PathError, TaskPath};

/// Moves per sweep at most.
pub const MAX_LENGTHS: usize = 1000;

/// One method along one move.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepRow {
    /// m.
    pub length: f64,
    pub method: TorqueMethod,
    pub result: Result<TorqueResult, TorqueError>,
}

/// Why a sweep cannot run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SweepError {
    #[error("expected 1 to {MAX_LENGTHS} lengths > 0 (m), found {count}")]
    Lengths { count: usize },
    #[error("path {path} ends where it starts: no direction to sweep along")]
    NoDirection { path: String },
    #[error("the move of {length} m: {source}")]
    Path {
        length: f64,
        #[source]
        source: PathError,
    },
}

/// Every method of `methods` along the move of each of `lengths` from `q0` (at rest
/// with joint velocity `qdot0`), in order: lengths outer, methods inner.
/// `progress(length)` is called after each length.
#[allow(clippy::too_many_arguments)]
pub fn sweep(
    robot: &Robot,
    path: &TaskPath,
    q0: &[f64],
    qdot0: &[f64],
    lengths: &[f64],
    methods: &[TorqueMethod],
    opts: &TorqueOptions,
    progress: &dyn Fn(f64),
) -> Result<Vec<SweepRow>, SweepError> {
    if lengths.is_empty() || lengths.len() > MAX_LENGTHS || lengths.iter().any(|&l| !(l > 0.0)) {
        return Err(SweepError::Lengths {
            count: lengths.len(),
        });
    }
    let start = tool_pose(&robot.chain, q0);
    let mut rows = Vec::with_capacity(lengths.len() * methods.len());
    for &length in lengths {
        let line = path
            .line_toward_end(robot, &start, length)
            .ok_or_else(|| SweepError::NoDirection {
                path: path.name.clone(),
            })?
            .map_err(|source| SweepError::Path { length, source })?;
        for &method in methods {
            let o = TorqueOptions {
                method,
                ..opts.clone()
            };
            rows.push(SweepRow {
                length,
                method,
                result: solve(robot, &line, q0, qdot0, &o),
            });
        }
        progress(length);
    }
    Ok(rows)
}
