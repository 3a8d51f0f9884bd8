//! `clearance`: per configuration, how far the arm is from the scene and from itself,
//! the closest pair by name with its witness points, and every pair in contact.
//! Distances in m (negative: penetration), witness points in the base frame.

use std::fmt;

use serde::Serialize;

use crate::collision::{self, Clearance, Other, Scene};
use crate::kinematics::Data;
use crate::model::Robot;

/// How far beyond which nothing is measured, m (a cell is metres across).
pub const HORIZON: f64 = 1e3;

/// Two named bodies and how close they come.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PairReport {
    /// The link (URDF link name, or joint name for capsule links).
    pub link: String,
    /// The obstacle's name, or the other link's.
    pub with: String,
    /// `obstacle` or `link`.
    pub kind: &'static str,
    /// Signed distance, m (less the obstacle's margin for an obstacle).
    pub distance: f64,
    /// Witness point on the link, base frame, m.
    pub on_link: [f64; 3],
    /// Witness point on the obstacle or the other link, base frame, m.
    pub on_with: [f64; 3],
}

/// One configuration's clearances.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ClearanceReport {
    pub index: usize,
    /// Least distance to the scene less margins, m (absent: no obstacles, or none within
    /// the horizon).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub scene: Option<f64>,
    /// Least distance between the checked link pairs, m (absent: no pair checked, or
    /// none within the horizon).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub own: Option<f64>,
    /// The closest pair overall (absent when nothing is within the horizon).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub closest: Option<PairReport>,
    /// Every pair in contact (distance at most the contact tolerance).
    pub colliding: Vec<PairReport>,
    /// Clear of the scene and of itself.
    pub free: bool,
}

fn pair(scene: &Scene, names: &[String], c: &Clearance) -> Option<PairReport> {
    let (link, p) = (c.link?, c.proximity?);
    let (with, kind) = match (c.obstacle, c.other) {
        (Some(k), _) => (scene.obstacles()[k].name.clone(), "obstacle"),
        (None, Some(Other::Base)) => (names[0].clone(), "link"),
        (None, Some(Other::Link(j))) => (names[j + 1].clone(), "link"),
        (None, None) => return None,
    };
    Some(PairReport {
        link: names[link + 1].clone(),
        with,
        kind,
        distance: c.value,
        on_link: p.on_link.into(),
        on_with: p.on_obstacle.into(),
    })
}

impl ClearanceReport {
    /// The clearances of `robot` at `q` in `scene`.
    pub fn new(robot: &Robot, scene: &Scene, index: usize, q: &[f64], data: &mut Data) -> Self {
        data.forward(&robot.chain, q);
        let names = robot.body_names();
        let to_scene = collision::scene_clearance(robot, scene, data, HORIZON);
        let own = collision::self_clearance(robot, data, HORIZON);
        let closest = if own.link.is_some() && own.value < to_scene.value {
            &own
        } else {
            &to_scene
        };
        let colliding = collision::contacts(robot, scene, data)
            .into_iter()
            .filter_map(|c| {
                let value =
                    c.proximity.distance - c.obstacle.map_or(0.0, |k| scene.obstacles()[k].margin);
                pair(
                    scene,
                    &names,
                    &Clearance {
                        value,
                        link: Some(c.link),
                        obstacle: c.obstacle,
                        other: c.other,
                        proximity: Some(c.proximity),
                    },
                )
            })
            .collect();
        Self {
            index,
            scene: to_scene.link.map(|_| to_scene.value),
            own: own.link.map(|_| own.value),
            closest: pair(scene, &names, closest),
            colliding,
            free: collision::is_free(robot, scene, data),
        }
    }
}

/// The least clearance (to the scene and between checked link pairs, measured up to the
/// characteristic length) over the configurations `qs`; None when nothing can collide.
pub fn min_clearance(robot: &Robot, scene: &Scene, qs: &[Vec<f64>]) -> Option<f64> {
    if !collision::checks_anything(robot, scene) {
        return None;
    }
    let mut data = Data::new(&robot.chain);
    let horizon = robot.characteristic_length;
    qs.iter()
        .map(|q| {
            data.forward(&robot.chain, q);
            collision::clearance(robot, scene, &data, horizon).value
        })
        .reduce(f64::min)
}

impl fmt::Display for ClearanceReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let m = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.6} m"));
        write!(
            f,
            "{:>4}  {}  scene {}  self {}",
            self.index,
            if self.free { "free     " } else { "colliding" },
            m(self.scene),
            m(self.own)
        )?;
        if let Some(c) = &self.closest {
            write!(f, "  closest {} - {} ({:.6} m)", c.link, c.with, c.distance)?;
        }
        if !self.colliding.is_empty() {
            let pairs: Vec<String> = self
                .colliding
                .iter()
                .map(|c| format!("{}-{}", c.link, c.with))
                .collect();
            write!(f, "  in contact: {}", pairs.join(", "))?;
        }
        Ok(())
    }
}
