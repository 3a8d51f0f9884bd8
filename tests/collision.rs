//! The collision layer: distances against closed forms, the broad phase against brute
//! force, and the clearance gradient against finite differences.

mod common;

use nalgebra::Vector3;
use redarm::collision::{self, Scene};
use redarm::kinematics::Data;
use redarm::model::Robot;
use redarm::model::joint_space::{random_configuration, rng};
use redarm::spec::load_robot;
use redarm::spec::scene::SceneDesc;

fn scene_of(robot: &Robot, text: &str) -> Scene {
    let d = tempfile::tempdir().unwrap();
    let p = d.path().join("s.yaml");
    std::fs::write(&p, text).unwrap();
    redarm::spec::scene::scene(&[SceneDesc::read(&p).unwrap()], robot.space).unwrap()
}

/// A segment against a disc and a box: distance, witness points and normal in closed form.
#[test]
fn planar_distances_match_closed_forms() {
    let robot = load_robot(&common::repo("designs/planar-3r.yaml"), None).unwrap();
    let s = scene_of(
        &robot,
        "planar:\n  - name: disc\n    shape: { type: circle, radius: 0.5 }\n    pose: { xy: [1.0, 2.0] }\n  - name: block\n    shape: { type: box, size: [1.0, 0.4] }\n    pose: { xy: [3.0, 0.0], angle_deg: 90 }\n",
    );
    let (a, b) = (Vector3::new(0.0, 0.0, 0.0), Vector3::new(2.0, 0.0, 0.0));
    let p = s.capsule_proximity(0, &a, &b, 0.1, 10.0).unwrap();
    assert!((p.distance - (2.0 - 0.5 - 0.1)).abs() < 1e-9);
    assert!((p.on_link - Vector3::new(1.0, 0.1, 0.0)).norm() < 1e-9);
    assert!((p.on_obstacle - Vector3::new(1.0, 1.5, 0.0)).norm() < 1e-9);
    assert!((p.normal - Vector3::new(0.0, -1.0, 0.0)).norm() < 1e-9);
    // The block turned upright spans x in [2.8, 3.2]: the segment ends 0.8 short.
    let q = s.capsule_proximity(1, &a, &b, 0.0, 10.0).unwrap();
    assert!((q.distance - 0.8).abs() < 1e-9);
    // Penetration is negative.
    let r = s
        .capsule_proximity(1, &a, &Vector3::new(3.0, 0.0, 0.0), 0.0, 10.0)
        .unwrap();
    assert!(r.distance < 0.0);
    assert!(
        s.contains(0, &Vector3::new(1.2, 2.1, 0.0)) && !s.contains(0, &Vector3::new(1.6, 2.0, 0.0))
    );
    assert!(s.segment_meets(0, &a, &Vector3::new(2.0, 4.0, 0.0)));
    assert!(!s.segment_meets(0, &a, &Vector3::new(0.0, 4.0, 0.0)));
}

/// The branch-and-bound clearance equals the minimum over every pair computed directly.
#[test]
fn broad_phase_agrees_with_brute_force() {
    let robot = load_robot(&common::repo("designs/planar-3r.yaml"), None).unwrap();
    let descs = ["obstacles/wall.yaml", "obstacles/pillars.yaml"]
        .map(|f| SceneDesc::read(&common::repo(f)).unwrap());
    let scene = redarm::spec::scene::scene(&descs, robot.space).unwrap();
    let mut links = Data::new(&robot.chain);
    let radii: Vec<f64> = robot.chain.joints().iter().map(|j| j.radius).collect();
    let mut rng = rng(3);
    let mut q = vec![0.0; 3];
    for _ in 0..500 {
        random_configuration(&robot, &mut rng, &mut q);
        links.forward(&robot.chain, &q);
        let c = collision::clearance(&robot, &scene, &links, 100.0);
        let mut brute = f64::INFINITY;
        for (i, (a, b)) in links.segments().enumerate() {
            for (k, o) in scene.obstacles().iter().enumerate() {
                let p = scene.capsule_proximity(k, a, b, radii[i], 100.0).unwrap();
                brute = brute.min(p.distance - o.margin);
            }
        }
        assert!((c.value - brute).abs() < 1e-12, "{} vs {brute}", c.value);
        assert_eq!(c.is_free(), scene.is_free(&links.points, &radii));
        assert_eq!(c.is_free(), collision::is_free(&robot, &scene, &links));
    }
}

/// d clearance / dq from the witness point and normal equals central differences, for a
/// planar arm and for the Panda-like arm among spatial shapes (collision-free
/// configurations: penetration depth is not smooth where the deepest face changes).
#[test]
fn clearance_gradient_matches_finite_differences() {
    let cases = [
        (
            "designs/planar-3r.yaml",
            "obstacles/pillars.yaml",
            vec![0.3, 0.9, -0.4],
        ),
        (
            "designs/panda-like-7r.yaml",
            "obstacles/clutter.yaml",
            vec![0.4, 0.3, -0.2, -1.8, 0.1, 1.9, 0.5],
        ),
        (
            "designs/panda-like-7r.yaml",
            "obstacles/shelf.yaml",
            vec![0.3, -0.2, 0.2, -0.5, 0.1, 0.8, 0.3],
        ),
    ];
    for (design, scene_file, q) in cases {
        let robot = load_robot(&common::repo(design), None).unwrap();
        let scene = redarm::spec::scene::scene(
            &[SceneDesc::read(&common::repo(scene_file)).unwrap()],
            robot.space,
        )
        .unwrap();
        let mut s = Data::new(&robot.chain);
        let clearance = |q: &[f64], s: &mut Data| {
            s.forward(&robot.chain, q);
            collision::clearance(&robot, &scene, s, 10.0)
        };
        let c = clearance(&q, &mut s);
        assert!(c.link.is_some(), "{design}: nothing within the horizon");
        assert!(
            c.value > 0.0,
            "{design}: pick a collision-free configuration"
        );
        let mut grad = vec![0.0; robot.dof()];
        collision::clearance_gradient(&robot, &c, &s, &mut grad);
        let h = 1e-5;
        for j in 0..robot.dof() {
            let (mut qp, mut qm) = (q.clone(), q.clone());
            qp[j] += h;
            qm[j] -= h;
            let fp = clearance(&qp, &mut s).value;
            let fm = clearance(&qm, &mut s).value;
            let fd = (fp - fm) / (2.0 * h);
            assert!(
                (fd - grad[j]).abs() < 1e-4,
                "{design} joint {j}: {} vs {fd}",
                grad[j]
            );
        }
    }
}
