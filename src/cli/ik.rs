//! `redarm ik`: every distinct inverse-kinematics solution found for a point or a pose
//! (for a redundant goal, one per self-motion component); `redarm selfmotion`: the
//! self-motion set at a point or pose, component by component.

use std::path::PathBuf;
use std::process::ExitCode;

use super::args::{DesignArg, RobotArg, StartsArgs, point, pose, search_line};
use super::{CliError, load, output};
use crate::model::{JointKind, Robot, Task};
use crate::report::{IkReport, SelfMotionReport};
use crate::selfmotion::{self, SearchOptions, SearchScratch};
use crate::task::Goal;

#[derive(Debug, clap::Args)]
pub struct IkArgs {
    #[command(flatten)]
    pub robot: RobotArg,
    /// Tool position X,Y (planar) or X,Y,Z (spatial), m; the task's fixed orientation
    /// applies.
    #[arg(long, allow_hyphen_values = true, value_name = "X,Y[,Z]")]
    pub point: Option<String>,
    /// Tool pose X,Y,ANGLE (planar) or X,Y,Z,ROLL,PITCH,YAW (spatial), m and rad.
    #[arg(long, allow_hyphen_values = true, value_name = "POSE")]
    pub pose: Option<String>,
    #[command(flatten)]
    pub search: StartsArgs,
    /// Print one JSON document instead of a table.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, clap::Args)]
pub struct SelfMotionArgs {
    #[command(flatten)]
    pub design: DesignArg,
    /// Tool position X,Y (planar) or X,Y,Z (spatial), m; the task's orientation (fixed,
    /// or the home one for a full-pose task) applies.
    #[arg(long, allow_hyphen_values = true, value_name = "X,Y[,Z]")]
    pub point: Option<String>,
    /// Tool pose X,Y,ANGLE (planar) or X,Y,Z,ROLL,PITCH,YAW (spatial), m and rad.
    #[arg(long, allow_hyphen_values = true, value_name = "POSE")]
    pub pose: Option<String>,
    /// Scene files (YAML) for the clearance along each component.
    #[arg(long = "obstacles", num_args = 1.., value_name = "SCENE")]
    pub obstacles: Vec<PathBuf>,
    #[command(flatten)]
    pub search: StartsArgs,
    /// Print one JSON document instead of a table.
    #[arg(long)]
    pub json: bool,
    /// SVG file for the self-motion plot.
    #[arg(long, value_name = "FILE")]
    pub svg: Option<PathBuf>,
}

/// The goal of `--point` (through `at_point`) or `--pose`, and the flag as given.
fn goal(
    robot: &Robot,
    at_point: Option<&str>,
    at_pose: Option<&str>,
    from_point: impl Fn(nalgebra::Vector3<f64>) -> Goal,
) -> Result<(Goal, String), CliError> {
    let goal = match (at_point, at_pose) {
        (Some(p), None) => (from_point(point(robot, p)?), format!("--point {p}")),
        (None, Some(p)) => {
            let (x, r) = pose(robot, p)?;
            (Goal::pose(robot.space, x, r), format!("--pose {p}"))
        }
        _ => {
            return Err(CliError::Usage(
                "give exactly one of --point or --pose".into(),
            ));
        }
    };
    if goal.0.dim() > robot.dof() {
        return Err(CliError::Usage(format!(
            "{}: the goal prescribes {} coordinates but the arm has only {} joints",
            goal.1,
            goal.0.dim(),
            robot.dof()
        )));
    }
    Ok(goal)
}

pub fn ik(a: &IkArgs) -> Result<ExitCode, CliError> {
    let robot = load(&a.robot.robot, a.robot.tip.as_deref())?;
    let (goal, _) = goal(&robot, a.point.as_deref(), a.pose.as_deref(), |x| {
        if robot.task == Task::Pose {
            eprintln!("note: the task is a full pose; --point solves for the position only");
            Goal::position(robot.space, x)
        } else {
            Goal::for_task(&robot, x, None)
        }
    })?;
    let opts = SearchOptions {
        ik: a.search.ik_options(),
        complete: true,
        ..SearchOptions::default()
    };
    let mut s = SearchScratch::new(&robot, &goal);
    let (sm, report) = selfmotion::search(&robot, &goal, &[&robot.home], &opts, &mut s);
    let solutions = selfmotion::checked_solutions(&sm, &report, &goal.position)
        .map_err(|e| CliError::Usage(e.to_string()))?;
    let r = IkReport::new(&robot, &goal, &sm, &report, &solutions);
    if a.json {
        output::print_json(&r)?;
        return Ok(ExitCode::SUCCESS);
    }
    let what = if r.redundancy == 0 {
        "posture"
    } else {
        "self-motion component"
    };
    let n = r.solutions.len();
    println!(
        "{}: {n} {what}{} for ({}) (r = {})",
        robot.name,
        if n == 1 { "" } else { "s" },
        goal.position
            .iter()
            .map(|v| v.to_string())
            .collect::<Vec<_>>()
            .join(", "),
        r.redundancy
    );
    if r.redundancy > 0 {
        println!(
            "  (r = {0}: each solution below is one configuration on a distinct {0}-dimensional self-motion component)",
            r.redundancy
        );
    }
    let unit = joint_units(&robot);
    for s in &r.solutions {
        let q: Vec<String> = s.q.iter().map(|v| format!("{v:8.4}")).collect();
        println!(
            "  {}: q [{}] ({unit})  sigma_min {:.4}",
            s.component,
            q.join(" "),
            s.sigma_min
        );
    }
    println!("{}", search_line(&report));
    Ok(ExitCode::SUCCESS)
}

/// `rad`, or each joint's unit when some are prismatic.
fn joint_units(robot: &Robot) -> String {
    let units: Vec<&str> = robot
        .chain
        .joints()
        .iter()
        .map(|j| match j.kind {
            JointKind::Prismatic => "m",
            JointKind::Revolute => "rad",
        })
        .collect();
    if units.iter().all(|u| *u == "rad") {
        "rad".to_string()
    } else {
        units.join(", ")
    }
}

pub fn selfmotion(a: &SelfMotionArgs) -> Result<ExitCode, CliError> {
    let robot = load(&a.design.design, a.design.tip.as_deref())?;
    let scene = super::eval::scene(&robot, &a.obstacles)?.1;
    let (goal, flag) = goal(&robot, a.point.as_deref(), a.pose.as_deref(), |x| {
        Goal::for_task(&robot, x, None)
    })?;
    let opts = SearchOptions {
        ik: a.search.ik_options(),
        complete: true,
        sample: selfmotion::SampleOptions {
            seed: a.search.seed,
            ..Default::default()
        },
        ..SearchOptions::default()
    };
    let mut s = SearchScratch::new(&robot, &goal);
    let (sm, report) = selfmotion::search(&robot, &goal, &[&robot.home], &opts, &mut s);
    if sm.is_empty() {
        return Err(CliError::Usage(format!(
            "{flag}: unreachable: no configuration within the joint limits reaches it"
        )));
    }
    let r = SelfMotionReport::new(&robot, &scene, &goal, &sm, &report, opts.trace.singular_eps);
    if a.json {
        output::print_json(&r)?;
    } else {
        print_components(&r);
        println!("{}", search_line(&report));
    }
    if let Some(path) = &a.svg {
        let title = format!("{}: self-motion at {:?}", robot.name, r.point);
        let svg = crate::report::plot::self_motion(&robot, &scene, &sm, &title)?;
        output::write_atomic(path, svg.as_bytes())?;
        eprintln!("wrote {}", path.display());
    }
    Ok(ExitCode::SUCCESS)
}

fn print_components(r: &SelfMotionReport) {
    println!(
        "{}: {} self-motion component{} at {:?} (r = {})",
        r.design,
        r.components,
        if r.components == 1 { "" } else { "s" },
        r.point,
        r.redundancy
    );
    for (k, c) in r.self_motion.iter().enumerate() {
        println!(
            "  {k}: {} points, closed {}, length {}, sigma_min {} .. {}, free fraction {:.3}, singular crossings {}",
            c.points,
            c.closed.unwrap_or(false),
            c.length.map_or("-".to_string(), |v| format!("{v:.4}")),
            serde_json::json!(c.sigma_min.min),
            serde_json::json!(c.sigma_min.max),
            c.free_fraction,
            c.singular_crossings.unwrap_or(0),
        );
    }
    if let Some(k) = r.closed_form_components {
        println!("  closed form (planar 3R): {k} components");
    }
}
