//! Arguments shared by several commands, and the value parsers of the small argument
//! formats: lists of numbers, bounded numbers, thread counts.

use std::path::PathBuf;

use nalgebra::{Matrix3, Vector3};

use super::CliError;
use crate::model::Robot;

/// The robot a command works on.
#[derive(Debug, Clone, clap::Args)]
pub struct RobotArg {
    /// Design YAML or URDF (a URDF by its .urdf/.xml extension or a leading `<`).
    #[arg(value_name = "ROBOT")]
    pub robot: PathBuf,
    /// Tool link of a URDF chain (default: its only leaf link, or the design's
    /// `urdf.tip`).
    #[arg(long, value_name = "LINK")]
    pub tip: Option<String>,
}

/// The design a command evaluates.
#[derive(Debug, Clone, clap::Args)]
pub struct DesignArg {
    /// Design YAML (or a URDF: its chain with a position task).
    #[arg(value_name = "DESIGN")]
    pub design: PathBuf,
    /// Tool link of a URDF chain (default: its only leaf link, or the design's
    /// `urdf.tip`).
    #[arg(long, value_name = "LINK")]
    pub tip: Option<String>,
}

/// How hard the inverse-kinematics search tries (ik, selfmotion).
#[derive(Debug, Clone, clap::Args)]
pub struct StartsArgs {
    /// Most random starts after the home configuration (the closed form, where the arm
    /// has one, needs none).
    #[arg(long, default_value_t = 2000, value_name = "N")]
    pub starts: usize,
    /// Stop once this many random starts in a row found nothing new (0: try all
    /// --starts).
    #[arg(long, default_value_t = 64, value_name = "N")]
    pub patience: usize,
    /// Seed of the random starts (same seed, same output).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
}

impl StartsArgs {
    /// A complete self-motion search with these starts and seed.
    pub fn options(&self) -> crate::selfmotion::SearchOptions {
        crate::selfmotion::SearchOptions::complete_search(self.starts, self.patience, self.seed)
    }
}

/// Comma-separated finite numbers, as one argument (clap value parser: `value_parser =
/// numbers`).
#[derive(Debug, Clone, PartialEq)]
pub struct Numbers(pub Vec<f64>);

pub(super) fn numbers(text: &str) -> Result<Numbers, String> {
    crate::resolve::parse::numbers(text)
        .map(Numbers)
        .map_err(|e| e.to_string())
}

/// A value of `T` parsed from text, for clap (`value_parser = parsed::<T>`).
pub(super) fn parsed<T: std::str::FromStr>(text: &str) -> Result<T, String>
where
    T::Err: std::fmt::Display,
{
    text.parse::<T>().map_err(|e| e.to_string())
}

/// A finite number for which `ok` holds, `range` saying which (clap value parser), e.g.
/// `within("(0, 1]", |v| v > 0.0 && v <= 1.0)`.
pub(super) fn within(
    range: &'static str,
    ok: fn(f64) -> bool,
) -> impl Fn(&str) -> Result<f64, String> + Clone {
    move |text| {
        let v = text
            .trim()
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite() && ok(*v));
        v.ok_or_else(|| format!("expected a number in {range}"))
    }
}

/// A finite number > 0 (clap value parser).
pub(super) fn positive(text: &str) -> Result<f64, String> {
    within("(0, inf)", |v| v > 0.0)(text)
}

/// `X,Y` (planar) or `X,Y,Z` (spatial), metres, base frame.
pub fn point(robot: &Robot, p: &[f64]) -> Result<Vector3<f64>, CliError> {
    crate::task::point_of(robot.space, p).map_err(|e| CliError::Usage(format!("--point: {e}")))
}

/// `X,Y,ANGLE` (planar, angle about z in radians) or `X,Y,Z,ROLL,PITCH,YAW` (spatial,
/// URDF roll-pitch-yaw in radians).
pub fn pose(robot: &Robot, p: &[f64]) -> Result<(Vector3<f64>, Matrix3<f64>), CliError> {
    crate::task::pose_of(robot.space, p).map_err(|e| CliError::Usage(format!("--pose: {e}")))
}

/// Worker threads at most (`--threads`).
pub const MAX_THREADS: usize = 1024;

/// `--threads T`: 1 to [`MAX_THREADS`], refused before any pool is started.
pub(super) fn thread_count(text: &str) -> Result<usize, String> {
    match text.parse::<usize>() {
        Ok(t) if (1..=MAX_THREADS).contains(&t) => Ok(t),
        _ => Err(format!(
            "expected a thread count from 1 to {MAX_THREADS}, found `{text}`"
        )),
    }
}
