//! Reports written to files: a study report (Markdown or HTML by the file's extension)
//! with its SVG plots beside it, the report a whole study run writes into its directory
//! (with workspace maps of its three best designs), and the maps a later `report` copies.
//! Every set of files is written as one ([`FileSet`]): a failure leaves no partial report.

use std::path::{Path, PathBuf};

use super::plot::{self, PlotError};
use super::study::{self, StudyResults};
use crate::fom::{self, FomError};
use crate::spec::output::FileSet;
use crate::study::{Study, StudyError, optimise, run};

/// Why a report could not be written.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ReportError {
    #[error("{}: expected a .md (Markdown) or .html (HTML) file", .0.display())]
    Format(PathBuf),
    #[error(transparent)]
    Plot(#[from] PlotError),
    #[error(transparent)]
    Study(#[from] StudyError),
    #[error(transparent)]
    Fom(#[from] FomError),
    #[error("cannot write {}: {source}", .path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
}

fn io(path: &Path) -> impl Fn(std::io::Error) -> ReportError + '_ {
    move |source| ReportError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Whether a report file is HTML (.html, .htm) or Markdown (.md, .markdown); any other
/// extension is refused before any work is done.
pub fn is_html(out: &Path) -> Result<bool, ReportError> {
    let ext = out
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase());
    match ext.as_deref() {
        Some("html" | "htm") => Ok(true),
        Some("md" | "markdown") => Ok(false),
        _ => Err(ReportError::Format(out.to_path_buf())),
    }
}

/// The directory a file is written in (`.` for a bare name).
pub fn dir_of(path: &Path) -> &Path {
    path.parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."))
}

/// A results file (or the results.jsonl in a run directory), with the run's optimum.
pub fn read_results(path: &Path) -> Result<StudyResults, StudyError> {
    let file = if path.is_dir() {
        path.join("results.jsonl")
    } else {
        path.to_path_buf()
    };
    let (header, rows) = run::read_results(&file)?;
    let dir = dir_of(&file);
    Ok(StudyResults {
        header,
        rows,
        optimum: optimise::read(dir)?,
        pareto: crate::study::front::read(dir)?,
        sensitivity: crate::study::sensitivity::read(dir)?,
    })
}

/// Write a report of `studies` to `out` (Markdown or HTML by its extension) with its
/// SVG plots beside it, and `copies` (name beside the report, bytes) as part of the same
/// set of files; `extra` are images already there (name, caption). HTML is one
/// self-contained file with every plot inline. Returns the number of plots written.
pub fn write_report(
    studies: &[StudyResults],
    out: &Path,
    extra: &[(String, String)],
    copies: &[(String, Vec<u8>)],
) -> Result<usize, ReportError> {
    let html = is_html(out)?;
    let stem = out
        .file_stem()
        .map_or("report".into(), |s| s.to_string_lossy().into_owned());
    let dir = dir_of(out);
    let r = study::render(studies, &format!("{stem}-"), html, extra)?;
    let mut files = FileSet::default();
    for (name, bytes) in copies {
        let p = dir.join(name);
        files.write(&p, bytes).map_err(io(&p))?;
    }
    for (name, svg) in &r.svgs {
        let p = dir.join(name);
        files.write(&p, svg.as_bytes()).map_err(io(&p))?;
    }
    let text = if html {
        study::inline_images(&r.text, |name| {
            r.svgs
                .iter()
                .find(|(n, _)| n == name)
                .map(|(_, svg)| svg.clone())
                .or_else(|| std::fs::read_to_string(dir.join(name)).ok())
        })
    } else {
        r.text
    };
    files.write(out, text.as_bytes()).map_err(io(out))?;
    Ok(r.svgs.len())
}

/// Two designs, each evaluated in its scene, compared in `out` (Markdown or HTML by its
/// extension) with their workspace maps beside it; gives the Markdown.
pub fn write_comparison(
    designs: [(
        &crate::model::Robot,
        &crate::collision::Scene,
        &fom::EvalOptions,
    ); 2],
    out: &Path,
) -> Result<String, ReportError> {
    let html = is_html(out)?;
    let stem = out
        .file_stem()
        .map_or("compare".into(), |s| s.to_string_lossy().into_owned());
    let (columns, images, space) = super::compare::evaluate(designs, &stem)?;
    let mut files = FileSet::default();
    for (file, _, svg) in &images {
        let p = dir_of(out).join(file);
        files.write(&p, svg.as_bytes()).map_err(io(&p))?;
    }
    let md = super::compare::markdown(&columns, space, &images);
    let text = if html {
        super::compare::html(&columns, space, &images)
    } else {
        md.clone()
    };
    files.write(out, text.as_bytes()).map_err(io(out))?;
    Ok(md)
}

/// After a whole (unsharded) run: report.md and report.html in the run directory, with
/// workspace maps of the three best designs and, in a spatial study, the best design's
/// interactive 3D view ([`html3d::eval_page`](super::html3d::eval_page), written beside
/// the report as `best-1-design-N-view3d.html` and inline in report.html).
pub fn write_run_report(study: &Study, dir: &Path) -> Result<(), ReportError> {
    let results = read_results(dir)?;
    let mut extra = Vec::new();
    for (k, row) in results.ranked().iter().take(3).enumerate() {
        let Some(index) = row.design() else {
            continue;
        };
        let Ok(robot) = study.robot(index) else {
            continue;
        };
        let view = k == 0 && robot.space == crate::model::Space::Spatial;
        let mut opts = study.eval.clone();
        if view {
            opts.surfaces = VIEW_STRIDES.to_vec();
        }
        let eval = fom::evaluate(&robot, &study.scene, &opts, &|_, _| {})?;
        if view {
            let file = format!("best-1-design-{index}-{VIEW3D}");
            let p = dir.join(&file);
            let page = study_view(&robot, &study.scene, &eval);
            crate::spec::output::write_atomic(&p, page.as_bytes()).map_err(io(&p))?;
            extra.push((file.clone(), caption(&file)));
        }
        let params: Vec<String> = row
            .parameters
            .iter()
            .map(|(k, v)| format!("{k} {v}"))
            .collect();
        let label = format!("{} design {index} ({})", robot.name, params.join(", "));
        let home = std::slice::from_ref(&robot.home);
        for (name, svg) in plot::workspace_maps(&robot, &study.scene, &eval, home, &label)? {
            let file = format!("best-{}-design-{index}-{name}", k + 1);
            let p = dir.join(&file);
            crate::spec::output::write_atomic(&p, svg.as_bytes()).map_err(io(&p))?;
            extra.push((file.clone(), caption(&file)));
        }
    }
    let one = std::slice::from_ref(&results);
    write_report(one, &dir.join("report.md"), &extra, &[])?;
    write_report(one, &dir.join("report.html"), &extra, &[])?;
    Ok(())
}

/// How the best design's 3D view beside a spatial study's report ends its name.
const VIEW3D: &str = "view3d.html";

/// The strides a study report's 3D view may draw its surfaces at, finest first.
const VIEW_STRIDES: [usize; 2] = [2, 4];

/// What the 3D view may weigh inside a study's report.html (bytes, escaped for its frame):
/// the finest of its strides (every other node, every fourth) within it is drawn (the
/// coarser when neither is).
pub const VIEW_BUDGET: usize = 1 << 20;

/// The best design's 3D page for a study report: the finest surfaces within
/// [`VIEW_BUDGET`].
fn study_view(
    robot: &crate::model::Robot,
    scene: &crate::collision::Scene,
    eval: &fom::Evaluation,
) -> String {
    let mut page = String::new();
    for stride in VIEW_STRIDES {
        page = super::html3d::eval_page(robot, scene, eval, None, stride);
        if study::attribute(&page).len() <= VIEW_BUDGET {
            break;
        }
    }
    page
}

/// The caption of a best design's map or view (`best-K-design-N-REST`).
fn caption(file: &str) -> String {
    let parts: Vec<&str> = file.splitn(5, '-').collect();
    match parts.as_slice() {
        ["best", k, "design", n, rest] if *rest == VIEW3D => {
            format!("best design {k} (#{n}): 3D view (drag to turn, wheel to zoom)")
        }
        ["best", k, "design", n, rest] => format!("best design {k} (#{n}): {rest}"),
        _ => file.to_string(),
    }
}

/// Images already beside a report (file name, caption), and files to copy beside it
/// (file name, bytes).
pub type Extras = (Vec<(String, String)>, Vec<(String, Vec<u8>)>);

/// The maps of the best designs a study run left in `results` (its run directory, or
/// the directory of its results file; `study --report`), as (name, caption) for a
/// report written to `out`, with the bytes to copy beside it when it goes to another
/// directory.
pub fn run_maps(results: &Path, out: &Path) -> Result<Extras, ReportError> {
    let run_dir = if results.is_dir() {
        results
    } else {
        dir_of(results)
    };
    let mut maps: Vec<String> = std::fs::read_dir(run_dir)
        .map(|d| {
            d.filter_map(|e| e.ok())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .filter(|n| {
                    n.starts_with("best-")
                        && n.contains("-design-")
                        && (n.ends_with(".svg") || n.ends_with(VIEW3D))
                })
                .collect()
        })
        .unwrap_or_default();
    maps.sort();
    let same = std::fs::canonicalize(run_dir).ok() == std::fs::canonicalize(dir_of(out)).ok();
    let (mut extra, mut copies) = (Vec::new(), Vec::new());
    for name in maps {
        let caption = caption(&name);
        if !same {
            let p = run_dir.join(&name);
            copies.push((name.clone(), std::fs::read(&p).map_err(io(&p))?));
        }
        extra.push((name, caption));
    }
    Ok((extra, copies))
}
