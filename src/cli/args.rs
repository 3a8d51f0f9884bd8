//! Arguments shared by several commands, and parsing of the small argument formats:
//! points, poses, byte sizes.

use std::path::PathBuf;

use nalgebra::{Matrix3, Vector3};

use super::CliError;
use crate::model::frame::rotation_rpy;
use crate::model::{Robot, Space};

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

/// The search report as one line of text.
pub fn search_line(r: &crate::selfmotion::SearchReport) -> String {
    match r.solver {
        crate::ik::Solver::ClosedForm(_) | crate::ik::Solver::Sweep(_) => {
            format!("  solver: {}", r.solver.name())
        }
        crate::ik::Solver::MultiStart => format!(
            "  solver: {} ({} starts; {} found by one start only, about {:.1} more may be missing)",
            r.solver.name(),
            r.starts,
            r.found_once,
            r.estimated_missing()
        ),
    }
}

/// Comma-separated finite numbers of flag `flag`.
pub(super) fn numbers(flag: &str, text: &str) -> Result<Vec<f64>, CliError> {
    text.split(',')
        .map(|t| {
            t.trim()
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| {
                    CliError::Usage(format!("{flag} {text}: `{t}` is not a finite number"))
                })
        })
        .collect()
}

/// `X,Y` (planar) or `X,Y,Z` (spatial), metres, base frame.
pub fn point(robot: &Robot, text: &str) -> Result<Vector3<f64>, CliError> {
    let v = numbers("--point", text)?;
    match (robot.space, v.as_slice()) {
        (Space::Planar, [x, y]) => Ok(Vector3::new(*x, *y, 0.0)),
        (Space::Spatial, [x, y, z]) => Ok(Vector3::new(*x, *y, *z)),
        (Space::Planar, _) => Err(CliError::Usage(format!(
            "--point {text}: a planar arm takes X,Y (metres), got {} numbers",
            v.len()
        ))),
        (Space::Spatial, _) => Err(CliError::Usage(format!(
            "--point {text}: a spatial arm takes X,Y,Z (metres), got {} numbers",
            v.len()
        ))),
    }
}

/// `X,Y,ANGLE` (planar, angle about z in radians) or `X,Y,Z,ROLL,PITCH,YAW` (spatial,
/// URDF roll-pitch-yaw in radians).
pub fn pose(robot: &Robot, text: &str) -> Result<(Vector3<f64>, Matrix3<f64>), CliError> {
    let v = numbers("--pose", text)?;
    match (robot.space, v.as_slice()) {
        (Space::Planar, [x, y, a]) => Ok((
            Vector3::new(*x, *y, 0.0),
            *nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), *a).matrix(),
        )),
        (Space::Spatial, [x, y, z, r, p, w]) => Ok((
            Vector3::new(*x, *y, *z),
            *rotation_rpy([*r, *p, *w]).to_rotation_matrix().matrix(),
        )),
        (Space::Planar, _) => Err(CliError::Usage(format!(
            "--pose {text}: a planar arm takes X,Y,ANGLE (metres, radians), got {} numbers",
            v.len()
        ))),
        (Space::Spatial, _) => Err(CliError::Usage(format!(
            "--pose {text}: a spatial arm takes X,Y,Z,ROLL,PITCH,YAW (metres, radians), got {} numbers",
            v.len()
        ))),
    }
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
