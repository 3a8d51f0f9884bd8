//! Fixtures for the unit tests: the shipped designs and scenes they need, built in
//! memory (the core's tests read no files). Each matches its file in `designs/`,
//! `obstacles/` or `tests/data/arms/` kinematically (lengths, limits, radii, home).

use crate::collision::{Obstacle, Obstacles, PlanarShape, Scene, planar_pose};
use crate::model::dh::{DhConvention, DhRow};
use crate::model::{Robot, RobotBuilder, Space, Task};

fn deg(v: f64) -> f64 {
    v.to_radians()
}

/// designs/planar-3r.yaml: three unit links, no position limits.
pub fn planar_3r() -> Robot {
    RobotBuilder::planar(&[1.0, 1.0, 1.0])
        .name("planar-3r")
        .rates(0, 3.0, 100.0)
        .rates(1, 3.0, 60.0)
        .rates(2, 3.0, 30.0)
        .home(&[0.0, deg(90.0), deg(-90.0)])
        .build()
        .unwrap()
}

/// designs/planar-4r.yaml: links 0.5, 0.4, 0.35, 0.25 m, outer joints within +-150 deg.
pub fn planar_4r() -> Robot {
    let mut b = RobotBuilder::planar(&[0.5, 0.4, 0.35, 0.25])
        .name("planar-4r")
        .limits(0, deg(-180.0), deg(180.0));
    for (j, r) in [0.03, 0.025, 0.02, 0.015].into_iter().enumerate() {
        b = b.radius(j, r);
        if j > 0 {
            b = b.limits(j, deg(-150.0), deg(150.0));
        }
    }
    b.home(&[0.0, deg(45.0), deg(45.0), deg(45.0)])
        .build()
        .unwrap()
}

fn dh_arm(name: &str, rows: &[(f64, f64, f64)], limits: &[(f64, f64)], home: &[f64]) -> Robot {
    let rows: Vec<DhRow> = rows
        .iter()
        .map(|&(a, d, alpha)| DhRow {
            a,
            d,
            alpha: deg(alpha),
            theta: 0.0,
        })
        .collect();
    let mut b = RobotBuilder::spatial(name).dh(DhConvention::Standard, &rows);
    for (j, &(lo, hi)) in limits.iter().enumerate() {
        b = b.limits(j, deg(lo), deg(hi));
    }
    let home: Vec<f64> = home.iter().map(|&v| deg(v)).collect();
    b.home(&home)
        .task(Task::PositionOrientation {
            orientation: crate::model::frame::rotation_rpy([deg(180.0), 0.0, 0.0]),
        })
        .build()
        .unwrap()
}

/// designs/ur5-like-6r.yaml: the UR5's standard DH rows.
pub fn ur5_like() -> Robot {
    dh_arm(
        "ur5-like-6r",
        &[
            (0.0, 0.089159, 90.0),
            (-0.425, 0.0, 0.0),
            (-0.39225, 0.0, 0.0),
            (0.0, 0.10915, 90.0),
            (0.0, 0.09465, -90.0),
            (0.0, 0.0823, 0.0),
        ],
        &[
            (-360.0, 360.0),
            (-360.0, 360.0),
            (-180.0, 180.0),
            (-360.0, 360.0),
            (-360.0, 360.0),
            (-360.0, 360.0),
        ],
        &[0.0, -90.0, 90.0, -90.0, -90.0, 0.0],
    )
}

/// tests/data/arms/puma-560.yaml: Corke's PUMA 560 (a spherical wrist).
pub fn puma_560() -> Robot {
    dh_arm(
        "puma-560",
        &[
            (0.0, 0.0, 90.0),
            (0.4318, 0.0, 0.0),
            (0.0203, 0.15005, -90.0),
            (0.0, 0.4318, 90.0),
            (0.0, 0.0, -90.0),
            (0.0, 0.0562, 0.0),
        ],
        &[
            (-160.0, 160.0),
            (-110.0, 110.0),
            (-135.0, 135.0),
            (-266.0, 266.0),
            (-100.0, 100.0),
            (-266.0, 266.0),
        ],
        &[0.0, 0.0, 0.0, 0.0, 10.0, 0.0],
    )
}

/// tests/data/arms/shoulder-6r.yaml: a spherical shoulder and an offset wrist.
pub fn shoulder_6r() -> Robot {
    dh_arm(
        "shoulder-6r",
        &[
            (0.0, 0.333, -90.0),
            (0.0, 0.0, 90.0),
            (0.0825, 0.316, 90.0),
            (-0.0825, 0.0, -90.0),
            (0.0, 0.384, 90.0),
            (0.088, 0.107, 60.0),
        ],
        &[],
        &[0.0, 20.0, 0.0, -90.0, 0.0, 90.0],
    )
}

/// designs/panda-like-7r.yaml, kinematically: the Panda's modified DH rows, limits,
/// tool and home (no inertials, no radii).
pub fn panda_like() -> Robot {
    let rows: Vec<DhRow> = [
        (0.0, 0.333, 0.0),
        (0.0, 0.0, -90.0),
        (0.0, 0.316, 90.0),
        (0.0825, 0.0, 90.0),
        (-0.0825, 0.384, -90.0),
        (0.0, 0.0, 90.0),
        (0.088, 0.0, 90.0),
    ]
    .iter()
    .map(|&(a, d, alpha)| DhRow {
        a,
        d,
        alpha: deg(alpha),
        theta: 0.0,
    })
    .collect();
    let limits = [
        (-2.8973, 2.8973),
        (-1.7628, 1.7628),
        (-2.8973, 2.8973),
        (-3.0718, -0.0698),
        (-2.8973, 2.8973),
        (-0.0175, 3.7525),
        (-2.8973, 2.8973),
    ];
    let mut b = RobotBuilder::spatial("panda-like-7r").dh(DhConvention::Modified, &rows);
    for (j, &(lo, hi)) in limits.iter().enumerate() {
        b = b.limits(j, lo, hi);
    }
    let flange = nalgebra::Isometry3::from_parts(
        nalgebra::Translation3::new(0.0, 0.0, 0.2104),
        crate::model::frame::rotation_rpy([0.0, 0.0, deg(-45.0)]),
    );
    let tool = b.tool * flange;
    b.tool(tool)
        .home(&[0.0, deg(-45.0), 0.0, deg(-135.0), 0.0, deg(90.0), deg(45.0)])
        .task(Task::PositionOrientation {
            orientation: crate::model::frame::rotation_rpy([deg(180.0), 0.0, 0.0]),
        })
        .build()
        .unwrap()
}

/// tests/data/arms/iiwa14-like.yaml: the KUKA LBR iiwa 14 R820's standard DH rows
/// (d = 0.36, 0.42, 0.4, 0.126 m; a spherical shoulder and wrist) and limits.
pub fn iiwa14_like() -> Robot {
    dh_arm(
        "iiwa14-like",
        &[
            (0.0, 0.36, -90.0),
            (0.0, 0.0, 90.0),
            (0.0, 0.42, 90.0),
            (0.0, 0.0, -90.0),
            (0.0, 0.4, -90.0),
            (0.0, 0.0, 90.0),
            (0.0, 0.126, 0.0),
        ],
        &[
            (-170.0, 170.0),
            (-120.0, 120.0),
            (-170.0, 170.0),
            (-120.0, 120.0),
            (-170.0, 170.0),
            (-120.0, 120.0),
            (-175.0, 175.0),
        ],
        &[0.0, 30.0, 0.0, -60.0, 0.0, 90.0, 0.0],
    )
}

/// A planar scene of boxes `(name, size, centre)`.
pub fn boxes(items: &[(&str, [f64; 2], [f64; 2])]) -> Scene {
    let obstacles = items
        .iter()
        .map(|(n, size, c)| {
            Obstacle::new(
                n,
                PlanarShape::rectangle(*size).unwrap(),
                planar_pose(c[0], c[1], 0.0),
            )
            .unwrap()
        })
        .collect();
    Scene::new(Space::Planar, Obstacles::Planar(obstacles)).unwrap()
}

/// obstacles/wall.yaml: 0.2 m thick, 2 m long, its near face 1.5 m from the base.
pub fn wall() -> Scene {
    boxes(&[("wall", [0.2, 2.0], [1.6, 0.0])])
}

#[test]
fn fixtures_build() {
    assert_eq!(planar_3r().dof(), 3);
    assert_eq!(planar_4r().redundancy(), 2);
    for r in [ur5_like(), puma_560(), shoulder_6r()] {
        assert_eq!(r.dof(), 6);
    }
    assert_eq!(wall().len(), 1);
}
