//! SVG plots of motions: quantities against time (joint angles, sigma_min, torques), a
//! bar per cycle (drift), and the tool path with the arm drawn along it in its scene
//! (planar arms in the xy-plane, spatial ones projected on xz). Units on every axis.

use plotters::prelude::*;

use super::plot::{PlotError, err};
use crate::collision::Scene;
use crate::kinematics::{Data, tool_pose};
use crate::model::{JointKind, Robot, Space};
use crate::plan::Plan;
use crate::resolve::track::TrackResult;
use crate::task::path::TaskPath;
use crate::torque::{SweepRow, TorqueMethod, TorqueResult, TorqueStatus};

/// Distinct colours for series (joint 1, 2, ...).
const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
];

fn extent(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    if hi - lo < 1e-12 * (1.0 + lo.abs()) {
        let pad = 0.5 * (1.0 + lo.abs()) * 1e-3 + 1e-9;
        return (lo - pad, hi + pad);
    }
    let pad = 0.05 * (hi - lo);
    (lo - pad, hi + pad)
}

/// Lines against a common x: `series` of (label, points). The legend sits to the right
/// of the plot, outside the data.
pub fn lines(
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[(String, Vec<(f64, f64)>)],
) -> Result<String, PlotError> {
    let (x0, x1) = extent(series.iter().flat_map(|(_, p)| p.iter().map(|q| q.0)));
    let (y0, y1) = extent(series.iter().flat_map(|(_, p)| p.iter().map(|q| q.1)));
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (900, 480)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let (plot, legend) = root.split_horizontally(740);
        let mut chart = ChartBuilder::on(&plot)
            .caption(title, ("sans-serif", 18))
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc(x_label)
            .y_desc(y_label)
            .light_line_style(WHITE.mix(0.0))
            .draw()
            .map_err(err)?;
        for (k, (label, pts)) in series.iter().enumerate() {
            let colour = PALETTE[k % PALETTE.len()];
            chart
                .draw_series(LineSeries::new(
                    pts.iter().copied().filter(|p| p.1.is_finite()),
                    colour.stroke_width(2),
                ))
                .map_err(err)?;
            legend
                .draw(&Rectangle::new(
                    [(8, 40 + 22 * k as i32), (24, 48 + 22 * k as i32)],
                    colour.filled(),
                ))
                .map_err(err)?;
            legend
                .draw(&Text::new(
                    label.clone(),
                    (30, 37 + 22 * k as i32),
                    ("sans-serif", 14),
                ))
                .map_err(err)?;
        }
        root.present().map_err(err)?;
    }
    Ok(svg)
}

/// One bar per entry (label, value).
pub fn bars(
    title: &str,
    x_label: &str,
    y_label: &str,
    values: &[(String, f64)],
) -> Result<String, PlotError> {
    let (lo, hi) = extent(values.iter().map(|v| v.1).chain(std::iter::once(0.0)));
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (760, 420)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let k = values.len().max(1);
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 18))
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d((0..k).into_segmented(), lo..hi)
            .map_err(err)?;
        let labels: Vec<String> = values.iter().map(|v| v.0.clone()).collect();
        chart
            .configure_mesh()
            .x_desc(x_label)
            .y_desc(y_label)
            .x_labels(k.min(30))
            .x_label_formatter(&|x| match x {
                SegmentValue::CenterOf(i) => labels.get(*i).cloned().unwrap_or_default(),
                _ => String::new(),
            })
            .light_line_style(WHITE.mix(0.0))
            .draw()
            .map_err(err)?;
        chart
            .draw_series(values.iter().enumerate().map(|(i, (_, v))| {
                let mut bar = Rectangle::new(
                    [
                        (SegmentValue::Exact(i), 0.0),
                        (SegmentValue::Exact(i + 1), *v),
                    ],
                    PALETTE[0].filled(),
                );
                bar.set_margin(0, 0, 6, 6);
                bar
            }))
            .map_err(err)?;
        root.present().map_err(err)?;
    }
    Ok(svg)
}

/// The arm drawn at nine postures spread over the motion `qs`, with the tool's trace.
fn arm_plot(robot: &Robot, scene: &Scene, qs: &[&[f64]], title: &str) -> Result<String, PlotError> {
    let tool: Vec<[f64; 3]> = qs
        .iter()
        .map(|q| tool_pose(&robot.chain, q).pos.into())
        .collect();
    let k = qs.len();
    let snaps: Vec<Vec<f64>> = (0..=8)
        .map(|j| qs[(j * (k.max(1) - 1)) / 8].to_vec())
        .collect();
    arm_along_path(robot, scene, &tool, &snaps, title)
}

/// The tool path (and the arm at `snapshots`) in the scene: the xy-plane for planar
/// arms, the xz-plane for spatial ones (obstacles as their outlines where known).
pub fn arm_along_path(
    robot: &Robot,
    scene: &Scene,
    tool: &[[f64; 3]],
    snapshots: &[Vec<f64>],
    title: &str,
) -> Result<String, PlotError> {
    let (a, b, la, lb) = match robot.space {
        Space::Planar => (0, 1, "x (m)", "y (m)"),
        Space::Spatial => (0, 2, "x (m)", "z (m)"),
    };
    let mut data = Data::new(&robot.chain);
    let mut arms: Vec<Vec<(f64, f64)>> = Vec::new();
    for q in snapshots {
        data.forward(&robot.chain, q);
        arms.push(data.points.iter().map(|p| (p[a], p[b])).collect());
    }
    let path: Vec<(f64, f64)> = tool.iter().map(|p| (p[a], p[b])).collect();
    let outlines: Vec<Vec<(f64, f64)>> = scene
        .outlines()
        .iter()
        .map(|o| o.iter().map(|p| (p[0], p[1])).collect())
        .collect();
    let all = || {
        path.iter()
            .chain(arms.iter().flatten())
            .chain(if robot.space == Space::Planar {
                outlines.iter().flatten().collect::<Vec<_>>()
            } else {
                Vec::new()
            })
    };
    let (x0, x1) = extent(all().map(|p| p.0));
    let (y0, y1) = extent(all().map(|p| p.1));
    // Equal scales on both axes.
    let span = (x1 - x0).max(y1 - y0);
    let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (860, 700)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let (plot, legend) = root.split_horizontally(700);
        let mut chart = ChartBuilder::on(&plot)
            .caption(title, ("sans-serif", 18))
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(50)
            .build_cartesian_2d(
                cx - span / 2.0..cx + span / 2.0,
                cy - span / 2.0..cy + span / 2.0,
            )
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc(la)
            .y_desc(lb)
            .light_line_style(WHITE.mix(0.0))
            .draw()
            .map_err(err)?;
        let grey = RGBColor(120, 120, 120);
        if robot.space == Space::Planar {
            for o in &outlines {
                chart
                    .draw_series(std::iter::once(Polygon::new(o.clone(), grey.filled())))
                    .map_err(err)?;
            }
        }
        let light = RGBColor(150, 150, 150);
        for (k, pts) in arms.iter().enumerate() {
            let (colour, width) = if k == 0 || k + 1 == arms.len() {
                (RGBColor(30, 30, 30), 3)
            } else {
                (light, 1)
            };
            chart
                .draw_series(std::iter::once(PathElement::new(
                    pts.clone(),
                    colour.stroke_width(width),
                )))
                .map_err(err)?;
            chart
                .draw_series(pts.iter().map(|&p| Circle::new(p, 2, colour.filled())))
                .map_err(err)?;
        }
        chart
            .draw_series(LineSeries::new(
                path.iter().copied(),
                PALETTE[3].stroke_width(2),
            ))
            .map_err(err)?;
        let entries: [(RGBColor, &str); 4] = [
            (PALETTE[3], "tool path"),
            (RGBColor(30, 30, 30), "arm at start and end"),
            (light, "arm along the path"),
            (grey, "obstacles"),
        ];
        for (k, (c, label)) in entries.iter().enumerate() {
            if k == 3 && (robot.space != Space::Planar || outlines.is_empty()) {
                continue;
            }
            legend
                .draw(&Rectangle::new(
                    [(8, 40 + 22 * k as i32), (24, 48 + 22 * k as i32)],
                    c.filled(),
                ))
                .map_err(err)?;
            legend
                .draw(&Text::new(
                    label.to_string(),
                    (30, 37 + 22 * k as i32),
                    ("sans-serif", 14),
                ))
                .map_err(err)?;
        }
        root.present().map_err(err)?;
    }
    Ok(svg)
}

/// Named SVG files.
pub type Files = Vec<(String, String)>;

/// Joint angles, the arm along the path, sigma_min, and drift per cycle.
pub fn track_plots(
    robot: &Robot,
    scene: &Scene,
    path: &TaskPath,
    r: &TrackResult,
    method: &str,
) -> Result<Files, PlotError> {
    let n = robot.dof();
    let joints: Vec<(String, Vec<(f64, f64)>)> = (0..n)
        .map(|i| {
            let unit = match robot.chain.joints()[i].kind {
                JointKind::Revolute => "rad",
                JointKind::Prismatic => "m",
            };
            (
                format!("{} ({unit})", robot.chain.joints()[i].name),
                r.samples.iter().map(|s| (s.t, s.q[i])).collect(),
            )
        })
        .collect();
    let title = format!("{} along {} by {method}", robot.name, path.name);
    let mut out = vec![(
        "joints.svg".to_string(),
        lines(
            &format!("{title}: joint coordinates"),
            "t (s)",
            "q (rad or m)",
            &joints,
        )?,
    )];
    out.push((
        "sigma-min.svg".to_string(),
        lines(
            &format!("{title}: sigma_min"),
            "t (s)",
            "sigma_min (unit-free)",
            &[(
                "sigma_min".to_string(),
                r.samples.iter().map(|s| (s.t, s.sigma_min)).collect(),
            )],
        )?,
    ));
    let qs: Vec<&[f64]> = r.samples.iter().map(|s| s.q.as_slice()).collect();
    let title_arm = format!("{title}: the arm along the path");
    out.push((
        "arm.svg".to_string(),
        arm_plot(robot, scene, &qs, &title_arm)?,
    ));
    if !r.cycles.is_empty() {
        let drift: Vec<(String, f64)> = r
            .cycles
            .iter()
            .enumerate()
            .map(|(i, c)| ((i + 1).to_string(), c.drift_norm))
            .collect();
        out.push((
            "drift.svg".to_string(),
            bars(
                &format!("{title}: drift per cycle"),
                "cycle",
                "|q_end - q_start| (rad, m)",
                &drift,
            )?,
        ));
    }
    Ok(out)
}

/// The shooting landscape, each joint's motion against the pseudo-inverse's, and the
/// arm along the least-cost solution.
pub fn plan_plots(robot: &Robot, scene: &Scene, path: &str, p: &Plan) -> Result<Files, PlotError> {
    {
        let n = robot.dof();
        let title = format!("{} along {} ({})", robot.name, path, p.bvp);
        let mut files = Vec::new();
        if !p.landscape.is_empty() {
            let pts: Vec<(f64, f64)> = p
                .landscape
                .iter()
                .filter_map(|l| l.cost.map(|c| (l.parameter, c)))
                .collect();
            let res: Vec<(f64, f64)> = p
                .landscape
                .iter()
                .filter_map(|l| l.residual.map(|c| (l.parameter, c)))
                .collect();
            let xl = if p.bvp == "two-point" {
                "alpha0 (rad/s)"
            } else {
                "phi: arc length on the start's self-motion (rad, m)"
            };
            files.push((
                "landscape-cost.svg".to_string(),
                lines(
                    &format!("{title}: cost over the shooting parameter"),
                    xl,
                    "cost (rad^2/s)",
                    &[("cost".into(), pts)],
                )?,
            ));
            files.push((
                "landscape-residual.svg".to_string(),
                lines(
                    &format!("{title}: shooting residual"),
                    xl,
                    "residual (rad/s or rad)",
                    &[("residual".into(), res)],
                )?,
            ));
        }
        for i in 0..n {
            let mut series = vec![(
                "pinv".to_string(),
                p.pinv
                    .t
                    .iter()
                    .zip(&p.pinv.q)
                    .map(|(t, q)| (*t, q[i]))
                    .collect::<Vec<_>>(),
            )];
            for (k, s) in p.solutions.iter().enumerate().take(7) {
                series.push((
                    format!("solution {} (cost {:.3})", k + 1, s.cost),
                    s.motion
                        .t
                        .iter()
                        .zip(&s.motion.q)
                        .map(|(t, q)| (*t, q[i]))
                        .collect(),
                ));
            }
            files.push((
                format!("joint-{}.svg", i + 1),
                lines(
                    &format!("{title}: {}", robot.chain.joints()[i].name),
                    "t (s)",
                    "q (rad or m)",
                    &series,
                )?,
            ));
        }
        if let Some(best) = p.solutions.first() {
            let qs: Vec<&[f64]> = best.motion.q.iter().map(|q| q.as_slice()).collect();
            let title_arm = format!("{title}: least-cost solution");
            files.push((
                "arm.svg".to_string(),
                arm_plot(robot, scene, &qs, &title_arm)?,
            ));
        }
        Ok(files)
    }
}

/// The torque cost over move length of each method (stable motions).
pub fn sweep_plot(
    robot: &Robot,
    rows: &[SweepRow],
    methods: &[TorqueMethod],
) -> Result<Files, PlotError> {
    {
        let series: Vec<(String, Vec<(f64, f64)>)> = methods
            .iter()
            .map(|m| {
                let pts = rows
                    .iter()
                    .filter(|row| row.method == *m)
                    .filter_map(|row| match &row.result {
                        Ok(r) if r.status == TorqueStatus::Ok => {
                            Some((row.length, r.int_tau2.log10()))
                        }
                        _ => None,
                    })
                    .collect();
                (m.name().to_string(), pts)
            })
            .collect();
        let svg = lines(
            &format!(
                "{}: torque cost over move length (stable motions)",
                robot.name
            ),
            "move length (m)",
            "log10 integral of |tau|^2 dt (N^2 m^2 s)",
            &series,
        )?;
        Ok(vec![("sweep.svg".to_string(), svg)])
    }
}

/// Joint torques and speeds of each motion.
pub fn torque_plots(
    robot: &Robot,
    path: &str,
    results: &[&TorqueResult],
) -> Result<Files, PlotError> {
    let n = robot.dof();
    let mut files = Vec::new();
    for r in results {
        let title = format!("{} along {} ({})", robot.name, path, r.method.name());
        let joint = |i: usize, data: &[Vec<f64>]| -> Vec<(f64, f64)> {
            r.t.iter().zip(data).map(|(t, v)| (*t, v[i])).collect()
        };
        let names = |i: usize| robot.chain.joints()[i].name.clone();
        let tau: Vec<_> = (0..n).map(|i| (names(i), joint(i, &r.tau))).collect();
        let qdot: Vec<_> = (0..n).map(|i| (names(i), joint(i, &r.qdot))).collect();
        let m = r.method.name();
        files.push((
            format!("torque-{m}.svg"),
            lines(
                &format!("{title}: joint torques"),
                "t (s)",
                "tau (N m or N)",
                &tau,
            )?,
        ));
        files.push((
            format!("speed-{m}.svg"),
            lines(
                &format!("{title}: joint speeds"),
                "t (s)",
                "qdot (rad/s or m/s)",
                &qdot,
            )?,
        ));
    }
    Ok(files)
}
