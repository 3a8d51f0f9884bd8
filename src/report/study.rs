//! Study reports in Markdown and HTML (minijinja), with SVG plots: the ranking, the
//! score and each figure against each parameter, the Pareto front, and (when the caller
//! supplies them) maps of the best designs in their scenes.

use minijinja::{Environment, context};
use serde::Serialize;

use super::plot::PlotError;
use super::scatter::{Groups, PointInfo, Scatter, XAxis, scatter};
use crate::study::analysis::Analysis;
use crate::study::front::Front;
use crate::study::optimise::Optimum;
use crate::study::pareto;
use crate::study::row::{Header, Row, Value};
use crate::study::sensitivity::{SCORE, SensitivityReport};

/// One study's results file, parsed.
#[derive(Debug, Clone)]
pub struct StudyResults {
    pub header: Header,
    pub rows: Vec<Row>,
    /// The optimiser's record, when the run has one.
    pub optimum: Option<Optimum>,
    /// The front of every design the run evaluated (`front.json`), when it has one.
    pub pareto: Option<Front>,
    /// The sensitivities (`sensitivity.json`), when the run has them.
    pub sensitivity: Option<SensitivityReport>,
}

impl StudyResults {
    pub fn name(&self) -> &str {
        &self.header.study
    }

    pub fn parameters(&self) -> Vec<String> {
        self.header.parameter_names()
    }

    pub fn figures(&self) -> Vec<String> {
        self.header.figure_names()
    }

    /// Rows with status ok, best score first (ties by index).
    pub fn ranked(&self) -> Vec<&Row> {
        let mut ok: Vec<&Row> = self.rows.iter().filter(|r| r.is_ok()).collect();
        ok.sort_by(|a, b| {
            b.score_or_worst()
                .total_cmp(&a.score_or_worst())
                .then(a.index.cmp(&b.index))
        });
        ok
    }

    /// Indices (into `ranked()`) of the Pareto front over the header's `pareto` columns.
    pub fn front(&self) -> Vec<usize> {
        let cols: Vec<(String, f64)> = self
            .header
            .pareto
            .iter()
            .map(|p| (p.column.clone(), if p.sense == "min" { -1.0 } else { 1.0 }))
            .collect();
        if cols.is_empty() {
            return Vec::new();
        }
        let ranked = self.ranked();
        let points: Vec<Vec<f64>> = ranked
            .iter()
            .map(|r| {
                cols.iter()
                    .map(|(c, s)| s * r.figures.get(c).copied().unwrap_or(f64::NAN))
                    .collect()
            })
            .collect();
        pareto::ranks(&points)
            .iter()
            .enumerate()
            .filter(|(_, r)| **r == 0)
            .map(|(i, _)| i)
            .collect()
    }
}

/// What a study run did, in a line.
pub fn run_line(s: &crate::study::run::Summary) -> String {
    format!(
        "study {}: {} designs ({} evaluated now, {} from an earlier run), {} ok",
        s.study, s.designs, s.evaluated, s.resumed, s.ok
    )
}

/// What the optimiser did, in a line.
pub fn optimiser_line(o: &Optimum) -> String {
    format!(
        "optimiser: from design {} (score {} at {} cells per axis) to {} in {} evaluations{}",
        o.from_design,
        fmt_score(&o.best_sample),
        o.verification_resolution,
        fmt_score(&o.optimum),
        o.evaluations,
        if o.improved {
            ": improved beyond the error estimates"
        } else {
            ": not beyond the error estimates (tied)"
        }
    )
}

/// What the analysis after the optimiser did, in lines.
pub fn analysis_lines(a: &Analysis) -> Vec<String> {
    let mut out = Vec::new();
    if let Some(s) = &a.search {
        out.push(format!(
            "pareto search: {} generations of {} ({} designs, {} from an earlier run)",
            s.generations, s.population, s.evaluations, s.resumed
        ));
    }
    if let Some(f) = &a.front {
        out.push(format!(
            "front: {} of {} feasible designs, hypervolume {:.6} ± {:.6}",
            f.points.len(),
            f.designs,
            f.hypervolume,
            f.hypervolume_error
        ));
    }
    if let Some(r) = &a.sensitivity {
        out.push(format!("sensitivities at {} designs", r.designs.len()));
        if let Some(t) = r.designs.iter().find_map(|d| d.tolerance.as_ref()) {
            out.push(tolerance_line(t));
        }
    }
    out
}

fn tolerance_line(t: &crate::study::sensitivity::ToleranceAnalysis) -> String {
    format!(
        "tolerance ±{} mm on every length: score {:.4} ± {:.4} to first order (worst case; standard deviation {:.4}); the worst corner predicted {:.4}, evaluated {:.4} ± {:.4}: {}",
        t.tolerance * 1e3,
        t.score,
        t.worst_spread,
        t.standard_deviation,
        t.predicted,
        t.evaluated,
        t.evaluated_error,
        if t.agrees {
            "as predicted within the errors"
        } else {
            "NOT as predicted within the errors"
        }
    )
}

/// `v ± e` with a precision that shows the error's first two digits.
fn fmt_pm(v: f64, e: f64) -> String {
    if v.abs() <= 1e-9 && e <= 1e-9 {
        return "0".into();
    }
    let digits = if e > 0.0 && e.is_finite() {
        (1.0 - e.log10().floor()).clamp(0.0, 8.0) as usize
    } else {
        4
    };
    format!("{v:.digits$} ± {e:.digits$}")
}

/// The front's summary (sentences) and table (header, rows).
fn front_section(f: &Front, header: &Header) -> (Vec<String>, Vec<String>, Vec<Vec<String>>) {
    let unit = |c: &str| match header.unit_of(c) {
        "" | "1" => String::new(),
        u => format!(" ({u})"),
    };
    let names: Vec<String> = f
        .axes
        .iter()
        .map(|a| format!("{} {}{}", a.sense, a.column, unit(&a.column)))
        .collect();
    let units: Vec<&str> = f
        .axes
        .iter()
        .map(|a| header.unit_of(&a.column))
        .filter(|u| !u.is_empty() && *u != "1")
        .collect();
    let tied = f.points.iter().filter(|p| !p.tied_with.is_empty()).count();
    let lines = vec![
        format!(
            "Over every design evaluated ({} feasible: samples, optimiser and search), {} are on the front of {}. Hypervolume {} {} (from {} to {} with every point moved by its errors), against the reference ({}).",
            f.designs,
            f.points.len(),
            names.join(", "),
            fmt_pm(f.hypervolume, f.hypervolume_error),
            if units.is_empty() {
                String::new()
            } else {
                units.join(" x ")
            },
            fmt_num(Some(f.hypervolume_range[0])),
            fmt_num(Some(f.hypervolume_range[1])),
            f.reference
                .iter()
                .map(|v| format!("{v:.4}"))
                .collect::<Vec<_>>()
                .join(", ")
        ),
        format!(
            "{tied} of the {} front points are tied with another within their errors; {} designs off the front are within its errors (no front point dominates them by more than both errors).",
            f.points.len(),
            f.within_errors.len()
        ),
    ];
    let mut cols = vec!["design".to_string()];
    cols.extend(
        f.axes
            .iter()
            .map(|a| format!("{}{}", a.column, unit(&a.column))),
    );
    cols.push("tied with".into());
    let rows = f
        .points
        .iter()
        .map(|p| {
            let mut r = vec![p.index.to_string()];
            r.extend(p.values.iter().zip(&p.errors).map(|(v, e)| fmt_pm(*v, *e)));
            r.push(
                p.tied_with
                    .iter()
                    .map(|i| i.to_string())
                    .collect::<Vec<_>>()
                    .join(", "),
            );
            r
        })
        .collect();
    (lines, cols, rows)
}

/// Two studies' fronts over the same figures, in sentences: how many of each one's
/// points the other covers (dominates, equals or ties within both errors), and both
/// hypervolumes against one reference (the worse of the two in every figure). Empty when
/// the fronts are of different figures.
pub fn fronts_compared(a: (&str, &Front), b: (&str, &Front)) -> Vec<String> {
    let (fa, fb) = (a.1, b.1);
    let same = fa.axes.len() == fb.axes.len()
        && fa
            .axes
            .iter()
            .zip(&fb.axes)
            .all(|(x, y)| x.column == y.column && x.sense == y.sense);
    if !same {
        return Vec::new();
    }
    let reference: Vec<f64> = fa
        .axes
        .iter()
        .enumerate()
        .map(|(k, ax)| {
            let s = ax.sign();
            s * (s * fa.reference[k]).min(s * fb.reference[k])
        })
        .collect();
    let (ha, hb) = (fa.hypervolume_at(&reference), fb.hypervolume_at(&reference));
    let (ca, na) = fa.coverage(fb);
    let (cb, nb) = fb.coverage(fa);
    let pct = |c: usize, n: usize| 100.0 * c as f64 / n.max(1) as f64;
    vec![
        format!(
            "{}'s front ({} points from {} designs) covers {ca} of the {na} points of {}'s ({:.1} %): each is dominated or tied within both errors by one of its points; {}'s covers {cb} of {nb} ({:.1} %).",
            a.0,
            fa.points.len(),
            fa.designs,
            b.0,
            pct(ca, na),
            b.0,
            pct(cb, nb)
        ),
        format!(
            "Against one reference ({}): hypervolume {:.6} for {} and {:.6} for {} ({:+.2} %).",
            reference
                .iter()
                .map(|v| format!("{v:.4}"))
                .collect::<Vec<_>>()
                .join(", "),
            ha,
            a.0,
            hb,
            b.0,
            100.0 * (ha - hb) / hb.abs().max(f64::MIN_POSITIVE)
        ),
    ]
}

/// One design's sensitivities as a table, for a report.
#[derive(Serialize)]
struct SensitivityTable {
    title: String,
    columns: Vec<String>,
    rows: Vec<Vec<String>>,
    /// The score's derivatives in words, and the tolerance analysis.
    notes: Vec<String>,
}

fn sensitivity_tables(r: &SensitivityReport, header: &Header) -> Vec<SensitivityTable> {
    r.designs
        .iter()
        .map(|d| {
            let params: Vec<&crate::study::sensitivity::ParameterSensitivity> =
                d.by_parameter.iter().collect();
            let mut columns = vec!["figure".to_string()];
            columns.extend(params.iter().map(|p| format!("per m of {}", p.parameter)));
            let figures: Vec<String> = header
                .figures
                .iter()
                .map(|c| c.name.clone())
                .chain(std::iter::once(SCORE.to_string()))
                .collect();
            let rows = figures
                .iter()
                .map(|f| {
                    let u = header.unit_of(f);
                    let mut row = vec![match u {
                        "" | "1" => f.clone(),
                        u => format!("{f} ({u})"),
                    }];
                    for p in &params {
                        row.push(match p.derivatives.iter().find(|x| &x.figure == f) {
                            Some(x) => format!(
                                "{}{}",
                                fmt_pm(x.value, x.error),
                                if x.consistent { "" } else { " *" }
                            ),
                            None => "-".into(),
                        });
                    }
                    row
                })
                .collect();
            let mut notes: Vec<String> = params
                .iter()
                .filter_map(|p| {
                    if let Some(why) = &p.reason {
                        return Some(format!("No derivatives by {}: {why}.", p.parameter));
                    }
                    let x = p.derivatives.iter().find(|x| x.figure == SCORE)?;
                    Some(format!(
                        "The score {} {} per m of {} (at {:.4} m, steps of {:.4} and {:.4} m{}).",
                        if x.value >= 0.0 { "grows" } else { "shrinks" },
                        fmt_pm(x.value.abs(), x.error),
                        p.parameter,
                        p.value,
                        p.step,
                        p.step / 2.0,
                        if x.consistent {
                            ""
                        } else {
                            "; the two steps differ by more than the errors"
                        }
                    ))
                })
                .collect();
            // Each parameter's largest derivative beyond its error among the figures the
            // study scores or fronts, in words.
            let asked: Vec<&str> = header
                .objective
                .iter()
                .map(|t| t.column.as_str())
                .chain(header.pareto.iter().map(|a| a.column.as_str()))
                .collect();
            for p in &params {
                if let Some(x) = p
                    .derivatives
                    .iter()
                    .filter(|x| asked.contains(&x.figure.as_str()) && x.value.abs() > x.error)
                    .max_by(|a, b| (a.value.abs() - a.error).total_cmp(&(b.value.abs() - b.error)))
                {
                    let u = match header.unit_of(&x.figure) {
                        "" | "1" => String::new(),
                        u => format!(" {u}"),
                    };
                    let (v, e) = fmt_pm(x.value.abs(), x.error)
                        .split_once(" ± ")
                        .map(|(a, b)| (a.to_string(), b.to_string()))
                        .unwrap_or_default();
                    notes.push(format!(
                        "{} {} {v}{u} per m of {} (± {e}).",
                        x.figure,
                        if x.value >= 0.0 { "grows" } else { "shrinks" },
                        p.parameter,
                    ));
                }
            }
            if let Some(t) = &d.tolerance {
                notes.push(format!("{}.", tolerance_line(t)));
            }
            let values: Vec<String> = d
                .parameters
                .iter()
                .map(|(k, v)| format!("{k} {}", fmt_value(Some(v))))
                .collect();
            SensitivityTable {
                title: format!(
                    "{} ({}; {} nodes per axis)",
                    match &d.design {
                        crate::study::row::RowId::Label(l) if l == "optimum" =>
                            "the optimum".into(),
                        id => format!("front point {id}"),
                    },
                    values.join(", "),
                    d.resolution
                ),
                columns,
                rows,
                notes,
            }
        })
        .collect()
}

/// A row's score with its error (`v ± e`, or `v` without one), or its status when it
/// has no score.
pub fn fmt_score(r: &Row) -> String {
    match (r.score, r.score_error) {
        (Some(v), Some(e)) if e > 0.0 => format!("{v:.4} ± {e:.4}"),
        (Some(v), _) => format!("{v:.4}"),
        _ => r.status.name().to_string(),
    }
}

fn fmt_num(v: Option<f64>) -> String {
    v.map_or_else(|| "-".into(), |x| format!("{x:.4}"))
}

fn fmt_value(v: Option<&Value>) -> String {
    match v {
        Some(Value::Real(x)) => format!("{x:.4}"),
        Some(Value::Count(n)) => n.to_string(),
        Some(Value::Choice(s)) => s.clone(),
        None => "-".into(),
    }
}

#[derive(Serialize)]
struct Section {
    name: String,
    designs: usize,
    ok: usize,
    infeasible: usize,
    failed: usize,
    columns: Vec<String>,
    ranking: Vec<Vec<String>>,
    front: Vec<Vec<String>>,
    /// The Pareto front's rows of `table`, best rank first (the HTML table, sortable
    /// like the ranking).
    front_table: Vec<Vec<(String, String)>>,
    /// Every evaluated design, each cell as (shown text, sort key), errors as `± e`.
    table: Vec<Vec<(String, String)>>,
    images: Vec<Image>,
    /// Interactive 3D pages (the best design of a spatial study), shown before the plots.
    views: Vec<Image>,
    /// What the optimiser found (sentences), when the run has a record.
    optimiser: Vec<String>,
    /// The front of every design evaluated: sentences, the table's header and rows.
    pareto_lines: Vec<String>,
    pareto_columns: Vec<String>,
    pareto_rows: Vec<Vec<String>>,
    sensitivities: Vec<SensitivityTable>,
}

/// A plot in a report: its file, caption, and an anchor (a design's map).
#[derive(Serialize)]
struct Image {
    file: String,
    caption: String,
    anchor: Option<String>,
    /// An interactive 3D page (`.html`): a frame in HTML, a link in Markdown.
    view: bool,
}

impl Image {
    fn new(file: String, caption: String) -> Self {
        Self {
            view: file.ends_with(".html"),
            file,
            caption,
            anchor: None,
        }
    }
}

/// The design of a best-design map file (`best-K-design-N-...svg`).
fn map_design(file: &str) -> Option<usize> {
    let rest = file.split("-design-").nth(1)?;
    rest.split('-').next()?.parse().ok()
}

/// Whether a parameter's values are discrete (choices or counts).
fn is_discrete<'a>(mut values: impl Iterator<Item = Option<&'a Value>>) -> bool {
    values.any(|v| matches!(v, Some(Value::Choice(_) | Value::Count(_))))
}

/// The axis positions of parameter `p` over `ranked`, and for a discrete parameter its
/// ticks: choices at 0, 1, ... in the header's order (`choices`), counts at their value.
fn axis_values(
    ranked: &[&Row],
    p: &str,
    choices: Option<&[String]>,
) -> (Vec<f64>, Option<Vec<(f64, String)>>) {
    let values: Vec<Option<&Value>> = ranked.iter().map(|r| r.parameters.get(p)).collect();
    if !is_discrete(values.iter().copied()) {
        let xs = values
            .iter()
            .map(|v| match v {
                Some(Value::Real(x)) => *x,
                _ => f64::NAN,
            })
            .collect();
        return (xs, None);
    }
    let mut names: Vec<String> = choices.map(|c| c.to_vec()).unwrap_or_default();
    let mut counts: Vec<i64> = Vec::new();
    let xs = values
        .iter()
        .map(|v| match v {
            Some(Value::Choice(c)) => {
                let i = names.iter().position(|n| n == c).unwrap_or_else(|| {
                    names.push(c.clone());
                    names.len() - 1
                });
                i as f64
            }
            Some(Value::Count(n)) => {
                let n = *n as i64;
                if !counts.contains(&n) {
                    counts.push(n);
                }
                n as f64
            }
            _ => f64::NAN,
        })
        .collect();
    counts.sort_unstable();
    // A count sits at its own value; a choice at its position among the choices.
    let ticks: Vec<(f64, String)> = if counts.is_empty() {
        names
            .iter()
            .enumerate()
            .map(|(i, n)| (i as f64, n.clone()))
            .collect()
    } else {
        counts.iter().map(|n| (*n as f64, n.to_string())).collect()
    };
    (xs, Some(ticks))
}

/// A rendered report: the Markdown or HTML text and the SVG files it links.
pub struct Rendered {
    pub text: String,
    pub svgs: Vec<(String, String)>,
}

/// Render studies (one section each). `prefix` names the SVG files; `extra_images` are
/// (file, caption) pairs already written by the caller (maps of the best designs).
pub fn render(
    studies: &[StudyResults],
    prefix: &str,
    html: bool,
    extra_images: &[(String, String)],
) -> Result<Rendered, PlotError> {
    let mut svgs = Vec::new();
    let mut sections = Vec::new();
    for (si, s) in studies.iter().enumerate() {
        let ranked = s.ranked();
        let params = s.parameters();
        let figures = s.figures();
        let mut images = Vec::new();
        let tag = format!("{prefix}{si}");
        // Column titles carry their units (none for counts, choices and ratios).
        let titled = |name: &str, unit: &str| match unit {
            "" | "1" => name.to_string(),
            u => format!("{name} ({u})"),
        };
        let column = |p: &str| s.header.parameters.iter().find(|c| c.name == p);
        // Designs with a map in this report (their figures get an anchor).
        let mapped: Vec<usize> = if si == 0 {
            extra_images
                .iter()
                .filter_map(|(f, _)| map_design(f))
                .collect()
        } else {
            Vec::new()
        };
        let info: Vec<PointInfo> = ranked
            .iter()
            .map(|r| {
                let values: Vec<String> = params
                    .iter()
                    .map(|p| format!("{p} = {}", fmt_value(r.parameters.get(p))))
                    .collect();
                PointInfo {
                    hover: format!(
                        "design {}: {}; score {}",
                        r.index,
                        values.join(", "),
                        fmt_num(r.score)
                    ),
                    link: r
                        .design()
                        .filter(|d| mapped.contains(d))
                        .map(|d| format!("#design-{d}")),
                }
            })
            .collect();
        // Colour by the first discrete parameter (other than the one on the axis).
        let discrete: Vec<&String> = params
            .iter()
            .filter(|p| is_discrete(ranked.iter().map(|r| r.parameters.get(p.as_str()))))
            .collect();
        for p in &params {
            let (xs, ticks) = axis_values(&ranked, p, column(p).map(|c| c.choices.as_slice()));
            let x = XAxis {
                label: titled(p, column(p).map_or("", |c| c.unit.as_str())),
                ticks,
            };
            let groups = discrete.iter().find(|d| **d != p).map(|d| {
                let (vals, ticks) =
                    axis_values(&ranked, d, column(d).map(|c| c.choices.as_slice()));
                let ticks = ticks.unwrap_or_default();
                Groups {
                    title: d.to_string(),
                    names: ticks.iter().map(|t| t.1.clone()).collect(),
                    of: vals
                        .iter()
                        .map(|v| ticks.iter().position(|t| t.0 == *v).unwrap_or(0))
                        .collect(),
                }
            });
            let score: Vec<(f64, f64)> = xs
                .iter()
                .zip(&ranked)
                .map(|(x, r)| (*x, r.score.unwrap_or(f64::NAN)))
                .collect();
            let name = format!("{tag}-score-vs-{p}.svg");
            svgs.push((
                name.clone(),
                scatter(&Scatter {
                    title: &format!("score against {p}"),
                    x: x.clone(),
                    ylabel: "score",
                    points: &score,
                    groups: groups.as_ref(),
                    info: &info,
                    ..Scatter::default()
                })?,
            ));
            images.push(Image::new(name, format!("score against {p}")));
            for f in &figures {
                let pts: Vec<(f64, f64)> = xs
                    .iter()
                    .zip(&ranked)
                    .map(|(x, r)| (*x, r.figures.get(f).copied().unwrap_or(f64::NAN)))
                    .collect();
                let name = format!("{tag}-{}-vs-{p}.svg", f.replace(['[', ']'], "_"));
                svgs.push((
                    name.clone(),
                    scatter(&Scatter {
                        title: &format!("{f} against {p}"),
                        x: x.clone(),
                        ylabel: &titled(f, s.header.unit_of(f)),
                        points: &pts,
                        groups: groups.as_ref(),
                        info: &info,
                        ..Scatter::default()
                    })?,
                ));
                images.push(Image::new(name, format!("{f} against {p}")));
            }
        }
        let front = s.front();
        let pareto_cols: Vec<String> = s.header.pareto.iter().map(|p| p.column.clone()).collect();
        if pareto_cols.len() >= 2 {
            let get = |r: &Row, c: &str| r.figures.get(c).copied().unwrap_or(f64::NAN);
            let all: Vec<(f64, f64)> = ranked
                .iter()
                .map(|r| (get(r, &pareto_cols[0]), get(r, &pareto_cols[1])))
                .collect();
            let hi: Vec<(f64, f64)> = front.iter().map(|&i| all[i]).collect();
            let name = format!("{tag}-pareto.svg");
            let x = XAxis {
                label: titled(&pareto_cols[0], s.header.unit_of(&pareto_cols[0])),
                ticks: None,
            };
            svgs.push((
                name.clone(),
                scatter(&Scatter {
                    title: "Pareto front",
                    x,
                    ylabel: &titled(&pareto_cols[1], s.header.unit_of(&pareto_cols[1])),
                    points: &all,
                    highlight: &hi,
                    highlight_dots: true,
                    info: &info,
                    ..Scatter::default()
                })?,
            ));
            images.insert(0, Image::new(name, "Pareto front (red)".into()));
        }
        // Column titles carry their units (none for counts, choices and ratios).
        let titled = |name: &str, unit: &str| match unit {
            "" | "1" => name.to_string(),
            u => format!("{name} ({u})"),
        };
        let mut columns = vec!["rank".to_string(), "design".to_string()];
        columns.extend(s.header.parameters.iter().map(|p| titled(&p.name, &p.unit)));
        columns.push("score".into());
        columns.extend(figures.iter().map(|f| titled(f, s.header.unit_of(f))));
        // Ties: a score within the errors of a better-ranked one (the best such rank).
        let ties: Vec<Option<usize>> = ranked
            .iter()
            .enumerate()
            .map(|(k, r)| {
                let (v, e) = (r.score?, r.score_error.unwrap_or(0.0));
                ranked[..k].iter().position(|b| {
                    b.score
                        .is_some_and(|bv| (bv - v).abs() <= e + b.score_error.unwrap_or(0.0))
                })
            })
            .collect();
        let score_text = |k: usize, r: &Row| {
            let base = fmt_score(r);
            match ties.get(k).copied().flatten() {
                Some(j) => format!("{base} (tied with rank {})", j + 1),
                None => base,
            }
        };
        let row_cells = |k: usize, r: &Row| {
            let mut c = vec![(k + 1).to_string(), r.index.to_string()];
            c.extend(params.iter().map(|p| fmt_value(r.parameters.get(p))));
            c.push(score_text(k, r));
            c.extend(figures.iter().map(|f| fmt_num(r.figures.get(f).copied())));
            c
        };
        let count = |status: crate::study::row::Status| {
            s.rows.iter().filter(|r| r.status == status).count()
        };
        if si == 0 {
            // A design's first picture takes its anchor.
            let mut anchored = Vec::new();
            images.extend(extra_images.iter().map(|(f, c)| {
                Image {
                    anchor: map_design(f)
                        .filter(|d| !anchored.contains(d))
                        .inspect(|d| anchored.push(*d))
                        .map(|d| format!("design-{d}")),
                    ..Image::new(f.clone(), c.clone())
                }
            }));
        }
        let key = |v: Option<f64>| v.map_or(String::new(), |x| format!("{x}"));
        let table: Vec<Vec<(String, String)>> = ranked
            .iter()
            .enumerate()
            .map(|(k, r)| {
                let mut c = vec![
                    ((k + 1).to_string(), (k + 1).to_string()),
                    (r.index.to_string(), r.index.to_string()),
                ];
                for p in &params {
                    let v = r.parameters.get(p);
                    let sort = match v {
                        Some(Value::Real(x)) => format!("{x}"),
                        Some(Value::Count(n)) => n.to_string(),
                        _ => fmt_value(v),
                    };
                    c.push((fmt_value(v), sort));
                }
                c.push((score_text(k, r), key(r.score)));
                for f in &figures {
                    let v = r.figures.get(f).copied();
                    let shown = match (v, r.errors.get(f)) {
                        (Some(x), Some(e)) if *e > 0.0 => format!("{x:.4} ± {e:.4}"),
                        _ => fmt_num(v),
                    };
                    c.push((shown, key(v)));
                }
                c
            })
            .collect();
        let mut optimiser = Vec::new();
        if let Some(o) = &s.optimum {
            let score = fmt_score;
            let values = |r: &Row| {
                params
                    .iter()
                    .map(|p| {
                        let unit = column(p).map_or("", |c| c.unit.as_str());
                        let unit = if unit == "1" { "" } else { unit };
                        format!("{p} = {} {unit}", fmt_value(r.parameters.get(p)))
                            .trim_end()
                            .to_string()
                    })
                    .collect::<Vec<_>>()
                    .join(", ")
            };
            optimiser.push(format!(
                "Started from the best sampled designs (the best search from design {}); {} \
                 evaluations. Re-evaluated at {} nodes per axis: the best sample scores {}, \
                 the optimum {}{}.",
                o.from_design,
                o.evaluations,
                o.verification_resolution,
                score(&o.best_sample),
                score(&o.optimum),
                match o.verified.len() {
                    0 | 1 => String::new(),
                    n => format!(
                        " (the best of the {n} leading candidates there: {})",
                        o.verified.iter().map(score).collect::<Vec<_>>().join(", ")
                    ),
                }
            ));
            optimiser.push(if o.improved {
                "Verdict: improved (the optimum beats the best sample by more than their errors)."
                    .into()
            } else {
                "Verdict: tied (the optimum is within the errors of the best sample).".into()
            });
            optimiser.push(format!("Optimum: {}.", values(&o.optimum)));
            optimiser.push(
                "The plot shows each candidate's score at the study's evaluation settings \
                 (the best so far in red); the verdict compares the re-evaluated ones."
                    .into(),
            );
            // Its path: every evaluation's score, and the best so far.
            let path: Vec<(f64, f64)> = o
                .history
                .iter()
                .enumerate()
                .map(|(k, r)| ((k + 1) as f64, r.score.unwrap_or(f64::NAN)))
                .collect();
            let mut best = f64::NEG_INFINITY;
            let so_far: Vec<(f64, f64)> = path
                .iter()
                .filter(|p| p.1.is_finite())
                .map(|&(k, v)| {
                    best = best.max(v);
                    (k, best)
                })
                .collect();
            if !path.is_empty() {
                let hover: Vec<PointInfo> = o
                    .history
                    .iter()
                    .enumerate()
                    .map(|(k, r)| PointInfo {
                        hover: format!("evaluation {}: {}; score {}", k + 1, values(r), score(r)),
                        link: None,
                    })
                    .collect();
                let name = format!("{tag}-optimiser.svg");
                svgs.push((
                    name.clone(),
                    scatter(&Scatter {
                        title: "optimiser: score of each evaluation, best so far (red)",
                        x: XAxis {
                            label: "evaluation".into(),
                            ticks: None,
                        },
                        ylabel: "score",
                        points: &path,
                        highlight: &so_far,
                        info: &hover,
                        ..Scatter::default()
                    })?,
                ));
                images.insert(0, Image::new(name, "the optimiser's path".into()));
            }
        }
        let (views, images) = images.into_iter().partition(|i| i.view);
        let (pareto_lines, pareto_columns, pareto_rows) = s
            .pareto
            .as_ref()
            .map(|f| front_section(f, &s.header))
            .unwrap_or_default();
        sections.push(Section {
            pareto_lines,
            pareto_columns,
            pareto_rows,
            sensitivities: s
                .sensitivity
                .as_ref()
                .map(|r| sensitivity_tables(r, &s.header))
                .unwrap_or_default(),
            optimiser,
            name: s.name().to_string(),
            designs: s.rows.len(),
            ok: ranked.len(),
            infeasible: count(crate::study::row::Status::Infeasible),
            failed: count(crate::study::row::Status::Failed)
                + count(crate::study::row::Status::Invalid),
            ranking: ranked
                .iter()
                .take(10)
                .enumerate()
                .map(|(k, r)| row_cells(k, r))
                .collect(),
            front: front.iter().map(|&i| row_cells(i, ranked[i])).collect(),
            front_table: front.iter().map(|&i| table[i].clone()).collect(),
            table,
            columns,
            views,
            images,
        });
    }
    let fronts: Vec<String> = match studies {
        [a, b] => match (&a.pareto, &b.pareto) {
            (Some(fa), Some(fb)) => fronts_compared(
                (&format!("A ({})", a.name()), fa),
                (&format!("B ({})", b.name()), fb),
            ),
            _ => Vec::new(),
        },
        _ => Vec::new(),
    };
    let mut env = Environment::new();
    env.add_template("md", MARKDOWN).expect("valid template");
    env.add_template("html", HTML).expect("valid template");
    let text = env
        .get_template(if html { "html" } else { "md" })
        .and_then(|t| {
            t.render(context! {
                sections => minijinja::Value::from(minijinja::value::Serde(&sections)),
                fronts => fronts,
            })
        })
        .map_err(|e| PlotError(format!("template: {e}")))?;
    Ok(Rendered { text, svgs })
}

/// Replace each `<img src="NAME" alt="...">` whose SVG `lookup` knows by the SVG itself
/// (without its XML prolog), and each `<iframe src="NAME"` whose page it knows by
/// `<iframe srcdoc="PAGE"` (the page escaped for the attribute), so that an HTML report
/// is one self-contained file.
pub fn inline_images(html: &str, lookup: impl Fn(&str) -> Option<String>) -> String {
    let html = inline_frames(html, &lookup);
    let mut out = String::with_capacity(html.len());
    let mut rest = html.as_str();
    while let Some(i) = rest.find("<img src=\"") {
        out.push_str(&rest[..i]);
        let after = &rest[i + 10..];
        let (Some(q), Some(end)) = (after.find('"'), after.find('>')) else {
            out.push_str(&rest[i..]);
            return out;
        };
        match lookup(&after[..q]) {
            Some(svg) => {
                let svg = svg.find("<svg").map_or(svg.as_str(), |k| &svg[k..]);
                out.push_str(svg.trim_end());
            }
            None => out.push_str(&rest[i..i + 10 + end + 1]),
        }
        rest = &after[end + 1..];
    }
    out.push_str(rest);
    out
}

/// `text` escaped for a double-quoted HTML attribute (`&` and `"`; a page inside
/// `srcdoc` keeps its `<` and `>`).
pub fn attribute(text: &str) -> String {
    text.replace('&', "&amp;").replace('"', "&quot;")
}

/// Each `<iframe src="NAME"` whose page `lookup` knows as `<iframe srcdoc="PAGE"`.
fn inline_frames(html: &str, lookup: &impl Fn(&str) -> Option<String>) -> String {
    const TAG: &str = "<iframe src=\"";
    let mut out = String::with_capacity(html.len());
    let mut rest = html;
    while let Some(i) = rest.find(TAG) {
        out.push_str(&rest[..i + TAG.len()]);
        let after = &rest[i + TAG.len()..];
        let Some(q) = after.find('"') else {
            break;
        };
        match lookup(&after[..q]) {
            Some(page) => {
                out.truncate(out.len() - TAG.len());
                out.push_str("<iframe srcdoc=\"");
                out.push_str(&attribute(&page));
            }
            None => out.push_str(&after[..q]),
        }
        rest = &after[q..];
    }
    out.push_str(rest);
    out
}

const MARKDOWN: &str = r#"{% for s in sections %}# Study `{{ s.name }}`

{{ s.designs }} designs: {{ s.ok }} evaluated, {{ s.infeasible }} infeasible, {{ s.failed }} failed or invalid.

## Ranking (best score first)

| {{ s.columns | join(" | ") }} |
|{% for c in s.columns %} --- |{% endfor %}
{% for r in s.ranking %}| {{ r | join(" | ") }} |
{% endfor %}
{% if s.front %}## Pareto front

| {{ s.columns | join(" | ") }} |
|{% for c in s.columns %} --- |{% endfor %}
{% for r in s.front %}| {{ r | join(" | ") }} |
{% endfor %}{% endif %}
{% if s.optimiser %}## Optimiser

{% for line in s.optimiser %}{{ line }}

{% endfor %}{% endif %}{% if s.pareto_lines %}## Front of every design evaluated

{% for line in s.pareto_lines %}{{ line }}

{% endfor %}| {{ s.pareto_columns | join(" | ") }} |
|{% for c in s.pareto_columns %} --- |{% endfor %}
{% for r in s.pareto_rows %}| {{ r | join(" | ") }} |
{% endfor %}
{% endif %}{% if s.sensitivities %}## Sensitivities

Central differences in each figure's unit per m; * marks a derivative whose two steps differ by more than the figures' errors.
{% for t in s.sensitivities %}
### At {{ t.title }}

| {{ t.columns | join(" | ") }} |
|{% for c in t.columns %} --- |{% endfor %}
{% for r in t.rows %}| {{ r | join(" | ") }} |
{% endfor %}
{% for n in t.notes %}{{ n }}

{% endfor %}{% endfor %}{% endif %}{% if s.views %}## Best design in 3D
{% for img in s.views %}
[{{ img.caption }}]({{ img.file }})
{% endfor %}
{% endif %}## Plots
{% for img in s.images %}
![{{ img.caption }}]({{ img.file }})
{% endfor %}
{% endfor %}{% if fronts %}# Fronts compared

{% for line in fronts %}{{ line }}

{% endfor %}{% endif %}"#;

const HTML: &str = r#"<!doctype html>
<html lang="en"><head><meta charset="utf-8"><meta name="viewport" content="width=device-width, initial-scale=1"><title>redarm report</title>
<style>
body{font-family:sans-serif;margin:1.5em;max-width:1320px}
.scroll{overflow-x:auto;max-height:70vh;overflow-y:auto;border:1px solid #ddd}
table{border-collapse:collapse;font-size:12px}
td,th{border:1px solid #ccc;padding:2px 6px;text-align:right;white-space:nowrap}
th{background:#f4f4f4;position:sticky;top:0;cursor:pointer}
th[data-dir="asc"]::after{content:" \25B2"}th[data-dir="desc"]::after{content:" \25BC"}
tr:hover td{background:#eef5ff}
figure{display:inline-block;margin:4px;vertical-align:top}
figure svg{width:420px;height:auto}
figcaption{font-size:12px;text-align:center}
figure.view3d{display:block}
figure.view3d iframe{width:100%;height:640px;border:1px solid #ddd}
input{margin:6px 0;padding:3px;width:20em}
</style>
</head><body>
{% for s in sections %}<h1>Study <code>{{ s.name }}</code></h1>
<p>{{ s.designs }} designs: {{ s.ok }} evaluated, {{ s.infeasible }} infeasible, {{ s.failed }} failed or invalid. Click a column to sort; type to filter.</p>
<h2>Ranking (best score first)</h2>
<input type="search" placeholder="filter designs" data-table="rank{{ loop.index0 }}" oninput="filterRows(this)">
<div class="scroll"><table class="sortable" id="rank{{ loop.index0 }}"><thead><tr>{% for c in s.columns %}<th>{{ c }}</th>{% endfor %}</tr></thead>
<tbody>{% for r in s.table %}<tr>{% for c in r %}<td data-v="{{ c[1] }}">{{ c[0] }}</td>{% endfor %}</tr>
{% endfor %}</tbody></table></div>
{% if s.front_table %}<h2>Pareto front</h2>
<div class="scroll"><table class="sortable" id="front{{ loop.index0 }}"><thead><tr>{% for c in s.columns %}<th>{{ c }}</th>{% endfor %}</tr></thead>
<tbody>{% for r in s.front_table %}<tr>{% for c in r %}<td data-v="{{ c[1] }}">{{ c[0] }}</td>{% endfor %}</tr>
{% endfor %}</tbody></table></div>{% endif %}
{% if s.optimiser %}<h2>Optimiser</h2>
{% for line in s.optimiser %}<p>{{ line }}</p>
{% endfor %}{% endif %}{% if s.pareto_lines %}<h2>Front of every design evaluated</h2>
{% for line in s.pareto_lines %}<p>{{ line }}</p>
{% endfor %}<div class="scroll"><table><thead><tr>{% for c in s.pareto_columns %}<th>{{ c }}</th>{% endfor %}</tr></thead>
<tbody>{% for r in s.pareto_rows %}<tr>{% for c in r %}<td>{{ c }}</td>{% endfor %}</tr>
{% endfor %}</tbody></table></div>{% endif %}{% if s.sensitivities %}<h2>Sensitivities</h2>
<p>Central differences in each figure's unit per m; * marks a derivative whose two steps differ by more than the figures' errors.</p>
{% for t in s.sensitivities %}<h3>At {{ t.title }}</h3>
<div class="scroll"><table><thead><tr>{% for c in t.columns %}<th>{{ c }}</th>{% endfor %}</tr></thead>
<tbody>{% for r in t.rows %}<tr>{% for c in r %}<td>{{ c }}</td>{% endfor %}</tr>
{% endfor %}</tbody></table></div>
{% for n in t.notes %}<p>{{ n }}</p>
{% endfor %}{% endfor %}{% endif %}{% if s.views %}<h2>Best design in 3D</h2>
{% for img in s.views %}<figure{% if img.anchor %} id="{{ img.anchor }}"{% endif %} class="view3d"><iframe src="{{ img.file }}" title="{{ img.caption }}"></iframe><figcaption>{{ img.caption }}</figcaption></figure>
{% endfor %}{% endif %}<h2>Plots</h2>
{% for img in s.images %}<figure{% if img.anchor %} id="{{ img.anchor }}"{% endif %}><img src="{{ img.file }}" alt="{{ img.caption }}"><figcaption>{{ img.caption }}</figcaption></figure>
{% endfor %}{% endfor %}
{% if fronts %}<h1>Fronts compared</h1>
{% for line in fronts %}<p>{{ line }}</p>
{% endfor %}{% endif %}
<script>
function sortTable(t, i, dir) {
  var body = t.tBodies[0], rows = Array.prototype.slice.call(body.rows);
  rows.sort(function (a, b) {
    var x = a.cells[i].getAttribute("data-v"), y = b.cells[i].getAttribute("data-v");
    var fx = parseFloat(x), fy = parseFloat(y);
    var c = (isNaN(fx) || isNaN(fy)) ? String(x).localeCompare(String(y)) : fx - fy;
    return dir === "asc" ? c : -c;
  });
  rows.forEach(function (r) { body.appendChild(r); });
  Array.prototype.forEach.call(t.tHead.rows[0].cells, function (h, k) { h.setAttribute("data-dir", k === i ? dir : ""); });
}
function filterRows(input) {
  var q = input.value.toLowerCase(), t = document.getElementById(input.getAttribute("data-table"));
  Array.prototype.forEach.call(t.tBodies[0].rows, function (r) { r.style.display = r.textContent.toLowerCase().indexOf(q) >= 0 ? "" : "none"; });
}
Array.prototype.forEach.call(document.querySelectorAll("table.sortable"), function (t) {
  Array.prototype.forEach.call(t.tHead.rows[0].cells, function (th, i) {
    th.addEventListener("click", function () { sortTable(t, i, th.getAttribute("data-dir") === "asc" ? "desc" : "asc"); });
  });
});
// #sort=COLUMN-asc|desc sorts the first ranking on load, #frontsort=... the first Pareto
// front (a link can share a view).
(function () {
  var m = /(?:^#|&)sort=(\d+)-(asc|desc)/.exec(location.hash), t = document.querySelector("table.sortable");
  if (m && t) { sortTable(t, parseInt(m[1], 10), m[2]); }
  var f = /frontsort=(\d+)-(asc|desc)/.exec(location.hash), ft = document.querySelector("table[id^=front]");
  if (f && ft) { sortTable(ft, parseInt(f[1], 10), f[2]); }
})();
</script>
</body></html>
"#;
