//! SVG plots: workspace maps (planar, or horizontal slices of a spatial grid) and
//! self-motion curves with the arm drawn along them.
//!
//! Axes are base-frame coordinates in metres (joint angles in radians on the self-motion
//! curves). Colours: W_free green, reach-behind (W_free inside a shadow) blue, shadow
//! out of reach lavender, singular interior red, excluded orange, obstacles grey.

use plotters::coord::{CoordTranslate, Shift};
use plotters::prelude::*;

use crate::collision::Scene;
use crate::fom::{Evaluation, Set};
use crate::kinematics::Data;
use crate::model::{Robot, Space};
use crate::selfmotion::SelfMotion;

/// A plot that could not be drawn.
#[derive(Debug, thiserror::Error)]
#[error("plot: {0}")]
pub struct PlotError(pub String);

pub(crate) fn err<E: std::fmt::Debug>(e: E) -> PlotError {
    PlotError(format!("{e:?}"))
}

const FREE: RGBColor = RGBColor(166, 219, 160);
pub(crate) const BEHIND: RGBColor = RGBColor(67, 147, 195);
const SHADOW: RGBColor = RGBColor(214, 204, 235);
pub(crate) const SINGULAR: RGBColor = RGBColor(215, 48, 39);
const EXCLUDED: RGBColor = RGBColor(253, 174, 97);
const OBSTACLE: RGBColor = RGBColor(120, 120, 120);
const ARM: RGBColor = RGBColor(30, 30, 30);

/// A legend entry's marker.
#[derive(Clone, Copy)]
pub(crate) enum Marker {
    Square(RGBAColor),
    Dot(RGBAColor),
    Line(RGBAColor, u32),
    Cross(RGBAColor),
}

/// Legend entries, drawn to the right of a chart's data (outside it) by [`Legend::draw`]
/// (plotters' own series labels need font metrics this build does not have).
#[derive(Default)]
pub(crate) struct Legend(Vec<(Marker, String)>);

impl Legend {
    pub(crate) fn push(&mut self, marker: Marker, label: impl Into<String>) {
        self.0.push((marker, label.into()));
    }

    /// Pixels the legend needs (about 6.5 per character of the longest label).
    pub(crate) fn width(&self) -> u32 {
        self.0
            .iter()
            .map(|(_, l)| (6.5 * l.chars().count() as f64) as u32 + 34)
            .max()
            .unwrap_or(0)
    }

    /// Draw the legend on `area` (which holds `chart` and its right margin), right of
    /// the chart's plotting area, at its top.
    pub(crate) fn draw<DB: DrawingBackend, CT: CoordTranslate>(
        &self,
        area: &DrawingArea<DB, Shift>,
        chart: &ChartContext<'_, DB, CT>,
    ) -> Result<(), PlotError> {
        if self.0.is_empty() {
            return Ok(());
        }
        let (xs, ys) = chart.plotting_area().get_pixel_range();
        let base = area.get_base_pixel();
        let (x, y0) = (xs.end - base.0 + 10, ys.start - base.1);
        let (w, h) = (self.width() as i32, 16 * self.0.len() as i32 + 8);
        area.draw(&Rectangle::new([(x, y0), (x + w, y0 + h)], WHITE.filled()))
            .map_err(err)?;
        area.draw(&Rectangle::new(
            [(x, y0), (x + w, y0 + h)],
            BLACK.stroke_width(1),
        ))
        .map_err(err)?;
        for (k, (m, label)) in self.0.iter().enumerate() {
            let y = y0 + 12 + 16 * k as i32;
            let (mx, my) = (x + 12, y);
            match *m {
                Marker::Square(c) => area.draw(&Rectangle::new(
                    [(mx - 6, my - 5), (mx + 6, my + 5)],
                    c.filled(),
                )),
                Marker::Dot(c) => area.draw(&Circle::new((mx, my), 4, c.filled())),
                Marker::Line(c, width) => area.draw(&PathElement::new(
                    vec![(mx - 7, my), (mx + 7, my)],
                    c.stroke_width(width),
                )),
                Marker::Cross(c) => area.draw(&Cross::new((mx, my), 4, c.stroke_width(2))),
            }
            .map_err(err)?;
            area.draw(&Text::new(
                label.clone(),
                (x + 26, y - 6),
                ("sans-serif", 12).into_font(),
            ))
            .map_err(err)?;
        }
        Ok(())
    }
}

/// Pixels right of a map's data for its legend (outside the data), and of the
/// self-motion plot's two panels.
const MAP_LEGEND: u32 = 330;
const CURVES_LEGEND: u32 = 90;
const ARMS_LEGEND: u32 = 280;

/// Cell categories in drawing order, with their colour and legend label.
const CATEGORIES: [(RGBColor, &str); 6] = [
    (FREE, "W_free"),
    (SHADOW, "shadow (unreached)"),
    (BEHIND, "reach behind"),
    (EXCLUDED, "excluded"),
    (SINGULAR, "singular interior"),
    (OBSTACLE, "obstacle"),
];

fn category(e: &Evaluation, i: usize) -> Option<usize> {
    let c = &e.cells[i];
    let shadowed = e.shadow.iter().any(|s| s[i]);
    if c.occupied {
        return Some(5);
    }
    if c.free {
        if e.interior[i] && !(c.best_sigma_min >= e.figures.eps) {
            return Some(4);
        }
        return Some(if shadowed { 2 } else { 0 });
    }
    if c.reachable {
        return Some(3);
    }
    if shadowed {
        return Some(1);
    }
    None
}

/// The workspace maps of an evaluation as (file name, SVG text), titled `label` (the
/// design's name, and its parameters for a study design): one map for a planar arm
/// (with the collision-free ones of `arms` drawn), horizontal slices for a spatial one
/// at the base's height and at the mid-height of every obstacle (the obstacles' bounds
/// outlined where a slice cuts them; a quarter and three quarters up without obstacles).
pub fn workspace_maps(
    robot: &Robot,
    scene: &Scene,
    e: &Evaluation,
    arms: &[Vec<f64>],
    label: &str,
) -> Result<Vec<(String, String)>, PlotError> {
    let g = &e.grid;
    let n = g.resolution;
    match g.space {
        Space::Planar => {
            let svg = map(robot, scene, e, 0, arms, &format!("{label}: workspace"))?;
            Ok(vec![("workspace.svg".to_string(), svg)])
        }
        Space::Spatial => {
            // The node layer nearest height z.
            let layer = |z: f64| {
                (((z - g.lower.z) / g.cell) - 0.5)
                    .round()
                    .clamp(0.0, (n - 1) as f64) as usize
            };
            let mut layers: Vec<(usize, Option<String>)> =
                vec![(layer(robot.chain.base_point().z), None)];
            for o in scene.obstacles().iter().take(6) {
                let mid = 0.5 * (o.lower.z + o.upper.z);
                layers.push((layer(mid), Some(format!("{} at z = {mid:.3} m", o.name))));
            }
            if scene.is_empty() {
                layers.push((n / 4, None));
                layers.push(((3 * n) / 4, None));
            }
            layers.sort_by_key(|l| l.0);
            layers.dedup_by(|b, a| {
                if a.0 == b.0 && a.1.is_none() {
                    a.1 = b.1.take();
                }
                a.0 == b.0
            });
            layers
                .into_iter()
                .map(|(iz, at)| {
                    let z = g.lower.z + (iz as f64 + 0.5) * g.cell;
                    let at = at.map_or(String::new(), |o| format!(" (the node layer nearest {o})"));
                    let title = format!("{label}: workspace slice z = {z:.3} m{at}");
                    Ok((
                        format!("workspace-z{iz:03}.svg"),
                        map(robot, scene, e, iz, &[], &title)?,
                    ))
                })
                .collect()
        }
    }
}

fn map(
    robot: &Robot,
    scene: &Scene,
    e: &Evaluation,
    layer: usize,
    arms: &[Vec<f64>],
    title: &str,
) -> Result<String, PlotError> {
    let g = &e.grid;
    let n = g.resolution;
    let (x0, y0) = (g.lower.x, g.lower.y);
    let (x1, y1) = (x0 + n as f64 * g.cell, y0 + n as f64 * g.cell);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (820 + MAP_LEGEND, 760)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 20))
            .margin(12)
            .margin_right(12 + MAP_LEGEND)
            .x_label_area_size(40)
            .y_label_area_size(50)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(err)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("x (m)")
            .y_desc("y (m)")
            .draw()
            .map_err(err)?;
        let mut legend = Legend::default();
        if g.space == Space::Planar && !e.regions.is_empty() {
            // The sets as the figures measure them: marching squares' polygons with
            // their arcs, painted in `Evaluation::regions`' order; runs of whole
            // squares along x become one rectangle each (keeps the SVG small).
            for region in &e.regions {
                let colour = match region.set {
                    Set::Shadow(_) => SHADOW,
                    Set::Excluded => EXCLUDED,
                    Set::Free => FREE,
                    Set::Behind(_) => BEHIND,
                    Set::Singular => SINGULAR,
                    Set::W0 | Set::Occupied | Set::Trap => continue,
                };
                let mut rects = Vec::new();
                let mut k = 0;
                while k < region.full.len() {
                    let mut end = k + 1;
                    while end < region.full.len() && region.full[end] == region.full[end - 1] + 1 {
                        let [ix, _, _] = g.coords(region.full[end]);
                        if ix == 0 {
                            break;
                        }
                        end += 1;
                    }
                    let (a, b) = (g.centre(region.full[k]), g.centre(region.full[end - 1]));
                    rects.push([(a.x, a.y), (b.x + g.cell, b.y + g.cell)]);
                    k = end;
                }
                chart
                    .draw_series(rects.iter().map(|r| Rectangle::new(*r, colour.filled())))
                    .map_err(err)?;
                chart
                    .draw_series(region.cut.iter().map(|p| {
                        Polygon::new(
                            p.iter().map(|q| (q[0], q[1])).collect::<Vec<_>>(),
                            colour.filled(),
                        )
                    }))
                    .map_err(err)?;
            }
            for (colour, label) in CATEGORIES {
                legend.push(Marker::Square(colour.to_rgba()), label);
            }
        } else {
            cell_runs(&mut chart, e, layer, &mut legend)?;
        }
        for outline in scene.outlines() {
            let pts: Vec<(f64, f64)> = outline.iter().map(|p| (p[0], p[1])).collect();
            chart
                .draw_series(std::iter::once(Polygon::new(
                    pts.clone(),
                    OBSTACLE.filled(),
                )))
                .map_err(err)?;
            let mut closed = pts.clone();
            closed.extend(pts.first().copied());
            chart
                .draw_series(std::iter::once(PathElement::new(
                    closed,
                    BLACK.stroke_width(1),
                )))
                .map_err(err)?;
        }
        if g.space == Space::Spatial {
            let z = g.lower.z + (layer as f64 + 0.5) * g.cell;
            let mut first = true;
            for (k, o) in scene.obstacles().iter().enumerate() {
                if z < o.lower.z - 0.5 * g.cell || z > o.upper.z + 0.5 * g.cell {
                    continue;
                }
                // The obstacle's own section at this height (a mesh's too); its bounds
                // where the plane only grazes it.
                let cut = scene.section(k, z);
                let (a, b) = (o.lower, o.upper);
                let lines: Vec<Vec<(f64, f64)>> = if cut.is_empty() {
                    vec![vec![
                        (a.x, a.y),
                        (b.x, a.y),
                        (b.x, b.y),
                        (a.x, b.y),
                        (a.x, a.y),
                    ]]
                } else {
                    cut.iter()
                        .map(|[p, q]| vec![(p[0], p[1]), (q[0], q[1])])
                        .collect()
                };
                chart
                    .draw_series(
                        lines
                            .into_iter()
                            .map(|l| PathElement::new(l, BLACK.stroke_width(2))),
                    )
                    .map_err(err)?;
                if first {
                    legend.push(
                        Marker::Line(BLACK.to_rgba(), 2),
                        "obstacle section at this height",
                    );
                    first = false;
                }
            }
        }
        draw_arms(&mut chart, robot, scene, arms, Projection::Xy, &mut legend)?;
        legend.draw(&root, &chart)?;
        root.present().map_err(err)?;
    }
    Ok(svg)
}

/// The node layer `layer` as cells, each painted by its [`category`]; runs of equal
/// cells along x become one rectangle each (keeps the SVG small).
fn cell_runs<DB: DrawingBackend>(
    chart: &mut ChartContext<
        '_,
        DB,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    e: &Evaluation,
    layer: usize,
    legend: &mut Legend,
) -> Result<(), PlotError> {
    let g = &e.grid;
    let (n, h) = (g.resolution, g.cell);
    let (x0, y0) = (g.lower.x, g.lower.y);
    let mut runs: Vec<Vec<[(f64, f64); 2]>> = vec![Vec::new(); CATEGORIES.len()];
    for iy in 0..n {
        let mut ix = 0;
        while ix < n {
            let i = g.index(ix, iy, layer);
            let kind = category(e, i);
            let mut end = ix + 1;
            while end < n && category(e, g.index(end, iy, layer)) == kind {
                end += 1;
            }
            if let Some(k) = kind {
                let y = y0 + iy as f64 * h;
                runs[k].push([(x0 + ix as f64 * h, y), (x0 + end as f64 * h, y + h)]);
            }
            ix = end;
        }
    }
    for (k, (colour, label)) in CATEGORIES.iter().enumerate() {
        let colour = *colour;
        chart
            .draw_series(runs[k].iter().map(|r| Rectangle::new(*r, colour.filled())))
            .map_err(err)?;
        legend.push(Marker::Square(colour.to_rgba()), *label);
    }
    Ok(())
}

#[derive(Clone, Copy)]
enum Projection {
    Xy,
    Xz,
}

fn draw_arms<DB: DrawingBackend>(
    chart: &mut ChartContext<
        '_,
        DB,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    robot: &Robot,
    scene: &Scene,
    arms: &[Vec<f64>],
    projection: Projection,
    legend: &mut Legend,
) -> Result<(), PlotError> {
    let mut data = Data::new(&robot.chain);
    let mut skipped = 0;
    for (k, q) in arms.iter().enumerate() {
        data.forward(&robot.chain, q);
        // An arm through an obstacle would mislead: only collision-free postures are drawn.
        if !crate::collision::is_free(robot, scene, &data) {
            skipped += 1;
            continue;
        }
        let pts: Vec<(f64, f64)> = data
            .points
            .iter()
            .map(|p| match projection {
                Projection::Xy => (p.x, p.y),
                Projection::Xz => (p.x, p.z),
            })
            .collect();
        let alpha = if k == 0 { 1.0 } else { 0.55 };
        let colour = ARM.mix(alpha);
        let label = match (k, arms.len()) {
            (0, 1 | 2) => Some("arm, home posture"),
            (1, 2) => Some("arm, clearest posture, deepest reach behind"),
            _ if k == skipped => Some("arm at samples along the self-motion"),
            _ => None,
        };
        chart
            .draw_series(std::iter::once(PathElement::new(
                pts.clone(),
                colour.stroke_width(3),
            )))
            .map_err(|e| err(e.to_string()))?;
        if let Some(label) = label {
            legend.push(Marker::Line(colour, 3), label);
        }
        chart
            .draw_series(pts.iter().map(|&p| Circle::new(p, 3, colour.filled())))
            .map_err(|e| err(e.to_string()))?;
    }
    if skipped > 0 {
        // A legend line saying what is not drawn.
        let home_collides = {
            data.forward(&robot.chain, &arms[0]);
            !crate::collision::is_free(robot, scene, &data)
        };
        let text = if skipped == 1 && home_collides && arms.len() <= 2 {
            "home posture collides: not drawn".to_string()
        } else {
            format!("{skipped} colliding posture(s) not drawn")
        };
        legend.push(Marker::Cross(SINGULAR.to_rgba()), text);
    }
    Ok(())
}

/// The self-motion plot: joint coordinates along each component (left) and the arm at
/// samples along them in the scene (right).
pub fn self_motion(
    robot: &Robot,
    scene: &Scene,
    sm: &SelfMotion,
    title: &str,
) -> Result<String, PlotError> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (1300 + CURVES_LEGEND + ARMS_LEGEND, 620))
            .into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let root = root.titled(title, ("sans-serif", 20)).map_err(err)?;
        let (left, right) = root.split_horizontally(640 + CURVES_LEGEND);
        curves(robot, sm, &left)?;
        arms_panel(robot, scene, sm, &right)?;
        root.present().map_err(err)?;
    }
    Ok(svg)
}

fn curves<DB: DrawingBackend>(
    robot: &Robot,
    sm: &SelfMotion,
    area: &DrawingArea<DB, Shift>,
) -> Result<(), PlotError> {
    // One series per joint and component, against arc length (or sample index).
    let groups: Vec<Vec<(f64, Vec<f64>)>> = match sm {
        SelfMotion::Curves(c) => c
            .iter()
            .map(|c| c.points.iter().map(|p| (p.arc, p.q.clone())).collect())
            .collect(),
        SelfMotion::Isolated(p) => p.iter().map(|p| vec![(0.0, p.q.clone())]).collect(),
        // One walk per component, against its joint-space arc length.
        SelfMotion::Sampled { walks, .. } => walks
            .iter()
            .map(|w| w.iter().map(|p| (p.arc, p.q.clone())).collect())
            .collect(),
    };
    let (mut lo, mut hi, mut smax) = (f64::INFINITY, f64::NEG_INFINITY, 0.0_f64);
    for g in &groups {
        for (s, q) in g {
            smax = smax.max(*s);
            for v in q {
                lo = lo.min(*v);
                hi = hi.max(*v);
            }
        }
    }
    if !lo.is_finite() {
        (lo, hi) = (-1.0, 1.0);
    }
    let pad = 0.05 * (hi - lo).max(1e-3);
    let xlabel = match sm {
        SelfMotion::Sampled { .. } => "joint-space arc length of the random walk",
        _ => "joint-space arc length",
    };
    let mut chart = ChartBuilder::on(area)
        .margin(12)
        .margin_right(12 + CURVES_LEGEND)
        .x_label_area_size(40)
        .y_label_area_size(50)
        .caption(
            "joint coordinates along the self-motion",
            ("sans-serif", 16),
        )
        .build_cartesian_2d(0.0..smax.max(1e-3), (lo - pad)..(hi + pad))
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc(xlabel)
        .y_desc("q (rad or m)")
        .draw()
        .map_err(err)?;
    let mut legend = Legend::default();
    for j in 0..robot.dof() {
        let colour = Palette99::pick(j).to_rgba();
        for g in &groups {
            let pts: Vec<(f64, f64)> = g.iter().map(|(s, q)| (*s, q[j])).collect();
            chart
                .draw_series(PointSeries::of_element(
                    pts.clone(),
                    2,
                    colour.filled(),
                    &|p, s, st| EmptyElement::at(p) + Circle::new((0, 0), s, st),
                ))
                .map_err(err)?;
        }
        legend.push(Marker::Dot(colour), robot.chain.joints()[j].name.clone());
    }
    legend.draw(area, &chart)?;
    Ok(())
}

fn arms_panel<DB: DrawingBackend>(
    robot: &Robot,
    scene: &Scene,
    sm: &SelfMotion,
    area: &DrawingArea<DB, Shift>,
) -> Result<(), PlotError> {
    let reach = robot.chain.reach().unwrap_or(robot.characteristic_length);
    let b = robot.chain.base_point();
    let (projection, ylabel, cy) = match robot.space {
        Space::Planar => (Projection::Xy, "y (m)", b.y),
        Space::Spatial => (Projection::Xz, "z (m)", b.z),
    };
    let mut chart = ChartBuilder::on(area)
        .margin(12)
        .margin_right(12 + ARMS_LEGEND)
        .x_label_area_size(40)
        .y_label_area_size(50)
        .caption(
            match projection {
                Projection::Xy => "the arm along the self-motion",
                Projection::Xz => "the arm along the self-motion (side view, x-z)",
            },
            ("sans-serif", 16),
        )
        .build_cartesian_2d((b.x - reach)..(b.x + reach), (cy - reach)..(cy + reach))
        .map_err(err)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("x (m)")
        .y_desc(ylabel)
        .draw()
        .map_err(err)?;
    if let Projection::Xy = projection {
        for outline in scene.outlines() {
            let pts: Vec<(f64, f64)> = outline.iter().map(|p| (p[0], p[1])).collect();
            chart
                .draw_series(std::iter::once(Polygon::new(pts, OBSTACLE.filled())))
                .map_err(err)?;
        }
    }
    // About eight arms per component, evenly along it.
    let mut arms = Vec::new();
    match sm {
        SelfMotion::Curves(c) => {
            for c in c {
                let k = c.points.len();
                let stride = (k / 8).max(1);
                arms.extend(c.points.iter().step_by(stride).map(|p| p.q.clone()));
            }
        }
        SelfMotion::Isolated(p) => arms.extend(p.iter().map(|p| p.q.clone())),
        SelfMotion::Sampled { walks, .. } => {
            for w in walks {
                let stride = (w.len() / 8).max(1);
                arms.extend(w.iter().step_by(stride).map(|p| p.q.clone()));
            }
        }
    }
    let mut legend = Legend::default();
    draw_arms(&mut chart, robot, scene, &arms, projection, &mut legend)?;
    // The task point every configuration reaches.
    if let Some(q) = arms.first() {
        let t = crate::kinematics::tool_pose(&robot.chain, q).pos;
        let at = match projection {
            Projection::Xy => (t.x, t.y),
            Projection::Xz => (t.x, t.z),
        };
        chart
            .draw_series(std::iter::once(Cross::new(at, 8, SINGULAR.stroke_width(3))))
            .map_err(err)?;
        legend.push(Marker::Cross(SINGULAR.to_rgba()), "target point");
    }
    legend.draw(area, &chart)?;
    Ok(())
}
