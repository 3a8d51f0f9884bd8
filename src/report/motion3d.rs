//! What a motion page shows, as plain data: the arm's links as meshes in their own frames
//! with where each is at every shown instant, the obstacles, the task path and the path
//! the tool took, and the diagnostics along the motion as time series. Frames and units
//! as in [`super::view3d`]: the base frame, metres, seconds. [`super::html3d::motion_page`]
//! draws it; `track`, `plan` and `torque --html` build it.

use crate::collision::{self, Scene, tessellate};
use crate::kinematics::{Data, tool_pose};
use crate::model::Robot;
use crate::plan::Plan;
use crate::resolve::track::TrackResult;
use crate::task::path::TaskPath;
use crate::torque::TorqueResult;

use super::view3d::{Group, ViewMesh};

/// At most this many instants are shown (and plotted): a longer motion is shown at
/// evenly spaced samples of it, its first and last among them.
pub const MAX_FRAMES: usize = 400;
/// Points the task path is drawn with.
pub const PATH_POINTS: usize = 256;

/// One plot of time series against the motion's time (s).
#[derive(Debug, Clone, PartialEq)]
pub struct Plot {
    pub title: String,
    /// The values' unit (`1` for unit-free).
    pub unit: String,
    /// Named series, one value per shown instant (NaN: none there).
    pub series: Vec<(String, Vec<f64>)>,
}

/// A motion, ready to draw.
#[derive(Debug, Clone, PartialEq)]
pub struct MotionView {
    /// The obstacles, in the base frame.
    pub statics: Vec<ViewMesh>,
    /// The links in their own frames ([`tessellate::local_links`]).
    pub links: Vec<tessellate::LocalLink>,
    /// The shown instants (s), increasing.
    pub t: Vec<f64>,
    /// Per shown instant, where each link is.
    pub placements: Vec<Vec<tessellate::Placement>>,
    /// The tool point at each shown instant (m).
    pub tool: Vec<[f64; 3]>,
    /// The task path's points, start to end (m).
    pub path: Vec<[f64; 3]>,
    pub plots: Vec<Plot>,
    /// A planar arm (in the base frame's xy-plane): the page looks at it from above.
    pub planar: bool,
}

/// Which of `n` samples are shown: all of them, or [`MAX_FRAMES`] evenly spaced ones
/// (the first and the last among them).
pub fn shown(n: usize) -> Vec<usize> {
    if n <= MAX_FRAMES {
        return (0..n).collect();
    }
    (0..MAX_FRAMES)
        .map(|k| (k * (n - 1) + (MAX_FRAMES - 1) / 2) / (MAX_FRAMES - 1))
        .collect()
}

impl MotionView {
    /// The motion `q[k]` at times `t[k]` along `path` among `scene`'s obstacles, shown at
    /// the samples `frames` picks ([`shown`]), with the joint positions, sigma_min of the
    /// robot's task and (when the scene checks anything) the clearance plotted, then
    /// `extra` (series over the same samples, already picked).
    pub fn new(
        robot: &Robot,
        scene: &Scene,
        path: Option<&TaskPath>,
        t: &[f64],
        q: &[&[f64]],
        frames: &[usize],
        extra: Vec<Plot>,
    ) -> Self {
        let mut data = Data::new(&robot.chain);
        let mut task = crate::task::TaskScratch::new(
            robot,
            &crate::task::Goal::for_task(
                robot,
                nalgebra::Vector3::zeros(),
                Some(nalgebra::Matrix3::identity()),
            ),
        );
        let clearance = collision::checks_anything(robot, scene);
        let n = robot.dof();
        let mut placements = Vec::with_capacity(frames.len());
        let mut tool = Vec::with_capacity(frames.len());
        let mut joints = vec![Vec::with_capacity(frames.len()); n];
        let mut sigma = Vec::with_capacity(frames.len());
        let mut gap = Vec::with_capacity(frames.len());
        for &k in frames {
            data.forward(&robot.chain, q[k]);
            placements.push(tessellate::placements(robot, &data));
            tool.push(tool_pose(&robot.chain, q[k]).pos.into());
            for (j, v) in joints.iter_mut().zip(q[k]) {
                j.push(*v);
            }
            sigma.push(crate::task::measures(robot, q[k], &mut task).sigma_min);
            if clearance {
                gap.push(
                    collision::clearance(robot, scene, &data, robot.characteristic_length).value,
                );
            }
        }
        let names = |i: usize| robot.chain.joints()[i].name.clone();
        let mut plots = vec![
            Plot {
                title: "joint positions".into(),
                unit: "rad or m".into(),
                series: joints
                    .into_iter()
                    .enumerate()
                    .map(|(i, v)| (names(i), v))
                    .collect(),
            },
            Plot {
                title: "sigma_min of the task Jacobian".into(),
                unit: "1".into(),
                series: vec![("sigma_min".into(), sigma)],
            },
        ];
        if clearance {
            plots.push(Plot {
                title: "clearance to the obstacles".into(),
                unit: "m".into(),
                series: vec![("clearance".into(), gap)],
            });
        }
        plots.extend(extra);
        let path = path.map_or_else(Vec::new, |p| {
            (0..PATH_POINTS)
                .map(|i| {
                    let s = p.length * i as f64 / (PATH_POINTS - 1) as f64;
                    p.geometry(s).0.into()
                })
                .collect()
        });
        Self {
            statics: tessellate::obstacles(scene)
                .into_iter()
                .map(|t| ViewMesh {
                    name: format!("obstacle/{}", t.name),
                    group: Group::Obstacles,
                    vertices: t.vertices.iter().map(|p| [p.x, p.y, p.z]).collect(),
                    triangles: t.triangles,
                    colour: [0.5, 0.5, 0.55, 1.0],
                    values: Vec::new(),
                })
                .collect(),
            links: tessellate::local_links(robot),
            t: frames.iter().map(|&k| t[k]).collect(),
            placements,
            tool,
            path,
            plots,
            planar: robot.space == crate::model::Space::Planar,
        }
    }
}

/// A `track` run: the motion of its samples, with the tracking error plotted.
pub fn of_track(robot: &Robot, scene: &Scene, path: &TaskPath, r: &TrackResult) -> MotionView {
    let frames = shown(r.samples.len());
    let t: Vec<f64> = r.samples.iter().map(|s| s.t).collect();
    let q: Vec<&[f64]> = r.samples.iter().map(|s| s.q.as_slice()).collect();
    let error = Plot {
        title: "tracking error".into(),
        unit: "m".into(),
        series: vec![(
            "|position error|".into(),
            frames
                .iter()
                .map(|&k| r.samples[k].position_error)
                .collect(),
        )],
    };
    MotionView::new(robot, scene, Some(path), &t, &q, &frames, vec![error])
}

/// A plan's least-cost solution (or, without one, the pseudo-inverse's motion), with the
/// joint speeds plotted.
pub fn of_plan(robot: &Robot, scene: &Scene, path: &TaskPath, p: &Plan) -> MotionView {
    let m = p.solutions.first().map_or(&p.pinv, |s| &s.motion);
    let frames = shown(m.t.len());
    let q: Vec<&[f64]> = m.q.iter().map(Vec::as_slice).collect();
    let speeds = Plot {
        title: "joint speeds".into(),
        unit: "rad/s or m/s".into(),
        series: per_joint(robot, &frames, &m.qdot),
    };
    MotionView::new(robot, scene, Some(path), &m.t, &q, &frames, vec![speeds])
}

/// A torque run, with the joint torques plotted.
pub fn of_torque(robot: &Robot, scene: &Scene, path: &TaskPath, r: &TorqueResult) -> MotionView {
    let frames = shown(r.t.len());
    let q: Vec<&[f64]> = r.q.iter().map(Vec::as_slice).collect();
    let tau = Plot {
        title: "joint torques".into(),
        unit: "N m or N".into(),
        series: per_joint(robot, &frames, &r.tau),
    };
    MotionView::new(robot, scene, Some(path), &r.t, &q, &frames, vec![tau])
}

/// Per joint, its column of `rows` (one row per sample) at the samples `frames` picks.
pub fn per_joint(robot: &Robot, frames: &[usize], rows: &[Vec<f64>]) -> Vec<(String, Vec<f64>)> {
    robot
        .chain
        .joints()
        .iter()
        .enumerate()
        .map(|(i, j)| (j.name.clone(), frames.iter().map(|&k| rows[k][i]).collect()))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn long_motions_are_shown_at_evenly_spaced_samples_first_and_last_included() {
        assert_eq!(shown(3), vec![0, 1, 2]);
        for n in [MAX_FRAMES + 1, 1000, 12_345] {
            let s = shown(n);
            assert_eq!(s.len(), MAX_FRAMES);
            assert_eq!((s[0], *s.last().unwrap()), (0, n - 1));
            assert!(s.windows(2).all(|w| w[0] < w[1]), "{n}");
            let gaps: Vec<usize> = s.windows(2).map(|w| w[1] - w[0]).collect();
            let (lo, hi) = (gaps.iter().min().unwrap(), gaps.iter().max().unwrap());
            assert!(hi - lo <= 1, "{n}: gaps {lo}..{hi}");
        }
    }
}
