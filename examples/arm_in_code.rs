//! Build a planar 3R arm in code, put a wall in front of it, and evaluate its figures of
//! merit: the library without any file or the command line.
//!
//!     cargo run --release --example arm_in_code

use nalgebra::{Isometry3, Vector3};
use redarm::collision::Scene;
use redarm::fom::{self, EvalOptions};
use redarm::model::RobotBuilder;
use redarm::spec::Location;
use redarm::spec::scene::{ObstacleDesc, PlanarShape, SceneDesc, SceneObstacles};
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

    // A wall 0.2 m thick and 2 m tall centred at x = 1.6 m, as a scene description.
    let here = Location::start(std::path::Path::new("<example>"));
    let wall = SceneDesc {
        name: "in-code".into(),
        path: "<example>".into(),
        obstacles: SceneObstacles::Planar(vec![ObstacleDesc {
            name: "wall".into(),
            shape: PlanarShape::Box {
                half_extents: [0.1, 1.0],
            },
            pose: Isometry3::translation(1.6, 0.0, 0.0),
            margin: 0.0,
            location: here,
        }]),
    };
    let scene = Scene::new(&[wall], robot.space)?;
    let opts = EvalOptions {
        resolution: 48,
        ..EvalOptions::default()
    };
    let e = fom::evaluate(&robot, &scene, &opts, &|_, _| {})?;
    let f = &e.figures;
    println!(
        "W0      {:.3} ± {:.3} m^2 (closed form 9 pi = {:.3})",
        f.w0.value,
        f.w0.error,
        9.0 * std::f64::consts::PI
    );
    println!("W_free  {:.3} ± {:.3} m^2", f.w_free.value, f.w_free.error);
    for o in &f.obstacles {
        println!(
            "behind {}: {:.3} ± {:.3} m^2, up to {:.3} m deep",
            o.name,
            o.reach_behind_area.value,
            o.reach_behind_area.error,
            o.reach_behind_depth.value
        );
    }
    Ok(())
}
