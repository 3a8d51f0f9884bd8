//! Build a planar 3R arm in code, put a wall in front of it, evaluate its figures of
//! merit, and follow a task path around the wall with a local redundancy resolution:
//! the library without any file or the command line.
//!
//!     cargo run --release --example arm_in_code

use nalgebra::Vector3;
use redarm::collision::{Obstacle, Obstacles, PlanarShape, Scene, planar_pose};
use redarm::fom::{self, EvalOptions, Tolerance};
use redarm::kinematics::tool_pose;
use redarm::model::{RobotBuilder, Space};
use redarm::resolve::track::{TrackOptions, track};
use redarm::resolve::{Method, Objectives, Options};
use redarm::task::path::{Law, PathDef, TaskPath};
use redarm::task::{Goal, TaskScratch, measures};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let robot = RobotBuilder::planar(&[1.0, 1.0, 1.0])
        .name("3r-in-code")
        .limits_deg(0, -170.0, 170.0)
        .home(&[
            0.0,
            std::f64::consts::FRAC_PI_2,
            -std::f64::consts::FRAC_PI_2,
        ])
        .build()?;

    // Singularity measures of the position task at home (linear rows scaled by 1/L).
    let goal = Goal::for_task(&robot, Vector3::zeros(), None);
    let mut scratch = TaskScratch::new(&robot, &goal);
    let m = measures(&robot, &robot.home, &mut scratch);
    println!(
        "{}: sigma_min at home {:.4}, manipulability {:.4}",
        robot.name, m.sigma_min, m.manipulability
    );

    // A wall 0.2 m thick and 2 m long centred at x = 1.6 m, 5 mm of margin.
    let wall = Obstacle::new(
        "wall",
        PlanarShape::rectangle([0.2, 2.0])?,
        planar_pose(1.6, 0.0, 0.0),
    )?
    .with_margin(0.005)?;
    let scene = Scene::new(Space::Planar, Obstacles::Planar(vec![wall]))?;
    let opts = EvalOptions {
        resolution: 33,
        tolerance: Some(Tolerance::Relative(0.01)),
        ..EvalOptions::default()
    };
    let e = fom::evaluate(&robot, &scene, &opts, &|_, _| {})?;
    let f = &e.figures;
    println!(
        "W0      {:.4} ± {:.4} m^2 (closed form 9 pi = {:.4})",
        f.w0.value,
        f.w0.error,
        9.0 * std::f64::consts::PI
    );
    println!("W_free  {:.4} ± {:.4} m^2", f.w_free.value, f.w_free.error);
    for o in &f.obstacles {
        println!(
            "behind {}: {:.4} ± {:.4} m^2, up to {:.4} m deep",
            o.name,
            o.reach_behind_area.value,
            o.reach_behind_area.error,
            o.reach_behind_depth.value
        );
    }

    // From the home tool point (2, 1) over the wall's top end and down behind it, in
    // 2 s, resolved in the null space away from the wall.
    let path = PathDef::new("over-the-wall", Law::Quintic, 2.0)
        .polyline(&[&[1.4, 1.5], &[2.0, 1.2]])
        .spline(&[&[2.2, 0.6]]);
    let path = TaskPath::new(&path, &robot, &tool_pose(&robot.chain, &robot.home))?;
    let opts = TrackOptions {
        resolve: Options {
            method: Method::Nullspace,
            objectives: Objectives {
                joint_limits: 1.0,
                clearance: 1.0,
                ..Objectives::default()
            },
            ..Options::default()
        },
        ..TrackOptions::default()
    };
    let r = track(&robot, &path, &robot.home, &opts, Some(&scene))?;
    println!(
        "{} along {} ({:.3} m): {}, cost {:.4} rad^2/s, min clearance {:.4} m, max tracking error {:.1e} m",
        robot.name,
        path.name,
        path.length,
        r.status.name(),
        r.cost,
        r.min_clearance.unwrap_or(f64::NAN),
        r.max_position_error
    );
    Ok(())
}
