//! Two designs side by side: a table of their figures of merit (value ± error, with
//! units) and their workspace maps, as Markdown and as one self-contained HTML page.

use super::files::ReportError;
use super::plot;
use crate::collision::Scene;
use crate::fom::{self, EvalOptions, Figure, Figures, Measure};
use crate::model::{Robot, Space};

/// A design's column: its name and figures.
pub type Column = (String, Figures);

/// An image of the comparison: file name, caption and SVG text.
pub type Image = (String, String, String);

/// Two designs evaluated, each in its scene: their columns and workspace maps (named
/// `{stem}-{k}-{map}`).
pub fn evaluate(
    designs: [(&Robot, &Scene, &EvalOptions); 2],
    stem: &str,
) -> Result<([Column; 2], Vec<Image>, Space), ReportError> {
    let mut columns = Vec::new();
    let mut images = Vec::new();
    for (k, (robot, scene, opts)) in designs.iter().enumerate() {
        let e = fom::evaluate(robot, scene, opts, &|_, _| {})?;
        let home = std::slice::from_ref(&robot.home);
        for (name, svg) in plot::workspace_maps(robot, scene, &e, home, &robot.name)? {
            let file = format!("{stem}-{}-{name}", k + 1);
            images.push((file, format!("{}: {name}", robot.name), svg));
        }
        columns.push((robot.name.clone(), e.figures));
    }
    let space = designs[1].0.space;
    let columns: [Column; 2] = columns.try_into().expect("two designs");
    Ok((columns, images, space))
}

/// The rows of the table: (figure with unit, first design's value, second's).
fn table(columns: &[Column; 2], space: Space) -> Vec<(String, String, String)> {
    let f = |m: &Measure| format!("{:.5} ± {:.5}", m.value, m.error);
    let area = Figure::WFree.unit(space);
    let (x, y) = (&columns[0].1, &columns[1].1);
    let mut rows: Vec<(String, String, String)> = [
        ("W0", &x.w0, &y.w0),
        ("W_free", &x.w_free, &y.w_free),
        ("excluded", &x.excluded, &y.excluded),
        ("occupied", &x.occupied, &y.occupied),
        (
            "singular_interior",
            &x.singular_interior,
            &y.singular_interior,
        ),
    ]
    .into_iter()
    .map(|(name, p, q)| (format!("{name} ({area})"), f(p), f(q)))
    .collect();
    for (o, p) in x.obstacles.iter().zip(&y.obstacles) {
        rows.push((
            format!("reach_behind_area({}) ({area})", o.name),
            f(&o.reach_behind_area),
            f(&p.reach_behind_area),
        ));
        rows.push((
            format!("reach_behind_depth({}) (m)", o.name),
            f(&o.reach_behind_depth),
            f(&p.reach_behind_depth),
        ));
    }
    rows
}

/// The comparison in Markdown (images by file name, beside it).
pub fn markdown(columns: &[Column; 2], space: Space, images: &[Image]) -> String {
    let (a, b) = (&columns[0].0, &columns[1].0);
    let mut md = format!("# {a} against {b}\n\n| figure | {a} | {b} |\n| --- | --- | --- |\n");
    for (name, p, q) in table(columns, space) {
        md.push_str(&format!("| {name} | {p} | {q} |\n"));
    }
    md.push('\n');
    for (file, caption, _) in images {
        md.push_str(&format!("![{caption}]({file})\n\n"));
    }
    md
}

/// The comparison as one self-contained HTML page (the maps inline).
pub fn html(columns: &[Column; 2], space: Space, images: &[Image]) -> String {
    let esc = |t: &str| {
        t.replace('&', "&amp;")
            .replace('<', "&lt;")
            .replace('>', "&gt;")
    };
    let mut h = format!(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{0} against {1}</title>\n<style>body{{font-family:sans-serif;margin:2em}}table{{border-collapse:collapse}}td,th{{border:1px solid #ccc;padding:4px 8px;text-align:right}}td:first-child{{text-align:left}}figure{{display:inline-block;margin:1em}}</style></head><body>\n<h1>{0} against {1}</h1>\n<table><tr><th>figure</th><th>{0}</th><th>{1}</th></tr>\n",
        esc(&columns[0].0),
        esc(&columns[1].0)
    );
    for (name, p, q) in table(columns, space) {
        h.push_str(&format!(
            "<tr><td>{}</td><td>{p}</td><td>{q}</td></tr>\n",
            esc(&name)
        ));
    }
    h.push_str("</table>\n");
    for (_, caption, svg) in images {
        let svg = svg.find("<svg").map_or(svg.as_str(), |i| &svg[i..]);
        h.push_str(&format!(
            "<figure>{svg}<figcaption>{}</figcaption></figure>\n",
            esc(caption)
        ));
    }
    h.push_str("</body></html>\n");
    h
}
