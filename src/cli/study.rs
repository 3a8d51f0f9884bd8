//! `redarm study STUDY [--out DIR] [--shard K/N] [--resume]` and `redarm merge DIR`.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use super::progress::Progress;
use super::{CliError, output};
use crate::fom;
use crate::report::{self, study::StudyResults};
use crate::study::run::{self, RunOptions};
use crate::study::{Study, StudyError};

impl From<StudyError> for CliError {
    fn from(e: StudyError) -> Self {
        match e {
            StudyError::Spec(s) => CliError::Spec(s),
            StudyError::Collision(c) => c.into(),
            StudyError::Io { path, source } => CliError::Write { path, source },
            other => CliError::Study(other),
        }
    }
}

/// `K/N`, or `/N` with K from SLURM_ARRAY_TASK_ID (array indices 1..N).
pub fn parse_shard(text: &str) -> Result<(usize, usize), CliError> {
    let bad = |why: &str| {
        CliError::Usage(format!(
            "--shard {text}: {why}; expected K/N with 1 <= K <= N, or /N under a Slurm job array"
        ))
    };
    let (k, n) = text.split_once('/').ok_or_else(|| bad("no `/`"))?;
    let n: usize = n.trim().parse().map_err(|_| bad("N is not a number"))?;
    let k: usize = if k.trim().is_empty() {
        std::env::var("SLURM_ARRAY_TASK_ID")
            .map_err(|_| bad("K is empty and SLURM_ARRAY_TASK_ID is not set"))?
            .trim()
            .parse()
            .map_err(|_| bad("SLURM_ARRAY_TASK_ID is not a number"))?
    } else {
        k.trim().parse().map_err(|_| bad("K is not a number"))?
    };
    if n == 0 || k == 0 || k > n {
        return Err(bad("out of range"));
    }
    Ok((k, n))
}

#[derive(Debug, clap::Args)]
pub struct StudyArgs {
    /// Study YAML.
    #[arg(value_name = "STUDY")]
    pub study: PathBuf,
    /// Output directory (default: `studies/<name>`).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Run part K of N (designs with index % N == K - 1); `/N` takes K from
    /// SLURM_ARRAY_TASK_ID.
    #[arg(long, value_name = "K/N")]
    pub shard: Option<String>,
    /// Continue an interrupted run in the same directory.
    #[arg(long)]
    pub resume: bool,
    /// Replace an earlier run (of this or another study) in the output directory.
    #[arg(long, conflicts_with = "resume")]
    pub force: bool,
    /// Worker threads, 1 to 1024 (default: one per core); results do not depend on it.
    #[arg(long, value_name = "T", value_parser = super::args::thread_count)]
    pub threads: Option<usize>,
    /// Print a JSON summary instead of the results path.
    #[arg(long)]
    pub json: bool,
    /// Also write report.md and report.html (with maps of the best designs) into
    /// the output directory.
    #[arg(long)]
    pub report: bool,
}

#[derive(Debug, clap::Args)]
pub struct ReportArgs {
    /// results.jsonl files or study run directories.
    #[arg(required = true, value_name = "RESULTS")]
    pub results: Vec<PathBuf>,
    /// The report: .md for Markdown, .html for HTML (SVG plots are written beside it).
    #[arg(long, value_name = "FILE")]
    pub out: PathBuf,
}

#[derive(Debug, clap::Args)]
pub struct CompareArgs {
    /// First design YAML (or study results/run directory).
    #[arg(value_name = "A")]
    pub a: PathBuf,
    /// Second design YAML (or study results/run directory).
    #[arg(value_name = "B")]
    pub b: PathBuf,
    /// Scene files both designs are evaluated in.
    #[arg(long = "obstacles", num_args = 1.., value_name = "SCENE")]
    pub obstacles: Vec<PathBuf>,
    #[command(flatten)]
    pub accuracy: super::eval::AccuracyArgs,
    /// The comparison: .md for Markdown, .html for HTML.
    #[arg(long, value_name = "FILE")]
    pub out: PathBuf,
}

#[derive(Debug, clap::Args)]
pub struct ExportArgs {
    /// Study YAML.
    #[arg(value_name = "STUDY")]
    pub study: PathBuf,
    /// Design index (as in results.jsonl), or `optimum` (read from the run directory's
    /// optimum.json).
    #[arg(value_name = "DESIGN")]
    pub design: String,
    /// The study's run directory, for `optimum` (default: `studies/<name>`).
    #[arg(long, value_name = "DIR")]
    pub run: Option<PathBuf>,
    /// The design YAML to write.
    #[arg(long, value_name = "FILE")]
    pub out: PathBuf,
}

#[derive(Debug, clap::Args)]
pub struct MergeArgs {
    /// The study output directory holding `shard-K-of-N/` parts.
    #[arg(value_name = "DIR")]
    pub dir: PathBuf,
}

pub fn run(a: &StudyArgs) -> Result<ExitCode, CliError> {
    let study = Study::load(&a.study)?;
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| Path::new("studies").join(&study.desc.name));
    let opts = RunOptions {
        out,
        shard: a.shard.as_deref().map(parse_shard).transpose()?,
        resume: a.resume,
        force: a.force,
        threads: a.threads,
    };
    let progress = Progress::new(&format!("study {}", study.desc.name), 1);
    let started = std::time::Instant::now();
    let summary = run::run(&study, &opts, &|d, t| progress.update(d, t))?;
    progress.finish();
    if let (Some(o), None) = (&study.desc.file.optimiser, opts.shard) {
        let results = read_results(&summary.dir)?;
        let bar = Progress::new("optimiser", 1);
        let optimum =
            crate::study::optimise::optimise(&study, &results.rows, &o.value, &|d, t| {
                bar.update(d, t)
            })?;
        bar.finish();
        crate::study::optimise::write(&summary.dir, &optimum)?;
        eprintln!(
            "optimiser: from design {} (score {} at {} cells per axis) to {} in {} evaluations{}",
            optimum.from_design,
            report::study::fmt_score(&optimum.best_sample),
            optimum.verification_resolution,
            report::study::fmt_score(&optimum.optimum),
            optimum.evaluations,
            if optimum.improved {
                ": improved beyond the error estimates"
            } else {
                ": not beyond the error estimates (tied)"
            }
        );
    }
    if a.report {
        if opts.shard.is_some() {
            eprintln!("note: a shard writes no report: merge the shards, then run `redarm report`");
        } else {
            study_report(&study, &summary.dir)?;
        }
    }
    eprintln!(
        "study {}: {} designs ({} evaluated now, {} from an earlier run), {} ok, in {:.1} s",
        study.desc.name,
        summary.designs,
        summary.evaluated,
        summary.resumed,
        summary.ok,
        started.elapsed().as_secs_f64()
    );
    if a.json {
        output::print_json(&serde_json::json!({
            "study": study.desc.name,
            "dir": summary.dir.display().to_string(),
            "designs": summary.designs,
            "evaluated": summary.evaluated,
            "resumed": summary.resumed,
            "ok": summary.ok,
        }))?;
    } else {
        println!("{}", summary.dir.join("results.csv").display());
    }
    Ok(ExitCode::SUCCESS)
}

pub fn merge(a: &MergeArgs) -> Result<ExitCode, CliError> {
    let dir = a.dir.as_path();
    let s = run::merge(dir)?;
    println!(
        "merged {} designs ({} ok) into {}",
        s.designs,
        s.ok,
        dir.join("results.jsonl").display()
    );
    Ok(ExitCode::SUCCESS)
}

/// Read a results file (or the results.jsonl in a directory).
fn read_results(path: &Path) -> Result<StudyResults, CliError> {
    let file = if path.is_dir() {
        path.join("results.jsonl")
    } else {
        path.to_path_buf()
    };
    let (header, rows) = run::read_results(&file)?;
    let dir = file.parent().unwrap_or(Path::new("."));
    let optimum = crate::study::optimise::read(dir)?;
    Ok(StudyResults {
        header,
        rows,
        optimum,
    })
}

/// Whether a report file is HTML (.html, .htm) or Markdown (.md, .markdown); any other
/// extension is refused before any work is done.
fn is_html(out: &Path) -> Result<bool, CliError> {
    let ext = out
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase());
    match ext.as_deref() {
        Some("html" | "htm") => Ok(true),
        Some("md" | "markdown") => Ok(false),
        _ => Err(CliError::Usage(format!(
            "--out {}: expected a .md (Markdown) or .html (HTML) file",
            out.display()
        ))),
    }
}

/// Write a report (Markdown or HTML by the extension of `out`) and its SVGs beside it.
fn write_report(
    studies: &[StudyResults],
    out: &Path,
    extra: &[(String, String)],
) -> Result<(), CliError> {
    write_report_with(studies, out, extra, &[])
}

/// [`write_report`], also writing `copies` (file name beside the report, bytes) as part
/// of the same set of files.
fn write_report_with(
    studies: &[StudyResults],
    out: &Path,
    extra: &[(String, String)],
    copies: &[(String, Vec<u8>)],
) -> Result<(), CliError> {
    let html = is_html(out)?;
    let stem = out
        .file_stem()
        .map_or("report".into(), |s| s.to_string_lossy().into_owned());
    let dir = out
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let r = report::study::render(studies, &format!("{stem}-"), html, extra)?;
    let mut files = output::FileSet::default();
    for (name, bytes) in copies {
        files.write(&dir.join(name), bytes)?;
    }
    for (name, svg) in &r.svgs {
        files.write(&dir.join(name), svg.as_bytes())?;
    }
    // HTML is one self-contained file: every plot inline.
    let text = if html {
        report::study::inline_images(&r.text, |name| {
            r.svgs
                .iter()
                .find(|(n, _)| n == name)
                .map(|(_, svg)| svg.clone())
                .or_else(|| std::fs::read_to_string(dir.join(name)).ok())
        })
    } else {
        r.text
    };
    files.write(out, text.as_bytes())?;
    eprintln!("wrote {} and {} plots", out.display(), r.svgs.len());
    Ok(())
}

/// `redarm report RESULTS... --out FILE`.
pub fn report(a: &ReportArgs) -> Result<ExitCode, CliError> {
    let (results, out) = (&a.results, a.out.as_path());
    let studies = results
        .iter()
        .map(|p| read_results(p))
        .collect::<Result<Vec<_>, _>>()?;
    // The maps of the best designs that the study run left (`study --report`), copied
    // beside the report when it goes elsewhere.
    let (mut extra, mut copies) = (Vec::new(), Vec::new());
    if let Some(first) = results.first() {
        let run_dir = if first.is_dir() {
            first.clone()
        } else {
            first.parent().unwrap_or(Path::new(".")).to_path_buf()
        };
        let out_dir = out
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        is_html(out)?;
        let mut maps: Vec<String> = std::fs::read_dir(&run_dir)
            .map(|d| {
                d.filter_map(|e| e.ok())
                    .map(|e| e.file_name().to_string_lossy().into_owned())
                    .filter(|n| {
                        n.starts_with("best-") && n.contains("-design-") && n.ends_with(".svg")
                    })
                    .collect()
            })
            .unwrap_or_default();
        maps.sort();
        let same = std::fs::canonicalize(&run_dir).ok() == std::fs::canonicalize(out_dir).ok();
        for name in maps {
            let parts: Vec<&str> = name.splitn(5, '-').collect();
            let caption = match parts.as_slice() {
                ["best", k, "design", n, rest] => {
                    format!("best design {k} (#{n}): {rest}")
                }
                _ => name.clone(),
            };
            if !same {
                let svg = std::fs::read(run_dir.join(&name)).map_err(|e| {
                    CliError::Usage(format!("{}: {e}", run_dir.join(&name).display()))
                })?;
                copies.push((name.clone(), svg));
            }
            extra.push((name, caption));
        }
    }
    write_report_with(&studies, out, &extra, &copies)?;
    Ok(ExitCode::SUCCESS)
}

/// After a whole (unsharded) run: report.md and report.html in the run directory, with
/// workspace maps of the three best designs.
pub fn study_report(study: &Study, dir: &Path) -> Result<(), CliError> {
    let results = read_results(dir)?;
    let mut extra = Vec::new();
    for (k, row) in results.ranked().iter().take(3).enumerate() {
        let Some(index) = row.design() else {
            continue;
        };
        let Ok(robot) = study.robot(index) else {
            continue;
        };
        let eval = fom::evaluate(&robot, &study.scene, &study.eval, &|_, _| {})?;
        let params: Vec<String> = row
            .parameters
            .iter()
            .map(|(k, v)| format!("{k} {v}"))
            .collect();
        let label = format!("{} design {index} ({})", robot.name, params.join(", "));
        let maps = report::plot::workspace_maps(
            &robot,
            &study.scene,
            &eval,
            std::slice::from_ref(&robot.home),
            &label,
        )?;
        for (name, svg) in maps {
            let file = format!("best-{}-design-{index}-{name}", k + 1);
            output::write_atomic(&dir.join(&file), svg.as_bytes())?;
            extra.push((file, format!("best design {} (#{index}): {name}", k + 1)));
        }
    }
    write_report(
        std::slice::from_ref(&results),
        &dir.join("report.md"),
        &extra,
    )?;
    write_report(
        std::slice::from_ref(&results),
        &dir.join("report.html"),
        &extra,
    )?;
    Ok(())
}

/// `redarm compare A B --out FILE [--obstacles SCENE...]`: two studies (results files or
/// run directories) as one report, or two designs evaluated in the same scenes side by
/// side (a table of their figures and their workspace maps).
pub fn compare(args: &CompareArgs) -> Result<ExitCode, CliError> {
    let (a, b, obstacles, out) = (
        args.a.as_path(),
        args.b.as_path(),
        &args.obstacles,
        args.out.as_path(),
    );
    let html = is_html(out)?;
    let is_results = |p: &Path| p.is_dir() || p.extension().is_some_and(|e| e == "jsonl");
    if is_results(a) && is_results(b) {
        let studies = [read_results(a)?, read_results(b)?];
        write_report(&studies, out, &[])?;
        return Ok(ExitCode::SUCCESS);
    }
    let dir = out
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let stem = out
        .file_stem()
        .map_or("compare".into(), |s| s.to_string_lossy().into_owned());
    let mut columns = Vec::new();
    let mut images = Vec::new();
    let mut svgs = Vec::new();
    let mut space = crate::model::Space::Planar;
    for (k, path) in [a, b].iter().enumerate() {
        let robot = super::load(path, None)?;
        let (_, scene) = super::eval::scene(&robot, obstacles)?;
        let mut opts = fom::EvalOptions {
            memory_limit: fom::available_memory(),
            ..fom::EvalOptions::default()
        };
        args.accuracy
            .apply(&mut opts, &robot, Some(fom::default_tolerance(robot.space)));
        let e = fom::evaluate(&robot, &scene, &opts, &|_, _| {})?;
        for (name, svg) in report::plot::workspace_maps(
            &robot,
            &scene,
            &e,
            std::slice::from_ref(&robot.home),
            &robot.name,
        )? {
            let file = format!("{stem}-{}-{name}", k + 1);
            output::write_atomic(&dir.join(&file), svg.as_bytes())?;
            images.push((file, format!("{}: {name}", robot.name)));
            svgs.push(svg);
        }
        space = robot.space;
        columns.push((robot.name.clone(), e.figures));
    }
    let f = |m: &fom::Measure| format!("{:.5} ± {:.5}", m.value, m.error);
    let (area, length) = (
        fom::check::unit(crate::spec::requirements::Figure::WFree, space),
        "m",
    );
    let (x, y) = (&columns[0].1, &columns[1].1);
    let mut table: Vec<(String, String, String)> = Vec::new();
    for (name, p, q) in [
        ("W0", &x.w0, &y.w0),
        ("W_free", &x.w_free, &y.w_free),
        ("excluded", &x.excluded, &y.excluded),
        ("occupied", &x.occupied, &y.occupied),
        (
            "singular_interior",
            &x.singular_interior,
            &y.singular_interior,
        ),
    ] {
        table.push((format!("{name} ({area})"), f(p), f(q)));
    }
    for (o, p) in x.obstacles.iter().zip(&y.obstacles) {
        table.push((
            format!("reach_behind_area({}) ({area})", o.name),
            f(&o.reach_behind_area),
            f(&p.reach_behind_area),
        ));
        table.push((
            format!("reach_behind_depth({}) ({length})", o.name),
            f(&o.reach_behind_depth),
            f(&p.reach_behind_depth),
        ));
    }
    let mut md = format!(
        "# {} against {}\n\n| figure | {} | {} |\n| --- | --- | --- |\n",
        columns[0].0, columns[1].0, columns[0].0, columns[1].0
    );
    for (name, p, q) in &table {
        md.push_str(&format!("| {name} | {p} | {q} |\n"));
    }
    md.push('\n');
    for (file, caption) in &images {
        md.push_str(&format!("![{caption}]({file})\n\n"));
    }
    let text = if html {
        // One self-contained page: the maps inline.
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
        for (name, p, q) in &table {
            h.push_str(&format!(
                "<tr><td>{}</td><td>{p}</td><td>{q}</td></tr>\n",
                esc(name)
            ));
        }
        h.push_str("</table>\n");
        for ((_, caption), svg) in images.iter().zip(&svgs) {
            let svg = svg.find("<svg").map_or(svg.as_str(), |i| &svg[i..]);
            h.push_str(&format!(
                "<figure>{svg}<figcaption>{}</figcaption></figure>\n",
                esc(caption)
            ));
        }
        h.push_str("</body></html>\n");
        h
    } else {
        md.clone()
    };
    output::write_atomic(out, text.as_bytes())?;
    print!("{md}");
    Ok(ExitCode::SUCCESS)
}

/// `redarm export STUDY DESIGN --out FILE`: the design as a standalone design file. Its
/// requirements block names the study's scenes (relative to FILE) and its evaluation
/// settings, so that `redarm check FILE` evaluates it exactly as the study did (and any
/// requirement figures of the base design are kept).
pub fn export(a: &ExportArgs) -> Result<ExitCode, CliError> {
    let study = Study::load(&a.study)?;
    let bad = |m: String| CliError::Usage(m);
    let (label, values) = if a.design.trim() == "optimum" {
        let dir = a
            .run
            .clone()
            .unwrap_or_else(|| Path::new("studies").join(&study.desc.name));
        let path = dir.join("optimum.json");
        let text = std::fs::read_to_string(&path).map_err(|e| {
            bad(format!(
                "cannot read {}: {e} (run the study with an optimiser first, or pass --run DIR)",
                path.display()
            ))
        })?;
        let doc: serde_json::Value = serde_json::from_str(&text)
            .map_err(|e| bad(format!("{}: not an optimum file: {e}", path.display())))?;
        let row: crate::study::row::Row = serde_json::from_value(doc["optimum"].clone())
            .map_err(|e| bad(format!("{}: no optimum row: {e}", path.display())))?;
        let values = study
            .params
            .iter()
            .map(|p| {
                let name = crate::study::space::parameter_name(p);
                row.parameters.get(name).cloned().ok_or_else(|| {
                    bad(format!(
                        "{}: the optimum has no parameter `{name}`: is it from this study?",
                        path.display()
                    ))
                })
            })
            .collect::<Result<Vec<_>, _>>()?;
        ("optimum".to_string(), values)
    } else {
        let k: usize = a.design.trim().parse().map_err(|_| {
            bad(format!(
                "DESIGN must be a design index or `optimum`, got `{}`",
                a.design
            ))
        })?;
        if k >= study.len() {
            return Err(bad(format!(
                "design {k} does not exist: the study has designs 0 to {}",
                study.len().saturating_sub(1)
            )));
        }
        (format!("design-{k}"), study.values(k))
    };
    let design = study
        .design_of(&values)
        .map_err(|e| bad(format!("{label}: {e}")))?;
    let out_dir = a
        .out
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let mut file = design.file;
    let base_dir = study.base.path.parent().unwrap_or(Path::new("."));
    file.name = Some(format!("{}-{label}", study.desc.name));
    file.description = Some(format!(
        "Design {label} of study {} ({}): {}.",
        study.desc.name,
        study.desc.path.display(),
        study
            .params
            .iter()
            .zip(&values)
            .map(|(p, v)| format!("{} = {v}", crate::study::space::parameter_name(p)))
            .collect::<Vec<_>>()
            .join(", ")
    ));
    if let Some(u) = file.urdf.as_mut() {
        u.value.file = relative_to(&base_dir.join(&u.value.file), out_dir);
    }
    let scenes: Vec<String> = study
        .desc
        .scenes
        .iter()
        .map(|p| relative_to(p, out_dir))
        .collect();
    let eval = &study.eval;
    let tolerance = Some(crate::spec::tolerance::ToleranceSetting(eval.tolerance));
    match file.requirements.as_mut() {
        Some(r) => {
            r.value.scenes = scenes;
            r.value.resolution = Some(eval.resolution);
            r.value.tolerance = tolerance;
            r.value.eps = Some(eval.eps);
        }
        None => {
            file.requirements = Some(serde_saphyr::Spanned::new(
                crate::spec::requirements::RequirementsSpec {
                    scenes,
                    resolution: Some(eval.resolution),
                    tolerance,
                    eps: Some(eval.eps),
                    figures: Vec::new(),
                },
                serde_saphyr::Location::UNKNOWN,
                serde_saphyr::Location::UNKNOWN,
            ))
        }
    }
    let text =
        serde_saphyr::to_string(&file).map_err(|e| bad(format!("cannot write the design: {e}")))?;
    let header = format!(
        "# Exported by `redarm export` from study {}; `redarm check` evaluates it as the study did.\n",
        study.desc.name
    );
    output::write_atomic(&a.out, format!("{header}{text}").as_bytes())?;
    eprintln!("wrote {}", a.out.display());
    Ok(ExitCode::SUCCESS)
}

/// `path` relative to directory `dir` (both made absolute), with `/` separators.
fn relative_to(path: &Path, dir: &Path) -> String {
    let abs = |p: &Path| std::fs::canonicalize(p).unwrap_or_else(|_| p.to_path_buf());
    let (p, d) = (abs(path), abs(dir));
    let pc: Vec<_> = p.components().collect();
    let dc: Vec<_> = d.components().collect();
    let common = pc.iter().zip(&dc).take_while(|(a, b)| a == b).count();
    let mut parts: Vec<String> = vec!["..".to_string(); dc.len() - common];
    parts.extend(
        pc[common..]
            .iter()
            .map(|c| c.as_os_str().to_string_lossy().into_owned()),
    );
    parts.join("/")
}
