//! `redarm eval`: the figures of merit of a design in obstacle scenes, as JSON or a
//! table, with SVG workspace maps.

use std::path::PathBuf;
use std::process::ExitCode;

use serde_json::json;

use super::args::DesignArg;
use super::progress::Progress;
use super::{CliError, args, load, output};
use crate::collision::Scene;
use crate::fom::{self, EvalOptions, Evaluation, Measure};
use crate::model::{Robot, Space};
use crate::spec::scene::SceneDesc;
use crate::spec::tolerance::ToleranceSetting;

#[derive(Debug, clap::Args)]
pub struct EvalArgs {
    #[command(flatten)]
    pub design: DesignArg,
    /// Scene files (YAML); obstacle names must be unique across them.
    #[arg(long = "obstacles", num_args = 1.., value_name = "SCENE")]
    pub obstacles: Vec<PathBuf>,
    #[command(flatten)]
    pub accuracy: AccuracyArgs,
    /// Threshold on sigma_min of singular_interior (unit-free).
    #[arg(long, default_value_t = crate::fom::DEFAULT_EPS, value_name = "E")]
    pub eps: f64,
    /// Seed of the random IK starts (same seed, same output).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Worker threads, 1 to 1024 (default: one per core); results do not depend on it.
    #[arg(long, value_name = "T", value_parser = super::args::thread_count)]
    pub threads: Option<usize>,
    /// Refuse grids needing more memory than this (e.g. 512M, 4G; default: what is
    /// available).
    #[arg(long, value_name = "BYTES")]
    pub max_memory: Option<String>,
    /// Print one JSON document instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Directory for the SVG workspace maps.
    #[arg(long, value_name = "DIR")]
    pub svg: Option<PathBuf>,
}

/// How finely to evaluate: the coarsest lattice, the tolerance to refine to, the budget.
#[derive(Debug, Clone, clap::Args)]
pub struct AccuracyArgs {
    /// Nodes per axis of the coarsest level (default 33 for planar arms, 25 for spatial
    /// ones; at least 5; raised to the next 4k + 1).
    #[arg(long, value_name = "N")]
    pub resolution: Option<usize>,
    /// Refine (doubling the nodes per axis) until every error estimate is within this:
    /// `0.01` in the figure's unit (m^2, m^3, m), `1%` of W0 (of the reach for depths),
    /// or `none` to evaluate at --resolution only [default: 0.2%].
    #[arg(long, value_name = "TOL")]
    pub tolerance: Option<ToleranceSetting>,
    /// Never refine beyond this many nodes.
    #[arg(long, value_name = "N", default_value_t = fom::DEFAULT_MAX_NODES)]
    pub max_nodes: usize,
    /// Random IK starts per lattice node, after the warm starts from its neighbours and
    /// the home configuration (arms with a closed form need none) [default: 3].
    #[arg(long, value_name = "N")]
    pub starts: Option<usize>,
}

impl AccuracyArgs {
    /// Apply to `opts` for `robot`, with `tolerance` the default.
    pub fn apply(&self, opts: &mut EvalOptions, robot: &Robot, tolerance: Option<fom::Tolerance>) {
        opts.resolution = self
            .resolution
            .unwrap_or_else(|| fom::default_resolution(robot.space));
        opts.tolerance = self.tolerance.map_or(tolerance, |t| t.0);
        opts.max_nodes = self.max_nodes;
        if let Some(n) = self.starts {
            opts.search.ik.starts = n;
        }
    }
}

/// Read the scene files and build the collision scene for `robot`.
pub(super) fn scene(robot: &Robot, files: &[PathBuf]) -> Result<(Vec<SceneDesc>, Scene), CliError> {
    let descs = files
        .iter()
        .map(|f| SceneDesc::read(f))
        .collect::<Result<Vec<_>, _>>()?;
    let scene = Scene::new(&descs, robot.space)?;
    far_obstacle_warnings(robot, &descs, &scene);
    Ok((descs, scene))
}

/// A warning for every obstacle out of the arm's reach (every figure for it is zero):
/// often a unit mistake in the scene.
fn far_obstacle_warnings(robot: &Robot, descs: &[SceneDesc], scene: &Scene) {
    let Some(reach) = robot.chain.reach() else {
        return;
    };
    let base = robot.chain.base_point();
    let radius = robot
        .chain
        .joints()
        .iter()
        .map(|j| j.radius)
        .fold(0.0, f64::max);
    let locations: Vec<&crate::spec::Location> = descs
        .iter()
        .flat_map(|d| -> Vec<&crate::spec::Location> {
            match &d.obstacles {
                crate::spec::scene::SceneObstacles::Planar(o) => {
                    o.iter().map(|o| &o.location).collect()
                }
                crate::spec::scene::SceneObstacles::Spatial(o) => {
                    o.iter().map(|o| &o.location).collect()
                }
            }
        })
        .collect();
    for (k, o) in scene.obstacles().iter().enumerate() {
        let nearest = (0..3)
            .map(|i| base[i].clamp(o.lower[i], o.upper[i]) - base[i])
            .map(|d| d * d)
            .sum::<f64>()
            .sqrt();
        if nearest > reach + radius + o.margin {
            let at = locations
                .get(k)
                .map_or_else(String::new, |l| format!("{l}: "));
            eprintln!(
                "{at}warning: obstacle `{}` is {nearest:.4} m from the base, beyond {}'s reach of {reach:.4} m: every figure for it is zero (a unit mistake?)",
                o.name, robot.name
            );
        }
    }
}

pub fn run(a: &EvalArgs) -> Result<ExitCode, CliError> {
    let robot = load(&a.design.design, a.design.tip.as_deref())?;
    let (descs, scene) = scene(&robot, &a.obstacles)?;
    let mut opts = EvalOptions {
        eps: a.eps,
        seed: a.seed,
        threads: a.threads,
        memory_limit: match a.max_memory.as_deref() {
            Some(m) => args::bytes(m)?,
            None => fom::available_memory(),
        },
        ..EvalOptions::default()
    };
    opts.search.ik.seed = a.seed;
    a.accuracy
        .apply(&mut opts, &robot, Some(fom::default_tolerance(robot.space)));
    let nodes = fom::Grid::nested_resolution(opts.resolution);
    if nodes != opts.resolution {
        eprintln!(
            "note: --resolution {} taken as {nodes} nodes per axis (a lattice of 4k + 1 nodes, so that the error estimate's sub-lattices of every other and every fourth node span it)",
            opts.resolution
        );
    }
    let progress = Progress::new("eval", 1);
    let started = std::time::Instant::now();
    let e = fom::evaluate(&robot, &scene, &opts, &|d, t| progress.update(d, t))?;
    progress.finish();
    eprintln!(
        "eval: {} nodes per axis ({}), {} self-motion searches in {:.2} s",
        e.levels
            .iter()
            .map(|n| n.to_string())
            .collect::<Vec<_>>()
            .join(" -> "),
        match (opts.tolerance, e.converged) {
            (None, _) => "no refinement".to_string(),
            (Some(t), true) => format!("every error within {t}"),
            (Some(t), false) => format!(
                "NOT every error within {t}: the next level would pass --max-nodes {}",
                opts.max_nodes
            ),
        },
        e.searches,
        started.elapsed().as_secs_f64()
    );
    let doc = document(&robot, &descs, &opts, &e);
    if a.json {
        output::print_json(&doc)?;
    } else {
        print_table(&robot, &e);
    }
    if let Some(dir) = &a.svg {
        let arms = arms_to_draw(&robot, &scene, &e);
        for (name, svg) in
            crate::report::plot::workspace_maps(&robot, &scene, &e, &arms, &robot.name)?
        {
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
            "nodes": e.grid.len(),
            "cell": e.grid.cell,
            "lower": e.grid.lower.as_slice(),
            "unit": unit(e),
            "levels": e.levels,
            "searches": e.searches,
            "tolerance": ToleranceSetting(opts.tolerance).to_string(),
            "converged": e.converged,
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
        "{}: {} nodes {:.4} m apart ({} per axis); errors from the two finest levels",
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
    row(&format!("singular_trap({})", f.eps), &f.singular_trap);
    for o in &f.obstacles {
        println!("  {}:", o.name);
        row("  shadow (within reach)", &o.shadow);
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
    let opts = fom::EvalOptions::default();
    for k in 0..scene.len() {
        if let Some(q) = e
            .deepest_behind(scene, k)
            .and_then(|(i, _)| e.clearest_posture(robot, scene, &opts, i))
        {
            arms.push(q);
        }
    }
    arms
}
