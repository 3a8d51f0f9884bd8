//! The interactive 3D page of a [`View3d`]: one self-contained HTML file that works
//! offline (three.js, the subset `tools/vendor-three.sh` bundles, inlined; the meshes
//! inline as base64 f32 positions and u32 indices), showing the arm, the obstacles and
//! the sets' surfaces in the base frame (m, z up). Drag turns the view, shift-drag pans,
//! the wheel zooms; a checkbox per mesh shows or hides it; a slice plane cuts the sets
//! above a height; the sets can be coloured by a measure
//! ([`MEASURES`](super::view3d::MEASURES)) with a legend; the pointer reads out the
//! surface, the point and the measures under it. With `#selftest` in its address the
//! page drives itself (a drag, a toggle, the slice, the colouring) and writes pixel
//! statistics of each picture into `<pre id="selftest">`, for the browser test.

use base64::Engine;

use super::motion3d::MotionView;
use super::scatter::escape;
use super::view3d::{Group, View3d, ViewMesh};

const TEMPLATE: &str = include_str!("view3d.html");
const THREE: &str = include_str!("vendor/three.min.js");

/// One line of the page's figures table: name, value, error estimate, unit.
#[derive(Debug, Clone, PartialEq)]
pub struct FigureLine {
    pub name: String,
    pub value: f64,
    pub error: f64,
    pub unit: String,
}

/// The figures table of an evaluation ([`crate::study::named_figures`]).
pub fn figure_lines(f: &crate::fom::Figures, space: crate::model::Space) -> Vec<FigureLine> {
    crate::study::named_figures(f, space)
        .into_iter()
        .map(|(name, m, unit)| FigureLine {
            name,
            value: m.value,
            error: m.error,
            unit: unit.to_string(),
        })
        .collect()
}

/// Whether a mesh is shown when the page opens: the arm, the obstacles, W_free, the
/// reach behind each obstacle and the singular trap (W0, `excluded` and the singular
/// interior enclose or overlap them, and start hidden).
fn shown(name: &str, group: Group) -> bool {
    group != Group::Sets
        || name == "W_free"
        || name == "singular_trap"
        || name.starts_with("reach_behind/")
}

/// `values` as little-endian f32, base64.
fn f32s(values: impl IntoIterator<Item = f64>) -> String {
    let bytes: Vec<u8> = values
        .into_iter()
        .flat_map(|x| (x as f32).to_le_bytes())
        .collect();
    base64::engine::general_purpose::STANDARD.encode(bytes)
}

/// Triangles' indices as little-endian u32, base64.
fn u32s(triangles: &[[u32; 3]]) -> String {
    let bytes: Vec<u8> = triangles
        .iter()
        .flatten()
        .flat_map(|i| i.to_le_bytes())
        .collect();
    base64::engine::general_purpose::STANDARD.encode(bytes)
}

/// The stride of the surfaces a page draws (every other node of the finest lattice: an
/// eighth of the triangles' count in space, a quarter of the page's size); an
/// evaluation for a page asks for it in [`EvalOptions::surfaces`](crate::fom::EvalOptions::surfaces).
pub const PAGE_STRIDE: usize = 2;

/// The 3D page of evaluation `e` of `robot` in `scene` (the `eval --html` page at
/// [`PAGE_STRIDE`], also inside a spatial study's report): the arm at its home (and at
/// `posture`, when given), the obstacles, the sets' surfaces marched at `stride` and the
/// figures. `e` must hold the surfaces at that stride (none are drawn otherwise).
pub fn eval_page(
    robot: &crate::model::Robot,
    scene: &crate::collision::Scene,
    e: &crate::fom::Evaluation,
    posture: Option<&[f64]>,
    stride: usize,
) -> String {
    let view = View3d::new(robot, scene, e, &robot.home, stride).with_posture(robot, posture);
    let names: Vec<&str> = scene.obstacles().iter().map(|o| o.name.as_str()).collect();
    let every = match stride {
        1 => "every node".to_string(),
        2 => "every other node".to_string(),
        s => format!("every {s}th node"),
    };
    let subtitle = format!(
        "{} joints{}; the lattice of {} nodes per axis, surfaces from {every}; the arm at its home.",
        robot.dof(),
        if names.is_empty() {
            String::new()
        } else {
            format!(" among {}", names.join(", "))
        },
        e.grid.resolution
    ) + if posture.is_some() {
        " The arm also at the posture asked for (posture/...)."
    } else {
        ""
    };
    page(
        &format!("{}: workspace in 3D", robot.name),
        &subtitle,
        &view,
        &figure_lines(&e.figures, robot.space),
    )
}

/// The page of `view` titled `title`, with `subtitle` (plain text) and `figures`.
pub fn page(title: &str, subtitle: &str, view: &View3d, figures: &[FigureLine]) -> String {
    let measures: Vec<serde_json::Value> = super::view3d::MEASURES
        .iter()
        .map(|(name, unit, what)| serde_json::json!([name, unit, what]))
        .collect();
    fill(title, subtitle, &view.meshes, figures, measures, None)
}

/// The motion page of `view` titled `title`, with `subtitle` and `figures` (summary
/// lines: their error NaN where they have none): the arm moving along the path, a time
/// slider and play button, the task path and the tool's path drawn, and the view's plots
/// with a marker at the instant shown.
pub fn motion_page(
    title: &str,
    subtitle: &str,
    view: &MotionView,
    figures: &[FigureLine],
) -> String {
    let links: Vec<serde_json::Value> = view
        .links
        .iter()
        .map(|l| {
            let ends = base64::engine::general_purpose::STANDARD.encode(&l.ends);
            serde_json::json!({
                "name": format!("link/{}", l.name),
                "positions": f32s(l.vertices.iter().flat_map(|p| [p.x, p.y, p.z])),
                "ends": ends,
                "indices": u32s(&l.triangles),
            })
        })
        .collect();
    // Per instant and link: the rotation (row-major), then the two ends.
    let placements = f32s(view.placements.iter().flatten().flat_map(|p| {
        let r = p.rotation;
        let [a, b] = p.ends;
        [
            r[(0, 0)],
            r[(0, 1)],
            r[(0, 2)],
            r[(1, 0)],
            r[(1, 1)],
            r[(1, 2)],
            r[(2, 0)],
            r[(2, 1)],
            r[(2, 2)],
            a.x,
            a.y,
            a.z,
            b.x,
            b.y,
            b.z,
        ]
    }));
    let plots: Vec<serde_json::Value> = view
        .plots
        .iter()
        .map(|p| {
            serde_json::json!({
                "title": p.title,
                "unit": p.unit,
                "series": p.series.iter().map(|(n, v)| serde_json::json!([n, v])).collect::<Vec<_>>(),
            })
        })
        .collect();
    let motion = serde_json::json!({
        "t": view.t,
        "links": links,
        "placements": placements,
        "tool": f32s(view.tool.iter().flatten().copied()),
        "path": (!view.path.is_empty()).then(|| f32s(view.path.iter().flatten().copied())),
        "plots": plots,
        "planar": view.planar,
    });
    fill(
        title,
        subtitle,
        &view.statics,
        figures,
        Vec::new(),
        Some(motion),
    )
}

/// The template filled with the meshes, the figures, the measures and the motion.
fn fill(
    title: &str,
    subtitle: &str,
    meshes: &[ViewMesh],
    figures: &[FigureLine],
    measures: Vec<serde_json::Value>,
    motion: Option<serde_json::Value>,
) -> String {
    let meshes: Vec<serde_json::Value> = meshes
        .iter()
        .filter(|m| !m.triangles.is_empty())
        .map(|m| {
            // Per measure, f32 per vertex (NaN where no free posture was found).
            let values: Vec<String> = m.values.iter().map(|v| f32s(v.iter().copied())).collect();
            serde_json::json!({
                "name": m.name,
                "group": match m.group {
                    Group::Arm => "arm",
                    Group::Obstacles => "obstacles",
                    Group::Sets => "sets",
                },
                "visible": shown(&m.name, m.group),
                "colour": m.colour,
                "positions": f32s(m.vertices.iter().flatten().copied()),
                "indices": u32s(&m.triangles),
                "values": values,
            })
        })
        .collect();
    let figures: Vec<serde_json::Value> = figures
        .iter()
        .map(|f| serde_json::json!([f.name, f.value, f.error, f.unit]))
        .collect();
    let mut data =
        serde_json::json!({ "meshes": meshes, "figures": figures, "measures": measures });
    if let Some(motion) = motion {
        data["motion"] = motion;
    }
    let data = data.to_string();
    // Inside <script>, only `</` could end the element early.
    let data = data.replace("</", "<\\/");
    TEMPLATE
        .replace("{{TITLE}}", &escape(title))
        .replace("{{SUBTITLE}}", &escape(subtitle))
        .replace("{{DATA}}", &data)
        .replace("{{THREE}}", THREE)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::view3d::ViewMesh;

    #[test]
    fn the_page_is_one_file_with_its_meshes_inline() {
        let view = View3d {
            meshes: vec![ViewMesh {
                name: "obstacle/</script>".into(),
                group: Group::Obstacles,
                vertices: vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
                triangles: vec![[0, 1, 2]],
                colour: [0.5, 0.5, 0.5, 1.0],
                values: vec![vec![0.25, f64::NAN, 1.0]],
            }],
        };
        let figures = [FigureLine {
            name: "w_free".into(),
            value: 1.5,
            error: 0.01,
            unit: "m^3".into(),
        }];
        let html = page("a <b>", "sub", &view, &figures);
        assert!(html.contains("<title>a &lt;b&gt;</title>"));
        assert!(
            !html.contains("obstacle/</script>"),
            "data cannot end its script"
        );
        assert!(html.contains("var THREE="));
        for attr in ["src=\"", "href=\""] {
            assert!(
                !html.contains(attr),
                "nothing loaded from elsewhere: {attr}"
            );
        }
        // Three f32 vertices as base64, nine floats.
        let start = html.find("\"positions\":\"").unwrap() + 13;
        let b64 = &html[start..start + html[start..].find('"').unwrap()];
        let bytes = base64::engine::general_purpose::STANDARD
            .decode(b64)
            .unwrap();
        assert_eq!(bytes.len(), 9 * 4);
        assert_eq!(f32::from_le_bytes(bytes[12..16].try_into().unwrap()), 1.0);
        assert!(html.contains("\"measures\":[[\"sigma_min\",\"1\""));
        let start = html.find("\"values\":[\"").unwrap() + 11;
        let b64 = &html[start..start + html[start..].find('"').unwrap()];
        let bytes = base64::engine::general_purpose::STANDARD
            .decode(b64)
            .unwrap();
        let v: Vec<f32> = bytes
            .chunks(4)
            .map(|c| f32::from_le_bytes(c.try_into().unwrap()))
            .collect();
        assert!(v[0] == 0.25 && v[1].is_nan() && v[2] == 1.0, "{v:?}");
    }
}
