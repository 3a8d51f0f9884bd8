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

use super::scatter::escape;
use super::view3d::{Group, View3d};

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

/// The page of `view` titled `title`, with `subtitle` (plain text) and `figures`.
pub fn page(title: &str, subtitle: &str, view: &View3d, figures: &[FigureLine]) -> String {
    let b64 = base64::engine::general_purpose::STANDARD;
    let meshes: Vec<serde_json::Value> = view
        .meshes
        .iter()
        .filter(|m| !m.triangles.is_empty())
        .map(|m| {
            let positions: Vec<u8> = m
                .vertices
                .iter()
                .flatten()
                .flat_map(|&x| (x as f32).to_le_bytes())
                .collect();
            let indices: Vec<u8> = m
                .triangles
                .iter()
                .flatten()
                .flat_map(|i| i.to_le_bytes())
                .collect();
            // Per measure, f32 per vertex (NaN where no free posture was found).
            let values: Vec<String> = m
                .values
                .iter()
                .map(|v| {
                    let bytes: Vec<u8> = v.iter().flat_map(|&x| (x as f32).to_le_bytes()).collect();
                    b64.encode(bytes)
                })
                .collect();
            serde_json::json!({
                "name": m.name,
                "group": match m.group {
                    Group::Arm => "arm",
                    Group::Obstacles => "obstacles",
                    Group::Sets => "sets",
                },
                "visible": shown(&m.name, m.group),
                "colour": m.colour,
                "positions": b64.encode(positions),
                "indices": b64.encode(indices),
                "values": values,
            })
        })
        .collect();
    let figures: Vec<serde_json::Value> = figures
        .iter()
        .map(|f| serde_json::json!([f.name, f.value, f.error, f.unit]))
        .collect();
    let measures: Vec<serde_json::Value> = super::view3d::MEASURES
        .iter()
        .map(|(name, unit, what)| serde_json::json!([name, unit, what]))
        .collect();
    let data = serde_json::json!({ "meshes": meshes, "figures": figures, "measures": measures })
        .to_string();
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
