//! Lints on a robot in a scene: values that are valid but look like mistakes. Each lint
//! returns what it found; the caller says where it is written and prints it.

use crate::model::Robot;

use super::Scene;

/// An obstacle beyond the arm's reach: every figure of merit for it is zero, which is
/// often a unit mistake in the scene (millimetres written as metres).
#[derive(Debug, Clone, PartialEq)]
pub struct FarObstacle {
    /// The obstacle's index in the scene.
    pub obstacle: usize,
    pub name: String,
    /// Distance from the arm's base point to the obstacle's bounds, m.
    pub distance: f64,
    /// The arm's reach, m.
    pub reach: f64,
}

impl std::fmt::Display for FarObstacle {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "obstacle `{}` is {:.4} m from the base, beyond the arm's reach of {:.4} m: every figure for it is zero (a unit mistake?)",
            self.name, self.distance, self.reach
        )
    }
}

/// Every obstacle farther from the base than the reach, the largest link radius and its
/// own margin (nothing when the reach is unbounded).
pub fn far_obstacles(robot: &Robot, scene: &Scene) -> Vec<FarObstacle> {
    let Some(reach) = robot.chain.reach() else {
        return Vec::new();
    };
    let base = robot.chain.base_point();
    let radius = robot
        .chain
        .joints()
        .iter()
        .map(|j| j.radius)
        .fold(0.0, f64::max);
    scene
        .obstacles()
        .iter()
        .enumerate()
        .filter_map(|(k, o)| {
            let distance = (0..3)
                .map(|i| base[i].clamp(o.lower[i], o.upper[i]) - base[i])
                .map(|d| d * d)
                .sum::<f64>()
                .sqrt();
            (distance > reach + radius + o.margin).then(|| FarObstacle {
                obstacle: k,
                name: o.name.clone(),
                distance,
                reach,
            })
        })
        .collect()
}

/// A mesh obstacle far larger than the arm: most often a file in millimetres read as
/// metres.
#[derive(Debug, Clone, PartialEq)]
pub struct HugeMesh {
    pub obstacle: usize,
    pub name: String,
    pub file: String,
    /// The mesh's largest extent, m.
    pub size: f64,
    pub reach: f64,
}

/// A mesh over this many times the arm's reach draws a warning.
pub const HUGE_MESH_RATIO: f64 = 100.0;

impl std::fmt::Display for HugeMesh {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "obstacle `{}`: mesh {} spans {:.4} m, over {HUGE_MESH_RATIO} times the arm's reach of {:.4} m: is it in millimetres? give `scale: 0.001`",
            self.name, self.file, self.size, self.reach
        )
    }
}

/// Every mesh obstacle over [`HUGE_MESH_RATIO`] times the arm's reach.
pub fn huge_meshes(robot: &Robot, scene: &Scene) -> Vec<HugeMesh> {
    let (Some(reach), super::Obstacles::Spatial(all)) = (robot.chain.reach(), scene.description())
    else {
        return Vec::new();
    };
    all.iter()
        .enumerate()
        .filter_map(|(k, o)| match o.shape() {
            super::SpatialShape::Mesh { mesh, .. } if mesh.size() > HUGE_MESH_RATIO * reach => {
                Some(HugeMesh {
                    obstacle: k,
                    name: o.name().to_string(),
                    file: mesh.name().to_string(),
                    size: mesh.size(),
                    reach,
                })
            }
            _ => None,
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::collision::{Obstacle, Obstacles, PlanarShape, planar_pose};
    use crate::model::{RobotBuilder, Space};

    #[test]
    fn only_obstacles_out_of_reach_are_reported() {
        let robot = RobotBuilder::planar(&[1.0, 1.0]).build().unwrap();
        let disc = |x: f64| PlanarShape::circle(0.1).map(|s| (s, planar_pose(x, 0.0, 0.0)));
        let obstacles = [("near", 1.5), ("far", 2500.0)]
            .iter()
            .map(|(n, x)| {
                let (s, p) = disc(*x).unwrap();
                Obstacle::new(n, s, p).unwrap()
            })
            .collect();
        let scene = Scene::new(Space::Planar, Obstacles::Planar(obstacles)).unwrap();
        let far = far_obstacles(&robot, &scene);
        assert_eq!(far.len(), 1);
        assert_eq!((far[0].obstacle, far[0].name.as_str()), (1, "far"));
        assert!((far[0].distance - 2499.9).abs() < 1e-9);
        assert_eq!(far[0].reach, 2.0);
    }
}
