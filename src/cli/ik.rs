//! `redarm ik`: every distinct inverse-kinematics solution found for a point or a pose
//! (for a redundant goal, one per self-motion component); `redarm selfmotion`: the
//! self-motion set at a point or pose, component by component.

use std::path::PathBuf;
use std::process::ExitCode;

use super::args::{DesignArg, Numbers, RobotArg, StartsArgs, numbers, point, pose};
use super::{CliError, load, output};
use crate::model::{Robot, Task};
use crate::report::{IkReport, SelfMotionReport};
use crate::selfmotion::{self, HeldSearch, Hold, Lock};
use crate::task::Goal;

/// Where to solve: a point or a pose, and how hard to search.
#[derive(Debug, Clone, clap::Args)]
pub struct TargetArgs {
    /// Tool position X,Y (planar) or X,Y,Z (spatial), m, at the task's fixed orientation
    /// where it has one.
    #[arg(long, allow_hyphen_values = true, value_name = "X,Y[,Z]", value_parser = numbers)]
    pub point: Option<Numbers>,
    /// Tool pose X,Y,ANGLE (planar) or X,Y,Z,ROLL,PITCH,YAW (spatial), m and rad.
    #[arg(long, allow_hyphen_values = true, value_name = "POSE", value_parser = numbers)]
    pub pose: Option<Numbers>,
    /// Hold a joint at a value while solving (repeatable): JOINT is its 1-based index
    /// or its name, VALUE rad (or m). A seven-joint arm with one joint held under a full
    /// pose is solved in closed form (the general elimination where the remaining six
    /// have no geometric one).
    #[arg(long, value_name = "JOINT=VALUE", allow_hyphen_values = true, value_parser = lock_spec)]
    pub lock: Vec<LockSpec>,
    #[command(flatten)]
    pub search: StartsArgs,
    /// Print one JSON document instead of a table.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, clap::Args)]
pub struct IkArgs {
    #[command(flatten)]
    pub robot: RobotArg,
    #[command(flatten)]
    pub target: TargetArgs,
    /// Every posture at this arm angle (rad), for a seven-joint arm with a spherical
    /// shoulder and wrist (iiwa-like) under a full pose: the elbow's angle about the
    /// shoulder-wrist line, 0 with the elbow towards the first joint's axis, positive
    /// about shoulder -> wrist.
    #[arg(
        long,
        value_name = "RAD",
        allow_hyphen_values = true,
        conflicts_with = "lock"
    )]
    pub arm_angle: Option<f64>,
}

#[derive(Debug, clap::Args)]
pub struct SelfMotionArgs {
    #[command(flatten)]
    pub design: DesignArg,
    #[command(flatten)]
    pub target: TargetArgs,
    // Obstacles, for the clearance along each component.
    #[command(flatten)]
    pub scenes: super::eval::SceneArgs,
    /// SVG file for the self-motion plot.
    #[arg(long, value_name = "FILE")]
    pub svg: Option<PathBuf>,
}

/// A `--lock JOINT=VALUE` as written, before its joint is looked up on the arm.
#[derive(Debug, Clone, PartialEq)]
pub struct LockSpec {
    pub joint: String,
    pub value: f64,
}

fn lock_spec(text: &str) -> Result<LockSpec, String> {
    let (joint, value) = text.split_once('=').ok_or_else(|| {
        format!("expected JOINT=VALUE (an index or a name, then rad or m), found `{text}`")
    })?;
    let joint = joint.trim();
    if joint.is_empty() {
        return Err(format!(
            "expected a joint index or name before `=`, found `{text}`"
        ));
    }
    let value: f64 = value
        .trim()
        .parse()
        .ok()
        .filter(|v: &f64| v.is_finite())
        .ok_or_else(|| {
            format!(
                "expected a finite number after `=`, found `{}`",
                value.trim()
            )
        })?;
    Ok(LockSpec {
        joint: joint.to_string(),
        value,
    })
}

/// The locks of `specs` on `robot`: each joint by its 1-based index or its name.
fn resolve_locks(robot: &Robot, specs: &[LockSpec]) -> Result<Vec<Lock>, CliError> {
    let joints = robot.chain.joints();
    specs
        .iter()
        .map(|l| {
            let joint = match l.joint.parse::<usize>() {
                Ok(k) if (1..=joints.len()).contains(&k) => k - 1,
                Ok(k) => {
                    let n = joints.len();
                    return Err(CliError::Usage(format!(
                        "--lock {}: joint {k}: expected 1 to {n} (the arm has {n} joints)",
                        l.joint
                    )));
                }
                Err(_) => robot.joint_index(&l.joint).ok_or_else(|| {
                    let names: Vec<&str> = joints.iter().map(|j| j.name.as_str()).collect();
                    CliError::Usage(format!(
                        "--lock {}: no joint of that name; the joints are: {}",
                        l.joint,
                        names.join(", ")
                    ))
                })?,
            };
            Ok(Lock {
                joint,
                value: l.value,
            })
        })
        .collect()
}

/// What `t.lock` (and, for `ik`, `--arm-angle`) holds.
fn hold(robot: &Robot, t: &TargetArgs, arm_angle: Option<f64>) -> Result<Hold, CliError> {
    Ok(match arm_angle {
        Some(psi) => Hold::ArmAngle(psi),
        None if t.lock.is_empty() => Hold::Nothing,
        None => Hold::Joints(resolve_locks(robot, &t.lock)?),
    })
}

/// The self-motion search at `goal` holding `hold` (from the home configuration and
/// `t`'s starts); a hold that cannot be searched is a usage error naming its flag.
fn search(robot: &Robot, goal: &Goal, t: &TargetArgs, hold: &Hold) -> Result<HeldSearch, CliError> {
    selfmotion::search_holding(robot, goal, hold, &[&robot.home], &t.search.options()).map_err(
        |e| {
            let flag = match hold {
                Hold::ArmAngle(_) => "--arm-angle",
                _ => "--lock",
            };
            CliError::Usage(format!("{flag}: {e}"))
        },
    )
}

/// The goal of `--point` (through `from_point`) or `--pose`, and the flag.
fn goal(
    robot: &Robot,
    t: &TargetArgs,
    from_point: impl Fn(nalgebra::Vector3<f64>) -> Goal,
) -> Result<(Goal, &'static str), CliError> {
    let (goal, flag) = match (&t.point, &t.pose) {
        (Some(p), None) => (from_point(point(robot, &p.0)?), "--point"),
        (None, Some(p)) => {
            let (x, r) = pose(robot, &p.0)?;
            (Goal::pose(robot.space, x, r), "--pose")
        }
        _ => return Err(CliError::Usage("give one of --point or --pose".into())),
    };
    if goal.dim() > robot.dof() {
        let (n, dof) = (goal.dim(), robot.dof());
        let message =
            format!("{flag}: the goal prescribes {n} coordinates; the arm has {dof} joints");
        return Err(CliError::Usage(message));
    }
    Ok((goal, flag))
}

pub fn ik(a: &IkArgs) -> Result<ExitCode, CliError> {
    let robot = load(&a.robot.robot, a.robot.tip.as_deref())?;
    let (goal, _) = goal(&robot, &a.target, |x| {
        if robot.task == Task::Pose {
            eprintln!("note: the task is a full pose; --point solves for the position only");
            Goal::position(robot.space, x)
        } else {
            Goal::for_task(&robot, x, None)
        }
    })?;
    let hold = hold(&robot, &a.target, a.arm_angle)?;
    let found = search(&robot, &goal, &a.target, &hold)?;
    let r = IkReport::of_held(&robot, &goal, &found).map_err(|e| CliError::Usage(e.to_string()))?;
    output::print(&r, a.target.json)?;
    Ok(ExitCode::SUCCESS)
}

pub fn selfmotion(a: &SelfMotionArgs) -> Result<ExitCode, CliError> {
    let robot = load(&a.design.design, a.design.tip.as_deref())?;
    let scene = a.scenes.load(&robot)?;
    let (goal, flag) = goal(&robot, &a.target, |x| Goal::for_task(&robot, x, None))?;
    let opts = a.target.search.options();
    let hold = hold(&robot, &a.target, None)?;
    let HeldSearch {
        set: sm,
        report,
        locks,
        ..
    } = search(&robot, &goal, &a.target, &hold)?;
    if sm.is_empty() {
        return Err(CliError::Usage(format!(
            "{flag}: unreachable: no configuration within the joint limits reaches it"
        )));
    }
    let r = SelfMotionReport::new(&robot, &scene, &goal, &sm, &report, opts.trace.singular_eps)
        .with_locks(&robot, &locks);
    output::print(&r, a.target.json)?;
    if let Some(path) = &a.svg {
        let title = format!("{}: self-motion at {:?}", robot.name, r.point);
        let svg = crate::report::plot::self_motion(&robot, &scene, &sm, &title)?;
        output::write_atomic(path, svg.as_bytes())?;
        eprintln!("wrote {}", path.display());
    }
    Ok(ExitCode::SUCCESS)
}
