//! `redarm eval`: the figures of merit of a design in obstacle scenes, as JSON or a
//! table, with SVG workspace maps.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use serde_json::json;

use super::progress::Progress;
use super::{CliError, args, load, output};
use crate::collision::Scene;
use crate::fom::{self, EvalOptions, Evaluation, Measure};
use crate::kinematics::Data;
use crate::model::{Robot, Space};
use crate::selfmotion::{self, SearchScratch};
use crate::spec::scene::SceneDesc;
use crate::task::Goal;

pub struct EvalArgs<'a> {
    pub design: &'a Path,
    pub tip: Option<&'a str>,
    pub obstacles: &'a [PathBuf],
    pub resolution: Option<usize>,
    pub eps: f64,
    pub seed: u64,
    pub threads: Option<usize>,
    pub max_memory: Option<&'a str>,
    pub json: bool,
    pub svg: Option<&'a Path>,
}

/// Read the scene files and build the collision scene for `robot`.
pub(super) fn scene(robot: &Robot, files: &[PathBuf]) -> Result<(Vec<SceneDesc>, Scene), CliError> {
    let descs = files
        .iter()
        .map(|f| SceneDesc::read(f))
        .collect::<Result<Vec<_>, _>>()?;
    let scene = Scene::new(&descs, robot.space)?;
    Ok((descs, scene))
}

pub fn run(a: &EvalArgs) -> Result<ExitCode, CliError> {
    let robot = load(a.design, a.tip)?;
    let (descs, scene) = scene(&robot, a.obstacles)?;
    let mut opts = EvalOptions {
        resolution: a.resolution.unwrap_or(match robot.space {
            Space::Planar => 128,
            Space::Spatial => 24,
        }),
        eps: a.eps,
        seed: a.seed,
        threads: a.threads,
        memory_limit: match a.max_memory {
            Some(m) => args::bytes(m)?,
            None => fom::available_memory(),
        },
        ..EvalOptions::default()
    };
    opts.search.ik.seed = a.seed;
    let progress = Progress::new("eval", 1);
    let started = std::time::Instant::now();
    let e = fom::evaluate(&robot, &scene, &opts, &|d, t| progress.update(d, t))?;
    progress.finish();
    eprintln!(
        "eval: {} cells in {:.2} s",
        e.grid.len(),
        started.elapsed().as_secs_f64()
    );
    let doc = document(&robot, &descs, &opts, &e);
    if a.json {
        output::print_json(&doc)?;
    } else {
        print_table(&robot, &e);
    }
    if let Some(dir) = a.svg {
        let arms = arms_to_draw(&robot, &scene, &e);
        for (name, svg) in crate::report::plot::workspace_maps(&robot, &scene, &e, &arms)? {
            let path = dir.join(name);
            output::write_atomic(&path, svg.as_bytes())?;
            eprintln!("wrote {}", path.display());
        }
    }
    Ok(ExitCode::SUCCESS)
}

fn unit(e: &Evaluation) -> &'static str {
    match e.grid.space {
        Space::Planar => "m^2",
        Space::Spatial => "m^3",
    }
}

/// The JSON document of an evaluation (deterministic: no timings).
pub(super) fn document(
    robot: &Robot,
    scenes: &[SceneDesc],
    opts: &EvalOptions,
    e: &Evaluation,
) -> serde_json::Value {
    json!({
        "design": robot.name,
        "task": robot.task.name(),
        "space": match robot.space { Space::Planar => "planar", Space::Spatial => "spatial" },
        "redundancy": robot.redundancy(),
        "scenes": scenes.iter().map(|s| json!({"name": s.name, "file": s.path.display().to_string()})).collect::<Vec<_>>(),
        "grid": {
            "resolution": e.grid.resolution,
            "cells": e.grid.len(),
            "cell": e.grid.cell,
            "lower": e.grid.lower.as_slice(),
            "unit": unit(e),
        },
        "seed": opts.seed,
        "figures": e.figures,
    })
}

fn print_table(robot: &Robot, e: &Evaluation) {
    let f = &e.figures;
    let u = unit(e);
    let row = |name: &str, m: &Measure| {
        println!("  {name:<24} {:>12.5} ± {:<10.5} {u}", m.value, m.error)
    };
    println!(
        "{}: {} cells of {:.4} m ({} per axis)",
        robot.name,
        e.grid.len(),
        e.grid.cell,
        e.grid.resolution
    );
    row("W0", &f.w0);
    row("W_free", &f.w_free);
    row("excluded", &f.excluded);
    row("occupied", &f.occupied);
    row(
        &format!("singular_interior({})", f.eps),
        &f.singular_interior,
    );
    for o in &f.obstacles {
        println!("  {}:", o.name);
        row("  reach_behind_area", &o.reach_behind_area);
        println!(
            "    {:<22} {:>12.5} ± {:<10.5} m",
            "reach_behind_depth", o.reach_behind_depth.value, o.reach_behind_depth.error
        );
    }
    if let Some(s) = &f.dexterity.sigma_min {
        println!(
            "  best sigma_min over W_free: median {:.4}, p10 {:.4}, min {:.4}",
            s.median, s.p10, s.min
        );
    }
    println!(
        "  self-motion components per W0 cell: {:?}",
        f.self_motion.components_histogram
    );
}

/// The arm at home, and at the deepest reach-behind point of each obstacle in its most
/// clear collision-free configuration (planar maps only).
fn arms_to_draw(robot: &Robot, scene: &Scene, e: &Evaluation) -> Vec<Vec<f64>> {
    let mut arms = vec![robot.home.clone()];
    if e.grid.space != Space::Planar {
        return arms;
    }
    let mut data = Data::new(&robot.chain);
    for k in 0..scene.len() {
        let deepest = (0..e.grid.len())
            .filter(|&i| e.shadow[k][i] && e.cells[i].free)
            .max_by(|&i, &j| {
                let d = |c| scene.point_distance(k, &e.grid.centre(c));
                d(i).total_cmp(&d(j))
            });
        let Some(i) = deepest else { continue };
        let goal = Goal::for_task(robot, e.grid.centre(i), None);
        let mut s = SearchScratch::new(robot, &goal);
        let opts = fom::EvalOptions::default().search;
        let sm = selfmotion::find_components(robot, &goal, &[&robot.home], &opts, &mut s);
        let best = sm
            .points()
            .map(|p| {
                data.forward(&robot.chain, &p.q);
                (
                    crate::collision::clearance(robot, scene, &data, robot.characteristic_length)
                        .value,
                    p,
                )
            })
            .filter(|(c, _)| *c > 0.0)
            .max_by(|a, b| a.0.total_cmp(&b.0));
        if let Some((_, p)) = best {
            arms.push(p.q.clone());
        }
    }
    arms
}
