//! Arguments shared by several commands, and parsing of the small argument formats:
//! points, poses, byte sizes.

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
    pub fn ik_options(&self) -> crate::ik::IkOptions {
        crate::ik::IkOptions {
            starts: self.starts,
            seed: self.seed,
            adaptive: (self.patience > 0).then_some(crate::ik::Adaptive {
                patience: self.patience,
            }),
            ..crate::ik::IkOptions::default()
        }
    }
}

/// Comma-separated finite numbers of flag `flag`.
pub(super) fn numbers(flag: &str, text: &str) -> Result<Vec<f64>, CliError> {
    crate::resolve::parse::numbers(text).map_err(|e| CliError::Usage(format!("{flag} {text}: {e}")))
}

/// A value of `T` parsed from text, for clap (`value_parser = parsed::<T>`).
pub(super) fn parsed<T: std::str::FromStr>(text: &str) -> Result<T, String>
where
    T::Err: std::fmt::Display,
{
    text.parse::<T>().map_err(|e| e.to_string())
}

fn number_in(text: &str, ok: impl Fn(f64) -> bool, expected: &str) -> Result<f64, String> {
    match text.trim().parse::<f64>() {
        Ok(v) if ok(v) => Ok(v),
        _ => Err(format!("expected {expected}")),
    }
}

/// A finite number > 0 (clap value parser).
pub(super) fn positive(text: &str) -> Result<f64, String> {
    number_in(text, |v| v > 0.0 && v.is_finite(), "a number > 0")
}

/// A finite number >= 0 (clap value parser).
pub(super) fn non_negative(text: &str) -> Result<f64, String> {
    number_in(text, |v| v >= 0.0 && v.is_finite(), "a number >= 0")
}

/// A feedback gain in [0, 1e6] (clap value parser).
pub(super) fn gain(text: &str) -> Result<f64, String> {
    number_in(text, |v| (0.0..=1e6).contains(&v), "a gain in [0, 1e6]")
}

/// A relative integration tolerance in (0, 0.01) (clap value parser).
pub(super) fn rtol(text: &str) -> Result<f64, String> {
    number_in(text, |v| v > 0.0 && v < 1e-2, "a tolerance in (0, 0.01)")
}

/// A control step in (0, 1] s (clap value parser).
pub(super) fn control_step(text: &str) -> Result<f64, String> {
    number_in(text, |v| v > 0.0 && v <= 1.0, "a step in (0, 1] s")
}

/// `X,Y` (planar) or `X,Y,Z` (spatial), metres, base frame.
pub fn point(robot: &Robot, text: &str) -> Result<Vector3<f64>, CliError> {
    crate::task::point_of(robot.space, &numbers("--point", text)?)
        .map_err(|e| CliError::Usage(format!("--point {text}: {e}")))
}

/// `X,Y,ANGLE` (planar, angle about z in radians) or `X,Y,Z,ROLL,PITCH,YAW` (spatial,
/// URDF roll-pitch-yaw in radians).
pub fn pose(robot: &Robot, text: &str) -> Result<(Vector3<f64>, Matrix3<f64>), CliError> {
    crate::task::pose_of(robot.space, &numbers("--pose", text)?)
        .map_err(|e| CliError::Usage(format!("--pose {text}: {e}")))
}

/// A byte count: a number with an optional K, M, G or T suffix (powers of 1024).
pub fn bytes(text: &str) -> Result<u64, CliError> {
    let t = text.trim();
    let (digits, scale) = match t.chars().last().map(|c| c.to_ascii_uppercase()) {
        Some('K') => (&t[..t.len() - 1], 1u64 << 10),
        Some('M') => (&t[..t.len() - 1], 1 << 20),
        Some('G') => (&t[..t.len() - 1], 1 << 30),
        Some('T') => (&t[..t.len() - 1], 1 << 40),
        _ => (t, 1),
    };
    digits
        .trim()
        .parse::<f64>()
        .ok()
        .filter(|v| v.is_finite() && *v >= 0.0)
        .map(|v| (v * scale as f64) as u64)
        .ok_or_else(|| {
            CliError::Usage(format!(
                "--max-memory {text}: expected a byte count such as 512M or 4G"
            ))
        })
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
